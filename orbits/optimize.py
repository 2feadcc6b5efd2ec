"""Particle swarm optimisation (PSO) of TianQin's initial elements (Zhou et al. 2021, Sec. II B, Eq. 7).

The optimiser is generic (:func:`pso` minimises any batched objective over a box); the constellation part
(:class:`ConstellationObjective`) integrates the whole swarm in one batched call of
:func:`orbits.integrate.integrate_states` per iteration and scores each particle by the armlength objective
of Eq. (7) (:func:`orbits.constellation.objective`, km^2).

PSO (Kennedy & Eberhart 1995, "Particle swarm optimization", Proc. IEEE ICNN 4, 1942; Eberhart & Kennedy
1995, Proc. 6th Int. Symp. Micro Machine and Human Science, 39), global-best topology, with the inertia
weight of Shi & Eberhart 1998 (Proc. IEEE ICEC, 69). In coordinates u = (x - lower)/(upper - lower) in
[0, 1]^D, for particle p and iteration n::

    v <- w_n v + c1 r1 (pbest_p - u) + c2 r2 (gbest - u),   r1, r2 ~ U(0, 1) per component
    v <- clip(v, -vmax, vmax)                                (velocity clamping)
    u <- u + v, then the boundary rule

Inertia w_n decreases linearly from ``inertia[0]`` at the first update to ``inertia[1]`` at the last
(Shi & Eberhart 1999, Proc. CEC, 1945). Boundary rule "absorb" (default; Robinson & Rahmat-Samii 2004,
IEEE Trans. Antennas Propag. 52, 397, "absorbing walls"): a component that leaves [0, 1] is put on the wall
and its velocity set to zero, so every evaluated point is inside the box. "reflect" mirrors the position
back into the box and reverses that velocity component. An objective that returns NaN or raises for a
particle is not possible here: NaN is scored +inf (never a best).

Counting: ``n_iterations`` is the number of swarm evaluations, the initial random swarm included, so a run
costs exactly ``n_particles x n_iterations`` objective evaluations (40 x 100 = 4000 in the paper's setting).

Reproducibility: one ``numpy.random.Generator(PCG64(seed))`` draws the initial swarm and, each iteration,
r1 then r2. After every iteration the whole state (swarm, bests, history and the bit generator's state) is
written to a JSON checkpoint (floats written with ``repr`` round-trip exactly), so a run stopped at any
point and resumed gives bit-identical results, as long as the objective is deterministic. The checkpoint is
written atomically (:func:`orbits.base.atomic.atomic_output`) and records the code it was made with
(:func:`code_version`: the package version and a hash of the orbit modules' source); resuming with other code,
or from a checkpoint whose contents are incomplete or inconsistent with the settings, is refused unless forced
(``force=True``, ``tqtdi orbit optimize --resume --force``), because the result would no longer be the one an
uninterrupted run gives.

>>> import numpy as np
>>> res = pso(lambda X: np.sum(X**2, axis=1), [-1, -1], [1, 1], PSOSettings(n_particles=10, n_iterations=60))
>>> bool(res.best_f < 1e-8)
True
"""

import dataclasses
import json
import math
import os
import time
from dataclasses import dataclass, field

import numpy as np

from orbits.base.errors import InputError
from orbits.base.progress import Progress

CHECKPOINT_FORMAT = "tianqin-tdi-pso-checkpoint-1"

# Paper's search space (Zhou et al. 2021, Sec. II B), parameter order (a_k [km], i_k [deg], e_k) for k = 1, 2, 3.
PARAMETER_NAMES = ("a1_km", "i1_deg", "e1", "a2_km", "i2_deg", "e2", "a3_km", "i3_deg", "e3")
PAPER_LOWER = np.array([0.999e5, 93.2, 0.0] * 3)
PAPER_UPPER = np.array([1.001e5, 96.2, 1.0e-3] * 3)


