"""The conformal test wheel of the non-Hertzian contact tests (contact, tables, dynamics)."""

from __future__ import annotations

import numpy as np

from wearsim.contact.geometry import WheelsetOnTrack
from wearsim.contact.nonhertz import WheelOverRail
from wearsim.contact.wheelset import rigid_pose
from wearsim.profiles.profile import Profile


def worn_root_wheel(wheel: Profile, rail: Profile, setup: WheelsetOnTrack, dy0: float = 6e-3,
                    level: float = 5e-5) -> Profile:
    """S1002 worn at its flange root to the rail's gauge corner: where the rigid gap of the
    right wheel at Δy0 is below ``level``, the wheel is cut back to a constant gap ``level``
    (a conformal band about 4 mm wide, 50 µm deep)."""
    table, k = rigid_pose((wheel, wheel), (rail, rail), setup, dy0)
    gap = WheelOverRail(wheel, rail, setup, 1).section(wheel.y, dy0, table.roll[k],
                                                       table.z_axle[k])["gap"]
    wear = np.clip(level - np.nan_to_num(gap, nan=1.0), 0.0, None)
    wear[wheel.y < 0.0] = 0.0  # the flange side only
    return Profile("wheel", wheel.y, wheel.z - wear, name="S1002 worn at the root")
