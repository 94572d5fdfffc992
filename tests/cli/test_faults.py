"""Faults while writing: a full disk, a read-only folder, kill -9 and Ctrl-C.

The rules checked are the README's "Errors and exit codes": an OS error on an output is
exit status 4 with one line naming the path and the cause, no partial file is left, the
completed steps of a run are kept; a run or a sweep killed at any moment continues with
``--resume`` (or the same sweep command) to the numbers of an uninterrupted run, bit for
bit. The faults are real where the tests may mount a small tmpfs (as root: a full one,
and one remounted read-only); elsewhere the single place where wearsim's output bytes
reach the disk (``wearsim.results.files._write_file``) or the creation of the
temporary file is patched to fail the same way.
"""

from __future__ import annotations

import contextlib
import errno
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from fingerprint import holds_reference
from reference_data import REPO_ROOT

from wearsim.case.schema import load_case
from wearsim.cli import main
from wearsim.results.runfile import completed_steps
from wearsim.study.runner import run_case

ROOT = REPO_ROOT
R500 = ROOT / "cases" / "r500.yaml"
# a short R500 run: 150 m (a 25 m circular curve), 2 wear steps, 8 FASTSIM strips for the
# wear; about a second per step
SMALL = ("run.steps=2", "wear.m=8", "track.length=150", "track.lead_in=5", "track.lead_out=5")
SMALL_ARGS = [a for s in SMALL for a in ("--set", s)]


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH",
                                                                                 "")}


def _wearsim(args, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "wearsim.cli", *args], capture_output=True,
                          text=True, env=_env(), timeout=300, **kwargs)


def _content(path: Path) -> dict[str, object]:
    """Every dataset and attribute of an HDF5 file, except the measured wall times and the
    object references that attach dimension scales (they compare by identity, not value)."""
    out: dict[str, object] = {}
    with h5py.File(path) as f:
        def take(name, obj):
            for key, value in obj.attrs.items():
                if key != "wall_time" and not holds_reference(obj.attrs.get_id(key).dtype):
                    out[f"{name}@{key}"] = value
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()]
        take("/", f)
        f.visititems(take)
    return out


def _assert_identical(a: Path, b: Path) -> None:
    ca, cb = _content(a), _content(b)
    assert ca.keys() == cb.keys()
    for key in ca:
        np.testing.assert_array_equal(ca[key], cb[key], err_msg=key)


def _one_error_line(stderr: str, *parts: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wearsim: error: "), stderr
    for part in parts:
        assert part in lines[0], lines[0]
    return lines[0]


def _no_part_files(folder: Path) -> None:
    assert not [p for p in folder.rglob("*") if p.name.endswith(".part")]


@contextlib.contextmanager
def _tmpfs(folder: Path, size: str, read_only: bool = False):
    """A tmpfs of ``size`` mounted on ``folder``; yields False where mounting is not allowed."""
    folder.mkdir(parents=True, exist_ok=True)
    mounted = False
    if hasattr(os, "geteuid") and os.geteuid() == 0 and shutil.which("mount"):
        mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs",
                                  str(folder)], capture_output=True).returncode == 0
    try:
        if mounted and read_only:
            mounted = subprocess.run(["mount", "-o", "remount,ro", str(folder)],
                                     capture_output=True).returncode == 0
        yield mounted
    finally:
        if mounted or os.path.ismount(folder):
            subprocess.run(["umount", "-l", str(folder)], capture_output=True)


def _exit_code(args) -> int:
    try:
        main(list(args))
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """The uninterrupted small run (in this process; the same numbers as the command)."""
    path = tmp_path_factory.mktemp("reference") / "r500.h5"
    run_case(load_case(R500, list(SMALL)), path)
    assert completed_steps(path) == [1, 2]
    return path


