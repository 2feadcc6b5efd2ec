"""Fractional-delay primitive: centred Lagrange interpolation of odd order on a uniform grid (numba).

``timeshift(x, shift, order)`` returns ``x`` evaluated at the fractional sample positions ``i + shift[i]``.
For an odd order ``N`` the ``N + 1`` nodes around the target ``p = i + s`` are ``j = floor(p) + m`` with
``m = -(N - 1)/2 .. (N + 1)/2``, so ``p`` always lies in the central cell (the stencil of LISA Instrument
and PyTDI, default ``N = 31``). With ``e = p - floor(p)`` in [0, 1) the weights are the Lagrange basis

    w_m(e) = prod_{k != m} (e - k) / (m - k),

applied in product form (prefix and suffix products, no division; see ``_interpolate``; e = 0 returns the
node value exactly).

Error bound (the Lagrange remainder; e.g. Abramowitz & Stegun 25.2.3): for x with a continuous
derivative of order ``N + 1``,

    |x(p) - sum_m w_m x_j| <= |prod_m (e - m)| / (N + 1)! * max |x^(N+1)|  [per sample, in units of x].

For a band-limited x (all content below f_max) Bernstein's inequality gives ``max |x^(N+1)| <=
(2 pi f_max / fs)^(N+1) max |x|`` (derivatives per sample), hence :func:`error_bound`:

    |error| <= B(e) (2 pi f_max / fs)^(N+1) max |x|,  B(e) = |prod_m (e - m)| / (N + 1)!,

worst at e = 1/2. The bound is tight at low frequency and pessimistic near Nyquist (where the
interpolator still passes the signal with an error of order 1e-3..1e-2 at f = 0.4 fs for N = 31;
see :func:`frequency_response`).

Edges: samples whose stencil leaves the array are NaN (never extrapolated); :func:`valid_range` gives
the index range where every output is defined for a given shift range.

Gaps (issue 26): a NaN input sample is a *missing* sample, not a number. An output sample whose stencil
(the N + 1 nodes ``floor(p) - (N - 1)/2 .. floor(p) + (N + 1)/2``, whatever its fraction e) touches a missing
sample is NaN by rule (:func:`stencil_touches`), and no other is; the interpolation itself runs on the series
with its missing samples set to 0, so no value is ever computed from a NaN, and every output whose stencil
lies in valid data is, bit for bit, what the ungapped series gives (the same nodes, the same arithmetic).

Determinism: the integer part ``floor(s)`` and the fraction ``e = s - floor(s)`` are taken from the shift
alone (the subtraction is exact in float64), never from ``i + s``, so the weights of a sample depend only
on its shift: a chunk computed with a shifted origin gives the same bits as the whole array.

>>> import numpy as np
>>> x = np.arange(40.0) ** 3
>>> y = timeshift(x, 0.5, order=3)
>>> float(y[20]), 20.5 ** 3
(8615.125, 8615.125)
>>> bool(np.isnan(y[0]))
True
"""

import math

import numpy as np

from orbits.base.errors import InputError

try:
    import numba as _numba

    _njit = _numba.njit(cache=True, nogil=True, fastmath=False)
except ImportError:  # pragma: no cover
    def _njit(f):
        return f

DEFAULT_ORDER = 31
MIN_ORDER, MAX_ORDER = 1, 101


def check_order(order):
    """The interpolation order as an int; odd, 1..101 (InputError otherwise)."""
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) and not (
            isinstance(order, float) and order.is_integer()):
        raise InputError(f"interpolation order must be an odd integer 1..{MAX_ORDER}, got {order!r}")
    order = int(order)
    if order % 2 == 0 or not MIN_ORDER <= order <= MAX_ORDER:
        raise InputError(f"interpolation order must be an odd integer {MIN_ORDER}..{MAX_ORDER}, got {order}")
    return order


def half_width(order):
    """Samples the stencil reaches beyond the target cell: (N - 1)/2 below and (N + 1)/2 above."""
    return (check_order(order) + 1) // 2


def _inverse_denominators(order):
    """1 / prod_{k != m}(m - k) for m = lo..hi (lo = -(N-1)/2, hi = (N+1)/2)."""
    lo = -(order - 1) // 2
    n = order + 1
    out = np.empty(n)
    for a in range(n):  # a = m - lo; prod_{k != m} (m - k) = (-1)^(n-1-a) a! (n-1-a)!
        sign = -1.0 if (n - 1 - a) % 2 else 1.0
        out[a] = sign / (math.factorial(a) * math.factorial(n - 1 - a))
    return out, lo


_DEN_CACHE = {}


def _den(order):
    if order not in _DEN_CACHE:
        _DEN_CACHE[order] = _inverse_denominators(order)
    return _DEN_CACHE[order]


