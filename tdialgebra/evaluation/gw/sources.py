"""Plane gravitational waves as data: galactic binaries and h+(t), hx(t) tables, with their conventions.

**Frames.** Sky positions are given in the *geocentric ecliptic frame of J2000* (ecliptic latitude beta,
longitude lambda [rad]), the frame of the orbital elements (Zhou et al. 2021, Eq. 1-2). The orbit is
integrated, light times are solved, and lisaorbits files are exported, in the geocentric *equatorial* frame
with ICRF-aligned axes (docs/design.md, "Time, units, frames"), so every vector below is rotated into that frame by
:data:`ECLIPTIC_TO_EQUATORIAL`, the rotation about x by the J2000 obliquity 84381.448 arcsec (the value of
:data:`orbits.constants.OBLIQUITY_J2000`, repeated here because evaluation may not import it; the tests
check that the two agree). For a source at infinity the direction does not depend on the frame's origin
(geocentre or barycentre); the phase reference does: h(t) below is the strain *at the geocentre* at TDB time
t [s from the project's t0], and the event at position x sees it at ``t - k.x / c``. The Earth's annual
motion (a +-500 s light-time modulation, 1e-4 of f) is therefore *not* in the signal: a source whose
frequency is constant at the barycentre is a constant-frequency source here only up to that Doppler term.

**Basis** (:func:`sky_basis`). Source direction ``Omega = (cos b cos l, cos b sin l, sin b)``, propagation
``k = -Omega``, and the polarisation basis

    u = (sin l, -cos l, 0),   v = (-sin b cos l, -sin b sin l, cos b),   u x v = k,

``e+ = u u - v v``, ``ex = u v + v u``, ``h_ij = h+ e+_ij + hx ex_ij`` (all in the ecliptic frame, then
rotated). This is LISA GW Response 3.x's basis (``ResponseFromStrain.set_position``) with its (ra, dec)
replaced by the ecliptic (lambda, beta), i.e. the LISA Data Challenge convention.

**Galactic binary** (:class:`GalacticBinary`). In the source frame (Maggiore 2007, Eq. 4.29-4.31;
Kupfer et al. 2018, MNRAS 480, 302, Eq. 2-3)

    hs+(t) = A (1 + cos^2 iota) / 2 cos Phi(t),   hsx(t) = A cos iota sin Phi(t),
    Phi(t) = phi0 + 2 pi f (t - t_ref) + pi fdot (t - t_ref)^2,

A the dimensionless amplitude ``2 (G Mc)^(5/3) (pi f)^(2/3) / (c^4 d)``, rotated into the (u, v) basis by
the polarisation angle psi (measured in the ecliptic frame):

    h+ = hs+ cos 2 psi - hsx sin 2 psi,   hx = hs+ sin 2 psi + hsx cos 2 psi.

LISA GW Response 3.0.2's ``GalacticBinary`` writes ``hs+ = -A' (1 + cos^2 iota) cos Phi'``,
``hsx = -2 A' cos iota sin Phi'``, ``Phi' = 2 pi f t + pi df t^2 - phi0'``, with the same psi rotation but
(ra, dec, psi) in ICRS. The same wave is therefore (:func:`lisagwresponse_parameters`)

    A' = A / 2,   phi0' = pi - phi0,   (ra, dec) = the equatorial angles of Omega,   psi' = psi + delta,

delta the angle from LISA GW Response's equatorial u' to the rotated ecliptic u about k
(``tan delta = u.v' / u.u'``): a rotation of the basis by delta rotates (h+, hx) by 2 delta, as psi does.
(Its ``VerificationBinary`` passes the standard A above as A', so it is twice as loud as the standard
amplitude: we never use it.)

**Strain tables** (:class:`StrainTable`): h+(t), hx(t) at the geocentre, sampled at increasing times,
in the (u, v) basis rotated by psi as above; interpolated by a quintic B-spline (scipy), as LISA GW
Response's ``ReadStrain`` does (its default order 5). Zero outside the table.

>>> vb = GalacticBinary(name="RX J0806.3+1527", amplitude=6.4e-23, frequency=6.22e-3, fdot=7.14e-16,
...                     ecliptic_latitude=np.radians(-4.704), ecliptic_longitude=np.radians(120.4425),
...                     polarisation=0.0, inclination=np.radians(38.0), phase=0.0)
>>> k, u, v = vb.basis()
>>> bool(np.allclose(np.cross(u, v), k)) and bool(abs(k @ vb.direction() + 1) < 1e-15)
True
"""

import math
from dataclasses import dataclass, field

import numpy as np

from orbits.base.errors import InputError

#: [rad] obliquity of the ecliptic at J2000, 84381.448 arcsec (IAU 1976; orbits.constants.OBLIQUITY_J2000).
OBLIQUITY_J2000 = math.radians(84381.448 / 3600.0)
_CE, _SE = math.cos(OBLIQUITY_J2000), math.sin(OBLIQUITY_J2000)
#: r_equatorial = ECLIPTIC_TO_EQUATORIAL @ r_ecliptic (rotation about x by -obliquity; both J2000).
ECLIPTIC_TO_EQUATORIAL = np.array([[1.0, 0.0, 0.0], [0.0, _CE, -_SE], [0.0, _SE, _CE]])


