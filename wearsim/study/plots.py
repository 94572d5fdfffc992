"""Figures of a wear run (``wearsim plot``) with matplotlib, written as PNG files.

Every figure reads a run file (:mod:`wearsim.results.runfile`) and returns the path of the
PNG it wrote. Matplotlib draws with the Agg backend (files only, no display).
Inside the file everything is SI; the figures show lateral positions, profiles and
depths in mm (or µm for small depths), forces in kN and distances in km, each axis
labelled with its unit.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")  # before pyplot: files only, never a display
import matplotlib.pyplot as plt  # noqa: E402

from wearsim.conventions import (
    GROUPS,
    WHEEL_IDS,
)
from wearsim.errors import InputError  # noqa: E402
from wearsim.study import figures  # noqa: E402

LATERAL_LABEL = "lateral position on the wheel from the running circle, towards the flange [mm]"
_GROUP_TITLES = {"outer": "outer wheels (wheelsets 1 and 4)",
                 "inner": "inner wheels (wheelsets 2 and 3)"}


@dataclass(frozen=True)
class StepRecord:
    """One wear step as stored in a run file (SI units)."""

    index: int
    distance: float                       # running distance the step stands for, m
    y: np.ndarray                         # wear grid, m
    depth: dict[str, np.ndarray]          # group and wheel id -> radial depth, m
    volume: dict[str, float]              # group -> worn volume per wheel, m³
    profiles: dict[str, tuple[np.ndarray, np.ndarray]]  # group -> (y, z) after the step, m
    metrics: dict[str, float]             # Sh_outer, Sd_outer, qR_outer, ... m
    conicity_amplitude: np.ndarray        # m
    conicity: dict[str, np.ndarray]       # group -> equivalent conicity (-)


@dataclass(frozen=True)
class RunRecord:
    """A run file's case name, wear model and law, initial profiles and complete steps."""

    path: Path
    case_name: str
    model: str
    initial: dict[str, tuple[np.ndarray, np.ndarray]]
    steps: tuple[StepRecord, ...]
    law: str = "archard"  # wear.law (files from before it: archard)


def read_run(path: str | Path) -> RunRecord:
    """Read the figures' data from a run file; a bad file is an :class:`InputError`."""
    path = Path(path)
    bad = dict(file=str(path), expected="a result file of wearsim run (HDF5)")
    if not path.is_file():
        raise InputError("no such file", **bad)
    try:
        f = h5py.File(path, "r")
    except OSError:
        raise InputError("not a readable HDF5 file", **bad) from None
    with f:
        if "steps" not in f or "profiles_initial" not in f:
            raise InputError("not a wearsim run file (no steps or initial profiles)", **bad)
        try:
            initial = {g: (f["profiles_initial"][g]["y"][()], f["profiles_initial"][g]["z"][()])
                       for g in GROUPS}
            steps = [_read_step(int(k), v) for k, v in sorted(f["steps"].items())
                     if v.attrs.get("complete", False)]
        except KeyError as exc:
            raise InputError(f"incomplete run file: {exc}", **bad) from None
        law = f["parameters"].attrs.get("wear.law", "archard") if "parameters" in f else "archard"
        return RunRecord(path=path, case_name=str(f.attrs.get("case_name", path.stem)),
                         model=str(f.attrs.get("wear_model", "")), initial=initial,
                         steps=tuple(steps),
                         law=law.decode() if isinstance(law, bytes) else str(law))


def _read_step(index: int, g: h5py.Group) -> StepRecord:
    w = g["wear"]
    depth = {gr: w[f"depth_{gr}"][()] for gr in GROUPS}
    depth.update({wid: w["wheels"][wid][()] for wid in WHEEL_IDS if wid in w["wheels"]})
    m = g["metrics"]
    return StepRecord(
        index=index, distance=float(g.attrs["distance"]), y=w["y"][()], depth=depth,
        volume={gr: float(w.attrs[f"volume_{gr}"]) for gr in GROUPS},
        profiles={gr: (g["profiles"][gr]["y"][()], g["profiles"][gr]["z"][()])
                  for gr in GROUPS},
        metrics={k: float(v) for k, v in m.attrs.items()},
        conicity_amplitude=m["conicity_amplitude"][()],
        conicity={gr: m[f"conicity_{gr}"][()] for gr in GROUPS})


def _need_steps(run: RunRecord) -> None:
    if not run.steps:
        raise InputError("the run file has no complete wear step", file=str(run.path),
                         expected="a run with at least one step")


