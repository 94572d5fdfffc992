"""Speed of the contact geometry step: one table (601 positions) and one look-up.

Run: ``python benchmarks/geometry.py``. Prints the time to build a table for S1002 on UIC60
(1:40 and 1:30, ±15 mm at 0.05 mm, both wheels, up to three points per wheel), the time of a
look-up from compiled code, and the ratio to the issue's aim (0.2 s per table on one core).
``--quick``: one table of each and a thousand look-ups, only to check that the script runs.
"""

from __future__ import annotations

import time

import numba as nb
import numpy as np
from _quick import quick_run

from wearsim.contact.geometry import (
    WheelsetOnTrack,
    contact_table,
    displacement_grid,
    lookup_nb,
    pack_table,
)
from wearsim.profiles.profile import s1002, uic60


@nb.njit(cache=True)
def _many_lookups(points, wheelset, dy0, ddy, positions, out_p, out_w):
    total = 0.0
    for y in positions:
        lookup_nb(points, wheelset, dy0, ddy, y, out_p, out_w)
        total += out_w[2]
    return total


def main() -> None:
    quick = quick_run(__doc__, "one repeat, few look-ups")
    repeats, lookups = (1, 1000) if quick else (5, 1_000_000)
    nb.set_num_threads(1)
    wheel, rail = s1002(), uic60()
    dy = displacement_grid(0.015, 5e-5)
    for ratio in ("1:40", "1:30"):
        setup = WheelsetOnTrack(rail_inclination=1 / float(ratio.split(":")[1]))
        contact_table((wheel, wheel), (rail, rail), setup, dy)  # compile / load the cache
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            table = contact_table((wheel, wheel), (rail, rail), setup, dy)
            times.append(time.perf_counter() - t0)
        best = min(times)
        print(f"table S1002/UIC60 {ratio}, {dy.size} positions: best {best * 1e3:.1f} ms, "
              f"median {np.median(times) * 1e3:.1f} ms  (aim 200 ms: {0.2 / best:.1f}x faster)")
    points, wheelset, dy0, ddy = pack_table(table)
    out_p = np.empty(points.shape[:3])
    out_w = np.empty(wheelset.shape[0])
    positions = np.random.default_rng(0).uniform(-0.012, 0.012, lookups)
    _many_lookups(points, wheelset, dy0, ddy, positions[:10], out_p, out_w)
    t0 = time.perf_counter()
    _many_lookups(points, wheelset, dy0, ddy, positions, out_p, out_w)
    per = (time.perf_counter() - t0) / positions.size
    print(f"look-up from compiled code (2 wheels x 3 points x 10 fields): {per * 1e9:.0f} ns")


if __name__ == "__main__":
    main()
