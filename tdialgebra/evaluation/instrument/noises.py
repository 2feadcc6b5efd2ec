"""Instrument noises as seeded generators on a fixed block grid: any sample range, any chunking, same bits.

Each noise is a sum of *components*; a component is Gaussian white noise of rms sigma passed through a chain
of first-order IIR sections and optionally a central difference (the spectral shapes of LISA Instrument 2.3,
``noisy/noise_defs.py``, built from the same elementary pieces, so their discrete PSDs are the same):

- white, one-sided ASD A: sigma = A sqrt(fs / 2) (two-sided PSD A^2 / 2 times fs);
- red^k (``red_pow``): white of ASD A / (fs f_min)^k through k sections
  H(z) = 2 pi f_min / (1 - exp(-2 pi f_min / fs) z^-1): PSD ~ A^2 f^-2k above f_min, flat below (stationary);
- f^-alpha between f_min and f_max (``alpha``; pink for alpha = 1): a cascade of first-order shelves with
  poles and zeros spaced log-uniformly, 4.5 per decade (Plaszczynski 2007, Fluct. Noise Lett. 7, R1; the
  segments of LISA Instrument's ``NoiseDefAlpha``);
- violet (``gradient``): the central difference (x[n+1] - x[n-1]) fs / (2 * 2 pi) of a base component, PSD
  multiplied by (fs sin(2 pi f / fs) / 2 pi)^2 ~ f^2.

Determinism. The white samples of block b (physics samples [b B, (b + 1) B)) of component c of noise ``name``
are :func:`.gauss.normal` deviates (a compiled ziggurat) of ``SFC64(SeedSequence([seed, crc32(name), c, b - b_first,
0]))``; the filter
state at a block's start is carried from the previous block, and block ``b_first`` starts from the cascade's
*stationary* state, drawn from ``[seed, crc32(name), c, 0, 1]`` (:func:`stationary_covariance`: the state of
a stable linear filter driven by white noise is Gaussian with the covariance P = A P A^T + B B^T, the discrete
Lyapunov equation; so the first sample is already a sample of the stationary process, where LISA Instrument
runs a burn-in of 2 fs / f_min samples, 6 x 10^5 .. 3 x 10^6 at 16 Hz, to approach it: 1.6 s of a one-day
run's CPU). A sample's value therefore depends on (seed, name, its index) only: not on the chunks asked for,
nor on which process computes them, given the state at a block boundary (:meth:`NoiseBank.states`), which a
driver computes once by scanning (the components with filters only: white noise and first-order sections)
and hands to workers.

Trapezoidal integral. A noise may also provide its running trapezoidal integral (the clock's phase from its
fractional frequency, LISA Instrument's ``stream_int_trapz``), one more IIR section dt/2 (1 + z^-1)/(1 - z^-1)
whose state is carried the same way.
"""

import functools
import math
import zlib
from dataclasses import dataclass, field

import numpy as np

from tdialgebra.evaluation.instrument import gauss
from tdialgebra.evaluation.instrument.kernels import iir_cascade

#: Physics samples per noise block (2^15: 34 min at 16 Hz).
BLOCK = 1 << 15


@dataclass(frozen=True)
class Component:
    """White noise of rms ``sigma`` through first-order sections ``sections`` [(b0, b1, a1), ...] (y[n] = b0 x[n]
    + b1 x[n-1] - a1 y[n-1]), then a central difference if ``gradient``."""

    sigma: float
    sections: tuple = ()
    gradient: bool = False

    def array(self):
        return np.array(self.sections, dtype=float).reshape(-1, 3)


@dataclass(frozen=True)
class NoiseSpec:
    """A named noise: the sum of ``components`` [unit of the noise]; ``integrate``: also its running trapezoidal
    integral with physics step ``dt`` [unit s]."""

    name: str
    components: tuple = ()
    integrate: bool = False
    dt: float = 0.0
    meta: dict = field(default_factory=dict, compare=False)

    @property
    def zero(self):
        return not self.components


def _white_sigma(asd, fs):
    return math.sqrt(fs * asd * asd / 2.0)


def white(asd, fs):
    """One-sided ASD ``asd`` [unit/sqrt(Hz)], flat."""
    return [Component(_white_sigma(asd, fs))] if asd > 0 else []


def red_pow(asd_1hz, k, f_min, fs):
    """PSD asd_1hz^2 f^(-2k) above f_min, flat below (LISA Instrument's ``NoiseDefRedPow``)."""
    if asd_1hz <= 0:
        return []
    sigma = _white_sigma(asd_1hz / (fs * f_min) ** k, fs)
    section = (2.0 * math.pi * f_min, 0.0, -math.exp(-2.0 * math.pi * f_min / fs))
    return [Component(sigma, (section,) * int(k))]


