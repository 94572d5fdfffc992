"""wearsim's public functions (imported lazily by ``import wearsim``; use them from there).

Plain functions on cases and run files: :func:`load_case`, :func:`run`, :func:`open_run`,
:func:`compare`, :func:`compare_runs`, :func:`sweep`, :func:`export_profile`,
:func:`plot_run`. The command line calls these same functions. Units are SI unless a name
says otherwise (``_mm``, ``_km``).
"""

from __future__ import annotations

import json
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from wearsim.case.schema import Case
from wearsim.errors import InputError

__all__ = ["compare", "compare_runs", "export_profile", "load_case", "open_run", "plot_run",
           "run", "sweep"]

#: Profile file formats of :func:`export_profile` and their (wheel) file extensions.
EXPORT_FORMATS = {"csv": ".csv", "miniprof": ".whl", "simpack": ".prw"}


def load_case(path: str | Path,
              overrides: Sequence[str] | Mapping[str, Any] | None = None) -> Case:
    """Read and check a case file (YAML), with overrides as ``--set`` gives them.

    Parameters
    ----------
    path : str or Path
        The case file; ``extends:`` chains are followed.
    overrides : sequence of str or mapping, optional
        Field overrides: ``["wear.m=24", "track.radius=1000"]`` (values read as YAML, as
        on the command line) or ``{"wear.m": 24, "track.radius": 1000.0}``. Units are the
        case file's: SI, except ``simulation.speed`` [km/h].

    Returns
    -------
    Case
        The validated case; its fields (``case.wear.m``, ``case.track[0].radius``, ...)
        hold the values used, with the units of docs/case.md.

    Raises
    ------
    InputError
        A bad file or value, with the file (or ``--set``), the field and what was expected.
    """
    from wearsim.case.schema import load_case as _load

    return _load(path, _override_strings(overrides))


def _override_strings(overrides: Sequence[str] | Mapping[str, Any] | None) -> list[str]:
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        return [f"{key}={_as_text(value)}" for key, value in overrides.items()]
    if isinstance(overrides, str):
        return [overrides]
    return list(overrides)


def _as_text(value: Any) -> str:
    # the schema reads the text as it reads a --set value (YAML; JSON is YAML)
    return value if isinstance(value, str) else json.dumps(value)


def _as_case(case: Case | str | Path) -> Case:
    return case if isinstance(case, Case) else load_case(case)


def run(case: Case | str | Path, path: str | Path | None = None, *, resume: bool = False,
        force: bool = False, progress: bool = False):
    """Run the wear prediction of a case: ``run.steps`` wear steps.

    Each step builds the contact tables of the current profiles, simulates the track,
    computes the wear with ``wear.model`` and updates the profiles (docs/methods.md §1).

    Parameters
    ----------
    case : Case, str or Path
        A case from :func:`load_case`, or a case file.
    path : str or Path, optional
        Result file (HDF5); each completed step is added to it at once. ``None`` keeps the
        results in memory (for small studies; :meth:`RunFile.save` writes them later).
    resume : bool
        Continue an interrupted run in ``path`` (same case and settings).
    force : bool
        Replace an existing file at ``path``.
    progress : bool
        Show progress on standard error: live bars in a terminal, one line per step
        otherwise.

    Returns
    -------
    RunFile
        The results: ``metrics()``, ``depth(step)``, ``profiles(step)``, ``history(...)``;
        tables name their units (``distance_km``, ``Sd_outer_mm``, ``volume_outer_mm3``),
        profiles are in m.
    """
    from wearsim.results.reader import RunFile

    case = _as_case(case)
    if path is None:
        if resume:
            raise InputError("resume needs the result file", field="path",
                             expected="the path of an interrupted run")
        return RunFile(_run_in_memory(case, progress))
    from wearsim.study.progress import RunProgress, step_line
    from wearsim.study.runner import run_case

    path = Path(path)
    first, done = _resume_point(path) if resume and path.exists() else (1, ())
    with RunProgress(case, first=first, done_distance=sum(done), done_steps=done,
                     quiet=not progress) as bar:
        run_case(case, path, resume=resume, force=force, progress=bar.simulation,
                 report=lambda step, s: bar.step(step, s, step_line(case, step, s)))
    return RunFile(path)


def _resume_point(path: Path) -> tuple[int, tuple[float, ...]]:
    """The step a resumed run starts with and the distances (m) of the steps before it."""
    from wearsim.results.runfile import run_wear_totals

    totals = run_wear_totals(path)
    return totals.steps + 1, totals.distances


