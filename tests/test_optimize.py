"""Particle swarm optimisation: standard functions, bounds, reproducibility, kill-and-resume, polish,
and the batched constellation objective (with a two-body stand-in for the integrator)."""

import json

import numpy as np
import pytest

from orbits import constellation as cst
from orbits import optimize as opt
from orbits.base.errors import InputError
from orbits.presets import preset
from orbits.trajectory import Trajectory


def test_sphere_9d_converges():
    lo, hi = [-3.0] * 9, [7.0] * 9  # optimum off the box centre
    res = opt.pso(opt.sphere, lo, hi, opt.PSOSettings(n_particles=40, n_iterations=400, seed=3))
    assert res.best_f < 1e-15
    np.testing.assert_allclose(res.best_x, 0.0, atol=1e-7)
    assert res.n_evaluations == 40 * 400 and len(res.history) == 400
    assert all(b <= a for a, b in zip(res.history, res.history[1:]))  # the best never gets worse


def test_rastrigin_9d_reaches_known_tolerance():
    """gbest PSO on 9-D Rastrigin ends in a lattice local minimum with a few unit-cost coordinates off.

    Tolerance: f_best < 8 (at most ~7 coordinates one lattice step from 0, each costing ~0.995) with
    every coordinate converged to a stationary point of the 1-D term, d/dx (x^2 - 10 cos 2 pi x) =
    2 x + 20 pi sin 2 pi x = 0 (the local minima sit near, not on, the integers: 0.99496, 1.98991, ...).
    """
    lo, hi = [-5.12] * 9, [5.12] * 9
    finals = []
    for seed in range(5):
        res = opt.pso(opt.rastrigin, lo, hi, opt.PSOSettings(n_particles=40, n_iterations=500, seed=seed))
        finals.append(res.best_f)
        assert res.best_f < 8.0
        x = res.best_x
        np.testing.assert_allclose(2 * x + 20 * np.pi * np.sin(2 * np.pi * x), 0.0, atol=1e-2)
        # the local minimum near integer m costs ~ 0.995 m^2 (f1(0.99496) = 0.99496, f1(1.98991) = 3.9798)
        m2 = float(np.sum(np.round(x) ** 2))
        assert res.best_f == pytest.approx(0.995 * m2, rel=0.01, abs=1e-6)
    assert np.median(finals) < 5.0
    # and far better than random search with the same budget (20000 points)
    rnd = np.random.default_rng(0).uniform(-5.12, 5.12, (20000, 9))
    assert max(finals) < 0.5 * np.min(opt.rastrigin(rnd))


@pytest.mark.parametrize("boundary", ["absorb", "reflect"])
def test_bounds_never_violated(boundary):
    lo, hi = np.array([1.0, -2.0, 10.0]), np.array([2.0, -1.0, 10.5])
    seen = []

    def linear(X):  # minimum at the lower corner, so particles press against the walls
        seen.append(X.copy())
        return X.sum(axis=1)

    res = opt.pso(linear, lo, hi, opt.PSOSettings(n_particles=15, n_iterations=60, seed=2, vmax=1.0,
                                                   boundary=boundary))
    X = np.concatenate(seen)
    assert X.shape == (15 * 60, 3)
    assert np.all(X >= lo) and np.all(X <= hi)
    if boundary == "absorb":
        np.testing.assert_array_equal(res.best_x, lo)  # absorbing walls reach the corner exactly
    else:
        np.testing.assert_allclose(res.best_x, lo, atol=1e-2)


def test_seeded_runs_are_reproducible():
    s = opt.PSOSettings(n_particles=12, n_iterations=30, seed=7)
    a = opt.pso(opt.rastrigin, [-5.12] * 4, [5.12] * 4, s)
    b = opt.pso(opt.rastrigin, [-5.12] * 4, [5.12] * 4, s)
    c = opt.pso(opt.rastrigin, [-5.12] * 4, [5.12] * 4, opt.PSOSettings(n_particles=12, n_iterations=30, seed=8))
    np.testing.assert_array_equal(a.best_x, b.best_x)
    assert a.history == b.history
    assert a.history != c.history


class Killer:
    """Objective that dies (like a killed process) on call number ``die_at``."""

    def __init__(self, func, die_at):
        self.func, self.die_at, self.calls = func, die_at, 0

    def __call__(self, X):
        self.calls += 1
        if self.calls == self.die_at:
            raise KeyboardInterrupt
        return self.func(X)


