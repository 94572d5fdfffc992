"""Non-Hertzian contact patches by elastic strips (docs/methods.md §19, "Elastic strips").

wearsim's semi-Hertzian normal contact: elastic across the profile, Hertzian along the
rolling direction.

- The rigid normal overlap ``o(y)`` of the placed profiles (as for Kik-Piotrowski) is cut
  into strips across the profile; strip ``j`` carries the semi-elliptic pressure
  ``p(x) = P_j sqrt(1 - x^2 / a_j^2)``.
- Across the profile the strips are coupled by the elastic half-space (Boussinesq): the
  displacement at the centre line of strip ``i`` is ``u_i = Σ_j K_ij P_j`` with

      K_ij = a_j / (π E*) [h((s_j + w_j/2 - s_i) / a_j) - h((s_j - w_j/2 - s_i) / a_j)],
      h(c) = ∫_0^c G(η) dη,  G(η) = 2 sqrt(1 + η^2) (K(k) - E(k)),  k^2 = 1 / (1 + η^2),

  the exact integral of ``1/r`` weighted by the strip's pressure over its rectangle
  (``G`` is the line integral of the semi-ellipse, complete elliptic integrals K, E).
- Contact (Signorini): ``u_i = o_i`` where ``P_i > 0``, ``u_i >= o_i`` where ``P_i = 0``;
  solved as a linear complementarity problem (active set).
- Along the rolling direction the strips of a patch follow Hertz: ``a_j = a_0 P_j / P_0``
  (a Hertz ellipse's half-length is proportional to its centre-line pressure), and the
  centre half-length ``a_0`` satisfies Hertz's ``a_0 A E* / P_0 = c(a_0 / b)`` at the
  patch's peak strip (``A = cos γ / (2 r)`` the rolling-direction relative curvature, ``b``
  the patch's half-width), ``c`` from Hertz's theory (1 for a wide patch, π/4 for a
  circle, towards 0 for a long one). Half-lengths and pressures are iterated together.
- ``b`` is half the width of the loaded strips, each strip's width counted in full once
  its peak pressure reaches a tenth of ``P_0`` and in proportion below (``_RAMP``): so
  ``b`` is continuous in the loads. Counted in full at any load, an edge strip that
  takes a vanishing load adds its whole width to ``b``, changes ``a_0`` by several per
  cent and, on about 7 % of the positions of an S1002/UIC60 table (many of them on the
  flange), the iteration cycled between two sets of loaded strips instead of settling.

On a quadric gap this is Hertz's ellipse up to the strips' discretisation; where the
overlap is flat or has two lobes (conformal contact), the lateral solve spreads the patch
and peaks its pressure as the half-space does.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numba as nb
import numpy as np
from scipy.special import ellipe, ellipkm1

from wearsim.contact.hertz import hertz_ellipse
from wearsim.contact.nonhertz import (
    MAX_PATCHES,
    S_ANG,
    S_HL,
    S_LOAD,
    S_P,
    S_RAD,
    S_S,
    S_W,
    S_YR,
    S_YW,
    _close_patch,
    _point,
)

__all__ = ["ELASTIC_STRIPS", "elastic_patches_nb", "half_length_ratio", "hertz_length_factor",
           "strip_potential", "wheel_strips_nb"]

# the ε of wearsim.contact.patch_search.patches_nb that selects the elastic strips
ELASTIC_STRIPS = 0.0

MAX_REGIONS = 8      # separate regions of rigid overlap searched on one wheel
_ITERATIONS = 40     # half-length / pressure iterations (converged to TOL first)
_TOL = 1e-4          # relative change of the half-lengths that ends the iteration
_TOL_FIRST = 1e-2    # the same for the first pass, which only finds the loaded spans
# relaxation of the half-lengths: on a round patch they swing about their fixed point by
# about -0.5 of the last change, which 2/3 of a step cancels; long patches converge
# monotonically (+0.25) and still take half of their error away per iteration
_RELAX = 2.0 / 3.0
_RAMP = 0.1          # a strip counts in b in full from this fraction of P_0 (docstring)
_FREE = 0.2          # trial half-length of an unloaded strip, a fraction of its patch's a_0


# --------------------------------------------------------------------------------------
# The two tabulated functions
# --------------------------------------------------------------------------------------

_LN_C0, _LN_C1, _NC = math.log(1e-9), math.log(1e9), 36001


@lru_cache(maxsize=1)
def strip_potential() -> np.ndarray:
    """h(c) (module docstring) on ``_NC`` nodes uniform in ln c over [1e-9, 1e9].

    G(η) = 2 sqrt(1 + η^2) (K(k) - E(k)) with k^2 = 1/(1 + η^2) (so G -> 2 (ln(4/η) - 1)
    as η -> 0 and π / (2 η) far away), integrated by trapezoids in η from
    h(η_0) = 2 η_0 ln(4 / η_0)."""
    eta = np.exp(np.linspace(_LN_C0, _LN_C1, _NC))
    k2 = 1.0 / (1.0 + eta**2)
    k_minus_e = ellipkm1(eta**2 * k2) - ellipe(k2)
    # far away K - E cancels: its series (π/2)(m/2 + 3m²/16 + 15m³/128), m = k^2
    small = k2 < 1e-3
    m = k2[small]
    k_minus_e[small] = 0.5 * np.pi * (0.5 * m + 3.0 / 16.0 * m**2 + 15.0 / 128.0 * m**3)
    g = 2.0 * np.sqrt(1.0 + eta**2) * k_minus_e
    h = np.empty_like(eta)
    h[0] = 2.0 * eta[0] * math.log(4.0 / eta[0])
    h[1:] = h[0] + np.cumsum(0.5 * (g[1:] + g[:-1]) * np.diff(eta))
    return h


_LN_R0, _LN_R1, _NR = math.log(1e-3), math.log(1e3), 4001


@lru_cache(maxsize=1)
def hertz_length_factor() -> np.ndarray:
    """c(r) = a A E* / p0 of Hertz's ellipse against r = a / b (a along the curvature A),
    on ``_NR`` nodes uniform in ln r over [1e-3, 1e3]
    (:func:`wearsim.contact.hertz.hertz_ellipse`)."""
    q = np.logspace(-7.0, 7.0, 14001)  # B / A
    e = hertz_ellipse(1.0, q, 1.0, 1.0, 0.0)  # E* = 1/2
    ln_r = np.log(e.a / e.b)
    c = e.a * 1.0 * 0.5 / e.p0
    order = np.argsort(ln_r)
    return np.interp(np.linspace(_LN_R0, _LN_R1, _NR), ln_r[order], c[order])


# constant tables, read by the compiled kernels (computed once at import, a few ms)
_H_TABLE = strip_potential()
_C_TABLE = hertz_length_factor()
_LN_Q0, _LN_Q1, _NQ = -6.0, 14.0, 8001


@lru_cache(maxsize=1)
def half_length_ratio() -> np.ndarray:
    """r = a / b solving r / c(r) = q (:func:`hertz_length_factor`; r / c(r) grows with r),
    on ``_NQ`` nodes uniform in ln q over [-6, 14]: Hertz's a_0 / b for q = P_0 / (A E* b)."""
    ln_r = np.linspace(_LN_R0, _LN_R1, _NR)
    ln_q = ln_r - np.log(hertz_length_factor())
    return np.exp(np.interp(np.linspace(_LN_Q0, _LN_Q1, _NQ), ln_q, ln_r))


