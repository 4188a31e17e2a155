"""Matplotlib set-up for report plots (no screen needed)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

plt.rcParams.update({"figure.figsize": (7.0, 4.2), "axes.grid": True, "grid.alpha": 0.3,
                     "font.size": 9, "legend.fontsize": 8})


def figure(nrows=1, ncols=1, **kw):
    return plt.subplots(nrows, ncols, **kw)


__all__ = ["figure"]
