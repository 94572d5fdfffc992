"""The wear prediction loop (docs/methods.md §1): wear steps that change the profiles.

Each step takes the current wheel profiles (one for the outer wheelsets 1 and 4,
one for the inner wheelsets 2 and 3; docs/methods.md §2), builds their contact geometry
tables, simulates every track section of the case, computes the wear with the
case's pipeline (``wear.model``: ``jendel`` or ``persson``), scales it to the
distance the step stands for (``run.step_length``), removes it from the
profiles and records the profile metrics. This module is the thin layer that
chooses the models by name; the physics lives in the modules it calls.
"""

from __future__ import annotations

import dataclasses
import math
import multiprocessing
import os
import sys
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from wearsim.case.schema import Case
from wearsim.case.translate import (
    material,
    model_from_case,
    section_speed,
    stat2_axes,
    step_control,
    wear_law,
)
from wearsim.contact.geometry import ContactTable, table_conicity
from wearsim.contact.kp_tables import KPTable
from wearsim.conventions import (
    GROUPS,
    WHEEL_IDS,
    group_of_wheelset,
    wheelset_of,
)
from wearsim.dynamics.model import PackedContact, SimulationResult, UntabulatedNode, simulate
from wearsim.errors import InputError, PhysicsError
from wearsim.profiles.profile import FlangeMetrics, Profile, flange_metrics, worn_profile
from wearsim.study.network import both_directions
from wearsim.study.stepping import Approach, StepChoice, beside_jump, step_choice
from wearsim.wear.pipelines import KPContacts, WearResult, jendel_wear, persson_wear


@dataclass(frozen=True)
class SectionRun:
    """One track section simulated in one wear step, with the wear of both pipelines' input."""

    section: int
    simulation: SimulationResult
    wear: WearResult
    weight: float  # factor from this section's simulated distance to the distance it stands for


@dataclass(frozen=True)
class StepResult:
    """Everything one wear step produced; depths and volumes are for ``distance``."""

    index: int
    sections: tuple[SectionRun, ...]
    y: np.ndarray
    depth: dict[str, np.ndarray]          # wheel id and group name -> radial depth (m)
    volume: dict[str, float]              # per wheel and group (mean per wheel), m³
    archard_volume: dict[str, float]
    region_volume: dict[str, np.ndarray]  # per wheel and group: Archard volume in k1..k4, m³
    pressure: str                         # pressure of the wear map (wear.pressure)
    distance: float                       # running distance the step stands for, m
    scale: float                          # distance / simulated (network-weighted) distance
    profiles_before: dict[str, Profile]
    profiles_after: dict[str, Profile]
    metrics: dict[str, FlangeMetrics]     # of the worn profiles
    conicity: dict[str, np.ndarray]       # of the worn profiles at geometry.conicity_amplitudes
    tables_after: dict[int, dict[str, ContactTable]]  # of the worn profiles, per section
    rails: tuple | None = None            # wear.rail: SectionRail per section (study.railstep)
    limited_by: str = "simulated"         # what set the step's distance (study.stepping)
    proposed: float = np.inf              # the distance its own limits allowed, m
    longest_previous: float = np.inf      # the longest step before it within step_growth, m
    dropped: int = 0                      # steps run and dropped to retake it (lookback)
    retakes: int = 0                      # times it was retaken
    rebuild: int = 0                      # steps held after it (with it): a run resumed
    #                                       after it simulates them again (robust steps)
    # non-Hertzian tables of the step (each distinct one once): positions, and those whose
    # elastic-strip problem did not settle (KPTable.unsettled)
    contact_positions: int = 0
    contact_unsettled: int = 0
    contact_retabulated: int = 0  # 1: simulated again on tables of every node (step_contact)
    # each wheel group's smallest and largest wheelset displacement in the sections, m
    # (displaced_by): the nodes the next step's non-Hertzian tables cover
    displaced: dict[str, tuple[float, float]] | None = None
    # the wear's patches rebuilt at the simulated states (one per loaded wheel and sample),
    # and those whose elastic-strip problem did not settle (WearResult.details)
    wear_patches: int = 0
    wear_unsettled: int = 0
    # robust steps: the approach to a retake's jump in force for the steps after this one
    # (study.stepping.Approach; set by iter_steps), None where there is none
    approach: Approach | None = None


def wear_of(case: Case, sim: SimulationResult, wheels: dict[str, Profile],
            model: str | None = None, section: int = 0,
            kp: tuple[KPTable, ...] | None = None) -> WearResult:
    """The wear of one simulation (of track ``section``) by the named pipeline.

    ``model`` defaults to the case's ``wear.model``; the friction is the section's. ``kp``:
    the Kik-Piotrowski tables of wheelsets 1..4 the simulation ran on (``contact.normal:
    kp``), on whose patches the wear is then computed.
    """
    w = case.wear
    model = model or w.model
    common = dict(m=w.strips, n=w.cells_per_strip, cutoff_wavelength=w.filter_wavelength,
                  nominal_radius=case.profiles.nominal_radius, pressure=w.pressure,
                  kp=None if kp is None else KPContacts(kp, sim.wheelset_dy))
    law = wear_law(case)
    if model == "jendel":
        return jendel_wear(sim, wheels, material(case, section), law, L_sample=w.L_sample, dy=w.dy,
                           smoothing=w.filter, **common)
    if model == "persson":
        return persson_wear(sim, wheels, material(case, section), law, stat2_axes(case),
                            ring_area_from_radius=w.ring_area_from_radius,
                            conserve_volume=w.conserve_volume,
                            spread_over_patch=w.spread_over_patch, **common)
    raise ValueError(f"unknown wear model {model!r}")


