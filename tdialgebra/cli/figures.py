"""Figures shared by the commands (matplotlib with the Agg backend, imported only when a figure is asked for).

Every figure is written by :func:`save_figure`: checked first by :func:`check_figure_path` (an extension
matplotlib writes, an existing directory, not an input; call it before the work starts), then saved to a
temporary file beside the target in the format of the target's extension and renamed onto it
(:func:`orbits.base.atomic.atomic_output`), so a failure or a signal never leaves a partial figure.
"""

import numpy as np

from orbits.base.atomic import atomic_output
from orbits.base.errors import InputError
from orbits.base.validate import check_output

#: Figure formats (file extensions) written by matplotlib's Agg, PDF, PS and SVG backends (and Pillow).
FIGURE_EXTENSIONS = (".png", ".pdf", ".svg", ".svgz", ".eps", ".ps", ".jpg", ".jpeg", ".tif", ".tiff", ".webp",
                     ".gif")


def check_figure_path(path, name="--plot", inputs=()):
    """The figure path if its extension is a format matplotlib writes (:data:`FIGURE_EXTENSIONS`), its
    directory exists and it is none of ``inputs``; else InputError. None passes through (no figure asked)."""
    if path is None:
        return None
    return check_output(path, FIGURE_EXTENSIONS, name, inputs=inputs)


def save_figure(fig, path, dpi=110, inputs=()):
    """Save a matplotlib figure atomically to ``path`` in the format named by its extension."""
    path = check_figure_path(path, inputs=inputs)
    fmt = path.suffix.lower().lstrip(".")
    fmt = {"jpg": "jpeg", "tif": "tiff"}.get(fmt, fmt)
    with atomic_output(path, inputs=inputs) as tmp:
        fig.savefig(tmp, dpi=dpi, format=fmt)
    return path


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend (no display needed); InputError naming the extra to install."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise InputError("--plot needs matplotlib: pip install 'tianqin-tdi[plot]'") from None
    return plt


def write_figure(fig, path, dpi=110, inputs=()):
    """:func:`save_figure`, then close the figure whatever happened (a failed write leaves no figure open)."""
    import matplotlib.pyplot as plt

    try:
        return save_figure(fig, path, dpi=dpi, inputs=inputs)
    finally:
        plt.close(fig)


def plot_series(path, series, title, ylabel="Delta t [s]", hlines=None):
    """Plot {label: (t [s], dt [s])} against days to ``path`` (matplotlib, Agg)."""
    plt = pyplot()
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
        ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    write_figure(fig, path)
    return path
