"""Retaken steps (``run.step_lookback``, wearsim.study.runner.iter_steps, docs/methods.md §10).

The wear steps are stand-ins here: each step's own limits allow a distance that depends on
where the run is (a wear rate that jumps fivefold between 10 000 and 11 000 km, as the
worn outer flanges of the network runs do), held by the previous step the way the robust
steps are (at most twice it, at least half it, but no more than twice the proposal, and
no longer than a retaken step before it). The
expected behaviour is worked by hand from the rules of docs/methods.md §10: without
retakes the step after the jump is 2.5 times shorter than the one before; with them every
step is within twice its neighbours, and a resumed run, which simulates its last steps
again, goes on as the whole run does. Where a jump recovers over 1000 km (qR proposals,
not held), three retakes at most keep every pair within 2x and two do not; that test
checks the property, not a worked sequence.
"""

from __future__ import annotations

from dataclasses import dataclass

import pytest
from reference_data import REPO_ROOT

import wearsim.study.limits as limits
import wearsim.study.runner as runner
from wearsim.case.schema import load_case

CASE = REPO_ROOT / "cases" / "r500.yaml"
KM = 1e3


def _allowed(position: float) -> float:
    """The distance (m) a step's own limits allow from ``position`` (m): 500 km, 100 km
    inside the burst."""
    return 100 * KM if 10_000 * KM <= position < 11_000 * KM else 500 * KM


@dataclass(frozen=True)
class _Step:
    """What iter_steps reads of a wear step (the simulated distance is 1 m: scale = distance)."""

    index: int
    distance: float
    proposed: float
    limited_by: str
    profiles_before: dict
    profiles_after: dict
    sections: tuple
    tables_after: tuple = ({},)
    rails: None = None
    conicity: tuple = ()
    dropped: int = 0
    retakes: int = 0
    rebuild: int = 0
    displaced: None = None
    approach: object = None

    @property
    def longest_previous(self) -> float:
        """Held as the robust steps hold a depth-limited step (no Sd or qR limit here)."""
        return 4 * self.proposed

    @property
    def scale(self) -> float:
        return self.distance


@dataclass(frozen=True)
class _QrStep(_Step):
    """A step whose proposal a qR change set: not held, so the bound is 2 x the proposal."""

    @property
    def longest_previous(self) -> float:
        return 2 * self.proposed


def _stand_in(calls: list, allowed=_allowed, approaching: bool = True, limit: str = "depth"):
    """wear_step's stand-in; ``approaching=False`` ignores the approach to a retake's jump
    (the steps as they were before it); ``limit="qR"``: the proposals are qR's, which a
    shrinking step does not hold (docs/methods.md §10)."""
    def wear_step(case, index, profiles, tables=None, progress=None, pool=None, rails=None,
                  previous=None, remaining=None, cap=None, sections=None, choice=None,
                  after_retake=False, displaced=None, approach=None):
        calls.append((index, sections is not None))
        start = profiles["outer"]
        proposed = allowed(start)
        distance, why = proposed, limit
        if after_retake and distance > previous:
            distance, why = previous, "held"
        elif previous is not None and distance > 2 * previous:
            distance, why = 2 * previous, "growth"
        elif limit == "depth" and previous is not None and distance < previous / 2:
            distance, why = min(previous / 2, 2 * proposed), "shrink"
        if approaching and approach is not None and distance > approach:
            distance, why = approach, "approach"
        if cap is not None and distance > cap:
            distance, why = cap, "retaken"
        if remaining is not None and distance > remaining:
            distance, why = remaining, "until"
        if choice is not None:  # a step rebuilt for a resumed run
            distance, why = choice.scale, choice.limited_by
        after = {"outer": start + distance, "inner": start + distance}
        kind = _Step if limit == "depth" else _QrStep
        return kind(index, distance, proposed, why, profiles, after, ("simulated", start))
    return wear_step


