"""Non-Hertzian contact patches by Kik & Piotrowski's method (docs/methods.md §19).

Method (J. Piotrowski and W. Kik, "A simplified model of wheel/rail contact mechanics
for non-Hertzian problems and its application in rail vehicle dynamic simulations",
Vehicle System Dynamics 46 (2008) 27-48):

- the undeformed normal gap between the real profiles, ``f(y)``, is taken around the
  wheel with the wheelset in its position (the bodies overlap by the rigid penetration
  ``o(y) = -f(y) > 0`` where they would interpenetrate);
- the contact region is the *virtual* interpenetration of the profiles by ``ε δ``,
  ``δ`` the largest rigid penetration of the wheel and ``ε = 0.55`` (the paper's
  penetration reduction factor): the interpenetration function is
  ``g(y) = o(y) - (1 - ε) δ`` and every connected run of ``g > 0`` is one patch (two
  runs that touch become one patch, a run that a rising gap cuts in two becomes two);
- along the rolling direction each strip is the interpenetration of the wheel's circle
  with the straight rail: half-length ``x_l(y) = sqrt(2 R_x(y) g(y))``, with the wheel's
  rolling-direction radius in the contact plane ``R_x = r(y) / cos γ(y)`` (rolling
  radius ``r(y)`` and contact angle ``γ(y)`` of the strip);
- the pressure is semi-elliptic along each strip, ``p(x, y) = P0 sqrt(x_l(y)^2 - x^2)``
  (Hertz's shape when the gap is a quadric);
- the normal force follows from the elastic approach at the patch's geometrical contact
  point (largest penetration ``δ_p``, at ``(0, y_c)``) by Boussinesq's half-space
  influence: ``δ_p = 1/(π E*) ∫∫ p / sqrt(x^2 + (y - y_c)^2) dA``, so
  ``P0 = π E* δ_p / I1`` and ``N = P0 I2`` with ``I1 = ∫∫ sqrt(x_l^2 - x^2) / r dA``,
  ``I2 = ∫∫ sqrt(x_l^2 - x^2) dA``. The method is non-iterative for a given position.

Discretisation: ``m`` strips of equal width on the wheel profile coordinate across each
patch (its edges found where ``g`` crosses zero), ``n`` cells per strip; the influence
of each cell on the contact point is the exact integral of ``1/r`` over the rectangle
(corner function ``x asinh(y/|x|) + y asinh(x/|y|)``), the pressure taken at the cell
centre, so the singular cell is integrated exactly. Strip widths are arc lengths of the
profile (``du / cos γ``); the rigid normal penetration is the vertical overlap times
``cos γ``.

Tangential contact on the patch: FASTSIM strip by strip (Kalker 1982, as adapted by
Piotrowski & Kik 2008): the strips of the patch with their own half-lengths, the
traction bound ``μ p`` of the patch's own pressure, and Kalker's flexibilities
``L1, L2, L3`` of the patch's equivalent ellipse (same area, semi-axis ratio
``half_length / half_width``). On an elliptical patch this is FASTSIM with the
elliptic bound exactly. The cell field has the layout of
:data:`wearsim.contact.fastsim.CELL_FIELDS`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from wearsim.contact.fastsim import CELL_FIELDS, _store_cell, flexibilities_nb
from wearsim.contact.geometry import WheelsetOnTrack, _gauge_point, rail_in_side_frame
from wearsim.contact.kalker import creep_coefficients
from wearsim.conventions import SIDE_SIGN
from wearsim.profiles.profile import Profile, inclined, profile_spline

__all__ = [
    "EPSILON",
    "Patch",
    "WheelOverRail",
    "kp_influence_nb",
    "patch_fastsim",
    "strip_fastsim_cells_nb",
]

EPSILON = 0.55  # Piotrowski & Kik (2008): penetration reduction factor δ0 = ε δ
MIN_COS = 0.2   # contact angles beyond acos(0.2) = 78° (the flange back) carry no patch


@dataclass(frozen=True)
class Patch:
    """One non-Hertzian contact patch of a wheel (SI units; side frame of the wheel).

    Per strip (arrays of length m): ``strip_y_wheel`` wheel profile coordinate [m],
    ``strip_y_rail`` rail profile coordinate [m], ``strip_s`` arc-length position in the
    contact plane from the patch's reference point [m], ``strip_width`` [m],
    ``strip_half_length`` [m], ``strip_angle`` contact angle [rad], ``strip_radius``
    rolling radius [m], ``strip_pressure`` the pressure on the strip's centre line
    (x = 0) [Pa], ``strip_load`` the normal force the strip carries [N].
    """

    Fn: float                 # normal force [N]
    penetration: float        # rigid normal penetration at the geometrical contact point [m]
    y_wheel: float            # pressure-weighted reference point on the wheel profile [m]
    y_rail: float             # the same on the (uninclined) rail profile [m]
    u: float                  # the same in the side frame (lateral, + towards the field) [m]
    contact_angle: float      # pressure-weighted contact angle [rad]
    rolling_radius: float     # wheel rolling radius at the reference point [m]
    half_length: float        # largest strip half-length [m]
    half_width: float         # half the patch's extent across the profile (arc length) [m]
    area: float               # area of the patch [m^2]
    pmax: float               # peak pressure [Pa]
    vertical_force: float     # sum of the strips' N cos γ [N]
    lateral_force: float      # sum of the strips' N sin γ [N] (rail on wheel, side frame)
    strip_y_wheel: np.ndarray
    strip_y_rail: np.ndarray
    strip_s: np.ndarray
    strip_width: np.ndarray
    strip_half_length: np.ndarray
    strip_angle: np.ndarray
    strip_radius: np.ndarray
    strip_pressure: np.ndarray
    strip_load: np.ndarray

    @property
    def equivalent_ellipse(self) -> tuple[float, float]:
        """Semi-axes (a, b) [m] of the ellipse with the patch's area and with
        a / b = half_length / half_width (for Kalker's coefficients and flexibilities)."""
        ratio = self.half_length / self.half_width
        b = math.sqrt(self.area / (math.pi * ratio))
        return ratio * b, b


# --------------------------------------------------------------------------------------
# The placed profiles
# --------------------------------------------------------------------------------------


class WheelOverRail:
    """One wheel above its rail in the side frame; gaps for any wheelset position.

    ``scan_step`` [m]: the step of the wheel samples along which patches are searched.

    ``side``: 0 left, 1 right. The rail is inclined and placed by the gauge as in
    :func:`wearsim.contact.geometry.rail_in_side_frame`; the wheel as in
    :func:`wearsim.contact.geometry.wheel_rail_gap`.
    """

    def __init__(self, wheel: Profile, rail: Profile, setup: WheelsetOnTrack, side: int,
                 scan_step: float = 5e-5):
        self.setup = setup
        self.sigma = SIDE_SIGN[side]
        self.wheel = wheel
        self.wheel_spline = profile_spline(wheel)
        self.u0, self.h, self.zr = rail_in_side_frame(rail, setup)
        tilted = inclined(rail, setup.rail_inclination)
        self.z_top = float(np.min(tilted.z))
        self.y_gp = _gauge_point(tilted, self.z_top + setup.gauge_depth)
        self.beta = math.atan(setup.rail_inclination)
        self.y_range = (float(wheel.y[0]), float(wheel.y[-1]))
        # wheel samples for the compiled search (linear between them: < 0.1 µm at 50 µm)
        self.scan_step = scan_step
        count = int(math.floor((self.y_range[1] - self.y_range[0]) / scan_step)) + 1
        self.y_scan = self.y_range[0] + scan_step * np.arange(count)
        self.Z_scan = np.ascontiguousarray(setup.nominal_radius + self.wheel_spline(self.y_scan))
        self.slope_scan = np.ascontiguousarray(self.wheel_spline(self.y_scan, 1))
        self.norm_scan = 1.0 / np.sqrt(1.0 + self.slope_scan**2)
        self.rail_frame = np.array([0.5 * setup.gauge + self.y_gp, self.z_top,
                                    math.cos(self.beta), math.sin(self.beta)])

    def section(self, y_wheel: np.ndarray, dy: float, roll: float, z_axle: float) -> dict:
        """Wheel and rail across the profile at wheel points ``y_wheel`` (m).

        Returns arrays: ``u`` side-frame lateral position, ``gap`` vertical gap (m, < 0
        where the profiles overlap), ``angle`` local contact angle (rad), ``radius``
        rolling radius (m), ``y_rail`` rail profile coordinate (m).
        """
        s = self.setup
        y_wheel = np.asarray(y_wheel, float)
        z_w = self.wheel_spline(y_wheel)
        slope = self.wheel_spline(y_wheel, 1)
        U = s.running_circle_half_distance - y_wheel
        Z = s.nominal_radius + z_w
        phis = self.sigma * roll
        c, sn = math.cos(phis), math.sin(phis)
        u = self.sigma * dy + U * c - Z * sn
        z = z_axle + U * sn + Z * c
        u_rail = self.u0 + self.h * np.arange(self.zr.size)
        gap = np.interp(u, u_rail, self.zr) - z
        gap[(u < u_rail[0]) | (u > u_rail[-1])] = 1.0  # no rail head there: far apart
        angle = np.arctan(slope) - phis
        # the rail point under the wheel point, back in the uninclined rail profile
        y_inc = 0.5 * s.gauge + self.y_gp - u
        z_inc = z + gap + self.z_top
        y_rail = y_inc * math.cos(self.beta) + z_inc * math.sin(self.beta)
        return {"u": u, "gap": gap, "angle": angle, "radius": Z, "y_rail": y_rail}


# --------------------------------------------------------------------------------------
# Compiled kernels
# --------------------------------------------------------------------------------------


@nb.njit(cache=True, inline="always")
def _corner(x, y):
    """∫_0^x ∫_0^y dA / sqrt(x'^2 + y'^2) (odd in x and in y)."""
    if x == 0.0 or y == 0.0:
        return 0.0
    return x * math.asinh(y / abs(x)) + y * math.asinh(x / abs(y))


@nb.njit(cache=True)
def kp_influence_nb(s, width, half_length, n):
    """The two integrals of Kik & Piotrowski's normal problem for one patch.

    Strips centred at ``s`` (from the geometrical contact point, m) of widths ``width``
    and half-lengths ``half_length`` [m], ``n`` cells per strip. Returns
    ``(I1, I2)``: I1 = ∫∫ sqrt(x_l^2 - x^2) / r dA [m^2], I2 = ∫∫ sqrt(x_l^2 - x^2) dA
    [m^3], midpoint pressure per cell, exact influence of each cell on the point (the
    cells are symmetric in x: one half is summed twice; neighbouring cells share the
    corner values).
    """
    i1 = 0.0
    i2 = 0.0
    half = n // 2
    for i in range(s.size):
        xl = half_length[i]
        if xl <= 0.0:
            continue
        dx = 2.0 * xl / n
        y_lo = s[i] - 0.5 * width[i]
        y_hi = s[i] + 0.5 * width[i]
        g_prev = _corner(xl, y_hi) - _corner(xl, y_lo)  # column at x = x_l
        for j in range(half):
            x = xl - (j + 0.5) * dx
            x_lo = xl - (j + 1) * dx
            g_lo = _corner(x_lo, y_hi) - _corner(x_lo, y_lo)
            p = math.sqrt(max(xl * xl - x * x, 0.0))
            i1 += 2.0 * p * (g_prev - g_lo)
            i2 += 2.0 * p * dx * width[i]
            g_prev = g_lo
        if n % 2 == 1:  # the middle cell, [-dx/2, dx/2]
            i1 += xl * 2.0 * g_prev
            i2 += xl * dx * width[i]
    return i1, i2


@nb.njit(cache=True)
def strip_fastsim_cells_nb(y, width, half_length, pressure, mu, L1, L2, L3, creep_x, creep_y,
                           spin, n, V, out):
    """FASTSIM strip by strip on a non-elliptic patch; cell field to ``out`` (9, m, n).

    Strip i: lateral position ``y[i]`` from the point where the creepages are given [m],
    width ``width[i]``, half-length ``half_length[i]`` [m] and centre-line pressure
    ``pressure[i]`` [Pa]; the pressure along the strip is semi-elliptic,
    p = pressure[i] sqrt(1 - x^2 / x_l^2), and the traction bound is mu p. Along each
    strip from the leading edge (Kalker 1982):

        tau_x(x - dx) = tau_x(x) - (xi/L1 - phi y/L3) dx
        tau_y(x - dx) = tau_y(x) - (eta/L2 + phi x_mid/L3) dx

    slip where |tau| exceeds the bound (tau set to the bound, rigid slip velocity
    V (xi - phi y, eta + phi x)). Returns (Fx, Fy, Mz, slip area fraction) on the wheel.
    """
    fx = 0.0
    fy = 0.0
    mz = 0.0
    a_slip = 0.0
    a_tot = 0.0
    ry = creep_y / L2
    rs = spin / L3
    for i in range(y.size):
        yi = y[i]
        ai = half_length[i]
        if ai <= 0.0:  # an empty strip: zero cells
            for j in range(n):
                _store_cell(out, i, j, 0.0, yi, 0.0, 0.0, 0.0, False, 0.0, 0.0, 0.0)
            continue
        dx = 2.0 * ai / n
        da = dx * width[i]
        dtx = -(creep_x / L1 - rs * yi) * dx
        tx = 0.0
        ty = 0.0
        for j in range(n):
            x = ai - (j + 0.5) * dx
            if j == 0:
                step = 0.5 * dx
                ix = 0.5 * dtx
            else:
                step = dx
                ix = dtx
            tx += ix
            ty += -(ry + rs * (x + 0.5 * step)) * step
            t = x / ai
            p = pressure[i] * math.sqrt(max(1.0 - t * t, 0.0))
            gb = mu * p
            tt = tx * tx + ty * ty
            slipping = tt > gb * gb
            vx = 0.0
            vy = 0.0
            if slipping:
                f = gb / math.sqrt(tt)
                vx = V * (creep_x - spin * yi)
                vy = V * (creep_y + spin * x)
                tx *= f
                ty *= f
                a_slip += da
            a_tot += da
            fx += tx * da
            fy += ty * da
            mz += (x * ty - yi * tx) * da
            _store_cell(out, i, j, x, yi, p, tx, ty, slipping, vx, vy, da)
    return fx, fy, mz, a_slip / a_tot if a_tot > 0.0 else 0.0


# --------------------------------------------------------------------------------------
# Patches of one wheel (compiled)
# --------------------------------------------------------------------------------------

# patches of one wheel: a worn wheel, pressed into its rail by the tables' deeper
# approaches, can touch in five places (tread bands, the root, a grooved flange face)
MAX_PATCHES = 8
# scalar fields of a patch in the kernel's output
(P_FN, P_PEN, P_YW, P_YR, P_U, P_ANG, P_RAD, P_HL, P_HW, P_AREA, P_PMAX, P_FZ,
 P_FY) = range(13)
# strip fields
S_YW, S_YR, S_S, S_W, S_HL, S_ANG, S_RAD, S_P, S_LOAD = range(9)


@nb.njit(cache=True, inline="always")
def _point(yq, yw0, hw, Zw, Sw, b0, dys, c, s, zc, u0, h, zr):
    """Wheel point at profile coordinate yq (linear in the wheel samples) over its rail.

    Returns (u, gap, angle, radius, rail depth)."""
    x = (yq - yw0) / hw
    i = min(max(int(x), 0), Zw.size - 2)
    t = x - i
    Z = Zw[i] * (1.0 - t) + Zw[i + 1] * t
    slope = Sw[i] * (1.0 - t) + Sw[i + 1] * t
    U = b0 - yq
    u = dys + U * c - Z * s
    z = zc + U * s + Z * c
    xr = (u - u0) / h
    if xr < 0.0 or xr > zr.size - 1:
        return u, 1.0, math.atan(slope), Z, z + 1.0  # no rail head there: far apart
    j = min(int(xr), zr.size - 2)
    tr = xr - j
    depth = zr[j] * (1.0 - tr) + zr[j + 1] * tr
    return u, depth - z, math.atan(slope), Z, depth


# No fast-math here: with it (contraction, reassociation) the compiled scan depended on
# what was compiled with it, and a first run (kernels compiled in the run) gave other
# numbers than later runs (kernels from numba's cache): up to 5e-9 apart in the wear.
@nb.njit(cache=True)
def _overlap_scan(yw0, hw, Zw, Sw, Nw, b0, dys, phis, zc, u0, h, zr, min_cos):
    """Rigid normal overlap (m, > 0 where the profiles interpenetrate) at every wheel sample;
    -1 off the rail head and on near-vertical faces (cos γ < min_cos).

    cos γ = cos(atan(z_w') - φ) = (cos φ + z_w' sin φ) Nw, Nw = 1 / sqrt(1 + z_w'^2)."""
    c, s = math.cos(phis), math.sin(phis)
    N = Zw.size
    over = np.empty(N)
    inv_h = 1.0 / h
    last = zr.size - 1
    for i in range(N):
        U = b0 - (yw0 + i * hw)
        u = dys + U * c - Zw[i] * s
        z = zc + U * s + Zw[i] * c
        xr = (u - u0) * inv_h
        ca = (c + Sw[i] * s) * Nw[i]
        if xr < 0.0 or xr > last or ca < min_cos:
            over[i] = -1.0
            continue
        j = min(int(xr), last - 1)
        tr = xr - j
        over[i] = -(zr[j] + tr * (zr[j + 1] - zr[j]) - z) * ca
    return over


@nb.njit(cache=True)
def _patches_nb(yw0, hw, Zw, Sw, Nw, b0, dys, phis, zc, u0, h, zr, rail_frame, epsilon, e_star,
                m, n, min_cos, out, strips):
    """Kik-Piotrowski patches of one wheel in one position (module docstring).

    ``yw0, hw, Zw, Sw, Nw``: wheel samples (first y, step, r0 + z_w, dz_w/dy,
    1/sqrt(1 + (dz_w/dy)^2)); ``b0`` running
    circle half distance; ``dys, phis, zc``: the side frame's displacement and roll and the
    axle height; ``u0, h, zr``: the rail grid; ``rail_frame`` (gauge/2 + y_gp, z_top,
    cos β, sin β) to go back to the rail profile. Fills ``out[p, P_*]`` and
    ``strips[p, S_*, :m]`` and returns the number of patches (at most MAX_PATCHES).
    """
    over = _overlap_scan(yw0, hw, Zw, Sw, Nw, b0, dys, phis, zc, u0, h, zr, min_cos)
    N = Zw.size
    count = 0
    r0 = 0
    while r0 < N and count < MAX_PATCHES:
        # one region of rigid overlap (o > 0): its own penetration δ and level (1 - ε) δ
        if over[r0] <= 0.0:
            r0 += 1
            continue
        r1 = r0
        ib = r0
        while r1 < N and over[r1] > 0.0:
            if over[r1] > over[ib]:
                ib = r1
            r1 += 1
        count = _region_patches(over, r0, r1, ib, yw0, hw, Zw, Sw, b0, dys, phis, zc, u0, h,
                                zr, rail_frame, epsilon, e_star, m, n, out, strips, count)
        r0 = r1
    return count


@nb.njit(cache=True)
def _region_patches(over, r0, r1, ib, yw0, hw, Zw, Sw, b0, dys, phis, zc, u0, h, zr,
                    rail_frame, epsilon, e_star, m, n, out, strips, count):
    """The patches of one region of rigid overlap, samples r0..r1-1 with its largest
    overlap at ib: every run of ``o > (1 - ε) δ`` in it, δ refined by a parabola; returns
    the patch count so far."""
    N = Zw.size
    delta = over[ib]
    if 0 < ib < N - 1:
        curv = over[ib - 1] - 2.0 * over[ib] + over[ib + 1]
        if curv < 0.0:
            delta -= 0.125 * (over[ib + 1] - over[ib - 1]) ** 2 / curv
    level = (1.0 - epsilon) * delta
    i = r0
    while i < r1 and count < MAX_PATCHES:
        if over[i] <= level:
            i += 1
            continue
        i0 = i
        while i < r1 and over[i] > level:
            i += 1
        i1 = i - 1
        lo = yw0 + i0 * hw
        if i0 > 0:
            lo -= hw * (over[i0] - level) / (over[i0] - over[i0 - 1])
        hi = yw0 + i1 * hw
        if i1 < N - 1:
            hi += hw * (over[i1] - level) / (over[i1] - over[i1 + 1])
        if _one_patch(lo, hi, yw0, hw, Zw, Sw, b0, dys, phis, zc, u0, h, zr, rail_frame,
                      level, e_star, m, n, out[count], strips[count]):
            count += 1
    return count


@nb.njit(cache=True)
def _one_patch(lo, hi, yw0, hw, Zw, Sw, b0, dys, phis, zc, u0, h, zr, rail_frame, level,
               e_star, m, n, out, st):
    """One patch on the wheel interval [lo, hi] with m strips; False if it carries nothing."""
    c, s = math.cos(phis), math.sin(phis)
    dyq = (hi - lo) / m
    u_prev, _, _, _, _ = _point(lo, yw0, hw, Zw, Sw, b0, dys, c, s, zc, u0, h, zr)
    pen = np.empty(m)
    s_acc = 0.0
    i_c = 0
    for j in range(m):
        yq = lo + (j + 0.5) * dyq
        u, gap, ang, Z, depth = _point(yq, yw0, hw, Zw, Sw, b0, dys, c, s, zc, u0, h, zr)
        u_next, _, _, _, _ = _point(lo + (j + 1) * dyq, yw0, hw, Zw, Sw, b0, dys, c, s, zc, u0,
                                    h, zr)
        angle = ang - phis
        ca = math.cos(angle)
        pen[j] = -gap * ca
        g = max(pen[j] - level, 0.0)
        width = abs(u_next - u_prev) / ca
        u_prev = u_next
        st[S_YW, j] = yq
        st[S_YR, j] = (rail_frame[0] - u) * rail_frame[2] + (depth + rail_frame[1]) * rail_frame[3]
        st[S_S, j] = s_acc + 0.5 * width
        st[S_W, j] = width
        st[S_HL, j] = math.sqrt(2.0 * Z / ca * g)
        st[S_ANG, j] = angle
        st[S_RAD, j] = Z
        st[S_LOAD, j] = u  # side-frame position, kept until the loads are known
        s_acc += width
        if pen[j] > pen[i_c]:
            i_c = j
    delta_p = pen[i_c]
    s_c = st[S_S, i_c]
    sv = np.empty(m)
    for j in range(m):
        sv[j] = st[S_S, j] - s_c
    i1, i2 = kp_influence_nb(sv, st[S_W, :m], st[S_HL, :m], n)
    if delta_p <= 0.0 or i1 <= 0.0:
        return False
    p_scale = math.pi * e_star * delta_p / i1
    fn = p_scale * i2
    total = 0.0
    for j in range(m):
        total += 0.5 * math.pi * st[S_HL, j] ** 2 * st[S_W, j]
    yw = 0.0
    yr = 0.0
    uu = 0.0
    ang = 0.0
    sref = 0.0
    fz = 0.0
    fy = 0.0
    area = 0.0
    hl = 0.0
    for j in range(m):
        load = fn * 0.5 * math.pi * st[S_HL, j] ** 2 * st[S_W, j] / total
        w = load / fn
        yw += w * st[S_YW, j]
        yr += w * st[S_YR, j]
        uu += w * st[S_LOAD, j]
        ang += w * st[S_ANG, j]
        sref += w * st[S_S, j]
        fz += load * math.cos(st[S_ANG, j])
        fy += load * math.sin(st[S_ANG, j])
        area += 2.0 * st[S_HL, j] * st[S_W, j]
        hl = max(hl, st[S_HL, j])
        st[S_LOAD, j] = load
        st[S_P, j] = p_scale * st[S_HL, j]
    _close_patch(out, st, m, sref, yw0, hw, Zw, fn, delta_p, yw, yr, uu, ang, hl, 0.5 * s_acc,
                 area, p_scale * hl, fz, fy)
    return True


@nb.njit(cache=True)
def _close_patch(out, st, m, sref, yw0, hw, Zw, fn, pen, yw, yr, uu, ang, hl, half_width,
                 area, pmax, fz, fy):
    """A patch's strips to its reference point (``S_S`` less ``sref``) and its row of
    ``out`` (P_*), the rolling radius at the reference point ``yw``."""
    for j in range(m):
        st[S_S, j] -= sref
    x = (yw - yw0) / hw
    k = min(max(int(x), 0), Zw.size - 2)
    out[P_FN] = fn
    out[P_PEN] = pen
    out[P_YW] = yw
    out[P_YR] = yr
    out[P_U] = uu
    out[P_ANG] = ang
    out[P_RAD] = Zw[k] + (x - k) * (Zw[k + 1] - Zw[k])
    out[P_HL] = hl
    out[P_HW] = half_width
    out[P_AREA] = area
    out[P_PMAX] = pmax
    out[P_FZ] = fz
    out[P_FY] = fy


def _as_patch(v: np.ndarray, st: np.ndarray) -> Patch:
    return Patch(
        Fn=v[P_FN], penetration=v[P_PEN], y_wheel=v[P_YW], y_rail=v[P_YR], u=v[P_U],
        contact_angle=v[P_ANG], rolling_radius=v[P_RAD], half_length=v[P_HL],
        half_width=v[P_HW], area=v[P_AREA], pmax=v[P_PMAX], vertical_force=v[P_FZ],
        lateral_force=v[P_FY], strip_y_wheel=st[S_YW].copy(), strip_y_rail=st[S_YR].copy(),
        strip_s=st[S_S].copy(), strip_width=st[S_W].copy(),
        strip_half_length=st[S_HL].copy(), strip_angle=st[S_ANG].copy(),
        strip_radius=st[S_RAD].copy(), strip_pressure=st[S_P].copy(),
        strip_load=st[S_LOAD].copy())


# --------------------------------------------------------------------------------------
# Tangential contact on a patch
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PatchTraction:
    """FASTSIM on one patch: forces on the wheel (contact frame, Kalker's signs) and
    the cell field (``cells[k]`` is field k of :data:`CELL_FIELDS`, shaped (m, n))."""

    Fx: float
    Fy: float
    Mz: float
    slip_area_fraction: float
    cells: np.ndarray


def patch_fastsim(patch: Patch, *, friction: float, shear_modulus: float, poisson_ratio: float,
                  creep_x: float, creep_y: float, spin: float, n: int = 20,
                  velocity: float = 0.0) -> PatchTraction:
    """FASTSIM strip by strip on a Kik-Piotrowski patch (module docstring).

    Creepages (spin in 1/m) at the patch's reference point; ``velocity`` the rolling
    speed [m/s] for the slip velocities of the cell field.
    """
    a, b = patch.equivalent_ellipse
    c11, c22, c23, _ = creep_coefficients(np.array([a / b]), poisson_ratio)
    L1, L2, L3 = flexibilities_nb(a, b, shear_modulus, float(c11[0]), float(c22[0]),
                                  float(c23[0]))
    out = np.empty((len(CELL_FIELDS), patch.strip_s.size, n))
    fx, fy, mz, frac = strip_fastsim_cells_nb(
        np.ascontiguousarray(patch.strip_s), patch.strip_width, patch.strip_half_length,
        patch.strip_pressure, friction, L1, L2, L3, creep_x, creep_y, spin, n, velocity, out)
    return PatchTraction(Fx=fx, Fy=fy, Mz=mz, slip_area_fraction=frac, cells=out)
