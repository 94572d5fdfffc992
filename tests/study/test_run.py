"""Wear runs (issue 5 acceptance): hand calculation, bookkeeping, shape, safe results.

Independent references: Archard's law by hand on the full-sliding cases of docs/methods.md §13 (the
slip velocity is fixed by the prescribed wheelset spin, the normal force is the simulated
one), the volume of Archard's law summed over the contacts' cells against the volume of the
depth distributions on their rings, and the physical ordering of tangent, R1000 and R500.
"""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from reference_data import REPO_ROOT

from wearsim.case.schema import load_case
from wearsim.case.translate import (
    geometry_table,
    kp_tables,
    load_profile,
    model_from_case,
    wear_map,
)
from wearsim.dynamics.model import simulate
from wearsim.results.runfile import completed_steps
from wearsim.study.runner import initial_profiles, run_case, wear_of, wear_step, wheel_profiles
from wearsim.wear.laws import wear_coefficient

CASES = REPO_ROOT / "cases"
FLANGE = 0.026  # m: the S1002 flange begins 26 mm from the running circle


def _simulation(name: str, overrides=()):
    case = load_case(CASES / f"{name}.yaml", list(overrides))
    model, _, duration = model_from_case(case)
    s = case.simulation
    return case, simulate(model, duration, s.time_step, s.output_step)


def _hand_volumes(case, sim, name: str) -> dict[str, float]:
    """k(p, v) N v / H summed over the simulated normal force of wheels 111l and 112l,
    v = (l/100) V for the case slide_<l> (the patch pressure stays far below 0.8 H)."""
    v = float(name.split("_")[1]) / 100.0 * case.speed
    law = wear_map(case)
    k = float(wear_coefficient(1e8, v, law))
    dt = float(sim.time[1] - sim.time[0])
    hand = {}
    for wheel in ("111l", "112l"):
        i, side = sim.wheel(wheel)
        N = np.nansum(np.clip(sim.points[:, i, side, :, 0], 0.0, None), axis=1)
        hand[wheel] = k * v / law.hardness * float(np.sum(N)) * dt
    return hand


@pytest.mark.parametrize("name", ["slide_10", "slide_25"])
def test_full_sliding_volume_matches_the_hand_calculation(name):
    """Wheel 111l (10 or 25 % overspeed) and 112l (underspeed): worn volume within 1 % of
    k(p, v) N v / H integrated over the simulated normal force, v = (l/100) V, for both
    pipelines (the original codes: 5.8-12.5 %)."""
    case, sim = _simulation(name)
    profiles = wheel_profiles(initial_profiles(case))
    for wheel, hand in _hand_volumes(case, sim, name).items():
        for model in ("jendel", "persson"):
            volume = wear_of(case, sim, profiles, model).volume[wheel]
            assert volume == pytest.approx(hand, rel=0.01), (model, wheel, volume / hand - 1)


@pytest.mark.parametrize("normal", ["kp", "elastic_strips"])
def test_full_sliding_on_non_hertzian_patches_matches_the_hand_calculation(normal):
    """The same hand calculation with ``contact.normal: kp`` or ``elastic_strips``: the
    dynamics on the non-Hertzian tables, the wear on the patches rebuilt from them (both
    pipelines), within 1 % of k N v / H over the simulated normal force."""
    name = "slide_10"
    case = load_case(CASES / f"{name}.yaml", [f"contact.normal={normal}"])
    table = geometry_table(case)
    kp = kp_tables(case, (table,), (load_profile(case, "wheel"),))
    model, _, duration = model_from_case(case, tables=table, kp=kp)
    s = case.simulation
    sim = simulate(model, duration, s.time_step, s.output_step)
    profiles = wheel_profiles(initial_profiles(case))
    for wheel, hand in _hand_volumes(case, sim, name).items():
        for pipeline in ("jendel", "persson"):
            wear = wear_of(case, sim, profiles, pipeline, kp=kp)
            assert wear.pressure == "kp"
            assert wear.volume[wheel] == pytest.approx(hand, rel=0.01), (pipeline, wheel)


