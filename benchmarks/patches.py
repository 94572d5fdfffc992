"""Benchmark of the non-Hertzian contact: elastic-strip and Kik-Piotrowski patches and their
FASTSIM cell fields.

S1002 on UIC60 1:40, the right wheel of the wheelset loaded with 100 kN per wheel at
Δy = 3 mm (tread) and 6 mm (flange root). Figures: patches per second for one wheel in a
given position (the whole search along the profile, the strips and the normal problem),
from Python (:func:`wheel_patches`, with its result objects) and of the compiled kernel
alone (what compiled callers such as a time loop pay); strip-wise FASTSIM cell fields per
second, from Python (:func:`patch_fastsim`, which also looks up Kalker's coefficients) and
of the compiled kernel; one loaded-wheelset solve (both wheels' approaches iterated) as
`wearsim patches` does it per displacement. Single-threaded; the kernels are compiled in
a warm-up call first; best of a few repeats.

Tables (wearsim.contact.kp_tables): the build time of the contact geometry table and of its
non-Hertzian tables on the default grid (Δy = ±15 mm in 0.05 mm, 601 nodes; 8 approaches,
20 strips, 20 cells for Kik-Piotrowski's normal problem), alternately, best and median of a
few repeats.
Run: ``python benchmarks/patches.py``; ``--quick``: one call of each (Δy = 3 mm, 12 strips
of 12 cells) and the tables on a 1 mm grid, only to check that the script runs.
"""

from __future__ import annotations

import functools
import time

import numpy as np
from _quick import quick_run

from wearsim.contact.fastsim import CELL_FIELDS, flexibilities_nb
from wearsim.contact.geometry import WheelsetOnTrack, contact_table, displacement_grid
from wearsim.contact.kalker import creep_coefficients
from wearsim.contact.kp_tables import kp_table
from wearsim.contact.nonhertz import (
    EPSILON,
    MAX_PATCHES,
    MIN_COS,
    WheelOverRail,
    patch_fastsim,
    strip_fastsim_cells_nb,
)
from wearsim.contact.patch_search import ELASTIC_STRIPS, patches_nb, wheel_patches
from wearsim.contact.wheelset import loaded_kp
from wearsim.profiles.profile import s1002, uic60

E, NU, G = 210e9, 0.28, 210e9 / 2.56
METHODS = {"elastic strips": ELASTIC_STRIPS, "Kik-Piotrowski": EPSILON}


def _rate(fn, repeats: int = 3, min_time: float = 0.5) -> float:
    """Calls per second of ``fn()`` (best of ``repeats`` runs of at least ``min_time`` s)."""
    fn()
    best = 0.0
    for _ in range(repeats):
        count, t0 = 0, time.perf_counter()
        while count == 0 or time.perf_counter() - t0 < min_time:
            fn()
            count += 1
        best = max(best, count / (time.perf_counter() - t0))
    return best


def _kernels(over, setup, dy, roll, z, patch, m, n, epsilon, rate=_rate):
    """Compiled-kernel rates: (patches per second, FASTSIM cell fields per second)."""
    out = np.zeros((MAX_PATCHES, 13))
    strips = np.zeros((MAX_PATCHES, 9, m))
    e_star = E / (2.0 * (1.0 - NU**2))
    args = (over.y_scan[0], over.scan_step, over.Z_scan, over.slope_scan, over.norm_scan,
            setup.running_circle_half_distance, over.sigma * dy, over.sigma * roll, z, over.u0,
            over.h, over.zr, over.rail_frame, epsilon, e_star, m, n, MIN_COS, out, strips,
            np.zeros(1, np.int64))
    a, b = patch.equivalent_ellipse
    c11, c22, c23, _ = (float(v[0]) for v in creep_coefficients(np.array([a / b]), NU))
    L1, L2, L3 = flexibilities_nb(a, b, G, c11, c22, c23)
    cells = np.empty((len(CELL_FIELDS), m, n))
    fs = (np.ascontiguousarray(patch.strip_s), patch.strip_width, patch.strip_half_length,
          patch.strip_pressure, 0.3, L1, L2, L3, 1e-3, -1e-3, -0.5, n, 41.7, cells)
    return rate(lambda: patches_nb(*args)), rate(lambda: strip_fastsim_cells_nb(*fs))


