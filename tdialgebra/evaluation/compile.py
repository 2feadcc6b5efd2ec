"""Compile a loop (TDI combination) into a vectorised Delta t(t) over a light-time provider.

A loop of n steps has events 0..n; step k (0-based) leads from event k to event k+1 (docs/design.md, "Loops").
The *anchor* event's time is the evaluation time t; the other event times follow exactly, step by step:

- forward step (+1, sender -> receiver): ``t_{k+1} = t_k + L(t_{k+1})``, reception at its end event;
- backward step (-1): ``t_{k+1} = t_k - L(t_k)``, reception at its start event.

Walking from the anchor towards lower event indices a forward step is a *delay*
``t_k = t_{k+1} - L(t_{k+1})`` and a backward step an *advancement* (solve ``t_k - L(t_k) = t_{k+1}``);
towards higher indices the reverse. Advancements are solved by fixed-point iteration
``x <- tau + L(x)``, which contracts by ``|Ldot| ~ 1e-8`` per pass, until the a-posteriori error bound
is below float64 resolution (two evaluations on TianQin; see :func:`_advance`). This is the paper's nested notation with overlines
(Zhou et al. 2021, Sec. III B; Vallisneri 2005, PRD 72, 042003).

The time difference of the two ends of the loop (the paper's Delta t, Eqs. 16 and 24) is accumulated as

    Delta t(t) = sum_k s_k L_{link_k}(reception time of step k),

never as ``t_n - t_0``: a float64 epoch of 1e8 s resolves only ~1e-8 s. Event times are carried as
offsets from t (small numbers, exact to ~1e-16 s), the provider is called at ``t + offset``, and the sum
is taken of ``L - L_ref`` (exact by Sterbenz' lemma for arms within a factor 2) so the rounding floor of
a 16-link Delta t is ~1e-16 s, set by the light times' own rounding.

>>> alpha = compile_loop("->213 <-2'1'3'")
>>> print(alpha.plan())
anchor e3 = t (S1)
e2 = e3 - L3(e3)
e1 = e2 - L1(e2)
e0 = e1 - L2(e1)
e4 = e3 - L2'(e3)
e5 = e4 - L1'(e4)
e6 = e5 - L3'(e5)
Delta t = + L2(e1) + L1(e2) + L3(e3) - L2'(e3) - L1'(e4) - L3'(e5)
>>> arms = LinearArms({l: 0.5 for l in ("1", "2", "3", "1'", "2'", "3'")})
>>> float(abs(alpha(arms, [0.0, 100.0])).max())
0.0
"""

import math
from dataclasses import dataclass

import numpy as np

from orbits.base.errors import InputError, LoopError, check_positive
from orbits.links import LINKS
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.paper import paper_loops

#: The paper's named loops (first generation Sec. III A; second generation Sec. IV B, E16-3 corrected so that it
#: closes), from :mod:`tdialgebra.algebra.paper`. Anchors are the defaults (:func:`default_anchor`) except where the
#: paper's nesting fixes them.
PAPER_LOOPS = paper_loops()
DEFAULT_CHUNK = 1 << 16  # samples per block: keeps the working set in cache and memory bounded
MAX_ADVANCE_ITERATIONS = 30


@dataclass(frozen=True)
class _Op:
    """One propagation step of the plan: event ``dst`` from event ``src`` across loop step ``step``."""

    dst: int
    src: int
    step: int
    link: str
    sign: int  # the loop step's sign s_k
    kind: str  # "delay" or "advance"
    recv: int  # event at which the link's light is received