@pytest.mark.parametrize("k", [1, 7, 24])
def test_kill_after_k_iterations_and_resume_is_identical(tmp_path, k):
    s = opt.PSOSettings(n_particles=10, n_iterations=25, seed=11)
    lo, hi = [-5.12] * 9, [5.12] * 9
    full = opt.pso(opt.rastrigin, lo, hi, s, checkpoint=tmp_path / "full.json")
    ck = tmp_path / "ck.json"
    with pytest.raises(KeyboardInterrupt):
        opt.pso(Killer(opt.rastrigin, k + 1), lo, hi, s, checkpoint=ck)
    assert json.loads(ck.read_text())["state"]["iteration"] == k
    again = opt.pso(opt.rastrigin, lo, hi, s, checkpoint=ck, resume=True)
    assert again.resumed_from == k
    np.testing.assert_array_equal(again.best_x, full.best_x)
    assert again.best_f == full.best_f and again.history == full.history
    for key in ("u", "v", "pbest_u", "pbest_f"):
        np.testing.assert_array_equal(again.state[key], full.state[key])
    assert json.loads(ck.read_text())["rng"] == json.loads((tmp_path / "full.json").read_text())["rng"]
    # resuming a finished run gives the result again without evaluating anything
    done = opt.pso(Killer(opt.rastrigin, 1), lo, hi, s, checkpoint=ck, resume=True)
    assert done.history == full.history


def test_resume_refuses_other_settings_or_missing_file(tmp_path):
    ck = tmp_path / "ck.json"
    opt.pso(opt.sphere, [0.0], [1.0], opt.PSOSettings(n_particles=3, n_iterations=2, seed=1), checkpoint=ck)
    with pytest.raises(InputError, match="settings"):
        opt.pso(opt.sphere, [0.0], [1.0], opt.PSOSettings(n_particles=3, n_iterations=2, seed=2), checkpoint=ck,
                resume=True)
    with pytest.raises(InputError, match="bounds"):
        opt.pso(opt.sphere, [0.0], [2.0], opt.PSOSettings(n_particles=3, n_iterations=2, seed=1), checkpoint=ck,
                resume=True)
    with pytest.raises(InputError, match="does not exist"):
        opt.pso(opt.sphere, [0.0], [1.0], checkpoint=tmp_path / "none.json", resume=True)
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(InputError, match="not a PSO checkpoint"):
        opt.read_checkpoint(tmp_path / "bad.json")


def test_bad_settings_and_bounds():
    with pytest.raises(InputError, match="particles"):
        opt.PSOSettings(n_particles=0)
    with pytest.raises(InputError, match="iterations"):
        opt.PSOSettings(n_iterations=0)
    with pytest.raises(InputError, match="reversed"):
        opt.check_bounds([0.0, 2.0], [1.0, 1.0])
    with pytest.raises(InputError, match="boundary"):
        opt.PSOSettings(boundary="wrap")


def test_nan_objective_never_becomes_best():
    res = opt.pso(lambda X: np.where(X[:, 0] < 0.5, np.nan, X[:, 0]), [0.0], [1.0],
                  opt.PSOSettings(n_particles=8, n_iterations=20, seed=1))
    assert 0.5 <= res.best_x[0] and res.best_f == res.best_x[0]


def test_polish_improves_and_reports_when_it_does_not():
    lo, hi = [-3.0] * 4, [7.0] * 4
    out = opt.polish(opt.sphere, [1.0, -1.0, 2.0, 0.5], lo, hi, max_evaluations=2000)
    assert out["improved"] and out["f"] < 1e-8 and out["f0"] == pytest.approx(6.25)
    at_min = opt.polish(opt.sphere, np.zeros(4), lo, hi, max_evaluations=200)
    assert not at_min["improved"] and at_min["f"] == 0.0
    np.testing.assert_array_equal(at_min["x"], 0.0)
    powell = opt.polish(opt.sphere, [1.0, -1.0, 2.0, 0.5], lo, hi, method="Powell", max_evaluations=2000)
    assert powell["improved"] and powell["f"] < 1e-8


