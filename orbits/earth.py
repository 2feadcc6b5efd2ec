"""The Earth: EGM2008 geopotential (Cunningham recursion, compiled) and Earth orientation (IAU 2006/2000A).

Geopotential
    EGM2008 (Pavlis et al. 2012, JGR 117, B04406), fully normalised, tide-free coefficients to degree 30,
    shipped as ``orbits/data/egm2008_degree30.txt`` with its GM = 3.986004415e14 m^3/s^2 and reference
    radius R = 6378136.3 m. The potential and acceleration in the Earth-fixed frame use the V_nm, W_nm
    recursion of Cunningham (1970, Celest. Mech. 2, 207), in the form of Montenbruck & Gill,
    *Satellite Orbits* (2000), Sec. 3.2.4-3.2.5, Eqs. (3.28)-(3.33), with unnormalised coefficients
    (stable and within double range to degree 31 at r >= R). Degree 0 (the monopole) is a separate force
    term (:mod:`orbits.forces`); degree 1 is zero in a geocentric frame; the kernels here sum n >= 2.

Earth orientation
    Celestial (GCRS ~ ICRF-aligned) to terrestrial: ``R_c2t(t) = W R3(ERA) Q^T`` (IERS Conventions 2010,
    Ch. 5, CIO-based). ``Q^T`` is the celestial-to-intermediate matrix from the IAU 2006/2000A
    bias-precession-nutation matrix (``erfa.pnm06a`` -> ``erfa.c2ibpn``); ERA from ``erfa.era00``;
    W = R3(s') with the TIO locator s' (``erfa.sp00``), i.e. ``erfa.c2t06a`` with x_p = y_p = 0.

    Assumption for 2034-2039, where no Earth orientation data exist: polar motion zero (x_p = y_p = 0),
    UT1 - UTC = 0 and TAI - UTC = 37 s (no leap second after 2017), hence UT1 = TT - 69.184 s
    (:data:`orbits.constants.TT_MINUS_UT1_ASSUMED`); TT is taken equal to TDB for the rotation
    (|TDB - TT| < 2 ms, an ERA error < 1.5e-7 rad, far below the unknown UT1 of 2034).

    ``pnm06a`` costs ~60 us a call, too slow at every stage time of a 5-year run, and Q^T varies
    slowly (no diurnal term; shortest nutation periods of a few days with micro-arcsecond amplitudes).
    It is therefore computed on a grid of nodes at integer multiples of ``grid_step`` (1 day) from t0
    and interpolated with 6-point (degree-5) Lagrange polynomials. Measured interpolation error over
    2034-2039: 1.1e-10 rad with 1-day nodes (2e-12 rad with half-day nodes; tested against
    ``erfa.c2t06a``), i.e. an acceleration error < 1e-16 m/s^2 at 1e5 km, where the non-central field is
    ~3e-7 m/s^2. ERA is evaluated exactly at every time. Nodes depend only on t, so every caller sees
    identical matrices.
"""

import functools
import math
from importlib import resources

import erfa
import numba
import numpy as np

from orbits.base.errors import InputError
from orbits.constants import DAY, GM_EARTH_EGM2008, R_EARTH_EGM2008, T0_JD_TDB, TT_MINUS_UT1_ASSUMED

MAX_DEGREE = 30


@functools.lru_cache(maxsize=1)
def _egm2008_normalised():
    """(Cbar, Sbar) arrays (31, 31) from the shipped EGM2008 file, degree 0 included (C00 = 1)."""
    text = resources.files("orbits").joinpath("data/egm2008_degree30.txt").read_text()
    C = np.zeros((MAX_DEGREE + 1, MAX_DEGREE + 1))
    S = np.zeros_like(C)
    C[0, 0] = 1.0
    for line in text.splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        n, m, c, s = line.split()
        C[int(n), int(m)] = float(c)
        S[int(n), int(m)] = float(s)
    return C, S


