"""Figures of a long-distance prediction: what the maintenance engineer looks at.

* profile overlays at chosen mileages, with the wear removed since new;
* Sd, Sh, qR and equivalent conicity against running distance with the reprofiling
  limits of the run (``run_end`` of the run file) and the mileage where one is crossed;
* the distance of each wear step and what set it (docs/methods.md §10).

Each function reads a :class:`wearsim.study.plots.RunRecord` and returns the PNG path.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from pathlib import Path

import h5py
import numpy as np

from wearsim.conventions import GROUPS
from wearsim.study import figures
from wearsim.study import plots as _plots
from wearsim.study.plots import RunRecord, _need_steps, _title, plt


def _km_ticks(ax) -> None:
    """At most six mileage ticks, thousands set apart by a thin space (200 000, not
    200000, whose labels run into each other on a 200 000 km axis)."""
    from matplotlib.ticker import FuncFormatter, MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:,.0f}".replace(",", "\u2009")))


def cumulative_km(run: RunRecord) -> np.ndarray:
    """Running distance at the end of each step, km."""
    return np.cumsum([s.distance for s in run.steps]) / 1e3


def steps_at(run: RunRecord, at_km: Sequence[float] | None, count: int = 5) -> list[int]:
    """Positions (0 = new profile, k = after step k) nearest the mileages ``at_km``.

    Without mileages: ``count`` positions evenly spread from new to the last step.
    """
    km = np.r_[0.0, cumulative_km(run)]
    if not at_km:
        at_km = np.linspace(0.0, km[-1], count)
    return sorted({int(np.argmin(np.abs(km - a))) for a in at_km})


def overlay_figure(run: RunRecord, path: str | Path, at_km: Sequence[float] | None = None
                   ) -> Path:
    """Profiles of both groups at the chosen mileages, and the material removed since new."""
    _need_steps(run)
    km = np.r_[0.0, cumulative_km(run)]
    chosen = steps_at(run, at_km)
    fig, axes = plt.subplots(2, 2, sharex=True, figsize=(11, 7), layout="constrained")
    cmap = plt.get_cmap("viridis")
    for col, g in enumerate(GROUPS):
        y0, z0 = run.initial[g]
        for n, k in enumerate(chosen):
            y, z = (y0, z0) if k == 0 else run.steps[k - 1].profiles[g]
            colour = cmap(n / max(1, len(chosen) - 1))
            label = f"{km[k]:.0f} km"
            axes[0, col].plot(y * 1e3, z * 1e3, color=colour, label=label)
            removed = np.interp(y0, y, z) - z0  # vertical material removed (z towards the rim)
            axes[1, col].plot(y0 * 1e3, -removed * 1e3, color=colour, label=label)
        axes[0, col].set_title(f"{g} wheels")
        axes[0, col].set_ylabel("profile height z [mm]")
        axes[1, col].set_ylabel("material removed since new, vertical [mm]")
        for ax in axes[:, col]:
            ax.set_xlabel("lateral position from the running circle, towards the flange [mm]",
                          fontsize="small")
        axes[0, col].legend(fontsize="small")
    fig.suptitle(_title(run, "wheel profiles at chosen mileages"))
    return figures.save_png(fig, Path(path))


def _run_end(path: Path) -> dict[str, float | str]:
    """The file's ``run_end`` record; for a run still under way, the limits of its case."""
    with h5py.File(path, "r") as f:
        if "run_end" not in f:
            return _case_limits(f)
        g = f["run_end"]
        out: dict[str, float | str] = {k: float(g[k][()]) for k in g}
        out.update({k: str(v) for k, v in g.attrs.items()})
        return out


def _case_limits(f: h5py.File) -> dict[str, float | str]:
    import yaml

    from wearsim.case.schema import validate_case
    from wearsim.errors import WearsimError
    from wearsim.study.limits import case_limits

    try:
        document = yaml.safe_load(f["case"].attrs["yaml"])
        lim = case_limits(validate_case(document, Path(str(f["case"].attrs["source"]))))
    except (KeyError, WearsimError, yaml.YAMLError):
        return {}
    out: dict[str, float | str] = {k: getattr(lim, k) for k in (
        "Sd_min", "Sh_max", "qR_min", "conicity_max", "conicity_amplitude")
        if getattr(lim, k) is not None}
    out["limits_source"] = lim.source + " (run under way)"
    return out


