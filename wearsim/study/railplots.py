"""The rail figure of a wear run with rail wear (``wearsim plot``, docs/methods.md §21)."""

from __future__ import annotations

from pathlib import Path

import h5py
import matplotlib
import numpy as np

from wearsim.conventions import SIDES
from wearsim.study import figures

matplotlib.use("Agg")  # before pyplot: files only, never a display
import matplotlib.pyplot as plt  # noqa: E402


def rail_sections(path_h5: str | Path) -> list[int]:
    """Sections with rail wear in the run file's first step (empty without ``wear.rail``)."""
    with h5py.File(path_h5, "r") as f:
        steps = sorted(f["steps"])
        if not steps or "rail" not in f["steps"][steps[0]]:
            return []
        return sorted(int(k) for k in f["steps"][steps[0]]["rail"])


def rail_figure(path_h5: str | Path, path: str | Path, section: int = 0) -> Path:
    """Worn rail profiles after the last step (upper axes) and the rail's depth summed over
    the steps (middle), one column per rail; head and gauge-face wear against the
    cumulative tonnage (lower)."""
    with h5py.File(path_h5, "r") as f:
        steps = [f["steps"][k] for k in sorted(f["steps"]) if f["steps"][k].attrs.get("complete")]
        groups = [s["rail"][str(section)] for s in steps]
        y = groups[0]["y_rail"][()]
        total = {s: sum(g[s]["depth"][()] for g in groups) for s in SIDES}
        last = {s: (groups[-1][s]["profile/y"][()], groups[-1][s]["profile/z"][()]) for s in SIDES}
        tonnage = np.cumsum([g.attrs["tonnage"] for g in groups])
        head = {s: [g[s].attrs["head_wear"] for g in groups] for s in SIDES}
        face = {s: [g[s].attrs["gauge_face_wear"] for g in groups] for s in SIDES}
    deepest = max(float(np.max(d)) for d in total.values())
    factor, unit = (1e6, "µm") if deepest < 1e-4 else (1e3, "mm")  # as the wheel's figures
    fig, axes = plt.subplots(3, 2, figsize=(11, 8.5), layout="constrained")
    for col, side in enumerate(SIDES):
        top, mid, low = axes[:, col]
        top.plot(last[side][0] * 1e3, last[side][1] * 1e3, color="C3", label="worn")
        top.invert_yaxis()
        top.set_title(f"{side} rail")
        top.set_ylabel("depth below the crown, + down [mm]")
        top.set_xlabel("lateral position on the rail, towards the gauge side [mm]")
        mid.plot(y * 1e3, total[side] * factor, color="C3")
        mid.set_ylabel(f"worn depth (vertical) [{unit}]")
        mid.set_xlabel("lateral position on the rail [mm]")
        low.plot(tonnage, np.asarray(head[side]) * 1e3, "o-", label="head (rail axis)")
        low.plot(tonnage, np.asarray(face[side]) * 1e3, "s-", label="gauge face (14 mm)")
        low.set_xlabel("traffic [MGT]")
        low.set_ylabel("wear [mm]")
        low.legend()
    fig.suptitle(f"{Path(path_h5).stem}: rails of section {section}")
    return figures.save_png(fig, Path(path))