def _coerce(obj, anchor):
    """(Loop, anchor or None, name or None) from a Loop, an arrow string, (start, steps), or a catalog entry."""
    name = None
    if isinstance(obj, Loop):
        return obj, anchor, name
    if isinstance(obj, str):
        return Loop.parse(obj), anchor, name
    if isinstance(obj, dict):
        loop = obj.get("loop") or obj.get("path") or obj.get("arrow")
        if loop is None:
            raise InputError(f"catalog entry {obj!r} has no 'loop'")
        a = obj.get("anchor") if anchor is None else anchor
        return _coerce(loop, a)[0], a, obj.get("name")
    if hasattr(obj, "loop"):
        a = getattr(obj, "anchor", None) if anchor is None else anchor
        return _coerce(obj.loop, a)[0], a, getattr(obj, "name", None)
    if isinstance(obj, tuple) and len(obj) == 2 and not isinstance(obj[0], tuple):
        return Loop(obj[0], tuple(obj[1])), anchor, name
    raise InputError(
        f"cannot compile {obj!r}: give a Loop, an arrow-notation string, (start, steps) or a catalog entry"
    )


def zero_order_times(steps):
    """Event times [units of L] of a loop with equal, constant arms, relative to event 0."""
    times = [0]
    for _, sign in steps:
        times.append(times[-1] + int(sign))
    return times


def default_anchor(steps):
    """The first event of largest equal-arm time: the beams meet there and every first-generation
    event follows from it by delays only (alpha: the meeting event e3 of the paper's Eq. 15)."""
    times = zero_order_times(steps)
    return int(np.argmax(times[:-1]))


