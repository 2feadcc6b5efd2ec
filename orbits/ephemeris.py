"""Geocentric positions of the Sun, Moon, planets and Pluto from a JPL ephemeris.

Default: DE421 (Folkner, Williams & Boggs 2009, IPN Progress Report 42-178) from the ``de421`` package,
the old jplephem package format (Chebyshev coefficient arrays per body, read with
``jplephem.ephem.Ephemeris``), installed from the package index: no download at run time. Any SPK
``.bsp`` file works too (``jplephem.spk.SPK``). Positions are geocentric, in the ICRF-aligned
equatorial frame of the ephemeris, in metres, at arrays of TDB times given in seconds from the epoch
t0 = MJD 64104.5 TDB (:data:`orbits.constants.T0_JD_TDB`).

GM values come from the ephemeris' own constants: DE421's ``constants.npy`` holds GM1..GM9
(Mercury..Pluto system), GMS (Sun), GMB (Earth + Moon) and EMRAT (Earth/Moon mass ratio) in
AU^3/day^2, converted here with the same file's AU [km]. GM_Moon = GMB / (1 + EMRAT). An SPK file
carries no constants, so it is paired with DE421's GM values unless ``gm`` is given.

Times outside the span raise :class:`orbits.base.errors.EphemerisRangeError` naming the span.

>>> eph = load_ephemeris()
>>> p = eph.positions(["moon"], np.array([0.0, 3600.0]))
>>> p.shape
(1, 3, 2)
>>> 3.5e8 < float(np.linalg.norm(p[0, :, 0])) < 4.1e8
True
"""

import functools

import numba
import numpy as np

from orbits.base.errors import EphemerisRangeError, InputError
from orbits.constants import DAY, T0_JD_TDB

# Order of the paper's Eq. (5) sum: seven planets, Pluto, Sun, Moon.
BODIES = ("mercury", "venus", "mars", "jupiter", "saturn", "uranus", "neptune", "pluto", "sun", "moon")

# DE constants naming: GM1..GM9 are Mercury..Pluto (planet + satellites; index 3 is the Earth-Moon GMB).
_GM_KEY = {"mercury": "GM1", "venus": "GM2", "mars": "GM4", "jupiter": "GM5", "saturn": "GM6",
           "uranus": "GM7", "neptune": "GM8", "pluto": "GM9", "sun": "GMS"}
# NAIF ids for SPK files: planetary-system barycentres, Sun, Moon, Earth.
_NAIF = {"mercury": 1, "venus": 2, "mars": 4, "jupiter": 5, "saturn": 6, "uranus": 7, "neptune": 8,
         "pluto": 9, "sun": 10, "moon": 301, "earth": 399}


def _check_names(names):
    names = list(names)
    for n in names:
        if n not in BODIES:
            raise InputError(f"unknown body {n!r}; allowed: {', '.join(BODIES)}")
    return names


@numba.njit(cache=True, inline="always")
def _series_one(coef, days_per_set, base_days, days, scale, sub, factor, out, b, j):
    """Evaluate one old-format jplephem series at one time: out[j, b] = scale * p(base_days + days[j]) - factor * sub[j].

    coef : (n_sets, 3, n_coef) Chebyshev coefficients [km] over consecutive sets of ``days_per_set``
    days from the series start; ``base_days`` (epoch minus series start) is exact, so the in-set offset
    keeps full precision. Clenshaw's recurrence; out : (N, nb, 3).
    """
    n_sets, _, n_coef = coef.shape
    idx = int(np.floor((base_days + days[j]) / days_per_set))
    if idx >= n_sets:
        idx = n_sets - 1
    if idx < 0:
        idx = 0
    x = 2.0 * ((base_days - idx * days_per_set) + days[j]) / days_per_set - 1.0
    for c in range(3):
        b1 = 0.0
        b2 = 0.0
        for k in range(n_coef - 1, 0, -1):
            b0 = coef[idx, c, k] + 2.0 * x * b1 - b2
            b2 = b1
            b1 = b0
        out[j, b, c] = scale * (coef[idx, c, 0] + x * b1 - b2) - factor * sub[j, c]


