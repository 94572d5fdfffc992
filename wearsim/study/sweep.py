"""Parameter sweeps (``wearsim sweep``): a grid of wear runs, one result file each.

A sweep is the cartesian product of ``--set key=v1,v2,...`` value lists applied
to one case. Every run writes its own run file (:mod:`wearsim.results.runfile`) into the
sweep folder, named from its index and parameters; ``sweep.json`` lists the
runs and ``summary.csv`` holds one row per run, read back from the run files.

The result files are the results: a run whose file holds all ``run.steps``
steps is skipped, an incomplete one is resumed (:func:`wearsim.study.runner.run_case`
with ``resume=True``), so an interrupted sweep restarts only its unfinished runs.
Runs go to local processes (``concurrent.futures``) or, optionally, to a Dask
distributed cluster, which retries a run whose worker crashed.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import multiprocessing
import re
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from wearsim.conventions import (
    GROUPS,
)
from wearsim.errors import InputError, WearsimError
from wearsim.results.files import write_text
from wearsim.results.runfile import run_wear_totals
from wearsim.wear.postprocess import Peak, wear_peaks

SWEEP_FORMAT = "wearsim-sweep-1"
MANIFEST = "sweep.json"
SUMMARY = "summary.csv"
# Lateral position on the wheel [m, from the running circle, + towards the flange]
# where the summary splits the wear into tread (y < 26 mm) and flange (y >= 26 mm).


# --------------------------------------------------------------------------------------
# The grid
# --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Axis:
    """One swept field: its path and the value texts as given (``wear.m``, ``("16", "24")``)."""

    key: str
    items: tuple[str, ...]


@dataclass(frozen=True)
class SweepRun:
    """One run of a sweep: its 1-based index, the ``--set`` overrides it adds to the case
    (the fixed ones and its point of the grid, in the order given) and its file name."""

    index: int
    overrides: tuple[str, ...]
    swept: tuple[tuple[str, str], ...]   # (key, value text) of the swept fields
    file: str


@dataclass(frozen=True)
class Sweep:
    """A planned sweep: the case file, the fixed overrides, the axes and the runs."""

    case_file: Path
    fixed: tuple[str, ...]
    axes: tuple[Axis, ...]
    runs: tuple[SweepRun, ...]

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(a.key for a in self.axes)


def split_values(text: str) -> list[str]:
    """Split a value list on the commas outside brackets and quotes.

    ``"16,24,40"`` -> ``["16", "24", "40"]``; ``"[0.1, 0.2],[0.3, 0.4]"`` ->
    ``["[0.1, 0.2]", "[0.3, 0.4]"]``. Items are stripped; an empty item is an error.
    """
    items, depth, quote, start = [], 0, "", 0
    for i, ch in enumerate(text):
        if quote:
            if ch == quote:
                quote = ""
        elif ch in "'\"":
            quote = ch
        elif ch in "[{(":
            depth += 1
        elif ch in "]})":
            depth -= 1
        elif ch == "," and depth == 0:
            items.append(text[start:i])
            start = i + 1
    items.append(text[start:])
    items = [s.strip() for s in items]
    if depth != 0 or quote:
        raise InputError(f"unbalanced brackets or quotes in '{text}'", file="--set",
                         expected="key=v1,v2,... with matching [] and quotes")
    if any(not s for s in items):
        raise InputError(f"empty value in '{text}'", file="--set",
                         expected="key=v1,v2,... without empty items")
    return items


def parse_sets(sets: Sequence[str]) -> tuple[tuple[str, ...], tuple[Axis, ...]]:
    """The plain overrides and the swept axes of a sweep's ``--set`` options.

    ``key=v`` (one value) is a plain override; ``key=v1,v2,...`` an axis. Each
    item is later read like a normal ``--set`` value (YAML). A key may be given once.
    """
    from wearsim.case.schema import parse_override

    fixed: list[str] = []
    axes: list[Axis] = []
    seen: set[str] = set()
    for text in sets:
        if "=" not in text:
            raise InputError(f"'{text}' has no '='", file="--set",
                             expected="section.key=value or section.key=v1,v2,...")
        key, _, raw = text.partition("=")
        key = key.strip()
        if key in seen:
            raise InputError(f"'{key}' is given twice", file="--set", field=key,
                             expected="each field once, with all its values: key=v1,v2,...")
        seen.add(key)
        items = split_values(raw) if raw.strip() else [""]
        for item in items:
            parse_override(f"{key}={item}")  # the field path must be valid
        if len(items) == 1:
            fixed.append(f"{key}={items[0]}")
        else:
            axes.append(Axis(key, tuple(items)))
    return tuple(fixed), tuple(axes)


def safe_name(text: str) -> str:
    """``text`` with every character outside ``A-Za-z0-9._=+-`` replaced by ``-``."""
    return re.sub(r"[^A-Za-z0-9._=+\-]", "-", text)


def run_file_name(index: int, swept: Sequence[tuple[str, str]], width: int = 3) -> str:
    """``run_003_wear.m=24_contact.friction=0.3.h5``: index and swept values, safe characters."""
    parts = [f"run_{index:0{width}d}", *(safe_name(f"{k}={v}") for k, v in swept)]
    return "_".join(parts) + ".h5"


def plan_sweep(case_file: str | Path, sets: Sequence[str]) -> Sweep:
    """The runs of a sweep, the first axis varying slowest (cartesian product in the
    order given). Every run's case is loaded and validated here, before anything runs."""
    from wearsim.case.schema import load_case

    case_file = Path(case_file).resolve()
    fixed, axes = parse_sets(sets)
    points = list(itertools.product(*(a.items for a in axes)))
    width = max(3, len(str(len(points))))
    order = [t.partition("=")[0].strip() for t in sets]
    runs = []
    for i, point in enumerate(points, start=1):
        swept = tuple((a.key, v) for a, v in zip(axes, point, strict=True))
        by_key = {k: f"{k}={v}" for k, v in swept} | {t.partition("=")[0]: t for t in fixed}
        overrides = tuple(by_key[k] for k in order)
        load_case(case_file, overrides)
        runs.append(SweepRun(i, overrides, swept, run_file_name(i, swept, width)))
    return Sweep(case_file, fixed, axes, tuple(runs))


