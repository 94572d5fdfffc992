"""The time loop: Heun's integration of the equations of motion (docs/methods.md §4).

Heun (explicit, 2nd order): k1 = f(t, x), k2 = f(t + h, x + h k1),
x <- x + h (k1 + k2) / 2, with fixed steps (:func:`heun_steps`) or with steps sized by
their local error against the embedded Euler step (:func:`adaptive_steps`), compiled
with numba so that the whole loop runs in compiled code (in chunks only when a progress
display is asked for). After each step the wheels' timers stop the run on flange climbing
(Y/Q above Nadal's limit) or loss of contact (a wheel unloaded) lasting longer than
``climb_distance`` of running, and on non-finite states.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from wearsim.dynamics.equations import rhs
from wearsim.dynamics.parameters import Contacts, Memory
from wearsim.dynamics.state import (
    NO_REFCOUNT,
    S_CLIMB,
    S_CONTACT,
    S_DIVERGE,
    S_OK,
    S_UNTABULATED,
)


class History(NamedTuple):
    """Output arrays, first axis the output step."""

    time: np.ndarray       # (n_out,) s
    state: np.ndarray      # (n_out, NX)
    points: np.ndarray     # (n_out, 4, 2, P, O_NF)
    yq: np.ndarray         # (n_out, 4, 2, 2)
    unloaded: np.ndarray   # (n_out, 4, 2) bool


class WheelTimers(NamedTuple):
    """Time (s) each wheel has been climbing / unloaded without a break, (4, 2)."""

    climbing: np.ndarray
    unloaded: np.ndarray


def heun_stable_step(eigenvalue: complex) -> float:
    """Largest step h (s) for which Heun's method is stable on a mode of ``eigenvalue`` (1/s).

    Heun's amplification factor is R(z) = 1 + z + z²/2 with z = h λ. Setting |R(hλ)|² = 1
    and dividing by h leaves the cubic

        |λ|⁴/4 h³ + |λ|² Re λ h² + (|λ|² + Re λ²) h + 2 Re λ = 0,

    whose smallest positive root is the limit for Re λ < 0 (on the real axis h = 2/|λ|).
    A mode with Re λ >= 0 is not damped: no step is stable on it (0), except λ = 0 (inf).
    """
    lam = complex(eigenvalue)
    if lam == 0:
        return math.inf
    if lam.real >= 0.0:
        return 0.0
    m2 = abs(lam) ** 2
    roots = np.roots([m2**2 / 4.0, m2 * lam.real, m2 + (lam * lam).real, 2.0 * lam.real])
    return float(min(r.real for r in roots if abs(r.imag) <= 1e-9 * abs(r) and r.real > 0.0))


@nb.njit(**NO_REFCOUNT)
def _check_wheels(h, climb_time, climbing, unloaded, unloaded2, timers, hist_unloaded, j,
                  info):
    """Advance the wheels' timers by one step h: flange climbing from the step's first
    evaluation, unloading from either evaluation (``unloaded2`` that of the previous
    step's second); marks unloaded wheels in output interval j of ``hist_unloaded``;
    returns S_CLIMB / S_CONTACT (info: the wheel) once a timer exceeds climb_time."""
    for i in range(4):
        for sd in range(2):
            if climbing[i, sd]:
                timers.climbing[i, sd] += h
                if timers.climbing[i, sd] > climb_time:
                    info[0] = i
                    info[1] = sd
                    return S_CLIMB
            else:
                timers.climbing[i, sd] = 0.0
            if unloaded[i, sd] or unloaded2[i, sd]:
                timers.unloaded[i, sd] += h
                hist_unloaded[min(j, hist_unloaded.shape[0] - 1), i, sd] = True
                if timers.unloaded[i, sd] > climb_time:
                    info[0] = i
                    info[1] = sd
                    return S_CONTACT
            else:
                timers.unloaded[i, sd] = 0.0
    return S_OK


@nb.njit(**NO_REFCOUNT)
def _store(hist, j, t, x, out):
    """Output j: time, state and contact outputs (explicit loops: numba's array-slice
    assignment took about 5 s of the first compilation)."""
    hist.time[j] = t
    for q in range(x.size):
        hist.state[j, q] = x[q]
    pts, hp = out.points, hist.points
    for a in range(pts.shape[0]):
        for b in range(pts.shape[1]):
            for c in range(pts.shape[2]):
                for d in range(pts.shape[3]):
                    hp[j, a, b, c, d] = pts[a, b, c, d]
            for c in range(out.yq.shape[2]):
                hist.yq[j, a, b, c] = out.yq[a, b, c]


@nb.njit(cache=True)
def _contacts(P, nf, info):
    """Zeroed contact outputs of one evaluation: P slots per wheel, nf fields per point."""
    return Contacts(np.zeros((4, 2, P, nf)), np.zeros((4, 2, 2)),
                    np.zeros((4, 2), dtype=np.bool_), np.zeros((4, 2), dtype=np.bool_), info)


@nb.njit(**NO_REFCOUNT)
def _heun_update(x, h, k1, k2, info):
    """x <- x + h (k1 + k2) / 2; False (info[0] = -1: divergence) at a non-finite state."""
    for q in range(x.size):
        x[q] += 0.5 * h * (k1[q] + k2[q])
        if not math.isfinite(x[q]):
            info[0] = -1
            return False
    return True


@nb.njit(cache=True)
def heun_steps(x, step0, n_steps, final, h, n_every, inp, mem, timers, hist, j0, info, npass):
    """Fixed-step Heun over steps step0 .. step0 + n_steps (x is advanced in place).

    Stores every n_every-th global step from output index j0 (the last state only when
    ``final``). ``timers`` are kept between calls. Returns (status, global step, next
    output index); ``info`` the wheelset and side of a failure (-1: divergence).
    ``npass``: passes of the contact equilibrium per evaluation (1), an argument rather
    than a literal so that the equations of motion compile once, for this loop and for
    the calls from Python (numba specialises a callee on a literal integer argument)."""
    nx = x.size
    k1 = np.zeros(nx)
    k2 = np.zeros(nx)
    xp = np.zeros(nx)
    P = inp.table.fields.shape[2]
    out = _contacts(P, hist.points.shape[4], info)
    out2 = _contacts(P, hist.points.shape[4], info)
    climb_time = inp.par.climb_distance / inp.par.speed
    j = j0
    for step in range(n_steps + 1):
        if step == n_steps and not final:
            break
        g = step0 + step
        t = g * h
        st = rhs(t, x, k1, inp, mem, out, npass)
        if st != S_OK:
            return st, g, j
        st = _check_wheels(h, climb_time, out.climbing, out.unloaded, out2.unloaded, timers,
                           hist.unloaded, j, info)
        if st != S_OK:
            return st, g, j
        if g % n_every == 0 and j < hist.time.size:
            _store(hist, j, t, x, out)
            j += 1
        if step == n_steps:
            break
        for q in range(nx):
            xp[q] = x[q] + h * k1[q]
        st = rhs(t + h, xp, k2, inp, mem, out2, npass)
        if st != S_OK:
            return st, g, j
        if not _heun_update(x, h, k1, k2, info):
            return S_DIVERGE, g, j
    return S_OK, step0 + n_steps, j


@nb.njit(**NO_REFCOUNT)
def _scaled_error(h, k1, k2, atol):
    """Largest local error of a Heun step over its tolerance: the difference to the embedded
    Euler step, h |k2 - k1| / 2, per state over ``atol`` (Hairer, Nørsett & Wanner 1993,
    §II.4, with the maximum norm)."""
    err = 0.0
    for q in range(k1.size):
        e = 0.5 * h * abs(k2[q] - k1[q]) / atol[q]
        if e > err:
            err = e
    return err


@nb.njit(**NO_REFCOUNT)
def _copy_memory(src, dst):
    """dst <- src for the contact memories (to take back a rejected step)."""
    for a in range(src.creep_ratio.shape[0]):
        for b in range(src.creep_ratio.shape[1]):
            dst.approach[a, b] = src.approach[a, b]
            for c in range(src.creep_ratio.shape[2]):
                dst.creep_ratio[a, b, c] = src.creep_ratio[a, b, c]


@nb.njit(cache=True)
def adaptive_steps(x, j0, j1, final, h_out, inp, mem, timers, hist, info, npass, atol, ctl):
    """Heun steps of controlled size over the output intervals j0 .. j1 (output j at
    t = j h_out; x is advanced in place), storing outputs j0 .. j1 - 1 (and j1 when
    ``final``). A step whose local error (:func:`_scaled_error`) exceeds 1 is taken back
    and retried at h max(0.2, 0.9 / err^(1/2)). The next step's size comes from a PI
    controller, h 0.9 err^(-0.35) err_prev^0.1 (err_prev the previous accepted step's
    error; Gustafsson 1991, ACM TOMS 17, 533-554; Hairer & Wanner 1996, §IV.2), within
    [h / 5, 2 h] and at most ``ctl[1]`` (no growth just after a rejection): where the
    steps sit at the stability limit of a stiff mode, the elementary controller
    h 0.9 / err^(1/2) oscillates about it and a quarter of its tries are rejected; the PI
    controller settles there (gains measured, docs/methods.md §4). Steps end on
    the output times. ``ctl`` = (step size carried between calls, largest step, accepted
    steps, rejected steps, err_prev). Returns (status, time, output index) as
    :func:`heun_steps`."""
    nx = x.size
    k1 = np.zeros(nx)
    k2 = np.zeros(nx)
    xp = np.zeros(nx)
    saved = Memory(np.zeros_like(mem.creep_ratio), np.zeros_like(mem.approach))
    P = inp.table.fields.shape[2]
    out = _contacts(P, hist.points.shape[4], info)
    out2 = _contacts(P, hist.points.shape[4], info)
    climb_time = inp.par.climb_distance / inp.par.speed
    h, h_max = ctl[0], ctl[1]
    for j in range(j0, j1 + 1):
        if j == j1 and not final:  # output j1 starts the next call
            break
        t = j * h_out
        st = rhs(t, x, k1, inp, mem, out, npass)
        if st != S_OK:
            return st, t, j
        if j < hist.time.size:
            _store(hist, j, t, x, out)
        if j == j1:
            break
        t_end = (j + 1) * h_out
        while True:
            hh = min(h, t_end - t)
            if t_end - t - hh < 0.2 * hh:  # no sliver of a step before the output time
                hh = t_end - t
            _copy_memory(mem, saved)
            rejected = False
            while True:
                for q in range(nx):
                    xp[q] = x[q] + hh * k1[q]
                st = rhs(t + hh, xp, k2, inp, mem, out2, npass)
                if st == S_UNTABULATED:  # not a rejection: a shorter try would change the run
                    return st, t + hh, j
                err = _scaled_error(hh, k1, k2, atol) if st == S_OK else 1e9
                if err <= 1.0 or hh <= 1e-7:
                    break
                _copy_memory(saved, mem)
                ctl[3] += 1
                rejected = True
                hh = max(1e-7, hh * max(0.2, 0.9 / math.sqrt(err)))
            if st != S_OK:
                return st, t + hh, j
            st = _check_wheels(hh, climb_time, out.climbing, out.unloaded, out2.unloaded,
                               timers, hist.unloaded, j, info)
            if st != S_OK:
                return st, t, j
            if not _heun_update(x, hh, k1, k2, info):
                return S_DIVERGE, t, j
            ctl[2] += 1
            e = max(err, 1e-8)
            grow = 0.9 * e ** -0.35 * ctl[4] ** 0.1
            ctl[4] = max(e, 1e-4)  # floored: after a nearly exact step the next may grow
            proposed = min(h_max, hh * min(1.0 if rejected else 2.0, max(0.2, grow)))
            # a step cut short by the output time says nothing against the longer one
            h = max(h, proposed) if hh < h and not rejected else proposed
            if t_end - t - hh <= 1e-12 * h_out:
                break
            t += hh
            st = rhs(t, x, k1, inp, mem, out, npass)
            if st != S_OK:
                return st, t, j
        ctl[0] = h
    return S_OK, j1 * h_out, j1
