"""Time to add steps to a growing run file, written one by one or in the writer's batches.

    python benchmarks/run_file.py [--steps 1600] [--every 400] [--step-seconds 4.4]

One wear step of ``cases/tangent.yaml`` (40 m, no time histories; a step of any case stores
the same profiles, depths and measures) is computed once and written under new indices
into a run file with a persistent free-space manager (as a robust run's), in memory, until
it holds ``--steps`` steps. Every ``--every`` steps the file is saved and adding one step
to it is timed (``append_step``: the copy of the file, the step, the rename; best of 3).
Prints the file size and the seconds per added step at each size, and, from a straight
line through them, the time that writing a run of ``--steps`` steps costs when each step is
written as it completes, and when the steps are written as
:class:`wearsim.results.writer.RunFileWriter` does (``WRITE_SPACING``, ``MAX_PENDING``),
for steps that take ``--step-seconds`` to compute (4.4 s: a late step of the Jendel
network on one core). ``--quick``: 6 steps, only to check that the script runs.
"""

from __future__ import annotations

import dataclasses
import tempfile
import time
from pathlib import Path

import numpy as np
from _quick import LINE, parser_with_quick

from wearsim.case.schema import load_case
from wearsim.results.files import hdf5_output
from wearsim.results.runfile import append_step, create_run_file, write_step
from wearsim.results.writer import MAX_PENDING, WRITE_SPACING
from wearsim.study.runner import initial_profiles, run_parameters, wear_step

CASE = Path(__file__).resolve().parents[1] / "cases" / "tangent.yaml"


def add_seconds(path: Path, step, case) -> float:
    """Best of 3: adding ``step`` to the file ``path`` (replacing the step it adds)."""
    best = np.inf
    for _ in range(3):
        start = time.perf_counter()
        append_step(path, step, case)
        best = min(best, time.perf_counter() - start)
    return best


def measure(steps: int, every: int, folder: Path) -> list[tuple[int, float, float]]:
    """(steps, file MB, seconds to add one step) at every ``every`` steps."""
    case = load_case(CASE, ["track.length=40", "run.step_length=robust",
                            "run.keep_history=none"])
    profiles = initial_profiles(case)
    step = wear_step(case, 1, profiles)
    path = folder / "run.h5"
    create_run_file(path, case, profiles, run_parameters(case), [(step, None)])
    rows = []
    for first in range(2, steps + 1, every):
        last = min(first + every - 1, steps)
        with hdf5_output(path, base=path) as f:  # the file's next steps, one copy
            for index in range(first, last + 1):
                write_step(f, dataclasses.replace(step, index=index), case)
        probe = dataclasses.replace(step, index=last + 1)
        seconds = add_seconds(path, probe, case)
        rows.append((last, path.stat().st_size / 1e6, seconds))
    return rows


def write_costs(rows, steps: int, step_seconds: float) -> tuple[float, float, int]:
    """Seconds that writing costs a run of ``steps`` steps: each step at once, and batched
    (the writer's rule, with its writes timed by the line through ``rows``); the number of
    batched writes."""
    n = np.array([r[0] for r in rows], float)
    a, b = np.polyfit(n, [r[2] for r in rows], 1) if len(rows) > 1 else (0.0, rows[0][2])

    def cost(count):
        return max(a * count + b, 0.0)

    each = sum(cost(k) for k in range(1, steps + 1))
    batched, writes, since, last, pending = 0.0, 0, 0.0, 0.0, 0
    for k in range(1, steps + 1):
        since += step_seconds
        pending += 1
        if k == 1 or pending >= MAX_PENDING or since >= WRITE_SPACING * last:
            last = cost(k)
            batched += last
            writes += 1
            since, pending = 0.0, 0
    return each, batched, writes


def main() -> None:
    parser = parser_with_quick(__doc__, "6 steps")
    parser.add_argument("--steps", type=int, default=1600)
    parser.add_argument("--every", type=int, default=400)
    parser.add_argument("--step-seconds", type=float, default=4.4)
    args = parser.parse_args()
    if args.quick:
        print(LINE)
        args.steps, args.every = 6, 3
    with tempfile.TemporaryDirectory() as folder:
        rows = measure(args.steps, args.every, Path(folder))
    print(f"{'steps':>6s} {'file MB':>8s} {'s per add':>10s} {'MB/s':>7s}")
    for count, size, seconds in rows:
        print(f"{count:6d} {size:8.1f} {seconds:10.3f} {size / seconds:7.0f}")
    each, batched, writes = write_costs(rows, args.steps, args.step_seconds)
    compute = args.steps * args.step_seconds
    print(f"a run of {args.steps} steps of {args.step_seconds} s ({compute / 60:.0f} min of "
          f"steps): writing each step at once {each / 60:.1f} min "
          f"({100 * each / compute:.0f} % of the steps' time), in the writer's batches "
          f"{batched / 60:.1f} min ({100 * batched / compute:.1f} %, {writes} writes); "
          f"ratio {each / max(batched, 1e-9):.1f}")


if __name__ == "__main__":
    main()
