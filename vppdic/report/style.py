"""One plotting style for every vppdic figure (matplotlib, Agg backend, PNG)."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from vppdic.io import atomic_path  # noqa: E402

#: Colour per vacuum level (kPa), consistent across figures.
VACUUM_COLOURS = {23.0: "#1b9e77", 52.0: "#d95f02", 75.0: "#7570b3", 91.0: "#e7298a"}
MODEL_STYLES = {"test": dict(color="black", lw=1.6), "VPPB": dict(ls="--", lw=1.4),
                "JC-p": dict(ls=":", lw=1.8)}

RC = {"figure.dpi": 110, "savefig.dpi": 130, "font.size": 9, "axes.grid": True,
      "grid.alpha": 0.3, "axes.spines.top": False, "axes.spines.right": False,
      "legend.frameon": False, "figure.constrained_layout.use": True}


def vacuum_colour(vacuum_kPa: float) -> str:
    """Colour of the nearest standard vacuum level."""
    key = min(VACUUM_COLOURS, key=lambda v: abs(v - vacuum_kPa))
    return VACUUM_COLOURS[key]


def new_figure(ncols: int = 1, nrows: int = 1, *, width_in: float = 6.0, height_in: float = 4.0):
    """A figure with the project style applied."""
    with plt.rc_context(RC):
        fig, axes = plt.subplots(nrows, ncols, figsize=(width_in, height_in), squeeze=False)
    return fig, axes


def save(fig, path) -> None:
    """Save as PNG atomically and close."""
    with plt.rc_context(RC), atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
