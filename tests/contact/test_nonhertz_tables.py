"""Non-Hertzian patches tabulated on the contact geometry table (wearsim.contact.kp_tables),
Kik-Piotrowski's and the elastic strips'.

Oracles:
- the patch search itself (wearsim.contact.nonhertz, checked against CONTACT module 1 in
  test_patches.py) at positions between the tabulated approaches: the table's interpolation
  must reproduce it;
- CONTACT module 1 (tests/data/contact/m1_S1002_UIC60_wheelset_Fz100kN.csv, S1002 on
  UIC60 1:40, 100 kN on each wheel): the contact point on the wheel at Δy = 0..6 mm;
- the conformal zone of S1002 on UIC60 1:40 (between the tread and the flange root, Δy of
  4-6 mm; CONTACT has one continuous patch there, test_patches.py): the rigid contact
  point of the geometry jumps across it, the loaded patch must not.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conformal import worn_root_wheel
from reference_data import reference_rows

from wearsim.contact.elastic_strips import ELASTIC_STRIPS
from wearsim.contact.geometry import WheelsetOnTrack, contact_table, displacement_grid
from wearsim.contact.kp_tables import (
    KP_STRIP_FIELDS,
    kp_approach_nb,
    kp_normal_force_nb,
    kp_patches_nb,
    kp_table,
    tabulated_nodes,
)
from wearsim.contact.nonhertz import EPSILON, MAX_PATCHES, WheelOverRail
from wearsim.contact.patch_search import wheel_patches
from wearsim.profiles.profile import s1002, uic60

E, NU = 210e9, 0.28
T_YW, T_W, T_HL, T_P = (KP_STRIP_FIELDS.index(f) for f in
                        ("y_wheel", "width", "half_length", "pressure"))


METHODS = {"kp": EPSILON, "elastic_strips": ELASTIC_STRIPS}


@pytest.fixture(scope="module", params=list(METHODS))
def tables(request):
    wheel, rail = s1002(), uic60()
    setup = WheelsetOnTrack(rail_inclination=1 / 40)
    dy = displacement_grid(dy_max=0.0065)
    geo = contact_table((wheel, wheel), (rail, rail), setup, dy)
    kp = kp_table(geo, (wheel, wheel), (rail, rail), youngs_modulus=E, poisson_ratio=NU,
                  epsilon=METHODS[request.param])
    return wheel, rail, setup, geo, kp


def _node(kp, dy):
    return int(np.argmin(np.abs(kp.dy - dy)))


def _force(kp, side, field, k, w):
    ddy = kp.dy[1] - kp.dy[0]
    return sum(kp_normal_force_nb(field[side, p], kp.approach, kp.dy[0], ddy, kp.dy[k], w)
               for p in range(field.shape[1]))


def test_tabulated_force_matches_the_patch_search_between_levels(tables):
    """On the tread (Δy = 3 mm) and the flange root (6 mm), one patch: the normal force
    interpolated between the tabulated approaches is the patch search's within 1 %
    (elastic strips: 0.79 %)."""
    wheel, rail, setup, geo, kp = tables
    over = WheelOverRail(wheel, rail, setup, 1)
    for dy in (3e-3, 6e-3):
        k = _node(kp, dy)
        for w in (22e-6, 62e-6, 90e-6, 127e-6, 200e-6):
            patches = wheel_patches(over, kp.dy[k], geo.roll[k],
                                    geo.z_axle[k] + w, youngs_modulus=E, poisson_ratio=NU,
                                    m=kp.m, n=kp.n, epsilon=kp.epsilon)
            direct = sum(p.Fn for p in patches)
            assert _force(kp, 1, kp.normal_force, k, w) == pytest.approx(direct, rel=0.01)


def _loaded_point(kp, side, k, load, count_out=None):
    """The wheel's approach for a vertical load and the load-weighted position of its
    patches' strips (rebuilt from the table) on the wheel."""
    lo, hi = 0.0, 2e-3
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _force(kp, side, kp.vertical_force, k, mid) < load else (lo, mid)
    w = 0.5 * (lo + hi)
    N = _force(kp, side, kp.normal_force, k, w)
    out = np.zeros((MAX_PATCHES, len(KP_STRIP_FIELDS), kp.m))
    owner = np.zeros(MAX_PATCHES, dtype=np.int64)
    count = kp_patches_nb(*kp.sides[side].args(), kp.wheel_force[side], kp.approach, kp.dy,
                          kp.roll, kp.z_axle, kp.running_circle_half_distance, kp.epsilon,
                          kp.e_star, kp.m, kp.n, kp.dy[k], N, out, owner,
                          np.zeros(1, np.int64))
    assert count > 0
    if count_out is not None:
        count_out.append(count)
    strip_load = 0.5 * math.pi * out[:count, T_P] * out[:count, T_HL] * out[:count, T_W]
    assert strip_load.sum() == pytest.approx(N, rel=1e-9)
    return w, float(np.sum(strip_load * out[:count, T_YW]) / strip_load.sum())


