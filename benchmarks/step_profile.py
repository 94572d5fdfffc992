"""Where one R500 wear step spends its time, stage by stage (cProfile, one core).

    python benchmarks/step_profile.py

One wear step of ``cases/r500.yaml`` (defaults, Jendel), after a warm-up step that compiles
or loads the kernels, profiled with the creep forces of the dynamics direct and from the
table (``contact.creep_forces``). Prints the cumulative time of each stage (the contact
tables, the model, the simulation, the wear pipeline, the profile update and the metrics
of the worn profiles) and its share of the step. Stages are named by the functions that
carry them; a stage inside another is not counted twice in the total.
"""

from __future__ import annotations

import cProfile
import pstats
from pathlib import Path

from wearsim.case.schema import load_case
from wearsim.study.runner import initial_profiles, wear_step

CASE = Path(__file__).resolve().parents[1] / "cases" / "r500.yaml"

# (label, module file, function): the stages of a wear step, in the order they run
STAGES = (
    ("contact tables (3 per step)", "case/translate.py", "geometry_table"),
    ("kernel tables (packed once per step)", "case/translate.py", "packed_contact"),
    ("model from the case", "case/translate.py", "model_from_case"),
    ("time integration (280 m)", "dynamics/model.py", "simulate"),
    ("wear pipeline (Jendel)", "wear/pipelines.py", "jendel_wear"),
    ("profile update", "profiles/profile.py", "worn_profile"),
    ("flange metrics", "profiles/profile.py", "flange_metrics"),
    ("equivalent conicity", "contact/geometry.py", "table_conicity"),
)


def stage_times(stats: pstats.Stats) -> dict[str, float]:
    """Cumulative time of each stage's function [s]."""
    out = {label: 0.0 for label, _, _ in STAGES}
    for (path, _, name), (_, _, _, cumulative, _) in stats.stats.items():
        for label, module, function in STAGES:
            if name == function and path.replace("\\", "/").endswith(module):
                out[label] += cumulative
    return out


def profile_step(creep_forces: str) -> tuple[float, dict[str, float]]:
    case = load_case(CASE, (f"contact.creep_forces={creep_forces}",))
    wear_step(case, 1, initial_profiles(case))  # compile / load the kernels and the table
    profiler = cProfile.Profile()
    profiler.enable()
    wear_step(case, 1, initial_profiles(case))
    profiler.disable()
    stats = pstats.Stats(profiler)
    return stats.total_tt, stage_times(stats)


def main() -> None:
    rows = {mode: profile_step(mode) for mode in ("direct", "table")}
    print(f"one R500 wear step ({CASE.name}, Jendel, defaults), cProfile, one core")
    print(f"{'stage':34s} {'direct s':>9s} {'share':>6s} {'table s':>9s} {'share':>6s}")
    for label, _, _ in STAGES:
        cells = []
        for mode in ("direct", "table"):
            total, stages = rows[mode]
            cells.append(f"{stages[label]:9.3f} {100 * stages[label] / total:5.0f}%")
        print(f"{label:34s} {' '.join(cells)}")
    print(f"{'whole step':34s} {rows['direct'][0]:9.3f} {'':6s} {rows['table'][0]:9.3f}")
    print("aim: one step at most 0.3 s (profiling adds some overhead to Python-level calls)")


if __name__ == "__main__":
    main()