# --------------------------------------------------------------------------------------
# Manifest
# --------------------------------------------------------------------------------------

def manifest_document(sweep: Sweep) -> dict[str, Any]:
    return {
        "format": SWEEP_FORMAT,
        "case": str(sweep.case_file),
        "fixed": list(sweep.fixed),
        "axes": [{"key": a.key, "values": list(a.items)} for a in sweep.axes],
        "runs": [{"index": r.index, "overrides": list(r.overrides),
                  "swept": dict(r.swept), "file": r.file} for r in sweep.runs],
    }


def _without_steps(document: dict[str, Any]) -> dict[str, Any]:
    """The manifest without a plain ``run.steps`` override (changing it extends the runs)."""
    def keep(overrides: list[str]) -> list[str]:
        return [o for o in overrides if o.partition("=")[0].strip() != "run.steps"]

    runs = [{**r, "overrides": keep(r.get("overrides", []))} for r in document.get("runs", [])]
    return {**document, "fixed": keep(document.get("fixed", [])), "runs": runs}


def write_manifest(directory: str | Path, sweep: Sweep) -> Path:
    """Write ``DIR/sweep.json`` atomically. A folder holding another sweep is refused,
    so that two sweeps never share (and skip) each other's files; a plain
    ``run.steps`` may change, to extend every run of the sweep."""
    directory = Path(directory)
    path = directory / MANIFEST
    document = manifest_document(sweep)
    if path.exists():
        try:
            old = json.loads(path.read_text())
        except (OSError, ValueError):
            raise InputError("unreadable sweep manifest", file=str(path),
                             expected="a sweep.json written by wearsim sweep") from None
        if old == document:
            return path
        if _without_steps(old) != _without_steps(document):
            raise InputError("the folder holds a different sweep", file=str(path),
                             expected="a new output folder, or the same case and --set values "
                             "to continue this sweep")
    return write_text(path, json.dumps(document, indent=2) + "\n")


