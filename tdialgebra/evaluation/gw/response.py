"""The six links' fractional-frequency response to plane gravitational waves, on the flexing orbit.

**One-arm response** (Estabrook & Wahlquist 1975, GRG 6, 439; Vallisneri 2005, PRD 71, 022001, Eq. 1;
the formula of :mod:`tdialgebra.evaluation.sensitivity`, there in the frequency domain). For link l from
S_s to S_r (docs/design.md "Conventions"), light received at S_r at time t was emitted by S_s at ``t_e = t - L_l(t)``
(the light-time solution: the provider's ``L``). With the receiver's position ``x_r = x_r(t)``, the sender's
at emission ``x_s = x_s(t - L)``, ``n = (x_r - x_s) / |x_r - x_s|`` (emitter to receiver), the plane wave
``h_ij(t - k.x / c)`` travelling along ``k`` changes the received fractional frequency by

    y_l(t) = [H_l(t - L - k.x_s / c) - H_l(t - k.x_r / c)] / (2 (1 - k.n)),   H_l(tau) = n.h(tau).n,

``n.h.n = xi+ h+ + xix hx``, ``xi+ = (n.u)^2 - (n.v)^2``, ``xix = 2 (n.u)(n.v)`` in the source's basis
(:mod:`tdialgebra.evaluation.gw.sources`). The first event (emission) carries the sender's position, the
second (reception) the receiver's; h is referenced at the frame origin (the geocentre). This is LISA GW
Response 3.x's ``ResponseFromStrain.compute_gw_response`` with ``shift_sun="never"`` term by term (its
``trec_sun = t - k.x_rec / c``, ``temi_sun = t - L - k.x_emi / c``, the same xi and denominator), so its link
``ij`` (received at i, emitted by j) is this project's link with LISA index ij
(:data:`orbits.links.LISA_INDEX`: 1 = 23, 2 = 31, 3 = 12, 1' = 32, 2' = 13, 3' = 21), with the same sign.

**Galactic binaries, fast and precise.** With ``h_A(tau) = Re[P_A exp(i Phi(tau))]`` and the event delays
``d_e = L + k.x_s / c``, ``d_r = k.x_r / c`` (<= 1 s), the phase at an event is expanded exactly about the
reception time, ``Phi(t - d) = Phi(t) - omega(t) d + pi fdot d^2`` (omega = 2 pi (f + fdot (t - t_ref))), and
the difference of the two exponentials is written as a product,

    e^(i a) - e^(i b) = 2 i sin((a - b) / 2) e^(i (a + b) / 2),   a - b = -omega (d_e - d_r) + pi fdot (d_e^2 - d_r^2),

with ``d_e - d_r = L - k.(x_r - x_s) / c`` formed from the arm vector itself. So no two large phases are
subtracted and no absolute epoch is differenced (docs/design.md: a float64 epoch of 1e8 s resolves 1.5e-8 s); the
response keeps full relative precision also where k is nearly along the arm (``1 - k.n -> 0``, where
``a - b`` is proportional to ``1 - k.n`` too). A compiled kernel (numba) evaluates it for all sources,
links and samples; positions and light times are computed once per chunk for all sources.

**Fast path.** Writing ``theta = Phi(t) + (a + b) / 2``, the response is ``y_l = Im[T_l(t) exp(i Phi(t))]``
with ``T_l = -sin((a - b) / 2) (xi+ P+ + xix Px) exp(i (a + b) / 2) / (1 - k.n)``: everything that depends on
the events (arm direction, delays, antenna pattern) is in T, which changes on the orbit's time scales only
(the arm's rotation, 2 pi / 3.65 d, and k.v / c ~ 1e-5 in the delays: |dT/dt| / |T| <= 1e-4 /s for f <= 1 Hz).
So T is computed exactly, from the exact events, at uniform nodes 16 s apart (:data:`NODE_STEP`) and
interpolated by 4-point Lagrange (error <= 0.023 h^4 max|d4T/dt4| ~ 1e-13 |T| at h = 16 s), while the fast
phase Phi(t) is evaluated exactly at every sample: two sines per sample and source instead of three per link.
``method="exact"`` evaluates every sample's events instead; the tests hold the two to 1e-10 of the rms.

**Other plane waves** (:class:`StrainTable`): the two strains are interpolated at the two event times.

>>> import numpy as np
>>> from tdialgebra.evaluation.gw.sources import GalacticBinary
>>> class Static:   # an equilateral triangle at rest: light time |x_r - x_s| / c
...     span = (-1e9, 1e9)
...     x = {1: np.array([1e8, 0, 0]), 2: np.array([-5e7, 8.66e7, 0]), 3: np.array([-5e7, -8.66e7, 0])}
...     def position(self, sat, t):
...         return np.multiply.outer(self.x[sat], np.ones(np.shape(t)))
...     def L(self, link, t):
...         s, r = {"1": (3, 2), "2": (1, 3), "3": (2, 1), "1'": (2, 3), "2'": (3, 1), "3'": (1, 2)}[link]
...         return np.full(np.shape(t), np.linalg.norm(self.x[r] - self.x[s]) / 299792458.0)
>>> gb = GalacticBinary(name="b", amplitude=1e-21, frequency=1e-3, ecliptic_latitude=0.5, inclination=0.3)
>>> y = link_responses([gb], np.arange(0.0, 1000.0, 10.0), Static(), Static())
>>> sorted(y) == sorted(["1", "2", "3", "1'", "2'", "3'"]) and bool(0 < np.abs(y["1"]).max() < 1e-23)
True
"""

