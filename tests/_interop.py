"""Shared fixtures of the interop tests: short TianQin orbits and their lisaorbits-format export.

:func:`tianqin_like_orbit` is analytic and rigid (three satellites on one circular geocentric orbit of radius
1e8 m, 120 deg apart, period 3.65 d: TianQin's size, arms ~0.577 s, constant), fitted by the project's
Chebyshev interpolation, so the fixture costs a fraction of a second instead of an integration. Rigid arms
hide time-axis errors (a constant delay is the same at every time), so the comparisons with LISA
Instrument and PyTDI use :func:`tianqin_flexing_orbit`: the paper's Table 1 elements propagated as two-body
Kepler orbits (different semi-major axes and eccentricities per satellite, so the arms breathe with
|Ldot| ~ 1e-9, as on the integrated orbit), equally cheap.
"""

import numpy as np

RADIUS = 1.0e8  # [m]
#: PyTDI's own definitions (pytdi/michelson.py, pytdi/sagnac.py): name -> (module, attribute, the path string
#: the object is built from).
PYTDI_DEFINITIONS = {
    "X1": ("michelson", "X1_ETA", "12131 -12131"),
    "X2": ("michelson", "X2_ETA", "131212131 -121313121"),
    "ALPHA1": ("sagnac", "ALPHA1_ETA", "1321 -1321"),
    "ALPHA2": ("sagnac", "ALPHA2_ETA", "1231321 -1321231"),
}
PERIOD = 3.65 * 86400.0  # [s]


def tianqin_like_orbit(days=1.0, inclination=0.3):
    """A :class:`orbits.chebyshev.ChebyshevOrbit` of an equilateral, rigidly rotating TianQin-sized triangle."""
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.trajectory import Trajectory

    t = np.arange(0.0, days * 86400.0 + 1.0, 3600.0)
    w = 2 * np.pi / PERIOD
    r, v = [], []
    ci, si = np.cos(inclination), np.sin(inclination)
    for k in range(3):
        ph = w * t + 2 * np.pi * k / 3
        x, y = RADIUS * np.cos(ph), RADIUS * np.sin(ph)
        vx, vy = -RADIUS * w * np.sin(ph), RADIUS * w * np.cos(ph)
        r.append([x, ci * y, si * y])
        v.append([vx, ci * vy, si * vy])
    return ChebyshevOrbit.fit(Trajectory(t, np.array(r), np.array(v)))


def tianqin_flexing_orbit(hours=3.0, step=300.0):
    """A :class:`orbits.chebyshev.ChebyshevOrbit` of Table 1's constellation on two-body Kepler orbits over
    ``hours`` from the epoch (flexing arms; :mod:`orbits.elements`, paper Eqs. 1-3)."""
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.presets import load_elements
    from orbits.trajectory import Trajectory

    elements = load_elements("table1")
    t = np.arange(0.0, hours * 3600.0 + step, step)
    states = [elements.to_state(dt=float(ti)) for ti in t]
    r = np.stack([s[0] for s in states], axis=-1)  # (sat, 3, time)
    v = np.stack([s[1] for s in states], axis=-1)
    return ChebyshevOrbit.fit(Trajectory(t, r, v))



def write_flexing_orbit(path, hours=1.0):
    """:func:`tianqin_flexing_orbit` of ``hours`` written to ``path`` in lisaorbits' layout at 10 s with its light
    times (``tdialgebra.io.lisaorbits.write_lisaorbits``): the orbit file the simulators read in the tests."""
    from orbits.lighttime import LightTimes
    from tdialgebra.io.lisaorbits import write_lisaorbits

    o = tianqin_flexing_orbit(hours=hours)
    write_lisaorbits(path, o, dt=10.0, light_times=LightTimes(o))
    return path

def inband(x, fs, f_max=0.4):
    """x low-passed below ``f_max`` [Hz] by the toolkit's ~330 dB Kaiser FIR (edges dropped), for in-band
    comparisons that no content near Nyquist can leak into (:mod:`tdialgebra.evaluation.timedomain.spectra`)."""
    from tdialgebra.evaluation.timedomain.spectra import lowpass_taps

    return np.convolve(np.asarray(x, dtype=float), lowpass_taps(f_max, 1.5 * f_max, fs), mode="valid")


def asd_ratios(ours, theirs, fs, f_lo=3e-3, f_hi=0.4, nperseg=1024):
    """(median of ASD(ours) / ASD(theirs), fraction of Welch bins within a factor 1.25) over [f_lo, f_hi],
    both low-passed and decimated first (:func:`tdialgebra.evaluation.timedomain.spectra.asd`)."""
    from tdialgebra.evaluation.timedomain.spectra import asd

    f, a = asd(ours, fs, f_max=f_hi, nperseg=nperseg)
    _, b = asd(theirs, fs, f_max=f_hi, nperseg=nperseg)
    band = (f >= f_lo) & (f <= f_hi)
    r = a[band] / b[band]
    return float(np.median(r)), float(np.mean((r <= 1.25) & (r >= 1 / 1.25))), int(band.sum())


def pytdi_combinations():
    """{name: (PyTDI combination object, path string)} of :data:`PYTDI_DEFINITIONS` (needs pytdi)."""
    import importlib

    return {name: (getattr(importlib.import_module(f"pytdi.{mod}"), attr), string)
            for name, (mod, attr, string) in PYTDI_DEFINITIONS.items()}


def pytdi_clock_correction(correction, data, beatnote_freqs, order=31):
    """PyTDI 2.2.1's ``LISAClockCorrection.build(**args)(measurements, beatnote_freqs)`` (individual_rij), line
    for line (pytdi/core.py), its accumulator a float: 2.2.1's is a 0-d array and ``+=`` of arrays raises."""
    P = {m: p.build(**data.args) for m, p in correction.P.items()}
    R = {m: r.build(**data.args) for m, r in correction.R.items()}
    meas = {k: np.asarray(v) for k, v in data.measurements.items()}
    rescaled = {}
    for i, j, k in correction.LISA_3INDICES:
        for key in (f"ref_{i}{j}", f"sci_{i}{j}", f"sci_{i}{k}"):
            rescaled[key] = {name: beatnote_freqs[key] * v for name, v in meas.items()}
    result = 0.0
    for i, j, k in correction.LISA_3INDICES:
        result = result + (R[f"{i}{j}"](rescaled[f"ref_{j}{k}"], order=order)
                           - R[f"{i}{j}"](rescaled[f"sci_{i}{j}"], order=order)
                           - R[f"{i}{k}"](rescaled[f"ref_{i}{j}"], order=order)
                           - R[f"{i}{k}"](rescaled[f"sci_{i}{k}"], order=order)
                           + P[f"{i}{j}"](rescaled[f"ref_{j}{k}"], order=order))
    return np.asarray(result)
