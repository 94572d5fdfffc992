"""Wall time, peak memory and result size of the long-distance network prediction.

Run: ``python benchmarks/long_distance.py [--output network.h5] [--set run.until.distance=5e7]``.
Runs ``cases/network.yaml`` (the illustrative commuter line, robust wear steps, both
directions, no time histories) in this process on one core, to 200 000 km or to the
first EN 15313 reprofiling limit, and prints: the wall time, the peak resident memory
(``resource.getrusage``), the size of the result file, the number of steps, the
running distance reached, why the run stopped and the interpolated mileage to
reprofiling, the step distances, the smoothness figures (largest step-to-step
rise of Sd and qR, largest ratio of consecutive step distances where neither a limit
nor the maximum step applies, and the pairs of steps more than 2x apart by what set the
later one), and the steps that a wheelset took past the nodes of their non-Hertzian tables
(simulated again on whole tables). Aim: under 10 minutes for 200 000 km.

``--case cases/network_usfd.yaml`` runs the same network with the USFD wear function.
``--figures FILE`` prints the figures that do not need the run (all but the time and the
memory) from an existing result file, e.g. one continued with ``wearsim run --resume``.
``--quick``: one step (``run.until.distance`` 1 km) into a temporary folder (the file name of
``--output``), only to check that the script runs.
"""

from __future__ import annotations

import resource
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

from _quick import LINE, parser_with_quick

CASE = Path(__file__).resolve().parents[1] / "cases" / "network.yaml"


def smoothness(path: Path) -> dict[str, float]:
    """Largest rise of Sd and qR (m) between steps and largest free step-distance ratio."""
    import h5py
    import numpy as np

    with h5py.File(path, "r") as f:
        steps = [f["steps"][k] for k in sorted(f["steps"]) if f["steps"][k].attrs.get("complete")]
        dist = np.array([float(g.attrs["distance"]) for g in steps])
        why = [str(g.attrs.get("limited_by", "")) for g in steps]
        dropped = sum(int(g.attrs.get("dropped", 0)) for g in steps)
        retabulated = sum(int(g.attrs.get("contact_retabulated", 0)) for g in steps)
        out: dict[str, float] = {}
        for m in ("Sd", "qR"):
            rise = 0.0
            for grp in ("outer", "inner"):
                v = np.array([float(g["metrics"].attrs[f"{m}_{grp}"]) for g in steps])
                if len(v) > 1:
                    rise = max(rise, float(np.max(np.diff(v))))
            out[f"{m}_rise"] = rise
    free = [dist[i + 1] / dist[i] for i in range(len(dist) - 1)
            if why[i + 1] not in ("step_max", "until", "step_min")]
    ratios = [max(r, 1.0 / r) for r in free]
    out["ratio"] = max(ratios) if ratios else 1.0
    out["distances"] = dist
    out["retaken"], out["dropped"] = why.count("retaken"), dropped
    out["retabulated"] = retabulated
    out["over_2"] = Counter(why[i + 1] for i in range(len(dist) - 1)
                            if max(dist[i + 1] / dist[i], dist[i] / dist[i + 1]) > 2.0 + 1e-9)
    return out


def print_figures(path: Path) -> None:
    """The run's end, step distances and smoothness figures from its result file."""
    from wearsim.results.runfile import read_run_end

    end = read_run_end(path)
    s = smoothness(path)
    if end is None:  # interrupted, or still running
        print(f"{len(s['distances'])} steps, {s['distances'].sum() / 1e3:.1f} km, not ended")
    else:
        mileage = (f"{end['reprofiling_distance'] / 1e3:.1f} km ({end['limit']})"
                   if end["limit"] else "none reached")
        print(f"{len(s['distances'])} steps, {end['distance'] / 1e3:.1f} km, stopped by "
              f"{end['stopped_by']}; mileage to reprofiling {mileage}")
    print("step distances (km): " + " ".join(f"{d / 1e3:.2f}" for d in s["distances"]))
    print(f"largest rise per step: Sd {s['Sd_rise'] * 1e3:.4f} mm, qR {s['qR_rise'] * 1e3:.4f} mm;"
          f" largest ratio of free consecutive steps {s['ratio']:.2f}")
    causes = ", ".join(f"{why} {n}" for why, n in s["over_2"].most_common())
    print(f"consecutive steps more than 2x apart: {sum(s['over_2'].values())} of "
          f"{max(len(s['distances']) - 1, 0)} pairs (what set the later step: {causes or '-'})")
    print(f"retaken steps: {s['retaken']}, steps run and dropped to retake them: "
          f"{s['dropped']}")
    print(f"steps simulated again on whole non-Hertzian tables (a wheelset past the nodes "
          f"tabulated): {s['retabulated']}")


def main() -> None:
    parser = parser_with_quick(__doc__, "one step into a temporary folder")
    parser.add_argument("--case", type=Path, default=CASE, help="the network case")
    parser.add_argument("--output", default="network.h5", help="result file (replaced)")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        help="case override, as wearsim run --set")
    parser.add_argument("--figures", metavar="FILE", type=Path,
                        help="print the figures of an existing run's result file (no run)")
    args = parser.parse_args()
    if args.figures is not None:
        print_figures(args.figures)
    elif args.quick:
        print(LINE)
        with tempfile.TemporaryDirectory() as folder:
            measure(args.case, Path(folder) / Path(args.output).name,
                    ["run.until.distance=1000", *args.overrides])
    else:
        measure(args.case, Path(args.output), args.overrides)


def measure(case_path: Path, path: Path, overrides: list[str]) -> None:
    """Run the case ``case_path`` with ``overrides`` into ``path`` and print the figures."""
    from wearsim.case.schema import load_case
    from wearsim.study.runner import run_case

    # one core: the sections one after another in this process (the numbers are the same
    # with run.workers > 1, the wall time is not)
    case = load_case(case_path, ["run.workers=1", *overrides])

    def report(step, seconds: float) -> None:
        m = step.metrics["outer"]
        print(f"step {step.index}: {step.distance / 1e3:.2f} km ({step.limited_by}), outer "
              f"Sd {m.sd * 1e3:.2f} Sh {m.sh * 1e3:.2f} qR {m.qr * 1e3:.2f} mm [{seconds:.1f} s]",
              flush=True)

    t0 = time.perf_counter()
    run_case(case, path, force=True, report=report)
    wall = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # kB on Linux
    print(f"wall time {wall:.0f} s ({wall / 60:.1f} min; aim < 10 min for 200 000 km)")
    print(f"peak memory {peak:.0f} MB; result file {path.stat().st_size / 1e6:.1f} MB")
    print_figures(path)


if __name__ == "__main__":
    sys.exit(main())
