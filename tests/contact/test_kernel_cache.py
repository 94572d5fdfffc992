"""A first run and a later one give the same numbers with non-Hertzian contact.

numba compiles the kernels on a first run and keeps them in its cache; later runs load
them from there. The elastic-strip tables of a wheelset must come out bit for bit the
same either way: over a long network run a difference in the last digits grows into
another path (docs/methods.md §10). Until the overlap scan dropped its fast-math flags,
the table built with freshly compiled kernels differed from the one built with cached
kernels by some 1e-11 of the wheel loads. (The dynamics kernels are checked the same way
in tests/dynamics/test_dynamics_regression.py.)
"""

from __future__ import annotations

import os
import subprocess
import sys

SCRIPT = """
import hashlib, numpy as np
from wearsim.contact.elastic_strips import ELASTIC_STRIPS
from wearsim.contact.geometry import WheelsetOnTrack, contact_table, displacement_grid
from wearsim.contact.kp_tables import kp_table
from wearsim.profiles.profile import s1002, uic60
wheel, rail = s1002(), uic60()
setup = WheelsetOnTrack(rail_inclination=1 / 40)
geo = contact_table((wheel, wheel), (rail, rail), setup, displacement_grid(dy_max=0.008))
table = kp_table(geo, (wheel, wheel), (rail, rail), youngs_modulus=210e9, poisson_ratio=0.28,
                 epsilon=ELASTIC_STRIPS)
digest = hashlib.sha256()
for name, value in sorted(vars(table).items()):
    if isinstance(value, np.ndarray):
        digest.update(name.encode() + np.ascontiguousarray(value).tobytes())
print(digest.hexdigest())
"""


def test_elastic_strip_table_is_the_same_compiled_and_cached(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba_cache"))
    runs = [subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True,
                           text=True, timeout=600, check=True).stdout.strip()
            for _ in range(2)]  # the first compiles the kernels, the second loads them
    assert len(runs[0]) == 64
    assert runs[0] == runs[1]