_R_TABLE = half_length_ratio()


@nb.njit(cache=True, inline="always")
def _h_log(sign, lx):
    """h(c) for c = sign exp(lx), odd in c (linear in ln c between the nodes, the
    asymptotes beyond them)."""
    if sign == 0.0:
        return 0.0
    table = _H_TABLE
    if lx <= _LN_C0:
        x = math.exp(lx)
        v = 2.0 * x * math.log(4.0 / x)
    elif lx >= _LN_C1:
        v = table[-1] + 0.5 * math.pi * (lx - _LN_C1)
    else:
        f = (lx - _LN_C0) / (_LN_C1 - _LN_C0) * (_NC - 1)
        i = min(int(f), _NC - 2)
        t = f - i
        v = table[i] * (1.0 - t) + table[i + 1] * t
    return sign * v


@nb.njit(cache=True)
def _h(c):
    """h(c) (module docstring)."""
    if c == 0.0:
        return 0.0
    return _h_log(1.0 if c > 0.0 else -1.0, math.log(abs(c)))


@nb.njit(cache=True, inline="always")
def _on_log_grid(table, x, ln0, ln1, count):
    """``table`` (``count`` nodes uniform in ln x over [ln0, ln1]) at x, linear between
    the nodes, clamped to the ends."""
    f = (min(max(math.log(x), ln0), ln1) - ln0) / (ln1 - ln0) * (count - 1)
    i = min(int(f), count - 2)
    t = f - i
    return table[i] * (1.0 - t) + table[i + 1] * t


