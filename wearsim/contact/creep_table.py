"""FASTSIM's (or FaStrip's) totals from a precomputed, normalised table (docs/methods.md §6).

Why a table
    In the time loop every loaded contact point needs its creep forces twice per step;
    the direct FASTSIM with m x n cells costs about 1 µs per point and is about three
    quarters of the dynamics' time. The wear post-processing keeps the direct method
    with its full cell field; only the forces in the equations of motion may come from
    this table (``contact.creep_forces: table``).

The exact similarity it rests on
    With x = a x', y = b y' and tractions in units of mu p_N, p_N = N/(a b), FASTSIM's
    strip recurrence (flexibilities L1 = 8a/(3 G C11), L2 = 8a/(3 G C22),
    L3 = pi a sqrt(a/b)/(4 G C23)) becomes

        d tau'_x/dx' = -(3/8) xi'  + (4/pi) phi' (b/a) y'
        d tau'_y/dx' = -(3/8) eta' - (4/pi) phi' x'

    with the normalised creepages (Kalker's and Polach's normalisation, c = sqrt(a b))

        xi'  = G c^2 C11 xi  / (mu N),
        eta' = G c^2 C22 eta / (mu N),
        phi' = G c^3 C23 phi / (mu N),

    and a bound |tau'| <= p'(x', y') whose shape depends only on m, n and the bound
    (parabolic or elliptic), the cells being the same fractions of the ellipse for every
    a, b. Hence, exactly (to rounding) and for the same m x n cells,

        (Fx, Fy) / (mu N) = T_F(xi', eta', phi', a/b),   Mz / (mu N c) = T_M(xi', eta', phi', a/b).

    FaStrip obeys the same similarity (its strip creepages are k xi with
    k = 4 G a b C11/(3 pi mu N), its pressure scales as N/(a b)).

Symmetries (exact): (xi, eta, phi) -> -(xi, eta, phi) changes the sign of all three
totals; (xi, eta, phi) -> (xi, -eta, -phi) (the mirror y -> -y) changes the sign of Fy
and Mz. The table therefore holds xi' >= 0 and eta' >= 0 only.

Without spin the totals are known exactly from two curves: the traction rate
(3/8)(xi', eta') is the same in every cell and the bound is isotropic, so every cell's
traction is parallel to it, and (Fx, Fy)/(mu N) = -f(rho) (xi', eta')/rho,
Mz/(mu N c) = -sqrt(a/b) g(rho) eta'/rho with rho = |(xi', eta')|, for every a/b. f and g
are tabulated finely (801 nodes in asinh(rho/u0)); the 4-D table holds only what spin
adds to them, which vanishes with the spin.

Layout and interpolation
    - spin as phi_hat = phi' max(1, b/a): for a long, narrow patch (a < b) the spin
      term of the longitudinal traction, phi' (b/a) y', sets the scale; taken at each
      a/b node's own ratio, so that the interpolation in a/b joins the same phi';
    - creepage axes on nodes uniform in t = asinh(u/u0), u0 = 0.5, dense where FASTSIM
      leaves its linear range and wide where the totals saturate: 30 nodes for xi' and
      for eta' (0 to 60), 99 for phi_hat (-60 to 60, about 0.1 apart around 1, where
      the spin brings the patch to full sliding with a sharp knee); one node beyond each
      end;
    - ln(a/b) on 13 uniform nodes from -3 to 3 (a/b from 0.05 to 20; clamped outside);
    - cubic Catmull-Rom interpolation in t along the spin, linear in t along xi' and
      eta' and linear in ln(a/b): 4 x 2 x 2 x 2 nodes per look-up (the four spin nodes
      of a row are adjacent in memory); single-precision values (16 MB for one m, n);
    - beyond the last node (|u| = 60, some twenty times the creepage of full sliding)
      the three normalised creepages are scaled down together: in full sliding the
      totals depend only on the direction of (xi, eta, phi).

Cost: building the table takes about 2.6 s of one core for FASTSIM 12 x 12 and 10 s for
FaStrip (once: it is kept on disk, beside numba's cache); a look-up about 0.3 µs against
0.5-1.2 µs for the direct FASTSIM 12 x 12 (benchmarks/README.md).

The error against the direct FASTSIM is stated and checked in
tests/contact/test_creep_table.py (random samples; the points of the tangent, R1000 and
R500 runs are stated there).
"""

