"""Optimal signal-to-noise ratio of a quasi-monochromatic GW source in a TDI combination, along the orbit.

**Signal.** A plane wave from the sky direction Omega travels along ``k = -Omega``; its polarisations are
``h_A(t) = Re[H_A exp(i Phi(t))]`` (A = +, x, on the tensors ``e^+ = u u - v v``, ``e^x = u v + v u`` of the
source's frame; :class:`Wave`), with ``Phi(t) = 2 pi f0 (t - t_ref) + pi fdot (t - t_ref)^2 - phi0`` at the
origin of the orbit's frame (the geocentre). A combination's output is then

    s(t) = Re[S(t) exp(i Phi(t))],   S(t) = sum_A H_A sum_l c_l(f, t) F^A_l(f, t),   f = f(t) = dPhi/dt / 2 pi,   (1)

with ``F^A_l`` the one-arm response of link l (Estabrook & Wahlquist 1975; :mod:`.sensitivity`, Eq. 1) and
``c_l`` the combination's link coefficients (:mod:`.sensitivity`, Eq. 2), both from the constellation at time
t: spacecraft positions from the orbit, the plan's event offsets from its light times. They change on the
orbit's time scale (TianQin's triangle turns about its normal, fixed towards RX J0806.3+1527, in 3.65 d; its
arms flex by ~1e-3 over the year), slowly against the wave's period, so (1) holds to O(1 / (f T_rot)).

**Optimal SNR** (matched filter with the exact template; e.g. Cutler 1998, PRD 57, 7089, Eq. 2.3; Maggiore,
*Gravitational Waves* Vol. 1, Eq. 7.51): ``rho^2 = 4 int_0^inf |s~(f)|^2 / S_n(f) df``. For the narrow-band
s(t) of (1), with S_n smooth across the few bins the modulation spreads the signal over, Parseval's theorem
(``int s^2 dt = 2 int_0^inf |s~|^2 df``) and ``<s^2> = |S|^2 / 2`` over a wave period give

    rho^2 = 2 / S_n(f0) int s(t)^2 dt = int |S(t)|^2 / S_n(f(t), t) dt,                             (2)

where ``S_n(f, t)`` is the combination's secondary-noise PSD (:mod:`.sensitivity`, Eq. 5; locally
stationary: the arms at time t). Eq. (2) is evaluated by the midpoint rule on cells of ``step`` seconds
(default :data:`DEFAULT_STEP`; |S|^2 is smooth, varying at up to four times the rotation frequency, period
0.9 d, so the rule's error is its h^2 end term ``h^2 / 24 [rate']`` at each window's ends: for J0806, almost on
the rotation axis, 3600 s cells differ from 300 s cells by 4e-8 over 30 days; for a source 20 deg off the
axis by < 1e-5 over 20 days, tested) and accumulated: :func:`snr_track` returns ``sqrt(cumulative rho^2)``.
The time-domain route (:func:`snr_time_domain`; tests/test_snr_timedomain.py) applies the combination to
sampled link responses and evaluates ``4 sum |s~|^2 / S_n df`` on the FFT: for J0806 over 7 days the two agree
to 3e-4 (X16-1) and 5e-5 (A, E).

Precision: ``S = sum c_l F_l`` is summed directly, so a near-null channel loses the digits its cancellation
costs: T at 6 mHz (signal ~1e-5 of its terms) agrees with the sensitivity module's cancellation-free arm sums
(:func:`.sensitivity.direction_amplitudes`) to ~1e-4 on the orbit, X16-1, alpha12-1 and A to 1e-10 or better
(measured; X16-1, A and E tested to 1e-9).

**Several channels.** For channels a, b, ... with signals S_a and the noise cross-spectral matrix
``G_ab = <n_a n_b^*> = c_b^H N c_a`` (from the same link matrix N), the optimal network SNR is
``rho^2 = int S^H G^-1 S dt``; at one frequency every laser-free combination lies in the same
three-dimensional space of link coefficients, so any three independent channels (A, E, T; X, Y, Z; X16-1, Y, Z)
give the same network SNR (tested); when the noise is uncorrelated (G diagonal, true of A, E, T on an equal-arm
triangle with equal noises: Prince et al. 2002, PRD 66, 122002) it is the sum of the channels' rho^2.
:func:`snr_track` gives both and the largest noise coherence ``|C_ab| / sqrt(C_aa C_bb)`` along the orbit,
so the condition is measured, not assumed.

**Observing schedule.** ``schedule="tianqin"``: TianQin's "three months on, three months off" observing scheme,
defined in :mod:`tdialgebra.evaluation.schedule` (the one home of the windows, also the simulator's mask): on
during ``[2 j Q, (2 j + 1) Q)`` from the orbit's epoch, ``Q = JULIAN_YEAR / 4``. Each cell of the grid is
weighted by its fraction of on-time (exact for the windows' edges).

>>> import numpy as np
>>> schedule_weights(np.array([0.0, QUARTER / 2, QUARTER, 1.5 * QUARTER, 2 * QUARTER]), "tianqin").tolist()
[1.0, 1.0, 0.0, 0.0]
"""

