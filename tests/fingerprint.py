"""Fingerprints of a run's numbers, compared within a tolerance: the regression guards.

A fingerprint of an array is its shape, its largest magnitude (``scale``) and, for each of
up to :data:`BLOCKS` equal parts of the flattened array, the number of NaN (they mark
contact points not in contact) and the mean and RMS of the other values; integer and
boolean arrays keep the sum of each part. Two fingerprints agree when shapes, NaN counts
and integer sums are equal and every mean, RMS and scale is within :data:`RTOL` of the
array's scale.

Why a tolerance and not a digest of the bits: wearsim is deterministic on one machine, but
numpy picks its SIMD kernels by processor (exp, log, sin with AVX-512 or AVX2), and the
same code on a processor with other features gives numbers some 1e-8 of their scale
apart (a 3-step R500 run with numpy's AVX-512 kernels disabled: at most 6e-8 in a creepage
history, 2e-10 in a wear depth). Bit-for-bit digests of earlier versions failed on such a
machine. RTOL = 1e-6 is 15 times that and still far below any change of the physics (a
coefficient changed by 0.01 % moves the numbers by 1e-4). Bit-for-bit determinism on one
machine is tested apart: the same run with kernels compiled and loaded from the cache
(tests/dynamics/test_dynamics_regression.py), and a resumed run against an uninterrupted
one (tests/study/test_run.py, tests/cli/test_faults.py).
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import h5py
import numpy as np

BLOCKS = 8
RTOL = 1e-6
SKIP_ATTRS = frozenset({"wall_time", "software", "environment", "source", "created"})


def holds_reference(dtype: np.dtype) -> bool:
    """Whether an HDF5 type (as h5py maps it) contains object or region references."""
    if h5py.check_ref_dtype(dtype) is not None:
        return True
    vlen = h5py.check_vlen_dtype(dtype)  # a dtype, or str/bytes for variable-length strings
    if vlen is not None:
        return isinstance(vlen, np.dtype) and holds_reference(vlen)
    if dtype.names:
        return any(holds_reference(dtype.fields[name][0]) for name in dtype.names)
    return dtype.subdtype is not None and holds_reference(dtype.subdtype[0])


def _is_text(value: object) -> bool:
    """A string attribute, or an array of strings (e.g. the names of the wear-map regions)."""
    array = np.asarray(value)
    return array.dtype.kind in "SU" or (
        array.dtype.kind == "O" and all(isinstance(v, bytes | str) for v in array.flat))


def file_numbers(path: str | Path) -> Iterator[tuple[str, np.ndarray]]:
    """Every dataset (``name``) and numeric attribute (``name@key``) of an HDF5 file, in
    h5py's order; strings, object references and :data:`SKIP_ATTRS` left out."""
    found: list[tuple[str, np.ndarray]] = []

    def visit(name: str, obj: h5py.Group | h5py.Dataset) -> None:
        if isinstance(obj, h5py.Dataset) and not _is_text(obj[()]):
            found.append((name, np.asarray(obj[()])))
        for key in sorted(obj.attrs):
            if key in SKIP_ATTRS or holds_reference(obj.attrs.get_id(key).dtype):
                continue
            value = obj.attrs[key]
            if not (isinstance(value, bytes | str) or _is_text(value)):
                found.append((f"{name}@{key}", np.asarray(value)))

    with h5py.File(path, "r") as f:
        f.visititems(visit)
    yield from found


def fingerprint(value: object) -> dict:
    """The fingerprint of one array or scalar (module docstring), JSON-ready."""
    a = np.asarray(value)
    flat = a.ravel()
    parts = np.array_split(flat, min(BLOCKS, flat.size)) if flat.size else []
    if a.dtype.kind in "biu":
        return {"shape": list(a.shape), "sums": [int(p.astype(np.int64).sum()) for p in parts]}
    if a.dtype.kind != "f":
        raise ValueError(f"{a.dtype} values have no fingerprint")
    finite = flat[np.isfinite(flat)]
    out = {"shape": list(a.shape), "scale": float(np.max(np.abs(finite))) if finite.size else 0.0,
           "nan": [], "mean": [], "rms": []}
    for p in parts:
        ok = p[np.isfinite(p)]
        out["nan"].append(int(p.size - ok.size))
        out["mean"].append(float(ok.mean()) if ok.size else 0.0)
        out["rms"].append(float(np.sqrt(np.mean(ok * ok))) if ok.size else 0.0)
    return out