@dataclass(frozen=True)
class PSOSettings:
    """PSO hyper-parameters.

    Defaults: constant inertia w = 0.7298 and c1 = c2 = 1.49618, the constriction-equivalent values of
    Clerc & Kennedy 2002 (IEEE Trans. Evol. Comput. 6, 58), vmax = 0.2 of each range per iteration,
    absorbing walls. With the paper's budget of 100 iterations they beat the linearly decreasing
    0.9 -> 0.4 schedule with c1 = c2 = 2 on the 9-D sphere and Rastrigin tests (``inertia=(0.9, 0.4),
    cognitive=2, social=2`` selects that classic variant).
    """

    n_particles: int = 40
    n_iterations: int = 100
    inertia: tuple = (0.7298, 0.7298)
    cognitive: float = 1.49618
    social: float = 1.49618
    vmax: float = 0.2
    boundary: str = "absorb"
    seed: int = 1

    def __post_init__(self):
        object.__setattr__(self, "inertia", tuple(float(w) for w in self.inertia))
        if not isinstance(self.n_particles, (int, np.integer)) or self.n_particles < 1:
            raise InputError(f"number of particles must be a positive integer, got {self.n_particles!r}")
        if not isinstance(self.n_iterations, (int, np.integer)) or self.n_iterations < 1:
            raise InputError(f"number of iterations must be a positive integer, got {self.n_iterations!r}")
        if len(self.inertia) != 2 or not all(0.0 <= w < 1.5 for w in self.inertia):
            raise InputError(f"inertia must be (w_start, w_end) with each in [0, 1.5), got {self.inertia!r}")
        if not (self.cognitive >= 0 and self.social >= 0):
            raise InputError(f"cognitive and social weights must be >= 0, got {self.cognitive}, {self.social}")
        if not 0.0 < self.vmax <= 1.0:
            raise InputError(f"vmax (fraction of each range) must be in (0, 1], got {self.vmax}")
        if self.boundary not in ("absorb", "reflect"):
            raise InputError(f"boundary rule must be 'absorb' or 'reflect', got {self.boundary!r}")
        if not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise InputError(f"seed must be a non-negative integer, got {self.seed!r}")

    def to_dict(self):
        d = dataclasses.asdict(self)
        d["inertia"] = list(self.inertia)
        d["n_particles"], d["n_iterations"], d["seed"] = int(self.n_particles), int(self.n_iterations), int(self.seed)
        return d


@dataclass
class PSOResult:
    """Outcome of :func:`pso`: best point (physical units), its objective, the history of the best value
    after each iteration, the number of evaluations, the final swarm state and the wall time."""

    best_x: np.ndarray
    best_f: float
    history: list
    n_evaluations: int
    iterations_done: int
    settings: PSOSettings
    lower: np.ndarray
    upper: np.ndarray
    state: dict = field(repr=False, default_factory=dict)
    wall_s: float = 0.0
    resumed_from: int = 0


def check_bounds(lower, upper):
    """Validated float arrays (lower, upper); InputError unless finite, same shape and lower < upper."""
    lo = np.atleast_1d(np.asarray(lower, dtype=float))
    hi = np.atleast_1d(np.asarray(upper, dtype=float))
    if lo.shape != hi.shape or lo.ndim != 1 or lo.size == 0:
        raise InputError(f"bounds must be two 1-D arrays of the same length, got shapes {lo.shape} and {hi.shape}")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise InputError("bounds must be finite")
    bad = np.nonzero(~(lo < hi))[0]
    if bad.size:
        k = int(bad[0])
        raise InputError(f"bound {k}: lower {lo[k]!r} must be below upper {hi[k]!r} (reversed or empty range)")
    return lo, hi


def _to_list(a):
    return np.asarray(a, dtype=float).tolist()


def _state_to_json(state):
    return {k: (_to_list(v) if isinstance(v, np.ndarray) else v) for k, v in state.items()}


#: Modules whose source determines the PSO and the constellation objective (hashed into the code version).
_CODE_MODULES = ("optimize", "integrate", "forces", "constellation", "elements", "earth", "ephemeris", "constants",
                 "presets")


def code_version():
    """``"<orbits version>+<12 hex digits>"``: the package version and a SHA-256 of the source of the modules
    that determine the objective (:data:`_CODE_MODULES`), so an edited force model gives another version."""
    import hashlib
    from pathlib import Path

    import orbits

    h = hashlib.sha256()
    here = Path(__file__).parent
    for name in _CODE_MODULES:
        try:
            h.update((here / f"{name}.py").read_bytes())
        except OSError:
            h.update(name.encode())
    return f"{orbits.__version__}+{h.hexdigest()[:12]}"


