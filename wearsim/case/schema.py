"""The case file: its schema, defaults, loading, inheritance and overrides.

A case is a YAML mapping with the sections ``vehicle``, ``track``, ``profiles``,
``contact``, ``geometry``, ``simulation``, ``wear`` and ``run``. Every field is
declared once below as a dataclass field, with its default (from docs/methods.md),
its unit and its admissible range; :func:`load_case` validates a file against
these declarations and returns plain frozen dataclasses.

Units are SI (m, N, Pa, s, rad) except ``simulation.speed`` (km/h, as railway
engineers state it) and the rail inclination (a ratio such as ``1:30``).

A case may start with ``extends: base.yaml`` (a path relative to the case file):
the base case is read first and the case's own values replace it key by key.
``--set section.key=value`` overrides (see :func:`apply_overrides`) come last.

YAML is read with a ``yaml.SafeLoader`` (no object construction) that keeps
ratios such as ``1:40`` as text.
"""

from __future__ import annotations

import dataclasses
import math
import re
import types
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, get_args, get_origin

import yaml

from wearsim.errors import InputError


def _f(default: Any, doc: str, unit: str = "", *, ge: float | None = None,
       gt: float | None = None, le: float | None = None, lt: float | None = None) -> Any:
    """A schema field: default, documentation, unit and bounds in one place."""
    meta = {"doc": doc, "unit": unit, "ge": ge, "gt": gt, "le": le, "lt": lt}
    if isinstance(default, list):
        return field(default_factory=lambda: list(default), metadata=meta)
    return field(default=default, metadata=meta)


# --------------------------------------------------------------------------------------
# Schema.  Field names are the users' language: the method's own parameter names
# (dy, L_sample, m, n, Nintx, Ninty, Fminx, ...) are kept as the method writes them.
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class VehicleSpec:
    file: str = _f("coach.yaml", "vehicle data file (masses, inertias, suspension), relative "
                   "to the case file")


@dataclass(frozen=True)
class IrregularitySpec:
    model: Literal["none", "erri_low", "erri_high"] = _f(
        "none", "track irregularity spectrum (ERRI B176 low/high level), or none for ideal track")
    seed: int = _f(0, "seed of the random generator (same seed, same track)", ge=0)
    wavelength_min: float = _f(3.0, "shortest irregularity wavelength", "m", ge=0.5)
    wavelength_max: float = _f(150.0, "longest irregularity wavelength", "m", gt=0, le=1e4)


@dataclass(frozen=True)
class TrackSpec:
    radius: float | None = _f(None, "radius of the circular curve; null for tangent track", "m",
                              ge=100.0, le=1.0e5)
    direction: Literal["right", "left"] = _f("right", "direction of the curve")
    cant: float = _f(0.0, "cant (superelevation) in the circular curve", "m", ge=0.0, le=0.2)
    length: float = _f(280.0, "total simulated length", "m", gt=0.0, le=1.0e5)
    lead_in: float = _f(20.0, "tangent before the entry transition", "m", ge=0.0)
    transition_in: float = _f(50.0, "entry transition (clothoid, linear cant ramp)", "m", ge=0.0)
    transition_out: float = _f(50.0, "exit transition", "m", ge=0.0)
    lead_out: float = _f(10.0, "tangent after the exit transition", "m", ge=0.0)
    gauge: float = _f(1.435, "track gauge", "m", ge=1.0, le=1.7)
    gauge_depth: float = _f(0.014, "depth below the rail top at which the gauge is measured", "m",
                            ge=0.0, le=0.03)
    network_length: float | None = _f(
        None, "network length this section stands for (weights several sections)", "m", gt=0.0)
    speed: float | None = _f(None, "speed on this section; null = simulation.speed", "km/h",
                             gt=0.0, le=500.0)
    friction: float | None = _f(None, "coefficient of friction on this section; null = "
                                "contact.friction", ge=0.0, le=1.5)
    irregularities: IrregularitySpec = field(default_factory=IrregularitySpec)

    @property
    def circular_length(self) -> float:
        """Length of the circular part (zero for tangent track)."""
        if self.radius is None:
            return 0.0
        return self.length - self.lead_in - self.transition_in - self.transition_out - self.lead_out


@dataclass(frozen=True)
class ProfilesSpec:
    wheel: str = _f("S1002", "wheel profile: built-in name or profile file")
    rail: str = _f("UIC60", "rail profile: built-in name or profile file (uninclined)")
    rail_inclination: str = _f("1:30", "rail inclination towards the track centre, e.g. 1:40")
    nominal_radius: float = _f(0.46, "nominal rolling radius r0 at the running circle", "m",
                               ge=0.2, le=0.7)
    flange_back_distance: float = _f(1.360, "distance between the flange backs of a wheelset", "m",
                                     ge=1.0, le=1.7)
    running_circle_offset: float = _f(0.070, "running circle distance from the flange back", "m",
                                      ge=0.03, le=0.1)


