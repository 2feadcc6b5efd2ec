"""Sensitivity of a TDI combination: GW response, secondary noise and ``S_h(f) = S_n(f) / R(f)``.

Everything is in the frequency domain, vectorised over frequencies, sky directions and combinations.

**One-way response**: the standard one-arm formula (Estabrook & Wahlquist 1975, GRG 6, 439; Tinto &
Dhurandhar, Living Rev. Rel. 8, 4, 2005, the section on the GW response; Vallisneri 2005, PRD 71, 022001).
A plane wave ``h_ij(t - k.x / c)`` travelling along the unit vector ``k`` (``k = -Omega``, Omega the
source's sky direction) changes the fractional frequency of the light of link l (emitter S_s at ``x_s``,
receiver S_r at ``x_r``, unit vector ``n = (x_r - x_s) / |x_r - x_s|`` from emitter to receiver, light
time ``L``) by

    y_l(t) = [Psi_l(t - L - k.x_s / c) - Psi_l(t - k.x_r / c)] / (2 (1 - k.n)),   Psi_l = n.h.n:

the wave adds ``dT = 1/2 int_0^L Psi(t_e + s (1 - k.n) - k.x_s / c) ds`` to the light time, and
``y = -d(dT)/dt``. The tests check it against a direct numeric integral along each photon path.

Fourier transforming, with ``h_ij = sum_A e^A_ij h_A`` (``e^+ = p p - q q``, ``e^x = p q + q p``, p, q, k
orthonormal) and ``x_r - x_s = c L n``, each polarisation A contributes ``F^A_l(f) h_A(f)`` with

    F^A_l(f) = -i pi f L (n.e^A.n) sinc(f L (1 - k.n)) exp(-i pi f [L + k.(x_s + x_r) / c])      (1)

(numpy's ``sinc(x) = sin(pi x) / (pi x)``; the form has no 0/0 where k = n). Positions are a snapshot of
the constellation at the anchor time (the ~10 s a combination spans move the spacecraft by < 30 km
relative to each other, a phase below 1e-3 rad at 1 Hz; a common translation is an overall phase).
Caveat: a combination that vanishes on static arms (``"vanishes"`` below; e.g. X16-4) responds on a real
orbit only through the arms' motion, at the order this snapshot neglects; its S_h there is not reliable.

**A combination** is the compiled loop's plan (:mod:`tdialgebra.evaluation.compile`, the same one that
gives Delta t): ``sum_k s_k y_{link_k}(t + offset_k)``, offset_k the exact offset of step k's reception
event from the anchor. In the frequency domain it multiplies each term by ``exp(2 pi i f offset_k)``, so
the combination is ``sum_l c_l(f) y_l(f)`` with the link coefficients

    c_l(f) = sum_{k: link_k = l} s_k exp(2 pi i f offset_k)                                        (2)

(:func:`plan_terms`; a y expression of :class:`tdialgebra.algebra.operators.Combination` gives the same
terms with static arms, :func:`combination_terms`).

**Sky- and polarisation-averaged response.** The response to an unpolarised wave averaged over the sky,

    R(f) = < |sum_l c_l F^+_l|^2 + |sum_l c_l F^x_l|^2 >_sky = c^H M(f) c,
    M_lm(f) = < sum_A conj(F^A_l) F^A_m >_sky,                                                    (3)

where the sum over the two polarisations is the analytic polarisation average (it is invariant under a
rotation psi of (p, q): (e^+, e^x) rotate by 2 psi); so R is twice the psi-averaged |F_+|^2 and the
long-wavelength equal-arm Michelson with 90 deg arms has R = 2/5 (3/10 at 60 deg; the normalisation of
Robson, Cornish & Liu 2019, CQG 36, 105011, and of Huang et al. 2020). The 6 x 6 matrix M is computed
once per geometry by a quadrature over a Fibonacci sphere of N equal-weight directions
(:func:`sky_directions`; default N = 3072, the pixel count of HEALPix nside 16); refinement shows its error
(tests: below 1% against N = 12288 and a Gauss-Legendre product rule; measured 1e-5 at N = 3072, 3e-5 at
N = 1000, for the paper's 20 loops at 200 frequencies 1e-4..1 Hz).

**X's transfer factor** (derivation). On equal static arms X = (1 - D^2)[(y31 + D y32) - (y21 + D y23)]
(D = one delay, ``z = exp(-2 pi i f L)``). In the long-wavelength limit each one-way term is
``y ~ -(L/2) dPsi/dt`` (expand (1) to first order in fL), a round trip ``y + D y' ~ -L dPsi/dt``, i.e.
``2 pi i f L Psi`` up to sign, and ``|1 - z^2|^2 = 4 sin^2(2 pi f L)``. With the Michelson's pattern
``F_M = (Psi_u - Psi_v) / 2`` per unit strain this gives ``|X|^2 = T_X(f) |F_M|^2`` with

    T_X(f) = 16 sin^2(2 pi f L) (2 pi f L)^2   ->   16 (2 pi f L)^4 = 16 (f / f*)^4,  f* = 1 / (2 pi L),   (4)

so ``R_X(f) / T_X(f) -> <|F_M|^2> = sin^2(60 deg) x 2/5 = 3/10`` for f << f* (tested to < 1%).

**Secondary noise.** Per link an optical-path noise (independent, PSD ``S_opt``) and the test-mass noise of
both ends, Doppler-transferred like any velocity: ``y_l ⊃ n_l.(d_s(t - L_l) - d_r(t))`` for test-mass
velocity noise ``d / c`` of the emitter (delayed by the light time) and of the receiver. Two models:

- ``test_mass="spacecraft"`` (default): one isotropic test mass per spacecraft, each Cartesian component of
  ``d / c`` with PSD ``S_accel``; the projections on the two arms at a spacecraft are correlated by
  ``n_l.n_m`` (1/2 at 60 deg). This is the model behind the paper's PSDs (Zhou et al. 2021, Eq. 22 and
  Sec. III A, from Armstrong, Estabrook & Tinto 1999, ApJ 527, 814): on equal arms it reproduces
  :func:`tdialgebra.evaluation.noise.secondary_psd` exactly for alpha, X, U, P, E and their
  second-generation splices (tested);
- ``test_mass="arm"``: one test mass per spacecraft per arm, moving along its arm (LISA's two optical
  benches; Estabrook, Tinto & Armstrong 2000, PRD 62, 042002): X then has
  ``[8 sin^2(4 pi f L) + 32 sin^2(2 pi f L)] S_accel``, the "4 S_a" of Huang et al. 2020 (PRD 102, 063021,
  Eq. 13); the paper's model gives 3/4 of that acceleration noise in X at low frequency.

Against Huang et al. 2020, Eq. 13 (per-arm test masses, their S_a (1 + 1e-4 Hz / f) and S_x): X's
equal-arm S_h agrees within 10% up to 0.8 f* (within 5e-4 below 1e-2 Hz); at f* itself Eq. 13 is 13.3% above
the exact S_h (ratio 1.133), because its response fit ``1 / (1 + 0.6 (f/f*)^2) = 0.625`` there is 11.75% below
X's exact ``R / T_X / 0.3 = 0.708`` (tested).

Both are ``S_n(f) = c^H N(f) c`` with the 6 x 6 link cross-spectral matrix

    N_lm(f) = S_opt(f) delta_lm + S_accel(f) sum_masses conj(a_lk) a_mk (n_l.n_m),                 (5)

``a_lk = exp(-2 pi i f L_l)`` if mass k is at l's emitter, ``-1`` if at its receiver, 0 otherwise.

**Near-null combinations keep their digits.** T (and every Sagnac-like combination) cancels to high order at
low frequency: its R is ``~(2 pi f L)^4`` below its single-link terms, so ``c^H M c`` in double precision is
wrong below ~1e-3 Hz. The module therefore never subtracts large numbers:

- each ``c_l`` (Eq. 2) is ``exp(i w o_0) [sum_k s_k + sum_k s_k (exp(i w (o_k - o_0)) - 1)]`` with the exact
  sum of the coefficients and ``exp(i t) - 1 = 2 i sin(t/2) exp(i t/2)`` (:func:`link_coefficients`);
- the two links a, a' of an arm share ``n.e.n`` (n -> -n), L and the midpoint phase of Eq. (1), so

      sum_l c_l F^A_l = -i pi f sum_arms L_a psi^A_a P_a [(c_a + c_a') + sigma(f L_a (1 - k.n_a)) c_a
                                                          + sigma(f L_a (1 + k.n_a)) c_a'],          (6)

  ``P_a = exp(-i pi f [L_a + k.(x_s + x_r) / c])``, ``sigma(x) = sinc(x) - 1`` (:func:`sinc_minus_one`, a
  series at small x), and ``c_a + c_a'`` one stable sum over both links' terms (:func:`arm_coefficients`):
  the cancellation between an arm's two directions happens analytically;
- R is the quadrature of ``|sum_l c_l F^A_l|^2`` per direction where the quadratic form over the nine terms of
  (6) would be ill-conditioned (:func:`sky_averaged_response`), and the quadratic form elsewhere;
- the noise is ``S_n = S_opt sum_l |c_l|^2 + S_accel sum_m |V_m|^2``, V_m = ``sum_l c_l a_lm n_l`` per test
  mass, which is Eq. (5) with each arm's two terms grouped as ``n_a [(c_a + c_a') + c_a (exp(-i w L_a) - 1)]``
  (:func:`noise_psd`)                                                                              (7).

Tests check R, S_n of T, zeta-like and catalog combinations against the same formulas (Eqs. 1, 2, 5) evaluated
with 50-digit arithmetic (mpmath) from 1e-5 Hz to 1 Hz.

**Response at one sky position** (:func:`direction_response`, :func:`direction_amplitudes`): a source at
ecliptic latitude and longitude (geocentric ecliptic J2000) with polarisation angle psi, the h+/hx basis of
:func:`source_frame` (``e_+ = p p^T - q q^T``, ``e_x = p q^T + q p^T``, k = -source direction), positions in
the geocentric equatorial ICRF-aligned frame of the orbit files; its sky mean is R of Eq. (3).

>>> geo = Geometry.nominal()
>>> f = np.array([1e-3, 1e-2])
>>> s = sensitivity_of(["->3'322' <-33'2'2"], geo, f)   # X
>>> bool(np.all(s["S_h"] > 0)) and s["S_h"].shape == (1, 2)
True
"""