def _fail_writes(monkeypatch, after: int, code: int = errno.ENOSPC) -> None:
    """Let ``after`` output files be written, then fail half-way into the next ones."""
    from wearsim.results import files

    written = {"n": 0}
    real = files._write_file

    def write(path, data):
        if written["n"] >= after:
            Path(path).write_bytes(data[: len(data) // 2])
            raise OSError(code, os.strerror(code), str(path))
        written["n"] += 1
        real(path, data)

    monkeypatch.setattr(files, "_write_file", write)


# --------------------------------------------------------------------------------------
# A full disk
# --------------------------------------------------------------------------------------

def test_full_disk_during_a_run_keeps_the_completed_step(tmp_path, reference, monkeypatch,
                                                          capsys):
    """The disk fills while step 2 is written: exit 4, one line with the path and 'No space
    left on device', no partial file, step 1 kept; with space again --resume ends with the
    uninterrupted run's numbers."""
    disk = tmp_path / "disk"
    one_step = reference.stat().st_size // 2  # room for step 1, not for steps 1 and 2
    with _tmpfs(disk, f"{int(one_step * 1.8) // 4096 * 4096}") as mounted:
        out = disk / "r.h5"
        args = ["run", str(R500), "-o", str(out), *SMALL_ARGS, "--quiet"]
        if mounted:
            result = _wearsim(args)
            code, err = result.returncode, result.stderr
        else:
            _fail_writes(monkeypatch, after=1)
            code = _exit_code(args)
            err = capsys.readouterr().err
            monkeypatch.undo()
        assert code == 4, err
        _one_error_line(err, str(out), "No space left on device")
        _no_part_files(disk)
        assert completed_steps(out) == [1]
        if mounted:
            subprocess.run(["mount", "-o", "remount,size=64m", str(disk)], check=True)
            resumed = _wearsim([*args, "--resume"])
            assert resumed.returncode == 0, resumed.stderr
        else:
            assert _exit_code([*args, "--resume"]) == 0
        _assert_identical(out, reference)
        _no_part_files(disk)


@pytest.mark.parametrize("suffix", [".csv", ".h5"])
def test_full_disk_for_the_geometry_table(tmp_path, monkeypatch, capsys, suffix):
    disk = tmp_path / "disk"
    with _tmpfs(disk, "64k") as mounted:
        out = disk / f"table{suffix}"
        if not mounted:
            _fail_writes(monkeypatch, after=0)
        code = _exit_code(["geometry", str(R500), "-o", str(out)])
        assert code == 4
        _one_error_line(capsys.readouterr().err, str(out), "No space left on device")
        assert not out.exists()
        _no_part_files(disk)


# --------------------------------------------------------------------------------------
# A read-only folder (root ignores permission bits: a read-only mount, or a patch)
# --------------------------------------------------------------------------------------

def _read_only_commands(folder: Path, reference: Path) -> list[list[str]]:
    return [
        ["run", str(R500), "-o", str(folder / "r.h5"), *SMALL_ARGS, "--quiet"],
        ["geometry", str(R500), "-o", str(folder / "g.csv")],
        ["geometry", str(R500), "-o", str(folder / "g.h5")],
        ["simulate", str(R500), "-o", str(folder / "s.h5"), "--quiet"],
        ["contact", "--N", "1e5", "--a", "6e-3", "--b", "5e-3", "--V", "30",
         "--cells", str(folder / "cells.csv")],
        ["compare", str(reference), str(reference), "-o", str(folder)],
        ["compare", str(reference), str(reference), "-o", str(folder / "new")],
        ["sweep", str(R500), *SMALL_ARGS, "--set", "wear.n=8,9", "-o", str(folder / "sw"),
         "--quiet"],
        ["plot", str(reference), "-o", str(folder)],
    ]


def test_read_only_folder(tmp_path, reference, monkeypatch, capsys):
    """Every command writing into a read-only folder: exit 4 before any work, one line with
    the path and the cause, nothing written."""
    folder = tmp_path / "ro"
    with _tmpfs(folder, "1m", read_only=True) as mounted:
        if not mounted:
            from wearsim.results import files

            def refuse(*args, **kwargs):
                raise OSError(errno.EROFS, os.strerror(errno.EROFS))

            monkeypatch.setattr(files.tempfile, "mkstemp", refuse)
            monkeypatch.setattr(Path, "mkdir", lambda *a, **k: refuse())
        for args in _read_only_commands(folder, reference):
            start = time.perf_counter()
            code = _exit_code(args)
            err = capsys.readouterr().err
            assert code == 4, (args, err)
            _one_error_line(err, "Read-only file system")
            assert str(folder) in err, err
            assert time.perf_counter() - start < 10.0, args
        assert list(folder.iterdir()) == []


# --------------------------------------------------------------------------------------
# kill -9 at random moments, then --resume (a run) or the same command (a sweep)
# --------------------------------------------------------------------------------------

def _kill_at(args, seconds: float, cwd: Path) -> None:
    proc = subprocess.Popen([sys.executable, "-m", "wearsim.cli", *args], cwd=cwd,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=_env())
    time.sleep(seconds)
    proc.send_signal(signal.SIGKILL)
    proc.wait()


@pytest.fixture(scope="module")
def run_seconds(tmp_path_factory) -> float:
    """Wall time of the small run as a command (start-up included), to draw kill times."""
    out = tmp_path_factory.mktemp("timing") / "r.h5"
    start = time.perf_counter()
    result = _wearsim(["run", str(R500), "-o", str(out), *SMALL_ARGS, "--quiet"])
    assert result.returncode == 0, result.stderr
    return time.perf_counter() - start


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_kill_9_during_a_run_then_resume(tmp_path, reference, run_seconds, seed):
    out = tmp_path / "r.h5"
    args = ["run", str(R500), "-o", str(out), *SMALL_ARGS, "--quiet"]
    _kill_at(args, random.Random(seed).uniform(0.0, run_seconds), tmp_path)
    if out.exists():  # whatever is there is a readable file of completed steps
        assert completed_steps(out) in ([1], [1, 2])
    assert _exit_code([*args, "--resume"]) == 0  # in this process: no second start-up
    _assert_identical(out, reference)
    _no_part_files(tmp_path)


def _sweep_args(folder: Path) -> list[str]:
    """A sweep of two one-step runs (wear.n = 8 and 9)."""
    sets = [a for s in ("run.steps=1", *SMALL[1:]) for a in ("--set", s)]
    return ["sweep", str(R500), *sets, "--set", "wear.n=8,9", "-o", str(folder), "--quiet"]


def _summary_without_times(folder: Path) -> list[dict[str, str]]:
    from wearsim.study.sweep import read_summary

    return [{k: v for k, v in row.items() if k != "wall_time_s"}
            for row in read_summary(folder / "summary.csv")]


@pytest.fixture(scope="module")
def reference_sweep(tmp_path_factory) -> tuple[Path, float]:
    folder = tmp_path_factory.mktemp("sweep") / "reference"
    start = time.perf_counter()
    result = _wearsim(_sweep_args(folder))
    assert result.returncode == 0, result.stderr
    return folder, time.perf_counter() - start


@pytest.mark.parametrize("seed", [1, 2])
def test_kill_9_during_a_sweep_then_the_same_command(tmp_path, reference_sweep, seed):
    ref, seconds = reference_sweep
    folder = tmp_path / "sweep"
    _kill_at(_sweep_args(folder), random.Random(seed).uniform(0.0, seconds), tmp_path)
    assert _exit_code(_sweep_args(folder)) == 0
    files = sorted(p.name for p in ref.glob("run_*.h5"))
    assert files == sorted(p.name for p in folder.glob("run_*.h5")) and len(files) == 2
    for name in files:
        _assert_identical(folder / name, ref / name)
    assert _summary_without_times(folder) == _summary_without_times(ref)
    _no_part_files(folder)


def test_stale_part_file_is_removed_by_resume(tmp_path, reference):
    out = tmp_path / "r.h5"
    shutil.copyfile(reference, out)
    stale = tmp_path / ".r.h5.abc123.part"
    stale.write_bytes(b"left by a killed writer")
    assert _exit_code(["run", str(R500), "-o", str(out), *SMALL_ARGS, "--quiet",
                       "--resume"]) == 0
    assert not stale.exists()
    _assert_identical(out, reference)


def test_ctrl_c_exits_130_and_says_how_to_continue(tmp_path):
    out = tmp_path / "r.h5"
    sets = [a for s in ("run.steps=20", *SMALL[1:]) for a in ("--set", s)]
    args = ["run", str(R500), "-o", str(out), *sets, "--quiet"]
    # Ctrl-C's default action in the child even when this process ignores SIGINT (a job
    # started in the background of a non-interactive shell does, and Python then keeps
    # ignoring it instead of raising KeyboardInterrupt)
    proc = subprocess.Popen([sys.executable, "-m", "wearsim.cli", *args],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env=_env(),
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 120
    while time.time() < deadline and not out.exists():
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    _one_error_line(err, "interrupted", "--resume", str(out))
    assert "Traceback" not in err and "Aborted" not in err
    assert len(completed_steps(out)) >= 1
    _no_part_files(tmp_path)


def test_failed_sweep_run_has_no_volume_and_says_why(tmp_path):
    """A run that fails on its physics: its summary row leaves the volumes empty (never
    0.0) and gives status and reason; the message does not promise that running the same
    command again helps."""
    from wearsim.study.sweep import read_summary

    folder = tmp_path / "sweep"
    sets = [a for s in ("run.steps=1", *SMALL[1:]) for a in ("--set", s)]
    result = _wearsim(["sweep", str(R500), *sets, "--set", "track.transition_out=50,20",
                       "-o", str(folder), "--quiet"])
    assert result.returncode == 3, result.stderr
    line = _one_error_line(result.stderr, "1 of 2 runs failed", "fails the same way again")
    assert "retries" not in line
    ok, failed = read_summary(folder / "summary.csv")
    assert ok["status"] == "complete" and float(ok["volume_outer_m3"]) > 0 and ok["reason"] == ""
    assert failed["status"] == "failed" and "contact" in failed["reason"]
    assert failed["volume_outer_m3"] == "" and failed["steps"] == "0"
    _no_part_files(folder)


def test_resume_with_other_settings_names_them(tmp_path, reference, capsys):
    out = tmp_path / "r.h5"
    shutil.copyfile(reference, out)
    before = out.read_bytes()
    args = ["run", str(R500), "-o", str(out), *SMALL_ARGS, "--set", "wear.n=9", "--resume"]
    assert _exit_code(args) == 2
    _one_error_line(capsys.readouterr().err, str(out), "wear.n: not set in the file, 9 now")
    assert out.read_bytes() == before