def test_polish_with_swarm_scale_refines_a_narrow_valley():
    """A valley 1e-5 wide (unit box): the swarm's spread sets the polish steps, which then improve on PSO."""
    def valley(X):
        u = (X - 0.3) / 1.0
        return (1e5 * (u[:, 0] - u[:, 1])) ** 2 + (u[:, 0] + u[:, 1] - 0.2) ** 2 + np.sum(u[:, 2:] ** 2, axis=1)

    lo, hi = [0.0] * 4, [1.0] * 4
    res = opt.pso(valley, lo, hi, opt.PSOSettings(n_particles=20, n_iterations=40, seed=4))
    scale = opt.swarm_scale(res)
    assert scale.shape == (4,) and np.all(scale <= 0.05) and np.all(scale >= 1e-7)
    out = opt.polish(valley, res.best_x, lo, hi, max_evaluations=400, f0=res.best_f, scale=scale)
    assert out["improved"] and out["f"] < res.best_f
    assert np.all(out["x"] >= 0.0) and np.all(out["x"] <= 1.0)


# ------------------------------------------------------------------ the batched constellation objective

def two_body(r0, v0, t_end, step, force_model):
    """Stand-in for integrate_states: exact Kepler motion of each satellite (no perturbations)."""
    from orbits.elements import KeplerElements

    el = KeplerElements.from_state(r0, v0)
    t = np.arange(0.0, t_end + 0.5 * step, step)
    states = [el.to_state(dt=tk) for tk in t]
    r = np.stack([s[0] for s in states], axis=-1)  # (n, 3, N)
    v = np.stack([s[1] for s in states], axis=-1)
    return t, r, v


def test_constellation_objective_batches_like_single_evaluations():
    obj = opt.ConstellationObjective(years=0.02, step=3600.0, integrator=two_body)
    x_table = opt.vector_from_elements(preset("table1"))
    x_nom = opt.vector_from_elements(preset("nominal"))
    x_mid = 0.5 * (opt.PAPER_LOWER + opt.PAPER_UPPER)
    batch = obj(np.stack([x_table, x_nom, x_mid]))
    singles = [obj(x[None, :])[0] for x in (x_table, x_nom, x_mid)]
    np.testing.assert_allclose(batch, singles, rtol=1e-12)
    assert obj.n_calls == 4
    # nominal: equal circular orbits in one plane, a rigid rotating triangle -> O ~ 0
    assert batch[1] < 1e-12 * batch[0]
    # and O agrees with the Trajectory-based definition of orbits.constellation
    traj = obj.trajectory(x_table)
    assert isinstance(traj, Trajectory) and traj.n_sat == 3
    assert batch[0] == pytest.approx(cst.objective(traj), rel=1e-12)
    np.testing.assert_allclose(opt.vector_from_elements(opt.elements_from_vector(x_table)), x_table, rtol=1e-15)


def test_elements_document_reads_back_as_elements(tmp_path):
    from orbits.presets import load_elements

    x = opt.vector_from_elements(preset("table1"))
    obj = opt.ConstellationObjective(years=0.01, integrator=two_body)
    traj = obj.trajectory(x)
    doc = opt.elements_document(x, cst.objective(traj), cst.requirements_report(traj), opt.PSOSettings(seed=5))
    path = tmp_path / "el.json"
    path.write_text(json.dumps(doc))
    back = load_elements(str(path))
    np.testing.assert_allclose(opt.vector_from_elements(back), x, rtol=1e-15)
    np.testing.assert_allclose(back.M, preset("table1").M, rtol=1e-15)
    assert doc["seed"] == 5 and doc["O_km2"] > 0 and "checks" in doc["requirements"]


def test_objective_rejects_bad_span():
    with pytest.raises(InputError, match="positive number of years"):
        opt.ConstellationObjective(years=-1.0)


def test_penalty_ranks_requirement_breakers_lower():
    """penalty > 0 multiplies O by 1 + penalty x (relative excess over the limits); 0 keeps Eq. (7)."""
    x_table = opt.vector_from_elements(preset("table1"))
    x_bad = x_table.copy()
    x_bad[3] += 50.0  # S2 50 km higher: drifts away, breaks the armlength requirement within weeks
    plain = opt.ConstellationObjective(years=0.1, integrator=two_body)
    pen = opt.ConstellationObjective(years=0.1, integrator=two_body, penalty=10.0)
    X = np.stack([x_table, x_bad])
    f0, f1 = plain(X), pen(X)
    t, r, v = pen.integrate(X)
    excess = [opt.requirement_excess(t, r[p], v[p]) for p in range(2)]
    assert excess[1] > 0
    np.testing.assert_allclose(f1, f0 * (1 + 10.0 * np.array(excess)), rtol=1e-12)
    assert "penalty" in pen.describe() and "penalty" not in plain.describe()
    with pytest.raises(InputError, match="penalty"):
        opt.ConstellationObjective(penalty=-1.0)