@dataclass(frozen=True)
class ContactSpec:
    friction: float = _f(0.5, "coefficient of friction mu", ge=0.0, le=1.5)
    youngs_modulus: float = _f(210e9, "Young's modulus E of wheel and rail steel", "Pa",
                               gt=1e9, le=1e12)
    poisson_ratio: float = _f(0.28, "Poisson's ratio nu of wheel and rail steel", ge=0.0, le=0.5)
    m: int = _f(12, "FASTSIM strips (lateral) for the creep forces in the dynamics (12: within "
                "0.4 % of mu N of the converged forces)", ge=1, le=400)
    n: int = _f(12, "FASTSIM cells per strip (rolling direction) in the dynamics", ge=1, le=400)
    bound: Literal["parabolic", "elliptic"] | None = _f(
        None, "traction bound; null: the method's own (parabolic for fastsim, elliptic for "
        "fastrip)")
    method: Literal["fastsim", "fastrip"] = _f("fastsim", "tangential contact method")
    creep_forces: Literal["direct", "table"] = _f(
        "table", "creep forces in the dynamics: table (the method's totals from a "
        "precomputed table of the normalised creepages, within 1 % of mu N of direct, wear "
        "volumes within 0.5 %) or direct (the method on its m x n cells at every contact "
        "point and step); the wear always uses the direct cell field; docs/methods.md §6")
    normal: Literal["hertz", "kp", "elastic_strips"] = _f(
        "elastic_strips", "normal contact method: elastic_strips (non-Hertzian patches from "
        "the real profiles, strips coupled by the elastic half-space, within CONTACT's "
        "patches; about 1.5 s of tables per pair of profiles), kp (Kik-Piotrowski's "
        "non-Hertzian patches) or hertz (an ellipse at each rigid contact point, as the "
        "published method and the shipped study cases); docs/methods.md §19")
    max_points: int = _f(3, "contact points tabulated per wheel", ge=1, le=3)
    max_separation: float = _f(
        0.5e-3, "largest normal gap at which a secondary contact point is tabulated", "m",
        gt=0.0, le=5e-3)


@dataclass(frozen=True)
class GeometrySpec:
    dy_max: float = _f(0.015, "largest lateral wheelset displacement tabulated", "m",
                       gt=0.0, le=0.03)
    dy_step: float = _f(5e-5, "step of the lateral displacement", "m", ge=1e-6, le=1e-3)
    profile_step: float = _f(1e-4, "sampling step of the profiles in the contact search", "m",
                             ge=1e-5, le=1e-3)
    conicity_amplitudes: list[float] = _f(
        [0.001, 0.0015, 0.002, 0.0025, 0.003, 0.0035, 0.004, 0.0045, 0.005, 0.0055, 0.006,
         0.0065, 0.007, 0.0075],
        "amplitudes of the EN 15302 equivalent conicity", "m")


@dataclass(frozen=True)
class SpinSpec:
    wheelset: int = _f(1, "wheelset 1..4 whose pitch (spin) velocity is prescribed", ge=1, le=4)
    slip_percent: float = _f(0.0, "Omega = -(1 + l/100) V / r0; + overspeed, - underspeed",
                             ge=-100.0, le=100.0)


@dataclass(frozen=True)
class SimulationSpec:
    speed: float = _f(150.0, "vehicle speed", "km/h", gt=0.0, le=500.0)
    time_step: float = _f(5e-4, "integration time step: every step of integrator heun, the "
                          "first of adaptive (heun on worn profiles in flange contact at 150 "
                          "km/h: 0.25 ms or less, docs/methods.md §4)", "s", ge=1e-6, le=0.01)
    output_step: float = _f(0.01, "output (history) time step", "s", gt=0.0, le=1.0)
    integrator: Literal["heun", "adaptive"] = _f(
        "adaptive", "time integration: Heun's method with steps sized by their local error "
        "(adaptive, docs/methods.md §4) or with fixed steps of time_step (heun)")
    tolerance: float = _f(3e-6, "integrator adaptive: local error allowed per step in every "
                          "displacement and angle (rad as m), and per 0.01 s in every velocity",
                          "m", ge=1e-9, le=1e-3)
    max_time_step: float = _f(2e-3, "integrator adaptive: the longest step", "s",
                              ge=1e-6, le=0.01)
    spin: list[SpinSpec] = _f([], "prescribed wheelset spin (the full-sliding cases, "
                              "docs/methods.md §13)")