# --------------------------------------------------------------------------------------
# Running
# --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class RunTask:
    """What a worker needs: absolute paths, so that any process (or cluster node that
    sees the same files) can run it."""

    index: int
    case_file: str
    overrides: tuple[str, ...]
    path: str


@dataclass(frozen=True)
class RunOutcome:
    """What became of one run: ``status`` is ``skipped`` (already complete), ``new``,
    ``resumed``, ``restarted`` (an unreadable file was run again) or ``failed``."""

    index: int
    status: str
    seconds: float = 0.0          # wall time of this call
    error: str = ""
    exit_code: int = 1            # of the failure: 2 bad input, 3 physics, 4 output, 1 crash

    @property
    def repeats(self) -> bool:
        """Whether the same command meets this failure again (bad input, physics)."""
        return self.exit_code in (2, 3)


def completed_steps(path: str | Path) -> list[int] | None:
    """The complete steps of a run file, or None if it is missing or unreadable."""
    from wearsim.results.runfile import completed_steps as steps_of

    try:
        return steps_of(path)
    except (OSError, KeyError):
        return None


def run_one(task: RunTask) -> RunOutcome:
    """Run (or finish) one run of a sweep; the function every worker calls.

    A complete file is left alone, an incomplete one resumed, an unreadable one run
    again. User and physics errors are returned as a ``failed`` outcome (retrying
    would fail the same way); anything else propagates, so that a cluster retries it.
    """
    from wearsim.case.schema import load_case
    from wearsim.study.runner import run_case

    start = time.perf_counter()
    path = Path(task.path)
    try:
        case = load_case(task.case_file, task.overrides)
        done = completed_steps(path) if path.exists() else []
        if done is not None and (len(done) >= case.run.steps or _stopped_early(path)):
            return RunOutcome(task.index, "skipped")
        if done is None:
            status, resume = "restarted", False
        else:
            status, resume = ("resumed" if path.exists() else "new"), path.exists()
        run_case(case, path, resume=resume, force=not resume)
    except WearsimError as exc:
        return RunOutcome(task.index, "failed", time.perf_counter() - start, str(exc),
                          exit_code=exc.exit_code)
    return RunOutcome(task.index, status, time.perf_counter() - start)


def pending_tasks(sweep: Sweep, directory: str | Path) -> tuple[list[RunTask], list[RunTask]]:
    """The runs still to do and those already complete (their file holds ``run.steps``)."""
    from wearsim.case.schema import load_case

    directory = Path(directory).resolve()
    todo, done = [], []
    for r in sweep.runs:
        task = RunTask(r.index, str(sweep.case_file), r.overrides, str(directory / r.file))
        steps = load_case(sweep.case_file, r.overrides).run.steps
        have = completed_steps(task.path) if Path(task.path).exists() else []
        finished = have is not None and (len(have) >= steps or _stopped_early(task.path))
        (done if finished else todo).append(task)
    return todo, done


def _stopped_early(path: str | Path) -> bool:
    """Whether a run file ended at a limit or at run.until.distance before run.steps."""
    from wearsim.results.runfile import read_run_end

    try:
        end = read_run_end(path) if Path(path).exists() else None
    except (OSError, KeyError):
        return False
    # a run that failed on its physics is run again, as one without a run end
    return end is not None and end["stopped_by"] != "run.steps" and not end[
        "stopped_by"].startswith("physics failure")