from __future__ import annotations

import hashlib
import math
import os
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import numba as nb
import numpy as np

from wearsim.contact.fastsim import fastrip_totals_nb, fastsim_totals_nb

__all__ = [
    "CreepTable",
    "build_creep_table",
    "creep_table_forces_nb",
    "empty_creep_table",
    "normalised_creepages",
]

# grid: u0, nodes per creepage axis (from 0), spin nodes (symmetric), ln(a/b) range and nodes
U0 = 0.5
U_MAX = 60.0
N_CREEP = 30
N_SPIN = 99
LN_AB = (-3.0, 3.0)
N_AB = 13
N_RADIAL = 801          # nodes of the pure-creepage totals f(rho), g(rho)
# method codes of the table (the tangential method it tabulates)
TAB_FASTSIM_PARABOLIC, TAB_FASTSIM_ELLIPTIC, TAB_FASTRIP = 0, 1, 2
# look-ups without reference counting of the table's arrays (they neither allocate nor
# return arrays): the atomic increments would cost as much as the interpolation
_NO_REFCOUNT = {"cache": True, "_nrt": False}
# grid fields: u0, t step of xi'/eta', t step of phi_hat, ln(a/b) start, its step, u_max,
# t step of the radial (pure-creepage) nodes
(G_U0, G_H, G_HP, G_LN0, G_DLN, G_UMAX, G_HR) = range(7)


class CreepTable(NamedTuple):
    """``values``: the array (N_AB, N_CREEP + 2, N_CREEP + 2, N_SPIN + 2, 3) of
    Fx/(mu N), Fy/(mu N), Mz/(mu N c) less the totals without spin, at
    (ln(a/b), xi', eta', phi_hat) nodes, flattened (float32); ``dims`` its first four
    dimensions; ``radial`` (N_RADIAL, 2): the totals without spin, f(rho) and g(rho) (see
    :func:`_without_spin`); ``grid`` the G_* parameters of the nodes. One node each when
    the direct method is used."""

    values: np.ndarray
    dims: np.ndarray
    radial: np.ndarray
    grid: np.ndarray


def empty_creep_table() -> CreepTable:
    """A placeholder of the table's types, for the direct method."""
    return CreepTable(np.zeros(3, np.float32), np.ones(4, np.int64), np.zeros((1, 2)),
                      np.zeros(7))