import math
from dataclasses import dataclass

import numpy as np

from orbits.base.errors import InputError
from orbits.links import LINK_ENDS, LINK_INDEX, LINKS
from tdialgebra.evaluation.compile import CompiledLoop, compile_loop
from tdialgebra.evaluation.schedule import (  # noqa: F401 - the schedule's names, served here as before
    JULIAN_YEAR,
    QUARTER,
    SCHEDULES,
    observing_windows,
    schedule_weights,
)

C_LIGHT = 299_792_458.0  # [m/s] exact (SI); repeated (evaluation imports only orbits.base.errors/links)
DEFAULT_STEP = 3600.0  # [s] cells of Eq. (2) (error below 1e-5: module docstring)
TEST_MASS_MODELS = ("spacecraft", "arm")
REACH = 30.0  # [s] a cell's middle stays this far inside the orbit's span (the plans reach ~10 s around it)
BLOCK = 1 << 15  # grid times evaluated together (memory: ~100 complex arrays of this length per channel)


# --------------------------------------------------------------------------------------------------
# the wave


@dataclass(frozen=True)
class Wave:
    """A quasi-monochromatic plane wave in the orbit's frame: everything Eq. (1) needs.

    k : (3,) propagation direction (unit, ``-Omega``); u, v : (3,) the source frame's polarisation axes
    (``u x v = k`` not required; e^+ = u u - v v, e^x = u v + v u); H_plus, H_cross : complex amplitudes;
    f0 [Hz] at t_ref [s], fdot [Hz/s], phi0 [rad]: ``Phi(t) = 2 pi f0 tau + pi fdot tau^2 - phi0``.
    """

    k: np.ndarray
    u: np.ndarray
    v: np.ndarray
    H_plus: complex
    H_cross: complex
    f0: float
    fdot: float = 0.0
    t_ref: float = 0.0
    phi0: float = 0.0
    name: str = ""

    def frequency(self, t):
        """f(t) [Hz]."""
        return self.f0 + self.fdot * (np.asarray(t, dtype=float) - self.t_ref)

    def phase(self, t):
        """Phi(t) [rad]."""
        tau = np.asarray(t, dtype=float) - self.t_ref
        return 2.0 * np.pi * self.f0 * tau + np.pi * self.fdot * tau ** 2 - self.phi0

    def strain(self, t):
        """(h_+, h_x) at the origin at times t: ``Re[H_A exp(i Phi)]``."""
        e = np.exp(1j * self.phase(t))
        return np.real(self.H_plus * e), np.real(self.H_cross * e)


def wave_of(source):
    """The :class:`Wave` of a :class:`tdialgebra.evaluation.gw.sources.GalacticBinary` (its conventions: basis
    (k, u, v) of ``sky_basis`` in the orbit's equatorial frame, ``h_A = Re[P_A exp(i Phi)]`` with
    ``Phi = phase + 2 pi f tau + pi fdot tau^2``), or a Wave as is.

    Only quasi-monochromatic sources have the slowly varying form (1); a strain table is refused.
    """
    if isinstance(source, Wave):
        return source
    from tdialgebra.evaluation.gw.sources import GalacticBinary

    if not isinstance(source, GalacticBinary):
        raise InputError(f"source {getattr(source, 'name', source)!r} is not a galactic binary: the SNR along the "
                         "orbit (Eq. 2) needs a quasi-monochromatic source (amplitude, frequency, fdot)")
    k, u, v = source.basis("equatorial")
    hp, hx = source.complex_amplitudes()
    return Wave(k, u, v, hp, hx, float(source.frequency), float(source.fdot), float(source.t_ref),
                -float(source.phase), source.name)


# --------------------------------------------------------------------------------------------------
# channels: weighted sums of compiled loops


@dataclass(frozen=True)
class Channel:
    """A TDI channel as ``sum_j w_j loop_j``: one loop (weight 1), or A/E/T as sums of alpha, beta, gamma."""

    name: str
    parts: tuple  # ((weight, CompiledLoop), ...)

    @classmethod
    def of(cls, item, name=None):
        """From a catalog entry (loop and anchor; a linear entry's ``components``: A2, E2, T2, A_opt, ...; A_opt,
        E_opt, T_opt also by name via :data:`OPTIMAL`), a loop or a CompiledLoop."""
        from tdialgebra.algebra.first_generation import OPTIMAL, first_generation

        if isinstance(item, Channel):
            return item
        if isinstance(item, dict):
            label = name or item.get("name")
            if item.get("loop") is not None:
                return cls(label, ((1.0, compile_loop(item["loop"], anchor=item.get("anchor"), name=label)),))
            if item.get("components"):  # a linear combination of catalogued loops (catalogs/SCHEMA.md)
                return cls(label, tuple((float(c["weight"]), compile_loop(c["loop"], anchor=c["anchor"],
                                                                          name=c["name"]))
                                        for c in item["components"]))
            item = label
        if isinstance(item, str) and item in OPTIMAL:
            parts = []
            for part, w in OPTIMAL[item].items():
                comb = first_generation(part)
                parts.append((float(w), compile_loop(comb.loop, anchor=comb.anchor, name=part)))
            return cls(name or item, tuple(parts))
        compiled = item if isinstance(item, CompiledLoop) else compile_loop(item)
        return cls(name or compiled.name or str(compiled.loop), ((1.0, compiled),))