def group_tables(case: Case, profiles: dict[str, Profile], section: int,
                 pool: Executor | None = None, rails: dict[str, Profile] | None = None
                 ) -> dict[str, ContactTable]:
    """Contact tables of the outer and inner wheel groups on one track section.

    Groups with the same profile object share one table. With a ``pool`` the
    tables are built in its processes at the same time (the same numbers). ``rails``
    are the section's worn left and right rails (``wear.rail``), by default the new rail.
    """
    from wearsim.case.translate import geometry_table

    pair = None if rails is None else (rails["left"], rails["right"])
    first = {g: next(h for h in GROUPS if profiles[h] is profiles[g]) for g in GROUPS}
    own = [g for g in GROUPS if first[g] == g]
    built = _each(pool, geometry_table, {g: (case, (profiles[g], profiles[g]), section, pair)
                                          for g in own})
    return {g: built[first[g]] for g in GROUPS}


def section_tables(case: Case, profiles: dict[str, Profile], pool: Executor | None = None,
                   rails: dict | None = None) -> dict[int, dict[str, ContactTable]]:
    """The group tables of every track section; sections that place the wheelset on the
    track alike (the same gauge and gauge depth) share them, since the table depends on
    nothing else of the section; with worn ``rails`` (per section and side) each section
    has its own."""
    from wearsim.case.translate import wheelset_on_track

    tables: dict[int, dict[str, ContactTable]] = {}
    for k in range(len(case.track)):
        if rails is not None:
            tables[k] = group_tables(case, profiles, k, pool, rails[k])
            continue
        same = [j for j in tables if wheelset_on_track(case, j) == wheelset_on_track(case, k)]
        tables[k] = tables[same[0]] if same else group_tables(case, profiles, k, pool)
    return tables


def wheelset_tables(tables: dict[str, ContactTable]) -> tuple[ContactTable, ...]:
    """The tables of wheelsets 1..4 from those of the wheel groups."""
    return tuple(tables[group_of_wheelset(i)] for i in (1, 2, 3, 4))


def simulate_section(case: Case, tables: tuple[ContactTable, ...], section: int,
                     progress: Callable[[float, float], None] | None = None,
                     kp: tuple[KPTable, ...] | None = None,
                     packed: PackedContact | None = None) -> SimulationResult:
    """Simulate one track section; ``progress(t, duration)`` (s) is called as it goes;
    ``kp`` the Kik-Piotrowski tables of ``tables`` (``contact.normal: kp``); ``packed``
    both as the kernel reads them, when already made (:class:`SectionContact`)."""
    from wearsim.study.warmup import wait_for_kernels

    wait_for_kernels()  # a first run's kernels, compiled in parallel with the contact tables
    model, _, duration = model_from_case(case, section, tables=tables, kp=kp, packed=packed)
    s = case.simulation
    tick = None if progress is None else (lambda t: progress(t, duration))
    return simulate(model, duration, s.time_step, s.output_step, progress=tick,
                    control=step_control(case))


class SectionContact(NamedTuple):
    """What the contact of one section's wheelsets 1..4 needs beyond the contact tables:
    their Kik-Piotrowski tables (``contact.normal: kp``, else None) and both packed for the
    kernel. Sections that share their contact tables share this (:func:`step_contact`)."""

    kp: tuple[KPTable, ...] | None
    packed: PackedContact


def simulate_and_wear(case: Case, tables: dict[str, ContactTable], section: int,
                      profiles: dict[str, Profile],
                      progress: Callable[[float, float], None] | None = None,
                      contact: SectionContact | None = None
                      ) -> tuple[SimulationResult, WearResult]:
    """The simulation of one track section and its wear by the case's pipeline;
    ``contact`` that of ``tables`` (:func:`step_contact`), made here when not given."""
    if contact is None:
        contact = step_contact(case, {section: tables}, profiles)[section]
    sim = simulate_section(case, wheelset_tables(tables), section, progress, kp=contact.kp,
                           packed=contact.packed)
    return sim, wear_of(case, sim, wheel_profiles(profiles), section=section, kp=contact.kp)


TABLE_MARGIN = 1.5e-3  # m: a step's non-Hertzian tables cover the wheelsets' displacements
#                        of the step before by this much more on either side (displaced_by)


def displaced_by(sections: tuple[SectionRun, ...]) -> dict[str, tuple[float, float]]:
    """The smallest and largest lateral displacement (m) of each wheel group's wheelsets
    relative to their rails over the sections' simulations (at their output steps)."""
    out = {}
    for g in GROUPS:
        columns = [i - 1 for i in (1, 2, 3, 4) if group_of_wheelset(i) == g]
        dy = np.concatenate([r.simulation.wheelset_dy[:, columns].ravel() for r in sections])
        out[g] = (float(dy.min()), float(dy.max()))
    return out


