"""Figures shared by the commands (matplotlib with the Agg backend, imported only when a figure is asked for)."""

import numpy as np

from orbits.errors import InputError


def plot_series(path, series, title, ylabel="Delta t [s]", hlines=None):
    """Plot {label: (t [s], dt [s])} against days to ``path`` (matplotlib, Agg)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise InputError("--plot needs matplotlib: pip install 'tianqin-tdi[plot]'") from None
    fig, ax = plt.subplots(figsize=(7, 4))
    for label, (t, y) in series.items():
        ax.plot(np.asarray(t) / 86400.0, y, lw=0.6, label=label)
    for label, (value, style) in (hlines or {}).items():
        ax.axhline(value, ls=style, color="r", lw=0.8, label=label)
        ax.axhline(-value, ls=style, color="r", lw=0.8)
    ax.set_xlabel("t [days from 2034-05-22 12:00 TDB]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    if len(series) + len(hlines or {}) > 1:
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
