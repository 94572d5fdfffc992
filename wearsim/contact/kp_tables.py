"""Non-Hertzian patches (Kik-Piotrowski's or the elastic strips') tabulated on the contact
geometry table (docs/methods.md §19).

The patches of :mod:`wearsim.contact.nonhertz` cost about 0.1 ms each, far too much for
every wheel at every step of the time loop; so they are tabulated once per contact table.
For each displacement node ``k`` of a :class:`wearsim.contact.geometry.ContactTable` and
each side, the wheel is pressed from its rigid pose into its rail by ``L`` vertical
approaches ``w_l`` (axle height ``z0 + w``, roll ``φ0`` and lateral position kept), and the
patches found are stored in the table's contact slots. This is the approach of the
equations of motion (docs/methods.md §4): each wheel's elastic approach is vertical, the
wheelset's lateral position and roll are those of the rigid contact, as in Hertz's
``N(w cos γ)``. (A wheelset that rolls about its other wheel, as
:func:`wearsim.contact.wheelset.loaded_kp` solves it, also shifts a flange contact sideways
by ``r Δφ``, which on a 70° flange cancels most of the vertical approach; the lateral
position is the dynamics' own degree of freedom.)

- a patch belongs to the active slot whose rigid contact point lies inside it (the one
  with the smallest separation if it holds several); a patch that holds no slot's point
  goes to the nearest active slot (forces added if it already has one); but a patch whose
  loaded strips lie nearer to the rigid points of several slots (patches that have merged,
  or one conformal patch over two rigid points) is split among them by strips, each strip
  to the slot of the nearest rigid point (:func:`_split_by_strips`): so a slot's force and
  its contact angle, radius and positions stay continuous in the approach where patches
  merge, which a patch given whole to one slot makes jump (the wheelset chatters across
  such a jump, docs/methods.md §19);
- per slot, node and approach: the patch's normal force ``N``, the sum of its strips'
  ``N cos γ`` and ``N sin γ``, and the patch's load-weighted contact angle, rolling
  radius, lateral position, positions on wheel and rail, half-length and area
  (:data:`KP_PATCH_FIELDS`: what the dynamics needs);
- for the wear, the wheel and rail samples and the rigid pose, so that the patch of any
  slot at any (Δy, N) is rebuilt exactly where the wheel is (:func:`kp_patches_nb`, one
  patch search, about 0.1 ms).

The normal force between approaches is interpolated linearly in ``N^(2/3)`` (exact for a
Hertzian patch, ``N ∝ w^(3/2)``), from 0 at the rigid pose; beyond the last approach it
is extrapolated on the last interval.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numba as nb
import numpy as np

from wearsim.contact.geometry import ContactTable
from wearsim.contact.nonhertz import (
    EPSILON,
    MAX_PATCHES,
    MIN_COS,
    P_ANG,
    P_AREA,
    P_FN,
    P_FY,
    P_FZ,
    P_HL,
    P_RAD,
    P_U,
    P_YR,
    P_YW,
    S_ANG,
    S_HL,
    S_LOAD,
    S_P,
    S_RAD,
    S_S,
    S_W,
    S_YR,
    S_YW,
    WheelOverRail,
)
from wearsim.contact.patch_search import patches_nb
from wearsim.conventions import SIDE_SIGN
from wearsim.profiles.profile import Profile

__all__ = ["KPSide", "KPTable", "KP_PATCH_FIELDS", "KP_STRIP_FIELDS", "kp_approach_nb",
           "kp_normal_force_nb", "kp_patches_nb", "kp_table", "tabulated_nodes"]

# the rows of a rebuilt patch (kp_patches_nb)
KP_STRIP_FIELDS = ("y_wheel", "s", "width", "half_length", "pressure")
T_YW, T_S, T_W, T_HL, T_P = range(5)
# the patch fields of a slot per node and approach (KPTable.patch): normal-force-weighted
# means over the slot's patches, except the area (their sum); units rad, m, m, m, m, m, m²
KP_PATCH_FIELDS = ("contact_angle", "rolling_radius", "y_track", "y_wheel", "y_rail",
                   "half_length", "area")
_PATCH_SOURCE = (P_ANG, P_RAD, P_U, P_YW, P_YR, P_HL)
G_AREA = len(KP_PATCH_FIELDS) - 1


@dataclass(frozen=True)
class KPSide:
    """One wheel over its rail, as the compiled patch search takes it (SI units): the wheel
    samples (``y0``, ``step``, ``Z`` = r0 + z_w, ``slope`` = dz_w/dy, ``norm`` =
    1/sqrt(1 + slope^2)), ``sigma`` the side's sign, the rail grid (``u0``, ``h``, ``zr``)
    and ``rail_frame`` (see :class:`wearsim.contact.nonhertz.WheelOverRail`); the table's
    slots: ``y_slot`` (P, K) rigid contact points on the wheel [m] (NaN: inactive),
    ``sep_slot`` (P, K) their separations [m]."""

    y0: float
    step: float
    Z: np.ndarray
    slope: np.ndarray
    norm: np.ndarray
    sigma: float
    u0: float
    h: float
    zr: np.ndarray
    rail_frame: np.ndarray
    y_slot: np.ndarray
    sep_slot: np.ndarray

    def args(self) -> tuple:
        """The side's arguments of the compiled kernels, in their order."""
        return (self.y0, self.step, self.Z, self.slope, self.norm, self.sigma, self.u0, self.h,
                self.zr, self.rail_frame, self.y_slot, self.sep_slot)


