"""The force model of Zhou et al. 2021, Eqs. (4)-(6), as compiled scalar kernels and a ForceModel object.

    r'' = r''_NB + r''_NS + r''_PN                                             (Eq. 4)

- Monopole: -GM r / r^3 with EGM2008's GM = 3.986004415e14 m^3/s^2 (the geopotential's own GM, the
  one used for elements -> state; :data:`orbits.constants.GM_EARTH_EGM2008`).
- Third bodies (Eq. 5): -GM_i (Delta_i / Delta_i^3 + r_i / r_i^3), Delta_i = r - r_i, i.e. the direct
  attraction minus the Earth's acceleration towards body i (the indirect term). Bodies: the seven
  planets, Pluto, the Sun and the Moon (:data:`orbits.ephemeris.BODIES`), GM from the ephemeris.
- Non-spherical Earth (r''_NS): EGM2008 degrees 2..N, orders <= M in the Earth-fixed frame
  (:mod:`orbits.earth`), rotated with IAU 2006/2000A + ERA.
- 1PN (Eq. 6; Schwarzschild field of the Earth, PPN beta = gamma = 1, IERS Conventions 2010 Eq. 10.12):
  GM / (c^2 r^2) [ (4 GM / r - v^2) r / r + 4 (r . v) v / r ].

The physics lives once, in numba-compiled kernels (``monopole``, ``third_body_direct``,
``third_body_indirect``, ``post_newtonian``, the geopotential kernels of :mod:`orbits.earth`) summed by
``block_acceleration``; both the compiled integrator (:mod:`orbits.integrate`) and the plain Python path
(:meth:`ForceModel.acceleration`, used with scipy's ``solve_ivp``) call ``block_acceleration``. The
geopotential has a scalar kernel and a vectorised one for blocks of many satellites (same recursion,
reordered; they agree to rounding).

>>> fm = ForceModel(degree=0, bodies=(), relativity=False)
>>> a = fm.acceleration(0.0, np.array([1e8, 0.0, 0.0]), np.zeros(3))
>>> round(float(-a[0] * 1e16 / 3.986004415e14), 12)
1.0
"""

import math

import numba
import numpy as np

from orbits.base.errors import InputError
from orbits.constants import C_LIGHT, GM_EARTH_EGM2008, R_EARTH_EGM2008
from orbits.earth import MAX_DEGREE, EarthOrientation, Geopotential, geopotential_acceleration_batch, geopotential_acceleration_bf
from orbits.ephemeris import BODIES, load_ephemeris


@numba.njit(cache=True, inline="always")
def monopole(x, y, z, gm):
    """-GM r / r^3 [m/s^2] (Eq. 5, first term)."""
    r2 = x * x + y * y + z * z
    k = -gm / (r2 * math.sqrt(r2))
    return k * x, k * y, k * z


@numba.njit(cache=True, inline="always")
def third_body_direct(x, y, z, bx, by, bz, gm):
    """Direct term -GM Delta / Delta^3, Delta = r - r_b [m/s^2] (Eq. 5)."""
    dx = x - bx
    dy = y - by
    dz = z - bz
    d2 = dx * dx + dy * dy + dz * dz
    kd = -gm / (d2 * math.sqrt(d2))
    return kd * dx, kd * dy, kd * dz


@numba.njit(cache=True, inline="always")
def third_body_indirect(bx, by, bz, gm):
    """Indirect term -GM r_b / r_b^3 [m/s^2] (Eq. 5): minus the Earth's acceleration towards the body.
    It depends on time only, so the integrator sums it over the bodies once per stage time."""
    b2 = bx * bx + by * by + bz * bz
    kb = -gm / (b2 * math.sqrt(b2))
    return kb * bx, kb * by, kb * bz


@numba.njit(cache=True, inline="always")
def third_body(x, y, z, bx, by, bz, gm):
    """-GM (Delta / Delta^3 + r_b / r_b^3), Delta = r - r_b [m/s^2] (Eq. 5, direct + indirect)."""
    a1, a2, a3 = third_body_direct(x, y, z, bx, by, bz, gm)
    b1, b2, b3 = third_body_indirect(bx, by, bz, gm)
    return a1 + b1, a2 + b2, a3 + b3


