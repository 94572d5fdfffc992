"""Benchmark of the contact core: FASTSIM / FaStrip cells per second and Hertz solves per second.

Single-threaded numba (no parallel loops). The kernels are compiled in a warm-up call
first; each figure is the best of a few repeats. Run: ``python benchmarks/contact.py``;
``--quick``: one repeat of the smallest sizes, only to check that the script runs.
"""

from __future__ import annotations

import time

import numba as nb
import numpy as np
from _quick import quick_run

from wearsim.contact.creep_table import build_creep_table, creep_table_forces_nb
from wearsim.contact.fastsim import _batch, fastsim_totals_nb
from wearsim.contact.hertz import hertz_ellipse
from wearsim.contact.kalker import creep_coefficients


def _contacts(count: int, seed: int = 0):
    """A batch of tread-like contacts with creepages from adhesion to full sliding."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(4e-3, 8e-3, count)
    b = rng.uniform(4e-3, 8e-3, count)
    nu = np.full(count, 0.28)
    c11, c22, c23, _ = creep_coefficients(a / b, nu)
    return dict(
        a=a, b=b, N=rng.uniform(3e4, 1.2e5, count), mu=np.full(count, 0.3),
        G=np.full(count, 8.2e10), C11=c11, C22=c22, C23=c23,
        cx=rng.uniform(-4e-3, 4e-3, count), cy=rng.uniform(-4e-3, 4e-3, count),
        sp=rng.uniform(-1.0, 1.0, count),
    )


def cells_per_second(mn: int, count: int, fastrip: bool = False, parabolic: bool = True,
                     target_cells: float = 3e7, repeats: int = 3) -> float:
    c = _contacts(count)
    V = np.zeros(count)
    out_tot = np.empty((count, 4))
    out_cells = np.empty((count, 0, 0, 0))
    args = (c["a"], c["b"], c["N"], c["mu"], c["G"], c["C11"], c["C22"], c["C23"], c["cx"],
            c["cy"], c["sp"], mn, mn, parabolic, fastrip, V, False, False, out_tot, out_cells)
    _batch(*args)  # warm-up (compiles or loads the cache)
    calls = max(1, int(target_cells / (count * mn * mn)))
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            _batch(*args)
        best = min(best, time.perf_counter() - t0)
    return calls * count * mn * mn / best


def hertz_per_second(count: int = 100_000, repeats: int = 3) -> float:
    rng = np.random.default_rng(1)
    A = rng.uniform(0.5, 2.0, count)
    B = rng.uniform(0.5, 20.0, count)
    N = rng.uniform(3e4, 1.2e5, count)
    hertz_ellipse(A[:10], B[:10], N[:10], 210e9, 0.28)
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        hertz_ellipse(A, B, N, 210e9, 0.28)
        best = min(best, time.perf_counter() - t0)
    return count / best


@nb.njit
def _table_loop(tab, a, b, N, mu, G, c11, c22, c23, cx, cy, sp):
    s = 0.0
    for k in range(a.size):
        s += creep_table_forces_nb(tab, a[k], b[k], N[k], mu[k], G[k], c11[k], c22[k], c23[k],
                                   cx[k], cy[k], sp[k])[1]
    return s


@nb.njit
def _direct_loop(a, b, N, mu, G, c11, c22, c23, cx, cy, sp):
    s = 0.0
    for k in range(a.size):
        s += fastsim_totals_nb(a[k], b[k], N[k], mu[k], G[k], c11[k], c22[k], c23[k], cx[k],
                               cy[k], sp[k], 12, 12, True)[1]
    return s


def table_versus_direct(scale: float, count: int = 200_000, repeats: int = 3):
    """Microseconds per contact of the creep-force table and of the direct FASTSIM 12 x 12
    (the dynamics' defaults), the contacts' creepages multiplied by ``scale``."""
    c = _contacts(count, seed=2)
    args = (c["a"], c["b"], c["N"], c["mu"], c["G"], c["C11"], c["C22"], c["C23"],
            scale * c["cx"], scale * c["cy"], scale * c["sp"])
    tab = build_creep_table(12, 12)
    best = [np.inf, np.inf]
    for _ in range(repeats):  # alternately
        for k, run in enumerate((lambda: _table_loop(tab, *args), lambda: _direct_loop(*args))):
            run()
            t0 = time.perf_counter()
            run()
            best[k] = min(best[k], time.perf_counter() - t0)
    return best[0] / count * 1e6, best[1] / count * 1e6


def main() -> None:
    quick = quick_run(__doc__, "one repeat of the smallest sizes")
    repeats = 1 if quick else 3
    contacts, hertz = (1000, 1000) if quick else (200_000, 100_000)
    sizes, batches, cells = ((16,), (16,), 1.0) if quick else ((16, 24, 50), (16, 10_000), 3e7)
    for scale, label in ((0.02, "small creepage"), (1.0, "adhesion to sliding")):
        t, d = table_versus_direct(scale, contacts, repeats)
        print(f"creep forces, {label:20s}: table {t:.3f} us, direct FASTSIM 12x12 {d:.3f} us "
              "per contact")
    print("single core, numba without parallel loops")
    print(f"{'method':22s} {'m x n':>7s} {'batch':>6s} {'cells/s':>10s} {'contacts/s':>11s}")
    for label, fastrip, parabolic in (("fastsim parabolic", False, True),
                                      ("fastsim elliptic", False, False),
                                      ("fastrip", True, False)):
        for mn in sizes:
            for count in batches:
                r = cells_per_second(mn, count, fastrip, parabolic, cells, repeats)
                print(f"{label:22s} {mn:>3d}x{mn:<3d} {count:>6d} {r:10.3g} {r / mn**2:11.3g}")
    print(f"Hertz (vectorised, {hertz} contacts): {hertz_per_second(hertz, repeats):.3g} "
          "solves/s")


if __name__ == "__main__":
    main()