@dataclass(frozen=True)
class WearSpec:
    model: Literal["jendel", "persson"] = _f("jendel", "wear pipeline")
    law: Literal["archard", "usfd"] = _f(
        "archard", "wear law: archard (Archard with Jendel's map, docs/methods.md §7) or usfd "
        "(the USFD Tγ/A function, §20)")
    hardness: float = _f(2.6e9, "hardness H of the softer material", "Pa", gt=0.0)
    k1: float = _f(350e-4, "wear coefficient, region p > pressure_limit * H", gt=0.0)
    k2: float = _f(5e-4, "wear coefficient, region v_slip < v_low", gt=0.0)
    k3: float = _f(35e-4, "wear coefficient, region v_low <= v_slip <= v_high", gt=0.0)
    k4: float = _f(5e-4, "wear coefficient, region v_slip > v_high", gt=0.0)
    pressure_limit: float = _f(0.8, "k1 applies above this fraction of H", gt=0.0)
    v_low: float = _f(0.2, "sliding velocity bound between regions k2 and k3", "m/s", gt=0.0)
    v_high: float = _f(0.7, "sliding velocity bound between regions k3 and k4", "m/s", gt=0.0)
    factor: float = _f(1.0, "factor on k for lubrication, braking or weather", gt=0.0)
    pressure: Literal["hertz", "traction_bound"] = _f(
        "hertz", "contact pressure of the wear map and Archard's law: hertz (Hertz's "
        "semi-ellipsoid on each cell) or traction_bound (the pressure of FASTSIM's bound, "
        "contact.bound)")
    dy: float = _f(5e-5, "pitch of the wheel grid of the Jendel pipeline", "m", ge=1e-6, le=1e-3)
    L_sample: float | None = _f(None, "running distance between wear samples; null = 2 pi r0",
                                "m", gt=0.0)
    m: int | None = _f(None, "FASTSIM strips in the wear calculation (null: 50 jendel, 16 persson)",
                       ge=1, le=400)
    n: int | None = _f(None, "FASTSIM cells per strip in the wear calculation (null: as m)",
                       ge=1, le=400)
    Nintx: int = _f(180, "Stat2 intervals of the lateral position", ge=1)
    Ninty: int = _f(4002, "Stat2 intervals of the wear rate", ge=2)
    Fminx: float = _f(-0.045, "Stat2 lateral axis start", "m")
    Fmaxx: float = _f(0.045, "Stat2 lateral axis end", "m")
    Fminy: float | None = _f(None, "Stat2 wear-rate axis start; null centres the first interval "
                             "on zero", "m^3/s")
    Fmaxy: float = _f(300e-9, "Stat2 wear-rate axis end (rates above are cut off)", "m^3/s", gt=0.0)
    filter: Literal["lpass2", "spline", "none"] = _f("lpass2", "smoothing of the depth")
    filter_wavelength: float = _f(0.005, "cut-off wavelength of the smoothing", "m", gt=0.0)
    ring_area_from_radius: bool = _f(False, "Persson: ring area 2 pi r(y) dx instead of 2 pi r0 dx")
    conserve_volume: bool = _f(False, "Persson: volume-conserving Stat2 binning")
    spread_over_patch: bool = _f(False, "Persson: spread the wear over the patch width")
    band: float = _f(0.04475, "half width of the studied band of the wheel (recorded; the "
                     "pipelines do not restrict the wear to it yet, so only this value is "
                     "accepted)", "m", gt=0.0)
    usfd_k_mild: float = _f(5.3, "USFD wheel: mild band K = k_mild Tγ/A (Lewis & Dwyer-Joyce "
                            "2004, R8T on UIC60 900A)", "ug/(m mm^2) per N/mm^2", ge=0.0)
    usfd_x_mild: float = _f(10.4, "USFD wheel: upper limit of the mild band", "N/mm^2", gt=0.0)
    usfd_k_severe: float = _f(55.0, "USFD wheel: severe band K", "ug/(m mm^2)", ge=0.0)
    usfd_x_severe: float = _f(77.2, "USFD wheel: upper limit of the severe band", "N/mm^2",
                              gt=0.0)
    usfd_k_cat: float = _f(61.9, "USFD wheel: catastrophic band K = k_cat Tγ/A + c_cat",
                           "ug/(m mm^2) per N/mm^2", ge=0.0)
    usfd_c_cat: float = _f(-4778.7, "USFD wheel: catastrophic band offset", "ug/(m mm^2)")
    rail_usfd_k_mild: float = _f(5.3, "USFD rail: mild band coefficient (default: the wheel's "
                                 "published function)", "ug/(m mm^2) per N/mm^2", ge=0.0)
    rail_usfd_x_mild: float = _f(10.4, "USFD rail: upper limit of the mild band", "N/mm^2",
                                 gt=0.0)
    rail_usfd_k_severe: float = _f(55.0, "USFD rail: severe band K", "ug/(m mm^2)", ge=0.0)
    rail_usfd_x_severe: float = _f(77.2, "USFD rail: upper limit of the severe band", "N/mm^2",
                                   gt=0.0)
    rail_usfd_k_cat: float = _f(61.9, "USFD rail: catastrophic band slope",
                                "ug/(m mm^2) per N/mm^2", ge=0.0)
    rail_usfd_c_cat: float = _f(-4778.7, "USFD rail: catastrophic band offset", "ug/(m mm^2)")
    density: float = _f(7850.0, "density of the wheel and rail steel (USFD mass to volume)",
                        "kg/m^3", gt=0.0)
    rail: bool = _f(False, "wear the rails too (docs/methods.md §21)")
    rail_dy: float = _f(1e-4, "pitch of the rail's lateral wear grid", "m", gt=0.0, le=1e-3)

    @property
    def strips(self) -> int:
        """FASTSIM strips in the wear calculation, with the model's default."""
        if self.m is not None:
            return self.m
        return 50 if self.model == "jendel" else 16

    @property
    def cells_per_strip(self) -> int:
        """FASTSIM cells per strip in the wear calculation, with the model's default."""
        return self.n if self.n is not None else self.strips

    @property
    def stat2_y_axis(self) -> tuple[float, float]:
        """(Fminy, Fmaxy); by default Fminy puts the first interval's centre at zero.

        With dY = (Fmaxy - Fminy)/(Ninty - 1) and the first centre Fminy + dY/2 = 0:
        Fminy = -Fmaxy / (2 Ninty - 3).
        """
        if self.Fminy is not None:
            return self.Fminy, self.Fmaxy
        return -self.Fmaxy / (2 * self.Ninty - 3), self.Fmaxy


