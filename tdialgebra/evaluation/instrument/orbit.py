"""The instrument's view of the orbit: proper pseudo-ranges, their rates and the satellites' proper times.

From a lisaorbits-format file's arrays (read by :mod:`tdialgebra.io.instrumentfile`), in the dataset the run
chose: ``tcb/ltt`` (light travel times and their derivatives against TCB; the satellites' proper times are then
taken equal to TCB, LISA Instrument's convention) or ``tps/ppr`` (proper pseudo-ranges against each satellite's
proper time TPS, with the file's Shapiro and relativistic terms, and ``tcb/delta_tau`` = TPS - TCB).

Interpolation, as LISA Instrument 2.3 does it (``orbiting/orbit_source_interp.py``), so both simulators see
the same delays: a quintic interpolating spline of the sampled rate d_ppr, and the pseudo-range as its
antiderivative fixed to the file's first value,

    ppr(t) = ppr(t_0) + int_{t_0}^{t} spline5[d_ppr](t') dt',

which keeps ppr and d_ppr exactly consistent (the Doppler factor 1 - d_ppr is the derivative of the delay).
The splines are evaluated in their piecewise-polynomial form (``scipy.interpolate.PPoly.from_spline``: the same
polynomials, 3x faster than FITPACK's ``splev``; they agree to 1e-15 relative), segment by segment
(:class:`OrbitSplines`: the memory does not grow with the orbit file).
"""

import threading
from collections import OrderedDict

import numpy as np
from scipy.interpolate import InterpolatedUnivariateSpline, PPoly

from orbits.base.errors import InputError

#: LISA Instrument's spline order for the orbit (``interp_order=5``).
SPLINE_ORDER = 5
#: knots per segment, and the extra knots each side a segment's spline is fitted on (module docstring)
SEGMENT, OVERLAP = 8192, 96
#: segments kept fitted (a chunk's window needs one or two)
CACHED = 6


