"""Chebyshev interpolation of the satellites' orbits: the paper's Sec. II C, after Newhall (1989).

Each satellite's position is represented, segment by segment, by a Chebyshev series
``x(t) = sum_k c_k T_k(s)``, ``s = (t - t_mid) / h`` in [-1, 1] (h the half-width of the segment).
The coefficients come from a weighted least-squares fit to the integrator's positions *and* velocities
at its (hourly) samples, with the position and the velocity at both ends of the segment constrained to
equal the samples there (an equality-constrained least-squares problem), so the curve is continuous
with a continuous first derivative (C1) across segments (Newhall 1989, Celest. Mech. 45, 305).
Defaults are the paper's (Zhou et al. 2021, Sec. II C): degree 15, 0.5-day segments, position:velocity
weight 1:0.4.

Weights. The residual of a velocity sample enters the sum of squares as ``0.4 * h * (v_fit - v)``, i.e. the
velocity is expressed as ``dx/ds`` (metres per unit of the normalised time s) and its residual carries the
weight 0.4 against 1 for a position residual (0.16 on the squares).

Precision. A geocentric coordinate of 1e5 km has a float64 resolution of 1.5e-8 m; the fit and the
evaluation keep the error within about one or two of these units:

- the normalised time is ``s = ((t - t_mid) - delay) / h``: the difference ``t - t_mid`` of two nearby
  float64 epochs is exact, and a delay (a light time) is subtracted *after* it, so the evaluation at
  ``t - L`` never forms the epoch ``t - L`` (whose float64 resolution is 1.5e-8 s at t ~ 1e8 s, i.e.
  3e-5 m at 2 km/s);
- Clenshaw's recurrence adds the large constant term last;
- the fitted coefficients are refined once with the residuals of the first solution.

Evaluation is vectorised: the only Python loop is over the polynomial degree.

>>> import numpy as np
>>> from orbits.trajectory import Trajectory
>>> t = np.arange(0.0, 86_400.0 + 1, 3600.0)
>>> r = np.stack([np.array([1e8 + 10 * t, 2e3 * t, 0 * t])])
>>> v = np.stack([np.array([10 + 0 * t, 2e3 + 0 * t, 0 * t])])
>>> orbit = ChebyshevOrbit.fit(Trajectory(t, r, v))
>>> float(orbit.position(1800.0, sat=1)[1])
3600000.0
"""


import numpy as np
from numpy.polynomial import chebyshev as _cheb

from orbits.base.errors import EphemerisRangeError, InputError
from orbits.constants import DAY
from orbits.trajectory import Trajectory, load_tagged_npz, save_tagged_npz

FORMAT = "tianqin-tdi-chebyshev-1"
DEFAULT_DEGREE = 15
DEFAULT_SEGMENT = 0.5 * DAY  # [s]
DEFAULT_VELOCITY_WEIGHT = 0.4


def chebyshev_matrix(s, degree, derivative=0):
    """Values of T_k^(derivative)(s), k = 0..degree, as an array (len(s), degree + 1).

    Three-term recurrences: T_{k+1} = 2 s T_k - T_{k-1}, T'_{k+1} = 2 T_k + 2 s T'_k - T'_{k-1},
    T''_{k+1} = 4 T'_k + 2 s T''_k - T''_{k-1} (Rivlin, The Chebyshev Polynomials, 1974).
    """
    s = np.asarray(s, dtype=float)
    t = np.zeros((s.size, degree + 1))
    d1 = np.zeros_like(t)
    d2 = np.zeros_like(t)
    t[:, 0] = 1.0
    if degree >= 1:
        t[:, 1] = s
        d1[:, 1] = 1.0
    for k in range(1, degree):
        t[:, k + 1] = 2 * s * t[:, k] - t[:, k - 1]
        d1[:, k + 1] = 2 * t[:, k] + 2 * s * d1[:, k] - d1[:, k - 1]
        d2[:, k + 1] = 4 * d1[:, k] + 2 * s * d2[:, k] - d2[:, k - 1]
    return (t, d1, d2)[derivative]


