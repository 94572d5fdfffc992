"""Rewrite tests/data/run_fingerprints.json.gz from the current code.

Only for a change that is meant to change the numbers (a physics fix, a new default): run
``python tests/data/update_fingerprints.py`` from the repository root, check that the
changed numbers are explained by the change (and that the independent checks of the other
tests still pass), and commit the new fingerprints with the change, saying why they moved.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

TESTS = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(TESTS))

from fingerprint import (  # noqa: E402
    REGRESSION_RUNS,
    differences,
    read_json_gz,
    rounded,
    run_regression_cases,
    write_json_gz,
)

FINGERPRINTS = TESTS / "data" / "run_fingerprints.json.gz"


def main() -> None:
    old = read_json_gz(FINGERPRINTS)["files"] if FINGERPRINTS.exists() else {}
    with tempfile.TemporaryDirectory() as tmp:
        new = rounded(run_regression_cases(Path(tmp), TESTS.parent))
    record = {
        "about": "fingerprints of the numbers of each file (tests/fingerprint.py); written by "
                 "tests/data/update_fingerprints.py, checked by "
                 "tests/study/test_regression_fingerprint.py",
        "commands": {name: "wearsim " + " ".join(args).replace("{folder}/", "")
                     for name, args in REGRESSION_RUNS.items()},
        "files": new,
    }
    write_json_gz(FINGERPRINTS, record)
    for name, prints in new.items():
        changed = differences(old[name], prints) if name in old else ["new"]
        print(f"{'unchanged' if not changed else 'CHANGED  '} {name}"
              + "".join(f"\n    {line}" for line in changed))


if __name__ == "__main__":
    main()