def step_contact(case: Case, tables: dict[int, dict[str, ContactTable]],
                 profiles: dict[str, Profile], pool: Executor | None = None,
                 displaced: dict[str, tuple[float, float]] | None = None
                 ) -> dict[int, SectionContact]:
    """The :class:`SectionContact` of every section of a wear step, made once per distinct
    contact table: sections that share their tables (:func:`section_tables`) share it. With
    a ``pool`` the distinct tables are packed (and their Kik-Piotrowski tables made) in its
    processes at the same time (the same numbers). ``displaced`` (:func:`displaced_by`, of
    the step before): the non-Hertzian tables cover only those displacements of their wheel
    groups, ``TABLE_MARGIN`` wider (a wheelset that goes further stops the simulation,
    :class:`~wearsim.dynamics.model.UntabulatedNode`); by default every node."""
    from wearsim.case.translate import kp_tables, packed_contact, packed_table

    distinct: dict[int, tuple[ContactTable, Profile]] = {}
    groups: dict[int, set[str]] = {}
    for own in tables.values():
        for g in GROUPS:
            distinct.setdefault(id(own[g]), (own[g], profiles[g]))
            groups.setdefault(id(own[g]), set()).add(g)
    packs = None
    if pool is not None and len(distinct) > 1:  # else packed below, as the sections need them
        packs = _each(pool, packed_table, {k: (case, t) for k, (t, _) in distinct.items()})
    made: dict[int, KPTable] = {}
    if case.contact.normal != "hertz":
        span = {k: None if displaced is None else
                (min(displaced[g][0] for g in groups[k]) - TABLE_MARGIN,
                 max(displaced[g][1] for g in groups[k]) + TABLE_MARGIN) for k in distinct}
        made = {k: v[0] for k, v in _each(pool, kp_tables, {
            k: (case, (t,), (w,), span[k]) for k, (t, w) in distinct.items()}).items()}
    out: dict[int, SectionContact] = {}
    shared: dict[int, SectionContact] = {}
    for k, own in tables.items():
        if id(own) not in shared:
            four = wheelset_tables(own)
            kp = tuple(made[id(t)] for t in four) if made else None
            shared[id(own)] = SectionContact(kp=kp, packed=packed_contact(case, four, kp,
                                                                          packs))
        out[k] = shared[id(own)]
    return out


def _each(pool: Executor | None, function: Callable, arguments: dict) -> dict:
    """``function(*args)`` for each key's arguments: in the pool's processes at the same time
    when there is a pool and more than one, else here; the results by key."""
    if pool is not None and len(arguments) > 1:
        jobs = {key: pool.submit(function, *args) for key, args in arguments.items()}
        return {key: job.result() for key, job in jobs.items()}
    return {key: function(*args) for key, args in arguments.items()}


def section_workers(case: Case) -> int:
    """How many processes simulate the sections of a wear step (``run.workers``).

    One for a single section, and one inside a process that is itself a worker (a
    sweep's run, a Dask worker), whose machine is already shared out.
    """
    sections = len(case.track)
    if sections == 1 or multiprocessing.parent_process() is not None:
        return 1
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, min(case.run.workers or cores or 1, sections))


@contextmanager
def single_threaded_blas() -> Iterator[None]:
    """BLAS and LAPACK on one thread inside the block (threadpoolctl).

    wearsim computes in parallel by processes (``run.workers``, sweeps). The elastic
    strips' LU solves (up to about 160 unknowns, :mod:`wearsim.contact.elastic_strips`)
    took twice as long when OpenBLAS's own threads competed with the other processes for
    the cores. scipy's LAPACK, which the compiled kernels call, is loaded first so that
    the limit reaches it as well as numpy's.
    """
    import scipy.linalg.cython_lapack  # noqa: F401  (loads scipy's BLAS library)
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        yield


@contextmanager
def section_pool(case: Case) -> Iterator[Executor | None]:
    """A process pool for the sections of the case's wear steps, or None to run them in turn.

    Kept for a whole run, so its processes load the compiled kernels once; BLAS runs on
    one thread in the run and its processes (:func:`single_threaded_blas`).
    """
    workers = section_workers(case)
    with single_threaded_blas():
        if workers <= 1:
            yield None
            return
        context = multiprocessing.get_context("fork" if sys.platform.startswith("linux")
                                              else None)
        with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            yield pool


def longest_first(case: Case) -> list[int]:
    """The track sections in the order of their simulated time, longest first (ties in
    section order): handed to a pool's processes in this order, the long simulations
    start first and the short ones fill the gaps (longest-processing-time-first list
    scheduling, Graham 1969), so the processes finish close together."""
    durations = [t.length / section_speed(case, k) for k, t in enumerate(case.track)]
    return sorted(range(len(durations)), key=lambda k: (-durations[k], k))


