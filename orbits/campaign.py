"""Monte Carlo campaigns of orbit-injection errors: many perturbed constellations, each checked.

A campaign draws ``n`` members from an injection-error distribution about nominal elements (e.g. the
paper's Table 1), integrates them in batches with the block integrator (:func:`orbits.integrate.integrate_states`
integrates all satellites of a batch in one call), and checks every member against the stability
requirements (a)-(c) of Zhou et al. 2021, Sec. II (:func:`orbits.constellation.requirements_report`) and
its objective O of Eq. (7). The report gives pass fractions and the distributions of the worst armlength
change, breathing angle and range rate. A requirement whose window is longer than the span is *not
evaluated*: its ``pass_fraction`` is null (only ``fail_fraction``, the members already over the limit within
the span, is final), and so is ``all_passed_fraction``; ``evaluated_passed_fraction`` is the fraction that
passes every evaluated requirement.

Injection-error model (stated, not taken from the paper, which has none): every element of every satellite
is offset independently by a normal deviate, ``x_k = x_k,0 + sigma_x z``, ``z ~ N(0, 1)``, for x in
(a, e, i, Omega, omega, M); an element without a sigma is not perturbed. The eccentricity offset is
*signed* along the nominal periapsis direction: a draw with e < 0 is the same ellipse as
(|e|, omega + 180 deg, M + 180 deg), exactly (Kepler's equation E' = E + pi, M' = E' - e' sin E' = M + pi),
and is stored that way, so e = 0 nominal elements (Table 1's S2) are perturbed without bias.

Determinism: member i's deviates come from ``numpy.random.default_rng(SeedSequence(seed, spawn_key=(i,)))``,
the i-th child of ``SeedSequence(seed).spawn`` (a counter-based key, no shared stream), always 3 x 6 normal
deviates in the fixed order (S1..S3) x (a, e, i, Omega, omega, M). A member's draw therefore depends only
on (seed, i), never on the batch size, the worker count or the order in which batches run; and the
integrator treats satellites independently (one satellite's arithmetic does not depend on its batch), so
the whole report is the same for any batching or scheduler.

Parallelism is the caller's: :func:`run_campaign` takes a plain ``map``-like ``executor(func, items)``
(the builtin :func:`map` by default; the application layer passes a Dask client's map), so this module
never imports Dask.

>>> sigma = parse_sigma("a=10 m, e=1e-6, i=1e-5 deg")
>>> sigma["a"], sigma["e"], sigma["i"] == math.radians(1e-5)
(10.0, 1e-06, True)
>>> from orbits.presets import load_elements
>>> Campaign(load_elements("table1"), sigma, n=3).batches(2)
[[-1], [0, 1], [2]]
"""

import math
from dataclasses import dataclass, field

import numpy as np

from orbits.base.errors import InputError
from orbits.constants import JULIAN_YEAR
from orbits.elements import KeplerElements

FORMAT = "tianqin-tdi-orbit-campaign-1"
#: Resource bounds (issue 19). Members: at most 1e6 (1.07e6 worker-seconds for 5 years, ~300 worker-hours,
#: and a report of ~150 MB: ~150 bytes of JSON per member). Members per batch: at most 1024 (~6.3 MB per
#: member-5-yr at 1 h, so 6.4 GB per task at the top). Cost: :func:`estimate`.
MAX_MEMBERS = 1_000_000
MAX_BATCH = 1024
#: Measured cost (README, "Larger than one machine"): 1.07 worker-seconds per member of 5 years at a 1 h step,
#: a worker of ~0.6 GB at 32 members per batch, ~150 bytes of report per member.
WORKER_S_PER_MEMBER_5YR = 1.07
WORKER_GB_PER_32_MEMBERS_5YR = 0.6
REPORT_BYTES_PER_MEMBER = 150

#: Element names in draw order; the units each accepts in a --sigma spec, as factors to SI (m, -, rad).
ELEMENTS = ("a", "e", "i", "Omega", "omega", "M")
_LENGTH = {"m": 1.0, "km": 1.0e3}
_ANGLE = {"deg": math.pi / 180.0, "rad": 1.0, "arcsec": math.pi / (180.0 * 3600.0)}
UNITS = {"a": _LENGTH, "e": {"": 1.0}, "i": _ANGLE, "Omega": _ANGLE, "omega": _ANGLE, "M": _ANGLE}
SI_UNIT = {"a": "m", "e": "", "i": "rad", "Omega": "rad", "omega": "rad", "M": "rad"}