def alpha(asd_1hz, f_min, f_max, exponent, fs):
    """PSD asd_1hz^2 f^-exponent between f_min and f_max (0.01 <= exponent <= 2), by first-order shelves with
    log-uniform corners, 4.5 per decade (Plaszczynski 2007; LISA Instrument's ``NoiseDefAlpha``)."""
    if asd_1hz <= 0:
        return []
    lo, hi = math.log10(2.0 * math.pi * f_min), math.log10(2.0 * math.pi * f_max)
    n = int(math.ceil(4.5 * (hi - lo)))
    dp = (hi - lo) / n
    sections, segs = [], []
    for i in range(n):
        log_p = lo + dp * 0.5 * ((2.0 * i + 1.0) - exponent / 2.0)
        fa = 10.0 ** log_p / (2.0 * math.pi)
        fb = 10.0 ** (log_p + dp * exponent / 2.0) / (2.0 * math.pi)
        segs.append((fa, fb))
        # bilinear transform of the shelf (s + 2 pi fb) / (s + 2 pi fa)
        den = fs + fa * math.pi
        sections.append(((fs + fb * math.pi) / den, -(fs - fb * math.pi) / den, -(fs - fa * math.pi) / den))
    sigma = _white_sigma(asd_1hz / segs[-1][1] ** (exponent / 2.0), fs)
    return [Component(sigma, tuple(sections))]


def gradient(components):
    """The central difference (violet: PSD times ~f^2) of each component."""
    out = []
    for c in components:
        if c.gradient:
            raise ValueError("a component can be differentiated once")
        out.append(Component(c.sigma, c.sections, True))
    return out


def power_law(asd_1hz, asd_exp, f_min, fs):
    """ASD asd_1hz f^asd_exp (asd_exp >= -1; LISA Instrument's ``NoiseDefPowerLaw``): red for -1, alpha for
    (-1, 0), white for 0, the gradient of ``power_law(asd_exp - 1)`` above 0."""
    if asd_exp == -1:
        return red_pow(asd_1hz, 1, f_min, fs)
    if -1 < asd_exp < 0:
        return alpha(asd_1hz, f_min, fs / 2.0, -2.0 * asd_exp, fs)
    if asd_exp == 0:
        return white(asd_1hz, fs)
    return gradient(power_law(asd_1hz, asd_exp - 1, f_min, fs))


def red_and_violet(asd_1hz, f_min, f_knee, fs):
    """PSD asd_1hz^2 (f^2 + f_knee^4 / f^2) (LISA Instrument's ``NoiseDefRedAndViolet``)."""
    return gradient(white(asd_1hz, fs)) + red_pow(asd_1hz * f_knee ** 2, 1, f_min, fs)


# -- the instrument's noises (Bayle's thesis 2019, Ch. 4; LISA Instrument 2.3, noise_defs_lisa.py) -----------
C_SI = 299792458.0  # [m/s], SI exact


def laser(asd, f_min, fs, shape="white+infrared_stationary", f_knee=2e-3):
    """Laser frequency noise [Hz]: A^2 (1 + (f_knee / f)^4) (stationary below f_min), or white."""
    if shape == "white":
        return white(asd, fs)
    return white(asd, fs) + red_pow(asd * f_knee ** 2, 2, f_min, fs)


def clock(asd, f_min, fs):
    """Clock fractional frequency noise: pink, A^2 / f above f_min (Bayle's thesis Eq. 4.19)."""
    return alpha(asd, f_min, fs / 2.0, 1.0, fs)


def modulation(asd, f_min, fs):
    """Modulation fractional frequency noise: A^2 f^(2/3) (LISA Instrument's ``NoiseDefModulation``)."""
    return power_law(asd, 1.0 / 3.0, f_min, fs)


def displacement_red_violet(asd_m, f_min, f_knee, fs):
    """A displacement noise A^2 (1 + (f_knee / f)^4) [m^2/Hz] as fractional frequency (times (2 pi f / c)^2):
    backlink and OMS readout noises."""
    return red_and_violet(2.0 * math.pi * asd_m / C_SI, f_min, f_knee, fs)


def reciprocal_backlink(asd_m, fs):
    """White displacement A [m/sqrt(Hz)] as fractional frequency (violet)."""
    return gradient(white(2.0 * math.pi * asd_m / C_SI, fs))


def test_mass(asd_acc, f_knee, f_break, f_min, fs):
    """Test-mass velocity [m/s] of the acceleration A^2 (1 + (f_knee / f)^2)(1 + (f / f_break)^4) [m^2 s^-4 / Hz]
    divided by (2 pi f)^2 (LISA Instrument's ``original-stationary`` shape; Bayle's thesis Eq. 4.11)."""
    if asd_acc <= 0:
        return []
    two_pi = 2.0 * math.pi
    return (red_pow(asd_acc * f_knee / two_pi, 2, f_min, fs) + red_pow(asd_acc / two_pi, 1, f_min, fs)
            + white(asd_acc * f_knee / (two_pi * f_break ** 2), fs)
            + gradient(white(asd_acc / (two_pi * f_break ** 2), fs)))