class CompiledLoop:
    """A loop with its anchor, compiled to a propagation plan; call it with a provider and times.

    ``compiled(provider, t)`` -> Delta t [s] for anchor times t [s, TDB from t0]; see :meth:`evaluate`.
    """

    def __init__(self, loop, anchor=None, name=None):
        loop, a, entry_name = _coerce(loop, anchor)
        self.loop = loop
        self.name = name if name is not None else entry_name
        self.steps = loop.steps
        n = len(self.steps)
        if a is None:
            a = default_anchor(self.steps)
        if isinstance(a, bool) or not isinstance(a, (int, np.integer)) or not 0 <= int(a) <= n:
            raise LoopError(f"anchor {a!r} out of range; this loop has events 0..{n}")
        a = int(a)
        if a == n:  # events 0 and n are the same satellite; anchor n is anchor 0 shifted by Delta t
            a = 0
        self.anchor = a
        self.ops = self._build()

    def _build(self):
        ops = []
        a = self.anchor
        for k in range(a - 1, -1, -1):  # downwards: event k from event k+1 across step k
            link, s = self.steps[k]
            if s > 0:
                ops.append(_Op(k, k + 1, k, link, s, "delay", k + 1))
            else:
                ops.append(_Op(k, k + 1, k, link, s, "advance", k))
        for k in range(a, len(self.steps)):  # upwards: event k+1 from event k
            link, s = self.steps[k]
            if s > 0:
                ops.append(_Op(k + 1, k, k, link, s, "advance", k + 1))
            else:
                ops.append(_Op(k + 1, k, k, link, s, "delay", k))
        return ops

    # -- display --------------------------------------------------------------------------------------
    def plan(self):
        """The evaluation plan in readable form (one line per event, then the Delta t sum)."""
        sat = self.loop.events
        lines = [f"anchor e{self.anchor} = t (S{sat[self.anchor]})"]
        for op in self.ops:
            if op.kind == "delay":
                lines.append(f"e{op.dst} = e{op.src} - L{op.link}(e{op.src})")
            else:
                lines.append(f"e{op.dst} = e{op.src} + L{op.link}(e{op.dst})   [advancement, fixed point]")
        terms = []
        for k, (link, s) in enumerate(self.steps):
            recv = k + 1 if s > 0 else k
            terms.append(f"{'+' if s > 0 else '-'} L{link}(e{recv})")
        lines.append("Delta t = " + " ".join(terms))
        return "\n".join(lines)

    @property
    def n_advancements(self):
        """Number of advancements in the plan (0 for the paper's first generation)."""
        return sum(op.kind == "advance" for op in self.ops)

    def __repr__(self):
        label = f"{self.name} " if self.name else ""
        return f"<CompiledLoop {label}{self.loop} anchor e{self.anchor}>"

    # -- evaluation -----------------------------------------------------------------------------------
    def __call__(self, provider, t, return_events=False, chunk=DEFAULT_CHUNK, offsets=False):
        return self.evaluate(provider, t, return_events=return_events, chunk=chunk, offsets=offsets)

    def evaluate(self, provider, t, return_events=False, chunk=DEFAULT_CHUNK, offsets=False):
        """Delta t [s] at anchor times t [s]; with ``return_events`` also the event times.

        Returns ``dt`` of t's shape, or ``(dt, events)`` with events of shape (n+1,) + t.shape: absolute
        event times [s], or with ``offsets=True`` their offsets from t [s] (exact to ~1e-16 s).
        """
        t = np.asarray(t, dtype=float)
        shape = t.shape
        flat = t.ravel()
        n_ev = len(self.steps) + 1
        dt = np.empty(flat.shape)
        events = np.empty((n_ev, flat.size)) if return_events else None
        chunk = max(int(chunk), 1)
        l_ref = None
        for lo in range(0, flat.size, chunk):
            tc = flat[lo:lo + chunk]
            if l_ref is None:
                l_ref = self._reference(provider, tc[:1])
            d, off = self._evaluate_block(provider, tc, l_ref)
            dt[lo:lo + chunk] = d
            if return_events:
                for e in range(n_ev):
                    events[e, lo:lo + chunk] = off[e] if offsets else tc + off[e]
        dt = dt.reshape(shape)
        if return_events:
            return dt, events.reshape((n_ev,) + shape)
        return dt

    def _reference(self, provider, t0):
        link = self.steps[0][0]
        value = float(np.asarray(provider.L(link, t0), dtype=float).ravel()[0])
        return value if math.isfinite(value) else 0.0

    def _evaluate_block(self, provider, t, l_ref):
        n_ev = len(self.steps) + 1
        off = [None] * n_ev
        recv_L = [None] * len(self.steps)
        off[self.anchor] = np.zeros_like(t)
        for op in self.ops:
            src = off[op.src]
            if op.kind == "delay":
                lval = np.asarray(provider.L(op.link, t + src), dtype=float)
                off[op.dst] = src - lval
                recv_L[op.step] = lval
            else:
                # advancement: dst = src + L(t + dst), the light received at the destination event
                x, lval = _advance(provider, op.link, t, src)
                off[op.dst] = x
                recv_L[op.step] = lval
        acc = np.zeros_like(t)
        count = 0
        for k, (link, s) in enumerate(self.steps):
            if s > 0:
                acc += recv_L[k] - l_ref
            else:
                acc -= recv_L[k] - l_ref
            count += s
        if count:
            acc += count * l_ref
        return acc, off


def _advance(provider, link, t, src):
    """Solve ``x = src + L(t + x)`` by fixed-point iteration to float64 resolution; returns (x, L).

    The map contracts by ``q = |Ldot|``; ``q`` is estimated by the secant ``|L(x1) - L(x0)| / |x1 - x0|``
    of the first two iterates and the iteration stops when the a-posteriori bound on the remaining error,
    ``q / (1 - q) |x_k - x_{k-1}|``, is below one unit in the last place of x (on TianQin after two
    evaluations: q ~ 1e-8, |x1 - x0| ~ L q ~ 6e-9 s). The returned L is the one that gave x
    (``x = src + L`` exactly); the light-time equation then holds to ``q |x_k - x_{k-1}|``, below 1e-16 s.
    """
    lval = np.asarray(provider.L(link, t + src), dtype=float)
    x = src + lval
    if not x.size:
        return x, lval
    eps = np.finfo(float).eps
    q = None
    for _ in range(MAX_ADVANCE_ITERATIONS):
        l_new = np.asarray(provider.L(link, t + x), dtype=float)
        x_new = src + l_new
        step = float(np.max(np.abs(l_new - lval)))  # = max |x_new - x|
        if q is None:
            # secant estimate of the contraction: |L(x1) - L(x0)| / |x1 - x0| with x1 - x0 = L(x0) > 0
            q = step / float(np.min(np.abs(lval))) if step else 0.0
            if not q < 0.5:
                raise InputError(f"advancement along link {link}: |dL/dt| ~ {q:.2g} is too large for a light time")
            scale = max(1.0, float(np.max(np.abs(x_new))))
        x, lval = x_new, l_new
        if q / (1.0 - q) * step <= eps * scale:
            return x, lval
    raise InputError(
        f"advancement along link {link} did not converge in {MAX_ADVANCE_ITERATIONS} iterations "
        "(is |Ldot| < 1 for this provider?)"
    )


