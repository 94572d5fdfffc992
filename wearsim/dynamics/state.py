"""Layout of the state vector of the vehicle-track model (docs/methods.md §4) and status codes.

Each body's coordinates are those of its own **moving frame** (see
:mod:`wearsim.dynamics.model`): y right, z up, roll, yaw.

- wheelset i (0..3, 0 leading): ``5 i + (y, psi, dy/dt, dpsi/dt, Omega)``;
- bogie 1, bogie 2, carbody: ``BODY_BASE[j] + (y, z, phi, psi)``, then their rates at
  ``BODY_BASE[j] + 4 ..``;
- lateral displacement and velocity of the track under wheelset i:
  ``TRACK_BASE + 2 i`` and ``TRACK_BASE + 2 i + 1``.
"""

from __future__ import annotations

import numba as nb

WHEELSET_STATES = 5   # y, psi, dy/dt, dpsi/dt, Omega
BODY_STATES = 8       # y, z, phi, psi and their rates
NX = 4 * WHEELSET_STATES + 3 * BODY_STATES + 4 * 2
BODY_BASE = (20, 28, 36)  # bogie 1, bogie 2, carbody: y, z, phi, psi, then the rates
TRACK_BASE = 44           # lateral displacement and velocity of the track under wheelset i

# a name for each entry of the state vector, in the layout above (wheelsets from 1, leading)
STATE_NAMES = (
    *(f"wheelset {i + 1} {q}" for i in range(4) for q in ("y", "psi", "dy/dt", "dpsi/dt", "Omega")),
    *(f"{body} {q}" for body in ("bogie 1", "bogie 2", "carbody")
      for q in ("y", "z", "phi", "psi", "dy/dt", "dz/dt", "dphi/dt", "dpsi/dt")),
    *(f"track under wheelset {i + 1} {q}" for i in range(4) for q in ("y", "dy/dt")),
)

# rows of the generalised-force array Q (7, 4): wheelsets 0-3, bogies 1, 2, carbody
BOGIE_ROW = 4
CARBODY_ROW = 6

# The compiled stages that neither allocate nor return arrays are compiled with
# ``_nrt=False`` (no reference counting): otherwise every array handed to a compiled
# function costs an atomic increment and decrement, which made the split equations of
# motion markedly slower than one monolithic function.
NO_REFCOUNT = {"cache": True, "_nrt": False}

# -- status codes of the compiled kernels -------------------------------------------------
S_OK, S_TABLE, S_CONTACT, S_CLIMB, S_DIVERGE = 0, 1, 2, 3, 4
# a wheelset reached a node its non-Hertzian table left untabulated (KPTable.nodes): not a
# physics failure; the caller tabulates every node and simulates again
S_UNTABULATED = 5


@nb.njit(cache=True)
def wheelset_base(i):
    """Index of wheelset i's lateral displacement y in the state vector."""
    return WHEELSET_STATES * i


@nb.njit(cache=True)
def body_base(j):
    """Index of body j's (0, 1 bogies, 2 carbody) lateral displacement in the state vector."""
    return 4 * WHEELSET_STATES + BODY_STATES * j


@nb.njit(cache=True)
def track_base(i):
    """Index of the lateral track displacement under wheelset i in the state vector."""
    return TRACK_BASE + 2 * i
