"""The speed benchmarks in benchmarks/ still run against the current code.

The benchmarks are run by hand, so a change of the package's API broke one of them
unnoticed. Each script's ``--quick`` runs it end to end in its cheapest form (one repeat,
the smallest cases, the fewest steps; files in a temporary folder), so its figures mean
nothing: the check is only that it exits 0, as a user runs it from the repository's folder.
"""

from __future__ import annotations

import subprocess
import sys

import pytest
from reference_data import REPO_ROOT

SCRIPTS = sorted(p for p in (REPO_ROOT / "benchmarks").glob("*.py") if not p.name.startswith("_"))


def test_the_benchmarks_are_found():
    assert len(SCRIPTS) >= 12


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.stem for s in SCRIPTS])
def test_benchmark_runs_quick(script):
    result = subprocess.run([sys.executable, str(script), "--quick"], cwd=REPO_ROOT,
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    assert "quick run: the figures only show that the script runs" in result.stdout
