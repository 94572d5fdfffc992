"""Convergence of the robust wear steps: the same prediction with the step measure halved,
and its sensitivity to a step measure changed by a per cent.

Run: ``python benchmarks/step_convergence.py [--case cases/r500.yaml] [--km 25,50,100]``
runs the case twice with ``run.step_length: robust``, once with ``max_depth``,
``max_change``, ``max_rise``, ``step_min`` and ``step_max`` as given (``--max-depth``,
default 0.1 mm; ``max_change`` equal, ``max_rise`` a twentieth; ``--step-min`` 1 km,
``--step-max`` 50 km) and once with all five halved, each to ``--until-km`` (or the first EN
15313 limit), and prints Sd, Sh and qR of both groups at the chosen mileages (linear in
running distance between steps), the relative change of the worn amount (32.5 mm - Sd etc.),
and the mileage to the first limit where both runs reached one. ``--perturb 0.01`` adds two
runs with ``max_depth`` (only) 1 % above and below the coarse one: where the prediction's
spread between those is as large as the halving's change, the runs do not converge in the
step but scatter with it. ``--files`` compares existing runs (coarse, fine, then the
perturbed ones) instead of running them. The outer wheels' worn volume (per wheel,
cumulative) and the count of steps whose outer wear is mostly severe (Jendel's k1, or the
USFD function's catastrophic band, above half) are printed with the measures. ``--quick``:
the runs to 1 km (one step each) in a temporary folder, compared at 1 km, only to check that
the script runs.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import h5py
import numpy as np
from _quick import LINE, parser_with_quick

ROOT = Path(__file__).resolve().parents[1]


def measures(path: Path) -> tuple[np.ndarray, dict[str, np.ndarray], float]:
    """Cumulative distance (m, with 0), each measure per group with the new value, and the
    mileage to reprofiling (NaN if none)."""
    from wearsim.profiles.profile import Profile, flange_metrics

    with h5py.File(path, "r") as f:
        steps = [f["steps"][k] for k in sorted(f["steps"]) if f["steps"][k].attrs.get("complete")]
        dist = np.r_[0.0, np.cumsum([float(g.attrs["distance"]) for g in steps])]
        out = {}
        for grp in ("outer", "inner"):
            p = f["profiles_initial"][grp]
            new = flange_metrics(Profile(kind="wheel", y=p["y"][()], z=p["z"][()]))
            for m, v0 in (("Sd", new.sd), ("Sh", new.sh), ("qR", new.qr)):
                out[f"{m}_{grp}"] = np.r_[v0, [float(g["metrics"].attrs[f"{m}_{grp}"])
                                               for g in steps]]
        rep = float(f["run_end/reprofiling_distance"][()]) if "run_end" in f else math.nan
    return dist, out, rep


def first_below(distance: np.ndarray, values: np.ndarray, limit: float) -> float:
    """Mileage (m) where ``values`` first fall below ``limit`` (linear between steps)."""
    from wearsim.study.limits import crossing_distance

    for i in range(1, len(values)):
        if values[i] < limit <= values[i - 1]:
            return crossing_distance(distance[i - 1], values[i - 1], distance[i], values[i], limit)
    return math.nan


def variants(args) -> list[tuple[str, float, float]]:
    """(label, max_depth factor, factor of the other step measures) of each run."""
    out = [("coarse", 1.0, 1.0), ("fine", 0.5, 0.5)]
    if args.perturb > 0.0:
        out += [(f"{100 * args.perturb:+g} %", 1.0 + args.perturb, 1.0),
                (f"{-100 * args.perturb:+g} %", 1.0 - args.perturb, 1.0)]
    return out


def run_all(case: Path, args, folder: Path) -> list[Path]:
    from wearsim.case.schema import load_case
    from wearsim.study.runner import run_case

    paths = []
    for k, (_, depth, other) in enumerate(variants(args)):
        sets = ["run.step_length=robust", f"run.max_depth={args.max_depth * depth}",
                f"run.max_change={args.max_depth * other}",
                f"run.max_rise={args.max_depth * other / 20}",
                f"run.step_min={args.step_min * other}", f"run.step_max={args.step_max * other}",
                "run.keep_history=none", "run.steps=2000",
                f"run.until.distance={args.until_km * 1e3}", *args.set]
        if args.step_first is not None:
            sets.append(f"run.step_first={args.step_first * other}")
        path = folder / f"convergence_{k}.h5"
        run_case(load_case(case, sets), path, force=True)
        paths.append(path)
    return paths


def severe_volume(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cumulative distance (m, with 0), the outer wheels' cumulative worn volume per wheel
    (m³) and the cumulative count of steps whose outer wear is over half in the severest
    region (Jendel's k1, or the USFD function's catastrophic band)."""
    with h5py.File(path, "r") as f:
        steps = [f["steps"][k] for k in sorted(f["steps"]) if f["steps"][k].attrs.get("complete")]
        dist = np.r_[0.0, np.cumsum([float(g.attrs["distance"]) for g in steps])]
        regions = np.array([g["wear/regions/outer"][()] for g in steps])
        names = [str(r) for r in steps[0]["wear/regions"].attrs["regions"]] if steps else []
    worst = names.index("catastrophic") if "catastrophic" in names else 0
    volume = np.r_[0.0, np.cumsum(regions.sum(axis=1))]
    severe = np.r_[0, np.cumsum(regions[:, worst] > 0.5 * regions.sum(axis=1))]
    return dist, volume, severe


