"""Progress of long work: live bars in a terminal, plain lines otherwise, nothing when quiet.

:class:`RunProgress` follows a wear run: one bar for the run (steps, km done, the km still
to go where the run's total distance is known, an estimate of the time left) and one for
the simulation under way. When the stream is not a terminal (a log file, a pipe, CI) it
writes one plain line per completed step instead. Internal: the command line and
:func:`wearsim.run` use it.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Sequence
from typing import TextIO

from wearsim.case.schema import Case


def target_distance(case: Case) -> float | None:
    """Distance [m] the whole run stands for, where it is known before running.

    ``run.steps`` times the distance of one step: ``run.step_distance`` for
    ``run.step_length: distance``, the simulated (or network) length for ``simulated``;
    ``None`` for ``max_depth`` and ``robust``, whose step distance follows from the
    wear; with ``run.until.distance`` at most that.
    """
    r = case.run
    until = r.until.distance
    if until is not None:
        planned = _planned_distance(case)
        return until if planned is None else min(until, planned)
    return _planned_distance(case)


def _planned_distance(case: Case) -> float | None:
    r = case.run
    if r.step_length == "distance":
        return r.steps * r.step_distance
    if r.step_length == "simulated":
        if len(case.track) == 1:
            return r.steps * case.track[0].length
        return r.steps * sum(t.network_length for t in case.track)
    return None


def step_line(case: Case, step, seconds: float) -> str:
    """One line on a completed wear step: distance, worn volumes, deepest wear, outer measures."""
    m = step.metrics["outer"]
    deepest = max(float(step.depth[g].max()) for g in ("outer", "inner"))
    return (f"step {step.index}/{case.run.steps} ({case.wear.model}): "
            f"{step.distance / 1e3:.3f} km ({step.limited_by}), worn volume per wheel outer "
            f"{step.volume['outer'] * 1e9:.1f} mm³, inner {step.volume['inner'] * 1e9:.1f} "
            f"mm³, deepest {deepest * 1e3:.4f} mm; outer Sh {m.sh * 1e3:.2f} "
            f"Sd {m.sd * 1e3:.2f} qR {m.qr * 1e3:.2f} mm; outer wear by region "
            f"{region_shares(step.region_volume['outer'], case.wear.law)}"
            f"{_unsettled_text(step)} [{seconds:.1f} s]")


def _unsettled_text(step) -> str:
    """'; contact unsettled at 2 of 9616 table positions and 3 of 4012 wear patches' when
    any did not settle (either part alone when the other had none)."""
    parts = [f"{count} of {total} {what}" for count, total, what in (
        (getattr(step, "contact_unsettled", 0), getattr(step, "contact_positions", 0),
         "table positions"),
        (getattr(step, "wear_unsettled", 0), getattr(step, "wear_patches", 0),
         "wear patches")) if count]
    if not parts:
        return ""
    return f"; contact unsettled at {' and '.join(parts)} (their last iterate kept)"


def region_shares(region_volume, law: str = "archard") -> str:
    """'k1 12 % k2 3 % ...': each wear-map region's (or USFD band's) share of a volume."""
    from wearsim.wear.energy import USFD_BANDS
    from wearsim.wear.laws import WEAR_REGIONS

    names = WEAR_REGIONS if law == "archard" else (*USFD_BANDS, "unused")
    total = float(sum(region_volume))
    if total <= 0.0:
        return "none"
    return " ".join(f"{k} {100 * float(v) / total:.0f} %"
                    for k, v in zip(names, region_volume, strict=True) if k != "unused")


def eta_seconds(elapsed: float, done: int, total: int, run: float = 0.0,
                to_run: float | None = None) -> float | None:
    """Time left [s] at the mean rate so far.

    ``elapsed / done * (total - done)`` by steps; where the distance still to run
    ``to_run`` [m] is known, the sooner of that and ``elapsed / run * to_run`` by the
    distance ``run`` [m] covered in ``elapsed`` (a run to a distance with wear steps of
    varying length stops long before its most steps).
    """
    if done <= 0:
        return None
    left = elapsed / done * (total - done)
    if to_run is not None and run > 0.0:
        left = min(left, elapsed / run * to_run)
    return left


def _clock(seconds: float | None) -> str:
    if seconds is None:
        return "?"
    m, s = divmod(int(round(seconds)), 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class RunProgress:
    """Progress display of a wear run (a context manager).

    Parameters
    ----------
    case : Case
        The case being run (steps, step distance).
    first : int
        Index of the first step to run (> 1 when a run is resumed).
    done_distance : float
        Distance [m] of the steps already in the file when a run is resumed.
    done_steps : sequence of float, optional
        Their distances [m], in order (the last ones, at least): a step the resumed run
        retakes from among them replaces them in the distance shown.
    quiet : bool
        No output at all.
    stream : text stream, optional
        Where to write (default ``sys.stderr``); bars only when it is a terminal.
    """

    def __init__(self, case: Case, *, first: int = 1, done_distance: float = 0.0,
                 done_steps: Sequence[float] = (), quiet: bool = False,
                 stream: TextIO | None = None):
        self.case = case
        self.first = first
        self.quiet = quiet
        self.stream = stream if stream is not None else sys.stderr
        self.live = not quiet and self.stream.isatty()
        self.target = target_distance(case)
        self.distance = float(done_distance)  # m run so far, steps of the file included
        self._first_distance = float(done_distance)
        self.done = 0
        # m, of the file's last steps (from index _start_index) and this invocation's
        self._distances: list[float] = [float(d) for d in done_steps]
        self._start_index = first - len(self._distances)
        self._before = float(done_distance) - math.fsum(self._distances)  # steps before them
        self._bar = None
        self._start = time.perf_counter()
        self._steps_time = 0.0  # s from the start to the end of the last completed step

    @property
    def todo(self) -> int:
        """Steps this invocation runs (from ``first``, after a resume the remaining ones)."""
        return max(self.case.run.steps - self.first + 1, 0)

    def __enter__(self) -> RunProgress:
        self._start = time.perf_counter()
        if self.live:
            self._open_bars()
        return self

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.stop()
            self._bar = None

    def _open_bars(self) -> None:
        from rich.console import Console
        from rich.progress import BarColumn, Progress, TextColumn

        console = Console(file=self.stream)
        self._bar = Progress(TextColumn("{task.description}"), BarColumn(),
                             TextColumn("{task.fields[note]}"), console=console,
                             transient=True)
        self._bar.start()
        self._run_task = self._bar.add_task(f"run {self.case.name}", total=self.todo,
                                            note=self._run_note())
        self._sim_task = self._bar.add_task("simulation", total=1.0, note="", visible=False)
        self._sim_start, self._sim_t0, self._sim_t = time.perf_counter(), 0.0, 0.0

    def _left(self) -> float | None:
        """Time left [s] by steps and, where the run's distance is known, by distance."""
        to_run = None if self.target is None else max(self.target - self.distance, 0.0)
        return eta_seconds(self._steps_time, self.done, self.todo,
                           max(self.distance - self._first_distance, 0.0), to_run)

    def _distance_note(self) -> str:
        note = f"{self.distance / 1e3:.2f} km"
        if self.target is not None:
            left = max(self.target - self.distance, 0.0)
            note += f", {left / 1e3:.2f} km to go"
        return note

    def _run_note(self) -> str:
        left = self._left()
        if left is not None:  # minus the time already spent on the step under way
            left = max(left - (time.perf_counter() - self._start - self._steps_time), 0.0)
        return (f"{self.done}/{self.todo} steps, {self._distance_note()}, "
                f"{_clock(left)} left")

    def simulation(self, section: int, t: float, duration: float) -> None:
        """Callback of a simulation: ``t`` of ``duration`` simulated seconds."""
        if self._bar is None:
            return
        now = time.perf_counter()
        if t < self._sim_t or not self._bar.tasks[self._sim_task].visible:
            self._sim_start, self._sim_t0 = now, t  # a new simulation: its rate from here
        self._sim_t = t
        rate = (t - self._sim_t0) / (now - self._sim_start) if now > self._sim_start else 0.0
        left = (duration - t) / rate if rate > 0.0 else None
        label = "simulation" if len(self.case.track) == 1 else f"simulation, section {section}"
        self._bar.update(self._sim_task, description=label, completed=t, total=duration,
                         note=f"{t:.2f}/{duration:.2f} s simulated, {_clock(left)} left",
                         visible=True)
        self._bar.update(self._run_task, note=self._run_note())

    def step(self, step, seconds: float, line: str = "") -> None:
        """A completed step (its distance) and its summary ``line``; a retaken step replaces
        the steps from its index on."""
        del self._distances[max(step.index - self._start_index, 0):]
        self._distances.append(step.distance)
        self.done = max(self._start_index + len(self._distances) - self.first, 0)
        self.distance = self._before + math.fsum(self._distances)
        self._steps_time = time.perf_counter() - self._start
        if self.quiet:
            return
        if self._bar is not None:
            self._bar.update(self._run_task, completed=self.done, note=self._run_note())
            self._bar.update(self._sim_task, visible=False)
            if line:
                self._bar.console.print(line, markup=False, highlight=False)
            return
        left = self._left()
        text = f"{line}; " if line else ""
        note = self._distance_note().replace(" km,", " km done,", 1)
        note += "" if self.target is not None else " done"
        self.stream.write(f"{text}{note}, about {_clock(left)} left\n")
        self.stream.flush()