import math

import numpy as np

from orbits.base.errors import InputError
from orbits.links import LINK_ENDS, LINKS
from tdialgebra.evaluation.gw.sources import GalacticBinary, StrainTable

try:
    import numba as _numba

    _njit = _numba.njit(cache=True, nogil=True, error_model="numpy")
except ImportError:  # pragma: no cover
    def _njit(f):
        return f

C_LIGHT = 299_792_458.0  # [m/s] exact (SI); repeated from orbits.constants (evaluation may not import it)
DEFAULT_CHUNK = 1 << 16  # samples per block: positions and light times of 6 links, 1.5e6 doubles
NODE_STEP = 16.0  # [s] node spacing of the fast path (interpolation error ~1e-13 of the response, docstring)
METHODS = ("auto", "exact", "interpolated")


@_njit
def _binary_kernel(t, L, xr, xs, k, u, v, pp, px, f, fdot, phi0, tref, out, per_source):
    """Accumulate the binaries' y into out: (1, 6, N) summed if not per_source, else (S, 6, N). Module docstring.

    t (N,); L (6, N); xr, xs (6, 3, N) [m]; k, u, v (S, 3); pp, px (S, 2) = (re, im); f, fdot, phi0, tref (S,).
    Samples outermost: each sample's arm vectors are formed once and reused for every source and link.
    """
    n_src = k.shape[0]
    n = t.shape[0]
    nh = np.empty((6, 3))
    kxr = np.empty(6)
    for i in range(n):
        for l in range(6):
            d0 = xr[l, 0, i] - xs[l, 0, i]
            d1 = xr[l, 1, i] - xs[l, 1, i]
            d2 = xr[l, 2, i] - xs[l, 2, i]
            rho = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            nh[l, 0], nh[l, 1], nh[l, 2] = d0 / rho, d1 / rho, d2 / rho
            kxr[l] = rho
        for s in range(n_src):
            ks0, ks1, ks2 = k[s, 0], k[s, 1], k[s, 2]
            tau = t[i] - tref[s]
            phase = phi0[s] + 2.0 * math.pi * f[s] * tau + math.pi * fdot[s] * tau * tau
            omega = 2.0 * math.pi * (f[s] + fdot[s] * tau)
            pif = math.pi * fdot[s]
            row = s * per_source
            for l in range(6):
                n0, n1, n2 = nh[l, 0], nh[l, 1], nh[l, 2]
                kn = ks0 * n0 + ks1 * n1 + ks2 * n2
                nu = n0 * u[s, 0] + n1 * u[s, 1] + n2 * u[s, 2]
                nv = n0 * v[s, 0] + n1 * v[s, 1] + n2 * v[s, 2]
                xip = nu * nu - nv * nv
                xic = 2.0 * nu * nv
                cre = xip * pp[s, 0] + xic * px[s, 0]
                cim = xip * pp[s, 1] + xic * px[s, 1]
                dr = (ks0 * xr[l, 0, i] + ks1 * xr[l, 1, i] + ks2 * xr[l, 2, i]) / C_LIGHT
                de = L[l, i] + (ks0 * xs[l, 0, i] + ks1 * xs[l, 1, i] + ks2 * xs[l, 2, i]) / C_LIGHT
                dd = L[l, i] - kn * kxr[l] / C_LIGHT  # d_e - d_r = L - k.(x_r - x_s) / c, from the arm vector
                half_diff = 0.5 * dd * (pif * (de + dr) - omega)
                theta = phase + 0.5 * (pif * (de * de + dr * dr) - omega * (de + dr))
                y = -math.sin(half_diff) * (cre * math.sin(theta) + cim * math.cos(theta)) / (1.0 - kn)
                out[row, l, i] += y
    return out