def timeshift(x, shift, order=DEFAULT_ORDER):
    """x [any unit] on a uniform grid evaluated at samples ``i + shift[i]`` (shift [samples], any sign).

    ``shift``: array of x's length or a scalar (constant shift). Returns a float64 array of x's length;
    NaN where the stencil leaves the array (see the module docstring for the error bound).
    """
    order = check_order(order)
    x = np.ascontiguousarray(x, dtype=float)
    if x.ndim != 1:
        raise InputError(f"timeshift needs a 1-D series, got shape {x.shape}")
    shift = np.asarray(shift, dtype=float)
    if shift.ndim == 0:
        shift = np.full(x.size, float(shift))
    shift = np.ascontiguousarray(shift.ravel())
    if shift.size != x.size:
        raise InputError(f"shift has {shift.size} samples, x has {x.size}; give one shift per sample or a scalar")
    inv_den, lo = _den(order)
    return _gapped_kernel(x, 0, shift, inv_den, lo, order)


def shifted_window(x, w0, shift, i0, order=DEFAULT_ORDER):
    """``x_global(i + shift)`` for global indices i = i0 .. i0 + len(shift) - 1 from a window of x.

    ``x`` holds the global samples ``w0 .. w0 + len(x) - 1``. The result equals, bit for bit,
    ``timeshift(x_global, shift_global)[i0:i0 + len(shift)]`` wherever the stencil is inside the window;
    samples whose stencil leaves the window are NaN (callers choose the window to cover the stencil).
    """
    order = check_order(order)
    x = np.ascontiguousarray(x, dtype=float)
    shift = np.ascontiguousarray(np.asarray(shift, dtype=float).ravel())
    inv_den, lo = _den(order)
    return _gapped_kernel(x, int(i0) - int(w0), shift, inv_den, lo, order)


def _gapped_kernel(x, base, shift, inv_den, lo, order):
    """The kernel with the gap rule (module docstring): NaN samples of x are missing."""
    bad = np.isnan(x)
    if not bad.any():
        return _window_kernel(x, base, shift, inv_den, lo, np.empty(shift.size))
    out = _window_kernel(np.where(bad, 0.0, x), base, shift, inv_den, lo, np.empty(shift.size))
    out[stencil_touches(bad, base, shift, order)] = np.nan
    return out


def stencil_touches(missing, base, shift, order=DEFAULT_ORDER):
    """Boolean (len(shift),): True where the stencil of output k (target ``base + k + shift[k]`` in the array,
    nodes ``floor(target) - (N - 1)/2 .. floor(target) + (N + 1)/2``) holds a sample flagged in ``missing``.

    A prefix sum counts the flagged samples of each stencil (vectorised; no loop per sample). Stencils that
    leave the array are not flagged here (the kernel already returns NaN for them)."""
    order = check_order(order)
    missing = np.asarray(missing, dtype=bool)
    npt = order + 1
    lo = -(order - 1) // 2
    shift = np.asarray(shift, dtype=float)
    if missing.size < npt:
        return np.zeros(shift.size, dtype=bool)
    count = np.concatenate([[0], np.cumsum(missing, dtype=np.int64)])
    finite = np.isfinite(shift)
    j = int(base) + np.arange(shift.size, dtype=np.int64) + np.floor(np.where(finite, shift, 0.0)).astype(np.int64) + lo
    inside = finite & (j >= 0) & (j + npt <= missing.size)
    jc = np.clip(j, 0, missing.size - npt)
    return inside & (count[jc + npt] > count[jc])


_BLOCK = 256  # samples interpolated together (independent iterations: pipelined / vectorised)


@_njit
def _prepare(x_size, base, s0, m, shift, lo, npt, e_arr, j_arr, state):
    """Fraction e, first node j and state (0 regular, 1 on a node, 2 outside) of samples s0..s0+m-1.

    Returns True when the block is contiguous (all regular, j_arr[k] = j_arr[0] + k), the common case:
    the integer part of a slowly varying shift is constant over a block.
    """
    contiguous = True
    for k in range(m):
        s = shift[s0 + k]
        st = 0
        e = 0.5
        j0 = 0
        if not np.isfinite(s):
            st = 2
        else:
            fl = np.floor(s)
            e = s - fl  # exact
            j0 = base + s0 + k + int(fl) + lo
            if j0 < 0 or j0 + npt > x_size:
                st = 2
                j0 = 0
                e = 0.5
            elif e == 0.0:
                st = 1
                e = 0.5
        e_arr[k] = e
        j_arr[k] = j0
        state[k] = st
        if st != 0 or j0 != j_arr[0] + k:
            contiguous = False
    return contiguous


@_njit
def _suffix(m, e_arr, lo, suf):
    """suf[a, k] = prod_{b > a} (e_k - (lo + b)), the suffix products of the Lagrange numerators."""
    npt = suf.shape[0]
    for k in range(m):
        suf[npt - 1, k] = 1.0
    for a in range(npt - 1, 0, -1):
        node = lo + a
        for k in range(m):
            suf[a - 1, k] = suf[a, k] * (e_arr[k] - node)