def section_weights(case: Case) -> list[float]:
    """Factor from each section's simulated length to the network length it stands for.

    With one section the step is that section (factor 1); with several, each
    section's wear is weighted by ``network_length / length`` (docs/methods.md §8, the
    simulation matrix of the original tool), so that one step is one pass over the
    whole network.
    """
    if len(case.track) == 1:
        return [1.0]
    return [t.network_length / t.length for t in case.track]


def wear_step(case: Case, index: int, profiles: dict[str, Profile],
              progress: Callable[[int, float, float], None] | None = None,
              sections: tuple[SectionRun, ...] | None = None,
              tables: dict[int, dict[str, ContactTable]] | None = None,
              pool: Executor | None = None, rails: dict | None = None,
              previous: float | None = None, remaining: float | None = None,
              cap: float | None = None, choice: StepChoice | None = None,
              after_retake: bool = False,
              displaced: dict[str, tuple[float, float]] | None = None,
              approach: float | None = None) -> StepResult:
    """One wear step from the ``profiles`` of the outer and inner wheel groups.

    ``sections`` may hold the step's simulations already done (``wearsim compare``
    runs both pipelines on the same simulations); ``tables`` the contact tables of
    ``profiles`` per section (the previous step's ``tables_after``), which are
    otherwise built here; ``pool`` (:func:`section_pool`) simulates the sections in
    parallel, with the same numbers. ``progress(section, t, duration)`` follows each
    simulation (not those in the pool's processes). ``rails`` are the rail profiles per
    section and side before the step (``wear.rail``; default the new rails).
    ``previous`` is the previous step's distance and ``remaining`` the distance left
    to ``run.until.distance`` (m), for the step length (:mod:`wearsim.study.stepping`);
    ``cap`` (m) shortens a retaken step (given with its ``sections``), ``after_retake``
    holds the step after one and ``approach`` (m) those towards a retake's jump
    (:class:`~wearsim.study.stepping.Approach`); ``choice`` is the distance of a step
    rebuilt for a resumed run (its stored scale and what set it). ``displaced``
    (:func:`displaced_by` of the step before) limits the non-Hertzian tables to those
    displacements (:func:`step_contact`);
    a wheelset that goes past them has the step simulated again on tables of every node
    (``contact_retabulated``), so the numbers are those of the whole tables.
    """
    positions, unsettled, retabulated = 0, 0, 0
    if sections is None:
        if tables is None:
            tables = section_tables(case, profiles, pool, rails)
        try:
            sections, (positions, unsettled) = _sections(case, tables, profiles, pool,
                                                         progress, displaced)
        except UntabulatedNode:  # a wheelset went past the nodes tabulated: all of them
            sections, (positions, unsettled) = _sections(case, tables, profiles, pool,
                                                         progress, None)
            retabulated = 1
    y = sections[0].wear.y
    keys = (*WHEEL_IDS, *GROUPS)
    depth = {w: sum(r.weight * _depth(r.wear, w) for r in sections) for w in keys}
    volume = {w: sum(r.weight * _volume(r.wear, w) for r in sections) for w in keys}
    archard = {w: sum(r.weight * _archard(r.wear, w) for r in sections) for w in keys}
    regions = {w: sum(r.weight * _regions(r.wear, w) for r in sections) for w in keys}
    if case.run.directions == "both":
        depth, volume, archard, regions = (both_directions(v)
                                           for v in (depth, volume, archard, regions))
    simulated = sum(r.weight * r.wear.distance for r in sections)
    mass = sections[0].simulation.total_mass
    if choice is None:
        choice = step_choice(case.run, simulated, y, depth, profiles, previous, remaining, mass,
                             cap, after_retake, approach)
    scale = choice.scale
    depth = {w: d * scale for w, d in depth.items()}
    volume = {w: v * scale for w, v in volume.items()}
    archard = {w: v * scale for w, v in archard.items()}
    regions = {w: v * scale for w, v in regions.items()}
    try:
        after = {g: worn_profile(profiles[g], y, depth[g]) for g in GROUPS}
    except (ValueError, InputError) as exc:  # the depth folds a profile: too much removed
        raise PhysicsError(f"wear step {index}: the worn profile folds ({exc}); the step's "
                           "wear cuts a notch steeper than vertical into it") from None
    rail_steps = _rail_steps(case, index, sections, rails, scale, mass)
    rails_after = None if rail_steps is None else {r.section: r.after for r in rail_steps}
    tables_after = section_tables(case, after, pool, rails_after)
    amplitudes = np.asarray(case.geometry.conicity_amplitudes)
    conicity = {g: table_conicity(t, amplitudes) for g, t in tables_after[0].items()}
    return StepResult(index=index, sections=sections, y=y, depth=depth, volume=volume,
                      archard_volume=archard, region_volume=regions,
                      pressure=sections[0].wear.pressure, distance=simulated * scale,
                      scale=scale,
                      profiles_before=dict(profiles), profiles_after=after,
                      metrics=_worn_metrics(index, after),
                      conicity=conicity, tables_after=tables_after,
                      rails=rail_steps, limited_by=choice.limited_by,
                      proposed=choice.proposed, longest_previous=choice.longest_previous,
                      contact_positions=positions, contact_unsettled=unsettled,
                      contact_retabulated=retabulated, displaced=displaced_by(sections),
                      wear_patches=_wear_count(sections, "patch_rebuilds"),
                      wear_unsettled=_wear_count(sections, "patch_unsettled"))


