"""Time-domain vehicle-track simulation (docs/methods.md §4): the coach on its design line.

Model
-----
Seven rigid bodies: carbody (c), bogies 1 (front) and 2 (rear), wheelsets 1..4
(wheelset 1 leading; wheelsets 1, 2 in bogie 1). Each body has its own **moving
frame**, which follows the design line at the body's own distance ``s`` (the
carbody centre is at ``s = V t``; bogie j at ``s_c +/- c``; wheelsets at
``s_bogie +/- a``), is canted by the track's cant angle and rotates with the line
(yaw rate ``V kappa``). Coordinates in that frame (SI, small angles):

- ``y`` lateral, + to the right; ``z`` vertical, + up; roll ``phi`` + when the
  right side goes down; yaw ``psi`` + when the front turns to the right;
- spin ``Omega`` of a wheelset about its axle, rad/s, with docs/methods.md §13's sign:
  rolling forwards is ``Omega = -V / r``.

Degrees of freedom: carbody and bogies ``y, z, phi, psi`` (8 states each);
wheelsets ``y, psi`` and ``Omega`` (5 states each: y, psi, dy/dt, dpsi/dt, Omega).
The wheelset's vertical displacement and roll are those of the contact geometry
table (``lift(y)``, ``roll(y)``: rigid contact of the profiles) and its vertical
and roll equations are solved quasi-statically (massless in z and roll): at every
evaluation the normal approach ``w`` of each wheel is found by Newton iteration
so that the wheelset is in vertical and roll equilibrium under the suspension,
its weight, the centrifugal load and the contact forces. Each tabulated contact
point p of a wheel then carries the elastic (Hertz) load

    N_p = C_h,p * max(0, w cos(gamma_p) - separation_p)^(3/2)

so that two-point contact shares the load between tread and flange through the
table's separations. In this equilibrium the tangential forces enter with the
ratios F_eta/N of the previous evaluation (one evaluation of lag, which vanishes
with the time step); :func:`steady_state` iterates them to convergence.

If no such equilibrium exists with both wheels loaded (the lighter wheel would need
a negative load: a momentary wheel lift, e.g. at a flange impact), that wheel is
unloaded, the other carries the whole vertical load and the roll equilibrium is
not met for that instant; ``SimulationResult.unloaded`` records it, and the run
stops with "loss of contact" if it lasts longer than ``climb_distance`` of running.
A point that the table lists at a neighbouring node only (contact points jump
between nodes where the rigid contact moves to the flange) is carried over up to
``carry`` = 0.5 mm with its gap extrapolated to first order by the rigid motion of
the wheelset, so that two-point contact shares the load smoothly.

Track: the design line (:class:`wearsim.dynamics.track.DesignLine`) with optional
irregularities (lateral alignment shifts the rails, vertical level raises them).
The track is rigid by default; optionally the track under each wheelset moves
laterally as a mass-spring-damper (``track_stiffness``, ``track_damping``,
``track_mass`` of :func:`build_model`). The wheelset's displacement relative to its
rails indexes the contact table.

Connections between bodies in different frames use the relative yaw ``d kappa``,
the versine ``kappa d^2 / 2`` and the cant difference over the distance d of the
attachment points. Inertial terms of the moving frames: centripetal
``V^2 kappa`` (lateral and, with cant, vertical), gravity components of the
canted frame, ``I_z V^2 dkappa/ds`` in yaw; gyroscopic moments of the spinning
wheelset (``I_y Omega`` times the roll rate in yaw and times the yaw rate in roll).

Contact kinematics and signs
----------------------------
Contact frame of a point with contact angle gamma on side sigma (-1 left, +1
right): xi along the rolling direction, eta in the contact plane (lateral,
pointing to the right and up the flange of the right wheel), zeta along the
normal into the rail (right-handed). Creepages are the velocity of the wheel
material point relative to the rail divided by V:

    upsilon_xi  = (V (1 - kappa y_track) - psi_dot y_p + Omega r) / V
    upsilon_eta = ((y_dot - V psi - r phi_w_dot) cos(gamma)
                   + sigma (lift' y_dot - phi_w_dot y_p) sin(gamma)) / V     (Omega r ~ -V)
    phi_spin    = (sigma Omega sin(gamma) + (psi_dot + V kappa) cos(gamma)) / V

(y_p: lateral position of the point from the wheelset centre; r: rolling radius).
For a conical wheelset at rest in yaw on tangent track these reduce to the forms of
docs/methods.md §4: upsilon_xi = -sigma lambda y / r0 (+ the curve term), upsilon_eta =
y_dot / V - psi, spin = -sigma sin(gamma) / r0 + psi_dot cos(gamma) / V (the spin
sign is that of the zeta axis into the rail). FASTSIM
(:func:`wearsim.contact.fastsim.fastsim_totals_nb`, or FaStrip's kernel with
``contact.method: fastrip``) gives the forces on the wheel in that
frame with Kalker's signs; in the moving frame the force from the rail on the wheel
is F_y = F_eta cos(gamma) - sigma N sin(gamma), F_z = N cos(gamma) + sigma F_eta
sin(gamma). Output ``Y`` is the lateral force from the rail on the wheel, + towards
the track centre (so that a flange force gives Y > 0), ``Q`` the vertical one.

Integration: Heun (explicit, 2nd order), compiled with numba; the time loop runs inside
compiled code (in chunks only when a progress display is asked for). Being explicit, the
step must resolve the creep damping, which grows as 1/V, and the flange's contact
stiffness in two-point contact: with :class:`StepControl` the steps are sized by their
local error (1.5 ms on new profiles at 150 km/h, near 0.12 ms on worn ones at 75 km/h),
otherwise they are fixed (docs/methods.md §4). The run stops with
:class:`wearsim.errors.PhysicsError` on divergence (non-finite states), wheelset
displacement beyond the contact table (flange tip region), loss of contact (a
wheel unloaded) or flange climbing (on the flange, Y/Q above Nadal's limit for the
steepest flange contact angle of that wheel's table, for longer than a
running distance of ``climb_distance``, default 2 m).

The moving frame (y right, z up) is not the geometry's track frame of
:mod:`wearsim.contact.geometry` (y right, z down), in which the contact tables are made.

Code
----
The method in named, compiled stages:
:mod:`~wearsim.dynamics.state` (state-vector layout, status codes),
:mod:`~wearsim.dynamics.parameters` (the typed inputs),
:mod:`~wearsim.dynamics.tables` (contact tables as the kernel reads them),
:mod:`~wearsim.dynamics.frames` (the moving frames along the line),
:mod:`~wearsim.dynamics.suspension` (suspension forces),
:mod:`~wearsim.dynamics.wheel_rail` (contact per wheel: table, normal loads, creepages,
creep forces), :mod:`~wearsim.dynamics.equations` (accelerations, the right-hand side) and
:mod:`~wearsim.dynamics.integrate` (the time loop). This module prepares the inputs
and runs them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from wearsim.contact.creep_table import build_creep_table, empty_creep_table
from wearsim.contact.geometry import ContactTable
from wearsim.contact.kp_tables import KPTable
from wearsim.conventions import WHEEL_IDS
from wearsim.dynamics.equations import body_positions, rhs
from wearsim.dynamics.frames import irregularity_at
from wearsim.dynamics.integrate import History, WheelTimers, adaptive_steps, heun_steps
from wearsim.dynamics.parameters import (
    METHOD_FASTRIP,
    METHOD_FASTSIM_ELLIPTIC,
    METHOD_FASTSIM_PARABOLIC,
    METHOD_TABLE,
    Contacts,
    Inputs,
    Irregularity,
    Line,
    Memory,
    vehicle_parameters,
)
from wearsim.dynamics.state import (
    BODY_BASE,
    NX,
    S_CLIMB,
    S_CONTACT,
    S_DIVERGE,
    S_OK,
    S_TABLE,
    S_UNTABULATED,
    TRACK_BASE,
)
from wearsim.dynamics.tables import (
    PackedKP,
    PackedTable,
    cone_table,
    no_kp,
    pack_kp,
    pack_table,
    pack_tables,
)
from wearsim.dynamics.track import DesignLine, Irregularities
from wearsim.dynamics.vehicle import Vehicle
from wearsim.dynamics.wheel_rail import (
    HISTORY_FIELDS,
    O_A,
    O_B,
    O_CX,
    O_CY,
    O_FX,
    O_FY,
    O_GAM,
    O_MZ,
    O_N,
    O_NF,
    O_R,
    O_SP,
    O_YR,
    O_YW,
)
from wearsim.errors import InputError, PhysicsError

__all__ = [
    "BODY_BASE", "HISTORY_FIELDS", "NX", "O_A", "O_B", "O_CX", "O_CY", "O_FX", "O_FY",
    "O_GAM", "O_MZ", "O_N", "O_NF", "O_R", "O_SP", "O_YR", "O_YW", "TRACK_BASE",
    "Irregularities", "Model", "PackedTable", "SimulationResult", "UntabulatedNode",
    "build_model", "cone_table",
    "evaluate", "initial_state", "pack_table", "pack_tables", "simulate", "steady_state",
    "vehicle_parameters",
]


@dataclass(frozen=True)
class SimulationResult:
    """Histories at the output steps (arrays; first axis = output step).

    ``points`` has shape (n_out, 4, 2, P, 13): wheelset, side (0 left, 1 right),
    contact slot, field (see ``HISTORY_FIELDS``; forces on the wheel in the contact
    frame, creepages, positions on wheel and rail (m), a, b (m), contact angle
    (rad), rolling radius (m)); inactive or unloaded points have N = 0 and NaN
    elsewhere. ``Y``, ``Q`` (n_out, 4, 2): lateral (+ towards the track centre) and
    vertical force from the rail on each wheel, N. ``wheelset_dy`` (n_out, 4): each
    wheelset's lateral displacement relative to its rails (m), the contact tables' Δy.
    ``wheelset_y``, ``wheelset_yaw``,
    ``wheelset_spin`` (n_out, 4): lateral displacement relative to the design line (m),
    yaw relative to its moving frame (rad), spin (rad/s); ``track_y`` (n_out, 4) the lateral
    displacement of the track under each wheelset (m; the wheelset's position relative
    to its rails is wheelset_y - track_y - the lateral irregularity). ``bodies`` (n_out, 3, 4):
    bogie 1, bogie 2, carbody: y, z, roll, yaw; ``state`` the full state vector;
    ``unloaded`` (n_out, 4, 2) marks output intervals in which a wheel was momentarily
    unloaded (the wheelset's roll equilibrium could not be met with both wheels in
    contact, see the module docstring). ``time_steps``: the integration steps taken,
    accepted and rejected (fixed steps: all accepted).
    """

    time: np.ndarray
    distance: np.ndarray
    points: np.ndarray
    Y: np.ndarray
    Q: np.ndarray
    wheelset_dy: np.ndarray
    wheelset_y: np.ndarray
    wheelset_yaw: np.ndarray
    wheelset_spin: np.ndarray
    bodies: np.ndarray
    track_y: np.ndarray
    state: np.ndarray
    unloaded: np.ndarray
    speed: float
    time_step: float
    total_mass: float
    time_steps: tuple[int, int] = (0, 0)

    @property
    def wheel_ids(self) -> tuple[str, ...]:
        return WHEEL_IDS

    def wheel(self, wheel_id: str) -> tuple[int, int]:
        """(wheelset index 0..3, side 0/1) of a wheel id such as ``121l``."""
        i = WHEEL_IDS.index(wheel_id)
        return i // 2, i % 2



@dataclass(frozen=True)
class Model:
    """Everything the kernel needs, prepared once: the compiled code's ``inputs``, the
    vehicle's total mass and the rolling radii ``r_start`` (2,) of the primary points at
    dy = 0."""

    inputs: Inputs
    total_mass: float
    r_start: np.ndarray

    @property
    def speed(self) -> float:
        return self.inputs.par.speed

    @property
    def table(self) -> PackedTable:
        return self.inputs.table

    @property
    def spin_fixed(self) -> np.ndarray:
        return self.inputs.spin_fixed


class PackedContact(NamedTuple):
    """The contact of wheelsets 1..4 as the kernel reads it (:func:`pack_contact`): the
    packed geometry tables and Kik-Piotrowski patches (empty: Hertz). Made once, it serves
    every model on the same tables (the track sections of a wear step that share them)."""

    table: PackedTable
    kp: PackedKP


def pack_contact(table: ContactTable | Sequence[ContactTable], youngs_modulus: float,
                 poisson_ratio: float, kp: KPTable | Sequence[KPTable] | None = None,
                 packs: dict | None = None) -> PackedContact:
    """Pack contact tables (one, or four: wheelsets 1..4) and their Kik-Piotrowski patches
    (None: Hertz contact) for :func:`build_model`; Young's modulus [Pa] and Poisson's ratio
    give the Hertz constants and Kalker's coefficients at every table node; ``packs`` as
    :func:`wearsim.dynamics.tables.pack_tables`."""
    packed = pack_tables(table, youngs_modulus, poisson_ratio, packs=packs)
    return PackedContact(table=packed, kp=no_kp() if kp is None
                         else _packed_kp(kp, packed, poisson_ratio))


def build_model(vehicle: Vehicle, table: ContactTable | Sequence[ContactTable],
                line: DesignLine, speed: float, *,
                friction: float = 0.5, youngs_modulus: float = 210e9,
                poisson_ratio: float = 0.28, m: int = 16, n: int = 16,
                bound: str | None = None, method: str = "fastsim",
                irregularities: Irregularities | None = None,
                spin: dict[int, float] | None = None, climb_distance: float = 2.0,
                track_stiffness: float = 0.0, track_damping: float = 1e5,
                track_mass: float = 200.0, creep_forces: str = "direct",
                kp: KPTable | Sequence[KPTable] | None = None,
                packed: PackedContact | None = None) -> Model:
    """Assemble the kernel inputs.

    ``table``: the contact geometry table of all wheelsets, or four tables (wheelsets
    1..4, e.g. of differently worn wheels) on the same Δy grid. ``spin`` maps wheelset
    index 0..3 to a prescribed spin velocity Omega (rad/s, docs/methods.md §13's sign: rolling
    forwards is negative). ``track_*``: lateral stiffness
    (N/m), damping (N s/m) and participating mass (kg) of the track under each
    wheelset; the default 0 stiffness is rigid (ideal) track, as docs/methods.md §2's cases.
    A flexible track (some tens of MN/m per wheelset) softens flange impacts but adds
    a stiff contact-track mode that needs time steps <= 0.5 ms with Heun.
    ``creep_forces``: "direct" (FASTSIM or FaStrip on m x n cells at every point) or
    "table" (the same method's normalised totals from
    :func:`wearsim.contact.creep_table.build_creep_table`).
    ``kp``: the Kik-Piotrowski patches of ``table`` (one, or four as the tables), for
    non-Hertzian normal contact (docs/methods.md §19); None: Hertz. ``packed``: ``table``
    and ``kp`` already packed with this material (:func:`pack_contact`), else packed here.
    """
    if not speed > 0:
        raise InputError(f"got {speed}", field="simulation.speed", expected="> 0")
    if method not in ("fastsim", "fastrip"):
        raise InputError(f"got {method!r}", field="contact.method", expected="fastsim or fastrip")
    if bound is None:
        bound = "parabolic" if method == "fastsim" else "elliptic"
    if bound not in ("parabolic", "elliptic") or (method == "fastrip" and bound != "elliptic"):
        raise InputError(f"got {bound!r}", field="contact.bound",
                         expected="parabolic or elliptic (elliptic only with fastrip)")
    if m < 1 or n < 1:
        raise InputError("m, n must be >= 1", field="contact.m")
    if creep_forces not in ("direct", "table"):
        raise InputError(f"got {creep_forces!r}", field="contact.creep_forces",
                         expected="direct or table")
    G = youngs_modulus / (2.0 * (1.0 + poisson_ratio))
    if track_stiffness < 0 or (track_stiffness > 0 and not (track_damping >= 0
                                                             and track_mass > 0)):
        raise InputError("need stiffness >= 0, damping >= 0, mass > 0", field="track_stiffness")
    par = vehicle_parameters(vehicle, speed, friction, G, climb_distance,
                             (track_stiffness, track_damping, track_mass))
    if packed is None:
        packed = pack_contact(table, youngs_modulus, poisson_ratio, kp)
    if not isinstance(table, ContactTable):
        table = tuple(table)[0]
    spin_fixed = np.full(4, np.nan)
    for i, omega in (spin or {}).items():
        if i not in range(4):
            raise InputError(f"wheelset {i + 1}", field="simulation.spin.wheelset",
                             expected="1..4")
        spin_fixed[i] = omega
    k0 = int(np.argmin(np.abs(table.dy)))
    # rolling radius of the point with the smallest gap on each side
    r_start = np.array([table.rolling_radius[s, int(np.nanargmin(
        np.where(table.active[s, :, k0], table.separation[s, :, k0], np.inf))), k0]
        for s in (0, 1)])
    sec = vehicle.secondary
    nodes, irregularity = design_line(line, irregularities)
    inputs = Inputs(par=par, line=nodes, irregularity=irregularity, table=packed.table,
                    bump_deflection=np.asarray(sec.bump_stop_deflection, float),
                    bump_force=np.asarray(sec.bump_stop_force, float), spin_fixed=spin_fixed,
                    m=int(m), n=int(n), method=(
                        METHOD_TABLE if creep_forces == "table" else
                        METHOD_FASTRIP if method == "fastrip" else
                        METHOD_FASTSIM_PARABOLIC if bound == "parabolic" else
                        METHOD_FASTSIM_ELLIPTIC), kp=packed.kp,
                    creep_table=(build_creep_table(int(m), int(n), method, bound)
                                 if creep_forces == "table" else empty_creep_table()))
    return Model(inputs=inputs, total_mass=vehicle.total_mass, r_start=r_start)


def _packed_kp(kp: KPTable | Sequence[KPTable], packed: PackedTable,
               poisson_ratio: float) -> PackedKP:
    """The Kik-Piotrowski tables packed on the geometry tables' slots and Δy grid."""
    tables = (kp,) if isinstance(kp, KPTable) else tuple(kp)
    K = packed.lift.shape[1]
    for t in tables:
        if (t.dy.size != K or abs(t.dy[0] - packed.dy0) > 1e-12
                or abs(t.dy[1] - t.dy[0] - packed.ddy) > 1e-12):
            raise InputError("the Kik-Piotrowski tables are not on the geometry tables' Δy grid",
                             field="kp", expected="the tables made from the contact tables")
    return pack_kp(kp, poisson_ratio, packed.fields.shape[2])