@nb.njit(cache=True)
def _ratio_of_q(q):
    """Hertz's a_0 / b for q = P_0 / (A E* b) (:func:`half_length_ratio`, clamped)."""
    return _on_log_grid(_R_TABLE, q, _LN_Q0, _LN_Q1, _NQ)


@nb.njit(cache=True)
def _c_of_ratio(r):
    """Hertz's c at the half-axis ratio r = a / b (clamped to the table's range)."""
    return _on_log_grid(_C_TABLE, r, _LN_R0, _LN_R1, _NR)


# --------------------------------------------------------------------------------------
# The strips' normal problem
# --------------------------------------------------------------------------------------


@nb.njit(cache=True)
def _edges(s, w):
    """Sign and log distance from each strip's centre line to the two lateral edges of
    every strip, (4, M, M): fixed while the half-lengths are iterated."""
    M = s.size
    e = np.empty((4, M, M))
    for j in range(M):
        for i in range(M):
            for k, x in ((0, s[j] + 0.5 * w[j] - s[i]), (2, s[j] - 0.5 * w[j] - s[i])):
                e[k, i, j] = 0.0 if x == 0.0 else (1.0 if x > 0.0 else -1.0)
                e[k + 1, i, j] = math.log(abs(x)) if x != 0.0 else 0.0
    return e


@nb.njit(cache=True)
def _influence(edges, a, e_star, K):
    """K[i, j], the displacement at strip i's centre line per unit peak pressure of
    strip j [m/Pa] (module docstring), from the strips' :func:`_edges`."""
    M = a.size
    scale = 1.0 / (math.pi * e_star)
    for j in range(M):
        if a[j] <= 0.0:
            for i in range(M):
                K[i, j] = 0.0
            continue
        la = math.log(a[j])
        for i in range(M):
            K[i, j] = scale * a[j] * (_h_log(edges[0, i, j], edges[1, i, j] - la)
                                      - _h_log(edges[2, i, j], edges[3, i, j] - la))


@nb.njit(cache=True)
def _active_set(K, o, active, P):
    """P >= 0 with K P >= o and P (K P - o) = 0, by active sets from ``active`` (updated
    in place, Kalker's way): solve on the active strips, free every strip whose pressure
    comes out negative, then take in every free strip that penetrates, until neither
    happens. Returns False if it does not settle or a set is singular. Each set is solved
    by LAPACK's LU (``np.linalg.solve``): on a set of 160 strips five times as fast as
    Gaussian elimination written out in the kernel. A run keeps BLAS on one thread, as
    its workers are processes (``single_threaded_blas`` in :mod:`wearsim.study.runner`)."""
    M = o.size
    tol = 1e-9 * max(np.max(o), 1e-12)
    sub = np.empty((M, M))
    x = np.empty(M)
    idx = np.empty(M, np.int64)
    for _ in range(2 * M + 8):
        n = 0
        for i in range(M):
            if active[i]:
                idx[n] = i
                n += 1
        P[:] = 0.0
        if n > 0:
            for r in range(n):
                x[r] = o[idx[r]]
                for q in range(n):
                    sub[r, q] = K[idx[r], idx[q]]
            try:
                x[:n] = np.linalg.solve(sub[:n, :n], x[:n])
            except Exception:  # a singular set
                return False
            negative = False
            for r in range(n):
                if x[r] < 0.0:
                    active[idx[r]] = False
                    negative = True
            if negative:
                continue
            for r in range(n):
                P[idx[r]] = x[r]
        entered = False
        for i in range(M):
            if not active[i] and o[i] > 0.0:
                gap = -o[i]
                for j in range(M):
                    gap += K[i, j] * P[j]
                if gap < -tol:
                    active[i] = True
                    entered = True
        if not entered:
            return True
    return False