def channel_terms(channel, provider, t):
    """``[(coefficient, link index, offset (nt,) [s])]``: each step's sign x weight, link and reception event
    offset from the anchor time t, from the plans on the provider (as :func:`.sensitivity.plan_terms`)."""
    terms = []
    for w, compiled in channel.parts:
        _, events = compiled.evaluate(provider, t, return_events=True, offsets=True)
        for k, (link, s) in enumerate(compiled.steps):
            recv = k + 1 if s > 0 else k
            terms.append((w * float(s), LINK_INDEX[link], events[recv]))
    return terms


def coefficients_along(terms, f):
    """``c_l(f(t), t)`` (:mod:`.sensitivity` Eq. 2) along the grid: (6, nt) complex."""
    c = np.zeros((6, f.size), dtype=complex)
    for coeff, li, offset in terms:
        c[li] += coeff * np.exp(2j * np.pi * f * offset)
    return c


# --------------------------------------------------------------------------------------------------
# response and noise on a track of geometries


def _links_geometry(positions):
    """Unit vectors n (6, nt, 3), geometric light times L (6, nt) [s] and (x_s + x_r) / c (6, nt, 3) [s]."""
    xs = np.stack([positions[:, LINK_ENDS[l][0] - 1] for l in LINKS])  # (6, nt, 3)
    xr = np.stack([positions[:, LINK_ENDS[l][1] - 1] for l in LINKS])
    d = xr - xs
    dist = np.linalg.norm(d, axis=2)
    return d / dist[..., None], dist / C_LIGHT, (xs + xr) / C_LIGHT


def link_transfer(positions, f, wave, geometry=None):
    """``sum_A H_A F^A_l(f, t)`` of :mod:`.sensitivity` Eq. (1) for the wave, per link: (6, nt) complex.

    positions : (nt, 3, 3) [m], row j - 1 of ``positions[i]`` is S_j at grid time i; f : (nt,) [Hz];
    geometry : ``_links_geometry(positions)`` if already computed.
    """
    n, L, mid = _links_geometry(positions) if geometry is None else geometry
    nu, nv = n @ wave.u, n @ wave.v  # (6, nt)
    xi = wave.H_plus * (nu ** 2 - nv ** 2) + wave.H_cross * (2.0 * nu * nv)
    kn, kx = n @ wave.k, mid @ wave.k
    fl = f[None, :] * L
    return xi * (-1j * np.pi * fl * np.sinc(fl * (1.0 - kn))) * np.exp(-1j * np.pi * (fl + f[None, :] * kx))


def _masses(f, L, test_mass):
    """{test mass: {link index: a_l (nt,)}} of :mod:`.sensitivity` Eq. (5) (delayed at the emitter, -1 at the receiver)."""
    masses = {}
    for li, l in enumerate(LINKS):
        s, r = LINK_ENDS[l]
        key_s, key_r = ((s, l[0]), (r, l[0])) if test_mass == "arm" else ((s, None), (r, None))
        masses.setdefault(key_s, {})[li] = np.exp(-2j * np.pi * f * L[li])
        masses.setdefault(key_r, {})[li] = -1.0
    return masses


def _noise_parts(cs, positions, L, f, model, test_mass, geometry=None):
    """S_opt (nt,), S_accel (nt,) and, per test mass, ``sum_l a_l c_l n_l`` (nch, nt, 3) (Eq. 5's factors)."""
    if test_mass not in TEST_MASS_MODELS:
        raise InputError(f"test-mass model {test_mass!r}: choose one of {', '.join(TEST_MASS_MODELS)}")
    n = (_links_geometry(positions) if geometry is None else geometry)[0]
    vs = [sum(cs[:, li, :, None] * np.asarray(a)[..., None] * n[li][None] for li, a in coeffs.items())
          for coeffs in _masses(f, L, test_mass).values()]
    return np.asarray(model.s_opt(f), dtype=float), np.asarray(model.s_accel(f), dtype=float), vs


