r"""Clock-noise reduction for any compiled loop, from the sideband beatnotes (Hartwig & Bayle 2021, PRD 103, 123027).

No TDI combination cancels the satellites' clock jitter q_i: every beatnote recorded on S_i's clock gains
``- a_X q_i`` (a_X its beatnote frequency), so eta of MOSA ij carries ``b_ij q_i + c_ij r_ij`` with
``r_ij = D_ij q_j - q_i`` (derivation and the weights b, c: :mod:`tdialgebra.algebra.clock`). The sideband
beatnotes measure r_ij (:func:`tdialgebra.algebra.clock.clock_difference`, evaluated here like eta by
:class:`.intervar.IntervarStage`). For a loop the combination is ``sum_k s_k F_k y_k(tau_k)`` (the processor's
plan: step k's link, sign s_k, reception event tau_k, Doppler factor F_k = d tau_k / dt). Its clock part is

    sum_k s_k (b_k [F_k q(tau_k)] + c_k G_k),   G_k = F_k r_k(tau_k)   (r read where y_k is read),

and the clocks telescope along the loop exactly like the lasers: crossing step k (0-based, event k -> k+1)
``F q`` changes by ``- s_k G_k`` (a forward step's emission clock is its reception clock plus r, in phase
``delta tau_send(emission) - delta tau_recv(reception) = integral of r``, differentiated along the anchor time).
With Q_anchor = 0, Q_{e+1} = Q_e - s_e G_e upwards and Q_e = Q_{e+1} + s_e G_e downwards, ``F_e q(tau_e) =
q(t) + Q_e`` and the clock part is

    (sum_k s_k b_k) q(t)  +  correction,   correction = sum_k s_k (b_k Q_{recv_k} + c_k G_k).

The correction is measured and subtracted (:meth:`ClockCorrection.chunk`); the first term vanishes for a
loop that crosses each link as often forward as backward (X16-1, every Sagnac-free loop) with constant beatnote
frequencies, and is not observable otherwise (PyTDI's ``LISAClockCorrection`` leaves the same term; see the
algebra). Its weight has a physical reading: b_l is minus the frequency of eta_l (left MOSA ij: eta's offset is
``a_sci_ij + a_ref_ji = -b``; right: ``a_sci_ik + a_ref_ij = -b``), so ``sum_k s_k b_k`` is minus the combination
applied to the frequency plan: zero when the loop cancels the lasers' offsets and Doppler shifts, the
uncancelled Doppler (Sagnac) sum for a Sagnac-type loop such as alpha (:meth:`ClockCorrection.anchor_weight`).
With time-varying beatnote frequencies (LISA Instrument's Doppler offsets drift by ~10 Hz/s) b_k and c_k are
read at the events like the data, so only ``sum_k s_k (b_k(tau_k) - b_k(t)) q(t)`` is left of the first term
(measured 1.6e-7 of the clock noise for a 20 Hz/s drift on fast-flexing arms, tests/test_clock_correction.py).
The G_k and the shifts are the processor's own (:meth:`.process.Processor.shifts`), so the correction is read at
exactly the events of the combination.

Units: b, c in Hz (beatnote frequencies, LISA Instrument's ``*_carrier_offsets``), r dimensionless: the
correction is in Hz, like eta of Hz beatnotes; :func:`clock_corrected` divides both by ``central_freq``
when it is given (fractional frequency).
"""

import functools

import numpy as np

from orbits.base.errors import InputError
from orbits.links import LINKS
from tdialgebra.algebra.clock import clock_differences, coupling_weights, eta_clock_coupling
from tdialgebra.algebra.intervar import MOSAS, check_mosa, eta_by_link, link_of_mosa, split_name
from tdialgebra.evaluation.compile import CompiledLoop, compile_loop
from tdialgebra.evaluation.timedomain.intervar import IntervarStage, measurement_arrays
from tdialgebra.evaluation.timedomain.lagrange import DEFAULT_ORDER, shifted_window
from tdialgebra.evaluation.timedomain.process import Processor

#: Lagrange order for reading time-varying beatnote frequencies at the events (they vary on orbital time scales).
WEIGHT_ORDER = 5


def _flat_offsets(offsets):
    """{(kind, mosa): float or 1-D array} from beatnote frequencies by kind and MOSA (flat or nested)."""
    flat = {}
    for key, value in dict(offsets).items():
        if isinstance(value, dict):
            for mosa, v in value.items():
                flat[(key, check_mosa(mosa))] = v
        else:
            kind, index = split_name(key)
            flat[(kind, check_mosa(index))] = value
    out = {}
    for k, v in flat.items():
        a = np.asarray(v, dtype=float)
        out[k] = float(a) if a.ndim == 0 else a
    return out