@numba.njit(cache=True)
def indirect_sum(bodies, gms, out):
    """Sum of the indirect terms over the bodies at each time: bodies (N, nb, 3) -> out (N, 3) [m/s^2]."""
    for q in range(bodies.shape[0]):
        s1 = 0.0
        s2 = 0.0
        s3 = 0.0
        for i in range(gms.size):
            b1, b2, b3 = third_body_indirect(bodies[q, i, 0], bodies[q, i, 1], bodies[q, i, 2], gms[i])
            s1 += b1
            s2 += b2
            s3 += b3
        out[q, 0] = s1
        out[q, 1] = s2
        out[q, 2] = s3


@numba.njit(cache=True, inline="always")
def post_newtonian(x, y, z, vx, vy, vz, gm, c):
    """1PN acceleration [m/s^2] of the Earth's field (Eq. 6)."""
    r2 = x * x + y * y + z * z
    r = math.sqrt(r2)
    v2 = vx * vx + vy * vy + vz * vz
    rv = x * vx + y * vy + z * vz
    k = gm / (c * c * r2)
    f = k * (4.0 * gm / r - v2) / r
    g = k * 4.0 * rv / r
    return f * x + g * vx, f * y + g * vy, f * z + g * vz


# blocks of at least this many satellites use the vectorised geopotential kernel
BATCH_MIN = 8


@numba.njit(cache=True)
def block_acceleration(Y, bodies, gms, indirect, rot, C, S, nmax, mmax, gm_e, r_e, use_monopole, use_pn,
                       V, W, V3, W3, T, P, out):
    """Sum of the switched-on terms [m/s^2] for a block of ns satellites at one time.

    Y : (6, ns) positions [m] and velocities [m/s]; out : (3, ns). bodies : (nb, 3) geocentric perturber
    positions [m]; gms : (nb,) [m^3/s^2]; indirect : (3,) the bodies' summed indirect terms at this time
    (:func:`indirect_sum`); rot : (3, 3) ICRF -> Earth-fixed; nmax < 2 switches the geopotential off.
    Work arrays: V, W (nmax+3, nmax+3); V3, W3 (nmax+3, nmax+3, ns); T (4, ns); P (6, ns).
    The geopotential uses the vectorised kernel for ns >= BATCH_MIN, the scalar one otherwise.
    """
    ns = Y.shape[1]
    for s in range(ns):
        out[0, s] = 0.0
        out[1, s] = 0.0
        out[2, s] = 0.0
    if nmax >= 2:
        for s in range(ns):
            x = Y[0, s]
            y = Y[1, s]
            z = Y[2, s]
            P[0, s] = rot[0, 0] * x + rot[0, 1] * y + rot[0, 2] * z
            P[1, s] = rot[1, 0] * x + rot[1, 1] * y + rot[1, 2] * z
            P[2, s] = rot[2, 0] * x + rot[2, 1] * y + rot[2, 2] * z
        if ns >= BATCH_MIN:
            geopotential_acceleration_batch(P[0], P[1], P[2], C, S, nmax, mmax, gm_e, r_e, V3, W3, T, P[3], P[4], P[5])
        else:
            for s in range(ns):
                P[3, s], P[4, s], P[5, s] = geopotential_acceleration_bf(P[0, s], P[1, s], P[2, s], C, S, nmax, mmax, gm_e, r_e, V, W)
        for s in range(ns):
            b1 = P[3, s]
            b2 = P[4, s]
            b3 = P[5, s]
            out[0, s] += rot[0, 0] * b1 + rot[1, 0] * b2 + rot[2, 0] * b3
            out[1, s] += rot[0, 1] * b1 + rot[1, 1] * b2 + rot[2, 1] * b3
            out[2, s] += rot[0, 2] * b1 + rot[1, 2] * b2 + rot[2, 2] * b3
    for s in range(ns):
        x = Y[0, s]
        y = Y[1, s]
        z = Y[2, s]
        ax = 0.0
        ay = 0.0
        az = 0.0
        if use_monopole:
            a1, a2, a3 = monopole(x, y, z, gm_e)
            ax += a1
            ay += a2
            az += a3
        if gms.size:
            d1 = 0.0
            d2 = 0.0
            d3 = 0.0
            for i in range(gms.size):
                a1, a2, a3 = third_body_direct(x, y, z, bodies[i, 0], bodies[i, 1], bodies[i, 2], gms[i])
                d1 += a1
                d2 += a2
                d3 += a3
            ax += d1 + indirect[0]
            ay += d2 + indirect[1]
            az += d3 + indirect[2]
        if use_pn:
            a1, a2, a3 = post_newtonian(x, y, z, Y[3, s], Y[4, s], Y[5, s], gm_e, C_LIGHT)
            ax += a1
            ay += a2
            az += a3
        out[0, s] += ax
        out[1, s] += ay
        out[2, s] += az