def constrained_fit_operator(s, degree, velocity_weight=DEFAULT_VELOCITY_WEIGHT):
    """Linear map from one segment's samples to its Chebyshev coefficients (Newhall 1989).

    s : normalised sample times (m,) in [-1, 1], the first and last being the segment ends -1 and +1.
    Returns ``P`` (degree + 1, 2m) such that ``c = P @ concat(x, h v)`` minimises
    ``|T c - x|^2 + w^2 |T' c - h v|^2`` subject to ``T c = x`` and ``T' c = h v`` at both ends
    (x positions [m], h v the velocities times the half-width [m]; w = ``velocity_weight``).
    Solved by the null-space method: ``c = c_p + Z y`` with Z spanning the null space of the
    constraint rows (QR of their transpose), then ordinary least squares for y.
    """
    s = np.asarray(s, dtype=float)
    m = s.size
    n1 = degree + 1
    if 2 * m < n1 or m < 2:
        raise InputError(f"a degree-{degree} fit needs at least {(n1 + 1) // 2} samples per segment, got {m}")
    t0 = chebyshev_matrix(s, degree, 0)
    t1 = chebyshev_matrix(s, degree, 1)
    g = np.vstack([t0, t1])  # (2m, n1): rows for positions, then for h * velocities
    w = np.concatenate([np.ones(m), np.full(m, velocity_weight)])
    ends = [0, m - 1, m, 2 * m - 1]  # position and velocity at both ends
    e = g[ends]  # (4, n1)
    q, r = np.linalg.qr(e.T, mode="complete")  # e.T = q[:, :4] r[:4]
    q1, q2, r1 = q[:, :4], q[:, 4:], r[:4]
    select = np.zeros((4, 2 * m))
    select[np.arange(4), ends] = 1.0
    particular = q1 @ np.linalg.solve(r1.T, select)  # (n1, 2m): c_p = particular @ d
    a = (w[:, None] * g) @ q2
    rest = w[:, None] * (np.eye(2 * m) - g @ particular)
    y = np.linalg.lstsq(a, rest, rcond=None)[0] if q2.shape[1] else np.zeros((0, 2 * m))
    return particular + q2 @ y


def check_span(t, span, what):
    """Raise :class:`EphemerisRangeError` if any time of ``t`` (1-d array [s]) lies outside ``span``.

    ``what`` names the times, with ``{lo}`` and ``{hi}`` for the span's ends; the message gives the count
    and the first three offending times; the error carries ``.span`` and ``.times`` (all offending times).
    NaN counts as outside.
    """
    bad = ~((t >= span[0]) & (t <= span[1]))
    if bad.any():
        times = t[bad]
        err = EphemerisRangeError(f"{times.size} {what.format(lo=span[0], hi=span[1])}, e.g. {times[:3].tolist()}")
        err.span = span
        err.times = times
        raise err


def _clenshaw(coef, j, s, low=None, split=False):
    """sum_k coef[k][:, j] T_k(s) by Clenshaw's recurrence; the constant term is added last.

    coef : (K, C, n_seg) (C series side by side, segments last) ; j : (N,) segment indices ;
    s : (N,) normalised times; low : optional (C, n_seg) low-order part of the constant term
    (``c_0 = coef[0] + low`` exactly), added to the small terms before the final addition.
    Returns (C, N), or with ``split=True`` the pair (constant term, rest) whose sum is the value (for
    differences of two series without cancellation). The loop runs over the degree only; each step is
    one gather (``np.take``) and three in-place array operations.
    """
    two_s = 2.0 * s
    first = np.take(coef[0], j, axis=1)
    if coef.shape[0] == 1:
        rest = np.zeros_like(first)
    else:
        b1 = np.take(coef[-1], j, axis=1)
        b2 = np.zeros_like(b1)
        tmp = np.empty_like(b1)
        for k in range(coef.shape[0] - 2, 0, -1):
            np.multiply(two_s, b1, out=tmp)
            tmp -= b2
            tmp += np.take(coef[k], j, axis=1)
            b2, b1, tmp = b1, tmp, b2
        rest = s * b1
        rest -= b2
    if low is not None:
        rest += np.take(low, j, axis=1)
    if split:
        return first, rest
    return first + rest