def compile_loop(loop, anchor=None, name=None):
    """Compile a loop into a propagation plan that evaluates its Delta t on any light-time provider.

    Parameters
    ----------
    loop : Loop, str, (start, steps) or dict
        A :class:`~tdialgebra.algebra.loops.Loop`, arrow notation (``"->213 <-2'1'3'"``), ``(start, steps)``
        or a catalog entry (its ``loop`` and ``anchor``).
    anchor : int, optional
        The event at time t; overrides the entry's; default the first event of largest equal-arm time.
    name : str, optional
        A label (the catalog name).

    Returns
    -------
    CompiledLoop
        ``compiled(provider, t)`` is Delta t [s] at anchor times t [s] (paper Eq. 14 as a sum of light
        times, each at its reception event); ``compiled.plan()`` prints the plan.

    Examples
    --------
    alpha's Delta t on constant arms is the Sagnac sum of the three arms' two directions (paper Sec. III A):

    >>> arms = LinearArms({"1": 0.58, "2": 0.58, "3": 0.58, "1'": 0.57, "2'": 0.57, "3'": 0.57}, 0.0)
    >>> alpha = compile_loop("->213 <-2'1'3'")
    >>> float(alpha(arms, np.array([0.0]))[0])  # doctest: +ELLIPSIS
    0.03000000000...
    """
    return CompiledLoop(loop, anchor=anchor, name=name)


def delta_t(loop, provider, t, anchor=None, return_events=False):
    """Delta t [s] of a loop at anchor times t [s] over a light-time provider (one-shot :func:`compile_loop`).

    Parameters
    ----------
    loop : Loop, str, (start, steps) or dict
        As :func:`compile_loop`.
    provider : light-time provider
        ``L(link, t)``, ``Ldot(link, t)``, ``span`` (:mod:`tdialgebra.evaluation.provider`).
    t : array_like
        Anchor times [s].
    anchor : int, optional
        As :func:`compile_loop`.
    return_events : bool
        Also return the event times.

    Examples
    --------
    >>> arms = SinusoidalArms.tianqin_like()
    >>> dt = delta_t("->3'322'[22'3'3 <-2'233']33'2'2", arms, np.linspace(1e3, 1e5, 5))  # X16-1
    >>> dt.shape, bool(np.all(np.abs(dt) < 1e-11))
    ((5,), True)
    """
    return compile_loop(loop, anchor).evaluate(provider, t, return_events=return_events)


def statistics(t, dt):
    """Summary of a Delta t series: ``max |Delta t|`` (the paper's delta t), RMS, mean and when the max occurs.

    Returns
    -------
    dict
        ``max_abs`` [s] (the paper's delta t = sup over t of ``|Delta t(t)|``, Eq. 21), ``t_max`` [s] and
        ``value_at_max`` [s], ``rms`` and ``mean`` [s], ``n``.

    Examples
    --------
    >>> s = statistics([0.0, 1.0, 2.0], [1e-12, -3e-12, 2e-12])
    >>> s["max_abs"], s["t_max"], s["value_at_max"], s["n"]
    (3e-12, 1.0, -3e-12, 3)
    """
    t = np.asarray(t, dtype=float)
    dt = np.asarray(dt, dtype=float)
    if dt.size == 0:
        raise InputError("no samples")
    i = int(np.argmax(np.abs(dt)))
    return {
        "max_abs": float(abs(dt[i])),
        "t_max": float(t[i]),
        "value_at_max": float(dt[i]),
        "rms": float(np.sqrt(np.mean(dt ** 2))),
        "mean": float(np.mean(dt)),
        "n": int(dt.size),
    }


