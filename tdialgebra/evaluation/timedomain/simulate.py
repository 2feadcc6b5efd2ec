"""Simulate the six one-way measurements y_ij on an orbit: laser, test-mass and optical-path noise.

Model (docs/design.md "Conventions", "Time domain"; Zhou et al. 2021, Sec. III A), for link l from S_s to S_r,
at the reception times t_i = t0 + i / fs [s]:

    paper:     y_l(t) = C_s(t - L_l(t)) - C_r(t) + n_l^tm(t) + n_l^oms(t)
    physical:  y_l(t) = (1 - Ldot_l(t)) C_s(t - L_l(t)) - C_r(t) + n_l^tm(t) + n_l^oms(t)
    n_l^tm(t) = delta_(r, s)(t) + delta_(s, r)(t - L_l(t))      (test masses, below)

with L_l(t) the orbit's light time at reception (the provider) and all quantities fractional frequency.
One laser per satellite: the y-only combinations of the paper (and of docs/design.md) cancel C_1, C_2, C_3; six
independent lasers would need the local (reference-interferometer) measurements, which this model
does not carry (equivalently the two lasers of a satellite are taken as locked, their offsets removed).

Test masses (``tm_model``). Each satellite's test-mass velocity noise d_s [fractional frequency, i.e.
velocity / c] enters the links through the Doppler response of the light (Armstrong, Estabrook & Tinto
1999, ApJ 527, 814, Sec. 2; Estabrook, Tinto & Armstrong 2000, PRD 62, 042002, Sec. II): for link l from
S_s to S_r with unit propagation vector n_l,

    y_l  contains  n_l . d_s(t - L_l(t)) - n_l . d_r(t)
                 = delta_(s, r)(t - L_l(t)) + delta_(r, s)(t),   delta_(a, b) = e_(a -> b) . d_a,

with e_(a -> b) the unit vector from S_a towards S_b (n_l = e_(s -> r) = -e_(r -> s)): the projection of a
satellite's noise on the arm towards the other end, entering with the same sign at emission (delayed by
the light time) and at reception. So both links of an arm carry the same two projections, the sender's
delayed, the receiver's not: y_l - y_l' has no test-mass noise at DC. The two models differ only in how
the two projections at one satellite are related:

- ``tm_model="paper"`` (default): one test mass per satellite (AET 1999's model, the one behind the
  paper's Sec. III A and Eq. 22 PSDs), isotropic in the constellation plane, each Cartesian component of
  d_s with noise.py's single-mass PSD S_tm. The projections on the two arms at S_s, 60 deg apart,
  are then correlated: <delta_(s, j) delta_(s, k)> = cos 60 deg S_tm = S_tm / 2. Realised from two
  independent streams a_s, b_s per satellite (the streams of its two received links, in LINKS order):
  delta_(s, first) = a_s, delta_(s, second) = a_s / 2 + (sqrt 3 / 2) b_s. On equal arms this reproduces
  :func:`tdialgebra.evaluation.noise.secondary_psd` exactly for alpha, X, U, P, E and their
  second-generation splices (tested: tests/test_timedomain_process.py builds the model's PSD from each
  loop's delay polynomials; it is also the ``test_mass="spacecraft"`` model of
  :mod:`tdialgebra.evaluation.sensitivity`, tested there against the same formulas), e.g. X:
  [4 sin^2(4 pi f L) + 32 sin^2(2 pi f L)] S_tm + 16 sin^2(2 pi f L) S_oms.
- ``tm_model="per-arm"``: one test mass per arm per satellite (LISA's two optical benches; ETA 2000),
  the two projections at a satellite independent, each with PSD S_tm. Its equal-arm low-frequency
  test-mass PSD of X, U, P, E is 4/3 of noise.py's (X: [8 sin^2(4 pi f L) + 32 sin^2(2 pi f L)] S_tm,
  64 against 48 (2 pi f L)^2 S_tm at low f; alpha 1.32 at 1e-4 Hz); above ~0.02 Hz the two agree.

The sender's projection is read at t - L by Lagrange interpolation of its sampled series (order 31;
the f^-2 noise has no power where that interpolation is inexact). The correlation uses the nominal
60 deg; the real triangle's slowly breathing angles are not followed.

Laser noise C_s [1/sqrt(Hz)]: flat one-sided PSD ``|C|^2 = (10 Hz/sqrt(Hz) / nu)^2 = 1.26e-27 /Hz``
(:attr:`tdialgebra.evaluation.noise.NoiseModel.laser_c2`), realised by *band-limited synthesis*: white
samples w_n at the data rate (variance ``|C|^2 fs / 2``) define the continuous process

    C(t) = sum_n w_n g(t fs - n),  g(x) = sinc(x) I0(beta sqrt(1 - (2x/K)^2)) / I0(beta)  (|x| <= K/2),

a Kaiser-windowed sinc of K = 80 taps, beta = 22: passband |G - 1| <= 4e-11 up to 0.4 fs, stopband
|G| <= 4e-11 above 0.6 fs (images and aliases), g(n) = delta_n0 so C(t_i) = w_i. The delayed term
C_s(t - L(t)) is this sum evaluated at the exact retarded time: no interpolation of a sampled series,
so the simulator's own delay error is that of evaluating g, tabulated at 2048 points per sample and read
by 4-point Lagrange interpolation (error <= 1e-14 of the laser amplitude), and the alias/image leakage
(<= 4e-11). Both sit more than 10x below the secondary noise over 1e-4 .. 0.4 fs, whose lowest ASD
(1.5e-22 /sqrt(Hz) near 5 mHz) is 4e-9 of the laser noise (tested: tests/test_timedomain_simulate.py).

Secondary noises per link (noise.py's models, fractional frequency): test-mass acceleration
``S_tm = (a / (2 pi c))^2 f^-2`` and optical path ``S_oms = (2 pi x / c)^2 f^2``. Each is white noise
through a FIR (:data:`SEC_TAPS` and :data:`OMS_TAPS` taps) designed by frequency sampling, ``|H(f)|^2 = S(f) fs / 2``
(zero phase for the test masses; for the optical path ``H = i f exp(-i pi f / fs)`` scaled, free of the kink of |f|),
with the test-mass f^-2 rolled off below ``TM_CORNER = 3e-5 Hz`` as ``f^4 / (f^4 + fc^4)`` (a finite-memory
filter cannot hold the divergent f^-2 to DC; the PSD is within 1% of the model from 1e-4 Hz up). Output
sample i depends only on the white samples within half a FIR length of i: the filter is applied by FFT on a fixed
grid of blocks of :data:`SEC_BLOCK` samples.

Gravitational waves (``config.gw``): the one-arm response y_l^GW(t) of :mod:`tdialgebra.evaluation.gw.response`
(the received light's fractional frequency shift, from the exact emission and reception events) is added to
y_l in both models,

    paper:     y_l(t) = C_s(t - L) - C_r(t) + y_l^GW(t) + ...
    physical:  y_l(t) = (1 - Ldot) C_s(t - L) - C_r(t) + y_l^GW(t) + ...

The received frequency is nu (1 + C_s(t - L)) (1 - Ldot) (1 + y^GW): the products C y^GW (1e-13 x 1e-21) and
Ldot y^GW (|Ldot| ~ 2e-8 on TianQin) are dropped in both; LISA Instrument adds (nu + offset) y^GW to the
distant carrier, the same term. The GW is deterministic: it does not depend on the seed or the chunking.

Counter-based noise: the white samples of (source, satellite or link, block b) come from a Philox stream
keyed by ``SeedSequence(seed, spawn_key=(source, index, b))`` on a fixed grid of :data:`WHITE_BLOCK`
samples; the laser's band-limited sum and the FIR blocks are fixed functions of those, so a simulation
is byte-identical for any chunking, and switching one noise off leaves the others' realisations unchanged.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from orbits.base.errors import InputError
from orbits.links import LINK_ENDS, LINKS, SATELLITES, partner
from tdialgebra.evaluation.noise import PAPER_MODEL, NoiseModel
from tdialgebra.evaluation.timedomain.lagrange import DEFAULT_ORDER, half_width, shifted_window

try:
    import numba as _numba

    _njit = _numba.njit(cache=True, nogil=True)
except ImportError:  # pragma: no cover
    def _njit(f):
        return f

MODELS = ("paper", "physical")
TM_MODELS = ("paper", "per-arm")  # one test mass per satellite (AET 1999, noise.py) or per arm (ETA 2000)
WHITE_BLOCK = 1 << 16  # [samples] counter grid of the white streams
LASER_TAPS = 128  # K: support of the band-limiting kernel [samples]
LASER_BETA = 34.0  # Kaiser parameter of the kernel
TABLE_Q = 8192  # kernel table points per sample
SEC_BLOCK = 1 << 18  # [samples] fixed FIR block grid of the secondary noises
SEC_TAPS = 1 << 19  # [samples] FIR length of the test-mass noise (its f^-2 reaches down to 1e-4 Hz)
OMS_TAPS = 1 << 13  # [samples] FIR length of the optical-path noise (f^2: short memory)
TM_CORNER = 3e-5  # [Hz] roll-off of the test-mass f^-2 below this
SOURCE_LASER, SOURCE_TM, SOURCE_OMS = 1, 2, 3
LIGHT_TIME_STEP = 60.0  # [s] grid of the light times stored with a simulation


@dataclass(frozen=True)
class SimulationConfig:
    """What to simulate: ``n`` samples at ``fs`` [Hz] from ``t0`` [s] on ``provider``'s light times.

    ``laser``, ``tm``, ``oms``: noise switches; ``model``: "paper" or "physical" (Doppler factor);
    ``tm_model``: "paper" (one test mass per satellite) or "per-arm" (module docstring);
    ``seed``: non-negative int; ``noise``: the :class:`NoiseModel` (default the paper's TianQin levels);
    ``meta``: free metadata (orbit description) carried into files; ``gw``: an optional GW signal
    (:class:`tdialgebra.evaluation.gw.response.LinkSignal`, ``chunk(t)`` -> {link: y_gw}) added to every link
    (module docstring, "Gravitational waves").
    """

    provider: object
    t0: float
    fs: float
    n: int
    seed: int = 0
    laser: bool = True
    tm: bool = True
    oms: bool = True
    model: str = "paper"
    noise: NoiseModel = PAPER_MODEL
    tm_model: str = "paper"
    meta: dict = field(default_factory=dict, compare=False)
    gw: object = field(default=None, compare=False)

    def __post_init__(self):
        if not (isinstance(self.fs, (int, float)) and math.isfinite(self.fs) and self.fs > 0):
            raise InputError(f"fs must be a positive number of Hz, got {self.fs!r}")
        if isinstance(self.n, bool) or int(self.n) != self.n or self.n < 1:
            raise InputError(f"the number of samples must be a positive integer, got {self.n!r}")
        if isinstance(self.seed, bool) or int(self.seed) != self.seed or self.seed < 0:
            raise InputError(f"seed must be a non-negative integer, got {self.seed!r}")
        if self.model not in MODELS:
            raise InputError(f"model must be one of {', '.join(MODELS)}, got {self.model!r}")
        if self.tm_model not in TM_MODELS:
            raise InputError(f"tm_model must be one of {', '.join(TM_MODELS)}, got {self.tm_model!r}")
        lo, hi = self.provider.span
        t_end = self.t0 + (self.n - 1) / self.fs
        if self.t0 - 10.0 < lo or t_end > hi:
            raise InputError(f"the simulation [{self.t0:.0f}, {t_end:.0f}] s does not fit in the orbit's span "
                             f"[{lo:.0f}, {hi:.0f}] s (10 s margin before the start for the light time)")

    @property
    def duration(self):
        """[s]"""
        return self.n / self.fs

    def times(self, i0, i1):
        """Reception times [s] of global samples i0..i1-1 (the same expression for any chunk)."""
        return self.t0 + np.arange(int(i0), int(i1), dtype=np.int64).astype(float) / self.fs


# --- counter-based white noise ---------------------------------------------------------------------------

def _encode(b):
    return 2 * b if b >= 0 else -2 * b - 1


def white(seed, source, index, n0, n1):
    """Unit-variance white samples n0..n1-1 (global, any sign) of stream (seed, source, index)."""
    n0, n1 = int(n0), int(n1)
    out = np.empty(n1 - n0)
    b0, b1 = n0 // WHITE_BLOCK, (n1 - 1) // WHITE_BLOCK
    for b in range(b0, b1 + 1):
        ss = np.random.SeedSequence(int(seed), spawn_key=(int(source), int(index), _encode(b)))
        block = np.random.Generator(np.random.Philox(ss)).standard_normal(WHITE_BLOCK)
        lo = max(n0, b * WHITE_BLOCK)
        hi = min(n1, (b + 1) * WHITE_BLOCK)
        out[lo - n0:hi - n0] = block[lo - b * WHITE_BLOCK:hi - b * WHITE_BLOCK]
    return out


# --- band-limited laser noise ---------------------------------------------------------------------------

def kernel(x, taps=LASER_TAPS, beta=LASER_BETA):
    """The band-limiting kernel g(x) [x in samples] (module docstring), exact (scipy's I0)."""
    from scipy.special import i0

    x = np.asarray(x, dtype=float)
    half = taps / 2
    arg = np.clip(1.0 - (x / half) ** 2, 0.0, None)
    g = np.sinc(x) * i0(beta * np.sqrt(arg)) / i0(beta)
    g = np.where(np.abs(x) <= half, g, 0.0)
    integer = np.abs(x - np.round(x)) == 0
    return np.where(integer, (x == 0).astype(float), g)


_TABLE = {}


def _table():
    if "g" not in _TABLE:
        half = LASER_TAPS // 2
        j = np.arange(-1, LASER_TAPS * TABLE_Q + 3)
        _TABLE["g"] = np.ascontiguousarray(kernel(-half + j / TABLE_Q))  # T[j + 1] = g(-K/2 + j/Q)
    return _TABLE["g"]


_BLOCK = 256  # samples synthesised together (independent iterations: pipelined)


@_njit
def _bandlimited(w, wbase, i0, shift, table, q, taps, out):
    """out[i] = sum_m w[i0 + i + floor(s) + m] g(e - m), m = -(K/2 - 1) .. K/2, s = shift[i], e = frac(s).

    g is read from the table by 4-point Lagrange interpolation; per sample the sum runs over m in
    ascending order whatever the block, so the bits depend only on the sample's shift and white noise.
    """
    half = taps // 2
    c0 = np.empty(_BLOCK)
    c1 = np.empty(_BLOCK)
    c2 = np.empty(_BLOCK)
    c3 = np.empty(_BLOCK)
    jt = np.empty(_BLOCK, dtype=np.int64)
    jw = np.empty(_BLOCK, dtype=np.int64)
    acc = np.empty(_BLOCK)
    for s0 in range(0, shift.size, _BLOCK):
        nk = min(_BLOCK, shift.size - s0)
        for k in range(nk):
            s = shift[s0 + k]
            fl = np.floor(s)
            e = s - fl
            u = e * q
            iu = np.floor(u)
            fu = u - iu
            # 4-point Lagrange weights at fu on nodes -1, 0, 1, 2
            c0[k] = -fu * (fu - 1.0) * (fu - 2.0) / 6.0
            c1[k] = (fu + 1.0) * (fu - 1.0) * (fu - 2.0) / 2.0
            c2[k] = -(fu + 1.0) * fu * (fu - 2.0) / 2.0
            c3[k] = (fu + 1.0) * fu * (fu - 1.0) / 6.0
            jt[k] = int(iu) + 1  # table index of x = e - m is jt + (half - m) q (offset 1 for the pad)
            jw[k] = i0 + s0 + k + int(fl) - wbase
            acc[k] = 0.0
        for m in range(-(half - 1), half + 1):
            off = (half - m) * q
            for k in range(nk):
                j = jt[k] + off
                g = c0[k] * table[j - 1] + c1[k] * table[j] + c2[k] * table[j + 1] + c3[k] * table[j + 2]
                acc[k] += g * w[jw[k] + m]
        for k in range(nk):
            out[s0 + k] = acc[k]
    return out


# --- coloured secondary noise: zero-phase FIR on a fixed block grid ----------------------------------------

def secondary_target(kind, f, noise=PAPER_MODEL):
    """One-sided PSD [1/Hz] the FIR realises: test mass (rolled off below TM_CORNER) or optical path."""
    f = np.asarray(f, dtype=float)
    if kind == "tm":
        with np.errstate(divide="ignore", invalid="ignore"):
            s = noise.s_accel_coefficient * f ** 2 / (f ** 4 + TM_CORNER ** 4)
        return np.where(f > 0, s, 0.0)
    return noise.s_opt_coefficient * f ** 2


_FIR = {}


def _taps(kind):
    return SEC_TAPS if kind == "tm" else OMS_TAPS


def _fir_spectrum(kind, fs, noise):
    """rfft of the centred FIR (_taps(kind) taps) on the FFT length SEC_BLOCK + taps, cached."""
    taps = _taps(kind)
    key = (kind, float(fs), noise, taps, SEC_BLOCK)
    if key not in _FIR:
        design = max(4 * taps, 1 << 20)  # design on a longer grid, then truncate with a taper
        f = np.fft.rfftfreq(design, 1.0 / fs)
        H = np.sqrt(secondary_target(kind, f, noise) * fs / 2.0)
        if kind == "oms":  # |f| has a kink at DC; i f exp(-i pi f / fs) (a derivative, half a sample late) has none
            H = H * 1j * np.exp(-1j * np.pi * f / fs)
        h = np.fft.irfft(H, design)  # centred on 0 (circular); zero phase for the test masses
        half = taps // 2
        k = np.arange(-half, half)
        taper = np.ones(k.size)
        edge = half // 8
        r = np.abs(k) > half - edge
        taper[r] = 0.5 * (1 + np.cos(np.pi * (np.abs(k[r]) - (half - edge)) / edge))
        hk = h[k % design] * taper
        nfft = SEC_BLOCK + taps
        circ = np.zeros(nfft)
        circ[k % nfft] = hk
        _FIR[key] = np.fft.rfft(circ)
    return _FIR[key]


def fir_response(kind, fs, noise=PAPER_MODEL):
    """(f [Hz], realised one-sided PSD [1/Hz]) of the truncated FIR on its FFT grid (for tests)."""
    spec = _fir_spectrum(kind, fs, noise)
    nfft = SEC_BLOCK + _taps(kind)
    return np.fft.rfftfreq(nfft, 1.0 / fs), np.abs(spec) ** 2 * 2.0 / fs


class Simulator:
    """Holds one configuration's caches (the last FIR block of each stream); see :func:`simulate_chunk`."""

    def __init__(self, config):
        self.config = config
        self._sec = {}

    def _secondary_block(self, kind, link_index, b):
        key = (kind, link_index, b)
        if key not in self._sec:
            c = self.config
            half = _taps(kind) // 2
            source = SOURCE_TM if kind == "tm" else SOURCE_OMS
            w = white(c.seed, source, link_index, b * SEC_BLOCK - half, (b + 1) * SEC_BLOCK + half)
            y = np.fft.irfft(np.fft.rfft(w) * _fir_spectrum(kind, c.fs, c.noise), w.size)
            while len(self._sec) >= 48:  # 12 streams x a few blocks (2 MB each)
                self._sec.pop(next(iter(self._sec)))
            self._sec[key] = y[half:half + SEC_BLOCK]
        return self._sec[key]

    def secondary(self, kind, link, i0, i1):
        """Optical-path ("oms") noise of a link, or ("tm") the link's test-mass stream (the receiver's
        projection itself in the per-arm model; see :meth:`tm_projection`), global samples [i0, i1)."""
        li = LINKS.index(link)
        out = np.empty(i1 - i0)
        for b in range(i0 // SEC_BLOCK, (i1 - 1) // SEC_BLOCK + 1):
            blk = self._secondary_block(kind, li, b)
            lo, hi = max(i0, b * SEC_BLOCK), min(i1, (b + 1) * SEC_BLOCK)
            out[lo - i0:hi - i0] = blk[lo - b * SEC_BLOCK:hi - b * SEC_BLOCK]
        return out

    def tm_projection(self, link, i0, i1):
        """delta_(r, s) [fractional frequency], global samples [i0, i1): the noise of the test mass at the
        receiving end S_r of ``link`` projected on the arm towards its sender S_s (module docstring)."""
        if self.config.tm_model == "per-arm":
            return self.secondary("tm", link, i0, i1)
        recv = LINK_ENDS[link][1]
        first, second = [l for l in LINKS if LINK_ENDS[l][1] == recv]
        a = self.secondary("tm", first, i0, i1)
        if link == first:
            return a
        return 0.5 * a + (math.sqrt(3.0) / 2.0) * self.secondary("tm", second, i0, i1)

    def laser_sigma(self):
        """Standard deviation of the white laser samples: sqrt(|C|^2 fs / 2)."""
        return math.sqrt(self.config.noise.laser_c2 * self.config.fs / 2.0)

    def laser(self, sat, i0, i1, shift=None):
        """C_sat at global samples i + shift[i] [samples] (shift None: on the grid, C(t_i) = w_i)."""
        c = self.config
        sigma = self.laser_sigma()
        if shift is None:
            return sigma * white(c.seed, SOURCE_LASER, sat, i0, i1)
        half = LASER_TAPS // 2
        fl_lo = int(math.floor(float(np.min(shift))))
        fl_hi = int(math.floor(float(np.max(shift))))
        wbase = i0 + fl_lo - half
        w = white(c.seed, SOURCE_LASER, sat, wbase, i1 + fl_hi + half + 1)
        out = _bandlimited(w, wbase, i0, np.ascontiguousarray(shift, dtype=float), _table(), TABLE_Q, LASER_TAPS,
                           np.empty(i1 - i0))
        return sigma * out

    def chunk(self, i0, i1, components=False):
        """{link: y_link[i0:i1]} [fractional frequency]; with ``components`` also each part separately."""
        c = self.config
        i0, i1 = int(i0), int(i1)
        if not 0 <= i0 < i1 <= c.n:
            raise InputError(f"chunk [{i0}, {i1}) outside the simulation [0, {c.n})")
        t = c.times(i0, i1)
        out, parts = {}, {}
        local = {}
        if c.laser:
            for s in SATELLITES:
                local[s] = self.laser(s, i0, i1)
        gw = c.gw.chunk(t) if c.gw is not None else None
        for link in LINKS:
            y = np.zeros(i1 - i0)
            send, recv = LINK_ENDS[link]
            if c.laser:
                L = np.asarray(c.provider.L(link, t), dtype=float)
                delayed = self.laser(send, i0, i1, -L * c.fs)
                if c.model == "physical":
                    delayed = delayed * (1.0 - np.asarray(c.provider.Ldot(link, t), dtype=float))
                y += delayed - local[recv]
                parts[(link, "laser")] = delayed - local[recv]
            if c.tm:  # the arm's two projections: the receiver's now, the sender's at emission
                h = half_width(DEFAULT_ORDER) + 2
                L = np.asarray(c.provider.L(link, t), dtype=float)
                fl = int(math.floor(float(np.min(-L * c.fs))))
                w0, w1 = max(i0 + fl - h, -SEC_TAPS), i1 + h
                far = self.tm_projection(partner(link), w0, w1)
                v = self.tm_projection(link, i0, i1) + shifted_window(far, w0, -L * c.fs, i0, DEFAULT_ORDER)
                y += v
                parts[(link, "tm")] = v
            if c.oms:
                v = self.secondary("oms", link, i0, i1)
                y += v
                parts[(link, "oms")] = v
            if gw is not None:
                y += gw[link]
                parts[(link, "gw")] = gw[link]
            out[link] = y
        return (out, parts) if components else out


def simulate_chunk(config, i0, i1, simulator=None):
    """The six y series [fractional frequency] for global samples [i0, i1): {link: array}.

    Byte-identical to the same samples of any other chunking (module docstring). Pass a
    :class:`Simulator` to reuse its FIR-block cache across consecutive chunks. Without one, every call
    recomputes the test-mass and optical-path FIR blocks it touches (about a second per 2^18 samples on a
    loaded 2-core machine): for a scheduler, chunks of a multiple of :data:`SEC_BLOCK` aligned on it are the
    cheapest. A Simulator caches without locks; give each thread its own.
    """
    return (simulator or Simulator(config)).chunk(i0, i1)


def simulate(config, write=None, chunk=1 << 17, progress=None):
    """Simulate all ``config.n`` samples in chunks of ``chunk`` samples (bounded memory).

    ``write(i0, {link: y})`` stores each chunk (e.g. into a chunked HDF5 file); without it the series are
    returned in memory as {link: array}.
    """
    chunk = int(chunk)
    if chunk < 1:
        raise InputError(f"chunk must be a positive number of samples, got {chunk}")
    sim = Simulator(config)
    store = None if write is not None else {link: np.empty(config.n) for link in LINKS}
    for i0 in range(0, config.n, chunk):
        i1 = min(i0 + chunk, config.n)
        y = sim.chunk(i0, i1)
        if write is not None:
            write(i0, y)
        else:
            for link in LINKS:
                store[link][i0:i1] = y[link]
        if progress is not None:
            progress.update(i1 - i0)
    return store


def light_time_grid(provider, t0, duration, step=LIGHT_TIME_STEP):
    """(t [s], {link: L [s]}, {link: Ldot}) on a grid of ``step`` covering [t0 - 60 s, t0 + duration + 60 s],
    clipped to the provider's span: what a data file stores so that it can be processed without the orbit."""
    lo, hi = provider.span
    a = max(lo, t0 - 60.0)
    b = min(hi, t0 + duration + 60.0)
    m = max(int(math.ceil((b - a) / step)), 1)
    t = a + (b - a) * np.arange(m + 1) / m
    return t, {l: np.asarray(provider.L(l, t), dtype=float) for l in LINKS}, \
        {l: np.asarray(provider.Ldot(l, t), dtype=float) for l in LINKS}
