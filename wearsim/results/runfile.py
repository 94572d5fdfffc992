"""HDF5 output of a simulation (docs/methods.md §12), shared by ``wearsim simulate`` and the
wear run.

Layout (SI units; every dataset carries a ``unit`` attribute)::

    /history/time                  (n,)      s
    /history/distance              (n,)      m, position of the carbody centre on the line
    /history/<wheel id>/           one group per wheel: 111l 111r 112l 112r 121l 121r 122l 122r
        N                          (n, P)    normal force per contact point (0 = no contact)
        Fx, Fy, Mz                 (n, P)    creep forces (N) and spin moment (N m) on the
                                             wheel in the contact frame (x rolling, y lateral
                                             in the contact plane), Kalker's signs
        creep_x, creep_y, spin     (n, P)    creepages (-) and spin (1/m)
        y_wheel                    (n, P)    contact position on the wheel, m, origin at the
                                             running circle, + towards the flange
        y_rail                     (n, P)    contact position on the rail profile, m
                                             (uninclined rail, origin crown top, + to gauge)
        a, b                       (n, P)    contact ellipse semi-axes (rolling, lateral), m
        contact_angle              (n, P)    rad
        rolling_radius             (n, P)    m
        Y, Q                       (n,)      total lateral (+ towards the track centre) and
                                             vertical force from the rail in the track plane, N
        Y_over_Q                   (n,)      Y / Q
        unloaded                   (n,)      bool: the wheel was momentarily unloaded
    /history/wheelsets/y, yaw, spin, track_y   (n, 4)  wheelsets 1..4 (m, rad, rad/s, m)
    /history/bodies/<bogie_1|bogie_2|carbody>/y, z, roll, yaw   (n,)  m, m, rad, rad
    /vehicle                       attributes total_mass (kg), name, source, and the vehicle
                                   data as a YAML text attribute ``data``
    /simulation                    attributes: speed (m/s), time_step, output_step (s),
                                   integrator, software version, the case as run (YAML)

The arrays follow the netCDF-4 conventions: ``time`` (in ``/history``), ``point`` (contact
slot 1..P), ``wheelset`` (1..4), the wear grid ``y`` and ``conicity_amplitude`` are dimension
scales to which every array of their group (and its subgroups) is attached; every array has
``units`` and ``long_name`` attributes as well as ``unit``. Each group can so be opened by
netCDF readers, e.g. ``xarray.open_dataset(path, group="steps/0001/wear",
engine="h5netcdf")``.

NaN marks quantities of points that are not in contact. The point index P is the
contact slot of the geometry table (tread, flange, a possible third point); a slot
follows the same physical contact along the run.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import yaml

from wearsim import __version__
from wearsim.conventions import (
    GROUPS,
    SIDES,
    WHEEL_IDS,
)
from wearsim.dynamics.model import HISTORY_FIELDS, SimulationResult
from wearsim.dynamics.vehicle import Vehicle
from wearsim.errors import InputError
from wearsim.profiles.profile import Profile
from wearsim.results.files import hdf5_output
from wearsim.wear.energy import USFD_BANDS
from wearsim.wear.laws import WEAR_REGIONS

_UNITS = {"N": "N", "Fx": "N", "Fy": "N", "Mz": "N m", "creep_x": "1", "creep_y": "1",
          "spin": "1/m", "y_wheel": "m", "y_rail": "m", "a": "m", "b": "m",
          "contact_angle": "rad", "rolling_radius": "m"}
_LONG_NAMES = {
    "N": "normal force of the contact point",
    "Fx": "longitudinal creep force on the wheel (contact frame)",
    "Fy": "lateral creep force on the wheel (contact frame)",
    "Mz": "spin moment on the wheel",
    "creep_x": "longitudinal creepage",
    "creep_y": "lateral creepage",
    "spin": "spin creepage",
    "y_wheel": "contact position on the wheel from the running circle, + towards the flange",
    "y_rail": "contact position on the uninclined rail from the crown, + towards the gauge side",
    "a": "contact ellipse semi-axis in the rolling direction",
    "b": "contact ellipse semi-axis in the lateral direction",
    "contact_angle": "contact angle",
    "rolling_radius": "rolling radius at the contact point",
}
_BODIES = ("bogie_1", "bogie_2", "carbody")
_BODY_COORDS = (("y", "m", "lateral displacement"), ("z", "m", "vertical displacement"),
                ("roll", "rad", "roll angle"), ("yaw", "rad", "yaw angle"))
# The layout follows the netCDF-4 conventions (docs/results.md): every array is attached to
# the dimension scales of its axes, and carries ``units`` and ``long_name`` (CF names) beside
# wearsim's own ``unit``, so that netCDF readers (xarray with h5netcdf) open each group.
_NO_UNITS = ("bool",)  # flags: CF gives them no units


def _dataset(group: h5py.Group, name: str, data: Any, unit: str, long_name: str,
             dims: tuple[h5py.Dataset, ...] = ()) -> h5py.Dataset:
    """A compressed dataset with ``unit``, ``units``, ``long_name``, attached to ``dims``."""
    ds = group.create_dataset(name, data=np.asarray(data), compression="gzip",
                              compression_opts=1, shuffle=True)  # level 1: fast, small enough
    ds.attrs["unit"] = unit
    if unit not in _NO_UNITS:
        ds.attrs["units"] = unit
    ds.attrs["long_name"] = long_name
    for axis, scale in enumerate(dims):
        ds.dims[axis].attach_scale(scale)
    return ds


def _scale(group: h5py.Group, name: str, data: Any, unit: str, long_name: str) -> h5py.Dataset:
    """A coordinate variable: a dataset that is the dimension scale ``name`` of its group."""
    ds = _dataset(group, name, data, unit, long_name)
    ds.make_scale(name)
    return ds


def write_history(group: h5py.Group, result: SimulationResult) -> None:
    """Write the time histories of ``result`` into ``group`` (layout in the module doc)."""
    time = _scale(group, "time", result.time, "s", "time")
    _dataset(group, "distance", result.distance, "m",
             "position of the carbody centre along the line", (time,))
    point = _scale(group, "point", np.arange(1, result.points.shape[3] + 1), "1",
                   "contact point slot of the geometry table")
    for w, wheel_id in enumerate(WHEEL_IDS):
        i, side = divmod(w, 2)
        g = group.create_group(wheel_id)
        for f, name in enumerate(HISTORY_FIELDS):
            _dataset(g, name, result.points[:, i, side, :, f], _UNITS[name], _LONG_NAMES[name],
                     (time, point))
        _dataset(g, "Y", result.Y[:, i, side], "N",
                 "lateral force from the rail, + towards the track centre", (time,))
        _dataset(g, "Q", result.Q[:, i, side], "N", "vertical force from the rail", (time,))
        with np.errstate(divide="ignore", invalid="ignore"):
            _dataset(g, "Y_over_Q", result.Y[:, i, side] / result.Q[:, i, side], "1",
                     "ratio of lateral to vertical force", (time,))
        _dataset(g, "unloaded", result.unloaded[:, i, side], "bool",
                 "the wheel was momentarily unloaded", (time,))
    ws = group.create_group("wheelsets")
    wheelset = _scale(ws, "wheelset", np.arange(1, result.wheelset_y.shape[1] + 1), "1",
                      "wheelset number")
    for name, data, unit, long_name in (
            ("y", result.wheelset_y, "m", "lateral displacement of the wheelset"),
            ("yaw", result.wheelset_yaw, "rad", "yaw angle of the wheelset"),
            ("spin", result.wheelset_spin, "rad/s", "spin of the wheelset"),
            ("track_y", result.track_y, "m", "lateral position of the track centre line")):
        _dataset(ws, name, data, unit, long_name, (time, wheelset))
    bodies = group.create_group("bodies")
    for b, body in enumerate(_BODIES):
        g = bodies.create_group(body)
        for c, (name, unit, long_name) in enumerate(_BODY_COORDS):
            _dataset(g, name, result.bodies[:, b, c], unit, f"{long_name} of the {body}",
                     (time,))


def write_vehicle(group: h5py.Group, vehicle: Vehicle | None, total_mass: float) -> None:
    """``/vehicle``: total mass (kg) and, when given, the vehicle data as YAML."""
    group.attrs["total_mass"] = float(total_mass)
    if vehicle is not None:
        group.attrs["name"] = vehicle.name
        group.attrs["source"] = vehicle.source
        data = {k: v for k, v in dataclasses.asdict(vehicle).items() if k not in ("name",
                                                                              "source")}
        group.attrs["data"] = yaml.safe_dump(_plain(data), sort_keys=False)


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, float | np.floating):
        return float(value)
    return value


def write_simulation(path: str | Path, result: SimulationResult, *,
                     vehicle: Vehicle | None = None, output_step: float | None = None,
                     case_document: dict | None = None, integrator: str = "heun") -> Path:
    """Write one simulation to an HDF5 file, atomically (temporary file, then replace);
    ``integrator`` the scheme that made it (``simulation.integrator``)."""
    path = Path(path)
    with hdf5_output(path) as f:
        write_history(f.create_group("history"), result)
        write_vehicle(f.create_group("vehicle"), vehicle, result.total_mass)
        sim = f.create_group("simulation")
        sim.attrs["speed"] = result.speed
        sim.attrs["time_step"] = result.time_step
        if output_step is None and result.time.size > 1:
            output_step = float(result.time[1] - result.time[0])
        if output_step is not None:
            sim.attrs["output_step"] = output_step
        sim.attrs["integrator"] = integrator
        sim.attrs["software"] = f"wearsim {__version__}"
        if case_document is not None:
            sim.attrs["case"] = yaml.safe_dump(case_document, sort_keys=False)
    return path


# --------------------------------------------------------------------------------------
# Wear runs (``wearsim run``)
# --------------------------------------------------------------------------------------

RUN_FORMAT = "wearsim-run-1"


def step_name(index: int) -> str:
    """Group name of wear step ``index`` (1, 2, ...): ``0001``."""
    return f"{index:04d}"


def _write_profile(group: h5py.Group, name: str, profile: Profile) -> None:
    g = group.create_group(name)
    y = _scale(g, "y", profile.y, "m", "lateral position on the wheel from the running circle,"
               " + towards the flange")
    _dataset(g, "z", profile.z, "m", "radius increase from the nominal rolling radius", (y,))
    g.attrs["name"] = profile.name
    g.attrs["source"] = profile.source


def read_profile_group(group: h5py.Group) -> Profile:
    """A profile written by this module (exactly the stored float64 arrays)."""
    return Profile(kind="wheel", y=group["y"][()], z=group["z"][()],
                   name=str(group.attrs.get("name", "")), source=str(group.attrs.get("source", "")))


def create_run_file(path: str | Path, case, profiles: dict[str, Profile],
                    parameters: dict[str, Any], steps: Sequence[tuple[Any, float | None]] = (),
                    *, histories: bool | None = None) -> Path:
    """A new run file: the case as run, the software version, every parameter, the
    initial profiles and its first completed ``steps`` ((step, wall time s) pairs, as
    :func:`append_steps`). Written atomically (an existing file at ``path`` is replaced
    only once the new one is complete)."""
    path = Path(path)
    with hdf5_output(path, **_free_space(case)) as f:
        write_run_header(f, case, profiles, parameters)
        for step, wall_time in steps:
            write_step(f, step, case, histories, wall_time)
    return path


def _free_space(case) -> dict[str, Any]:
    """File-creation options: a persistent free-space manager where steps are deleted.

    Keeping the last step's histories deletes the previous ones, and a retaken step
    (robust steps) deletes the steps after it; space freed so is lost when the file is
    closed unless its free-space manager persists, and the next write reuses it. (A
    Jendel network run to 93 600 km took 556 MB, 368 MB of it in use.)"""
    if case.run.keep_history == "last" or case.run.step_length == "robust":
        return {"fs_strategy": "fsm", "fs_persist": True}
    return {}


def environment() -> str:
    """Python, the numerical libraries and the platform that ran (for a run file's header).

    A run is deterministic on one machine, but past the first wear bursts of a long
    prediction the last digits of another processor or library version lead it another
    way (docs/methods.md §10), so a run file says what made it.
    """
    import platform
    from importlib.metadata import PackageNotFoundError, version

    parts = [f"Python {platform.python_version()}"]
    for package in ("numpy", "scipy", "numba", "llvmlite", "h5py"):
        try:
            parts.append(f"{package} {version(package)}")
        except PackageNotFoundError:  # pragma: no cover - every one is a dependency
            parts.append(f"{package} ?")
    parts.append(platform.platform())
    return "; ".join(parts)


def write_run_header(f: h5py.File, case, profiles: dict[str, Profile],
                     parameters: dict[str, Any]) -> None:
    """Everything of a run file but its steps, into the open (empty) file ``f``."""
    f.attrs["format"] = RUN_FORMAT
    f.attrs["software"] = f"wearsim {__version__}"
    f.attrs["environment"] = environment()
    f.attrs["case_name"] = case.name
    f.attrs["wear_model"] = case.wear.model
    c = f.create_group("case")
    c.attrs["yaml"] = yaml.safe_dump(case.document, sort_keys=False)
    c.attrs["source"] = str(case.source)
    p = f.create_group("parameters")
    for key, value in parameters.items():
        p.attrs[key] = "null" if value is None else value
    initial = f.create_group("profiles_initial")
    for group, profile in profiles.items():
        _write_profile(initial, group, profile)
    f.create_group("steps")


def append_step(path: str | Path, step, case, histories: bool | None = None,
                wall_time: float | None = None) -> None:
    """Add one completed wear step to a run file (:func:`append_steps`)."""
    append_steps(path, [(step, wall_time)], case, histories)


def append_steps(path: str | Path, steps: Sequence[tuple[Any, float | None]], case,
                 histories: bool | None = None) -> None:
    """Add completed wear steps ((step, wall time s) pairs, in order) to a run file without
    ever leaving it half-written.

    The file is copied beside the original, the steps added to the copy, and the copy
    moved over the original in one rename: a run killed (or a disk that fills up) at any
    moment leaves the file as it was after its last write. The copy costs time in
    proportion to the file (:class:`wearsim.results.writer.RunFileWriter` bounds it).
    ``histories``: as :func:`write_step`.
    """
    path = Path(path)
    with hdf5_output(path, base=path) as f:
        for step, wall_time in steps:
            write_step(f, step, case, histories, wall_time)


def write_step(f: h5py.File, step, case, histories: bool | None = None,
               wall_time: float | None = None) -> None:
    """Write one completed wear step into the open run file ``f``.

    ``histories`` (default from ``run.keep_history``) says whether the step's time
    histories are written; with ``keep_history: last`` writing them removes those of the
    earlier steps (a run writes its last step's at its end, :func:`write_last_histories`).
    A step whose index the file holds already (a retaken step, ``run.step_lookback``)
    replaces that step and the steps after it.
    """
    keep = case.run.keep_history
    if histories is None:
        histories = keep != "none"
    if keep == "last" and histories:  # only one step keeps its histories
        _drop_histories(f["steps"])
    for name in [n for n in f["steps"] if int(n) >= step.index]:
        del f["steps"][name]
    group = f["steps"].create_group(step_name(step.index))
    _write_step(group, step, case, histories)
    if wall_time is not None:
        group.attrs["wall_time"] = float(wall_time)  # s, computing the step


def _drop_histories(steps: h5py.Group) -> None:
    """Delete the time histories of every stored step (``history``, ``history_<k>``)."""
    for group in steps.values():
        for name in [n for n in group if n == "history" or n.startswith("history_")]:
            del group[name]


def _write_wheel_depths(wheels: h5py.Group, step, y: h5py.Dataset) -> None:
    """Each wheel's depth and volumes; a wheel whose depth and volumes are those of a wheel
    written before, bit for bit, is a second name (hard link) of that wheel's dataset. With
    ``run.directions: both`` each wheel wears as its partner (docs/methods.md §10): the
    eight depths, four of them twice, took about 40 % of a network step in the file."""
    names: dict[str, list[str]] = {}
    for wheel_id in WHEEL_IDS:
        twin = next((k for k in names if _same_wear(step, k, wheel_id)), None)
        if twin is not None:
            wheels[wheel_id] = wheels[twin]
            names[twin].append(wheel_id)
            continue
        _dataset(wheels, wheel_id, step.depth[wheel_id], "m", "", (y,))
        wheels[wheel_id].attrs["volume"] = step.volume[wheel_id]
        wheels[wheel_id].attrs["archard_volume"] = step.archard_volume[wheel_id]
        names[wheel_id] = [wheel_id]
    for first, same in names.items():
        label = " and ".join(same)
        wheels[first].attrs["long_name"] = (f"radial wear depth of wheel {label}" if len(same) == 1
                                            else f"radial wear depth of wheels {label} (the same)")


def _same_wear(step, a: str, b: str) -> bool:
    """Whether wheels ``a`` and ``b`` of a step have the same depth and volumes, bit for bit."""
    return (np.array_equal(step.depth[a], step.depth[b])
            and step.volume[a] == step.volume[b]
            and step.archard_volume[a] == step.archard_volume[b])


def _write_step(g: h5py.Group, step, case, histories: bool) -> None:

    g.attrs["distance"] = step.distance
    g.attrs["scale"] = step.scale
    g.attrs["limited_by"] = getattr(step, "limited_by", "")  # what set the step distance
    g.attrs["dropped"] = getattr(step, "dropped", 0)  # steps run and dropped to retake it
    g.attrs["retakes"] = getattr(step, "retakes", 0)  # times it was retaken
    # steps the run held after it (with it), which a run resumed after it simulates again
    g.attrs["rebuild"] = getattr(step, "rebuild", 0)
    # robust steps: the approach to a retake's jump in force after this step (m; NaN: none)
    approach = getattr(step, "approach", None)
    g.attrs["approach_until"] = np.nan if approach is None else approach.until
    g.attrs["approach_floor"] = np.nan if approach is None else approach.floor
    g.attrs["approach_engaged"] = 0 if approach is None else int(approach.engaged)
    # positions of the step's non-Hertzian tables, and those that did not settle
    g.attrs["contact_positions"] = getattr(step, "contact_positions", 0)
    g.attrs["contact_unsettled"] = getattr(step, "contact_unsettled", 0)
    # 1: a wheelset went past the nodes tabulated, the step simulated again on all of them
    g.attrs["contact_retabulated"] = getattr(step, "contact_retabulated", 0)
    # the wear's patches rebuilt at the simulated states, and those that did not settle
    g.attrs["wear_patches"] = getattr(step, "wear_patches", 0)
    g.attrs["wear_unsettled"] = getattr(step, "wear_unsettled", 0)
    w = g.create_group("wear")
    w.attrs["model"] = step.sections[0].wear.model
    y = _scale(w, "y", step.y, "m",
               "lateral position on the wheel from the running circle, + towards the flange")
    for group in GROUPS:
        _dataset(w, f"depth_{group}", step.depth[group], "m",
                 f"radial wear depth, mean of the {group} wheels", (y,))
        w.attrs[f"volume_{group}"] = step.volume[group]
        w.attrs[f"archard_volume_{group}"] = step.archard_volume[group]
    _write_wheel_depths(w.create_group("wheels"), step, y)
    _write_regions(w, step, case)
    prof = g.create_group("profiles")
    for group in GROUPS:
        _write_profile(prof, group, step.profiles_after[group])
    met = g.create_group("metrics")
    amplitude = _scale(met, "conicity_amplitude", case.geometry.conicity_amplitudes, "m",
                       "amplitude of the lateral wheelset displacement (EN 15302)")
    for group in GROUPS:
        m = step.metrics[group]
        met.attrs[f"Sh_{group}"] = m.sh
        met.attrs[f"Sd_{group}"] = m.sd
        met.attrs[f"qR_{group}"] = m.qr
        _dataset(met, f"conicity_{group}", step.conicity[group], "1",
                 f"equivalent conicity of the {group} wheelsets (EN 15302)", (amplitude,))
    if getattr(step, "rails", None):
        _write_rails(g.create_group("rail"), step.rails)
    if histories:
        _write_histories(g, step)
    g.attrs["complete"] = True


def _write_histories(g: h5py.Group, step) -> None:
    """The time histories of each section of ``step`` in its group ``g``."""
    for run in step.sections:
        name = "history" if len(step.sections) == 1 else f"history_{run.section}"
        write_history(g.create_group(name), run.simulation)


def write_last_histories(path: str | Path, step) -> None:
    """Put ``step``'s time histories into the run file and remove those of every other
    step (``run.keep_history: last``, at the end of a run), without ever leaving the file
    half-written (as :func:`append_step`). The step must be in the file already."""
    path = Path(path)
    with hdf5_output(path, base=path) as f:
        _drop_histories(f["steps"])
        _write_histories(f["steps"][step_name(step.index)], step)


def _write_rails(g: h5py.Group, rails) -> None:
    """``rail/<section>/<left | right>``: each section's rail wear of the step.

    Per section: attributes ``passes`` (vehicle passes the step stands for) and
    ``tonnage`` (MGT), the dimension scale ``y_rail`` (the rail grid, m); per side:
    ``depth`` (vertical depth of the step, m, on ``y_rail``), ``profile/y``, ``profile/z``
    (the rail after the step, m, uninclined rail frame, on the profile's own ``y``),
    attributes ``head_wear``, ``gauge_face_wear`` (m, of the rail after the step against
    the new rail), ``area`` (Σ depth Δy, m²) and ``law_area`` (the law's worn volume per
    metre of rail, m²). Layout as the rest of the run file: netCDF dimension scales, with
    ``unit``, ``units`` and ``long_name`` on every dataset.
    """
    for r in rails:
        s = g.create_group(str(r.section))
        s.attrs["passes"] = r.passes
        s.attrs["tonnage"] = r.tonnage
        y = _scale(s, "y_rail", r.y, "m", "lateral position on the rail, + towards the gauge "
                   "side")
        for side in SIDES:
            h = s.create_group(side)
            _dataset(h, "depth", r.depth[side], "m",
                     f"vertical wear depth of the {side} rail in the step", (y,))
            p = h.create_group("profile")
            py = _scale(p, "y", r.after[side].y, "m", "lateral position on the rail")
            _dataset(p, "z", r.after[side].z, "m",
                     f"depth of the {side} rail's surface after the step, + down", (py,))
            h.attrs["head_wear"] = r.measures[side].head
            h.attrs["gauge_face_wear"] = r.measures[side].gauge_face
            h.attrs["area"] = r.area[side]
            h.attrs["law_area"] = r.law_area[side]


def _write_regions(w: h5py.Group, step, case) -> None:
    """``wear/regions/<group | wheel id>``: the law's volume of the step in the wear-map
    regions k1..k4 (Archard) or the USFD bands (m³; group: mean per wheel), and the
    pressure the map used."""
    w.attrs["pressure"] = step.pressure
    reg = w.create_group("regions")
    law = getattr(case.wear, "law", "archard")
    names = list(WEAR_REGIONS) if law == "archard" else [*USFD_BANDS, "unused"]
    reg.attrs["regions"] = names
    what = "wear-map region" if law == "archard" else "USFD band"
    region = _scale(reg, "region", np.arange(1, len(names) + 1), "1",
                    f"{what}: 1..4 = " + ", ".join(names))
    long_name = ("Archard's volume of the step in each wear-map region" if law == "archard"
                 else "the USFD law's volume of the step in each band")
    for key in (*GROUPS, *WHEEL_IDS):
        _dataset(reg, key, step.region_volume[key], "m^3", long_name, (region,))


def completed_steps(path: str | Path) -> list[int]:
    """Indices of the steps stored in a run file."""
    with h5py.File(path, "r") as f:
        return sorted(int(k) for k, v in f["steps"].items() if v.attrs.get("complete", False))


def read_run_state(path: str | Path, case) -> tuple[dict[str, Profile], list[int]]:
    """Profiles after the last completed step and the completed steps, for ``--resume``.

    The file must have been made by the same version from the same case (after
    ``--set``; only ``run.steps`` and ``run.output`` may differ, to extend a run);
    otherwise resuming would mix two predictions.
    """

    path = Path(path)
    try:
        return _run_state(path, case)
    except KeyError as exc:  # a run file without a group or attribute it must hold
        raise InputError(f"damaged or incomplete run file ({exc.args[0] if exc.args else exc})",
                         file=str(path), expected="the file of an interrupted wearsim run") \
            from None


def _run_state(path: Path, case) -> tuple[dict[str, Profile], list[int]]:
    with open_run_file(path) as f:
        if f.attrs.get("format") != RUN_FORMAT:
            raise InputError("not a wearsim run file", file=str(path),
                             expected="the file of an interrupted wearsim run")
        if f.attrs["software"] != f"wearsim {__version__}":
            raise InputError(f"made by {f.attrs['software']}", file=str(path),
                             expected=f"a file of wearsim {__version__} to resume")
        stored = _without_run_length(yaml.safe_load(f["case"].attrs["yaml"]))
        current = _without_run_length(yaml.safe_load(yaml.safe_dump(case.document)))
        if stored != current:
            raise InputError("the file was made from a different case or settings ("
                             + describe_differences(stored, current) + ")", file=str(path),
                             expected="the same case and --set values as the stored run")
        done = sorted(int(k) for k, v in f["steps"].items() if v.attrs.get("complete", False))
        source = f["steps"][step_name(done[-1])]["profiles"] if done else f["profiles_initial"]
        profiles = {g: read_profile_group(source[g]) for g in GROUPS}
    return profiles, done


@dataclasses.dataclass(frozen=True)
class StoredStep:
    """A completed step of a run file, as a resumed run rebuilds it (``run.step_lookback``)."""

    index: int
    profiles_before: dict[str, Profile]
    scale: float       # distance / simulated distance
    limited_by: str
    dropped: int
    retakes: int
    approach_until: float = np.nan  # the approach in force after it (study.stepping), m
    approach_floor: float = np.nan
    approach_engaged: int = 0  # 1: the steps are held towards it


def read_last_steps(path: str | Path, count: int) -> tuple[StoredStep, ...]:
    """The last ``count`` completed steps of a run file, with the profiles each started from."""
    if count <= 0:
        return ()
    with h5py.File(path, "r") as f:
        done = sorted(int(k) for k, v in f["steps"].items() if v.attrs.get("complete", False))
        out = []
        for i in done[-count:]:
            source = f["steps"][step_name(i - 1)]["profiles"] if i > 1 else f["profiles_initial"]
            a = f["steps"][step_name(i)].attrs
            out.append(StoredStep(i, {g: read_profile_group(source[g]) for g in GROUPS},
                                  float(a["scale"]), str(a["limited_by"]),
                                  int(a.get("dropped", 0)), int(a.get("retakes", 0)),
                                  float(a.get("approach_until", np.nan)),
                                  float(a.get("approach_floor", np.nan)),
                                  int(a.get("approach_engaged", 0))))
    return tuple(out)


def held_steps(path: str | Path, default: int) -> int:
    """How many steps a run held in memory after the last completed step of its file (its
    ``rebuild`` attribute: a resumed run simulates them again); ``default`` for a file
    without it."""
    with h5py.File(path, "r") as f:
        done = sorted(int(k) for k, v in f["steps"].items() if v.attrs.get("complete", False))
        if not done:
            return default
        return int(f["steps"][step_name(done[-1])].attrs.get("rebuild", default))


def step_distances(path: str | Path) -> list[float]:
    """The distance (m) of each completed step of a run file, in step order."""
    with h5py.File(path, "r") as f:
        done = sorted(int(k) for k, v in f["steps"].items() if v.attrs.get("complete", False))
        return [float(f["steps"][step_name(i)].attrs["distance"]) for i in done]


def write_run_end(path: str | Path, stopped_by: str, distance: float, limits,
                  crossing=None) -> None:
    """Why and where the run ended (``run_end``), and the mileage to the limit crossed.

    ``limits`` (:class:`wearsim.study.limits.Limits`) are stored with it (NaN: none);
    ``crossing`` (:class:`wearsim.study.limits.Crossing` or None) gives the interpolated
    ``reprofiling_distance``; without one it is NaN (no limit reached).
    """
    path = Path(path)
    with hdf5_output(path, base=path) as f:
        write_run_end_into(f, stopped_by, distance, limits, crossing)


def write_run_end_into(f: h5py.File, stopped_by: str, distance: float, limits,
                       crossing=None) -> None:
    """The ``run_end`` group of :func:`write_run_end` in an open (or in-memory) run file."""
    if "run_end" in f:
        del f["run_end"]
    g = f.create_group("run_end")
    g.attrs["stopped_by"] = stopped_by
    g.attrs["limits_source"] = limits.source
    names = {"Sd_min": "smallest flange thickness Sd", "Sh_max": "largest flange height Sh",
             "qR_min": "smallest flange slope qR", "conicity_max": "largest equivalent conicity",
             "conicity_amplitude": "amplitude of the conicity limit"}
    for name, long_name in names.items():
        value = getattr(limits, name)
        _scalar(g, name, math.nan if value is None else value,
                "1" if name == "conicity_max" else "m", long_name)
    reprofiling = math.nan if crossing is None else crossing.distance
    _scalar(g, "distance", distance, "m", "running distance reached")
    _scalar(g, "reprofiling_distance", reprofiling, "m",
            "mileage at which the first reprofiling limit was crossed")
    if crossing is not None:
        g.attrs["limit"] = crossing.describe()
        g.attrs["measure"], g.attrs["group"] = crossing.measure, crossing.group
        _scalar(g, "limit_value", crossing.limit, "1" if crossing.measure == "conicity" else "m",
                "the limit crossed")


def _scalar(group: h5py.Group, name: str, value: float, unit: str, long_name: str) -> None:
    """A scalar dataset with wearsim's ``unit`` and the netCDF ``units`` and ``long_name``."""
    ds = group.create_dataset(name, data=float(value))
    ds.attrs["unit"] = unit
    if unit not in _NO_UNITS:
        ds.attrs["units"] = unit
    ds.attrs["long_name"] = long_name


def read_run_end(path: str | Path) -> dict[str, Any] | None:
    """The ``run_end`` record of a run file (distances in m), or None if it has none."""
    with h5py.File(path, "r") as f:
        if "run_end" not in f:
            return None
        g = f["run_end"]
        return {"stopped_by": str(g.attrs["stopped_by"]),
                "limits_source": str(g.attrs["limits_source"]),
                "limit": str(g.attrs.get("limit", "")),
                "distance": float(g["distance"][()]),
                "reprofiling_distance": float(g["reprofiling_distance"][()]),
                **{k: float(g[k][()]) for k in ("Sd_min", "Sh_max", "qR_min", "conicity_max",
                                                  "conicity_amplitude") if k in g}}


def flatten(document: Any, prefix: str = "") -> dict[str, Any]:
    """A nested case document as ``{"wear.m": 24, "track.0.radius": 500, ...}``."""
    if isinstance(document, dict) and document:
        out: dict[str, Any] = {}
        for key, value in document.items():
            out.update(flatten(value, f"{prefix}{key}."))
        return out
    if isinstance(document, list) and document and all(isinstance(v, dict) for v in document):
        out = {}
        for i, value in enumerate(document):
            out.update(flatten(value, f"{prefix}{i}."))
        return out
    return {prefix[:-1]: document}


def describe_differences(stored: dict, current: dict, limit: int = 3) -> str:
    """``wear.m: 8 in the file, 16 now; ...``: the settings in which two case documents
    differ (a field absent from one of them is its default there)."""
    a, b = flatten(stored), flatten(current)
    keys = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
    shown = [f"{k}: {_text(a.get(k))} in the file, {_text(b.get(k))} now" for k in keys[:limit]]
    if len(keys) > limit:
        shown.append(f"{len(keys) - limit} more")
    return "; ".join(shown) or "the documents differ"


def _text(value: Any) -> str:
    return "not set" if value is None else repr(value)


def _without_run_length(document: dict) -> dict:
    run = dict(document.get("run") or {})
    run.pop("steps", None)
    run.pop("output", None)
    run.pop("workers", None)  # how many processes simulate the sections: the same numbers
    until = dict(run.pop("until", None) or {})
    until.pop("distance", None)  # a run may be extended to a longer distance
    if until:
        run["until"] = until
    return {**document, "run": run}


def open_run_file(path: str | Path) -> h5py.File:
    """A run file opened for reading; InputError when it is none."""
    path = Path(path)
    try:
        f = h5py.File(path, "r")
    except OSError:
        raise InputError("not a readable HDF5 result file", file=str(path),
                         expected="a file written by wearsim run") from None
    if "steps" not in f:
        f.close()
        raise InputError("not a wearsim run file", file=str(path),
                         expected="a file written by wearsim run")
    return f


@dataclasses.dataclass(frozen=True)
class RunTotals:
    """A run file's wear summed over its complete steps (1..``steps`` at most)."""

    steps: int
    y: np.ndarray                       # lateral position on the wheel, m
    depth: dict[str, np.ndarray]        # group or wheel id -> summed radial depth, m
    volume: dict[str, float]            # group (mean per wheel) or wheel id -> m³
    distance: float                     # m, the steps' running distance
    wall_time: float                    # s, the steps' computing time (NaN if not stored)
    model: str
    parameters: dict[str, Any]
    distances: tuple[float, ...] = ()   # m, of each step, in order


def run_wear_totals(path: str | Path | h5py.File, steps: int | None = None) -> RunTotals:
    """Worn depth and volume of a run file (a path, or an open file) summed over its steps
    (all complete steps, or those up to ``steps``), with the steps' distance and wall time
    and the parameters."""
    import contextlib
    import math

    from wearsim.wear.postprocess import sum_on_grid

    opened = contextlib.nullcontext(path) if isinstance(path, h5py.File) else open_run_file(path)
    with opened as f:
        done = sorted(int(k) for k, v in f["steps"].items() if v.attrs.get("complete", False))
        if steps is not None:
            done = [i for i in done if i <= steps]
        groups = [f["steps"][step_name(i)] for i in done]
        keys = (*GROUPS, *WHEEL_IDS)
        volume = {k: math.fsum(float(g["wear"].attrs[f"volume_{k}"]) for g in groups)
                  for k in GROUPS}
        volume.update({w: math.fsum(float(g["wear/wheels"][w].attrs["volume"]) for g in groups)
                       for w in WHEEL_IDS})
        if groups:
            grids = [g["wear/y"][()] for g in groups]
            y = grids[0]
            depth = {k: sum_on_grid(grids, [g["wear"][f"depth_{k}"][()] if k in GROUPS
                                            else g["wear/wheels"][k][()] for g in groups])
                     for k in keys}
        else:
            y = np.zeros(0)
            depth = {k: np.zeros(0) for k in keys}
        return RunTotals(
            steps=len(done), y=y, depth=depth, volume=volume,
            distance=math.fsum(float(g.attrs["distance"]) for g in groups),
            wall_time=math.fsum(float(g.attrs.get("wall_time", math.nan)) for g in groups),
            model=str(f.attrs.get("wear_model", "")),
            parameters={k: _attr_value(v) for k, v in f["parameters"].attrs.items()}
            if "parameters" in f else {},
            distances=tuple(float(g.attrs["distance"]) for g in groups))


def _attr_value(value: Any) -> Any:
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray):
        return [_attr_value(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        return value.item()
    return value
