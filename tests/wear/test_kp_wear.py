"""Archard and USFD wear on non-Hertzian patches rebuilt from the tables (contact.normal: kp and
elastic_strips).

Oracles:
- full sliding (the hand calculation of docs/methods.md §13): every cell slides at V ξ, so
  the volume rate is Archard's k N V ξ / H whatever the patch's shape;
- the strips' depths per passage and the volume rate are the same wear: Σ depth_i
  width_i = rate / V (a ring's volume per passage over 2π r);
- the patch search (wearsim.contact.nonhertz) at the same wheel position: the rebuilt
  patch lies on the wheel where the search puts it.
"""

from __future__ import annotations

import numpy as np
import pytest

from wearsim.contact.elastic_strips import ELASTIC_STRIPS
from wearsim.contact.geometry import WheelsetOnTrack, contact_table, displacement_grid
from wearsim.contact.kp_tables import kp_approach_nb, kp_table
from wearsim.contact.nonhertz import EPSILON, WheelOverRail
from wearsim.contact.patch_search import wheel_patches
from wearsim.conventions import WHEEL_IDS
from wearsim.dynamics.model import HISTORY_FIELDS, SimulationResult
from wearsim.profiles.profile import s1002, uic60
from wearsim.wear.laws import WearMap
from wearsim.wear.pipelines import (
    ContactMaterial,
    KPContacts,
    jendel_wear,
    kp_contact_wear,
    persson_wear,
)
from wearsim.wear.postprocess import Stat2Axes

E, NU = 210e9, 0.28
MATERIAL = ContactMaterial(friction=0.3, shear_modulus=E / 2.56, poisson_ratio=NU)
LAW = WearMap()
F = {name: i for i, name in enumerate(HISTORY_FIELDS)}
V = 20.0


@pytest.fixture(scope="module", params=[EPSILON, ELASTIC_STRIPS], ids=["kp", "elastic_strips"])
def kp(request):
    wheel, rail = s1002(), uic60()
    setup = WheelsetOnTrack(rail_inclination=1 / 40)
    geo = contact_table((wheel, wheel), (rail, rail), setup, displacement_grid(dy_max=0.007))
    table = kp_table(geo, (wheel, wheel), (rail, rail), youngs_modulus=E, poisson_ratio=NU,
                     epsilon=request.param)
    return wheel, rail, setup, geo, table


def _states(geo, dy: float, N: float, creep_x: float, spin: float = 0.0):
    """One state of the 4 wheelsets at Δy with N on each wheel's primary slot."""
    k = int(np.argmin(np.abs(geo.dy - dy)))
    P = geo.max_points
    points = np.full((1, 4, 2, P, len(HISTORY_FIELDS)), np.nan)
    points[..., F["N"]] = 0.0
    for side in (0, 1):
        p = geo.primary[side, k]
        points[:, :, side, p, F["N"]] = N
        points[:, :, side, p, F["creep_x"]] = creep_x
        points[:, :, side, p, F["creep_y"]] = 0.0
        points[:, :, side, p, F["spin"]] = spin
        points[:, :, side, p, F["y_wheel"]] = geo.y_wheel[side, p, k]
    return points, np.full((1, 4), geo.dy[k])


@pytest.mark.parametrize("dy", [0.0, 3e-3, 5.2e-3])
def test_full_sliding_gives_archard_volume_rate(kp, dy):
    """ξ = 0.05 at μ = 0.3: full sliding; rate = k N V ξ / H within 1 % (tread, the
    conformal zone with its two patches at 5.2 mm). One k for the whole wear map (a patch's
    peak pressure may reach the k1 region, p > 0.8 H)."""
    *_, geo, table = kp
    N, xi = 8e4, 0.05
    points, dys = _states(geo, dy, N, xi)
    law = WearMap(k1=5e-4, k2=5e-4, k3=5e-4, k4=5e-4)
    result = kp_contact_wear(points, KPContacts((table,), dys), V, MATERIAL, law, 50)
    rate = result.rate
    # one state of four wheelsets: eight loaded wheels rebuilt, each settled (a single
    # patch on the tread or the two of the conformal zone, tests/contact)
    assert (result.rebuilt, result.unsettled) == (8, 0)
    expected = 5e-4 * N * V * xi / law.hardness
    for side in (0, 1):
        assert rate[0, 0, side].sum() == pytest.approx(expected, rel=0.01)


def test_strip_depths_are_the_volume_rate(kp):
    """Σ depth_i (arc width_i) = rate / V for each patch (partial slip, with spin)."""
    *_, geo, table = kp
    points, dys = _states(geo, 3e-3, 9e4, 2e-3, spin=0.5)
    strips, rate, regions, y, width, cos_g, *_ = kp_contact_wear(
        points, KPContacts((table,), dys), V, MATERIAL, LAW, 40)
    on = rate[0, 0] > 0
    assert on.any()
    arc = width[0, 0] / cos_g[0, 0]
    per_passage = np.nansum(strips[0, 0] * arc, axis=-1)
    assert per_passage[on] == pytest.approx(rate[0, 0][on] / V, rel=1e-9)
    assert regions[0, 0].sum(axis=-1)[on] == pytest.approx(rate[0, 0][on], rel=1e-12)


