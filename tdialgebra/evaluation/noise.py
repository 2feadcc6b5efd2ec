"""Secondary-noise PSDs, residual laser noise and the Delta t each TDI combination needs.

Zhou et al. 2021, PRD 103, 103026, Sec. III: a combination whose two interfering beams differ in
duration by ``dt`` leaves the laser noise ``|dC(f)|^2 = 4 pi^2 f^2 |C|^2 dt^2`` (Eq. 13, the derivative
theorem of the Fourier transform applied to ``C(t) - C(t - dt)``); it is *effective* where this is at or
below the combination's secondary-noise PSD ``S(f)``. The required time difference is therefore

    dt_req(f) = sqrt(S(f) / (4 pi^2 f^2 |C|^2)).

Single-link noises (Sec. III A; Armstrong, Estabrook & Tinto 1999, ApJ 527, 814) are derived here from
their amplitude spectra rather than copied:

- acceleration noise ``a`` [m s^-2/sqrt(Hz)] moves a test mass by a velocity ``a / (2 pi f)``, a
  fractional frequency ``a / (2 pi f c)``: ``S_y^accel = (a / (2 pi c))^2 f^-2``; with
  ``a = 1e-15`` this is 2.818e-49 (f/1 Hz)^-2 /Hz (paper: 2.8e-49);
- optical-path noise ``x`` [m/sqrt(Hz)] is a phase; its time derivative over ``c`` is a fractional
  frequency: ``S_y^opt = (2 pi x / c)^2 f^2``; with ``x = 1 pm`` this is 4.393e-40 (f/1 Hz)^2 /Hz
  (paper: 4.4e-40);
- laser noise ``10 Hz/sqrt(Hz)`` at the Nd:YAG frequency ``c / 1064 nm = 2.818e14 Hz`` is a fractional
  ``|C|^2 = (10 / 2.818e14)^2 = 1.260e-27 /Hz`` (paper: 1.26e-27).

The first-generation PSDs are the paper's Sec. III A (alpha) and Eqs. (14)-(17) (X, U, P, E = P), with the
nominal equal arm ``L = sqrt(3) x 1e5 km / c = 0.5778 s``. Second generation (Sec. III B, citing Krolak,
Tinto & Vallisneri 2004, PRD 70, 022003): ``S_alpha12 = 4 sin^2(3 pi f L) S_alpha`` and
``S_X16 = 4 sin^2(4 pi f L) S_X``.

Documented choice for U16, P16 and E16 (the paper gives none): a second-generation combination made by
splicing a first-generation loop A with its reversal is, in the static equal-arm limit, ``A - D^m A`` up to
sign and an overall delay, so its secondary noise is ``|1 - exp(-2 pi i f m L)|^2 S_A = 4 sin^2(pi f m L) S_A``.
:func:`splice_factor` finds ``m`` from the loops themselves by dividing, link by link, the equal-arm delay
polynomials of the second-generation loop by those of its first-generation parent; it returns m = 3 for
alpha12-1 and m = 4 for X16-1, the paper's two factors. :data:`FAMILY_SPLICE_DELAY` is the per-family default
when no loop is at hand: the factor of the paper's
``-1`` member of each family (alpha12-1: 3 and X16-1: 4, the paper's two; U16-1, P16-1, E16-1: 1). The
members differ: from the paper's printed loops, alpha12-2/-3 give m = 1, X16-2/-3 m = 2, U16-2/-3 m = 2/3,
P16-2/-3 m = 1/2, E16-2 m = 1 and E16-3 m = 2 (E16-3 read with its sixth arrow as a backward step, a typo in
the printed loop, which otherwise does not close). A smaller m means less secondary noise at low f, hence
a stricter requirement, so pass the loop (``splice_delay=splice_factor(...)[0]``) whenever it is known.

>>> round(required_dt_minimum("alpha")[0], 9)
2.3e-07
"""

import math
from dataclasses import dataclass

import numpy as np

from orbits.base.errors import InputError

C_LIGHT = 299_792_458.0  # [m/s] exact (SI); evaluation uses only orbits.base.errors/links, so it is repeated here.

# Paper, Sec. III A (and Armstrong, Estabrook & Tinto 1999): the printed coefficients, for comparison only.
PAPER_S_ACCEL = 2.8e-49  # [1/Hz] at f = 1 Hz, times (f/1 Hz)^-2
PAPER_S_OPT = 4.4e-40  # [1/Hz] at f = 1 Hz, times (f/1 Hz)^2
PAPER_C2 = 1.26e-27  # [1/Hz] fractional laser frequency noise |C|^2
PAPER_DT_ALPHA = 2.3e-7  # [s] required dt of alpha (Sec. III A)