def rail_relative_displacement(model: Model, time: np.ndarray, state: np.ndarray
                               ) -> np.ndarray:
    """Each wheelset's lateral displacement relative to its rails (n, 4) [m] at the times
    and states given: its y minus the track's minus the lateral irregularity under it."""
    par, irr = model.inputs.par, model.inputs.irregularity
    out = np.empty((time.size, 4))
    for j, t in enumerate(time):
        s_w = body_positions(float(t), par)[2]
        for i in range(4):
            yl = irregularity_at(s_w[i], irr.s0, irr.step, irr.lateral)[0]
            out[j, i] = state[j, 5 * i] - state[j, TRACK_BASE + 2 * i] - yl
    return out


def design_line(line: DesignLine, irregularities: Irregularities | None = None
                ) -> tuple[Line, Irregularity]:
    """The design line's nodes and the irregularities as the kernel reads them."""
    sn, kn, hn = line.nodes()
    if irregularities is None:
        irr = (0.0, 1.0, np.zeros(0), np.zeros(0))
    else:
        irr = (float(irregularities.s[0]), irregularities.step,
               np.ascontiguousarray(irregularities.lateral, float),
               np.ascontiguousarray(irregularities.vertical, float))
    return (Line(s=sn.astype(float), curvature=kn.astype(float), cant=hn.astype(float),
                 b0=line.b0), Irregularity(*irr))