@dataclass(frozen=True)
class UntilSpec:
    distance: float | None = _f(None, "stop when the running distance reaches this; null: "
                                "run.steps alone ends the run", "m", gt=0.0)
    limits: Literal["en15313", "none"] = _f(
        "en15313", "reprofiling limits: EN 15313 intervention values for the wheel diameter "
        "class (2 profiles.nominal_radius), or none; the fields below override them")
    Sd_min: float | None = _f(None, "smallest flange thickness Sd; null: from limits", "m",
                              gt=0.0)
    Sh_max: float | None = _f(None, "largest flange height Sh; null: from limits", "m", gt=0.0)
    qR_min: float | None = _f(None, "smallest flange slope measure qR; null: from limits", "m",
                              gt=0.0)
    conicity_max: float | None = _f(
        None, "largest equivalent conicity at conicity_amplitude (no default: opt-in)", gt=0.0)
    conicity_amplitude: float = _f(0.003, "amplitude of the conicity limit", "m", gt=0.0)


@dataclass(frozen=True)
class RunSpec:
    steps: int = _f(1, "number of wear steps (the most; run.until may stop the run before)",
                    ge=1, le=100000)
    step_length: Literal["simulated", "max_depth", "distance", "tonnage", "robust"] = _f(
        "simulated", "distance a step stands for: the simulated length, the length that makes "
        "the deepest wear equal max_depth, step_distance, the passes of step_tonnage, or "
        "robust (smoothed group depth and Sd/qR change, bounded growth; docs/methods.md §10)")
    max_depth: float = _f(1e-4, "deepest wear per step (step_length = max_depth or robust)", "m",
                          gt=0.0)
    step_distance: float | None = _f(None, "distance per step (step_length = distance)", "m",
                                     gt=0.0)
    step_tonnage: float | None = _f(None, "traffic per step (step_length = tonnage): the "
                                    "vehicle passes this gross tonnage over every section",
                                    "MGT", gt=0.0)
    max_change: float = _f(1e-4, "largest fall of Sd or qR per step (step_length = robust; "
                           "a rise is held to max_rise)", "m", gt=0.0)
    max_rise: float = _f(5e-6, "largest rise of Sd or qR per step (step_length = robust): the "
                         "tread wearing below the flange's measuring point lifts them; held "
                         "small, they fall smoothly", "m", gt=0.0)
    depth_window: float = _f(0.002, "width of the moving average of the group depth whose "
                             "maximum is held to max_depth (step_length = robust)", "m", ge=0.0)
    step_min: float = _f(1e3, "shortest step (step_length = robust)", "m", gt=0.0)
    step_max: float = _f(1e7, "longest step (step_length = robust)", "m", gt=0.0)
    step_growth: float = _f(2.0, "largest ratio of a step's distance to the previous one's, "
                            "and of the previous one's to a step shortened by the depth "
                            "(step_length = robust; 1 after a retaken step)", ge=1.0)
    step_first: float = _f(2e3, "longest first step (step_length = robust): new profiles run "
                           "in, their wear rate falls several-fold in the first 100 km, and "
                           "the steps then lengthen by at most step_growth", "m", gt=0.0)
    step_lookback: int = _f(6, "how many of the latest steps may be taken again, shorter, "
                            "when the next step must be shorter than the last / step_growth "
                            "(its wear rate jumped; step_length = robust; 0: never)",
                            ge=0, le=100)
    directions: Literal["one", "both"] = _f(
        "one", "running directions: one, or both (the leading wheelset alternates: each step "
        "stands for equal running each way)")
    until: UntilSpec = field(default_factory=UntilSpec)
    output: str | None = _f(None, "result file (HDF5); null = <case name>.h5")
    keep_history: Literal["all", "last", "none"] = _f(
        "all", "time histories kept in the result file: of every step, of the last step only "
        "(written when the run ends, also by a failure or an interruption; a long run's "
        "file stays small), or none")
    workers: int | None = _f(
        None, "processes that simulate the track sections of a wear step at the same time "
        "(same numbers as one after another); null: one per section, up to the machine's "
        "cores", ge=1, le=1024)


@dataclass(frozen=True)
class Case:
    """A validated case. ``source`` is the case file; ``document`` the merged YAML as run."""

    name: str
    source: Path
    vehicle: VehicleSpec
    track: tuple[TrackSpec, ...]
    profiles: ProfilesSpec
    contact: ContactSpec
    geometry: GeometrySpec
    simulation: SimulationSpec
    wear: WearSpec
    run: RunSpec
    document: dict = field(repr=False, compare=False)
    # the file that wrote each field (resolved), for paths relative to that file
    origins: Mapping[str, str] = field(default_factory=dict, repr=False, compare=False)
    # every case file read: the case and its bases (``extends``), resolved
    files: tuple[Path, ...] = field(default=(), repr=False, compare=False)

    @property
    def speed(self) -> float:
        """Vehicle speed in m/s."""
        return self.simulation.speed / 3.6

    def resolve_path(self, relative: str, field_path: str | None = None) -> Path:
        """A path named in the case, relative to the folder of the file that wrote the field
        ``field_path`` (a base case's own paths are relative to the base case); the case
        file's folder for a default, a ``--set`` value or without ``field_path``."""
        path = Path(relative).expanduser()
        if path.is_absolute():
            return path
        writer = self.origins.get(field_path or "", "--set")
        folder = self.source.parent if writer == "--set" else Path(writer).parent
        return folder / path

    def field_source(self, field_path: str) -> str:
        """The file that wrote a field (``<case> (--set)`` for an override), for messages."""
        writer = self.origins.get(field_path)
        if writer == "--set":
            return f"{self.source} (--set)"
        return writer or str(self.source)


_SECTIONS: dict[str, type] = {
    "vehicle": VehicleSpec,
    "track": TrackSpec,
    "profiles": ProfilesSpec,
    "contact": ContactSpec,
    "geometry": GeometrySpec,
    "simulation": SimulationSpec,
    "wear": WearSpec,
    "run": RunSpec,
}
_TOP_KEYS = {"extends", "name", *_SECTIONS}