import math
from dataclasses import dataclass, field

import numpy as np

from orbits.base.errors import InputError
from orbits.links import LINK_ENDS, LINKS, link_of
from tdialgebra.evaluation.compile import CompiledLoop, PolynomialArms, compile_loop

C_LIGHT = 299_792_458.0  # [m/s] exact (SI); repeated from orbits.constants (evaluation may not import it)
#: Nominal TianQin arm [m]: sqrt(3) x 1e5 km (Luo et al. 2016, CQG 33, 035010); orbits.constants.NOMINAL_ARM.
NOMINAL_ARM = math.sqrt(3.0) * 1e8
DEFAULT_SKY = 3072  # directions of the sky quadrature (HEALPix nside 16 has 3072 pixels)
DEFAULT_BAND = (1e-4, 1.0)  # [Hz]
DEFAULT_NFREQ = 200
TEST_MASS_MODELS = ("spacecraft", "arm")
#: Obliquity of the ecliptic at J2000 [rad], 84381.448 arcsec (repeated from orbits.constants.OBLIQUITY_J2000).
OBLIQUITY_J2000 = math.radians(84381.448 / 3600.0)
VANISHING = 1e-12
#: sky_averaged_response: the quadratic form is used where |d|^T |M9| |d| <= CONDITION_MAX x R (error <~ 1e-10)
CONDITION_MAX = 1e3  # relative size of c_l(f) below which a combination is identically zero (rounding: ~1e-16)


# --------------------------------------------------------------------------------------------------
# geometry


