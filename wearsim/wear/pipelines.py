"""The two wear pipelines, Jendel (docs/methods.md §8) and Persson (§9), on one simulation.

Both read the same time histories (:class:`wearsim.dynamics.model.SimulationResult`),
so any difference between them is a difference of wear model and
post-processing alone. Both use Archard's law with the wear map
(:mod:`wearsim.wear.laws`) on the FASTSIM cells of every contact, with the wear
model's own discretisation ``wear.m`` × ``wear.n``. The slip field is FASTSIM's with the
case's traction bound; the pressure of the wear map and of Archard's law is Hertz's
semi-ellipsoid of each cell (``pressure="hertz"``, docs/methods.md §7), or the bound's
(``"traction_bound"``) for comparison:

- **Jendel**: every ``L_sample`` of running, the cells of each contact give
  the depth worn off each strip's ring in one passage; the strips, placed on the
  wheel at their offset across the patch, are accumulated on a grid of pitch
  ``dy``, each sample standing for ``L_sample / (2π r)`` passages; then
  smoothing (``lpass2`` or the original cubic smoothing spline).
- **Persson**: the wear volume rate of each contact point at every output
  step, placed at the point's position on the wheel; Stat2 per contact point,
  lpass2, volume = rate × simulated time, depth = volume / (2π r0 dx). Beside
  this faithful default, the corrections its users asked for: ring area from
  r(y) (``ring_area_from_radius``), volume-conserving binning
  (``conserve_volume``), spreading over the patch width (``spread_over_patch``).

Depths are radial (volume per ring area, :mod:`wearsim.wear.postprocess`) for the
simulated distance, on the wheel's lateral coordinate (origin at the running
circle, positive towards the flange; the same for left and right wheels).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numba as nb
import numpy as np

from wearsim.contact.fastsim import (
    CELL_PRESSURE,
    fastsim_cells_nb,
    flexibilities_nb,
    hertz_cell_pressure_nb,
)
from wearsim.contact.kalker import creep_coefficients
from wearsim.contact.kp_tables import KPTable, kp_patches_nb
from wearsim.contact.nonhertz import MAX_PATCHES, strip_fastsim_cells_nb
from wearsim.conventions import SIDE_SIGN, WHEEL_IDS, wheel_groups
from wearsim.dynamics.model import HISTORY_FIELDS, SimulationResult
from wearsim.profiles.profile import Profile
from wearsim.wear.energy import UsfdLaw, usfd_cell_wear_nb, usfd_strip_cell_wear_nb
from wearsim.wear.laws import WEAR_REGIONS, WearMap, cell_wear_nb, strip_cell_wear_nb
from wearsim.wear.postprocess import (
    Stat2Axes,
    accumulate_strips,
    lateral_grid,
    lpass2,
    ring_volume,
    smooth_depth,
    stat2,
)

_F = {name: i for i, name in enumerate(HISTORY_FIELDS)}

# the contact pressure of the wear map and Archard's law (docs/methods.md §7): Hertz's
# semi-ellipsoid of each cell, or that of FASTSIM's traction bound (for comparison)
PRESSURES = ("hertz", "traction_bound")


@dataclass(frozen=True)
class ContactMaterial:
    """What the wear calculation needs of the contact: friction, shear modulus, ν, bound."""

    friction: float
    shear_modulus: float
    poisson_ratio: float
    parabolic: bool = True


@dataclass(frozen=True)
class WearResult:
    """Depth distributions and volumes of one wear step (before scaling to a distance).

    ``depth[w]`` is the radial depth (m) of wheel ``w`` on the grid ``y`` for the
    simulated distance, after the pipeline's smoothing; ``archard_volume[w]`` the
    volume of Archard's law summed over the samples (m³); ``volume[w]`` that of
    the reported depth, Σ d 2π r dy (m³). ``groups`` holds the outer and inner
    group means of the depths, ``group_volume`` the mean volume per wheel.
    ``region_volume[w]`` splits ``archard_volume[w]`` by the wear-map region of the
    cells, (4,) for k1..k4 (m³); ``group_region_volume`` the group means. ``pressure``
    names the pressure the wear map and Archard's law used (:data:`PRESSURES`, or
    ``"kp"``: the Kik-Piotrowski patch's own, :class:`KPContacts`).
    """

    model: str
    y: np.ndarray
    depth: dict[str, np.ndarray]
    archard_volume: dict[str, float]
    volume: dict[str, float]
    groups: dict[str, np.ndarray]
    group_volume: dict[str, float]
    group_archard_volume: dict[str, float]
    region_volume: dict[str, np.ndarray]
    group_region_volume: dict[str, np.ndarray]
    pressure: str
    distance: float
    details: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class KPContacts:
    """The non-Hertzian contact of the wear (``contact.normal: kp``, docs/methods.md §19).

    ``tables``: the :class:`wearsim.contact.kp_tables.KPTable` of each wheelset (4);
    ``dy`` (n_out, 4): each wheelset's lateral displacement relative to its rails at the
    simulation's output steps [m], the table's abscissa. Each contact's patch is rebuilt
    from its wheelset's table at the contact's Δy and normal force N
    (:func:`wearsim.contact.kp_tables.kp_strips_nb`, KP pressure), and FASTSIM runs strip
    by strip on it; the strips lie on the wheel where the patch's strips are.
    """

    tables: tuple[KPTable, ...]
    dy: np.ndarray


# --------------------------------------------------------------------------------------
# The wear of many contacts, compiled
# --------------------------------------------------------------------------------------


@nb.njit(cache=True)
def _kp_wheel(sl, sr, force, approach, dy_grid, roll, z_axle, b0, epsilon, e_star, m, n, side,
              dy, N, out, owner, unsettled):
    """The wheel's patches (``kp_patches_nb``) on the left (``sl``) or right (``sr``) wheel."""
    s = sl if side == 0 else sr
    return kp_patches_nb(s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10],
                         s[11], force[side], approach, dy_grid, roll, z_axle, b0, epsilon,
                         e_star, m, n, dy, N, out, owner, unsettled)