def limits_figure(run: RunRecord, path: str | Path) -> Path:
    """Sd, Sh, qR and the equivalent conicity vs distance, with the run's limits."""
    from wearsim.profiles.profile import Profile, flange_metrics

    _need_steps(run)
    end = _run_end(run.path)
    amplitude = float(end.get("conicity_amplitude", 0.003))
    km = np.r_[0.0, cumulative_km(run)]
    amps = run.steps[0].conicity_amplitude
    j = int(np.argmin(np.abs(amps - amplitude)))
    fig, axes = plt.subplots(2, 2, sharex=True, figsize=(11, 7), layout="constrained")
    panels = (("Sd", "Sd_min", "flange thickness Sd [mm]", 1e3),
              ("Sh", "Sh_max", "flange height Sh [mm]", 1e3),
              ("qR", "qR_min", "flange slope qR [mm]", 1e3),
              ("conicity", "conicity_max", f"equivalent conicity at {amps[j] * 1e3:g} mm [-]", 1.0))
    for g, colour in zip(GROUPS, ("C0", "C1"), strict=True):
        y0, z0 = run.initial[g]
        new = flange_metrics(Profile(kind="wheel", y=y0, z=z0))
        start = {"Sd": new.sd, "Sh": new.sh, "qR": new.qr}
        for ax, (key, _, label, factor) in zip(axes.flat, panels, strict=True):
            if key == "conicity":
                x, v = km[1:], [s.conicity[g][j] for s in run.steps]
            else:
                x, v = km, [start[key], *(s.metrics[f"{key}_{g}"] for s in run.steps)]
            ax.plot(x, np.asarray(v) * factor, ".-", color=colour, label=g)
            ax.set_ylabel(label)
    for ax, (_, limit, _, factor) in zip(axes.flat, panels, strict=True):
        value = end.get(limit)
        if isinstance(value, float) and math.isfinite(value):
            ax.axhline(value * factor, color="C3", ls="--", label=f"limit ({limit})")
        ax.set_xlabel("running distance [km]")
        _km_ticks(ax)
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.legend(fontsize="small")
    reprofiling = end.get("reprofiling_distance")
    if isinstance(reprofiling, float) and math.isfinite(reprofiling):
        for ax in axes.flat:
            ax.axvline(reprofiling / 1e3, color="C3", ls=":")
    what = end.get("limit") or f"no limit reached; {end.get('limits_source', 'no limits')}"
    fig.suptitle(_title(run, f"profile measures and reprofiling limits ({what})"),
                 fontsize="medium")
    return figures.save_png(fig, Path(path))


# what may set a step's distance (docs/methods.md §10), each with its own colour of tab20
# so that a reason looks the same in every figure and no two share one
STEP_REASONS = ("depth", "Sd", "qR", "fold", "growth", "shrink", "held", "approach",
                "retaken", "step_first", "step_min", "step_max", "until", "simulated",
                "distance", "tonnage", "max_depth")


def _reason_color(reason: str):
    """The colour of a step-distance reason: its place in ``STEP_REASONS``, else grey."""
    if reason not in STEP_REASONS:
        return "0.3"
    return plt.get_cmap("tab20")(STEP_REASONS.index(reason) % 20)


def step_figure(run: RunRecord, path: str | Path) -> Path:
    """Distance of each wear step against the running distance, marked by what set it."""
    _need_steps(run)
    from wearsim.results.runfile import step_name

    with h5py.File(run.path, "r") as f:
        why = [str(f["steps"][step_name(s.index)].attrs.get("limited_by", "")) for s in run.steps]
    km = cumulative_km(run)
    d = np.array([s.distance for s in run.steps]) / 1e3
    fig, ax = plt.subplots(figsize=(9, 4.5), layout="constrained")
    ax.plot(km, d, "-", color="0.6")
    for reason in sorted(set(why)):
        sel = [i for i, w in enumerate(why) if w == reason]
        ax.plot(km[sel], d[sel], "o", color=_reason_color(reason), label=reason or "unknown")
    ax.set_yscale("log")
    ax.set_xlabel("running distance at the end of the step [km]")
    _km_ticks(ax)
    ax.set_ylabel("distance of the step [km]")
    ax.legend(title="set by", fontsize="small")
    fig.suptitle(_title(run, "wear step distances"))
    return figures.save_png(fig, Path(path))


def long_distance_figures(path_h5: str | Path, directory: str | Path | None = None,
                          at_km: Sequence[float] | None = None) -> list[Path]:
    """The overlay, limits and step-distance figures of a run file into ``directory``
    (default: beside the file), named ``<file stem>_<figure>.png``; returns their paths."""
    return _plots.draw(long_distance_jobs(path_h5, directory, at_km))


def long_distance_jobs(path_h5: str | Path, directory: str | Path | None = None,
                       at_km: Sequence[float] | None = None):
    """:func:`long_distance_figures` as (path, draw) pairs (see
    :func:`wearsim.study.plots.figure_jobs`)."""
    run = _plots.read_run(path_h5)
    _need_steps(run)
    out = Path(directory) if directory is not None else run.path.parent
    stem = run.path.stem
    paths = [out / f"{stem}_{name}.png" for name in ("overlay", "limits", "step_distances")]
    return [(paths[0], functools.partial(overlay_figure, run, paths[0], at_km)),
            (paths[1], functools.partial(limits_figure, run, paths[1])),
            (paths[2], functools.partial(step_figure, run, paths[2]))]