def sky_basis(beta, lam, frame="equatorial"):
    """(k, u, v): propagation direction and polarisation basis (module docstring) for ecliptic latitude
    ``beta`` and longitude ``lam`` [rad] (scalars or arrays of shape S; vectors have shape S + (3,)), in the
    integration (``"equatorial"``) or the ``"ecliptic"`` frame."""
    b, l = np.asarray(beta, dtype=float), np.asarray(lam, dtype=float)
    cb, sb, cl, sl = np.cos(b), np.sin(b), np.cos(l), np.sin(l)
    k = -np.stack([cb * cl, cb * sl, sb], axis=-1)
    u = np.stack([sl, -cl, np.zeros_like(l)], axis=-1)
    v = np.stack([-sb * cl, -sb * sl, cb], axis=-1)
    if frame == "ecliptic":
        return k, u, v
    if frame != "equatorial":
        raise InputError(f"frame must be 'equatorial' or 'ecliptic', got {frame!r}")
    R = ECLIPTIC_TO_EQUATORIAL
    return k @ R.T, u @ R.T, v @ R.T


def _finite(name, value, lo=-math.inf, hi=math.inf, lo_open=False):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise InputError(f"{name} must be a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x) or x < lo or x > hi or (lo_open and x == lo):
        rng = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
        raise InputError(f"{name} = {value!r} is outside {rng}")
    return x


@dataclass(frozen=True)
class _Sky:
    name: str
    ecliptic_latitude: float  # beta [rad]
    ecliptic_longitude: float  # lambda [rad]
    polarisation: float  # psi [rad]

    def _check_sky(self):
        _finite(f"{self.name}: ecliptic_latitude [rad]", self.ecliptic_latitude, -math.pi / 2, math.pi / 2)
        _finite(f"{self.name}: ecliptic_longitude [rad]", self.ecliptic_longitude, -2 * math.pi, 2 * math.pi)
        _finite(f"{self.name}: polarisation [rad]", self.polarisation, -2 * math.pi, 2 * math.pi)

    def basis(self, frame="equatorial"):
        """(k, u, v) of :func:`sky_basis`, each (3,)."""
        return sky_basis(self.ecliptic_latitude, self.ecliptic_longitude, frame)

    def direction(self, frame="equatorial"):
        """Omega: unit vector towards the source (= -k)."""
        return -self.basis(frame)[0]


@dataclass(frozen=True)
class GalacticBinary(_Sky):
    """A quasi-monochromatic binary (module docstring): amplitude A, frequency f [Hz] and fdot [Hz/s] at
    ``t_ref`` [s TDB from t0], sky position beta, lambda [rad, ecliptic J2000], polarisation psi, inclination
    iota, initial phase phi0 [rad]. ``meta``: free provenance (catalogue row, references)."""

    name: str = "binary"
    ecliptic_latitude: float = 0.0
    ecliptic_longitude: float = 0.0
    polarisation: float = 0.0
    amplitude: float = 0.0
    frequency: float = 1e-3
    fdot: float = 0.0
    inclination: float = 0.0
    phase: float = 0.0
    t_ref: float = 0.0
    meta: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        self._check_sky()
        _finite(f"{self.name}: amplitude", self.amplitude, 0.0, 1e-10)
        _finite(f"{self.name}: frequency [Hz]", self.frequency, 0.0, 10.0, lo_open=True)
        _finite(f"{self.name}: fdot [Hz/s]", self.fdot, -1e-6, 1e-6)
        _finite(f"{self.name}: inclination [rad]", self.inclination, 0.0, math.pi)
        _finite(f"{self.name}: phase [rad]", self.phase, -4 * math.pi, 4 * math.pi)
        _finite(f"{self.name}: t_ref [s]", self.t_ref, -1e10, 1e10)

    def phase_at(self, t):
        """Phi(t) [rad] at geocentre times t [s TDB from t0]."""
        tau = np.asarray(t, dtype=float) - self.t_ref
        return self.phase + 2.0 * np.pi * self.frequency * tau + np.pi * self.fdot * tau * tau

    def complex_amplitudes(self):
        """(P+, Px) complex: h+(t) = Re[P+ exp(i Phi(t))], hx(t) = Re[Px exp(i Phi(t))] in the (u, v) basis."""
        ci = math.cos(self.inclination)
        a = self.amplitude * (1.0 + ci * ci) / 2.0
        b = self.amplitude * ci
        c2, s2 = math.cos(2.0 * self.polarisation), math.sin(2.0 * self.polarisation)
        return complex(a * c2, b * s2), complex(a * s2, -b * c2)

    def strain(self, t):
        """(h+, hx) at the geocentre at times t [s]: the module docstring's formulas."""
        phi = self.phase_at(t)
        ci = math.cos(self.inclination)
        hp_s = self.amplitude * (1.0 + ci * ci) / 2.0 * np.cos(phi)
        hc_s = self.amplitude * ci * np.sin(phi)
        c2, s2 = math.cos(2.0 * self.polarisation), math.sin(2.0 * self.polarisation)
        return hp_s * c2 - hc_s * s2, hp_s * s2 + hc_s * c2


@dataclass(frozen=True)
class StrainTable(_Sky):
    """A plane wave given as h+(t), hx(t) samples at the geocentre (module docstring): ``t`` [s TDB from t0],
    strictly increasing, >= 6 samples; ``hplus``, ``hcross`` finite, same length. Zero outside [t0, t1]."""

    name: str = "strain"
    ecliptic_latitude: float = 0.0
    ecliptic_longitude: float = 0.0
    polarisation: float = 0.0
    t: np.ndarray = None
    hplus: np.ndarray = None
    hcross: np.ndarray = None
    meta: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        self._check_sky()
        t = np.asarray(self.t, dtype=float)
        hp = np.asarray(self.hplus, dtype=float)
        hc = np.asarray(self.hcross, dtype=float)
        if t.ndim != 1 or t.size < 6:
            raise InputError(f"{self.name}: the strain table needs at least 6 samples, got {t.size}")
        if hp.shape != t.shape or hc.shape != t.shape:
            raise InputError(f"{self.name}: hplus {hp.shape} and hcross {hc.shape} must have the shape of t {t.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(hp)) and np.all(np.isfinite(hc))):
            raise InputError(f"{self.name}: the strain table contains NaN or infinite values")
        if np.any(np.diff(t) <= 0):
            i = int(np.argmax(np.diff(t) <= 0))
            raise InputError(f"{self.name}: table times must increase strictly (t[{i}] = {float(t[i])!r}, "
                             f"t[{i + 1}] = {float(t[i + 1])!r})")
        if max(np.abs(hp).max(), np.abs(hc).max()) > 1e-10:
            raise InputError(f"{self.name}: |h| = {max(np.abs(hp).max(), np.abs(hc).max()):.3g} is not a strain (> 1e-10)")
        from scipy.interpolate import make_interp_spline

        object.__setattr__(self, "t", t)
        object.__setattr__(self, "hplus", hp)
        object.__setattr__(self, "hcross", hc)
        object.__setattr__(self, "_splines", (make_interp_spline(t, hp, k=5), make_interp_spline(t, hc, k=5)))

    @property
    def span(self):
        return float(self.t[0]), float(self.t[-1])

    def strain(self, t):
        """(h+, hx) at the geocentre at times t [s], in the psi-rotated (u, v) basis; zero outside the table."""
        t = np.asarray(t, dtype=float)
        inside = (t >= self.t[0]) & (t <= self.t[-1])
        sp, sc = self._splines
        hp_s = np.where(inside, sp(np.clip(t, self.t[0], self.t[-1])), 0.0)
        hc_s = np.where(inside, sc(np.clip(t, self.t[0], self.t[-1])), 0.0)
        c2, s2 = math.cos(2.0 * self.polarisation), math.sin(2.0 * self.polarisation)
        return hp_s * c2 - hc_s * s2, hp_s * s2 + hc_s * c2


def lisagwresponse_parameters(source):
    """Arguments of LISA GW Response 3.x that describe the same wave on a file in the integration frame.

    For a :class:`GalacticBinary`: ``GalacticBinary(A, f, df, phi0, iota, psi, t_init, ra=, dec=)``; for a
    :class:`StrainTable`: ``ra``, ``dec`` and the (h+, hx) to give ``ReadStrain`` in its basis. The mapping is
    the module docstring's (A' = A/2, phi0' = pi - phi0, psi' = psi + delta).
    """
    k, u, v = source.basis("equatorial")
    omega = -k
    ra = math.atan2(omega[1], omega[0]) % (2.0 * math.pi)
    dec = math.asin(max(-1.0, min(1.0, omega[2])))
    u2 = np.array([math.sin(ra), -math.cos(ra), 0.0])
    v2 = np.array([-math.sin(dec) * math.cos(ra), -math.sin(dec) * math.sin(ra), math.cos(dec)])
    delta = math.atan2(float(u @ v2), float(u @ u2))
    out = {"ra": ra, "dec": dec, "delta": delta}
    if isinstance(source, GalacticBinary):
        out.update(A=source.amplitude / 2.0, f=source.frequency, df=source.fdot,
                   phi0=(math.pi - source.phase) % (2.0 * math.pi), iota=source.inclination,
                   psi=source.polarisation + delta, t_init=source.t_ref)
    else:
        out.update(psi=source.polarisation + delta)
    return out


__all__ = ["GalacticBinary", "StrainTable", "sky_basis", "ECLIPTIC_TO_EQUATORIAL", "OBLIQUITY_J2000",
           "lisagwresponse_parameters"]
