"""Wheel-rail contact of each wheel in the equations of motion (docs/methods.md §4-§6), compiled.

Per wheelset, in this order (see :mod:`wearsim.dynamics.model` for the method):

1. :func:`wheelset_on_table`: the wheelset's displacement relative to its rails indexes
   the contact table, which gives its lift and roll (rigid contact of the profiles);
2. :func:`contact_slots`: each tabulated contact point (slot) of each wheel, interpolated
   between the two nodes around the displacement, or carried over from the nearest node
   that has it (within the carry window) with its gap extrapolated by the rigid motion;
3. :func:`normal_approaches`: the normal approach w of each wheel such that the wheelset
   is in quasi-static vertical and roll equilibrium, each point carrying the Hertz load
   ``N_p = C_h,p max(0, w cos(gamma_p) - separation_p)^(3/2)``, or with Kik-Piotrowski
   contact (``contact.normal: kp``) its tabulated patch's load
   (:mod:`wearsim.dynamics.kp_contact`; :func:`kp_slots` replaces step 2);
4. :func:`wheel_forces`: per point the semi-axes, :func:`creepages`, :func:`creep_forces`
   (FASTSIM or FaStrip), the forces in the moving frame, Y, Q and Nadal's check.

Slot arrays are (2, P): side (0 left, 1 right), contact slot.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from wearsim.contact.creep_table import creep_table_forces_nb
from wearsim.contact.fastsim import fastrip_totals_nb, fastsim_totals_nb
from wearsim.dynamics.frames import irregularity_at
from wearsim.dynamics.kp_contact import slot_fields, slot_shares, wheel_load
from wearsim.dynamics.parameters import METHOD_FASTRIP, METHOD_FASTSIM_PARABOLIC, METHOD_TABLE
from wearsim.dynamics.state import (
    NO_REFCOUNT,
    S_CONTACT,
    S_OK,
    S_TABLE,
    S_UNTABULATED,
    track_base,
    wheelset_base,
)
from wearsim.dynamics.tables import (
    KP_A,
    KP_B,
    KP_C11,
    KP_C22,
    KP_C23,
    KP_COS,
    KP_R,
    KP_SIN,
    KP_YP,
    KP_YR,
    KP_YW,
    N_REF,
    T_AREF,
    T_BREF,
    T_C11,
    T_C22,
    T_C23,
    T_CH,
    T_GAM,
    T_R,
    T_SEP,
    T_YR,
    T_YREL,
    T_YW,
)

# -- per-point output fields -------------------------------------------------------------
(O_N, O_FX, O_FY, O_MZ, O_CX, O_CY, O_SP, O_YW, O_YR, O_A, O_B, O_GAM, O_R, O_NF) = range(14)
HISTORY_FIELDS = ("N", "Fx", "Fy", "Mz", "creep_x", "creep_y", "spin", "y_wheel", "y_rail",
                  "a", "b", "contact_angle", "rolling_radius")


# -- wheelset kinematics fields ------------------------------------------------------------
(K_FRAC, K_DLIFT, K_DROLL, K_YREL, K_YDREL, K_ZIRR, K_NF) = range(7)


class WheelsetKinematics(NamedTuple):
    """Each wheelset's place in its contact table: ``node`` (4,) int64 the table node k
    below the displacement; ``f`` (K_NF, 4) the fraction of the way to node k + 1,
    d lift / d y, d roll / d y (the table's smoothed slopes), the lateral displacement
    relative to the rails (m), its rate (m/s) and the vertical irregularity under the
    wheelset (m)."""

    node: np.ndarray
    f: np.ndarray


# -- slot fields (per side, slot) ---------------------------------------------------------
(SL_COS, SL_SIN, SL_R, SL_YP, SL_SEP, SL_CH, SL_WT, SL_ON, SL_NF) = range(9)


class Slots(NamedTuple):
    """The contact points of one wheelset's two wheels: ``f`` (SL_NF, 2, P) cos and sin of
    the contact angle, rolling radius (m), lateral position from the wheelset centre (m),
    separation (normal gap at zero approach, m), Hertz constant (N/m^1.5), interpolation
    weight, 1.0 where the point is tabulated (or carried over); ``node`` (2, 2, P) int64
    the table nodes interpolated between. Kik-Piotrowski contact only: ``patch``
    (2, P, KP_NF) each slot's patch, ``share`` (2, P) its share of the wheel's load and
    ``wheel`` (SL_NF, 2, 1) the fields of each wheel's patches together (one point per
    wheel: the normal equilibrium's)."""

    f: np.ndarray
    node: np.ndarray
    patch: np.ndarray
    share: np.ndarray
    wheel: np.ndarray


class WheelsetMotion(NamedTuple):
    """Rigid motion of a wheelset relative to its moving frame, for the creepages."""

    speed: float
    curvature: float
    yrel: float         # lateral displacement relative to the rails, m
    ydrel: float        # its rate, m/s
    dlift: float        # d lift / d y
    roll_rate: float    # rad/s
    yaw: float          # psi, rad
    yaw_rate: float     # dpsi/dt, rad/s
    spin: float         # Omega, rad/s
    omega_z: float      # yaw rate plus V kappa, rad/s


@nb.njit(**NO_REFCOUNT)
def wheelsets_on_table(x, s_w, V, irr, table, kin, qb, vb, info):
    """Place each wheelset i (at s_w[i] along the line) in its contact table: fills ``kin``
    and their rows of qb, vb (y, z = lift + level irregularity, roll, psi, and rates);
    returns S_TABLE (info: wheelset, side) when a displacement is outside the table."""
    tlift = table.lift
    troll = table.roll
    kf = kin.f
    ddy = table.ddy
    for i in range(4):
        base = wheelset_base(i)
        tb = track_base(i)
        yl, yls = irregularity_at(s_w[i], irr.s0, irr.step, irr.lateral)
        zv, zvs = irregularity_at(s_w[i], irr.s0, irr.step, irr.vertical)
        kf[K_ZIRR, i] = zv
        kf[K_YREL, i] = x[base] - x[tb] - yl
        kf[K_YDREL, i] = x[base + 2] - x[tb + 1] - V * yls
        u = (kf[K_YREL, i] - table.dy0) / ddy
        if not (u >= 0.0 and u < tlift.shape[1] - 1):
            info[0] = i
            info[1] = 1 if kf[K_YREL, i] > 0.0 else 0
            return S_TABLE
        k = int(u)
        kin.node[i] = k
        kf[K_FRAC, i] = u - k
        lift = tlift[i, k] + kf[K_FRAC, i] * (tlift[i, k + 1] - tlift[i, k])
        roll = troll[i, k] + kf[K_FRAC, i] * (troll[i, k + 1] - troll[i, k])
        # the smoothed slopes (docs/methods.md §4), linear between nodes
        sl = table.slope
        kf[K_DLIFT, i] = sl[i, 0, k] + kf[K_FRAC, i] * (sl[i, 0, k + 1] - sl[i, 0, k])
        kf[K_DROLL, i] = sl[i, 1, k] + kf[K_FRAC, i] * (sl[i, 1, k + 1] - sl[i, 1, k])
        qb[i, 0] = x[base]
        qb[i, 1] = lift + zv
        qb[i, 2] = roll
        qb[i, 3] = x[base + 1]
        vb[i, 0] = x[base + 2]
        vb[i, 1] = kf[K_DLIFT, i] * kf[K_YDREL, i] + V * zvs
        vb[i, 2] = kf[K_DROLL, i] * kf[K_YDREL, i]
        vb[i, 3] = x[base + 3]
    return S_OK


@nb.njit(**NO_REFCOUNT)
def _slot_nodes(a0, a1, s0, s1, k, tt):
    """Nodes (ka, kb), weight and carry node ks of a slot: interpolated between k and k + 1
    where it is tabulated at both (a0, a1), else the nearest node holding it (s0, s1: the
    nearest to k and to k + 1, -1 when none in reach). ks = -1 when interpolated or when
    no node has it; the slot is in use when a0 and a1 or ks >= 0."""
    if a0 and a1:
        return k, k + 1, tt, -1
    ks = -1
    if s0 >= 0 and s1 >= 0:
        ks = s0 if abs(s0 - (k + tt)) <= abs(s1 - (k + tt)) else s1
    elif s0 >= 0:
        ks = s0
    else:
        ks = s1
    return ks, ks, 0.0, ks


@nb.njit(**NO_REFCOUNT)
def contact_slots(i, kin, lift_i, roll_i, table, sl):
    """Fill the slot arrays ``sl`` of wheelset i (lift_i, roll_i: its lift and roll).

    A carried-over point's gap is extrapolated from its node by the rigid motion of the
    wheelset: - sigma sin(gamma) (Δy - Δroll r) + cos(gamma) (Δlift - Δroll y_p)."""
    k = kin.node[i]
    tt = kin.f[K_FRAC, i]
    fields, active, source = table.fields, table.active, table.source
    f = sl.f
    P = fields.shape[2]
    for sd in range(2):
        sig = -1.0 if sd == 0 else 1.0
        for p in range(P):
            a0 = active[i, sd, p, k] != 0
            a1 = active[i, sd, p, k + 1] != 0
            ka, kb, wt, ks = _slot_nodes(a0, a1, source[i, sd, p, k], source[i, sd, p, k + 1],
                                         k, tt)
            sl.node[0, sd, p] = ka
            sl.node[1, sd, p] = kb
            f[SL_WT, sd, p] = wt
            on = (a0 and a1) or ks >= 0
            f[SL_ON, sd, p] = 1.0 if on else 0.0
            if on:
                f0 = fields[i, sd, p, ka]
                f1 = fields[i, sd, p, kb]
                gam = f0[T_GAM] + wt * (f1[T_GAM] - f0[T_GAM])
                f[SL_COS, sd, p] = math.cos(gam)
                f[SL_SIN, sd, p] = math.sin(gam)
                f[SL_R, sd, p] = f0[T_R] + wt * (f1[T_R] - f0[T_R])
                f[SL_YP, sd, p] = f0[T_YREL] + wt * (f1[T_YREL] - f0[T_YREL])
                f[SL_SEP, sd, p] = f0[T_SEP] + wt * (f1[T_SEP] - f0[T_SEP])
                f[SL_CH, sd, p] = f0[T_CH] + wt * (f1[T_CH] - f0[T_CH])
                if ks >= 0:
                    ddy_s = kin.f[K_YREL, i] - (table.dy0 + ks * table.ddy)
                    dlf = lift_i - kin.f[K_ZIRR, i] - table.lift[i, ks]
                    dro = roll_i - table.roll[i, ks]
                    f[SL_SEP, sd, p] += (-sig * f[SL_SIN, sd, p] * (ddy_s - dro * f[SL_R, sd, p])
                                         + f[SL_COS, sd, p] * (dlf - dro * f[SL_YP, sd, p]))


@nb.njit(**NO_REFCOUNT)
def kp_slots(i, kin, kp, approach, sl):
    """Fill the slot arrays ``sl`` of wheelset i for Kik-Piotrowski contact (in place of
    :func:`contact_slots`) at the wheels' approaches of the last evaluation ``approach``
    (2,): each slot's patch (``sl.patch``), its normal direction, rolling radius and
    lateral position, whether a node around the displacement has it, and its share of
    the wheel's load; and each wheel's point (``sl.wheel``): the share-weighted sums of
    its patches' cos and sin of the contact angle, rolling radius and lateral position, the
    approach from which it carries (as the separation w cos(gamma))."""
    k = kin.node[i]
    tt = kin.f[K_FRAC, i]
    f = sl.f
    for sd in range(2):
        for p in range(f.shape[2]):
            sl.node[0, sd, p] = k
            sl.node[1, sd, p] = k + 1
            f[SL_WT, sd, p] = tt
            acc = sl.patch[sd, p]
            on = slot_fields(kp, i, sd, p, k, tt, approach[sd], acc)
            f[SL_ON, sd, p] = 1.0 if on else 0.0
            if on:
                norm = math.hypot(acc[KP_COS], acc[KP_SIN])
                f[SL_COS, sd, p] = acc[KP_COS] / norm
                f[SL_SIN, sd, p] = acc[KP_SIN] / norm
                f[SL_R, sd, p] = acc[KP_R]
                f[SL_YP, sd, p] = acc[KP_YP]
        _kp_wheel_point(i, sd, k, tt, kp, approach[sd], sl)


@nb.njit(**NO_REFCOUNT)
def _kp_wheel_point(i, sd, k, tt, kp, w, sl):
    """The wheel's point of :func:`kp_slots` from its slots' shares at approach w."""
    f = sl.f
    fw = sl.wheel
    share = sl.share[sd]
    fw[SL_WT, sd, 0] = tt
    on = slot_shares(kp, i, sd, k, tt, w, share)
    fw[SL_ON, sd, 0] = 1.0 if on else 0.0
    if not on:
        return
    c = s = r = yp = 0.0
    for p in range(share.size):
        if share[p] > 0.0 and f[SL_ON, sd, p] != 0.0:
            c += share[p] * f[SL_COS, sd, p]
            s += share[p] * f[SL_SIN, sd, p]
            r += share[p] * f[SL_R, sd, p]
            yp += share[p] * f[SL_YP, sd, p]
    # not normalised: the wheel's vertical force is sum N_p cos(gamma_p) = N sum share_p cos
    fw[SL_COS, sd, 0] = c
    fw[SL_SIN, sd, 0] = s
    fw[SL_R, sd, 0] = r
    fw[SL_YP, sd, 0] = yp
    fw[SL_SEP, sd, 0] = fw[SL_COS, sd, 0] * min(kp.wheel_start[i, sd, k],
                                                 kp.wheel_start[i, sd, k + 1])


@nb.njit(**NO_REFCOUNT)
def point_load(w, sd, p, f, kp, i, node):
    """Normal force N and dN/dw of slot p of wheel (i, sd) at the wheel's approach w:
    Hertz's ``C_h dl^1.5``, dl = w cos(gamma) - separation, or, with Kik-Piotrowski
    contact (``kp`` non-empty; ``f`` the wheels' points, :attr:`Slots.wheel`), the load
    of all the wheel's patches (``node`` the wheelset's table node, f[SL_WT] its
    fraction)."""
    if kp.approach.size > 0:
        return wheel_load(kp, i, sd, node, f[SL_WT, sd, p], w)
    cg = f[SL_COS, sd, p]
    dl = w * cg - f[SL_SEP, sd, p]
    if dl <= 0.0:
        return 0.0, 0.0
    sq = math.sqrt(dl)
    return f[SL_CH, sd, p] * dl * sq, 1.5 * f[SL_CH, sd, p] * sq * cg


@nb.njit(**NO_REFCOUNT)
def vertical_load(w, sd, sig, f, u_i, P, kp, i, node):
    """Vertical contact force (up) of one wheel at normal approach w (f: slot fields,
    u_i: F_eta / N; kp, i, node as :func:`point_load`)."""
    total = 0.0
    for p in range(P):
        if f[SL_ON, sd, p] != 0.0:
            nn, _ = point_load(w, sd, p, f, kp, i, node)
            if nn > 0.0:
                total += nn * (f[SL_COS, sd, p] + sig * u_i[sd, p] * f[SL_SIN, sd, p])
    return total


@nb.njit(**NO_REFCOUNT)
def _newton_approaches(w0, w1, wmin0, wmin1, pz, mreq, b0, f, u_i, P, kp, i, node):
    """Newton iteration on the approaches (w0, w1) for the vertical (r1) and roll (r2)
    equilibrium under vertical load pz and roll moment mreq; returns (w0, w1, converged)."""
    for _it in range(60):
        r1 = -pz
        r2 = -mreq
        j11 = 0.0
        j12 = 0.0
        j21 = 0.0
        j22 = 0.0
        for sd in range(2):
            sig = -1.0 if sd == 0 else 1.0
            w = w0 if sd == 0 else w1
            for p in range(P):
                if f[SL_ON, sd, p] == 0.0:
                    continue
                nn, dn = point_load(w, sd, p, f, kp, i, node)
                if nn <= 0.0:
                    continue
                cg = f[SL_COS, sd, p]
                u = u_i[sd, p]
                cv = cg + sig * u * f[SL_SIN, sd, p]
                fyr = u * cg - sig * f[SL_SIN, sd, p]
                ev = -fyr * f[SL_R, sd, p] - cv * f[SL_YP, sd, p]
                r1 += nn * cv
                r2 += nn * ev
                if sd == 0:
                    j11 += dn * cv
                    j21 += dn * ev
                else:
                    j12 += dn * cv
                    j22 += dn * ev
        if abs(r1) < 1e-7 * pz and abs(r2) < 1e-7 * pz * b0:
            return w0, w1, True
        det = j11 * j22 - j12 * j21
        if det == 0.0 or not math.isfinite(det):
            break
        dw0 = -(j22 * r1 - j12 * r2) / det
        dw1 = -(-j21 * r1 + j11 * r2) / det
        # limit the step to keep the iteration inside the loaded region
        dw0 = max(-5e-5, min(5e-5, dw0))
        dw1 = max(-5e-5, min(5e-5, dw1))
        w0 = max(w0 + dw0, 0.5 * (w0 + wmin0))
        w1 = max(w1 + dw1, 0.5 * (w1 + wmin1))
    return w0, w1, False


@nb.njit(**NO_REFCOUNT)
def _one_wheel_approach(keep, wmk, pz, f, u_i, P, kp, i, node):
    """Approach of wheel ``keep`` (its contact from wmk) carrying the vertical load pz
    alone: bracket, then bisection."""
    sigk = -1.0 if keep == 0 else 1.0
    lo = wmk
    hi = wmk + 1e-4
    for _it in range(200):
        if vertical_load(hi, keep, sigk, f, u_i, P, kp, i, node) >= pz:
            break
        hi = wmk + 2.0 * (hi - wmk)
    for _it in range(100):
        mid = 0.5 * (lo + hi)
        if vertical_load(mid, keep, sigk, f, u_i, P, kp, i, node) < pz:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-13:
            break
    return hi


@nb.njit(**NO_REFCOUNT)
def normal_approaches(i, pz, mreq, b0, f, approach, u_i, unloaded, kp, node):
    """Approaches (w0, w1) of wheelset i's wheels in vertical and roll equilibrium (vertical
    load pz up, roll moment mreq) from the last ones ``approach[i]``, which they replace;
    returns (status, w0, w1, side without contact). ``f`` the slot fields, ``u_i`` the
    points' F_eta / N, ``unloaded`` (4, 2) the flags of momentarily unloaded wheels,
    ``kp`` and ``node`` as :func:`point_load`.

    Without an equilibrium with both wheels loaded the lighter wheel unloads and the other
    carries the whole vertical load (the roll equilibrium is then not met; allowed only
    briefly, see :func:`wearsim.dynamics.integrate.heun_steps`)."""
    P = f.shape[2]
    wmin0 = 1e9
    wmin1 = 1e9
    for p in range(P):
        if f[SL_ON, 0, p] != 0.0:
            wmin0 = min(wmin0, f[SL_SEP, 0, p] / f[SL_COS, 0, p])
        if f[SL_ON, 1, p] != 0.0:
            wmin1 = min(wmin1, f[SL_SEP, 1, p] / f[SL_COS, 1, p])
    if wmin0 > 1e8 or wmin1 > 1e8:
        return S_CONTACT, 0.0, 0.0, 0 if wmin0 > 1e8 else 1
    w0 = max(approach[i, 0], wmin0 + 1e-9)
    w1 = max(approach[i, 1], wmin1 + 1e-9)
    w0, w1, ok = _newton_approaches(w0, w1, wmin0, wmin1, pz, mreq, b0, f, u_i, P, kp, i,
                                    node)
    unloaded[i, 0] = False
    unloaded[i, 1] = False
    if not ok:
        lift_sd = 0 if w0 - wmin0 < w1 - wmin1 else 1
        keep = 1 - lift_sd
        hi = _one_wheel_approach(keep, wmin1 if keep == 1 else wmin0, pz, f, u_i, P, kp, i,
                                 node)
        if keep == 0:
            w0 = hi
            w1 = wmin1
        else:
            w1 = hi
            w0 = wmin0
        unloaded[i, lift_sd] = True
    approach[i, 0] = w0
    approach[i, 1] = w1
    return S_OK, w0, w1, -1


@nb.njit(**NO_REFCOUNT)
def creepages(mo, r, yp, cg, sgm, sig):
    """Creepages (upsilon_xi, upsilon_eta, spin in 1/m) of a contact point at rolling radius
    r, lateral position yp, contact angle (cos cg, sin sgm) on side sig, for the wheelset
    motion ``mo`` (docs/methods.md §4)."""
    V = mo.speed
    ytr = mo.yrel + yp
    vx = V * (1.0 - mo.curvature * ytr) - mo.yaw_rate * yp + mo.spin * r
    vy = mo.ydrel + mo.spin * r * mo.yaw - mo.roll_rate * r
    vz = mo.dlift * mo.ydrel - mo.roll_rate * yp
    cx = vx / V
    cy = (vy * cg + sig * vz * sgm) / V
    sp = (sig * mo.spin * sgm + mo.omega_z * cg) / V
    return cx, cy, sp


# FaStrip allocates: with reference counting, so that it does not inherit _nrt=False
@nb.njit(cache=True, _nrt=True)
def creep_forces(aa, bb, nn, c11, c22, c23, cx, cy, sp, creep):
    """Tangential forces (Fx, F_eta, Mz) on the wheel in the contact frame, Kalker's signs:
    FASTSIM or FaStrip (docs/methods.md §6), on the contact patch of semi-axes aa, bb, or
    their normalised table (:mod:`wearsim.contact.creep_table`);
    ``creep`` = (friction, shear modulus, m, n, method, table)."""
    mu, Gm, m, n, method, tab = creep
    if method == METHOD_TABLE:
        return creep_table_forces_nb(tab, aa, bb, nn, mu, Gm, c11, c22, c23, cx, cy, sp)
    if method == METHOD_FASTRIP:
        return fastrip_totals_nb(aa, bb, nn, mu, Gm, c11, c22, c23, cx, cy, sp, m, n)
    return fastsim_totals_nb(aa, bb, nn, mu, Gm, c11, c22, c23, cx, cy, sp, m, n,
                             method == METHOD_FASTSIM_PARABOLIC)


@nb.njit(**NO_REFCOUNT)
def nadal_exceeded(Y, Q, gmax, flange_angle, mu):
    """Y/Q above Nadal's limit (tan(g) - mu) / (1 + mu tan(g)) of the wheel's steepest
    flange angle, when the wheel runs on its flange (contact angle above 0.6 rad)."""
    if Q > 0.0 and gmax > 0.6:
        tg = math.tan(flange_angle)
        nadal = (tg - mu) / (1.0 + mu * tg)
        return Y / Q > nadal
    return False


@nb.njit(**NO_REFCOUNT)
def _hertz_point(w, sd, p, sl, tf, i, o):
    """Hertz contact of slot p at approach w: sets the point's contact angle, positions on
    wheel and rail; returns its load N, semi-axes (scaled from the tabulated ones at N_REF
    as N^1/3) and Kalker's C11, C22, C23 (N = 0 where the slot is not loaded)."""
    f = sl.f
    dl = w * f[SL_COS, sd, p] - f[SL_SEP, sd, p]
    f0 = tf[i, sd, p, sl.node[0, sd, p]]
    f1 = tf[i, sd, p, sl.node[1, sd, p]]
    tt = f[SL_WT, sd, p]
    o[O_GAM] = f0[T_GAM] + tt * (f1[T_GAM] - f0[T_GAM])
    o[O_YW] = f0[T_YW] + tt * (f1[T_YW] - f0[T_YW])
    o[O_YR] = f0[T_YR] + tt * (f1[T_YR] - f0[T_YR])
    if dl <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    nn = f[SL_CH, sd, p] * dl * math.sqrt(dl)
    scale = (nn / N_REF) ** (1.0 / 3.0)
    aa = scale * (f0[T_AREF] + tt * (f1[T_AREF] - f0[T_AREF]))
    bb = scale * (f0[T_BREF] + tt * (f1[T_BREF] - f0[T_BREF]))
    return (nn, aa, bb, f0[T_C11] + tt * (f1[T_C11] - f0[T_C11]),
            f0[T_C22] + tt * (f1[T_C22] - f0[T_C22]), f0[T_C23] + tt * (f1[T_C23] - f0[T_C23]))


@nb.njit(**NO_REFCOUNT)
def _kp_point(w, sd, p, sl, kp, i, o):
    """Kik-Piotrowski contact of slot p at approach w, as :func:`_hertz_point`: the
    patch's load (its share of the wheel's, ``sl.share`` at w), its equivalent ellipse and
    Kalker's coefficients at w; the contact angle is that of the slot's normal direction
    (:func:`kp_slots`)."""
    f = sl.f
    k = sl.node[0, sd, p]
    tt = f[SL_WT, sd, p]
    nn = sl.share[sd, p] * wheel_load(kp, i, sd, k, tt, w)[0]
    pf = sl.patch[sd, p]
    slot_fields(kp, i, sd, p, k, tt, w, pf)
    o[O_GAM] = math.atan2(f[SL_SIN, sd, p], f[SL_COS, sd, p])
    o[O_YW] = pf[KP_YW]
    o[O_YR] = pf[KP_YR]
    if nn <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    return nn, pf[KP_A], pf[KP_B], pf[KP_C11], pf[KP_C22], pf[KP_C23]


@nb.njit(**NO_REFCOUNT)
def wheel_forces(i, sd, w, pz, mo, sl, tf, kp, creep, ratio, points, fy, mz_w, torque):
    """Contact forces of wheel (i, sd) at approach w: fills its output points (N = 0 and
    NaN elsewhere where out of contact) and the memory ``ratio`` F_eta / N; adds the
    wheel's lateral force, yaw moment and spin torque on the wheelset (moving frame) to
    the running totals (fy, mz_w, torque), point by point; returns them, the wheel's Y, Q
    and its largest contact angle carrying more than 5 % of pz. ``tf`` the table fields,
    ``kp`` the Kik-Piotrowski tables (empty: Hertz contact), ``creep`` as
    :func:`creep_forces`.

    Each loaded point carries its load N (:func:`_hertz_point`, :func:`_kp_point`). From
    the rail on the wheel: F_y = F_eta cos(gamma) - sigma N sin(gamma), F_z = N cos(gamma)
    + sigma F_eta sin(gamma); Y = -sigma sum F_y, Q = sum F_z."""
    sig = -1.0 if sd == 0 else 1.0
    f = sl.f
    ysum = zsum = gmax = 0.0
    kpm = kp.approach.size > 0
    if kpm:  # the slots' shares of the wheel's load at the final approach
        slot_shares(kp, i, sd, sl.node[0, sd, 0], f[SL_WT, sd, 0], w, sl.share[sd])
    n_sum = fe_sum = 0.0
    for p in range(f.shape[2]):
        o = points[i, sd, p]
        o[O_N] = 0.0
        if f[SL_ON, sd, p] == 0.0:
            for q in range(1, O_NF):
                o[q] = np.nan
            continue
        cg, sgm, r, yp = f[SL_COS, sd, p], f[SL_SIN, sd, p], f[SL_R, sd, p], f[SL_YP, sd, p]
        o[O_R] = r
        if kpm:
            nn, aa, bb, c11, c22, c23 = _kp_point(w, sd, p, sl, kp, i, o)
        else:
            nn, aa, bb, c11, c22, c23 = _hertz_point(w, sd, p, sl, tf, i, o)
        if nn <= 0.0:
            for q in (O_FX, O_FY, O_MZ, O_CX, O_CY, O_SP, O_A, O_B):
                o[q] = np.nan
            continue
        cx, cy, sp = creepages(mo, r, yp, cg, sgm, sig)
        fx, fe, mz = creep_forces(aa, bb, nn, c11, c22, c23, cx, cy, sp, creep)
        ratio[i, sd, p] = fe / nn
        n_sum += nn
        fe_sum += fe
        fyt = fe * cg - sig * nn * sgm
        fzt = nn * cg + sig * fe * sgm
        fy += fyt
        mz_w += -fx * yp + mz * cg
        torque += r * fx + sig * sgm * mz
        ysum += fyt
        zsum += fzt
        if nn > 0.05 * pz and o[O_GAM] > gmax:
            gmax = o[O_GAM]
        o[O_N], o[O_FX], o[O_FY], o[O_MZ] = nn, fx, fe, mz
        o[O_CX], o[O_CY], o[O_SP], o[O_A], o[O_B] = cx, cy, sp, aa, bb
    if kpm and n_sum > 0.0:  # the wheel's point carries the wheel's F_eta / N
        ratio[i, sd, 0] = fe_sum / n_sum
    return fy, mz_w, torque, -sig * ysum, zsum, gmax


@nb.njit(**NO_REFCOUNT)
def wheelset_contact_forces(i, pz, mreq, mo, sl, creep, tf, kp, kin, flange_angle, b0, mem,
                            out, npass):
    """Normal approaches and contact forces of wheelset i, ``npass`` times (each pass uses
    the F_eta / N of the previous one); fills Y, Q and the climbing flags (Nadal's limit
    of ``flange_angle`` (4, 2)); returns (status, lateral force, yaw moment, spin torque)
    of the contacts on the wheelset. ``creep`` as :func:`creep_forces`, ``tf`` the table
    fields, b0 half the distance of the nominal contact points (m). With Kik-Piotrowski
    contact (``kp`` non-empty) each pass first places the slots' patches at the approaches
    of the last (:func:`kp_slots`; ``kin`` the wheelsets' table places)."""
    ratio = mem.creep_ratio
    fy_tot = 0.0
    mz_tot = 0.0
    torque = 0.0
    k = kin.node[i]
    if kp.approach.size > 0 and (math.isnan(kp.wheel_start[i, 0, k])
                                 or math.isnan(kp.wheel_start[i, 0, k + 1])):
        out.info[0] = i  # a node the table left out (KPTable.nodes): not a failure
        out.info[1] = 0
        return S_UNTABULATED, 0.0, 0.0, 0.0
    for _ in range(npass):
        kpm = kp.approach.size > 0
        if kpm:
            kp_slots(i, kin, kp, mem.approach[i], sl)
        st, w0, w1, side = normal_approaches(i, pz, mreq, b0, sl.wheel if kpm else sl.f,
                                             mem.approach, ratio[i], out.unloaded, kp,
                                             kin.node[i])
        if st != S_OK:
            out.info[0] = i
            out.info[1] = side
            return st, 0.0, 0.0, 0.0
        fy_tot = 0.0
        mz_tot = 0.0
        torque = 0.0
        for sd in range(2):
            fy_tot, mz_tot, torque, Y, Q, gmax = wheel_forces(
                i, sd, w0 if sd == 0 else w1, pz, mo, sl, tf, kp, creep, ratio, out.points,
                fy_tot, mz_tot, torque)
            out.yq[i, sd, 0] = Y
            out.yq[i, sd, 1] = Q
            out.climbing[i, sd] = nadal_exceeded(Y, Q, gmax, flange_angle[i, sd], creep[0])
    return S_OK, fy_tot, mz_tot, torque
