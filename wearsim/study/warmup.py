"""The first run on a new installation: the dynamics kernels compiled in parallel.

numba compiles the kernels on their first call and keeps them in its cache
(``cache=True``: beside the installed sources), so only the first run of an
installation pays for the compilation. The time integration is by far the
largest part of it and does not depend on the contact geometry kernels, so on
that first run :func:`compile_in_background` compiles it in a separate process
(a two-step simulation, which compiles the equations of motion once, as called
from Python and as the integration calls them), on a synthetic contact table of
the case's grid (only the types of the arguments matter), while the run builds
its contact tables; the run waits for it (:func:`wait_for_kernels`) before its
first simulation, which then loads the kernels from the cache. A later run finds
the cache and starts no process. The run never depends on it: a kernel it did not
compile is compiled by the run.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import sys
from pathlib import Path

import numpy as np

from wearsim.case.schema import Case

# the compiling process while it runs: (process, event set when it ends, pid of its parent)
_pending: list = []
_WAIT_ELSEWHERE = 600.0  # s: longest wait of a process that did not start the compilation


def kernels_cached(case: Case | None = None) -> bool:
    """Whether numba's cache holds the time integration kernel of the case's
    ``simulation.integrator`` (its index file exists)."""
    from wearsim.dynamics.integrate import adaptive_steps, heun_steps

    heun = case is not None and case.simulation.integrator == "heun"
    cache = getattr(heun_steps if heun else adaptive_steps, "_cache", None)
    locator = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
    return locator is None or Path(locator).exists()


def compile_in_background(case: Case) -> bool:
    """Start compiling the dynamics kernels for ``case`` in a separate process.

    Returns True when the process was started (the kernels were not cached), False
    when there is nothing to do (cached, or no way to fork on this platform).
    """
    if _pending or kernels_cached(case) or not sys.platform.startswith("linux"):
        return False
    context = multiprocessing.get_context("fork")
    done = context.Event()
    process = context.Process(target=_child, args=(_compile_dynamics, case, done),
                              daemon=True)
    process.start()
    _pending.append((process, done, os.getpid()))
    return True


def wait_for_kernels() -> None:
    """Wait for a compilation started by :func:`compile_in_background` (no-op otherwise).

    The process that started it joins it; a process forked from that one afterwards (a
    worker of ``run.workers``, which inherits the list) cannot join another's child and
    waits for its end event instead (at most :data:`_WAIT_ELSEWHERE`, then it compiles what
    it still needs itself)."""
    while _pending:
        process, done, parent = _pending.pop()
        if os.getpid() == parent:
            process.join()
        else:
            done.wait(_WAIT_ELSEWHERE)


def _child(target, case: Case, done) -> None:
    """Run one compilation; whatever happens, the run itself compiles what is still missing."""
    try:
        target(case)
    except Exception:  # noqa: BLE001 - only a head start: the run does not depend on it
        pass
    finally:
        done.set()
        os._exit(0)  # no atexit handlers of the parent in this copy of it


def _model(case: Case):
    from wearsim.case.translate import model_from_case

    model, _, _ = model_from_case(case, 0, tables=(synthetic_table(case),) * 4)
    return model


def _compile_dynamics(case: Case) -> None:
    """The equations of motion and the time integration, by a two-step simulation (the
    equations are compiled once: the integration passes ``npass`` as a run-time integer,
    as the calls from Python do)."""
    from wearsim.case.translate import step_control
    from wearsim.dynamics import model as dynamics

    model = _model(case)
    dt = case.simulation.time_step
    dynamics.simulate(model, 2 * dt, dt, dt, control=step_control(case))


def synthetic_table(case: Case):
    """A contact table of the case's Δy grid with the array types of a real one.

    Each wheel has one contact point of a 1:40 cone on a 300 mm crown radius, the
    other slots inactive; the numbers are plausible but are only used to compile.
    """
    from wearsim.case.translate import wheelset_on_track
    from wearsim.contact.geometry import ContactTable, displacement_grid

    g = case.geometry
    setup = wheelset_on_track(case, 0)
    dy = displacement_grid(g.dy_max, g.dy_step)
    K, P = dy.size, case.contact.max_points
    r0, b0, slope = setup.nominal_radius, setup.running_circle_half_distance, 1.0 / 40.0
    side = np.array([-1.0, 1.0])[:, None, None]

    def field(values: np.ndarray) -> np.ndarray:
        out = np.full((2, P, K), np.nan)
        out[:, 0, :] = np.broadcast_to(values, (2, 1, K))[:, 0, :]
        return out

    shift = side * dy[None, None, :]  # towards the flange on the side the wheelset moves to
    zero = np.zeros((2, 1, K))
    return ContactTable(
        dy=dy, roll=np.zeros(K), lift=np.zeros(K), z_axle=np.zeros(K),
        delta_r=2.0 * slope * dy, active=np.isfinite(field(zero)),
        primary=np.zeros((2, K), dtype=np.intp), y_wheel=field(shift), y_rail=field(zero),
        y_track=field(side * (b0 - shift)), z_track=field(zero),
        rolling_radius=field(r0 + slope * shift), contact_angle=field(zero + math.atan(slope)),
        separation=field(zero), vertical_gap=field(zero), curvature_wheel=field(zero),
        curvature_rail=field(zero + 1.0 / 0.3), setup=setup)
