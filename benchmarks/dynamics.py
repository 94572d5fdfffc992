"""Wall time of the 280 m R 500 m case (6.72 s of simulated time at 150 km/h).

Runs ``cases/r500.yaml`` (coach, S1002/UIC60 1:30, cant 150 mm, friction 0.5, eight
wheels with two-point contact) through the same path as ``wearsim simulate``, after a
short warm-up run that compiles the kernels, and prints the wall time and the ratio
simulated time / wall time for the case's settings and two others.
Single-threaded (numba without parallel loops).

    python benchmarks/dynamics.py
    python benchmarks/dynamics.py --quick   # one run of each, only to check that it runs
"""

from __future__ import annotations

import time
from pathlib import Path

from _quick import quick_run

from wearsim.case.schema import load_case
from wearsim.case.translate import model_from_case
from wearsim.dynamics.model import simulate

CASE = Path(__file__).resolve().parents[1] / "cases" / "r500.yaml"


def run(overrides: tuple[str, ...], repeat: int = 3) -> tuple[float, float, float]:
    case = load_case(CASE, overrides)
    model, _, duration = model_from_case(case)
    sim = case.simulation
    simulate(model, 0.05, sim.time_step, sim.output_step)  # compile / warm up
    best = min(_timed(model, duration, sim.time_step, sim.output_step) for _ in range(repeat))
    return duration, best, sim.time_step


def _timed(model, duration, h, out) -> float:
    start = time.perf_counter()
    simulate(model, duration, h, out)
    return time.perf_counter() - start


def main() -> None:
    quick = quick_run(__doc__, "one run of each")
    repeat = 1 if quick else 3
    print(f"case {CASE.name}: 280 m, R 500 m, 150 km/h (best of {repeat}, one core)")
    print(f"{'settings':48s} {'simulated s':>11s} {'wall s':>8s} {'ratio':>7s}")
    walls = {}
    for label, overrides in (
        ("case defaults (dt 0.5 ms, creep force table)", ()),
        ("dt 1 ms (new profiles)", ("simulation.time_step=0.001",)),
        ("FASTSIM 16x16, creep forces direct", ("contact.m=16", "contact.n=16",
                                                "contact.creep_forces=direct")),
        ("creep forces direct, FASTSIM 12x12", ("contact.creep_forces=direct",)),
        ("case defaults again (A/B)", ()),
        ("Kik-Piotrowski contact (contact.normal kp)", ("contact.normal=kp",)),
        ("elastic strips (contact.normal elastic_strips)", ("contact.normal=elastic_strips",)),
    ):
        duration, wall, _ = run(overrides, repeat)
        walls[label] = wall
        print(f"{label:48s} {duration:11.2f} {wall:8.3f} {duration / wall:7.1f}")
    hertz = min(walls["case defaults (dt 0.5 ms, creep force table)"],
                walls["case defaults again (A/B)"])
    for label, normal in (("Kik-Piotrowski contact (contact.normal kp)", "kp"),
                          ("elastic strips (contact.normal elastic_strips)", "elastic_strips")):
        print(f"{normal} / Hertz dynamics wall time: {walls[label] / hertz:.2f} (aim: at most "
              f"2); its table of the case (601 positions, both wheels, made once per worn "
              f"profile): {patch_table_time(normal, repeat):.2f} s")


def patch_table_time(normal: str, repeat: int = 3) -> float:
    """Wall time of the non-Hertzian table of the case's new wheels (compiled)."""
    from wearsim.case.translate import geometry_table, kp_tables, load_profile

    case = load_case(CASE, (f"contact.normal={normal}",))
    table = geometry_table(case)
    wheel = load_profile(case, "wheel")
    kp_tables(case, (table,), (wheel,))
    return min(kp_tables(case, (table,), (wheel,))[0].build_time for _ in range(repeat))


if __name__ == "__main__":
    main()