@nb.njit(cache=True)
def _lcp(K, o, active, P):
    """The strips' contact problem (:func:`_active_set`); where the active sets cycle (a
    flat, conformal overlap), projected Gauss-Seidel sweeps P_i = max(0, P_i + (o_i -
    (K P)_i) / K_ii) until the pressures settle, and the active sets once more from their
    support. Returns False if neither settles (the sweeps' pressures are kept)."""
    if _active_set(K, o, active, P):
        return True
    M = o.size
    P[:] = np.maximum(P, 0.0)
    for _ in range(5000):
        moved, top = 0.0, 0.0
        for i in range(M):
            r = o[i]
            for j in range(M):
                r -= K[i, j] * P[j]
            new = max(P[i] + r / K[i, i], 0.0) if K[i, i] > 0.0 else 0.0
            moved = max(moved, abs(new - P[i]))
            top = max(top, new)
            P[i] = new
        if moved <= 1e-10 * top:
            break
    keep = P.copy()
    for i in range(M):
        active[i] = P[i] > 0.0
    if _active_set(K, o, active, P):
        return True
    P[:] = keep
    for i in range(M):
        active[i] = P[i] > 0.0
    return False


@nb.njit(cache=True)
def _half_lengths(P, w, A, group, groups, e_star, a):
    """a_j = a_0 P_j / P_0 per group of strips, a_0 from Hertz's a_0 A E* / P_0 = c(a_0 / b)
    (module docstring, :func:`half_length_ratio`); returns the largest relative change of
    ``a``."""
    change = 0.0
    for g in range(groups):
        jc, p0, b = -1, 0.0, 0.0
        for j in range(P.size):
            if group[j] == g and P[j] > p0:
                jc, p0 = j, P[j]
        if jc < 0:  # an unloaded group keeps its trial lengths (no column of K is zero)
            continue
        for j in range(P.size):
            if group[j] == g and P[j] > 0.0:
                b += 0.5 * w[j] * min(P[j] / (_RAMP * p0), 1.0)
        a0 = b * _ratio_of_q(p0 / (A[jc] * e_star * b))
        for j in range(P.size):
            if group[j] == g:
                # a free strip keeps a trial length, so that it can take load next time
                new = a0 * P[j] / p0 if P[j] > 0.0 else _FREE * a0
                change = max(change, abs(new - a[j]) / a0)
                a[j] = new
    return change


@nb.njit(cache=True)
def _solve_strips(s, w, o, A, group, groups, e_star, a, P, tol):
    """Pressures ``P`` and half-lengths ``a`` (start values in ``a``) of coupled strips,
    until the half-lengths change by less than ``tol`` (relative to their patch's a_0);
    returns the iterations taken, ``_ITERATIONS + 1`` if they did not converge in
    ``_ITERATIONS``, -1 if a contact problem did not settle."""
    M = s.size
    K = np.empty((M, M))
    edges = _edges(s, w)
    active = o > 0.0
    for it in range(_ITERATIONS):
        _influence(edges, a, e_star, K)
        if not _lcp(K, o, active, P):
            return -1
        old = a.copy()
        change = _half_lengths(P, w, A, group, groups, e_star, a)
        if change < tol:
            return it + 1
        for j in range(M):  # relaxed (module docstring, _RELAX)
            if P[j] > 0.0 and old[j] > 0.0:
                a[j] = old[j] + _RELAX * (a[j] - old[j])
    return _ITERATIONS + 1


# --------------------------------------------------------------------------------------
# Strips on the placed profiles
# --------------------------------------------------------------------------------------


@nb.njit(cache=True)
def _arc(Nw, hw):
    """Arc length along the wheel profile at its samples, from the first one [m]."""
    arc = np.empty(Nw.size)
    arc[0] = 0.0
    for i in range(1, Nw.size):
        arc[i] = arc[i - 1] + 0.5 * hw * (1.0 / Nw[i - 1] + 1.0 / Nw[i])
    return arc


@nb.njit(cache=True, inline="always")
def _arc_at(yq, yw0, hw, arc):
    x = (yq - yw0) / hw
    i = min(max(int(x), 0), arc.size - 2)
    return arc[i] + (x - i) * (arc[i + 1] - arc[i])