@dataclass(frozen=True)
class KPTable:
    """Non-Hertzian patches per side, slot, displacement node and approach (SI units).

    ``approach`` (L,) vertical approaches of the wheel from its rigid pose [m];
    ``normal_force``, ``vertical_force``, ``lateral_force`` (2, P, K, L) [N]: N and the
    sums of N cos γ and N sin γ over the slot's strips (0 where the slot has no patch);
    ``patch`` (2, P, K, L, len(KP_PATCH_FIELDS)) the slot's patch (NaN where none);
    ``wheel_force`` (2, K, L) the normal force of all the wheel's patches [N];
    ``roll``, ``z_axle`` (K,) the rigid pose of the geometry table [rad, m]; ``sides`` the
    two wheels (:class:`KPSide`) and ``epsilon``, ``e_star`` [Pa], ``m``, ``n``,
    ``running_circle_half_distance`` [m] to rebuild any patch (:func:`kp_patches_nb`);
    ``build_time`` the wall time of :func:`kp_table` [s]; ``unsettled`` the positions (of
    the ``2 K L``, both wheels) whose elastic-strip problem did not settle, kept with their
    last iterate (0 for Kik-Piotrowski's patches, which take no iteration); ``nodes`` the
    tabulated nodes ``first .. stop - 1`` (both wheels; None: all of them): outside them
    the slots carry nothing and ``patch`` is NaN, and the dynamics stops with
    :data:`wearsim.dynamics.state.S_UNTABULATED` (:func:`tabulated_nodes`).
    """

    dy: np.ndarray
    approach: np.ndarray
    normal_force: np.ndarray
    vertical_force: np.ndarray
    lateral_force: np.ndarray
    patch: np.ndarray
    wheel_force: np.ndarray
    roll: np.ndarray
    z_axle: np.ndarray
    sides: tuple[KPSide, KPSide]
    epsilon: float
    e_star: float
    m: int
    n: int
    running_circle_half_distance: float
    build_time: float
    unsettled: int = 0
    nodes: tuple[int, int] | None = None

    @property
    def positions(self) -> int:
        """The table's positions: both wheels, every tabulated node and approach."""
        first, stop = (0, self.dy.size) if self.nodes is None else self.nodes
        return 2 * (stop - first) * self.approach.size


def tabulated_nodes(dy: np.ndarray, dy_range: tuple[float, float] | None
                    ) -> tuple[int, int] | None:
    """The nodes ``(first, stop)`` of the grid ``dy`` [m] that cover ``dy_range`` (lo, hi)
    [m] with the node on either side of it (a displacement is interpolated between the two
    nodes around it), within the grid; None (every node) for no range."""
    if dy_range is None:
        return None
    lo, hi = dy_range
    first = max(int(np.searchsorted(dy, lo, side="right")) - 1, 0)
    stop = min(int(np.searchsorted(dy, hi, side="left")) + 1, dy.size)
    return (first, max(stop, first + 2)) if stop - first < dy.size else None