@nb.njit(cache=True)
def _creep_slot(owner, N, y_slot):
    """The slot whose creepages a patch takes: its own if loaded, else the loaded slot
    nearest to its rigid point on the wheel."""
    if N[owner] > 0.0:
        return owner
    best, dist = -1, 1e300
    for p in range(N.size):
        if N[p] > 0.0 and abs(y_slot[p] - y_slot[owner]) < dist:
            best, dist = p, abs(y_slot[p] - y_slot[owner])
    return best


@nb.njit(cache=True)
def _patch_flexibilities(patch, G, coeffs):
    """Kalker's flexibilities L1, L2, L3 [m/Pa] of a patch's equivalent ellipse (same area,
    a/b = largest half-length / half the strips' total width), as
    :func:`wearsim.contact.nonhertz.patch_fastsim` takes them."""
    area = 0.0
    hl = 0.0
    half_width = 0.0
    for j in range(patch.shape[1]):
        area += 2.0 * patch[3, j] * patch[2, j]
        hl = max(hl, patch[3, j])
        half_width += 0.5 * patch[2, j]
    ratio = hl / half_width
    b = math.sqrt(area / (math.pi * ratio))
    a = ratio * b
    c11, c22, c23 = _interp_coefficients(coeffs, a / b)
    return flexibilities_nb(a, b, G, c11, c22, c23)


