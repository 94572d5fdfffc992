"""A wear step's non-Hertzian tables of only the nodes its wheelsets reach (docs/methods.md §19).

The reference is the same step on whole tables: each node of a table is found on its own
(tests/contact/test_nonhertz_tables.py), so a step on tables of the nodes its wheelsets
reach, and one whose wheelset went past them and that was simulated again on whole tables,
must give the very numbers of the step on whole tables, bit for bit.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from reference_data import REPO_ROOT

from wearsim.case.schema import load_case
from wearsim.case.translate import geometry_table, kp_tables, load_profile, model_from_case
from wearsim.conventions import GROUPS
from wearsim.dynamics.model import UntabulatedNode, simulate
from wearsim.errors import PhysicsError
from wearsim.study.runner import displaced_by, initial_profiles, wear_step

CASES = REPO_ROOT / "cases"


@pytest.fixture(scope="module")
def steps():
    """R500 with Kik-Piotrowski's patches: a first step, and the second on whole tables."""
    case = load_case(CASES / "r500.yaml", ["contact.normal=kp"])
    first = wear_step(case, 1, initial_profiles(case))
    whole = wear_step(case, 2, first.profiles_after, tables=first.tables_after)
    return case, first, whole


def _assert_same_step(a, b):
    assert a.distance == b.distance and a.limited_by == b.limited_by
    for w in b.depth:
        assert np.array_equal(a.depth[w], b.depth[w]), w
    for g in GROUPS:
        assert a.metrics[g] == b.metrics[g]
        assert np.array_equal(a.profiles_after[g].z, b.profiles_after[g].z)
    for ra, rb in zip(a.sections, b.sections, strict=True):
        assert np.array_equal(ra.simulation.state, rb.simulation.state)


def test_the_leading_wheelsets_displacement_range_in_the_curve(steps):
    """On R500 at 150 km/h the outer wheelsets (1 and 4) run flanging, several mm towards
    the outer (left) rail of the right-hand curve, and a little the other way on the way in."""
    case, first, whole = steps
    lo, hi = displaced_by(first.sections)["outer"]
    assert -9e-3 < lo < -4e-3 and 0.0 <= hi < 3e-3


def test_a_step_on_the_nodes_its_wheelsets_reach_has_the_whole_tables_numbers(steps):
    case, first, whole = steps
    part = wear_step(case, 2, first.profiles_after, tables=first.tables_after,
                     displaced=displaced_by(first.sections))
    assert whole.contact_retabulated == 0 and part.contact_retabulated == 0
    assert part.contact_positions < 0.8 * whole.contact_positions
    _assert_same_step(part, whole)


def test_a_wheelset_past_the_tabulated_nodes_has_its_step_simulated_on_whole_tables(steps):
    case, first, whole = steps
    narrow = {g: (-1e-4, 1e-4) for g in GROUPS}
    again = wear_step(case, 2, first.profiles_after, tables=first.tables_after, displaced=narrow)
    assert again.contact_retabulated == 1
    assert again.contact_positions == whole.contact_positions
    _assert_same_step(again, whole)


def test_the_dynamics_stops_at_an_untabulated_node_and_not_as_a_physics_failure():
    """A table of the nodes within 1 mm of the centre: the leading wheelset leaves them in
    the transition; the simulation stops with UntabulatedNode (which pickles, for the
    section pool), not with a PhysicsError, and says when and which wheelset."""
    case = load_case(CASES / "r500.yaml", ["contact.normal=kp"])
    table = geometry_table(case)
    kp = kp_tables(case, (table,), (load_profile(case, "wheel"),), dy_range=(-1e-3, 1e-3))
    model, _, duration = model_from_case(case, tables=table, kp=kp)
    s = case.simulation
    with pytest.raises(UntabulatedNode) as caught:
        simulate(model, duration, s.time_step, s.output_step)
    stop = caught.value
    assert not isinstance(stop, PhysicsError)
    assert 0.0 < stop.time < duration and stop.wheelset in range(4)
    again = pickle.loads(pickle.dumps(stop))
    assert (again.time, again.wheelset) == (stop.time, stop.wheelset)
    assert "untabulated node" in str(again)


def test_sections_in_a_pool_on_tables_of_the_reached_nodes_give_the_serial_numbers():
    """Two sections in two processes (what ``wearsim run`` does on two cores): on tables of
    the nodes the first step reached, and with a range so narrow that a wheelset goes past
    it in a pool process (the step simulated again on whole tables), the serial numbers of
    whole tables bit for bit."""
    from wearsim.study.runner import section_pool

    case = load_case(CASES / "two_sections.yaml", ["contact.normal=kp", "run.workers=2"])
    first = wear_step(case, 1, initial_profiles(case))
    serial = wear_step(case, 2, first.profiles_after, tables=first.tables_after)
    narrow = {g: (-1e-4, 1e-4) for g in GROUPS}
    with section_pool(case) as pool:
        assert pool is not None
        reached = wear_step(case, 2, first.profiles_after, tables=first.tables_after,
                            pool=pool, displaced=first.displaced)
        again = wear_step(case, 2, first.profiles_after, tables=first.tables_after, pool=pool,
                          displaced=narrow)
    assert (reached.contact_retabulated, again.contact_retabulated) == (0, 1)
    _assert_same_step(reached, serial)
    _assert_same_step(again, serial)
