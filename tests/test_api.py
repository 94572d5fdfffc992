"""The public API (``import wearsim``): lazy import, docstrings, run to a file and in memory,
the metrics table, depths, profiles, histories and the progress display.

Independent references: the run file's raw arrays and attributes read with h5py (the
tables must hold exactly those numbers, in the units their names say), hand-computed
distances, and the determinism of the runs (a run in memory gives bit-identical numbers
to the same run written to a file).
"""

from __future__ import annotations

import inspect
import io
import re
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import h5py
import numpy as np
import pytest

import wearsim

CASE = Path(__file__).resolve().parents[1] / "cases" / "r500.yaml"
UNIT_SUFFIX = re.compile(r"_(mm|km|mm3|s|m|N|Nm|rad|per_m|rad_per_s)$")
# dimensionless columns: conicity, creepages, Y/Q, the unloaded flag
DIMENSIONLESS = re.compile(r"^(conicity_(outer|inner)|creep_[xy]_p\d|Y_over_Q|unloaded)$")


@pytest.fixture(scope="module")
def run3(tmp_path_factory):
    path = tmp_path_factory.mktemp("api") / "r500.h5"
    result = wearsim.run(wearsim.load_case(CASE, ["run.steps=3"]), path)
    return path, result


def test_import_is_light_and_lazy():
    """``import wearsim`` loads no numerical package; the API loads on first use."""
    code = ("import sys, wearsim; heavy = [m for m in ('numpy', 'h5py', 'numba', 'pandas', "
            "'wearsim.api') if m in sys.modules]; print(heavy); wearsim.open_run; "
            "print('wearsim.api' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split("\n")
    assert out[0] == "[]" and out[1] == "True"


def test_help_lists_the_api():
    out = subprocess.run([sys.executable, "-c", "import wearsim; help(wearsim)"],
                         capture_output=True, text=True, check=True).stdout
    for name in ("load_case", "run", "open_run", "compare", "compare_runs", "sweep",
                 "export_profile", "RunFile", "read_profile"):
        assert re.search(rf"^    (class )?{name}\b", out, re.M), name


def _public_callables():
    for name in wearsim.__all__:
        if name.startswith("__"):
            continue
        obj = getattr(wearsim, name)
        if inspect.isclass(obj) and not issubclass(obj, Exception):
            yield name, obj
            for meth, fn in vars(obj).items():
                if not meth.startswith("_") and (inspect.isfunction(fn) or
                                                 isinstance(fn, property)):
                    yield f"{name}.{meth}", fn
        elif inspect.isfunction(obj):
            yield name, obj


def test_every_public_function_has_a_docstring_with_units():
    """numpydoc sections for the functions with parameters; a unit named in each."""
    units = re.compile(r"\[(m|km|mm|s|m³|N|-)\]|\bm³|\bmm\b|SI|km/h|\(m\)|_mm|_km")
    for name, obj in _public_callables():
        doc = inspect.getdoc(obj.fget if isinstance(obj, property) else obj)
        assert doc and len(doc) > 20, name
        if inspect.isfunction(obj) and name.count(".") == 0:
            assert "Parameters" in doc and "Returns" in doc, name
            assert units.search(doc), name


def test_load_case_overrides_as_mapping_or_strings():
    a = wearsim.load_case(CASE, {"wear.m": 24, "track.radius": 1000.0, "wear.model": "persson"})
    b = wearsim.load_case(CASE, ["wear.m=24", "track.radius=1000", "wear.model=persson"])
    assert a.wear.m == b.wear.m == 24 and a.wear.model == "persson"
    assert a.track[0].radius == b.track[0].radius == 1000.0
    with pytest.raises(wearsim.InputError, match="wear.m"):
        wearsim.load_case(CASE, {"wear.m": -1})


def test_metrics_one_row_per_step_with_units(run3):
    path, result = run3
    m = result.metrics()
    assert list(m.index) == [1, 2, 3] and m.index.name == "step"
    for column in m.columns:
        assert UNIT_SUFFIX.search(column) or DIMENSIONLESS.match(column), column
    with h5py.File(path, "r") as f:
        steps = [f[f"steps/{i:04d}"] for i in (1, 2, 3)]
        distance = np.cumsum([s.attrs["distance"] for s in steps])
        np.testing.assert_allclose(m["distance_km"], distance / 1e3, rtol=1e-15)
        for i, s in zip((1, 2, 3), steps, strict=True):
            assert m.loc[i, "Sd_outer_mm"] == pytest.approx(s["metrics"].attrs["Sd_outer"] * 1e3,
                                                            rel=1e-15)
            assert m.loc[i, "volume_inner_mm3"] == pytest.approx(
                s["wear"].attrs["volume_inner"] * 1e9, rel=1e-15)
            amplitudes = s["metrics/conicity_amplitude"][()]
            k = int(np.argmin(np.abs(amplitudes - 0.003)))
            assert m.loc[i, "conicity_outer"] == s["metrics/conicity_outer"][k]
    # 280 m per step (run.step_length: simulated) -> 0.28, 0.56, 0.84 km
    np.testing.assert_allclose(m["distance_km"], [0.28, 0.56, 0.84], rtol=1e-12)
    assert (m["Sd_outer_mm"].diff().dropna() < 0).all()  # the flange thins as it wears


def test_depth_profiles_history(run3):
    path, result = run3
    with h5py.File(path, "r") as f:
        y = f["steps/0002/wear/y"][()]
        d = f["steps/0002/wear/wheels/111l"][()]
        z = f["steps/0003/profiles/inner/z"][()]
        n = f["steps/0003/history/121r/N"][()]
        t = f["steps/0003/history/time"][()]
    depth = result.depth(2)
    np.testing.assert_array_equal(depth.index.to_numpy(), y * 1e3)
    np.testing.assert_array_equal(depth["depth_111l_mm"].to_numpy(), d * 1e3)
    total = result.depth()
    assert total["depth_outer_mm"].max() > depth["depth_outer_mm"].max()
    np.testing.assert_array_equal(result.profiles(3)["inner"].z, z)
    np.testing.assert_array_equal(result.profiles()["inner"].z, z)  # default: the last step
    h = result.history("121r")
    assert h.index.name == "time_s"
    np.testing.assert_array_equal(h.index.to_numpy(), t)
    for p in range(n.shape[1]):
        np.testing.assert_array_equal(h[f"N_p{p + 1}_N"].to_numpy(), n[:, p])
    for column in h.columns:
        assert UNIT_SUFFIX.search(column) or DIMENSIONLESS.match(column), column
    with pytest.raises(wearsim.InputError, match="wheel"):
        result.history("999x")


def test_in_memory_run_is_the_file_run(run3, tmp_path):
    """Deterministic: the first step run in memory equals the file's first step bit for bit;
    saved, it opens as a run file."""
    path, result = run3
    memory = wearsim.run(wearsim.load_case(CASE, ["run.steps=1"]))
    with memory:
        assert memory.path is None and memory.steps == [1]
        np.testing.assert_array_equal(memory.depth(1).to_numpy(), result.depth(1).to_numpy())
        np.testing.assert_array_equal(memory.profiles(1)["outer"].z,
                                      result.profiles(1)["outer"].z)
        first = result.metrics().iloc[:1].drop(columns="wall_time_s")
        assert memory.metrics().drop(columns="wall_time_s").equals(first)
        saved = memory.save(tmp_path / "saved.h5")
    assert wearsim.open_run(saved).metrics().drop(columns="wall_time_s").equals(first)


def test_open_run_rejects_other_files(tmp_path):
    bad = tmp_path / "x.h5"
    bad.write_text("not hdf5")
    with pytest.raises(wearsim.InputError, match="not a readable HDF5"):
        wearsim.open_run(bad)


def test_target_distance():
    from wearsim.study.progress import target_distance

    assert target_distance(wearsim.load_case(CASE, ["run.steps=3"])) == pytest.approx(840.0)
    case = wearsim.load_case(CASE, {"run.steps": 4, "run.step_length": "distance",
                                    "run.step_distance": 5000.0})
    assert target_distance(case) == pytest.approx(20000.0)
    assert target_distance(wearsim.load_case(CASE, {"run.step_length": "max_depth"})) is None


def test_time_left_takes_the_distance_to_go_where_it_is_known():
    """A run to 4000 km with at most 10 000 steps: after 10 steps in 100 s that covered
    1000 km, the time left is 300 s by distance (3000 km at 10 km/s), not the 99 900 s
    that the 9990 steps left would take."""
    from wearsim.study.progress import eta_seconds

    assert eta_seconds(100.0, 10, 10000) == pytest.approx(99900.0)
    assert eta_seconds(100.0, 10, 10000, 1.0e6, 3.0e6) == pytest.approx(300.0)
    # a fixed number of steps that ends before the distance: the steps decide
    assert eta_seconds(100.0, 10, 12, 1.0e6, 3.0e6) == pytest.approx(20.0)
    assert eta_seconds(0.0, 0, 12, 0.0, 3.0e6) is None


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_plain_lines_live_bars_and_quiet():
    """Not a terminal: one line per step with km done, km to go and the time left; a
    terminal: live bars (no plain lines); quiet: nothing."""
    from wearsim.study.progress import RunProgress

    case = wearsim.load_case(CASE, ["run.steps=2"])
    step = SimpleNamespace(index=1, distance=280.0)
    plain = io.StringIO()
    with RunProgress(case, stream=plain) as bar:
        bar.simulation(0, 1.0, 6.7)
        bar.step(step, 1.0, "step 1/2")
        bar.step(SimpleNamespace(index=2, distance=280.0), 1.0, "step 2/2")
        # a retaken step 2 (run.step_lookback) replaces the one before
        bar.step(SimpleNamespace(index=2, distance=140.0), 1.0, "step 2/2")
    lines = plain.getvalue().splitlines()
    assert len(lines) == 3
    assert "0.28 km done, 0.28 km to go" in lines[0] and "left" in lines[0]
    assert "0.56 km done, 0.00 km to go" in lines[1]
    assert "0.42 km done, 0.14 km to go" in lines[2] and bar.done == 2
    # resumed after 3 steps of 100, 200 and 300 m: a retaken step 2, one of the file's
    # steps that the resumed run rebuilt, replaces steps 2 and 3 in the distance shown
    case4 = wearsim.load_case(CASE, ["run.steps=4"])
    resumed = io.StringIO()
    with RunProgress(case4, first=4, done_distance=600.0, done_steps=(100.0, 200.0, 300.0),
                     stream=resumed) as bar:
        bar.step(SimpleNamespace(index=2, distance=150.0), 1.0, "step 2/4")
        assert bar.distance == pytest.approx(250.0) and bar.done == 0
        bar.step(SimpleNamespace(index=3, distance=150.0), 1.0, "step 3/4")
        bar.step(SimpleNamespace(index=4, distance=150.0), 1.0, "step 4/4")
        assert bar.distance == pytest.approx(550.0) and bar.done == 1
    live = _Terminal()
    with RunProgress(case, stream=live) as bar:
        assert bar.live
        bar.simulation(0, 3.0, 6.7)
        bar.step(step, 1.0, "step 1/2")
    assert "step 1/2" in live.getvalue() and "km done" not in live.getvalue()
    quiet = _Terminal()
    with RunProgress(case, stream=quiet, quiet=True) as bar:
        bar.simulation(0, 3.0, 6.7)
        bar.step(step, 1.0, "step 1/2")
    assert quiet.getvalue() == ""


def test_cli_run_quiet_prints_nothing(tmp_path):
    """``wearsim run --quiet`` (built on wearsim.run) writes the file and prints nothing."""
    from click.testing import CliRunner

    from wearsim.cli import cli

    out = tmp_path / "q.h5"
    result = CliRunner().invoke(cli, ["run", str(CASE), "-o", str(out), "--quiet",
                                      "--set", "track.length=200"])
    assert result.exit_code == 0, result.output
    assert result.output == "" and wearsim.open_run(out).steps == [1]


def test_the_step_line_says_where_the_contact_did_not_settle():
    """The non-Hertzian solves that kept their last iterate, of the step's tables and of
    its wear's patch rebuilds, each part only when it has any."""
    from wearsim.study.progress import _unsettled_text

    def step(table, wear):
        return SimpleNamespace(contact_unsettled=table, contact_positions=9616,
                               wear_unsettled=wear, wear_patches=4012)

    assert _unsettled_text(step(0, 0)) == ""
    assert _unsettled_text(step(2, 0)) == ("; contact unsettled at 2 of 9616 table positions "
                                          "(their last iterate kept)")
    assert _unsettled_text(step(2, 3)) == ("; contact unsettled at 2 of 9616 table positions "
                                          "and 3 of 4012 wear patches (their last iterate "
                                          "kept)")
    assert _unsettled_text(step(0, 3)) == ("; contact unsettled at 3 of 4012 wear patches "
                                          "(their last iterate kept)")