@nb.njit(cache=True)
def _kp_contacts_wear(sl, sr, force, approach, dy_grid, roll, z_axle, b0, epsilon, e_star, m,
                      n_kp, dy, side, N, y_slot, mu, G, coeffs, cx, cy, sp, V, n, law, usfd,
                      out_strips, out_regions, out_y, out_width, out_cos, out_ref):
    """:func:`_contacts_wear` on the Kik-Piotrowski patches of many wheels, rebuilt from a
    wheelset's table.

    ``sl``, ``sr``: the two sides' :meth:`KPSide.args`; ``force`` (2, K, L) the wheels'
    normal forces and the grids of :class:`KPTable`; per wheel state (nw,) its displacement
    ``dy`` and ``side``, per slot (nw, P) the normal force ``N``, the slot's rigid point on
    the wheel ``y_slot`` and the creepages; ``coeffs`` (4, R) Kalker's coefficients against
    a/b (:func:`_coefficient_grid`) for each patch's equivalent ellipse; ``n`` cells per
    strip of FASTSIM; ``usfd``: ``law`` is the USFD function's (on the patch's own area),
    else Archard's map. The wheel's patches carry the sum of its slots' N; each takes the
    creepages of its slot (:func:`_creep_slot`). Per patch (nw, MAX_PATCHES, ...) fills the
    strips' wear per passage, the regions' rates, the strips' wheel positions, lateral
    widths, cos γ (lateral over arc width) and the patch's load-weighted position on the
    wheel (NaN where there is no patch); returns the rates (nw, MAX_PATCHES), the number
    of wheels whose patches were rebuilt and of those whose elastic-strip problem did not
    settle (its last iterate kept).
    """
    nw = dy.size
    rate = np.zeros((nw, MAX_PATCHES))
    unsettled = np.zeros(1, np.int64)
    rebuilt = 0
    patches = np.zeros((MAX_PATCHES, 5, m))
    owner = np.zeros(MAX_PATCHES, dtype=np.int64)
    widths = np.zeros(m)
    cells = np.zeros((9, m, n))
    for k in range(nw):
        out_y[k] = np.nan
        out_width[k] = np.nan
        out_cos[k] = np.nan
        out_ref[k] = np.nan
        total = 0.0
        for p in range(N.shape[1]):
            total += N[k, p]
        if not total > 0.0:
            continue
        rebuilt += 1
        count = _kp_wheel(sl, sr, force, approach, dy_grid, roll, z_axle, b0, epsilon,
                          e_star, m, n_kp, side[k], dy[k], total, patches, owner, unsettled)
        for c in range(count):
            q = _creep_slot(owner[c], N[k], y_slot[k]) if owner[c] >= 0 else -1
            if q < 0:
                continue
            patch = patches[c]
            load = 0.0
            moment = 0.0
            area = 0.0
            for j in range(m):
                widths[j] = patch[2, j]
                strip_load = patch[4, j] * patch[3, j] * patch[2, j]
                load += strip_load
                moment += strip_load * patch[0, j]
                area += 2.0 * patch[3, j] * patch[2, j]
            if not load > 0.0:
                continue
            L1, L2, L3 = _patch_flexibilities(patch, G, coeffs)
            strip_fastsim_cells_nb(patch[1], widths, patch[3], patch[4], mu, L1, L2, L3,
                                   cx[k, q], cy[k, q], sp[k, q], n, V, cells)
            if usfd:
                rate[k, c] = usfd_strip_cell_wear_nb(cells, widths, area, V, law,
                                                     out_strips[k, c], out_regions[k, c])
            else:
                rate[k, c] = strip_cell_wear_nb(cells, widths, V, law, out_strips[k, c],
                                                out_regions[k, c])
            lateral = abs(patch[0, m - 1] - patch[0, 0]) / (m - 1) if m > 1 else widths[0]
            out_ref[k, c] = moment / load
            for j in range(m):
                out_y[k, c, j] = patch[0, j]
                out_width[k, c, j] = lateral
                out_cos[k, c, j] = min(lateral / widths[j], 1.0)
    return rate, rebuilt, unsettled[0]


@nb.njit(cache=True)
def _interp_coefficients(table, ratio):
    """Kalker's C11, C22, C23 at a/b = ``ratio`` from ``table`` (4, R): a/b, C11, C22, C23
    (linear in log a/b, clamped at the ends)."""
    x = math.log(ratio)
    R = table.shape[1]
    lo = math.log(table[0, 0])
    hi = math.log(table[0, R - 1])
    t = (min(max(x, lo), hi) - lo) / (hi - lo) * (R - 1)
    i = min(int(t), R - 2)
    f = t - i
    return ((1 - f) * table[1, i] + f * table[1, i + 1],
            (1 - f) * table[2, i] + f * table[2, i + 1],
            (1 - f) * table[3, i] + f * table[3, i + 1])


