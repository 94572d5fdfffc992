"""Vehicle-track dynamics (issue 4 acceptance checks).

Oracles, all independent of the time integration:
- symmetry of the ideal tangent track and of left/right curves (exact);
- Newton's second law for the whole vehicle in a steady curve: the lateral track forces
  balance M (V^2/R cos(phi) - g sin(phi)) (to first order M (V^2/R - g h / (2 b0)));
- a steady-state curving solution obtained directly from the equations of motion with
  every acceleration set to zero (scipy.optimize.root), not by time stepping;
- Klingel's kinematic wavelength 2 pi sqrt(r0 b0 / lambda) of a free conical wheelset
  (Klingel 1883; e.g. Wickens, Fundamentals of Rail Vehicle Dynamics, 2003, ch. 1);
- docs/methods.md §4's linearised creepages of a conical wheelset.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from reference_data import REPO_ROOT

from wearsim.dynamics import model as D
from wearsim.dynamics.track import DesignLine
from wearsim.dynamics.vehicle import GRAVITY, load_vehicle
from wearsim.errors import InputError, PhysicsError

COACH = REPO_ROOT / "cases" / "coach.yaml"
V150 = 150 / 3.6


@pytest.fixture(scope="module")
def coach():
    return load_vehicle(COACH)


@pytest.fixture(scope="module")
def s1002_table():
    """S1002 on UIC60 1:30, standard gauge (docs/methods.md §2), from the geometry module."""
    from wearsim.contact.geometry import WheelsetOnTrack, contact_table, displacement_grid
    from wearsim.profiles.profile import s1002, uic60

    w, r = s1002(), uic60()
    return contact_table((w, w), (r, r), WheelsetOnTrack(rail_inclination=1 / 30),
                         displacement_grid(0.015, 5e-5))


def r500(direction: str = "right") -> DesignLine:
    return DesignLine(radius=500.0, cant=0.15, length=280.0, lead_in=20.0, transition_in=50.0,
                      transition_out=50.0, lead_out=10.0, direction=direction)


@pytest.fixture(scope="module")
def r500_run(coach, s1002_table):
    model = D.build_model(coach, s1002_table, r500(), V150, friction=0.5)
    return model, D.simulate(model, 6.72, 5e-4, 0.01)


def _circular_window(res: D.SimulationResult, coach) -> np.ndarray:
    """Output steps with the whole vehicle in the circular part (120..220 m) after 10 m."""
    half = coach.carbody.semi_bogie_spacing + coach.bogie.semi_wheelbase
    return (res.distance - half >= 130.0) & (res.distance + half <= 220.0)


def _lateral_track_force(res: D.SimulationResult) -> np.ndarray:
    """Sum over the 8 wheels of the lateral force from the rails, + to the right (N)."""
    sigma = np.array([-1.0, 1.0])
    return np.sum(-sigma[None, None, :] * res.Y, axis=(1, 2))


def test_tangent_ideal_track_no_drift_left_right_symmetric(coach, s1002_table):
    model = D.build_model(coach, s1002_table, DesignLine(radius=None, cant=0.0, length=280.0),
                          V150)
    res = D.simulate(model, 2.0, 5e-4, 0.01)
    assert np.max(np.abs(res.wheelset_y)) < 1e-9
    assert np.max(np.abs(res.wheelset_yaw)) < 1e-9
    assert np.max(np.abs(res.bodies[..., 0])) < 1e-9
    # left and right wheels carry the same load and mirror-image lateral forces
    np.testing.assert_allclose(res.Q[..., 0], res.Q[..., 1], rtol=1e-9)
    np.testing.assert_allclose(res.Y[..., 0], res.Y[..., 1], rtol=1e-9, atol=1e-6)
    # total wheel load = vehicle weight
    np.testing.assert_allclose(res.Q.sum(axis=(1, 2)), coach.total_mass * GRAVITY, rtol=1e-6)


def test_left_curve_mirrors_right_curve(coach, s1002_table, r500_run):
    _, right = r500_run
    model = D.build_model(coach, s1002_table, r500("left"), V150, friction=0.5)
    left = D.simulate(model, 3.0, 5e-4, 0.01)
    n = left.time.size
    np.testing.assert_allclose(left.wheelset_y, -right.wheelset_y[:n], atol=2e-7)
    np.testing.assert_allclose(left.Q[..., ::-1], right.Q[:n], rtol=1e-5, atol=5.0)


def test_curve_lateral_force_balance_and_flange_contact(coach, r500_run):
    """Circular part of R 500 m, cant 150 mm, 150 km/h: sum of lateral track forces
    = M a_unb within 2 %, with a_unb = V^2/R - g h/(2 b0) (issue 4); the exact canted-frame
    form M (V^2/R cos(phi) - g sin(phi)) is met within 1 %. Leading outer wheel 111l in
    flange contact."""
    _, res = r500_run
    sel = _circular_window(res, coach)
    assert sel.sum() > 100
    force = _lateral_track_force(res)[sel].mean()
    M = coach.total_mass
    phi = math.asin(0.15 / 1.5)
    # the track forces on the vehicle point to the curve centre (+y for a right curve)
    engineering = M * (V150**2 / 500.0 - GRAVITY * 0.15 / 1.5)
    exact = M * (V150**2 / 500.0 * math.cos(phi) - GRAVITY * math.sin(phi))
    assert force == pytest.approx(engineering, rel=0.02)
    assert force == pytest.approx(exact, rel=0.01)
    # 111l: left wheel of the leading wheelset, the outer wheel of a right-hand curve
    pts = res.points[sel, 0, 0]
    loaded = pts[..., D.O_N] > 1e3
    flange = np.where(loaded, pts[..., D.O_GAM], 0.0).max(axis=1)
    assert np.all(flange > math.radians(50.0))
    # and the inner wheel of the same wheelset is on its tread
    inner = res.points[sel, 0, 1]
    assert np.nanmax(np.where(inner[..., D.O_N] > 1e3, inner[..., D.O_GAM], 0.0)) < 0.1


def test_steady_state_curving_agrees_with_time_domain(coach, r500_run):
    """The quasi-static equilibrium solved directly (all accelerations zero, root finding)
    vs the mean of the time-domain run over the circular part."""
    model, res = r500_run
    sel = _circular_window(res, coach)
    t_mid = float(res.time[sel].mean())
    x_guess = res.state[sel].mean(axis=0)
    xs, dxdt, pts, yq = D.steady_state(model, t_mid, x_guess)
    # the solution is an equilibrium of the same equations
    assert np.max(np.abs(dxdt[[5 * i + 2 for i in range(4)]])) < 1e-4  # m/s^2
    # Newton's law for the whole vehicle (independent of the time domain)
    sigma = np.array([-1.0, 1.0])
    total = np.sum(-sigma[None, :] * yq[..., 0])
    phi = math.asin(0.15 / 1.5)
    exact = coach.total_mass * (V150**2 / 500.0 * math.cos(phi) - GRAVITY * math.sin(phi))
    assert total == pytest.approx(exact, rel=2e-3)
    # wheelset positions and yaw: time-domain means within 0.1 mm and 0.1 mrad
    y_td = res.wheelset_y[sel].mean(axis=0)
    yaw_td = res.wheelset_yaw[sel].mean(axis=0)
    y_ss = xs[[5 * i for i in range(4)]]
    yaw_ss = xs[[5 * i + 1 for i in range(4)]]
    np.testing.assert_allclose(y_td, y_ss, atol=1e-4)
    np.testing.assert_allclose(yaw_td, yaw_ss, atol=1e-4)


def test_klingel_wavelength_of_a_free_conical_wheelset(coach):
    """Free wheelsets (no suspension), conicity 0.05 on knife-edge rails, 1 mm initial
    offset, 5 m/s: wavelength 2 pi sqrt(r0 b0 / lambda) = 16.51 m within 2 % (issue 4).

    Klingel's formula neglects the lateral velocity of the contact point due to the
    wheelset's roll rate (roll = -lambda y / b0, contact point r0 below the axle), which
    multiplies the lateral creepage's y_dot by (1 + lambda r0 / b0) (cf. the full
    creepage expressions of Garg & Dukkipati, Dynamics of Railway Vehicle Systems, 1984);
    with it the kinematic wavelength is 2 pi sqrt(r0 b0 (1 + lambda r0 / b0) / lambda),
    met within 0.3 %."""
    lam, r0, b0 = 0.05, 0.46, 0.75
    free = dataclasses.replace(coach, primary=dataclasses.replace(
        coach.primary, kx=0.0, ky=0.0, kz=0.0, cx=0.0, cy=0.0, cz=0.0))
    table = D.cone_table(lam, r0=r0, b0=b0)
    speed = 5.0
    model = D.build_model(free, table, DesignLine(radius=None, cant=0.0, length=100.0), speed,
                          track_stiffness=0.0)
    x0, _, _ = D.initial_state(model)
    x0[0] = 1e-3
    res = D.simulate(model, 12.0, 5e-4, 0.005, x0=x0)
    y = res.wheelset_y[:, 0]
    s = res.distance
    assert np.max(np.abs(y)) < 5e-3
    cross = np.nonzero(np.diff(np.sign(y)) != 0)[0]
    s_cross = s[cross] - y[cross] * (s[cross + 1] - s[cross]) / (y[cross + 1] - y[cross])
    assert s_cross.size >= 6
    wavelength = 2.0 * np.mean(np.diff(s_cross))
    expected = 2 * math.pi * math.sqrt(r0 * b0 / lam)
    assert wavelength == pytest.approx(expected, rel=0.02)
    with_roll = expected * math.sqrt(1.0 + lam * r0 / b0)
    assert wavelength == pytest.approx(with_roll, rel=0.003)


def test_linearised_creepages_of_a_conical_wheelset(coach):
    """docs/methods.md §4: upsilon_xi = -sigma lambda y / r0 (sigma = +1 right), upsilon_eta = -psi,
    spin = -sigma sin(gamma) / r0 in this frame (zeta into the rail), for y = 1 mm,
    psi = 1 mrad, at rest otherwise, tangent track."""
    lam, r0 = 0.05, 0.46
    model = D.build_model(coach, D.cone_table(lam, r0=r0), DesignLine(None, 0.0, 100.0), V150,
                          track_stiffness=0.0)
    x, mem_u, mem_w = D.initial_state(model)
    x[0], x[1] = 1e-3, 1e-3
    x[4] = -V150 / r0
    _, pts, _ = D.evaluate(model, 0.0, x, mem_u, mem_w, npass=3)
    gam = math.atan(lam)
    for side, sigma in ((0, -1.0), (1, 1.0)):
        p = pts[0, side, 0]
        assert p[D.O_CX] == pytest.approx(-sigma * lam * 1e-3 / r0, rel=1e-6)
        assert p[D.O_CY] == pytest.approx(-1e-3 * math.cos(gam), rel=1e-3)
        assert p[D.O_SP] == pytest.approx(-sigma * math.sin(gam) / r0, rel=1e-3)
        # Kalker's sign: a negative longitudinal creepage pushes the wheel forwards
        assert np.sign(p[D.O_FX]) == -np.sign(p[D.O_CX])


def test_converges_as_the_time_step_is_halved(coach, s1002_table):
    """Lateral transient on tangent track (2 mm initial offset of all wheelsets): the
    difference between successive halvings of the step shrinks at least by 1.8."""
    model = D.build_model(coach, s1002_table, DesignLine(None, 0.0, 280.0), V150)
    x0, _, _ = D.initial_state(model)
    for i in range(4):
        x0[5 * i] = 2e-3
    ys = [D.simulate(model, 1.5, h, 0.01, x0=x0).wheelset_y for h in (1e-3, 5e-4, 2.5e-4)]
    d1 = np.max(np.abs(ys[0] - ys[1]))
    d2 = np.max(np.abs(ys[1] - ys[2]))
    assert d2 < d1 / 1.8
    assert d2 < 2e-5


def test_deterministic(coach, s1002_table):
    model = D.build_model(coach, s1002_table, r500(), V150, friction=0.5)
    a = D.simulate(model, 1.5, 5e-4, 0.01)
    b = D.simulate(model, 1.5, 5e-4, 0.01)
    np.testing.assert_array_equal(a.state, b.state)
    np.testing.assert_array_equal(a.points, b.points)
    # running in chunks (progress display) changes nothing
    calls = []
    c = D.simulate(model, 1.5, 5e-4, 0.01, progress=calls.append)
    assert len(calls) > 10 and calls[-1] == pytest.approx(1.5)
    np.testing.assert_array_equal(a.state, c.state)
    np.testing.assert_array_equal(a.Y, c.Y)


def test_displacement_beyond_the_table_stops_with_time_position_wheel(coach):
    model = D.build_model(coach, D.cone_table(0.05, dy_max=2e-3), DesignLine(None, 0.0, 100.0),
                          V150, track_stiffness=0.0)
    x0, _, _ = D.initial_state(model)
    x0[5 * 2] = 3e-3
    with pytest.raises(PhysicsError) as info:
        D.simulate(model, 1.0, 5e-4, 0.01, x0=x0)
    err = info.value
    assert err.wheel == "121r" and err.time == 0.0 and err.position == 0.0
    assert "beyond the contact table" in str(err)


def test_bad_inputs(coach):
    model = D.build_model(coach, D.cone_table(0.05), DesignLine(None, 0.0, 100.0), V150)
    with pytest.raises(InputError, match="whole number"):
        D.simulate(model, 1.0, 3e-4, 0.01)
    with pytest.raises(InputError):
        D.build_model(coach, D.cone_table(0.05), DesignLine(None, 0.0, 100.0), -1.0)
    with pytest.raises(InputError):
        D.build_model(coach, D.cone_table(0.05), DesignLine(None, 0.0, 100.0), V150,
                      bound="square")


def test_prescribed_spin_slides_the_whole_patch(coach, s1002_table):
    """docs/methods.md §13: wheelset 1 at Omega = -(1 + 10/100) V / r0 on tangent track: the
    longitudinal creepage is about -0.1 and FASTSIM saturates, |Fx| = mu N (within 1 %),
    with the force pushing the wheel forwards (traction)."""
    r0, mu = 0.46, 0.5
    omega = -(1.10) * V150 / r0
    model = D.build_model(coach, s1002_table, DesignLine(None, 0.0, 100.0), V150, friction=mu,
                          spin={0: omega})
    res = D.simulate(model, 0.5, 5e-4, 0.01)
    assert np.all(res.wheelset_spin[:, 0] == omega)
    p = res.points[-1, 0]
    loaded = p[..., D.O_N] > 0
    assert np.all(np.abs(p[..., D.O_CX][loaded] + 0.1) < 0.01)
    np.testing.assert_allclose(p[..., D.O_FX][loaded], mu * p[..., D.O_N][loaded], rtol=0.01)
    # the free wheelsets keep rolling
    assert np.all(np.abs(res.wheelset_spin[-1, 1:] + V150 / r0) < 0.01 * V150 / r0)


def test_simulate_command_writes_the_documented_layout(tmp_path):
    """`wearsim simulate` on the shipped tangent case (shortened): fixed names and shapes."""
    import h5py
    from click.testing import CliRunner

    from wearsim.cli.simulate import command

    case = REPO_ROOT / "cases" / "tangent.yaml"
    out = tmp_path / "run.h5"
    args = [str(case), "-o", str(out), "--quiet", "--set", "track.length=20"]
    result = CliRunner().invoke(command, args)
    assert result.exit_code == 0, result.output
    assert [p.name for p in tmp_path.iterdir()] == ["run.h5"]  # no temporary file left
    with h5py.File(out) as f:
        time = f["/history/time"][:]
        n = time.size
        assert n == int(round(20 / V150 / 0.01)) + 1
        np.testing.assert_allclose(f["/history/distance"][:], V150 * time)
        assert f["/vehicle"].attrs["total_mass"] == pytest.approx(44482.0)
        for wheel in D.WHEEL_IDS:
            g = f[f"/history/{wheel}"]
            assert g["N"].shape[0] == n and g["N"].ndim == 2
            assert g["y_wheel"].shape == g["N"].shape
            assert g["Y"].shape == g["Q"].shape == (n,)
            assert np.all(g["Q"][:] > 4e4)
            assert g["N"].attrs["unit"] == "N"
            # points not in contact: N = 0 and NaN positions
            off = g["N"][:] == 0
            assert np.all(np.isnan(g["y_wheel"][:][off]))
        assert f["/history/wheelsets/y"].shape == (n, 4)
        assert f["/history/bodies/carbody/roll"].shape == (n,)
        assert f["/simulation"].attrs["integrator"] == "adaptive"  # the case default
    # an existing output is not overwritten without --force: InputError (exit status 2)
    again = CliRunner().invoke(command, args)
    assert again.exit_code != 0
    assert isinstance(again.exception, InputError) and again.exception.exit_code == 2
    assert CliRunner().invoke(command, [*args, "--force"]).exit_code == 0


def test_irregular_track_is_reproducible_and_excites_the_vehicle(coach, s1002_table):
    from wearsim.dynamics.track import make_irregularities

    line = DesignLine(None, 0.0, 60.0)
    runs = []
    for seed in (4, 4, 5):
        irr = make_irregularities(100.0, "low", seed)
        irr = D.Irregularities(s=irr.s - 20.0, lateral=irr.lateral, vertical=irr.vertical)
        model = D.build_model(coach, s1002_table, line, V150, irregularities=irr)
        runs.append(D.simulate(model, 60.0 / V150, 5e-4, 0.01))
    np.testing.assert_array_equal(runs[0].state, runs[1].state)
    assert not np.allclose(runs[0].wheelset_y, runs[2].wheelset_y)
    # the wheelsets follow the rails laterally (mm-scale alignment): some response
    assert np.max(np.abs(runs[0].wheelset_y)) > 1e-4
    assert np.max(np.abs(runs[0].bodies[:, 2, 1])) > 1e-5  # carbody bounce from the level


def test_flange_climbing_on_a_shallow_flange_is_detected(coach):
    """Analytic cone-and-flange geometry with a 45 degree flange: Nadal's limit
    (tan 45 - mu)/(1 + mu tan 45) = 0.33 at mu = 0.5 is exceeded on the leading outer
    wheel in the R 500 m curve -> PhysicsError naming wheel 111l; with a 70 degree
    flange (limit 0.95) the same run completes."""
    line = r500()
    steep = D.build_model(coach, D.cone_table(0.1, flange_clearance=6e-3,
                                              flange_angle=math.radians(70.0)),
                          line, V150, friction=0.5)
    D.simulate(steep, 6.72, 5e-4, 0.05)
    shallow = D.build_model(coach, D.cone_table(0.1, flange_clearance=6e-3,
                                                flange_angle=math.radians(45.0)),
                            line, V150, friction=0.5)
    with pytest.raises(PhysicsError, match="flange climbing") as info:
        D.simulate(shallow, 6.72, 5e-4, 0.05)
    assert info.value.wheel == "111l"
    assert 20.0 < info.value.position < 140.0  # entry transition or circular curve


def test_one_contact_table_per_wheelset(coach):
    """Four tables (e.g. worn wheels): free wheelsets with conicity 0.05 (wheelsets 1, 2)
    and 0.1 (3, 4) run at their own kinematic wavelengths: ratio
    sqrt(2 (1 + 0.05 r0/b0) / (1 + 0.1 r0/b0)) (Klingel with the roll term, see above)
    within 1 %."""
    free = dataclasses.replace(coach, primary=dataclasses.replace(
        coach.primary, kx=0.0, ky=0.0, kz=0.0, cx=0.0, cy=0.0, cz=0.0))
    low, high = D.cone_table(0.05), D.cone_table(0.1)
    model = D.build_model(free, (low, low, high, high), DesignLine(None, 0.0, 100.0), 5.0)
    x0, _, _ = D.initial_state(model)
    x0[0] = x0[10] = 1e-3
    res = D.simulate(model, 12.0, 5e-4, 0.005, x0=x0)

    def wavelength(y):
        s = res.distance
        c = np.nonzero(np.diff(np.sign(y)) != 0)[0]
        return 2.0 * np.mean(np.diff(s[c] - y[c] * (s[c + 1] - s[c]) / (y[c + 1] - y[c])))

    ratio = wavelength(res.wheelset_y[:, 0]) / wavelength(res.wheelset_y[:, 2])
    k = 0.46 / 0.75
    assert ratio == pytest.approx(math.sqrt(2.0 * (1 + 0.05 * k) / (1 + 0.1 * k)), rel=0.01)
    with pytest.raises(InputError, match="grid"):
        D.build_model(free, (low, low, high, D.cone_table(0.1, dy_step=1e-4)),
                      DesignLine(None, 0.0, 100.0), 5.0)


def test_fastrip_in_the_dynamics(coach, s1002_table):
    """With FaStrip for the creep forces the circular part of R500 still balances
    M (V^2/R cos(phi) - g sin(phi)) within 1 % (a law of motion, independent of the creep
    model), and the curving differs little from FASTSIM's (wheelset 1 within 0.1 mm)."""
    res = {}
    for method in ("fastsim", "fastrip"):
        model = D.build_model(coach, s1002_table, r500(), V150, friction=0.5, method=method,
                              m=12, n=12)
        res[method] = D.simulate(model, 6.72, 5e-4, 0.01)
    sel = _circular_window(res["fastrip"], coach)
    phi = math.asin(0.15 / 1.5)
    exact = coach.total_mass * (V150**2 / 500.0 * math.cos(phi) - GRAVITY * math.sin(phi))
    assert _lateral_track_force(res["fastrip"])[sel].mean() == pytest.approx(exact, rel=0.01)
    y = {k: r.wheelset_y[sel, 0].mean() for k, r in res.items()}
    assert abs(y["fastrip"] - y["fastsim"]) < 1e-4
