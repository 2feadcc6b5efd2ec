"""The statistical comparison of this toolkit's instrument simulator with LISA Instrument 2.3 (issue 25 items 3, 6).

Used by tests/test_instrument_vs_lisainstrument.py (1 h at 4 Hz) and benchmarks/instrument_statistics.py
(longer runs, lower frequencies). Both simulators run on the same lisaorbits-format orbit file and configuration:
LISA Instrument's defaults (our ``preset="lisa"``), locking N1-12, ``tcb/ltt``, the same inter-spacecraft delay
bounds, and the same noises on: :func:`run_lisa` turns on exactly the named noises
(``Instrument.disable_all_noises(excluding=...)``), so LISA Instrument's optional noises that our model leaves out
(angular jitters, DWS, MOC time correlation, longitudinal jitters) are off on both sides.

What is compared. For a measurement family (``sci``, ``ref``, ``tmi`` x ``carrier``, ``usb`` fluctuations [Hz],
and the measured pseudo-ranges ``mprs`` [s]) the noise part of each of the six MOSAs' series, i.e. the run minus
the noise-free run of the same simulator (which removes the deterministic parts: the orbit's light times and the
clock offsets and drifts in the mprs; the beatnote fluctuations of a noise-free run are zero), is turned into a
Welch PSD (Hann window, 50 % overlap, linear detrend, the first :data:`SKIP_S` seconds dropped: the filters'
start-up), and the ratio ours / LISA Instrument's is taken bin by bin over [:data:`F_MIN_SEGMENTS` / segment
length, :data:`F_MAX`] for all six MOSAs together. The beatnotes the locking holds at their offset (e.g. the
reference carrier of five MOSAs with N1-12) are zero to rounding on both sides (below :data:`LOCKED_FLOOR`):
they are left out of the ratio and must be locked on both sides.

The Welch scatter. The two runs' noises are independent realisations (different generators), so each bin's
ratio is the ratio of two independent Welch estimates. A Welch estimate of K segments (Hann, 50 % overlap) is
P chi^2_nu / nu with nu = 2 K / (1 + 2 sum_{m=1}^{K-1} (1 - m/K) rho(m)), rho(m) the squared normalised
overlap correlation of the window at lag m segments (Welch 1967, IEEE Trans. Audio Electroacoust. 15, 70;
Percival & Walden 1993, Eq. 292b; rho(1) = 0.028 for Hann at 50 %), so the ratio of two follows the F(nu, nu)
distribution when the two PSDs are equal. :func:`welch_scatter` is its central :data:`SCATTER_LEVEL`
(99.7 %) interval; the criterion "95 % of the bins inside the Welch scatter" then leaves room for 4.7 % of
bins outside against the 0.3 % expected by chance, and the median of the ratio is within 0.95 .. 1.05.

The median's own scatter. The six MOSAs of a family can carry the same noise realisation (the laser noise of
one laser reaches four inter-spacecraft beatnotes), and adjacent Hann-window bins are correlated, so the
median is a mean over about (bins per MOSA) / 2 independent values: its standard deviation is estimated as
sqrt(pi / 2) std(ln ratio) / sqrt(bins per MOSA / 2) (``median_sigma``). On 20-minute runs that is 3 to 4 %
(measured: LISA Instrument against itself with other seeds, laser noise, sci carrier: medians 0.899, 0.985,
1.018; ours against LISA Instrument over 3 x 3 seed pairs: 0.932 .. 1.017, mean 0.975), so 0.95 .. 1.05 cannot
be met by chance alone there; the short tests hold the median to 3 of its standard deviations where that is
wider than 5 % (:func:`median_ok` with ``strict=False``), and the 0.95 .. 1.05 of the issue is checked on the
longer runs of benchmarks/instrument_statistics.py (6 h: ~1 %).
"""

import logging
import math
import warnings

import numpy as np

FAMILIES = ("sci_carrier", "sci_usb", "ref_carrier", "ref_usb", "tmi_carrier", "tmi_usb", "mprs")
#: the noises both simulators have (LISA Instrument's names)
NOISES = ("laser", "modulation", "clock", "test-mass", "backlink", "reciprocal_backlink", "oms", "ranging")
FS = 4.0
SKIP_S = 200.0  # [s] dropped at the start of each series (anti-aliasing and noise-filter start-up)
F_MIN_SEGMENTS = 2  # lowest bin: 2 / segment length
F_MAX = 1.0  # [Hz]
SCATTER_LEVEL = 0.997
#: the standard deviation of a sample median over that of the mean, for a normal variable: sqrt(pi / 2)
MEDIAN_EFFICIENCY = math.sqrt(math.pi / 2.0)
#: a MOSA's series whose rms is at most this (Hz for beatnotes) is a locked beatnote, zero to rounding (measured: LISA
#: Instrument 1.3e-14 Hz, ours 3e-15 Hz rms, against >= 1e-2 Hz of noise on the beatnotes that are not locked)
LOCKED_FLOOR = 1e-9
DELAY_ISC = {"delay_isc_min": 0.5, "delay_isc_max": 0.7}  # TianQin's ~0.58 s arms (LISA's defaults are ~8 s)