FIRST_GENERATION = ("alpha", "X", "U", "P", "E")
SECOND_GENERATION = ("alpha12", "X16", "U16", "P16", "E16")
# Cyclic relabellings 1->2->3->1 share their family's PSD (the model is symmetric in the satellites).
FAMILY_ALIASES = {
    "alpha": "alpha", "beta": "alpha", "gamma": "alpha",
    "X": "X", "Y": "X", "Z": "X",
    "U": "U", "V": "U", "W": "U",
    "P": "P", "Q": "P", "R": "P",
    "E": "E", "F": "E", "G": "E",
}
# Splice delay m [in units of L] of the second-generation family (module docstring).
FAMILY_SPLICE_DELAY = {"alpha": 3, "X": 4, "U": 1, "P": 1, "E": 1}

# Band over which the minimum required dt is taken [Hz]: TianQin's band, stopped below the first
# transfer-function null of X at f = 1/(2L) = 0.87 Hz, where every requirement dips to zero.
DEFAULT_BAND = (1e-4, 1e-1)


@dataclass(frozen=True)
class NoiseModel:
    """Single-link noise levels and the nominal arm (defaults: TianQin, Zhou et al. 2021, Sec. III A).

    accel_asd [m s^-2/sqrt(Hz)], optical_asd [m/sqrt(Hz)], laser_asd [Hz/sqrt(Hz)],
    wavelength [m], arm [m] (the nominal arm sqrt(3) x 1e5 km; Luo et al. 2016, CQG 33, 035010).
    The coefficients are derived from these; ``printed=True`` uses the paper's rounded 2.8e-49, 4.4e-40
    and 1.26e-27 instead (:data:`PRINTED_MODEL`).
    """

    accel_asd: float = 1e-15
    optical_asd: float = 1e-12
    laser_asd: float = 10.0
    wavelength: float = 1064e-9
    arm: float = math.sqrt(3.0) * 1e8
    printed: bool = False

    @property
    def L(self):
        """Nominal one-way light time [s]."""
        return self.arm / C_LIGHT

    @property
    def s_accel_coefficient(self):
        """``S_y^accel`` at 1 Hz [1/Hz]: ``(a / (2 pi c))^2``."""
        if self.printed:
            return PAPER_S_ACCEL
        return (self.accel_asd / (2.0 * math.pi * C_LIGHT)) ** 2

    @property
    def s_opt_coefficient(self):
        """``S_y^opt`` at 1 Hz [1/Hz]: ``(2 pi x / c)^2``."""
        if self.printed:
            return PAPER_S_OPT
        return (2.0 * math.pi * self.optical_asd / C_LIGHT) ** 2

    @property
    def laser_c2(self):
        """Fractional laser frequency noise ``|C|^2 = (laser_asd / nu)^2`` [1/Hz], ``nu = c / wavelength``."""
        if self.printed:
            return PAPER_C2
        return (self.laser_asd * self.wavelength / C_LIGHT) ** 2

    def s_accel(self, f):
        """Acceleration-noise PSD of one link in fractional frequency [1/Hz] at f [Hz]."""
        f = _freq(f)
        return self.s_accel_coefficient * f ** -2

    def s_opt(self, f):
        """Optical-path-noise PSD of one link in fractional frequency [1/Hz] at f [Hz]."""
        f = _freq(f)
        return self.s_opt_coefficient * f ** 2


PAPER_MODEL = NoiseModel()
PRINTED_MODEL = NoiseModel(printed=True)