@nb.njit(cache=True)
def _assign(out, strips, count, y_slot, sep_slot, m):
    """Slot of each of ``count`` patches (module docstring); -1 where no slot is active."""
    slot = np.full(count, -1)
    P = y_slot.size
    for c in range(count):
        half = 0.5 * strips[c, S_W, 0] if m > 0 else 0.0
        lo = min(strips[c, S_YW, 0], strips[c, S_YW, m - 1]) - half
        hi = max(strips[c, S_YW, 0], strips[c, S_YW, m - 1]) + half
        best = -1
        for p in range(P):
            if math.isfinite(y_slot[p]) and lo <= y_slot[p] <= hi:
                if best < 0 or sep_slot[p] < sep_slot[best]:
                    best = p
        if best < 0:
            dist = 1e300
            for p in range(P):
                if math.isfinite(y_slot[p]) and abs(y_slot[p] - out[c, P_YW]) < dist:
                    dist = abs(y_slot[p] - out[c, P_YW])
                    best = p
        slot[c] = best
    return slot


@nb.njit(cache=True)
def _nearest_slot(y, y_slot):
    """The active slot (NaN-free ``y_slot``) whose rigid point is nearest to ``y`` [m]."""
    best, dist = -1, 1e300
    for p in range(y_slot.size):
        if math.isfinite(y_slot[p]) and abs(y_slot[p] - y) < dist:
            best, dist = p, abs(y_slot[p] - y)
    return best


@nb.njit(cache=True)
def _split_by_strips(o, st, m, y_slot, fn, fz, fy, patch):
    """Add one patch (``o`` its row, ``st`` its strips) to the slots ``fn``, ``fz``, ``fy``
    (P,) and ``patch`` (P, G) of one node and approach, strip by strip to the slot of the
    nearest rigid point, if its loaded strips have more than one such slot; returns
    whether it did (else the caller adds it whole). Each part's fields are load-weighted
    over its strips (the lateral position per strip from the patch's, ``du = -dy_w``), its
    half-length the largest of its strips', its area theirs."""
    nearest = np.full(m, -1)  # each loaded strip's slot, once
    first = -1
    several = False
    for j in range(m):
        if st[S_LOAD, j] > 0.0:
            nearest[j] = _nearest_slot(st[S_YW, j], y_slot)
            if first < 0:
                first = nearest[j]
            elif nearest[j] != first:
                several = True
    if not several:
        return False
    load = np.zeros(y_slot.size)
    hl = np.zeros(y_slot.size)
    for j in range(m):
        p = nearest[j]
        if p < 0:
            continue
        n_j = st[S_LOAD, j]
        load[p] += n_j
        hl[p] = max(hl[p], st[S_HL, j])
        fz[p] += n_j * math.cos(st[S_ANG, j])
        fy[p] += n_j * math.sin(st[S_ANG, j])
        patch[p, 0] += n_j * st[S_ANG, j]
        patch[p, 1] += n_j * st[S_RAD, j]
        patch[p, 2] += n_j * (o[P_U] - (st[S_YW, j] - o[P_YW]))
        patch[p, 3] += n_j * st[S_YW, j]
        patch[p, 4] += n_j * st[S_YR, j]
        patch[p, G_AREA] += 2.0 * st[S_HL, j] * st[S_W, j]
    for p in range(y_slot.size):
        fn[p] += load[p]
        patch[p, 5] += load[p] * hl[p]
    return True


@nb.njit(cache=True)
def _side_table_nb(yw0, hw, Zw, Sw, Nw, b0, sigma, dy, roll, z_axle, u0, h, zr, rail_frame,
                   y_slot, sep_slot, approach, epsilon, e_star, m, n, min_cos,
                   fn_out, fz_out, fy_out, patch_out, unsettled):
    """Fill one side's (P, K, L) normal, vertical and lateral forces and the slots' patch
    fields (P, K, L, G) (module docstring); counts in ``unsettled[0]`` the positions whose
    elastic-strip problem did not settle."""
    out = np.zeros((MAX_PATCHES, 13))
    strips = np.zeros((MAX_PATCHES, 9, m))
    for k in range(dy.size):
        for lv in range(approach.size):
            w = approach[lv]
            count = patches_nb(yw0, hw, Zw, Sw, Nw, b0, sigma * dy[k], sigma * roll[k],
                               z_axle[k] + w, u0, h, zr, rail_frame, epsilon, e_star,
                               m, n, min_cos, out, strips, unsettled)
            slot = _assign(out, strips, count, y_slot[:, k], sep_slot[:, k], m)
            for c in range(count):
                p = slot[c]
                if p < 0 or _split_by_strips(out[c], strips[c], m, y_slot[:, k],
                                             fn_out[:, k, lv], fz_out[:, k, lv],
                                             fy_out[:, k, lv], patch_out[:, k, lv]):
                    continue
                fn_out[p, k, lv] += out[c, P_FN]
                fz_out[p, k, lv] += out[c, P_FZ]
                fy_out[p, k, lv] += out[c, P_FY]
                for g in range(len(_PATCH_SOURCE)):
                    patch_out[p, k, lv, g] += out[c, P_FN] * out[c, _PATCH_SOURCE[g]]
                patch_out[p, k, lv, G_AREA] += out[c, P_AREA]


