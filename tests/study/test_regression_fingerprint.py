"""Regression guard: the numbers of two short runs are those of before, within 1e-6.

A 3-step R500 wear run (``wearsim run cases/r500.yaml --set run.steps=3``) and a 2-step
comparison of both pipelines on R1000 (``wearsim compare jendel persson cases/r1000.yaml
--set run.steps=2``); every dataset and numeric attribute of each HDF5 file is
fingerprinted (tests/fingerprint.py: block means and RMS, NaN counts, integer sums) and
compared with tests/data/run_fingerprints.json.gz within 1e-6 of each array's scale, a
tolerance that the numbers of another processor (numpy's other SIMD kernels) keep.

This is a guard against unintended changes (refactoring, a changed default), not a check
of the physics: the stored fingerprints are wearsim's own output. The numbers behind them
are checked independently elsewhere: Archard's law by hand at full sliding and the volume
bookkeeping of the wear pipelines (tests/study/test_run.py, tests/wear/), Hertz, Kalker and
FASTSIM against CONTACT and Kalker's published table (tests/contact/), the dynamics against
steady-state solutions and Klingel's wavelength (tests/dynamics/).

The runs compile the numba kernels afresh in their own process (see
:func:`fingerprint.run_regression_cases`), which takes about a minute.

When a change is meant to change the numbers, rewrite the fingerprints with
``python tests/data/update_fingerprints.py`` and commit them with the change, saying why.
"""

from __future__ import annotations

from fingerprint import REGRESSION_FILES, differences, read_json_gz, run_regression_cases
from reference_data import DATA, REPO_ROOT


def test_short_runs_give_the_recorded_numbers(tmp_path):
    stored = read_json_gz(DATA / "run_fingerprints.json.gz")["files"]
    assert sorted(stored) == sorted(REGRESSION_FILES)
    current = run_regression_cases(tmp_path, REPO_ROOT)
    changed = [f"{name}: " + "; ".join(found) for name in REGRESSION_FILES
               if (found := differences(stored[name], current[name]))]
    assert not changed, ("numbers changed; if that is meant, run "
                         "python tests/data/update_fingerprints.py: " + " | ".join(changed))
