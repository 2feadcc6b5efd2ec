r"""The intermediary variables xi and eta on sampled beatnotes: six lasers in, the processor's six y_l out.

The algebra (:mod:`tdialgebra.algebra.intervar`) writes each variable as a sum of beatnotes, each term a
coefficient, a word of delays and a measurement name (``eta_12 = sci_12 + ref_12/2 - tmi_12/2 + D_12 (ref_21
- tmi_21 + ref_21 - ref_23)/2``). This module evaluates such sums on data: the terms sharing a word are first
added (one linear combination per word), then that sum is read at the word's delayed time by the
fractional-delay primitive (:func:`.lagrange.shifted_window`, centred Lagrange, odd order, 31 by default):

    v(t) = sum_w F_w(t) x_w(t + off_w(t)),   x_w = sum_{terms with word w} c * beatnote.

A word ``D_a D_b ...`` (operators act left first on time, as in the loops) has the offset
``off = -L_a(t) - L_b(t - L_a(t)) - ...`` exactly from the light-time provider and, with ``doppler=True``
(frequency data, LISA Instrument's beatnotes), the Doppler factor of the Doppler-aware delay
``F = (1 - Ldot_a(t)) (1 - Ldot_b(t - L_a(t))) ...``: the frequency of a phase read at the retarded time,
d(t + off)/dt, the same chain rule as the processor (:mod:`.process`) and PyTDI's ``unit="frequency"``.
With ``doppler=False`` (phase data, or the paper's model) F = 1. Offsets and factors are evaluated exactly on
the processor's node grid and interpolated between nodes (:func:`.process.node_step`, quintic; error far
below 1e-16 s on orbital time scales, see :mod:`.process`), so every output sample is the same arithmetic
whatever the chunking.

Units. The kernel is linear: the outputs carry the inputs' unit. LISA Instrument's beatnotes are frequency
fluctuations [Hz]; give ``central_freq`` [Hz] (the file's ``central_freq``) to get fractional frequency,
the unit of the processor and of the paper's y (:func:`eta_series`).

Valid range. A sample is valid when every term's stencil lies inside the data: output [lo, hi) with
``lo = ceil(max delay * fs) + half-width + margin`` and ``hi = n - half-width - margin`` (the words hold
delays only, so only the start loses the light time); samples outside are NaN. The processor, fed the
trimmed series (:meth:`IntervarSeries.trimmed`), then trims its own total delay on top: the combination's
valid span shrinks by the intermediary variables' extra delay (one light time for eta and xi).

Gaps (issue 26). A NaN beatnote sample is missing: an output whose word's stencil touches it is NaN (the
primitive's rule, :mod:`.lagrange`), every other output unchanged bit for bit; the processor then treats those
NaN as missing in turn, so a gap reaches one more light time plus a stencil through this stage.

>>> import numpy as np
>>> from tdialgebra.evaluation.compile import LinearArms
>>> rng = np.random.default_rng(3)
>>> n, fs = 400, 4.0
>>> c = {m: rng.standard_normal(n) for m in ("12", "23", "31", "13", "32", "21")}  # six lasers [Hz]
>>> arms = LinearArms(0.5)  # 2 samples: the delayed laser is np.roll(., 2)
>>> data = {}
>>> for ij in c:
...     ji, ik = ij[::-1], ij[0] + str(6 - int(ij[0]) - int(ij[1]))
...     data["sci_" + ij] = np.roll(c[ji], 2) - c[ij]
...     data["ref_" + ij] = data["tmi_" + ij] = c[ik] - c[ij]
>>> out = eta_series(data, 0.0, fs, arms, doppler=False)
>>> lo, hi = out.valid
>>> y = np.roll(c["23"], 2) - c["12"]  # link 3 (LISA 12): D C_2 - C_1 with C_2 = p_23, C_1 = p_12
>>> (lo, hi), bool(np.max(np.abs(out.values["3"][lo:hi] - y[lo:hi])) < 1e-12)
((22, 380), True)
"""

