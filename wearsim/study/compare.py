"""Two wear models side by side (``wearsim compare``).

:func:`compare_pipelines` runs a case's wear steps with **one** dynamics simulation per
step, which both pipelines read (so that their differences are wear-model differences
alone, docs/methods.md §1). The profiles evolve with the first model's wear; the second model's
wear is evaluated on the same histories at every step, and each model's steps go to its own
run file. :func:`compare_files` compares any two run files: worn volume per wheel group and
per wheel (summed over the steps), their relative difference, the RMS difference of the
depth distributions and the position and height of the tread and flange wear peaks.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wearsim.conventions import (
    GROUPS,
    WHEEL_IDS,
)
from wearsim.errors import InputError
from wearsim.results.files import make_folder
from wearsim.results.runfile import run_wear_totals
from wearsim.wear.postprocess import Peak, wear_peaks


@dataclass(frozen=True)
class Comparison:
    """The figures of a comparison of two run files (``names`` = the two labels)."""

    names: tuple[str, str]
    files: tuple[str, str]
    steps: int
    distance: float                                   # m, summed over the steps
    volume: dict[str, dict[str, float]]               # group or wheel -> name -> m³
    relative_difference: dict[str, float]             # group or wheel -> (b - a) / a
    rms_difference: dict[str, float]                  # group -> RMS of depth difference, m
    peaks: dict[str, dict[str, dict[str, Peak]]]      # group -> name -> tread|flange -> peak
    y: np.ndarray = dataclasses.field(repr=False)
    depth: dict[str, dict[str, np.ndarray]] = dataclasses.field(repr=False)  # name -> group
    differences: tuple[str, ...] = ()                 # settings in which the runs differ
    steps_by_file: tuple[int, int] = (0, 0)
    distance_by_file: tuple[float, float] = (0.0, 0.0)

    def summary(self) -> dict:
        """The JSON report (SI units)."""
        a, b = self.names
        out: dict = {"models": list(self.names), "files": list(self.files),
                     "steps": self.steps, "distance_m": self.distance,
                     "steps_by_file": list(self.steps_by_file),
                     "distance_m_by_file": list(self.distance_by_file),
                     "differences": list(self.differences)}
        for g in GROUPS:
            out[f"volume_{g}"] = {a: self.volume[g][a], b: self.volume[g][b]}
            out[f"relative_difference_{g}"] = self.relative_difference[g]
            out[f"rms_depth_difference_{g}"] = self.rms_difference[g]
            out[f"peaks_{g}"] = {n: {k: dataclasses.asdict(p) for k, p in self.peaks[g][n].items()}
                                 for n in self.names}
        out["wheels"] = {w: {a: self.volume[w][a], b: self.volume[w][b],
                             "relative_difference": self.relative_difference[w]}
                         for w in WHEEL_IDS}
        return out

    def table(self) -> str:
        """A short text table (mm³, µm, mm)."""
        a, b = self.names
        lines = [f"{'':10s} {a + ' mm3':>14s} {b + ' mm3':>14s} {'difference':>11s} "
                 f"{'RMS um':>8s}"]
        for g in GROUPS:
            lines.append(f"{g:10s} {self.volume[g][a] * 1e9:14.2f} {self.volume[g][b] * 1e9:14.2f}"
                         f" {100 * self.relative_difference[g]:+10.2f}% "
                         f"{self.rms_difference[g] * 1e6:8.3f}")
        for w in WHEEL_IDS:
            lines.append(f"  {w:8s} {self.volume[w][a] * 1e9:14.2f} {self.volume[w][b] * 1e9:14.2f}"
                         f" {100 * self.relative_difference[w]:+10.2f}%")
        lines.append("peaks (position mm, depth um):")
        for g in GROUPS:
            for n in self.names:
                t, f = self.peaks[g][n]["tread"], self.peaks[g][n]["flange"]
                lines.append(f"  {g:6s} {n:10s} tread {t.y * 1e3:7.2f} {t.depth * 1e6:9.3f}"
                             f"   flange {f.y * 1e3:7.2f} {f.depth * 1e6:9.3f}")
        return "\n".join(lines)


def _relative(a: float, b: float) -> float:
    return (b - a) / a if a != 0 else (0.0 if b == 0 else math.inf)


#: Settings whose difference is what a comparison of two runs is about (the wear model
#: and its parameters) or that do not change the results (the run's file name).
_COMPARED_PREFIXES = ("wear.", "run.output", "run.steps")


def setting_differences(a: dict, b: dict) -> list[str]:
    """``track.radius: 500 / 1000``: the settings outside ``wear.*`` in which two runs'
    parameters differ (the runs are then of different cases)."""
    keys = sorted(k for k in set(a) | set(b)
                  if not k.startswith(_COMPARED_PREFIXES) and a.get(k) != b.get(k))
    return [f"{k}: {a.get(k, 'not set')} / {b.get(k, 'not set')}" for k in keys]


def compare_files(path_a: str | Path, path_b: str | Path,
                  names: tuple[str, str] | None = None, *,
                  allow_different: bool = False) -> Comparison:
    """Compare two run files; the depths of the second are taken onto the first's grid.

    Runs of different running distances (step counts or step lengths) give volumes that
    cannot be compared and are refused unless ``allow_different``; runs of different
    cases (settings outside ``wear.*``) are compared, with the differences listed in
    ``Comparison.differences``.
    """
    a, b = run_wear_totals(path_a), run_wear_totals(path_b)
    for path, totals in ((path_a, a), (path_b, b)):
        if not totals.steps:
            raise InputError("no completed wear steps", file=str(path),
                             expected="a result file of wearsim run with completed steps")
    differences = setting_differences(a.parameters, b.parameters)
    if a.steps != b.steps or not math.isclose(a.distance, b.distance, rel_tol=1e-9):
        text = (f"{a.steps} step(s) over {a.distance:g} m in {path_a}, {b.steps} step(s) over "
                f"{b.distance:g} m in {path_b}")
        if not allow_different:
            raise InputError(f"the runs cover different distances ({text})", file=str(path_b),
                             expected="two runs of the same steps and distance, or "
                             "--allow-different to compare them all the same")
        differences.insert(0, f"distance: {text}")
    if names is None:
        names = (a.model, b.model) if a.model != b.model else (Path(path_a).stem,
                                                                Path(path_b).stem)
    na, nb = names
    y = a.y
    depth = {na: {g: a.depth[g] for g in GROUPS},
             nb: {g: np.interp(y, b.y, b.depth[g], left=0.0, right=0.0) for g in GROUPS}}
    volume = {k: {na: a.volume[k], nb: b.volume[k]} for k in a.volume}
    relative = {k: _relative(v[na], v[nb]) for k, v in volume.items()}
    rms = {g: float(np.sqrt(np.mean((depth[nb][g] - depth[na][g]) ** 2))) for g in GROUPS}
    peaks = {g: {n: wear_peaks(y, depth[n][g]) for n in names} for g in GROUPS}
    return Comparison(names=names, files=(str(path_a), str(path_b)), steps=a.steps,
                      distance=a.distance, volume=volume, relative_difference=relative,
                      rms_difference=rms, peaks=peaks, y=y, depth=depth,
                      differences=tuple(differences), steps_by_file=(a.steps, b.steps),
                      distance_by_file=(a.distance, b.distance))


def compare_pipelines(cases: tuple, folder: str | Path, *, force: bool = False,
                      report: Callable[[int, float], None] | None = None
                      ) -> tuple[Comparison, tuple[Path, Path]]:
    """Run both models of ``cases`` (the same case with two ``wear.model``) on shared dynamics.

    Writes ``<folder>/<model>.h5`` for each; returns the comparison and the two paths.
    """
    import time

    from wearsim.case.translate import check_inputs, input_files
    from wearsim.results.runfile import append_step, create_run_file
    from wearsim.study.runner import (
        SectionRun,
        initial_profiles,
        run_parameters,
        section_weights,
        simulate_section,
        single_threaded_blas,
        step_contact,
        wear_of,
        wear_step,
        wheel_profiles,
        wheelset_tables,
    )

    first, second = cases
    folder = Path(folder)
    paths = (folder / f"{first.wear.model}.h5", folder / f"{second.wear.model}.h5")
    check_compare_outputs(folder, paths, force=force, inputs=input_files(first))
    check_inputs(first)
    make_folder(folder)
    profiles = initial = initial_profiles(first)
    tables = None
    with single_threaded_blas():  # as in a run (wearsim.study.runner)
        for index in range(1, first.run.steps + 1):
            t0 = time.perf_counter()
            if tables is None:
                from wearsim.study.runner import section_tables

                tables = section_tables(first, profiles)
            runs = {first.wear.model: [], second.wear.model: []}
            contact = step_contact(first, tables, profiles)
            for k, weight in enumerate(section_weights(first)):
                sim = simulate_section(first, wheelset_tables(tables[k]), k, kp=contact[k].kp,
                                       packed=contact[k].packed)
                for case in cases:
                    wear = wear_of(case, sim, wheel_profiles(profiles), section=k,
                                   kp=contact[k].kp)
                    runs[case.wear.model].append(SectionRun(k, sim, wear, weight))
            steps = [wear_step(case, index, profiles, sections=tuple(runs[case.wear.model]))
                     for case in cases]
            for case, step, path in zip(cases, steps, paths, strict=True):
                if index == 1:  # the files appear with their first completed step
                    create_run_file(path, case, initial, run_parameters(case), [(step, None)])
                else:
                    append_step(path, step, case)
            profiles, tables = steps[0].profiles_after, steps[0].tables_after
            if report is not None:
                report(index, time.perf_counter() - t0)
    return compare_files(*paths, names=(first.wear.model, second.wear.model)), paths


REPORT_FILES = ("compare.json", "compare.txt", "compare_depth.png")


def check_compare_outputs(folder: str | Path, extra: tuple[Path, ...] = (), *,
                          force: bool = False, inputs: tuple = ()) -> None:
    """Before any work: the report files (and ``extra`` files) in ``folder`` must be new
    unless ``force``, none of them an input, and the folder writable."""
    from wearsim.results.files import check_output, probe_folder

    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InputError("exists and is not a folder", file=str(folder),
                         expected="a folder for the report (-o)")
    for path in (*extra, *(folder / n for n in REPORT_FILES)):
        if path.exists() and not force:
            raise InputError("the output file exists", file=str(path),
                             expected="another folder (-o), or --force to overwrite")
        if folder.is_dir():
            check_output(path, force=True, inputs=inputs)
    if folder.is_dir():
        probe_folder(folder)


def write_report(comparison: Comparison, folder: str | Path) -> list[Path]:
    """``compare.json``, ``compare.txt`` and the depth figure in ``folder``."""
    from wearsim.results.files import make_folder, write_text

    folder = make_folder(folder)
    written = []
    for name, text in (("compare.json", json.dumps(comparison.summary(), indent=2)),
                       ("compare.txt", comparison.table() + "\n")):
        written.append(write_text(folder / name, text))
    from wearsim.study.plots import compare_depths

    written.append(Path(compare_depths(comparison.y, comparison.depth,
                                       folder / "compare_depth.png")))
    return written
