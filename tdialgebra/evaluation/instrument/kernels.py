"""Compiled kernels of the instrument simulator (numba): many streams through one fractional delay, first-order
IIR cascades, the decimating FIR. Serial and GIL-free: the simulator runs chunks side by side on threads
(``workflows.instrument._pipeline``) or processes (an executor), so the kernels do not start threads of their own.

- :func:`shift_many`: several series sharing one time-varying shift (every stream of a satellite resampled to
  its clock time; every beam crossing the same link): the Lagrange weights of a sample are computed once
  (the project's kernel, :mod:`tdialgebra.evaluation.timedomain.lagrange`: its ``_prepare`` and ``_suffix``,
  the weights c_a prod_{b<a}(e - b) prod_{b>a}(e - b) in the same order) and applied to each stream, so each
  output equals ``lagrange.timeshift`` of that stream bit for bit.
- :func:`iir_cascade`: y = b0 x[n] + b1 x[n-1] - a1 y[n-1] through each section in turn, sample by sample, the
  state (x[n-1], y[n-1]) per section carried in and out (a chunk continues exactly where the last ended).
- :func:`fir_decimate`: the causal FIR's every ``step``-th output, y[first + k step] = sum_i h[i] x[first + k step
  - i], accumulated over i in ascending order for each k (vectorised over k): the same bits for any chunking.
"""

import numpy as np

from tdialgebra.evaluation.timedomain.lagrange import _BLOCK, _den, _prepare, _suffix, check_order

try:
    import numba as _numba

    _njit = _numba.njit(cache=True, nogil=True, fastmath=False)
except ImportError:  # pragma: no cover
    def _njit(f):
        return f


@_njit
def _shift_many_kernel(xs, base, shift, inv_den, lo, out):
    npt = inv_den.size
    ns = xs.shape[0]
    n = xs.shape[1]
    nblocks = (shift.size + _BLOCK - 1) // _BLOCK
    for ib in range(nblocks):  # blocks are independent: each computes its weights and all its streams
        s0 = ib * _BLOCK
        m = min(_BLOCK, shift.size - s0)
        e_arr = np.empty(_BLOCK)
        j_arr = np.empty(_BLOCK, dtype=np.int64)
        state = np.empty(_BLOCK, dtype=np.int8)
        suf = np.empty((npt, _BLOCK))
        pre = np.empty(_BLOCK)
        w = np.empty((npt, _BLOCK))
        acc = np.empty(_BLOCK)
        contiguous = _prepare(n, base, s0, m, shift, lo, npt, e_arr, j_arr, state)
        _suffix(m, e_arr, lo, suf)
        for k in range(m):
            pre[k] = 1.0
        for a in range(npt):
            c = inv_den[a]
            node = lo + a
            for k in range(m):
                w[a, k] = c * pre[k] * suf[a, k]
                pre[k] *= e_arr[k] - node
        for s in range(ns):
            x = xs[s]
            for k in range(m):
                acc[k] = 0.0
            if contiguous:  # unit-stride slices, so that LLVM vectorises the inner loop
                j = j_arr[0]
                for a in range(npt):
                    xa = x[j + a:j + a + m]
                    wa = w[a]
                    for k in range(m):
                        acc[k] += wa[k] * xa[k]
            else:
                for a in range(npt):
                    for k in range(m):
                        acc[k] += w[a, k] * x[j_arr[k] + a]
            for k in range(m):
                st = state[k]
                if st == 0:
                    out[s, s0 + k] = acc[k]
                elif st == 1:
                    out[s, s0 + k] = x[j_arr[k] - lo]
                else:
                    out[s, s0 + k] = np.nan
    return out


def shift_many(xs, shift, order=31):
    """Each row of ``xs`` (streams x samples) evaluated at samples ``i + shift[i]`` (shift [samples]); NaN where
    the stencil leaves the row. Row s of the result equals ``lagrange.timeshift(xs[s], shift, order)``."""
    order = check_order(order)
    xs = np.ascontiguousarray(xs, dtype=float)
    shift = np.ascontiguousarray(shift, dtype=float)
    inv_den, lo = _den(order)
    return _shift_many_kernel(xs, 0, shift, inv_den, lo, np.empty((xs.shape[0], shift.size)))


@_njit
def _iir_kernel(x, sec, state, y):
    ns = sec.shape[0]
    for n in range(x.size):
        v = x[n]
        for s in range(ns):
            out = sec[s, 0] * v + sec[s, 1] * state[s, 0] - sec[s, 2] * state[s, 1]
            state[s, 0] = v
            state[s, 1] = out
            v = out
        y[n] = v


def iir_cascade(x, sections, state):
    """x through first-order sections [(b0, b1, a1), ...] (y[n] = b0 x[n] + b1 x[n-1] - a1 y[n-1]), from
    ``state`` ((sections, 2): the previous input and output of each; zeros to start). Returns (y, new state)."""
    sections = np.ascontiguousarray(sections, dtype=float).reshape(-1, 3)
    st = np.array(state, dtype=float).reshape(-1, 2)
    y = np.empty(x.size)
    if sections.shape[0] == 0:
        return np.array(x, dtype=float), st
    _iir_kernel(np.ascontiguousarray(x, dtype=float), sections, st, y)
    return y, st


@_njit
def _fir_one(x, h, step, first, n_out, ph, out):
    for j in range(x.size):
        ph[j % step, j // step] = x[j]
    for k in range(n_out):
        out[k] = 0.0
    for i in range(h.size):
        c = h[i]
        q = (first - i) // step
        r = (first - i) - q * step
        rq = ph[r, q:q + n_out]  # a unit-stride slice: the inner loop vectorises
        for k in range(n_out):
            out[k] += c * rq[k]


@_njit
def _fir_many(xs, h, step, first, n_out, out):
    n_ph = (xs.shape[1] + step - 1) // step
    for s in range(xs.shape[0]):  # streams are independent
        ph = np.zeros((step, n_ph))
        _fir_one(xs[s], h, step, first, n_out, ph, out[s])


def fir_decimate(xs, h, step, first, n_out):
    """Outputs y[first + k step] (k = 0 .. n_out - 1; local indices along the last axis) of the causal FIR ``h``
    for each row of ``xs`` (the series split into its ``step`` phases first, so the inner loop has unit stride)."""
    xs = np.ascontiguousarray(np.atleast_2d(xs), dtype=float)
    if first - (h.size - 1) < 0 or first + (n_out - 1) * step >= xs.shape[1]:
        raise ValueError("fir_decimate: the window does not cover the filter's stencil")
    out = np.empty((xs.shape[0], n_out))
    _fir_many(xs, np.ascontiguousarray(h, dtype=float), int(step), int(first), int(n_out), out)
    return out