def transition(sections):
    """(A, B) of a cascade of first-order sections driven by unit white noise e[n]: the state v[n] = (x[n], y_1[n],
    ..., y_S[n]) (the input and every section's output) obeys v[n+1] = A v[n] + B e[n+1], from y_s[n+1] =
    b0 y_{s-1}[n+1] + b1 y_{s-1}[n] - a1 y_s[n] (y_0 = x)."""
    n = len(sections) + 1
    A, B = np.zeros((n, n)), np.zeros(n)
    B[0] = 1.0  # x[n+1] = e[n+1]
    for s, (b0, b1, a1) in enumerate(sections, start=1):
        A[s] = b0 * A[s - 1]
        A[s, s - 1] += b1
        A[s, s] -= a1
        B[s] = b0 * B[s - 1]
    return A, B


@functools.lru_cache(maxsize=64)
def stationary_covariance(sections):
    """The stationary covariance P of :func:`transition`'s state for unit white input: P = A P A^T + B B^T (the
    discrete Lyapunov equation; every pole |a1| < 1). Solved with scipy's ``solve_discrete_lyapunov`` and
    symmetrised."""
    from scipy.linalg import solve_discrete_lyapunov

    if any(not abs(a1) < 1.0 for _, _, a1 in sections):
        raise ValueError("a section with |a1| >= 1 has no stationary state")
    A, B = transition(sections)
    P = solve_discrete_lyapunov(A, np.outer(B, B))
    return (P + P.T) / 2.0


def stationary_factor(sections):
    """F with F F^T = :func:`stationary_covariance` (eigen-decomposition, rounding-level negative eigenvalues
    clipped to zero): F @ standard normals is a draw of the stationary state."""
    P = stationary_covariance(tuple(tuple(float(v) for v in sec) for sec in sections))
    w, V = np.linalg.eigh(P)
    return V * np.sqrt(np.clip(w, 0.0, None))


def _key(name):
    return zlib.crc32(name.encode())