@_njit
def _transfer_kernel(t, L, xr, xs, k, u, v, pp, px, f, fdot, phi0, tref, tre, tim):
    """The slowly varying factor T of y = Im[T exp(i Phi(t))] at times t (nodes): tre, tim (N, S, 6), node first
    (the interpolation reads the S x 6 values of four consecutive nodes: one contiguous block).

    T = -sin((a - b) / 2) (xi+ P+ + xix Px) exp(i (a + b) / 2) / (1 - k.n) (module docstring, "Fast path").
    """
    n_src = k.shape[0]
    n = t.shape[0]
    for i in range(n):
        for l in range(6):
            d0 = xr[l, 0, i] - xs[l, 0, i]
            d1 = xr[l, 1, i] - xs[l, 1, i]
            d2 = xr[l, 2, i] - xs[l, 2, i]
            rho = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            n0, n1, n2 = d0 / rho, d1 / rho, d2 / rho
            for s in range(n_src):
                ks0, ks1, ks2 = k[s, 0], k[s, 1], k[s, 2]
                tau = t[i] - tref[s]
                omega = 2.0 * math.pi * (f[s] + fdot[s] * tau)
                pif = math.pi * fdot[s]
                kn = ks0 * n0 + ks1 * n1 + ks2 * n2
                nu = n0 * u[s, 0] + n1 * u[s, 1] + n2 * u[s, 2]
                nv = n0 * v[s, 0] + n1 * v[s, 1] + n2 * v[s, 2]
                xip = nu * nu - nv * nv
                xic = 2.0 * nu * nv
                cre = xip * pp[s, 0] + xic * px[s, 0]
                cim = xip * pp[s, 1] + xic * px[s, 1]
                dr = (ks0 * xr[l, 0, i] + ks1 * xr[l, 1, i] + ks2 * xr[l, 2, i]) / C_LIGHT
                de = L[l, i] + (ks0 * xs[l, 0, i] + ks1 * xs[l, 1, i] + ks2 * xs[l, 2, i]) / C_LIGHT
                dd = L[l, i] - kn * rho / C_LIGHT
                half_diff = 0.5 * dd * (pif * (de + dr) - omega)
                gamma = 0.5 * (pif * (de * de + dr * dr) - omega * (de + dr))
                a = -math.sin(half_diff) / (1.0 - kn)
                cg, sg = math.cos(gamma), math.sin(gamma)
                tre[i, s, l] = a * (cre * cg - cim * sg)
                tim[i, s, l] = a * (cre * sg + cim * cg)
    return tre, tim


@_njit
def _interpolated_kernel(t, t_node, h, tre, tim, f, fdot, phi0, tref, out, per_source):
    """y = Im[T exp(i Phi(t))]: Phi exact per sample, T by 4-point (cubic) Lagrange interpolation of its values at
    the uniform nodes ``t_node + h * j`` (j = 0 .. M - 1, M >= 4). out as in :func:`_binary_kernel`."""
    m = tre.shape[0]
    n_src = tre.shape[1]
    n = t.shape[0]
    for i in range(n):
        x = (t[i] - t_node) / h
        j = int(math.floor(x))
        if j < 1:
            j = 1
        if j > m - 3:
            j = m - 3
        x -= j
        w0 = -x * (x - 1.0) * (x - 2.0) / 6.0
        w1 = (x + 1.0) * (x - 1.0) * (x - 2.0) / 2.0
        w2 = -(x + 1.0) * x * (x - 2.0) / 2.0
        w3 = (x + 1.0) * x * (x - 1.0) / 6.0
        for s in range(n_src):
            tau = t[i] - tref[s]
            phase = phi0[s] + 2.0 * math.pi * f[s] * tau + math.pi * fdot[s] * tau * tau
            sp, cp = math.sin(phase), math.cos(phase)
            row = s * per_source
            for l in range(6):
                a = w0 * tre[j - 1, s, l] + w1 * tre[j, s, l] + w2 * tre[j + 1, s, l] + w3 * tre[j + 2, s, l]
                b = w0 * tim[j - 1, s, l] + w1 * tim[j, s, l] + w2 * tim[j + 1, s, l] + w3 * tim[j + 2, s, l]
                out[row, l, i] += a * sp + b * cp
    return out