@numba.njit(cache=True)
def _accelerations(r, v, bodies, gms, indirect, rot, C, S, nmax, mmax, gm_e, r_e, use_monopole, use_pn, out):
    """block_acceleration for the satellite rows of r, v (n, 3) at one time, into out (n, 3)."""
    n = r.shape[0]
    Y = np.empty((6, n))
    for s in range(n):
        for q in range(3):
            Y[q, s] = r[s, q]
            Y[q + 3, s] = v[s, q]
    k = nmax + 3
    acc = np.empty((3, n))
    block_acceleration(Y, bodies, gms, indirect, rot, C, S, nmax, mmax, gm_e, r_e, use_monopole, use_pn,
                       np.zeros((k, k)), np.zeros((k, k)), np.zeros((k, k, n)), np.zeros((k, k, n)),
                       np.empty((4, n)), np.empty((6, n)), acc)
    for s in range(n):
        for q in range(3):
            out[s, q] = acc[q, s]


@numba.njit(cache=True)
def _third_body_many(r, b, gm, out):
    for s in range(r.shape[0]):
        out[s, 0], out[s, 1], out[s, 2] = third_body(r[s, 0], r[s, 1], r[s, 2], b[0], b[1], b[2], gm)


@numba.njit(cache=True)
def _pn_many(r, v, gm, out):
    for s in range(r.shape[0]):
        out[s, 0], out[s, 1], out[s, 2] = post_newtonian(r[s, 0], r[s, 1], r[s, 2], v[s, 0], v[s, 1], v[s, 2], gm, C_LIGHT)


def third_body_acceleration(r, r_body, gm):
    """Eq. (5) direct + indirect acceleration [m/s^2] at r (3,) or (n, 3) [m] from a body at r_body (3,) [m]."""
    r = np.asarray(r, dtype=float)
    rr = np.atleast_2d(r)
    out = np.empty_like(rr)
    _third_body_many(rr, np.asarray(r_body, dtype=float), float(gm), out)
    return out.reshape(r.shape)


def post_newtonian_acceleration(r, v, gm=GM_EARTH_EGM2008):
    """Eq. (6) acceleration [m/s^2] at r, v (3,) or (n, 3) [m, m/s]."""
    r = np.asarray(r, dtype=float)
    rr, vv = np.atleast_2d(r), np.atleast_2d(np.asarray(v, dtype=float))
    out = np.empty_like(rr)
    _pn_many(rr, vv, float(gm), out)
    return out.reshape(r.shape)


