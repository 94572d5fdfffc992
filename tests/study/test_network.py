"""The network case, per-section speed and friction, and running both directions.

Expected values: the cant deficiency I = 11.8 V²/R - D (mm; V km/h, R m; 1500 mm between
rail centres) of each section; the fore-aft and left-right mirror of the vehicle that
maps wheelset j to 5 - j on the same side (wearsim/study/network.py).
"""

from __future__ import annotations

import numpy as np
import pytest
from reference_data import REPO_ROOT

from wearsim.case.schema import load_case
from wearsim.case.translate import material, model_from_case, section_friction, section_speed
from wearsim.conventions import GROUPS, WHEEL_IDS, wheel_groups
from wearsim.study.network import both_directions, reversed_wheel

CASES = REPO_ROOT / "cases"


def test_network_sections_keep_the_cant_deficiency_low():
    case = load_case(CASES / "network.yaml")
    assert len(case.track) == 7 and case.track[0].radius is None
    radii = [t.radius for t in case.track[1:]]
    assert min(radii) == 300.0 and max(radii) == 3000.0
    for k, t in enumerate(case.track):
        v = section_speed(case, k) * 3.6
        if t.radius is not None:
            deficiency = 11.8 * v ** 2 / t.radius - t.cant * 1e3
            assert 0.0 < deficiency <= 80.0  # mm; well inside EN 13803's limits
    assert sum(t.network_length for t in case.track) == pytest.approx(91e3)


def test_section_speed_and_friction_override_the_case_values():
    case = load_case(CASES / "network.yaml", ["track.2.speed=null", "track.2.friction=null"])
    assert section_speed(case, 2) == pytest.approx(150.0 / 3.6)  # simulation.speed of study
    assert section_friction(case, 2) == 0.5 and material(case, 2).friction == 0.5
    assert section_friction(case, 6) == 0.30 and material(case, 6).friction == 0.30
    model, _, duration = model_from_case(case, 6)
    assert duration == pytest.approx(300.0 / (75.0 / 3.6))


def test_reversed_wheel_maps_wheelset_j_to_5_minus_j_on_the_same_side():
    assert reversed_wheel("111l") == "122l" and reversed_wheel("112r") == "121r"
    assert all(reversed_wheel(reversed_wheel(w)) == w for w in WHEEL_IDS)


def test_both_directions_averages_partners_and_keeps_the_groups():
    rng = np.random.default_rng(1)
    values = {w: rng.random(5) for w in WHEEL_IDS}
    groups = wheel_groups()
    values.update({g: np.mean([values[w] for w in groups[g]], axis=0) for g in GROUPS})
    both = both_directions(values)
    assert np.allclose(both["111l"], 0.5 * (values["111l"] + values["122l"]))
    assert np.allclose(both["111l"], both["122l"])
    for g in GROUPS:
        assert both[g] is values[g]
        assert np.allclose(np.mean([both[w] for w in groups[g]], axis=0), values[g])


def test_short_network_run_completes(tmp_path):
    from wearsim.case.schema import validate_case
    from wearsim.results.runfile import read_run_end, step_distances
    from wearsim.study.runner import run_case

    full = load_case(CASES / "network.yaml", ["run.steps=2", "wear.m=8"])
    document = {**full.document, "track": [full.document["track"][i] for i in (0, 6)]}
    case = validate_case(document, CASES / "network.yaml")  # the tangent and the R300
    assert [t.radius for t in case.track] == [None, 300.0]
    out = run_case(case, tmp_path / "n.h5")
    distances = step_distances(out)
    assert len(distances) == 2 and all(1e3 <= d <= 50e3 for d in distances)
    assert distances[1] <= 2.0 * distances[0] + 1e-6
    end = read_run_end(out)
    assert end["stopped_by"] == "run.steps" and end["distance"] == pytest.approx(sum(distances))
    # both directions: each wheel wears as its partner (wheelset j as 5 - j), so the file
    # keeps one dataset per pair, under both names, with the same numbers as the step's
    import h5py

    from wearsim.study.network import reversed_wheel as partner

    with h5py.File(out) as f:
        wheels = f["steps/0002/wear/wheels"]
        for w in WHEEL_IDS:
            assert wheels[w] == wheels[partner(w)]  # one object, two names
            assert (w in wheels[w].attrs["long_name"]
                    and partner(w) in wheels[w].attrs["long_name"])
        seen = []
        wheels.visititems(lambda name, obj: seen.append(name))  # each object once
        assert len(seen) == 4


def test_usfd_network_is_the_network_with_the_usfd_law(tmp_path):
    """cases/network_usfd.yaml differs from network.yaml only in its name and wear law,
    and a short run of it (tangent and R300, two steps) wears in the USFD bands."""
    from wearsim.case.schema import validate_case
    from wearsim.study.runner import run_case

    base, usfd = load_case(CASES / "network.yaml"), load_case(CASES / "network_usfd.yaml")
    assert (base.wear.law, usfd.wear.law) == ("archard", "usfd")
    assert usfd.contact == base.contact and usfd.track == base.track and usfd.run == base.run
    assert {k: v for k, v in usfd.document.items() if k not in ("name", "wear")} == {
        k: v for k, v in base.document.items() if k not in ("name", "wear")}
    full = load_case(CASES / "network_usfd.yaml", ["run.steps=2", "wear.m=8"])
    document = {**full.document, "track": [full.document["track"][i] for i in (0, 6)]}
    out = run_case(validate_case(document, CASES / "network_usfd.yaml"), tmp_path / "u.h5")
    import h5py

    with h5py.File(out) as f:
        regions = f["steps/0002/wear/regions"]
        assert [str(r) for r in regions.attrs["regions"]][:3] == [
            "mild", "severe", "catastrophic"]
        assert regions["outer"][()].sum() > 0.0