# --------------------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------------------


class _SafeLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that reads ``1:40`` as the text of a ratio and ``1e-6`` as a number.

    YAML 1.1 would read the first as the sexagesimal integer 100 (a trap for rail
    inclinations written without quotes) and the second as text.
    """


_SafeLoader.yaml_implicit_resolvers = {
    key: list(value) for key, value in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_RATIO = re.compile(r"^[0-9]+:[0-9]+$")
_EXPONENT_FLOAT = re.compile(r"^[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)[eE][-+]?[0-9]+$")
for _first in "-+.0123456789":
    _resolvers = _SafeLoader.yaml_implicit_resolvers.setdefault(_first, [])
    _resolvers.insert(0, ("tag:yaml.org,2002:float", _EXPONENT_FLOAT))  # 1e-6 (YAML 1.1: text)
    if _first.isdigit():
        _resolvers.insert(0, ("tag:yaml.org,2002:str", _RATIO))


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False):
    """A mapping that refuses a key given twice (YAML would keep the last silently)."""
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        if isinstance(key, list | dict):
            continue  # unhashable: left to the default constructor's own error
        line = key_node.start_mark.line + 1
        if key in seen:
            raise _DuplicateKey(key, seen[key], line)
        seen[key] = line
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


class _DuplicateKey(yaml.YAMLError):
    def __init__(self, key: Any, first: int, line: int):
        super().__init__(f"key '{key}' given twice (lines {first} and {line})")
        self.problem = f"key '{key}' given twice (first on line {first})"
        self.problem_mark = type("Mark", (), {"line": line - 1})()


_SafeLoader.construct_mapping = _construct_mapping  # type: ignore[method-assign]


def _yaml_load(text: str) -> Any:
    return yaml.load(text, Loader=_SafeLoader)  # noqa: S506 - a SafeLoader subclass


def read_yaml(path: Path) -> dict:
    """Read one YAML mapping safely; errors name the file and line."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("file not found", file=str(path),
                         expected="an existing case file") from None
    except IsADirectoryError:
        raise InputError("is a folder", file=str(path), expected="a case file (YAML)") from None
    except UnicodeDecodeError:
        raise InputError("not a text file (UTF-8)", file=str(path),
                         expected="a case file (YAML)") from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", file=str(path)) from None
    try:
        data = _yaml_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or "invalid YAML"
        if isinstance(exc, _DuplicateKey):
            raise InputError(problem, file=str(path), line=line,
                             expected="each key once in a mapping") from None
        raise InputError(f"invalid YAML: {problem}", file=str(path), line=line) from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError("the file must hold a mapping of sections", file=str(path),
                         expected="keys such as track:, wear:")
    return data


def _merge(base: dict, child: dict, origin: dict, child_source: str, prefix: str = "") -> dict:
    """Deep merge: the child's values replace the base's, mapping by mapping."""
    out = dict(base)
    for key, value in child.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value, origin, child_source, path + ".")
        else:
            out[key] = value
            _set_origin(origin, path, value, child_source)
    return out


def _set_origin(origin: dict, path: str, value: Any, source: str) -> None:
    for known in [k for k in origin if k == path or k.startswith(path + ".")]:
        del origin[known]
    if isinstance(value, dict):
        for key, sub in value.items():
            _set_origin(origin, f"{path}.{key}", sub, source)
    else:
        origin[path] = source


def _read_with_extends(path: Path, origin: dict, chain: tuple[Path, ...] = (),
                       files: list[Path] | None = None) -> dict:
    path = path.resolve()
    if path in chain:
        raise InputError("'extends' forms a loop", file=str(chain[-1]), field="extends",
                         expected="a chain of base cases that ends")
    data = read_yaml(path)
    if files is not None:
        files.append(path)
    parent = data.pop("extends", None)
    if parent is None:
        _set_origin(origin, "", {}, str(path))
        origin.pop("", None)
        return _merge({}, data, origin, str(path))
    if not isinstance(parent, str):
        raise InputError(f"got {parent!r}", file=str(path), field="extends",
                         expected="a path to a base case file")
    base_path = Path(parent).expanduser()
    base_path = base_path if base_path.is_absolute() else path.parent / base_path
    if not base_path.exists():
        raise InputError(f"base case '{parent}' not found", file=str(path), field="extends",
                         expected="an existing case file")
    if not base_path.is_file():
        raise InputError(f"'{parent}' is not a file", file=str(path), field="extends",
                         expected="the path of a base case file (YAML)")
    base = _read_with_extends(base_path, origin, (*chain, path), files)
    unknown = sorted(set(base) - _TOP_KEYS)
    if unknown:  # e.g. a vehicle file given as a base case: name the base, not the case
        raise InputError(f"unknown section '{unknown[0]}' in the base case", file=str(base_path),
                         field=unknown[0], expected="a case file (sections "
                         + ", ".join(sorted(_TOP_KEYS - {"extends"})) + ")")
    return _merge(base, data, origin, str(path))


def parse_override(text: str) -> tuple[list[str], Any]:
    """Split ``section.key=value`` into the key path and the YAML-parsed value."""
    if "=" not in text:
        raise InputError(f"'{text}' has no '='", file="--set", expected="section.key=value")
    key, _, raw = text.partition("=")
    keys = [k for k in key.strip().split(".")]
    if len(keys) < 2 or any(not k for k in keys):
        raise InputError(f"'{key}' is not a field path", file="--set",
                         expected="section.key, e.g. wear.m=24")
    try:
        value = _yaml_load(raw) if raw.strip() else None
    except yaml.YAMLError:
        value = raw
    return keys, value