@nb.njit(cache=True)
def _contacts_wear(a, b, N, mu, G, C11, C22, C23, cx, cy, sp, V, m, n, parabolic, hertz, law,
                   out_strips, out_regions, usfd=False):
    """Strip depths per passage (nc, m), volume rates per region (nc, 4) and volume rates
    (nc,) of many contacts; ``hertz`` replaces the bound's pressure by Hertz's; ``usfd``
    applies the USFD Tγ/A law (:mod:`wearsim.wear.energy`, regions = its bands) instead
    of Archard's."""
    nc = a.size
    rate = np.zeros(nc)
    cells = np.zeros((9, m, n))
    for k in range(nc):
        if not N[k] > 0.0:
            continue
        fastsim_cells_nb(a[k], b[k], N[k], mu, G, C11[k], C22[k], C23[k], cx[k], cy[k], sp[k],
                         m, n, parabolic, V, False, cells)
        if usfd:
            rate[k] = usfd_cell_wear_nb(cells, a[k], b[k], V, law, out_strips[k],
                                        out_regions[k])
            continue
        if hertz:
            hertz_cell_pressure_nb(a[k], b[k], N[k], m, n, cells[CELL_PRESSURE])
        rate[k] = cell_wear_nb(cells, b[k], V, law, out_strips[k], out_regions[k])
    return rate


