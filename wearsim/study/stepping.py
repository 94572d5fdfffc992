"""The distance a wear step stands for (docs/methods.md §10, ``run.step_length``).

The wear a step computes is the wear of the simulated (network-weighted) distance;
Archard's law makes it proportional to the running distance, so the step may stand
for a longer distance ``f x simulated``. This module chooses the factor ``f``:

* ``simulated``: f = 1;
* ``distance``: the step is ``run.step_distance``;
* ``max_depth``: the deepest point of the group depths reaches ``run.max_depth``
  (the original practice; the deepest point of one step's wear can jump by orders
  of magnitude from one step to the next, so the step distance flickers);
* ``robust``: the smallest of three factors, each a measure smoother than the deepest
  point, then bounded by the previous step and by ``run.step_min`` .. ``run.step_max``:

  - the maximum of the group depth averaged over a moving window of
    ``run.depth_window`` reaches ``run.max_depth``;
  - the flange thickness Sd falls by ``run.max_change`` or rises by ``run.max_rise``;
  - the flange slope measure qR falls by ``run.max_change`` or rises by ``run.max_rise``
    (a rise is the tread wearing below the measuring point, not flange wear);

  the Sd and qR changes are those of the trial profile worn with the depth-limited
  factor, scaled linearly (Archard) and corrected once from a second trial. The step
  distance then stays within ``run.step_growth`` times the previous step's, up and down
  (a step shortened by the depth is held to previous / step_growth, but to no more than
  step_growth times the depth-limited distance, so that a rate that jumps tenfold wears at
  most twice ``run.max_depth``; one shortened by the Sd or qR change is not held: those
  bound the reprofiling measures themselves), the
  first step is at most ``run.step_first``
  (new profiles run in: their wear rate falls several-fold in the first 100 km, and a
  long first step carries the new profile's rate too far), and all stay within
  ``run.step_min`` and ``run.step_max``; a distance whose wear would fold a profile (a
  notch steeper than vertical) is halved until it does not, down to ``run.step_min``
  (``fold``). A step that ends the run
  (``run.until.distance``) is shortened to end there. Where the next step's own limits
  allow less than the last step / ``run.step_growth``² (the rate jumped within it; / g
  where the Sd or qR change sets that distance, which is not held: the choice's
  ``longest_previous``), the runner retakes the last step, or one up to
  ``run.step_lookback`` steps back, shorter (:func:`retake`, ``retaken``). The step after
  a retaken one does not grow past it (``held``): the rate jumped close ahead, and an
  adaptive ODE solver likewise lets no step grow right after a rejected one (Hairer,
  Nørsett & Wanner 1993, *Solving Ordinary Differential Equations I*, §II.4). Up to the
  distance at which a retake saw the jump, a second retake that goes back before it (the
  grown steps overshot the same jump again) makes the steps approach it (:class:`Approach`,
  ``approach``): each leaves room to shrink by ``run.step_growth`` per step to the retaken
  bound, so that the step that reaches the jump is short enough beside it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wearsim.conventions import GROUPS
from wearsim.errors import InputError, PhysicsError
from wearsim.profiles.profile import Profile, flange_metrics, worn_profile


@dataclass(frozen=True)
class StepChoice:
    """The factor from the simulated distance to the step's distance, and what set it.

    ``proposed`` is the distance (m) the step's own limits allow (depth, Sd, qR, within
    ``run.step_min`` .. ``run.step_max``) before the previous step holds it, and
    ``longest_previous`` the longest previous step (m) it can stay within
    ``run.step_growth`` = g of: a depth-limited step is held to the previous one / g, but to
    no more than g times its proposal and the distance at which Sd or qR reach their limits
    (``shrink``), so ``g min(g proposed, that distance)``; a step that the Sd or qR change
    set is not held, ``g proposed``. A longer previous step is retaken (:func:`retake`).
    """

    scale: float
    limited_by: str   # simulated, distance, max_depth, depth, Sd, qR, fold, growth,
    #                   shrink, held, approach, step_first, step_min, step_max, until,
    #                   retaken
    proposed: float = np.inf
    longest_previous: float = np.inf


@dataclass(frozen=True)
class Approach:
    """Where a retake saw the wear rate jump, and the steps towards it once it is overshot
    again.

    A retake (:func:`retake`) is set off where the proposal from the profiles at ``until``
    (the run's distance, m, at the end of the step found too long) allows less than that
    step / g² (g = ``run.step_growth``): the rate jumped somewhere before ``until``, and the
    step that reaches the jump must be no longer than the retake's bound (``floor``, m:
    ``RETAKE_MARGIN`` x the longest previous step that proposal allows). Where the steps
    grown by g from the retaken one overshoot that jump again (the next retake goes back
    to before ``until``), the approach is ``engaged``: up to ``until`` a step from
    ``position`` is then held to

        max(floor, previous / g, (1 - 1/g) (until - position)),

    which leaves room for the steps after it to shrink by g per step down to ``floor``
    before ``until`` (the steps after s need s / (g - 1), so that s + s / (g - 1) <=
    until - position), and never asks a step to be shorter than the previous one / g.
    Without it the Jendel network's runs retook the steps before a burst over and over,
    each time growing past it again (docs/methods.md §10).
    """

    until: float   # run distance at which the retake's proposal was made, m
    floor: float   # the longest step beside the jump, m
    engaged: bool  # the jump was overshot again: the steps are held towards it

    def longest(self, position: float, previous: float, growth: float) -> float | None:
        """The most a step from ``position`` (m) after one of ``previous`` (m) may be, or
        None where the approach is not engaged or ``position`` has reached ``until``."""
        if not self.engaged or position >= self.until * (1.0 - 1e-12):
            return None
        room = (1.0 - 1.0 / growth) * (self.until - position)
        return max(self.floor, previous / growth, room)


def window_mean(y: np.ndarray, depth: np.ndarray, width: float) -> np.ndarray:
    """Moving average of ``depth(y)`` over a window of ``width`` (m) on a uniform grid ``y``.

    The window holds ``n = max(1, round(width / dy))`` points (made odd to stay centred);
    outside the grid the depth counts as zero, so the mean of an isolated spike of
    height h and one point wide is h / n.
    """
    if width <= 0.0 or len(y) < 2:
        return np.asarray(depth, dtype=float)
    dy = float(y[1] - y[0])
    n = max(1, int(round(width / dy)))
    n += 1 - n % 2
    return np.convolve(np.asarray(depth, dtype=float), np.ones(n) / n, mode="same")


def smoothed_group_depth(y: np.ndarray, depth: dict[str, np.ndarray], width: float) -> float:
    """Largest window-mean depth over the outer and inner groups (m)."""
    return max(float(np.max(window_mean(y, depth[g], width))) for g in GROUPS)


def _metric_factor(profiles: dict[str, Profile], y: np.ndarray, depth: dict[str, np.ndarray],
                   trial: float, run) -> tuple[float, str]:
    """Factor at which Sd or qR of a group falls by ``run.max_change`` or rises by
    ``run.max_rise``, and which of the two measures sets it.

    The change of the profile worn with ``trial x depth`` is scaled linearly to the limit;
    a change of less than 1 nm counts as none (factor inf).
    """
    best, which = np.inf, "depth"
    for g in GROUPS:
        before = flange_metrics(profiles[g])
        try:
            after = flange_metrics(worn_profile(profiles[g], y, trial * depth[g]))
        except (ValueError, InputError):  # the trial folds the profile or wears the flange
            return 0.5 * trial, "fold"  # out of shape: halve the depth-limited step
        for name, change in (("Sd", after.sd - before.sd), ("qR", after.qr - before.qr)):
            limit = run.max_rise if change > 0.0 else run.max_change
            if abs(change) > 1e-9 and trial * limit / abs(change) < best:
                best, which = trial * limit / abs(change), name
    return best, which


def robust_choice(run, simulated: float, y: np.ndarray, depth: dict[str, np.ndarray],
                  profiles: dict[str, Profile], previous: float | None,
                  cap: float | None = None, after_retake: bool = False,
                  approach: float | None = None) -> StepChoice:
    """The ``robust`` step factor (module docstring); ``depth`` is for ``simulated`` m.

    ``cap`` (m) shortens a retaken step (:func:`retake`); ``after_retake``: the previous
    step was retaken, so this one is held to its distance (``held``); ``approach`` (m,
    :meth:`Approach.longest`) holds a step towards the distance where a retake saw the
    rate jump (``approach``).
    """
    smoothed = smoothed_group_depth(y, depth, run.depth_window)
    if smoothed <= 0.0:
        raise PhysicsError("no wear in this wear step, so it cannot be scaled to run.max_depth; "
                           "use run.step_length = simulated or distance")
    f, why = run.max_depth / smoothed, "depth"
    f_metric, which = _metric_factor(profiles, y, depth, f, run)
    if f_metric < f:  # once more from the metric-limited trial: the change is nearly linear
        f, why = f_metric, which
        f_metric, which = _metric_factor(profiles, y, depth, f, run)
        f, why = min(f, f_metric), which if f_metric < f else why
    distance, g = f * simulated, run.step_growth
    proposed = min(max(distance, run.step_min), run.step_max)
    longest = g * min(g * proposed, f_metric * simulated) if why == "depth" else g * proposed
    if after_retake and previous is not None and distance > previous:
        distance, why = previous, "held"
    elif previous is not None and distance > g * previous:
        distance, why = g * previous, "growth"
    elif previous is not None and why == "depth" and distance < previous / g:
        # the depth rate jumped (e.g. flange cells crossing Jendel's k1 pressure): shorten by
        # at most step_growth, still within the Sd and qR changes, and wear at most
        # step_growth times max_depth (a rate that jumps tenfold must not wear 1 mm); a
        # proposal below step_min counts as step_min, the shortest step the run takes
        held = min(previous / g, g * max(distance, run.step_min))
        f_metric, which = _metric_factor(profiles, y, depth, held / simulated, run)
        longest = g * min(g * proposed, f_metric * simulated)
        distance, why = (held, "shrink") if f_metric * simulated >= held else (
            f_metric * simulated, which)
    elif previous is None and distance > run.step_first:
        distance, why = run.step_first, "step_first"
    if approach is not None and distance > approach:
        distance, why = approach, "approach"
    if distance > run.step_max:
        distance, why = run.step_max, "step_max"
    elif distance < run.step_min:
        distance, why = run.step_min, "step_min"
    if cap is not None and distance > cap:
        distance, why = cap, "retaken"
    while _folds(profiles, y, depth, distance / simulated) and distance > run.step_min:
        distance, why = max(0.5 * distance, run.step_min), "fold"
    return StepChoice(distance / simulated, why, proposed, max(longest, g * run.step_min))


RETAKE_MARGIN = 0.9  # a retaken step is this much shorter than the longest it may be:
#                     the next step's proposal, from the retaken step's new profiles,
#                     comes out a little shorter than the one that set the retake


def beside_jump(longest: float, step_min: float) -> float:
    """The distance (m) of a step retaken to lie beside a jump whose proposal allows at most
    ``longest`` before it (:attr:`StepChoice.longest_previous`): ``RETAKE_MARGIN`` inside
    that bound, and no shorter than ``run.step_min``."""
    return max(RETAKE_MARGIN * longest, step_min)


def retake(distances: list[float], longest: float, growth: float, step_min: float
           ) -> tuple[int, float] | None:
    """Which of the latest steps to take again, shorter, and its new distance (m).

    ``distances`` are the distances of the steps that may still be retaken, the oldest
    first, after the distance of the step before them (``distances[0]``, kept, or None);
    ``longest`` is the longest previous step the next step can stay within ``growth`` of
    (:attr:`StepChoice.longest_previous`). A longer last step (the wear rate jumped within
    it) is retaken at ``RETAKE_MARGIN x longest``; when that is shorter than the step before
    it allows (its distance / ``growth``), that step is retaken instead, at ``growth`` times
    that, and so on back to the oldest step that may be retaken, which is shortened no
    further than the kept step before it allows. Returns ``(i, distance)`` for
    ``distances[i]`` (i >= 1; those after it are dropped), or None when the steps stand as
    they are.
    """
    i = len(distances) - 1
    if i < 1 or distances[i] <= longest * (1.0 + 1e-9):
        return None
    target = beside_jump(longest, step_min)
    while distances[i - 1] is not None and target < distances[i - 1] / growth:
        if i == 1:  # the step before cannot be retaken: shorten as far as it allows
            target = distances[0] / growth
            return (i, target) if target < distances[i] * (1.0 - 1e-9) else None
        i, target = i - 1, growth * target
    return i, target


def _folds(profiles: dict[str, Profile], y: np.ndarray, depth: dict[str, np.ndarray],
           scale: float) -> bool:
    """Whether ``scale x depth`` wears a group profile out of shape (not single-valued)."""
    try:
        for g in GROUPS:
            worn_profile(profiles[g], y, scale * depth[g])
    except (ValueError, InputError):
        return True
    return False


def step_choice(run, simulated: float, y: np.ndarray, depth: dict[str, np.ndarray],
                profiles: dict[str, Profile], previous: float | None = None,
                remaining: float | None = None, vehicle_mass: float | None = None,
                cap: float | None = None, after_retake: bool = False,
                approach: float | None = None) -> StepChoice:
    """The step factor of ``run.step_length`` (a :class:`~wearsim.case.schema.RunSpec`).

    ``depth`` holds the outer and inner group depths (m) of the ``simulated`` distance (m),
    ``profiles`` the group profiles before the step, ``previous`` the previous step's
    distance (m) and ``remaining`` the distance left to ``run.until.distance`` (m).
    With ``run.step_length = tonnage`` a step is ``step_tonnage`` (MGT) of passes of the
    vehicle of mass ``vehicle_mass`` (kg) over the (network-weighted) sections. ``cap``
    (m, ``robust`` only) is the distance of a retaken step (:func:`retake`);
    ``after_retake`` says that the previous step was one (``robust`` only: no growth) and
    ``approach`` (m, ``robust`` only) is the most a step towards a retake's jump may be
    (:class:`Approach`).
    """
    if run.step_length == "simulated":
        choice = StepChoice(1.0, "simulated")
    elif run.step_length == "distance":
        choice = StepChoice(run.step_distance / simulated, "distance")
    elif run.step_length == "tonnage":
        choice = StepChoice(run.step_tonnage * 1e9 / vehicle_mass, "tonnage")
    elif run.step_length == "max_depth":
        deepest = max(float(np.max(depth[g])) for g in GROUPS)
        if deepest <= 0.0:
            raise PhysicsError("no wear in this wear step, so it cannot be scaled to "
                               "run.max_depth; use run.step_length = simulated or distance")
        choice = StepChoice(run.max_depth / deepest, "max_depth")
    else:
        choice = robust_choice(run, simulated, y, depth, profiles, previous, cap,
                               after_retake, approach)
    if remaining is not None and choice.scale * simulated > remaining:
        choice = StepChoice(remaining / simulated, "until", choice.proposed,
                            choice.longest_previous)
    return choice
