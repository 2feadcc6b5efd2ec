"""Light travel times of the six laser links, L_l(t) for reception at t, and their rates dL_l/dt.

Light-time equation (docs/design.md; Zhou et al. 2021, Sec. III): for link l from sender S_s to receiver S_r,

    c L = |r_r(t) - r_s(t - L)| + c S_E + c S_sun,

positions from the interpolated orbit (:class:`orbits.chebyshev.ChebyshevOrbit`, geocentric, ICRF-aligned),
t the reception time [s TDB from t0]. The optional Shapiro delays use the standard one-way formula of a
point mass (Shapiro 1964; IERS Conventions 2010, Eq. 11.17, gamma = 1):

    S = (2 GM / c^3) ln[(a + b + rho) / (a + b - rho)],

a = |r_s - r_M| at emission, b = |r_r - r_M| at reception, rho = |r_r - r_s|, r_M the mass' position.

- Earth (``"earth"``, on by default): GM of EGM2008; about 7.7e-11 s on a TianQin arm. The orbit is
  geocentric, so the Earth is the mass whose potential the light crosses in this frame.
- Sun (``"sun"``, off by default): GM_sun of DE421 (its constant GMS, read by :mod:`orbits.ephemeris`;
  the constants of the ephemeris that gives the Sun's position), the Sun's geocentric position from
  DE421 (jplephem), at the emission time for a and at the reception time for b; about 1.1e-8 s, almost
  equal on L_l and L_l'. It is the barycentric-frame expression, offered for comparison with
  heliocentric codes; in the geocentric frame the Sun acts only through tidal terms, hence off by default.

Solution (:class:`LightTimeSolver`): Newton's method on F(L) = |r_r(t) - r_s(t - L)|/c + S - L from the
instantaneous distance, every iteration with the sender evaluated at ``t - L`` without forming that epoch
(see :meth:`ChebyshevOrbit.locate`). Stopping rule: stop when, for every time, two successive iterates
differ by at most one unit in the last place (``|L_k+1 - L_k| <= spacing(L_k)``, 1.1e-16 s for
L ~ 0.58 s); in practice after 2-3 iterations (the contraction factor is v/c ~ 1e-5).
The rate follows from the implicit-function theorem, dL/dt = -F_t / F_L, with

    F_t = n.(v_r - v_s)/c + dS/dt,  F_L = n.v_s/c + dS/dL - 1,  n = (r_r - r_s)/rho.

Precision. L ~ 0.58 s has a float64 spacing of 1.1e-16 s, and c L ~ 1.7e8 m one of 3e-8 m, so the
residual ``rho - c L`` is formed in double-double arithmetic (TwoSum, Dekker's TwoProduct): the two
positions' constant terms are subtracted exactly, the norm and the product c L carry their rounding
errors, and only the final update of L rounds. The sender's epoch enters as ``(t - t_mid) - L``.

Fast path (:class:`LightTimes`): each L_l(t) as its own piecewise Chebyshev series in the reception time,
on the orbit's segments (so the series' only break points are the orbit's), fitted by discrete least
squares at oversampled Chebyshev nodes of the exact solution; dL/dt has its own series fitted to the
analytic rate, d2L/dt2 is that series' derivative. It
is the light-time provider that ``tdialgebra`` consumes: ``L(link, t)``, ``Ldot(link, t)``, ``.span``.

>>> import numpy as np
>>> from orbits.chebyshev import ChebyshevOrbit
>>> from orbits.trajectory import Trajectory
>>> t = np.arange(0.0, 86_400.0 + 1, 3600.0)
>>> r = np.array([[[1e8] * t.size, [0.0] * t.size, [0.0] * t.size],
...               [[0.0] * t.size, [1e8] * t.size, [0.0] * t.size],
...               [[0.0] * t.size, [0.0] * t.size, [1e8] * t.size]])
>>> orbit = ChebyshevOrbit.fit(Trajectory(t, r, 0 * r))
>>> solver = LightTimeSolver(orbit, shapiro=())
>>> bool(abs(solver.L("3", np.array([1000.0]))[0] - 2**0.5 * 1e8 / C_LIGHT) < 3e-16)
True
"""

import math

import numba
import numpy as np
from numpy.polynomial import chebyshev as _cheb