class NoiseBank:
    """Samples of a set of :class:`NoiseSpec` on the physics grid, for any index range at or after ``first``.

    ``get(name, n0, n1)`` -> the noise over physics samples [n0, n1); ``get(name, n0, n1, integral=True)`` its
    running trapezoidal integral. Blocks are generated in order and the last few kept, so asking for ranges
    that move forward (a chunked run with halos) generates each block once. ``states(b)``/``restore`` carry
    the filter states at a block boundary (for an executor's tasks).
    """

    def __init__(self, specs, seed, first, block=BLOCK, keep=3, threads=None):
        import os

        self.specs = {s.name: s for s in specs}
        self.threads = min(4, os.cpu_count() or 1) if threads is None else max(1, int(threads))
        self.seed = int(seed)
        self.block = int(block)
        self.first = int(first) // self.block  # first block index
        self.keep = int(keep)
        self._next = self.first  # next block to generate
        self._state = None
        self._cache = {}  # block -> {name: (values, integral)}

    def _map(self, func, items):
        """``[func(item) ...]`` in order, on ``threads`` threads (the white noise and the compiled filters release
        the GIL; each item's arithmetic is its own, so the result does not depend on the thread count)."""
        items = list(items)
        if self.threads <= 1 or len(items) < 2:
            return [func(i) for i in items]
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(self.threads) as pool:
            return list(pool.map(func, items))

    def _initial_one(self, name):
        spec = self.specs[name]
        zs = []
        for c, comp in enumerate(spec.components):
            n = len(comp.sections)
            z = np.zeros((n, 2))
            if n:  # the stationary state (x[-1], y_1[-1], ..., y_n[-1]) of the cascade, drawn once
                seq = np.random.SeedSequence([self.seed, _key(name), c, 0, 1])
                v = stationary_factor(comp.sections) @ gauss.normal(np.random.SFC64(seq), n + 1)
                v *= comp.sigma
                z[:, 0] = v[:-1]  # section s's previous input is section s-1's previous output (s = 0: x)
                z[:, 1] = v[1:]
            zs.append(z)
        return zs, 0.0, None  # component states, integral at the block end, last value

    def _initial(self):
        names = list(self.specs)
        return dict(zip(names, self._map(self._initial_one, names)))

    def _white(self, name, c, b, size, sigma):
        """Component c's white samples of block b, seeded by (seed, name, c, b - first, 0)."""
        seq = np.random.SeedSequence([self.seed, _key(name), c, b - self.first, 0])
        x = gauss.normal(np.random.SFC64(seq), size)
        x *= sigma
        return x

    def _integrate(self, spec, comps, zint, last):
        """The running trapezoid I[n] = I[n-1] + (y[n-1] + y[n]) dt / 2 of the block's sum y, carried across
        blocks: (integral, new zint, new last)."""
        y = np.sum(comps, axis=0) if comps else np.zeros(self.block)
        incs = np.empty(self.block)
        incs[0] = ((y[0] if last is None else last) + y[0]) * (0.5 * spec.dt)
        incs[1:] = (y[:-1] + y[1:]) * (0.5 * spec.dt)
        integral = zint + np.cumsum(incs)
        return integral, float(integral[-1]), float(y[-1])

    def _generate(self, b, state, stateful_only=False):
        """Block b's raw component outputs, advancing ``state``; gradients need neighbours, so the cache stores
        the filtered (pre-difference) component series. ``stateful_only``: only what the next block's state
        needs (the driver's scan: the white components without sections are skipped)."""
        names = [n for n in self.specs if not self.specs[n].zero or self.specs[n].integrate]
        items = [(n, c) for n in names for c, comp in enumerate(self.specs[n].components)
                 if not stateful_only or comp.sections or self.specs[n].integrate]

        def one(it):  # a component's white samples through its filters (released GIL: threads share the work)
            comp = self.specs[it[0]].components[it[1]]
            x = self._white(it[0], it[1], b, self.block, comp.sigma)
            sec = comp.array()
            if not sec.shape[0]:
                return x, None
            return iir_cascade(x, sec, state[it[0]][0][it[1]])

        series, newz = {}, {}
        for it, (y, z) in zip(items, self._map(one, items)):
            series[it] = y
            if z is not None:
                newz[it] = z
        out = {n: ([], None) for n in self.specs}
        new = dict(state)
        for n in names:
            spec = self.specs[n]
            _, zint, last = state[n]
            comps = [series.get((n, c)) for c in range(len(spec.components))]
            integral = None
            if spec.integrate:
                integral, zint, last = self._integrate(spec, comps, zint, last)
            out[n] = (comps, integral)
            new[n] = ([newz.get((n, c), state[n][0][c]) for c in range(len(spec.components))], zint, last)
        return out, new

    def states(self):
        """The generator's position: (next block, filter states); pass to :meth:`restore`."""
        if self._state is None:
            self._state = self._initial()
        return self._next, self._state

    def restore(self, snapshot):
        self._next, self._state = snapshot
        self._cache = {}

    def advance(self, b):
        """Generate (and drop) blocks up to b (exclusive), keeping the states: the driver's scan."""
        if self._state is None:
            self._state = self._initial()
        while self._next < b:
            _, self._state = self._generate(self._next, self._state, stateful_only=True)
            self._next += 1
        self._cache = {}

    def _block(self, b):
        if b in self._cache:
            return self._cache[b]
        if b < self._next:
            raise ValueError(f"noise block {b} was already generated and dropped (next is {self._next}); ask for "
                             "ranges in increasing order or restore a snapshot")
        if self._state is None:
            self._state = self._initial()
        while self._next <= b:
            data, self._state = self._generate(self._next, self._state)
            self._cache[self._next] = data
            self._next += 1
            for old in [k for k in self._cache if k < self._next - self.keep]:
                del self._cache[old]
        return self._cache[b]

    def _raw(self, name, c, n0, n1):
        """Component c's filtered series over [n0, n1) (c = -1: the running integral)."""
        B = self.block
        b0, b1 = n0 // B, (n1 - 1) // B
        parts = [self._block(b)[name][0][c] if c >= 0 else self._block(b)[name][1] for b in range(b0, b1 + 1)]
        x = parts[0] if len(parts) == 1 else np.concatenate(parts)
        return x[n0 - b0 * B:n1 - b0 * B]

    def get(self, name, n0, n1, integral=False):
        """The noise ``name`` over physics samples [n0, n1) (zeros for a zero noise); ``integral``: its running
        trapezoidal integral (a spec made with ``integrate=True``)."""
        spec = self.specs[name]
        if integral:
            if not spec.integrate:
                raise ValueError(f"noise {name!r} has no integral")
            return self._raw(name, -1, n0, n1).copy()
        out = np.zeros(n1 - n0)
        fs = 1.0 / spec.dt if spec.dt else None
        for c, comp in enumerate(spec.components):
            if comp.gradient:
                x = self._raw(name, c, n0 - 1, n1 + 1)
                out += (x[2:] - x[:-2]) * (0.5 * fs / (2.0 * math.pi))
            else:
                out += self._raw(name, c, n0, n1)
        return out