@pytest.mark.parametrize("normal", ["kp", "elastic_strips"])
def test_run_with_non_hertzian_contact_writes_its_steps(tmp_path, normal):
    """``wearsim run`` with ``contact.normal: kp`` or ``elastic_strips`` on R500 (two 280 m
    steps): the file has both steps, the wear was computed on the patches (pressure "kp"),
    and the outer wheels wore tens of mm³ each in the second step (measured 26 mm³ with
    Kik-Piotrowski)."""
    case = load_case(CASES / "r500.yaml", [f"contact.normal={normal}", "run.steps=2"])
    path = tmp_path / "kp.h5"
    run_case(case, path)
    assert completed_steps(path) == [1, 2]
    with h5py.File(path) as f:
        step = f["steps/0002/wear"]
        assert step.attrs["pressure"] == "kp"
        outer = float(step.attrs["volume_outer"])
        # the two groups' tables (outer and inner wheelsets), both wheels, every node and
        # approach; on profiles this new hardly any unsettled (none on the new profiles,
        # tests/contact/test_elastic_strips.py; 2 of 19 232 after the first step's wear)
        positions = int(f["steps/0002"].attrs["contact_positions"])
        unsettled = int(f["steps/0002"].attrs["contact_unsettled"])
        # the wear rebuilds the patches of every loaded wheel at every sample: eight wheels
        # on R500 at floor(280 m / 2π 0.46 m) = 96 samples (Jendel's L_sample)
        rebuilt = int(f["steps/0002"].attrs["wear_patches"])
        failed = int(f["steps/0002"].attrs["wear_unsettled"])
    assert outer > 1e-8  # m³ per wheel
    assert positions > 0 and positions % 16 == 0 and unsettled <= positions // 1000
    assert rebuilt == 8 * 96 and failed == 0


@pytest.fixture(scope="module")
def r500():
    return _simulation("r500")


def test_volume_bookkeeping(r500):
    """Depth on rings 2π r(y) equals the Archard volume within 0.5 % for Jendel and for
    Persson with volume-conserving binning; the change of faithful Stat2 is reported."""
    case, sim = r500
    profiles = wheel_profiles(initial_profiles(case))
    jendel = wear_of(case, sim, profiles, "jendel")
    conserving = load_case(CASES / "r500.yaml", ["wear.conserve_volume=true",
                                                 "wear.ring_area_from_radius=true"])
    persson = wear_of(conserving, sim, profiles, "persson")
    ring_r = load_case(CASES / "r500.yaml", ["wear.ring_area_from_radius=true"])
    faithful_stat2 = wear_of(ring_r, sim, profiles, "persson")
    for wheel in ("111l", "111r", "121l", "122r"):
        for result in (jendel, persson):
            assert result.volume[wheel] == pytest.approx(result.archard_volume[wheel],
                                                         rel=5e-3), (result.model, wheel)
    change = faithful_stat2.group_volume["outer"] / persson.group_volume["outer"] - 1
    print(f"\nfaithful Stat2 changes the outer worn volume by {100 * change:+.3f} %")
    assert abs(change) < 0.05


def test_shape_tangent_r1000_r500():
    """Tangent: tread wear only, far less than the curves; R500: the outer wheels wear most at
    the flange; R1000: flange-side wear far above tangent (one 280 m step each, Jendel, the
    defaults); the outer volume ordered tangent < R1000 < R500, as in the original study
    (R500 about twice R1000; the ratio and each wear-map region's share are printed).

    The pressure is Hertz's (wear.pressure = hertz, docs/methods.md §7). R1000's leading outer
    wheel runs on its flange root (Hertz peak about 2.4 GPa, above 0.8 H = 2.08 GPa), so most
    of R1000's wear is still in the seizure region k1 (printed); with the parabolic bound's
    pressure, a third higher, R1000 wore more than R500.
    """
    results = {}
    for name in ("tangent", "r1000", "r500"):
        case = load_case(CASES / f"{name}.yaml")
        results[name] = wear_step(case, 1, initial_profiles(case))
    y = results["r500"].y
    tangent = results["tangent"]
    for wheel in ("111l", "111r", "122l", "122r", "112l", "121r"):
        d = tangent.depth[wheel]
        assert d[y >= FLANGE].max() <= 1e-3 * d.max(), wheel
    v = {name: r.volume["outer"] for name, r in results.items()}
    print("\nworn volume per outer wheel, one step:", {k: f"{x:.3e} m3" for k, x in v.items()})
    print(f"R500 / R1000 = {v['r500'] / v['r1000']:.2f} (the original study: about 2)")
    for name, r in results.items():
        share = r.region_volume["outer"] / r.region_volume["outer"].sum()
        print(f"{name} outer, share of k1..k4:", " ".join(f"{100 * x:.1f} %" for x in share))
        assert r.pressure == "hertz"
        assert r.region_volume["outer"].sum() == pytest.approx(r.archard_volume["outer"],
                                                               rel=1e-9)
    assert v["tangent"] < 0.01 * v["r1000"] < v["r1000"] < v["r500"]
    for name in ("r1000", "r500"):
        outer = results[name].depth["outer"]
        assert y[np.argmax(outer)] >= FLANGE, name  # deepest on the flange side
    # the leading outer wheel (left in a right-hand curve) wears at its flange
    for name in ("r1000", "r500"):
        d = results[name].depth["111l"]
        assert d[y >= FLANGE].sum() > 10 * d[y < FLANGE].sum(), name