#: The per-member quantities a campaign records (name, requirement check index, unit).
QUANTITIES = (
    ("arm_change_km", 0, "km"),
    ("breathing_2yr_deg", 1, "deg"),
    ("breathing_5yr_deg", 2, "deg"),
    ("range_rate_2yr_m_s", 3, "m/s"),
    ("range_rate_5yr_m_s", 4, "m/s"),
)


def _unit_list(name):
    units = [u for u in UNITS[name] if u]
    return ", ".join(units) if units else "none (dimensionless)"


def parse_sigma(spec):
    """Injection-error standard deviations from ``"a=10 m, e=1e-6, i=1e-5 deg"`` -> {name: sigma [SI]}.

    Items are separated by commas; each is ``NAME=NUMBER [UNIT]`` with NAME one of a, e, i, Omega, omega, M
    (case-sensitive: Omega is the node, omega the argument of periapsis). Units: a in m or km; e none;
    i, Omega, omega, M in deg, rad or arcsec. Sigma must be finite and >= 0; each name at most once.
    Returned in m (a) and rad (angles). The text is parsed, never evaluated.
    """
    if not isinstance(spec, str) or not spec.strip():
        raise InputError(f"--sigma {spec!r}: expected items like 'a=10 m, e=1e-6, i=1e-5 deg'")
    out = {}
    for raw in spec.split(","):
        item = raw.strip()
        name, sep, rest = item.partition("=")
        name = name.strip()
        if not sep:
            raise InputError(f"--sigma item {item!r}: expected NAME=VALUE [UNIT] with NAME one of {', '.join(ELEMENTS)}")
        if name not in UNITS:
            raise InputError(f"--sigma item {item!r}: unknown element {name!r}; allowed: {', '.join(ELEMENTS)}")
        if name in out:
            raise InputError(f"--sigma: element {name!r} given twice")
        words = rest.split()
        if not words or len(words) > 2:
            raise InputError(f"--sigma item {item!r}: expected {name}=VALUE [UNIT] (units: {_unit_list(name)})")
        try:
            value = float(words[0])
        except ValueError:
            raise InputError(f"--sigma item {item!r}: {words[0]!r} is not a number") from None
        if not math.isfinite(value) or value < 0:
            raise InputError(f"--sigma item {item!r}: sigma must be a finite number >= 0")
        unit = words[1] if len(words) == 2 else ""
        if unit not in UNITS[name]:
            if unit == "":
                raise InputError(f"--sigma item {item!r}: {name} needs a unit: {_unit_list(name)}")
            raise InputError(f"--sigma item {item!r}: unit {unit!r} not allowed for {name}; allowed: {_unit_list(name)}")
        out[name] = value * UNITS[name][unit]
    return out


def sigma_vector(sigma):
    """The (6,) sigma array in draw order (a [m], e, i, Omega, omega, M [rad]); absent elements are 0."""
    for name in sigma:
        if name not in UNITS:
            raise InputError(f"sigma for unknown element {name!r}; allowed: {', '.join(ELEMENTS)}")
    return np.array([float(sigma.get(name, 0.0)) for name in ELEMENTS])


def member_deviates(seed, index):
    """The standard normal deviates (3 satellites, 6 elements) of member ``index`` of campaign ``seed``.

    Keyed by (seed, index): ``SeedSequence(seed, spawn_key=(index,))``, identical to
    ``SeedSequence(seed).spawn(index + 1)[index]``.
    """
    rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(int(index),)))
    return rng.standard_normal((3, 6))


def perturbed_elements(nominal, sigma, deviates):
    """Nominal elements offset by ``sigma (6,) x deviates (n_sat, 6)`` (module docstring: the model)."""
    d = np.asarray(deviates, dtype=float) * np.asarray(sigma, dtype=float)[None, :]
    e = nominal.e + d[:, 1]
    flip = e < 0.0
    e = np.abs(e)
    half_turn = np.where(flip, math.pi, 0.0)
    return KeplerElements(
        a=nominal.a + d[:, 0],
        e=e,
        i=nominal.i + d[:, 2],
        Omega=nominal.Omega + d[:, 3],
        omega=np.mod(nominal.omega + d[:, 4] + half_turn, 2.0 * math.pi),
        M=np.mod(nominal.M + d[:, 5] + half_turn, 2.0 * math.pi),
        gm=nominal.gm,
    )