def contact_wear(points: np.ndarray, speed: float, material: ContactMaterial,
                 wear_map: WearMap | UsfdLaw, m: int, n: int, pressure: str = "hertz"
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Wear of contact states ``points`` (..., len(HISTORY_FIELDS)) by the law ``wear_map``.

    A :class:`WearMap` is Archard's law with Jendel's map (docs/methods.md §7), a
    :class:`wearsim.wear.energy.UsfdLaw` the USFD Tγ/A function (§20, which uses the
    tractions and slip, not the pressure; its regions are the bands mild, severe,
    catastrophic and an unused fourth).

    The slip field is FASTSIM's with the material's traction bound; ``pressure`` (one of
    :data:`PRESSURES`) is that of the wear map and Archard's law. Returns the depth
    each strip's ring loses in one passage, shaped (..., m) (m), the volume rate of
    each contact (...,) (m³/s) and its split by wear-map region (..., 4) (m³/s); zero
    where N = 0.
    """
    if pressure not in PRESSURES:
        raise ValueError(f"unknown wear pressure {pressure!r}; expected one of "
                         f"{', '.join(PRESSURES)}")
    shape = points.shape[:-1]
    flat = points.reshape(-1, points.shape[-1])
    N = np.nan_to_num(flat[:, _F["N"]])
    loaded = N > 0
    a = np.where(loaded, flat[:, _F["a"]], 1.0)
    b = np.where(loaded, flat[:, _F["b"]], 1.0)
    C11, C22, C23, _ = creep_coefficients(a / b, material.poisson_ratio)
    strips = np.zeros((flat.shape[0], m))
    regions = np.zeros((flat.shape[0], len(WEAR_REGIONS)))
    rate = _contacts_wear(np.ascontiguousarray(a), np.ascontiguousarray(b), N,
                          material.friction, material.shear_modulus,
                          np.ascontiguousarray(C11, float), np.ascontiguousarray(C22, float),
                          np.ascontiguousarray(C23, float),
                          np.nan_to_num(flat[:, _F["creep_x"]]),
                          np.nan_to_num(flat[:, _F["creep_y"]]),
                          np.nan_to_num(flat[:, _F["spin"]]), speed, m, n,
                          material.parabolic, pressure == "hertz", wear_map.as_array(), strips,
                          regions, isinstance(wear_map, UsfdLaw))
    return (strips.reshape(*shape, m), rate.reshape(shape),
            regions.reshape(*shape, len(WEAR_REGIONS)))


def _coefficient_grid(poisson_ratio: float, count: int = 801) -> np.ndarray:
    """Kalker's C11, C22, C23 on a log grid of a/b from 1/50 to 50 (rows a/b, C11, C22,
    C23); linear interpolation on it is within 1e-4 of the coefficients (smooth in log a/b)."""
    ratio = np.exp(np.linspace(math.log(0.02), math.log(50.0), count))
    c11, c22, c23, _ = creep_coefficients(ratio, poisson_ratio)
    return np.ascontiguousarray(np.stack([ratio, c11, c22, c23]).astype(float))


class PatchWear(NamedTuple):
    """The wear of contact states on their rebuilt patches (:func:`kp_contact_wear`)."""

    strips: np.ndarray     # (S, 4, 2, MAX_PATCHES, m) depth per passage [m]
    rate: np.ndarray       # (S, 4, 2, MAX_PATCHES) volume rate [m³/s]
    regions: np.ndarray    # (..., 4) the rate split by wear-map region [m³/s]
    y_strip: np.ndarray    # (S, 4, 2, MAX_PATCHES, m) strips' wheel positions [m]
    width: np.ndarray      # the strips' lateral widths [m]
    cos_gamma: np.ndarray  # cos γ of the strips (lateral over arc width)
    y_ref: np.ndarray      # (S, 4, 2, MAX_PATCHES) each patch's load-weighted position [m]
    rebuilt: int           # wheels whose patches were rebuilt
    unsettled: int         # of those, the ones whose elastic-strip problem did not settle


def kp_contact_wear(points: np.ndarray, kp: KPContacts, speed: float, material: ContactMaterial,
                    wear_map: WearMap | UsfdLaw, n: int, dy: np.ndarray | None = None
                    ) -> PatchWear:
    """Wear of contact states ``points`` (S, 4, 2, P, F) on Kik-Piotrowski patches.

    ``dy`` (S, 4): the wheelsets' displacements of the states (default ``kp.dy``). Each
    wheel's patches are rebuilt at its Δy carrying the sum of its slots' N
    (:func:`wearsim.contact.kp_tables.kp_patches_nb`); the pressure is the patch's own
    (semi-elliptic per strip, docs/methods.md §19); ``m`` is the tables' strip count.
    ``wear_map``: Archard's law with Jendel's map, or the USFD function applied to each
    patch's Tγ and its own area (§20; the regions are then its bands).
    Results are per *patch* (axis of MAX_PATCHES in place of the slots): strip depths per
    passage (S, 4, 2, MAX_PATCHES, m) [m], volume rates (S, 4, 2, MAX_PATCHES) [m³/s],
    their split by region (..., 4), the strips' wheel positions [m], lateral widths [m]
    and cos γ (S, 4, 2, MAX_PATCHES, m), and each patch's load-weighted position on the
    wheel (S, 4, 2, MAX_PATCHES) [m]; NaN where there is no patch (:class:`PatchWear`,
    with the count of rebuilt wheels and of those whose strips did not settle).
    """
    dy = kp.dy if dy is None else dy
    S, W, _, P = points.shape[:4]
    m, C = kp.tables[0].m, MAX_PATCHES
    grid = _coefficient_grid(material.poisson_ratio)
    law = wear_map.as_array()
    shapes = ((C, m), (C, len(WEAR_REGIONS)), (C, m), (C, m), (C, m), (C,))
    results = [np.zeros((S, W, 2) + sh) for sh in shapes]
    rate = np.zeros((S, W, 2, C))
    side = np.ascontiguousarray(np.broadcast_to(np.arange(2)[None, :], (S, 2)).reshape(-1))
    rebuilt = unsettled = 0
    for w in range(W):
        t = kp.tables[w if len(kp.tables) > 1 else 0]
        pts = points[:, w].reshape(S * 2, P, points.shape[-1])
        node = np.clip(np.rint((np.repeat(dy[:, w], 2) - t.dy[0]) / (t.dy[1] - t.dy[0])),
                       0, t.dy.size - 1).astype(int)
        y_slot = np.where(side[:, None] == 0, t.sides[0].y_slot[:, node].T,
                          t.sides[1].y_slot[:, node].T)
        out = [np.zeros((S * 2,) + sh) for sh in shapes]
        r, done, failed = _kp_contacts_wear(
            t.sides[0].args(), t.sides[1].args(), t.wheel_force, t.approach,
            t.dy, t.roll, t.z_axle, t.running_circle_half_distance,
            t.epsilon, t.e_star, m, t.n,
            np.ascontiguousarray(np.repeat(dy[:, w], 2), float), side,
            np.ascontiguousarray(np.nan_to_num(pts[..., _F["N"]])),
            np.ascontiguousarray(y_slot), material.friction,
            material.shear_modulus, grid,
            np.ascontiguousarray(np.nan_to_num(pts[..., _F["creep_x"]])),
            np.ascontiguousarray(np.nan_to_num(pts[..., _F["creep_y"]])),
            np.ascontiguousarray(np.nan_to_num(pts[..., _F["spin"]])),
            speed, n, law, isinstance(wear_map, UsfdLaw), *out)
        rate[:, w] = r.reshape(S, 2, C)
        rebuilt, unsettled = rebuilt + int(done), unsettled + int(failed)
        for res, o in zip(results, out, strict=True):
            res[:, w] = o.reshape((S, 2) + o.shape[1:])
    strips, regions, y_strip, width, cos_g, y_ref = results
    return PatchWear(strips, rate, regions, y_strip, width, cos_g, y_ref, rebuilt, unsettled)


def strip_positions(points: np.ndarray, side: int, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Wheel lateral coordinate of the strip centres (..., m) and the strips' lateral width.

    Strip i lies at η_i = b (-1 + (2i + 1)/m) across the patch; the contact frame's
    η points to the right in the track frame, i.e. towards the field on the right
    wheel and towards the flange on the left one, so on the wheel's coordinate the
    strip is at y_wheel - σ η_i cos γ, and its lateral width is (2b/m) cos γ.
    """
    b = points[..., _F["b"]][..., None]
    cos_g = np.cos(points[..., _F["contact_angle"]])[..., None]
    eta = b * (-1.0 + (2.0 * np.arange(m) + 1.0) / m)
    centre = points[..., _F["y_wheel"]][..., None] - SIDE_SIGN[side] * eta * cos_g
    width = np.broadcast_to(2.0 * b / m * cos_g, centre.shape)
    return centre, width