def _write_checkpoint(path, settings, lower, upper, state, rng, meta):
    from orbits.base.atomic import atomic_output

    doc = {
        "format": CHECKPOINT_FORMAT,
        "code_version": code_version(),
        "settings": settings.to_dict(),
        "lower": _to_list(lower),
        "upper": _to_list(upper),
        "meta": meta,
        "state": _state_to_json(state),
        "rng": rng.bit_generator.state,
    }
    with atomic_output(path) as tmp, open(tmp, "w") as fh:
        json.dump(doc, fh)


def read_checkpoint(path):
    """Load a checkpoint file written by :func:`pso` (InputError if it is not one)."""
    from orbits.base.validate import read_json

    doc = read_json(path, "PSO checkpoint")
    if not isinstance(doc, dict) or doc.get("format") != CHECKPOINT_FORMAT:
        raise InputError(f"{path} is not a PSO checkpoint (no '{CHECKPOINT_FORMAT}' format tag)")
    missing = [k for k in ("settings", "lower", "upper", "state", "rng") if k not in doc]
    if missing:
        raise InputError(f"PSO checkpoint {path} lacks {', '.join(missing)}")
    return doc


_STATE_SHAPES = {"u": "nd", "v": "nd", "f": "n", "pbest_u": "nd", "pbest_f": "n", "gbest_u": "d"}


def _state_from_checkpoint(doc, path, n, d, total):
    """The swarm state and generator of a checkpoint, every key, shape and value checked (InputError)."""
    s = doc["state"]
    if not isinstance(s, dict):
        raise InputError(f"PSO checkpoint {path}: 'state' is not an object")
    missing = [k for k in (*_STATE_SHAPES, "iteration", "n_evaluations", "gbest_f", "history") if k not in s]
    if missing:
        raise InputError(f"PSO checkpoint {path}: the state lacks {', '.join(missing)}")
    state = dict(s)
    for key, dims in _STATE_SHAPES.items():
        shape = tuple({"n": n, "d": d}[c] for c in dims)
        try:
            a = np.array(s[key], dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"PSO checkpoint {path}: state {key!r} is not an array of numbers") from None
        if a.shape != shape:
            raise InputError(f"PSO checkpoint {path}: state {key!r} has shape {a.shape}, expected {shape}")
        if key in ("u", "v", "pbest_u", "gbest_u") and not np.all(np.isfinite(a)):
            raise InputError(f"PSO checkpoint {path}: state {key!r} holds non-finite values")
        state[key] = a
    it = s["iteration"]
    if isinstance(it, bool) or not isinstance(it, int) or not 1 <= it <= total:
        raise InputError(f"PSO checkpoint {path}: iteration {it!r} is not in 1..{total}")
    hist = s["history"]
    if not isinstance(hist, list) or len(hist) != it or not all(isinstance(x, (int, float)) for x in hist):
        raise InputError(f"PSO checkpoint {path}: history must list {it} numbers")
    if isinstance(s["gbest_f"], bool) or not isinstance(s["gbest_f"], (int, float)):
        raise InputError(f"PSO checkpoint {path}: gbest_f is not a number")
    if isinstance(s["n_evaluations"], bool) or not isinstance(s["n_evaluations"], int):
        raise InputError(f"PSO checkpoint {path}: n_evaluations is not an integer")
    rng = np.random.Generator(np.random.PCG64())
    try:
        rng.bit_generator.state = doc["rng"]
    except (TypeError, ValueError, KeyError, OverflowError):
        raise InputError(f"PSO checkpoint {path}: the random generator state is not a PCG64 state") from None
    return state, rng


def _evaluate(func, u, lower, upper):
    x = lower + u * (upper - lower)
    f = np.asarray(func(x), dtype=float).reshape(-1)
    if f.shape != (u.shape[0],):
        raise InputError(f"objective returned {f.shape[0]} values for {u.shape[0]} particles")
    return np.where(np.isnan(f), np.inf, f)