@dataclass(frozen=True)
class Geometry:
    """A snapshot of the constellation: spacecraft positions [m] and the light-time provider of the plan.

    Parameters
    ----------
    positions : (3, 3) array, row j - 1 is S_j [m]. Sky averages (R, S_n, S_h) do not depend on origin or
        frame; the response at a sky position (:func:`direction_response`) takes them in the geocentric
        equatorial ICRF-aligned frame of the orbit files (orbits.trajectory), origin the geocentre.
    provider : light-time provider (L(link, t) [s]) the combinations' plans are evaluated on; default the
        constant arms ``|x_r - x_s| / c`` of the snapshot.
    epoch : anchor time [s] at which the plan is evaluated (and the positions were taken).
    label : human-readable description.
    """

    positions: np.ndarray
    provider: object = None
    epoch: float = 0.0
    label: str = ""
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self):
        pos = np.asarray(self.positions, dtype=float)
        if pos.shape != (3, 3) or not np.all(np.isfinite(pos)):
            raise InputError(f"positions must be a finite (3, 3) array [m] (row j-1 = S_j), got shape {pos.shape}")
        object.__setattr__(self, "positions", pos)
        arms = {l: float(np.linalg.norm(self.receiver_position(l) - self.sender_position(l))) for l in LINKS}
        if min(arms.values()) <= 0:
            raise InputError("two spacecraft share a position: no constellation")
        if self.provider is None:
            object.__setattr__(self, "provider", PolynomialArms({l: d / C_LIGHT for l, d in arms.items()},
                                                                tc=float(self.epoch)))

    @classmethod
    def nominal(cls, arm=NOMINAL_ARM, normal=None):
        """The nominal equilateral triangle of side ``arm`` [m] centred on the origin (the geocentre).

        normal None: in the x-y plane, S1 on the x axis. normal (3,) (a direction in the geocentric equatorial
        frame, e.g. ``source_frame(lat, lon)[0]`` of RX J0806.3+1527 for TianQin): in the plane normal to it,
        S1 along ``a = (ecliptic north pole) x normal`` (normalised), S2, S3 at +120, +240 deg about the normal.
        """
        if not (arm > 0 and math.isfinite(arm)):
            raise InputError(f"arm {arm!r} must be a positive length [m]")
        r = arm / math.sqrt(3.0)
        ang = np.array([0.0, 2.0 * math.pi / 3.0, 4.0 * math.pi / 3.0])
        if normal is None:
            pos = np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros(3)], axis=1)
            return cls(pos, label=f"nominal equilateral, arm {arm:.6g} m")
        z = np.asarray(normal, dtype=float).reshape(3)
        z = z / np.linalg.norm(z)
        pole = ecliptic_to_equatorial(np.array([0.0, 0.0, 1.0]))
        a = np.cross(pole, z)
        if np.linalg.norm(a) < 1e-9:
            raise InputError("normal along the ecliptic pole: the in-plane orientation is undefined")
        a /= np.linalg.norm(a)
        b = np.cross(z, a)
        pos = r * (np.cos(ang)[:, None] * a[None] + np.sin(ang)[:, None] * b[None])
        return cls(pos, label=f"nominal equilateral, arm {arm:.6g} m, normal ({z[0]:.4f}, {z[1]:.4f}, {z[2]:.4f}) equatorial")

    def sender_position(self, link):
        return self.positions[LINK_ENDS[link][0] - 1]

    def receiver_position(self, link):
        return self.positions[LINK_ENDS[link][1] - 1]

    @property
    def unit_vectors(self):
        """(6, 3): unit vector of each link (:data:`LINKS` order), emitter -> receiver."""
        d = np.array([self.receiver_position(l) - self.sender_position(l) for l in LINKS])
        return d / np.linalg.norm(d, axis=1)[:, None]

    @property
    def geometric_light_times(self):
        """(6,): ``|x_r - x_s| / c`` [s] of each link in the snapshot."""
        d = np.array([self.receiver_position(l) - self.sender_position(l) for l in LINKS])
        return np.linalg.norm(d, axis=1) / C_LIGHT

    @property
    def light_times(self):
        """{link: L [s]} of the provider at the epoch."""
        t = np.array([float(self.epoch)])
        return {l: float(np.asarray(self.provider.L(l, t), dtype=float).ravel()[0]) for l in LINKS}


# --------------------------------------------------------------------------------------------------
# combinations as terms (sign, link, offset) and link coefficients c_l(f)


def plan_terms(loop, geometry, anchor=None):
    """Terms ``[(s_k, link_k, offset_k [s])]`` of a loop from its compiled plan at the geometry's epoch.

    ``loop``: anything :func:`tdialgebra.evaluation.compile.compile_loop` accepts (arrow string, Loop,
    catalog entry). offset_k is the exact offset of step k's reception event from the anchor (the plan's
    ``evaluate(..., return_events=True, offsets=True)``), so the response uses the plan that gives Delta t.
    """
    compiled = loop if isinstance(loop, CompiledLoop) else compile_loop(loop, anchor=anchor)
    _, events = compiled.evaluate(geometry.provider, np.array([float(geometry.epoch)]), return_events=True,
                                  offsets=True)
    terms = []
    for k, (link, s) in enumerate(compiled.steps):
        recv = k + 1 if s > 0 else k
        terms.append((float(s), link, float(events[recv, 0])))
    return terms


def combination_terms(combination, geometry):
    """Terms ``[(coefficient, link, offset [s])]`` of a y expression with the geometry's arms held constant.

    ``combination``: a :class:`tdialgebra.algebra.operators.Combination` or its text. For constant arms
    nested delays commute, so a word's offset is ``-sum`` of its delays' L plus its advancements' L.
    """
    from tdialgebra.algebra.operators import Combination, word_offset

    if isinstance(combination, str):
        combination = Combination.parse(combination)
    lt = geometry.light_times
    lvec = np.array([lt[l] for l in LINKS])
    terms = []
    for coeff, word, name in combination:
        try:
            c = float(coeff)
        except TypeError:
            raise InputError(f"coefficient {coeff} of {name} is not a number") from None
        terms.append((c, link_of(name), float(np.dot(word_offset(word), lvec))))
    return terms