class ChebyshevOrbit:
    """Piecewise Chebyshev representation of ``n_sat`` satellites' positions (paper Sec. II C).

    Satellites are numbered 1..n_sat (S1 is 1). Build with :meth:`fit`; evaluate with :meth:`position`,
    :meth:`velocity`, :meth:`acceleration`; :meth:`save` and :meth:`load` the ``tqtdi orbit fit`` file.

    Parameters
    ----------
    boundaries : (n_seg + 1,) array
        Segment boundaries [s, TDB from t0], increasing.
    coefficients : (K, n_seg, n_sat, 3) array
        [m], the series in s for each segment (zero-padded where a segment has a lower degree).
    meta : dict
        JSON-serialisable (the fit's settings and the trajectory's metadata).
    low : (n_seg, n_sat, 3) array, optional
        [m], the rounding error of the constant terms (the exact constant term is ``coefficients[0] + low``;
        kept so that the evaluation is not limited by it).
    """

    def __init__(self, boundaries, coefficients, meta=None, low=None):
        b = np.asarray(boundaries, dtype=float)
        c = np.asarray(coefficients, dtype=float)
        if b.ndim != 1 or b.size < 2 or not np.all(np.isfinite(b)) or np.any(np.diff(b) <= 0):
            raise InputError("segment boundaries must be a finite, strictly increasing array of at least two times")
        if c.ndim != 4 or c.shape[1] != b.size - 1 or c.shape[3] != 3:
            raise InputError(
                f"coefficients must have shape (K, n_seg={b.size - 1}, n_sat, 3), got {c.shape}"
            )
        if c.shape[0] < 1 or c.shape[2] < 1 or not np.all(np.isfinite(c)):
            raise InputError(f"coefficients of shape {c.shape} must be finite, with at least one term and satellite")
        low = np.zeros(c.shape[1:]) if low is None else np.asarray(low, dtype=float)
        if low.shape != c.shape[1:] or not np.all(np.isfinite(low)):
            raise InputError(f"low must be finite, of shape {c.shape[1:]}, got {low.shape}")
        self.boundaries = b
        self.coefficients = c
        self.low = low
        n_sat = c.shape[2]
        # evaluation layout: (K, components, n_seg), per satellite and for all satellites at once
        self._low = [np.ascontiguousarray(low[:, k, :].T) for k in range(n_sat)]
        self._low_all = np.ascontiguousarray(low.reshape(low.shape[0], -1).T)
        self.meta = dict(meta or {})
        self.half = 0.5 * np.diff(b)  # [s]
        self.mid = b[:-1] + self.half  # [s]
        dc = _cheb.chebder(c, axis=0) if c.shape[0] > 1 else np.zeros_like(c)
        ddc = _cheb.chebder(dc, axis=0) if dc.shape[0] > 1 else np.zeros_like(dc)
        scale = self.half[None, :, None, None]
        # per-satellite contiguous copies: (K, n_seg, 3), gathered by segment index
        series = (c, dc / scale, ddc / scale**2)
        self._series = [
            [np.ascontiguousarray(arr[:, :, k, :].transpose(0, 2, 1)) for k in range(n_sat)] for arr in series
        ]
        self._all = [np.ascontiguousarray(arr.reshape(arr.shape[:2] + (-1,)).transpose(0, 2, 1)) for arr in series]

    # ------------------------------------------------------------------ construction
    @classmethod
    def fit(cls, trajectory, degree=DEFAULT_DEGREE, segment=DEFAULT_SEGMENT,
            velocity_weight=DEFAULT_VELOCITY_WEIGHT, refine=True):
        """Fit a :class:`~orbits.trajectory.Trajectory` (uniform sampling) segment by segment.

        degree : polynomial degree, at most 2m - 1 for m samples per segment (the m positions and m
            velocities must determine the series); only a shorter last segment with too few samples gets
            the lower degree 2m - 1
        segment : segment length [s]; must be a whole number of sampling steps. Segments start at the
            first sample; the last one ends at the last sample and may be shorter.
        velocity_weight : weight of a velocity residual against 1 for a position residual
        refine : one step of iterative refinement with the first solution's residuals
        """
        if not isinstance(trajectory, Trajectory):
            raise InputError(f"expected an orbits.trajectory.Trajectory, got {type(trajectory).__name__}")
        degree = int(degree)
        if degree < 3:
            raise InputError(f"degree must be at least 3 (C1 constraints at both ends), got {degree}")
        if not velocity_weight >= 0:
            raise InputError(f"velocity_weight must be >= 0, got {velocity_weight}")
        t = trajectory.t
        if t.size < 2:
            raise InputError("a trajectory with at least two samples is needed")
        steps = np.diff(t)
        step = float(np.median(steps))
        if step <= 0 or np.max(np.abs(steps - step)) > 1e-9 * step:
            raise InputError("the trajectory must be sampled uniformly (constant, increasing step)")
        per = segment / step
        k = int(round(per))
        if k < 1 or abs(per - k) > 1e-9 * max(per, 1):
            raise InputError(
                f"segment length {segment} s is not a whole number of sampling steps ({step} s)"
            )
        if t.size > k and degree > 2 * k + 1:
            raise InputError(
                f"degree {degree} needs at least {degree // 2 + 1} samples per segment; segments of {segment} s "
                f"at a {step} s step have {k + 1} (highest degree {2 * k + 1})"
            )
        ends = list(range(0, t.size - 1, k)) + [t.size - 1]
        n_seg = len(ends) - 1
        n_sat = trajectory.n_sat
        coef = np.zeros((degree + 1, n_seg, n_sat, 3))
        low = np.zeros((n_seg, n_sat, 3))
        # group the segments by sample count (uniform sampling: same normalised layout)
        counts = np.diff(ends) + 1
        for m in np.unique(counts):
            segs = np.flatnonzero(counts == m)
            deg = min(degree, 2 * int(m) - 1)
            idx = np.asarray(ends)[segs][:, None] + np.arange(m)[None, :]  # (g, m)
            a, b = t[idx[:, 0]], t[idx[:, -1]]
            half = 0.5 * (b - a)
            s = ((t[idx[0]] - a[0]) - half[0]) / half[0]
            s[0], s[-1] = -1.0, 1.0
            op = constrained_fit_operator(s, deg, velocity_weight)
            x = trajectory.position[:, :, idx]  # (n_sat, 3, g, m)
            # fit the offsets from the segment's middle sample (exact differences of nearby floats),
            # so that the solution's rounding errors scale with the motion, not with 1e5 km
            x_ref = x[..., (m - 1) // 2]
            hv = trajectory.velocity[:, :, idx] * half[None, None, :, None]
            data = np.concatenate([x - x_ref[..., None], hv], axis=-1)  # (n_sat, 3, g, 2m)
            c = np.einsum("km,ijgm->kgij", op, data)
            if refine:
                g_rows = np.vstack([chebyshev_matrix(s, deg, 0), chebyshev_matrix(s, deg, 1)])
                for _ in range(int(refine)):
                    resid = data - np.einsum("mk,kgij->ijgm", g_rows, c)
                    c = c + np.einsum("km,ijgm->kgij", op, resid)
            x_ref = np.moveaxis(x_ref, -1, 0)  # (g, n_sat, 3)
            hi = c[0] + x_ref
            low[segs] = (x_ref - hi) + c[0]  # Fast2Sum: |x_ref| >> |c[0]|, so hi + low is exact
            c[0] = hi
            coef[: deg + 1, segs] = c
        meta = {
            "degree": degree,
            "segment": float(segment),
            "velocity_weight": float(velocity_weight),
            "sample_step": step,
            "trajectory": trajectory.meta,
        }
        return cls(t[ends], coef, meta, low)

    # ------------------------------------------------------------------ basic properties
    @property
    def span(self):
        """(t_min, t_max) [s, TDB from t0] covered by the series."""
        return float(self.boundaries[0]), float(self.boundaries[-1])

    @property
    def n_sat(self):
        return self.coefficients.shape[2]

    @property
    def n_segments(self):
        return self.coefficients.shape[1]

    @property
    def degree(self):
        return self.coefficients.shape[0] - 1

    # ------------------------------------------------------------------ evaluation
    def locate(self, t, delay=None, check=True):
        """Segment index and normalised time for epochs ``t - delay``.

        t : array [s]; delay : None or array broadcastable to t [s] (e.g. a light time), subtracted
        after ``t - t_mid`` so that no float64 epoch ``t - delay`` is ever formed.
        Returns (j (N,), s (N,)). Raises :class:`EphemerisRangeError` for epochs outside :attr:`span`
        (``check=False`` extrapolates the first/last segment instead; for internal use).
        """
        t = np.asarray(t, dtype=float).ravel()
        if delay is None:
            approx = t
        else:
            delay = np.broadcast_to(np.asarray(delay, dtype=float).ravel(), t.shape)
            approx = t - delay
        if check:
            check_span(approx, self.span, "time(s) outside the span {lo!r} .. {hi!r} s of the interpolated orbit")
        j = np.searchsorted(self.boundaries, approx, side="right") - 1
        np.clip(j, 0, self.n_segments - 1, out=j)
        dt = t - self.mid[j]
        if delay is not None:
            dt = dt - delay
        return j, dt / self.half[j]

    def _evaluate(self, order, t, sat, delay, check=True):
        t_arr = np.asarray(t, dtype=float)
        j, s = self.locate(t_arr, delay, check)
        if sat is None:
            out = _clenshaw(self._all[order], j, s, self._low_all if order == 0 else None)  # (n_sat*3, N)
            return out.reshape((self.n_sat, 3) + t_arr.shape)
        if isinstance(sat, (bool, np.bool_)) or not isinstance(sat, (int, np.integer)) or not 1 <= sat <= self.n_sat:
            raise InputError(f"satellite must be an int 1..{self.n_sat}, got {sat!r}")
        low = self._low[sat - 1] if order == 0 else None
        out = _clenshaw(self._series[order][sat - 1], j, s, low)  # (3, N)
        return out.reshape((3,) + t_arr.shape)

    def position(self, t, sat=None, delay=None):
        """Position [m] at epochs ``t - delay`` (delay optional, e.g. a light time [s]).

        t : float or array [s, TDB from t0]. Returns (3,) + t.shape for ``sat`` in 1..n_sat,
        or (n_sat, 3) + t.shape for ``sat=None``.
        """
        return self._evaluate(0, t, sat, delay)

    def velocity(self, t, sat=None, delay=None):
        """Velocity [m/s] at epochs ``t - delay``: the derivative of the position series."""
        return self._evaluate(1, t, sat, delay)

    def acceleration(self, t, sat=None, delay=None):
        """Acceleration [m/s^2] at epochs ``t - delay``: the second derivative of the position series."""
        return self._evaluate(2, t, sat, delay)

    def evaluate_in_segment(self, j, s, order=0):
        """Series of segment(s) ``j`` at normalised time(s) ``s`` (no range check): (n_sat, 3, N)."""
        j = np.atleast_1d(np.asarray(j, dtype=int))
        s = np.broadcast_to(np.asarray(s, dtype=float), j.shape).copy()
        low = self._low_all if order == 0 else None
        return _clenshaw(self._all[order], j, s, low).reshape((self.n_sat, 3, j.size))

    # ------------------------------------------------------------------ files
    def save(self, path, inputs=()):
        """Write to ``path`` (.npz, atomically): boundaries, coefficients and the metadata as JSON."""
        save_tagged_npz(path, FORMAT, {"boundaries": self.boundaries, "coefficients": self.coefficients,
                                       "low": self.low}, self.meta, inputs=inputs)

    @classmethod
    def load(cls, path):
        """Read a file written by :meth:`save`; InputError for anything else."""
        arrays, meta = load_tagged_npz(path, FORMAT, "interpolated-orbit", required=("boundaries", "coefficients"))
        try:
            return cls(arrays["boundaries"], arrays["coefficients"], meta, arrays.get("low"))
        except InputError as exc:
            raise InputError(f"interpolated-orbit file {path}: {exc}") from None


# ---------------------------------------------------------------------- fit quality
def _max_error(orbit, traj, mask=None):
    """Max Euclidean position [m] and velocity [m/s] error of ``orbit`` against ``traj``'s samples."""
    t = traj.t if mask is None else traj.t[mask]
    if t.size == 0:
        return None
    tr = traj.position if mask is None else traj.position[..., mask]
    tv = traj.velocity if mask is None else traj.velocity[..., mask]
    return {
        "position": float(np.max(np.linalg.norm(orbit.position(t) - tr, axis=1))),
        "velocity": float(np.max(np.linalg.norm(orbit.velocity(t) - tv, axis=1))),
        "n_times": int(t.size),
    }


def fit_report(orbit, samples, reference=None, refit=True):
    """Fit quality of ``orbit`` (paper Sec. II C: interpolation precision ~1e-10 km).

    samples : the :class:`Trajectory` that was fitted; reference : optional Trajectory of the same
    satellites sampled more densely (the integrator at a 10-minute step), compared at its times inside
    the span that are not fitted samples ("between samples"), and at the shared times (the integrator's
    own consistency between the two runs).
    Returns a dict of maxima over satellites and times of the Euclidean error norms: ``at_samples``
    (position [m], velocity [m/s]), ``between_samples``, ``reference_vs_samples`` (None without a
    reference) and ``boundary_jump`` (position [m], velocity [m/s], acceleration [m/s^2] differences
    between the two segments meeting at each interior boundary).

    With ``refit`` and a reference whose step divides the samples' step, ``interpolation_only`` is the
    error of the same fit applied to the reference's own samples at the samples' step, compared with the
    reference's samples between them: the interpolation error alone, free of the difference between the
    integrator's runs at two steps (a fixed-step integrator's samples at a 1-h step scatter about any
    smooth curve by its local truncation error).
    """
    report = {"at_samples": _max_error(orbit, samples), "between_samples": None, "reference_vs_samples": None}
    if reference is not None:
        lo, hi = orbit.span
        inside = (reference.t >= lo) & (reference.t <= hi)
        shared = np.isin(reference.t, samples.t)
        report["between_samples"] = _max_error(orbit, reference, inside & ~shared)
        common, i_ref, i_smp = np.intersect1d(reference.t, samples.t, return_indices=True)
        if common.size:
            report["reference_vs_samples"] = {
                "position": float(np.max(np.linalg.norm(
                    reference.position[..., i_ref] - samples.position[..., i_smp], axis=1))),
                "velocity": float(np.max(np.linalg.norm(
                    reference.velocity[..., i_ref] - samples.velocity[..., i_smp], axis=1))),
                "n_times": int(common.size),
            }
    report["interpolation_only"] = None
    if refit and reference is not None and reference.t.size > 2 and samples.t.size > 1:
        ratio = (samples.t[1] - samples.t[0]) / (reference.t[1] - reference.t[0])
        k = int(round(ratio))
        if k > 1 and abs(ratio - k) < 1e-9 * k:
            n_keep = (reference.t.size - 1) // k * k + 1
            sub = Trajectory(reference.t[:n_keep:k], reference.position[..., :n_keep:k],
                             reference.velocity[..., :n_keep:k])
            meta = orbit.meta
            try:
                refit_orbit = ChebyshevOrbit.fit(sub, degree=meta.get("degree", orbit.degree),
                                                 segment=meta.get("segment", DEFAULT_SEGMENT),
                                                 velocity_weight=meta.get("velocity_weight", DEFAULT_VELOCITY_WEIGHT))
            except InputError:
                refit_orbit = None
            if refit_orbit is not None:
                part = Trajectory(reference.t[:n_keep], reference.position[..., :n_keep],
                                  reference.velocity[..., :n_keep])
                report["interpolation_only"] = _max_error(refit_orbit, part, np.arange(n_keep) % k != 0)
    n = orbit.n_segments
    if n > 1:
        left = np.arange(n - 1)
        jumps = {}
        for order, name in ((0, "position"), (1, "velocity"), (2, "acceleration")):
            a = orbit.evaluate_in_segment(left, 1.0, order)
            b = orbit.evaluate_in_segment(left + 1, -1.0, order)
            jumps[name] = float(np.max(np.linalg.norm(a - b, axis=1)))
        report["boundary_jump"] = jumps
    else:
        report["boundary_jump"] = None
    return report


def format_report(report):
    """The fit-quality report as text, in km and km/s (the paper's units)."""
    lines = []
    for key, label in (("at_samples", "at the fitted samples"),
                       ("between_samples", "between samples (vs reference)"),
                       ("reference_vs_samples", "reference vs fitted samples"),
                       ("interpolation_only", "same fit to the reference's samples")):
        item = report.get(key)
        if item is None:
            lines.append(f"{label:36s}: n/a")
        else:
            lines.append(
                f"{label:36s}: max |dr| = {item['position'] / 1e3:.3e} km, "
                f"max |dv| = {item['velocity'] / 1e3:.3e} km/s ({item['n_times']} times)"
            )
    jump = report.get("boundary_jump")
    if jump is not None:
        lines.append(
            f"{'jump at segment boundaries':36s}: |dr| = {jump['position'] / 1e3:.3e} km, "
            f"|dv| = {jump['velocity'] / 1e3:.3e} km/s, |da| = {jump['acceleration'] / 1e3:.3e} km/s^2"
        )
    return "\n".join(lines)


__all__ = [
    "ChebyshevOrbit",
    "chebyshev_matrix",
    "constrained_fit_operator",
    "fit_report",
    "format_report",
    "DEFAULT_DEGREE",
    "DEFAULT_SEGMENT",
    "DEFAULT_VELOCITY_WEIGHT",
]