def coupling_series(offsets):
    """Clock-coupling weights of the six eta variables by link: ``(b, c)``, each {link: float or array} [Hz].

    ``offsets``: the carrier beatnote frequencies a_X [Hz] (LISA Instrument's ``sci/ref/tmi_carrier_offsets``,
    scalars or series) by kind and MOSA; ``tmi`` may be omitted (then equal to ``ref``: LISA Instrument's
    test-mass and reference interferometers beat the same beams). Weights from
    :func:`tdialgebra.algebra.clock.eta_clock_coupling`.
    """
    a = _flat_offsets(offsets)
    for m in MOSAS:
        for kind in ("sci", "ref"):
            if (kind, m) not in a:
                raise InputError(f"beatnote frequency {kind}_{m} missing; the clock correction needs the sci and ref "
                                 "carrier offsets of all six MOSAs [Hz]")
        a.setdefault(("tmi", m), a[("ref", m)])
    b, c = {}, {}
    for link, (wb, wc) in _coupling_table().items():
        for out, weights in ((b, wb), (c, wc)):
            total = 0.0
            for key, w in weights:
                total = total + w * a[key]
            out[link] = total
    return b, c


@functools.lru_cache(maxsize=1)
def _coupling_table():
    """{link: (b weights, c weights)}, each a tuple of ((kind, mosa), float): the algebra's couplings, once."""
    table = {}
    for m in MOSAS:
        pair = tuple(tuple((key, float(w)) for key, w in coupling_weights(expr).items()) for expr in eta_clock_coupling(m))
        table[link_of_mosa(m)] = pair
    return table


class ClockCorrection:
    """The clock correction of a combination bound to its :class:`.process.Processor` (same plan, shifts, F).

    :meth:`chunk` takes windows of the six r series (dimensionless) and of the weights b, c ({link: float or
    array [Hz]}, arrays windowed like r) and returns the correction for output samples [i0, i1) [Hz].
    """

    def __init__(self, processor):
        if not isinstance(processor, Processor):
            raise InputError("ClockCorrection needs the combination's Processor")
        self.processor = processor
        compiled = processor.compiled
        self.steps = compiled.steps
        self.anchor = compiled.anchor
        self.links = processor.links

    def window(self, i0, i1):
        return self.processor.window(i0, i1)

    @property
    def valid(self):
        return self.processor.valid

    def chunk(self, r_window, b, c, w0, i0, i1):
        """Correction [Hz] for samples [i0, i1); ``r_window[link]`` = r[w0:w0 + len]; b, c per link, floats or
        windows like r. NaN outside the processor's valid span, and where a stencil touches a missing (NaN)
        sample of r, b or c (the gap rule of :mod:`.lagrange`; issue 26)."""
        p = self.processor
        i0, i1 = int(i0), int(i1)
        out = np.zeros(i1 - i0)
        if i1 == i0:
            return out
        shifts, factors = p.shifts(i0, i1)
        for link in self.links:
            if link not in r_window or link not in b or link not in c:
                raise InputError(f"the clock correction lacks r, b or c of link {link}")
        g = []
        weights = []
        for k, (link, _, _) in enumerate(p.terms):
            v = shifted_window(r_window[link], w0, shifts[k], i0, p.order)
            if factors is not None:
                v = v * factors[k]
            g.append(v)
            wk = []
            for table in (b, c):
                x = table[link]
                if np.ndim(x) == 0:
                    wk.append(float(x))
                else:  # smooth (the Doppler offsets): a quintic stencil reads them to ~1e-12 Hz
                    wk.append(shifted_window(np.asarray(x, dtype=float), w0, shifts[k], i0, WEIGHT_ORDER))
            weights.append(wk)
        n_ev = len(self.steps) + 1
        q = [None] * n_ev
        q[self.anchor] = np.zeros(i1 - i0)
        for e in range(self.anchor, n_ev - 1):  # upwards: event e+1 from e across step e
            q[e + 1] = q[e] - self.steps[e][1] * g[e]
        for e in range(self.anchor - 1, -1, -1):  # downwards: event e from e+1 across step e
            q[e] = q[e + 1] + self.steps[e][1] * g[e]
        for k, (link, sign, recv) in enumerate(p.terms):
            bk, ck = weights[k]
            term = bk * q[recv] + ck * g[k]
            if sign > 0:
                out += term
            else:
                out -= term
        lo, hi = p.valid
        idx = np.arange(i0, i1)
        out[(idx < lo) | (idx >= hi)] = np.nan
        return out

    def anchor_weight(self, b):
        """``sum_k s_k b_k`` [Hz] with constant weights: the coefficient of the unobservable q(t) (0 for
        Sagnac-free loops)."""
        return float(sum(s * float(np.mean(b[link])) for link, s, _ in self.processor.terms))


