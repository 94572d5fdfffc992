"""The wear map's contact pressure (``wear.pressure``) on tangent, R1000 and R500.

    python benchmarks/wear_pressure.py
    python benchmarks/wear_pressure.py --quick   # one hardness: only checks that it runs

One simulation per track; every wear setting reads the same time histories (Jendel, the
default pipeline, one 280 m pass). Printed: the worn volume per outer and inner wheel
(mean per wheel of the group, mm³) with Hertz's pressure and with the traction bound's,
the share of each wear-map region k1..k4 in Archard's volume, the ratio R500 / R1000, and
the outer volume against the hardness H from 2.4 to 3.3 GPa.
"""

from __future__ import annotations

from pathlib import Path

from _quick import quick_run

from wearsim.case.schema import load_case
from wearsim.case.translate import model_from_case
from wearsim.conventions import GROUPS
from wearsim.dynamics.model import simulate
from wearsim.study.runner import initial_profiles, wear_of, wheel_profiles
from wearsim.wear.laws import WEAR_REGIONS

CASES = Path(__file__).resolve().parents[1] / "cases"
TRACKS = ("tangent", "r1000", "r500")
PRESSURES = ("hertz", "traction_bound")
HARDNESS = (2.4e9, 2.6e9, 2.8e9, 3.0e9, 3.3e9)


def _shares(region_volume) -> str:
    total = float(sum(region_volume))
    return " ".join(f"{100 * float(v) / total:5.1f}" if total > 0 else "    -"
                    for v in region_volume)


def main() -> None:
    quick = quick_run(__doc__, "one hardness")
    sims = {}
    for name in TRACKS:
        case = load_case(CASES / f"{name}.yaml")
        model, _, duration = model_from_case(case)
        sims[name] = simulate(model, duration, case.simulation.time_step,
                              case.simulation.output_step)
        profiles = wheel_profiles(initial_profiles(case))
        sims[name] = (sims[name], profiles)

    def wear(name, pressure, hardness=None):
        over = [f"wear.pressure={pressure}"]
        if hardness is not None:
            over.append(f"wear.hardness={hardness:g}")
        sim, profiles = sims[name]
        return wear_of(load_case(CASES / f"{name}.yaml", over), sim, profiles)

    print("worn volume per wheel, one pass (mm³), and the share of each region of "
          "Archard's volume (%)")
    head = " ".join(f"{k:>5s}" for k in WEAR_REGIONS)
    print(f"{'track':8s} {'pressure':15s} {'outer':>9s} {'inner':>9s}  outer {head}  "
          f"inner {head}")
    outer = {}
    for name in TRACKS:
        for pressure in PRESSURES:
            res = wear(name, pressure)
            outer[name, pressure] = res.group_volume["outer"]
            shares = "  ".join(f"{g:5s} {_shares(res.group_region_volume[g])}" for g in GROUPS)
            print(f"{name:8s} {pressure:15s} {res.group_volume['outer'] * 1e9:9.4f} "
                  f"{res.group_volume['inner'] * 1e9:9.4f}  {shares}")
    for pressure in PRESSURES:
        print(f"R500 / R1000 (outer), {pressure}: "
              f"{outer['r500', pressure] / outer['r1000', pressure]:.3f}")

    print("\nouter volume per wheel (mm³) against H")
    for pressure in PRESSURES:
        print(f"{pressure}:")
        print(f"  {'H GPa':>6s} " + " ".join(f"{n:>9s}" for n in TRACKS) + "  R500/R1000"
              + "  k1 share R1000 %")
        for hardness in HARDNESS[:1] if quick else HARDNESS:
            res = {n: wear(n, pressure, hardness) for n in TRACKS}
            v = {n: r.group_volume["outer"] for n, r in res.items()}
            k1 = res["r1000"].group_region_volume["outer"]
            print(f"  {hardness / 1e9:6.1f} " + " ".join(f"{v[n] * 1e9:9.4f}" for n in TRACKS)
                  + f"  {v['r500'] / v['r1000']:10.3f}  {100 * k1[0] / k1.sum():16.1f}")


if __name__ == "__main__":
    main()
