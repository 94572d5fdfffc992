"""Build the physical objects a case names: profiles, wheelset placement, contact tables.

This is the thin layer between the validated case (:mod:`wearsim.case.schema`) and the
physics modules, which take plain arguments and know nothing of YAML.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from pathlib import Path

from wearsim.case.schema import Case, _is_builtin_profile
from wearsim.contact.geometry import ContactTable, WheelsetOnTrack, contact_table, displacement_grid
from wearsim.contact.kp_tables import KPTable, kp_table
from wearsim.contact.wheelset import PATCH_METHODS
from wearsim.dynamics.model import (
    Model,
    PackedContact,
    StepControl,
    build_model,
    pack_contact,
)
from wearsim.dynamics.tables import PackedTable, pack_table
from wearsim.dynamics.track import DesignLine, Irregularities, make_irregularities
from wearsim.dynamics.vehicle import Vehicle, load_vehicle
from wearsim.errors import InputError
from wearsim.profiles.profile import Profile, builtin_profile, parse_inclination
from wearsim.wear.energy import UsfdLaw
from wearsim.wear.laws import WearMap
from wearsim.wear.pipelines import ContactMaterial
from wearsim.wear.postprocess import Stat2Axes


def load_profile(case: Case, kind: str) -> Profile:
    """The case's wheel or rail profile (``kind`` = "wheel" | "rail"): built-in name or file."""
    name = getattr(case.profiles, kind)
    if _is_builtin_profile(name):
        profile = _builtin_profile(str(name).strip().upper(), case.geometry.profile_step)
    else:
        from wearsim.profiles.files import read_profile

        profile = read_profile(case.resolve_path(name, f"profiles.{kind}"), kind=kind)
    if profile.kind != kind:
        raise InputError(f"'{name}' is a {profile.kind} profile",
                         file=case.field_source(f"profiles.{kind}"),
                         field=f"profiles.{kind}", expected=f"a {kind} profile")
    return profile


@functools.lru_cache(maxsize=8)
def _builtin_profile(name: str, step: float) -> Profile:
    """A built-in profile, made once per process: a wear step asks for its rail several times
    (profiles are immutable, so one object serves every caller)."""
    return builtin_profile(name, step=step)


def _vehicle(path: Path) -> Vehicle:
    """The vehicle file, read again only when it changed (its size or modification time)."""
    try:
        stat = path.stat()
    except OSError:
        return load_vehicle(path)  # its own message for a missing or unreadable file
    return _vehicle_read(str(path), stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=8)
def _vehicle_read(path: str, mtime_ns: int, size: int) -> Vehicle:
    return load_vehicle(path)


def load_case_vehicle(case: Case) -> Vehicle:
    """The case's vehicle (``vehicle.file``), checked against the case's wheelset data."""
    vehicle_file = case.resolve_path(case.vehicle.file, "vehicle.file")
    vehicle = _vehicle(Path(vehicle_file))
    w, prof = vehicle.wheelset, case.profiles
    for name, v_value, c_value in (
            ("nominal_radius", w.nominal_radius, prof.nominal_radius),
            ("flange_back_distance", w.flange_back_distance, prof.flange_back_distance)):
        if abs(v_value - c_value) > 1e-9:
            raise InputError(f"the vehicle's {v_value:g} m differs from the case's profiles."
                             f"{name} = {c_value:g} m", file=str(vehicle_file),
                             field=f"wheelset.{name}", expected="the same value in both")
    return vehicle


def input_files(case: Case) -> tuple:
    """Every file a case reads: its case files (with the bases), the vehicle file and the
    profile files. An output of the case must be none of them."""
    files = [*case.files, case.resolve_path(case.vehicle.file, "vehicle.file")]
    for kind in ("wheel", "rail"):
        name = getattr(case.profiles, kind)
        if not _is_builtin_profile(name):
            files.append(case.resolve_path(name, f"profiles.{kind}"))
    return tuple(files)


def check_inputs(case: Case) -> None:
    """Read and check everything the case names (vehicle, profiles) before any physics, so
    that bad input ends a run before it has computed or written anything."""
    load_case_vehicle(case)
    load_profile(case, "wheel")
    load_profile(case, "rail")


def wheelset_on_track(case: Case, section: int = 0) -> WheelsetOnTrack:
    """Placement of the case's wheelset on the track of one of its sections."""
    track = case.track[section]
    p = case.profiles
    return WheelsetOnTrack(
        gauge=track.gauge, gauge_depth=track.gauge_depth,
        rail_inclination=parse_inclination(p.rail_inclination),
        flange_back_distance=p.flange_back_distance,
        running_circle_offset=p.running_circle_offset, nominal_radius=p.nominal_radius)


