"""Apply a TDI combination to sampled one-way measurements: the compiled loop's plan on data.

A combination on data is (DESIGN "y notation", "Time domain")

    out(t) = sum_k s_k F_k(t) y_(link_k)(t + offset_k(t)),

one term per loop step k: its link, its sign s_k and its reception event, whose offset from the anchor
time comes from :meth:`tdialgebra.evaluation.compile.CompiledLoop.evaluate` (``return_events=True,
offsets=True``; delays and advancements exact from the light-time provider). No second delay algebra:
the processor only reads the plan's event offsets and evaluates each y there by centred Lagrange
interpolation (:mod:`.lagrange`).

Doppler factor F_k. With ``doppler=False`` (the paper's model, y = C_send(t - L) - C_recv(t)) F_k = 1.
With ``doppler=True`` (the physical model, y = (1 - Ldot) C_send(t - L) - C_recv(t), the fractional
frequency of a phase received through a moving link) the delay operator is Doppler-aware: a phase
combination sum_k s_k phi_k(tau_k(t)) becomes, differentiated in t, sum_k s_k y_k(tau_k(t)) tau_k'(t), so

    F_k = d tau_k / dt  (tau_k = t + offset_k, the reception event of step k),

obtained by the chain rule along the plan from the anchor (tau' = 1): a delay event ``dst = src -
L(src)`` has ``tau_dst' = tau_src' (1 - Ldot(src))``, an advancement ``dst = src + L(dst)`` has
``tau_dst' = tau_src' / (1 - Ldot(dst))``. So each delayed term carries the product of the (1 - Ldot)
factors of the delays between the anchor and its event (and 1/(1 - Ldot) for each advancement), the
derivative PyTDI computes for its frequency-unit combinations. The laser noise then telescopes
exactly, as in the paper's model: sum_k s_k F_k y_k = C(tau_0) tau_0' - C(tau_n) tau_n'.

Event offsets (speed, issue 12 item 7). The offsets vary on the orbit's time scale (hours to days), so
the plan is evaluated exactly only on a node grid: every M-th global sample, M the largest power of two
with M / fs <= :data:`NODE_SPACING` (4 s; M = 16 at 4 Hz), in fixed blocks of :data:`NODE_BLOCK` nodes
(the plan's advancement iteration stops on a block-wide criterion, so only a fixed grid makes its last
bit independent of the chunking). Between nodes the offsets (and with ``doppler`` the factors F_k) are
interpolated by Lagrange's formula on :data:`NODE_POINTS` = 6 nodes (quintic; centred, one-sided at the
data's ends; the weights depend on the global index alone). Error bound (Lagrange remainder, e.g.
Abramowitz & Stegun 25.2.3; h = M / fs [s]):

    |offset(t) - P(t)| <= max_u |prod_{q=0..5} (u - q)| / 6! * h^6 * max |d^6 offset / dt^6|,

with max_u |prod| / 6! = 4.9e-3 on the centred stencil (u in [2, 3]) and 2.35e-2 on the one-sided ones
(u in [0, 5]). An offset is a signed sum of at most K light times (K = 16 for the second-generation
loops), each ``L0 + dL(t)`` with dL band-limited below an angular frequency Omega, so by Bernstein's
inequality ``|d^6 offset / dt^6| <= K Omega^6 max |dL|``. TianQin: max |dL| ~ 3e-4 s (the breathing of a
1e5 km arm), Omega = 2 pi / 3.65 d = 2.0e-5 rad/s; even allowing harmonics up to 10 Omega,
``2.35e-2 * 4^6 * 16 * 3e-4 * (2e-4)^6 = 3e-23 s`` (3e-29 s at the fundamental): far below 1e-16 s, and
below the float64 rounding of the offsets themselves (ulp(4 s) = 8.9e-16 s; the per-sample plan
evaluation scatters by ~4e-16 s rms). The interpolant is evaluated as ``v_0 + sum_q w_q (v_q - v_0)``, so
constant offsets stay exact. For a piecewise-cubic provider (``ResampledArms``) the quintic reproduces
each cubic piece; only cells straddling a provider knot see the jump of the third derivative (about the
provider's step times the fourth derivative), again ~1e-18 s. Measured (tests/test_timedomain_process.py):
on TianQin-like arms the interpolated offsets of X16-1 differ from the per-sample plan by at most 2 ulp
(1.8e-15 s: the plan's own rounding), its Doppler factors by 1 ulp, its output by less than its
rounding floor; on arms varying 1e3 and 3e3 times faster than TianQin's (where the interpolation error
is measurable) the bound holds (measured 3.6e-12 s against 3.3e-11 s, 4.7e-9 s against 2.4e-8 s). The
last node is the data's last sample (a shorter last cell), so the stencils never extrapolate.

Chunks. :class:`Processor` computes output samples [i0, i1) from the input window
[i0 - halo, i1 + halo) (``halo`` = the combination's largest |offset| over the data span in samples,
plus the Lagrange half-width, plus a margin). The node grid is fixed to the global sample index and the
interpolation weights (of the offsets and of the fractional delay, :mod:`.lagrange`) depend only on the
sample's index and shift: every output sample is the same arithmetic on the same numbers whatever the
chunk size, so chunked output equals the in-memory output bit for bit.

PyTDI's second-generation Michelson X2 (``pytdi.michelson.X2_ETA``, ``from_string("131212131
-121313121")`` with its half-way shift) is the paper's X16-1 = ``->3'322'[22'3'3 <-2'233']33'2'2``
anchored at its event e8 (S1, the splice midpoint; ``compile_loop(..., anchor=8)``, all 16 events then
follow by delays), with the sign flipped. Term by term: PyTDI's term ``c D_{a1} D_{a2} ... eta_ij``
(operators applied left to right from t: ``x(t - d_a1(t) - d_a2(t - d_a1(t)) - ...)``) is our step whose
link has LISA index ij (DESIGN table: 2 = 31, 2' = 13, 3 = 12, 3' = 21; eta_ij received at S_i from S_j),
received at the event reached from e8 by the light times of links a1, a2, ... in that order, and
``s_k = -c``. For example ``-eta_12`` is our ``+y_3(e8)`` (step 7, ->3), ``+eta_13`` our ``-y_2'(e8)``
(step 8, <-2'), ``-D_12 eta_21`` our ``+y_3'(e7)`` with ``e7 = e8 - L3(e8)`` (step 6, ->3'). On the same
y and light times the two agree to 2e-13 of the output rms (tests/test_timedomain_process.py, 6d).

Output samples whose stencil leaves the data are NaN; ``valid`` is the index range where all are defined
(the total delay plus the interpolation half-width trimmed at each end).

Gaps (issue 26; DESIGN "Operations"). A NaN input sample is missing. The fractional-delay primitive flags
every term whose Lagrange stencil touches a missing sample (:func:`.lagrange.stencil_touches`; the
interpolation runs on the data with the missing samples set to 0, so nothing is computed from a NaN), so an
output sample is lost (NaN in memory) exactly when any term's interpolation window touches a gap, and no other
sample is: every other output sample is the ungapped run's, bit for bit. Term k of output i reads the nodes
``i + floor(s_k(i)) - (N - 1)/2 .. i + floor(s_k(i)) + (N + 1)/2`` (s_k the event offset in samples, N the
order), so a gap of G samples in every link loses ``G + (max_k floor s_k - min_k floor s_k) + N`` output
samples: the gap widened by the combination's span (:meth:`Processor.gap_widening`: for X16-1 eight light
times, 4.6 s on TianQin) plus the stencil, (N - 1)/2 + 1 samples beyond the shifts at one end and (N + 1)/2 - 1
at the other. Files carry the lost samples as 0 and an output mask (:func:`tdialgebra.io.hdf5.write_tdi`).

>>> import numpy as np
>>> from orbits.links import LINK_ENDS
>>> from tdialgebra.evaluation.compile import LinearArms
>>> rng = np.random.default_rng(1)
>>> c = {s: rng.standard_normal(400) for s in (1, 2, 3)}  # one laser per satellite, at 4 Hz
>>> y = {l: np.roll(c[LINK_ENDS[l][0]], 2) - c[LINK_ENDS[l][1]] for l in LINK_ENDS}  # L = 0.5 s = 2 samples
>>> out, valid = apply_combination("->213 <-2'1'3'", y, 0.0, 4.0, LinearArms(0.5))
>>> valid, bool(np.nanmax(np.abs(out)) < 1e-12)
((24, 380), True)
"""