def test_conformal_zone_contact_point_moves_without_a_jump(tables):
    """S1002/UIC60 1:40, 100 kN per wheel, Δy = 0..6.2 mm in the table's 0.05 mm steps: the
    rigid contact point jumps by more than 5 mm across the conformal zone; the loaded
    Kik-Piotrowski contact point (from the tables) moves by at most 1.7 mm per step
    (measured 1.50 mm, the rigid point 10.65 mm; 1.32 mm when the tables' approach rolled
    the wheelset about its other wheel; the
    patch search itself, loaded_kp, moves 0.87 mm in the step of Δy = 5.25 to 5.3 mm where
    its two patches merge: a steep but continuous shift). Elastic strips: 0.87 mm."""
    wheel, rail, setup, geo, kp = tables
    ks = np.flatnonzero((kp.dy > -1e-9) & (kp.dy < 6.2e-3 + 1e-9))
    y_kp = np.array([_loaded_point(kp, 1, k, 1e5)[1] for k in ks])
    y_rigid = geo.y_wheel[1, geo.primary[1, ks], ks]
    assert np.max(np.abs(np.diff(y_rigid))) > 5e-3
    assert np.max(np.abs(np.diff(y_kp))) < 1.7e-3


def test_tabulated_contact_point_against_contact(tables):
    """The loaded contact point from the tables against CONTACT's (right wheel, 100 kN),
    Δy = 0..6 mm; CONTACT's wheel coordinate is positive towards the field
    (y_wearsim = -y_CONTACT on the right wheel, as test_patches.py). Tolerance: the
    issue's 1 mm for the reference point on the wheel."""
    wheel, rail, setup, geo, kp = tables
    rows = reference_rows("contact", "m1_S1002_UIC60_wheelset_Fz100kN.csv")
    ref = {float(r["y_ws_mm"]): r for r in rows if r["side"] == "right"}
    errors = []
    for dy_mm in range(7):
        _, y = _loaded_point(kp, 1, _node(kp, dy_mm * 1e-3), 1e5)
        errors.append(y * 1e3 + float(ref[dy_mm]["ycp_wheel_mm"]))
    # measured 0.61 mm (at Δy = 2 mm); 0.48 mm when the tables' approach rolled the
    # wheelset about its other wheel (the dynamics' approach is vertical, kp_tables);
    # elastic strips 0.76 mm (Δy = 5 mm)
    assert np.max(np.abs(errors)) < 1.0


def test_approach_inverts_the_force(tables):
    """kp_approach_nb is the inverse of kp_normal_force_nb (to 1e-9 of the force)."""
    *_, kp = tables
    k = _node(kp, 2e-3)
    ddy = kp.dy[1] - kp.dy[0]
    force = kp.normal_force[1, kp.normal_force[1, :, k, -1].argmax()]
    for N in (5e3, 8e4, 3e5):
        w = kp_approach_nb(force, kp.approach, kp.dy[0], ddy, kp.dy[k], N)
        assert kp_normal_force_nb(force, kp.approach, kp.dy[0], ddy, kp.dy[k], w) == \
            pytest.approx(N, rel=1e-9)


