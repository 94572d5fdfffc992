"""wearsim.results.writer: a run's steps written in batches, what is written unchanged.

The expected values are the rules of the writer's docstring and the files written one
step at a time; no physics is checked here.
"""

from __future__ import annotations

from types import SimpleNamespace

import h5py
import numpy as np
import pytest
from reference_data import REPO_ROOT

from wearsim.case.schema import load_case
from wearsim.results import writer as writer_module
from wearsim.results.runfile import completed_steps
from wearsim.results.writer import MAX_PENDING, WRITE_SPACING, RunFileWriter, write_due
from wearsim.study.runner import run_case

TANGENT = REPO_ROOT / "cases" / "tangent.yaml"
SHORT = ["run.steps=3", "track.length=40"]


def test_a_write_is_due_after_twenty_times_its_own_time_or_a_full_batch():
    assert WRITE_SPACING == 20.0
    assert not write_due(19.0, 1.0, 1) and write_due(20.0, 1.0, 1)
    assert write_due(0.0, 0.0, 1)  # nothing written yet: at once
    assert write_due(0.0, 10.0, MAX_PENDING) and not write_due(0.0, 10.0, MAX_PENDING - 1)


@pytest.fixture
def recorded(monkeypatch):
    """The writer's file writes, recorded as the step indices of each (no file)."""
    writes: list[tuple[str, list[int]]] = []
    monkeypatch.setattr(writer_module, "create_run_file", lambda path, case, profiles,
                        parameters, steps, histories: writes.append(
                            ("create", [s.index for s, _ in steps])))
    monkeypatch.setattr(writer_module, "append_steps", lambda path, steps, case, histories:
                        writes.append(("append", [s.index for s, _ in steps])))
    return writes


def test_a_retaken_step_replaces_the_steps_held_after_it(recorded, monkeypatch):
    monkeypatch.setattr(writer_module, "WRITE_SPACING", 1e9)  # never due by time
    w = RunFileWriter("run.h5", None, False, header=({}, {}))
    for index in (1, 2, 3, 4):
        w.add(SimpleNamespace(index=index))
    w.add(SimpleNamespace(index=3))  # step 3 retaken: the held 3 and 4 go
    w.flush()
    w.flush()  # nothing held: no write
    assert recorded == [("create", [1]), ("append", [2, 3])]


def test_a_full_batch_is_written_at_once(recorded, monkeypatch):
    monkeypatch.setattr(writer_module, "WRITE_SPACING", 1e9)
    w = RunFileWriter("run.h5", None, False)  # a resumed run: its first write at once
    for index in range(1, MAX_PENDING + 3):
        w.add(SimpleNamespace(index=index))
    assert recorded == [("append", [1]), ("append", list(range(2, MAX_PENDING + 2)))]


def test_after_a_failed_write_nothing_more_is_written(monkeypatch):
    calls = []

    def fail(*args):
        calls.append(args)
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(writer_module, "append_steps", fail)
    w = RunFileWriter("run.h5", None, False)
    with pytest.raises(OSError):
        w.add(SimpleNamespace(index=5))
    w.flush()  # the run's final flush: the file stays as it was
    assert len(calls) == 1


def test_a_write_cut_short_by_an_interrupt_is_tried_again_by_the_final_flush(monkeypatch):
    calls = []

    def interrupted_once(path, steps, case, histories):
        calls.append([s.index for s, _ in steps])
        if len(calls) == 1:
            raise KeyboardInterrupt  # Ctrl-C or SIGTERM while the file was being copied

    monkeypatch.setattr(writer_module, "append_steps", interrupted_once)
    w = RunFileWriter("run.h5", None, False)
    with pytest.raises(KeyboardInterrupt):
        w.add(SimpleNamespace(index=5))
    w.flush()  # the run's final flush
    assert calls == [[5], [5]]


def _content(path):
    out = {}
    with h5py.File(path) as f:
        def take(name, obj):
            if isinstance(obj, h5py.Dataset) and obj.dtype.kind != "O":
                out[name] = obj[()]
            for key, value in obj.attrs.items():
                if key != "wall_time" and not isinstance(value, np.ndarray | h5py.Reference):
                    out[f"{name}@{key}"] = value
        f.visititems(take)
    return out


def test_held_steps_give_the_file_of_steps_written_one_by_one(tmp_path, monkeypatch):
    case = load_case(TANGENT, SHORT)
    monkeypatch.setattr(writer_module, "WRITE_SPACING", 0.0)  # every step at once
    each = run_case(case, tmp_path / "each.h5")
    monkeypatch.setattr(writer_module, "WRITE_SPACING", 1e9)  # all after the first held
    held = run_case(case, tmp_path / "held.h5")
    a, b = _content(each), _content(held)
    assert completed_steps(held) == [1, 2, 3] and len(a) > 50
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def test_ctrl_c_writes_the_steps_held(tmp_path, monkeypatch):
    """A run interrupted after its second step keeps both, though neither was due."""
    monkeypatch.setattr(writer_module, "WRITE_SPACING", 1e9)
    case = load_case(TANGENT, SHORT)

    def interrupt(step, seconds):
        if step.index == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_case(case, tmp_path / "r.h5", report=interrupt)
    assert completed_steps(tmp_path / "r.h5") == [1, 2]


def test_robust_runs_keep_the_space_of_deleted_steps_for_reuse(tmp_path):
    """A retaken step deletes the steps after it; a persistent free-space manager lets the
    next write reuse their space (HDF5's file-space strategy, FSM, persisted)."""
    robust = run_case(load_case(TANGENT, [*SHORT[1:], "run.steps=1", "run.step_length=robust"]),
                      tmp_path / "robust.h5")
    plain = run_case(load_case(TANGENT, [*SHORT[1:], "run.steps=1"]), tmp_path / "plain.h5")
    with h5py.File(robust) as f:
        strategy, persist, _ = f.id.get_create_plist().get_file_space_strategy()
        assert strategy == h5py.h5f.FSPACE_STRATEGY_FSM_AGGR and persist
    with h5py.File(plain) as f:
        assert not f.id.get_create_plist().get_file_space_strategy()[1]


def test_sigterm_stops_wearsim_run_with_the_steps_held_written(tmp_path, monkeypatch, capsys):
    """``wearsim run`` sent SIGTERM (kill's default) after its second step, which the writer
    still holds: exit status 130, both steps in the file, the command that continues it in
    the message, and SIGTERM's handler as it was before. (Python's default handler would
    end the process, here the test's, at once.)"""
    import os
    import signal

    from wearsim.cli import main

    monkeypatch.setattr(writer_module, "WRITE_SPACING", 1e9)
    add = RunFileWriter.add

    def add_then_terminate(self, step, wall_time=None):
        add(self, step, wall_time)
        if step.index == 2:
            os.kill(os.getpid(), signal.SIGTERM)

    monkeypatch.setattr(RunFileWriter, "add", add_then_terminate)
    before = signal.getsignal(signal.SIGTERM)
    out = tmp_path / "r.h5"
    args = ["run", str(TANGENT), "-o", str(out), "--quiet"]
    for setting in SHORT:
        args += ["--set", setting]
    with pytest.raises(SystemExit) as stopped:
        main(args)
    assert stopped.value.code == 130
    assert completed_steps(out) == [1, 2]
    assert "--resume" in capsys.readouterr().err
    assert signal.getsignal(signal.SIGTERM) is before