import math

import numpy as np

from orbits.base.errors import InputError
from orbits.links import LINKS
from tdialgebra.evaluation.compile import CompiledLoop, compile_loop
from tdialgebra.evaluation.timedomain.lagrange import DEFAULT_ORDER, check_order, half_width, shifted_window

try:
    import numba as _numba

    _njit = _numba.njit(cache=True, nogil=True, fastmath=False)
except ImportError:  # pragma: no cover
    def _njit(f):
        return f

NODE_SPACING = 4.0  # [s] largest spacing of the node grid on which event offsets are evaluated exactly
NODE_POINTS = 6  # Lagrange points (quintic) interpolating the offsets between nodes
NODE_BLOCK = 2048  # nodes evaluated together (the plan's advancement iteration is block-wide: fixed blocks)
HALO_MARGIN = 4  # [samples] beyond the largest offset and the interpolation half-width
HALO_PROBE = 300.0  # [s] spacing of the anchor times at which the largest offset is probed for the halo


def node_step(fs, n):
    """Node spacing M [samples]: the largest power of two with M / fs <= NODE_SPACING (1 when the data
    have fewer than NODE_POINTS nodes at that spacing; M = 1 evaluates every sample exactly)."""
    m = 1
    while 2 * m / fs <= NODE_SPACING:
        m *= 2
    if (int(n) - 1) // m + 1 < NODE_POINTS:
        m = 1
    return m


