"""The time histories of fixed simulations: the same bits from compiled and cached kernels,
and the numbers of before within 1e-6 of their scale.

This is a regression guard for refactoring the equations of motion, not a check of the
physics: ``tests/data/dynamics_fingerprints.json`` holds fingerprints of wearsim's own
output (tests/fingerprint.py: block means and RMS of every history, within 1e-6 of its
scale, a tolerance that the numbers of another processor keep). The physics behind these
numbers is checked independently in ``tests/dynamics/test_dynamics.py`` (the lateral track
forces of a steady curve balance the vehicle's unbalanced centrifugal force M a_unb;
Klingel's kinematic wavelength of a conical wheelset; a steady state solved directly with
every acceleration set to zero; the linearised creepages of docs/methods.md §4).

A deliberate change of the numerics must regenerate the file and say why in its commit:

    python tests/dynamics/test_dynamics_regression.py --write

The runs are made in child processes with an empty cache directory of their own: once
compiling the kernels (``compiled``, as on the first run of an installation), once loading
what that compiled (``cached``). Both must give the same bits (SHA-256 of every number):
a fast-math kernel once made them differ in the last bits, so the same case did not always
give the same numbers on one machine.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from wearsim.case.schema import load_case
from wearsim.case.translate import model_from_case, step_control
from wearsim.dynamics.model import SimulationResult, simulate

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))  # the tests' helpers, also when run as a script
from fingerprint import differences, fingerprints, rounded  # noqa: E402

FINGERPRINTS = ROOT / "tests" / "data" / "dynamics_fingerprints.json"

# name: (case file, --set overrides, duration in s or None for the whole track)
# fixed Heun steps and direct creep forces (the defaults before the adaptive steps and the
# creep table), the adaptive steps alone, and today's defaults
HEUN, DIRECT = "simulation.integrator=heun", "contact.creep_forces=direct"
RUNS = {
    "r500": ("r500.yaml", (HEUN, DIRECT), None),
    "slide_10": ("slide_10.yaml", (HEUN, DIRECT), None),
    "r500_fastrip": ("r500.yaml", ("contact.method=fastrip", HEUN, DIRECT), 3.6),
    "r500_erri_low": ("r500.yaml", ("track.irregularities.model=erri_low", HEUN, DIRECT), 3.6),
    "r500_adaptive": ("r500.yaml", (DIRECT,), None),
    "r500_defaults": ("r500.yaml", (), None),
}

NOTE = ("Fingerprints (tests/fingerprint.py) of every field of the SimulationResult of "
        "`simulate(model, duration, case time_step, case output_step, "
        "control=step_control(case))` with the model of `model_from_case(load_case("
        "cases/<file>, overrides))`, the kernels compiled in the run's process (empty "
        "NUMBA_CACHE_DIR). duration null: the track's length / speed (280 m). Regenerate: "
        "python tests/dynamics/test_dynamics_regression.py --write")


def result_digest(result: SimulationResult) -> str:
    """SHA-256 of all the arrays and scalars of a simulation result, in a fixed order."""
    sha = hashlib.sha256()
    for f in dataclasses.fields(result):
        value = getattr(result, f.name)
        sha.update(f.name.encode())
        if isinstance(value, np.ndarray):
            a = np.ascontiguousarray(value)
            sha.update(f"{a.dtype.str}{a.shape}".encode())
            sha.update(a.tobytes())
        else:  # speed, time_step, total_mass: by value, whatever their Python type
            sha.update(np.float64(value).tobytes())
    return sha.hexdigest()


def run_numbers(name: str) -> dict:
    """The digest and the fingerprints of run ``name``'s simulation result."""
    file, overrides, duration = RUNS[name]
    case = load_case(ROOT / "cases" / file, overrides)
    model, _, length_time = model_from_case(case)
    sim = case.simulation
    result = simulate(model, length_time if duration is None else duration, sim.time_step,
                      sim.output_step, control=step_control(case))
    prints = fingerprints((f.name, getattr(result, f.name)) for f in dataclasses.fields(result))
    return {"digest": result_digest(result), "fingerprints": rounded(prints)}


def numbers_in_child_processes(cache_dir: str) -> dict[str, dict[str, dict]]:
    """:func:`run_numbers` of all RUNS, compiled in one child process, then loaded from its
    cache in another."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    code = ("import json, sys; sys.path[:0] = sys.argv[1:]; "
            "from test_dynamics_regression import RUNS, run_numbers; "
            "print(json.dumps({k: run_numbers(k) for k in RUNS}))")
    out = {}
    for mode in ("compiled", "cached"):
        proc = subprocess.run([sys.executable, "-c", code, str(Path(__file__).parent),
                               str(ROOT / "tests")], env=env, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr[-3000:]
        out[mode] = json.loads(proc.stdout.splitlines()[-1])
    return out


@pytest.fixture(scope="module")
def numbers(tmp_path_factory):
    return numbers_in_child_processes(str(tmp_path_factory.mktemp("numba_cache")))


@pytest.mark.parametrize("name", sorted(RUNS))
def test_histories_match_the_recorded_numbers(numbers, name):
    stored = json.loads(FINGERPRINTS.read_text())["fingerprints"][name]
    found = differences(stored, numbers["compiled"][name]["fingerprints"])
    assert not found, ("numbers changed; if that is meant, run python "
                       "tests/dynamics/test_dynamics_regression.py --write: " + "; ".join(found))


def test_compiled_and_cached_kernels_give_the_same_numbers(numbers):
    """Determinism across numba's cache: the first run of an installation (kernels compiled
    in the process) and every later one (kernels loaded from the cache) agree bit for bit."""
    assert ({k: v["digest"] for k, v in numbers["compiled"].items()}
            == {k: v["digest"] for k, v in numbers["cached"].items()})


def test_digest_sees_one_bit():
    """The digest is sensitive to the last bit of any history value."""
    case = load_case(ROOT / "cases" / "r500.yaml")
    model, _, _ = model_from_case(case)
    result = simulate(model, 0.02, case.simulation.time_step, case.simulation.output_step)
    before = result_digest(result)
    result.Q[-1, 0, 0] = np.nextafter(result.Q[-1, 0, 0], np.inf)
    assert result_digest(result) != before


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        sys.exit("usage: python tests/dynamics/test_dynamics_regression.py --write")
    import tempfile

    with tempfile.TemporaryDirectory() as cache:
        found = numbers_in_child_processes(cache)
    data = {"note": NOTE, "runs": {k: {"case": f, "set": list(o), "duration_s": d}
                                   for k, (f, o, d) in RUNS.items()},
            "fingerprints": {k: v["fingerprints"] for k, v in found["compiled"].items()}}
    FINGERPRINTS.write_text(json.dumps(data, separators=(",", ":")) + "\n")
    print(f"{FINGERPRINTS}: {len(data['fingerprints'])} runs")