def _grid() -> np.ndarray:
    g = np.zeros(7)
    g[G_U0] = U0
    g[G_H] = math.asinh(U_MAX / U0) / (N_CREEP - 1)
    g[G_HP] = math.asinh(U_MAX / U0) / ((N_SPIN - 1) // 2)
    g[G_LN0] = LN_AB[0]
    g[G_DLN] = (LN_AB[1] - LN_AB[0]) / (N_AB - 1)
    g[G_UMAX] = U_MAX
    g[G_HR] = math.asinh(2.0 * U_MAX / U0) / (N_RADIAL - 1)
    return g


@nb.njit(cache=True)
def normalised_creepages(a, b, N, mu, G, c11, c22, c23, cx, cy, sp):
    """(xi', eta', phi') = G c^2 C11 xi/(mu N), G c^2 C22 eta/(mu N), G c^3 C23 phi/(mu N),
    c = sqrt(a b) (a, b in m, N in N, G in Pa, spin in 1/m)."""
    c = math.sqrt(a * b)
    k = G * c * c / (mu * N)
    return k * c11 * cx, k * c22 * cy, k * c * c23 * sp


@nb.njit(cache=True)
def _direct(a, b, xi, eta, phi, m, n, code):
    """Totals of the normalised contact (a b = 1, N = mu = G = C_ij = 1)."""
    if code == TAB_FASTRIP:
        return fastrip_totals_nb(a, b, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, xi, eta, phi, m, n)
    return fastsim_totals_nb(a, b, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, xi, eta, phi, m, n,
                             code == TAB_FASTSIM_PARABOLIC)


@nb.njit(cache=True)
def _fill_radial(radial, grid, m, n, code):
    """f(rho) = -Fx(rho, 0, 0) and g(rho) = -Mz(0, rho, 0) of the round patch."""
    for k in range(radial.shape[0]):
        rho = grid[G_U0] * math.sinh(k * grid[G_HR])
        radial[k, 0] = -_direct(1.0, 1.0, rho, 0.0, 0.0, m, n, code)[0]
        radial[k, 1] = -_direct(1.0, 1.0, 0.0, rho, 0.0, m, n, code)[2]


@nb.njit(**_NO_REFCOUNT)
def _without_spin(radial, grid, sqrt_ab, xi, eta):
    """Exact totals without spin from the pure-creepage curves: the traction rate
    (xi', eta') is the same in every cell and the bound isotropic, so every traction
    is parallel to it and (Fx, Fy) = -f(rho) (xi', eta')/rho, Mz = -sqrt(a/b) g(rho)
    eta'/rho in units of mu N and mu N c, rho = |(xi', eta')|, for every a/b."""
    rho = math.hypot(xi, eta)
    if rho == 0.0:
        return 0.0, 0.0, 0.0
    t = _asinh(rho / grid[G_U0]) / grid[G_HR]
    k = min(int(t), radial.shape[0] - 2)
    w = min(t - k, 1.0)
    f = radial[k, 0] + w * (radial[k + 1, 0] - radial[k, 0])
    g = radial[k, 1] + w * (radial[k + 1, 1] - radial[k, 1])
    return -f * xi / rho, -f * eta / rho, -sqrt_ab * g * eta / rho


@nb.njit(cache=True)
def _fill(values, radial, grid, m, n, code):
    """Totals of the normalised contact less those without spin, at every node."""
    _fill_radial(radial, grid, m, n, code)
    nq, nx, ny, npp = values.shape[0], values.shape[1], values.shape[2], values.shape[3]
    u0, h, hp = grid[G_U0], grid[G_H], grid[G_HP]
    half = (npp - 3) // 2
    for q in range(nq):
        ratio = math.exp(grid[G_LN0] + q * grid[G_DLN])
        a = math.sqrt(ratio)
        b = 1.0 / a
        spin_scale = max(1.0, 1.0 / ratio)
        for i in range(nx):
            xi = u0 * math.sinh((i - 1) * h)
            for j in range(ny):
                eta = u0 * math.sinh((j - 1) * h)
                for k in range(npp):
                    phi = u0 * math.sinh((k - 1 - half) * hp) / spin_scale
                    r = _direct(a, b, xi, eta, phi, m, n, code)
                    r0 = _without_spin(radial, grid, a, xi, eta)
                    values[q, i, j, k, 0] = r[0] - r0[0]
                    values[q, i, j, k, 1] = r[1] - r0[1]
                    values[q, i, j, k, 2] = r[2] - r0[2]


def _cache_file(m: int, n: int, code: int) -> Path | None:
    """Where the table of (m, n, code) is kept between runs: beside numba's cache
    (NUMBA_CACHE_DIR) or in the user's cache folder; named by a digest of the kernels'
    source and the grid, so that a changed FASTSIM never reads an old table."""
    import wearsim.contact.fastsim as fs

    root = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"),
        "wearsim")
    try:
        src = Path(fs.__file__).read_bytes() + Path(__file__).read_bytes()
    except OSError:
        return None
    key = hashlib.sha256(src + repr((_grid().tolist(), N_AB, N_CREEP, N_SPIN)).encode())
    return Path(root) / f"creep_table_{code}_{m}x{n}_{key.hexdigest()[:16]}.npz"


