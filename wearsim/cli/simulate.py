"""``wearsim simulate``: the time-domain vehicle-track simulation of a case, to HDF5."""

from __future__ import annotations

import time

import click

from wearsim.cli.options import case_argument, force_option, quiet_option, set_option
from wearsim.errors import InputError


@click.command("simulate")
@case_argument
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False),
              help="Result file (HDF5), see wearsim.results.runfile for the layout.")
@set_option
@force_option
@quiet_option
def command(case_file: str, output: str, overrides: tuple[str, ...], force: bool,
            quiet: bool) -> None:
    """Run the coach over the case's track and write the time histories.

    Per output step (simulation.output_step) and per wheel (111l ... 122r) and
    contact point: N, creep forces, creepages, contact positions on wheel and rail,
    ellipse a, b, contact angle, rolling radius; per wheel Y, Q; per wheelset and
    body the states. Fixed names: /history/time, /history/distance,
    /history/<wheel id>/N, y_wheel, Y, Q, ...; /vehicle attribute total_mass.
    """
    from wearsim.case.schema import load_case
    from wearsim.case.translate import check_inputs, input_files, model_from_case, step_control
    from wearsim.dynamics.model import simulate
    from wearsim.results.files import check_output
    from wearsim.results.runfile import write_simulation

    case = load_case(case_file, overrides)
    if len(case.track) != 1:
        raise InputError(f"the case has {len(case.track)} track sections", file=case_file,
                         field="track", expected="one section for simulate (select one with "
                         "--set or a case that extends this one)")
    check_output(output, force, suffixes=(".h5", ".hdf5"), inputs=input_files(case))
    check_inputs(case)
    model, vehicle, duration = model_from_case(case)
    sim = case.simulation
    start = time.perf_counter()
    if quiet:
        result = simulate(model, duration, sim.time_step, sim.output_step,
                          control=step_control(case))
    else:
        from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

        with Progress(TextColumn("[bold]simulate[/] {task.description}"), BarColumn(),
                      TextColumn("{task.completed:.2f}/{task.total:.2f} s"),
                      TimeRemainingColumn(), transient=True) as bar:
            task = bar.add_task(case.name, total=duration)
            result = simulate(model, duration, sim.time_step, sim.output_step,
                              progress=lambda t: bar.update(task, completed=t),
                              control=step_control(case))
    wall = time.perf_counter() - start
    write_simulation(output, result, vehicle=vehicle, output_step=sim.output_step,
                     case_document=case.document, integrator=sim.integrator)
    if not quiet:
        click.echo(f"{case.name}: {duration:.2f} s simulated ({case.track[0].length:g} m at "
                   f"{sim.speed:g} km/h) in {wall:.2f} s; written to {output}")
