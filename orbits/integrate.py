"""Fixed-step Runge-Kutta-Fehlberg 7(8) integration of many satellites, compiled with numba.

Fehlberg, E. (1968), "Classical fifth-, sixth-, seventh-, and eighth-order Runge-Kutta formulas with
stepsize control", NASA TR R-287, Table X (the 13-stage RKF7(8) pair). The step advances with the
8th-order weights (``B8``); the 7th-order weights ``B7`` are kept for the order-condition test.
Default step 1 h (Zhou et al. 2021, Sec. II A). Forward or backward (t_end < t_start).

Time-only quantities -- geocentric perturber positions and ICRF -> Earth-fixed rotations -- are computed
once for every distinct stage time (9 per step: c = 0, 2/27, 1/9, 1/6, 1/3, 5/12, 1/2, 2/3, 5/6; c = 1 is
the next step's 0) before the compiled loop runs; the loop itself is numba, parallel over blocks of
satellites (which are independent): one satellite per block for a few satellites, an even split over
the threads for many (>= 16), where the geopotential runs vectorised across the block. The parallelism is
a thread per group of blocks, each running the serial kernel (compiled ``nogil``) on its rows: the same
blocks, so the same numbers, as a ``parallel=True`` kernel, whose compilation (the parfor lowering) took
7 s more CPU on a fresh numba cache (16.0 s against 9.2 s for the first 0.01-yr integration, load 4-5). The work is done
in chunks of steps, so memory stays bounded and a progress bar can be drawn between chunks. The state
update uses compensated (Kahan) summation.

>>> from orbits.forces import ForceModel
>>> traj = integrate("nominal", span=86400.0, force_model=ForceModel(degree=0, bodies=(), relativity=False))
>>> traj.position.shape
(3, 3, 25)
"""

from concurrent.futures import ThreadPoolExecutor
from fractions import Fraction as F

import numba
import numpy as np

from orbits import __version__
from orbits.base.errors import InputError
from orbits.constants import JULIAN_YEAR, T0_MJD_TDB
from orbits.elements import KeplerElements
from orbits.ephemeris import load_ephemeris
from orbits.forces import BATCH_MIN, ForceModel, block_acceleration
from orbits.presets import load_elements
from orbits.trajectory import Trajectory

# ---- Fehlberg 1968 (NASA TR R-287), RKF7(8) tableau, exact fractions ----
C_NODES = (F(0), F(2, 27), F(1, 9), F(1, 6), F(5, 12), F(1, 2), F(5, 6), F(1, 6), F(2, 3), F(1, 3), F(1), F(0), F(1))
A_ROWS = (
    (),
    (F(2, 27),),
    (F(1, 36), F(1, 12)),
    (F(1, 24), F(0), F(1, 8)),
    (F(5, 12), F(0), F(-25, 16), F(25, 16)),
    (F(1, 20), F(0), F(0), F(1, 4), F(1, 5)),
    (F(-25, 108), F(0), F(0), F(125, 108), F(-65, 27), F(125, 54)),
    (F(31, 300), F(0), F(0), F(0), F(61, 225), F(-2, 9), F(13, 900)),
    (F(2), F(0), F(0), F(-53, 6), F(704, 45), F(-107, 9), F(67, 90), F(3)),
    (F(-91, 108), F(0), F(0), F(23, 108), F(-976, 135), F(311, 54), F(-19, 60), F(17, 6), F(-1, 12)),
    (F(2383, 4100), F(0), F(0), F(-341, 164), F(4496, 1025), F(-301, 82), F(2133, 4100), F(45, 82), F(45, 164), F(18, 41)),
    (F(3, 205), F(0), F(0), F(0), F(0), F(-6, 41), F(-3, 205), F(-3, 41), F(3, 41), F(6, 41), F(0)),
    (F(-1777, 4100), F(0), F(0), F(-341, 164), F(4496, 1025), F(-289, 82), F(2193, 4100), F(51, 82), F(33, 164), F(12, 41), F(0), F(1)),
)
B7 = (F(41, 840), F(0), F(0), F(0), F(0), F(34, 105), F(9, 35), F(9, 35), F(9, 280), F(9, 280), F(41, 840), F(0), F(0))
B8 = (F(0), F(0), F(0), F(0), F(0), F(34, 105), F(9, 35), F(9, 35), F(9, 280), F(9, 280), F(0), F(41, 840), F(41, 840))
N_STAGES = 13

_A = np.zeros((N_STAGES, N_STAGES))
for _i, _row in enumerate(A_ROWS):
    for _j, _a in enumerate(_row):
        _A[_i, _j] = float(_a)
_B8 = np.array([float(b) for b in B8])

