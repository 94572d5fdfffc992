"""``wearsim run``: the wear prediction of a case, written step by step to HDF5."""

from __future__ import annotations

import contextlib
import signal
import threading
import time
from pathlib import Path

import click

from wearsim.cli.options import case_argument, force_option, quiet_option, set_option
from wearsim.errors import Interrupted


@click.command("run")
@case_argument
@click.option("-o", "--output", type=click.Path(dir_okay=False),
              help="Result file (HDF5); default run.output or <case name>.h5.")
@set_option
@click.option("--resume", is_flag=True,
              help="Continue an interrupted run in its result file (same case, same settings); "
              "without a file, start it.")
@force_option
@quiet_option
def command(case_file: str, output: str | None, overrides: tuple[str, ...], resume: bool,
            force: bool, quiet: bool) -> None:
    """Run the wear steps of a case: geometry, dynamics, wear, profile update.

    The completed steps are added to the result file as the run goes (a long
    run's in batches); Ctrl-C or SIGTERM (kill's default) stops it with every
    completed step written, and --resume continues it to the same numbers as an
    uninterrupted run. In a terminal, live bars show the
    run (steps, km done and to go, time left) and the simulation under way;
    otherwise one line per step; --quiet shows neither.
    """
    import wearsim

    case = wearsim.load_case(case_file, overrides)
    path = Path(output or case.run.output or f"{case.name}.h5")
    if resume or force or not path.exists():  # else run_case stops at once: file exists
        from wearsim.study.warmup import compile_in_background

        if compile_in_background(case) and not quiet:
            click.echo("wearsim: first run of this installation: compiling the numerical "
                       "kernels for this machine (kept for later runs)", err=True)
    start = time.perf_counter()
    try:
        with _terminate_as_interrupt():
            wearsim.run(case, path, resume=resume, force=force, progress=not quiet)
    except KeyboardInterrupt:
        raise Interrupted(_interrupted(case_file, path, overrides)) from None
    if not quiet:
        click.echo(f"{case.name}: done in {time.perf_counter() - start:.1f} s; "
                   f"{run_end_text(path)}; results in {path}")


@contextlib.contextmanager
def _terminate_as_interrupt():
    """SIGTERM (kill's default signal, a batch system's time limit) stops the run as Ctrl-C
    does, so that the steps it holds are written (``wearsim.results.writer``) and the
    message says how to continue; Python's default would end the process at once. The
    previous handler comes back after the block (main thread only: elsewhere nothing
    changes)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def run_end_text(path: Path) -> str:
    """``reprofiling at 123.4 km (Sd outer < 22.00 mm at 123.4 km)`` or why the run stopped."""
    from wearsim.results.runfile import read_run_end

    end = read_run_end(path)
    if end is None:
        return "no run end recorded"
    if end["limit"]:
        return f"reprofiling at {end['reprofiling_distance'] / 1e3:.1f} km ({end['limit']})"
    return (f"no reprofiling limit reached in {end['distance'] / 1e3:.1f} km "
            f"(stopped by {end['stopped_by']}; limits {end['limits_source']})")


def _interrupted(case_file: str, path: Path, overrides: tuple[str, ...]) -> str:
    """What an interrupted run kept, and the command that continues it."""
    import shlex

    from wearsim.results.runfile import completed_steps

    try:
        done = len(completed_steps(path)) if path.exists() else 0
    except (OSError, KeyError):
        done = 0
    if not done:
        return ("interrupted before the first step was complete; no result file was written; "
                "the same command starts the run again")
    sets = "".join(f" --set {shlex.quote(o)}" for o in overrides)
    return (f"interrupted; {done} completed step(s) kept in {path}; continue with: wearsim "
            f"run {shlex.quote(case_file)} -o {shlex.quote(str(path))}{sets} --resume")
