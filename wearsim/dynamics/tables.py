"""Contact geometry tables as the compiled equations of motion read them (docs/methods.md §3, §5).

:func:`pack_tables` turns the contact geometry tables
(:class:`wearsim.contact.geometry.ContactTable`) of the four wheelsets into one
:class:`PackedTable`: per wheelset, side, contact slot and
Δy node the fields ``T_*`` (position, rolling radius, contact angle, separation, Hertz
constant, reference semi-axes, Kalker coefficients, positions on wheel and rail), the
nearest node holding each slot within the carry window, the wheelset's lift and roll, and
each wheel's steepest flange contact angle (Nadal's limit). :func:`pack_kp` adds the
Kik-Piotrowski patches tabulated on the same nodes (:class:`PackedKP`, docs/methods.md §19).
:func:`cone_table` is the analytic table of a conical wheelset, a check geometry.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from wearsim.contact.geometry import ContactTable
from wearsim.contact.hertz import hertz_constant, hertz_ellipse
from wearsim.contact.kalker import creep_coefficients
from wearsim.contact.kp_tables import KP_PATCH_FIELDS, KPTable
from wearsim.errors import InputError

N_REF = 1.0e5  # N: reference load of the tabulated Hertz solution (a, b ~ N^1/3)
# m: width over which the slopes of the rigid lift and roll are smoothed, about the elastic
# normal approach of a loaded wheel (docs/methods.md §4, "Vertical and roll inertia")
SLOPE_SMOOTHING = 1.0e-4


# -- table fields (per side, slot, node) -------------------------------------------------
(T_YREL, T_R, T_GAM, T_SEP, T_CH, T_AREF, T_BREF, T_C11, T_C22, T_C23, T_YW, T_YR,
 T_NF) = range(13)


class PackedTable(NamedTuple):
    """The contact tables as the kernel reads them: one per wheelset (leading axis 4),
    on one uniform Δy grid shared by all."""

    dy0: float
    ddy: float
    fields: np.ndarray   # (4, 2, P, K, T_NF)
    active: np.ndarray   # (4, 2, P, K) uint8
    source: np.ndarray   # (4, 2, P, K) int64: nearest node holding the slot (-1: none in reach)
    lift: np.ndarray     # (4, K)
    roll: np.ndarray     # (4, K)
    slope: np.ndarray    # (4, 2, K): d lift / d Δy, d roll / d Δy [1, rad/m], smoothed
    flange_angle: np.ndarray  # (4, 2): steepest contact angle of each wheel (Nadal), rad


# -- Kik-Piotrowski patch fields (per side, slot, node, approach) ---------------------------
(KP_COS, KP_SIN, KP_R, KP_YP, KP_A, KP_B, KP_C11, KP_C22, KP_C23, KP_YW, KP_YR,
 KP_NF) = range(12)


class PackedKP(NamedTuple):
    """Kik-Piotrowski patches as the kernel reads them (``contact.normal: kp``); with an
    empty ``approach`` the contact is Hertz's (:func:`no_kp`).

    ``approach`` (L,) the wheel's vertical approaches from its rigid pose [m];
    ``wheel_g`` (4, 2, K, L) N^(2/3) of each wheel's patches together [N^(2/3)] (the
    normal equilibrium's law); ``wheel_start`` (4, 2, K) the approach from which the wheel
    carries load at the node [m] (inf: never; NaN: the node is not tabulated,
    :attr:`wearsim.contact.kp_tables.KPTable.nodes`); ``g`` (4, 2, P, K, L) N^(2/3) of each
    slot (its share of the wheel's load); ``fields`` (4, 2, P, K, L, KP_NF) the slot's
    patch: cos and sin of its resultant normal direction, rolling radius [m], lateral
    position from the wheelset centre [m], equivalent semi-axes a (along rolling) and
    b = area / (π a) [m], Kalker's C11, C22, C23 at a/b, positions on wheel and rail [m]
    (NaN where the slot carries nothing)."""

    approach: np.ndarray
    wheel_g: np.ndarray
    wheel_start: np.ndarray
    g: np.ndarray
    fields: np.ndarray


def no_kp() -> PackedKP:
    """The empty :class:`PackedKP` of Hertz contact (same array types, so one compiled
    kernel serves both)."""
    return PackedKP(approach=np.zeros(0), wheel_g=np.zeros((1, 1, 1, 1)),
                    wheel_start=np.zeros((1, 1, 1)), g=np.zeros((1, 1, 1, 1, 1)),
                    fields=np.zeros((1, 1, 1, 1, 1, KP_NF)))


def pack_kp(tables: KPTable | Sequence[KPTable], poisson_ratio: float, slots: int) -> PackedKP:
    """Pack one Kik-Piotrowski table (all wheelsets) or four (wheelsets 1..4) on ``slots``
    contact slots (the packed geometry tables' count). A patch's resultant normal
    direction is that of its strips' normal forces, (Σ N sin γ, Σ N cos γ)."""
    tables = (tables,) if isinstance(tables, KPTable) else tuple(tables)
    if len(tables) == 1:
        tables = tables * 4
    if len(tables) != 4:
        raise InputError(f"got {len(tables)} Kik-Piotrowski tables", field="tables",
                         expected="one table, or four (wheelsets 1..4)")
    approach = tables[0].approach
    K, L = tables[0].dy.size, approach.size
    g = np.zeros((4, 2, slots, K, L))
    fields = np.full((4, 2, slots, K, L, KP_NF), np.nan)
    made: dict[int, np.ndarray] = {}  # a table given for several wheelsets is packed once
    for i, t in enumerate(tables):
        if t.dy.size != K or not np.array_equal(t.approach, approach):
            raise InputError("the wheelsets' Kik-Piotrowski tables differ in grid",
                             field="tables", expected="one Δy and approach grid")
        P = t.normal_force.shape[1]
        g[i, :, :P] = t.normal_force ** (2.0 / 3.0)
        if id(t) not in made:
            made[id(t)] = _kp_fields(t, poisson_ratio)
        fields[i, :, :P] = made[id(t)]
    wheel = np.stack([t.wheel_force for t in tables])
    start = _load_start(wheel, approach)
    for i, t in enumerate(tables):  # untabulated nodes: the kernel stops there (S_UNTABULATED)
        if t.nodes is not None:
            start[i, :, :t.nodes[0]] = np.nan
            start[i, :, t.nodes[1]:] = np.nan
    return PackedKP(approach=np.ascontiguousarray(approach, float),
                    wheel_g=np.ascontiguousarray(wheel ** (2.0 / 3.0)),
                    wheel_start=start, g=g, fields=fields)


def _load_start(force: np.ndarray, approach: np.ndarray) -> np.ndarray:
    """The approach (..., K) from which the force (..., K, L) is carried: N^(2/3) rises
    linearly from the last unloaded level (from 0 at the rigid pose); inf where never."""
    loaded = force > 0.0
    first = np.argmax(loaded, axis=-1)
    below = np.concatenate([[0.0], approach])[first]
    return np.where(loaded.any(axis=-1), below, np.inf)


def _kp_fields(t: KPTable, poisson_ratio: float) -> np.ndarray:
    """The kernel's patch fields (2, P, K, L, KP_NF) of one table."""
    f = np.full(t.normal_force.shape + (KP_NF,), np.nan)
    on = t.normal_force > 0.0
    patch = {name: t.patch[..., j] for j, name in enumerate(KP_PATCH_FIELDS)}
    gam = np.arctan2(t.lateral_force, t.vertical_force)
    a = patch["half_length"]
    b = patch["area"] / (math.pi * np.where(on, a, 1.0))
    f[..., KP_COS] = np.cos(gam)
    f[..., KP_SIN] = np.sin(gam)
    f[..., KP_R] = patch["rolling_radius"]
    f[..., KP_YP] = patch["y_track"] - t.dy[None, None, :, None]
    f[..., KP_A] = a
    f[..., KP_B] = b
    c11, c22, c23, _ = creep_coefficients(np.clip(np.where(on, a / b, 1.0), 0.01, 100.0),
                                          poisson_ratio)
    f[..., KP_C11] = c11
    f[..., KP_C22] = c22
    f[..., KP_C23] = c23
    f[..., KP_YW] = patch["y_wheel"]
    f[..., KP_YR] = patch["y_rail"]
    f[~on] = np.nan
    return f


def pack_tables(tables: ContactTable | Sequence[ContactTable], youngs_modulus: float,
                poisson_ratio: float, carry: float = 0.5e-3,
                packs: dict[int, PackedTable] | None = None) -> PackedTable:
    """Pack one table (used for all four wheelsets) or four (wheelsets 1..4, e.g. of worn
    wheels); they must share the Δy grid. Slots are padded to the largest point count.
    ``packs``: tables already packed by :func:`pack_table` with this material, by the
    ``id`` of the table (made elsewhere, e.g. in other processes)."""
    if isinstance(tables, ContactTable):
        tables = (tables,) * 4
    tables = tuple(tables)
    if len(tables) != 4:
        raise InputError(f"got {len(tables)} contact tables", field="tables",
                         expected="one table, or four (wheelsets 1..4)")
    cache: dict[int, PackedTable] = dict(packs or {})
    packs = []
    for t in tables:
        if id(t) not in cache:
            cache[id(t)] = pack_table(t, youngs_modulus, poisson_ratio, carry)
        packs.append(cache[id(t)])
    first = packs[0]
    K = first.lift.size
    for q in packs[1:]:
        if q.lift.size != K or abs(q.dy0 - first.dy0) > 1e-12 or abs(q.ddy - first.ddy) > 1e-12:
            raise InputError("the wheelsets' contact tables have different Δy grids",
                             field="geometry.dy_step", expected="one grid for all wheelsets")
    P = max(q.fields.shape[1] for q in packs)
    fields = np.zeros((4, 2, P, K, T_NF))
    active = np.zeros((4, 2, P, K), np.uint8)
    source = np.full((4, 2, P, K), -1, np.int64)
    for i, q in enumerate(packs):
        n = q.fields.shape[1]
        fields[i, :, :n] = q.fields
        fields[i, :, n:, :, T_SEP] = 1.0
        active[i, :, :n] = q.active
        source[i, :, :n] = q.source
    return PackedTable(dy0=first.dy0, ddy=first.ddy, fields=fields, active=active,
                       source=source, lift=np.stack([q.lift for q in packs]),
                       roll=np.stack([q.roll for q in packs]),
                       slope=np.stack([q.slope for q in packs]),
                       flange_angle=np.stack([q.flange_angle for q in packs]))


def pack_table(table: ContactTable, youngs_modulus: float, poisson_ratio: float,
               carry: float = 0.5e-3) -> PackedTable:
    """One table's kernel arrays (no wheelset axis: fields (2, P, K, T_NF) ...).

    ``flange_angle`` (2,): each wheel's largest tabulated contact angle, the steepest part
    of the flange it can climb (Nadal's limit).

    Hertz constants, reference semi-axes and Kalker coefficients at every table node.

    Relative curvatures: A = cos(gamma) / (2 r) (the wheel's rolling-direction
    radius is r / cos(gamma), the rail is straight), B = (kappa_wheel + kappa_rail) / 2
    from the table's lateral curvatures (+ convex). B is kept within [A/50, 50 A]
    so that the ellipse stays inside the range where Hertz and Kalker's table are
    evaluated (very conformal or very sharp patches are outside Hertz's assumptions
    anyway, docs/methods.md §5).
    """
    dy = np.asarray(table.dy, float)
    step = np.diff(dy)
    if dy.size < 3 or not np.allclose(step, step[0], rtol=1e-6, atol=1e-12):
        raise InputError("the contact table needs a uniform lateral grid", field="geometry.dy_step")
    act = np.asarray(table.active, bool)
    r = np.where(act, table.rolling_radius, 1.0)
    gam = np.where(act, table.contact_angle, 0.0)
    A = np.cos(gam) / (2.0 * r)
    B = 0.5 * (np.where(act, table.curvature_wheel, 0.0) + np.where(act, table.curvature_rail, 0.0))
    B = np.clip(B, A / 50.0, 50.0 * A)
    hz = hertz_ellipse(A, B, N_REF, youngs_modulus, poisson_ratio)
    ch = hertz_constant(A, B, youngs_modulus, poisson_ratio)
    c11, c22, c23, _ = creep_coefficients(hz.a / hz.b, poisson_ratio)
    K = dy.size
    P = act.shape[1]
    f = np.zeros((2, P, K, T_NF))
    f[..., T_YREL] = np.where(act, table.y_track - dy[None, None, :], 0.0)
    f[..., T_R] = r
    f[..., T_GAM] = gam
    f[..., T_SEP] = np.where(act, table.separation, 1.0)
    f[..., T_CH] = ch
    f[..., T_AREF] = hz.a
    f[..., T_BREF] = hz.b
    f[..., T_C11] = c11
    f[..., T_C22] = c22
    f[..., T_C23] = c23
    f[..., T_YW] = np.where(act, table.y_wheel, 0.0)
    f[..., T_YR] = np.where(act, table.y_rail, 0.0)
    # nearest node holding each slot, within the carry window
    reach = int(math.ceil(carry / step[0] - 1e-9))
    src = np.full((2, P, K), -1, dtype=np.int64)
    best = np.full((2, P, K), np.inf)
    for shift in range(-reach, reach + 1):
        lo, hi = max(0, -shift), min(K, K - shift)
        cand = act[:, :, lo + shift:hi + shift]
        better = cand & (abs(shift) < best[:, :, lo:hi])
        src[:, :, lo:hi] = np.where(better, np.arange(lo, hi)[None, None, :] + shift,
                                    src[:, :, lo:hi])
        best[:, :, lo:hi] = np.where(better, abs(shift), best[:, :, lo:hi])
    return PackedTable(dy0=float(dy[0]), ddy=float(step[0]), fields=np.ascontiguousarray(f),
                       active=np.ascontiguousarray(act.astype(np.uint8)),
                       source=np.ascontiguousarray(src),
                       lift=np.ascontiguousarray(table.lift, dtype=float),
                       roll=np.ascontiguousarray(table.roll, dtype=float),
                       slope=kinematic_slopes(table.lift, table.roll, float(step[0])),
                       flange_angle=np.array([float(np.max(table.contact_angle[sd][act[sd]]))
                                              for sd in (0, 1)]))


def kinematic_slopes(lift: np.ndarray, roll: np.ndarray, ddy: float,
                     width: float = SLOPE_SMOOTHING) -> np.ndarray:
    """Slopes d lift / d Δy and d roll / d Δy (2, K) of the rigid pose at the nodes,
    smoothed by a Gaussian of standard deviation ``width`` (m).

    The rigid lift has kinks where a contact point jumps (tread to flange) and steps where
    the rigid solution folds (a worn flange steeper than atan(2 b0 / r)); the loaded
    wheel's elastic approach, about 0.1 mm, spreads both over about that width. Smoothed
    slopes keep the wheelset's effective lateral mass m + m z'^2 + I phi'^2 and the
    velocities z' dy/dt, phi' dy/dt that the suspension sees finite (docs/methods.md §4).
    The smoothing conserves the total rise: the slopes still integrate to the lift's
    change over the table, away from its ends.

    Parameters
    ----------
    lift, roll : (K,) rigid lift [m] and roll [rad] on a uniform grid of step ``ddy`` [m].
    """
    from scipy.ndimage import gaussian_filter1d

    out = np.empty((2, np.size(lift)))
    for j, q in enumerate((lift, roll)):
        d = np.gradient(np.asarray(q, float), ddy)
        out[j] = gaussian_filter1d(d, width / ddy, mode="nearest") if width > 0 else d
    return np.ascontiguousarray(out)


def cone_table(conicity: float, r0: float = 0.46, b0: float = 0.75, dy_max: float = 0.015,
               dy_step: float = 5e-5, flange_clearance: float | None = None,
               flange_angle: float = math.radians(70.0)) -> ContactTable:
    """Analytic contact table of a conical wheelset on knife-edge rails (a check geometry).

    Tread point: rail at y_track = sigma b0, rolling radius r = r0 + sigma lambda dy
    (Δr = 2 lambda dy), contact angle atan(lambda), roll = -lambda dy / b0, no lift;
    lateral curvatures: wheel 0 (cone), rail 1/0.3 m (the R300 crown).  With
    ``flange_clearance`` y_f a second point per wheel models a straight flange of
    ``flange_angle`` at 40 mm from the running circle (radius r0 + 0.02 m): its
    normal gap is (y_f - sigma dy) sin(angle) while positive; beyond y_f the
    wheelset climbs rigidly on the flange (lift and roll of that wheel, tread gap
    opening).  This is the geometry of the textbook wheelset (Klingel's wavelength
    2 pi sqrt(r0 b0 / lambda)), not of real profiles.
    """
    n = int(round(dy_max / dy_step))
    dy = dy_step * np.arange(-n, n + 1)
    K, P = dy.size, 2
    shape = (2, P, K)
    act = np.zeros(shape, bool)
    out = {k: np.full(shape, np.nan) for k in ("y_wheel", "y_rail", "y_track", "z_track",
                                                "rolling_radius", "contact_angle", "separation",
                                                "vertical_gap", "curvature_wheel",
                                                "curvature_rail")}
    rise = np.zeros((2, K))  # rigid rise of each wheel on its flange
    tan_f = math.tan(flange_angle)
    if flange_clearance is not None:
        for s, sigma in ((0, -1.0), (1, 1.0)):
            rise[s] = np.maximum(0.0, sigma * dy - flange_clearance) * tan_f
    roll = -conicity * dy / b0 + (rise[0] - rise[1]) / (2 * b0)
    lift = 0.5 * (rise[0] + rise[1])
    for s, sigma in ((0, -1.0), (1, 1.0)):
        act[s, 0] = True
        out["y_track"][s, 0] = sigma * b0
        out["y_wheel"][s, 0] = sigma * dy
        out["y_rail"][s, 0] = 0.0
        out["rolling_radius"][s, 0] = r0 + sigma * conicity * dy
        out["contact_angle"][s, 0] = math.atan(conicity)
        out["separation"][s, 0] = rise[s] * math.cos(math.atan(conicity))
        out["curvature_wheel"][s, 0] = 0.0
        out["curvature_rail"][s, 0] = 1.0 / 0.3
        if flange_clearance is not None:
            gap = np.maximum(0.0, (flange_clearance - sigma * dy) * math.sin(flange_angle))
            on = gap <= 2e-3
            act[s, 1] = on
            out["y_track"][s, 1] = np.where(on, dy + sigma * (b0 - 0.040), np.nan)
            out["y_wheel"][s, 1] = np.where(on, 0.040, np.nan)
            out["y_rail"][s, 1] = np.where(on, 0.035, np.nan)
            out["rolling_radius"][s, 1] = np.where(on, r0 + 0.02, np.nan)
            out["contact_angle"][s, 1] = np.where(on, flange_angle, np.nan)
            out["separation"][s, 1] = np.where(on, gap, np.nan)
            out["curvature_wheel"][s, 1] = np.where(on, -1.0 / 0.03, np.nan)
            out["curvature_rail"][s, 1] = np.where(on, 1.0 / 0.013, np.nan)
    out["vertical_gap"] = out["separation"]
    primary = np.zeros((2, K), dtype=np.int64)
    r_l, r_r = out["rolling_radius"][0, 0], out["rolling_radius"][1, 0]
    return ContactTable(dy=dy, roll=roll, lift=lift, z_axle=-(r0 + lift), delta_r=r_r - r_l,
                        active=act,
                        primary=primary, **out)