def _mirrored(left: KPSide, right: KPSide, dy: np.ndarray, roll: np.ndarray,
              z_axle: np.ndarray) -> bool:
    """Whether the right wheel's table is the left one's with the nodes in reverse order.

    So it is, to the last bit, when both wheels and both rails are the same profile, the
    rigid poses are mirror images (dy and roll odd, the axle height even over the nodes) and
    so are the slots: the right wheel at node k then takes the very inputs of the left wheel
    at node K-1-k (``σ dy``, ``σ φ``), and half the table's cost is saved.
    """
    same = (left.y0 == right.y0 and left.step == right.step and left.u0 == right.u0
            and left.h == right.h and left.sigma == -right.sigma)
    arrays = ((left.Z, right.Z), (left.slope, right.slope), (left.norm, right.norm),
              (left.zr, right.zr), (left.rail_frame, right.rail_frame),
              (left.y_slot[:, ::-1], right.y_slot), (left.sep_slot[:, ::-1], right.sep_slot),
              (dy, -dy[::-1]), (roll, -roll[::-1]), (z_axle, z_axle[::-1]))
    return same and all(a.shape == b.shape and np.array_equal(a, b, equal_nan=True)
                        for a, b in arrays)


def _kp_side(table: ContactTable, wheel: Profile, rail: Profile, side: int,
             scan_step: float) -> KPSide:
    """One wheel of ``table``'s wheelset over its rail, as the compiled search takes it."""
    over = WheelOverRail(wheel, rail, table.setup, side, scan_step=scan_step)
    return KPSide(
        y0=float(over.y_scan[0]), step=float(over.scan_step), Z=over.Z_scan,
        slope=over.slope_scan, norm=np.ascontiguousarray(over.norm_scan),
        sigma=float(SIDE_SIGN[side]), u0=float(over.u0), h=float(over.h), zr=over.zr,
        rail_frame=over.rail_frame,
        y_slot=np.ascontiguousarray(np.where(table.active[side], table.y_wheel[side], np.nan)),
        sep_slot=np.ascontiguousarray(np.nan_to_num(table.separation[side], nan=1.0)))


def _tabulate_side(ks: KPSide, nodes: tuple[int, int], pose: tuple[np.ndarray, ...], b0: float,
                   approach: np.ndarray, epsilon: float, e_star: float, m: int, n: int,
                   out: tuple[np.ndarray, ...], unsettled: np.ndarray) -> None:
    """Fill one side's ``out`` (fn, fz, fy, patch) at the nodes ``first .. stop - 1``;
    ``pose`` the table's (dy, roll, z_axle). Each node is found on its own, so the values
    are those of the whole table to the last bit."""
    first, stop = nodes
    cut = [np.ascontiguousarray(q[first:stop]) for q in pose]
    a = ks.args()
    slots = [np.ascontiguousarray(q[:, first:stop]) for q in a[10:12]]
    part = [np.zeros(q[:, first:stop].shape) for q in out]
    _side_table_nb(*a[:5], b0, a[5], *cut, *a[6:10], *slots, approach, epsilon, e_star,
                   m, n, MIN_COS, *part, unsettled)
    for q, p in zip(out, part, strict=True):
        q[:, first:stop] = p