def initial_state(model: Model) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centred vehicle at rest relative to the track, rolling at -V / r; contact memories."""
    x = np.zeros(NX)
    V = model.speed
    r = float(np.mean(model.r_start))
    for i in range(4):
        x[5 * i + 4] = model.spin_fixed[i] if np.isfinite(model.spin_fixed[i]) else -V / r
    P = model.table.fields.shape[2]
    mem_u = np.zeros((4, 2, P))
    mem_w = np.zeros((4, 2))
    return x, mem_u, mem_w


def new_contacts(P: int, info: np.ndarray | None = None) -> Contacts:
    """Zeroed contact outputs for P slots per wheel."""
    return Contacts(points=np.zeros((4, 2, P, O_NF)), yq=np.zeros((4, 2, 2)),
                    climbing=np.zeros((4, 2), dtype=np.bool_),
                    unloaded=np.zeros((4, 2), dtype=np.bool_),
                    info=np.zeros(2, dtype=np.int64) if info is None else info)


class UntabulatedNode(Exception):
    """A wheelset reached a displacement node that its non-Hertzian table left out
    (:attr:`wearsim.contact.kp_tables.KPTable.nodes`): not a physics failure; the caller
    tabulates every node and simulates again."""

    def __init__(self, time: float, wheelset: int):
        super().__init__(time, wheelset)  # the arguments, so that it pickles (section pool)
        self.time, self.wheelset = time, wheelset

    def __str__(self) -> str:
        return f"wheelset {self.wheelset + 1} at an untabulated node, t = {self.time:.4f} s"


def _raise(status: int, info: np.ndarray, time: float, model: Model) -> None:
    if status == S_UNTABULATED:
        raise UntabulatedNode(time, int(info[0]))
    position = model.speed * time
    wheel = WHEEL_IDS[2 * int(info[0]) + int(info[1])] if info[0] >= 0 else None
    messages = {
        S_TABLE: "wheelset displacement beyond the contact table (flange tip region: "
                 "derailment or a table that is too narrow)",
        S_CONTACT: "loss of wheel-rail contact (a wheel is unloaded)",
        S_CLIMB: "flange climbing: Y/Q above Nadal's limit",
        S_DIVERGE: "the simulation diverged (non-finite state; time step too large?)",
    }
    raise PhysicsError(messages[status], time=time, position=position, wheel=wheel)


def evaluate(model: Model, t: float, x: np.ndarray, mem_u: np.ndarray, mem_w: np.ndarray,
             npass: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One evaluation of the equations of motion: (dx/dt, points, YQ). Updates the memories."""
    dxdt = np.zeros(NX)
    out = new_contacts(model.table.fields.shape[2])
    st = rhs(float(t), np.ascontiguousarray(x, float), dxdt, model.inputs,
             Memory(creep_ratio=mem_u, approach=mem_w), out, npass)
    if st != S_OK:
        _raise(st, out.info, t, model)
    return dxdt, out.points, out.yq