def pso(func, lower, upper, settings=None, checkpoint=None, resume=False, progress=None, meta=None,
        label="pso", callback=None, force=False):
    """Minimise ``func`` over the box [lower, upper] by particle swarm optimisation.

    Parameters
    ----------
    func : callable, X (n_particles, D) in physical units -> (n_particles,) objective values; called once
        per iteration with the whole swarm (the batched evaluation).
    lower, upper : arrays (D,), lower < upper.
    settings : :class:`PSOSettings`.
    checkpoint : path or None. The state is written there after every iteration.
    resume : continue from ``checkpoint`` (which must exist and carry the same settings, bounds and meta);
        the result is identical to an uninterrupted run.
    progress : None (auto: stderr tty), True or False, for the progress bar showing the best objective.
    meta : JSON-able dict stored in the checkpoint and compared on resume (e.g. the objective's settings).
    callback : called as ``callback(iteration, n_iterations, best_f)`` after every iteration (e.g. a log line).
    force : resume even from a checkpoint written by other code (:func:`code_version`).

    Returns
    -------
    PSOResult
    """
    settings = settings or PSOSettings()
    lower, upper = check_bounds(lower, upper)
    meta = json.loads(json.dumps(meta or {}))
    n, d = int(settings.n_particles), lower.size
    t_start = time.perf_counter()
    resumed_from = 0

    if resume:
        if checkpoint is None:
            raise InputError("--resume needs a checkpoint file")
        if not os.path.exists(checkpoint):
            raise InputError(f"cannot resume: checkpoint {checkpoint} does not exist")
        doc = read_checkpoint(checkpoint)
        made_with = doc.get("code_version")
        if made_with != code_version() and not force:
            raise InputError(f"checkpoint {checkpoint} was made with code {made_with or 'of unknown version'}, this "
                             f"is {code_version()}; the resumed run would differ from an uninterrupted one "
                             "(--force to resume anyway)")
        if doc["settings"] != settings.to_dict():
            raise InputError(f"checkpoint {checkpoint} was written with settings {doc['settings']}, "
                             f"not {settings.to_dict()}")
        if doc["lower"] != _to_list(lower) or doc["upper"] != _to_list(upper):
            raise InputError(f"checkpoint {checkpoint} was written for other bounds")
        if doc.get("meta", {}) != meta:
            raise InputError(f"checkpoint {checkpoint} was written for another objective: {doc.get('meta')} "
                             f"vs {meta}")
        state, rng = _state_from_checkpoint(doc, checkpoint, n, d, int(settings.n_iterations))
        resumed_from = int(state["iteration"])
    else:
        rng = np.random.Generator(np.random.PCG64(int(settings.seed)))
        u = rng.random((n, d))
        v = rng.uniform(-settings.vmax, settings.vmax, (n, d))
        state = None

    total = int(settings.n_iterations)
    with Progress(total, label, enabled=progress) as bar:
        if state is None:
            f = _evaluate(func, u, lower, upper)
            g = int(np.argmin(f))
            state = {"iteration": 1, "n_evaluations": n, "u": u, "v": v, "f": f, "pbest_u": u.copy(),
                     "pbest_f": f.copy(), "gbest_u": u[g].copy(), "gbest_f": float(f[g]),
                     "history": [float(f[g])]}
            if checkpoint is not None:
                _write_checkpoint(checkpoint, settings, lower, upper, state, rng, meta)
            if callback is not None:
                callback(1, total, state["gbest_f"])
        bar.update(state["iteration"], status=f"best {state['gbest_f']:.6g}")
        while state["iteration"] < total:
            it = state["iteration"]  # number of evaluations done; this update is number `it` (1-based)
            w0, w1 = settings.inertia
            w = w0 + (w1 - w0) * ((it - 1) / (total - 2) if total > 2 else 0.0)
            u, v = state["u"], state["v"]
            r1 = rng.random((n, d))
            r2 = rng.random((n, d))
            v = (w * v + settings.cognitive * r1 * (state["pbest_u"] - u)
                 + settings.social * r2 * (state["gbest_u"][None, :] - u))
            v = np.clip(v, -settings.vmax, settings.vmax)
            u = u + v
            if settings.boundary == "absorb":
                out = (u < 0.0) | (u > 1.0)
                u = np.clip(u, 0.0, 1.0)
                v = np.where(out, 0.0, v)
            else:
                low, high = u < 0.0, u > 1.0
                u = np.where(low, -u, np.where(high, 2.0 - u, u))
                v = np.where(low | high, -v, v)
                u = np.clip(u, 0.0, 1.0)  # a step longer than the box (vmax <= 1 makes this a no-op)
            f = _evaluate(func, u, lower, upper)
            better = f < state["pbest_f"]
            pbest_u = np.where(better[:, None], u, state["pbest_u"])
            pbest_f = np.where(better, f, state["pbest_f"])
            g = int(np.argmin(pbest_f))
            gbest_u, gbest_f = state["gbest_u"], state["gbest_f"]
            if pbest_f[g] < gbest_f:
                gbest_u, gbest_f = pbest_u[g].copy(), float(pbest_f[g])
            state = {"iteration": it + 1, "n_evaluations": state["n_evaluations"] + n, "u": u, "v": v, "f": f,
                     "pbest_u": pbest_u, "pbest_f": pbest_f, "gbest_u": gbest_u, "gbest_f": gbest_f,
                     "history": state["history"] + [gbest_f]}
            if checkpoint is not None:
                _write_checkpoint(checkpoint, settings, lower, upper, state, rng, meta)
            bar.update(1, status=f"best {gbest_f:.6g}")
            if callback is not None:
                callback(state["iteration"], total, gbest_f)

    return PSOResult(
        best_x=lower + state["gbest_u"] * (upper - lower),
        best_f=float(state["gbest_f"]),
        history=list(state["history"]),
        n_evaluations=int(state["n_evaluations"]),
        iterations_done=int(state["iteration"]),
        settings=settings,
        lower=lower,
        upper=upper,
        state=state,
        wall_s=time.perf_counter() - t_start,
        resumed_from=resumed_from,
    )