def _sections(case: Case, tables: dict[int, dict[str, ContactTable]],
              profiles: dict[str, Profile], pool: Executor | None,
              progress: Callable[[int, float, float], None] | None,
              displaced: dict[str, tuple[float, float]] | None
              ) -> tuple[tuple[SectionRun, ...], tuple[int, int]]:
    """The step's sections simulated and worn (:func:`wear_step`), and the positions of its
    non-Hertzian tables and how many of them did not settle (:func:`_unsettled`)."""
    weights = section_weights(case)
    contact = step_contact(case, tables, profiles, pool, displaced)
    if pool is not None and len(weights) > 1:
        # each section in its own process, the longest first so that the processes end
        # together; collected in section order, summed as below (the same numbers)
        jobs = {k: pool.submit(simulate_and_wear, case, tables[k], k, profiles, None,
                               contact[k])
                for k in longest_first(case)}
        try:
            done = [jobs[k].result() for k in range(len(weights))]
        except UntabulatedNode:  # the step is simulated again: the rest need not start
            for job in jobs.values():
                job.cancel()
            raise
    else:
        done = [simulate_and_wear(case, tables[k], k, profiles, None if progress is None
                                  else (lambda t, d, k=k: progress(k, t, d)), contact[k])
                for k in range(len(weights))]
    sections = tuple(SectionRun(k, sim, wear, weight)
                     for k, ((sim, wear), weight) in enumerate(zip(done, weights, strict=True)))
    return sections, _unsettled(contact)


def _wear_count(sections: tuple[SectionRun, ...], key: str) -> int:
    """A count of the sections' wear calculations (:attr:`WearResult.details`), summed."""
    return int(sum(r.wear.details.get(key, 0.0) for r in sections))


def _unsettled(contact: dict[int, SectionContact]) -> tuple[int, int]:
    """Positions of the step's distinct non-Hertzian tables, and how many of them did not
    settle (:attr:`wearsim.contact.kp_tables.KPTable.unsettled`)."""
    distinct = {id(t): t for c in contact.values() for t in (c.kp or ())}
    return (sum(t.positions for t in distinct.values()),
            sum(t.unsettled for t in distinct.values()))


def _rail_steps(case: Case, index: int, sections: tuple[SectionRun, ...], rails: dict | None,
                scale: float, mass: float) -> tuple | None:
    """The rails of every section worn by the step's ``scale`` vehicle passes (wear.rail)."""
    if not case.wear.rail:
        return None
    from wearsim.study.railstep import initial_rails, rail_of, rail_step

    rails = rails or initial_rails(case)
    return tuple(rail_step(case, index, r.section, rail_of(case, r.simulation, rails[r.section]),
                           scale, rails[r.section], mass) for r in sections)


def _worn_metrics(index: int, after: dict[str, Profile]) -> dict[str, FlangeMetrics]:
    """Sh, Sd, qR of the worn group profiles; a profile without a flange is a physics failure."""
    try:
        return {g: flange_metrics(after[g]) for g in GROUPS}
    except InputError as exc:  # the step wore the flange out of shape: it was too long
        raise PhysicsError(f"wear step {index}: the worn profile has no measurable flange "
                           f"({exc.detail}); take shorter steps") from None


def initial_profiles(case: Case) -> dict[str, Profile]:
    from wearsim.case.translate import load_profile

    wheel = load_profile(case, "wheel")
    return {g: wheel for g in GROUPS}


def wheel_profiles(profiles: dict[str, Profile]) -> dict[str, Profile]:
    """The profile of every wheel id from those of the outer and inner groups."""
    return {w: profiles[group_of_wheelset(wheelset_of(w))] for w in WHEEL_IDS}


def _depth(wear: WearResult, key: str) -> np.ndarray:
    return wear.groups[key] if key in GROUPS else wear.depth[key]


def _volume(wear: WearResult, key: str) -> float:
    return wear.group_volume[key] if key in GROUPS else wear.volume[key]


def _archard(wear: WearResult, key: str) -> float:
    return wear.group_archard_volume[key] if key in GROUPS else wear.archard_volume[key]


def _regions(wear: WearResult, key: str) -> np.ndarray:
    return wear.group_region_volume[key] if key in GROUPS else wear.region_volume[key]