class _Events:
    """Positions and light times of one block of reception times, for all six links."""

    def __init__(self, t, light_times, positions):
        self.t = t
        lo_p = positions.span[0]
        self.L = np.empty((6, t.size))
        self.xr = np.empty((6, 3, t.size))
        self.xs = np.empty((6, 3, t.size))
        rec = {sat: np.asarray(positions.position(sat, t), dtype=float) for sat in (1, 2, 3)}
        for j, link in enumerate(LINKS):
            send, recv = LINK_ENDS[link]
            L = np.asarray(light_times.L(link, t), dtype=float)
            te = t - L
            if te.size and te.min() < lo_p:
                raise InputError(f"emission time {te.min():.3f} s on link {link} is before the positions' span "
                                 f"{lo_p:.3f} s: start the reception times at least {L.max():.3f} s later")
            self.L[j] = L
            self.xr[j] = rec[recv]
            self.xs[j] = np.asarray(positions.position(send, te), dtype=float)


def _check_times(t, light_times, positions):
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or not np.all(np.isfinite(t)):
        raise InputError("reception times must be a finite 1-d array [s]")
    for what, prov in (("light times", light_times), ("positions", positions)):
        lo, hi = prov.span
        if t.size and (t.min() < lo or t.max() > hi):
            raise InputError(f"reception times {t.min():.1f} .. {t.max():.1f} s are outside the {what}' span "
                             f"{lo:.1f} .. {hi:.1f} s")
    return t


def _binary_arrays(binaries):
    k = np.empty((len(binaries), 3))
    u, v = np.empty_like(k), np.empty_like(k)
    pp, px = np.empty((len(binaries), 2)), np.empty((len(binaries), 2))
    f, fdot, phi0, tref = (np.empty(len(binaries)) for _ in range(4))
    for i, b in enumerate(binaries):
        k[i], u[i], v[i] = b.basis()
        a, c = b.complex_amplitudes()
        pp[i], px[i] = (a.real, a.imag), (c.real, c.imag)
        f[i], fdot[i], phi0[i], tref[i] = b.frequency, b.fdot, b.phase, b.t_ref
    return k, u, v, pp, px, f, fdot, phi0, tref


def _table_response(src, ev, out_rows):
    """Add a StrainTable's y to out_rows (6, N): the module docstring's formula, strains interpolated."""
    k, u, v = src.basis()
    for j in range(6):
        d = ev.xr[j] - ev.xs[j]
        n = d / np.linalg.norm(d, axis=0)
        kn = k @ n
        nu, nv = u @ n, v @ n
        xip, xic = nu * nu - nv * nv, 2.0 * nu * nv
        te = ev.t - ev.L[j] - (k @ ev.xs[j]) / C_LIGHT
        tr = ev.t - (k @ ev.xr[j]) / C_LIGHT
        pe, ce = src.strain(te)
        pr, cr = src.strain(tr)
        out_rows[j] += (xip * (pe - pr) + xic * (ce - cr)) / (2.0 * (1.0 - kn))


def _node_grid(t, step):
    """(first node, spacing <= step, count) of uniform nodes covering t, or None when t is too sparse for them
    (fewer than two samples per node: the direct kernel is then cheaper)."""
    if t.size < 8:
        return None
    lo, hi = float(t.min()), float(t.max())
    m = max(4, int(math.ceil((hi - lo) / step)) + 1)
    if hi <= lo or t.size < 2 * m:
        return None
    return lo, (hi - lo) / (m - 1), m