import math
from dataclasses import dataclass, field

import numpy as np

from orbits.base.errors import InputError
from orbits.links import LINKS
from tdialgebra.algebra.intervar import KINDS, MeasurementSum, check_mosa, eta_by_link, split_name, xi_by_link
from tdialgebra.evaluation.timedomain.lagrange import DEFAULT_ORDER, check_order, half_width, shifted_window
from tdialgebra.evaluation.timedomain.process import (
    _NODE_DEN,
    HALO_MARGIN,
    HALO_PROBE,
    NODE_BLOCK,
    NODE_POINTS,
    _node_interpolate,
    node_range,
    node_step,
    sampling,
)


def measurement_arrays(data, n=None):
    """Flatten beatnote data to ``{"kind_ij": 1-D float array}``.

    ``data``: flat ``{"sci_12": array, ...}`` (PyTDI's names) or nested ``{kind: {mosa: array}}``, a MOSA
    given as its LISA index ("12") or as the project link it receives ("3"); a scalar is a constant series
    (LISA Instrument stores constant beatnotes as scalars). All arrays must have the same length.
    """
    flat = {}
    for key, value in dict(data).items():
        if isinstance(value, dict):
            if key not in KINDS:
                raise InputError(f"unknown beatnote kind {key!r}; kinds are {', '.join(KINDS)}")
            for mosa, v in value.items():
                flat[f"{key}_{check_mosa(mosa)}"] = v
        else:
            kind, index = split_name(key)
            flat[f"{kind}_{check_mosa(index)}"] = value
    sizes = {np.ndim(v) and np.shape(v)[0] for v in flat.values()} - {0}
    if n is None:
        if len(sizes) > 1:
            raise InputError(f"beatnote series differ in length: {sorted(sizes)}")
        if not sizes:
            raise InputError("no beatnote series (only scalars); give at least one array")
        n = sizes.pop()
    out = {}
    for k, v in flat.items():
        a = np.asarray(v, dtype=float)
        if a.ndim == 0:
            a = np.full(int(n), float(a))
        if a.ndim != 1 or a.shape[0] != n:
            raise InputError(f"beatnote {k} has shape {a.shape}, expected ({n},)")
        out[k] = a
    return out


def _word_groups(total):
    """{word: [(name, float coefficient)]} of a MeasurementSum with delay-only words."""
    groups = {}
    for coeff, word, label in total:
        if any(e < 0 for _, e in word):
            raise InputError(f"term {label} of word {word} holds an advancement; the kernel applies delays only")
        try:
            c = float(coeff)
        except TypeError:
            raise InputError(f"coefficient {coeff} of {label} is not a number (substitute its symbols first)") from None
        groups.setdefault(word, []).append((label, c))
    return groups