def simulate(model: Model, duration: float, time_step: float = 5e-4,
             output_step: float = 0.01, x0: np.ndarray | None = None,
             progress: Callable[[float], None] | None = None,
             control: StepControl | None = None, passes: int = 1) -> SimulationResult:
    """Run Heun's integration over ``duration`` seconds (carbody from s = 0): with fixed
    steps of ``time_step`` seconds, or with ``control`` steps of controlled local error
    (:class:`StepControl`; ``time_step`` is then the first step).

    ``progress`` (optional) is called with the simulated time after each of about 50
    chunks of the run (for a progress bar); the result does not depend on it. ``passes``:
    passes of the wheelsets' contact equilibrium per evaluation (1: one, from the contact
    memories of the evaluation before; more settle it further, at as many times the cost).
    """
    if not (time_step > 0 and output_step > 0 and duration > 0):
        raise InputError("time step, output step and duration must be > 0",
                         field="simulation.time_step")
    if passes < 1:
        raise ValueError(f"passes of the contact equilibrium: got {passes}, expected >= 1")
    n_every = int(round(output_step / time_step))
    if n_every < 1 or abs(n_every * time_step - output_step) > 1e-9 * output_step:
        raise InputError(f"{output_step:g} s is not a whole number of time steps",
                         field="simulation.output_step", expected="a multiple of time_step")
    n_steps = int(round(duration / time_step))
    n_out = n_steps // n_every + 1
    x, mem_u, mem_w = initial_state(model)
    if x0 is not None:
        x = np.array(x0, float)
    # settle the contact memories (approaches, F_eta/N) on the initial state
    evaluate(model, 0.0, x, mem_u, mem_w, npass=4)
    P = model.table.fields.shape[2]
    hist = History(time=np.zeros(n_out), state=np.zeros((n_out, NX)),
                   points=np.zeros((n_out, 4, 2, P, O_NF)), yq=np.zeros((n_out, 4, 2, 2)),
                   unloaded=np.zeros((n_out, 4, 2), dtype=np.bool_))
    timers = WheelTimers(climbing=np.zeros((4, 2)), unloaded=np.zeros((4, 2)))
    mem = Memory(creep_ratio=mem_u, approach=mem_w)
    info = np.zeros(2, dtype=np.int64)
    if control is not None:
        steps = _simulate_adaptive(model, n_out - 1, output_step, time_step, control, x, mem,
                                   timers, hist, info, progress, passes)
        return _result(model, hist, time_step, steps)
    chunk = n_steps if progress is None else max(n_every, (n_steps // 50) // n_every * n_every)
    step, j = 0, 0
    while True:
        todo = min(chunk, n_steps - step)
        final = step + todo == n_steps
        st, g, j = heun_steps(x, step, todo, final, float(time_step), n_every, model.inputs,
                              mem, timers, hist, j, info, passes)
        if st != S_OK:
            _raise(st, info, g * time_step, model)
        step += todo
        if progress is not None:
            progress(step * time_step)
        if final:
            break
    return _result(model, hist, time_step, (n_steps, 0))


@dataclass(frozen=True)
class StepControl:
    """Heun's steps sized by their local error (``simulation.integrator: adaptive``).

    A step's error is estimated against the embedded Euler step and must stay below
    ``displacement`` [m] in every displacement and angle of the state (rad taken as m),
    ``displacement / 0.01 s`` in every velocity [m/s, rad/s] and that over the nominal
    rolling radius in the wheelsets' spins [rad/s]; steps are at most ``max_step`` [s]
    (:func:`wearsim.dynamics.integrate.adaptive_steps`).
    """

    displacement: float = 3e-6
    max_step: float = 2e-3


def _tolerances(model: Model, control: StepControl) -> np.ndarray:
    """The absolute error allowed per step in each state (NX,)."""
    d = control.displacement
    v = d / 0.01
    atol = np.full(NX, d)
    for i in range(4):
        atol[5 * i + 2:5 * i + 4] = v
        atol[5 * i + 4] = v / model.inputs.par.nominal_radius
    for base in BODY_BASE:
        atol[base + 4:base + 8] = v
    atol[TRACK_BASE + 1::2] = v
    return atol


def _simulate_adaptive(model, n_intervals, output_step, first_step, control, x, mem, timers,
                       hist, info, progress, passes) -> tuple[int, int]:
    """The controlled-step integration of :func:`simulate`, in about 50 chunks of output
    intervals when ``progress`` is asked for (the steps run across the chunks unchanged);
    returns the steps accepted and rejected."""
    if not (control.displacement > 0.0 and control.max_step > 0.0):
        raise InputError("need a tolerance > 0 and a largest step > 0",
                         field="simulation.tolerance")
    atol = _tolerances(model, control)
    ctl = np.array([min(first_step, control.max_step), control.max_step, 0.0, 0.0, 1.0])
    chunk = n_intervals if progress is None else max(1, n_intervals // 50)
    j = 0
    while True:
        j1 = min(n_intervals, j + chunk)
        st, t, _ = adaptive_steps(x, j, j1, j1 == n_intervals, float(output_step),
                                  model.inputs, mem, timers, hist, info, passes, atol, ctl)
        if st != S_OK:
            _raise(st, info, t, model)
        j = j1
        if progress is not None:
            progress(j * output_step)
        if j == n_intervals:
            return int(ctl[2]), int(ctl[3])


def _result(model: Model, hist: History, time_step: float, steps: tuple[int, int]
            ) -> SimulationResult:
    """The simulation result of the outputs ``hist`` and the ``steps`` taken (accepted,
    rejected)."""
    n_out = hist.time.size
    V = model.speed
    out_t, out_x = hist.time, hist.state
    ws = out_x[:, :20].reshape(n_out, 4, 5)
    bodies = np.stack([out_x[:, b:b + 4] for b in BODY_BASE], axis=1)
    return SimulationResult(time=out_t, distance=V * out_t, points=hist.points,
                            Y=hist.yq[..., 0], Q=hist.yq[..., 1],
                            wheelset_dy=rail_relative_displacement(model, out_t, out_x),
                            wheelset_y=ws[..., 0],
                            wheelset_yaw=ws[..., 1], wheelset_spin=ws[..., 4], bodies=bodies,
                            track_y=out_x[:, TRACK_BASE::2], state=out_x,
                            unloaded=hist.unloaded, speed=V, time_step=time_step,
                            total_mass=model.total_mass, time_steps=steps)


def steady_state(model: Model, t: float, x_guess: np.ndarray | None = None, npass: int = 6,
                 tol: float = 1e-9):
    """Quasi-static equilibrium of the whole vehicle at time t (position V t), all rates zero
    except the spins: solves the equations of motion with every acceleration set to zero
    directly (scipy.optimize.root), independent of the time integration.

    Returns (x, dx/dt, points, YQ). Meant for a circular curve or tangent track.
    """
    from scipy.optimize import root

    x, mem_u, mem_w = initial_state(model)
    if x_guess is not None:
        x = np.array(x_guess, float)
    pos_idx = [5 * i + q for i in range(4) for q in (0, 1)]
    pos_idx += [5 * i + 4 for i in range(4) if not np.isfinite(model.spin_fixed[i])]
    for b in BODY_BASE:
        pos_idx += [b, b + 1, b + 2, b + 3]
    if model.inputs.par.track_stiffness > 0:
        pos_idx += [TRACK_BASE + 2 * i for i in range(4)]
    acc_idx = [5 * i + q for i in range(4) for q in (2, 3)]
    acc_idx += [5 * i + 4 for i in range(4) if not np.isfinite(model.spin_fixed[i])]
    for b in BODY_BASE:
        acc_idx += [b + 4, b + 5, b + 6, b + 7]
    if model.inputs.par.track_stiffness > 0:
        acc_idx += [TRACK_BASE + 2 * i + 1 for i in range(4)]
    pos_idx = np.array(pos_idx)
    acc_idx = np.array(acc_idx)
    # scale the unknowns: mm and mrad, spins in rad/s
    scale = np.where(np.isin(pos_idx, [5 * i + 4 for i in range(4)]), 1.0, 1e-3)

    def full(u):
        xx = x.copy()
        xx[pos_idx] = x[pos_idx] + u * scale
        for i in range(4):  # rates zero
            xx[5 * i + 2] = xx[5 * i + 3] = 0.0
        for b in BODY_BASE:
            xx[b + 4:b + 8] = 0.0
        xx[TRACK_BASE + 1::2] = 0.0
        return xx

    def resid(u):
        dxdt, _, _ = evaluate(model, t, full(u), mem_u, mem_w, npass)
        return dxdt[acc_idx]

    # finite-difference steps of 0.1 um (the contact solution is exact to ~1e-7 N/N)
    sol = root(resid, np.zeros(pos_idx.size), method="hybr", tol=tol,
               options={"eps": 1e-8})
    xs = full(sol.x)
    dxdt, pts, yq = evaluate(model, t, xs, mem_u, mem_w, npass)
    if not sol.success and np.max(np.abs(dxdt[acc_idx])) > 1e-3:
        raise PhysicsError(f"no steady state found ({sol.message})", time=t,
                           position=model.speed * t)
    return xs, dxdt, pts, yq