def run_parameters(case: Case) -> dict[str, object]:
    """Every parameter of the case by its field path, with the values the run uses.

    Fields whose default depends on others are given as resolved (``wear.m``,
    ``wear.n``, ``wear.L_sample``, ``wear.Fminy``, ``contact.bound``).
    """
    out: dict[str, object] = {}

    def walk(prefix: str, value: object) -> None:
        if dataclasses.is_dataclass(value):
            for f in dataclasses.fields(value):
                walk(f"{prefix}.{f.name}", getattr(value, f.name))
        elif isinstance(value, list | tuple) and value and dataclasses.is_dataclass(value[0]):
            for i, item in enumerate(value):
                walk(f"{prefix}.{i}", item)
        else:
            out[prefix] = list(value) if isinstance(value, list | tuple) else value

    for name in ("vehicle", "profiles", "contact", "geometry", "simulation", "wear", "run"):
        walk(name, getattr(case, name))
    if len(case.track) == 1:
        walk("track", case.track[0])
    else:
        walk("track", case.track)
    w = case.wear
    out["wear.m"] = w.strips
    out["wear.n"] = w.cells_per_strip
    out["wear.L_sample"] = w.L_sample or 2.0 * math.pi * case.profiles.nominal_radius
    out["wear.Fminy"] = w.stat2_y_axis[0]
    out["contact.bound"] = "elliptic" if not material(case).parabolic else "parabolic"
    out["simulation.spin"] = [f"{s.wheelset}:{s.slip_percent:g}" for s in case.simulation.spin]
    return out


RUN_SUFFIXES = (".h5", ".hdf5")


@dataclass(frozen=True)
class _Taken:
    """A wear step that may still be retaken, with what it started from."""

    step: StepResult
    seconds: float          # wall time, with that of the steps dropped to retake it
    rails: dict | None      # the rails it ran on (wear.rail)
    previous: float | None  # the distance of the step before it, m
    remaining: float | None  # the distance left to run.until.distance before it, m
    distance: float         # the run's distance before it, m
    before: object          # the reprofiling measures before it (study.limits)


MAX_RETAKES = 3  # a step is retaken at most this often: each retake reruns the steps after it
HELD = 2  # steps kept in memory, in multiples of run.step_lookback: after a retake the
#           window of the last step_lookback steps is filled again from the older ones


def _lookback(case: Case) -> int:
    """How many steps may be retaken (``run.step_lookback``; robust steps only)."""
    return case.run.step_lookback if case.run.step_length == "robust" else 0


def _retaken(case: Case, window: list[_Taken], step: StepResult, seconds: float,
             kept: float | None, pool: Executor | None) -> _Taken | None:
    """The step of ``window`` taken again shorter when ``step``'s proposal says the wear rate
    jumped (:func:`wearsim.study.stepping.retake`), or None; drops it and the steps after
    it from ``window``. ``kept`` is the distance of the step before ``window`` (m); steps
    retaken ``MAX_RETAKES`` times are kept as they are, with those before them."""
    from wearsim.study.stepping import retake

    tired = [i for i, t in enumerate(window) if t.step.retakes >= MAX_RETAKES]
    start = tired[-1] + 1 if tired else 0
    if start > 0:
        kept = window[start - 1].step.distance
    redo = retake([kept, *(t.step.distance for t in window[start:])], step.longest_previous,
                  case.run.step_growth, case.run.step_min)
    if redo is None:
        return None
    j = start + redo[0] - 1
    old = window[j]
    spent = seconds + sum(t.seconds for t in window[j:])
    dropped = 1 + old.step.dropped + sum(1 + t.step.dropped for t in window[j + 1:])
    del window[j:]
    t0 = time.perf_counter()
    again = wear_step(case, old.step.index, old.step.profiles_before, sections=old.step.sections,
                      pool=pool, rails=old.rails, previous=old.previous,
                      remaining=old.remaining, cap=redo[1])
    again = dataclasses.replace(again, dropped=dropped, retakes=old.step.retakes + 1)
    return dataclasses.replace(old, step=again, seconds=spent + time.perf_counter() - t0)


def _retake_in_reach(case: Case, held: list[_Taken], step: StepResult, seconds: float,
                     kept: float | None, pool: Executor | None
                     ) -> tuple[_Taken | None, list[_Taken]]:
    """:func:`_retaken` over the last ``run.step_lookback`` steps of ``held`` (the steps in
    memory, oldest first, after a step of ``kept`` m); returns the retaken step (or None)
    and the steps held before it. The window is the last steps whether or not one of them
    was retaken: after a retake the steps before the retaken one stay within reach of the
    next, as they are for a run resumed there (which simulates again the steps the whole
    run held, ``StepResult.rebuild``)."""
    reach = held[-_lookback(case):]
    before = held[:len(held) - len(reach)]
    again = _retaken(case, reach, step, seconds, before[-1].step.distance if before else kept,
                     pool)
    return again, before + reach


def _failed(exc: PhysicsError, index: int, distance: float, limits, end: dict | None
            ) -> PhysicsError:
    """The step's physics failure, saying how far the run got (and recorded in ``end``)."""
    failure = PhysicsError(f"{exc} (after {distance / 1e3:.1f} km)")
    failure.time, failure.position, failure.wheel = exc.time, exc.position, exc.wheel
    if end is not None:
        end.update(stopped_by=f"physics failure in step {index}: {exc}", distance=distance,
                   limits=limits, crossing=None)
    return failure