def noise_cross_spectra(cs, positions, L, f, model, test_mass="spacecraft", geometry=None):
    """``c_a^H N c_b`` (:mod:`.sensitivity` Eq. 5) for channels a, b along the grid: (nch, nch, nt) complex [1/Hz].

    cs : (nch, 6, nt) link coefficients; L : (6, nt) the provider's light times [s]. N is never formed: the
    test-mass part is ``sum_masses (sum_l a_l c_a,l n_l)^* . (sum_m a_m c_b,m n_m)``.
    """
    s_opt, s_acc, vs = _noise_parts(cs, positions, L, f, model, test_mass, geometry)
    out = np.einsum("alt,blt->abt", cs.conj(), cs) * s_opt
    for v in vs:
        out += np.einsum("atx,btx->abt", v.conj(), v) * s_acc
    return out


def noise_psd(cs, positions, L, f, model, test_mass="spacecraft", geometry=None):
    """The diagonal of :func:`noise_cross_spectra`: each channel's S_n along the grid, (nch, nt) [1/Hz]."""
    s_opt, s_acc, vs = _noise_parts(cs, positions, L, f, model, test_mass, geometry)
    out = np.sum(np.abs(cs) ** 2, axis=1) * s_opt
    for v in vs:
        out += np.sum(np.abs(v) ** 2, axis=2) * s_acc
    return out


# --------------------------------------------------------------------------------------------------
# the schedule and the integral


# schedule_weights, observing_windows: tdialgebra.evaluation.schedule (the one home of TianQin's windows)


@dataclass
class Track:
    """The constellation along the orbit: a position provider (``position(sat, t)`` -> (3,) + t.shape [m],
    ``span``; :class:`tdialgebra.evaluation.provider.PositionProvider`) and a light-time provider, in one frame."""

    positions: object
    provider: object
    label: str = ""

    @property
    def span(self):
        """The times [s] where both providers are defined."""
        a, b = self.provider.span
        c, d = getattr(self.positions, "span", (a, b))
        return max(a, c), min(b, d)

    def at(self, t):
        """(nt, 3, 3) [m]: row j - 1 of ``at(t)[i]`` is S_j at ``t[i]``."""
        t = np.asarray(t, dtype=float)
        return np.stack([np.asarray(self.positions.position(s, t), dtype=float) for s in (1, 2, 3)]).transpose(2, 0, 1)


def grid(t_start, duration, step=DEFAULT_STEP):
    """Cell edges covering [t_start, t_start + duration] with cells of at most ``step`` [s]."""
    if not (duration > 0 and math.isfinite(duration)):
        raise InputError(f"duration must be a positive number of seconds, got {duration!r}")
    if not (step > 0 and math.isfinite(step)):
        raise InputError(f"step must be a positive number of seconds, got {step!r}")
    n = max(int(math.ceil(duration / step)), 1)
    return t_start + duration * np.arange(n + 1) / n


#: The quasi-orthogonal channels combined by default when at least two of one generation are among the channels:
#: second generation A2, E2, T2 (PyTDI's ortho) and first generation A_opt, E_opt, T_opt (Prince et al. 2002).
ORTHOGONAL = ("A2", "E2", "T2")
ORTHOGONAL_FIRST = ("A_opt", "E_opt", "T_opt")


