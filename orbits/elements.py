"""Kepler elements <-> Cartesian state, and the ecliptic -> equatorial rotation.

Zhou et al. 2021 (PRD 103, 103026), Sec. II A, Eqs. (1)-(3): the elements (a, e, i, Omega, omega, M)
are given in the geocentric ecliptic frame of J2000; the eccentric anomaly solves Kepler's equation by
Newton's iteration (Eq. 2) from E0 = M; the position follows Eq. (1) with the direction cosines
(l, m, n) of Eq. (3). The state is then rotated to the geocentric equatorial (ICRF-aligned) frame with
the J2000 obliquity 84381.448 arcsec (:data:`orbits.constants.OBLIQUITY_J2000`), the frame DE421 uses.

The Earth GM used to turn elements into a state (mean motion n = sqrt(GM/a^3)) is the EGM2008 value
``GM_EARTH_EGM2008`` = 3.986004415e14 m^3/s^2 (Pavlis et al. 2012, the header of the shipped
coefficient file), the same GM as the integrator's monopole, so a two-body orbit built here closes.

>>> el = KeplerElements.constellation([1e8], [94.7], [0.0])
>>> r, v = el.to_state()
>>> round(float(np.linalg.norm(r[0])) / 1e3, 6)
100000.0
"""

from dataclasses import dataclass

import numpy as np

from orbits.base.errors import InputError
from orbits.constants import GM_EARTH_EGM2008, OBLIQUITY_J2000

# Paper, Sec. II A: Omega = 210.5 deg, omega = 0 and M_k = 60 deg + 120 deg (k - 1) at t0.
OMEGA_DEG = 210.5
ARG_PERIAPSIS_DEG = 0.0


def mean_anomaly_deg(k):
    """Mean anomaly of satellite ``k`` (1-based) at t0 [deg]: 60 + 120 (k - 1) (paper, Sec. II A)."""
    return 60.0 + 120.0 * (k - 1)


def solve_kepler(mean_anomaly, e, max_iter=50):
    """Eccentric anomaly E [rad] from M [rad] and e by Newton's iteration (paper Eq. 2), E0 = M.

    Iterates until the update no longer changes E (machine precision) or ``max_iter`` passes.

    >>> float(solve_kepler(np.array([1.0]), np.array([0.0]))[0])
    1.0
    """
    M = np.asarray(mean_anomaly, dtype=float)
    e = np.broadcast_to(np.asarray(e, dtype=float), M.shape)
    E = M.copy()
    for _ in range(max_iter):
        dE = (M - E + e * np.sin(E)) / (1.0 - e * np.cos(E))
        E = E + dE
        if np.all(np.abs(dE) <= 4.0 * np.finfo(float).eps * np.maximum(1.0, np.abs(E))):
            break
    return E


def ecliptic_to_equatorial(vec, obliquity=OBLIQUITY_J2000):
    """Rotate vectors (..., 3) from the J2000 ecliptic to the equatorial (ICRF-aligned) frame.

    A rotation by +obliquity about the common x axis (the J2000 equinox).
    """
    vec = np.asarray(vec, dtype=float)
    ce, se = np.cos(obliquity), np.sin(obliquity)
    out = np.empty_like(vec)
    out[..., 0] = vec[..., 0]
    out[..., 1] = ce * vec[..., 1] - se * vec[..., 2]
    out[..., 2] = se * vec[..., 1] + ce * vec[..., 2]
    return out


def equatorial_to_ecliptic(vec, obliquity=OBLIQUITY_J2000):
    """Inverse of :func:`ecliptic_to_equatorial`."""
    return ecliptic_to_equatorial(vec, -obliquity)