@pytest.fixture
def stand_ins(monkeypatch):
    calls: list = []
    monkeypatch.setattr(runner, "wear_step", _stand_in(calls))
    monkeypatch.setattr(runner, "section_tables", lambda *a, **k: {0: {}})
    monkeypatch.setattr(limits, "measures_of", lambda profiles, *a, **k: profiles["outer"])
    monkeypatch.setattr(limits, "first_crossing", lambda *a: None)
    return calls


def _case(lookback: int):
    return load_case(CASE, ["run.step_length=robust", "run.steps=1000",
                            "run.until.distance=2.0e7", f"run.step_lookback={lookback}"])


def _run(case, done=()):
    """The steps as a result file ends up with them (a step replaces those from its index
    on), and the indices of the steps passed on. ``done``: the steps of an interrupted
    run, of which the resumed run rebuilds those the whole run held (the last one's
    ``rebuild``), as ``wearsim run --resume`` does."""
    from wearsim.results.runfile import StoredStep

    steps, passed = list(done), []
    n = done[-1].rebuild if done else 0
    before = done[-n - 1] if len(done) > n else None
    start = before.profiles_after["outer"] if before else 0.0
    resumed = tuple(StoredStep(s.index, s.profiles_before, s.scale, s.limited_by, s.dropped,
                               s.retakes, *((s.approach.until, s.approach.floor,
                                             int(s.approach.engaged))
                                            if s.approach else ()))
                    for s in done[len(done) - n:])
    for step, _ in runner.iter_steps(case, {"outer": start, "inner": start}, len(done) + 1,
                                     done_distance=start,
                                     previous=before.distance if before else None,
                                     resumed=resumed):
        del steps[step.index - 1:]
        steps.append(step)
        passed.append((step.index, list(steps)))
    return steps, passed


def _ratios(steps):
    d = [s.distance for s in steps]
    return [max(a / b, b / a) for a, b in zip(d, d[1:], strict=False)]


def test_without_retakes_the_step_after_a_jump_is_too_short(stand_ins):
    steps, passed = _run(_case(0))
    assert max(_ratios(steps[:-1])) == pytest.approx(2.5)  # 500 km, then 200 km
    assert len(passed) == len(steps) == len(stand_ins)


def test_retaken_steps_stay_within_twice_their_neighbours(stand_ins):
    steps, passed = _run(_case(6))
    kinds = [s.limited_by for s in steps]
    assert "retaken" in kinds  # the 500 km step before the fivefold jump, at 360 km
    assert max(_ratios(steps[:-1])) <= 2.0 + 1e-12  # the last step ends at run.until
    assert [s.index for s in steps] == list(range(1, len(steps) + 1))
    assert sum(s.distance for s in steps) == pytest.approx(2.0e7)
    # the step after a retaken one does not grow past it (held): iter_steps says which
    after = [(a, b) for a, b in zip(steps, steps[1:], strict=False) if a.limited_by == "retaken"]
    assert after and all(b.distance <= a.distance * (1 + 1e-12) for a, b in after)
    assert any(b.limited_by == "held" for _, b in after)
    # each step starts where the one before ended
    for a, b in zip(steps, steps[1:], strict=False):
        assert b.profiles_before["outer"] == pytest.approx(a.profiles_after["outer"])
    # a retaken step reuses its simulations (only the steps after it run again) and counts
    # the steps it dropped: every stand-in call is a step kept, dropped or retaken
    retakes = sum(retaken for _, retaken in stand_ins)
    assert retakes > 0 and len(passed) > len(steps)
    assert len(stand_ins) == len(steps) + sum(s.dropped for s in steps) + retakes
    assert max(s.retakes for s in steps) <= runner.MAX_RETAKES


def test_a_resumed_run_rebuilds_its_last_steps_and_goes_on_as_the_whole_run(stand_ins):
    whole, passed = _run(_case(6))
    # interrupted just before the first retake: the file holds the steps as they were then,
    # and the resumed run must retake one of them as the whole run did
    n = next(i for i in range(1, len(passed)) if passed[i][0] <= passed[i - 1][0])
    done = passed[n - 1][1]
    resumed, again = _run(_case(6), done=done)
    assert again[0][0] < len(done) + 1  # it retook a step of the interrupted run
    assert [(s.index, s.distance, s.limited_by) for s in resumed] == [
        (s.index, s.distance, s.limited_by) for s in whole]