def _datasets(path: Path) -> dict[str, np.ndarray]:
    out = {}
    with h5py.File(path) as f:
        def take(name, obj):
            if isinstance(obj, h5py.Dataset) and name.startswith("steps/"):
                out[name] = obj[()]
        f.visititems(take)
    return out


def test_resumed_run_gives_identical_numbers(tmp_path):
    case = load_case(CASES / "r500.yaml", ["run.steps=3"])
    whole = run_case(case, tmp_path / "whole.h5")
    first = run_case(load_case(CASES / "r500.yaml", ["run.steps=1"]), tmp_path / "part.h5")
    assert completed_steps(first) == [1]
    run_case(case, first, resume=True)
    a, b = _datasets(whole), _datasets(first)
    assert a.keys() == b.keys() and len(a) > 20
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_resumed_robust_run_rebuilds_the_steps_it_may_retake(tmp_path):
    """Robust steps: a resumed run simulates its last steps again (it may still retake
    them, run.step_lookback) and gives the whole run's numbers."""
    robust = ["run.step_length=robust", "run.step_first=100", "run.step_min=50"]
    case = load_case(CASES / "r500.yaml", [*robust, "run.steps=3"])
    whole = run_case(case, tmp_path / "whole.h5")
    first = run_case(load_case(CASES / "r500.yaml", [*robust, "run.steps=2"]),
                     tmp_path / "part.h5")
    run_case(case, first, resume=True)
    a, b = _datasets(whole), _datasets(first)
    assert a.keys() == b.keys() and len(a) > 20
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_the_approach_of_robust_steps_is_stored_for_a_resumed_run(tmp_path, monkeypatch):
    """Each step stores the approach to a retake's jump in force after it (NaN: none), and
    a resumed run reads it back (docs/methods.md §10)."""
    import wearsim.study.runner as runner
    from wearsim.results.runfile import read_last_steps
    from wearsim.study.stepping import Approach

    robust = ["run.step_length=robust", "run.step_first=100", "run.steps=2"]
    plain = run_case(load_case(CASES / "r500.yaml", robust), tmp_path / "plain.h5")
    assert all(np.isnan(s.approach_until) and np.isnan(s.approach_floor)
               for s in read_last_steps(plain, 2))
    monkeypatch.setattr(runner, "_approach_after", lambda *a: Approach(5.0e6, 2.0e3, True))
    held = run_case(load_case(CASES / "r500.yaml", robust), tmp_path / "held.h5")
    stored = read_last_steps(held, 2)
    assert [(s.approach_until, s.approach_floor, s.approach_engaged) for s in stored] == [
        (5.0e6, 2.0e3, 1)] * 2
    assert runner._stored_approach(stored) == Approach(5.0e6, 2.0e3, True)