def run_lisa(orbit, out, size, seed, noises, fs=FS):
    """LISA Instrument 2.3 with exactly ``noises`` on (a tuple of :data:`NOISES`; () for the noise-free run)."""
    from lisainstrument import Instrument

    logging.getLogger("lisainstrument").setLevel(logging.ERROR)
    ins = Instrument(size=size, dt=1 / fs, orbits=str(orbit), orbit_dataset="tcb/ltt", seed=seed, lock="N1-12",
                     **DELAY_ISC)
    ins.disable_all_noises(excluding=list(noises))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ins.export_hdf5(str(out), overwrite=True)
    return out


def run_ours(orbit, out, size, seed, noises, fs=FS):
    """This toolkit's simulator (``preset="lisa"``) with exactly ``noises`` on."""
    from tdialgebra.workflows.instrument import instrument_config, simulate_instrument

    cfg = instrument_config(orbit, size / fs, fs=fs, seed=seed, preset="lisa", lock="N1-12", noises=tuple(noises),
                            **DELAY_ISC)
    return simulate_instrument(cfg, out)


def family(path, name):
    """{MOSA link: series} of a family of a LISA Instrument-layout file (fluctuations [Hz], mprs [s])."""
    from tdialgebra.io.lisainstrument import read_measurements

    m = read_measurements(path)
    if name == "mprs":
        return m.mprs()
    kind, band = name.split("_")
    return m.measurement(kind, band, "fluctuations")


def noise_part(path, quiet, name):
    """The family's series minus the noise-free run's, the first SKIP_S seconds dropped."""
    a, b = family(path, name), family(quiet, name)
    k = int(SKIP_S * FS)
    return {link: np.asarray(a[link] - b[link])[k:] for link in a}


def welch(x, nperseg, fs=FS):
    from scipy.signal import welch as _welch

    return _welch(x, fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend="linear")


def welch_dof(n, nperseg):
    """Equivalent degrees of freedom nu of a Hann, 50 %-overlap Welch estimate of n samples (module docstring)."""
    from scipy.signal import get_window

    step = nperseg // 2
    k = (n - nperseg) // step + 1
    w = get_window("hann", nperseg)
    norm = float(np.sum(w * w))
    total = 0.0
    for m in range(1, k):
        lag = m * step
        if lag >= nperseg:
            break
        rho = (float(np.sum(w[:nperseg - lag] * w[lag:])) / norm) ** 2
        total += (1.0 - m / k) * rho
    return 2.0 * k / (1.0 + 2.0 * total), k


def welch_scatter(nu, level=SCATTER_LEVEL):
    """The central ``level`` interval of the ratio of two independent Welch estimates of one PSD: F(nu, nu)."""
    from scipy.stats import f

    q = (1.0 - level) / 2.0
    return float(f.ppf(q, nu, nu)), float(f.ppf(1.0 - q, nu, nu))


def floor_of(name):
    """The rms [the family's unit] at or below which a MOSA's noise part counts as zero: :data:`LOCKED_FLOOR` for
    the beatnotes [Hz]; exactly 0 for the mprs [s] and for a combination (fractional frequency ~1e-16: any
    absolute floor would hide it)."""
    return LOCKED_FLOOR if name in FAMILIES and name != "mprs" else 0.0


