"""The regression guards' fingerprints (tests/fingerprint.py) see what they must and no less.

Expected: noise of 1e-8 of an array's scale on every value, the size of the differences
between numpy's AVX-512 and AVX2 kernels on one run, passes; a change of 1e-5 of the scale
over one block, a single value moved by 1 % of the scale in an array of 1000, a NaN more,
an integer changed, a shape changed or a name missing are each reported.
"""

from __future__ import annotations

import numpy as np
from fingerprint import RTOL, differences, fingerprints, rounded

RNG = np.random.default_rng(7)
BASE = {"depth": RNG.random(1000) * 1e-6, "history": RNG.standard_normal((400, 4, 2)) * 3e4,
        "flags": RNG.random(300) > 0.5, "scalar": np.asarray(0.0325)}


def _changed(name, change):
    arrays = {k: np.array(v, copy=True) for k, v in BASE.items()}
    arrays[name] = change(arrays[name])
    return differences(rounded(fingerprints(BASE.items())), fingerprints(arrays.items()))


def test_noise_of_another_processor_passes():
    def noise(a):
        return a + 1e-8 * np.max(np.abs(a)) * RNG.choice([-1.0, 1.0], a.shape)

    assert _changed("depth", noise) == []
    assert _changed("history", noise) == []
    assert _changed("scalar", lambda a: a * (1 + 1e-9)) == []


def test_changes_beyond_the_tolerance_are_reported():
    def one_block(a):
        a[:125] += 1e-5 * np.max(np.abs(a))
        return a

    def one_value(a):
        a[500] += 0.01 * np.max(np.abs(a))
        return a

    def nan(a):
        a.flat[17] = np.nan
        return a

    def flip(a):
        a[3] = not a[3]
        return a

    assert _changed("depth", one_block) and _changed("depth", one_value)
    assert _changed("history", nan)[0].startswith("history: NaN counts")
    assert _changed("flags", flip)[0].startswith("flags: sums")
    assert _changed("scalar", lambda a: a * (1 + 10 * RTOL))
    assert _changed("depth", lambda a: a[:-1])[0].startswith("depth: shape")
    assert differences(fingerprints(BASE.items()), {})[0].endswith("missing")