def apply_overrides(document: dict, overrides: Sequence[str], origin: dict | None = None) -> dict:
    """Apply ``--set section.key=value`` overrides (values are read as YAML scalars).

    With several track sections, ``track.radius=500`` sets every section and
    ``track.1.radius=500`` only the second.
    """
    doc = _deepcopy(document)
    for text in overrides:
        keys, value = parse_override(text)
        targets = [keys]
        tracks = doc.get("track")
        if keys[0] == "track" and isinstance(tracks, list) and not keys[1].isdigit():
            targets = [["track", str(i), *keys[1:]] for i in range(len(tracks))]
        if keys[0] == "track" and keys[1].isdigit() and not isinstance(tracks, list):
            raise InputError(f"the case has one track section, not a list ('{text}')",
                             file="--set", field=".".join(keys),
                             expected="track." + ".".join(keys[2:] or ["key"]) + "=value")
        for target in targets:
            node: Any = doc
            for i, key in enumerate(target[:-1]):
                node = _child(node, key, target[: i + 1])
            if not isinstance(node, dict):
                raise InputError("is not a section", file="--set", field=".".join(target[:-1]))
            node[target[-1]] = value
            if origin is not None:
                _set_origin(origin, ".".join(target), value, "--set")
    return doc


def _child(node: Any, key: str, path: list[str]) -> Any:
    if isinstance(node, list):
        try:
            return node[int(key)]
        except (ValueError, IndexError):
            raise InputError(f"no section '{key}'", file="--set", field=".".join(path),
                             expected=f"an index 0..{len(node) - 1}") from None
    if not isinstance(node, dict):
        raise InputError("is not a section", file="--set", field=".".join(path[:-1]))
    if key not in node or node[key] is None:
        node[key] = {}  # an unknown name is reported by the validation, with its path
    return node[key]


def _deepcopy(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _deepcopy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_deepcopy(v) for v in value]
    return value


def load_case(path: str | Path, overrides: Sequence[str] = ()) -> Case:
    """Read, merge (``extends``), override (``--set``) and validate a case file."""
    path = Path(path)
    origin: dict[str, str] = {}
    files: list[Path] = []
    document = _read_with_extends(path, origin, files=files)
    try:
        document = apply_overrides(document, overrides, origin)
    except InputError as exc:
        if exc.file != "--set":
            raise
        raise InputError(exc.detail, file=f"{path} (--set)", field=exc.field,
                         expected=exc.expected) from None
    case = validate_case(document, path, origin)
    return dataclasses.replace(case, files=tuple(files))


def validate_case(document: Mapping, path: Path, origin: Mapping[str, str] | None = None) -> Case:
    """Check a merged case document against the schema; return the :class:`Case`."""
    origin = origin or {}
    where = _Where(str(path), origin)
    unknown = sorted(set(document) - _TOP_KEYS)
    if unknown:
        where.fail(unknown[0], f"unknown section '{unknown[0]}'",
                   "one of " + ", ".join(sorted(_TOP_KEYS - {"extends"})))
    name = document.get("name", path.stem)
    if not isinstance(name, str) or not name:
        where.fail("name", f"got {name!r}", "a non-empty text")
    values: dict[str, Any] = {}
    for section, cls in _SECTIONS.items():
        raw = document.get(section, {})
        if section == "track" and isinstance(raw, list):
            if not raw:
                where.fail("track", "empty list of track sections", "at least one section")
            values[section] = tuple(_build(cls, item, f"track.{i}", where)
                                    for i, item in enumerate(raw))
        elif section == "track":
            values[section] = (_build(cls, raw, "track", where),)
        else:
            values[section] = _build(cls, raw, section, where)
    if "/" in name or "\\" in name or name.startswith(".") or "\0" in name:
        where.fail("name", f"got {name!r}", "a plain name (no '/', '\\', no leading '.'): "
                   "it names the output file in the current folder")
    case = Case(name=name, source=path.resolve(), document=_deepcopy(dict(document)),
                origins=dict(origin), **values)
    _check_consistency(case, where)
    return case


class _Where:
    """Names the file a field came from (a base case, the case itself, or --set)."""

    def __init__(self, path: str, origin: Mapping[str, str]):
        self.path = path
        self.origin = origin

    def fail(self, field_path: str, message: str, expected: str | None = None) -> typing.NoReturn:
        source = self.origin.get(field_path)
        if source is None:
            # a mapping: the file that wrote a field inside it
            inside = sorted(k for k in self.origin if k.startswith(field_path + "."))
            if inside:
                source = self.origin[inside[0]]
        if source is None:
            # a default: look for the nearest named ancestor
            parts = field_path.split(".")
            for i in range(len(parts) - 1, 0, -1):
                source = self.origin.get(".".join(parts[:i]))
                if source:
                    break
        if source == "--set":
            source = f"{self.path} (--set)"
        raise InputError(message, file=source or self.path, field=field_path, expected=expected)