class ForceModel:
    """Which terms act on the satellites; every term can be switched off.

    monopole : bool; degree, order : EGM2008 truncation (degree < 2 switches the geopotential off;
    default 8 x 8, up to 30); bodies : names of third bodies from :data:`orbits.ephemeris.BODIES`
    (default all ten); relativity : the 1PN term; earth_orientation : "iau2006" or "none" (identity,
    for analytic tests). The default is the paper's full model.
    """

    def __init__(self, monopole=True, degree=8, order=None, bodies=BODIES, relativity=True, earth_orientation="iau2006"):
        if not isinstance(degree, (int, np.integer)) or not 0 <= degree <= MAX_DEGREE:
            raise InputError(f"geopotential degree {degree!r}; allowed: integer 0..{MAX_DEGREE}")
        order = int(degree) if order is None else order
        if not isinstance(order, (int, np.integer)) or not 0 <= order <= degree:
            raise InputError(f"geopotential order {order!r}; allowed: integer 0..degree ({degree})")
        bodies = tuple(bodies)
        for b in bodies:
            if b not in BODIES:
                raise InputError(f"unknown third body {b!r}; allowed: {', '.join(BODIES)}")
        if len(set(bodies)) != len(bodies):
            raise InputError(f"third bodies {bodies} contain duplicates")
        self.monopole = bool(monopole)
        self.degree = int(degree)
        self.order = int(order)
        self.bodies = bodies
        self.relativity = bool(relativity)
        self.earth_orientation = EarthOrientation(earth_orientation)
        self.geopotential = Geopotential(max(self.degree, 2), self.order if self.degree >= 2 else 0)
        self.gm_earth = GM_EARTH_EGM2008
        self.r_earth = R_EARTH_EGM2008

    def replace(self, **changes):
        """A copy with some settings changed."""
        kw = dict(monopole=self.monopole, degree=self.degree, order=self.order, bodies=self.bodies,
                  relativity=self.relativity, earth_orientation=self.earth_orientation.model)
        if "degree" in changes and "order" not in changes:
            kw["order"] = None
        kw.update(changes)
        return ForceModel(**kw)

    @property
    def nmax(self):
        return self.degree if self.degree >= 2 else 0

    def describe(self):
        """JSON-ready settings, with the GM and radius used."""
        return {
            "monopole": self.monopole,
            "geopotential": f"EGM2008 {self.degree}x{self.order}" if self.nmax else "off",
            "degree": self.degree,
            "order": self.order,
            "third_bodies": list(self.bodies),
            "relativity_1pn": self.relativity,
            "earth_orientation": self.earth_orientation.model,
            "earth_orientation_assumption": "UT1 = TT - 69.184 s, polar motion 0, TT = TDB",
            "gm_earth_m3_s2": self.gm_earth,
            "r_earth_m": self.r_earth,
        }

    def gms(self, ephemeris):
        """GM [m^3/s^2] of the switched-on third bodies, from the ephemeris' constants, (nb,)."""
        return np.array([ephemeris.gm[b] for b in self.bodies], dtype=float)

    def time_quantities(self, t, ephemeris):
        """Time-only inputs at times t (N,) [s from t0]: body positions (N, nb, 3) [m], the summed indirect
        third-body terms (N, 3) [m/s^2] and the ICRF -> Earth-fixed rotations (N, 3, 3)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if self.bodies:
            bodies = ephemeris.positions_tb(self.bodies, t)
        else:
            ephemeris.check_span(t)
            bodies = np.zeros((t.size, 0, 3))
        indirect = np.empty((t.size, 3))
        indirect_sum(bodies, self.gms(ephemeris), indirect)
        if self.nmax:
            rot = self.earth_orientation.matrices(t)
        else:
            rot = np.broadcast_to(np.eye(3), (t.size, 3, 3))
        return bodies, indirect, np.ascontiguousarray(rot)

    def kernel_args(self, ephemeris):
        """The constant arguments of the compiled kernels after (bodies, gms, rot)."""
        g = self.geopotential
        return (g.C, g.S, self.nmax, self.order if self.nmax else 0, self.gm_earth, self.r_earth, self.monopole, self.relativity)

    def acceleration(self, t, r, v, ephemeris=None):
        """Acceleration [m/s^2] of satellites at r (3,) or (n, 3) [m], v [m/s], at one time t [s TDB from t0].

        The plain Python path: time-only quantities are evaluated at t, then the compiled kernels.
        """
        ephemeris = load_ephemeris(ephemeris)
        r = np.asarray(r, dtype=float)
        rr = np.ascontiguousarray(np.atleast_2d(r))
        vv = np.ascontiguousarray(np.atleast_2d(np.asarray(v, dtype=float)))
        bodies, indirect, rot = self.time_quantities(np.array([float(t)]), ephemeris)
        out = np.empty_like(rr)
        _accelerations(rr, vv, bodies[0], self.gms(ephemeris), indirect[0], rot[0], *self.kernel_args(ephemeris), out)
        return out.reshape(r.shape)

    def derivative(self, ephemeris=None):
        """f(t, y) for ``scipy.integrate.solve_ivp``: y = (r (n,3), v (n,3)) flattened, returns dy/dt."""
        ephemeris = load_ephemeris(ephemeris)

        def f(t, y):
            n = y.size // 6
            s = y.reshape(2, n, 3)
            a = self.acceleration(t, s[0], s[1], ephemeris)
            return np.concatenate([s[1].ravel(), a.ravel()])

        return f
