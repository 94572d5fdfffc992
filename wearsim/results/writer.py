"""The completed steps of a run, written to its file in batches (docs/methods.md §12).

A run file is never changed in place: each write copies it, adds the steps to the copy
and moves the copy over it (:func:`wearsim.results.runfile.append_steps`), so that a run
killed at any moment leaves a readable file. The copy costs time in proportion to the
file, and a long run's file grows with its steps: the Jendel network's file of 1523 steps
(556 MB) took 1.5 s to copy, a third of the 4.4 s its steps took, and written after every
step the copies of a run cost in proportion to the square of its steps (docs/methods.md
§12, benchmarks/run_file.py). The writer holds the
steps until the time since its last write reaches ``WRITE_SPACING`` times what that write
took (so that writing costs at most about 1 / (1 + ``WRITE_SPACING``) of the run), or
until it holds ``MAX_PENDING`` steps (which bounds the memory and the steps a run killed
outright loses; where it comes first, one copy per ``MAX_PENDING`` steps), and writes them
in one copy. A small file is written after every step. Only when the file is written
depends on the machine's speed; what is written does not.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from wearsim.results.runfile import append_steps, create_run_file

WRITE_SPACING = 20.0  # the time between writes over the last write's time
MAX_PENDING = 8       # steps held at most (each holds its simulations in memory)


def write_due(since_write: float, write_seconds: float, pending: int) -> bool:
    """Whether the steps held are written now: ``since_write`` (s) since the last write
    ended, which took ``write_seconds`` (s), with ``pending`` steps held."""
    return pending >= MAX_PENDING or since_write >= WRITE_SPACING * write_seconds


class RunFileWriter:
    """Writes a run's completed steps to ``path``, in batches (module docstring).

    ``header``: (initial profiles, parameters) of a new file, which the first step
    creates at once (so that a run that fails in its first step leaves no file); None
    to add to an existing file. ``histories``: as
    :func:`wearsim.results.runfile.write_step`. A step whose index was added before
    replaces that step and the steps after it (a retaken step), whether they were written
    or are still held. :meth:`flush` writes what is held; the run calls it when it ends,
    however it ends.
    """

    def __init__(self, path: str | Path, case, histories: bool,
                 header: tuple[dict, dict[str, Any]] | None = None) -> None:
        self.path = Path(path)
        self.case = case
        self.histories = histories
        self.header = header
        self.writes = 0
        self._pending: dict[int, tuple[Any, float | None]] = {}
        self._written_at = time.perf_counter()
        self._write_seconds = 0.0
        self._failed = False

    def add(self, step, wall_time: float | None = None) -> None:
        """Hold ``step`` (its wall time, s) and write what is held if it is due."""
        for index in [i for i in self._pending if i >= step.index]:
            del self._pending[index]
        self._pending[step.index] = (step, wall_time)
        since = time.perf_counter() - self._written_at
        if self.header is not None or write_due(since, self._write_seconds,
                                                len(self._pending)):
            self.flush()

    def flush(self) -> None:
        """Write the steps held (one copy of the file), if any; after a write that failed
        (its error raised), nothing more: the file stays as it was before it. A write cut
        short by Ctrl-C or SIGTERM leaves the file as it was too, and the run's final flush
        tries it again."""
        if not self._pending or self._failed:
            return
        start = time.perf_counter()
        steps = [self._pending[i] for i in sorted(self._pending)]
        try:
            if self.header is not None:
                profiles, parameters = self.header
                create_run_file(self.path, self.case, profiles, parameters, steps,
                                histories=self.histories)
            else:
                append_steps(self.path, steps, self.case, self.histories)
        except KeyboardInterrupt:
            raise  # the steps stay held: the final flush writes them
        except BaseException:
            self._failed = True
            raise
        self.header = None
        self._pending.clear()
        self.writes += 1
        self._written_at = time.perf_counter()
        self._write_seconds = self._written_at - start