def egm2008_coefficients(degree=8, order=None, normalised=False):
    """EGM2008 coefficients to ``degree`` x ``order`` as (C, S) arrays (degree+1, degree+1).

    Unnormalised by default (the recursion's form): C_nm = N_nm Cbar_nm with
    N_nm = sqrt((2 - delta_m0)(2n + 1)(n - m)! / (n + m)!) (Montenbruck & Gill 2000, Eq. 3.13).
    Terms with m > order are zero.
    """
    order = degree if order is None else order
    if not (isinstance(degree, (int, np.integer)) and 0 <= degree <= MAX_DEGREE):
        raise InputError(f"geopotential degree {degree!r}; allowed: integer 0..{MAX_DEGREE} (EGM2008 file)")
    if not (isinstance(order, (int, np.integer)) and 0 <= order <= degree):
        raise InputError(f"geopotential order {order!r}; allowed: integer 0..degree ({degree})")
    Cb, Sb = _egm2008_normalised()
    C = np.zeros((degree + 1, degree + 1))
    S = np.zeros_like(C)
    for n in range(degree + 1):
        for m in range(min(n, order) + 1):
            f = 1.0 if normalised else math.sqrt((2 - (m == 0)) * (2 * n + 1) * math.factorial(n - m) / math.factorial(n + m))
            C[n, m] = f * Cb[n, m]
            S[n, m] = f * Sb[n, m]
    return C, S


# 1 / k for the recursion's divisions by (n - m) (multiplication is several times cheaper)
_INV = np.array([0.0] + [1.0 / k for k in range(1, MAX_DEGREE + 3)])


@numba.njit(cache=True, inline="always")
def _vw_recursion(x, y, z, R, nmax, mmax, V, W):
    """Fill V[n, m], W[n, m] for n <= nmax, m <= min(n, mmax) (Montenbruck & Gill 2000, Eqs. 3.29-3.31)."""
    r2 = x * x + y * y + z * z
    inv_r2 = 1.0 / r2
    rho = R * R * inv_r2
    x0 = x * R * inv_r2
    y0 = y * R * inv_r2
    z0 = z * R * inv_r2
    V[0, 0] = R / math.sqrt(r2)
    W[0, 0] = 0.0
    for m in range(0, mmax + 1):
        if m > 0:
            V[m, m] = (2 * m - 1) * (x0 * V[m - 1, m - 1] - y0 * W[m - 1, m - 1])
            W[m, m] = (2 * m - 1) * (x0 * W[m - 1, m - 1] + y0 * V[m - 1, m - 1])
        if m + 1 <= nmax:
            V[m + 1, m] = (2 * m + 1) * z0 * V[m, m]
            W[m + 1, m] = (2 * m + 1) * z0 * W[m, m]
        for n in range(m + 2, nmax + 1):
            a = (2 * n - 1) * z0 * _INV[n - m]
            b = (n + m - 1) * rho * _INV[n - m]
            V[n, m] = a * V[n - 1, m] - b * V[n - 2, m]
            W[n, m] = a * W[n - 1, m] - b * W[n - 2, m]


@numba.njit(cache=True)
def geopotential_acceleration_bf(x, y, z, C, S, nmax, mmax, gm, R, V, W):
    """Non-central geopotential acceleration [m/s^2], Earth-fixed frame, degrees 2..nmax, orders <= mmax.

    Montenbruck & Gill (2000) Eq. (3.33). x, y, z [m] Earth-fixed; C, S unnormalised (>= nmax+1 square);
    V, W work arrays of shape >= (nmax + 2, nmax + 2). Returns (ax, ay, az).
    """
    _vw_recursion(x, y, z, R, nmax + 1, min(mmax + 1, nmax + 1), V, W)
    ax = 0.0
    ay = 0.0
    az = 0.0
    for n in range(2, nmax + 1):
        # m = 0
        c = C[n, 0]
        ax -= c * V[n + 1, 1]
        ay -= c * W[n + 1, 1]
        az -= (n + 1) * c * V[n + 1, 0]
        for m in range(1, min(n, mmax) + 1):
            c = C[n, m]
            s = S[n, m]
            f = (n - m + 2) * (n - m + 1)
            ax += 0.5 * ((-c * V[n + 1, m + 1] - s * W[n + 1, m + 1]) + f * (c * V[n + 1, m - 1] + s * W[n + 1, m - 1]))
            ay += 0.5 * ((-c * W[n + 1, m + 1] + s * V[n + 1, m + 1]) + f * (-c * W[n + 1, m - 1] + s * V[n + 1, m - 1]))
            az += (n - m + 1) * (-c * V[n + 1, m] - s * W[n + 1, m])
    k = gm / (R * R)
    return k * ax, k * ay, k * az