def print_table(runs, labels, kms) -> None:
    """Measures, worn volume and severe steps of every run at the mileages ``kms``."""
    print("| km | measure | " + " | ".join(labels) + " |")
    print("|---|---|" + "---|" * len(labels))
    top = min(d[-1] for d, _, _, _ in runs)
    for km in (k for k in kms if k * 1e3 <= top + 1e-6):
        for key in ("Sd_outer", "qR_outer", "Sd_inner"):
            cells = [f"{float(np.interp(km * 1e3, d, m[key])) * 1e3:.3f} mm"
                     for d, m, _, _ in runs]
            print(f"| {km:g} | {key} | " + " | ".join(cells) + " |")
        cells = []
        for *_, (dv, vol, sev) in runs:
            i = int(np.searchsorted(dv, km * 1e3, side="right")) - 1
            cells.append(f"{float(np.interp(km * 1e3, dv, vol)) * 1e9:.0f} mm³ ({sev[i]})")
        print(f"| {km:g} | outer volume (severe steps) | " + " | ".join(cells) + " |")


def print_crossings(runs, labels, key, values) -> None:
    """Mileage at which each run's ``key`` falls below each of ``values`` (m), against the
    coarse run's."""
    for v in values:
        km = [first_below(d, m[key], v) for d, m, _, _ in runs]
        if not all(math.isfinite(k) for k in km):
            continue
        cells = [f"{k / 1e3:.0f} km" + ("" if i == 0 else f" ({(km[0] - k) / k * 100:+.1f} %)")
                 for i, k in enumerate(km)]
        print(f"{key} reaches {v * 1e3:g} mm: " + ", ".join(
            f"{lab} {c}" for lab, c in zip(labels, cells, strict=True)))


def main() -> None:
    parser = parser_with_quick(__doc__, "runs of one step in a temporary folder")
    parser.add_argument("--case", default=str(ROOT / "cases" / "r500.yaml"))
    parser.add_argument("--km", default="25,50,100", help="mileages of the comparison, km")
    parser.add_argument("--max-depth", type=float, default=1e-4, help="m")
    parser.add_argument("--step-min", type=float, default=1e3, help="m")
    parser.add_argument("--step-max", type=float, default=5e4, help="m")
    parser.add_argument("--until-km", type=float, default=100.0)
    parser.add_argument("--set", action="append", default=[], help="further case overrides")
    parser.add_argument("--step-first", type=float, default=None, help="m, halved in the fine "
                        "run (default: the case's, in both)")
    parser.add_argument("--perturb", type=float, default=0.0, help="relative change of "
                        "max_depth of two further runs, e.g. 0.01")
    parser.add_argument("--files", nargs="+", default=None, help="existing runs: coarse, "
                        "fine[, +perturb, -perturb]")
    parser.add_argument("--qr", default="", help="flange slopes qR (mm) whose mileage of "
                        "crossing by the outer wheels is compared, e.g. 10.0,9.5")
    parser.add_argument("--sd", default="", help="flange thicknesses (mm) whose mileage of "
                        "crossing by the outer wheels is compared, e.g. 32.3,32.2")
    args = parser.parse_args()
    if args.quick:
        print(LINE)
        # one step; an outer Sd that step crosses (new: 32.5 mm), for the crossings' line
        args.until_km, args.km, args.sd = 1.0, "1", "32.4995"
        with tempfile.TemporaryDirectory() as folder:
            compare(args, Path(folder))
    else:
        compare(args, Path())


def compare(args, folder: Path) -> None:
    """Run the variants into ``folder`` (or read ``--files``) and print the comparison."""
    paths = list(map(Path, args.files)) if args.files else run_all(Path(args.case), args, folder)
    labels = [lab for lab, _, _ in variants(args)][:len(paths)]
    runs = [(*measures(p), severe_volume(p)) for p in paths]
    for lab, p, (d, _, _, _) in zip(labels, paths, runs, strict=True):
        print(f"{lab}: {p} ({len(d) - 1} steps, {d[-1] / 1e3:.1f} km)")
    print_table(runs, labels, [float(v) for v in args.km.split(",")])
    print_crossings(runs, labels, "Sd_outer", [float(v) * 1e-3 for v in args.sd.split(",") if v])
    print_crossings(runs, labels, "qR_outer", [float(v) * 1e-3 for v in args.qr.split(",") if v])
    reprofiling = [r for _, _, r, _ in runs]
    if all(math.isfinite(r) for r in reprofiling):
        print("mileage to the first limit: " + ", ".join(
            f"{lab} {r / 1e3:.1f} km" for lab, r in zip(labels, reprofiling, strict=True)))


if __name__ == "__main__":
    main()
