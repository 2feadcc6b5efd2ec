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
polynomials, 3x faster than FITPACK's ``splev``; they agree to 1e-15 relative).
"""

import numpy as np
from scipy.interpolate import InterpolatedUnivariateSpline, PPoly

from orbits.base.errors import InputError

#: LISA Instrument's spline order for the orbit (``interp_order=5``).
SPLINE_ORDER = 5


class OrbitSplines:
    """``ppr(mosa, t)`` [s], ``d_ppr(mosa, t)``, ``tps_wrt_tcb(sat, t)`` [s] from sampled arrays.

    t : the file's time samples [s]; ppr0 : {mosa: ppr at t[0]}; d_ppr : {mosa: samples};
    tps_wrt_tcb : {sat: samples} or None (zero).
    """

    def __init__(self, t, ppr0, d_ppr, tps_wrt_tcb=None, dataset="tcb/ltt"):
        t = np.asarray(t, dtype=float)
        self.t0 = float(t[0])
        self.span = (float(t[0]), float(t[-1]))
        self.dataset = dataset
        self._d = {}
        self._p = {}
        for m, values in d_ppr.items():
            spl = InterpolatedUnivariateSpline(t, np.asarray(values, dtype=float), k=SPLINE_ORDER, ext="raise")
            anti = spl.antiderivative()
            self._d[m] = PPoly.from_spline(spl._eval_args)
            self._p[m] = (PPoly.from_spline(anti._eval_args), float(ppr0[m]) - float(anti(t[0])))
        self._tau = {}
        for s, values in (tps_wrt_tcb or {}).items():
            spl = InterpolatedUnivariateSpline(t, np.asarray(values, dtype=float), k=SPLINE_ORDER, ext="raise")
            self._tau[s] = PPoly.from_spline(spl._eval_args)

    def _check(self, t):
        t = np.asarray(t, dtype=float)
        if t.size and (t.min() < self.span[0] or t.max() > self.span[1]):
            raise InputError(f"times {t.min():.6g} .. {t.max():.6g} s leave the orbit file's span "
                             f"{self.span[0]:.6g} .. {self.span[1]:.6g} s; choose a shorter duration or a later start")
        return t

    def ppr(self, mosa, t):
        anti, off = self._p[mosa]
        return anti(self._check(t)) + off

    def d_ppr(self, mosa, t):
        return self._d[mosa](self._check(t))

    def tps_wrt_tcb(self, sat, t):
        t = self._check(t)
        return self._tau[sat](t) if sat in self._tau else np.zeros(t.shape)

    def ppr_range(self):
        """(smallest, largest) pseudo-range over the span [s] (for the chunks' halos and the metadata)."""
        t = np.linspace(self.span[0], self.span[1], 2001)
        values = [self.ppr(m, t) for m in self._p]
        return min(float(np.min(v)) for v in values), max(float(np.max(v)) for v in values)

    def max_ppr(self):
        """The largest pseudo-range over the span [s]."""
        return self.ppr_range()[1]