# --------------------------------------------------------------------------------------
# Jendel
# --------------------------------------------------------------------------------------


def sample_states(sim: SimulationResult, L_sample: float) -> tuple[np.ndarray, float]:
    """Contact states every ``L_sample`` of running, by linear interpolation in distance.

    Samples are at the middles of the ``L_sample`` intervals of the simulated length;
    a contact slot active at only one of the two neighbouring output steps takes
    that step's state when it is the nearer one (contacts that appear or vanish).
    Returns (states (S, 4, 2, P, F), the running distance each sample stands for).
    """
    s0, s1 = float(sim.distance[0]), float(sim.distance[-1])
    count = max(1, int(math.floor((s1 - s0) / L_sample + 1e-9)))
    weight = (s1 - s0) / count
    where = s0 + weight * (np.arange(count) + 0.5)
    x = np.interp(where, sim.distance, np.arange(sim.distance.size))
    i = np.minimum(np.floor(x).astype(int), sim.distance.size - 2)
    t = (x - i)[:, None, None, None, None]
    lo, hi = sim.points[i], sim.points[i + 1]
    on_lo = lo[..., :1] > 0
    on_hi = hi[..., :1] > 0
    both = on_lo & on_hi
    states = np.where(both, lo * (1 - t) + hi * t,
                      np.where(on_lo & (t < 0.5), lo, np.where(on_hi & (t >= 0.5), hi, 0.0)))
    return states, weight


def _sample_dy(sim: SimulationResult, dy: np.ndarray, L_sample: float) -> np.ndarray:
    """The wheelsets' displacements (n_out, 4) at the samples of :func:`sample_states`
    (linear in distance, the same sample positions)."""
    s0, s1 = float(sim.distance[0]), float(sim.distance[-1])
    count = max(1, int(math.floor((s1 - s0) / L_sample + 1e-9)))
    where = s0 + (s1 - s0) / count * (np.arange(count) + 0.5)
    return np.stack([np.interp(where, sim.distance, dy[:, w]) for w in range(dy.shape[1])],
                    axis=1)