class OrbitSplines:
    """``ppr(mosa, t)`` [s], ``d_ppr(mosa, t)``, ``tps_wrt_tcb(sat, t)`` [s] from sampled arrays.

    t : the file's time samples [s]; ppr0 : {mosa: ppr at t[0]}; d_ppr : {mosa: samples};
    tps_wrt_tcb : {sat: samples} or None (zero).

    Bounded memory: the interpolating spline of a whole file (a year at 10 s: 3.2e6 knots, 2 GB of polynomial
    coefficients for the six links) is never built. The knots are cut into segments of :data:`SEGMENT`; a
    segment's polynomials come from the spline interpolating its knots and :data:`OVERLAP` more on each side,
    fitted when a time in it is asked for (the last :data:`CACHED` kept). An interpolating quintic spline's
    dependence on a distant value decays by the factors 0.4306 and 0.0431 per knot (the roots inside the unit
    circle of z^4 + 26 z^3 + 66 z^2 + 26 z + 1, from the quintic B-spline's values (1, 26, 66, 26, 1) / 120 at
    the knots: Schoenberg 1973, *Cardinal Spline Interpolation*), so 96 knots away it is 7e-36 of
    the value: the segment's polynomials are the
    whole-file spline's to rounding (``tests/test_instrument_orbit.py``: 1e-15 relative). The pseudo-range's
    antiderivative is anchored at each segment's first knot by the integrals of the segments before it,
    summed in one pass at construction, which also finds the pseudo-ranges' extremes at the knots.
    """

    def __init__(self, t, ppr0, d_ppr, tps_wrt_tcb=None, dataset="tcb/ltt"):
        t = np.asarray(t, dtype=float)
        self.t0 = float(t[0])
        self.span = (float(t[0]), float(t[-1]))
        self.dataset = dataset
        self._t = t
        self._rates = {m: np.asarray(v, dtype=float) for m, v in d_ppr.items()}
        self._taus = {s: np.asarray(v, dtype=float) for s, v in (tps_wrt_tcb or {}).items()}
        self._starts = np.arange(0, max(t.size - 1, 1), SEGMENT)  # a segment's first knot
        self._lock = threading.Lock()
        self._cache = OrderedDict()
        # one pass over the segments (splines fitted and dropped): ppr at each segment's first knot (ppr0 plus
        # the integrals of the segments before) and its extremes at the knots (for the halos and the metadata)
        self._base = {m: np.empty(self._starts.size) for m in self._rates}
        lo_hi = [np.inf, -np.inf]
        for j in range(self._starts.size):
            a, b, lo, hi = self._bounds(j)
            for m, v in self._rates.items():
                anti = InterpolatedUnivariateSpline(t[lo:hi], v[lo:hi], k=SPLINE_ORDER).antiderivative()
                base = float(ppr0[m]) if j == 0 else self._base[m][j]
                knots = anti(t[a:b + 1]) - anti(t[a]) + base
                lo_hi = [min(lo_hi[0], float(knots.min())), max(lo_hi[1], float(knots.max()))]
                self._base[m][j] = base
                if j + 1 < self._starts.size:
                    self._base[m][j + 1] = base + float(anti(t[b]) - anti(t[a]))
        self._range = tuple(lo_hi) if self._rates else (0.0, 0.0)

    def _bounds(self, j):
        """Segment j's knots [a, b] and the knots [lo, hi) its spline is fitted on."""
        n = self._t.size
        a = int(self._starts[j])
        b = min(a + SEGMENT, n - 1)
        return a, b, max(0, a - OVERLAP), min(n, b + 1 + OVERLAP)

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_lock"], state["_cache"] = None, OrderedDict()
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._lock = threading.Lock()

    def _fit(self, j):
        """Segment j's polynomials: {mosa: (d_ppr, antiderivative), sat: tau}."""
        _, _, lo, hi = self._bounds(j)
        t = self._t[lo:hi]
        out = {}
        for m, v in self._rates.items():
            spl = InterpolatedUnivariateSpline(t, v[lo:hi], k=SPLINE_ORDER)
            out[m] = (PPoly.from_spline(spl._eval_args), PPoly.from_spline(spl.antiderivative()._eval_args))
        for s, v in self._taus.items():
            out[s] = PPoly.from_spline(InterpolatedUnivariateSpline(t, v[lo:hi], k=SPLINE_ORDER)._eval_args)
        return out

    def _segment(self, j):
        with self._lock:
            seg = self._cache.get(j)
            if seg is not None:
                self._cache.move_to_end(j)
                return seg
        seg = self._fit(j)  # outside the lock: two threads may fit the same segment, to the same values
        with self._lock:
            self._cache[j] = seg
            while len(self._cache) > CACHED:
                self._cache.popitem(last=False)
        return seg

    def _check(self, t):
        t = np.asarray(t, dtype=float)
        if t.size and (t.min() < self.span[0] or t.max() > self.span[1]):
            raise InputError(f"times {t.min():.6g} .. {t.max():.6g} s leave the orbit file's span "
                             f"{self.span[0]:.6g} .. {self.span[1]:.6g} s; choose a shorter duration or a later start")
        return t

    def _evaluate(self, t, one):
        """``one(j, segment, times)`` over the segments the times fall in, assembled in their order."""
        t = self._check(t)
        flat = t.reshape(-1)
        j = np.clip(np.searchsorted(self._t[self._starts], flat, side="right") - 1, 0, self._starts.size - 1)
        out = np.empty(flat.shape)
        for k in np.unique(j):
            sel = j == k
            out[sel] = one(int(k), self._segment(int(k)), flat[sel])
        return out.reshape(t.shape)

    def ppr(self, mosa, t):
        def one(j, seg, x):
            anti = seg[mosa][1]
            return anti(x) - anti(self._t[self._starts[j]]) + self._base[mosa][j]

        return self._evaluate(t, one)

    def d_ppr(self, mosa, t):
        return self._evaluate(t, lambda j, seg, x: seg[mosa][0](x))

    def tps_wrt_tcb(self, sat, t):
        if sat not in self._taus:
            return np.zeros(self._check(t).shape)
        return self._evaluate(t, lambda j, seg, x: seg[sat](x))

    def ppr_range(self):
        """(smallest, largest) pseudo-range over the span [s], at the file's knots (for the chunks' halos and the
        metadata; between knots the interpolant moves by ~(dt / T_orbit)^2 of the breathing, 1e-8 of it)."""
        return self._range

    def max_ppr(self):
        """The largest pseudo-range over the span [s]."""
        return self.ppr_range()[1]