def test_killed_run_keeps_its_completed_steps_and_resumes(tmp_path):
    """SIGKILL in the middle of a run: the file holds the steps written before it (in
    batches, wearsim.results.writer), readable; no temporary file is mistaken for a
    result; --resume completes it."""
    out = tmp_path / "killed.h5"
    cmd = [sys.executable, "-m", "wearsim.cli", "run", str(CASES / "tangent.yaml"), "-o",
           str(out), "--set", "run.steps=12", "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 120
    while time.time() < deadline:
        if out.exists():
            try:
                if len(completed_steps(out)) >= 2:
                    break
            except OSError:
                pass  # the file is being replaced
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    steps = completed_steps(out)
    assert 2 <= len(steps) < 12 and steps == list(range(1, len(steps) + 1))
    with h5py.File(out) as f:
        assert f[f"steps/{steps[-1]:04d}/wear/depth_outer"].shape[0] > 100
    result = subprocess.run([*cmd, "--resume"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert completed_steps(out) == list(range(1, 13))


def test_layout_and_no_silent_overwrite(tmp_path, capsys):
    from wearsim.cli import main

    out = tmp_path / "r.h5"
    args = ["run", str(CASES / "tangent.yaml"), "-o", str(out), "--quiet"]
    main_exit = _exit(main, args)
    assert main_exit == 0
    with h5py.File(out) as f:
        w = f["steps/0001/wear"]
        assert w["y"].attrs["unit"] == "m"
        assert w["depth_outer"].shape == w["depth_inner"].shape == w["y"].shape
        assert w.attrs["volume_outer"] > 0 and w.attrs["volume_inner"] > 0
        # the wear-map pressure and Archard's volume per region k1..k4, per group and wheel
        assert w.attrs["pressure"] == "hertz" == f["parameters"].attrs["wear.pressure"]
        regions = w["regions"]
        assert list(regions.attrs["regions"]) == ["k1", "k2", "k3", "k4"]
        for key in ("outer", "inner", "111l", "122r"):
            assert regions[key].shape == (4,) and regions[key].attrs["unit"] == "m^3"
        assert regions["outer"][()].sum() == pytest.approx(w.attrs["archard_volume_outer"],
                                                           rel=1e-9)
        h = f["steps/0001/history"]
        assert h["time"].attrs["unit"] == "s" and h["distance"].shape == h["time"].shape
        assert h["111l/N"].ndim == 2
        assert f.attrs["software"].startswith("wearsim ")
        # what made the numbers: the libraries whose last digits steer a long run's path
        assert f"numpy {np.__version__}" in f.attrs["environment"]
        assert "numba " in f.attrs["environment"] and "Python 3." in f.attrs["environment"]
        assert "wear.m" in f["parameters"].attrs and f["parameters"].attrs["wear.m"] == 50
        assert "track" in f["case"].attrs["yaml"]
        m = f["steps/0001/metrics"]
        assert abs(m.attrs["Sh_outer"] - 0.028) < 1e-4 and m["conicity_outer"].shape[0] > 1
    before = out.stat().st_mtime_ns
    assert _exit(main, args) == 2
    assert "exists" in capsys.readouterr().err and out.stat().st_mtime_ns == before
    assert _exit(main, [*args, "--force"]) == 0


def test_step_scaled_to_the_deepest_wear(tmp_path):
    case = load_case(CASES / "r500.yaml", ["run.step_length=max_depth", "run.max_depth=1e-4"])
    step = wear_step(case, 1, initial_profiles(case))
    deepest = max(step.depth["outer"].max(), step.depth["inner"].max())
    assert deepest == pytest.approx(1e-4, rel=1e-9)
    assert step.distance > 280.0 * 10  # 0.1 mm takes far more than one pass
    # the worn flange is thinner: Sd falls, qR falls on the outer wheels
    assert step.metrics["outer"].sd < 0.0325 - 1e-5


def _exit(main, args) -> int:
    try:
        main(args)
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


def test_step_without_wear_cannot_be_scaled_to_a_depth():
    from wearsim.errors import PhysicsError
    from wearsim.study.stepping import step_choice

    case = load_case(CASES / "tangent.yaml", ["run.step_length=max_depth"])
    y = np.linspace(-0.04, 0.04, 81)
    none = {"outer": np.zeros_like(y), "inner": np.zeros_like(y)}
    with pytest.raises(PhysicsError, match="no wear"):
        step_choice(case.run, 280.0, y, none, initial_profiles(case))


def test_a_physics_failure_leaves_the_completed_steps_and_says_why(tmp_path, monkeypatch):
    """A run whose second step fails on its physics keeps its first step, and its run end
    names the failure and the distance reached (the message is the failing step's own)."""
    import wearsim.study.runner as runner
    from wearsim.errors import PhysicsError
    from wearsim.results.runfile import read_run_end, step_distances

    def failing(case, index, *args, **kwargs):
        if index == 2:
            raise PhysicsError("loss of wheel-rail contact", time=1.5, position=42.0,
                               wheel="111r")
        return wear_step(case, index, *args, **kwargs)

    monkeypatch.setattr(runner, "wear_step", failing)
    case = load_case(CASES / "tangent.yaml", ["run.steps=3"])
    with pytest.raises(PhysicsError, match=r"wheel 111r \(after 0\.3 km\)"):
        run_case(case, tmp_path / "f.h5")
    assert completed_steps(tmp_path / "f.h5") == [1]
    end = read_run_end(tmp_path / "f.h5")
    assert end["stopped_by"] == ("physics failure in step 2: loss of wheel-rail contact, "
                                 "t = 1.5000 s, s = 42.000 m, wheel 111r")
    assert end["distance"] == pytest.approx(step_distances(tmp_path / "f.h5")[0])
    assert np.isnan(end["reprofiling_distance"]) and not end["limit"]


def test_a_physics_failure_before_the_first_step_of_a_resume_keeps_the_file(tmp_path,
                                                                             monkeypatch):
    """A resumed run that fails before its next step (here in the tables of the resumed
    profiles) ends with the physics failure, and its file keeps its step and run end."""
    import wearsim.study.runner as runner
    from wearsim.errors import PhysicsError
    from wearsim.results.runfile import read_run_end

    path = run_case(load_case(CASES / "tangent.yaml", ["run.steps=1"]), tmp_path / "r.h5")

    def failing(*args, **kwargs):
        raise PhysicsError("no contact found", wheel="111l")

    monkeypatch.setattr(runner, "section_tables", failing)
    with pytest.raises(PhysicsError, match="no contact found, wheel 111l"):
        run_case(load_case(CASES / "tangent.yaml", ["run.steps=2"]), path, resume=True)
    assert completed_steps(path) == [1]
    assert read_run_end(path)["stopped_by"] == "run.steps"


def _history_names(path):
    with h5py.File(path) as f:
        return {k: sorted(n for n in g if n.startswith("history")) for k, g in f["steps"].items()}


def test_keep_history_last_or_none_keeps_the_wear_and_a_small_file(tmp_path):
    """``run.keep_history``: the same wear numbers as with every history; ``last`` keeps the
    last step's histories only and the file reuses most of the deleted ones' space; ``none``
    keeps none."""
    files = {}
    for keep in ("all", "last", "none"):
        case = load_case(CASES / "tangent.yaml", ["run.steps=3", f"run.keep_history={keep}"])
        files[keep] = run_case(case, tmp_path / f"{keep}.h5")
    assert _history_names(files["all"]) == {k: ["history"] for k in ("0001", "0002", "0003")}
    assert _history_names(files["last"]) == {"0001": [], "0002": [], "0003": ["history"]}
    assert _history_names(files["none"]) == {"0001": [], "0002": [], "0003": []}
    size = {k: p.stat().st_size for k, p in files.items()}
    one_history = (size["all"] - size["none"]) / 3
    assert size["last"] < size["none"] + 1.5 * one_history
    with h5py.File(files["all"]) as a, h5py.File(files["last"]) as b:
        for step in ("0001", "0003"):
            for name in ("depth_outer", "depth_inner"):
                assert np.array_equal(a[f"steps/{step}/wear/{name}"][()],
                                      b[f"steps/{step}/wear/{name}"][()])


def test_keep_history_last_writes_the_last_completed_step_when_a_run_is_interrupted(tmp_path):
    """``keep_history: last`` writes the histories once, when the run ends: a run
    interrupted after its second step (Ctrl-C in ``report``) has them for that step, and
    they are those of the same step in a run that keeps every history."""
    case = load_case(CASES / "tangent.yaml", ["run.steps=3", "run.keep_history=last"])

    def stop_after_two(step, seconds):
        if step.index == 2:
            raise KeyboardInterrupt

    path = tmp_path / "last.h5"
    with pytest.raises(KeyboardInterrupt):
        run_case(case, path, report=stop_after_two)
    assert _history_names(path) == {"0001": [], "0002": ["history"]}
    every = run_case(load_case(CASES / "tangent.yaml", ["run.steps=2"]), tmp_path / "all.h5")
    with h5py.File(path) as a, h5py.File(every) as b:
        for name in ("time", "wheelsets/y"):
            assert np.array_equal(a[f"steps/0002/history/{name}"][()],
                                  b[f"steps/0002/history/{name}"][()])


def test_sections_in_parallel_give_the_serial_numbers():
    """Two track sections simulated in two processes: bit for bit the numbers of the same
    step simulated one section after the other (the sections are independent)."""
    from wearsim.study.runner import section_pool, section_workers

    case = load_case(CASES / "two_sections.yaml", ["run.workers=2"])
    assert section_workers(case) == 2
    profiles = initial_profiles(case)
    serial = wear_step(case, 1, profiles)
    with section_pool(case) as pool:
        assert pool is not None
        parallel = wear_step(case, 1, profiles, pool=pool)
    assert serial.volume == parallel.volume and serial.distance == parallel.distance
    for key, depth in serial.depth.items():
        assert np.array_equal(depth, parallel.depth[key]), key
    for group, conicity in serial.conicity.items():  # of the tables built in the pool
        assert np.array_equal(conicity, parallel.conicity[group], equal_nan=True), group
    for a, b in zip(serial.sections, parallel.sections, strict=True):
        assert np.array_equal(a.simulation.points, b.simulation.points, equal_nan=True)
    # the sections differ (R500 and R1000), so the check above compares two distinct runs
    assert not np.allclose(serial.sections[0].wear.volume["111l"],
                           serial.sections[1].wear.volume["111l"])


def test_network_sections_go_to_the_pool_longest_first():
    """The sections of a step are handed to the pool longest simulation first (so that two
    cores end together: 1.8 times the serial speed on the network, benchmarks/wear.py) and
    summed in section order. The network's longest simulation is the R300 curve (300 m,
    transitions included, at 75 km/h: 14.4 s; cases/network.yaml), its shortest the 200 m
    of tangent track at 140 km/h (5.1 s)."""
    from concurrent.futures import Future

    from wearsim.study.runner import longest_first, simulate_and_wear

    class RecordingPool:  # runs each job at once, in this process, and notes its section
        def __init__(self):
            self.sections = []

        def submit(self, function, *args):
            if function is simulate_and_wear:
                self.sections.append(args[2])
            future = Future()
            future.set_result(function(*args))
            return future

    case = load_case(CASES / "network.yaml", ["run.workers=2"])
    order = longest_first(case)
    assert sorted(order) == list(range(len(case.track)))
    assert case.track[order[0]].radius == 300.0 and order[-1] == 0
    pool = RecordingPool()
    profiles = initial_profiles(case)
    step = wear_step(case, 1, profiles, pool=pool)
    assert pool.sections == order
    assert [r.section for r in step.sections] == list(range(len(case.track)))


def test_sections_on_the_same_tables_share_their_kernel_tables():
    """The network's sections place the wheelset alike, so they share one set of contact
    tables (section_tables) and one packed kernel contact (step_contact), made once per
    step; packed in a pool or here, the arrays are the same."""
    from concurrent.futures import Future

    from wearsim.study.runner import section_tables, step_contact

    class InlinePool:
        def submit(self, function, *args):
            future = Future()
            future.set_result(function(*args))
            return future

    case = load_case(CASES / "network.yaml", [])
    profiles = initial_profiles(case)
    profiles["inner"] = dataclasses.replace(profiles["inner"])  # a distinct object: two tables
    tables = section_tables(case, profiles)
    here, pooled = step_contact(case, tables, profiles), step_contact(case, tables, profiles,
                                                                      InlinePool())
    assert len({id(c) for c in here.values()}) == 1
    for a, b in zip(here[0].packed.table, pooled[0].packed.table, strict=True):
        assert np.array_equal(a, b)


def test_a_run_computes_with_one_blas_thread():
    """Inside a run's section pool every loaded BLAS library (numpy's, and scipy's that the
    compiled kernels call) runs on one thread; the libraries' setting is back after it."""
    import threadpoolctl

    from wearsim.study.runner import section_pool

    def blas():
        return {d["filepath"]: d["num_threads"] for d in threadpoolctl.threadpool_info()
                if d["user_api"] == "blas"}

    with section_pool(load_case(CASES / "network.yaml", ["run.workers=1"])):
        inside = blas()
    assert inside and set(inside.values()) == {1}
    after = blas()
    assert set(after) == set(inside)
    with threadpoolctl.threadpool_limits(limits=2, user_api="blas"):
        with section_pool(load_case(CASES / "network.yaml", ["run.workers=1"])):
            assert set(blas().values()) == {1}
        assert set(blas().values()) == {2}