def total_depth(run: RunRecord, key: str) -> tuple[np.ndarray, np.ndarray]:
    """Grid and summed depth of a group or wheel over all steps (the worn depth of the run)."""
    from wearsim.wear.postprocess import sum_on_grid

    _need_steps(run)
    return run.steps[0].y, sum_on_grid([s.y for s in run.steps], [s.depth[key] for s in run.steps])


def depth_unit(deepest: float) -> tuple[float, str]:
    """Factor from m and unit name for showing depths: µm below 0.1 mm, else mm."""
    return (1e6, "µm") if deepest < 1e-4 else (1e3, "mm")


def _title(run: RunRecord, what: str) -> str:
    law = run.law
    pipeline = run.model if law == "archard" else f"{run.model}, {law} wear"
    return f"{run.case_name} ({pipeline}): {what}"


def profiles_figure(run: RunRecord, path: str | Path) -> Path:
    """New and worn profile of each wheel group (upper axes) and the worn depth (lower
    axes, summed over the steps) on the same lateral axis, one column per group.

    The profile is drawn as z = r - r0 with z downwards, so the flange points down as
    on the wheel.
    """
    _need_steps(run)
    last = run.steps[-1]
    deepest = max(float(np.max(total_depth(run, g)[1])) for g in GROUPS)
    factor, unit = depth_unit(deepest)
    km = sum(s.distance for s in run.steps) / 1e3
    fig, axes = plt.subplots(2, 2, sharex="col", figsize=(11, 6.5),
                             gridspec_kw={"height_ratios": [2, 1]}, layout="constrained")
    for col, g in enumerate(GROUPS):
        top, low = axes[0, col], axes[1, col]
        y0, z0 = run.initial[g]
        y1, z1 = last.profiles[g]
        top.plot(y0 * 1e3, z0 * 1e3, color="0.5", label="new")
        top.plot(y1 * 1e3, z1 * 1e3, color="C3", ls="--", label=f"worn ({km:.3g} km)")
        top.invert_yaxis()
        top.set_ylabel("z = r − r0, + down [mm]")
        top.set_xlabel("lateral position [mm]")
        top.set_title(_GROUP_TITLES[g])
        top.legend(loc="lower left")
        y, d = total_depth(run, g)
        low.plot(y * 1e3, d * factor, color="C3")
        low.set_ylabel(f"worn depth [{unit}]")
        low.set_xlabel(LATERAL_LABEL if col == 0 else "lateral position [mm]")
        low.set_xlim(y0[0] * 1e3, y0[-1] * 1e3)
    fig.suptitle(_title(run, f"profiles and worn depth after {len(run.steps)} step(s)"))
    return figures.save_png(fig, Path(path))


def depth_steps_figure(run: RunRecord, path: str | Path) -> Path:
    """Depth distribution of every wear step (one curve per step), one axis per group."""
    _need_steps(run)
    deepest = max(float(np.max(s.depth[g])) for s in run.steps for g in GROUPS)
    factor, unit = depth_unit(deepest)
    fig, axes = plt.subplots(1, 2, sharey=True, figsize=(11, 4.5), layout="constrained")
    colors = plt.cm.viridis(np.linspace(0.0, 0.9, len(run.steps)))
    every = max(1, int(np.ceil(len(run.steps) / 8)))  # at most about 8 legend entries
    for ax, g in zip(axes, GROUPS, strict=True):
        start = 0.0
        for k, (s, c) in enumerate(zip(run.steps, colors, strict=True)):
            shown = k % every == 0 or k == len(run.steps) - 1
            label = (f"step {s.index} ({start / 1e3:.3g}–{(start + s.distance) / 1e3:.3g} km)"
                     if shown else None)
            ax.plot(s.y * 1e3, s.depth[g] * factor, color=c, label=label)
            start += s.distance
        ax.set_title(_GROUP_TITLES[g])
        ax.set_xlabel(LATERAL_LABEL if g == "outer" else "lateral position [mm]")
        ax.set_ylabel(f"depth worn in the step [{unit}]")
    axes[0].legend(fontsize="small")
    fig.suptitle(_title(run, "depth distribution per wear step"))
    return figures.save_png(fig, Path(path))


