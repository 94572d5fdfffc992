"""``wearsim plot``: every figure is drawn without a display (Agg), is a valid PNG, and
every axes carries x and y labels with a unit in brackets (issue 6 acceptance)."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib
import matplotlib.image as mpimg
import numpy as np
import pytest
from click.testing import CliRunner
from reference_data import REPO_ROOT

import wearsim.study.plots as plots
from wearsim.errors import InputError
from wearsim.study import figures

CASE = REPO_ROOT / "cases" / "r500.yaml"
UNIT = re.compile(r"\[[^\]]+\]")


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    from wearsim.case.schema import load_case
    from wearsim.study.runner import run_case

    path = tmp_path_factory.mktemp("plot") / "r500.h5"
    return run_case(load_case(CASE, ["run.steps=2"]), path)


@pytest.fixture
def labels(monkeypatch):
    """Record the axis labels of every figure as it is saved."""
    seen: dict[str, list[tuple[str, str]]] = {}
    save = figures.save_png

    def recording(fig, path):
        seen[Path(path).name] = [(ax.get_xlabel(), ax.get_ylabel()) for ax in fig.axes]
        return save(fig, path)

    monkeypatch.setattr(figures, "save_png", recording)
    return seen


def _check_png(path: Path) -> None:
    assert path.is_file()
    image = mpimg.imread(path)
    assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
    assert np.ptp(image[..., :3]) > 0.0  # not a blank canvas


def _check_labels(axes: list[tuple[str, str]]) -> None:
    assert axes
    for xlabel, ylabel in axes:
        assert UNIT.search(xlabel), xlabel
        assert UNIT.search(ylabel), ylabel


def test_backend_is_agg():
    assert matplotlib.get_backend().lower() == "agg"


def test_every_figure_of_a_run(run_file, labels, tmp_path):
    paths = plots.plot_run(run_file, tmp_path, wheel="121r", step=1)
    names = {p.name for p in paths}
    assert names == {"r500_profiles.png", "r500_depth_steps.png", "r500_wheels.png",
                     "r500_contact_121r_step1.png", "r500_metrics.png"}
    assert set(labels) == names
    for p in paths:
        _check_png(p)
        _check_labels(labels[p.name])
    assert len(labels["r500_wheels.png"]) == 8
    assert len(labels["r500_profiles.png"]) == 4
    from wearsim.study.longplots import long_distance_figures

    longs = long_distance_figures(run_file, tmp_path, at_km=[0.0, 0.3])
    assert {p.name for p in longs} == {"r500_overlay.png", "r500_limits.png",
                                       "r500_step_distances.png"}
    for p in longs:
        _check_png(p)
        _check_labels(labels[p.name])


def test_compare_depths(labels, tmp_path):
    y = np.linspace(-0.04, 0.04, 161)
    bump = np.exp(-((y - 0.01) / 0.005) ** 2) * 2e-6
    depths = {"jendel": {"outer": bump, "inner": 0.5 * bump},
              "persson": {"outer": 1.1 * bump, "inner": 0.4 * bump}}
    path = plots.compare_depths(y, depths, tmp_path / "cmp.png", title="R500")
    _check_png(path)
    _check_labels(labels["cmp.png"])
    assert len(labels["cmp.png"]) == 2


def test_bad_inputs_are_input_errors(run_file, tmp_path):
    junk = tmp_path / "junk.h5"
    junk.write_text("not hdf5")
    for bad in (junk, tmp_path / "missing.h5"):
        with pytest.raises(InputError):
            plots.plot_run(bad, tmp_path)
    with pytest.raises(InputError, match="wheel"):
        plots.plot_run(run_file, tmp_path, wheel="999x")
    with pytest.raises(InputError, match="step"):
        plots.plot_run(run_file, tmp_path, step=3)


def test_existing_figures_are_refused_before_any_is_drawn(run_file, tmp_path, capsys):
    """``wearsim plot`` into a folder that already holds one of its figures: exit 2 naming
    that file and --force, nothing written or replaced; with --force all are replaced."""
    from wearsim.cli import main

    def code(args):
        try:
            main(args)
        except SystemExit as exc:
            return exc.code
        return 0

    out = tmp_path / "figs"
    out.mkdir()
    (out / "r500_metrics.png").write_bytes(b"mine")
    assert code(["plot", str(run_file), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "r500_metrics.png" in err and "--force" in err
    assert sorted(p.name for p in out.iterdir()) == ["r500_metrics.png"]
    assert (out / "r500_metrics.png").read_bytes() == b"mine"
    assert code(["plot", str(run_file), "-o", str(out), "--force"]) == 0
    assert (out / "r500_metrics.png").read_bytes() != b"mine"
    assert len(list(out.glob("*.png"))) == 8


def test_cli_prints_paths_and_exits_2_on_a_bad_file(run_file, tmp_path, monkeypatch):
    from wearsim.cli import _COMMANDS, cli

    monkeypatch.setitem(_COMMANDS, "plot", ("wearsim.cli.plot", "Figures of a run file."))
    out = tmp_path / "figs"
    result = CliRunner().invoke(cli, ["plot", str(run_file), "-o", str(out)])
    assert result.exit_code == 0, result.output
    printed = [Path(line) for line in result.output.split()]
    assert len(printed) == 8 and all(p.is_file() and p.parent == out for p in printed)
    junk = tmp_path / "junk.h5"
    junk.write_text("not hdf5")
    result = CliRunner().invoke(cli, ["plot", str(junk)])
    assert result.exit_code == 2
    assert "not a readable HDF5 file" in result.output


def test_titles_name_the_wear_law_where_it_is_not_archards(run_file):
    run = plots.read_run(run_file)
    assert run.law == "archard" and plots._title(run, "x") == f"{run.case_name} (jendel): x"
    usfd = plots.RunRecord(run.path, "network_usfd", "jendel", run.initial, run.steps, "usfd")
    assert plots._title(usfd, "x") == "network_usfd (jendel, usfd wear): x"


def test_every_step_reason_has_a_colour_of_its_own():
    """The step-distance figure: no two reasons that set a step share a colour (with the
    default cycle's ten colours 'approach' and 'until' did), and the robust steps' reasons
    (docs/methods.md §10, `limited_by`) are all among them."""
    from wearsim.study.longplots import STEP_REASONS, _reason_color

    colours = {tuple(np.round(matplotlib.colors.to_rgba(_reason_color(r)), 6))
               for r in STEP_REASONS}
    assert len(colours) == len(STEP_REASONS)
    robust = {"depth", "Sd", "qR", "fold", "growth", "shrink", "held", "approach",
              "step_first", "step_min", "step_max", "until", "retaken"}
    assert robust <= set(STEP_REASONS)
