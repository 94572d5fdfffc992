"""Hertz normal contact of two elastic bodies (docs/methods.md §5).

Geometry: the undeformed gap near the contact point is ``h = A x^2 + B y^2`` with
x the rolling direction and y lateral; A, B > 0 are the *relative* curvatures

    A = (1/Rwx + 1/Rrx) / 2,   B = (1/Rwy + 1/Rry) / 2

(see :func:`relative_curvatures`). The contact is an ellipse with semi-axes a (along
x) and b (along y) and the pressure

    p(x, y) = p0 sqrt(1 - x^2/a^2 - y^2/b^2),   p0 = 3 N / (2 pi a b).

With g = min(a, b)/max(a, b), k^2 = 1 - g^2, K(k), E(k) the complete elliptic
integrals, rho = 2/(A + B) and the combined modulus 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2
(Kalker 1990, Appendix E; Johnson 1985, §4.2):

    min(A,B)/max(A,B) = g^2 (K - E) / (E - g^2 K)              (eccentricity equation)
    c^3 = (ab)^(3/2) = 3 N rho E / (4 pi E* sqrt(g))
    approach delta   = 2 g c^2 K / (rho E)

and the longer semi-axis lies along the direction of the smaller curvature. Hence
a, b scale with N^(1/3), the approach with N^(2/3), and N = C_h delta^(3/2)
(:func:`hertz_constant`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike
from scipy.special import ellipe, ellipkm1

__all__ = [
    "HertzContact",
    "combined_modulus",
    "curvature_ratio",
    "eccentricity_ratio",
    "hertz_constant",
    "hertz_ellipse",
    "relative_curvatures",
]

# bisection bounds on ln(g): g from 1e-6 (a/b = 1e6) to 1
_LN_G_MIN = np.log(1e-6)
_NEWTON_STEPS = 3


@dataclass(frozen=True)
class HertzContact:
    """Hertz solution, arrays broadcast over the contacts (SI units).

    a: semi-axis along x, the rolling direction [m]; b: lateral semi-axis [m];
    approach: mutual approach of distant points of the two bodies [m];
    p0: peak pressure [Pa]; N: normal force [N].
    """

    a: np.ndarray
    b: np.ndarray
    approach: np.ndarray
    p0: np.ndarray
    N: np.ndarray

    @property
    def c(self) -> np.ndarray:
        """Equivalent radius c = sqrt(a b) [m] used by Kalker's theory."""
        return np.sqrt(self.a * self.b)

    @property
    def a_over_b(self) -> np.ndarray:
        return self.a / self.b

    def pressure(self, x, y) -> np.ndarray:
        """Hertz pressure p(x, y) = p0 sqrt(1 - x^2/a^2 - y^2/b^2) [Pa], zero outside."""
        s = 1.0 - (np.asarray(x) / self.a) ** 2 - (np.asarray(y) / self.b) ** 2
        return self.p0 * np.sqrt(np.clip(s, 0.0, None))