def wheel_depths_figure(run: RunRecord, path: str | Path) -> Path:
    """Worn depth of each of the eight wheels (summed over the steps), wheelsets in rows,
    left and right wheel in columns."""
    _need_steps(run)
    depths = {w: total_depth(run, w) for w in WHEEL_IDS}
    factor, unit = depth_unit(max(float(np.max(d)) for _, d in depths.values()))
    fig, axes = plt.subplots(4, 2, sharex=True, sharey=True, figsize=(10, 9),
                             layout="constrained")
    for k, w in enumerate(WHEEL_IDS):
        ax = axes[k // 2, k % 2]
        y, d = depths[w]
        group = "outer" if k // 2 in (0, 3) else "inner"
        ax.plot(y * 1e3, d * factor, color="C0" if group == "outer" else "C1")
        ax.set_title(f"wheel {w} (wheelset {k // 2 + 1}, {group})", fontsize="medium")
        ax.set_xlabel("lateral position [mm]")
        ax.set_ylabel(f"depth [{unit}]")
    fig.supxlabel(LATERAL_LABEL)
    fig.suptitle(_title(run, f"worn depth per wheel after {len(run.steps)} step(s)"))
    return figures.save_png(fig, Path(path))


def _history_group(f: h5py.File, step: int, section: int, path: Path) -> h5py.Group:
    from wearsim.results.runfile import step_name

    name = step_name(step)
    if name not in f["steps"]:
        raise InputError(f"no wear step {step} in the file", file=str(path), field="--step",
                         expected=f"one of 1..{len(f['steps'])}")
    g = f["steps"][name]
    for key in ("history", f"history_{section}"):
        if key in g:
            return g[key]
    raise InputError(f"step {step} holds no time histories", file=str(path),
                     expected="a step written with its histories (run.keep_history: all, "
                     "or last for the last step)")


def contact_figure(path_h5: str | Path, path: str | Path, wheel: str = "111l",
                   step: int | None = None, section: int = 0) -> Path:
    """Lateral contact position on the wheel and normal force of each contact point vs
    time, for one wheel in one wear step (default the last) and track section."""
    run = read_run(path_h5)
    _need_steps(run)
    step = run.steps[-1].index if step is None else step
    if wheel not in WHEEL_IDS:
        raise InputError(f"unknown wheel '{wheel}'", field="--wheel",
                         expected="one of " + ", ".join(WHEEL_IDS))
    with h5py.File(run.path, "r") as f:
        h = _history_group(f, step, section, run.path)
        t = h["time"][()]
        yw = h[wheel]["y_wheel"][()]
        n = h[wheel]["N"][()]
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(9, 6), layout="constrained")
    for p in range(yw.shape[1]):
        on = np.where(n[:, p] > 0.0, 1.0, np.nan)  # only while the point is in contact
        if not np.any(np.isfinite(on)):
            continue
        ax1.plot(t, yw[:, p] * 1e3 * on, label=f"contact point {p + 1}")
        ax2.plot(t, n[:, p] / 1e3 * on, label=f"contact point {p + 1}")
    ax1.set_ylabel("contact position on the wheel [mm]")
    ax2.set_ylabel("normal force [kN]")
    ax2.set_xlabel("time [s]")
    ax1.set_xlabel("time [s]")
    ax1.legend(fontsize="small")
    fig.suptitle(_title(run, f"wheel {wheel}, wear step {step} (contact position from the "
                            "running circle, + towards the flange)"))
    return figures.save_png(fig, Path(path))


def metrics_figure(run: RunRecord, path: str | Path, amplitude: float = 0.003) -> Path:
    """Flange height Sh, flange thickness Sd, qR (EN 15313) and equivalent conicity at
    the stored amplitude nearest ``amplitude`` [m] vs the cumulative running distance.

    Sh, Sd and qR of the new profile (distance 0) are computed with
    :func:`wearsim.profiles.profile.flange_metrics`, the function the run used for every step.
    """
    from wearsim.profiles.profile import Profile, flange_metrics

    _need_steps(run)
    dist = np.cumsum([s.distance for s in run.steps]) / 1e3
    amps = run.steps[0].conicity_amplitude
    j = int(np.argmin(np.abs(amps - amplitude)))
    fig, axes = plt.subplots(2, 2, sharex=True, figsize=(10, 6.5), layout="constrained")
    names = (("Sh", "flange height Sh [mm]"), ("Sd", "flange thickness Sd [mm]"),
             ("qR", "flange slope qR [mm]"))
    for g, c in zip(GROUPS, ("C0", "C1"), strict=True):
        y0, z0 = run.initial[g]
        new = flange_metrics(Profile(kind="wheel", y=y0, z=z0))
        start = {"Sh": new.sh, "Sd": new.sd, "qR": new.qr}
        for ax, (key, label) in zip(axes.flat[:3], names, strict=True):
            values = [start[key], *(s.metrics[f"{key}_{g}"] for s in run.steps)]
            ax.plot(np.r_[0.0, dist], np.asarray(values) * 1e3, "o-", color=c, label=g)
            ax.set_ylabel(label)
        con = [s.conicity[g][j] for s in run.steps]
        axes[1, 1].plot(dist, con, "o-", color=c, label=g)
    axes[1, 1].set_ylabel(f"equivalent conicity at {amps[j] * 1e3:g} mm amplitude [-]",
                          fontsize="small")
    for ax in axes.flat:
        ax.ticklabel_format(axis="y", useOffset=False)  # absolute values, however small the change
        ax.set_xlabel("running distance [km]")
        ax.legend(fontsize="small")
    fig.suptitle(_title(run, "profile measures vs running distance"))
    return figures.save_png(fig, Path(path))


