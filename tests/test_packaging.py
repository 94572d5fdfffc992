"""The build compiles the kernels with the packages the installation runs them with."""

from __future__ import annotations

import tomllib

from reference_data import REPO_ROOT


def _name(requirement: str) -> str:
    for mark in "<>=!~[ ;":
        requirement = requirement.split(mark)[0]
    return requirement.strip().lower()


def test_build_requirements_are_run_time_requirements_with_the_same_bounds():
    """numba's cache is valid only for the numba version that wrote it: the build's numba
    (and the packages the precompiled step imports) must be bound as at run time."""
    meta = tomllib.loads((REPO_ROOT / "pyproject.toml").read_text())
    runtime = {_name(r): r for r in meta["project"]["dependencies"]}
    build = [r for r in meta["build-system"]["requires"] if _name(r) != "setuptools"]
    assert {_name(r) for r in build} >= {"numba", "numpy", "scipy", "pyyaml", "h5py"}
    for r in build:
        assert runtime.get(_name(r)) == r, r
