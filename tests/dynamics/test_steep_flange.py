"""A steep worn flange: the rigid contact table steps, the dynamics runs through it
(docs/methods.md §4, "Smoothed slopes").

The profile is the outer wheels' after 81.6 km of the 40-step R500 prediction with
Kik-Piotrowski contact (``tests/data/profiles/s1002_worn_r500_kp_81km.csv``); the next step
stopped with a loss of contact (wheel 122r, s = 236 m) while the wheelset's vertical and
roll velocities still came from the rigid lift and roll node by node. Expected values are
facts of the rigid wheelset's kinematics (two contacts) and the physical bound of the
non-Hertzian contact issue (no impacts: Q at most 1.5 times its mean), not earlier output.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from reference_data import DATA, REPO_ROOT

from wearsim.contact.geometry import WheelsetOnTrack, contact_table, displacement_grid
from wearsim.contact.kp_tables import kp_table
from wearsim.dynamics import model as D
from wearsim.dynamics.tables import kinematic_slopes
from wearsim.dynamics.track import DesignLine
from wearsim.dynamics.vehicle import load_vehicle
from wearsim.profiles.files import read_profile
from wearsim.profiles.profile import uic60

E, NU = 210e9, 0.28
V150 = 150.0 / 3.6


@pytest.fixture(scope="module")
def worn():
    """The worn wheel's rigid contact table on UIC60 1:30 (both wheels worn alike)."""
    wheel = read_profile(DATA / "profiles" / "s1002_worn_r500_kp_81km.csv", "wheel")
    rail = uic60()
    setup = WheelsetOnTrack(rail_inclination=1 / 30)
    table = contact_table((wheel, wheel), (rail, rail), setup, displacement_grid(0.015, 5e-5))
    return wheel, rail, table


def _rigid_determinant(t, k):
    """D = L - (r_l tan(gamma_l) + r_r tan(gamma_r)) of the two contacts carrying the
    wheelset at node k (L the lateral distance between them; each wheel's point of least
    separation). The rigid wheelset's roll per lateral displacement is proportional to
    (tan(gamma_l) + tan(gamma_r)) / D: rolling about one wheel moves the other's contact
    sideways by r dphi, which on a steep flange undoes its rise as D goes to 0."""
    pts = []
    for sd in (0, 1):
        p = int(np.argmin(np.where(t.active[sd, :, k], t.separation[sd, :, k], np.inf)))
        pts.append((t.y_track[sd, p, k], t.contact_angle[sd, p, k], t.rolling_radius[sd, p, k]))
    (yl, gl, rl), (yr, gr, rr) = pts
    length = yr - yl
    return length - (rl * math.tan(gl) + rr * math.tan(gr)), length


def test_the_rigid_table_folds_where_the_flange_is_near_the_rigid_singularity(worn):
    """The worn table's lift steps by more than 1 mm between two nodes 0.05 mm apart, from
    a contact whose D is below 5 % of L (measured 4.4 %, at 71.6°) to the flange root; the
    smoothed slopes the dynamics reads (a Gaussian of 0.1 mm) stay below half the step's
    slope."""
    _, _, t = worn
    step = np.abs(np.diff(t.lift))
    k = int(np.argmax(step))
    assert step[k] > 1e-3
    steep = k if t.lift[k] > t.lift[k + 1] else k + 1
    d, length = _rigid_determinant(t, steep)
    assert 0.0 < d < 0.05 * length
    slope = kinematic_slopes(t.lift, t.roll, 5e-5)
    assert np.max(np.abs(slope[0])) < 0.5 * step[k] / 5e-5  # measured 10.8 against 31.7


def test_r500_runs_through_the_fold_without_impacts(worn):
    """R500, 150 km/h, Kik-Piotrowski contact, every wheel worn so: the pass completes (it
    stopped with a loss of contact before) and no wheel's largest load in the circular
    curve exceeds 1.5 times its mean (measured: 1.2)."""
    wheel, rail, table = worn
    coach = load_vehicle(REPO_ROOT / "cases" / "coach.yaml")
    kp = kp_table(table, (wheel, wheel), (rail, rail), youngs_modulus=E, poisson_ratio=NU)
    line = DesignLine(radius=500.0, cant=0.15, length=280.0, lead_in=20.0, transition_in=50.0,
                      transition_out=50.0, lead_out=10.0, direction="right")
    model = D.build_model(coach, table, line, V150, friction=0.5, m=12, n=12, kp=kp)
    res = D.simulate(model, 280.0 / V150, 5e-4, 0.01)
    half = coach.carbody.semi_bogie_spacing + coach.bogie.semi_wheelbase
    sel = (res.distance - half >= 130.0) & (res.distance + half <= 220.0)
    Q = res.Q[sel]
    assert np.all(Q.max(axis=0) < 1.5 * Q.mean(axis=0))


def test_smoothed_slopes_keep_the_rise_and_bound_a_fold():
    """A rigid lift that steps by 2.6 mm between two nodes 0.05 mm apart (a folded rigid
    solution): the smoothed slope still integrates to the step, and its peak is bounded by
    step / (sqrt(2 pi) sigma) (the Gaussian's height), not by step / node spacing."""
    ddy = 5e-5
    y = ddy * np.arange(-200, 201)
    lift = np.where(y > 0.0, 2.6e-3, 0.0)
    roll = lift / 1.5
    s = kinematic_slopes(lift, roll, ddy)
    assert abs(np.sum(s[0]) * ddy - 2.6e-3) < 1e-9
    assert abs(np.sum(s[1]) * ddy - 2.6e-3 / 1.5) < 1e-9
    bound = 2.6e-3 / (math.sqrt(2.0 * math.pi) * 1e-4)
    assert np.max(s[0]) <= 1.01 * bound
    # a smooth lift keeps its slope: conicity 0.2 and a parabola
    s = kinematic_slopes(0.2 * y + 5.0 * y**2, 0.0 * y, ddy)
    inner = slice(20, -20)
    assert np.allclose(s[0][inner], 0.2 + 10.0 * y[inner], atol=1e-9)