@numba.njit(cache=True)
def geopotential_acceleration_batch(x, y, z, C, S, nmax, mmax, gm, R, V, W, T, ax, ay, az):
    """:func:`geopotential_acceleration_bf` for ns points at once, the satellite index innermost so the
    compiler vectorises it (about 4x faster per point for ns >= 16; slower for a few points).

    x, y, z, ax, ay, az : (ns,) [m], [m/s^2]; V, W : work (>= nmax + 2, >= nmax + 2, ns); T : work (4, ns).
    Same recursion and sums as the scalar kernel (Montenbruck & Gill 2000, Eqs. 3.29-3.33), reordered;
    the two agree to rounding (tests/test_orbit_earth.py).
    """
    ns = x.size
    N = nmax + 1
    M = min(mmax + 1, N)
    for s in range(ns):
        r2 = x[s] * x[s] + y[s] * y[s] + z[s] * z[s]
        inv_r2 = 1.0 / r2
        T[0, s] = x[s] * R * inv_r2
        T[1, s] = y[s] * R * inv_r2
        T[2, s] = z[s] * R * inv_r2
        T[3, s] = R * R * inv_r2
        V[0, 0, s] = R / math.sqrt(r2)
        W[0, 0, s] = 0.0
    for m in range(0, M + 1):
        if m > 0:
            f = 2.0 * m - 1.0
            for s in range(ns):
                V[m, m, s] = f * (T[0, s] * V[m - 1, m - 1, s] - T[1, s] * W[m - 1, m - 1, s])
                W[m, m, s] = f * (T[0, s] * W[m - 1, m - 1, s] + T[1, s] * V[m - 1, m - 1, s])
        if m + 1 <= N:
            f = 2.0 * m + 1.0
            for s in range(ns):
                V[m + 1, m, s] = f * T[2, s] * V[m, m, s]
                W[m + 1, m, s] = f * T[2, s] * W[m, m, s]
        for n in range(m + 2, N + 1):
            fa = (2 * n - 1) * _INV[n - m]
            fb = (n + m - 1) * _INV[n - m]
            for s in range(ns):
                a = fa * T[2, s]
                b = fb * T[3, s]
                V[n, m, s] = a * V[n - 1, m, s] - b * V[n - 2, m, s]
                W[n, m, s] = a * W[n - 1, m, s] - b * W[n - 2, m, s]
    for s in range(ns):
        ax[s] = 0.0
        ay[s] = 0.0
        az[s] = 0.0
    for n in range(2, nmax + 1):
        c = C[n, 0]
        g0 = (n + 1) * c
        for s in range(ns):
            ax[s] -= c * V[n + 1, 1, s]
            ay[s] -= c * W[n + 1, 1, s]
            az[s] -= g0 * V[n + 1, 0, s]
        for m in range(1, min(n, mmax) + 1):
            c = C[n, m]
            sn = S[n, m]
            f = float((n - m + 2) * (n - m + 1))
            g = float(n - m + 1)
            for s in range(ns):
                ax[s] += 0.5 * ((-c * V[n + 1, m + 1, s] - sn * W[n + 1, m + 1, s]) + f * (c * V[n + 1, m - 1, s] + sn * W[n + 1, m - 1, s]))
                ay[s] += 0.5 * ((-c * W[n + 1, m + 1, s] + sn * V[n + 1, m + 1, s]) + f * (-c * W[n + 1, m - 1, s] + sn * V[n + 1, m - 1, s]))
                az[s] += g * (-c * V[n + 1, m, s] - sn * W[n + 1, m, s])
    k = gm / (R * R)
    for s in range(ns):
        ax[s] *= k
        ay[s] *= k
        az[s] *= k