def link_responses(sources, t, light_times, positions, per_source=False, chunk=DEFAULT_CHUNK, progress=None,
                   method="auto", node_step=NODE_STEP):
    """The six links' GW response y_l(t) [fractional frequency] at reception times ``t`` [s, TDB from t0].

    sources : list of :class:`GalacticBinary` / :class:`StrainTable`; light_times : a light-time provider
    (``L(link, t)``, ``span``; :mod:`tdialgebra.evaluation.provider`); positions : a position provider
    (``position(sat, t)``, ``span``) in the same frame as the sources' vectors (the integration frame).
    Returns {link: (N,)} summed over the sources, or {link: (S, N)} with ``per_source``. Computed in blocks
    of ``chunk`` samples (memory ~ 100 doubles per sample, plus S x 6 per sample with ``per_source``).
    ``method`` (binaries): "exact" evaluates every sample's events; "interpolated" evaluates the events and
    the slowly varying factor T at nodes ``node_step`` [s] apart and the phase at every sample (module
    docstring, "Fast path"); "auto" (default) interpolates where the samples are at least twice as dense as
    the nodes.
    """
    sources = list(sources)
    if not sources:
        raise InputError("no gravitational-wave sources given")
    for s in sources:
        if not isinstance(s, (GalacticBinary, StrainTable)):
            raise InputError(f"not a GW source: {s!r}")
    t = _check_times(t, light_times, positions)
    binaries = [s for s in sources if isinstance(s, GalacticBinary)]
    b_index = [i for i, s in enumerate(sources) if isinstance(s, GalacticBinary)]
    arrays = _binary_arrays(binaries) if binaries else None
    n_src = len(sources)
    out = np.zeros((n_src, 6, t.size)) if per_source else np.zeros((6, t.size))
    if method not in METHODS:
        raise InputError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    tables = any(isinstance(s, StrainTable) for s in sources)
    for i0 in range(0, t.size, int(chunk)):
        i1 = min(t.size, i0 + int(chunk))
        tc = t[i0:i1]
        nodes = _node_grid(tc, node_step) if method != "exact" else None
        if method == "interpolated" and nodes is None:
            raise InputError("method 'interpolated' needs at least 8 samples and two per node; use 'exact'")
        ev = _Events(tc, light_times, positions) if (nodes is None or tables) else None
        if binaries:
            block = np.zeros((len(binaries) if per_source else 1, 6, i1 - i0))
            if nodes is None:
                _binary_kernel(ev.t, ev.L, ev.xr, ev.xs, *arrays, block, int(per_source))
            else:
                t_node, h, m = nodes
                en = _Events(t_node + h * np.arange(m), light_times, positions)
                tre = np.empty((m, len(binaries), 6))
                tim = np.empty_like(tre)
                _transfer_kernel(en.t, en.L, en.xr, en.xs, *arrays, tre, tim)
                _interpolated_kernel(tc, t_node, h, tre, tim, *arrays[5:], block, int(per_source))
            if per_source:
                out[b_index, :, i0:i1] = block
            else:
                out[:, i0:i1] += block[0]
        for i, s in enumerate(sources):
            if isinstance(s, StrainTable):
                rows = out[i, :, i0:i1] if per_source else out[:, i0:i1]
                _table_response(s, ev, rows)
        if progress is not None:
            progress.update(i1 - i0)
    if per_source:
        return {link: out[:, j] for j, link in enumerate(LINKS)}
    return {link: out[j] for j, link in enumerate(LINKS)}


class LinkSignal:
    """The GW term of the one-way measurements, for the simulator: ``chunk(t)`` -> {link: y_l(t)}.

    Holds the sources and the two providers; :mod:`tdialgebra.evaluation.timedomain.simulate` adds
    ``chunk(t)[link]`` to y_link (the GW enters both measurement models additively; see there).
    """

    def __init__(self, sources, light_times, positions, description=""):
        self.sources = list(sources)
        self.light_times = light_times
        self.positions = positions
        self.description = description

    def chunk(self, t):
        return link_responses(self.sources, t, self.light_times, self.positions)


__all__ = ["link_responses", "LinkSignal", "DEFAULT_CHUNK"]
