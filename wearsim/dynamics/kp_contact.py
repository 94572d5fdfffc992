"""Kik-Piotrowski contact of each wheel in the equations of motion (docs/methods.md §19), compiled.

With ``contact.normal: kp`` the contact slots of a wheelset carry the normal forces of
the Kik-Piotrowski patches tabulated per Δy node and vertical approach w of the wheel
(:class:`wearsim.dynamics.tables.PackedKP`) in place of Hertz's law:

- per node, ``N^(2/3)`` is linear in w between the tabulated approaches (exact for a
  Hertzian patch, ``N ∝ w^(3/2)``), from 0 at the rigid pose, extrapolated beyond the last
  approach on the last interval; between the two nodes around the displacement N is
  linear in Δy (so that a patch that passes from one slot to another, as a conformal
  patch does where the rigid point jumps, keeps the wheel's total load continuous);
- the patch's resultant normal direction, rolling radius and lateral position (the
  moment arms) are those at the wheel's approach of the previous evaluation, interpolated
  the same way: they change slowly with the load, and the approaches' equilibrium then
  stays a Newton iteration on the loads alone;
- the patch's equivalent ellipse (half-length a along rolling, b = area / (π a)) and
  Kalker's coefficients at a/b, at the final approach, give the creep forces.
"""

from __future__ import annotations

import math

import numba as nb

from wearsim.dynamics.state import NO_REFCOUNT
from wearsim.dynamics.tables import KP_NF


@nb.njit(**NO_REFCOUNT)
def node_load(g, approach, w):
    """Normal force N [N] and dN/dw [N/m] of one slot at one node at vertical approach w
    [m]: ``g`` (L,) N^(2/3) at the ``approach`` levels, linear in w (module docstring)."""
    if w <= 0.0:
        return 0.0, 0.0
    L = approach.size
    w_lo = 0.0
    g_lo = 0.0
    for lv in range(L):
        if w <= approach[lv] or lv == L - 1:
            slope = (g[lv] - g_lo) / (approach[lv] - w_lo)
            val = g_lo + slope * (w - w_lo)
            if val <= 0.0:
                return 0.0, 0.0
            sq = math.sqrt(val)
            return val * sq, 1.5 * sq * slope
        w_lo = approach[lv]
        g_lo = g[lv]
    return 0.0, 0.0


@nb.njit(**NO_REFCOUNT)
def slot_load(kp, i, sd, p, k, t, w):
    """(N, dN/dw) of slot p of wheel (i, sd) at approach w, the displacement a fraction t
    of the way from node k to k + 1 (linear in Δy)."""
    n0, d0 = node_load(kp.g[i, sd, p, k], kp.approach, w)
    n1, d1 = node_load(kp.g[i, sd, p, k + 1], kp.approach, w)
    return (1.0 - t) * n0 + t * n1, (1.0 - t) * d0 + t * d1


@nb.njit(**NO_REFCOUNT)
def _node_fields(g, fields, approach, w, weight, acc):
    """Add ``weight`` times one node's patch fields at approach w to ``acc``: linear in w
    between the loaded levels around w, the nearest loaded level beyond them; False (and
    nothing added) where the slot carries nothing at the node."""
    lo = -1
    hi = -1
    for lv in range(approach.size):
        if g[lv] > 0.0:
            if approach[lv] <= w:
                lo = lv
            elif hi < 0:
                hi = lv
    if lo < 0 and hi < 0:
        return False
    u = 0.0
    if lo < 0:
        lo = hi
    elif hi < 0:
        hi = lo
    else:
        u = (w - approach[lo]) / (approach[hi] - approach[lo])
    for q in range(KP_NF):
        acc[q] += weight * (fields[lo, q] + u * (fields[hi, q] - fields[lo, q]))
    return True


@nb.njit(**NO_REFCOUNT)
def slot_fields(kp, i, sd, p, k, t, w, acc):
    """The patch fields (KP_NF,) of slot p of wheel (i, sd) at approach w into ``acc``:
    weights 1 - t and t of nodes k and k + 1, or 1 for the only node that has the slot;
    returns False where neither has it."""
    for q in range(KP_NF):
        acc[q] = 0.0
    g0 = kp.g[i, sd, p, k]
    g1 = kp.g[i, sd, p, k + 1]
    # loaded at any approach: deeper down a patch may pass to another slot
    on0 = on1 = False
    for lv in range(g0.size):
        on0 = on0 or g0[lv] > 0.0
        on1 = on1 or g1[lv] > 0.0
    if on0 and on1:
        _node_fields(g0, kp.fields[i, sd, p, k], kp.approach, w, 1.0 - t, acc)
        _node_fields(g1, kp.fields[i, sd, p, k + 1], kp.approach, w, t, acc)
    elif on0:
        _node_fields(g0, kp.fields[i, sd, p, k], kp.approach, w, 1.0, acc)
    elif on1:
        _node_fields(g1, kp.fields[i, sd, p, k + 1], kp.approach, w, 1.0, acc)
    return on0 or on1


@nb.njit(**NO_REFCOUNT)
def wheel_load(kp, i, sd, k, t, w):
    """(N, dN/dw) of all the patches of wheel (i, sd) together at approach w, the
    displacement a fraction t of the way from node k to k + 1 (linear in Δy): the law of
    the normal equilibrium. The wheel's total grows with the approach even where the
    split between its slots does not (two patches that merge), so the equilibrium is
    solved on it and the slots take their shares (:func:`slot_shares`)."""
    n0, d0 = node_load(kp.wheel_g[i, sd, k], kp.approach, w)
    n1, d1 = node_load(kp.wheel_g[i, sd, k + 1], kp.approach, w)
    return (1.0 - t) * n0 + t * n1, (1.0 - t) * d0 + t * d1


@nb.njit(**NO_REFCOUNT)
def slot_shares(kp, i, sd, k, t, w, shares):
    """Each slot's share (P,) of wheel (i, sd)'s load at approach w (from the slots' own
    tabulated loads); below the approach at which any slot carries, the shares of the
    first tabulated approach that has load. Returns False where no slot ever carries."""
    P = shares.size
    for lv in range(-1, kp.approach.size):
        wq = w if lv < 0 else kp.approach[lv]
        if lv >= 0 and wq <= w:
            continue
        total = 0.0
        for p in range(P):
            shares[p] = slot_load(kp, i, sd, p, k, t, wq)[0]
            total += shares[p]
        if total > 0.0:
            for p in range(P):
                shares[p] /= total
            return True
    for p in range(P):
        shares[p] = 0.0
    return False
