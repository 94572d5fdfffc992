"""Integration steps of the adaptive integrator per track section: accepted, rejected, cost.

    python benchmarks/step_control.py [--case cases/network_usfd.yaml] [--wheel FILE]

Simulates each section of the case once, as a wear step does (its contact tables of the
given profiles, one process), and prints per section the simulated time, the integration
steps accepted and rejected (``SimulationResult.time_steps``), their mean length, and the
evaluations of the right-hand side they cost: two per accepted step, one per rejected try
(Heun's first stage is reused). The counts do not depend on the machine, so two versions
of the step controller (docs/methods.md §4) compare exactly. ``--wheel`` puts a wheel
profile file on every wheel (a late step of a long run). ``--quick``: the tangent case
shortened to 20 m, only to check that the script runs.
"""

from __future__ import annotations

from pathlib import Path

from _quick import LINE, parser_with_quick

from wearsim.case.schema import load_case
from wearsim.study.runner import (
    initial_profiles,
    section_tables,
    simulate_section,
    step_contact,
    wheelset_tables,
)

CASE = Path(__file__).resolve().parents[1] / "cases" / "network_usfd.yaml"


def section_steps(case) -> list[tuple[int, float, int, int]]:
    """(section, simulated time s, accepted steps, rejected tries) of each section."""
    profiles = initial_profiles(case)
    tables = section_tables(case, profiles)
    contact = step_contact(case, tables, profiles)
    rows = []
    for k in range(len(case.track)):
        sim = simulate_section(case, wheelset_tables(tables[k]), k, kp=contact[k].kp,
                               packed=contact[k].packed)
        accepted, rejected = sim.time_steps
        rows.append((k, float(sim.time[-1]), int(accepted), int(rejected)))
    return rows


def main() -> None:
    parser = parser_with_quick(__doc__, "tangent track, 20 m")
    parser.add_argument("--case", type=Path, default=CASE)
    parser.add_argument("--wheel", default=None, help="wheel profile file for all wheels")
    args = parser.parse_args()
    sets = [] if args.wheel is None else [f"profiles.wheel={Path(args.wheel).resolve()}"]
    if args.quick:
        print(LINE)
        args.case = CASE.parent / "tangent.yaml"
        sets += ["track.length=20"]
    case = load_case(args.case, sets)
    print(f"{args.case.name}{', wheels ' + Path(args.wheel).name if args.wheel else ''}")
    print(f"{'section':>7s} {'time s':>7s} {'accepted':>9s} {'rejected':>9s} "
          f"{'mean ms':>8s} {'evaluations':>12s}")
    total = [0, 0]
    for k, duration, accepted, rejected in section_steps(case):
        total[0] += accepted
        total[1] += rejected
        print(f"{k:7d} {duration:7.2f} {accepted:9d} {rejected:9d} "
              f"{1e3 * duration / max(accepted, 1):8.3f} {2 * accepted + rejected:12d}")
    print(f"{'all':>7s} {'':7s} {total[0]:9d} {total[1]:9d} {'':8s} "
          f"{2 * total[0] + total[1]:12d}")


if __name__ == "__main__":
    main()