# --- synthetic light-time providers (tests, benchmarks, examples) --------------------------------------

def _links_dict(values, name):
    if isinstance(values, (int, float)):
        values = {l: float(values) for l in LINKS}
    values = {str(k): float(v) for k, v in dict(values).items()}
    missing = [l for l in LINKS if l not in values]
    if missing:
        raise InputError(f"{name} lacks links {missing}; give all of {LINKS}")
    return values


class PolynomialArms:
    """Synthetic arms ``L_l(t) = L_l + Ldot_l (t - tc) + Lddot_l (t - tc)^2 / 2`` [s] (exact, vectorised).

    With ``Lddot = 0`` these are the design notes' linear arms, on which every Ldot-closed loop has
    Delta t = O(Ldot^2 L) only.
    """

    def __init__(self, L, Ldot=0.0, Lddot=0.0, tc=0.0, span=(-1e12, 1e12)):
        self.L0 = _links_dict(L, "L")
        self.L1 = _links_dict(Ldot, "Ldot")
        self.L2 = _links_dict(Lddot, "Lddot")
        self.tc = float(tc)
        self.span = tuple(span)

    def L(self, link, t):
        x = np.asarray(t, dtype=float) - self.tc
        return self.L0[link] + x * (self.L1[link] + 0.5 * self.L2[link] * x)

    def Ldot(self, link, t):
        x = np.asarray(t, dtype=float) - self.tc
        return self.L1[link] + self.L2[link] * x

    def Lddot(self, link, t):
        return np.full(np.shape(t), self.L2[link])


class LinearArms(PolynomialArms):
    """Synthetic arms ``L_l(t) = L_l + Ldot_l (t - tc)`` [s]."""

    def __init__(self, L, Ldot=0.0, tc=0.0, span=(-1e12, 1e12)):
        super().__init__(L, Ldot, 0.0, tc, span)


class SinusoidalArms:
    """Synthetic flexing arms ``L_l(t) = L_l + A_l sin(w_l t + phi_l)`` [s]: smooth, exact derivatives.

    A fast stand-in for an orbit's light times (tests and the benchmark); TianQin-like defaults via
    :meth:`tianqin_like` (arm 0.5775 s, Sagnac offsets L_l - L_l' ~ 1e-5 s, breathing 3e-4 s (90 km) over 3.65 d, ``|Ldot|`` ~ 5e-9).
    """

    def __init__(self, L, amplitude, omega, phase, span=(0.0, 5 * 365.25 * 86400.0)):
        self.L0 = _links_dict(L, "L")
        self.A = _links_dict(amplitude, "amplitude")
        self.w = _links_dict(omega, "omega")
        self.phi = _links_dict(phase, "phase")
        self.span = tuple(span)

    @classmethod
    def tianqin_like(cls, seed=0):
        rng = np.random.default_rng(seed)
        w = 2 * np.pi / (3.65 * 86400.0)
        base = {"1": 0.5775, "2": 0.5779, "3": 0.5771}
        L = {}
        for l, v in base.items():
            sag = 5.7e-6  # L_l - L_l' (the Sagnac split; alpha's Delta t is 2 x 3 x this)
            L[l], L[l + "'"] = v + sag, v - sag
        amp = {l: 3e-4 * (1 + 0.1 * rng.standard_normal()) for l in LINKS}
        om = {l: w * (1 + 0.01 * rng.standard_normal()) for l in LINKS}
        ph = {l: float(rng.uniform(0, 2 * np.pi)) for l in LINKS}
        return cls(L, amp, om, ph)

    def L(self, link, t):
        t = np.asarray(t, dtype=float)
        return self.L0[link] + self.A[link] * np.sin(self.w[link] * t + self.phi[link])

    def Ldot(self, link, t):
        t = np.asarray(t, dtype=float)
        return self.A[link] * self.w[link] * np.cos(self.w[link] * t + self.phi[link])

    def Lddot(self, link, t):
        t = np.asarray(t, dtype=float)
        return -self.A[link] * self.w[link] ** 2 * np.sin(self.w[link] * t + self.phi[link])