from orbits.base.errors import InputError
from orbits.base.validate import check_constellation
from orbits.chebyshev import _clenshaw, check_span
from orbits.constants import C_LIGHT, DAY, GM_EARTH_EGM2008, T0_JD_TDB
from orbits.ephemeris import default_ephemeris
from orbits.links import LINK_ENDS
from orbits.links import LINKS as LINK_ORDER

#: link -> (sender, receiver) and the six link names in docs/design.md order: the tables of :mod:`orbits.links`.
LINKS = LINK_ENDS
LINK_NAMES = LINK_ORDER

#: [m^3/s^2] the Sun's GM of DE421 (Folkner et al. 2009; GMS of its constants, :mod:`orbits.ephemeris`).
GM_SUN = default_ephemeris().gm["sun"]
SHAPIRO_DEFAULT = ("earth",)
SHAPIRO_BODIES = ("earth", "sun")
MAX_ITERATIONS = 12
_SPAN_MESSAGE = "reception time(s) outside the light-time span {lo!r} .. {hi!r} s"


def _check_link(link):
    if link not in LINKS:
        raise InputError(f"unknown link {link!r}; links are {', '.join(LINK_NAMES)}")
    return LINKS[link]


def _check_shapiro(shapiro):
    if shapiro is None:
        return ()
    if isinstance(shapiro, str):
        shapiro = () if shapiro in ("", "none") else tuple(x.strip() for x in shapiro.split(","))
    if not isinstance(shapiro, (tuple, list)):
        raise InputError(f"shapiro = {shapiro!r:.60}; allowed: None, 'none' or bodies from {', '.join(SHAPIRO_BODIES)} "
                         "(text 'earth,sun' or a list)")
    shapiro = tuple(shapiro)
    for body in shapiro:
        if body not in SHAPIRO_BODIES:
            raise InputError(f"unknown Shapiro body {body!r}; choose from {', '.join(SHAPIRO_BODIES)} or none")
    return shapiro


def shapiro_delay(gm, a_vec, b_vec):
    """One-way Shapiro delay [s] of a point mass: (2 GM/c^3) ln[(a + b + rho)/(a + b - rho)].

    a_vec : (3, N) sender w.r.t. the mass [m]; b_vec : (3, N) receiver w.r.t. the mass [m].
    (Shapiro 1964, PRL 13, 789; IERS Conventions 2010, Eq. 11.17 with gamma = 1.)
    """
    a = np.linalg.norm(a_vec, axis=0)
    b = np.linalg.norm(b_vec, axis=0)
    rho = np.linalg.norm(b_vec - a_vec, axis=0)
    return 2 * gm / C_LIGHT**3 * np.log((a + b + rho) / (a + b - rho))


def _shapiro_terms(gm, a_vec, b_vec, d, rho, n, va_rel, vb_rel, vs):
    """Shapiro delay S and its partials dS/dt (at fixed L) and dS/dL [s, s/s, s/s].

    a_vec, b_vec : sender/receiver w.r.t. the mass; d = b_vec - a_vec, rho = |d|, n = d/rho;
    va_rel, vb_rel : sender/receiver velocities w.r.t. the mass; vs : sender velocity (rho's L-partial).
    With u = a + b: dS = k [2u drho - 2 rho du] / (u^2 - rho^2), k = 2GM/c^3.
    """
    k = 2 * gm / C_LIGHT**3
    a = np.linalg.norm(a_vec, axis=0)
    b = np.linalg.norm(b_vec, axis=0)
    u = a + b
    s = k * np.log((u + rho) / (u - rho))
    denom = (u - rho) * (u + rho)
    ahat_va = np.einsum("ij,ij->j", a_vec, va_rel) / a
    bhat_vb = np.einsum("ij,ij->j", b_vec, vb_rel) / b
    rho_t = np.einsum("ij,ij->j", n, vb_rel - va_rel)
    rho_l = np.einsum("ij,ij->j", n, vs)
    s_t = k * (2 * u * rho_t - 2 * rho * (ahat_va + bhat_vb)) / denom
    s_l = k * (2 * u * rho_l + 2 * rho * ahat_va) / denom  # da/dL = -ahat.va_rel, drho/dL = n.vs
    return s, s_t, s_l