def test_patch_lies_where_the_patch_search_puts_it(kp):
    """The rebuilt patch's load-weighted position equals the search's at the same pose
    (the approach that carries N in the table) on the right wheel at Δy = 3 mm."""
    wheel, rail, setup, geo, table = kp
    N = 8e4
    points, dys = _states(geo, 3e-3, N, 1e-3)
    y_ref = kp_contact_wear(points, KPContacts((table,), dys), V, MATERIAL, LAW, 20).y_ref
    k = int(np.argmin(np.abs(geo.dy - 3e-3)))
    w = kp_approach_nb(table.wheel_force[1], table.approach, table.dy[0],
                       table.dy[1] - table.dy[0], table.dy[k], N)
    over = WheelOverRail(wheel, rail, setup, 1)
    (patch,) = wheel_patches(over, table.dy[k], geo.roll[k],
                             geo.z_axle[k] + w, youngs_modulus=E, poisson_ratio=NU,
                             m=table.m, n=table.n, epsilon=table.epsilon)
    assert patch.Fn == pytest.approx(N, rel=0.01)
    found = y_ref[0, 0, 1][np.isfinite(y_ref[0, 0, 1])]
    assert found.size == 1
    assert found[0] == pytest.approx(patch.y_wheel, abs=1e-9)


def _sliding_history(geo, N: float, creep: float, duration: float = 3.0, dt: float = 0.01):
    """Wheelset 1, left wheel, Δy = 0: N on the primary slot, full sliding (ξ = creep),
    at constant speed V (the hand-checkable case of docs/methods.md §13)."""
    n = int(round(duration / dt)) + 1
    points, dys = _states(geo, 0.0, N, creep)
    hist = np.repeat(points, n, axis=0)
    hist[:, 1:] = np.where(np.arange(len(HISTORY_FIELDS)) == F["N"], 0.0, np.nan)
    hist[:, 0, 1] = np.where(np.arange(len(HISTORY_FIELDS)) == F["N"], 0.0, np.nan)
    t = dt * np.arange(n)
    zeros = np.zeros((n, 4))
    sim = SimulationResult(time=t, distance=V * t, points=hist, Y=np.zeros((n, 4, 2)),
                           Q=np.zeros((n, 4, 2)), wheelset_dy=zeros, wheelset_y=zeros,
                           wheelset_yaw=zeros,
                           wheelset_spin=zeros, bodies=np.zeros((n, 3, 4)), track_y=zeros,
                           state=np.zeros((n, 1)), unloaded=np.zeros((n, 4, 2), bool),
                           speed=V, time_step=5e-4, total_mass=1.0)
    return sim, np.repeat(dys, n, axis=0)


def test_pipelines_on_kp_patches_match_the_hand_calculation(kp):
    """Both pipelines with ``kp``: Archard's volume k N V ξ T / H within 1 % under full
    sliding; Jendel's depth keeps that volume (within 2 %) and lies on the wheel where the
    patch is (its depth-weighted centre within 0.5 mm of the patch's reference point)."""
    wheel, rail, setup, geo, table = kp
    N, xi = 5e4, 0.05
    sim, dys = _sliding_history(geo, N, xi)
    contacts = KPContacts((table,), dys)
    law = WearMap(k1=5e-4, k2=5e-4, k3=5e-4, k4=5e-4)
    duration = sim.time.size * float(sim.time[1] - sim.time[0])
    hand = 5e-4 * N * V * xi * duration / law.hardness
    wheels = dict.fromkeys(WHEEL_IDS, wheel)
    jendel = jendel_wear(sim, wheels, MATERIAL, law, m=20, n=40, kp=contacts)
    axes = Stat2Axes(Fminx=-0.045, Fmaxx=0.045, Nintx=180, Fminy=-300e-9 / 8001,
                     Fmaxy=300e-9, Ninty=4002)
    persson = persson_wear(sim, wheels, MATERIAL, law, axes, n=40, kp=contacts)
    assert jendel.pressure == persson.pressure == "kp"
    # Jendel's samples cover the simulated distance, Persson's the output steps
    assert jendel.archard_volume["111l"] == pytest.approx(
        hand * (sim.distance[-1] / V) / duration, rel=0.01)
    assert persson.archard_volume["111l"] == pytest.approx(hand, rel=0.01)
    assert jendel.archard_volume["111r"] == 0.0
    assert jendel.volume["111l"] == pytest.approx(jendel.archard_volume["111l"], rel=0.02)
    d = jendel.depth["111l"]
    centre = float(np.sum(d * jendel.y) / np.sum(d))
    k = int(np.argmin(np.abs(geo.dy)))
    w = kp_approach_nb(table.wheel_force[0], table.approach, table.dy[0],
                       table.dy[1] - table.dy[0], table.dy[k], N)
    over = WheelOverRail(wheel, rail, setup, 0)
    patches = wheel_patches(over, 0.0, geo.roll[k], geo.z_axle[k] + w,
                            youngs_modulus=E, poisson_ratio=NU, m=table.m, n=table.n)
    reference = sum(p.Fn * p.y_wheel for p in patches) / sum(p.Fn for p in patches)
    assert centre == pytest.approx(reference, abs=5e-4)