def jendel_wear(sim: SimulationResult, wheels: dict[str, Profile], material: ContactMaterial,
                wear_map: WearMap | UsfdLaw, *, m: int = 50, n: int = 50,
                L_sample: float | None = None, dy: float = 5e-5, smoothing: str = "lpass2",
                cutoff_wavelength: float = 5e-3,
                nominal_radius: float = 0.46, pressure: str = "hertz",
                kp: KPContacts | None = None) -> WearResult:
    """Jendel's pipeline (docs/methods.md §8) for every wheel of one simulation.

    ``wheels`` maps wheel ids to their current profiles (for the ring radii r(y));
    ``pressure`` is the contact pressure of the wear map (:data:`PRESSURES`). With ``kp``
    the cells are those of the Kik-Piotrowski patches (:class:`KPContacts`; ``pressure``
    is then the patch's, ``m`` the tables' strip count, and the strips lie where the
    patch's strips are on the wheel).
    """
    if L_sample is None:
        L_sample = 2.0 * math.pi * nominal_radius
    states, weight = sample_states(sim, L_sample)
    patches = None
    if kp is None:
        strips, rate, regions = contact_wear(states, sim.speed, material, wear_map, m, n,
                                             pressure)
    else:
        patches = kp_contact_wear(states, kp, sim.speed, material, wear_map, n,
                                  _sample_dy(sim, kp.dy, L_sample))
        strips, rate, regions, y_kp, w_kp, cos_kp, *_ = patches
        pressure = "kp"
    some_wheel = next(iter(wheels.values()))
    y = lateral_grid(0.5 * (some_wheel.y[-1] - some_wheel.y[0]), dy) + 0.5 * (
        some_wheel.y[-1] + some_wheel.y[0])
    depth, archard, volume, by_region = {}, {}, {}, {}
    for w in WHEEL_IDS:
        i, side = sim.wheel(w)
        pts = states[:, i, side]                  # (S, P, F)
        if kp is None:
            centre, width = strip_positions(pts, side, m)
            cos_g = np.cos(pts[..., _F["contact_angle"]])[..., None]
        else:
            centre, width, cos_g = y_kp[:, i, side], w_kp[:, i, side], cos_kp[:, i, side]
        wheel = wheels[w]
        r_strip = nominal_radius + np.nan_to_num(wheel.z_at(np.clip(
            np.nan_to_num(centre), wheel.y[0], wheel.y[-1])))
        # one sample = L_sample of running = weight / (2π r) passages of each ring;
        # the strip's normal depth Δζ over its arc width is Δζ / cos γ radially
        radial = strips[:, i, side] / cos_g * weight / (2.0 * math.pi * r_strip)
        on = np.isfinite(centre) & (radial > 0)
        raw = accumulate_strips(y, centre[on], width[on], radial[on])
        depth[w] = smooth_depth(y, raw, smoothing, cutoff_wavelength)
        r_grid = nominal_radius + _z_or_zero(wheel, y)
        archard[w] = float(np.sum(rate[:, i, side]) * weight / sim.speed)
        by_region[w] = np.sum(regions[:, i, side], axis=(0, 1)) * weight / sim.speed
        volume[w] = ring_volume(y, depth[w], r_grid)
    return _result("jendel", y, depth, archard, volume, by_region, pressure, sim,
                   {"L_sample": L_sample, "samples": float(states.shape[0]),
                    **_solve_counts(patches)})


# --------------------------------------------------------------------------------------
# Persson
# --------------------------------------------------------------------------------------