def _load_or_build(m: int, n: int, code: int) -> tuple[np.ndarray, np.ndarray]:
    path = _cache_file(m, n, code)
    shape = (N_AB, N_CREEP + 2, N_CREEP + 2, N_SPIN + 2, 3)
    if path is not None and path.is_file():
        try:
            with np.load(path, allow_pickle=False) as z:
                values, radial = z["values"], z["radial"]
            if (values.shape == shape and values.dtype == np.float32
                    and radial.shape == (N_RADIAL, 2) and radial.dtype == np.float64):
                return values, radial
        except (OSError, ValueError, KeyError):
            pass
    values = np.empty(shape)
    radial = np.empty((N_RADIAL, 2))
    _fill(values, radial, _grid(), m, n, code)
    # single precision (1e-7 of mu N) halves the memory the look-ups read
    values = values.astype(np.float32)
    if path is not None:
        try:  # written whole, then renamed: a reader never sees half a table
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            with open(tmp, "wb") as fh:
                np.savez(fh, values=values, radial=radial)
            os.replace(tmp, path)
        except OSError:
            pass  # no cache: the table is rebuilt by the next process
    return values, radial


@lru_cache(maxsize=8)
def build_creep_table(m: int, n: int, method: str = "fastsim",
                      bound: str = "parabolic") -> CreepTable:
    """The normalised table of FASTSIM (``bound`` parabolic or elliptic) or FaStrip
    (``method="fastrip"``) on m x n cells (about 2.6 s of one core for FASTSIM 12 x 12,
    10 s for FaStrip), kept on disk and loaded in milliseconds by later runs when the
    cache folder is writable; one copy per process."""
    code = (TAB_FASTRIP if method == "fastrip" else
            TAB_FASTSIM_PARABOLIC if bound == "parabolic" else TAB_FASTSIM_ELLIPTIC)
    values, radial = _load_or_build(int(m), int(n), code)
    dims = np.array(values.shape[:4], np.int64)
    values = values.reshape(-1)
    values.setflags(write=False)
    radial.setflags(write=False)
    return CreepTable(values, dims, radial, _grid())


@nb.njit(cache=True, inline="always")
def _catmull_rom(u):
    """Catmull-Rom weights of the four nodes around fraction u in [0, 1)."""
    u2 = u * u
    u3 = u2 * u
    return (-0.5 * u3 + u2 - 0.5 * u, 1.5 * u3 - 2.5 * u2 + 1.0,
            -1.5 * u3 + 2.0 * u2 + 0.5 * u, 0.5 * u3 - 0.5 * u2)


@nb.njit(cache=True, inline="always")
def _node(t, last):
    """First of the four nodes (table index) and the weights for coordinate t >= 0
    (node t = 0 at table index 1); last: the highest cell start."""
    i = min(int(t), last)
    return i, _catmull_rom(t - i)


@nb.njit(cache=True, inline="always")
def _asinh(x):
    """asinh(x) = sign(x) ln(|x| + sqrt(x^2 + 1)) (twice as fast as the library's; the
    same function on the nodes and at the look-up, so the interpolation is unaffected)."""
    ax = abs(x)
    r = math.log(ax + math.sqrt(ax * ax + 1.0))
    return r if x >= 0.0 else -r


@nb.njit(cache=True, inline="always")
def _along_spin(flat, o, w):
    """The three totals interpolated over the four spin nodes from flat index o."""
    w0, w1, w2, w3 = w
    return (w0 * flat[o] + w1 * flat[o + 3] + w2 * flat[o + 6] + w3 * flat[o + 9],
            w0 * flat[o + 1] + w1 * flat[o + 4] + w2 * flat[o + 7] + w3 * flat[o + 10],
            w0 * flat[o + 2] + w1 * flat[o + 5] + w2 * flat[o + 8] + w3 * flat[o + 11])


@nb.njit(cache=True, inline="always")
def _along_eta(flat, o, s2, wj, wk):
    """... then between the two eta nodes (stride s2, weight wj of the second)."""
    a = _along_spin(flat, o, wk)
    b = _along_spin(flat, o + s2, wk)
    return (a[0] + wj * (b[0] - a[0]), a[1] + wj * (b[1] - a[1]), a[2] + wj * (b[2] - a[2]))