# distinct nodes inside one step and the time index of every stage (9 = next step's node 0)
_DISTINCT = sorted(set(C_NODES) - {F(1)})
STAGE_NODES = np.array([float(c) for c in _DISTINCT])
_STAGE_INDEX = np.array([len(_DISTINCT) if c == 1 else _DISTINCT.index(c) for c in C_NODES], dtype=np.int64)
_NPS = len(_DISTINCT)  # time samples per step


@numba.njit(cache=True, nogil=True)
def _rkf78_chunk(y, comp, h, n_steps, out_every, k_offset, bodies, gms, indirect, rot, A, B, stage_index, nps,
                 C, S, nmax, mmax, gm_e, r_e, use_monopole, use_pn, block, out_r, out_v, out_col0):
    """Advance the states y (n, 6) [m, m/s] (with Kahan compensation comp) by n_steps steps of h [s].

    Satellites are independent: blocks of ``block`` satellites run one after the other here, each block
    stage by stage through :func:`orbits.forces.block_acceleration`; :func:`_advance` runs groups of blocks
    in parallel threads (the kernel releases the GIL). bodies (nps * n_steps + 1, nb, 3),
    indirect (..., 3) and rot (..., 3, 3) hold the time-only quantities at the chunk's stage times; a
    sample is written to out_r/out_v (n, 3, M) at column out_col0 + j after every step whose global
    index (k_offset + k + 1) is a multiple of out_every.
    """
    n = y.shape[0]
    n_blocks = (n + block - 1) // block
    kw = nmax + 3
    for ib in range(n_blocks):
        s0 = ib * block
        ns = min(n, s0 + block) - s0
        V = np.zeros((kw, kw))
        W = np.zeros((kw, kw))
        V3 = np.zeros((kw, kw, ns))
        W3 = np.zeros((kw, kw, ns))
        T = np.empty((4, ns))
        P = np.empty((6, ns))
        acc = np.empty((3, ns))
        K = np.empty((13, 6, ns))
        Ys = np.empty((6, ns))
        Yi = np.empty((6, ns))
        Cs = np.empty((6, ns))
        for s in range(ns):
            for q in range(6):
                Ys[q, s] = y[s0 + s, q]
                Cs[q, s] = comp[s0 + s, q]
        col = out_col0
        for k in range(n_steps):
            for st in range(13):
                for q in range(6):
                    for s in range(ns):
                        Yi[q, s] = 0.0
                    for j in range(st):
                        a = A[st, j]
                        if a != 0.0:
                            for s in range(ns):
                                Yi[q, s] += a * K[j, q, s]
                    for s in range(ns):
                        Yi[q, s] = Ys[q, s] + h * Yi[q, s]
                ti = k * nps + stage_index[st]
                block_acceleration(Yi, bodies[ti], gms, indirect[ti], rot[ti], C, S, nmax, mmax, gm_e, r_e,
                                   use_monopole, use_pn, V, W, V3, W3, T, P, acc)
                for s in range(ns):
                    K[st, 0, s] = Yi[3, s]
                    K[st, 1, s] = Yi[4, s]
                    K[st, 2, s] = Yi[5, s]
                    K[st, 3, s] = acc[0, s]
                    K[st, 4, s] = acc[1, s]
                    K[st, 5, s] = acc[2, s]
            for q in range(6):
                for s in range(ns):
                    inc = 0.0
                    for st in range(13):
                        inc += B[st] * K[st, q, s]
                    # Kahan-compensated Ys += h * inc
                    dy = h * inc - Cs[q, s]
                    tsum = Ys[q, s] + dy
                    Cs[q, s] = (tsum - Ys[q, s]) - dy
                    Ys[q, s] = tsum
            if (k_offset + k + 1) % out_every == 0:
                for s in range(ns):
                    for q in range(3):
                        out_r[s0 + s, q, col] = Ys[q, s]
                        out_v[s0 + s, q, col] = Ys[q + 3, s]
                col += 1
        for s in range(ns):
            for q in range(6):
                y[s0 + s, q] = Ys[q, s]
                comp[s0 + s, q] = Cs[q, s]