class IntervarStage:
    """Sums of delayed beatnotes (:class:`MeasurementSum`, delays only) bound to a sampling and a provider.

    ``sums``: {output key: MeasurementSum}; t0 [s], fs [Hz], n samples; ``provider``: ``L(link, t)``,
    ``Ldot(link, t)`` with t on the data's time axis [s]; ``doppler``: Doppler-aware delays (frequency data).
    The chunk interface is the processor's: :meth:`window` says which input samples output [i0, i1) needs,
    :meth:`chunk` computes them; :attr:`valid` is the valid output range, :attr:`inputs` the names read.
    """

    def __init__(self, sums, t0, fs, provider, n, order=DEFAULT_ORDER, doppler=True, scale=1.0):
        self.order = check_order(order)
        self.fs, self.t0 = sampling(fs, t0)
        self.n = int(n)
        if self.n < 1:
            raise InputError("no samples")
        self.provider = provider
        self.doppler = bool(doppler)
        self.scale = float(scale)
        self.keys = list(sums)
        self.groups = {key: _word_groups(s) for key, s in sums.items()}
        words = []
        for g in self.groups.values():
            for w in g:
                if w and w not in words:
                    words.append(w)
        self.words = words
        self.inputs = sorted({label for g in self.groups.values() for terms in g.values() for label, _ in terms})
        self.node_step = node_step(self.fs, self.n)
        self.gmax = -(-(self.n - 1) // self.node_step)
        self._blocks = {}
        self._probe()

    # -- geometry -----------------------------------------------------------------------------------------
    def _offsets(self, t):
        """(offsets [words, len t] in s, factors or None) of every delay word at times t; a word's prefixes are
        evaluated once (the words of a combination written in beatnotes share their loop's event prefixes), in
        the same order of operations as word by word, so the bits do not depend on the caching."""
        cache = {(): (np.zeros_like(t), np.ones_like(t))}
        off = np.zeros((len(self.words), t.size))
        fac = np.ones((len(self.words), t.size)) if self.doppler else None
        for r, word in enumerate(self.words):
            word = tuple(word)
            k = len(word)
            while word[:k] not in cache:
                k -= 1
            o, f = cache[word[:k]]
            for j in range(k, len(word)):
                o, f = self._step(word[j][0], t, o, f)
                cache[word[:j + 1]] = (o, f)
            off[r] = o
            if fac is not None:
                fac[r] = f
        return off, fac

    def _step(self, link, t, o, f):
        """One more delay D_link on a word with offset ``o`` and Doppler factor ``f`` at times t: the light time
        and its derivative read at ``t + o`` (the nested delay, Zhou et al. 2021 Eq. 21)."""
        tau = t + o
        if self.doppler:
            f = f * (1.0 - np.asarray(self.provider.Ldot(link, tau), dtype=float))
        o = o - np.asarray(self.provider.L(link, tau), dtype=float)
        return o, f

    def _probe(self):
        h = half_width(self.order)
        if not self.words:
            self.max_delay = 0.0
        else:
            m = max(int(math.ceil(self.n / self.fs / HALO_PROBE)) + 1, 2)
            t = self.t0 + np.linspace(0.0, (self.n - 1) / self.fs, m)
            off, _ = self._offsets(t)
            self.max_delay = float(np.max(-off))
            if float(np.min(-off)) < 0:
                raise InputError("negative light time from the provider; delays must be positive")
        d = int(math.ceil(self.max_delay * self.fs))
        self.halo = d + h + HALO_MARGIN
        lo = d + h + HALO_MARGIN if self.words else 0
        hi = self.n - h - HALO_MARGIN if self.words else self.n
        self.valid = (min(lo, self.n), max(min(lo, self.n), hi))

    def times(self, i0, i1):
        """Times [s] of global samples i0..i1-1 (the processor's expression)."""
        return self.t0 + np.arange(int(i0), int(i1), dtype=np.int64).astype(float) / self.fs

    def _node_block(self, b):
        if b in self._blocks:
            return self._blocks[b]
        g = np.arange(b * NODE_BLOCK, min((b + 1) * NODE_BLOCK, self.gmax + 1), dtype=np.int64)
        t = self.t0 + np.minimum(g * self.node_step, self.n - 1).astype(float) / self.fs
        off, fac = self._offsets(t)
        value = (np.ascontiguousarray(off * self.fs), None if fac is None else np.ascontiguousarray(fac))
        if len(self._blocks) > 16:
            self._blocks.clear()
        self._blocks[b] = value
        return value

    def _stencil_start(self, i):
        g = i // self.node_step
        return min(max(g - (NODE_POINTS // 2 - 1), 0), self.gmax - NODE_POINTS + 1)

    def shifts(self, i0, i1):
        """(shifts [words, i1 - i0] in samples, Doppler factors or None) for global samples [i0, i1); exact at
        every sample for a provider with ``per_sample`` (noisy delays, as the processor)."""
        if getattr(self.provider, "per_sample", False):
            off, fac = self._offsets(self.times(i0, i1))
            return np.ascontiguousarray(off * self.fs), fac
        i0, i1 = int(i0), int(i1)
        m = self.node_step
        g0 = max(0, min(self._stencil_start(i0), i0 // m))
        g1 = min(self.gmax + 1, max(self._stencil_start(i1 - 1) + NODE_POINTS, (i1 - 1) // m + 1))
        s, f = node_range(self._node_block, g0, g1)
        out_s = _node_interpolate(s, g0, i0, i1 - i0, m, self.gmax, self.n - 1, _NODE_DEN)
        out_f = None
        if f is not None:
            out_f = _node_interpolate(f, g0, i0, i1 - i0, m, self.gmax, self.n - 1, _NODE_DEN)
        return out_s, out_f

    def window(self, i0, i1):
        """Input window [w0, w1) (clipped to [0, n)) that output samples [i0, i1) need."""
        up = half_width(self.order) + HALO_MARGIN
        return max(0, int(i0) - self.halo), min(self.n, int(i1) + up)

    # -- evaluation ---------------------------------------------------------------------------------------
    def chunk(self, window, w0, i0, i1):
        """Outputs [i0, i1) ``{key: array}`` from ``window[name]`` = beatnote[w0:w0 + len] (all of :attr:`inputs`)."""
        i0, i1 = int(i0), int(i1)
        if not 0 <= i0 <= i1 <= self.n:
            raise InputError(f"chunk [{i0}, {i1}) outside the data [0, {self.n})")
        missing = [k for k in self.inputs if k not in window]
        if missing:
            raise InputError(f"the data lack {', '.join(missing)}; these variables need {', '.join(self.inputs)}")
        need0, need1 = self.window(i0, i1)
        arrays = {}
        for k in self.inputs:
            a = np.asarray(window[k], dtype=float)
            if a.ndim == 0:
                a = np.full(need1 - w0, float(a))
            if w0 > need0 or w0 + a.shape[0] < need1:
                raise InputError(f"window [{w0}, {w0 + a.shape[0]}) of {k} does not cover [{need0}, {need1})")
            arrays[k] = a
        out = {}
        if i1 == i0:
            return {key: np.zeros(0) for key in self.keys}
        shifts, factors = self.shifts(i0, i1) if self.words else (None, None)
        row = {w: r for r, w in enumerate(self.words)}
        for key in self.keys:
            acc = np.zeros(i1 - i0)
            for word, terms in self.groups[key].items():
                x = None
                for label, c in terms:
                    a = arrays[label]
                    x = c * a if x is None else x + c * a
                if not word:
                    acc += x[i0 - w0:i1 - w0]
                    continue
                r = row[word]
                v = shifted_window(x, w0, shifts[r], i0, self.order)
                acc += v * factors[r] if factors is not None else v
            if self.scale != 1.0:
                acc *= self.scale
            lo, hi = self.valid
            idx = np.arange(i0, i1)
            acc[(idx < lo) | (idx >= hi)] = np.nan
            out[key] = acc
        return out

    def run(self, read, chunk=1 << 18, start=None, stop=None, progress=None):
        """Stream: ``read(w0, w1)`` -> {name: beatnote[w0:w1]}; returns {key: output[start:stop]}."""
        start = 0 if start is None else int(start)
        stop = self.n if stop is None else int(stop)
        chunk = int(chunk)
        if chunk < 1:
            raise InputError(f"chunk must be a positive number of samples, got {chunk}")
        parts = {key: [] for key in self.keys}
        for i0 in range(start, stop, chunk):
            i1 = min(i0 + chunk, stop)
            w0, w1 = self.window(i0, i1)
            values = self.chunk(read(w0, w1), w0, i0, i1)
            for key in self.keys:
                parts[key].append(values[key])
            if progress is not None:
                progress.update(i1 - i0)
        return {key: (np.concatenate(v) if v else np.zeros(0)) for key, v in parts.items()}


@dataclass
class IntervarSeries:
    """Evaluated variables: ``values`` {key: array of n samples, NaN outside ``valid``}; ``valid`` (lo, hi);
    ``t0`` [s] and ``fs`` [Hz] of sample 0; ``unit`` ("fractional frequency" or "Hz")."""

    values: dict
    valid: tuple
    t0: float
    fs: float
    unit: str
    attrs: dict = field(default_factory=dict)

    def trimmed(self):
        """``({key: values[lo:hi]}, t0 + lo / fs)``: the valid part, ready for the processor
        (:func:`.process.apply_combination` with that t0)."""
        lo, hi = self.valid
        return {k: v[lo:hi] for k, v in self.values.items()}, self.t0 + lo / self.fs


def evaluate_sums(sums, data, t0, fs, provider, order=DEFAULT_ORDER, doppler=True, scale=1.0, chunk=None,
                  unit="input units"):
    """Evaluate ``sums`` ({key: MeasurementSum}) on in-memory beatnotes ``data`` (:func:`measurement_arrays`)."""
    arrays = measurement_arrays(data)
    n = next(iter(arrays.values())).shape[0]
    stage = IntervarStage(sums, t0, fs, provider, n, order=order, doppler=doppler, scale=scale)

    def read(w0, w1):
        return {k: arrays[k][w0:w1] for k in stage.inputs if k in arrays}

    values = stage.run(read, chunk=chunk or n)
    return IntervarSeries(values, stage.valid, float(t0), float(fs), unit,
                          {"doppler": bool(doppler), "order": stage.order, "max_delay": stage.max_delay})


def _by_link(kind):
    sums = eta_by_link() if kind == "eta" else xi_by_link()
    return {link: sums[link] for link in LINKS}


def eta_series(data, t0, fs, provider, order=DEFAULT_ORDER, doppler=True, central_freq=None, chunk=None):
    """The six eta variables by project link (the processor's y_l), from the beatnotes of all six MOSAs.

    data : sci, ref, tmi carrier beatnotes by kind and MOSA (:func:`measurement_arrays`) [Hz, LISA
        Instrument's ``*_carrier_fluctuations``]; t0 [s], fs [Hz]: the samples' time axis, the provider's
        time frame; provider : light-time provider (L, Ldot) on that axis; doppler : frequency data (True for
        LISA Instrument), Doppler-aware delays; central_freq [Hz] : divide by it (fractional frequency out);
        None keeps Hz. Returns an :class:`IntervarSeries` keyed by link "1" .. "3'".
    """
    scale = 1.0 if central_freq is None else 1.0 / float(central_freq)
    unit = "Hz" if central_freq is None else "fractional frequency"
    return evaluate_sums(_by_link("eta"), data, t0, fs, provider, order, doppler, scale, chunk, unit)


def xi_series(data, t0, fs, provider, order=DEFAULT_ORDER, doppler=True, central_freq=None, chunk=None):
    """The six xi variables by project link (MOSA motion removed, two lasers per satellite kept); as
    :func:`eta_series`."""
    scale = 1.0 if central_freq is None else 1.0 / float(central_freq)
    unit = "Hz" if central_freq is None else "fractional frequency"
    return evaluate_sums(_by_link("xi"), data, t0, fs, provider, order, doppler, scale, chunk, unit)


def eta_stage(t0, fs, provider, n, order=DEFAULT_ORDER, doppler=True, central_freq=None):
    """The chunked :class:`IntervarStage` of the six eta variables by link (for streaming readers)."""
    scale = 1.0 if central_freq is None else 1.0 / float(central_freq)
    return IntervarStage(_by_link("eta"), t0, fs, provider, n, order=order, doppler=doppler, scale=scale)


__all__ = ["IntervarStage", "IntervarSeries", "MeasurementSum", "measurement_arrays", "evaluate_sums", "eta_series",
           "xi_series", "eta_stage"]