def _stable_sum(pairs, w):
    """``sum_k s_k exp(i w o_k)`` for pairs (s_k, o_k [s]) and angular frequencies w (nf,), without cancellation.

    Summation by parts over the offsets in increasing order, with the partial sums ``S_j = s_1 + ... + s_j``
    (each exact to rounding, :func:`math.fsum`):

        sum_k s_k exp(i w o_k) = S_n exp(i w o_n) + sum_{j<n} S_j exp(i w o_{j+1}) [exp(i w (o_j - o_{j+1})) - 1],

    with ``exp(i t) - 1 = 2 i sin(t/2) exp(i t/2)`` formed analytically. The differences of neighbouring
    offsets are exact in floating point (Sterbenz: they are within a factor 2 of each other, or one is 0), the
    total S_n of a TDI combination's link (or arm) is 0, and where terms cancel their partial sum is exactly 0:
    a sum that vanishes to high order at low frequency keeps its relative precision instead of losing
    ``(w L)^p`` of it (e.g. an arm's two links of a Sagnac-like loop, whose offsets differ by the rounding of
    the light times: the result is then the exact sum for the given offsets).
    """
    out = np.zeros(w.size, dtype=complex)
    if not pairs:
        return out
    pairs = sorted(pairs, key=lambda t: t[1])
    partial = np.array([math.fsum(s for s, _ in pairs[:j + 1]) for j in range(len(pairs))])
    o = np.array([t[1] for t in pairs])
    keep = (partial[:-1] != 0.0) & (o[:-1] != o[1:])
    if keep.any():
        half = 0.5 * np.outer(o[:-1][keep] - o[1:][keep], w)  # (m, nf), exact differences times w / 2
        phase = half + np.outer(o[1:][keep], w)
        out += (2j * partial[:-1][keep]) @ (np.sin(half) * np.exp(1j * phase))
    if partial[-1] != 0.0:
        out += partial[-1] * np.exp(1j * w * o[-1])
    return out


def _grouped(terms):
    by_link = {l: [] for l in LINKS}
    for coeff, link, offset in terms:
        by_link[link].append((float(coeff), float(offset)))
    return by_link


def link_coefficients(terms, f):
    """``c_l(f)`` of Eq. (2): (6, nf) complex, links in :data:`LINKS` order, summed without cancellation
    (:func:`_stable_sum`)."""
    w = 2.0 * np.pi * _freq(f)
    by_link = _grouped(terms)
    return np.stack([_stable_sum(by_link[l], w) for l in LINKS])


def arm_coefficients(terms, f):
    """``c_a(f) + c_a'(f)`` for the three arms (links a and a' of :data:`LINKS`): (3, nf), as one stable sum
    over both links' terms (Eq. 6: the part of the response common to an arm's two directions)."""
    w = 2.0 * np.pi * _freq(f)
    by_link = _grouped(terms)
    return np.stack([_stable_sum(by_link[LINKS[a]] + by_link[LINKS[a + 3]], w) for a in range(3)])


# --------------------------------------------------------------------------------------------------
# response


def sky_directions(n=DEFAULT_SKY):
    """(n, 3) unit vectors of a Fibonacci sphere: equal-area, equal-weight quadrature points.

    Point i has ``z = 1 - (2 i + 1) / n`` and longitude ``i x golden angle`` (Gonzalez 2010, Math. Geosci.
    42, 49): the mean over the points of a smooth function converges to its sphere average.
    """
    n = int(n)
    if n < 12:
        raise InputError(f"sky quadrature needs at least 12 directions, got {n}")
    i = np.arange(n, dtype=float)
    z = 1.0 - (2.0 * i + 1.0) / n
    phi = i * math.pi * (3.0 - math.sqrt(5.0))
    s = np.sqrt(1.0 - z * z)
    return np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=1)


def polarisation_basis(k):
    """(p, q) for propagation directions k (n, 3): orthonormal, p x q = k."""
    k = np.asarray(k, dtype=float)
    ref = np.where(np.abs(k[:, 2:3]) < 0.9, np.array([[0.0, 0.0, 1.0]]), np.array([[1.0, 0.0, 0.0]]))
    p = np.cross(ref, k)
    p /= np.linalg.norm(p, axis=1)[:, None]
    q = np.cross(k, p)
    return p, q


def link_response(geometry, f, k):
    """F^A_l(f, k) of Eq. (1): (2, 6, nf, nk) complex (A = +, x; links in :data:`LINKS` order).

    f [Hz] (nf,), k (nk, 3) propagation directions (unit vectors).
    """
    f = _freq(f)
    k = np.asarray(k, dtype=float).reshape(-1, 3)
    n = geometry.unit_vectors  # (6, 3)
    L = geometry.geometric_light_times  # (6,)
    mid = np.array([geometry.sender_position(l) + geometry.receiver_position(l) for l in LINKS]) / C_LIGHT
    p, q = polarisation_basis(k)
    npk, nqk = n @ p.T, n @ q.T  # (6, nk)
    psi = np.stack([npk ** 2 - nqk ** 2, 2.0 * npk * nqk])  # (2, 6, nk)
    kn = n @ k.T  # (6, nk)
    kx = mid @ k.T  # (6, nk) [s]
    fl = f[None, :, None] * L[:, None, None]  # (6, nf, 1)
    amp = -1j * np.pi * fl * np.sinc(fl * (1.0 - kn[:, None, :]))
    phase = np.exp(-1j * np.pi * (fl + f[None, :, None] * kx[:, None, :]))
    return psi[:, :, None, :] * (amp * phase)[None]


def sinc_minus_one(x):
    """``sinc(x) - 1`` (numpy's ``sinc(x) = sin(pi x) / (pi x)``) without the cancellation of ``np.sinc(x) - 1``.

    Below |pi x| = 1/2 the Taylor series ``sum_{j>=1} (-1)^j (pi x)^(2j) / (2j + 1)!`` (eight terms, truncation
    below 1e-18 relative); above, ``np.sinc(x) - 1`` (which is then >= 0.04 in magnitude).
    """
    x = np.asarray(x, dtype=float)
    y2 = (np.pi * x) ** 2
    small = y2 < 0.25
    every = bool(small.all())
    ys = y2 if every else y2[small]
    series = np.zeros_like(ys)
    for j in range(8, 0, -1):  # Horner in y^2: -y^2/3! (1 - y^2/(4*5) (1 - y^2/(6*7) (...)))
        series = -ys / ((2 * j) * (2 * j + 1)) * (1.0 + series)
    if every:
        return series
    out = np.empty_like(y2)
    out[small] = series
    out[~small] = np.sinc(x[~small]) - 1.0
    return out