def polish(func, x0, lower, upper, method="Nelder-Mead", max_evaluations=200, f0=None, scale=None):
    """Bounded local refinement of ``x0`` on the same objective (scipy.optimize.minimize).

    func : batched objective as for :func:`pso` (called here with one row at a time).
    method : "Nelder-Mead" or "Powell" (both accept bounds in scipy >= 1.7); the search runs in the unit
        box coordinates.
    scale : (D,) initial step per coordinate in unit-box units (Nelder-Mead: the initial simplex edges,
        pointing inward from the walls; Powell: the initial direction set); default 0.05 of each range.
        :func:`swarm_scale` gives a scale from the final swarm, matched to the valley the swarm found.
    Returns a dict: ``x`` (best point found, physical units), ``f``, ``f0`` (objective at x0), ``improved``
    (f < f0), ``n_evaluations``, ``method``, ``message``.
    """
    from scipy.optimize import minimize

    lower, upper = check_bounds(lower, upper)
    if method not in ("Nelder-Mead", "Powell"):
        raise InputError(f"polish method must be 'Nelder-Mead' or 'Powell', got {method!r}")
    u0 = np.clip((np.asarray(x0, dtype=float) - lower) / (upper - lower), 0.0, 1.0)
    count = {"n": 0}

    def scalar(u):
        count["n"] += 1
        return float(_evaluate(func, np.clip(u, 0.0, 1.0)[None, :], lower, upper)[0])

    if f0 is None:
        f0 = scalar(u0)
    options = {"maxfev": int(max_evaluations)}
    scale = np.full(u0.size, 0.05) if scale is None else np.clip(np.asarray(scale, dtype=float), 1e-12, 0.5)
    if scale.shape != u0.shape:
        raise InputError(f"polish scale has shape {scale.shape}, expected {u0.shape}")
    if method == "Nelder-Mead":
        step = np.where(u0 > 0.5, -scale, scale)
        options["initial_simplex"] = np.vstack([u0] + [u0 + np.eye(u0.size)[k] * step[k] for k in range(u0.size)])
        options.update(xatol=1e-12, fatol=0.0)
    else:
        options["direc"] = np.diag(scale)
    res = minimize(scalar, u0, method=method, bounds=[(0.0, 1.0)] * u0.size, options=options)
    u_best = np.clip(res.x, 0.0, 1.0)
    f_best = float(res.fun)
    improved = f_best < f0
    if not improved:
        u_best, f_best = u0, float(f0)
    return {
        "x": lower + u_best * (upper - lower),
        "f": f_best,
        "f0": float(f0),
        "improved": bool(improved),
        "n_evaluations": count["n"],
        "method": method,
        "message": str(res.message),
    }


