"""TianQin's observing schedule: three months on, three months off (the one home of the windows).

TianQin observes in alternate three-month windows (the operating scheme of its mission concept, Luo et al. 2016,
CQG 33, 035010, and of its science studies, e.g. Huang et al. 2020, PRD 102, 063021). The convention here: the
windows are counted from the orbit's epoch t = 0 (t0 = MJD 64104.5 TDB), on during ``[2 j Q, (2 j + 1) Q)``, off
during ``[(2 j + 1) Q, (2 j + 2) Q)``, ``Q = JULIAN_YEAR / 4`` (91.3125 d), j any integer (so the first three
months are on, and the pattern extends to negative times). The phase is a convention, not derived from the Sun's
position.

Three views of the same windows, one formula (:func:`on_time`, the observed time in [0, t)):

- :func:`schedule_weights`: the observed fraction of each cell of a grid (the SNR integral, :mod:`.snr`);
- :func:`observing_windows`: the observed intervals inside a span;
- :func:`observed_samples`: which samples ``t0 + i / fs`` are observed (the simulator's mask, ``tqtdi simulate
  --schedule tianqin``): sample i is observed when its time lies in an on window, ``t mod 2Q < Q``, the
  half-open rule of the windows above (so the samples of a window are those the SNR weights count).

>>> import numpy as np
>>> schedule_weights(np.array([0.0, QUARTER / 2, QUARTER, 1.5 * QUARTER, 2 * QUARTER]), "tianqin").tolist()
[1.0, 1.0, 0.0, 0.0]
>>> observed_samples(QUARTER - 2.0, 1.0, 0, 4, "tianqin").tolist()
[True, True, False, False]
"""

import math

import numpy as np

from orbits.base.errors import InputError

JULIAN_YEAR = 365.25 * 86400.0  # [s] (IAU; repeated: evaluation imports only orbits.base and orbits.links)
QUARTER = JULIAN_YEAR / 4.0  # [s] TianQin's three-month observing window
SCHEDULES = ("continuous", "tianqin")
#: What ``--schedule tianqin`` means, for output attributes and reports.
CONVENTION = {"continuous": "continuous",
              "tianqin": "on during [0, 3), [6, 9), ... months from t0 = MJD 64104.5 TDB (a month = 1/12 Julian "
                         "year; Q = 91.3125 d), off in between"}


def check_schedule(schedule):
    """``schedule`` if it is one of :data:`SCHEDULES`, else InputError."""
    if schedule not in SCHEDULES:
        raise InputError(f"schedule {schedule!r}: choose one of {', '.join(SCHEDULES)}")
    return schedule


def on_time(t):
    """Observed time [s] in [0, t) under the TianQin schedule (negative t: the pattern extended backwards)."""
    t = np.asarray(t, dtype=float)
    period = 2.0 * QUARTER
    j = np.floor(t / period)
    return j * QUARTER + np.clip(t - j * period, 0.0, QUARTER)


def schedule_weights(edges, schedule="continuous"):
    """Fraction of each cell ``[edges[i], edges[i+1])`` [s from the orbit's epoch] that is observed."""
    edges = np.asarray(edges, dtype=float)
    if check_schedule(schedule) == "continuous":
        return np.ones(edges.size - 1)
    return (on_time(edges[1:]) - on_time(edges[:-1])) / np.diff(edges)


def observing_windows(t_start, t_end, schedule="continuous"):
    """[(lo, hi)] [s] of the observed intervals inside [t_start, t_end]."""
    if check_schedule(schedule) == "continuous":
        return [(t_start, t_end)]
    out = []
    j = math.floor(t_start / (2 * QUARTER))
    while 2 * j * QUARTER < t_end:
        lo, hi = max(t_start, 2 * j * QUARTER), min(t_end, (2 * j + 1) * QUARTER)
        if hi > lo:
            out.append((lo, hi))
        j += 1
    return out


def observed_samples(t0, fs, i0, i1, schedule="continuous"):
    """Boolean (i1 - i0,): True where sample i (time ``t0 + i / fs`` [s from the orbit's epoch]) is observed.

    The sample times are formed as the processor forms them (``t0 + i / fs``); a sample is observed when its
    time lies in an on window (``t mod 2Q < Q``)."""
    n = int(i1) - int(i0)
    if check_schedule(schedule) == "continuous":
        return np.ones(n, dtype=bool)
    t = float(t0) + np.arange(int(i0), int(i1), dtype=np.int64).astype(float) / float(fs)
    return (t - np.floor(t / (2.0 * QUARTER)) * (2.0 * QUARTER)) < QUARTER


def observed_runs(mask):
    """[(a, b)] of the runs of True in a boolean series (half-open sample ranges), in order."""
    m = np.asarray(mask, dtype=bool)
    d = np.diff(np.concatenate([[False], m, [False]]).astype(np.int8))
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist()))


__all__ = ["JULIAN_YEAR", "QUARTER", "SCHEDULES", "CONVENTION", "check_schedule", "on_time", "schedule_weights",
           "observing_windows", "observed_samples", "observed_runs"]
