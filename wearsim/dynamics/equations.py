"""The equations of motion dx/dt = f(t, x) of the vehicle on its track (docs/methods.md §4).

:func:`rhs` assembles them in named stages: the bodies' positions along the line, the
wheelsets' places in their contact tables (:mod:`wearsim.dynamics.wheel_rail`), the
suspension forces (:mod:`wearsim.dynamics.suspension`), the accelerations of the bogies and
the carbody, then per wheelset the contact equilibrium and creep forces and its
accelerations, and the lateral track flexibility under it. Every body's coordinates are
those of its moving frame; the inertial terms of the moving frames are the centripetal
``V^2 kappa`` (lateral and, with cant, vertical), the gravity components of the canted
frame, ``I_z V^2 dkappa/ds`` in yaw and the wheelset's gyroscopic moments.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from wearsim.dynamics.frames import line_at
from wearsim.dynamics.state import (
    BOGIE_ROW,
    NO_REFCOUNT,
    S_OK,
    body_base,
    track_base,
    wheelset_base,
)
from wearsim.dynamics.suspension import primary_forces, secondary_forces
from wearsim.dynamics.tables import KP_NF
from wearsim.dynamics.wheel_rail import (
    K_DLIFT,
    K_NF,
    K_YDREL,
    K_YREL,
    SL_NF,
    Slots,
    WheelsetKinematics,
    WheelsetMotion,
    contact_slots,
    wheelset_contact_forces,
    wheelsets_on_table,
)


@nb.njit(cache=True)
def body_positions(t, par):
    """Distances along the line of the carbody (V t), the bogies (+/- c) and the
    wheelsets (+/- a from their bogie)."""
    s_c = par.speed * t
    s_b = np.empty(2)
    s_b[0] = s_c + par.semi_bogie_spacing
    s_b[1] = s_c - par.semi_bogie_spacing
    s_w = np.empty(4)
    for i in range(4):
        s_w[i] = s_b[i // 2] + (par.semi_wheelbase if i % 2 == 0 else -par.semi_wheelbase)
    return s_c, s_b, s_w


@nb.njit(**NO_REFCOUNT)
def body_accelerations(x, dxdt, Q, s_b, s_c, par, line):
    """Bogies' and carbody's rates and accelerations under the generalised forces Q, the
    centripetal acceleration and gravity in their canted moving frames."""
    V = par.speed
    g = par.gravity
    for j in range(3):
        base = body_base(j)
        row = BOGIE_ROW + j
        if j < 2:
            mass, ixx, izz = par.bogie_mass, par.bogie_roll_inertia, par.bogie_yaw_inertia
            s_here = s_b[j]
        else:
            mass, ixx, izz = par.carbody_mass, par.carbody_roll_inertia, par.carbody_yaw_inertia
            s_here = s_c
        kap, dkap, pht, _ = line_at(s_here, line)
        ac = V * V * kap
        for k in range(4):
            dxdt[base + k] = x[base + 4 + k]
        dxdt[base + 4] = (Q[row, 0] + mass * (g * math.sin(pht) - ac * math.cos(pht))) / mass
        dxdt[base + 5] = (Q[row, 1] - mass * (g * math.cos(pht) + ac * math.sin(pht))) / mass
        dxdt[base + 6] = Q[row, 2] / ixx
        dxdt[base + 7] = (Q[row, 3] - izz * V * V * dkap) / izz


@nb.njit(**NO_REFCOUNT)
def wheelset_loads(i, x, Q, vb, kin, geometry, par):
    """Vertical load pz (up) and roll moment mreq that the contacts of wheelset i must
    carry in its quasi-static vertical and roll equilibrium (suspension, weight and
    centrifugal load in the canted frame, gyroscopic moment), and its motion for the
    creepages; ``geometry`` = (kappa, dkappa/ds, cant angle, its slope) at the wheelset."""
    V = par.speed
    base = wheelset_base(i)
    kap, _, pht, _ = geometry
    ac = V * V * kap
    Om = x[base + 4]
    omz = x[base + 3] + V * kap
    pz = -Q[i, 1] + par.wheelset_mass * (par.gravity * math.cos(pht) + ac * math.sin(pht))
    mreq = -Q[i, 2] - par.wheelset_spin_inertia * Om * omz
    mo = WheelsetMotion(V, kap, kin.f[K_YREL, i], kin.f[K_YDREL, i], kin.f[K_DLIFT, i],
                        vb[i, 2], x[base + 1], x[base + 3], Om, omz)
    return pz, mreq, mo


@nb.njit(**NO_REFCOUNT)
def wheelset_accelerations(i, x, dxdt, Q, vb, fy, mz, torque, geometry, par, spin_fixed):
    """Wheelset i's rates and accelerations (lateral, yaw, spin) under the suspension Q and
    the contact forces (fy, mz, torque); ``geometry`` as :func:`wheelset_loads`; a
    prescribed spin (``spin_fixed[i]`` not NaN) stays constant. Then the lateral track
    under it (rigid when k_t = 0)."""
    V = par.speed
    g = par.gravity
    mw, iyw, izw = par.wheelset_mass, par.wheelset_spin_inertia, par.wheelset_yaw_inertia
    kap, dkap, pht, dpht = geometry
    ac = V * V * kap
    base = wheelset_base(i)
    Om = x[base + 4]
    dxdt[base] = x[base + 2]
    dxdt[base + 1] = x[base + 3]
    dxdt[base + 2] = (fy + Q[i, 0] + mw * (g * math.sin(pht) - ac * math.cos(pht))) / mw
    dxdt[base + 3] = (mz + Q[i, 3] - izw * V * V * dkap
                      - iyw * Om * (vb[i, 2] + V * dpht)) / izw
    if math.isnan(spin_fixed[i]):
        dxdt[base + 4] = torque / iyw
    else:
        dxdt[base + 4] = 0.0
    tb = track_base(i)
    if par.track_stiffness > 0.0:
        dxdt[tb] = x[tb + 1]
        dxdt[tb + 1] = (-fy - par.track_stiffness * x[tb]
                        - par.track_damping * x[tb + 1]) / par.track_mass
    else:
        dxdt[tb] = 0.0
        dxdt[tb + 1] = 0.0


@nb.njit(cache=True)
def rhs(t, x, dxdt, inp, mem, out, npass):
    """State derivative dxdt at time t; fills the contact outputs ``out`` and updates the
    contact memory ``mem``; returns a status code (out.info: wheelset, side of a failure).

    ``inp`` :class:`~wearsim.dynamics.parameters.Inputs`, ``mem``
    :class:`~wearsim.dynamics.parameters.Memory`, ``out``
    :class:`~wearsim.dynamics.parameters.Contacts`; ``npass`` passes of the contact
    equilibrium (see :func:`wearsim.dynamics.wheel_rail.wheelset_contact_forces`)."""
    par, line, table = inp.par, inp.line, inp.table
    s_c, s_b, s_w = body_positions(t, par)
    Q = np.zeros((7, 4))        # generalised forces y, z, phi, psi: wheelsets 0-3, bogies, body
    qb = np.zeros((7, 4))       # body coordinates (wheelsets: y, z_kin, roll_kin, psi)
    vb = np.zeros((7, 4))
    for j in range(3):
        base = body_base(j)
        for k in range(4):
            qb[BOGIE_ROW + j, k] = x[base + k]
            vb[BOGIE_ROW + j, k] = x[base + 4 + k]
    kin = WheelsetKinematics(np.zeros(4, dtype=np.int64), np.zeros((K_NF, 4)))
    st = wheelsets_on_table(x, s_w, par.speed, inp.irregularity, table, kin, qb, vb, out.info)
    if st != S_OK:
        return st
    primary_forces(Q, qb, vb, s_b, par, line)
    secondary_forces(Q, qb, vb, s_c, par, line, inp.bump_deflection, inp.bump_force)
    body_accelerations(x, dxdt, Q, s_b, s_c, par, line)
    P = table.fields.shape[2]
    sl = Slots(np.zeros((SL_NF, 2, P)), np.zeros((2, 2, P), dtype=np.int64),
               np.zeros((2, P, KP_NF)), np.zeros((2, P)), np.zeros((SL_NF, 2, 1)))
    kp = inp.kp
    creep = (par.friction, par.shear_modulus, inp.m, inp.n, inp.method, inp.creep_table)
    for i in range(4):
        geometry = line_at(s_w[i], line)
        if kp.approach.size == 0:  # Hertz: the rigid points (Kik-Piotrowski: per pass)
            contact_slots(i, kin, qb[i, 1], qb[i, 2], table, sl)
        pz, mreq, mo = wheelset_loads(i, x, Q, vb, kin, geometry, par)
        st, fy, mz, torque = wheelset_contact_forces(i, pz, mreq, mo, sl, creep, table.fields,
                                                     kp, kin, table.flange_angle, line.b0,
                                                     mem, out, npass)
        if st != S_OK:
            return st
        wheelset_accelerations(i, x, dxdt, Q, vb, fy, mz, torque, geometry, par,
                               inp.spin_fixed)
    return S_OK