def swarm_scale(result, floor=1e-7, cap=0.05):
    """Per-coordinate spread (unit-box units) of the final swarm's personal bests about the global best:
    the root-mean-square of pbest_u - gbest_u, clipped to [floor, cap]. A polish scale that matches the
    width of the valley the swarm converged in."""
    d = np.asarray(result.state["pbest_u"]) - np.asarray(result.state["gbest_u"])[None, :]
    return np.clip(np.sqrt(np.mean(d * d, axis=0)), floor, cap)


# Standard test functions (batched), for the tests and the benchmark's sanity checks.
def sphere(X):
    """Sphere function sum x_i^2 (minimum 0 at the origin)."""
    return np.sum(np.asarray(X) ** 2, axis=1)


def rastrigin(X):
    """Rastrigin function 10 D + sum (x_i^2 - 10 cos 2 pi x_i) (minimum 0 at the origin; Rastrigin 1974)."""
    X = np.asarray(X)
    return 10.0 * X.shape[1] + np.sum(X**2 - 10.0 * np.cos(2 * math.pi * X), axis=1)


# ---------------------------------------------------------------------------------------------------------
# The constellation objective (paper Eq. 7) and the elements file the optimiser writes
# ---------------------------------------------------------------------------------------------------------

def elements_from_vector(x, Omega_deg=None, omega_deg=None):
    """KeplerElements of the three satellites from x = (a1 [km], i1 [deg], e1, a2, i2, e2, a3, i3, e3).

    Omega, omega and M_k = 60 + 120 (k - 1) deg are the paper's fixed values (Sec. II A) unless given.
    """
    from orbits.elements import ARG_PERIAPSIS_DEG, OMEGA_DEG, KeplerElements

    x = np.asarray(x, dtype=float).reshape(3, 3)
    return KeplerElements.constellation(
        1e3 * x[:, 0], x[:, 1], x[:, 2],
        Omega_deg=OMEGA_DEG if Omega_deg is None else Omega_deg,
        omega_deg=ARG_PERIAPSIS_DEG if omega_deg is None else omega_deg,
    )


def vector_from_elements(elements):
    """The 9-vector (a_k [km], i_k [deg], e_k) of a 3-satellite KeplerElements."""
    if elements.n_sat != 3:
        raise InputError(f"the optimiser needs 3 satellites, got {elements.n_sat}")
    return np.column_stack([elements.a / 1e3, np.degrees(elements.i), elements.e]).reshape(-1)


def objective_from_positions(position, unit=1.0e3):
    """Eq. (7) for many constellations at once: position (n_const, 3 sat, 3, N) [m] -> O (n_const,) [unit^2].

    Same definition as :func:`orbits.constellation.objective` (arm k opposite S_k, samples i = 1..N).
    """
    r = np.asarray(position)
    L = np.stack([np.linalg.norm(r[:, j] - r[:, i], axis=1) for i, j in ((1, 2), (2, 0), (0, 1))], axis=1)
    dL = (L[..., 1:] - L[..., :1]) / unit
    return np.einsum("pkn,pkn->p", dL, dL)