def _rebuilt(case: Case, stored: tuple, distance: float, previous: float | None,
             pool: Executor | None) -> list[_Taken]:
    """The steps a resumed run may still retake: its last steps
    (:class:`~wearsim.results.runfile.StoredStep`), which ran from ``distance`` (m) after a
    step of ``previous`` (m), simulated again from the profiles they started from at their
    stored scale, so that they are the whole run's steps."""
    from wearsim.study.limits import case_limits, measures_of

    limits, window, tables = case_limits(case), [], None
    for s in stored:
        tables = tables or section_tables(case, s.profiles_before, pool)
        before = measures_of(s.profiles_before, tables[0], limits.conicity_amplitude, distance)
        remaining = None if limits.distance is None else limits.distance - distance
        step = wear_step(case, s.index, s.profiles_before, tables=tables, pool=pool,
                         previous=previous, remaining=remaining,
                         choice=StepChoice(s.scale, s.limited_by))
        step = dataclasses.replace(step, dropped=s.dropped, retakes=s.retakes)
        window.append(_Taken(step, 0.0, None, previous, remaining, distance, before))
        distance, previous, tables = distance + step.distance, step.distance, step.tables_after
    return window


def _approach_after(case: Case, approach: Approach | None, taken: _Taken,
                    trial: StepResult | None, distance: float) -> Approach | None:
    """The approach (:class:`~wearsim.study.stepping.Approach`) in force after ``taken``.

    Where the proposal of ``trial``, made at the run's ``distance`` (m), retook ``taken``, a
    new one up to ``distance``, engaged if ``taken`` starts before the end of the one before
    (the jump the last retake saw, overshot again); otherwise the one before.
    """
    if trial is None:
        return approach
    again = approach is not None and taken.distance < approach.until * (1 - 1e-12)
    return Approach(distance, beside_jump(trial.longest_previous, case.run.step_min), again)


def _stored_approach(resumed: tuple) -> Approach | None:
    """The approach in force after a resumed run's last stored step, if any."""
    if not resumed or not math.isfinite(getattr(resumed[-1], "approach_until", math.nan)):
        return None
    last = resumed[-1]
    return Approach(last.approach_until, last.approach_floor, bool(last.approach_engaged))


def iter_steps(case: Case, profiles: dict[str, Profile], first: int = 1,
               progress: Callable[[int, float, float], None] | None = None, *,
               done_distance: float = 0.0, previous: float | None = None,
               end: dict | None = None, resumed: tuple = ()
               ) -> Iterator[tuple[StepResult, float]]:
    """Wear steps ``first`` .. ``run.steps`` from ``profiles``, each with its wall time (s).

    Each step starts from the profiles (and reuses the contact tables) of the one before.
    The steps stop early after the one that crosses a reprofiling limit
    (:mod:`wearsim.study.limits`) or reaches ``run.until.distance``. With robust steps a
    step whose wear rate jumped is retaken shorter, with up to ``run.step_lookback`` steps
    before it: a step whose index came before replaces that step and those after it.
    ``done_distance`` and ``previous`` are the distance run before ``first`` and the last
    step's distance (m, for a resumed run); ``resumed`` are the resumed run's last steps
    (:class:`~wearsim.results.runfile.StoredStep`, those it may still retake), and then
    ``done_distance`` and ``previous`` are those before them. When the steps end, ``end``
    (if given) receives ``stopped_by``, ``distance`` (m), ``limits`` and ``crossing``.
    """
    from wearsim.study.limits import case_limits, first_crossing, measures_of

    limits, lookback = case_limits(case), _lookback(case)
    distance, rails, kept, displaced = done_distance, None, previous, None
    approach = _stored_approach(resumed)
    with section_pool(case) as pool:  # kept for the run: its processes load the kernels once
        window = _rebuilt(case, resumed, distance, previous, pool)
        if window:
            last = window[-1]
            profiles, tables = last.step.profiles_after, last.step.tables_after
            distance, previous = last.distance + last.step.distance, last.step.distance
        else:
            tables = section_tables(case, profiles, pool)
        before = measures_of(profiles, tables[0], limits.conicity_amplitude, distance)
        crossing, stopped_by = first_crossing(limits, before, before), "run.steps"
        index = window[-1].step.index + 1 if window else first
        while index <= case.run.steps:
            remaining = None if limits.distance is None else limits.distance - distance
            if crossing is not None or (remaining is not None
                                        and remaining <= 1e-9 * limits.distance):
                break
            t0 = time.perf_counter()
            try:
                after_retake = bool(window) and window[-1].step.limited_by == "retaken"
                bound = (None if approach is None
                         else approach.longest(distance, previous, case.run.step_growth))
                step = wear_step(case, index, profiles, tables=tables, progress=progress,
                                 pool=pool, rails=rails, previous=previous, remaining=remaining,
                                 after_retake=after_retake, displaced=displaced, approach=bound)
                now = _Taken(step, time.perf_counter() - t0, rails, previous, remaining,
                             distance, before)
                again, window = (_retake_in_reach(case, window, step, now.seconds, kept, pool)
                                 if window and lookback else (None, window))
            except PhysicsError as exc:  # say how far the run got
                raise _failed(exc, index, distance, limits, end) from None
            now = now if again is None else again
            approach = _approach_after(case, approach, now, None if again is None else step,
                                       distance)
            rebuild = min(len(window) + 1, HELD * lookback)  # held after it, with it
            now = dataclasses.replace(now, step=dataclasses.replace(now.step, approach=approach,
                                                                    rebuild=rebuild))
            window.append(now)
            yield now.step, now.seconds
            while len(window) > HELD * lookback:  # out of reach of any retake from now on
                kept = window.pop(0).step.distance
            step, index = now.step, now.step.index + 1
            profiles, tables = step.profiles_after, step.tables_after
            displaced = step.displaced
            if step.rails is not None:  # wear.rail: the next step runs on the worn rails
                rails = {r.section: r.after for r in step.rails}
            distance, previous = now.distance + step.distance, step.distance
            after = measures_of(profiles, tables[0], limits.conicity_amplitude, distance,
                                known=(case.geometry.conicity_amplitudes, step.conicity))
            crossing, before = first_crossing(limits, now.before, after), after
    if limits.distance is not None and distance >= limits.distance * (1 - 1e-9):
        stopped_by = "run.until.distance"
    if crossing is not None:
        stopped_by = f"{crossing.measure} {crossing.group}"
    if end is not None:
        end.update(stopped_by=stopped_by, distance=distance, limits=limits, crossing=crossing)