def geometry_table(case: Case, wheels: tuple[Profile, Profile] | None = None,
                   section: int = 0, rails: tuple[Profile, Profile] | None = None
                   ) -> ContactTable:
    """Contact geometry table for the case (new wheels unless worn ``wheels`` are given).

    ``rails`` are worn (left, right) rails of the section (``wear.rail``), placed where the
    case's new rail is; by default the new rail on both sides.
    """
    if wheels is None:
        wheel = load_profile(case, "wheel")
        wheels = (wheel, wheel)
    rail = load_profile(case, "rail")
    g = case.geometry
    return contact_table(wheels, rails if rails is not None else (rail, rail),
                         wheelset_on_track(case, section),
                         displacement_grid(g.dy_max, g.dy_step), profile_step=g.profile_step,
                         max_points=case.contact.max_points,
                         max_separation=case.contact.max_separation,
                         rail_references=None if rails is None else (rail, rail))


def kp_tables(case: Case, tables: Sequence[ContactTable], wheels: Sequence[Profile],
              dy_range: tuple[float, float] | None = None) -> tuple[KPTable, ...]:
    """The Kik-Piotrowski patches (``contact.normal: kp``) of contact tables of the case's
    rail, ``wheels`` the wheel profile of each table; a table given twice is tabulated once.
    ``dy_range`` (lo, hi) [m]: only the nodes that cover these displacements
    (:func:`wearsim.contact.kp_tables.kp_table`); by default every node."""
    rail = load_profile(case, "rail")
    c = case.contact
    made: dict[int, KPTable] = {}
    for table, wheel in zip(tables, wheels, strict=True):
        if id(table) not in made:
            made[id(table)] = kp_table(table, (wheel, wheel), (rail, rail),
                                       youngs_modulus=c.youngs_modulus,
                                       poisson_ratio=c.poisson_ratio,
                                       epsilon=PATCH_METHODS[c.normal], dy_range=dy_range)
    return tuple(made[id(t)] for t in tables)


def wear_map(case: Case) -> WearMap:
    """Jendel's wear map of the case's ``wear`` section."""
    w = case.wear
    return WearMap(k1=w.k1, k2=w.k2, k3=w.k3, k4=w.k4, hardness=w.hardness,
                   pressure_limit=w.pressure_limit, v_low=w.v_low, v_high=w.v_high,
                   factor=w.factor)


def usfd_law(case: Case, body: str = "wheel") -> UsfdLaw:
    """The USFD Tγ/A function of the wheel (``body="wheel"``) or the rail (``"rail"``)."""
    w = case.wear
    pre = "usfd_" if body == "wheel" else "rail_usfd_"
    return UsfdLaw(k_mild=getattr(w, pre + "k_mild"), x_mild=getattr(w, pre + "x_mild"),
                   k_severe=getattr(w, pre + "k_severe"),
                   x_severe=getattr(w, pre + "x_severe"), k_cat=getattr(w, pre + "k_cat"),
                   c_cat=getattr(w, pre + "c_cat"), density=w.density, factor=w.factor)


def wear_law(case: Case, body: str = "wheel") -> WearMap | UsfdLaw:
    """The case's wear law (``wear.law``) for the wheel or the rail.

    Archard's map is the same for both bodies (one hardness, that of the softer body);
    the USFD function has its own coefficients for each.
    """
    if case.wear.law == "usfd":
        return usfd_law(case, body)
    return wear_map(case)


def section_speed(case: Case, section: int = 0) -> float:
    """Vehicle speed on one track section, m/s: its own ``speed`` or ``simulation.speed``."""
    own = case.track[section].speed
    return (own if own is not None else case.simulation.speed) / 3.6


def section_friction(case: Case, section: int = 0) -> float:
    """Coefficient of friction on one track section: its own or ``contact.friction``."""
    own = case.track[section].friction
    return own if own is not None else case.contact.friction


def material(case: Case, section: int = 0) -> ContactMaterial:
    """Friction (of the section), shear modulus, Poisson's ratio and traction bound."""
    c = case.contact
    G = c.youngs_modulus / (2.0 * (1.0 + c.poisson_ratio))
    bound = c.bound or ("parabolic" if c.method == "fastsim" else "elliptic")
    return ContactMaterial(friction=section_friction(case, section), shear_modulus=G,
                           poisson_ratio=c.poisson_ratio, parabolic=bound == "parabolic")