def kp_table(table: ContactTable, wheels: tuple[Profile, Profile],
             rails: tuple[Profile, Profile], *, youngs_modulus: float, poisson_ratio: float,
             approach: np.ndarray | None = None, m: int = 20, n: int = 20,
             epsilon: float = EPSILON, scan_step: float = 5e-5,
             dy_range: tuple[float, float] | None = None) -> KPTable:
    """Tabulate the non-Hertzian patches of ``table``'s wheelset (module docstring):
    Kik-Piotrowski's with penetration reduction factor ``epsilon``, or the elastic strips
    with ``epsilon = ELASTIC_STRIPS`` (:mod:`wearsim.contact.patch_search`).

    ``approach``: the vertical approaches [m], increasing, > 0 (default 8 levels, 15 µm
    to 500 µm: 100 kN on a new S1002/UIC60 tread takes 70-180 µm, a flange more); ``m`` strips per
    patch, ``n`` cells per strip for the normal problem; the wheel searched at
    ``scan_step`` [m]. Young's modulus [Pa] and Poisson's ratio of both bodies.
    ``dy_range`` (lo, hi) [m]: tabulate only the nodes that cover these displacements
    (:func:`tabulated_nodes`; where the right wheel's table is the left one's mirrored,
    those of the mirrored range too), the rest untabulated (:attr:`KPTable.nodes`).
    """
    t0 = time.perf_counter()
    if approach is None:
        approach = np.array([15e-6, 30e-6, 50e-6, 75e-6, 105e-6, 150e-6, 250e-6, 500e-6])
    approach = np.ascontiguousarray(approach, float)
    if approach.ndim != 1 or approach[0] <= 0.0 or np.any(np.diff(approach) <= 0.0):
        raise ValueError("approach must be an increasing 1-D grid of positive approaches")
    e_star = youngs_modulus / (2.0 * (1.0 - poisson_ratio**2))
    P, K, L = table.max_points, table.dy.size, approach.size
    fn, fz, fy = (np.zeros((2, P, K, L)) for _ in range(3))
    patch = np.zeros((2, P, K, L, len(KP_PATCH_FIELDS)))
    b0 = table.setup.running_circle_half_distance
    pose = tuple(np.ascontiguousarray(q, float) for q in (table.dy, table.roll, table.z_axle))
    dy, roll, z_axle = pose
    sides = [_kp_side(table, wheels[s], rails[s], s, scan_step) for s in (0, 1)]
    mirrored = _mirrored(sides[0], sides[1], dy, roll, z_axle)
    nodes = tabulated_nodes(dy, dy_range)
    if nodes is not None and mirrored:  # the left wheel's nodes serve the right at -Δy
        nodes = (min(nodes[0], K - nodes[1]), max(nodes[1], K - nodes[0]))
    unsettled = np.zeros((2, 1), np.int64)
    for side in (0, 1) if not mirrored else (0,):
        _tabulate_side(sides[side], nodes or (0, K), pose, b0, approach, epsilon, e_star, m, n,
                       (fn[side], fz[side], fy[side], patch[side]), unsettled[side])
    if mirrored:
        for out in (fn, fz, fy, patch):  # the left wheel's table, node order reversed
            out[1] = out[0][:, ::-1]
        unsettled[1] = unsettled[0]
    loaded = fn > 0.0
    weighted = patch[..., :G_AREA]
    weighted[loaded] /= fn[loaded][:, None]
    patch[~loaded] = np.nan
    # the patch's lateral position: side frame to track frame (y_track = σ u)
    patch[..., KP_PATCH_FIELDS.index("y_track")] *= np.array(SIDE_SIGN, float)[:, None, None,
                                                                               None]
    return KPTable(dy=dy, approach=approach, normal_force=fn, vertical_force=fz,
                   lateral_force=fy, patch=patch,
                   wheel_force=np.ascontiguousarray(fn.sum(axis=1)), roll=roll,
                   z_axle=z_axle, sides=(sides[0], sides[1]), epsilon=epsilon, e_star=e_star,
                   m=m, n=n, running_circle_half_distance=b0,
                   build_time=time.perf_counter() - t0, unsettled=int(unsettled.sum()),
                   nodes=nodes)


@nb.njit(cache=True)
def _approach_weight(force, approach, w):
    """N(w) of one node by linear interpolation of N^(2/3) in w, N(0) = 0 (module doc)."""
    if w <= 0.0:
        return 0.0
    L = approach.size
    w_lo, g_lo = 0.0, 0.0
    for lv in range(L):
        g = force[lv] ** (2.0 / 3.0)
        if w <= approach[lv] or lv == L - 1:
            t = (w - w_lo) / (approach[lv] - w_lo)
            val = g_lo + t * (g - g_lo)
            return val**1.5 if val > 0.0 else 0.0
        w_lo, g_lo = approach[lv], g
    return 0.0


@nb.njit(cache=True)
def kp_normal_force_nb(force, approach, dy0, ddy, dy, w):
    """Normal force [N] of one slot, ``force`` (K, L) of :class:`KPTable`, at displacement
    ``dy`` (node grid ``dy0 + ddy k``) and vertical approach ``w`` [m]: N^(2/3) linear in
    w per node (module docstring), linear in Δy between the nodes."""
    K = force.shape[0]
    x = (dy - dy0) / ddy
    k = min(max(int(math.floor(x)), 0), K - 2)
    t = min(max(x - k, 0.0), 1.0)
    return ((1.0 - t) * _approach_weight(force[k], approach, w)
            + t * _approach_weight(force[k + 1], approach, w))