class ConstellationObjective:
    """Batched objective of Eq. (7) [km^2] over ``years`` with hourly samples, for PSO particles.

    Each call integrates all particles' satellites (3 per particle) in ONE call of
    ``orbits.integrate.integrate_states`` (or the ``integrator`` given, same signature:
    ``integrator(r0 (n, 3), v0 (n, 3), t_end, step, force_model) -> (t, r (n, 3, N), v (n, 3, N))``).

    Parameters
    ----------
    years : float
        Span [Julian years].
    step : float
        Sampling and integration step [s] (the paper: 1 h).
    force_model : ForceModel
        Passed through to the integrator (None: its full default model).
    penalty : 0 (default) scores by Eq. (7) alone, as the paper does. penalty > 0 (an extension of the
        paper) multiplies O by ``1 + penalty * sum_j max(0, |extreme_j| / limit_j - 1)`` over the five
        requirement checks of :func:`orbits.constellation.requirements_report`, so particles breaking a
        requirement rank below those that meet all of them at similar O.
    executor : None (default: one batched integration in this process) or a ``map``-like
        ``executor(func, items)`` returning results in order (the builtin ``map``, a Dask client's map from
        the application layer): the swarm is then cut into chunks of ``batch`` particles (default 8), each
        chunk integrated as one task; ``threads`` sets the compiled kernels' threads inside a task (1 on Dask
        workers). The values do not depend on the chunking (satellites are integrated independently).
    """

    def __init__(self, years=5.0, step=3600.0, force_model=None, integrator=None, Omega_deg=None, omega_deg=None,
                 penalty=0.0, executor=None, batch=None, threads=None):
        from orbits.constants import JULIAN_YEAR

        if not (isinstance(years, (int, float)) and math.isfinite(years) and years > 0):
            raise InputError(f"span must be a positive number of years, got {years!r}")
        if not (isinstance(step, (int, float)) and math.isfinite(step) and step > 0):
            raise InputError(f"step must be a positive number of seconds, got {step!r}")
        self.years = float(years)
        self.t_end = self.years * JULIAN_YEAR
        self.step = float(step)
        self.force_model = force_model
        self._integrator = integrator
        self._default_integrator = integrator is None
        self.Omega_deg = Omega_deg
        self.omega_deg = omega_deg
        if not (isinstance(penalty, (int, float)) and math.isfinite(penalty) and penalty >= 0):
            raise InputError(f"penalty must be a number >= 0, got {penalty!r}")
        self.penalty = float(penalty)
        self.n_calls = 0
        self.wall_s = 0.0
        if batch is not None and (isinstance(batch, bool) or not isinstance(batch, int) or batch < 1):
            raise InputError(f"batch must be a positive integer, got {batch!r}")
        self.executor = executor
        self.batch = batch
        self.threads = threads

    def integrator(self):
        """The batched integrator: ``orbits.integrate.integrate_states`` (its own progress bar off) unless given."""
        if self._integrator is None:
            self._integrator = _integrate_quiet
        return self._integrator

    def initial_states(self, X):
        """Initial equatorial states r0, v0 (3 n_particles, 3) of the particles X (n_particles, 9)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        rs, vs = zip(*(elements_from_vector(x, self.Omega_deg, self.omega_deg).to_state() for x in X))
        return np.concatenate(rs), np.concatenate(vs)

    def integrate(self, X):
        """(t, r, v) of all satellites of the particles X, r and v shaped (n_particles, 3, 3, N)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        r0, v0 = self.initial_states(X)
        start = time.perf_counter()
        t, r, v = self.integrator()(r0, v0, self.t_end, self.step, self.force_model)
        self.wall_s += time.perf_counter() - start
        self.n_calls += 1
        n = X.shape[0]
        return np.asarray(t), np.asarray(r).reshape(n, 3, 3, -1), np.asarray(v).reshape(n, 3, 3, -1)

    def __call__(self, X):
        if self.executor is not None:
            return self._call_executor(X)
        t, r, v = self.integrate(X)
        f = objective_from_positions(r)
        if self.penalty > 0:
            f = f * (1.0 + self.penalty * np.array([requirement_excess(t, r[p], v[p]) for p in range(r.shape[0])]))
        return np.where(np.isfinite(f), f, np.inf)

    def _call_executor(self, X):
        """Objective of X through ``self.executor``: chunks of ``batch`` particles, one task each, in order."""
        import copy

        X = np.atleast_2d(np.asarray(X, dtype=float))
        local = copy.copy(self)
        local.executor = None  # what the task runs: the same objective, in one process
        size = self.batch or 8
        chunks = [X[k:k + size] for k in range(0, X.shape[0], size)]
        start = time.perf_counter()
        f = np.concatenate(list(self.executor(_objective_task, [(local, c, self.threads) for c in chunks])))
        self.wall_s += time.perf_counter() - start
        self.n_calls += 1
        return f

    def trajectory(self, x, meta=None):
        """The :class:`~orbits.trajectory.Trajectory` of one parameter vector (for the requirements report)."""
        from orbits.trajectory import Trajectory

        t, r, v = self.integrate(np.atleast_2d(x))
        return Trajectory(t, r[0], v[0], dict(meta or {}))

    def describe(self):
        """JSON-able description (stored in checkpoints and compared on resume)."""
        fm = self.force_model
        if fm is None and self._default_integrator:
            from orbits.forces import ForceModel

            fm = ForceModel()  # what integrate_states uses for None: record it, so a resume can compare
        if hasattr(fm, "describe"):
            fm = fm.describe()
        elif fm is not None and not isinstance(fm, (str, int, float, bool, list, dict)):
            fm = repr(fm)
        d = {"objective": "Zhou et al. 2021 Eq. (7), km^2", "years": self.years, "step_s": self.step,
             "force_model": fm, "Omega_deg": self.Omega_deg, "omega_deg": self.omega_deg}
        if self.penalty > 0:
            d["penalty"] = self.penalty
            d["objective"] += " x (1 + penalty x requirement excess)"
        return d