@pytest.mark.parametrize("method", list(METHODS))
def test_worn_conformal_root_one_continuous_patch_through_the_tables(method):
    """The issue's conformal case through the tables: on the worn root (50 kN per wheel,
    Δy = 5.6-6.2 mm in the table's 0.05 mm steps) the rigid contact point jumps by more
    than 3 mm (measured 3.92 mm); the tabulated Kik-Piotrowski contact is one patch whose
    load-weighted position moves by less than 1 mm per step (measured 0.77 mm with
    Kik-Piotrowski, 0.90 mm with the elastic strips; the patch search of the loaded
    wheelset alone, test_patches.py: 0.71 and 0.88 mm)."""
    wheel, rail = s1002(), uic60()
    setup = WheelsetOnTrack(rail_inclination=1 / 40)
    worn = worn_root_wheel(wheel, rail, setup)
    geo = contact_table((worn, worn), (rail, rail), setup, displacement_grid(dy_max=0.0065))
    kp = kp_table(geo, (worn, worn), (rail, rail), youngs_modulus=E, poisson_ratio=NU,
                  epsilon=METHODS[method])
    ks = np.flatnonzero((kp.dy > 5.6e-3 - 1e-9) & (kp.dy < 6.2e-3 + 1e-9))
    counts: list[int] = []
    y_kp = np.array([_loaded_point(kp, 1, k, 5e4, counts)[1] for k in ks])
    y_rigid = geo.y_wheel[1, geo.primary[1, ks], ks]
    assert counts == [1] * ks.size
    assert np.max(np.abs(np.diff(y_rigid))) > 3e-3
    assert np.max(np.abs(np.diff(y_kp))) < 1e-3


def test_right_wheel_table_is_the_left_one_mirrored(tables, monkeypatch):
    """Like wheels on like rails: the right wheel's table, copied from the left one's with
    the nodes reversed, is bit for bit the one its own patch searches give."""
    import wearsim.contact.kp_tables as kp_tables

    wheel, rail, setup, geo, kp = tables
    assert kp_tables._mirrored(*kp.sides, kp.dy, kp.roll, kp.z_axle)
    monkeypatch.setattr(kp_tables, "_mirrored", lambda *args: False)
    own = kp_table(geo, (wheel, wheel), (rail, rail), youngs_modulus=E, poisson_ratio=NU,
                   epsilon=kp.epsilon)
    for name in ("normal_force", "vertical_force", "lateral_force", "patch", "wheel_force"):
        assert np.array_equal(getattr(kp, name), getattr(own, name), equal_nan=True), name


def test_unlike_wheels_are_tabulated_each_on_its_own():
    """A worn right wheel: not mirrored, and its force at the root (Δy = 6 mm) is its own
    patch search's (the left wheel's table would give the new wheel's)."""
    import wearsim.contact.kp_tables as kp_tables

    wheel, rail = s1002(), uic60()
    setup = WheelsetOnTrack(rail_inclination=1 / 40)
    worn = worn_root_wheel(wheel, rail, setup)
    geo = contact_table((wheel, worn), (rail, rail), setup, displacement_grid(dy_max=0.0065))
    kp = kp_table(geo, (wheel, worn), (rail, rail), youngs_modulus=E, poisson_ratio=NU,
                  epsilon=ELASTIC_STRIPS)
    assert not kp_tables._mirrored(*kp.sides, kp.dy, kp.roll, kp.z_axle)
    k = _node(kp, 6e-3)
    w = kp.approach[3]
    direct = sum(p.Fn for p in wheel_patches(WheelOverRail(worn, rail, setup, 1), kp.dy[k],
                                             geo.roll[k], geo.z_axle[k] + w, youngs_modulus=E,
                                             poisson_ratio=NU, m=kp.m, n=kp.n,
                                             epsilon=kp.epsilon))
    assert kp.wheel_force[1, k, 3] == pytest.approx(direct, rel=1e-9)
    mirror = kp.wheel_force[0, kp.dy.size - 1 - k, 3]
    assert abs(mirror - direct) > 1e-3 * direct


def test_tabulated_nodes_cover_a_range_with_a_node_on_either_side():
    dy = displacement_grid(dy_max=0.015)  # 601 nodes, 0.05 mm apart
    first, stop = tabulated_nodes(dy, (-7.83e-3, 2.42e-3))
    assert dy[first] <= -7.83e-3 < dy[first + 1] and dy[stop - 2] < 2.42e-3 <= dy[stop - 1]
    assert tabulated_nodes(dy, (dy[10], dy[20])) == (10, 21)  # on the nodes themselves
    assert tabulated_nodes(dy, None) is None and tabulated_nodes(dy, (-1.0, 1.0)) is None


def _assert_same_at(part, whole, nodes):
    first, stop = nodes
    for name in ("normal_force", "vertical_force", "lateral_force", "patch", "wheel_force"):
        a, b = getattr(part, name), getattr(whole, name)
        inside = (slice(None),) * (1 if name == "wheel_force" else 2) + (slice(first, stop),)
        assert np.array_equal(a[inside], b[inside], equal_nan=True), name