@pytest.mark.parametrize("dy", [0.0, 3e-3])
def test_usfd_law_on_the_patch_area(kp, dy):
    """USFD on a rebuilt patch (docs/methods.md §20): at full sliding (ξ = 0.1, μ = 0.3) the
    frictional power is μ N V ξ, so Tγ = μ N ξ = 2400 N; on the patch area A of the patch
    search (wearsim.contact.patch_search, at the same pose) x = Tγ / A lies in the severe
    band, where the published function gives K = 55 µg m⁻¹ mm⁻² and dV/dt = 55e-3 A V / ρ
    (Lewis & Dwyer-Joyce 2004), within 1 %; the strips' depths carry that volume."""
    from wearsim.wear.energy import UsfdLaw

    wheel, rail, setup, geo, table = kp
    N, xi = 8e4, 0.1
    points, dys = _states(geo, dy, N, xi)
    law = UsfdLaw()
    result = kp_contact_wear(points, KPContacts((table,), dys), V, MATERIAL, law, 50)
    k = int(np.argmin(np.abs(geo.dy - dy)))
    w = kp_approach_nb(table.wheel_force[1], table.approach, table.dy[0],
                       table.dy[1] - table.dy[0], table.dy[k], N)
    (patch,) = wheel_patches(WheelOverRail(wheel, rail, setup, 1), table.dy[k], geo.roll[k],
                             geo.z_axle[k] + w, youngs_modulus=E, poisson_ratio=NU,
                             m=table.m, n=table.n, epsilon=table.epsilon)
    x = 0.3 * N * xi / (patch.area * 1e6)
    assert law.x_mild < x < law.x_severe
    rate = result.rate[0, 0, 1]
    on = np.isfinite(result.y_ref[0, 0, 1])
    assert on.sum() == 1
    assert rate[on][0] == pytest.approx(55.0e-3 * patch.area * V / law.density, rel=0.01)
    assert result.regions[0, 0, 1][on][0] == pytest.approx([0.0, rate[on][0], 0.0, 0.0])
    arc = result.width[0, 0, 1] / result.cos_gamma[0, 0, 1]
    per_passage = np.nansum(result.strips[0, 0, 1] * arc, axis=-1)
    assert per_passage[on][0] == pytest.approx(rate[on][0] / V, rel=1e-9)


def test_pipelines_on_kp_patches_with_the_usfd_law(kp):
    """Both pipelines with ``kp`` and the USFD function: under full sliding (ξ = 0.05,
    μ = 0.3) Tγ = μ N ξ = 750 N on a tread patch of more than 72 mm², so x = Tγ / A lies in
    the mild band, where K A = 5.3 Tγ (µg/m, Lewis & Dwyer-Joyce 2004) whatever the area:
    dV/dt = 5.3e-9 Tγ V / ρ, within 1 % over the run; Jendel's depth keeps that volume."""
    from wearsim.wear.energy import UsfdLaw

    wheel, rail, setup, geo, table = kp
    N, xi = 5e4, 0.05
    sim, dys = _sliding_history(geo, N, xi)
    contacts = KPContacts((table,), dys)
    law = UsfdLaw()
    duration = sim.time.size * float(sim.time[1] - sim.time[0])
    hand = 5.3e-9 * 0.3 * N * xi * V / law.density * duration
    wheels = dict.fromkeys(WHEEL_IDS, wheel)
    jendel = jendel_wear(sim, wheels, MATERIAL, law, m=20, n=40, kp=contacts)
    axes = Stat2Axes(Fminx=-0.045, Fmaxx=0.045, Nintx=180, Fminy=-300e-9 / 8001,
                     Fmaxy=300e-9, Ninty=4002)
    persson = persson_wear(sim, wheels, MATERIAL, law, axes, n=40, kp=contacts)
    assert jendel.archard_volume["111l"] == pytest.approx(
        hand * (sim.distance[-1] / V) / duration, rel=0.01)
    assert persson.archard_volume["111l"] == pytest.approx(hand, rel=0.01)
    assert persson.region_volume["111l"][0] == pytest.approx(hand, rel=0.01)
    assert jendel.volume["111l"] == pytest.approx(jendel.archard_volume["111l"], rel=0.02)