def relative_curvatures(Rwx: ArrayLike, Rwy: ArrayLike, Rrx: ArrayLike,
                        Rry: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Relative curvatures A, B of h = A x^2 + B y^2 from the principal radii [m].

    A = (1/Rwx + 1/Rrx)/2 (rolling direction), B = (1/Rwy + 1/Rry)/2 (lateral).
    Sign: a radius is positive when the surface is convex (centre of curvature inside
    the body) and negative when concave, e.g. the wheel tread hollow or a flange root
    (Rwy < 0); a flat surface has an infinite radius (``np.inf``). A and B must come out
    positive for a Hertz contact; this is checked by :func:`hertz_ellipse`.
    """
    A = 0.5 * (1.0 / np.asarray(Rwx, float) + 1.0 / np.asarray(Rrx, float))
    B = 0.5 * (1.0 / np.asarray(Rwy, float) + 1.0 / np.asarray(Rry, float))
    return A, B


def combined_modulus(E: ArrayLike, nu: ArrayLike, E2: ArrayLike | None = None,
                     nu2: ArrayLike | None = None) -> np.ndarray:
    """Combined modulus E* with 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2 [Pa].

    Body 2 defaults to body 1 (identical materials: E* = E / (2 (1 - nu^2))).
    """
    E = np.asarray(E, float)
    nu = np.asarray(nu, float)
    E2 = E if E2 is None else np.asarray(E2, float)
    nu2 = nu if nu2 is None else np.asarray(nu2, float)
    return 1.0 / ((1.0 - nu**2) / E + (1.0 - nu2**2) / E2)


def _elliptic(g):
    """K(k), E(k) for k^2 = 1 - g^2, accurate for small g (ellipkm1 takes 1 - k^2)."""
    g2 = g * g
    return ellipkm1(g2), ellipe(1.0 - g2)


def curvature_ratio(g: ArrayLike) -> np.ndarray:
    """min(A,B)/max(A,B) of an ellipse with axis ratio g = min(a,b)/max(a,b).

    r(g) = g^2 (K - E)/(E - g^2 K), increasing from 0 (g -> 0) to 1 (g = 1).
    """
    g = np.asarray(g, float)
    K, E = _elliptic(g)
    g2 = g * g
    with np.errstate(invalid="ignore", divide="ignore"):
        r = g2 * (K - E) / (E - g2 * K)
    return np.where(g >= 1.0, 1.0, r)


@lru_cache(maxsize=1)
def _ratio_grid() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """r(g) of :func:`curvature_ratio` on 4097 nodes uniform in ln g over [ln 1e-6, 0],
    with its slope dr/d(ln g): the start and the Newton slope of
    :func:`eccentricity_ratio`."""
    s = np.linspace(_LN_G_MIN, 0.0, 4097)
    r = curvature_ratio(np.exp(s))
    r[-1] = 1.0
    return s, r, np.gradient(r, s)


def eccentricity_ratio(A: ArrayLike, B: ArrayLike) -> np.ndarray:
    """Axis ratio g = min(a,b)/max(a,b) solving the eccentricity equation r(g) = min(A,B) /
    max(A,B) (:func:`curvature_ratio`).

    r(g) is monotone, so the root is unique: ln g from the tabulated r(g) (linear between
    4097 nodes uniform in ln g), then Newton steps on r(g) with the tabulated slope, each
    about a million times closer (within the round-off of r after the third). Axis ratios
    below 1e-6 are held there.
    """
    A = np.asarray(A, float)
    B = np.asarray(B, float)
    r = np.minimum(A, B) / np.maximum(A, B)
    s_nodes, r_nodes, slope = _ratio_grid()
    s = np.interp(r, r_nodes, s_nodes)
    for _ in range(_NEWTON_STEPS):
        step = (curvature_ratio(np.exp(s)) - r) / np.interp(s, s_nodes, slope)
        s = np.clip(s - np.where(s < 0.0, step, 0.0), _LN_G_MIN, 0.0)
    return np.exp(s)


def _check_positive(name, value):
    value = np.asarray(value, float)
    if np.any(~np.isfinite(value)) or np.any(value <= 0.0):
        raise ValueError(f"{name} must be finite and > 0")
    return value


def hertz_ellipse(A: ArrayLike, B: ArrayLike, N: ArrayLike, E: ArrayLike, nu: ArrayLike,
                  E2: ArrayLike | None = None, nu2: ArrayLike | None = None) -> HertzContact:
    """Hertz ellipse for relative curvatures A, B [1/m], normal force N [N].

    E, nu: Young's modulus [Pa] and Poisson's ratio of body 1 (the wheel); E2, nu2 those
    of body 2 (the rail), default identical. All arguments broadcast. Returns
    :class:`HertzContact` with a along x (rolling) and b lateral.
    """
    A = _check_positive("A", A)
    B = _check_positive("B", B)
    N = _check_positive("N", N)
    A, B, N = np.broadcast_arrays(A, B, N)
    e_star = combined_modulus(E, nu, E2, nu2)
    g = eccentricity_ratio(A, B)
    K, Ee = _elliptic(g)
    rho = 2.0 / (A + B)
    sg = np.sqrt(g)
    c = (3.0 * N * rho * Ee / (4.0 * np.pi * e_star * sg)) ** (1.0 / 3.0)
    minor = c * sg
    major = c / sg
    # the longer semi-axis lies along the smaller curvature
    a = np.where(A <= B, major, minor)
    b = np.where(A <= B, minor, major)
    approach = 2.0 * minor**2 * K / (rho * Ee)
    p0 = 3.0 * N / (2.0 * np.pi * a * b)
    return HertzContact(a=a, b=b, approach=approach, p0=p0, N=N)


def hertz_constant(A: ArrayLike, B: ArrayLike, E: ArrayLike, nu: ArrayLike,
                   E2: ArrayLike | None = None, nu2: ArrayLike | None = None) -> np.ndarray:
    """Hertz stiffness C_h [N/m^1.5] with N = C_h * approach^1.5.

    From c^3 = 3 N rho E/(4 pi E* sqrt g) and delta = 2 g c^2 K/(rho E):
    C_h = 4 pi E* sqrt(g) / (3 rho E) * (rho E / (2 g K))^(3/2).
    """
    A = _check_positive("A", A)
    B = _check_positive("B", B)
    e_star = combined_modulus(E, nu, E2, nu2)
    g = eccentricity_ratio(A, B)
    K, Ee = _elliptic(g)
    rho = 2.0 / (A + B)
    return 4.0 * np.pi * e_star * np.sqrt(g) / (3.0 * rho * Ee) * (rho * Ee / (2.0 * g * K)) ** 1.5