@nb.njit(cache=True)
def kp_approach_nb(force, approach, dy0, ddy, dy, N):
    """The vertical approach [m] at which one slot, ``force`` (K, L), carries ``N`` [N] at
    displacement ``dy`` (inverse of :func:`kp_normal_force_nb`, by bisection to 1e-12 of
    the last approach); 0 if the slot carries nothing there."""
    hi = approach[approach.size - 1]
    while kp_normal_force_nb(force, approach, dy0, ddy, dy, hi) < N:
        hi *= 2.0
        if hi > 1.0:
            return 0.0
    lo = 0.0
    tol = 1e-12 * approach[approach.size - 1]
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if kp_normal_force_nb(force, approach, dy0, ddy, dy, mid) < N:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@nb.njit(cache=True)
def kp_patches_nb(yw0, hw, Zw, Sw, Nw, sigma, u0, h, zr, rail_frame, y_slot, sep_slot, force,
                  approach, dy_grid, roll, z_axle, b0, epsilon, e_star, m, n, dy, N, out,
                  owner, unsettled):
    """The patches of one wheel at displacement ``dy`` carrying ``N`` [N] in all, rebuilt
    from the table: strips to ``out`` (MAX_PATCHES, 5, m), rows y_wheel, s (from the
    patch's reference point), width, half_length [m] and centre-line pressure [Pa]; the
    slot of each patch to ``owner``. Returns the number of patches (0: none). A search
    whose elastic-strip problem did not settle adds 1 to ``unsettled[0]``.

    The side's arguments as :class:`KPSide` lists them, ``force`` (K, L) the wheel's
    normal force (:attr:`KPTable.wheel_force`) and the table's grids. The approach w that
    gives N (:func:`kp_approach_nb`) and the rigid pose interpolated linearly in Δy place
    the wheel; its patches are found (:mod:`wearsim.contact.nonhertz`) and assigned to
    slots at the nearer node as in the table, and scaled so that their semi-elliptic
    strips carry N exactly, Σ (π/2) p_i x_l,i width_i = N (this absorbs the table's
    interpolation error, within 1 % off the merging of two patches, and the 0.3 % of the
    cell sum of the normal problem). The wheel's total, not each slot's, is interpolated:
    where two patches merge, the split of the load between slots changes faster with the
    approach than the tabulated approaches resolve, the total does not.
    """
    K = dy_grid.size
    ddy = dy_grid[1] - dy_grid[0]
    x = (dy - dy_grid[0]) / ddy
    k = min(max(int(math.floor(x)), 0), K - 2)
    t = min(max(x - k, 0.0), 1.0)
    if not N > 0.0:
        return 0
    w = kp_approach_nb(force, approach, dy_grid[0], ddy, dy, N)
    if not w > 0.0:
        return 0
    roll_k = (1.0 - t) * roll[k] + t * roll[k + 1]
    z_k = (1.0 - t) * z_axle[k] + t * z_axle[k + 1]
    kn = k if t < 0.5 else k + 1
    res = np.zeros((MAX_PATCHES, 13))
    strips = np.zeros((MAX_PATCHES, 9, m))
    count = patches_nb(yw0, hw, Zw, Sw, Nw, b0, sigma * dy,
                       sigma * roll_k, z_k + w, u0, h, zr,
                       rail_frame, epsilon, e_star, m, n, MIN_COS, res, strips, unsettled)
    slots = _assign(res, strips, count, y_slot[:, kn], sep_slot[:, kn], m)
    carried = 0.0
    for c in range(count):
        for j in range(m):
            carried += 0.5 * math.pi * strips[c, S_P, j] * strips[c, S_HL, j] * strips[c, S_W, j]
    if not carried > 0.0:
        return 0
    scale = N / carried
    for c in range(count):
        owner[c] = slots[c]
        for j in range(m):
            out[c, T_YW, j] = strips[c, S_YW, j]
            out[c, T_S, j] = strips[c, S_S, j]
            out[c, T_W, j] = strips[c, S_W, j]
            out[c, T_HL, j] = strips[c, S_HL, j]
            out[c, T_P, j] = strips[c, S_P, j] * scale
    return count
