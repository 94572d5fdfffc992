"""Speed-up of a parallel sweep over the same runs one after another.

Run: ``python benchmarks/sweep.py [--steps 1] [--workers 2]``. Sweeps the shipped R500
case over ``wear.m=8,12`` x ``contact.friction=0.3,0.5`` (4 runs of ``--steps`` wear
steps of 280 m) once with one worker (in this process) and once with ``--workers``
local processes (``--repeat`` times each, alternating, keeping the fastest: the
machine may be shared), and prints both wall times, the speed-up and the ideal
speed-up (the number of workers, at most the number of runs). ``--quick``: once each, two
runs (``wear.m=8`` only), only to check that the script runs.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from _quick import LINE, parser_with_quick

from wearsim.study.sweep import plan_sweep, run_sweep

CASE = Path(__file__).resolve().parents[1] / "cases" / "r500.yaml"


def timed(sweep, directory: Path, workers: int) -> float:
    directory.mkdir()
    t0 = time.perf_counter()
    outcomes = run_sweep(sweep, directory, workers=workers)
    seconds = time.perf_counter() - t0
    failed = [o for o in outcomes if o.status == "failed"]
    if failed:
        raise SystemExit(f"runs failed: {failed}")
    return seconds


def main() -> None:
    parser = parser_with_quick(__doc__, "once each, two runs")
    parser.add_argument("--steps", type=int, default=1, help="wear steps per run")
    parser.add_argument("--workers", type=int, default=2, help="parallel workers")
    parser.add_argument("--repeat", type=int, default=2,
                        help="measurements of each, alternating; the fastest is kept")
    args = parser.parse_args()
    if args.quick:
        print(LINE)
        args.repeat = 1
    sweep = plan_sweep(CASE, ("wear.m=8" if args.quick else "wear.m=8,12",
                              "contact.friction=0.3,0.5", f"run.steps={args.steps}"))
    serial = parallel = float("inf")
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):
            serial = min(serial, timed(sweep, Path(tmp) / f"serial_{k}", 1))
            parallel = min(parallel, timed(sweep, Path(tmp) / f"parallel_{k}", args.workers))
    n = len(sweep.runs)
    ideal = min(args.workers, n)
    print(f"{n} runs x {args.steps} step(s) of the R500 case")
    print(f"one after another: {serial:6.2f} s  ({serial / n:.2f} s per run)")
    print(f"{args.workers} workers:         {parallel:6.2f} s")
    print(f"speed-up: {serial / parallel:.2f} (ideal {ideal}; efficiency "
          f"{serial / parallel / ideal:.0%})")


if __name__ == "__main__":
    main()
