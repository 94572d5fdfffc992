"""The non-Hertzian patch search of one wheel, by either method (docs/methods.md §19).

Kik-Piotrowski's patches (:mod:`wearsim.contact.nonhertz`) or the elastic strips
(:mod:`wearsim.contact.elastic_strips`), chosen by the penetration reduction factor ``ε``
that the tables carry: Kik-Piotrowski's in (0, 1), :data:`ELASTIC_STRIPS` (0) for the
strips. Both fill the same patch layout.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from wearsim.contact.elastic_strips import ELASTIC_STRIPS, elastic_patches_nb
from wearsim.contact.nonhertz import (
    EPSILON,
    MAX_PATCHES,
    MIN_COS,
    Patch,
    WheelOverRail,
    _as_patch,
    _overlap_scan,
    _patches_nb,
)

__all__ = ["ELASTIC_STRIPS", "EPSILON", "patches_nb", "wheel_patches"]


@nb.njit(cache=True)
def patches_nb(yw0, hw, Zw, Sw, Nw, b0, dys, phis, zc, u0, h, zr, rail_frame, epsilon, e_star,
               m, n, min_cos, out, strips, unsettled):
    """The non-Hertzian patches of one wheel in one position: Kik-Piotrowski's with
    penetration reduction factor ``epsilon`` in (0, 1)
    (:func:`wearsim.contact.nonhertz._patches_nb`, same arguments), the elastic strips for
    ``epsilon = ELASTIC_STRIPS`` (0). Returns the number of patches; an elastic-strip
    problem that did not settle adds 1 to ``unsettled[0]`` (its last iterate is kept)."""
    if epsilon > 0.0:
        return _patches_nb(yw0, hw, Zw, Sw, Nw, b0, dys, phis, zc, u0, h, zr, rail_frame,
                           epsilon, e_star, m, n, min_cos, out, strips)
    over = _overlap_scan(yw0, hw, Zw, Sw, Nw, b0, dys, phis, zc, u0, h, zr, min_cos)
    return elastic_patches_nb(over, yw0, hw, Zw, Sw, Nw, b0, dys, phis, zc, u0, h, zr,
                              rail_frame, e_star, m, out, strips, unsettled)


def wheel_patches(wheel: WheelOverRail, dy: float, roll: float, z_axle: float, *,
                  youngs_modulus: float, poisson_ratio: float, m: int = 40, n: int = 20,
                  epsilon: float = EPSILON) -> list[Patch]:
    """The non-Hertzian patches of one wheel with the wheelset at (dy, roll, z_axle).

    The position (as in :class:`wearsim.contact.geometry.ContactTable`) must make the
    profiles overlap (a wheelset pressed into its rails); no overlap gives no patch.
    ``m`` strips per patch, ``n`` cells per strip; the profile is searched at the wheel's
    sampling step (:class:`WheelOverRail`). Patches are sorted along the wheel profile.
    ``epsilon``: Kik-Piotrowski's penetration reduction factor, or
    :data:`ELASTIC_STRIPS` for the elastic strips.
    """
    e_star = youngs_modulus / (2.0 * (1.0 - poisson_ratio**2))
    out = np.zeros((MAX_PATCHES, 13))
    strips = np.zeros((MAX_PATCHES, 9, m))
    count = patches_nb(wheel.y_scan[0], wheel.scan_step, wheel.Z_scan, wheel.slope_scan,
                       wheel.norm_scan,
                       wheel.setup.running_circle_half_distance, wheel.sigma * dy,
                       wheel.sigma * roll, z_axle, wheel.u0, wheel.h, wheel.zr,
                       wheel.rail_frame, epsilon, e_star, m, n, MIN_COS, out, strips,
                       np.zeros(1, np.int64))
    return [_as_patch(out[p], strips[p]) for p in range(count)]