@nb.njit(cache=True)
def _regions(over, yw0, hw, lo, hi):
    """Wheel-coordinate bounds of the connected regions of rigid overlap (o > 0), zero
    crossings interpolated; returns their number. Beyond MAX_REGIONS the last region is
    stretched over the rest (its strips between them do not penetrate and stay unloaded):
    no overlap is dropped."""
    N = over.size
    count = 0
    i = 0
    while i < N:
        if over[i] <= 0.0:
            i += 1
            continue
        i0 = i
        while i < N and over[i] > 0.0:
            i += 1
        i1 = i - 1
        right = yw0 + i1 * hw + (hw * over[i1] / (over[i1] - over[i1 + 1])
                                 if i1 < N - 1 else 0.0)
        if count == MAX_REGIONS:
            hi[count - 1] = right
            continue
        lo[count] = yw0 + i0 * hw - (hw * over[i0] / (over[i0] - over[i0 - 1]) if i0 > 0 else 0.0)
        hi[count] = right
        count += 1
    return count


@nb.njit(cache=True)
def _place(lo, hi, runs, m, geo, arc, f):
    """m strips of equal wheel-coordinate width on each run [lo, hi]: fills ``f`` rows
    y_wheel, s (arc), width, overlap, A, angle, radius, u, rail depth, group."""
    yw0, hw, Zw, Sw, b0, dys, phis, zc, u0, h, zr = geo
    c, s = math.cos(phis), math.sin(phis)
    for r in range(runs):
        dq = (hi[r] - lo[r]) / m
        for j in range(m):
            k = r * m + j
            yq = lo[r] + (j + 0.5) * dq
            u, gap, ang, Z, depth = _point(yq, yw0, hw, Zw, Sw, b0, dys, c, s, zc, u0, h, zr)
            angle = ang - phis
            ca = math.cos(angle)
            f[0, k] = yq
            f[1, k] = _arc_at(yq, yw0, hw, arc)
            f[2, k] = _arc_at(yq + 0.5 * dq, yw0, hw, arc) - _arc_at(yq - 0.5 * dq, yw0, hw, arc)
            f[3, k] = -gap * ca
            f[4, k] = ca / (2.0 * Z)
            f[5, k] = angle
            f[6, k] = Z
            f[7, k] = u
            f[8, k] = depth
            f[9, k] = r


@nb.njit(cache=True, inline="always")
def _edge(y_last, p_last, y_inner, p_inner, dq):
    """Where the pressure falls to zero beyond the last loaded strip (at ``y_last``),
    from it and its inner neighbour: P^2 is linear near an edge (P ~ sqrt of the distance);
    between half a strip and a strip beyond it, plus a quarter strip of room."""
    d = y_last - y_inner  # points out of the patch
    dist = 0.5 * dq
    if p_inner > p_last:
        dist = abs(d) * p_last**2 / (p_inner**2 - p_last**2)
    dist = min(max(dist, 0.5 * dq), dq) + 0.25 * dq
    return y_last + dist if d > 0.0 else y_last - dist


@nb.njit(cache=True)
def _loaded_runs(f, P, m, runs, lo, hi, lo2, hi2, region):
    """Each connected span of loaded strips of a pass, its edges where the pressure falls
    to zero (:func:`_edge`), within its region: the runs of the next pass (to ``lo2,
    hi2``); returns their number. Beyond MAX_PATCHES the last span is stretched over the
    rest: no loaded strip is dropped."""
    count = 0
    M = runs * m
    j = 0
    while j < M:
        if P[j] <= 0.0:
            j += 1
            continue
        j0 = j
        while j < M and P[j] > 0.0 and f[9, j] == f[9, j0]:
            j += 1
        j1 = j - 1
        r = int(f[9, j0])
        dq = (hi[r] - lo[r]) / m
        if j1 > j0:
            left = _edge(f[0, j0], P[j0], f[0, j0 + 1], P[j0 + 1], dq)
            right = _edge(f[0, j1], P[j1], f[0, j1 - 1], P[j1 - 1], dq)
        else:
            left, right = f[0, j0] - 1.25 * dq, f[0, j1] + 1.25 * dq
        if count == MAX_PATCHES:
            hi2[count - 1] = min(right, hi[r])
            continue
        lo2[count] = max(left, lo[r])
        hi2[count] = min(right, hi[r])
        region[count] = r
        count += 1
    return count