def run_case(case: Case, path, *, resume: bool = False, force: bool = False,
             report: Callable[[StepResult, float], None] | None = None,
             progress: Callable[[int, float, float], None] | None = None):
    """Run the case's wear steps into the result file ``path`` (what ``wearsim run`` does).

    Everything is checked before any physics: the output name (``.h5``/``.hdf5``, not one
    of the case's input files, a folder that can be written to), the vehicle and the
    profiles. A new file is written with the first completed step (an existing one is
    replaced then, and only with ``force``), so a run that fails in its first step
    leaves no file. With ``resume`` an interrupted run's file is continued after its
    last completed step (without a file, a run killed before its first step was
    complete, it starts anew). The completed steps are added to the file in batches
    (:class:`wearsim.results.writer.RunFileWriter`), and every step held is written when
    the run ends, by a physics failure, an error or Ctrl-C too. ``report(step, seconds)`` is called
    after each step, ``progress(section, t, duration)`` during each simulation. Returns
    the path.
    """
    from pathlib import Path

    from wearsim.case.translate import check_inputs, input_files
    from wearsim.results.files import check_output, remove_stale_parts
    from wearsim.results.runfile import read_run_state
    from wearsim.results.writer import RunFileWriter

    path = Path(path)
    check_output(path, force=True, suffixes=RUN_SUFFIXES, inputs=input_files(case))
    if resume and not path.exists():
        resume = False  # killed before its first step was complete: nothing to continue
    if resume:
        profiles, done = read_run_state(path, case)
    else:
        if path.exists() and not force:
            raise InputError("the output file exists", file=str(path),
                             expected="a new file name, --resume to continue it, or --force "
                             "to overwrite it")
        profiles, done = initial_profiles(case), []
    if resume and case.wear.rail and done:
        raise InputError("resuming a run with rail wear is not supported yet", file=str(path),
                         expected="a new run (the worn rails are not read back)")
    check_inputs(case)
    remove_stale_parts(path)  # left by a run that was killed while writing
    from wearsim.results.runfile import (
        held_steps,
        read_last_steps,
        read_run_end,
        step_distances,
        write_run_end,
    )

    if done and (read_run_end(path) or {}).get("limit"):
        return path  # the run ended at a limit: its interpolated mileage stays as it is
    distances = step_distances(path) if done else []
    # the steps the whole run held there, which it may retake or refill its window from
    stored = read_last_steps(path, held_steps(path, _lookback(case))) if done else ()
    before = distances[:len(distances) - len(stored)]
    # keep_history last: the histories of the run's last step are written once, when the
    # run ends (also by a failure or Ctrl-C), not with every step and removed again
    histories = case.run.keep_history == "all"
    writer = RunFileWriter(path, case, histories,
                           None if resume else (profiles, run_parameters(case)))
    end, last = {}, None
    try:
        for step, seconds in iter_steps(case, profiles, len(done) + 1, progress,
                                        done_distance=sum(before),
                                        previous=before[-1] if before else None,
                                        end=end, resumed=stored):
            writer.add(step, seconds)
            last = step
            if report is not None:
                report(step, seconds)
    except PhysicsError:
        writer.flush()
        # the file says why its steps end where they do (a failure before any step of this
        # call, e.g. in the resumed profiles' tables, leaves its run end as it was)
        if path.exists() and "stopped_by" in end:
            write_run_end(path, end["stopped_by"], end["distance"], end["limits"], None)
        raise
    finally:
        writer.flush()  # the steps held, however the run ends (Ctrl-C too)
        if last is not None and case.run.keep_history == "last":
            from wearsim.results.runfile import write_last_histories

            write_last_histories(path, last)
    if path.exists():  # no file when the run stopped before its first step
        write_run_end(path, end["stopped_by"], end["distance"], end["limits"], end["crossing"])
    return path
