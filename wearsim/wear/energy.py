"""Frictional-work (energy) wear laws: the USFD Tγ/A wear function (docs/methods.md §20).

The University of Sheffield (USFD) wear function gives the mass worn off a surface per
metre rolled and per mm² of contact area as a function of the wear number per unit area
``x = Tγ/A`` (N/mm²), from twin-disc tests, in three bands:

    mild          x <  x1:         K = k_mild x
    severe        x1 <= x <= x2:   K = k_severe
    catastrophic  x >  x2:         K = k_cat x + c_cat          (µg m⁻¹ mm⁻²)

Default coefficients (R8T wheel steel against UIC60 900A rail): k_mild = 5.3, x1 = 10.4,
k_severe = 55.0, x2 = 77.2, k_cat = 61.9, c_cat = -4778.7; Lewis & Dwyer-Joyce,
Proc. IMechE Part J 218 (2004) 467-478, as used by Braghin, Lewis, Dwyer-Joyce & Bruni,
Wear 261 (2006) 1253-1264. The bands meet at x1 (5.3 · 10.4 = 55.1 ≈ 55); the published
catastrophic line is zero at x2 (61.9 · 77.2 - 4778.7 = -0.02), so K falls from 55 to 0
at x2 and passes 55 again only at x = 78.1. wearsim keeps the published values as they
are (the case can change every one of them) and clips K at zero.

Tγ is the frictional power of the contact divided by the rolling speed,
``Tγ = Σ |τ| |v_slip| ΔA / V`` over the FASTSIM cells (N; equal to ``Fx υξ + Fy υη`` at
full sliding without spin), and ``A = π a b`` the Hertz ellipse area (on a non-Hertzian
patch, the area of its strips). The law is applied
per contact, as the published function was measured (one Tγ/A per twin-disc contact);
the contact's mass loss is then spread over the cells in proportion to each cell's
frictional power, so that the depth across the patch follows where the work is done.
Mass is turned into volume with the steel's density ρ.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

# the bands of the USFD function, in the order of the band volumes the kernel returns
USFD_BANDS = ("mild", "severe", "catastrophic")

# 1 µg m⁻¹ mm⁻² = 1e-9 kg / (1 m · 1e-6 m²) = 1e-3 kg m⁻³
UG_PER_M_MM2 = 1e-3


@dataclass(frozen=True)
class UsfdLaw:
    """Coefficients of the USFD Tγ/A wear function of one body (wheel or rail).

    ``k_mild`` (µg m⁻¹ mm⁻² per N mm⁻²), ``k_severe`` (µg m⁻¹ mm⁻²), ``k_cat`` and
    ``c_cat`` of the catastrophic line, the band limits ``x_mild``, ``x_severe``
    (N/mm²), the steel density (kg/m³) and a factor (lubrication, weather).
    """

    k_mild: float = 5.3
    x_mild: float = 10.4
    k_severe: float = 55.0
    x_severe: float = 77.2
    k_cat: float = 61.9
    c_cat: float = -4778.7
    density: float = 7850.0
    factor: float = 1.0

    def as_array(self) -> np.ndarray:
        """The parameters in the order the compiled kernels take them."""
        return np.array([self.k_mild, self.x_mild, self.k_severe, self.x_severe, self.k_cat,
                         self.c_cat, self.density, self.factor])

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def usfd_band(tgamma_per_area: ArrayLike, law: UsfdLaw) -> np.ndarray:
    """Index into :data:`USFD_BANDS` of Tγ/A (N/mm²); vectorised."""
    x = np.asarray(tgamma_per_area, float)
    return np.where(x < law.x_mild, 0, np.where(x <= law.x_severe, 1, 2))


def usfd_wear_rate(tgamma_per_area: ArrayLike, law: UsfdLaw) -> np.ndarray:
    """USFD wear rate K(Tγ/A) in µg per metre rolled per mm² of contact (times factor).

    ``tgamma_per_area`` in N/mm². Mild ``k_mild x``, severe ``k_severe``, catastrophic
    ``k_cat x + c_cat`` (never below zero).
    """
    x = np.asarray(tgamma_per_area, float)
    band = usfd_band(x, law)
    k = np.where(band == 0, law.k_mild * x,
                 np.where(band == 1, law.k_severe, law.k_cat * x + law.c_cat))
    return law.factor * np.maximum(k, 0.0)


def usfd_volume_per_metre(tgamma: ArrayLike, a: ArrayLike, b: ArrayLike, law: UsfdLaw
                          ) -> np.ndarray:
    """Worn volume per metre rolled (m³/m) of contacts with Tγ (N) on ellipses a, b (m).

    ``V' = K(Tγ / (π a b)) · π a b / ρ`` with K in kg m⁻³ (µg m⁻¹ mm⁻² × 1e-3) and the
    area in m²: the hand calculation of docs/methods.md §20.
    """
    area = math.pi * np.asarray(a, float) * np.asarray(b, float)
    x = np.asarray(tgamma, float) / (area * 1e6)
    return usfd_wear_rate(x, law) * UG_PER_M_MM2 * area / law.density


@njit(cache=True, inline="always")
def usfd_band_nb(x, law):
    """Scalar :func:`usfd_band`; ``law`` = UsfdLaw.as_array()."""
    if x < law[1]:
        return 0
    if x <= law[3]:
        return 1
    return 2


@njit(cache=True, inline="always")
def usfd_wear_rate_nb(x, law):
    """Scalar :func:`usfd_wear_rate` (µg m⁻¹ mm⁻²) of Tγ/A = ``x`` (N/mm²)."""
    band = usfd_band_nb(x, law)
    if band == 0:
        k = law[0] * x
    elif band == 1:
        k = law[2]
    else:
        k = law[4] * x + law[5]
    return law[7] * max(k, 0.0)


@njit(cache=True)
def usfd_cell_wear_nb(cells, a, b, V, law, out_strip_depth, out_band_rate):
    """USFD wear of one passage through a FASTSIM contact, per strip (docs/methods.md §20).

    ``cells`` is the (9, m, n) field of :func:`wearsim.contact.fastsim.fastsim_cells_nb`
    of a Hertz ellipse with semi-axes ``a``, ``b`` (m): :func:`usfd_strip_cell_wear_nb`
    with strips of width 2b/m and the contact area ``A = π a b``. Fills
    ``out_strip_depth`` (m,) [m] and ``out_band_rate`` (4,) [m³/s], returns dV/dt [m³/s].
    """
    m = cells.shape[1]
    return usfd_strip_cell_wear_nb(cells, np.full(m, 2.0 * b / m), math.pi * a * b, V, law,
                                   out_strip_depth, out_band_rate)


@njit(cache=True)
def usfd_strip_cell_wear_nb(cells, widths, area, V, law, out_strip_depth, out_band_rate):
    """USFD wear of one passage through a patch of strips of widths ``widths`` (m,) [m]
    and contact area ``area`` [m²] (docs/methods.md §20; a non-Hertzian patch, §19).

    The contact's frictional power ``P = Σ |τ| |v_slip| ΔA`` over the cells gives
    ``Tγ = P / V`` and ``x = Tγ / A`` (in N/mm²); the contact wears the volume rate
    ``dV/dt = K(x) · 1e-3 · A / ρ · V`` (m³/s), shared among the cells by their
    frictional power. Strip i's ring loses ``Σ_j (dV/dt)_ij / (width_i V)`` in one passage
    (m, normal to the surface), as in Archard's kernel. Fills ``out_strip_depth`` (m,)
    and ``out_band_rate`` (4,) (the rate in the contact's band, index 0..2), returns dV/dt.
    """
    m = cells.shape[1]
    n = cells.shape[2]
    out_band_rate[:] = 0.0
    out_strip_depth[:] = 0.0
    power = 0.0
    for i in range(m):
        for j in range(n):
            tau = (cells[3, i, j] ** 2 + cells[4, i, j] ** 2) ** 0.5
            v = (cells[6, i, j] ** 2 + cells[7, i, j] ** 2) ** 0.5
            w = tau * v * cells[8, i, j]
            out_strip_depth[i] += w
            power += w
    if not (power > 0.0 and area > 0.0):
        out_strip_depth[:] = 0.0
        return 0.0
    x = power / V / (area * 1e6)
    rate = usfd_wear_rate_nb(x, law) * 1e-3 * area / law[6] * V
    for i in range(m):
        out_strip_depth[i] = rate * (out_strip_depth[i] / power) / (widths[i] * V)
    out_band_rate[usfd_band_nb(x, law)] = rate
    return rate