def _freq(f):
    f = np.asarray(f, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise InputError("frequencies must be finite and > 0 Hz")
    return f


def _s2(k, f, L):
    return np.sin(k * np.pi * f * L) ** 2


def family(name):
    """Family ('alpha', 'X', 'U', 'P', 'E') of a combination name such as 'beta', 'X16-1', 'alpha12-2'."""
    text = str(name)
    base = text.split("-")[0]
    for suffix in ("12", "16"):
        if base.endswith(suffix) and base[: -len(suffix)] in FAMILY_ALIASES:
            return FAMILY_ALIASES[base[: -len(suffix)]]
    if base in FAMILY_ALIASES:
        return FAMILY_ALIASES[base]
    raise InputError(f"unknown combination {name!r}: expected one of {sorted(FAMILY_ALIASES)}, "
                     "optionally with a second-generation suffix (alpha12, X16, ...)")


def is_second_generation(name):
    """True for names like 'alpha12-1', 'X16', 'U16-3'."""
    base = str(name).split("-")[0]
    return family(name) is not None and (base.endswith("12") or base.endswith("16"))


def secondary_psd(name, f, model=PAPER_MODEL, splice_delay=None):
    """Secondary-noise PSD [1/Hz] of a combination at f [Hz].

    First generation: paper Sec. III A (alpha) and Eqs. (14)-(17) (X, U, P, E = P). Second generation
    (names ending in 12/16, e.g. 'X16-1'): ``4 sin^2(pi f m L) S_parent`` with ``m = splice_delay`` or the
    family default (alpha 3, X 4 as in the paper; U, P, E see the module docstring).

    Parameters
    ----------
    name : str
        A family (alpha, X, U, P, E and their relabellings) or a second-generation name (X16-1, ...).
    f : array_like
        Frequencies [Hz].
    model : NoiseModel
        Acceleration and optical-path levels (default the paper's TianQin values).
    splice_delay : int, optional
        The second generation's extra delay in units of L.

    Examples
    --------
    At low frequency the test-mass term of X dominates, ``S_X ~ 4 (4 pi f L)^2 S_a + 32 (2 pi f L)^2 S_a``:

    >>> f = 1e-4
    >>> L = PAPER_MODEL.L
    >>> approx = (4 * (4 * np.pi * f * L) ** 2 + 32 * (2 * np.pi * f * L) ** 2) * PAPER_MODEL.s_accel(f)
    >>> bool(abs(float(secondary_psd("X", f)) / approx - 1) < 1e-3)
    True
    """
    f = _freq(f)
    fam = family(name)
    L = model.L
    sa, so = model.s_accel(f), model.s_opt(f)
    if fam == "alpha":
        s = (4 * _s2(3, f, L) + 24 * _s2(1, f, L)) * sa + 6 * so
    elif fam == "X":
        s = (4 * _s2(4, f, L) + 32 * _s2(2, f, L)) * sa + 16 * _s2(2, f, L) * so
    elif fam == "U":
        s = ((8 * _s2(3, f, L) + 12 * _s2(2, f, L) + 24 * _s2(1, f, L)) * sa
             + (4 * _s2(3, f, L) + 8 * _s2(2, f, L) + 4 * _s2(1, f, L)) * so)
    else:  # P and E (Eqs. 16-17: S_E = S_P)
        s = (4 * _s2(2, f, L) + 32 * _s2(1, f, L)) * sa + (8 * _s2(2, f, L) + 8 * _s2(1, f, L)) * so
    if is_second_generation(name) or splice_delay is not None:
        m = FAMILY_SPLICE_DELAY[fam] if splice_delay is None else splice_delay
        s = 4 * _s2(m, f, L) * s
    return s


def residual_laser_psd(f, dt, model=PAPER_MODEL):
    """Residual laser noise ``4 pi^2 f^2 |C|^2 dt^2`` [1/Hz] (paper Eq. 13) at f [Hz] for dt [s]."""
    f = _freq(f)
    return 4.0 * np.pi ** 2 * f ** 2 * model.laser_c2 * float(dt) ** 2


def required_dt(name, f, model=PAPER_MODEL, splice_delay=None):
    """Largest dt [s] at which the combination is effective at f [Hz]: ``sqrt(S / (4 pi^2 f^2 |C|^2))``."""
    f = _freq(f)
    return np.sqrt(secondary_psd(name, f, model, splice_delay) / (4.0 * np.pi ** 2 * f ** 2 * model.laser_c2))


def required_dt_minimum(name, band=DEFAULT_BAND, model=PAPER_MODEL, splice_delay=None, n=20001):
    """(min over the band of required dt [s], frequency of the minimum [Hz]) on a log grid of n points.

    The required dt is where the residual laser noise ``(2 pi f dt)^2 |C|^2`` (paper Eq. 13) equals the
    secondary noise (:func:`secondary_psd`).

    >>> dt, f = required_dt_minimum("alpha")
    >>> print(f"{dt:.1e} s")  # the paper: dt_alpha <= 2.3e-7 s (Sec. III A)
    2.3e-07 s
    """
    lo, hi = band
    if not (0 < lo < hi):
        raise InputError(f"band must be (f_lo, f_hi) with 0 < f_lo < f_hi, got {band!r}")
    f = np.logspace(math.log10(lo), math.log10(hi), int(n))
    dt = required_dt(name, f, model, splice_delay)
    i = int(np.argmin(dt))
    return float(dt[i]), float(f[i])


def effective_bands(name, dt, band=(1e-4, 1.0), model=PAPER_MODEL, splice_delay=None, n=20001):
    """Frequency intervals [(f_lo, f_hi), ...] [Hz] inside ``band`` where ``dt`` [s] is effective.

    Effective means residual laser noise <= secondary noise (paper Sec. III A). Interval ends are grid
    points of a log grid of n points (relative resolution ``(f_hi/f_lo)^(1/n)``).
    """
    f, ok = _effective_on_grid(name, dt, band, model, splice_delay, n)
    return _intervals(f, ok)


def ineffective_bands(name, dt, band=(1e-4, 1.0), model=PAPER_MODEL, splice_delay=None, n=20001):
    """Complement of :func:`effective_bands` in ``band``: where the residual laser noise dominates."""
    f, ok = _effective_on_grid(name, dt, band, model, splice_delay, n)
    return _intervals(f, ~ok)


def _effective_on_grid(name, dt, band, model, splice_delay, n):
    """(log grid of n frequencies over ``band`` [Hz], mask: residual laser noise <= secondary noise)."""
    lo, hi = band
    f = np.logspace(math.log10(lo), math.log10(hi), int(n))
    return f, residual_laser_psd(f, dt, model) <= secondary_psd(name, f, model, splice_delay)


def _intervals(f, mask):
    out = []
    idx = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    for a, b in zip(idx[::2], idx[1::2]):
        out.append((float(f[a]), float(f[b - 1])))
    return out


# --- equal-arm delay polynomials: the splice factor of a second-generation loop -------------------------

def equal_arm_polynomials(start, steps, anchor=None):
    """Per-link delay polynomials of a loop in the static equal-arm limit.

    Each step k contributes ``s_k z^{n_k}`` to its link, where ``-n_k`` is the zero-order time [units of L]
    of its reception event relative to the anchor (forward step: its end event; backward: its start
    event), and ``z = exp(-2 pi i f L)`` is one delay. Returns ``{link: {n: coefficient}}`` (Laurent).
    ``anchor`` defaults to 0 (a shift only multiplies every polynomial by a power of z).
    """
    times = [0]
    for _, sign in steps:
        times.append(times[-1] + int(sign))
    a = 0 if anchor is None else int(anchor)
    polys = {}
    for k, (link, sign) in enumerate(steps):
        recv = times[k + 1] if sign > 0 else times[k]
        n = times[a] - recv
        p = polys.setdefault(link, {})
        p[n] = p.get(n, 0) + int(sign)
        if p[n] == 0:
            del p[n]
    return {k: v for k, v in polys.items() if v}


def _as_array(p):
    lo = min(p)
    arr = np.zeros(max(p) - lo + 1)
    for n, c in p.items():
        arr[n - lo] = c
    return lo, arr


def splice_factor(child_steps, parent_steps):
    """Splice delay m [units of L] such that, link by link, child = +-z^j (1 - z^m) x parent (equal arms).

    ``child_steps`` and ``parent_steps`` are sequences of (link, sign). Returns ``(m, sign, shift)`` or
    ``None`` when the child is not of that form (then no second-generation PSD follows from the parent).
    Example: the paper's alpha12-1 over alpha gives m = 3, X16-1 over X gives m = 4.
    """
    pc = equal_arm_polynomials(0, child_steps)
    pp = equal_arm_polynomials(0, parent_steps)
    if set(pc) != set(pp) or not pp:
        return None
    ref = next(iter(sorted(pp)))
    lo_p, a_p = _as_array(pp[ref])
    lo_c, a_c = _as_array(pc[ref])
    q, r = np.polynomial.polynomial.polydiv(a_c, a_p)
    if np.any(np.abs(r) > 1e-9):
        return None
    q = np.round(q).astype(int)
    nz = np.flatnonzero(q)
    if len(nz) != 2 or q[nz[0]] != -q[nz[1]]:
        return None
    shift = lo_c - lo_p + int(nz[0])
    m = int(nz[1] - nz[0])
    sign = int(q[nz[0]])
    quotient = {shift: sign, shift + m: -sign}
    for link in pp:  # the same factor must hold for every link
        prod = {}
        for n1, c1 in pp[link].items():
            for n2, c2 in quotient.items():
                prod[n1 + n2] = prod.get(n1 + n2, 0) + c1 * c2
        prod = {n: c for n, c in prod.items() if c}
        if prod != pc[link]:
            return None
    return m, sign, shift
