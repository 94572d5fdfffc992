"""The distance of a wear step (wearsim.study.stepping, docs/methods.md §10).

Expected values are worked by hand: the moving average of a one-point spike, the
factor that makes the deepest depth equal max_depth, the growth and length bounds,
and Archard's proportionality (the Sd change of a flange-face depth scales with it).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from reference_data import REPO_ROOT

from wearsim.case.schema import load_case
from wearsim.profiles.profile import flange_metrics, worn_profile
from wearsim.study.runner import initial_profiles
from wearsim.study.stepping import (
    Approach,
    smoothed_group_depth,
    step_choice,
    window_mean,
)

CASES = REPO_ROOT / "cases"
Y = np.round(np.arange(-0.04, 0.045 + 1e-12, 5e-5), 10)


def _run(**changes):
    run = load_case(CASES / "r500.yaml", ["run.step_length=robust"]).run
    return dataclasses.replace(run, **changes)


def _tread_depth(peak=1e-6, centre=0.0, width=0.008):
    """A smooth tread depth (cos² bump, zero on the flange: Sd and qR do not change)."""
    d = np.where(abs(Y - centre) < width / 2, np.cos(np.pi * (Y - centre) / width) ** 2, 0.0)
    return {"outer": peak * d, "inner": 0.5 * peak * d}


def test_window_mean_of_a_spike_is_its_height_over_the_window():
    d = np.zeros_like(Y)
    d[800] = 1.0
    n = int(round(0.003 / 5e-5)) + 1  # 60 points, made odd: 61
    assert window_mean(Y, d, 0.003).max() == pytest.approx(1.0 / n)
    assert window_mean(Y, d, 0.0).max() == 1.0


def test_smoothed_depth_of_a_wide_bump_is_nearly_its_peak():
    # an 8 mm cos² bump averaged over 3 mm (61 points of 0.05 mm: ±1.525 mm): the mean of
    # cos²(pi u / 8) over |u| <= h is 1/2 + sin(2 pi h/8) / (2 (2 pi h/8)) = 0.8887
    got = smoothed_group_depth(Y, _tread_depth(), 0.003)
    x = 2 * np.pi * 1.525 / 8
    assert got == pytest.approx(1e-6 * (0.5 + np.sin(x) / (2 * x)), rel=2e-3)


def test_max_depth_step_puts_the_deepest_point_at_max_depth():
    run = _run(step_length="max_depth", max_depth=1e-4)
    c = step_choice(run, 280.0, Y, _tread_depth(), initial_profiles(_case()))
    assert c.scale == pytest.approx(1e-4 / 1e-6) and c.limited_by == "max_depth"


def _case():
    return load_case(CASES / "r500.yaml")


def test_robust_step_on_the_tread_is_set_by_the_smoothed_depth():
    # tread wear lowers the Sd datum, so Sd rises: a loose max_rise leaves the depth
    run = _run(max_depth=1e-4, step_max=1e9, step_min=1.0, step_first=1e9, max_rise=1e-3)
    depth = _tread_depth()
    c = step_choice(run, 280.0, Y, depth, initial_profiles(_case()))
    assert c.limited_by == "depth" and c.longest_previous == pytest.approx(4 * c.proposed)
    assert c.scale * smoothed_group_depth(Y, depth, run.depth_window) == pytest.approx(1e-4)


def test_robust_step_on_the_tread_holds_the_rise_of_sd():
    # the tread worn 0.1 mm deep lowers the datum 10 mm below the flange's Sd point by
    # about that much, where the flange face leans some 20 degrees from vertical: Sd rises
    # by some hundredths of a millimetre, so max_rise (5 um) sets a shorter step, at which
    # the rise is max_rise (linear in the depth, Archard), and that step is not held: it
    # stays within step_growth (2) of a previous step of at most twice its own distance
    profiles = initial_profiles(_case())
    depth = _tread_depth()
    run = _run(max_depth=1e-4, step_max=1e9, step_min=1.0, step_first=1e9)
    free = run.max_depth / smoothed_group_depth(Y, depth, run.depth_window)
    c = step_choice(run, 280.0, Y, depth, profiles)
    assert c.limited_by in ("Sd", "qR") and c.scale < free / 2
    assert c.longest_previous == pytest.approx(2 * c.proposed)
    before = flange_metrics(profiles["outer"])
    after = flange_metrics(worn_profile(profiles["outer"], Y, c.scale * depth["outer"]))
    assert after.sd - before.sd > 0.0 and after.qr - before.qr > 0.0
    assert max(after.sd - before.sd, after.qr - before.qr) == pytest.approx(5e-6, rel=0.05)


def test_robust_step_stays_within_step_growth_of_the_previous_and_in_bounds():
    profiles = initial_profiles(_case())
    # tread wear lowers the Sd datum: a loose max_rise leaves the depth and the bounds
    run = _run(max_depth=1e-4, step_max=1e9, step_min=1.0, step_growth=2.0, step_first=1e9,
               max_rise=1e-2)
    free = step_choice(run, 280.0, Y, _tread_depth(), profiles).scale * 280.0
    c = step_choice(run, 280.0, Y, _tread_depth(), profiles, previous=free / 10)
    assert c.limited_by == "growth" and c.scale * 280.0 == pytest.approx(free / 5)
    c = step_choice(run, 280.0, Y, _tread_depth(), profiles, previous=free * 3)
    assert c.limited_by == "shrink" and c.scale * 280.0 == pytest.approx(free * 1.5)
    # a rate ten times the last step's: held to twice the depth target, not to half the
    # last step (that would wear five times run.max_depth)
    c = step_choice(run, 280.0, Y, _tread_depth(), profiles, previous=free * 10)
    assert c.limited_by == "shrink" and c.scale * 280.0 == pytest.approx(free * 2)
    c = step_choice(run, 280.0, Y, _tread_depth(), profiles, previous=free * 1.5)
    assert c.limited_by == "depth" and c.scale * 280.0 == pytest.approx(free)
    # a proposal below step_min counts as step_min in the hold: a step of 6 x the proposal
    # before it is followed by 3 x (half of it), not by 2 x (twice the proposal), where
    # step_min is 2 x the proposal (twice the proposal would be 3 times shorter)
    c = step_choice(dataclasses.replace(run, step_min=free * 2), 280.0, Y, _tread_depth(),
                    profiles, previous=free * 6)
    assert c.limited_by == "shrink" and c.scale * 280.0 == pytest.approx(free * 3)
    # after a retaken step: no growth past it, and a shorter proposal stands
    c = step_choice(run, 280.0, Y, _tread_depth(), profiles, previous=free / 1.5,
                    after_retake=True)
    assert c.limited_by == "held" and c.scale * 280.0 == pytest.approx(free / 1.5)
    c = step_choice(run, 280.0, Y, _tread_depth(), profiles, previous=free * 1.5,
                    after_retake=True)
    assert c.limited_by == "depth" and c.scale * 280.0 == pytest.approx(free)
    # towards a retake's jump: held to the approach's bound, and a shorter proposal stands
    c = step_choice(run, 280.0, Y, _tread_depth(), profiles, previous=free,
                    approach=free / 1.5)
    assert c.limited_by == "approach" and c.scale * 280.0 == pytest.approx(free / 1.5)
    c = step_choice(run, 280.0, Y, _tread_depth(), profiles, previous=free,
                    approach=free * 1.5)
    assert c.limited_by == "depth" and c.scale * 280.0 == pytest.approx(free)
    c = step_choice(_run(step_max=free / 3, step_first=1e9, max_rise=1e-2), 280.0, Y,
                    _tread_depth(), profiles)
    assert c.limited_by == "step_max" and c.scale * 280.0 == pytest.approx(free / 3)
    c = step_choice(_run(step_min=free * 3, max_rise=1e-2), 280.0, Y, _tread_depth(), profiles)
    assert c.limited_by == "step_min" and c.scale * 280.0 == pytest.approx(free * 3)
    # the first step (no previous one) is at most step_first; later ones are not held to it
    c = step_choice(_run(step_first=free / 4, step_min=1.0, max_rise=1e-2), 280.0, Y,
                    _tread_depth(), profiles)
    assert c.limited_by == "step_first" and c.scale * 280.0 == pytest.approx(free / 4)
    c = step_choice(_run(step_first=free / 4, step_min=1.0, max_rise=1e-2), 280.0, Y,
                    _tread_depth(), profiles, previous=free)
    assert c.limited_by == "depth" and c.scale * 280.0 == pytest.approx(free)
    c = step_choice(run, 280.0, Y, _tread_depth(), profiles, remaining=free / 7)
    assert c.limited_by == "until" and c.scale * 280.0 == pytest.approx(free / 7)


def test_robust_step_on_the_flange_face_holds_the_change_of_sd():
    # wear on the flange face around the Sd point (y = 70 - 32.5 = 37.5 mm) of a new S1002
    profiles = initial_profiles(_case())
    depth = _tread_depth(peak=1e-6, centre=0.0375, width=0.006)
    run = _run(max_depth=1e-3, max_change=2e-5, step_max=1e9, step_min=1.0, step_first=1e9)
    c = step_choice(run, 280.0, Y, depth, profiles)
    assert c.limited_by in ("Sd", "qR")  # wear at the Sd point moves both
    before = flange_metrics(profiles["outer"])
    after = flange_metrics(worn_profile(profiles["outer"], Y, c.scale * depth["outer"]))
    changes = {"Sd": abs(after.sd - before.sd), "qR": abs(after.qr - before.qr)}
    assert changes[c.limited_by] == pytest.approx(2e-5, rel=0.05)  # linear in depth (Archard)
    assert max(changes.values()) <= 2e-5 * 1.05
    # after a much longer step: not held to previous / step_growth, Sd and qR bind
    held = step_choice(run, 280.0, Y, depth, profiles, previous=10 * c.scale * 280.0)
    assert held.limited_by in ("Sd", "qR") and held.scale == pytest.approx(c.scale, rel=0.05)


def test_a_step_that_wears_the_flange_out_of_shape_is_a_physics_failure():
    from wearsim.errors import PhysicsError
    from wearsim.profiles.profile import Profile
    from wearsim.study.runner import _worn_metrics

    profile = initial_profiles(_case())["outer"]
    # the flange cut down to the running circle's height: no flange tip is left to measure
    z0 = float(np.interp(0.0, profile.y, profile.z))
    flat = Profile(kind="wheel", y=profile.y, z=np.minimum(profile.z, z0))
    with pytest.raises(PhysicsError, match="wear step 7: the worn profile has no measurable"):
        _worn_metrics(7, {"outer": flat, "inner": profile})


def test_robust_step_halves_a_distance_whose_wear_would_fold_the_profile():
    """A narrow, deep band of wear on the flange face (0.2 mm wide, where the smoothed depth
    sees a tenth of it): at the depth's distance it cuts a notch steeper than vertical, so
    the step is halved until the worn profiles are single-valued (``fold``)."""
    profiles = initial_profiles(_case())
    band = np.where(abs(Y - 0.0375) <= 1e-4, 1e-6, 0.0)
    depth = {"outer": band, "inner": 0.0 * band}
    run = _run(max_depth=1e-4, max_change=1.0, max_rise=1.0, step_max=1e9, step_min=1.0,
               step_first=1e9, depth_window=0.002)
    free = run.max_depth / smoothed_group_depth(Y, depth, run.depth_window)
    with pytest.raises(ValueError):  # the depth's own distance folds the flange face
        worn_profile(profiles["outer"], Y, free * depth["outer"])
    c = step_choice(run, 280.0, Y, depth, profiles)
    assert c.limited_by == "fold" and c.scale < free
    worn_profile(profiles["outer"], Y, c.scale * depth["outer"])  # single-valued


def test_the_proposal_is_the_distance_the_step_limits_allow_before_any_hold():
    profiles = initial_profiles(_case())
    run = _run(max_depth=1e-4, step_max=1e9, step_min=1.0, step_first=1e9, max_rise=1e-2)
    free = step_choice(run, 280.0, Y, _tread_depth(), profiles).scale * 280.0
    held = step_choice(run, 280.0, Y, _tread_depth(), profiles, previous=free * 10)
    assert held.limited_by == "shrink" and held.proposed == pytest.approx(free)
    grown = step_choice(run, 280.0, Y, _tread_depth(), profiles, previous=free / 10)
    assert grown.limited_by == "growth" and grown.proposed == pytest.approx(free)
    # a retaken step is cut to its cap, and says so
    c = step_choice(run, 280.0, Y, _tread_depth(), profiles, cap=free / 3)
    assert c.limited_by == "retaken" and c.scale * 280.0 == pytest.approx(free / 3)


@pytest.mark.parametrize(("distances", "longest", "expected"), [
    # worked by hand with growth 2, step_min 1: a last step longer than ``longest`` (for a
    # depth-limited next step 4 x its proposal, for one the Sd change set 2 x it) is retaken
    # at 0.9 x longest (RETAKE_MARGIN), or one before it, at twice what the next allows
    ([500.0, 500.0, 500.0], 400.0, (2, 360.0)),    # 360 >= 500/2: the last, at 360
    ([500.0, 500.0, 500.0], 520.0, None),          # 500 <= 520: the next is held to 250
    ([500.0, 500.0, 500.0], 200.0, (1, 360.0)),    # 180 < 500/2: the one before, at 360
    ([None, 500.0], 40.0, (1, 36.0)),              # nothing kept before: as short as needed
    ([500.0, 300.0], 40.0, (1, 250.0)),            # the kept step allows no shorter than 250
    ([500.0, 250.0], 40.0, None),                  # ... and 250 is already there
    ([500.0, 500.0, 500.0, 500.0], 4.0, (1, 250.0)),  # back to the oldest, held by the kept
    ([None, 16.0, 8.0], 4.0, (1, 7.2)),            # 3.6 < 16/2: the one before, at 7.2
    ([500.0], 4.0, None),                          # no step that may be retaken
    ([500.0, 500.0, 500.0], 0.5, (1, 250.0)),      # below step_min: at least 1, then back
])
def test_retake_goes_back_as_far_as_the_jump_needs(distances, longest, expected):
    from wearsim.study.stepping import retake

    got = retake(distances, longest, growth=2.0, step_min=1.0)
    assert got == (None if expected is None else pytest.approx(expected))


def test_a_held_step_that_the_sd_change_cuts_allows_a_shorter_previous_step():
    """A depth-limited step after a much longer one is held to previous / 2 but not past
    the distance at which Sd changes by max_change (m): it stays within 2 of a previous
    step of at most 2 m, not 4 x its proposal (a pair 2.035 apart on the USFD network)."""
    profiles = initial_profiles(_case())
    depth = _tread_depth(peak=1e-6, centre=0.0375, width=0.006)  # on the flange face
    run = _run(max_depth=1e-3, max_change=2e-5, step_max=1e9, step_min=1.0, step_first=1e9)
    m = step_choice(run, 280.0, Y, depth, profiles).scale * 280.0  # Sd- or qR-limited
    smoothed = smoothed_group_depth(Y, depth, run.depth_window)
    run = dataclasses.replace(run, max_depth=smoothed * (m / 1.5) / 280.0)
    c = step_choice(run, 280.0, Y, depth, profiles, previous=4 * m)
    assert c.proposed == pytest.approx(m / 1.5, rel=1e-6)  # the depth's own distance
    assert c.limited_by in ("Sd", "qR") and c.scale * 280.0 == pytest.approx(m, rel=0.05)
    assert c.longest_previous == pytest.approx(2 * m, rel=0.05)  # not 4 x m / 1.5


def test_an_engaged_approach_leaves_room_to_shrink_by_the_growth_to_its_floor():
    # docs/methods.md §10: max(floor, previous / g, (1 - 1/g) (until - position)); g = 2
    a = Approach(until=1000e3, floor=18e3, engaged=True)
    assert a.longest(0.0, 100e3, 2.0) == pytest.approx(500e3)    # half the room
    assert a.longest(900e3, 300e3, 2.0) == pytest.approx(150e3)  # not below previous / g
    assert a.longest(990e3, 10e3, 2.0) == pytest.approx(18e3)    # the floor beside the jump
    assert a.longest(1000e3, 10e3, 2.0) is None                  # reached: no more approach
    # with g = 1.5 a third of the room: s + s / (g - 1) = room
    assert a.longest(400e3, 1e3, 1.5) == pytest.approx(200e3)
    # a jump seen once holds nothing: only one overshot again engages the approach
    assert Approach(until=1000e3, floor=18e3, engaged=False).longest(0.0, 100e3, 2.0) is None