def main() -> None:
    if quick_run(__doc__, "one call of each, the fewest cases"):
        patch_rates((3e-3,), ((12, 12),), functools.partial(_rate, repeats=1, min_time=0.0))
        tables(repeats=1, dy_step=1e-3)
    else:
        patch_rates()
        tables()


def patch_rates(dys=(3e-3, 6e-3), sizes=((12, 12), (20, 20), (40, 20)), rate=_rate) -> None:
    """The table of patch rates at the displacements ``dys`` (m), ``sizes`` strips × cells."""
    wheel, rail = s1002(), uic60()
    setup = WheelsetOnTrack(rail_inclination=1 / 40)
    over = WheelOverRail(wheel, rail, setup, 1)
    print("| method | Δy | strips × cells | patches/s Python | patches/s kernel | FASTSIM "
          "fields/s Python | FASTSIM fields/s kernel (cells/s) | loaded wheelset solve |")
    print("|---|---|---|---|---|---|---|---|")
    for name, epsilon in METHODS.items():
        loaded_kp((wheel, wheel), (rail, rail), setup, 1e-3, 1e5, youngs_modulus=E,
                  poisson_ratio=NU, epsilon=epsilon)  # compiles
        for dy in dys:
            t0 = time.perf_counter()
            _, roll, z = loaded_kp((wheel, wheel), (rail, rail), setup, dy, 1e5,
                                   youngs_modulus=E, poisson_ratio=NU, epsilon=epsilon)
            solve = time.perf_counter() - t0
            for m, n in sizes:
                _row(name, epsilon, over, setup, dy, roll, z, m, n, solve, rate)


def _row(name, epsilon, over, setup, dy, roll, z, m, n, solve, rate=_rate) -> None:
    def patches():
        return wheel_patches(over, dy, roll, z, youngs_modulus=E, poisson_ratio=NU,
                             m=m, n=n, epsilon=epsilon)
    patch = max(patches(), key=lambda p: p.Fn)

    def cells():
        return patch_fastsim(patch, friction=0.3, shear_modulus=G, poisson_ratio=NU,
                             creep_x=1e-3, creep_y=-1e-3, spin=-0.5, n=n, velocity=41.7)
    kernel, fs_kernel = _kernels(over, setup, dy, roll, z, patch, m, n, epsilon, rate)
    print(f"| {name} | {dy * 1e3:.0f} mm | {m} × {n} | {rate(patches):.0f} | {kernel:.0f} | "
          f"{rate(cells):.0f} | {fs_kernel:.0f} ({fs_kernel * m * n:.2e}) | "
          f"{solve * 1e3:.0f} ms |")


def tables(repeats: int = 5, dy_step: float = 5e-5) -> None:
    """Build times of the geometry table and of its non-Hertzian tables, alternately."""
    wheel, rail = s1002(), uic60()
    setup = WheelsetOnTrack(rail_inclination=1 / 40)
    dy = displacement_grid(0.015, dy_step)
    pair = ((wheel, wheel), (rail, rail))
    geo = contact_table(*pair, setup, dy)
    for epsilon in METHODS.values():
        kp_table(geo, *pair, youngs_modulus=E, poisson_ratio=NU, epsilon=epsilon)  # compiles
    times: dict[str, list[float]] = {"geometry": [], **{k: [] for k in METHODS}}
    for _ in range(repeats):
        t0 = time.perf_counter()
        geo = contact_table(*pair, setup, dy)
        times["geometry"].append(time.perf_counter() - t0)
        for name, epsilon in METHODS.items():
            times[name].append(kp_table(geo, *pair, youngs_modulus=E, poisson_ratio=NU,
                                        epsilon=epsilon).build_time)
    print(f"\n| table ({dy.size} nodes; 8 approaches for the patches) | best | median |")
    print("|---|---|---|")
    for name, t in times.items():
        print(f"| {name} | {min(t):.3f} s | {float(np.median(t)):.3f} s |")


if __name__ == "__main__":
    main()
