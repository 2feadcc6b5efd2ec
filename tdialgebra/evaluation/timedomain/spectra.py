"""Spectra of TDI outputs: Welch estimates after a steep low-pass (out-of-band content must not leak).

A laser-noise residual is ~1e-29 /sqrt(Hz) in band while the output carries ~1e-14 /sqrt(Hz) of
interpolation floor near Nyquist (where Lagrange interpolation of a 4 Hz series is inexact); the Welch
window's sidelobes would spread the latter over the band and fake a floor (docs/design.md "Time domain").
:func:`asd` therefore low-passes first with a Kaiser-windowed sinc of ~330 dB stopband
(beta = 35; the float64 rounding of the taps, ~1e-16, is the real limit), decimates, and only then
estimates the PSD (Welch, Hann window, 50% overlap).

Comparing with ``2 pi f rms(Delta t) C``: a Welch average weights the first and last half segment of
the span less than the middle, so when Delta t(t)^2 peaks at the ends of the span (X or U16 over one
day, whose Delta t passes through zero) the measured ASD sits low by up to ~15% with 10^4 s segments
on a day, ~3% with 2.5e3 s segments. Keep segments much shorter than the span.

>>> import numpy as np
>>> x = np.random.default_rng(0).standard_normal(1 << 16)
>>> f, a = asd(x, 4.0, f_max=0.4, nperseg=1024)
>>> bool(abs(np.median(a ** 2) / 0.5 - 1) < 0.1)  # white, unit variance at 4 Hz: PSD 2/fs = 0.5 /Hz
True
"""

import math

import numpy as np

from orbits.base.errors import InputError

LOWPASS_BETA = 35.0


def lowpass_taps(cutoff, stop, fs, beta=LOWPASS_BETA):
    """Kaiser-windowed-sinc low-pass taps (odd length, unit DC gain): pass below ``cutoff``, stop above ``stop`` [Hz]."""
    if not 0 < cutoff < stop <= fs / 2:
        raise InputError(f"low-pass needs 0 < cutoff < stop <= fs/2, got {cutoff}, {stop}, fs {fs}")
    atten = beta / 0.1102 + 8.7
    width = 2 * math.pi * (stop - cutoff) / fs
    n = int(math.ceil((atten - 8) / (2.285 * width))) | 1
    k = np.arange(n) - (n - 1) / 2
    fc = 0.5 * (cutoff + stop) / fs
    h = 2 * fc * np.sinc(2 * fc * k) * np.kaiser(n, beta)
    return h / h.sum()


def asd(x, fs, f_max=None, nperseg=None):
    """(f [Hz], ASD [unit/sqrt(Hz)]) of x sampled at fs [Hz] up to ``f_max`` (low-passed and decimated
    first when f_max < 0.4 fs). NaNs at the ends are trimmed; ``nperseg`` per Welch segment (after decimation)."""
    from scipy.signal import welch

    x = np.asarray(x, dtype=float)
    ok = np.flatnonzero(np.isfinite(x))
    if ok.size < 16:
        raise InputError("too few finite samples for a spectrum")
    x = x[ok[0]:ok[-1] + 1]
    if np.any(~np.isfinite(x)):
        raise InputError("the series has NaNs inside its valid span")
    rate = fs
    if f_max is not None and f_max < 0.2 * fs:
        q = max(int(fs / (4.0 * f_max)), 1)  # decimated Nyquist = 2 f_max
        if q > 1:
            h = lowpass_taps(f_max * 1.05, min(fs / (2 * q), f_max * 2.0), fs)
            y = np.convolve(x, h, mode="valid")
            x = y[::q]
            rate = fs / q
    if nperseg is None:
        nperseg = min(x.size, 1 << 14)
    nperseg = min(int(nperseg), x.size)
    f, p = welch(x, rate, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend=False)
    keep = f > 0
    if f_max is not None:
        keep &= f <= f_max
    return f[keep], np.sqrt(p[keep])
