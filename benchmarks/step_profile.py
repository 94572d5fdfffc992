"""Where one wear step spends its time, stage by stage (cProfile, one core).

    python benchmarks/step_profile.py
    python benchmarks/step_profile.py --case cases/network.yaml \
        --wheel tests/data/profiles/s1002_worn_network_elastic_11291km_outer.csv --modes table

One wear step of ``cases/r500.yaml`` (defaults, Jendel), after a warm-up step that compiles
or loads the kernels, profiled with the creep forces of the dynamics direct and from the
table (``contact.creep_forces``). Prints the cumulative time of each stage (the contact
tables, the model, the simulation, the wear pipeline, the profile update and the metrics
of the worn profiles) and its share of the step. Stages are named by the functions that
carry them; a stage inside another is not counted twice in the total.

The profiled step tabulates its non-Hertzian patches at the displacements the warm-up step
reached, as a run's steps do after the first (docs/methods.md §19).

``--case`` takes another case (its sections in turn, one process), ``--wheel`` a wheel
profile file for all wheels (a late step of a long run: the second command is a network
step on the wheels of its 11 291 km), ``--blas-threads`` BLAS's threads in the step (a
run uses one, :func:`wearsim.study.runner.single_threaded_blas`; 0 leaves the library's
default). ``--quick`` profiles the step without the warm-up step before it, only to check
that the script runs.
"""

from __future__ import annotations

import contextlib
import cProfile
import pstats
from pathlib import Path

from _quick import LINE, parser_with_quick

from wearsim.case.schema import load_case
from wearsim.study.runner import initial_profiles, wear_step

CASE = Path(__file__).resolve().parents[1] / "cases" / "r500.yaml"

# (label, module file, function): the stages of a wear step, in the order they run
STAGES = (
    ("contact tables (3 per step)", "case/translate.py", "geometry_table"),
    ("non-Hertzian patch tables", "case/translate.py", "kp_tables"),
    ("kernel tables (packed once per step)", "case/translate.py", "packed_contact"),
    ("model from the case", "case/translate.py", "model_from_case"),
    ("time integration", "dynamics/model.py", "simulate"),
    ("wear pipeline (Jendel)", "wear/pipelines.py", "jendel_wear"),
    ("  of which the patches' wear", "wear/pipelines.py", "kp_contact_wear"),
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


def blas_threads(count: int):
    """BLAS on ``count`` threads in the block (0: the library's default)."""
    if count <= 0:
        return contextlib.nullcontext()
    import scipy.linalg.cython_lapack  # noqa: F401  (scipy's BLAS, as the kernels call it)
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=count, user_api="blas")


def profile_step(case_path: Path, creep_forces: str, wheel: str | None = None,
                 threads: int = 1, warm_up: bool = True) -> tuple[float, dict[str, float]]:
    sets = [f"contact.creep_forces={creep_forces}", "run.workers=1"]
    if wheel is not None:
        sets.append(f"profiles.wheel={Path(wheel).resolve()}")
    case = load_case(case_path, sets)
    displaced = None
    with blas_threads(threads):
        if warm_up:  # compile / load the kernels and tables
            displaced = wear_step(case, 1, initial_profiles(case)).displaced
        profiler = cProfile.Profile()
        profiler.enable()
        # as in a run: the non-Hertzian tables at the nodes the step before reached
        wear_step(case, 1, initial_profiles(case), displaced=displaced)
        profiler.disable()
    stats = pstats.Stats(profiler)
    return stats.total_tt, stage_times(stats)


def main() -> None:
    parser = parser_with_quick(__doc__, "no warm-up step")
    parser.add_argument("--case", type=Path, default=CASE)
    parser.add_argument("--wheel", default=None, help="wheel profile file for all wheels")
    parser.add_argument("--modes", default="direct,table", help="contact.creep_forces values")
    parser.add_argument("--blas-threads", type=int, default=1)
    args = parser.parse_args()
    if args.quick:
        print(LINE)
    modes = args.modes.split(",")
    rows = {mode: profile_step(args.case, mode, args.wheel, args.blas_threads, not args.quick)
            for mode in modes}
    wheel = f", wheels {Path(args.wheel).name}" if args.wheel else ""
    print(f"one wear step ({args.case.name}, defaults{wheel}), cProfile, one core, "
          f"BLAS threads {args.blas_threads or 'default'}")
    print(f"{'stage':34s} " + " ".join(f"{m + ' s':>9s} {'share':>6s}" for m in modes))
    for label, _, _ in STAGES:
        cells = []
        for mode in modes:
            total, stages = rows[mode]
            cells.append(f"{stages[label]:9.3f} {100 * stages[label] / total:5.0f}%")
        print(f"{label:34s} {' '.join(cells)}")
    print(f"{'whole step':34s} " + " ".join(f"{rows[m][0]:9.3f} {'':6s}" for m in modes))
    print("aim (R500): one step at most 0.3 s (profiling adds some overhead to Python-level "
          "calls)")


if __name__ == "__main__":
    main()