def persson_wear(sim: SimulationResult, wheels: dict[str, Profile], material: ContactMaterial,
                 wear_map: WearMap | UsfdLaw, axes: Stat2Axes, *, m: int = 16, n: int = 16,
                 cutoff_wavelength: float = 5e-3, nominal_radius: float = 0.46,
                 ring_area_from_radius: bool = False, conserve_volume: bool = False,
                 spread_over_patch: bool = False, pressure: str = "hertz",
                 kp: KPContacts | None = None) -> WearResult:
    """Persson's pipeline (docs/methods.md §9) for every wheel of one simulation.

    The faithful default places each output step's wear rate of a contact point at
    the point's lateral position, builds Stat2 per contact point, filters with
    lpass2 and divides the volume by the ring area 2π r0 dx. ``pressure`` is the
    contact pressure of the wear map (:data:`PRESSURES`). With ``kp`` (:class:`KPContacts`)
    the cells are those of the Kik-Piotrowski patches (``m`` the tables' strip count) and
    ``spread_over_patch`` spreads over the patch's strips.
    """
    patches = None
    if kp is None:
        strips, rate, regions = contact_wear(sim.points, sim.speed, material, wear_map, m, n,
                                             pressure)
    else:
        patches = kp_contact_wear(sim.points, kp, sim.speed, material, wear_map, n)
        strips, rate, regions, y_kp, w_kp, cos_kp, ref_kp, *_ = patches
        pressure = "kp"
    n_samples = sim.time.size
    duration = n_samples * float(sim.time[1] - sim.time[0])
    y = axes.x
    depth, archard, volume, by_region = {}, {}, {}, {}
    for w in WHEEL_IDS:
        i, side = sim.wheel(w)
        pts = sim.points[:, i, side]              # (T, P, F)
        wheel = wheels[w]
        curve = np.zeros(y.size)
        for p in range(pts.shape[1] if kp is None else MAX_PATCHES):
            if kp is not None and spread_over_patch:
                strip_rate = strips[:, i, side, p] * (w_kp[:, i, side, p] / cos_kp[
                    :, i, side, p]) * sim.speed
                position, values = y_kp[:, i, side, p], strip_rate
            elif kp is not None:  # the patch's rate at its load-weighted position
                position, values = ref_kp[:, i, side, p], rate[:, i, side, p]
            elif spread_over_patch:
                centre, width = strip_positions(pts[:, p], side, m)
                strip_rate = strips[:, i, side, p] * (width / np.cos(
                    pts[:, p, _F["contact_angle"]])[:, None]) * sim.speed
                position, values = centre, strip_rate
            else:
                position, values = pts[:, p, _F["y_wheel"]], rate[:, i, side, p]
            on = np.isfinite(position) & (values > 0)
            curve += stat2(position[on], values[on], n_samples, axes,
                           conserve_volume=conserve_volume)
        filtered = lpass2(curve, axes.dx, cutoff_wavelength)
        radius = (nominal_radius + _z_or_zero(wheel, y) if ring_area_from_radius
                  else nominal_radius)
        depth[w] = filtered * duration / (2.0 * math.pi * radius * axes.dx)
        archard[w] = float(np.sum(rate[:, i, side]) * duration / n_samples)
        by_region[w] = np.sum(regions[:, i, side], axis=(0, 1)) * duration / n_samples
        volume[w] = ring_volume(y, depth[w], nominal_radius + _z_or_zero(wheel, y))
    return _result("persson", y, depth, archard, volume, by_region, pressure, sim,
                   {"stat2_dx": axes.dx, "stat2_dy": axes.dy, **_solve_counts(patches)})


def _solve_counts(patches: PatchWear | None) -> dict[str, float]:
    """The wear's patch rebuilds and those that did not settle (``details`` of
    :class:`WearResult`; none with Hertz contact)."""
    if patches is None:
        return {}
    return {"patch_rebuilds": float(patches.rebuilt),
            "patch_unsettled": float(patches.unsettled)}


# --------------------------------------------------------------------------------------


def _z_or_zero(wheel: Profile, y: np.ndarray) -> np.ndarray:
    inside = (y >= wheel.y[0]) & (y <= wheel.y[-1])
    out = np.zeros(y.shape)
    out[inside] = wheel.z_at(y[inside])
    return out


def _result(model, y, depth, archard, volume, by_region, pressure, sim, details
            ) -> WearResult:
    groups, group_volume, group_archard, group_region = {}, {}, {}, {}
    for name, members in wheel_groups().items():
        groups[name] = np.mean([depth[w] for w in members], axis=0)
        group_volume[name] = float(np.mean([volume[w] for w in members]))
        group_archard[name] = float(np.mean([archard[w] for w in members]))
        group_region[name] = np.mean([by_region[w] for w in members], axis=0)
    distance = float(sim.distance[-1] - sim.distance[0])
    return WearResult(model=model, y=y, depth=depth, archard_volume=archard, volume=volume,
                      groups=groups, group_volume=group_volume,
                      group_archard_volume=group_archard, region_volume=by_region,
                      group_region_volume=group_region, pressure=pressure,
                      distance=distance, details=details)