def _two_sum(a, b):
    """s + e = a + b exactly (Knuth's TwoSum; Ogita, Rump & Oishi 2005, SIAM J. Sci. Comput. 26, 1955)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def _split(a):
    c = 134_217_729.0 * a  # 2^27 + 1 (Dekker 1971)
    hi = c - (c - a)
    return hi, a - hi


def _two_prod(a, b):
    """p + e = a * b exactly (Dekker's TwoProduct, Numer. Math. 18, 224, 1971)."""
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def _norm_dd(d, d_lo):
    """Euclidean norm of the (3, N) double-double vector d + d_lo, as a double-double (hi, lo)."""
    p, e = _two_prod(d, d)
    s1, t1 = _two_sum(p[0], p[1])
    s_hi, t2 = _two_sum(s1, p[2])
    s_lo = t1 + t2 + e.sum(axis=0) + 2.0 * np.einsum("ij,ij->j", d, d_lo)
    r = np.sqrt(s_hi)
    q, qe = _two_prod(r, r)
    return r, (((s_hi - q) - qe) + s_lo) / (2.0 * r)


class GeocentricSun:
    """Geocentric position [m] and velocity [m/s] of the Sun from DE421 (jplephem), ICRF-aligned.

    Earth = EMB - Moon/(1 + EMRAT) (DE421 convention); times split into whole and fractional days.
    """

    def __init__(self):
        import de421
        from jplephem.ephem import Ephemeris

        self._eph = Ephemeris(de421)
        self._emrat = float(self._eph.EMRAT)

    def __call__(self, t):
        """(position (3, N) [m], velocity (3, N) [m/s]) of the Sun w.r.t. the Earth at ``t`` [s, TDB from t0]."""
        t = np.asarray(t, dtype=float)
        whole = np.floor(t / DAY)
        tdb, tdb2 = T0_JD_TDB + whole, (t - whole * DAY) / DAY
        out = []
        for name in ("sun", "earthmoon", "moon"):
            p, v = self._eph.position_and_velocity(name, tdb, tdb2)
            out.append((np.asarray(p) * 1e3, np.asarray(v) * 1e3 / DAY))
        (ps, vs), (pb, vb), (pm, vm) = out
        f = 1.0 / (1.0 + self._emrat)
        return ps - (pb - f * pm), vs - (vb - f * vm)


class LightTimeSolver:
    """Exact light times: the light-time equation solved by Newton's method at every requested time.

    orbit : :class:`orbits.chebyshev.ChebyshevOrbit` with three satellites
    shapiro : iterable of bodies among ``("earth", "sun")`` (default ``("earth",)``), or "none"/()
    sun : callable t -> (position, velocity) of the Sun w.r.t. the Earth [m, m/s] (default DE421)
    """

    def __init__(self, orbit, shapiro=SHAPIRO_DEFAULT, sun=None):
        if orbit.n_sat != 3:
            raise InputError(f"the light-time provider needs 3 satellites, the orbit has {orbit.n_sat}")
        self.orbit = orbit
        self.shapiro = _check_shapiro(shapiro)
        self._sun = sun
        lo, hi = orbit.span
        # The earliest reception time whose emission (all links) is inside the orbit: the longest
        # instantaneous distance at the orbit's boundaries, plus 1 %, rounded up to a whole second.
        tb = orbit.boundaries
        mid = 0.5 * (tb[1:] + tb[:-1])
        samples = np.concatenate([tb, mid])
        check_constellation(orbit.position(samples), orbit.velocity(samples), "the orbit")
        r = orbit.position(tb)
        longest = max(np.linalg.norm(r[i] - r[j], axis=0).max() for i, j in ((0, 1), (1, 2), (2, 0)))
        self.span = (lo + float(np.ceil(1.01 * longest / C_LIGHT + 1e-3)), hi)
        self.last_iterations = 0

    def _sun_state(self, t):
        if self._sun is None:
            self._sun = GeocentricSun()
        return self._sun(t)

    def solve(self, link, t, check=True):
        """(L [s], dL/dt [s/s]) for reception times ``t`` (array) on ``link``; see the module docstring."""
        send, recv = _check_link(link)
        t = np.asarray(t, dtype=float)
        shape = t.shape
        t = t.ravel()
        if check:
            check_span(t, self.span, _SPAN_MESSAGE)
        orb = self.orbit
        jr, sr = orb.locate(t, check=False)
        rr_big, rr_small = _clenshaw(orb._series[0][recv - 1], jr, sr, orb._low[recv - 1], split=True)
        rr = rr_big + rr_small
        vr = _clenshaw(orb._series[1][recv - 1], jr, sr)
        rs0 = orb._evaluate(0, t, send, None, check=False)
        lt = np.linalg.norm(rr - rs0, axis=0) / C_LIGHT
        sun = self._sun_state(t) if "sun" in self.shapiro else None
        for it in range(1, MAX_ITERATIONS + 1):
            js, ss = orb.locate(t, lt, check=False)
            rs_big, rs_small = _clenshaw(orb._series[0][send - 1], js, ss, orb._low[send - 1], split=True)
            rs = rs_big + rs_small
            vs = _clenshaw(orb._series[1][send - 1], js, ss)
            # rho - c L in double-double arithmetic (module docstring, "Precision")
            big, err = _two_sum(rr_big, -rs_big)  # exact difference of the constant terms
            d_hi, d_lo = _two_sum(big, (err + rr_small) - rs_small)
            d = d_hi
            rho_hi, rho_lo = _norm_dd(d, d_lo)
            p_hi, p_lo = _two_prod(C_LIGHT, lt)
            rho = rho_hi
            n = d / rho
            f = ((rho_hi - p_hi) + (rho_lo - p_lo)) / C_LIGHT
            f_t = np.einsum("ij,ij->j", n, vr - vs) / C_LIGHT
            f_l = np.einsum("ij,ij->j", n, vs) / C_LIGHT - 1.0
            if "earth" in self.shapiro:
                s, s_t, s_l = _shapiro_terms(GM_EARTH_EGM2008, rs, rr, d, rho, n, vs, vr, vs)
                f, f_t, f_l = f + s, f_t + s_t, f_l + s_l
            if sun is not None:
                ps, vsun = sun
                ps_emit = ps - vsun * lt  # the Sun's geocentric position at emission, to first order
                s, s_t, s_l = _shapiro_terms(GM_SUN, rs - ps_emit, rr - ps, d, rho, n, vs - vsun, vr - vsun, vs)
                f, f_t, f_l = f + s, f_t + s_t, f_l + s_l
            new = lt - f / f_l
            done = np.all(np.abs(new - lt) <= np.spacing(lt))
            lt = new
            if done:
                break
        else:
            raise RuntimeError(f"light-time iteration on link {link} did not converge in {MAX_ITERATIONS} steps")
        self.last_iterations = it
        return lt.reshape(shape), (-f_t / f_l).reshape(shape)

    def L(self, link, t):
        """Light time [s] on ``link`` for reception times ``t`` [s, TDB from t0]."""
        return self.solve(link, t)[0]

    def Ldot(self, link, t):
        """dL/dt [s/s] on ``link`` at reception times ``t`` [s, TDB from t0]."""
        return self.solve(link, t)[1]


@numba.njit(cache=True)
def _piece(boundaries, t):
    j = np.searchsorted(boundaries, t, side="right") - 1
    return min(max(j, 0), boundaries.size - 2)


@numba.njit(cache=True)
def _series_kernel(t, boundaries, mid, half, coef, low, out):
    """Piecewise Chebyshev series at times t: out[i] = sum_k coef[j, k] T_k(s) + low[j].

    coef : (n_seg, K); the piece j of each time by binary search in ``boundaries``; Clenshaw's
    recurrence with the constant term added last (no fast-math: the evaluation order is kept).
    """
    n_coef = coef.shape[1]
    for i in range(t.size):
        j = _piece(boundaries, t[i])
        s = (t[i] - mid[j]) / half[j]
        two_s = 2.0 * s
        b1 = 0.0
        b2 = 0.0
        for k in range(n_coef - 1, 0, -1):
            b1, b2 = coef[j, k] + (two_s * b1 - b2), b1
        out[i] = coef[j, 0] + ((s * b1 - b2) + low[j])


@numba.njit(cache=True)
def _series_kernel2(t, boundaries, mid, half, coef, low, coef2, out, out2):
    """Two series on the same pieces (L and dL/dt) in one pass: the two recurrences interleave."""
    n_coef = coef.shape[1]
    for i in range(t.size):
        j = _piece(boundaries, t[i])
        s = (t[i] - mid[j]) / half[j]
        two_s = 2.0 * s
        b1 = 0.0
        b2 = 0.0
        d1 = 0.0
        d2 = 0.0
        for k in range(n_coef - 1, 0, -1):
            b1, b2 = coef[j, k] + (two_s * b1 - b2), b1
            d1, d2 = coef2[j, k] + (two_s * d1 - d2), d1
        out[i] = coef[j, 0] + ((s * b1 - b2) + low[j])
        out2[i] = coef2[j, 0] + (s * d1 - d2)


class LightTimes:
    """Fast light-time provider: each link's L_l(t) as a piecewise Chebyshev series (reception time).

    The light-time equation ``c L_l(t) = |r_recv(t) - r_send(t - L_l(t))| + Shapiro`` is solved by
    :class:`LightTimeSolver` at Chebyshev nodes and fitted per piece. The pieces are the orbit's segments
    clipped to :attr:`span`. ``L``, ``Ldot``, ``Lddot`` and ``state`` are vectorised over time: a compiled
    kernel (numba) finds each time's piece by binary search and runs Clenshaw's recurrence; no Python loop
    over samples.

    Parameters
    ----------
    orbit : orbits.chebyshev.ChebyshevOrbit
        The interpolated orbit.
    shapiro, sun
        As for :class:`LightTimeSolver` (default: the Earth's Shapiro delay).
    degree : int, optional
        Degree of each piece (default: the orbit's degree).
    oversample : int
        Chebyshev nodes per piece as a multiple of degree + 1 (discrete least squares averages the solver's
        last-bit noise).

    Examples
    --------
    The Sagnac split of TianQin's arms: the three arms' two directions differ by ~1e-5 s in sum (paper Sec. III A).

    >>> from orbits.chebyshev import ChebyshevOrbit
    >>> from orbits.forces import ForceModel
    >>> from orbits.integrate import integrate
    >>> lt = LightTimes(ChebyshevOrbit.fit(integrate("table1", span=86400.0, force_model=ForceModel(degree=0))))
    >>> t = np.array([43200.0])
    >>> sagnac = sum(lt.L(l, t) - lt.L(l + "'", t) for l in "123")
    >>> print(f"{abs(float(sagnac[0])):.1e} s")
    1.2e-05 s
    """

    def __init__(self, orbit, shapiro=SHAPIRO_DEFAULT, sun=None, degree=None, oversample=3, links=LINK_NAMES):
        self.solver = LightTimeSolver(orbit, shapiro, sun)
        self.orbit = orbit
        self.shapiro = self.solver.shapiro
        self.span = self.solver.span
        lo, hi = self.span
        b = orbit.boundaries
        inner = b[(b > lo) & (b < hi)]
        self.boundaries = np.concatenate([[lo], inner, [hi]])
        self.half = 0.5 * np.diff(self.boundaries)
        self.mid = self.boundaries[:-1] + self.half
        self.degree = int(orbit.degree if degree is None else degree)
        m = int(oversample * (self.degree + 1))
        x = np.cos(np.pi * (np.arange(m) + 0.5) / m)  # Chebyshev nodes of the first kind
        tk = _cheb.chebvander(x, self.degree)  # (m, K); discrete orthogonality: tk.T @ tk = m/2 diag(2,1,...)
        self._project = (2.0 / m) * tk.T
        self._project[0] *= 0.5
        self._nodes = x
        self._series = {}
        for link in links:
            self._fit(link)

    def _fit(self, link):
        _check_link(link)
        times = self.mid[:, None] + self.half[:, None] * self._nodes[None, :]  # (n_seg, m)
        lt, rate = self.solver.solve(link, times.ravel(), check=False)
        lt = lt.reshape(times.shape)
        ref = lt[:, :1]  # fit the offsets from one node value, then split the constant term exactly
        c = ((lt - ref) @ self._project.T).T.copy()  # (K, n_seg)
        hi = c[0] + ref[:, 0]
        low = (ref[:, 0] - hi) + c[0]
        c[0] = hi
        # the rate gets its own series, fitted to the analytic dL/dt (100 times more precise than the
        # derivative of the L series, whose last-bit noise the differentiation amplifies by ~degree^2/h)
        dc = (rate.reshape(times.shape) @ self._project.T).T.copy()
        ddc = _cheb.chebder(dc, axis=0) / self.half
        ddc = np.concatenate([ddc, np.zeros((1, ddc.shape[1]))])
        # kernel layout: (n_seg, K) contiguous per series (L, dL/dt, d2L/dt2), and the low parts of c_0
        self._series[link] = ([np.ascontiguousarray(a.T) for a in (c, dc, ddc)],
                              [low, np.zeros_like(low), np.zeros_like(low)])

    def series(self, link):
        """(coefficients (K, n_seg), low part of c_0 (n_seg,)) of ``link``'s series in s = (t - mid)/half."""
        if link not in self._series:
            self._fit(link)
        coef, low = self._series[link]
        return coef[0].T.copy(), low[0].copy()

    def _eval(self, link, t, orders):
        _check_link(link)
        if link not in self._series:
            self._fit(link)
        t = np.asarray(t, dtype=float)
        flat = np.ascontiguousarray(t.ravel())
        check_span(flat, self.span, _SPAN_MESSAGE)
        coef, low = self._series[link]
        if tuple(orders) == (0, 1):
            a, b = np.empty(flat.size), np.empty(flat.size)
            _series_kernel2(flat, self.boundaries, self.mid, self.half, coef[0], low[0], coef[1], a, b)
            return [a.reshape(t.shape), b.reshape(t.shape)]
        out = []
        for o in orders:
            res = np.empty(flat.size)
            _series_kernel(flat, self.boundaries, self.mid, self.half, coef[o], low[o], res)
            out.append(res.reshape(t.shape))
        return out

    def L(self, link, t):
        """Light time [s] on ``link`` (one of "1","2","3","1'","2'","3'") for reception times ``t`` [s]."""
        return self._eval(link, t, (0,))[0]

    def Ldot(self, link, t):
        """dL/dt [s/s] at reception times ``t`` [s, TDB from t0]: the series fitted to the analytic rate."""
        return self._eval(link, t, (1,))[0]

    def Lddot(self, link, t):
        """d2L/dt2 [1/s] at reception times ``t`` [s, TDB from t0]: the derivative of the rate's series."""
        return self._eval(link, t, (2,))[0]

    def state(self, link, t):
        """(L [s], dL/dt [s/s]) at reception times ``t`` [s, TDB from t0] in one pass over the segment lookup."""
        return tuple(self._eval(link, t, (0, 1)))


__all__ = [
    "LINKS",
    "LINK_NAMES",
    "GM_SUN",
    "SHAPIRO_DEFAULT",
    "LightTimeSolver",
    "LightTimes",
    "GeocentricSun",
    "shapiro_delay",
]


def light_time_table(orbit, cadence=600.0, shapiro="earth", exact=False):
    """The six links' light times and their rates on a grid of ``cadence`` [s] over an orbit's light-time span
    (``tqtdi orbit lighttimes``): the light-time equation solved per link (paper Eq. 10, with the Shapiro
    delays of ``shapiro``), by the Chebyshev fast path (:class:`LightTimes`) or, with ``exact``, at every
    time (:class:`LightTimeSolver`).

    Returns ``{"t": (n,) [s, multiples of cadence], "links": LINK_NAMES, "L": (6, n) [s], "Ldot": (6, n),
    "meta": {"shapiro", "method", "cadence_s", "orbit"}}``; InputError if the cadence is longer than the span or
    gives more than :data:`orbits.base.validate.MAX_SAMPLES` times.
    """
    from orbits.base import validate as v

    if not all(hasattr(orbit, name) for name in ("n_sat", "span", "meta")):
        raise InputError(f"orbit = {orbit!r:.60}; allowed: an interpolated orbit (ChebyshevOrbit.load or .fit)")
    cadence = v.check_number(cadence, "--cadence", *v.CADENCE_S)
    v.check_flag(bool(exact) if isinstance(exact, (bool, np.bool_)) else exact, "exact")
    provider = (LightTimeSolver if exact else LightTimes)(orbit, shapiro=shapiro)
    lo, hi = provider.span
    first = math.ceil(lo / cadence) * cadence
    n = int(math.floor((hi - first) / cadence)) + 1
    if n < 1 or hi - lo < cadence:
        raise InputError(f"--cadence {cadence:g} s is longer than the light-time span {lo:g} .. {hi:g} s")
    if n > v.MAX_SAMPLES:
        raise InputError(f"--cadence {cadence:g} s gives {n} times; allowed: at most {v.MAX_SAMPLES}")
    t = first + cadence * np.arange(n)
    pairs = [provider.solve(link, t) if exact else provider.state(link, t) for link in LINK_NAMES]
    meta = {"shapiro": list(provider.shapiro), "method": "exact" if exact else "chebyshev", "cadence_s": cadence,
            "orbit": orbit.meta}
    return {"t": t, "links": list(LINK_NAMES), "L": np.array([p[0] for p in pairs]),
            "Ldot": np.array([p[1] for p in pairs]), "meta": meta}