def compare(ours, theirs, nperseg, fs=FS, floor=0.0):
    """Ratio statistics of two {link: series} families (module docstring): a dict with ``median``,
    ``inside`` (the fraction of bins inside the scatter), ``scatter`` (lo, hi), ``nu``, ``segments``, ``bins``,
    ``band`` [Hz], ``zero`` (True when every MOSA of LISA Instrument's family is at or below ``floor``
    (:func:`floor_of`): then ``ours_rms``, the rms of ours, says whether ours is too)."""
    n = min(next(iter(ours.values())).size, next(iter(theirs.values())).size)
    nu, k = welch_dof(n, nperseg)
    lo_s, hi_s = welch_scatter(nu)
    f_lo = F_MIN_SEGMENTS * fs / nperseg
    ratios, locked, mismatched = [], [], []
    rms = {side: {link: float(np.sqrt(np.mean(x[link][:n] ** 2))) for link in x}
           for side, x in (("ours", ours), ("theirs", theirs))}
    for link in theirs:
        quiet = [rms[side][link] <= floor for side in ("ours", "theirs")]
        if all(quiet):
            locked.append(link)
        elif any(quiet):
            mismatched.append(link)
    if len(locked) == len(theirs):
        return {"zero": True, "floor": floor, "ours_rms": max(rms["ours"].values()),
                "theirs_rms": max(rms["theirs"].values())}
    for link in theirs:
        if link in locked:
            continue
        f, p_ours = welch(ours[link][:n], nperseg, fs)
        _, p_theirs = welch(theirs[link][:n], nperseg, fs)
        band = (f >= f_lo) & (f <= F_MAX)
        ratios.append(p_ours[band] / p_theirs[band])
    r = np.concatenate(ratios)
    per_mosa = ratios[0].size
    sigma = MEDIAN_EFFICIENCY * float(np.std(np.log(r))) / math.sqrt(max(per_mosa / 2.0, 1.0))
    return {"zero": False, "floor": floor, "median": float(np.median(r)), "median_sigma": sigma, "inside": float(np.mean((r >= lo_s) & (r <= hi_s))),
            "scatter": (lo_s, hi_s), "nu": nu, "segments": k, "bins": int(r.size), "band": (f_lo, F_MAX),
            "ratio_min": float(r.min()), "ratio_max": float(r.max()), "locked": locked, "mismatched": mismatched,
            "locked_rms": {side: max([rms[side][link] for link in locked], default=0.0) for side in rms}}


def median_ok(stats, strict=True):
    """The median criterion: within 0.95 .. 1.05, or (``strict=False``, short runs) within 3 of its own
    standard deviations of 1 where that is wider (module docstring, "The median's own scatter")."""
    bound = math.log(1.05) if strict else max(math.log(1.05), 3.0 * stats["median_sigma"])
    return abs(math.log(stats["median"])) <= bound


def passes(stats):
    """The issue's criterion: median in 0.95 .. 1.05 and at least 95 % of the bins inside the scatter."""
    return (not stats["zero"]) and not stats["mismatched"] and median_ok(stats) and stats["inside"] >= 0.95


def x16_tqtdi(path, clock=None):
    """X16-1 [fractional frequency] by ``tqtdi tdi``'s library call on its valid span, clock-corrected when the
    file has clock noise (``clock=None``, the command's default; a run without it has no clock deviations on
    either side: LISA Instrument's ``disable_clock_noise`` zeroes the offsets and drifts too)."""
    from tdialgebra.workflows.timedomain import TdiJob, open_measurements

    with open_measurements(path) as data:
        job = TdiJob("X16-1", data, clock=clock)
        parts = []
        job.run(lambda i0, v: parts.append(v))
        lo, hi = job.valid
    return np.concatenate(parts)[lo:hi]


def x16_pytdi(path, clock=None):
    """PyTDI 2.2.1's X2 on the file as X16-1 (= -X2 / central_freq), its edges trimmed, minus its
    LISAClockCorrection when the file has clock noise (``clock=None``) or ``clock``."""
    import pytdi
    from _interop import pytdi_clock_correction
    from pytdi.michelson import X2, X2_ETA

    from orbits.links import LISA_INDEX
    from tdialgebra.io.lisainstrument import read_measurements

    logging.getLogger("pytdi").setLevel(logging.ERROR)
    m = read_measurements(path)
    data = pytdi.Data.from_instrument(str(path))
    x2 = np.asarray(X2.build(**data.args)(data.measurements))
    if m.has_clock_noise() if clock is None else clock:
        freqs = {f"{kind}_{LISA_INDEX[link]}": v for kind in ("sci", "ref", "tmi")
                 for link, v in m.measurement(kind, "carrier", "offsets").items()}
        x2 = x2 - pytdi_clock_correction(pytdi.LISAClockCorrection(X2_ETA, modulation_freqs=m.metadata["modulation_freqs"]),
                                         data, freqs)
    out = -x2 / m.central_freq
    edge = int(math.ceil(100 * FS))  # PyTDI's edges are not NaN-marked: drop 100 s each side
    return out[edge:-edge]


def single(x):
    """A series as the one-link family compare() takes, the first SKIP_S seconds dropped."""
    return {"X": np.asarray(x)[int(SKIP_S * FS):]}