def _burst(position: float) -> float:
    """A burst 300 km long: 5 km allowed from 10 000 to 10 300 km, 500 km elsewhere."""
    return 5 * KM if 10_000 * KM <= position < 10_300 * KM else 500 * KM


@pytest.fixture
def burst_stand_ins(monkeypatch):
    def use(approaching: bool) -> list:
        calls: list = []
        monkeypatch.setattr(runner, "wear_step", _stand_in(calls, _burst, approaching))
        monkeypatch.setattr(runner, "section_tables", lambda *a, **k: {0: {}})
        monkeypatch.setattr(limits, "measures_of", lambda profiles, *a, **k: profiles["outer"])
        monkeypatch.setattr(limits, "first_crossing", lambda *a: None)
        return calls
    return use


def _starts(steps):
    x, out = 0.0, []
    for s in steps:
        out.append((x, s.distance, s.limited_by))
        x += s.distance
    return out


def test_a_jump_overshot_again_is_approached_and_reached_short(burst_stand_ins):
    # Worked by hand (docs/methods.md §10). 500 km steps end at 10 000 km, where the proposal
    # is 5 km: the retake goes back six steps (7500 km, at 288 km) and records the jump at
    # 10 000 km with floor 0.9 x 4 x 5 = 18 km, not engaged. The steps grow to 500 km again
    # and end at 10 076 km, in the burst: the retake goes back to 8076 km (before 10 000 km,
    # so the approach is engaged, up to 10 076 km). From 8652 km the steps are held to half
    # the room left, 462, 231, 115.5, 57.75 km; the last ends at 10 018.25 km, in the burst
    # (it began at 10 000 km, before the approach's end), and is retaken back to 8652 km at
    # 288 km, with the approach up to 10 018.25 km: held 288 km, then half the room, down to
    # the floor; the 18 km step ends in the burst beside its 5 km proposal (within 4x), the
    # shrink holds 9 km, then 5 km steps.
    burst_stand_ins(True)
    steps, _ = _run(_case(6))
    got = [(round(x / KM, 3), round(d / KM, 3), why) for x, d, why in _starts(steps)
           if 8600 * KM < x < 10_021 * KM]
    assert got == [(8652.0, 288.0, "retaken"), (8940.0, 288.0, "held"),
                   (9228.0, 395.125, "approach"), (9623.125, 197.562, "approach"),
                   (9820.688, 98.781, "approach"), (9919.469, 49.391, "approach"),
                   (9968.859, 24.695, "approach"), (9993.555, 18.0, "approach"),
                   (10011.555, 9.0, "shrink"), (10020.555, 5.0, "depth")]
    assert max(_ratios(steps[:-1])) <= 2.0 + 1e-12
    first = next(s for s in steps if s.limited_by == "retaken")
    assert first.approach.until == pytest.approx(10_000 * KM) and not first.approach.engaged
    assert steps[-1].approach.engaged and steps[-1].approach.floor == pytest.approx(18 * KM)


def test_without_the_approach_the_grown_steps_jump_the_burst(burst_stand_ins):
    # the same run with the approach ignored: retaken three times, the steps grow back to
    # 500 km and one from 9940 km ends at 10 440 km, past the whole 300 km burst
    burst_stand_ins(False)
    steps, _ = _run(_case(6))
    assert not [x for x, _, _ in _starts(steps) if 10_000 * KM <= x < 10_300 * KM]


def test_a_run_resumed_in_an_approach_goes_on_as_the_whole_run(burst_stand_ins):
    burst_stand_ins(True)
    whole, passed = _run(_case(6))
    n = next(i for i, (_, steps) in enumerate(passed) if steps[-1].limited_by == "approach")
    done = passed[n][1]
    resumed, _ = _run(_case(6), done=done)
    assert [(s.index, s.distance, s.limited_by) for s in resumed] == [
        (s.index, s.distance, s.limited_by) for s in whole]