def _run_in_memory(case: Case, progress: bool):
    from wearsim.results.reader import memory_run_file
    from wearsim.results.runfile import write_run_end_into, write_run_header, write_step
    from wearsim.study.progress import RunProgress, step_line
    from wearsim.study.runner import initial_profiles, iter_steps, run_parameters

    profiles = initial_profiles(case)
    f = memory_run_file()
    write_run_header(f, case, profiles, run_parameters(case))
    end: dict = {}
    with RunProgress(case, quiet=not progress) as bar:
        for step, seconds in iter_steps(case, profiles, progress=bar.simulation, end=end):
            write_step(f, step, case, histories=case.run.keep_history != "none",
                       wall_time=seconds)
            bar.step(step, seconds, step_line(case, step, seconds))
    write_run_end_into(f, end["stopped_by"], end["distance"], end["limits"], end["crossing"])
    return f


def open_run(path: str | Path):
    """Open a run file written by ``wearsim run`` or :func:`run`.

    Parameters
    ----------
    path : str or Path
        The HDF5 result file.

    Returns
    -------
    RunFile
        Per-step metrics (``metrics()``, a pandas DataFrame: ``distance_km``,
        ``Sh_outer_mm``, ..., ``volume_outer_mm3``), depth distributions (``depth(step)``,
        mm), profiles (``profiles(step)``, ``profile(group, distance=...)``, m) and the
        time histories of a wheel (``history(wheel, step)``, SI, e.g. ``N_p1_N``).
    """
    from wearsim.results.reader import RunFile

    return RunFile(path)


def _with_model(case: Case, model: str) -> Case:
    from wearsim.case.schema import apply_overrides, validate_case

    document = apply_overrides(case.document, [f"wear.model={model}"])
    return validate_case(document, case.source)


def compare(case: Case | str | Path, folder: str | Path,
            models: tuple[str, str] = ("jendel", "persson"), *, force: bool = False,
            report: bool = True, progress: bool = False):
    """Two wear models on the same dynamics: one simulation per step that both read.

    The profiles evolve with the first model's wear; the second is evaluated on the same
    histories at every step, so that their differences are those of the wear models alone.

    Parameters
    ----------
    case : Case, str or Path
        The case (its ``wear.model`` is replaced by each of ``models``).
    folder : str or Path
        Where ``<model>.h5`` of each model (and, with ``report``, ``compare.json``,
        ``compare.txt`` and ``compare_depth.png``) are written.
    models : pair of str
        Two different models among ``jendel`` and ``persson``.
    force : bool
        Replace existing run files in ``folder``.
    report : bool
        Write the report files and the figure.
    progress : bool
        One line per completed step on standard error (step and its wall time, s).

    Returns
    -------
    Comparison
        Worn volume per group and wheel [m³, summed over the steps] of each model
        (``volume``), the relative difference (second - first) / first, the RMS difference
        of the depths [m] and the wear peaks; ``summary()`` is the JSON report.
    """
    from wearsim.study.compare import compare_pipelines, write_report

    if len(models) != 2 or models[0] == models[1]:
        raise InputError(f"models {models!r}", field="models",
                         expected="two different models: ('jendel', 'persson')")
    base = _as_case(case)
    cases = tuple(_with_model(base, m) for m in models)
    def step_done(index: int, seconds: float) -> None:
        print(f"step {index}/{base.run.steps} [{seconds:.1f} s]", file=sys.stderr, flush=True)

    comparison, _ = compare_pipelines(cases, folder, force=force,
                                      report=step_done if progress else None)
    if report:
        write_report(comparison, folder)
    return comparison


def compare_runs(path_a: str | Path, path_b: str | Path, *, allow_different: bool = False):
    """Compare two run files (the second's depths taken onto the first's grid).

    Parameters
    ----------
    path_a, path_b : str or Path
        Run files with complete steps.
    allow_different : bool
        Compare runs of different running distances (step counts or step lengths), whose
        volumes do not compare; refused (:class:`InputError`) otherwise. Settings outside
        ``wear.*`` that differ are listed in ``Comparison.differences`` either way.

    Returns
    -------
    Comparison
        As :func:`compare` returns it; volumes in m³, depths in m.
    """
    from wearsim.study.compare import compare_files

    return compare_files(path_a, path_b, allow_different=allow_different)


