"""The Jendel and Persson pipelines on prescribed contact histories (hand calculations).

A synthetic simulation result isolates the pipelines from the dynamics: wheel 111l slides
over its whole patch (creepage 0.1, no spin) with a constant normal force, so Archard's law
by hand gives the worn volume k N v_slip T / H with v_slip = 0.1 V (docs/methods.md §13).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from wearsim.dynamics.model import HISTORY_FIELDS, SimulationResult
from wearsim.profiles.profile import s1002
from wearsim.wear.laws import WearMap, wear_coefficient
from wearsim.wear.pipelines import ContactMaterial, jendel_wear, persson_wear
from wearsim.wear.postprocess import Stat2Axes, ring_volume

V = 150 / 3.6
N = 5.0e4
CREEP = 0.1
F = {name: i for i, name in enumerate(HISTORY_FIELDS)}
MATERIAL = ContactMaterial(friction=0.5, shear_modulus=210e9 / 2.56, poisson_ratio=0.28)
LAW = WearMap()
AXES = Stat2Axes(Fminx=-0.045, Fmaxx=0.045, Nintx=180, Fminy=-300e-9 / 8001, Fmaxy=300e-9,
                 Ninty=4002)


def _sliding(y_wheel=0.0, duration=6.72, dt=0.01, angle=0.03):
    n = int(round(duration / dt)) + 1
    points = np.zeros((n, 4, 2, 3, len(HISTORY_FIELDS)))
    points[..., :] = np.nan
    points[..., F["N"]] = 0.0
    p = points[:, 0, 0, 0]
    p[:, F["N"]] = N
    for name, value in (("Fx", -0.5 * N), ("Fy", 0.0), ("Mz", 0.0), ("creep_x", CREEP),
                        ("creep_y", 0.0), ("spin", 0.0), ("y_wheel", y_wheel), ("y_rail", 0.0),
                        ("a", 6e-3), ("b", 5e-3), ("contact_angle", angle),
                        ("rolling_radius", 0.46)):
        p[:, F[name]] = value
    t = dt * np.arange(n)
    zeros = np.zeros((n, 4))
    return SimulationResult(time=t, distance=V * t, points=points, Y=np.zeros((n, 4, 2)),
                            Q=np.zeros((n, 4, 2)), wheelset_dy=zeros, wheelset_y=zeros,
                            wheelset_yaw=zeros,
                            wheelset_spin=zeros, bodies=np.zeros((n, 3, 4)), track_y=zeros,
                            state=np.zeros((n, 1)), unloaded=np.zeros((n, 4, 2), bool),
                            speed=V, time_step=5e-4, total_mass=1.0)


def _hand_volume(duration):
    v = CREEP * V
    return float(wear_coefficient(1e9, v, LAW)) * N * v * duration / LAW.hardness


WHEELS = dict.fromkeys(("111l", "111r", "112l", "112r", "121l", "121r", "122l", "122r"),
                       s1002())


def test_jendel_volume_and_bookkeeping():
    sim = _sliding()
    res = jendel_wear(sim, WHEELS, MATERIAL, LAW, m=50, n=50)
    duration = sim.time[-1]  # the samples cover the simulated distance
    assert res.archard_volume["111l"] == pytest.approx(_hand_volume(duration), rel=1e-3)
    # the depth on rings of radius r(y) carries Archard's volume (issue: within 0.5 %)
    assert res.volume["111l"] == pytest.approx(res.archard_volume["111l"], rel=5e-3)
    assert res.volume["111r"] == 0.0
    # the wear lies under the patch, |y| <= b cos(angle) = 5 mm, spread by the 5 mm filter;
    # symmetric without spin
    d = res.depth["111l"]
    assert np.all(d[np.abs(res.y) > 9e-3] < 1e-3 * d.max())
    np.testing.assert_allclose(d, np.interp(-res.y, res.y, d), atol=1e-3 * d.max())
    assert res.group_volume["outer"] == pytest.approx(res.volume["111l"] / 4)


@pytest.mark.parametrize("L_sample", [0.314, 2 * math.pi * 0.46])
def test_jendel_sampling_distance(L_sample):
    sim = _sliding()
    res = jendel_wear(sim, WHEELS, MATERIAL, LAW, L_sample=L_sample, m=24, n=24)
    assert res.archard_volume["111l"] == pytest.approx(_hand_volume(sim.time[-1]), rel=1e-3)


@pytest.mark.parametrize("pressure", ["hertz", "traction_bound"])
def test_pressure_options_at_full_sliding(pressure):
    """Both pipelines, both pressures: the full-sliding volume by hand (docs/methods.md §13),
    all of it in the region k4 of v = 0.1 V = 4.2 m/s; the choice is named in the result."""
    sim = _sliding(y_wheel=1e-4)
    hand = {"jendel": _hand_volume(sim.time[-1]), "persson": _hand_volume(sim.time.size * 0.01)}
    for res in (jendel_wear(sim, WHEELS, MATERIAL, LAW, m=24, n=24, pressure=pressure),
                persson_wear(sim, WHEELS, MATERIAL, LAW, AXES, pressure=pressure)):
        assert res.pressure == pressure
        assert res.archard_volume["111l"] == pytest.approx(hand[res.model], rel=1e-3)
        np.testing.assert_allclose(res.region_volume["111l"],
                                   [0.0, 0.0, 0.0, res.archard_volume["111l"]], rtol=1e-12)
        np.testing.assert_allclose(res.group_region_volume["outer"],
                                   res.region_volume["111l"] / 4, rtol=1e-12)
        assert not np.any(res.region_volume["111r"])
    with pytest.raises(ValueError, match="wear pressure"):
        jendel_wear(sim, WHEELS, MATERIAL, LAW, m=4, n=4, pressure="flat")


def test_persson_faithful_and_corrected():
    sim = _sliding(y_wheel=1e-4)
    duration = sim.time.size * 0.01  # every output step stands for one output interval
    hand = _hand_volume(duration)
    faithful = persson_wear(sim, WHEELS, MATERIAL, LAW, AXES)
    assert faithful.archard_volume["111l"] == pytest.approx(hand, rel=1e-3)
    # the whole rate sits in the one interval of the contact point (a sharp, narrow peak)
    raw = faithful.depth["111l"]
    assert np.argmax(raw) == np.argmin(np.abs(AXES.x - 1e-4))
    corrected = persson_wear(sim, WHEELS, MATERIAL, LAW, AXES, conserve_volume=True,
                             ring_area_from_radius=True, spread_over_patch=True)
    assert corrected.volume["111l"] == pytest.approx(hand, rel=5e-3)
    # spreading over the patch width makes the peak lower and wider
    assert corrected.depth["111l"].max() < 0.9 * raw.max()


def test_persson_coarse_y_axis_loses_small_rates():
    """docs/methods.md §9: too coarse a Y axis turns small wear into zero (the first interval is
    centred on zero); volume-conserving binning keeps it."""
    sim = _sliding()
    coarse = Stat2Axes(Fminx=-0.045, Fmaxx=0.045, Nintx=180, Fminy=-50e-6 / 99, Fmaxy=50e-6,
                       Ninty=51)  # intervals of 1.01e-6 m³/s centred on 0, 1.01e-6, ...
    lost = persson_wear(sim, WHEELS, MATERIAL, LAW, coarse)
    kept = persson_wear(sim, WHEELS, MATERIAL, LAW, coarse, conserve_volume=True)
    assert lost.volume["111l"] == 0.0
    assert kept.volume["111l"] > 0.0


def test_persson_ring_area_option_on_the_flange():
    """On the flange (y = 35 mm, r = r0 + 12 mm) the faithful ring area 2π r0 dx
    overestimates the depth by r/r0; with ring_area_from_radius the ring volume is exact."""
    sim = _sliding(y_wheel=0.035, angle=1.0)
    faithful = persson_wear(sim, WHEELS, MATERIAL, LAW, AXES, conserve_volume=True)
    exact = persson_wear(sim, WHEELS, MATERIAL, LAW, AXES, conserve_volume=True,
                         ring_area_from_radius=True)
    r = 0.46 + float(s1002().z_at(0.035))
    assert faithful.depth["111l"].max() / exact.depth["111l"].max() == pytest.approx(
        r / 0.46, rel=2e-3)
    r_grid = 0.46 + s1002().z_at(exact.y)
    assert ring_volume(exact.y, exact.depth["111l"], r_grid) == pytest.approx(
        exact.archard_volume["111l"], rel=5e-3)
