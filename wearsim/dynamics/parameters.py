"""The inputs of the compiled equations of motion, as typed structures (docs/methods.md §4).

Plain ``NamedTuple`` s of floats and arrays, which numba passes to compiled functions
as typed tuples (few arrays per structure: each array passed to a compiled function
costs reference counting): :class:`Parameters` (the vehicle's and the track's scalars),
:class:`Line` (design line), :class:`Irregularity`, :class:`wearsim.dynamics.tables.PackedTable`
(contact tables), :class:`wearsim.dynamics.tables.PackedKP` (Kik-Piotrowski patches) and
:class:`Inputs`, which groups them with the bump-stop curve, the
prescribed spins and the creep-force settings. :class:`Memory` holds what one evaluation
hands to the next (normal approaches, F_eta / N); :class:`Contacts` receives the contact
outputs of an evaluation.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from wearsim.contact.creep_table import CreepTable
from wearsim.dynamics.tables import PackedKP, PackedTable
from wearsim.dynamics.vehicle import GRAVITY, Vehicle

# tangential model code of Inputs.method; METHOD_TABLE: from Inputs.creep_table
METHOD_FASTSIM_PARABOLIC, METHOD_FASTSIM_ELLIPTIC, METHOD_FASTRIP, METHOD_TABLE = 0, 1, 2, 3


class Parameters(NamedTuple):
    """Scalars of the vehicle and the track, SI units (N, m, kg, kg m^2, s)."""

    speed: float
    gravity: float
    wheelset_mass: float
    wheelset_roll_inertia: float
    wheelset_spin_inertia: float
    wheelset_yaw_inertia: float
    bogie_mass: float
    bogie_roll_inertia: float
    bogie_yaw_inertia: float
    bogie_height: float            # centre of gravity above the rail
    carbody_mass: float
    carbody_roll_inertia: float
    carbody_yaw_inertia: float
    carbody_height: float
    semi_wheelbase: float          # a: wheelset from bogie centre
    semi_bogie_spacing: float      # c: bogie from carbody centre
    k1x: float                     # primary suspension, per axlebox: stiffness, damping
    k1y: float
    k1z: float
    c1x: float
    c1y: float
    c1z: float
    b1: float                      # lateral semi-spacing of the primary springs
    h1: float                      # their height above the rail
    k2x: float                     # secondary suspension, per bogie side
    k2y: float
    k2z: float
    c2x: float
    c2y: float
    c2z: float
    b2: float
    h2: float
    roll_stiffness: float          # anti-roll bar, per bogie, N m/rad
    yaw_stiffness: float           # per air spring, N m/rad
    bump_clearance: float          # lateral bump stop clearance (1e9: none)
    friction: float
    shear_modulus: float
    preload1: float                # static load per axlebox spring
    preload2: float                # static load per secondary spring
    nominal_radius: float
    climb_distance: float          # running distance a wheel may climb or be unloaded
    track_stiffness: float         # lateral, under each wheelset (0: rigid track)
    track_damping: float
    track_mass: float


class Line(NamedTuple):
    """Design line nodes (piecewise-linear curvature and cant)."""

    s: np.ndarray           # node positions, m
    curvature: np.ndarray   # 1/m, + right-hand curve
    cant: np.ndarray        # cant height, m
    b0: float               # half the distance of the nominal contact points, m


class Irregularity(NamedTuple):
    """Track irregularities sampled along the line."""

    s0: float               # first sample, m
    step: float             # sample spacing, m
    lateral: np.ndarray     # alignment, m (empty: none)
    vertical: np.ndarray    # level, m (empty: none)


class Inputs(NamedTuple):
    """Everything the compiled equations of motion read."""

    par: Parameters
    line: Line
    irregularity: Irregularity
    table: PackedTable
    bump_deflection: np.ndarray   # secondary lateral bump stop curve, m
    bump_force: np.ndarray        # N
    spin_fixed: np.ndarray        # (4,) prescribed spin, rad/s (NaN: free)
    m: int                        # FASTSIM strips
    n: int                        # cells per strip
    method: int                   # METHOD_*
    kp: PackedKP                  # Kik-Piotrowski patches (empty: Hertz contact)
    creep_table: CreepTable       # normalised creep forces (METHOD_TABLE; else a placeholder)


class Memory(NamedTuple):
    """Contact state carried from one evaluation to the next."""

    creep_ratio: np.ndarray   # (4, 2, P): F_eta / N of each contact point
    approach: np.ndarray      # (4, 2): normal approach w of each wheel, m


class Contacts(NamedTuple):
    """Contact outputs of one evaluation."""

    points: np.ndarray     # (4, 2, P, O_NF): see wearsim.dynamics.wheel_rail.O_*
    yq: np.ndarray         # (4, 2, 2): Y (+ towards the track centre), Q, N
    climbing: np.ndarray   # (4, 2) bool: Y/Q above Nadal's limit on the flange
    unloaded: np.ndarray   # (4, 2) bool: wheel momentarily unloaded
    info: np.ndarray       # (2,) int64: wheelset, side of a failure


def vehicle_parameters(vehicle: Vehicle, speed: float, friction: float, shear_modulus: float,
                       climb_distance: float = 2.0,
                       track: tuple[float, float, float] = (0.0, 0.0, 1.0)) -> Parameters:
    """Parameters of the kernel; ``track`` = lateral stiffness, damping and mass of the
    track under each wheelset (stiffness 0: rigid track)."""
    c, b, w = vehicle.carbody, vehicle.bogie, vehicle.wheelset
    p1, p2 = vehicle.primary, vehicle.secondary
    values = dict(
        speed=speed, gravity=GRAVITY, wheelset_mass=w.mass,
        wheelset_roll_inertia=w.roll_inertia, wheelset_spin_inertia=w.spin_inertia,
        wheelset_yaw_inertia=w.yaw_inertia, bogie_mass=b.mass,
        bogie_roll_inertia=b.roll_inertia, bogie_yaw_inertia=b.yaw_inertia,
        bogie_height=b.cg_height, carbody_mass=c.mass, carbody_roll_inertia=c.roll_inertia,
        carbody_yaw_inertia=c.yaw_inertia, carbody_height=c.cg_height,
        semi_wheelbase=b.semi_wheelbase, semi_bogie_spacing=c.semi_bogie_spacing,
        k1x=p1.kx, k1y=p1.ky, k1z=p1.kz, c1x=p1.cx, c1y=p1.cy, c1z=p1.cz,
        b1=p1.semi_spacing, h1=p1.height,
        k2x=p2.kx, k2y=p2.ky, k2z=p2.kz, c2x=p2.cx, c2y=p2.cy, c2z=p2.cz,
        b2=p2.semi_spacing, h2=p2.height,
        roll_stiffness=p2.roll_stiffness, yaw_stiffness=p2.yaw_stiffness,
        bump_clearance=(p2.bump_stop_clearance if math.isfinite(p2.bump_stop_clearance)
                        else 1e9),
        friction=friction, shear_modulus=shear_modulus,
        # spring preloads: the static loads, so that all bodies at z = 0 are in equilibrium
        preload1=(c.mass / 2.0 + b.mass) * GRAVITY / 4.0,    # per axlebox
        preload2=c.mass * GRAVITY / 4.0,                     # per bogie side
        nominal_radius=w.nominal_radius, climb_distance=climb_distance,
        track_stiffness=track[0], track_damping=track[1], track_mass=track[2])
    # all float64, so that the compiled code sees one type
    return Parameters(**{k: float(v) for k, v in values.items()})