def sweep(case_file: str | Path, sets: Sequence[str] | Mapping[str, Sequence[Any]],
          folder: str | Path, *, workers: int = 1, scheduler: str | None = None):
    """A grid of wear runs (the product of the value lists), each into its own file.

    Parameters
    ----------
    case_file : str or Path
        The case file.
    sets : sequence of str or mapping
        The swept fields: ``["wear.m=16,24", "contact.friction=0.3,0.5"]`` (as ``--set``
        on the command line) or ``{"wear.m": [16, 24], "contact.friction": [0.3, 0.5]}``.
    folder : str or Path
        Folder of the run files, ``sweep.json`` and ``summary.csv``; an interrupted sweep
        in it is continued (finished runs are kept).
    workers : int
        Processes running at once.
    scheduler : str, optional
        A dask.distributed scheduler address, or ``"local"`` (extra ``cluster``).

    Returns
    -------
    pandas.DataFrame
        ``summary.csv``: one row per run with the swept values, the worn volume per group
        [m³, mean per wheel, summed over the steps], the wear peaks [m], the wall time [s]
        and the file.

    Raises
    ------
    PhysicsError
        When runs failed (the others are kept; the same call continues the sweep).
    """
    import pandas as pd

    from wearsim.errors import PhysicsError
    from wearsim.study.sweep import plan_sweep, run_sweep, summary_columns, write_summary

    if isinstance(sets, Mapping):
        sets = [f"{key}=" + ",".join(_as_text(v) for v in values)
                for key, values in sets.items()]
    plan = plan_sweep(case_file, list(sets))
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    outcomes = run_sweep(plan, out, workers=workers, scheduler=scheduler)
    _, rows = write_summary(plan, out)
    failed = [o for o in outcomes if o.error]
    if failed:
        raise PhysicsError(f"{len(failed)} of {len(plan.runs)} runs failed: "
                           + "; ".join(str(o.error) for o in failed))
    return pd.DataFrame(rows, columns=summary_columns(plan))


def export_profile(run_file: str | Path, path: str | Path, *, step: int | None = None,
                   distance: float | None = None, group: str = "outer",
                   format: str | None = None, force: bool = False) -> Path:
    """Write the worn wheel profile of a run at a step, or at a running distance.

    Parameters
    ----------
    run_file : str or Path
        A run file.
    path : str or Path
        The profile file to write. Its extension must be the format's: ``.csv`` (wearsim
        CSV), ``.whl`` (MiniProf) or ``.prw`` (SIMPACK); all are millimetres and
        :func:`wearsim.read_profile` reads them back.
    step : int, optional
        Wear step (0 for the initial profile); default the last.
    distance : float, optional
        Running distance [m] instead of ``step``: the profile interpolated linearly in
        distance between the two steps around it.
    group : {"outer", "inner"}
        Wheel group: outer (wheelsets 1 and 4) or inner (wheelsets 2 and 3).
    format : {"csv", "miniprof", "simpack"}, optional
        Default: from the extension of ``path``.
    force : bool
        Replace an existing file.

    Returns
    -------
    Path
        The file written.
    """
    from wearsim.profiles.files import write_profile
    from wearsim.results.files import check_output
    from wearsim.results.reader import RunFile

    path = Path(path)
    if format is None:
        format = next((k for k, ext in EXPORT_FORMATS.items() if path.suffix.lower() == ext),
                      None)
        if format is None:
            raise InputError(f"unknown profile file type '{path.suffix}'", file=str(path),
                             expected="a name ending in .csv, .whl (MiniProf) or .prw (SIMPACK)")
    if format not in EXPORT_FORMATS:
        raise InputError(f"format {format!r}", field="format",
                         expected="one of " + ", ".join(EXPORT_FORMATS))
    if path.suffix.lower() != EXPORT_FORMATS[format]:
        raise InputError(f"'{path.suffix}' is not the extension of a {format} wheel profile",
                         file=str(path), expected=f"a name ending in {EXPORT_FORMATS[format]}")
    profile = RunFile(run_file).profile(group, step=step, distance=distance)
    check_output(path, force)
    return write_profile(profile, path)


def plot_run(run_file: str | Path, folder: str | Path | None = None, *, wheel: str = "111l",
             step: int | None = None, at_km: Sequence[float] | None = None,
             force: bool = False) -> list[Path]:
    """PNG figures of a run file (what ``wearsim plot`` draws).

    Parameters
    ----------
    run_file : str or Path
        A run file.
    folder : str or Path, optional
        Folder of the PNG files (created); default beside the run file.
    wheel : str
        Wheel of the contact-position and normal-force figure, e.g. ``111l``.
    step : int, optional
        Wear step of that figure; default the last.
    at_km : sequence of float, optional
        Mileages (km) of the profile overlay; default five, evenly spread.
    force : bool
        Replace existing figures (otherwise an existing PNG is refused before any figure
        is drawn).

    Returns
    -------
    list of Path
        Profiles and worn depth [mm], depth per step, depth per wheel, contact position
        and normal force against time (when the run kept its histories), Sh, Sd, qR and
        conicity against distance [km], the same with the reprofiling limits, profile
        overlays at chosen mileages, and the step distances.
    """
    from wearsim.results.files import check_output
    from wearsim.study.longplots import long_distance_jobs
    from wearsim.study.plots import draw, figure_jobs

    jobs = [*figure_jobs(run_file, folder, wheel=wheel, step=step),
            *long_distance_jobs(run_file, folder, at_km)]
    if folder is not None:
        Path(folder).mkdir(parents=True, exist_ok=True)
    for path, _ in jobs:
        check_output(path, force, suffixes=(".png",), inputs=(run_file,))
    return draw(jobs)