@_njit
def _sum_contiguous(x, j, m, e_arr, inv_den, lo, suf, pre, acc):
    """acc[k] = sum_a c_a pre_a(e_k) suf_a(e_k) x[j + k + a] (unit stride: vectorised)."""
    for k in range(m):
        pre[k] = 1.0
        acc[k] = 0.0
    for a in range(inv_den.size):
        c = inv_den[a]
        node = lo + a
        xa = x[j + a:j + a + m]
        sa = suf[a]
        for k in range(m):
            acc[k] += (c * pre[k] * sa[k]) * xa[k]
            pre[k] *= e_arr[k] - node


@_njit
def _sum_gather(x, j_arr, m, e_arr, inv_den, lo, suf, pre, acc):
    """The same sum with a first node j_arr[k] per sample (a block where the integer part changes)."""
    for k in range(m):
        pre[k] = 1.0
        acc[k] = 0.0
    for a in range(inv_den.size):
        c = inv_den[a]
        node = lo + a
        sa = suf[a]
        for k in range(m):
            acc[k] += (c * pre[k] * sa[k]) * x[j_arr[k] + a]
            pre[k] *= e_arr[k] - node


@_njit
def _interpolate(x, m, e_arr, j_arr, state, contiguous, inv_den, lo, suf, pre, acc, out):
    """out[k] = sum_a w_a(e_k) x[j_k + a], k < m: the Lagrange weights in product form without division,
    ``w_a(e) = c_a prod_{b<a}(e - b) prod_{b>a}(e - b)`` (prefix and suffix products, as PyTDI and LISA
    Instrument evaluate them), the nodes summed in ascending order. The arithmetic of a sample depends
    only on its e and its data; ``contiguous`` only changes the addressing (unit stride: vectorised)."""
    _suffix(m, e_arr, lo, suf)
    if contiguous:
        _sum_contiguous(x, j_arr[0], m, e_arr, inv_den, lo, suf, pre, acc)
    else:
        _sum_gather(x, j_arr, m, e_arr, inv_den, lo, suf, pre, acc)
    for k in range(m):
        st = state[k]
        if st == 0:
            out[k] = acc[k]
        elif st == 1:
            out[k] = x[j_arr[k] - lo]
        else:
            out[k] = np.nan


@_njit
def _window_kernel(x, base, shift, inv_den, lo, out):
    """out[i] = x at window index base + i + shift[i] (NaN where the stencil leaves x); e = 0 exactly
    returns the node value. The arithmetic of a sample depends only on its shift and its data, never on
    its position in a block (so any chunking gives the same bits)."""
    npt = inv_den.size
    e_arr = np.empty(_BLOCK)
    j_arr = np.empty(_BLOCK, dtype=np.int64)
    state = np.empty(_BLOCK, dtype=np.int8)
    suf = np.empty((npt, _BLOCK))
    pre = np.empty(_BLOCK)
    acc = np.empty(_BLOCK)
    val = np.empty(_BLOCK)
    for s0 in range(0, shift.size, _BLOCK):
        m = min(_BLOCK, shift.size - s0)
        contiguous = _prepare(x.size, base, s0, m, shift, lo, npt, e_arr, j_arr, state)
        _interpolate(x, m, e_arr, j_arr, state, contiguous, inv_den, lo, suf, pre, acc, val)
        for k in range(m):
            out[s0 + k] = val[k]
    return out


def valid_range(n, shift_min, shift_max, order=DEFAULT_ORDER):
    """Index range [lo, hi) of an n-sample output whose stencils stay inside the array for shifts in
    [shift_min, shift_max] [samples]."""
    h = half_width(order)
    lo = max(0, -int(math.floor(shift_min)) + h - 1)
    hi = min(n, n - int(math.floor(shift_max)) - h)
    return lo, max(lo, hi)


def error_bound(order, f_max, fs, e=0.5):
    """Analytic bound on |interpolation error| / max|x| for content below ``f_max`` [Hz] at ``fs`` [Hz].

    ``|prod_m (e - m)| / (N + 1)! * (2 pi f_max / fs)^(N + 1)`` (module docstring); e = 1/2 is the worst case.
    """
    order = check_order(order)
    lo = -(order - 1) // 2
    prod = 1.0
    for m in range(lo, lo + order + 1):
        prod *= abs(e - m)
    return prod / math.factorial(order + 1) * (2 * math.pi * f_max / fs) ** (order + 1)


def frequency_response(order, nu, e=0.5):
    """Complex response of the fractional-delay filter at normalised frequency ``nu = f / fs``, divided by
    the ideal ``exp(2 pi i nu e)``: 1 for a perfect interpolator (|H| - 1 is the amplitude error)."""
    order = check_order(order)
    inv_den, lo = _den(order)
    m = np.arange(lo, lo + order + 1)
    w = np.array([np.prod([(e - k) for k in m if k != mm]) for mm in m]) * inv_den
    nu = np.asarray(nu, dtype=float)
    h = (w[None, :] * np.exp(2j * np.pi * nu.ravel()[:, None] * m[None, :])).sum(axis=1)
    return (h * np.exp(-2j * np.pi * nu.ravel() * e)).reshape(nu.shape)
