"""Writing figures: a PNG is drawn in memory and written with one rename (never half a file)."""

from __future__ import annotations

import io
from pathlib import Path

DPI = 120


def save_png(fig, path: str | Path) -> Path:
    """Write a matplotlib figure to ``path`` atomically and close it; returns the path."""
    import matplotlib.pyplot as plt

    from wearsim.results.files import make_folder, write_bytes

    path = Path(path)
    make_folder(path.parent)
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=DPI)
    finally:
        plt.close(fig)
    write_bytes(path, buf.getvalue())
    return path
