"""``tqtdi tdi --plot``'s second figure when data have gaps: the output beside its lost spans and the schedule.

Drawn from the output in memory (NaN where it is not valid: the edges and what the gaps took,
:mod:`tdialgebra.evaluation.timedomain.process`, "Gaps"), so it shows exactly what the TDI file's ``mask`` says.
"""

import numpy as np

from tdialgebra.cli.figures import pyplot, write_figure

MAX_DRAWN = 20_000  # points of the output drawn (every k-th sample)


def gaps_path(path):
    """``PNG`` -> ``PNG_gaps`` (before the extension)."""
    stem, dot, ext = str(path).rpartition(".")
    return f"{stem}_gaps.{ext}" if dot else f"{path}_gaps"


def plot_gaps(path, values, t0, fs, name, summary, schedule=None):
    """Two panels over time [d from t0]: the output (valid samples) with the lost spans shaded, and bars of the
    valid output runs and of the schedule's on windows (:func:`tdialgebra.evaluation.schedule.observing_windows`).
    The title states the fraction of time lost (edges and gaps) and how far a gap reaches."""
    from tdialgebra.evaluation.schedule import observed_runs, observing_windows

    plt = pyplot()
    values = np.asarray(values, dtype=float)
    n = values.size
    valid = np.isfinite(values)
    days = np.arange(n) / fs / 86400.0
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(8, 4.8), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    k = max(1, n // MAX_DRAWN)
    shown = np.where(valid, values, np.nan)[::k]
    ax.plot(days[::k], shown, lw=0.5, color="C0", label=f"{name} (valid samples)")
    lost_runs = observed_runs(~valid)
    for a, b in lost_runs:
        ax.axvspan(days[a], days[min(b, n - 1)], color="C3", alpha=0.25, lw=0)
    ax.plot([], [], "s", color="C3", alpha=0.25, label="lost (edges, gaps widened by the span + stencil)")
    ax.set_ylabel("output [1]")
    ax.legend(fontsize=7, loc="upper right")
    runs = observed_runs(valid)
    bx.broken_barh([(days[a], (b - a) / fs / 86400.0) for a, b in runs], (1.1, 0.8), color="C0")
    labels = ["output valid"]
    if schedule and schedule != "continuous":
        t1 = t0 + n / fs
        on = observing_windows(t0, t1, schedule)
        bx.broken_barh([((lo - t0) / 86400.0, (hi - lo) / 86400.0) for lo, hi in on], (0.1, 0.8), color="0.5")
        labels = ["schedule on", "output valid"]
        bx.set_yticks([0.5, 1.5], labels)
    else:
        bx.set_yticks([1.5], labels)
    bx.set_ylim(0, 2)
    bx.set_xlabel(f"days from t0 = {t0:.0f} s")
    lost = summary.get("lost_fraction", 1.0 - valid.mean())
    ax.set_title(f"{name}: {100 * lost:.3g}% of the time lost ({summary.get('gap_lost_samples', 0)} samples to gaps); "
                 f"a gap reaches {summary.get('gap_widening_s', float('nan')):.3g} s further "
                 f"(span {summary.get('span_light_times', float('nan')):.2f} light times)", fontsize=8)
    fig.tight_layout()
    write_figure(fig, path)
    return path