# Serial on purpose: ~0.2 s for ten bodies at the 400k stage times of a 5-year run, and numba's
# threaded version stalled for milliseconds per launch on a busy machine (measured 10x slower overall).
@numba.njit(cache=True)
def _series_into_serial(coef, days_per_set, base_days, days, scale, sub, factor, out, b):
    for j in range(days.size):
        _series_one(coef, days_per_set, base_days, days, scale, sub, factor, out, b, j)




class Ephemeris:
    """Geocentric positions of the perturbing bodies and their GM values.

    name : str; gm : dict body -> GM [m^3/s^2]; gm_earth [m^3/s^2] (the ephemeris' own Earth GM, for
    reference; the dynamics use EGM2008's); span : (t_min, t_max) [s, TDB from t0].
    """

    name = "ephemeris"
    gm = {}
    span = (-np.inf, np.inf)

    def positions(self, names, t):
        """Geocentric ICRF positions (n_body, 3, n_t) [m] of ``names`` at ``t`` (array [s, TDB from t0])."""
        raise NotImplementedError

    def positions_tb(self, names, t):
        """Geocentric positions (n_t, n_body, 3) [m]: the same numbers as :meth:`positions`, time-major."""
        return np.ascontiguousarray(np.moveaxis(self.positions(names, t), 2, 0))

    def check_span(self, t):
        """Raise EphemerisRangeError if any time in ``t`` [s from t0] lies outside :attr:`span`."""
        t = np.asarray(t, dtype=float)
        if t.size == 0:
            return
        lo, hi = float(np.min(t)), float(np.max(t))
        if lo < self.span[0] or hi > self.span[1]:
            raise EphemerisRangeError(
                f"times {lo:.6g} .. {hi:.6g} s from t0 are outside the span of {self.name}: "
                f"{self.span[0]:.6g} .. {self.span[1]:.6g} s from t0 "
                f"(JD TDB {T0_JD_TDB + self.span[0] / DAY:.1f} .. {T0_JD_TDB + self.span[1] / DAY:.1f})"
            )

    def describe(self):
        """JSON-ready metadata: name, source and GM values."""
        return {"name": self.name, "source": getattr(self, "source", ""), "gm_m3_s2": {k: float(v) for k, v in self.gm.items()},
                "span_s_from_t0": [float(self.span[0]), float(self.span[1])]}


def _de_constants_gm(consts):
    """GM [m^3/s^2] of the bodies and the Earth from DE constants in AU^3/day^2 and AU [km]."""
    au_m = float(consts["AU"]) * 1e3
    conv = au_m**3 / DAY**2
    emrat = float(consts["EMRAT"])
    gmb = float(consts["GMB"]) * conv
    gm = {body: float(consts[key]) * conv for body, key in _GM_KEY.items()}
    gm["moon"] = gmb / (1.0 + emrat)
    gm_earth = gmb * emrat / (1.0 + emrat)
    return {b: gm[b] for b in BODIES}, gm_earth, emrat


class PackageEphemeris(Ephemeris):
    """An ephemeris in jplephem's old package format (e.g. the ``de421`` package)."""

    def __init__(self, module):
        from jplephem.ephem import Ephemeris as _JplEphemeris

        jpl = _JplEphemeris(module)
        self._jpl = jpl
        self.name = jpl.name
        self.source = f"python package {module.__name__} (jplephem.ephem)"
        consts = {k: getattr(jpl, k) for k in ("AU", "EMRAT", "GMB", "GMS", "GM1", "GM2", "GM4", "GM5", "GM6", "GM7", "GM8", "GM9")}
        self.gm, self.gm_earth, self.emrat = _de_constants_gm(consts)
        self.earth_share = 1.0 / (1.0 + self.emrat)
        self.jalpha, self.jomega = float(jpl.jalpha), float(jpl.jomega)
        # exact in binary: the epoch and the series start are half-integer Julian dates
        self._base_days = T0_JD_TDB - self.jalpha
        self.span = ((self.jalpha - T0_JD_TDB) * DAY, (self.jomega - T0_JD_TDB) * DAY)
        self._series = {}

    def _into(self, name, days, sub, factor, out, b):
        coef = self._series.get(name)
        if coef is None:
            coef = self._series[name] = np.ascontiguousarray(self._jpl.load(name), dtype=float)
        dps = (self.jomega - self.jalpha) / coef.shape[0]
        _series_into_serial(coef, dps, self._base_days, days, 1e3, sub, factor, out, b)

    def positions_tb(self, names, t):
        """Geocentric positions (n_t, n_body, 3) [m] (time-major layout for the integrator)."""
        names = _check_names(names)
        t = np.atleast_1d(np.asarray(t, dtype=float))
        self.check_span(t)
        days = t / DAY
        zero = np.zeros((t.size, 3))
        moon = np.empty((t.size, 1, 3))
        self._into("moon", days, zero, 0.0, moon, 0)  # geocentric Moon
        earth = np.empty((t.size, 1, 3))  # Earth w.r.t. the solar-system barycentre: EMB - Moon / (1 + EMRAT)
        self._into("earthmoon", days, moon[:, 0], self.earth_share, earth, 0)
        out = np.empty((t.size, len(names), 3))
        for b, n in enumerate(names):
            if n == "moon":
                out[:, b] = moon[:, 0]
            else:
                self._into(n, days, earth[:, 0], 1.0, out, b)
        return out

    def positions(self, names, t):
        return np.moveaxis(self.positions_tb(names, t), 0, 2)


