"""Wall time of wear prediction: one wear step per pipeline, the sections of a step in
parallel, and the 28 km R500 prediction.

    python benchmarks/wear.py                 # everything
    python benchmarks/wear.py --no-prediction # one step per pipeline and the parallel steps
    python benchmarks/wear.py --history all   # the prediction with every step's histories
    python benchmarks/wear.py --table         # the steps, then creep forces direct / table
    python benchmarks/wear.py --quick         # only checks that it runs: once each, one step

One wear step = contact tables of the wheel groups, the 280 m R500 simulation (6.72 s of
simulated time), the pipeline's wear calculation, the profile update and the equivalent
conicity of the worn wheels. The parallel steps are one step of ``cases/two_sections.yaml``
(R500 and R1000, 280 m each) and two of ``cases/network.yaml`` (seven sections, tangent to
R300; from new profiles and from the network's after 11 320 km, test data), each with its
sections one after the other and in two processes; the numbers must be bit-identical.
The 28 km prediction is 100 R500 steps (Jendel, m = n = 50) written step by step to an
HDF5 file, as ``wearsim run`` does, by default with ``run.keep_history:
last`` (``--history all`` keeps every step's histories, as before that option existed).

Each timing prints the wall time and the CPU time of this process: on a machine shared with
other work the CPU time is the steadier figure (the wall time includes waiting for a core).
Aims: one step at most 0.3 s on one core; the prediction at most 30 s (at least 1 km of
track with wear per CPU-second); a step's sections at least 1.7 times faster on two
cores.

``--quick`` times everything once, leaves out the network's steps and makes the prediction
one step, only to check that the script runs (its figures mean nothing).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numba as nb
import numpy as np
from _quick import LINE, parser_with_quick

from wearsim.case.schema import load_case
from wearsim.study.runner import initial_profiles, run_case, section_pool, wear_step

CASES = Path(__file__).resolve().parents[1] / "cases"


def timed(function, repeats: int = 3) -> tuple[float, float, object]:
    """Best wall time and best CPU time of ``repeats`` calls (s), and the last result."""
    wall = cpu = float("inf")
    result = None
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        result = function()
        wall = min(wall, time.perf_counter() - w0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu, result


def one_step(model: str, creep_forces: str | None = None,
             repeats: int = 3) -> tuple[float, float]:
    """One R500 wear step with the case's defaults (or the given ``contact.creep_forces``)."""
    sets = [f"wear.model={model}"]
    if creep_forces is not None:
        sets.append(f"contact.creep_forces={creep_forces}")
    case = load_case(CASES / "r500.yaml", sets)
    wear_step(case, 1, initial_profiles(case))  # compile / load the caches
    wall, cpu, _ = timed(lambda: wear_step(case, 1, initial_profiles(case)), repeats)
    return wall, cpu


def _timed_call(function, *args):
    start = time.process_time()
    result = function(*args)
    return result, time.process_time() - start


class _TimingPool:
    """Wraps the section pool: notes the CPU time each worker spent on each job.

    Jobs come in phases (the sections, then the tables of the worn profiles), each
    submitted together and then collected; ``critical()`` is the sum over the phases of
    the time ``workers`` idle cores take for the phase's jobs, handed out in the order of
    submission to the core that is free first (as the pool does).
    """

    def __init__(self, pool, workers: int = 2):
        self.pool, self.workers, self.phases, self.collecting = pool, workers, [], True

    def submit(self, function, *args):
        if self.collecting:
            self.phases.append([])
            self.collecting = False
        future = self.pool.submit(_timed_call, function, *args)
        outer, phase = self, self.phases[-1]
        slot = len(phase)
        phase.append(0.0)

        class Result:
            def result(self):
                value, cpu = future.result()
                outer.collecting = True
                phase[slot] = cpu
                return value

        return Result()

    def critical(self) -> float:
        total = 0.0
        for phase in self.phases:
            free = [0.0] * self.workers
            for cpu in phase:
                core = free.index(min(free))
                free[core] += cpu
            total += max(free)
        return total


WORN = Path(__file__).resolve().parents[1] / "tests" / "data" / "profiles"


def worn_profiles() -> dict:
    """The network's wheel profiles after 11 320 km (test data, tests/data/README.md)."""
    from wearsim.profiles.files import read_profile

    return {g: read_profile(WORN / f"s1002_worn_network_hertz_11320km_{g}.csv", "wheel")
            for g in ("outer", "inner")}