def _arm_parts(geometry, f, k, p=None, q=None):
    """The factors of Eq. (6): ``V^A_a = -i pi f L_a psi^A_a P_a`` (2, 3, nf, nk) complex and the real weights
    ``s_a = (1, sigma(f L_a (1 - k.n_a)), sigma(f L_a (1 + k.n_a)))`` (3, 3, nf, nk) of the arm's common part and
    of its links a, a'. p, q: polarisation basis (default :func:`polarisation_basis`)."""
    f = _freq(f)
    k = np.asarray(k, dtype=float).reshape(-1, 3)
    if p is None:
        p, q = polarisation_basis(k)
    n = geometry.unit_vectors[:3]  # (3, 3): link a of each arm; link a' has -n_a exactly
    L = geometry.geometric_light_times[:3]  # |x_r - x_s| / c, the same for both links of an arm
    mid = np.array([geometry.sender_position(l) + geometry.receiver_position(l) for l in LINKS[:3]]) / C_LIGHT
    npk, nqk = n @ p.T, n @ q.T  # (3, nk)
    psi = np.stack([npk ** 2 - nqk ** 2, 2.0 * npk * nqk])  # (2, 3, nk): the same for a and a' (n -> -n)
    kn = n @ k.T  # (3, nk)
    fl = f[None, :, None] * L[:, None, None]  # (3, nf, 1)
    base = -1j * np.pi * fl * np.exp(-1j * np.pi * (fl + f[None, :, None] * (mid @ k.T)[:, None, :]))  # (3, nf, nk)
    V = psi[:, :, None, :] * base[None]
    s = np.empty((3, 3) + base.shape[1:])
    s[:, 0] = 1.0
    s[:, 1] = sinc_minus_one(fl * (1.0 - kn[:, None, :]))
    s[:, 2] = sinc_minus_one(fl * (1.0 + kn[:, None, :]))
    return V, s


def _arm_basis(geometry, f, k, p=None, q=None):
    """The nine response functions ``B^A_{3a+j} = V^A_a s_aj`` of Eq. (6) (:func:`_arm_parts`): (2, 9, nf, nk)
    complex, index ``3 a + j`` for arm a (links a, a' of :data:`LINKS`) and j = 0 (the arm's common part,
    multiplies ``c_a + c_a'``), 1 (``sigma`` of link a, multiplies c_a), 2 (``sigma`` of link a', multiplies c_a')."""
    V, s = _arm_parts(geometry, f, k, p, q)
    return (V[:, :, None] * s[None]).reshape((2, 9) + V.shape[2:])


def response_coefficients(terms, f):
    """The nine coefficients of Eq. (6) of a combination's terms: (9, nf) complex, ``[c_a + c_a', c_a, c_a']`` for
    the arms a = 1, 2, 3 (:func:`arm_coefficients`, :func:`link_coefficients`)."""
    c = link_coefficients(terms, f)
    s = arm_coefficients(terms, f)
    return np.stack([v for a in range(3) for v in (s[a], c[a], c[a + 3])])


def arm_response_matrix(geometry, f, n_sky=DEFAULT_SKY, chunk=8):
    """``M9(f) = < sum_A conj(B^A_b) B^A_b' >_sky`` of the nine functions of Eq. (6): (nf, 9, 9) Hermitian, cached
    per geometry, frequencies and quadrature (the fast path of :func:`sky_averaged_response`)."""
    f = _freq(f)
    key = ("M9", f.tobytes(), int(n_sky))
    if key not in geometry._cache:
        k = sky_directions(n_sky)
        out = np.empty((f.size, 9, 9), dtype=complex)
        for lo in range(0, f.size, chunk):
            sl = slice(lo, lo + chunk)
            V, s = _arm_parts(geometry, f[sl], k)  # (2, 3, nc, nk), (3, 3, nc, nk)
            for a in range(3):
                for b in range(a, 3):
                    # sum_A conj(V_a) V_b, then the real weights: 9x fewer operations than the 9 x 9 complex product
                    W = np.einsum("afk,afk->fk", V[:, a].conj(), V[:, b])
                    blk = (np.einsum("fk,jfk,ifk->fji", W.real, s[a], s[b])
                           + 1j * np.einsum("fk,jfk,ifk->fji", W.imag, s[a], s[b])) / k.shape[0]
                    out[sl, 3 * a:3 * a + 3, 3 * b:3 * b + 3] = blk
                    if b != a:
                        out[sl, 3 * b:3 * b + 3, 3 * a:3 * a + 3] = blk.conj().transpose(0, 2, 1)
        geometry._cache[key] = out
    return geometry._cache[key]