def _hermite_py(t, t0, h, v, s, mean, out):
    """Cubic Hermite of (v, s = h dv/dt) on the grid t0 + h k at t, plus mean, into out."""
    n = v.size
    inv_h = 1.0 / h
    for j in range(t.size):
        x = (t[j] - t0) * inv_h
        i = int(x) if x > 0.0 else 0
        if i > n - 2:
            i = n - 2
        u = x - i
        u2 = u * u
        u3 = u2 * u
        out[j] = mean + ((2 * u3 - 3 * u2 + 1) * v[i] + (u3 - 2 * u2 + u) * s[i]
                         + (3 * u2 - 2 * u3) * v[i + 1] + (u3 - u2) * s[i + 1])


try:  # numba compiles the loop (issue 7 speed target); the pure-Python loop is the fallback
    import numba as _numba

    _hermite = _numba.njit(cache=True, nogil=True)(_hermite_py)
except ImportError:  # pragma: no cover
    _hermite = _hermite_py


class ResampledArms:
    """A fast provider: another provider's L and Ldot sampled on a uniform grid, cubic Hermite in between.

    ``L`` is interpolated from the samples of L and Ldot at the two ends of each cell (C1, error at most
    ``h^4 / 384 max|d4L/dt4|``: for a 3e-4 s breathing over 3.65 d, 1e-15 s at h = 300 s and 2e-18 s at
    h = 60 s). The deviation from each link's mean is what is interpolated, so the rounding floor is that
    of one float64 light time (~6e-17 s). The interpolation error is smooth, i.e. equivalent to slightly
    different smooth arms, so an Ldot-closed combination cancels it as it cancels the light times: on the
    5-yr TianQin orbit at h = 300 s, Delta t of X16-1 and P16-1 differs from the direct provider's by
    <= 1.6e-15 s, the rounding floor of 16 light times.

    ``provider``: any object with ``L(link, t)``, ``Ldot(link, t)``; ``span`` [s]: (t_min, t_max) to cover
    (default: the provider's); ``step`` [s]: largest grid spacing (shrunk to fit the span exactly).
    """

    def __init__(self, provider, span=None, step=60.0, links=LINKS):
        lo, hi = provider.span if span is None else span
        if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
            raise InputError(f"span must be a finite (t_min, t_max) with t_max > t_min, got {(lo, hi)!r}")
        if not step > 0:
            raise InputError(f"step must be > 0 s, got {step!r}")
        cells = max(int(math.ceil((hi - lo) / step - 1e-9)), 1)
        self.t0 = float(lo)
        self.h = (float(hi) - float(lo)) / cells  # <= step, so that the grid ends exactly at t_max
        grid = self.t0 + self.h * np.arange(cells + 1)
        grid[-1] = float(hi)
        self.span = (float(grid[0]), float(grid[-1]))
        self.mean = {}
        self.value = {}
        self.slope = {}
        for link in links:
            L = np.asarray(provider.L(link, grid), dtype=float)
            m = float(np.mean(L))
            self.mean[link] = m
            self.value[link] = L - m
            self.slope[link] = np.asarray(provider.Ldot(link, grid), dtype=float) * self.h

    def _check(self, t):
        if t.size and (t.min() < self.span[0] - 1e-6 or t.max() > self.span[1] + 1e-6):
            bad = t[(t < self.span[0] - 1e-6) | (t > self.span[1] + 1e-6)]
            raise InputError(f"times {bad[:3]} outside the resampled span {self.span}")

    def _cell(self, t):
        t = np.asarray(t, dtype=float)
        self._check(t)
        x = (t - self.t0) / self.h
        n = self.value[next(iter(self.value))].size
        i = np.clip(np.floor(x).astype(np.int64), 0, n - 2)
        return i, x - i

    def L(self, link, t):
        t = np.asarray(t, dtype=float)
        self._check(t)
        out = np.empty(t.shape)
        _hermite(t.ravel(), self.t0, self.h, self.value[link], self.slope[link], self.mean[link], out.ravel())
        return out

    def Ldot(self, link, t):
        i, u = self._cell(t)
        v, s = self.value[link], self.slope[link]
        u2 = u * u
        d00 = 6 * u2 - 6 * u
        d10 = 3 * u2 - 4 * u + 1
        d01 = -6 * u2 + 6 * u
        d11 = 3 * u2 - 2 * u
        return (d00 * v[i] + d10 * s[i] + d01 * v[i + 1] + d11 * s[i + 1]) / self.h