@numba.njit(cache=True)
def geopotential_potential_bf(x, y, z, C, S, nmax, mmax, gm, R, V, W):
    """Non-central geopotential U [m^2/s^2] (degrees 2..nmax), Earth-fixed; a = +grad U (M&G Eq. 3.28)."""
    _vw_recursion(x, y, z, R, nmax, min(mmax, nmax), V, W)
    u = 0.0
    for n in range(2, nmax + 1):
        for m in range(0, min(n, mmax) + 1):
            u += C[n, m] * V[n, m] + S[n, m] * W[n, m]
    return gm / R * u


class Geopotential:
    """EGM2008 to ``degree`` x ``order`` with its GM and radius; Earth-fixed evaluation on arrays.

    >>> g = Geopotential(2, 0)
    >>> a = g.acceleration_bf(np.array([[7e6, 0.0, 0.0]]))
    >>> bool(a[0, 0] < 0)   # J2 pulls harder in the equatorial plane
    True
    """

    def __init__(self, degree=8, order=None, gm=GM_EARTH_EGM2008, radius=R_EARTH_EGM2008):
        self.degree = int(degree) if isinstance(degree, (int, np.integer)) else degree
        self.order = self.degree if order is None else order
        self.C, self.S = egm2008_coefficients(self.degree, self.order)
        self.gm, self.radius = float(gm), float(radius)

    def _work(self):
        return np.zeros((self.degree + 3, self.degree + 3)), np.zeros((self.degree + 3, self.degree + 3))

    def acceleration_bf(self, r_bf):
        """Acceleration (n, 3) [m/s^2] at Earth-fixed positions r_bf (n, 3) [m] (degrees >= 2)."""
        r_bf = np.atleast_2d(np.asarray(r_bf, dtype=float))
        V, W = self._work()
        out = np.empty_like(r_bf)
        for k in range(r_bf.shape[0]):
            out[k] = geopotential_acceleration_bf(*r_bf[k], self.C, self.S, self.degree, self.order, self.gm, self.radius, V, W)
        return out

    def potential_bf(self, r_bf):
        """Potential (n,) [m^2/s^2] at Earth-fixed positions (degrees >= 2)."""
        r_bf = np.atleast_2d(np.asarray(r_bf, dtype=float))
        V, W = self._work()
        return np.array([geopotential_potential_bf(*p, self.C, self.S, self.degree, self.order, self.gm, self.radius, V, W) for p in r_bf])


@numba.njit(cache=True, inline="always")
def _interp_rotate_one(grid, k_first, h, t, era, out, q):
    """out[q] = R3(era[q]) @ Q(t[q]), Q interpolated by degree-5 (6-point) Lagrange polynomials from
    grid (K, 3, 3) at nodes (k_first + j) h. With an empty ``era`` the rotation is skipped."""
    K = grid.shape[0]
    s = t[q] / h
    k0 = int(math.floor(s)) - 2 - k_first
    if k0 < 0:
        k0 = 0
    if k0 > K - 6:
        k0 = K - 6
    u = s - (k0 + k_first)
    for a in range(3):
        for b in range(3):
            out[q, a, b] = 0.0
    for j in range(6):
        p = 1.0
        for i in range(6):
            if i != j:
                p *= (u - i) / (j - i)
        for a in range(3):
            for b in range(3):
                out[q, a, b] += p * grid[k0 + j, a, b]
    if era.size:
        c = math.cos(era[q])
        sn = math.sin(era[q])
        for b in range(3):
            x0 = out[q, 0, b]
            x1 = out[q, 1, b]
            out[q, 0, b] = c * x0 + sn * x1
            out[q, 1, b] = -sn * x0 + c * x1


# Serial on purpose: ~0.05 s for the 400k stage times of a 5-year run, and numba's threaded version
# stalled for milliseconds per launch on a busy machine (measured 10x slower overall).
@numba.njit(cache=True)
def _interp_rotate_serial(grid, k_first, h, t, era, out):
    for q in range(t.size):
        _interp_rotate_one(grid, k_first, h, t, era, out, q)