def test_a_table_of_some_nodes_holds_the_whole_tables_numbers(tables):
    """Each node is found on its own: tabulated over a range of displacements, the table
    holds at its nodes the whole table's numbers bit for bit, and nothing elsewhere. Like
    wheels: the nodes of the mirrored range too (the left wheel's serve the right at -Δy)."""
    wheel, rail, setup, geo, kp = tables
    part = kp_table(geo, (wheel, wheel), (rail, rail), youngs_modulus=E, poisson_ratio=NU,
                    epsilon=kp.epsilon, dy_range=(-4e-3, 1e-3))
    K = kp.dy.size
    first, stop = part.nodes
    assert kp.dy[first] <= -4e-3 and first == K - stop and kp.nodes is None
    _assert_same_at(part, kp, part.nodes)
    assert not part.normal_force[:, :, :first].any() and not part.normal_force[:, :, stop:].any()
    assert np.isnan(part.patch[:, :, stop:]).all()
    assert part.positions == 2 * (stop - first) * kp.approach.size < kp.positions


def test_unlike_wheels_tabulate_the_range_only():
    """Unlike wheels (not mirrored): each side over the range alone, at the whole table's
    numbers (the elastic strips, a worn right wheel)."""
    wheel, rail = s1002(), uic60()
    setup = WheelsetOnTrack(rail_inclination=1 / 40)
    worn = worn_root_wheel(wheel, rail, setup)
    geo = contact_table((wheel, worn), (rail, rail), setup, displacement_grid(dy_max=0.0065))
    args = dict(youngs_modulus=E, poisson_ratio=NU, epsilon=ELASTIC_STRIPS)
    whole = kp_table(geo, (wheel, worn), (rail, rail), **args)
    part = kp_table(geo, (wheel, worn), (rail, rail), dy_range=(3e-3, 5e-3), **args)
    first, stop = part.nodes
    assert (first, stop) == tabulated_nodes(whole.dy, (3e-3, 5e-3)) and first > whole.dy.size // 2
    _assert_same_at(part, whole, part.nodes)
    assert not part.normal_force[:, :, :first].any()


def _ridged_wheel():
    """S1002 with its tread ground into lands: grooves 1.5 mm wide and 100 µm deep every
    4 mm from -20 to 25 mm, so that a wheel pressed 105 µm into its rail touches in five
    to seven places."""
    from wearsim.profiles.profile import Profile

    wheel = s1002()
    y = wheel.y
    phase = np.mod(y + 0.020, 4e-3)
    groove = (y > -0.020) & (y < 0.025) & (phase < 1.5e-3)
    depth = np.where(groove, 100e-6 * np.sin(np.pi * phase / 1.5e-3) ** 2, 0.0)
    return Profile("wheel", y, wheel.z - depth, name="S1002 with a grooved tread")


def test_a_wheel_touching_in_many_places_keeps_all_its_load():
    """Five and more separate patches on one wheel: none is dropped, so the wheel's normal
    force rises with the approach at every node (with at most four patches kept, a worn
    network wheel's force fell from 64 to 56 kN between two approaches, and the dynamics
    lost the wheel's contact)."""
    from wearsim.contact.elastic_strips import wheel_strips_nb
    from wearsim.contact.nonhertz import MIN_COS, _overlap_scan

    wheel, rail = _ridged_wheel(), uic60()
    setup = WheelsetOnTrack(rail_inclination=1 / 40)
    geo = contact_table((wheel, wheel), (rail, rail), setup, displacement_grid(dy_max=0.003))
    kp = kp_table(geo, (wheel, wheel), (rail, rail), youngs_modulus=E, poisson_ratio=NU,
                  epsilon=ELASTIC_STRIPS)
    assert np.all(np.diff(kp.wheel_force, axis=-1) > 0.0)
    over = WheelOverRail(wheel, rail, setup, 1)
    args = (over.y_scan[0], over.scan_step, over.Z_scan, over.slope_scan, over.norm_scan,
            setup.running_circle_half_distance)
    k = _node(kp, 0.0)
    pose = (kp.dy[k], kp.roll[k], kp.z_axle[k] + kp.approach[4], over.u0, over.h, over.zr)
    spans = wheel_strips_nb(_overlap_scan(*args, *pose, MIN_COS), *args, *pose, kp.e_star,
                            kp.m)[0]
    assert spans >= 5