def fingerprints(items: Iterator[tuple[str, object]]) -> dict[str, dict]:
    """Fingerprint of each named array."""
    return {name: fingerprint(value) for name, value in items}


def rounded(value: object, digits: int = 10) -> object:
    """``value`` (a fingerprint, or a dict of them) with every float to ``digits``
    significant digits, for the stored files (10 digits: far finer than :data:`RTOL`)."""
    if isinstance(value, float):
        return float(f"{value:.{digits}g}")
    if isinstance(value, list):
        return [rounded(v, digits) for v in value]
    if isinstance(value, dict):
        return {k: rounded(v, digits) for k, v in value.items()}
    return value


def write_json_gz(path: Path, record: dict) -> None:
    """``record`` as compact JSON, gzip-compressed (a file's fingerprints are some 200 kB
    of text)."""
    import gzip
    import json

    path.write_bytes(gzip.compress(json.dumps(record, separators=(",", ":")).encode(),
                                   mtime=0))


def read_json_gz(path: Path) -> dict:
    """The record that :func:`write_json_gz` wrote."""
    import gzip
    import json

    return json.loads(gzip.decompress(path.read_bytes()))


def differences(stored: dict[str, dict], current: dict[str, dict], rtol: float = RTOL,
                limit: int = 5) -> list[str]:
    """What differs between two sets of fingerprints beyond ``rtol`` (at most ``limit``
    lines, the names missing or added first, then the others by name)."""
    out = [f"{name}: missing" for name in stored if name not in current]
    out += [f"{name}: not recorded" for name in current if name not in stored]
    for name in sorted(stored.keys() & current.keys()):
        a, b = stored[name], current[name]
        if a["shape"] != b["shape"] or a.keys() != b.keys():
            out.append(f"{name}: shape {b['shape']} (recorded {a['shape']})")
        elif "sums" in a:
            if a["sums"] != b["sums"]:
                out.append(f"{name}: sums {b['sums']} (recorded {a['sums']})")
        elif a["nan"] != b["nan"]:
            out.append(f"{name}: NaN counts {b['nan']} (recorded {a['nan']})")
        else:
            tol = rtol * max(a["scale"], b["scale"])
            worst = max(abs(x - y) for key in ("mean", "rms")
                        for x, y in zip(a[key], b[key], strict=True)) if a["mean"] else 0.0
            worst = max(worst, abs(a["scale"] - b["scale"]))
            if worst > tol:
                out.append(f"{name}: differs by {worst:.3g}, {worst / max(a['scale'], 1e-300):.2g}"
                           f" of its scale {a['scale']:.4g} (tolerance {rtol:g})")
    return out[:limit]


# The runs behind tests/data/run_fingerprints.json: (output below the folder, command
# arguments). Paths of cases are relative to the repository root, where the commands run.
REGRESSION_RUNS: dict[str, list[str]] = {
    "r500_3": ["run", "cases/r500.yaml", "--set", "run.steps=3", "-o", "{folder}/r500_3.h5",
               "--quiet"],
    "compare_r1000_2": ["compare", "jendel", "persson", "cases/r1000.yaml", "--set",
                        "run.steps=2", "-o", "{folder}/compare_r1000_2", "--quiet"],
}
REGRESSION_FILES = ("r500_3.h5", "compare_r1000_2/jendel.h5", "compare_r1000_2/persson.h5")

_RUNNER = """
import sys
from wearsim.cli import main
main(sys.argv[1:])
"""


def run_regression_cases(folder: Path, repo_root: Path) -> dict[str, dict[str, dict]]:
    """Run the commands of :data:`REGRESSION_RUNS` into ``folder``; the fingerprints of
    each file's numbers.

    Each command runs in a fresh Python process whose numba kernels are compiled anew (an
    empty ``NUMBA_CACHE_DIR`` of its own), i.e. as on the first run of a new installation.
    """
    import os
    import subprocess

    folder = Path(folder).resolve()
    for name, args in REGRESSION_RUNS.items():
        env = dict(os.environ, NUMBA_CACHE_DIR=str(folder / f"numba_cache_{name}"))
        command = [sys.executable, "-c", _RUNNER, *(a.format(folder=folder) for a in args)]
        result = subprocess.run(command, cwd=repo_root, env=env, capture_output=True, text=True)
        if result.returncode != 0:
            raise RuntimeError(f"{name} failed ({result.returncode}):\n{result.stderr}")
    return {name: fingerprints(file_numbers(folder / name)) for name in REGRESSION_FILES}
