"""The elastic strips' normal problem (wearsim.contact.elastic_strips) against closed forms.

Oracles:
- the strip influence function h(c) = 2 ∫_0^1 sqrt(1 - t^2) asinh(c / t) dt, the integral of
  1/r weighted by a semi-elliptic strip pressure over its rectangle, by direct adaptive
  quadrature (scipy.integrate.quad), independent of the tabulated elliptic-integral form;
- Hertz's factor c = a A E* / p0: π/4 for a circle (Johnson 1985, eq. 4.23 with
  a = (3 N R / 4 E*)^(1/3)), 1 for a long line contact across the rolling direction
  (Johnson eq. 4.45: a^2 = 4 P' R / (π E*), p0 = 2 P' / (π a), so p0 = a E* / (2 R));
- Hertz's elliptical contact (wearsim.contact.hertz, complete elliptic integrals from
  scipy, itself checked against CONTACT in test_hertz.py): the strips of a quadric overlap
  o = δ - B s^2 under the rolling-direction curvature A must be Hertz's ellipse, pressure
  and load at Hertz's approach.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from wearsim.contact.elastic_strips import _c_of_ratio as c_of_ratio
from wearsim.contact.elastic_strips import _h, _solve_strips, hertz_length_factor
from wearsim.contact.hertz import hertz_ellipse

E, NU = 210e9, 0.28
E_STAR = E / (2.0 * (1.0 - NU**2))
A = 0.5 / 0.46  # a 920 mm wheel on a straight rail


@pytest.mark.parametrize("c", [1e-7, 1e-3, 0.05, 0.7, 1.0, 3.0, 40.0, 1e4, 1e8])
def test_strip_influence_function_against_quadrature(c):
    points = [min(c, 0.5)] if c < 1.0 else None
    ref = 2.0 * quad(lambda t: math.sqrt(1.0 - t * t) * math.asinh(c / t), 0.0, 1.0,
                     limit=400, points=points)[0]
    # 6e-6 at c = 1e-7 (trapezoids next to the logarithmic start), below 2e-7 elsewhere
    assert _h(c) == pytest.approx(ref, rel=1e-5)
    assert _h(-c) == pytest.approx(-ref, rel=1e-5)


def test_hertz_length_factor_limits():
    """π/4 for a circle, towards 1 for a patch much wider than long (line contact)."""
    assert c_of_ratio(1.0) == pytest.approx(math.pi / 4.0, rel=1e-4)
    assert c_of_ratio(1e-3) == pytest.approx(1.0, abs=2e-3)
    table = hertz_length_factor()
    assert np.all(np.diff(table) < 0.0)  # longer patches carry more pressure per length


def _quadric_strips(q: float, delta: float, m: int):
    B = q * A
    half = math.sqrt(delta / B)
    s = -half + (np.arange(m) + 0.5) * 2.0 * half / m
    w = np.full(m, 2.0 * half / m)
    o = delta - B * s**2
    a = np.sqrt(o * 0.5 / A)
    P = np.zeros(m)
    its = _solve_strips(s, w, o.copy(), np.full(m, A), np.zeros(m, np.int64), 1, E_STAR, a,
                        P, 1e-6)
    return B, w, a, P, its


@pytest.mark.parametrize("q", [0.05, 0.3, 1.0, 5.0, 40.0, 120.0])
@pytest.mark.parametrize("delta", [5e-5, 2e-4])
def test_quadric_overlap_gives_hertz(q, delta):
    """B/A from 0.05 (a wide tread patch) to 120 (a flange patch 20 times longer than
    wide), 20 strips: half-length, peak pressure and the approach of the load within 1.5 %,
    half-width (counted in whole loaded strips of 5-10 % of the width) within 6 %
    (measured 1.2 %, 1.1 %, 1.0 % and 4.8 %)."""
    B, w, a, P, its = _quadric_strips(q, delta, 20)
    assert 0 < its < 40
    N = float(np.sum(0.5 * math.pi * P * a * w))
    hz = hertz_ellipse(A, B, N, E, NU)
    assert a.max() == pytest.approx(float(hz.a), rel=0.015)
    assert P.max() == pytest.approx(float(hz.p0), rel=0.015)
    assert delta == pytest.approx(float(hz.approach), rel=0.015)
    assert 0.5 * w[P > 0.0].sum() == pytest.approx(float(hz.b), rel=0.06)


def test_iteration_settles_on_every_position_of_a_table():
    """S1002 on UIC60 1:40: at every other node of the contact table (Δy from -15 to
    15 mm) and each of the tables' eight approaches, the contact problems and the
    half-lengths of both passes settle. Before b ramped its edge strips in, 180 of the
    2408 like positions of the network case's table did not (the iteration cycled between
    two sets of loaded strips, b jumping by a strip); before overlapping spans were parted,
    two spans widened over the same ground made the contact problem singular here at
    Δy = 4.9 mm."""
    from wearsim.contact.elastic_strips import wheel_strips_nb
    from wearsim.contact.geometry import WheelsetOnTrack, contact_table, displacement_grid
    from wearsim.contact.nonhertz import MIN_COS, WheelOverRail, _overlap_scan
    from wearsim.profiles.profile import s1002, uic60

    wheel, rail = s1002(), uic60()
    setup = WheelsetOnTrack(rail_inclination=1 / 40)
    table = contact_table((wheel, wheel), (rail, rail), setup, displacement_grid(dy_max=0.015))
    over = WheelOverRail(wheel, rail, setup, 1)
    args = (over.y_scan[0], over.scan_step, over.Z_scan, over.slope_scan, over.norm_scan,
            setup.running_circle_half_distance)
    unsettled, solved = [], 0
    for k in range(0, table.dy.size, 2):
        for w in (15e-6, 30e-6, 50e-6, 75e-6, 105e-6, 150e-6, 250e-6, 500e-6):
            pose = (table.dy[k], table.roll[k], table.z_axle[k] + w, over.u0, over.h, over.zr)
            o = _overlap_scan(*args, *pose, MIN_COS)
            runs, _, _, _, settled = wheel_strips_nb(o, *args, *pose, E_STAR, 20)
            solved += runs > 0
            if not settled:
                unsettled.append((round(table.dy[k] * 1e3, 2), w))
    assert solved > 2000
    assert unsettled == []


def test_a_table_counts_the_positions_that_did_not_settle():
    """On the outer profile of a long network run (tests/data/profiles, an input written by
    wearsim, not a reference) a few of a table's positions do not settle; the table's count
    is the one a separate pass over the same positions finds with the solver's own flag
    (the right wheel's, doubled: like wheels on like rails mirror it)."""
    from reference_data import DATA

    from wearsim.contact.elastic_strips import wheel_strips_nb
    from wearsim.contact.geometry import WheelsetOnTrack, contact_table, displacement_grid
    from wearsim.contact.kp_tables import kp_table
    from wearsim.contact.nonhertz import MIN_COS, WheelOverRail, _overlap_scan
    from wearsim.contact.patch_search import ELASTIC_STRIPS
    from wearsim.profiles.files import read_profile
    from wearsim.profiles.profile import uic60

    wheel = read_profile(DATA / "profiles" / "s1002_worn_network_elastic_11291km_outer.csv",
                         "wheel")
    rail, setup = uic60(), WheelsetOnTrack(rail_inclination=1 / 40)
    table = contact_table((wheel, wheel), (rail, rail), setup, displacement_grid(dy_max=0.015))
    kp = kp_table(table, (wheel, wheel), (rail, rail), youngs_modulus=E, poisson_ratio=NU,
                  epsilon=ELASTIC_STRIPS)
    over = WheelOverRail(wheel, rail, setup, 1)
    args = (over.y_scan[0], over.scan_step, over.Z_scan, over.slope_scan, over.norm_scan,
            setup.running_circle_half_distance)
    recount = 0
    for k in range(table.dy.size):
        for w in kp.approach:
            pose = (table.dy[k], table.roll[k], table.z_axle[k] + w, over.u0, over.h, over.zr)
            o = _overlap_scan(*args, *pose, MIN_COS)
            recount += not wheel_strips_nb(o, *args, *pose, kp.e_star, kp.m)[4]
    assert kp.positions == 2 * table.dy.size * 8
    assert recount > 0 and kp.unsettled == 2 * recount


def test_contact_problem_solves_by_active_sets_and_reports_a_singular_set():
    """The linear complementarity problem on two strips, by hand: with K = [[2, 1], [1, 2]]
    and overlaps o = (1, -1) the second strip does not penetrate, P = (0.5, 0) and its gap
    K P - o = (0, 1.5) is open; a singular set (K = 0) is reported, not raised."""
    from wearsim.contact.elastic_strips import _active_set

    K = np.array([[2.0, 1.0], [1.0, 2.0]])
    o = np.array([1.0, -1.0])
    active, P = np.array([True, True]), np.zeros(2)
    assert _active_set(K, o, active, P)
    np.testing.assert_allclose(P, [0.5, 0.0])
    np.testing.assert_array_equal(active, [True, False])
    # both penetrate: P = K^-1 o exactly
    o2 = np.array([1.0, 2.0])
    active, P = np.array([True, True]), np.zeros(2)
    assert _active_set(K, o2, active, P)
    np.testing.assert_allclose(P, np.linalg.solve(K, o2))
    assert not _active_set(np.zeros((2, 2)), o2, np.array([True, True]), np.zeros(2))