def snr_track(wave, channels, track, t_start, duration, step=DEFAULT_STEP, schedule="continuous", model=None,
              test_mass="spacecraft", combine=None):
    """Eq. (2) along the orbit for each channel, and for a group of channels together.

    ``channels``: catalog entries, loops or :class:`Channel`; ``combine``: names of the channels to combine
    (default: those of A2, E2, T2 present if at least two, else those of the first-generation A_opt, E_opt,
    T_opt). Returns ``{"t": cell midpoints (nt,) [s],
    "edges", "weight" (observed fraction per cell), "names", "rate": (nch, nt) d(rho^2)/dt [1/s],
    "cumulative": (nch, nt) rho^2 up to each cell's end, "snr": (nch,), "signal_power": (nch,) observed
    int |S|^2 dt, "S_n_mean": (nch,) [1/Hz] time-weighted mean S_n(f(t), t), "observed_s", and "combined":
    {"names", "network_snr": int S^H C^-1 S dt (optimal for correlated noise), "sum_of_squares_snr": sqrt of the
    sum of the channels' rho^2 (equal to it when the noise is uncorrelated), "max_coherence": largest
    |C_ab| / sqrt(C_aa C_bb) of the group over the grid, "cumulative": network rho^2 (nt,)} or None}``.
    """
    from tdialgebra.evaluation.noise import PAPER_MODEL

    model = PAPER_MODEL if model is None else model
    wave = wave_of(wave)
    channels = [Channel.of(c) for c in channels]
    names = [c.name for c in channels]
    if combine is None:
        combine = [n for n in names if n in ORTHOGONAL]
        if len(combine) < 2:
            combine = [n for n in names if n in ORTHOGONAL_FIRST]
        combine = combine if len(combine) >= 2 else []
    missing = [n for n in combine if n not in names]
    if missing:
        raise InputError(f"cannot combine {', '.join(missing)}: not among the channels {', '.join(names)}")
    group = [names.index(n) for n in combine]
    lo, hi = track.span
    edges = grid(t_start, duration, step)
    t = 0.5 * (edges[1:] + edges[:-1])
    if not (math.isfinite(t_start) and lo <= t_start and t_start + duration <= hi and lo + REACH <= t[0]
            and t[-1] <= hi - REACH):
        raise InputError(f"[{t_start:.0f}, {t_start + duration:.0f}] s (cells of {step:g} s, evaluated at their "
                         f"middles, {REACH:g} s clear of the ends) is outside the orbit's span [{lo:.0f}, {hi:.0f}] s")
    nch = len(channels)
    power, noise = np.zeros((nch, t.size)), np.zeros((nch, t.size))
    net_rate = np.zeros(t.size)
    coherence = 0.0
    for b0 in range(0, t.size, BLOCK):
        sl = slice(b0, b0 + BLOCK)
        tb = t[sl]
        f = np.asarray(wave.frequency(tb), dtype=float)
        pos = track.at(tb)
        L = np.stack([np.asarray(track.provider.L(l, tb), dtype=float) for l in LINKS])
        geo = _links_geometry(pos)
        transfer = link_transfer(pos, f, wave, geo)  # (6, nb)
        cs = np.stack([coefficients_along(channel_terms(ch, track.provider, tb), f) for ch in channels])
        S = np.einsum("alt,lt->at", cs, transfer)  # (nch, nb)
        power[:, sl] = np.abs(S) ** 2
        if group:
            C = noise_cross_spectra(cs[group], pos, L, f, model, test_mass, geo)  # (ng, ng, nb)
            ng = len(group)
            diag = C[np.arange(ng), np.arange(ng)].real
            coh = np.abs(C) / np.sqrt(diag[:, None] * diag[None, :])
            coh[np.arange(ng), np.arange(ng)] = 0.0
            coherence = max(coherence, float(coh.max()))
            net_rate[sl] = _network_rate(S[group], C)
        rest = [i for i in range(nch) if i not in group]
        if rest:
            noise[rest, sl] = noise_psd(cs[rest], pos, L, f, model, test_mass, geo)
        if group:
            noise[group, sl] = diag
    with np.errstate(divide="ignore", invalid="ignore"):
        rate = np.where(noise > 0, power / np.where(noise > 0, noise, 1.0), 0.0)
    base = {"t": t, "edges": edges, "names": names, "rate": rate, "power": power, "noise": noise,
            "net_rate": net_rate, "group": list(combine), "max_coherence": coherence, "step_s": float(step)}
    return accumulate(base, schedule)


def accumulate(result, schedule="continuous", t_end=None):
    """The sums of :func:`snr_track` for another schedule or an earlier end ``t_end`` [s] (on the cells of the
    same grid, the last one cut at t_end): per-cell rates are computed once, e.g. for 3 months and 5 years."""
    edges = np.asarray(result["edges"], dtype=float)
    keep = edges.size - 1
    if t_end is not None:
        if not edges[0] < t_end <= edges[-1]:
            raise InputError(f"t_end {t_end!r} s must lie in ({edges[0]:.0f}, {edges[-1]:.0f}] s")
        keep = int(np.searchsorted(edges, t_end, side="left"))  # cells [0, keep), the last cut at t_end
        edges = np.concatenate([edges[:keep], [t_end]])
    weight = schedule_weights(edges, schedule)
    w = weight * np.diff(edges)
    rate, power, noise = (np.asarray(result[k])[:, :keep] for k in ("rate", "power", "noise"))
    net_rate = np.asarray(result["net_rate"])[:keep]
    names, group = result["names"], result["group"]
    idx = [names.index(n) for n in group]
    cumulative = np.cumsum(rate * w, axis=1)
    observed = float(w.sum())
    combined = None
    if idx:
        combined = {"names": list(group), "network_snr": float(np.sqrt(np.sum(net_rate * w))),
                    "cumulative": np.cumsum(net_rate * w),
                    "sum_of_squares_snr": float(np.sqrt(cumulative[idx, -1].sum())),
                    "max_coherence": result["max_coherence"]}
    out = dict(result)
    out.update({"t": np.asarray(result["t"])[:keep], "edges": edges, "weight": weight, "cumulative": cumulative,
                "snr": np.sqrt(cumulative[:, -1]), "signal_power": (power * w).sum(axis=1),
                "S_n_mean": (noise * w).sum(axis=1) / observed if observed > 0 else np.full(len(names), np.nan),
                "observed_s": observed, "schedule": schedule, "combined": combined,
                "duration_s": float(edges[-1] - edges[0])})
    return out