def _build(cls: type, raw: Any, prefix: str, where: _Where) -> Any:
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        where.fail(prefix, f"got {_show(raw)}", "a mapping of fields")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    for key in raw:
        if key not in names:
            where.fail(f"{prefix}.{key}", f"unknown field '{key}'",
                       "one of " + ", ".join(sorted(names)))
    kwargs = {}
    for f in dataclasses.fields(cls):
        if f.name not in raw:
            continue
        kwargs[f.name] = _convert(raw[f.name], hints[f.name], f, f"{prefix}.{f.name}", where)
    return cls(**kwargs)


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _convert(value: Any, hint: Any, f: dataclasses.Field, path: str, where: _Where) -> Any:
    origin = get_origin(hint)
    args = get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        hint, origin, args = inner[0], get_origin(inner[0]), get_args(inner[0])
    if dataclasses.is_dataclass(hint):
        return _build(hint, value, path, where)
    if origin is Literal:
        if value not in args:
            where.fail(path, f"got {_show(value)}", "one of " + ", ".join(map(str, args)))
        return value
    if origin is list:
        if not isinstance(value, list):
            where.fail(path, f"got {_show(value)}", "a list")
        (item,) = args
        return [_convert(v, item, f, f"{path}.{i}", where) for i, v in enumerate(value)]
    if hint is bool:
        if not isinstance(value, bool):
            where.fail(path, f"got {_show(value)}", "true or false")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            else:
                where.fail(path, f"got {_show(value)}", _expect("an integer", f))
        _check_bounds(value, f, path, where, "an integer")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            where.fail(path, f"got {_show(value)}", _expect("a number", f))
        value = float(value)
        if not math.isfinite(value):
            where.fail(path, f"got {value}", _expect("a finite number", f))
        _check_bounds(value, f, path, where, "a number")
        return value
    if hint is str:
        if not isinstance(value, str) or not value:
            where.fail(path, f"got {_show(value)}", "a non-empty text")
        return value
    raise TypeError(f"schema type {hint!r} of {path} is not handled")  # programming error


def _expect(kind: str, f: dataclasses.Field) -> str:
    m = f.metadata
    parts = []
    if m.get("gt") is not None:
        parts.append(f"> {m['gt']:g}")
    if m.get("ge") is not None:
        parts.append(f">= {m['ge']:g}")
    if m.get("lt") is not None:
        parts.append(f"< {m['lt']:g}")
    if m.get("le") is not None:
        parts.append(f"<= {m['le']:g}")
    unit = f" {m['unit']}" if m.get("unit") else ""
    return kind + (" " + " and ".join(parts) if parts else "") + unit


def _check_bounds(value: float, f: dataclasses.Field, path: str, where: _Where, kind: str) -> None:
    m = f.metadata
    bad = ((m.get("gt") is not None and not value > m["gt"])
           or (m.get("ge") is not None and not value >= m["ge"])
           or (m.get("lt") is not None and not value < m["lt"])
           or (m.get("le") is not None and not value <= m["le"]))
    if bad:
        where.fail(path, f"got {value:g}", _expect(kind, f))


#: Largest sizes a case may ask for (about ten to a hundred times the defaults): beyond
#: them a run would take hours or exhaust the memory, so the case is refused up front.
LIMITS = {
    "geometry positions": 6001,          # lateral displacements of a contact table
    "time steps": 2_000_000,             # integration steps of one track section
    "dynamics cells": 10_000,            # contact.m x contact.n
    "wear cells": 40_000,                # wear.m x wear.n
    "Stat2 intervals": 20_000_000,       # wear.Nintx x wear.Ninty
    "wear samples": 200_000,             # wear samples of one track section (Jendel)
}


def _check_sizes(case: Case, where: _Where) -> None:
    """Refuse a case whose tables, time steps or grids would exceed :data:`LIMITS`."""
    g, s, c, w = case.geometry, case.simulation, case.contact, case.wear

    def refuse(path: str, what: str, size: float) -> None:
        where.fail(path, f"the run would need {size:.4g} {what} (limit {LIMITS[what]})",
                   "a coarser value that keeps the run within the limit")

    positions = 2 * math.floor(g.dy_max / g.dy_step + 1e-9) + 1
    if positions > LIMITS["geometry positions"]:
        refuse("geometry.dy_step", "geometry positions", positions)
    longest = max(t.length for t in case.track)
    steps = longest / case.speed / s.time_step
    if steps > LIMITS["time steps"]:
        refuse("simulation.time_step", "time steps", steps)
    if c.m * c.n > LIMITS["dynamics cells"]:
        refuse("contact.n", "dynamics cells", c.m * c.n)
    if w.strips * w.cells_per_strip > LIMITS["wear cells"]:
        refuse("wear.n" if w.n is not None else "wear.m", "wear cells",
               w.strips * w.cells_per_strip)
    if w.Nintx * w.Ninty > LIMITS["Stat2 intervals"]:
        refuse("wear.Ninty", "Stat2 intervals", w.Nintx * w.Ninty)
    if w.L_sample is not None and longest / w.L_sample > LIMITS["wear samples"]:
        refuse("wear.L_sample", "wear samples", longest / w.L_sample)


