"""``wearsim plot``: PNG figures of a wear run."""

from __future__ import annotations

import click


@click.command("plot")
@click.argument("run_file", metavar="FILE.h5", type=click.Path(dir_okay=False))
@click.option("-o", "--output", "directory", type=click.Path(file_okay=False),
              help="Folder for the PNG files (created if missing); default beside FILE.h5.")
@click.option("--wheel", default="111l", show_default=True,
              help="Wheel of the contact-position and normal-force figure "
              "(111l 111r 112l 112r 121l 121r 122l 122r).")
@click.option("--step", type=click.IntRange(min=1), default=None,
              help="Wear step whose time histories that figure shows; default the last.")
@click.option("--at", "at_km", default=None, metavar="KM[,KM...]",
              help="Mileages (km) of the profile overlay; default five, evenly spread.")
@click.option("--force", is_flag=True, help="Replace existing PNG files of the same names.")
def command(run_file: str, directory: str | None, wheel: str, step: int | None,
            at_km: str | None, force: bool) -> None:
    """Draw the figures of a run file: profiles and worn depth, depth per step,
    depth per wheel, contact position and normal force vs time (when the run kept
    its histories), Sh, Sd, qR and conicity vs running distance with the
    reprofiling limits, profile overlays at chosen mileages, and the step
    distances. Prints the paths of the PNG files."""
    import wearsim
    from wearsim.errors import InputError

    mileages = None
    if at_km:
        try:
            mileages = [float(v) for v in at_km.split(",")]
        except ValueError:
            raise InputError(f"got {at_km!r}", field="--at",
                             expected="mileages in km separated by commas, e.g. 0,500,1000"
                             ) from None
    for path in wearsim.plot_run(run_file, directory, wheel=wheel, step=step, at_km=mileages,
                                 force=force):
        click.echo(str(path))