def _compiled(loop_or_compiled, anchor):
    if isinstance(loop_or_compiled, CompiledLoop):
        return loop_or_compiled
    return compile_loop(loop_or_compiled, anchor=anchor)


def clock_corrected(loop_or_compiled, beatnotes, offsets, t0, fs, provider, modulation_freqs=None, reduction=True,
                    order=DEFAULT_ORDER, doppler=True, central_freq=None, anchor=None, chunk=None):
    """A combination on six-laser beatnotes with and without the clock correction, in memory.

    loop_or_compiled : a loop (arrow notation, Loop, catalog entry) or CompiledLoop (``anchor`` for the
        former); beatnotes : sci, ref, tmi, sci_sb, ref_sb fluctuations [Hz] by kind and MOSA
        (:func:`.intervar.measurement_arrays`; LISA Instrument's ``*_carrier_fluctuations`` and
        ``*_usb_fluctuations``); offsets : carrier beatnote frequencies [Hz] by kind and MOSA (scalars or series,
        :func:`coupling_series`); t0 [s], fs [Hz] : the samples' time axis; provider : light times on it;
        modulation_freqs : {MOSA: Hz} (the file's ``modulation_freqs``; None: LISA Instrument's defaults);
        reduction : remove right-sided modulation noise with the reference sidebands; central_freq : divide
        everything by it (fractional frequency).

    Returns a dict: ``tdi`` (the uncorrected combination), ``correction``, ``corrected`` = tdi - correction,
    all on samples [0, n') of the eta time axis starting at ``t0`` (the returned value), NaN outside
    ``valid``; ``anchor_weight`` [Hz] (0 for Sagnac-free loops); ``attrs`` (what was applied).
    """
    compiled = _compiled(loop_or_compiled, anchor)
    arrays = measurement_arrays(beatnotes)
    n = next(iter(arrays.values())).shape[0]
    sums = {("eta", l): s for l, s in eta_by_link().items()}
    sums.update({("r", l): s for l, s in clock_differences(modulation_freqs, reduction).items()})
    stage = IntervarStage(sums, t0, fs, provider, n, order=order, doppler=doppler)
    values = stage.run(lambda w0, w1: {k: arrays[k][w0:w1] for k in stage.inputs if k in arrays}, chunk=chunk or n)
    lo, hi = stage.valid
    if hi - lo < 1:
        raise InputError("too few samples for the intermediary variables' delays")
    eta = {l: values[("eta", l)][lo:hi] for l in LINKS}
    r = {l: values[("r", l)][lo:hi] for l in LINKS}
    b, c = coupling_series(offsets)
    for table in (b, c):
        for l in LINKS:
            x = table[l]
            if np.ndim(x):
                if np.shape(x)[0] != n:
                    raise InputError(f"beatnote frequency series have {np.shape(x)[0]} samples, the beatnotes {n}")
                table[l] = np.asarray(x, dtype=float)[lo:hi]
    t1 = float(t0) + lo / float(fs)
    m = hi - lo
    proc = Processor(compiled, t1, fs, provider, m, order=order, doppler=doppler)
    tdi = proc.run(lambda w0, w1: {l: eta[l][w0:w1] for l in proc.links}, chunk=chunk or m)
    corr = ClockCorrection(proc)
    parts = []
    step = chunk or m
    for i0 in range(0, m, step):
        i1 = min(i0 + step, m)
        w0, w1 = corr.window(i0, i1)
        bw = {l: (x if np.ndim(x) == 0 else x[w0:w1]) for l, x in b.items()}
        cw = {l: (x if np.ndim(x) == 0 else x[w0:w1]) for l, x in c.items()}
        parts.append(corr.chunk({l: r[l][w0:w1] for l in LINKS}, bw, cw, w0, i0, i1))
    correction = np.concatenate(parts)
    scale = 1.0 if central_freq is None else 1.0 / float(central_freq)
    attrs = {"eta_valid": (lo, hi), "doppler": bool(doppler), "order": proc.order,
             "intermediary": "eta (Otto 2015; PyTDI ETA_SET)",
             "clock_correction": "sideband (Hartwig & Bayle 2021, PRD 103, 123027)", "modulation_reduction": bool(reduction)}
    return {"tdi": tdi * scale, "correction": correction * scale, "corrected": (tdi - correction) * scale,
            "t0": t1, "fs": float(fs), "valid": proc.valid, "anchor_weight": corr.anchor_weight(b),
            "unit": "Hz" if central_freq is None else "fractional frequency", "attrs": attrs}


__all__ = ["coupling_series", "ClockCorrection", "clock_corrected"]