class EarthOrientation:
    """Rotation matrices ICRF (GCRS) -> Earth-fixed (ITRS) at TDB times [s from t0].

    model : "iau2006" (IAU 2006/2000A via pyerfa, the default; see the module docstring for the UT1 and
    polar-motion assumption) or "none" (identity: Earth-fixed axes = ICRF axes, for analytic tests).
    """

    MODELS = ("iau2006", "none")

    def __init__(self, model="iau2006", grid_step=DAY):
        if model not in self.MODELS:
            raise InputError(f"Earth orientation model {model!r}; allowed: {', '.join(self.MODELS)}")
        self.model = model
        self.grid_step = float(grid_step)
        self._k_first = 0
        self._grid = np.zeros((0, 3, 3))

    def prepare(self, t_min, t_max):
        """Compute the interpolation nodes covering [t_min, t_max] [s from t0] now (once for a whole run)."""
        self._ensure_grid(float(min(t_min, t_max)), float(max(t_min, t_max)), pad=0)

    def _ensure_grid(self, t_min, t_max, pad=32):
        """Make the node grid cover [t_min, t_max]; only missing nodes are computed, with ``pad`` extra
        nodes on a side that has to grow (so a forward or backward sweep extends it rarely)."""
        h = self.grid_step
        k_lo = int(math.floor(t_min / h)) - 3
        k_hi = int(math.floor(t_max / h)) + 4
        if not self._grid.shape[0]:
            self._grid = np.ascontiguousarray(self.c2i_exact(np.arange(k_lo, k_hi + 1) * h))
            self._k_first = k_lo
            return
        first, last = self._k_first, self._k_first + self._grid.shape[0] - 1
        parts = []
        if k_lo < first:
            new_first = k_lo - pad
            parts.append(self.c2i_exact(np.arange(new_first, first) * h))
            self._k_first = new_first
        parts.append(self._grid)
        if k_hi > last:
            parts.append(self.c2i_exact(np.arange(last + 1, k_hi + pad + 1) * h))
        if len(parts) > 1:
            self._grid = np.ascontiguousarray(np.concatenate(parts))

    @staticmethod
    def c2i_exact(t):
        """Celestial-to-intermediate matrices (N, 3, 3) from erfa.pnm06a + erfa.c2ibpn, TT = TDB."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        d1 = np.full(t.shape, T0_JD_TDB)
        d2 = t / DAY
        return erfa.c2ibpn(d1, d2, erfa.pnm06a(d1, d2))

    @staticmethod
    def earth_rotation_angle(t):
        """ERA [rad] at TDB times t [s from t0], with UT1 = TT - 69.184 s (erfa.era00)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return erfa.era00(np.full(t.shape, T0_JD_TDB), (t - TT_MINUS_UT1_ASSUMED) / DAY)

    @staticmethod
    def tio_locator(t):
        """s' [rad] (IAU 2000, erfa.sp00; -47 uas per century): W = R3(s') when x_p = y_p = 0."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return erfa.sp00(np.full(t.shape, T0_JD_TDB), t / DAY)

    def c2i(self, t):
        """Interpolated celestial-to-intermediate matrices (N, 3, 3)."""
        return self._evaluate(t, np.zeros(0))

    def _evaluate(self, t, era):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        self._ensure_grid(float(t.min()), float(t.max()))
        out = np.empty((t.size, 3, 3))
        _interp_rotate_serial(self._grid, self._k_first, self.grid_step, t, era, out)
        return out

    def matrices(self, t):
        """R_c2t (N, 3, 3): r_earth_fixed = R_c2t @ r_icrf at TDB times t [s from t0]."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if self.model == "none" or t.size == 0:
            return np.broadcast_to(np.eye(3), (t.size, 3, 3)).copy()
        # W R3(ERA) Q with W = R3(s') (zero polar motion): a single rotation by ERA + s' about the CIP
        return self._evaluate(t, self.earth_rotation_angle(t) + self.tio_locator(t))