# --- sampling and evaluating a catalogue entry -------------------------------------------------------

#: Most anchor times :func:`sample_times` returns (issue 10): 1e7 float64 times and their Delta t are ~0.2 GB.
MAX_SAMPLE_TIMES = 10_000_000


def sample_times(provider, cadence, years=None, margin=None):
    """Anchor times [s] at ``cadence`` [s] inside the provider's span, ``margin`` [s] clear of its ends.

    Parameters
    ----------
    provider : light-time provider
        Its ``span`` bounds the times.
    cadence : float
        Spacing [s], > 0.
    years : float, optional
        Only the first ``years`` [Julian years of 365.25 d] from the span's start; longer than the span (by more
        than an hour) is an InputError.
    margin : float, optional
        Default 30 s, or 26 light times where the arms are longer (a catalogued loop of up to 24 links
        reaches that far from its anchor: 220 s on LISA's 8.3 s arms, read from a lisaorbits file).

    Examples
    --------
    >>> t = sample_times(LinearArms(0.58, 0.0, span=(0.0, 3600.0)), 600.0)
    >>> t.tolist()
    [30.0, 630.0, 1230.0, 1830.0, 2430.0, 3030.0]
    """
    cadence = check_positive(cadence, "--cadence")
    lo, hi = provider.span
    if margin is None:
        mid = np.array([0.5 * (lo + hi)])
        margin = max(30.0, 26.0 * max(float(provider.L(link, mid)[0]) for link in LINKS))
    if years is not None:  # issue 27: beyond the orbit's span is refused, not clamped silently
        want = check_positive(years, "--years") * 365.25 * 86400.0
        if want - (hi - lo) > max(3600.0, 1e-6 * (hi - lo)):  # an hour of slack: the last sampling step
            raise InputError(f"--years {years:g} is longer than the orbit's span of {(hi - lo) / (365.25 * 86400.0):.4g} "
                             f"years ({lo:.0f} .. {hi:.0f} s); allowed: at most that (omit --years for the whole span)")
        hi = min(hi, lo + want)
    if (hi - lo) / cadence > MAX_SAMPLE_TIMES:
        raise InputError(f"--cadence {cadence:g} s gives {(hi - lo) / cadence:.3g} samples of the span; allowed: at "
                         f"most {MAX_SAMPLE_TIMES:.0e}")
    t = np.arange(lo + margin, hi - margin, float(cadence))
    if t.size < 2:
        raise InputError(f"the orbit spans only {hi - lo:.0f} s: too short for cadence {cadence} s")
    return t


def evaluate_entry(entry, provider, t):
    """(compiled loop, Delta t [s] at t) of a catalog entry."""
    compiled = compile_loop(entry["loop"], anchor=entry.get("anchor"), name=entry.get("name"))
    return compiled, compiled(provider, t)