def _node_denominators(p):
    """1 / prod_{r != q} (q - r) for q = 0 .. p-1."""
    return np.array([1.0 / math.prod(q - r for r in range(p) if r != q) for q in range(p)])


_NODE_DEN = _node_denominators(NODE_POINTS)


@_njit
def _lagrange_weights(u, den, w):
    """w[q] = prod_{j != q} (u - j) den[q]: the Lagrange basis on the nodes 0 .. p-1 at u."""
    p = den.size
    for q in range(p):
        v = den[q]
        for j in range(p):
            if j != q:
                v *= u - j
        w[q] = v


@_njit
def _node_interpolate(nodes, g0, i0, m, step, gmax, last, den):
    """values [rows, m] at global samples i0 .. i0 + m - 1 from nodes [rows, :] (global nodes g0, ...).

    Node g sits at sample min(g step, last) (the last node, gmax, at the data's last sample ``last``).
    Sample i lies in node cell g = i // step; its stencil is the NODE_POINTS nodes from
    clip(g - NODE_POINTS/2 + 1, 0, gmax - NODE_POINTS + 1) (centred inside the data, one-sided at the
    edges, never extrapolating) and its weights are the Lagrange basis at its position: from the table at
    u = (i - start step) / step (exact: step is a power of two) when the stencil is uniform, from the
    node positions otherwise; a sample on a node takes the node value. The interpolant is written as
    ``v_0 + sum_{q >= 1} w_q (v_q - v_0)`` (the weights sum to 1), so constant node values stay exact
    and the rounding is that of the small differences plus one addition. Everything depends on i alone.
    """
    p = den.size
    rows = nodes.shape[0]
    out = np.empty((rows, m))
    half = p // 2 - 1
    regular = gmax * step == last
    top = gmax - p + 1 if regular else gmax - p  # largest start of a uniform stencil
    table = np.empty((p, step))  # centred stencils: u = half + r / step, r = i - g step (transposed)
    w = np.empty(p)
    for r in range(step):
        _lagrange_weights((half * step + r) / step, den, w)
        for q in range(p):
            table[q, r] = w[q]
    i1 = i0 + m
    # whole centred cells [c0, c1): vectorised over r; the rest sample by sample (same arithmetic)
    c0 = max(-(-i0 // step), half)
    c1 = min(i1 // step, top + half + 1)
    if c1 < c0:
        c1 = c0
    acc = np.empty(step)
    for row in range(rows):
        src = nodes[row]
        dst = out[row]
        for g in range(c0, c1):
            b = g - half - g0
            ref = src[b]
            for r in range(step):
                acc[r] = 0.0
            for q in range(1, p):
                v = src[b + q] - ref
                for r in range(step):
                    acc[r] += table[q, r] * v
            k0 = g * step - i0
            dst[k0] = src[g - g0]
            for r in range(1, step):
                dst[k0 + r] = ref + acc[r]
    xs = np.empty(p)
    for k in list(range(0, min(c0 * step - i0, m))) + list(range(max(c1 * step - i0, 0), m)):
        i = i0 + k
        g = i // step
        r = i - g * step
        if r == 0 or i == last:
            gn = g if r == 0 else gmax
            for row in range(rows):
                out[row, k] = nodes[row, gn - g0]
            continue
        st = min(max(g - half, 0), gmax - p + 1)
        if st <= top:
            if st == g - half:
                for q in range(p):
                    w[q] = table[q, r]
            else:
                _lagrange_weights((i - st * step) / step, den, w)
        else:  # the stencil holds the last node at ``last``: weights from the node positions
            for q in range(p):
                xs[q] = float(min((st + q) * step, last))
            for q in range(p):
                v = 1.0
                for j in range(p):
                    if j != q:
                        v *= (i - xs[j]) / (xs[q] - xs[j])
                w[q] = v
        b = st - g0
        for row in range(rows):
            ref = nodes[row, b]
            a = 0.0
            for q in range(1, p):
                a += w[q] * (nodes[row, b + q] - ref)
            out[row, k] = ref + a
    return out


def _compiled(loop_or_compiled):
    if isinstance(loop_or_compiled, CompiledLoop):
        return loop_or_compiled
    return compile_loop(loop_or_compiled)


def node_range(node_block, g0, g1):
    """(shifts [rows, g1 - g0], factors or None) of global nodes [g0, g1), cut from the blocks of
    :data:`NODE_BLOCK` nodes that ``node_block(b)`` returns as (shifts, factors or None)."""
    parts_s, parts_f = [], []
    for b in range(g0 // NODE_BLOCK, (g1 - 1) // NODE_BLOCK + 1):
        s, f = node_block(b)
        a = max(g0 - b * NODE_BLOCK, 0)
        z = min(g1 - b * NODE_BLOCK, s.shape[1])
        parts_s.append(s[:, a:z])
        if f is not None:
            parts_f.append(f[:, a:z])
    s = np.ascontiguousarray(np.concatenate(parts_s, axis=1))
    return s, (np.ascontiguousarray(np.concatenate(parts_f, axis=1)) if parts_f else None)


def sampling(fs, t0):
    """``(fs, t0)`` as floats, fs [Hz] checked positive and finite (the sample times are t0 + i / fs)."""
    out = float(fs)
    if not (math.isfinite(out) and out > 0):
        raise InputError(f"fs must be a positive number of Hz, got {fs!r}")
    return out, float(t0)


class Processor:
    """A combination bound to a sampling (t0 [s], fs [Hz], n samples) and a light-time provider.

    ``chunk(window, w0, i0, i1)`` -> output samples [i0, i1) from ``window`` (link -> y[w0:w0 + len]);
    ``halo`` [samples] says how far beyond [i0, i1) the window must reach; ``valid`` is the valid span.
    The node-block cache has no lock: give each thread its own Processor (processes pickle it whole,
    provider included).
    """

    def __init__(self, loop_or_compiled, t0, fs, provider, n, order=DEFAULT_ORDER, doppler=False):
        self.compiled = _compiled(loop_or_compiled)
        self.order = check_order(order)
        self.fs, self.t0 = sampling(fs, t0)
        self.n = int(n)
        self.provider = provider
        self.doppler = bool(doppler)
        steps = self.compiled.steps
        self.terms = [(link, int(s), k + 1 if s > 0 else k) for k, (link, s) in enumerate(steps)]
        self.links = sorted({link for link, _, _ in self.terms}, key=LINKS.index)
        self._blocks = {}
        self._probe()
        self.node_step = node_step(self.fs, self.n)
        # nodes g = 0 .. gmax at samples min(g M, n - 1): the last node is the data's last sample
        self.gmax = -(-(self.n - 1) // self.node_step)

    # -- geometry ---------------------------------------------------------------------------------------
    def times(self, i0, i1):
        """Anchor times [s] of global samples i0..i1-1: t0 + i / fs (the same expression for every chunk)."""
        return self.t0 + np.arange(int(i0), int(i1), dtype=np.int64).astype(float) / self.fs

    def _probe(self):
        """Largest and smallest event offset [samples] over the data span (coarse probe + margin)."""
        if self.n < 1:
            raise InputError("no samples to process")
        span = self.n / self.fs
        m = max(int(math.ceil(span / HALO_PROBE)) + 1, 2)
        t = self.t0 + np.linspace(0.0, (self.n - 1) / self.fs, m)
        lo, hi = self.provider.span
        t = np.clip(t, lo + 60.0, hi - 60.0) if hi - lo > 120.0 else t
        _, off = self.compiled.evaluate(self.provider, t, return_events=True, offsets=True)
        recv = [r for _, _, r in self.terms]
        off = off[recv] * self.fs
        self.shift_min = float(np.min(off))
        self.shift_max = float(np.max(off))
        h = half_width(self.order)
        self.halo = int(math.ceil(max(abs(self.shift_min), abs(self.shift_max)))) + h + HALO_MARGIN
        # valid span: every term's stencil inside [0, n)
        lo_i = int(math.ceil(-self.shift_min)) + h + HALO_MARGIN
        hi_i = self.n - int(math.ceil(self.shift_max)) - h - HALO_MARGIN
        self.valid = (min(lo_i, self.n), max(min(lo_i, self.n), hi_i))

    def gap_widening(self):
        """How far a gap reaches into the output (module docstring, "Gaps"): ``span_s`` [s] the combination's
        span (largest minus smallest event offset of its terms over the data), ``span_light_times`` the same in
        units of the mean light time, ``stencil_samples`` (the order N: the stencil's extra reach) and
        ``widening_s`` [s]: a gap of G seconds in every link loses ``G + widening_s`` seconds of output. The span
        is that of the events the terms read: their reception events (7 light times for X16-1, whose 17 events
        span 8), or every event when ``reads_all_events`` (a combination of LISA Instrument beatnotes with eta
        composed in reads each step's emission event too: 8 light times for X16-1)."""
        mid = self.t0 + 0.5 * (self.n - 1) / self.fs
        lo, hi = self.provider.span
        mid = min(max(mid, lo), hi)
        smin, smax = self.shift_min, self.shift_max
        if getattr(self, "reads_all_events", False):  # a combination of beatnotes reads its emission events too
            t = self.t0 + np.linspace(0.0, (self.n - 1) / self.fs, 3)
            t = np.clip(t, lo + 60.0, hi - 60.0) if hi - lo > 120.0 else t
            _, off = self.compiled.evaluate(self.provider, t, return_events=True, offsets=True)
            smin, smax = float(np.min(off)) * self.fs, float(np.max(off)) * self.fs
        span_samples = float(smax - smin)
        mean_l = float(np.mean([np.asarray(self.provider.L(link, np.array([mid])), dtype=float)[0]
                                for link in LINKS]))
        span_s = span_samples / self.fs
        return {"span_s": span_s, "span_light_times": span_s / mean_l if mean_l > 0 else float("nan"),
                "stencil_samples": self.order, "widening_s": (math.floor(smax) - math.floor(smin) + self.order) / self.fs}

    # -- offsets: exact on a coarse node grid, interpolated to every sample --------------------------
    def _node_block(self, b):
        """(shifts [terms, nodes] in samples, factors or None) at the nodes of fixed node block b."""
        if b in self._blocks:
            return self._blocks[b]
        g = np.arange(b * NODE_BLOCK, min((b + 1) * NODE_BLOCK, self.gmax + 1), dtype=np.int64)
        t = self.t0 + np.minimum(g * self.node_step, self.n - 1).astype(float) / self.fs  # = times() there
        _, off = self.compiled.evaluate(self.provider, t, return_events=True, offsets=True)
        recv = [r for _, _, r in self.terms]
        shifts = np.ascontiguousarray(off[recv] * self.fs)
        factors = None
        if self.doppler:
            factors = np.ascontiguousarray(self._event_derivatives(t, off)[recv])
        if len(self._blocks) > 16:
            self._blocks.clear()
        self._blocks[b] = (shifts, factors)
        return shifts, factors

    def _event_derivatives(self, t, off):
        """d tau_e / dt for every event e by the chain rule along the plan (module docstring)."""
        d = [None] * off.shape[0]
        d[self.compiled.anchor] = np.ones_like(t)
        for op in self.compiled.ops:
            if op.kind == "delay":  # dst = src - L(src)
                d[op.dst] = d[op.src] * (1.0 - np.asarray(self.provider.Ldot(op.link, t + off[op.src]), dtype=float))
            else:  # dst = src + L(dst)
                d[op.dst] = d[op.src] / (1.0 - np.asarray(self.provider.Ldot(op.link, t + off[op.dst]), dtype=float))
        return np.array(d)

    def _nodes(self, g0, g1):
        """Node values for global nodes [g0, g1): (shifts [terms, g1 - g0], factors or None)."""
        return node_range(self._node_block, g0, g1)

    def _stencil_start(self, i):
        g = i // self.node_step
        return min(max(g - (NODE_POINTS // 2 - 1), 0), self.gmax - NODE_POINTS + 1)

    def shifts(self, i0, i1):
        """(shifts [terms, i1 - i0] in samples, Doppler factors or None) for global samples [i0, i1).

        Interpolated from the exact values on the node grid (module docstring, "Event offsets"); a sample
        on a node gets the node value itself. Chunk-independent bit for bit. A provider whose delays carry
        noise (``provider.per_sample`` true: measured pseudo-ranges, which hold ranging noise and the clocks'
        jitter) is evaluated at every sample instead (:meth:`exact_shifts`): the node interpolation would
        low-pass that noise, and the data need it (the laser noise cancels only with the delays the
        samples were taken with).
        """
        if getattr(self.provider, "per_sample", False):
            return self.exact_shifts(i0, i1)
        i0, i1 = int(i0), int(i1)
        m = self.node_step
        g0 = max(0, min(self._stencil_start(i0), i0 // m))
        g1 = min(self.gmax + 1, max(self._stencil_start(i1 - 1) + NODE_POINTS, (i1 - 1) // m + 1))
        s, f = self._nodes(g0, g1)
        out_s = _node_interpolate(s, g0, i0, i1 - i0, self.node_step, self.gmax, self.n - 1, _NODE_DEN)
        out_f = None if f is None else _node_interpolate(f, g0, i0, i1 - i0, self.node_step, self.gmax, self.n - 1,
                                                        _NODE_DEN)
        return out_s, out_f

    def exact_shifts(self, i0, i1):
        """(shifts, factors or None) evaluated by the plan at every sample of [i0, i1) (for tests: the
        interpolated :meth:`shifts` against the exact offsets)."""
        t = self.times(i0, i1)
        _, off = self.compiled.evaluate(self.provider, t, return_events=True, offsets=True)
        recv = [r for _, _, r in self.terms]
        return off[recv] * self.fs, (self._event_derivatives(t, off)[recv] if self.doppler else None)

    # -- the chunk entry point -------------------------------------------------------------------------
    def window(self, i0, i1):
        """Input window [w0, w1) (clipped to [0, n)) that output samples [i0, i1) need."""
        return max(0, int(i0) - self.halo), min(self.n, int(i1) + self.halo)

    def chunk(self, window, w0, i0, i1):
        """Output samples [i0, i1) [fractional frequency] from window[link] = y_link[w0:w0 + len].

        NaN where a stencil leaves the data or touches a missing (NaN) sample (module docstring, "Gaps").
        Raises InputError if the window does not reach the
        stencils of the samples inside the data (give at least :meth:`window`).
        """
        i0, i1 = int(i0), int(i1)
        if not 0 <= i0 <= i1 <= self.n:
            raise InputError(f"chunk [{i0}, {i1}) outside the data [0, {self.n})")
        out = np.zeros(i1 - i0)
        if i1 == i0:
            return out
        shifts, factors = self.shifts(i0, i1)
        need0, need1 = self.window(i0, i1)
        for link in self.links:
            if link not in window:
                raise InputError(f"the data lack link {link}; give all of {', '.join(self.links)}")
            wlen = np.asarray(window[link]).shape[0]
            if w0 > need0 or w0 + wlen < need1:
                raise InputError(f"window [{w0}, {w0 + wlen}) of link {link} does not cover [{need0}, {need1}) "
                                 f"needed by samples [{i0}, {i1})")
        for k, (link, sign, _) in enumerate(self.terms):
            v = shifted_window(window[link], w0, shifts[k], i0, self.order)
            if factors is not None:
                v = v * factors[k]
            if sign > 0:
                out += v
            else:
                out -= v
        # outside the valid span a NaN marks a stencil that left the data; mask the whole edge uniformly
        lo, hi = self.valid
        idx = np.arange(i0, i1)
        out[(idx < lo) | (idx >= hi)] = np.nan
        return out

    def run(self, read, write=None, chunk=1 << 18, start=None, stop=None, progress=None):
        """Stream over chunks: ``read(w0, w1)`` -> {link: y[w0:w1]}; ``write(i0, values)`` stores a chunk.

        Returns the concatenated output when ``write`` is None (in memory), else None. Memory is bounded
        by one chunk plus its halos.
        """
        start = 0 if start is None else int(start)
        stop = self.n if stop is None else int(stop)
        chunk = int(chunk)
        if chunk < 1:
            raise InputError(f"chunk must be a positive number of samples, got {chunk}")
        parts = []
        for i0 in range(start, stop, chunk):
            i1 = min(i0 + chunk, stop)
            w0, w1 = self.window(i0, i1)
            values = self.chunk(read(w0, w1), w0, i0, i1)
            if write is None:
                parts.append(values)
            else:
                write(i0, values)
            if progress is not None:
                progress.update(i1 - i0)
        if write is None:
            return np.concatenate(parts) if parts else np.zeros(0)
        return None


def apply_combination(loop_or_compiled, data, t0, fs, provider, order=DEFAULT_ORDER, doppler=False,
                      start=None, stop=None, chunk=None):
    """Apply a combination to in-memory data; returns ``(output, (lo, hi))``.

    ``data``: link name -> 1-D array y_link [fractional frequency] sampled at ``fs`` [Hz] from ``t0``
    [s, TDB from the orbit's epoch]; ``provider``: light-time provider (``L``, ``Ldot``, ``span``).
    ``output`` covers samples [start, stop) (default: all) and is NaN outside the valid range
    ``(lo, hi)`` (global sample indices) and where a term's stencil touches a missing (NaN) input sample
    (module docstring, "Gaps"). ``chunk`` [samples] processes in pieces (the result is the same).
    """
    arrays = {}
    n = None
    for link, v in data.items():
        a = np.asarray(v, dtype=float)
        if a.ndim != 1:
            raise InputError(f"data for link {link} must be 1-D, got shape {a.shape}")
        if n is None:
            n = a.shape[0]
        elif a.shape[0] != n:
            raise InputError(f"data for link {link} have {a.shape[0]} samples, others {n}")
        arrays[link] = a
    if not n:
        raise InputError("no data")
    proc = Processor(loop_or_compiled, t0, fs, provider, n, order=order, doppler=doppler)
    start = 0 if start is None else int(start)
    stop = n if stop is None else int(stop)
    if not 0 <= start <= stop <= n:
        raise InputError(f"start/stop must satisfy 0 <= start <= stop <= {n}, got {start}, {stop}")

    def read(w0, w1):
        return {link: arrays[link][w0:w1] for link in proc.links if link in arrays}

    out = proc.run(read, chunk=chunk or max(stop - start, 1), start=start, stop=stop)
    return out, proc.valid