def _check_consistency(case: Case, where: _Where) -> None:
    """Checks that involve more than one field."""
    _check_sizes(case, where)
    for i, t in enumerate(case.track):
        prefix = "track" if len(case.track) == 1 else f"track.{i}"
        if t.radius is not None and t.circular_length < 0:
            where.fail(f"{prefix}.length",
                       f"{t.length:g} m is shorter than lead_in + transitions + lead_out "
                       f"({t.length - t.circular_length:g} m)",
                       "a length that leaves a circular part >= 0 m")
        if t.radius is None and t.cant != 0:
            where.fail(f"{prefix}.cant", f"got {t.cant:g} m on tangent track",
                       "0 on tangent track (radius null)")
        if t.irregularities.wavelength_max <= t.irregularities.wavelength_min:
            where.fail(f"{prefix}.irregularities.wavelength_max", "not above wavelength_min",
                       f"> {t.irregularities.wavelength_min:g} m")
        if len(case.track) > 1 and t.network_length is None:
            where.fail(f"{prefix}.network_length", "missing",
                       "the network length of each section when several are given")
    band = next(f for f in dataclasses.fields(type(case.wear)) if f.name == "band").default
    if case.wear.band != band:
        where.fail("wear.band", f"got {case.wear.band:g} m: the studied band is recorded, but "
                   "no pipeline restricts the wear to it yet", f"{band:g} m (or leave it out)")
    normal = case.contact.normal
    if normal != "hertz" and case.wear.rail:
        where.fail("wear.rail", "rail wear runs on Hertz contact only so far",
                   f"false with contact.normal = {normal}")
    if case.contact.method == "fastrip" and case.contact.bound == "parabolic":
        where.fail("contact.bound", "FaStrip is built on the Hertz pressure",
                   "elliptic (or null) with contact.method = fastrip")
    w = case.wear
    if w.Fmaxx <= w.Fminx:
        where.fail("wear.Fmaxx", f"got {w.Fmaxx:g} m, not above Fminx = {w.Fminx:g} m",
                   "Fmaxx > Fminx")
    fminy, fmaxy = w.stat2_y_axis
    if fmaxy <= fminy:
        where.fail("wear.Fmaxy", f"got {fmaxy:g}, not above Fminy = {fminy:g}", "Fmaxy > Fminy")
    if w.v_high <= w.v_low:
        where.fail("wear.v_high", f"got {w.v_high:g} m/s, not above v_low = {w.v_low:g} m/s",
                   "v_high > v_low")
    s = case.simulation
    ratio = s.output_step / s.time_step
    if abs(ratio - round(ratio)) > 1e-9 * ratio:
        where.fail("simulation.output_step", f"{s.output_step:g} s is not a whole number of "
                   f"time steps ({s.time_step:g} s)", "a multiple of simulation.time_step")
    seen = set()
    for i, spin in enumerate(s.spin):
        if spin.wheelset in seen:
            where.fail(f"simulation.spin.{i}.wheelset", f"wheelset {spin.wheelset} given twice",
                       "each wheelset at most once")
        seen.add(spin.wheelset)
    r = case.run
    if r.step_length == "robust" and r.step_max < r.step_min:
        where.fail("run.step_max", f"got {r.step_max:g} m", f">= run.step_min = {r.step_min:g} m")
    if r.step_length == "distance" and r.step_distance is None:
        where.fail("run.step_distance", "missing", "a distance in m when step_length = distance")
    if r.step_length == "tonnage" and r.step_tonnage is None:
        where.fail("run.step_tonnage", "missing", "a tonnage in MGT when step_length = tonnage")
    g = case.geometry
    if g.dy_step >= g.dy_max:
        where.fail("geometry.dy_step", f"got {g.dy_step:g} m", f"< dy_max = {g.dy_max:g} m")
    if any(a <= 0 or a > g.dy_max for a in g.conicity_amplitudes):
        where.fail("geometry.conicity_amplitudes", "an amplitude outside the tabulated range",
                   f"amplitudes > 0 and <= dy_max = {g.dy_max:g} m")
    p = case.profiles
    for key in ("wheel", "rail"):
        value = getattr(p, key)
        if not _is_builtin_profile(value) and not case.resolve_path(
                value, f"profiles.{key}").is_file():
            where.fail(f"profiles.{key}", f"'{value}' is neither a built-in profile nor an "
                       "existing file", "S1002 (wheel), UIC60/60E1 (rail), or a profile file")
    from wearsim.profiles.profile import parse_inclination  # local: keeps case loading light

    try:
        parse_inclination(p.rail_inclination)
    except InputError:
        where.fail("profiles.rail_inclination", f"got {p.rail_inclination!r}",
                   "a ratio such as 1:40, 1:30 or 1:20")


_BUILTIN_PROFILES = {"s1002", "uic60", "60e1"}


def _is_builtin_profile(name: str) -> bool:
    return name.strip().lower() in _BUILTIN_PROFILES


def schema_rows() -> list[tuple[str, str, str, str]]:
    """(field path, default, unit, description) for every field: docs/case.md's table."""
    rows = []

    def walk(cls: type, prefix: str) -> None:
        for f in dataclasses.fields(cls):
            path = f"{prefix}.{f.name}"
            default = f.default if f.default is not dataclasses.MISSING else (
                f.default_factory() if f.default_factory is not dataclasses.MISSING else None)
            if dataclasses.is_dataclass(default):
                walk(type(default), path)
                continue
            rows.append((path, "null" if default is None else str(default),
                         f.metadata.get("unit", ""), f.metadata.get("doc", "")))

    for section, cls in _SECTIONS.items():
        walk(cls, section)
    return rows


def schema_markdown() -> str:
    """The table of every case field in docs/case.md (regenerate it after a schema change)."""
    lines = ["| field | default | unit | meaning |", "|---|---|---|---|"]
    lines += [f"| `{path}` | {default} | {unit} | {doc} |"
              for path, default, unit, doc in schema_rows()]
    return "\n".join(lines)