class SPKEphemeris(Ephemeris):
    """Any SPK ``.bsp`` file, read with ``jplephem.spk.SPK``; GM values from DE421 unless ``gm`` given."""

    def __init__(self, path, gm=None):
        from jplephem.spk import SPK

        from orbits.base.validate import MAX_SPK_BYTES, regular_input

        path = regular_input(path, "SPK file", MAX_SPK_BYTES, missing_ok=True)  # not a FIFO, device, folder, loop
        try:
            self._kernel = SPK.open(str(path))
        except (OSError, ValueError) as exc:
            raise InputError(f"cannot read SPK file {path}: {exc}") from None
        self.name = str(path).rsplit("/", 1)[-1]
        self.source = f"SPK file {path} (jplephem.spk)"
        base = default_ephemeris()
        self.gm = dict(gm) if gm is not None else dict(base.gm)
        self.gm_earth = base.gm_earth
        self._segments = {}
        for seg in self._kernel.segments:
            self._segments.setdefault(seg.target, []).append(seg)
        lo, hi = -np.inf, np.inf
        for body in ("earth",) + BODIES:
            for seg in self._chain(body, strict=False):
                lo = max(lo, (seg.start_jd - T0_JD_TDB) * DAY)
                hi = min(hi, (seg.end_jd - T0_JD_TDB) * DAY)
        self.span = (lo, hi)

    def close(self):
        """Close the SPK file (also done when the object is garbage-collected)."""
        kernel = getattr(self, "_kernel", None)
        if kernel is not None:
            kernel.close()
            self._kernel = None

    def __del__(self):
        self.close()

    def _chain(self, body, strict=True):
        """Segments linking the solar-system barycentre (0) to ``body``, target first."""
        target = _NAIF[body]
        chain = []
        while target != 0:
            segs = self._segments.get(target)
            if not segs:
                if strict:
                    raise InputError(f"SPK file {self.name} has no segment for NAIF id {target} (needed for {body})")
                return []
            chain.append(segs[0])
            target = segs[0].center
        return chain

    def _bary(self, body, days):
        out = np.zeros((3, days.size))
        for seg in self._chain(body):
            out += np.asarray(seg.compute(T0_JD_TDB, days))[:3].reshape(3, -1)
        return 1e3 * out

    def positions(self, names, t):
        names = _check_names(names)
        t = np.atleast_1d(np.asarray(t, dtype=float))
        self.check_span(t)
        days = t / DAY
        earth = self._bary("earth", days)
        return np.stack([self._bary(n, days) - earth for n in names])


@functools.lru_cache(maxsize=1)
def default_ephemeris():
    """DE421 from the ``de421`` package (cached)."""
    import de421

    return PackageEphemeris(de421)


def load_ephemeris(spec=None, gm=None):
    """An :class:`Ephemeris`: None or "de421" -> the DE421 package; a path ending in .bsp -> that SPK file."""
    if spec is None or isinstance(spec, str) and spec.lower() == "de421":
        return default_ephemeris()
    if isinstance(spec, Ephemeris):
        return spec
    spec = str(spec)
    if not spec.lower().endswith(".bsp"):
        raise InputError(f"ephemeris {spec!r} not understood; allowed: 'de421' or a path to an SPK .bsp file")
    return SPKEphemeris(spec, gm=gm)