@nb.njit(cache=True)
def _part_overlapping(runs, lo2, hi2, region):
    """Part spans of one region whose edges (extrapolated or widened) overlap at the middle
    of the overlap: two sets of strips over the same ground make the contact problem
    singular. The spans stay two patches, each with its own half-length a_0 (one a_0 for
    two lobes would give the lesser lobe too short a patch). Spans come in order along
    the profile."""
    for r in range(1, runs):
        if region[r] == region[r - 1] and lo2[r] < hi2[r - 1]:
            mid = 0.5 * (lo2[r] + hi2[r - 1])
            hi2[r - 1], lo2[r] = mid, mid


@nb.njit(cache=True)
def _widen_clipped(P, m, runs, lo2, hi2, region, lo, hi):
    """Widen by two strips each run whose end strip carries load short of its region's
    edge (the contact goes on beyond it); returns whether any was."""
    clipped = False
    for r in range(runs):
        dq = (hi2[r] - lo2[r]) / m
        g = region[r]
        if P[r * m] > 0.0 and lo2[r] > lo[g]:
            lo2[r] = max(lo2[r] - 2.0 * dq, lo[g])
            clipped = True
        if P[r * m + m - 1] > 0.0 and hi2[r] < hi[g]:
            hi2[r] = min(hi2[r] + 2.0 * dq, hi[g])
            clipped = True
    return clipped


@nb.njit(cache=True)
def _pass(runs, m, e_star, f, a, P, tol):
    """Solve the strips ``f`` of ``runs`` runs of ``m`` (:func:`_place`), start half-lengths
    in ``a`` (0: Hertz-like ones from the overlap); returns :func:`_solve_strips`'s count
    of iterations (-1: a contact problem did not settle)."""
    M = runs * m
    for r in range(runs):
        top = 0.0
        for j in range(r * m, r * m + m):
            if a[j] <= 0.0:
                a[j] = math.sqrt(max(f[3, j], 0.0) * 0.5 / f[4, j])
            top = max(top, a[j])
        for j in range(r * m, r * m + m):
            a[j] = max(a[j], _FREE * top)
    group = np.empty(M, np.int64)
    for j in range(M):
        group[j] = int(f[9, j])
    return _solve_strips(f[1, :M], f[2, :M], f[3, :M].copy(), f[4, :M], group, runs, e_star,
                         a[:M], P[:M], tol)


@nb.njit(cache=True)
def _store_patch(f, a, P, j0, m, yw0, hw, Zw, rail_frame, out, st):
    """The patch of strips j0..j0+m-1 to ``out`` (P_*) and ``st`` (S_*), as
    :func:`wearsim.contact.nonhertz._one_patch` lays it out; False if it carries nothing."""
    fn = 0.0
    for j in range(j0, j0 + m):
        if P[j] > 0.0:
            fn += 0.5 * math.pi * P[j] * a[j] * f[2, j]
    if not fn > 0.0:
        return False
    yw = yr = uu = ang = sref = fz = fy = area = hl = width = pmax = pen = 0.0
    for q in range(m):
        j = j0 + q
        loaded = P[j] > 0.0
        length = a[j] if loaded else 0.0
        load = 0.5 * math.pi * P[j] * length * f[2, j] if loaded else 0.0
        wt = load / fn
        rail_y = ((rail_frame[0] - f[7, j]) * rail_frame[2]
                  + (f[8, j] + rail_frame[1]) * rail_frame[3])
        yw += wt * f[0, j]
        yr += wt * rail_y
        uu += wt * f[7, j]
        ang += wt * f[5, j]
        sref += wt * f[1, j]
        fz += load * math.cos(f[5, j])
        fy += load * math.sin(f[5, j])
        area += 2.0 * length * f[2, j]
        hl = max(hl, length)
        pmax = max(pmax, P[j] if loaded else 0.0)
        pen = max(pen, f[3, j])
        if loaded:
            width += f[2, j]
        st[S_YW, q] = f[0, j]
        st[S_YR, q] = rail_y
        st[S_S, q] = f[1, j]
        st[S_W, q] = f[2, j]
        st[S_HL, q] = length
        st[S_ANG, q] = f[5, j]
        st[S_RAD, q] = f[6, j]
        st[S_P, q] = P[j] if loaded else 0.0
        st[S_LOAD, q] = load
    _close_patch(out, st, m, sref, yw0, hw, Zw, fn, pen, yw, yr, uu, ang, hl, 0.5 * width,
                 area, pmax, fz, fy)
    return True