@dataclass(frozen=True)
class KeplerElements:
    """Osculating Kepler elements of ``n_sat`` satellites at t0, J2000 geocentric ecliptic frame.

    a : array (n,) [m]; e : array (n,) [-], 0 <= e < 1; i, Omega, omega, M : arrays (n,) [rad].
    gm : [m^3/s^2], the central GM used for the mean motion (EGM2008 by default).
    """

    a: np.ndarray
    e: np.ndarray
    i: np.ndarray
    Omega: np.ndarray
    omega: np.ndarray
    M: np.ndarray
    gm: float = GM_EARTH_EGM2008

    def __post_init__(self):
        arrays = [np.atleast_1d(np.asarray(getattr(self, f), dtype=float)) for f in ("a", "e", "i", "Omega", "omega", "M")]
        try:
            arrays = np.broadcast_arrays(*arrays)
        except ValueError:
            raise InputError(f"element arrays do not broadcast: shapes {[x.shape for x in arrays]}") from None
        for name, x in zip(("a", "e", "i", "Omega", "omega", "M"), arrays):
            if x.ndim != 1:
                raise InputError(f"element {name} must be a scalar or 1-d array, got shape {x.shape}")
            if not np.all(np.isfinite(x)):
                raise InputError(f"element {name} = {x.tolist()} is not finite")
            object.__setattr__(self, name, np.array(x))
        if np.any(self.a <= 0):
            raise InputError(f"semi-major axis a = {self.a.tolist()} m; allowed: a > 0")
        if np.any((self.e < 0) | (self.e >= 1)):
            raise InputError(f"eccentricity e = {self.e.tolist()}; allowed: 0 <= e < 1 (bound orbits)")

    @property
    def n_sat(self):
        return self.a.size

    @classmethod
    def constellation(cls, a_m, i_deg, e, Omega_deg=OMEGA_DEG, omega_deg=ARG_PERIAPSIS_DEG, M_deg=None, gm=GM_EARTH_EGM2008):
        """The paper's constellation builder: per-satellite (a_k [m], i_k [deg], e_k), shared Omega and omega,
        M_k = 60 + 120 (k - 1) deg unless ``M_deg`` is given (Sec. II A)."""
        a_m = np.atleast_1d(np.asarray(a_m, dtype=float))
        n = a_m.size
        if M_deg is None:
            M_deg = [mean_anomaly_deg(k) for k in range(1, n + 1)]
        return cls(
            a=a_m,
            e=np.broadcast_to(np.asarray(e, dtype=float), (n,)),
            i=np.radians(np.broadcast_to(np.asarray(i_deg, dtype=float), (n,))),
            Omega=np.radians(np.broadcast_to(np.asarray(Omega_deg, dtype=float), (n,))),
            omega=np.radians(np.broadcast_to(np.asarray(omega_deg, dtype=float), (n,))),
            M=np.radians(np.broadcast_to(np.asarray(M_deg, dtype=float), (n,))),
            gm=gm,
        )

    def mean_motion(self):
        """n = sqrt(GM / a^3) [rad/s] (the paper's varpi_k)."""
        return np.sqrt(self.gm / self.a**3)

    def to_state(self, frame="equatorial", dt=0.0):
        """Cartesian position [m] and velocity [m/s], each (n_sat, 3), at t0 + dt [s] of the Kepler orbit.

        Paper Eqs. (1)-(3) in the ecliptic frame, then rotated to ``frame`` ("equatorial", the
        integration frame, or "ecliptic"). ``dt`` advances the mean anomaly by n dt (two-body motion).
        """
        if frame not in ("equatorial", "ecliptic"):
            raise InputError(f"frame {frame!r} is not allowed; use 'equatorial' or 'ecliptic'")
        a, e, inc, Om, om = self.a, self.e, self.i, self.Omega, self.omega
        n = self.mean_motion()
        M = self.M + n * dt
        E = solve_kepler(M, e)
        cO, sO, co, so, ci, si = np.cos(Om), np.sin(Om), np.cos(om), np.sin(om), np.cos(inc), np.sin(inc)
        l1 = cO * co - sO * so * ci
        m1 = sO * co + cO * so * ci
        n1 = so * si
        l2 = -cO * so - sO * co * ci
        m2 = -sO * so + cO * co * ci
        n2 = co * si
        sq = np.sqrt(1.0 - e * e)
        cE, sE = np.cos(E), np.sin(E)
        X = a * (cE - e)
        Y = a * sq * sE
        edot = n / (1.0 - e * cE)  # dE/dt
        Xd = -a * sE * edot
        Yd = a * sq * cE * edot
        r = np.stack([l1 * X + l2 * Y, m1 * X + m2 * Y, n1 * X + n2 * Y], axis=-1)
        v = np.stack([l1 * Xd + l2 * Yd, m1 * Xd + m2 * Yd, n1 * Xd + n2 * Yd], axis=-1)
        if frame == "equatorial":
            r, v = ecliptic_to_equatorial(r), ecliptic_to_equatorial(v)
        return r, v

    @classmethod
    def from_state(cls, r, v, frame="equatorial", gm=GM_EARTH_EGM2008):
        """Osculating elements from position [m] and velocity [m/s] arrays (n, 3) (for reports).

        ``frame`` names the frame of (r, v); the elements are always referred to the J2000 ecliptic
        unless ``frame="equatorial-elements"``, which keeps the equator as reference plane (used to
        check the J2 node drift about the Earth's pole).
        """
        r = np.atleast_2d(np.asarray(r, dtype=float))
        v = np.atleast_2d(np.asarray(v, dtype=float))
        if frame == "equatorial":
            r, v = equatorial_to_ecliptic(r), equatorial_to_ecliptic(v)
        elif frame not in ("ecliptic", "equatorial-elements"):
            raise InputError(f"frame {frame!r} is not allowed; use 'equatorial', 'ecliptic' or 'equatorial-elements'")
        rn = np.linalg.norm(r, axis=1)
        h = np.cross(r, v)
        hn = np.linalg.norm(h, axis=1)
        energy = 0.5 * np.sum(v * v, axis=1) - gm / rn
        a = -gm / (2.0 * energy)
        evec = np.cross(v, h) / gm - r / rn[:, None]
        e = np.linalg.norm(evec, axis=1)
        inc = np.arccos(np.clip(h[:, 2] / hn, -1.0, 1.0))
        node = np.stack([-h[:, 1], h[:, 0], np.zeros_like(hn)], axis=1)
        Om = np.mod(np.arctan2(h[:, 0], -h[:, 1]), 2 * np.pi)
        nn = np.linalg.norm(node, axis=1)
        # argument of latitude u = omega + true anomaly, measured from the node in the orbit plane
        ux = np.sum(node * r, axis=1) / nn
        uy = np.sum(np.cross(node, r) * h, axis=1) / (nn * hn)
        u = np.arctan2(uy, ux)
        # true anomaly from the eccentricity vector; for e -> 0 omega is undefined, take omega = 0
        small = e < 1e-12
        ex = np.sum(node * evec, axis=1) / nn
        ey = np.sum(np.cross(node, evec) * h, axis=1) / (nn * hn)
        om = np.where(small, 0.0, np.arctan2(ey, ex))
        nu = u - om
        E = 2.0 * np.arctan2(np.sqrt(1.0 - e) * np.sin(nu / 2.0), np.sqrt(1.0 + e) * np.cos(nu / 2.0))
        M = E - e * np.sin(E)
        return cls(a=a, e=e, i=inc, Omega=Om, omega=np.mod(om, 2 * np.pi), M=np.mod(M, 2 * np.pi), gm=gm)

    def to_dict(self):
        """JSON-ready description in the units of the paper's Table 1 (km, deg)."""
        return {
            "frame": "J2000 geocentric ecliptic",
            "gm_m3_s2": float(self.gm),
            "satellites": [
                {
                    "a_km": float(self.a[k] / 1e3),
                    "i_deg": float(np.degrees(self.i[k])),
                    "e": float(self.e[k]),
                    "Omega_deg": float(np.degrees(self.Omega[k])),
                    "omega_deg": float(np.degrees(self.omega[k])),
                    "M_deg": float(np.degrees(self.M[k])),
                }
                for k in range(self.n_sat)
            ],
        }
