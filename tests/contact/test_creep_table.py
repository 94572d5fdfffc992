"""The normalised creep-force table (wearsim.contact.creep_table) against the direct FASTSIM.

Oracles:
- the direct FASTSIM kernel (wearsim.contact.fastsim.fastsim_totals_nb, itself checked against
  Kalker's linear theory, Coulomb and CONTACT in test_fastsim.py) on the same m x n cells,
  at random contacts in the range the dynamics meets (a/b 0.08-12, normalised creepages
  around the saturation and beyond it);
- Kalker's linear theory (published Table E3 coefficients, wearsim.contact.kalker) at
  vanishing creepage: Fx = -G c^2 C11 xi, Fy = -G c^2 C22 eta and Fy = -G c^3 C23 phi;
- Coulomb's limit |F| = mu N at full sliding;
- the similarity the table rests on, checked on the direct kernel itself: FASTSIM's totals
  over mu N depend only on the normalised creepages and a/b.

Measured errors (12 x 12 cells, 20 000 samples per row, a/b 0.08-12; units of mu N for Fx
and Fy, mu N c for Mz; max / rms):

| bound | normalised creepages | Fx | Fy | Mz |
|---|---|---|---|---|
| parabolic | small (sigma 0.05) | 0.29 % / 0.03 % | 0.24 % / 0.02 % | 1.8 % / 0.42 % |
| parabolic | around saturation (sigma 1) | 1.9 % / 0.21 % | 1.7 % / 0.22 % | 3.6 % / 0.38 % |
| parabolic | sliding (sigma 10) | 7.8 % / 0.57 % | 4.0 % / 0.57 % | 7.2 % / 0.50 % |
| elliptic | small | 0.18 % / 0.02 % | 0.19 % / 0.02 % | 2.0 % / 0.48 % |
| elliptic | around saturation | 2.2 % / 0.25 % | 1.8 % / 0.22 % | 4.3 % / 0.43 % |
| elliptic | sliding | 6.7 % / 0.53 % | 3.8 % / 0.48 % | 6.7 % / 0.55 % |

The largest errors are at the knee where a patch with spin reaches full sliding, and at the
extreme a/b. On the 18 492 loaded contact points of the tangent, R1000 and R500 runs
(cases/*.yaml, direct FASTSIM, 10 ms output) the errors in Fx and Fy are 0.59 % and 0.85 % at
most, 0.05 % and 0.11 % rms.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import pytest

from wearsim.contact.creep_table import (
    build_creep_table,
    creep_table_forces_nb,
    normalised_creepages,
)
from wearsim.contact.fastsim import fastsim_totals_nb
from wearsim.contact.kalker import creep_coefficients, linear_creep_forces

G, NU = 8.2e10, 0.28


@nb.njit
def _both(tab, a, b, N, mu, c11, c22, c23, cx, cy, sp, m, n, parabolic):
    """Table and direct totals of each contact: (k, 6)."""
    out = np.zeros((a.size, 6))
    for k in range(a.size):
        r = creep_table_forces_nb(tab, a[k], b[k], N[k], mu[k], G, c11[k], c22[k], c23[k],
                                  cx[k], cy[k], sp[k])
        d = fastsim_totals_nb(a[k], b[k], N[k], mu[k], G, c11[k], c22[k], c23[k], cx[k],
                              cy[k], sp[k], m, n, parabolic)
        for q in range(3):
            out[k, q] = r[q]
            out[k, 3 + q] = d[q]
    return out


def _samples(sigma, count, seed):
    """Random physical contacts whose normalised creepages are N(0, sigma)."""
    rng = np.random.default_rng(seed)
    c = np.exp(rng.uniform(math.log(2e-3), math.log(8e-3), count))
    ratio = np.exp(rng.uniform(math.log(0.08), math.log(12.0), count))
    a, b = c * np.sqrt(ratio), c / np.sqrt(ratio)
    N = rng.uniform(1e3, 1.2e5, count)
    mu = rng.choice([0.3, 0.5], count)
    c11, c22, c23, _ = creep_coefficients(a / b, NU)
    k = G * c**2 / (mu * N)
    xi, eta, phi = (rng.normal(0.0, sigma, count) for _ in range(3))
    return a, b, N, mu, c11, c22, c23, xi / (k * c11), eta / (k * c22), phi / (k * c * c23)


def _errors(bound, sigma, count=20000, seed=7):
    tab = build_creep_table(12, 12, "fastsim", bound)
    s = _samples(sigma, count, seed)
    out = _both(tab, *s, 12, 12, bound == "parabolic")
    a, b, N, mu = s[:4]
    e = (out[:, :3] - out[:, 3:]) / (mu * N)[:, None]
    e[:, 2] /= np.sqrt(a * b)
    return np.abs(e).max(axis=0), np.sqrt(np.mean(e**2, axis=0))


@pytest.mark.parametrize("bound", ["parabolic", "elliptic"])
@pytest.mark.parametrize("sigma,max_err,rms_err", [
    (0.05, (0.005, 0.004, 0.03), (0.0006, 0.0005, 0.008)),
    (1.0, (0.035, 0.03, 0.065), (0.004, 0.004, 0.007)),
    (10.0, (0.12, 0.06, 0.11), (0.009, 0.009, 0.009)),
])
def test_table_matches_direct_fastsim(bound, sigma, max_err, rms_err):
    """Against the direct FASTSIM on the same 12 x 12 cells (bounds: the measured errors of
    the module docstring with a margin of 1.5 to 2)."""
    worst, rms = _errors(bound, sigma)
    assert np.all(worst < max_err), worst
    assert np.all(rms < rms_err), rms


@pytest.mark.parametrize("a_over_b", [0.2, 0.5, 1.0, 2.0, 5.0])
def test_linear_limit_is_kalkers(a_over_b):
    """Vanishing creepage: Kalker's linear theory within 2 % (the direct FASTSIM on 12 x 12
    cells is within 1.5 % of it there; the table adds less than 0.1 %)."""
    tab = build_creep_table(12, 12)
    c = 5e-3
    a, b = c * math.sqrt(a_over_b), c / math.sqrt(a_over_b)
    c11, c22, c23, _ = creep_coefficients(a / b, NU)
    for creep, comp in (((1e-7, 0, 0), 0), ((0, 1e-7, 0), 1), ((0, 0, 1e-5), 1)):
        lin = linear_creep_forces(a, b, G, NU, *creep)[comp]
        ours = creep_table_forces_nb(tab, a, b, 8e4, 0.4, G, float(c11), float(c22),
                                     float(c23), *creep)[comp]
        assert ours == pytest.approx(float(lin), rel=0.02), creep


def test_full_sliding_is_coulomb():
    """Large creepage without spin: |F| = mu N (within 0.5 %), against the creepage."""
    tab = build_creep_table(12, 12)
    a, b, N, mu = 6e-3, 4e-3, 6e4, 0.35
    c11, c22, c23, _ = (float(v) for v in creep_coefficients(a / b, NU))
    for cx, cy in ((0.05, 0.0), (0.0, -0.08), (0.03, 0.04), (-2.0, 0.5)):
        fx, fy, _ = creep_table_forces_nb(tab, a, b, N, mu, G, c11, c22, c23, cx, cy, 0.0)
        assert math.hypot(fx, fy) == pytest.approx(mu * N, rel=0.005)
        assert fx * cx + fy * cy < 0.0


def test_symmetries_are_exact():
    """Reversing all creepages reverses the totals; the mirror y -> -y reverses Fy and Mz."""
    tab = build_creep_table(12, 12)
    a, b, N, mu = 5e-3, 7e-3, 5e4, 0.4
    c11, c22, c23, _ = (float(v) for v in creep_coefficients(a / b, NU))
    args = (tab, a, b, N, mu, G, c11, c22, c23)
    f = creep_table_forces_nb(*args, 2e-3, 1e-3, 0.3)
    assert creep_table_forces_nb(*args, -2e-3, -1e-3, -0.3) == tuple(-v for v in f)
    assert creep_table_forces_nb(*args, 2e-3, -1e-3, -0.3) == (f[0], -f[1], -f[2])


def test_direct_fastsim_depends_on_normalised_creepages_only():
    """The similarity of the table, on the direct kernel: two contacts with different a b,
    N, mu, G and C_ij but the same normalised creepages and a/b give the same totals over
    mu N (Mz over mu N c) to rounding."""
    ratio = 1.7
    results = []
    for c, N, mu, g_mod in ((3e-3, 2e4, 0.3, 8e10), (7e-3, 1.1e5, 0.55, 7e10)):
        a, b = c * math.sqrt(ratio), c / math.sqrt(ratio)
        c11, c22, c23, _ = (float(v) for v in creep_coefficients(ratio, NU))
        k = g_mod * c * c / (mu * N)
        cx, cy, sp = 0.8 / (k * c11), -0.5 / (k * c22), 0.6 / (k * c * c23)
        assert np.allclose(normalised_creepages(a, b, N, mu, g_mod, c11, c22, c23, cx, cy, sp),
                           (0.8, -0.5, 0.6))
        fx, fy, mz = fastsim_totals_nb(a, b, N, mu, g_mod, c11, c22, c23, cx, cy, sp, 12, 12,
                                       True)
        results.append((fx / (mu * N), fy / (mu * N), mz / (mu * N * c)))
    assert np.allclose(results[0], results[1], rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("bound", ["parabolic", "elliptic"])
def test_direct_fastsim_without_spin_is_one_curve(bound):
    """The exact part of the table, on the direct kernel: without spin, FASTSIM's force at
    normalised creepages (xi', eta') on any a/b is the pure longitudinal force of a round
    patch at rho = |(xi', eta')|, turned to the direction of (xi', eta')."""
    par = bound == "parabolic"
    for ratio, xi, eta in ((0.3, 0.7, 1.1), (4.0, 2.5, -0.4), (1.0, 0.05, 0.02)):
        a, b = math.sqrt(ratio), 1.0 / math.sqrt(ratio)
        fx, fy, _ = fastsim_totals_nb(a, b, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, xi, eta, 0.0, 12, 12,
                                      par)
        rho = math.hypot(xi, eta)
        f = -fastsim_totals_nb(1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, rho, 0.0, 0.0, 12, 12,
                               par)[0]
        assert (fx, fy) == pytest.approx((-f * xi / rho, -f * eta / rho), rel=1e-12, abs=1e-14)
