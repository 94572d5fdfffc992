"""Parameter analysis of the wear pipelines (like the original study's), on R500 and R1000.

    python benchmarks/wear_parameters.py
    python benchmarks/wear_parameters.py --quick   # R500, one value each: only checks it runs

One simulation per curve; every pipeline setting reads the same time histories, so the
tables show the effect of the wear-model parameters alone. Printed per setting: the worn
volume per outer wheel (mean of wheelsets 1 and 4, one 280 m pass, mm³), its change from
the first row, and the flange and tread peaks of the outer group's depth (µm).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from _quick import quick_run

from wearsim.case.schema import load_case
from wearsim.case.translate import model_from_case
from wearsim.dynamics.model import simulate
from wearsim.study.runner import initial_profiles, wear_of, wheel_profiles

CASES = Path(__file__).resolve().parents[1] / "cases"
FLANGE = 0.026

STUDIES = {
    "jendel": [
        ("m x n", ["wear.m={}", "wear.n={}"], (16, 24, 40, 50)),
        ("dy [mm]", ["wear.dy={}"], (0.025e-3, 0.05e-3, 0.1e-3, 0.2e-3)),
        ("L_sample [m]", ["wear.L_sample={}"], (2 * np.pi * 0.46, 0.628, 0.314)),
    ],
    "persson": [
        ("m x n", ["wear.m={}", "wear.n={}"], (16, 24, 40, 50)),
        ("Nintx", ["wear.Nintx={}"], (90, 180, 360, 1433)),
        ("Ninty", ["wear.Ninty={}"], (101, 401, 1205, 4002)),
    ],
}


def _overrides(template: list[str], value) -> list[str]:
    return [t.format(value) if "{}" in t else t for t in template]


def main() -> None:
    quick = quick_run(__doc__, "R500 and one value per parameter")
    for name in ("r500",) if quick else ("r500", "r1000"):
        case = load_case(CASES / f"{name}.yaml")
        model, _, duration = model_from_case(case)
        sim = simulate(model, duration, case.simulation.time_step, case.simulation.output_step)
        profiles = wheel_profiles(initial_profiles(case))
        for pipeline, studies in STUDIES.items():
            for label, template, values in studies:
                print(f"\n{name}, {pipeline}: {label}")
                print(f"  {'value':>10s} {'volume mm3':>11s} {'change':>8s} {'flange um':>10s} "
                      f"{'tread um':>9s}")
                first = None
                for value in values[:1] if quick else values:
                    over = _overrides(template, value)
                    c = load_case(CASES / f"{name}.yaml", [f"wear.model={pipeline}", *over])
                    res = wear_of(c, sim, profiles)
                    v = res.group_volume["outer"]
                    d = res.groups["outer"]
                    first = first or v
                    shown = value * 1e3 if label == "dy [mm]" else value
                    print(f"  {shown:10.4g} {v * 1e9:11.2f} {100 * (v / first - 1):+7.2f}% "
                          f"{d[res.y >= FLANGE].max() * 1e6:10.3f} "
                          f"{d[res.y < FLANGE].max() * 1e6:9.3f}")


if __name__ == "__main__":
    main()
