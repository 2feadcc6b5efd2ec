"""The anti-aliasing filter and the decimation from the physics rate to the measurement rate.

LISA Instrument 2.3's filter (``instru_filter.init_aafilter``, ``sigpro.make_fir_causal_kaiser``): a
linear-phase FIR designed with a Kaiser window for ``attenuation`` dB in the stop band and the transition band
[f1, f2] Hz (``scipy.signal.kaiserord`` for the length and beta, ``firwin`` with cutoff (f1 + f2) / 2; Kaiser
1974), applied causally,

    y[n] = sum_{i=0}^{N-1} h[i] x[n - i],

so every in-band component is delayed by the group delay (N - 1) / (2 fs_physics) (4.5 s for the default
240 dB, 1.1 .. 2.9 Hz at 16 Hz: N = 145), stated in the file as ``aafilter_group_delay``; then every
``upsampling``-th sample is kept (offset 0). :func:`tdialgebra.evaluation.instrument.kernels.fir_decimate`
computes only the kept outputs, each as the same ordered sum, so a chunk's values do not depend on where the
chunk starts.
"""

import numpy as np
from scipy.signal import firwin, kaiserord

from orbits.base.errors import InputError


def design(aafilter, fs):
    """(taps, group delay [s]) of LISA Instrument's ``aafilter`` argument at physics rate ``fs`` [Hz]: a tuple
    ``("kaiser", attenuation [dB], f1 [Hz], f2 [Hz])``, a list of symmetric coefficients (normalised to unit
    gain) or None (no filter: taps [1], group delay 0)."""
    if aafilter is None:
        return np.ones(1), 0.0
    if isinstance(aafilter, (tuple, list)) and len(aafilter) == 4 and aafilter[0] == "kaiser":
        _, att, f1, f2 = aafilter
        att, f1, f2 = float(att), float(f1), float(f2)
        if not (att > 0 and 0 < f1 < f2 < fs / 2):
            raise InputError(f"aafilter = {aafilter!r}; allowed: ('kaiser', attenuation > 0 dB, f1, f2) with "
                             f"0 < f1 < f2 < {fs / 2:g} Hz (the physics Nyquist frequency)")
        numtaps, beta = kaiserord(att, (f2 - f1) / (fs / 2))
        taps = firwin(numtaps, (f1 + f2) / fs, window=("kaiser", beta))
    else:
        taps = np.asarray(aafilter, dtype=float)
        if taps.ndim != 1 or taps.size < 1 or not np.all(np.isfinite(taps)) or taps.sum() == 0:
            raise InputError(f"aafilter = {aafilter!r:.80}; allowed: ('kaiser', att, f1, f2), None or FIR taps")
        if not np.array_equal(taps, taps[::-1]):
            raise InputError("aafilter coefficients must be symmetric (linear phase)")
        taps = taps / taps.sum()
    return np.ascontiguousarray(taps, dtype=float), (taps.size - 1) / (2.0 * fs)