@dataclass(frozen=True)
class Campaign:
    """What a campaign is: nominal elements, the sigma of each element, the number of members, span, seed.

    elements : KeplerElements of the 3 satellites; sigma : {name: sigma [m or rad or -]} (see
    :func:`parse_sigma`); n : members; years : span of each integration [Julian yr]; step : integration and
    sampling step [s] (the paper's 1 h); seed : non-negative integer; force_model : an
    :class:`orbits.forces.ForceModel` or None for the paper's full model.
    """

    elements: KeplerElements
    sigma: dict
    n: int
    years: float = 5.0
    step: float = 3600.0
    seed: int = 1
    force_model: object = None
    sigma_vec: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if self.elements.n_sat != 3:
            raise InputError(f"a campaign needs 3 satellites, the elements have {self.elements.n_sat}")
        object.__setattr__(self, "sigma_vec", sigma_vector(self.sigma))
        if isinstance(self.n, bool) or not isinstance(self.n, (int, np.integer)) or self.n < 1:
            raise InputError(f"--n {self.n!r}: the number of members must be a positive integer")
        if self.n > MAX_MEMBERS:
            raise InputError(f"--n {self.n}; allowed: 1 to {MAX_MEMBERS:,} members (a larger campaign is several "
                             "runs with different --seed)")
        for name, value in (("years", self.years), ("step", self.step)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise InputError(f"--{name} {value!r}: must be a positive number")
        from orbits.base import validate

        validate.check_number(self.years, "--years", *validate.YEARS, lo_open=True)
        validate.check_number(self.step, "--step", *validate.STEP_S)
        span = self.years * JULIAN_YEAR
        if self.step > span or span / self.step > validate.MAX_SAMPLES:
            raise InputError(f"--years {self.years:g} at --step {self.step:g} s gives {span / self.step:.3g} samples; "
                             f"allowed: 1 to {validate.MAX_SAMPLES} (raise --step or shorten --years)")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise InputError(f"--seed {self.seed!r}: must be a non-negative integer")

    def member(self, index):
        """KeplerElements of member ``index`` (0-based); index -1 is the nominal constellation."""
        if index == -1:
            return self.elements
        return perturbed_elements(self.elements, self.sigma_vec, member_deviates(self.seed, index))

    def batches(self, batch):
        """Member index lists of at most ``batch`` members, in order, the nominal (-1) first in its own."""
        if isinstance(batch, bool) or not isinstance(batch, (int, np.integer)) or batch < 1:
            raise InputError(f"--batch {batch!r}: must be a positive integer")
        if batch > MAX_BATCH:
            raise InputError(f"--batch {batch}; allowed: 1 to {MAX_BATCH} members per task (memory: ~6.3 MB per "
                             "member-5-yr)")
        out = [[-1]]
        out += [list(range(k, min(k + batch, self.n))) for k in range(0, self.n, batch)]
        return out

    def describe(self):
        """JSON-ready settings (the report's ``campaign`` section)."""
        fm = self.force_model
        if fm is None:
            from orbits.forces import ForceModel

            fm = ForceModel()
        return {
            "elements": self.elements.to_dict(),
            "sigma": {name: {"value": float(self.sigma.get(name, 0.0)), "unit": SI_UNIT[name] or "1"}
                      for name in ELEMENTS},
            "distribution": "independent normal offsets per element and satellite; signed e along the nominal "
                            "periapsis (e < 0 stored as |e|, omega + 180 deg, M + 180 deg)",
            "draw": "member i: numpy default_rng(SeedSequence(seed, spawn_key=(i,))).standard_normal((3, 6)), "
                    "columns a, e, i, Omega, omega, M",
            "n": int(self.n),
            "years": float(self.years),
            "step_s": float(self.step),
            "seed": int(self.seed),
            "force_model": fm.describe(),
            "integrator": "RKF7(8), Fehlberg 1968 NASA TR R-287, fixed step, 8th-order weights",
        }


def evaluate_members(campaign, indices, threads=None):
    """Integrate and check the members ``indices`` of ``campaign`` in one batched integration.

    threads : numba threads for this call (None: numba's default); a Dask worker passes 1 so that the
        workers, not the threads inside one, share the cores.
    Returns a dict of arrays over the members: ``index``, the five requirement extremes |.| of
    :data:`QUANTITIES` (worst over arms or satellites, in km, deg, m/s), ``objective_km2`` (Eq. 7),
    ``passed`` (n, 5) per check, ``covered`` (5,) and ``all_passed``.
    """
    from orbits.constellation import requirements_report
    from orbits.integrate import integrate_states
    from orbits.trajectory import Trajectory

    indices = [int(i) for i in indices]
    els = [campaign.member(i) for i in indices]
    states = [el.to_state() for el in els]
    r0 = np.concatenate([s[0] for s in states])
    v0 = np.concatenate([s[1] for s in states])
    if threads is not None:
        import numba

        previous = numba.get_num_threads()
        numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    try:
        t, r, v = integrate_states(r0, v0, campaign.years * JULIAN_YEAR, campaign.step, campaign.force_model,
                                   progress=False, time_cache=_time_cache(campaign))
    finally:
        if threads is not None:
            numba.set_num_threads(previous)
    m = len(indices)
    out = {"index": np.array(indices, dtype=np.int64), "objective_km2": np.empty(m),
           "passed": np.zeros((m, len(QUANTITIES)), dtype=bool), "all_passed": np.zeros(m, dtype=bool)}
    for name, _, _ in QUANTITIES:
        out[name] = np.empty(m)
    covered = None
    for p in range(m):
        rep = requirements_report(Trajectory(t, r[3 * p:3 * p + 3], v[3 * p:3 * p + 3]))
        checks = rep["checks"]
        for q, (name, k, _) in enumerate(QUANTITIES):
            out[name][p] = abs(checks[k]["extreme"])
            out["passed"][p, q] = checks[k]["passed"]
        out["objective_km2"][p] = rep["objective_km2"]
        out["all_passed"][p] = rep["all_passed"]
        covered = np.array([c["covered"] for c in checks], dtype=bool)
    out["covered"] = covered
    return out


_TIME_CACHE = {"key": None, "cache": None}


def _time_cache(campaign):
    """This process's cache of the integrator's time-only quantities for the campaign's span and force model
    (one campaign at a time): every batch integrates over the same stage times, so they are computed once
    per process instead of once per batch (for small batches they cost as much as the satellites)."""
    fm = campaign.force_model
    key = (campaign.years, campaign.step, repr(None if fm is None else sorted(fm.describe().items())))
    if _TIME_CACHE["key"] != key:
        _TIME_CACHE.update(key=key, cache={})
    return _TIME_CACHE["cache"]


def _task(args):
    """One executor task: (campaign, indices, threads) -> :func:`evaluate_members` (module-level: picklable)."""
    campaign, indices, threads = args
    return evaluate_members(campaign, indices, threads)


def estimate(campaign, batch=32, workers=1):
    """The cost of ``campaign`` from the measured figures above: a dict with ``worker_s`` [worker-seconds],
    ``wall_s`` [s] on ``workers`` workers, ``worker_gb`` [GB per worker] and ``report_mb`` [MB]."""
    scale = (campaign.years / 5.0) * (3600.0 / campaign.step)  # samples per member relative to 5 yr at 1 h
    worker_s = campaign.n * WORKER_S_PER_MEMBER_5YR * scale
    return {"worker_s": worker_s, "wall_s": worker_s / max(1, workers),
            "worker_gb": WORKER_GB_PER_32_MEMBERS_5YR * min(batch, campaign.n) / 32.0 * scale,
            "report_mb": campaign.n * REPORT_BYTES_PER_MEMBER / 1e6}


def run_campaign(campaign, batch=32, executor=map, threads=None, progress=None, bins=40):
    """Run every member of ``campaign`` through ``executor`` in batches; return the report (a JSON-ready dict).

    Parameters
    ----------
    campaign : Campaign
        The nominal elements, the sigma of each element, the number of members, span and seed.
    batch : int
        Members per integration call (the unit of work a worker gets; memory ~ 6.3 MB per member for
        5 years at 1 h).
    executor : callable
        ``executor(func, items)`` -> results in the order of items, like the builtin :func:`map` (default,
        in-process) or a Dask client's map (``lambda f, xs: client.gather(client.map(f, list(xs)))``).
    threads : int, optional
        Numba threads per task (see :func:`evaluate_members`).
    progress : object, optional
        Anything with ``update(n)`` (members done).

    Returns
    -------
    dict
        The report (JSON-ready), identical for any batch, executor and threads (module docstring).
    """
    tasks = [(campaign, idx, threads) for idx in campaign.batches(batch)]
    results = []
    for res in executor(_task, tasks):
        results.append(res)
        if progress is not None:
            progress.update(int(res["index"].size))
    nominal, members = results[0], results[1:]
    merged = {key: np.concatenate([res[key] for res in members]) for key in members[0] if key != "covered"}
    if not np.array_equal(merged["index"], np.arange(campaign.n)):
        raise RuntimeError("the executor returned the batches out of order or incomplete")
    return build_report(campaign, nominal, merged, members[0]["covered"], bins)


def summary(values, bins=40, limit=None):
    """Distribution of one quantity: min, percentiles 5/50/95, max, mean, std and a histogram."""
    x = np.asarray(values, dtype=float)
    counts, edges = np.histogram(x, bins=bins)
    out = {"min": float(x.min()), "p05": float(np.percentile(x, 5)), "median": float(np.median(x)),
           "p95": float(np.percentile(x, 95)), "max": float(x.max()), "mean": float(x.mean()),
           "std": float(x.std()), "histogram": {"edges": edges.tolist(), "counts": counts.tolist()}}
    if limit is not None:
        out["limit"] = float(limit)
        out["fraction_below_limit"] = float(np.mean(x < limit))
    return out


def build_report(campaign, nominal, members, covered, bins=40):
    """The campaign report from the nominal's and the members' :func:`evaluate_members` arrays."""
    from orbits.constellation import ARM_VARIATION_LIMIT, BREATHING_LIMITS, RANGE_RATE_LIMITS

    limits = [ARM_VARIATION_LIMIT / 1e3, math.degrees(BREATHING_LIMITS[0][1]), math.degrees(BREATHING_LIMITS[1][1]),
              RANGE_RATE_LIMITS[0][1], RANGE_RATE_LIMITS[1][1]]
    names = ["(a) armlength variation, 5 yr", "(b) breathing angle, 2 yr", "(b) breathing angle, 5 yr",
             "(c) range rate, 2 yr", "(c) range rate, 5 yr"]
    O0 = float(nominal["objective_km2"][0])
    checks = []
    for q, (key, _, unit) in enumerate(QUANTITIES):
        # a window longer than the span: a member over the limit within the span has failed for good, one
        # below it is not evaluated (the rest of the window may still break it), so no pass fraction is stated
        failed = float(np.mean(~members["passed"][:, q]))
        checks.append({"name": names[q], "quantity": key, "unit": unit, "limit": limits[q],
                       "covered": bool(covered[q]), "status": "evaluated" if covered[q] else "not evaluated",
                       "pass_fraction": float(np.mean(members["passed"][:, q])) if covered[q] else None,
                       "fail_fraction": failed,
                       "nominal": float(nominal[key][0]), "nominal_passed": bool(nominal["passed"][0, q])})
    evaluated = np.asarray(covered, dtype=bool)
    evaluated_passed = np.all(members["passed"][:, evaluated], axis=1) if evaluated.any() else None
    distributions = {key: summary(members[key], bins, limits[q]) for q, (key, _, _) in enumerate(QUANTITIES)}
    distributions["objective_km2"] = summary(members["objective_km2"], bins)
    distributions["objective_ratio"] = summary(members["objective_km2"] / O0, bins)
    return {
        "format": FORMAT,
        "campaign": campaign.describe(),
        "nominal": {"objective_km2": O0, "all_passed": bool(nominal["all_passed"][0]),
                    **{key: float(nominal[key][0]) for key, _, _ in QUANTITIES}},
        "checks": checks,
        "all_passed_fraction": float(np.mean(members["all_passed"])) if np.all(covered) else None,
        "all_covered": bool(np.all(covered)),
        "evaluated_passed_fraction": None if evaluated_passed is None else float(np.mean(evaluated_passed)),
        "objective_eq7": {"nominal_km2": O0,
                          "fraction_not_above_nominal": float(np.mean(members["objective_km2"] <= O0))},
        "distributions": distributions,
        "members": {key: members[key].tolist() for key in ("objective_km2", *(k for k, _, _ in QUANTITIES))}
        | {"all_passed": members["all_passed"].astype(int).tolist()},
    }