def _recovering(position: float) -> float:
    """A jump that recovers: 10 km allowed at 10 000 km, rising linearly to 500 km at
    11 000 km; 500 km elsewhere."""
    x = (position - 10_000 * KM) / (1000 * KM)
    return (10 + 490 * x) * KM if 0.0 <= x < 1.0 else 500 * KM


@pytest.mark.parametrize("most, within", [(2, False), (None, True)])
def test_three_retakes_keep_the_steps_within_twice_where_a_jump_recovers(monkeypatch, most,
                                                                         within):
    # Behind such a jump each retake ends the step earlier, where the qR proposal is shorter
    # still (as behind one step of the USFD network late in its run). With at most two retakes
    # a step retaken twice stands and blocks the retakes before it: the step after it is
    # more than twice shorter (56.1 km, then 24.5 km); with the run's MAX_RETAKES (three)
    # the chain goes back and every pair stays within 2x.
    calls: list = []
    monkeypatch.setattr(runner, "wear_step", _stand_in(calls, _recovering, limit="qR"))
    monkeypatch.setattr(runner, "section_tables", lambda *a, **k: {0: {}})
    monkeypatch.setattr(limits, "measures_of", lambda profiles, *a, **k: profiles["outer"])
    monkeypatch.setattr(limits, "first_crossing", lambda *a: None)
    if most is not None:
        monkeypatch.setattr(runner, "MAX_RETAKES", most)
    steps, _ = _run(_case(6))
    assert sum(s.distance for s in steps) == pytest.approx(2.0e7)
    assert max(s.retakes for s in steps) <= runner.MAX_RETAKES
    assert (max(_ratios(steps[:-1])) <= 2.0 + 1e-12) is within


# bursts (start km, length km, fold of the rate) of a made-up run of many flange bursts, as
# the Jendel network's (docs/methods.md §10, "Beyond 1000 km")
BURSTS = ((2653, 46, 20), (3194, 50, 3), (4025, 276, 3), (4717, 68, 50), (5578, 275, 100),
          (6071, 6, 30), (6882, 246, 50), (7278, 27, 3), (9535, 21, 3), (10680, 26, 50),
          (11705, 103, 100), (12161, 270, 50), (12191, 112, 3), (12802, 232, 50),
          (13377, 166, 50), (14976, 170, 5), (17560, 217, 3), (18303, 150, 5),
          (18443, 26, 100), (18941, 50, 10))


def _bursts(position: float) -> float:
    for start, length, fold in BURSTS:
        if start * KM <= position < (start + length) * KM:
            return 500 * KM / fold
    return 500 * KM


@pytest.mark.parametrize("held, within", [(1, False), (2, True)])
def test_the_steps_before_a_retaken_one_stay_within_reach(monkeypatch, held, within):
    # A retake of the oldest step of the window used to leave the retaken step alone in it:
    # a jump right after it could not be taken up by the steps before it, out of reach (on
    # the Jendel network a 103 km step, then 9.6 km at 28 times the rate). With the older
    # steps held (runner.HELD = 2, the window filled again from them) every pair here stays
    # within 2x; with the window as it was (HELD = 1) some pair does not. Either way a run
    # resumed at any step rebuilds the steps the whole run held there and goes on as it did.
    calls: list = []
    monkeypatch.setattr(runner, "wear_step", _stand_in(calls, _bursts))
    monkeypatch.setattr(runner, "section_tables", lambda *a, **k: {0: {}})
    monkeypatch.setattr(limits, "measures_of", lambda profiles, *a, **k: profiles["outer"])
    monkeypatch.setattr(limits, "first_crossing", lambda *a: None)
    monkeypatch.setattr(runner, "HELD", held)
    whole, passed = _run(_case(6))
    assert (max(_ratios(whole[:-1])) <= 2.0 + 1e-12) is within
    key = [(s.index, s.distance, s.limited_by) for s in whole]
    for _, done in passed:
        resumed, _ = _run(_case(6), done=done)
        assert [(s.index, s.distance, s.limited_by) for s in resumed] == key
