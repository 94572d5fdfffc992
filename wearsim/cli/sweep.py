"""``wearsim sweep``: a grid of wear runs, in parallel, with a summary table."""

from __future__ import annotations

import math
import time
from pathlib import Path

import click

from wearsim.cli.options import case_argument, quiet_option
from wearsim.errors import Interrupted
from wearsim.results.files import make_folder


@click.command("sweep")
@case_argument
@click.option("--set", "sets", multiple=True, metavar="SECTION.KEY=V1,V2,...",
              help="A swept field and its values (repeatable; the grid is their cartesian "
              "product), or a plain override with one value, e.g. --set wear.m=16,24,40 "
              "--set contact.friction=0.3,0.5.")
@click.option("-o", "--output", "directory", required=True,
              type=click.Path(file_okay=False),
              help="Sweep folder: one result file per run, sweep.json, summary.csv "
              "(created if missing; an interrupted sweep continues in it).")
@click.option("--workers", type=click.IntRange(min=1), default=1, show_default=True,
              help="Runs at the same time (local processes, or Dask workers with "
              "--scheduler local); 1 runs them one after another in this process.")
@click.option("--scheduler", metavar="ADDRESS|local",
              help="Run on a Dask distributed cluster (optional dependency: "
              "pip install 'wearsim[cluster]'); 'local' starts one with --workers workers. "
              "The workers need wearsim installed and must see the case and the output folder "
              "under the same paths.")
@quiet_option
def command(case_file: str, sets: tuple[str, ...], directory: str, workers: int,
            scheduler: str | None, quiet: bool) -> None:
    """Run a case for every combination of the --set value lists.

    Each run writes its own result file into the output folder; finished runs
    are skipped and incomplete ones resumed when the same command is given
    again. The summary (summary.csv, SI units) is read from the result files.
    """
    from wearsim.study.sweep import plan_sweep, run_sweep, write_summary

    sweep = plan_sweep(case_file, sets)
    out = make_folder(directory)
    start = time.perf_counter()
    try:
        if quiet:
            outcomes = run_sweep(sweep, out, workers=workers, scheduler=scheduler)
        else:
            outcomes = _run_with_progress(sweep, out, workers, scheduler)
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted; the finished runs and the completed steps of the "
                          f"others are kept in {out}; the same command continues the "
                          "sweep") from None
    path, rows = write_summary(sweep, out, outcomes)
    failed = [o for o in outcomes if o.status == "failed"]
    _print_table(sweep, rows)
    if not quiet:
        counts = {s: sum(o.status == s for o in outcomes)
                  for s in ("new", "resumed", "restarted", "skipped", "failed")}
        done = ", ".join(f"{n} {s}" for s, n in counts.items() if n)
        click.echo(f"{len(sweep.runs)} runs ({done}) in {time.perf_counter() - start:.1f} s; "
                   f"summary in {path}")
    if failed:
        raise _failure(sweep, failed, path)


def _failure(sweep, failed, summary: Path):
    """The error of a sweep with failed runs, with the exit status of its runs' failures
    (the highest: 4 output, 3 physics, 2 bad input; 1 for a crashed worker) and what to
    do: running the same command again helps only failures that do not repeat."""
    from wearsim.errors import WearsimError

    names = {r.index: r.file for r in sweep.runs}
    lines = "; ".join(f"{names[o.index]}: {o.error}" for o in failed[:3])
    if len(failed) > 3:
        lines += f"; {len(failed) - 3} more"
    text = f"{len(failed)} of {len(sweep.runs)} runs failed ({lines}); status in {summary}"
    if any(o.repeats for o in failed):
        text += ("; a run that failed on its input or physics fails the same way again: "
                 "change the case or the --set values")
    if not all(o.repeats for o in failed):
        text += "; the same command retries the runs that failed on a full disk or a crash"
    error = WearsimError(text)
    error.exit_code = max(o.exit_code for o in failed)
    return error


def _run_with_progress(sweep, out: Path, workers: int, scheduler: str | None):
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    from wearsim.study.sweep import run_sweep

    names = {r.index: r.file for r in sweep.runs}
    with Progress("[progress.description]{task.description}", BarColumn(),
                  MofNCompleteColumn(), TimeElapsedColumn(), transient=False) as bar:
        task = bar.add_task("sweep", total=len(sweep.runs))

        def done(outcome) -> None:
            bar.advance(task)
            note = f" ({outcome.error})" if outcome.error else ""
            bar.console.print(f"{names[outcome.index]}: {outcome.status}"
                              f"{f' in {outcome.seconds:.1f} s' if outcome.seconds else ''}"
                              f"{note}", markup=False, highlight=False)

        return run_sweep(sweep, out, workers=workers, scheduler=scheduler, on_done=done)


def _print_table(sweep, rows) -> None:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    def num(value, factor: float, fmt: str) -> str:
        if value is None or (isinstance(value, float) and math.isnan(value)):
            return "-"
        return format(value * factor, fmt)

    table = Table(title="sweep summary (per wheel, summed over the steps)")
    for col in ("run", *sweep.keys, "V outer [mm³]", "V inner [mm³]",
                "tread outer [µm]", "flange outer [µm]", "tread inner [µm]",
                "flange inner [µm]", "km", "reprofiling [km]", "steps", "time [s]"):
        table.add_column(escape(col), justify="right")
    for row in rows:
        table.add_row(
            str(row["run"]), *(str(row.get(k, "")) for k in sweep.keys),
            num(row.get("volume_outer_m3"), 1e9, ".2f"),
            num(row.get("volume_inner_m3"), 1e9, ".2f"),
            num(row.get("peak_tread_outer_m"), 1e6, ".3f"),
            num(row.get("peak_flange_outer_m"), 1e6, ".3f"),
            num(row.get("peak_tread_inner_m"), 1e6, ".3f"),
            num(row.get("peak_flange_inner_m"), 1e6, ".3f"),
            num(row.get("distance_m"), 1e-3, ".1f"), _mileage(row),
            str(row.get("steps", 0)), num(row.get("wall_time_s"), 1.0, ".1f"))
    console = Console()
    if not console.is_terminal:  # a log or a pipe: do not squeeze the table into 80 columns
        console = Console(width=200)
    console.print(table)
    spread = _spread_line(rows)
    if spread:
        console.print(spread, markup=False, highlight=False)


def _mileage(row) -> str:
    """'2544.1 (qR outer)': the mileage to the first reprofiling limit and the limit."""
    value = row.get("reprofiling_distance_m")
    if value is None or math.isnan(float(value)):
        return "-"
    limit = " ".join(str(row.get("reprofiling_limit", "")).split()[:2])  # "qR outer"
    return f"{float(value) / 1e3:.1f} ({limit})" if limit else f"{float(value) / 1e3:.1f}"


def _spread_line(rows) -> str:
    """The mean and spread of the mileage to reprofiling over the runs, when any reached a
    limit (wearsim.study.sweep.mileage_spread)."""
    from wearsim.study.sweep import mileage_spread

    m = mileage_spread(rows)
    if m is None:
        return ""
    text = f"mileage to reprofiling in {m.reached} of {m.runs} runs: "
    if m.reached == 1:
        text += f"{m.mean / 1e3:.1f} km"
    else:
        text += (f"mean {m.mean / 1e3:.1f} km, standard deviation {m.std / 1e3:.1f} km, "
                 f"{m.low / 1e3:.1f} to {m.high / 1e3:.1f} km")
    if m.reached < m.runs:
        text += (f"; {m.runs - m.reached} reached no limit in their distance (left out, so "
                 "the mean is low)")
    return text