def compare_depths(y: np.ndarray, depths: Mapping[str, Mapping[str, np.ndarray]],
                   path: str | Path, title: str = "") -> Path:
    """Depth distributions of several wear models on one axis per wheel group.

    ``y`` is the lateral grid [m], ``depths[model][group]`` the depth [m] on it
    (groups ``outer`` and ``inner``, or any others given). Returns ``path``.
    """
    y = np.asarray(y, dtype=float)
    groups: list[str] = []
    for per_group in depths.values():
        groups += [g for g in per_group if g not in groups]
    if not groups:
        raise ValueError("compare_depths needs at least one model with one group")
    deepest = max(float(np.max(d)) for m in depths.values() for d in m.values())
    factor, unit = depth_unit(deepest)
    fig, axes = plt.subplots(1, len(groups), sharey=True, figsize=(5.5 * len(groups), 4.5),
                             layout="constrained", squeeze=False)
    for ax, g in zip(axes[0], groups, strict=True):
        for k, (model, per_group) in enumerate(depths.items()):
            if g in per_group:
                ax.plot(y * 1e3, np.asarray(per_group[g]) * factor, color=f"C{k}", label=model)
        ax.set_title(_GROUP_TITLES.get(g, g))
        ax.set_xlabel(LATERAL_LABEL if g == groups[0] else "lateral position [mm]")
        ax.set_ylabel(f"worn depth [{unit}]")
        ax.legend()
    if title:
        fig.suptitle(title)
    return figures.save_png(fig, Path(path))


def plot_run(path_h5: str | Path, directory: str | Path | None = None, *,
             wheel: str = "111l", step: int | None = None) -> list[Path]:
    """All figures of a run file into ``directory`` (default: beside the file), named
    ``<file stem>_<figure>.png``; returns their paths (:func:`figure_jobs`, drawn)."""
    return draw(figure_jobs(path_h5, directory, wheel=wheel, step=step))


def draw(jobs: list[tuple[Path, Callable[[], Path]]]) -> list[Path]:
    """Draw planned figures (:func:`figure_jobs`) and return their paths."""
    return [job() for _, job in jobs]


def figure_jobs(path_h5: str | Path, directory: str | Path | None = None, *,
                wheel: str = "111l", step: int | None = None
                ) -> list[tuple[Path, Callable[[], Path]]]:
    """The figures of a run file as (path, draw) pairs, so that every output can be checked
    before any is drawn. The contact figure is left out when the step has no time
    histories (``run.keep_history: none``); the long-distance figures are
    :func:`wearsim.study.longplots.long_distance_jobs`."""
    run = read_run(path_h5)
    _need_steps(run)
    if wheel not in WHEEL_IDS:
        raise InputError(f"unknown wheel '{wheel}'", field="--wheel",
                         expected="one of " + ", ".join(WHEEL_IDS))
    indices = [s.index for s in run.steps]
    if step is not None and step not in indices:
        raise InputError(f"no complete wear step {step} in the file", file=str(run.path),
                         field="--step", expected=f"one of {indices[0]}..{indices[-1]}")
    out = Path(directory) if directory is not None else run.path.parent
    stem = run.path.stem
    step_used = indices[-1] if step is None else step
    from wearsim.study.railplots import rail_figure, rail_sections

    jobs = [(out / f"{stem}_{name}.png", figure) for name, figure in (
        ("profiles", profiles_figure), ("depth_steps", depth_steps_figure),
        ("wheels", wheel_depths_figure))]
    planned = [(p, functools.partial(f, run, p)) for p, f in jobs]
    if _has_histories(run.path, step_used):
        p = out / f"{stem}_contact_{wheel}_step{step_used}.png"
        planned.append((p, functools.partial(contact_figure, run.path, p, wheel=wheel,
                                             step=step_used)))
    p = out / f"{stem}_metrics.png"
    planned.append((p, functools.partial(metrics_figure, run, p)))
    for k in rail_sections(run.path):
        p = out / f"{stem}_rail_{k}.png"
        planned.append((p, functools.partial(rail_figure, run.path, p, k)))
    return planned


def _has_histories(path: Path, step: int) -> bool:
    from wearsim.results.runfile import step_name

    with h5py.File(path, "r") as f:
        return any(k.startswith("history") for k in f["steps"][step_name(step)])