@nb.njit(cache=True)
def wheel_strips_nb(over, yw0, hw, Zw, Sw, Nw, b0, dys, phis, zc, u0, h, zr, e_star, m):
    """The solved strips of one wheel in one position (arguments as
    :func:`elastic_patches_nb`): a first pass with ``max(8, m/2)`` strips per region of
    overlap finds the loaded spans; a second with ``m`` strips on each span solves them
    together, widened while a span's end strip carries load.

    Returns the number of spans, the strips ``f`` (:func:`_place`'s rows), half-lengths
    ``a`` [m] and peak pressures ``P`` [Pa] (span r in columns r m .. r m + m - 1), and
    whether every pass settled (False: a contact problem did not, or the half-lengths did
    not converge in ``_ITERATIONS``; the last iterate is kept).
    """
    geo = (yw0, hw, Zw, Sw, b0, dys, phis, zc, u0, h, zr)
    arc = _arc(Nw, hw)
    lo, hi = np.empty(MAX_REGIONS), np.empty(MAX_REGIONS)
    M = MAX_REGIONS * m
    f2, a2, P2 = np.zeros((10, M)), np.zeros(M), np.zeros(M)
    runs = _regions(over, yw0, hw, lo, hi)
    if runs == 0:
        return 0, f2, a2, P2, True
    m1 = max(8, m // 2)  # the first pass only finds the loaded spans
    f, a, P = np.zeros((10, M)), np.zeros(M), np.zeros(M)
    _place(lo, hi, runs, m1, geo, arc, f)
    done = _pass(runs, m1, e_star, f, a, P, _TOL_FIRST)
    settled = 0 < done <= _ITERATIONS
    lo2, hi2 = np.empty(MAX_PATCHES), np.empty(MAX_PATCHES)
    region = np.empty(MAX_PATCHES, np.int64)
    runs2 = _loaded_runs(f, P, m1, runs, lo, hi, lo2, hi2, region)
    _part_overlapping(runs2, lo2, hi2, region)
    last = True
    for t in range(4 if runs2 > 0 else 0):  # again, wider, while a span reaches its end
        _place(lo2, hi2, runs2, m, geo, arc, f2)
        a2[:runs2 * m] = np.interp(f2[0, :runs2 * m], f[0, :runs * m1], a[:runs * m1])
        done = _pass(runs2, m, e_star, f2, a2, P2, _TOL)
        last = 0 < done <= _ITERATIONS
        if t == 3 or not _widen_clipped(P2, m, runs2, lo2, hi2, region, lo, hi):
            break
        _part_overlapping(runs2, lo2, hi2, region)
    return runs2, f2, a2, P2, settled and last


@nb.njit(cache=True)
def elastic_patches_nb(over, yw0, hw, Zw, Sw, Nw, b0, dys, phis, zc, u0, h, zr, rail_frame,
                       e_star, m, out, strips, unsettled):
    """The elastic-strip patches of one wheel in one position (module docstring).

    ``over``: the rigid normal overlap at the wheel samples
    (:func:`wearsim.contact.nonhertz._overlap_scan`); the other arguments as
    :func:`wearsim.contact.nonhertz._patches_nb` takes them. The strips are those of
    :func:`wheel_strips_nb`, ``m`` per patch. Fills ``out[p, P_*]`` and
    ``strips[p, S_*, :m]``; returns the number of patches (at most MAX_PATCHES). Adds 1 to
    ``unsettled[0]`` if the strips did not settle (:func:`wheel_strips_nb`).
    """
    runs, f, a, P, settled = wheel_strips_nb(over, yw0, hw, Zw, Sw, Nw, b0, dys, phis, zc, u0,
                                             h, zr, e_star, m)
    if not settled:
        unsettled[0] += 1
    count = 0
    for r in range(runs):
        if _store_patch(f, a, P, r * m, m, yw0, hw, Zw, rail_frame, out[count],
                        strips[count]):
            count += 1
    return count