def _integrate_quiet(r0, v0, t_end, step, force_model):
    """The default batched integrator: :func:`orbits.integrate.integrate_states` without its progress bar."""
    from orbits.integrate import integrate_states

    return integrate_states(r0, v0, t_end, step, force_model, progress=False)


def _objective_task(args):
    """One executor task (module level, so it pickles): (objective, X chunk, threads) -> objective values."""
    objective, X, threads = args
    if threads is None:
        return objective(X)
    import numba

    previous = numba.get_num_threads()
    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    try:
        return objective(X)
    finally:
        numba.set_num_threads(previous)


def requirement_excess(t, position, velocity):
    """sum_j max(0, |extreme_j| / limit_j - 1) over the five requirement checks of one constellation
    (position, velocity (3, 3, N)); 0 when every requirement is met."""
    from orbits.constellation import requirements_report
    from orbits.trajectory import Trajectory

    rep = requirements_report(Trajectory(t, position, velocity))
    return float(sum(max(0.0, abs(c["extreme"]) / c["limit"] - 1.0) for c in rep["checks"]))


def requirements_summary(report):
    """Compact form of :func:`orbits.constellation.requirements_report` for the elements file."""
    return {
        "all_passed": report["all_passed"],
        "checks": [{k: c[k] for k in ("name", "extreme", "limit", "unit", "which", "t_day", "passed", "covered")}
                   for c in report["checks"]],
        "pointing_deviation_max_deg": report["info"]["pointing_deviation_max_deg"]["extreme"],
    }


def elements_document(x, O_km2, report=None, settings=None, extra=None):
    """The optimiser's output in the elements JSON format of :mod:`orbits.presets` plus its own keys:
    ``O_km2`` (Eq. 7), ``requirements`` (summary), ``settings`` and ``seed``."""
    from orbits.elements import ARG_PERIAPSIS_DEG, OMEGA_DEG, mean_anomaly_deg

    x = np.asarray(x, dtype=float).reshape(3, 3)
    doc = {
        "frame": "J2000 geocentric ecliptic",
        "epoch_mjd_tdb": 64104.5,
        "Omega_deg": OMEGA_DEG,
        "omega_deg": ARG_PERIAPSIS_DEG,
        "satellites": [{"a_km": float(x[k, 0]), "i_deg": float(x[k, 1]), "e": float(x[k, 2]),
                        "M_deg": mean_anomaly_deg(k + 1)} for k in range(3)],
        "O_km2": float(O_km2),
    }
    if report is not None:
        doc["requirements"] = requirements_summary(report)
    if settings is not None:
        doc["settings"] = settings.to_dict()
        doc["seed"] = int(settings.seed)
    doc.update(extra or {})
    return doc