def _network_rate(S, C):
    """``S^H G^-1 S`` per grid time, ``G_ab = <n_a n_b^*> = C_ba`` (C = :func:`noise_cross_spectra`, whose
    ``c_a^H N c_b`` is ``<n_a^* n_b>``): S (nch, nt), C (nch, nch, nt); channels with no noise are dropped."""
    diag = C[np.arange(S.shape[0]), np.arange(S.shape[0])].real
    keep = np.all(diag > 0, axis=1)
    S, C = S[keep], C[keep][:, keep]
    if S.shape[0] == 0:
        return np.zeros(S.shape[1])
    Ct = np.moveaxis(C, 2, 0).transpose(0, 2, 1)  # G: (nt, n, n)
    x = np.linalg.solve(Ct, S.T[..., None])[..., 0]  # (nt, n)
    return np.einsum("ta,ta->t", S.T.conj(), x).real


# --------------------------------------------------------------------------------------------------
# the time-domain route: the combination applied to sampled link responses, rho^2 = 4 sum |s~|^2 / S_n df


def apply_channel(channel, data, t0, fs, provider, order=None):
    """A channel on sampled one-way data ``{link: y}`` from ``t0`` [s] at ``fs`` [Hz]: ``sum_j w_j out_j`` with
    each loop applied by the time-domain processor (:func:`.timedomain.process.apply_combination`, the plan's
    exact event offsets). Returns ``(output, (lo, hi))``, the valid range being the loops' common one."""
    from tdialgebra.evaluation.timedomain import process
    from tdialgebra.evaluation.timedomain.lagrange import DEFAULT_ORDER

    channel = Channel.of(channel)
    out, lo, hi = None, 0, None
    for w, compiled in channel.parts:
        o, (a, b) = process.apply_combination(compiled, data, t0, fs, provider, order=order or DEFAULT_ORDER)
        out = w * o if out is None else out + w * o
        lo, hi = max(lo, a), b if hi is None else min(hi, b)
    return out, (lo, hi)


def channel_noise_psd(channel, track, t, f, model=None, test_mass="spacecraft"):
    """S_n(f) [1/Hz] (nf,) of a channel with the constellation frozen at time ``t`` [s] (:mod:`.sensitivity` Eq. 5)."""
    from tdialgebra.evaluation.noise import PAPER_MODEL

    model = PAPER_MODEL if model is None else model
    f = np.asarray(f, dtype=float)
    tt = np.array([float(t)])
    terms = channel_terms(Channel.of(channel), track.provider, tt)
    c = coefficients_along(terms, f)  # offsets (1,) broadcast over f
    L = np.stack([np.asarray(track.provider.L(l, tt), dtype=float) for l in LINKS])
    return noise_psd(c[None], track.at(tt), L, f, model, test_mass)[0]