def sections_step(case_file: str, worn: bool = False,
                  rounds: int = 3) -> tuple[float, float, float, float, bool]:
    """One step of a case's sections one after the other and in two processes, from new
    profiles or (``worn``) the network's after 11 320 km.

    Returns the best wall times (serial, parallel), the best CPU times of the serial step
    and of the parallel step's critical path (this process's CPU time plus, for each
    phase of jobs, the longest worker's), and whether the numbers are bit-identical.
    """
    case = load_case(CASES / case_file, ["run.workers=2"])
    profiles = worn_profiles() if worn else initial_profiles(case)
    serial = wear_step(case, 1, profiles)
    best = {"serial": float("inf"), "parallel": float("inf"), "serial_cpu": float("inf"),
            "path_cpu": float("inf")}
    with section_pool(case) as pool:
        parallel = wear_step(case, 1, profiles, pool=pool)  # the workers load the kernels
        for _ in range(rounds):  # alternately, so that both see the same load
            timing = _TimingPool(pool)
            wall, cpu, _ = timed(lambda t=timing: wear_step(case, 1, profiles, pool=t), 1)
            best["parallel"] = min(best["parallel"], wall)
            best["path_cpu"] = min(best["path_cpu"], cpu + timing.critical())
            wall, cpu, _ = timed(lambda: wear_step(case, 1, profiles), 1)
            best["serial"], best["serial_cpu"] = (min(best["serial"], wall),
                                                  min(best["serial_cpu"], cpu))
    same = serial.volume == parallel.volume and all(
        np.array_equal(serial.depth[k], parallel.depth[k]) for k in serial.depth)
    return best["serial"], best["parallel"], best["serial_cpu"], best["path_cpu"], same


def prediction(steps: int, history: str) -> tuple[float, float, float]:
    case = load_case(CASES / "r500.yaml", [f"run.steps={steps}", "wear.model=jendel",
                                           "wear.m=50", "wear.n=50",
                                           f"run.keep_history={history}"])
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "r500.h5"
        w0, c0 = time.perf_counter(), time.process_time()
        run_case(case, path)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        size = path.stat().st_size / 1e6
    return wall, cpu, size


def main() -> None:
    parser = parser_with_quick(__doc__, "once each, no network steps, a one-step prediction")
    parser.add_argument("--no-prediction", action="store_true",
                        help="one step per pipeline and the parallel steps, no prediction")
    parser.add_argument("--history", default="last", help="run.keep_history of the prediction")
    parser.add_argument("--table", action="store_true",
                        help="the steps, then creep forces direct / table")
    args = parser.parse_args()
    if args.quick:
        print(f"{LINE} (the network's steps "
              "left out)")
    repeats = 1 if args.quick else 3
    nb.set_num_threads(1)
    print("R500, 280 m per wear step, 150 km/h, coach (one core)")
    for model in ("jendel", "persson"):
        wall, cpu = one_step(model, repeats=repeats)
        print(f"  one wear step, {model:8s}: wall {wall:6.3f} s, CPU {cpu:6.3f} s (aim 0.3 s)")
    if args.table:  # A/B, alternated: creep forces in the dynamics from the table
        for creep_forces in ("table", "direct", "table", "direct"):
            wall, cpu = one_step("jendel", creep_forces, repeats)
            print(f"  one wear step, jendel, creep forces {creep_forces:6s}: wall {wall:6.3f} s, "
                  f"CPU {cpu:6.3f} s")
        return
    rows = (("two_sections.yaml", False, "two sections (R500 + R1000)"),
            ("network.yaml", False, "network (7 sections)"),
            ("network.yaml", True, "network, profiles after 11 320 km"))
    for case_file, worn, label in rows[:1] if args.quick else rows:
        serial, parallel, serial_cpu, path_cpu, same = sections_step(case_file, worn, repeats)
        print(f"  {label}, one step: wall one process {serial:.3f} s, two {parallel:.3f} s, "
              f"speed-up {serial / parallel:.2f} (aim 1.7); CPU one process {serial_cpu:.3f} s, "
              f"critical path with two {path_cpu:.3f} s, speed-up on idle cores "
              f"{serial_cpu / path_cpu:.2f}; {'bit-identical' if same else 'NUMBERS DIFFER'}")
    if args.no_prediction:
        return
    steps = 1 if args.quick else 100
    km = steps * 280.0 / 1e3
    wall, cpu, size = prediction(steps, args.history)
    print(f"  {km:g} km prediction ({steps} Jendel steps, m = n = 50, keep_history "
          f"{args.history}): wall {wall:.1f} s, CPU {cpu:.1f} s (aim 30 s), {km / cpu:.2f} km "
          f"per CPU-second, result file {size:.1f} MB")


if __name__ == "__main__":
    main()