@nb.njit(cache=True, inline="always")
def _along_xi(flat, o, s1, s2, wi, wj, wk):
    """... then between the two xi nodes (stride s1, weight wi of the second)."""
    a = _along_eta(flat, o, s2, wj, wk)
    b = _along_eta(flat, o + s1, s2, wj, wk)
    return (a[0] + wi * (b[0] - a[0]), a[1] + wi * (b[1] - a[1]), a[2] + wi * (b[2] - a[2]))


@nb.njit(cache=True, inline="always")
def _node_linear(t, last):
    """Table index of the node below coordinate t >= 0 (node t = 0 at index 1) and the
    weight of the next one; last: the highest index of a cell start."""
    i = min(int(t) + 1, last)
    return i, t + 1.0 - i


@nb.njit(**_NO_REFCOUNT)
def _lookup(tab, ln_ab, xi, eta, phi):
    """Normalised totals at xi' >= 0, eta' >= 0, phi' (already clamped to the grid), less
    those without spin. The spin coordinate phi_hat is taken at each of the two a/b nodes'
    own scale, so that the interpolation in a/b joins values at the same phi'."""
    flat = tab.values
    d = tab.dims
    g = tab.grid
    u = (ln_ab - g[G_LN0]) / g[G_DLN]
    u = min(max(u, 0.0), d[0] - 1.000001)
    q = int(u)
    wq = u - q
    i, wi = _node_linear(_asinh(xi / g[G_U0]) / g[G_H], d[1] - 3)
    j, wj = _node_linear(_asinh(eta / g[G_U0]) / g[G_H], d[2] - 3)
    half = (d[3] - 3) // 2
    s2 = 3 * d[3]
    s1 = s2 * d[2]
    s0 = s1 * d[1]
    fx = fy = mz = 0.0
    for dq in range(2):
        cq = wq if dq == 1 else 1.0 - wq
        spin_scale = max(1.0, math.exp(-(g[G_LN0] + (q + dq) * g[G_DLN])))
        t = _asinh(phi * spin_scale / g[G_U0]) / g[G_HP] + half
        k, wk = _node(min(max(t, 0.0), 2.0 * half), d[3] - 4)
        r = _along_xi(flat, (q + dq) * s0 + i * s1 + j * s2 + 3 * k, s1, s2, wi, wj, wk)
        fx += cq * r[0]
        fy += cq * r[1]
        mz += cq * r[2]
    return fx, fy, mz


@nb.njit(**_NO_REFCOUNT)
def creep_table_forces_nb(tab, a, b, N, mu, G, c11, c22, c23, cx, cy, sp):
    """Tangential forces (Fx, F_eta, Mz) on the wheel [N, N, N m] from the table ``tab``
    (:func:`build_creep_table`), the same arguments and signs as
    :func:`wearsim.contact.fastsim.fastsim_totals_nb`."""
    if not (mu * N > 0.0):
        return 0.0, 0.0, 0.0
    xi, eta, phi = normalised_creepages(a, b, N, mu, G, c11, c22, c23, cx, cy, sp)
    s_all = 1.0
    if xi < 0.0:  # all three signs turn
        xi, eta, phi, s_all = -xi, -eta, -phi, -1.0
    s_mirror = 1.0
    if eta < 0.0:  # the mirror y -> -y turns Fy and Mz
        eta, phi, s_mirror = -eta, -phi, -1.0
    phi_hat = phi * max(1.0, b / a)
    umax = tab.grid[G_UMAX]
    lam = 1.0
    if xi > umax:
        lam = umax / xi
    if eta * lam > umax:
        lam = umax / eta
    if abs(phi_hat) * lam > umax:
        lam = umax / abs(phi_hat)
    xi, eta, phi = lam * xi, lam * eta, lam * phi
    fx, fy, mz = _lookup(tab, math.log(a / b), xi, eta, phi)
    f0 = _without_spin(tab.radial, tab.grid, math.sqrt(a / b), xi, eta)
    fx += f0[0]
    fy += f0[1]
    mz += f0[2]
    scale = s_all * mu * N
    return scale * fx, scale * s_mirror * fy, scale * s_mirror * math.sqrt(a * b) * mz