def inner_product(a, b, fs, S_n, band=None):
    """``(a|b) = 4 Re sum_k a~_k b~_k^* / S_n(f_k) df`` over the positive frequencies of the rfft grid.

    a, b : real series (same length N) at ``fs`` [Hz]; ``a~ = dt rfft(a)``, ``df = fs / N``; S_n : (N//2 + 1,)
    [1/Hz] on ``rfftfreq(N, 1/fs)`` (the DC bin is left out); ``band`` = (f_lo, f_hi) [Hz] restricts the sum.
    Parseval: for white S_n and the full band, ``(a|a) = 2 sum a^2 dt / S_n``.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    n = a.size
    A, B = np.fft.rfft(a) / fs, np.fft.rfft(b) / fs
    f = np.fft.rfftfreq(n, 1.0 / fs)
    w = np.ones(A.size)
    w[0] = 0.0
    if n % 2 == 0:
        w[-1] = 0.5  # the Nyquist bin counts once in the two-sided sum
    if band is not None:
        w[(f < band[0]) | (f > band[1])] = 0.0
    keep = w > 0
    return float(4.0 * np.sum(w[keep] * (A[keep] * B[keep].conj()).real / np.asarray(S_n)[keep]) * fs / n)


SOURCE_BAND = 0.25  # the time-domain sum runs over f0 (1 +- SOURCE_BAND): the source's band


def snr_time_domain(sources, channel, track, t0, fs, n, model=None, test_mass="spacecraft", order=None, band=None):
    """The time-domain route for one channel: the six link responses of ``sources`` (:func:`.gw.response.link_responses`,
    the exact emission and reception events) sampled at ``fs`` from ``t0``, the channel applied, and
    ``rho = sqrt((s|s))`` over ``band`` [Hz] (default the first source's ``f0 (1 +- SOURCE_BAND)``) with S_n from
    the constellation at the valid span's middle.

    The band matters where S_n falls steeply away from f0: the valid span cuts the sinusoid off abruptly, and
    the cut's leakage (power ~ 1 / (f - f0)^2, a fraction ~ 2 / (pi^2 T f0 SOURCE_BAND) of the signal outside
    the band: 1e-3 for a day at 6 mHz) would be weighted by 1 / S_n there; X16-1's S_n vanishes as f^2 at low
    f (its 1 - D^4 factor), so over the full band the cut alone would add 40% to its two-day SNR.

    Returns ``{"snr", "signal": s over the valid span, "valid": (lo, hi), "t_valid": (t_lo, t_hi) [s], "f", "S_n",
    "band"}``.
    """
    from tdialgebra.evaluation.gw.response import link_responses

    sources = list(sources)
    if band is None:
        f0 = float(sources[0].frequency)
        band = (f0 * (1.0 - SOURCE_BAND), f0 * (1.0 + SOURCE_BAND))
    t = t0 + np.arange(int(n)) / fs
    y = link_responses(sources, t, track.provider, track.positions)
    out, (lo, hi) = apply_channel(channel, y, t0, fs, track.provider, order)
    s = out[lo:hi]
    f = np.fft.rfftfreq(s.size, 1.0 / fs)
    f[0] = f[1]  # the DC bin is not used; keep S_n finite there
    mid = t0 + 0.5 * (lo + hi - 1) / fs
    S_n = channel_noise_psd(channel, track, mid, f, model, test_mass)
    return {"snr": math.sqrt(max(inner_product(s, s, fs, S_n, band), 0.0)), "signal": s, "valid": (lo, hi),
            "t_valid": (t0 + lo / fs, t0 + (hi - 1) / fs), "f": f, "S_n": S_n, "band": band}


def snr_of_samples(source, channel, track, data, t0, fs, schedule="continuous", model=None, test_mass="spacecraft",
                   order=None, band=None, step=600.0):
    """The SNR of a source in sampled one-way data with gaps (issue 26: ``tqtdi snr --data``), three ways.

    ``data``: {link: y} from ``t0`` [s] at ``fs`` [Hz], NaN at missing samples (a schedule's off windows, gaps).
    The channel is applied by the processor (a sample is valid where no term's stencil touched a gap: the mask
    M); the template s is the source's link responses (:func:`.gw.response.link_responses`, the exact events)
    through the same channel, both zeroed outside M. Each observing window of ``schedule`` is taken apart (its
    own FFT, S_n the model's from the constellation at the mean time of its valid samples:
    :func:`channel_noise_psd`, locally stationary) and the inner products summed over ``band`` (default f0 (1 +- :data:`SOURCE_BAND`)):

    - ``matched_filter_snr``: ``(d|s) / sqrt((s|s))`` (:func:`matched_filter_snr`): for d = s + n, normal with
      mean ``sqrt((s|s))`` and unit variance (Maggiore 2007, Sec. 7.3) whatever cuts M makes (a cut changes the
      noise's spectrum in the band, hence the variance a little, never the mean);
    - ``optimal_snr``: ``sqrt((s|s))`` of the masked template;
    - ``predicted_snr``: Eq. (2) on the orbit, each cell of ``step`` seconds (:func:`snr_track`'s rates) weighted
      by its fraction of valid samples: what the optimal SNR must be;
    - ``scheduled_snr``: Eq. (2) with the schedule's weights over the data's span (:func:`accumulate`), the
      schedule-weighted optimal SNR, which differs from ``predicted_snr`` only by the samples the edges and the
      gaps' widening lost (``valid_fraction`` against ``observed_fraction``).
    """
    from tdialgebra.evaluation.gw.response import link_responses
    from tdialgebra.evaluation.schedule import schedule_weights

    channel = Channel.of(channel)
    n = len(next(iter(data.values())))
    if n < 2:
        raise InputError("the data hold fewer than two samples")
    if band is None:
        f0 = float(source.frequency)
        band = (f0 * (1.0 - SOURCE_BAND), f0 * (1.0 + SOURCE_BAND))
    t = t0 + np.arange(n) / fs
    signal = link_responses([source], t, track.provider, track.positions)
    s, (lo, hi) = apply_channel(channel, signal, t0, fs, track.provider, order)
    d, _ = apply_channel(channel, data, t0, fs, track.provider, order)
    mask = np.isfinite(d) & np.isfinite(s)
    mask[:lo] = mask[hi:] = False
    if not mask.any():
        raise InputError("no valid output sample: the gaps and edges took every sample")
    s, d = np.where(mask, s, 0.0), np.where(mask, d, 0.0)
    ss = ds = 0.0
    for a, b in _window_samples(t0, fs, n, schedule):  # each observing window apart: its own S_n, its own FFT
        if not mask[a:b].any():
            continue
        f = np.fft.rfftfreq(b - a, 1.0 / fs)
        f[0] = f[1]
        mid = t0 + (a + float(np.mean(np.flatnonzero(mask[a:b])))) / fs  # the window's valid samples' mean time
        S_n = channel_noise_psd(channel, track, mid, f, model, test_mass)
        ss += inner_product(s[a:b], s[a:b], fs, S_n, band)
        ds += inner_product(d[a:b], s[a:b], fs, S_n, band)
    rates = snr_track(source, [channel], track, t0, n / fs, step=step, model=model, test_mass=test_mass)
    cell = np.clip(np.searchsorted(rates["edges"], t, side="right") - 1, 0, rates["t"].size - 1)
    counts = np.bincount(cell, minlength=rates["t"].size)
    inside = np.bincount(cell, weights=mask.astype(float), minlength=rates["t"].size)
    w = np.where(counts > 0, inside / np.maximum(counts, 1), 0.0)  # each cell's valid fraction
    predicted = float(np.sqrt(np.sum(rates["rate"][0] * w * np.diff(rates["edges"]))))
    scheduled = accumulate(rates, schedule)
    edges = np.array([t0, t0 + n / fs])
    return {"matched_filter_snr": ds / math.sqrt(ss) if ss > 0 else 0.0,
            "optimal_snr": math.sqrt(max(ss, 0.0)), "predicted_snr": predicted,
            "scheduled_snr": float(scheduled["snr"][0]), "valid_fraction": float(mask.mean()),
            "observed_fraction": float(schedule_weights(edges, schedule)[0]), "valid": mask, "band": band,
            "schedule": schedule}


def _window_samples(t0, fs, n, schedule):
    """[(a, b)] sample ranges of the schedule's observing windows in the n samples from t0 (one, all of them,
    when continuous; the off samples between windows belong to none)."""
    from tdialgebra.evaluation.schedule import observed_runs, observed_samples

    if schedule == "continuous":
        return [(0, int(n))]
    return observed_runs(observed_samples(t0, fs, 0, n, schedule))


def taper(n, alpha=0.2):
    """A Tukey window of n samples (cosine tapers over ``alpha / 2`` of the span at each end).

    Multiply data and template by it before :func:`inner_product`: a rectangular cut leaks a combination's
    out-of-band noise into the source's band through sidelobes falling as 1/df (X16-1's noise at 0.1 Hz is
    1e8 times its PSD at 6 mHz: over six hours the leak would exceed the in-band noise 1000-fold); the taper's
    continuous slope makes them fall as 1/df^2 (power 1/df^4). The optimal SNR of the tapered template is then
    Eq. (2) with the weight w(t)^2 (:func:`tapered_snr`)."""
    from scipy.signal.windows import tukey

    return tukey(int(n), alpha)


def tapered_snr(result, t0, fs, window):
    """Eq. (2) weighted by ``window(t)^2``: the optimal SNR of a tapered template, from :func:`snr_track`'s
    per-cell rates (``result``, cells much shorter than the taper); ``window`` sampled at ``t0 + i / fs``."""
    tw = t0 + np.arange(window.size) / fs
    w2 = np.interp(result["t"], tw, window ** 2)
    return np.sqrt(np.sum(result["rate"] * w2 * result["weight"] * np.diff(result["edges"]), axis=1))


def matched_filter_snr(data, template, fs, S_n, band=None):
    """``(d|s) / sqrt((s|s))``: the matched-filter SNR of data d with the known template s (:func:`inner_product`).

    For d = s + n with Gaussian noise of PSD S_n it is normal with mean ``sqrt((s|s))`` (the optimal SNR) and
    unit variance (e.g. Maggiore 2007, Sec. 7.3)."""
    ss = inner_product(template, template, fs, S_n, band)
    return inner_product(data, template, fs, S_n, band) / math.sqrt(ss)


def measured_psd(noise, fs, f, fit_band, nperseg=4096, degree=2):
    """S_n(f) [1/Hz] measured on a noise series: Welch (Hann, 50% overlap; :func:`.timedomain.spectra.asd`), its
    shape over ``fit_band`` [Hz] from a polynomial of ``degree`` in log f fitted to log PSD, its level from the
    mean ratio of the Welch bins to that shape (the mean of a chi^2 estimate is unbiased, the mean of its log is
    not: low by ~1 / K for K averaged segments); evaluated at f (inside the band). Its scatter is that of all the
    band's Welch bins together, ~1 / sqrt(T x band) for a series of T seconds."""
    from tdialgebra.evaluation.timedomain.spectra import asd

    fw, a = asd(noise, fs, nperseg=nperseg)
    sel = (fw >= fit_band[0]) & (fw <= fit_band[1])
    if sel.sum() <= degree + 2:
        raise InputError(f"only {int(sel.sum())} Welch bins in {fit_band} Hz: lengthen the series or nperseg")
    f = np.asarray(f, dtype=float)
    if np.any((f < fit_band[0]) | (f > fit_band[1])):
        raise InputError(f"frequencies must lie in the fit band {fit_band} Hz")
    p = a[sel] ** 2
    coef = np.polyfit(np.log(fw[sel]), np.log(p), degree)
    level = np.mean(p / np.exp(np.polyval(coef, np.log(fw[sel]))))
    return level * np.exp(np.polyval(coef, np.log(f)))
