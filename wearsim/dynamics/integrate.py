"""The time loop: fixed-step Heun integration of the equations of motion (docs/methods.md §4).

Heun (explicit, 2nd order): k1 = f(t, x), k2 = f(t + h, x + h k1),
x <- x + h (k1 + k2) / 2, compiled with numba so that the whole loop runs in compiled
code (in chunks only when a progress display is asked for). After each step the wheels'
timers stop the run on flange climbing (Y/Q above Nadal's limit) or loss of contact (a
wheel unloaded) lasting longer than ``climb_distance`` of running, and on non-finite states.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from wearsim.dynamics.equations import rhs
from wearsim.dynamics.parameters import Contacts
from wearsim.dynamics.state import NO_REFCOUNT, S_CLIMB, S_CONTACT, S_DIVERGE, S_OK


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
    out = Contacts(np.zeros((4, 2, P, hist.points.shape[4])), np.zeros((4, 2, 2)),
                   np.zeros((4, 2), dtype=np.bool_), np.zeros((4, 2), dtype=np.bool_), info)
    out2 = Contacts(np.zeros((4, 2, P, hist.points.shape[4])), np.zeros((4, 2, 2)),
                    np.zeros((4, 2), dtype=np.bool_), np.zeros((4, 2), dtype=np.bool_), info)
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
        for q in range(nx):
            x[q] += 0.5 * h * (k1[q] + k2[q])
            if not math.isfinite(x[q]):
                info[0] = -1
                return S_DIVERGE, g, j
    return S_OK, step0 + n_steps, j