def _advance(pool, n_groups, y, comp, args, block, out_r, out_v, col):
    """:func:`_rkf78_chunk` over the rows of y, in up to ``n_groups`` threads of ``pool``, each a run of whole
    blocks (rows [a, b) of every per-satellite array: views, so the kernel updates them in place)."""
    n = y.shape[0]
    n_blocks = -(-n // block)
    groups = min(n_groups, n_blocks)
    if pool is None or groups <= 1:
        _rkf78_chunk(y, comp, *args, block, out_r, out_v, col)
        return
    edges = [min(n, block * ((n_blocks * g) // groups)) for g in range(groups + 1)]
    futures = [pool.submit(_rkf78_chunk, y[a:b], comp[a:b], *args, block, out_r[a:b], out_v[a:b], col)
               for a, b in zip(edges, edges[1:]) if b > a]
    for f in futures:
        f.result()


def block_size(n_sat, n_threads=None):
    """Satellites per thread block: 1 for few satellites (scalar kernels, all threads busy), else an even
    split over the threads (vectorised geopotential)."""
    n_threads = n_threads or numba.get_num_threads()
    if n_sat < 2 * BATCH_MIN:
        return 1
    return max(BATCH_MIN, -(-n_sat // n_threads))


def _n_steps(t_start, t_end, step):
    if not (isinstance(step, (int, float, np.floating)) and np.isfinite(step) and step > 0):
        raise InputError(f"step {step!r} s; allowed: a finite number > 0")
    span = float(t_end) - float(t_start)
    if not np.isfinite(span) or span == 0.0:
        raise InputError(f"integration span t_end - t_start = {span!r} s; allowed: a finite nonzero number")
    ratio = abs(span) / step
    n = int(round(ratio))
    if abs(ratio - n) > 1e-9 * max(1.0, ratio):
        n = int(np.ceil(ratio))
    return max(n, 1), float(np.sign(span)) * float(step)


def stage_times(t_start, h, k_first, n_steps):
    """The distinct stage times [s] of steps k_first .. k_first + n_steps - 1, plus the chunk's end."""
    k = np.arange(k_first, k_first + n_steps, dtype=float)
    t = (t_start + (k[:, None] + STAGE_NODES[None, :]) * h).ravel()
    return np.append(t, t_start + (k_first + n_steps) * h)


def integrate_states(r0, v0, t_end, step=3600.0, force_model=None, ephemeris=None, t_start=0.0,
                     progress=None, output_every=1, chunk_steps=2048, time_cache=None):
    """Integrate n satellites from t_start to t_end [s TDB from t0] with fixed-step RKF7(8).

    r0, v0 : (n, 3) [m, m/s], ICRF-aligned geocentric. step [s] > 0; the sign follows t_end - t_start;
    the number of steps is |t_end - t_start| / step, rounded up when not an integer.
    output_every : keep every k-th step (k = 1: all). progress : None (auto on a tty), bool, or a
    :class:`orbits.base.progress.Progress`-like object with ``update(n)``.
    time_cache : None, or a dict the caller keeps between calls with the same force model and ephemeris:
    the time-only quantities of each chunk (perturber positions, rotations) depend on time alone, so they
    are stored there and reused by later calls over the same stage times (a campaign of many batches over
    one span computes them once; ~130 MB for 5 years at 1 h).

    Returns (t (M,), r (n, 3, M), v (n, 3, M)), samples at steps 0, k, 2k, ... (the initial state first).
    """
    from orbits.base.progress import Progress

    force_model = ForceModel() if force_model is None else force_model
    ephemeris = load_ephemeris(ephemeris)
    r0 = np.atleast_2d(np.asarray(r0, dtype=float))
    v0 = np.atleast_2d(np.asarray(v0, dtype=float))
    if r0.ndim != 2 or r0.shape[1] != 3 or v0.shape != r0.shape:
        raise InputError(f"r0 and v0 must both be (n, 3) arrays; got {r0.shape} and {v0.shape}")
    if not (np.all(np.isfinite(r0)) and np.all(np.isfinite(v0))):
        raise InputError("initial states contain non-finite values")
    if not (isinstance(output_every, (int, np.integer)) and output_every >= 1):
        raise InputError(f"output_every = {output_every!r}; allowed: integer >= 1")
    n_steps, h = _n_steps(t_start, t_end, step)
    t_final = t_start + n_steps * h
    ephemeris.check_span(np.array([t_start, t_final]))

    n = r0.shape[0]
    n_out = n_steps // output_every + 1
    t_out = t_start + np.arange(n_out) * output_every * h
    out_r = np.empty((n, 3, n_out))
    out_v = np.empty((n, 3, n_out))
    out_r[:, :, 0] = r0
    out_v[:, :, 0] = v0
    y = np.ascontiguousarray(np.concatenate([r0, v0], axis=1))
    comp = np.zeros_like(y)
    gms = force_model.gms(ephemeris)
    const = force_model.kernel_args(ephemeris)
    if force_model.nmax and time_cache is None:
        force_model.earth_orientation.prepare(t_start, t_final)
    prepared = time_cache is None
    block = block_size(n)
    n_threads = numba.get_num_threads()
    col = 1
    chunk_steps = max(int(chunk_steps), 1)
    if isinstance(progress, (bool, type(None))):
        bar = Progress(n_steps, f"integrate {n} sat", enabled=progress)
    else:
        bar = progress
    pool = ThreadPoolExecutor(n_threads) if n_threads > 1 and n > block else None
    with bar if hasattr(bar, "__enter__") else _nullcontext(bar), pool or _nullcontext(None):
        for k0 in range(0, n_steps, chunk_steps):
            m = min(chunk_steps, n_steps - k0)
            key = (float(t_start), h, k0, m)
            quantities = None if time_cache is None else time_cache.get(key)
            if quantities is None:
                if not prepared and force_model.nmax:
                    force_model.earth_orientation.prepare(t_start, t_final)
                prepared = True
                quantities = force_model.time_quantities(stage_times(t_start, h, k0, m), ephemeris)
                if time_cache is not None:
                    time_cache[key] = quantities
            bodies, indirect, rot = quantities
            _advance(pool, n_threads, y, comp, (h, m, output_every, k0, bodies, gms, indirect, rot, _A, _B8,
                                                _STAGE_INDEX, _NPS, *const), block, out_r, out_v, col)
            col += (k0 + m) // output_every - k0 // output_every
            bar.update(m)
    return t_out, out_r, out_v


class _nullcontext:
    def __init__(self, obj):
        self.obj = obj

    def __enter__(self):
        return self.obj

    def __exit__(self, *exc):
        return False


def integrate(elements, years=None, span=None, step=3600.0, force_model=None, ephemeris=None, progress=None):
    """Integrate the constellation from its elements at t0 and return a :class:`Trajectory`.

    RKF7(8) with a fixed step (Fehlberg 1968; paper Sec. II A), in the geocentric equatorial frame.

    Parameters
    ----------
    elements : KeplerElements or str
        Elements, a preset name ("table1", "nominal", "optimized") or a JSON path (:func:`orbits.presets.load_elements`).
    years : float, optional
        Duration [Julian years]; default 5 (the mission). Negative integrates backward from t0.
    span : float, optional
        Duration [s], instead of ``years`` (give at most one).
    step : float
        Integration and sampling step [s], default 3600 (the paper's).
    force_model : orbits.forces.ForceModel, optional
        Default the paper's full model (EGM2008 8x8, Sun, Moon, planets and Pluto from DE421, 1PN).
    ephemeris : optional
        Default DE421 (:func:`orbits.ephemeris.load_ephemeris`).
    progress : optional
        A progress reporter (or True/False).

    Returns
    -------
    Trajectory
        ``t`` (N,) [s TDB from t0], ``position`` and ``velocity`` (n_sat, 3, N) [m, m/s], ``meta``.

    Examples
    --------
    Two days of the Table 1 constellation around a point-mass Earth: the arms stay near sqrt(3) x 1e5 km.

    >>> from orbits.forces import ForceModel
    >>> traj = integrate("table1", span=2 * 86400.0, force_model=ForceModel(degree=0, bodies=()))
    >>> from orbits.constellation import armlengths
    >>> traj.n_samples, traj.position.shape
    (49, (3, 3, 49))
    >>> bool(abs(armlengths(traj) / 1.7320508e8 - 1).max() < 0.01)
    True
    """
    el = elements if isinstance(elements, KeplerElements) else load_elements(elements)
    if years is not None and span is not None:
        raise InputError("give either years or span, not both")
    if span is None:
        years = 5.0 if years is None else years
        if isinstance(years, bool) or not isinstance(years, (int, float, np.floating)) or not np.isfinite(years) or years == 0:
            raise InputError(f"years = {years!r}; allowed: a finite nonzero number")
        span = float(years) * JULIAN_YEAR
    force_model = ForceModel() if force_model is None else force_model
    eph = load_ephemeris(ephemeris)
    r0, v0 = el.to_state()
    t, r, v = integrate_states(r0, v0, span, step, force_model, eph, progress=progress)
    meta = {
        "elements": el.to_dict(),
        "force_model": force_model.describe(),
        "ephemeris": eph.describe(),
        "integrator": "RKF7(8), Fehlberg 1968 NASA TR R-287, fixed step, 8th-order weights",
        "step_s": float(step),
        "n_steps": int(t.size - 1),
        "epoch": {"mjd_tdb": T0_MJD_TDB, "utc_like": "2034-05-22T12:00:00 TDB"},
        "time": "s TDB from epoch",
        "frame": "geocentric equatorial, ICRF-aligned (DE421 frame)",
        "package_version": __version__,
    }
    return Trajectory(t, r, v, meta)