def sky_averaged_response(coeffs, geometry, f, n_sky=DEFAULT_SKY, condition=CONDITION_MAX, skip=None,
                          max_elements=4_000_000):
    """R(f) of Eq. (3) for coefficient arrays (n, 9, nf) (:func:`response_coefficients`): (n, nf).

    Fast path: the quadratic form ``d^H M9 d`` (:func:`arm_response_matrix`). Its rounding error is about
    ``eps sqrt(N_sky) |d|^T |M9| |d|``; where that bound exceeds ``R / condition``'s share (a near-null
    combination at low frequency: T's R is O((fL)^6) while its terms are O((fL)^4)), the amplitude
    ``G^A(f, k)`` of Eq. (6) is formed for every direction of the quadrature instead and
    ``R = mean_k sum_A |G^A|^2``, which keeps its digits (relative error ~1e-15 down to 1e-5 Hz, tested
    against a 50-digit evaluation). Both are the same quadrature of the same formula. With the arm grouping of
    Eq. (6) the quadratic form is already well conditioned for T and the zeta-like loops on equal or unequal
    static arms (bound / R <= 3.4 for every catalog entry on the nominal triangle); the per-direction path is
    the safeguard. ``skip`` (n,) bool: rows never recomputed (e.g. combinations known to vanish).
    """
    f = _freq(f)
    coeffs = np.asarray(coeffs)
    M = arm_response_matrix(geometry, f, n_sky)
    R = np.einsum("nbf,fbc,ncf->nf", coeffs.conj(), M, coeffs).real
    bound = np.einsum("nbf,fbc,ncf->nf", np.abs(coeffs), np.abs(M), np.abs(coeffs))
    bad = ~(R * condition > bound)
    if skip is not None:
        bad[np.asarray(skip, dtype=bool)] = False
    if not bad.any():
        return R
    k = sky_directions(n_sky)
    nk = k.shape[0]
    cols = np.flatnonzero(bad.any(axis=0))
    for lo in range(0, cols.size, 64):
        js = cols[lo:lo + 64]
        rows = np.flatnonzero(bad[:, js].any(axis=1))
        step = max(1, min(int(max_elements // max(1, 2 * nk * rows.size)), int(max_elements // (18 * nk))))
        for jlo in range(0, js.size, step):
            jj = js[jlo:jlo + step]
            B = _arm_basis(geometry, f[jj], k)  # (2, 9, nc, nk)
            G = np.einsum("abfk,nbf->nfak", B, coeffs[np.ix_(rows, np.arange(9), jj)])  # (n_rows, nc, 2, nk)
            R[np.ix_(rows, jj)] = (G.real ** 2 + G.imag ** 2).sum(axis=(2, 3)) / nk
    return R


# --------------------------------------------------------------------------------------------------
# the response at one sky position


def ecliptic_to_equatorial(v):
    """Vectors (..., 3) from the geocentric ecliptic frame of J2000 to the geocentric equatorial frame aligned
    with the ICRF (the orbit files' frame, docs/design.md "Time, units, frames"): the rotation R_x(-eps) about the
    equinox, eps = :data:`OBLIQUITY_J2000` (as :func:`orbits.constellation.ecliptic_to_equatorial`)."""
    v = np.asarray(v, dtype=float)
    c, s = math.cos(OBLIQUITY_J2000), math.sin(OBLIQUITY_J2000)
    return np.stack([v[..., 0], c * v[..., 1] - s * v[..., 2], s * v[..., 1] + c * v[..., 2]], axis=-1)


def source_frame(lat, lon, psi=0.0):
    """Source direction, propagation direction and polarisation basis of a plane wave, in the geocentric
    equatorial (ICRF-aligned) frame of :class:`Geometry` positions: ``(omega, k, p, q)``, each (..., 3).

    lat, lon : the source's ecliptic latitude beta and longitude lambda [rad], geocentric ecliptic frame of
    J2000 (the frame of the paper's elements; docs/design.md); psi : polarisation angle [rad]; scalars or arrays
    (broadcast). ``omega = (cos beta cos lambda, cos beta sin lambda, sin beta)`` points to the source; the wave
    travels along ``k = -omega``. In the ecliptic frame ``u = (sin lambda, -cos lambda, 0)``,
    ``v = (-sin beta cos lambda, -sin beta sin lambda, cos beta)`` (u x v = k: LISA GW Response's
    construction, there from equatorial ra, dec), and ``p = cos psi u + sin psi v``,
    ``q = -sin psi u + cos psi v`` (p x q = k, as :func:`polarisation_basis`), so that
    ``e_+ = p p^T - q q^T = cos 2psi (u u - v v) + sin 2psi (u v + v u)`` and ``e_x = p q^T + q p^T``: a
    source-frame (h+, hx) enters as LISA GW Response's ``hplus = h+ cos 2psi - hx sin 2psi``,
    ``hcross = h+ sin 2psi + hx cos 2psi`` in the (u, v) basis. All four vectors are then rotated to the
    equatorial frame (:func:`ecliptic_to_equatorial`). LISA GW Response 3.x builds u, v from the equatorial
    (ra, dec), so its psi differs from this one by the angle between the ecliptic and equatorial meridians at
    the source.
    """
    lat, lon, psi = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (lat, lon, psi)))
    if not (np.all(np.isfinite(lat)) and np.all(np.isfinite(lon)) and np.all(np.isfinite(psi))) \
            or np.any(np.abs(lat) > math.pi / 2 + 1e-12):
        raise InputError("sky position: lat, lon, psi [rad] must be finite, |lat| <= pi/2")
    cb, sb, cl, sl = np.cos(lat), np.sin(lat), np.cos(lon), np.sin(lon)
    omega = np.stack([cb * cl, cb * sl, sb], axis=-1)
    u = np.stack([sl, -cl, np.zeros_like(sl)], axis=-1)
    v = np.stack([-sb * cl, -sb * sl, cb], axis=-1)
    cp, sp = np.cos(psi)[..., None], np.sin(psi)[..., None]
    p, q = cp * u + sp * v, -sp * u + cp * v
    omega, p, q = (ecliptic_to_equatorial(x) for x in (omega, p, q))
    return omega, -omega, p, q


def direction_amplitudes(item, geometry, f, lat, lon, psi=0.0):
    """The transfer functions ``(F_+(f), F_x(f))`` of a combination for a wave from one sky position:
    (2, nf) complex, or (2, nf, m) for arrays of m positions.

    A plane wave from ecliptic (lat, lon) [rad] with strain ``h_ij = e^+_ij h_+ + e^x_ij h_x`` in the basis of
    :func:`source_frame` (polarisation angle psi [rad]) gives the combination's output (fractional frequency)
    ``TDI(f) = F_+(f) h_+(f) + F_x(f) h_x(f)``, with ``F_A = sum_l c_l(f) F^A_l(f, k)`` (Eqs. 1, 2, formed as
    Eq. 6, which keeps the digits of near-null combinations). Phases refer to the combination's anchor event
    and to the geometry's origin (the wave is ``h(t - k.x / c)`` at position x). item: see :func:`terms_of`.
    Dimensionless (per unit strain).
    """
    f = _freq(f)
    scalar = np.ndim(lat) == 0 and np.ndim(lon) == 0 and np.ndim(psi) == 0
    _, k, p, q = source_frame(lat, lon, psi)
    B = _arm_basis(geometry, f, k.reshape(-1, 3), p.reshape(-1, 3), q.reshape(-1, 3))  # (2, 9, nf, m)
    coeffs = response_coefficients(terms_of(item, geometry), f)  # (9, nf)
    F = np.einsum("abfk,bf->afk", B, coeffs)
    return F[..., 0] if scalar else F


def direction_response(item, geometry, f, lat, lon, psi=None):
    """Response R(f) of a combination to a wave from one sky position (dimensionless): (nf,), or (nf, m) for
    arrays of m positions.

    lat, lon : ecliptic latitude and longitude of the source [rad] (geocentric ecliptic J2000; the geometry's
    positions are in the geocentric equatorial ICRF-aligned frame; conventions in :func:`source_frame`).
    psi : polarisation angle [rad], or None.

    - ``psi=None``: ``R = |F_+|^2 + |F_x|^2`` (:func:`direction_amplitudes`), which does not depend on psi: the
      polarisation average, in the normalisation of the sky-averaged R of Eq. (3) (whose sky mean it is), so
      ``S_h = S_n / R`` is the sensitivity at that position to an unpolarised wave (or averaged over psi).
    - psi given: ``R = 2 |F_+(psi)|^2``, the response to a wave linearly polarised along e_+(psi), in the same
      normalisation (its mean over psi is the psi=None value).
    """
    if psi is None:
        F = direction_amplitudes(item, geometry, f, lat, lon, 0.0)
        return (F.real ** 2 + F.imag ** 2).sum(axis=0)
    F = direction_amplitudes(item, geometry, f, lat, lon, psi)[0]
    return 2.0 * (F.real ** 2 + F.imag ** 2)


def response_matrix(geometry, f, n_sky=DEFAULT_SKY, chunk=16):
    """M(f) of Eq. (3): (nf, 6, 6) Hermitian, the sky-averaged link cross-response, N = n_sky directions.

    ``c^H M c`` (:func:`quadratic_form`) loses ``(2 pi f L)^4`` of its digits for a near-null combination
    (e.g. T) at low frequency; :func:`sensitivity_of` uses :func:`sky_averaged_response` instead.
    """
    f = _freq(f)
    key = ("M", f.tobytes(), int(n_sky))
    if key in geometry._cache:
        return geometry._cache[key]
    k = sky_directions(n_sky)
    out = np.empty((f.size, 6, 6), dtype=complex)
    for lo in range(0, f.size, chunk):
        F = link_response(geometry, f[lo:lo + chunk], k)  # (2, 6, nc, nk)
        out[lo:lo + chunk] = np.einsum("alfk,amfk->flm", F.conj(), F) / k.shape[0]
    geometry._cache[key] = out
    return out


def quadratic_form(c, matrix):
    """``Re(c^H A c)`` for c (..., 6, nf) and A (nf, 6, 6): (..., nf)."""
    return np.einsum("...lf,flm,...mf->...f", c.conj(), matrix, c).real


# --------------------------------------------------------------------------------------------------
# secondary noise


def noise_matrix(geometry, f, model=None, test_mass="spacecraft"):
    """N(f) of Eq. (5): (nf, 6, 6) link cross-spectral matrix [1/Hz] of the secondary noise.

    model: anything with ``s_accel(f)`` and ``s_opt(f)`` [1/Hz] (fractional frequency); default
    :data:`tdialgebra.evaluation.noise.PAPER_MODEL`. test_mass: "spacecraft" (the paper's model) or "arm".
    """
    from tdialgebra.evaluation.noise import PAPER_MODEL

    model = PAPER_MODEL if model is None else model
    if test_mass not in TEST_MASS_MODELS:
        raise InputError(f"test-mass model {test_mass!r}: choose one of {', '.join(TEST_MASS_MODELS)}")
    f = _freq(f)
    n = geometry.unit_vectors
    L = geometry.light_times
    dots = n @ n.T  # (6, 6)
    masses = {}
    for li, l in enumerate(LINKS):
        s, r = LINK_ENDS[l]
        key_s, key_r = (s, None), (r, None)
        if test_mass == "arm":
            key_s, key_r = (s, l[0]), (r, l[0])
        masses.setdefault(key_s, {})[li] = np.exp(-2j * np.pi * f * L[l])
        masses.setdefault(key_r, {})[li] = -np.ones(f.size)
    acc = np.zeros((f.size, 6, 6), dtype=complex)
    for coeffs in masses.values():
        for a, ca in coeffs.items():
            for b, cb in coeffs.items():
                acc[:, a, b] += ca.conj() * cb * dots[a, b]
    out = acc * np.asarray(model.s_accel(f), dtype=float)[:, None, None]
    out += np.asarray(model.s_opt(f), dtype=float)[:, None, None] * np.eye(6)[None]
    return out


def _test_mass_amplitudes(c, arms, geometry, f, test_mass):
    """``sum_masses |V_m|^2`` of Eq. (7) for link coefficients c (n, 6, nf) and arm sums (n, 3, nf): (n, nf)."""
    w = 2.0 * np.pi * f
    n = geometry.unit_vectors[:3]
    lt = geometry.light_times
    u = {}  # (spacecraft, arm) -> u (n, nf), the mass's amplitude along the arm's n_a
    for a in range(3):
        la, lb = LINKS[a], LINKS[a + 3]
        x, y = LINK_ENDS[la]  # link a: S_x -> S_y; link a': S_y -> S_x
        em1_a = -2j * np.sin(0.5 * w * lt[la]) * np.exp(-0.5j * w * lt[la])  # exp(-i w L) - 1
        em1_b = -2j * np.sin(0.5 * w * lt[lb]) * np.exp(-0.5j * w * lt[lb])
        u[(x, a)] = arms[:, a] + c[:, a] * em1_a
        u[(y, a)] = -(arms[:, a] + c[:, a + 3] * em1_b)
    if test_mass == "arm":
        return sum(z.real ** 2 + z.imag ** 2 for z in u.values())
    total = 0.0
    for sc in (1, 2, 3):
        here = [(a, z) for (s, a), z in u.items() if s == sc]
        for a, za in here:
            for b, zb in here:
                total = total + (za.conj() * zb).real * float(n[a] @ n[b])
    return total


def _noise_psd(c, arms, geometry, f, model=None, test_mass="spacecraft"):
    """S_n of Eq. (7) for link coefficients (n, 6, nf) and arm sums (n, 3, nf): (n, nf) [1/Hz]."""
    from tdialgebra.evaluation.noise import PAPER_MODEL

    model = PAPER_MODEL if model is None else model
    if test_mass not in TEST_MASS_MODELS:
        raise InputError(f"test-mass model {test_mass!r}: choose one of {', '.join(TEST_MASS_MODELS)}")
    f = _freq(f)
    opt = np.asarray(model.s_opt(f), dtype=float) * (c.real ** 2 + c.imag ** 2).sum(axis=1)
    return opt + np.asarray(model.s_accel(f), dtype=float) * _test_mass_amplitudes(c, arms, geometry, f, test_mass)


def noise_psd(item, geometry, f, model=None, test_mass="spacecraft"):
    """One-sided PSD S_n(f) [1/Hz] of a combination's secondary noise (fractional frequency): (nf,).

    ``S_n = c^H N(f) c`` of Eq. (5), evaluated as Eq. (7) (optical noise ``S_opt sum_l |c_l|^2`` plus each test
    mass's ``S_accel |V_m|^2``) so that near-null combinations keep their digits. item: see :func:`terms_of`;
    model: anything with ``s_accel(f)``, ``s_opt(f)`` [1/Hz] (default the paper's,
    :data:`tdialgebra.evaluation.noise.PAPER_MODEL`); test_mass: "spacecraft" (the paper's) or "arm".
    """
    f = _freq(f)
    terms = terms_of(item, geometry)
    c = link_coefficients(terms, f)[None]
    arms = arm_coefficients(terms, f)[None]
    return _noise_psd(c, arms, geometry, f, model, test_mass)[0]


# --------------------------------------------------------------------------------------------------
# the whole computation, vectorised over combinations


def terms_of(item, geometry):
    """Terms of a loop (arrow string, Loop, CompiledLoop), a catalog entry (its loop and anchor, or its
    ``y`` when it has no loop), a :class:`Combination`, or an explicit term list."""
    if isinstance(item, list):
        return item
    if isinstance(item, dict):
        if item.get("loop") is not None:
            return plan_terms(item["loop"], geometry, anchor=item.get("anchor"))
        if item.get("y"):
            return combination_terms(item["y"], geometry)
        raise InputError(f"entry {item.get('name')!r} has neither a loop nor a y expression")
    if type(item).__name__ == "Combination":
        return combination_terms(item, geometry)
    return plan_terms(item, geometry)


def sensitivity_of(items, geometry, f, model=None, test_mass="spacecraft", n_sky=DEFAULT_SKY):
    """Response R(f), secondary noise S_n(f) [1/Hz] and sensitivity S_h = S_n / R [1/Hz] of many combinations.

    items : list of loops / entries / combinations (see :func:`terms_of`); f : frequencies [Hz].
    Returns ``{"f", "R", "S_n", "S_h"}`` with arrays (len(items), nf), and ``"vanishes"`` (len(items),):
    True where the combination is identically zero on this geometry (every ``|c_l(f)|`` below
    :data:`VANISHING` x the sum of its ``|coefficients|``; on equal static arms 15 catalog loops are, e.g.
    X16-4: their y expression cancels as a polynomial in one commuting delay). Such a combination has
    neither signal nor noise there: R = S_n = 0 and S_h = nan.
    """
    f = _freq(f)
    terms = [terms_of(it, geometry) for it in items]
    c = np.stack([link_coefficients(t, f) for t in terms])  # (n, 6, nf)
    arms = np.stack([arm_coefficients(t, f) for t in terms])  # (n, 3, nf)
    coeffs = np.stack([v for a in range(3) for v in (arms[:, a], c[:, a], c[:, a + 3])], axis=1)  # (n, 9, nf)
    scale = np.array([sum(abs(t[0]) for t in tt) for tt in terms])
    vanishes = np.max(np.abs(c), axis=(1, 2)) <= VANISHING * scale
    R = sky_averaged_response(coeffs, geometry, f, n_sky, skip=vanishes)
    S_n = _noise_psd(c, arms, geometry, f, model, test_mass)
    R[vanishes], S_n[vanishes] = 0.0, 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        S_h = np.where(R > 0, S_n / np.where(R > 0, R, 1.0), np.inf)
    S_h[vanishes] = np.nan
    return {"f": f, "R": R, "S_n": S_n, "S_h": S_h, "vanishes": vanishes}


def frequency_grid(band=DEFAULT_BAND, n=DEFAULT_NFREQ):
    """n log-spaced frequencies [Hz] over ``band``."""
    lo, hi = (float(x) for x in band)
    if not (0 < lo < hi and math.isfinite(hi)):
        raise InputError(f"band must be (f_lo, f_hi) with 0 < f_lo < f_hi [Hz], got {band!r}")
    if int(n) < 2:
        raise InputError(f"need at least 2 frequencies, got {n!r}")
    return np.logspace(math.log10(lo), math.log10(hi), int(n))


# --------------------------------------------------------------------------------------------------
# references


def x_transfer_factor(f, L=NOMINAL_ARM / C_LIGHT):
    """T_X(f) of Eq. (4): ``16 sin^2(2 pi f L) (2 pi f L)^2``; ``R_X / T_X -> 3/10`` for f << 1 / (2 pi L)."""
    f = _freq(f)
    x = 2.0 * np.pi * f * L
    return 16.0 * np.sin(x) ** 2 * x ** 2


def huang2020_sensitivity(f, arm=NOMINAL_ARM, s_a=1e-30, s_x=1e-24):
    """TianQin's analytic sensitivity [1/Hz] (Huang et al. 2020, PRD 102, 063021, Eq. 13):

    ``S_N = 10 / (3 L^2) [4 S_a / (2 pi f)^4 (1 + 1e-4 Hz / f) + S_x] [1 + 0.6 (f / f*)^2]``, f* = c / (2 pi L),
    S_a [m^2 s^-4 / Hz], S_x [m^2 / Hz], L [m].
    """
    f = _freq(f)
    fstar = C_LIGHT / (2.0 * np.pi * arm)
    return (10.0 / (3.0 * arm ** 2) * (4.0 * s_a / (2.0 * np.pi * f) ** 4 * (1.0 + 1e-4 / f) + s_x)
            * (1.0 + 0.6 * (f / fstar) ** 2))


@dataclass(frozen=True)
class Huang2020Noise:
    """Per-link noise of Huang et al. 2020, Eq. 13 in fractional frequency: ``S_a (1 + 1e-4 Hz / f)`` and S_x.

    s_accel = S_a (1 + 1e-4/f) / (2 pi f c)^2, s_opt = (2 pi f)^2 S_x / c^2 (derivation as in
    :mod:`tdialgebra.evaluation.noise`), with S_a = 1e-30 m^2 s^-4/Hz, S_x = 1e-24 m^2/Hz.
    """

    s_a: float = 1e-30
    s_x: float = 1e-24

    def s_accel(self, f):
        f = _freq(f)
        return self.s_a * (1.0 + 1e-4 / f) / (2.0 * np.pi * f * C_LIGHT) ** 2

    def s_opt(self, f):
        f = _freq(f)
        return (2.0 * np.pi * f) ** 2 * self.s_x / C_LIGHT ** 2


def _freq(f):
    f = np.atleast_1d(np.asarray(f, dtype=float))
    if f.ndim != 1 or f.size == 0 or np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise InputError("frequencies must be a non-empty 1-d array of finite values > 0 [Hz]")
    return f