def stat2_axes(case: Case) -> Stat2Axes:
    """The Stat2 histogram axes of the case's Persson pipeline."""
    w = case.wear
    fminy, fmaxy = w.stat2_y_axis
    return Stat2Axes(Fminx=w.Fminx, Fmaxx=w.Fmaxx, Nintx=w.Nintx, Fminy=fminy, Fmaxy=fmaxy,
                     Ninty=w.Ninty)


def step_control(case: Case) -> StepControl | None:
    """The step control of the case's time integration (``simulation.integrator:
    adaptive``), None for fixed steps of ``simulation.time_step`` (``heun``)."""
    s = case.simulation
    if s.integrator == "heun":
        return None
    return StepControl(displacement=s.tolerance, max_step=s.max_time_step)


def packed_contact(case: Case, tables: Sequence[ContactTable],
                   kp: Sequence[KPTable] | None = None, packs: dict | None = None
                   ) -> PackedContact:
    """The contact tables of wheelsets 1..4 and their Kik-Piotrowski patches (``kp``, with
    ``contact.normal: kp``) packed with the case's material, for :func:`model_from_case`;
    ``packs`` the tables already packed (:func:`packed_table`), by ``id`` of the table."""
    c = case.contact
    return pack_contact(tables, c.youngs_modulus, c.poisson_ratio,
                        kp if c.normal in PATCH_METHODS else None, packs=packs)


def packed_table(case: Case, table: ContactTable) -> PackedTable:
    """One contact table packed for the kernel with the case's material."""
    c = case.contact
    return pack_table(table, c.youngs_modulus, c.poisson_ratio)


def model_from_case(case: Case, section: int = 0,
                    tables: ContactTable | Sequence[ContactTable] | None = None,
                    kp: Sequence[KPTable] | None = None,
                    packed: PackedContact | None = None) -> tuple[Model, Vehicle, float]:
    """Model, vehicle and duration (s) of one track section of a validated case.

    ``tables`` defaults to the case's geometry table for new wheels; the wear loop passes
    the tables of the current (worn) profiles, one or four (wheelsets 1..4). The carbody
    centre runs the section's length once at the section's speed, with its friction
    (each null: the case's ``simulation.speed`` and ``contact.friction``). With
    ``contact.normal: kp`` the Kik-Piotrowski tables ``kp`` of the tables (:func:`kp_tables`)
    are made here for new wheels; worn ``tables`` need theirs. ``packed``: the tables (and
    ``kp``) already packed (:func:`packed_contact`), shared by sections with the same tables.
    """
    vehicle = load_case_vehicle(case)
    track = case.track[section]
    setup = wheelset_on_track(case, section)
    line = DesignLine(radius=track.radius, cant=track.cant, length=track.length,
                      lead_in=track.lead_in, transition_in=track.transition_in,
                      transition_out=track.transition_out, lead_out=track.lead_out,
                      direction=track.direction, gauge=track.gauge,
                      b0=setup.running_circle_half_distance)
    irr = None
    spec = track.irregularities
    if spec.model != "none":
        level = "low" if spec.model == "erri_low" else "high"
        # the wheelsets run from -(c + a) to length + (c + a)
        reach = vehicle.carbody.semi_bogie_spacing + vehicle.bogie.semi_wheelbase
        irr = make_irregularities(track.length + 2 * reach, level, spec.seed,
                                  spec.wavelength_min, spec.wavelength_max)
        irr = Irregularities(s=irr.s - reach, lateral=irr.lateral, vertical=irr.vertical)
    c = case.contact
    V = section_speed(case, section)
    r0 = case.profiles.nominal_radius
    spin = {s.wheelset - 1: -(1.0 + s.slip_percent / 100.0) * V / r0
            for s in case.simulation.spin}
    if tables is None:
        tables = geometry_table(case, section=section)
        if c.normal in PATCH_METHODS and kp is None:
            kp = kp_tables(case, (tables,), (load_profile(case, "wheel"),))
    if c.normal in PATCH_METHODS and kp is None:
        raise ValueError(f"contact.normal = {c.normal}: the non-Hertzian tables of the given "
                         "contact tables are needed (kp_tables)")
    model = build_model(vehicle, tables, line, V, friction=section_friction(case, section),
                        youngs_modulus=c.youngs_modulus, poisson_ratio=c.poisson_ratio,
                        m=c.m, n=c.n, bound=c.bound, method=c.method, irregularities=irr,
                        spin=spin, kp=kp if c.normal in PATCH_METHODS else None,
                        creep_forces=c.creep_forces, packed=packed)
    return model, vehicle, track.length / V