def run_sweep(sweep: Sweep, directory: str | Path, *, workers: int = 1,
              scheduler: str | None = None,
              on_done: Callable[[RunOutcome], None] | None = None) -> list[RunOutcome]:
    """Run every unfinished run of ``sweep`` into ``directory``; returns the outcomes by index.

    ``workers = 1`` without a scheduler runs in this process, one run after another;
    ``workers > 1`` uses that many local processes; ``scheduler`` (an address, or
    ``"local"`` for a :class:`dask.distributed.LocalCluster` of ``workers`` workers)
    sends the runs to Dask, with two retries per run. (Dask starts its local workers
    by spawning: a script calling this with ``"local"`` needs the usual
    ``if __name__ == "__main__":`` guard.)
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise InputError("the output folder does not exist", file=str(directory),
                         expected="an existing folder (create it first)")
    if workers < 1:
        raise InputError(f"got {workers}", field="--workers", expected="at least 1")
    write_manifest(directory, sweep)
    todo, done = pending_tasks(sweep, directory)
    outcomes = [RunOutcome(t.index, "skipped") for t in done]
    report = on_done or (lambda outcome: None)
    for o in outcomes:
        report(o)
    if scheduler is not None:
        new = _run_dask(todo, scheduler, workers, report)
    elif workers == 1 or len(todo) <= 1:
        new = []
        for t in todo:
            new.append(run_one(t))
            report(new[-1])
    else:
        new = _run_processes(todo, workers, report)
    return sorted([*outcomes, *new], key=lambda o: o.index)


def _run_processes(tasks: list[RunTask], workers: int,
                   report: Callable[[RunOutcome], None]) -> list[RunOutcome]:
    import wearsim.study.runner  # noqa: F401  (forked workers inherit the loaded modules)

    # fork is cheap on Linux (no second start-up of numpy/numba); elsewhere the default
    context = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else None)
    out = []
    with ProcessPoolExecutor(max_workers=min(workers, len(tasks)), mp_context=context) as pool:
        futures = {pool.submit(run_one, t): t for t in tasks}
        for fut in as_completed(futures):
            task = futures[fut]
            try:
                outcome = fut.result()
            except Exception as exc:  # a crashed worker; its file keeps its complete steps
                outcome = RunOutcome(task.index, "failed", error=f"worker failed: {exc!r}")
            out.append(outcome)
            report(outcome)
    return out


def _run_dask(tasks: list[RunTask], scheduler: str, workers: int,
              report: Callable[[RunOutcome], None]) -> list[RunOutcome]:
    try:
        from dask.distributed import Client, LocalCluster
        from dask.distributed import as_completed as dask_completed
    except ImportError:
        raise InputError("--scheduler needs the optional dependency dask.distributed",
                         field="--scheduler",
                         expected="pip install 'wearsim[cluster]', or no --scheduler") from None
    import logging

    cluster = None
    try:
        if scheduler == "local":
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=logging.ERROR)
            client = Client(cluster)
        else:
            try:
                client = Client(scheduler, timeout="20s")
            except (OSError, TimeoutError, ValueError) as exc:
                raise InputError(f"cannot connect to the Dask scheduler: {exc}",
                                 field="--scheduler",
                                 expected="an address like tcp://host:8786, or 'local'") from None
        out = []
        with client:
            futures = {client.submit(run_one, t, retries=2, pure=False): t for t in tasks}
            for fut in dask_completed(list(futures)):
                task = futures[fut]
                try:
                    outcome = fut.result()
                except Exception as exc:  # failed after the retries
                    outcome = RunOutcome(task.index, "failed", error=f"worker failed: {exc!r}")
                out.append(outcome)
                report(outcome)
        return out
    finally:
        if cluster is not None:
            cluster.close()


# --------------------------------------------------------------------------------------
# Summary
# --------------------------------------------------------------------------------------

def summary_columns(sweep: Sweep) -> list[str]:
    cols = ["run", *sweep.keys]
    for gr in GROUPS:
        cols.append(f"volume_{gr}_m3")
    for gr in GROUPS:
        for part in ("tread", "flange"):
            cols += [f"peak_{part}_{gr}_m", f"y_peak_{part}_{gr}_m"]
    return [*cols, "distance_m", "reprofiling_distance_m", "reprofiling_limit", "steps",
            "complete", "status", "reason", "wall_time_s", "file"]


def summary_rows(sweep: Sweep, directory: str | Path,
                 outcomes: Sequence[RunOutcome] = ()) -> list[dict[str, Any]]:
    """One row per run, read from its file: swept parameters (as the file records them),
    total worn volume per wheel group (m³, mean per wheel, summed over the steps), tread
    and flange peak depth of the summed depth distribution of each group and their
    positions (m), running distance (m), the interpolated mileage to the first
    reprofiling limit (m, NaN if none was reached) and which limit, steps done, status
    (``complete``, ``incomplete``, ``failed`` or ``missing``) and the reason of a failure
    (from ``outcomes``), wall time (s) and file name. A run without a completed step has
    its parameters and status only: its volumes are left empty, never 0."""
    from wearsim.case.schema import load_case, parse_override
    from wearsim.results.runfile import read_run_end

    directory = Path(directory)
    failed = {o.index: o.error for o in outcomes if o.status == "failed"}
    rows = []
    for r in sweep.runs:
        row: dict[str, Any] = {"run": r.index}
        for key, text in r.swept:
            row[key] = parse_override(f"{key}={text}")[1]
        steps = load_case(sweep.case_file, r.overrides).run.steps
        path = directory / r.file
        have = completed_steps(path) if path.exists() else None
        status = "failed" if r.index in failed else (
            "missing" if have is None else "complete"
            if len(have) >= steps or _stopped_early(path) else "incomplete")
        row.update(status=status, reason=failed.get(r.index, ""))
        if not have:
            rows.append({**row, "steps": 0, "complete": False, "file": r.file})
            continue
        t = run_wear_totals(path, steps)
        for key in sweep.keys:
            if key in t.parameters:
                row[key] = t.parameters[key]
        for gr in GROUPS:
            row[f"volume_{gr}_m3"] = t.volume[gr]
        for gr in GROUPS:
            peaks = wear_peaks(t.y, t.depth[gr]) if t.steps else {
                p: Peak(math.nan, math.nan) for p in ("tread", "flange")}
            for part, peak in peaks.items():
                row[f"peak_{part}_{gr}_m"] = peak.depth
                row[f"y_peak_{part}_{gr}_m"] = peak.y
        end = read_run_end(path)  # written when the run ends (run.steps or run.until)
        row.update(distance_m=t.distance,
                   reprofiling_distance_m=math.nan if end is None
                   else end["reprofiling_distance"],
                   reprofiling_limit="" if end is None else end["limit"],
                   steps=t.steps, complete=end is not None or t.steps >= steps,
                   wall_time_s=t.wall_time, file=r.file)
        rows.append(row)
    return rows


@dataclass(frozen=True)
class MileageSpread:
    """The mileage to reprofiling over a sweep's runs: ``reached`` of ``runs`` runs (those
    with completed steps) crossed a limit; their mean, sample standard deviation (NaN for
    one run), least and largest mileage [m]."""

    reached: int
    runs: int
    mean: float
    std: float
    low: float
    high: float


def mileage_spread(rows: Sequence[dict[str, Any]]) -> MileageSpread | None:
    """The spread of ``reprofiling_distance_m`` over the summary ``rows`` that have
    completed steps (:func:`summary_rows`); None if no run reached a limit.

    Past the first bursts of flange wear one run is one draw from a spread
    (docs/methods.md §10): runs whose step measure differs by a per cent or two show it.
    """
    ran = [r for r in rows if r.get("steps", 0) > 0]
    values = [float(r["reprofiling_distance_m"]) for r in ran
              if not math.isnan(float(r.get("reprofiling_distance_m", math.nan)))]
    if not values:
        return None
    std = statistics.stdev(values) if len(values) > 1 else math.nan
    return MileageSpread(reached=len(values), runs=len(ran), mean=statistics.fmean(values),
                         std=std, low=min(values), high=max(values))


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)  # shortest text that reads back to the same float
    if isinstance(value, list | dict):
        return json.dumps(value)
    return str(value)


def write_summary(sweep: Sweep, directory: str | Path, outcomes: Sequence[RunOutcome] = ()
                  ) -> tuple[Path, list[dict[str, Any]]]:
    """Write ``DIR/summary.csv`` (atomically) from the run files and the ``outcomes`` of
    this call (for the status of failed runs); returns it and the rows."""
    directory = Path(directory)
    rows = summary_rows(sweep, directory, outcomes)
    cols = summary_columns(sweep)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(cols)
    for row in rows:
        writer.writerow([_cell(row.get(c)) for c in cols])
    return write_text(directory / SUMMARY, buf.getvalue()), rows


def read_summary(path: str | Path) -> list[dict[str, str]]:
    """The rows of a ``summary.csv`` as text, keyed by column."""
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))
