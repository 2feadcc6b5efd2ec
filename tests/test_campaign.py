"""Orbit-injection campaigns (issue 14): the --sigma parser, keyed draws, the exact e < 0 mapping, and that a
report depends only on the campaign, not on the batch size or where the batches run (a Dask LocalCluster of
2 workers gives the serial run's report byte for byte)."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from orbits.base.errors import InputError
from orbits.campaign import Campaign, member_deviates, parse_sigma, perturbed_elements, run_campaign, sigma_vector
from orbits.elements import KeplerElements
from orbits.forces import ForceModel
from orbits.presets import load_elements

SIGMA = "a=10 m, e=1e-6, i=1e-5 deg, Omega=2 arcsec, omega=0.01 rad, M=1e-5 deg"
# a light model and a short span keep the tests fast; the logic under test does not depend on either
LIGHT = ForceModel(degree=2, bodies=("sun", "moon"), relativity=False)


def _campaign(n=5, seed=1, years=0.01):
    return Campaign(load_elements("table1"), parse_sigma(SIGMA), n=n, years=years, seed=seed, force_model=LIGHT)


def test_parse_sigma_units():
    s = parse_sigma(SIGMA)
    assert s["a"] == 10.0 and s["e"] == 1e-6
    assert s["i"] == pytest.approx(math.radians(1e-5), rel=1e-15)
    assert s["Omega"] == pytest.approx(math.radians(2 / 3600), rel=1e-15)
    assert s["omega"] == 0.01 and s["M"] == pytest.approx(math.radians(1e-5), rel=1e-15)
    assert parse_sigma("a=0.01 km")["a"] == pytest.approx(10.0, rel=1e-15)
    assert sigma_vector(parse_sigma("i=1 rad")).tolist() == [0, 0, 1, 0, 0, 0]


@pytest.mark.parametrize("spec, match", [
    ("a=10", "a needs a unit: m, km"),
    ("a=10 furlong", "unit 'furlong' not allowed for a"),
    ("e=1e-6 deg", "unit 'deg' not allowed for e"),
    ("x=1 m", "unknown element 'x'"),
    ("OMEGA=1 deg", "unknown element 'OMEGA'"),
    ("a=10 m, a=5 m", "given twice"),
    ("a=-1 m", ">= 0"),
    ("a=nan m", ">= 0"),
    ("a=__import__('os') m", "is not a number"),
    ("a 10 m", "expected NAME=VALUE"),
    ("a=10 m, ...", "expected NAME=VALUE"),
    ("", "expected items"),
    ("i=1 deg extra", "expected i=VALUE"),
])
def test_parse_sigma_rejects(spec, match):
    with pytest.raises(InputError, match=match):
        parse_sigma(spec)


def test_draw_is_keyed_by_seed_and_index():
    """Member i's deviates are SeedSequence(seed).spawn's i-th child, whatever else is drawn."""
    child = np.random.SeedSequence(7).spawn(4)[3]
    assert np.array_equal(member_deviates(7, 3), np.random.default_rng(child).standard_normal((3, 6)))
    assert not np.array_equal(member_deviates(7, 3), member_deviates(8, 3))
    assert not np.array_equal(member_deviates(7, 3), member_deviates(7, 2))


def test_negative_eccentricity_is_the_same_orbit():
    """e < 0 is stored as (|e|, omega + pi, M + pi): the Cartesian state equals the signed-e Kepler orbit."""
    nominal = KeplerElements.constellation([1e8] * 3, [94.7] * 3, [0.0, 1e-6, 3e-4])
    dev = np.zeros((3, 6))
    dev[:, 1] = [-2.0, -3.0, 1.0]  # e -> -2e-6, -2e-6, 3.01e-4 with sigma_e = 1e-6
    el = perturbed_elements(nominal, np.array([0, 1e-6, 0, 0, 0, 0]), dev)
    assert np.allclose(el.e, [2e-6, 2e-6, 3.01e-4], rtol=0, atol=1e-20)
    # the signed-e orbit, from Kepler's equation with e < 0 directly (Eqs. 1-3 hold for any |e| < 1)
    signed = KeplerElements.__new__(KeplerElements)
    for name, value in (("a", nominal.a), ("e", np.array([-2e-6, -2e-6, 3.01e-4])), ("i", nominal.i),
                        ("Omega", nominal.Omega), ("omega", nominal.omega), ("M", nominal.M)):
        object.__setattr__(signed, name, value)
    object.__setattr__(signed, "gm", nominal.gm)
    for dt in (0.0, 12345.0):
        r1, v1 = el.to_state(dt=dt)
        r2, v2 = KeplerElements.to_state(signed, dt=dt)
        # an identity, evaluated in floating point (sin and cos of angles shifted by pi): a few ulp of |r|, |v|
        eps = np.finfo(float).eps
        assert np.all(np.abs(r1 - r2) <= 8 * eps * np.linalg.norm(r2, axis=1)[:, None])
        assert np.all(np.abs(v1 - v2) <= 8 * eps * np.linalg.norm(v2, axis=1)[:, None])


def test_zero_sigma_members_are_the_nominal():
    c = Campaign(load_elements("table1"), {}, n=2, years=0.01)
    for i in (0, 1):
        el = c.member(i)
        assert np.array_equal(el.a, c.elements.a) and np.array_equal(el.e, c.elements.e)


def test_report_independent_of_batch_and_same_seed_same_report():
    c = _campaign(n=3)  # batches of 1, of 2 (one short batch) and of all: the same bytes
    reports = [json.dumps(run_campaign(c, batch=b)) for b in (1, 2, 3)]
    assert reports[0] == reports[1] == reports[2]
    assert json.dumps(run_campaign(c, batch=2, threads=1)) == reports[0]
    other = json.dumps(run_campaign(_campaign(n=3, seed=2), batch=3))
    assert other != reports[0]
    rep = json.loads(reports[0])
    assert len(rep["members"]["arm_change_km"]) == 3 and rep["campaign"]["n"] == 3
    # 0.01 yr covers no window: nothing is evaluated, no pass fraction is stated (issue 20: "not evaluated")
    assert not rep["all_covered"] and rep["all_passed_fraction"] is None and rep["evaluated_passed_fraction"] is None
    for check in rep["checks"]:
        assert check["pass_fraction"] is None and check["covered"] is False and check["status"] == "not evaluated"
        assert 0.0 <= check["fail_fraction"] <= 1.0


def test_members_equal_single_integrations():
    """Member figures equal an independent run: integrate that member's elements alone and check them."""
    from orbits.constants import JULIAN_YEAR
    from orbits.constellation import requirements_report
    from orbits.integrate import integrate_states
    from orbits.trajectory import Trajectory

    c = _campaign(n=3)
    rep = run_campaign(c, batch=3)
    r0, v0 = c.member(2).to_state()
    t, r, v = integrate_states(r0, v0, c.years * JULIAN_YEAR, c.step, LIGHT, progress=False)
    alone = requirements_report(Trajectory(t, r, v))
    assert rep["members"]["objective_km2"][2] == alone["objective_km2"]
    assert rep["members"]["arm_change_km"][2] == abs(alone["checks"][0]["extreme"])


def test_local_cluster_equals_serial():
    """A dask.distributed LocalCluster of 2 workers (in-process threads, for CI speed) gives the same report."""
    pytest.importorskip("distributed")
    from tdialgebra.cli.scheduler import open_executor

    c = _campaign(n=4)
    serial = json.dumps(run_campaign(c, batch=4))
    with open_executor("threads", 2) as ex:
        assert ex.n_workers == 2
        parallel = json.dumps(run_campaign(c, batch=1, executor=ex.map, threads=ex.task_threads))
    assert parallel == serial


def test_cli_campaign_local_cluster_processes_bytes_equal(tmp_path):
    """The command with --workers 2 (LocalCluster of 2 worker processes) writes the serial run's bytes."""
    pytest.importorskip("distributed")
    base = [sys.executable, "-m", "tdialgebra.cli", "orbit", "campaign", "--sigma", "a=10 m, e=1e-6, i=1e-5 deg",
            "--n", "3", "--years", "0.005", "--force-model", "degree=2,bodies=sun+moon,relativity=off"]
    a = subprocess.run(base + ["-o", str(tmp_path / "a.json"), "--plot", str(tmp_path / "a.png")],
                       capture_output=True, text=True)
    assert a.returncode == 0, a.stderr
    b = subprocess.run(base + ["--batch", "1", "--workers", "2", "-o", str(tmp_path / "b.json")],
                       capture_output=True, text=True)
    assert b.returncode == 0, b.stderr
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()
    assert (tmp_path / "a.png").stat().st_size > 1000


def test_cli_bad_sigma_is_one_line(tmp_path):
    out = subprocess.run([sys.executable, "-m", "tdialgebra.cli", "orbit", "campaign", "--sigma", "a=10 parsec",
                          "--n", "2", "-o", str(tmp_path / "x.json")], capture_output=True, text=True)
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "parsec" in out.stderr
    assert not (tmp_path / "x.json").exists()


@pytest.mark.parametrize("scheduler, workers, match", [
    ("fast", None, "allowed: threads, processes"),
    ("tcp://host", None, "tcp://HOST:PORT"),
    ("tcp://localhost:8786", 2, "cannot be combined"),
    (None, 0, "positive integer"),
])
def test_scheduler_options_rejected(scheduler, workers, match):
    from tdialgebra.cli.scheduler import open_executor

    with pytest.raises(InputError, match=match):
        open_executor(scheduler, workers)


def test_small_runs_do_not_import_dask():
    """Nothing of Dask is loaded for --help or for an in-process campaign."""
    code = ("import sys, contextlib, io\n"
            "from tdialgebra.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n        main(['--help'])\n    except SystemExit:\n        pass\n"
            "assert not [m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed')], 'help'\n"
            "from orbits.campaign import Campaign, run_campaign\n"
            "from orbits.forces import ForceModel\n"
            "from orbits.presets import load_elements\n"
            "from tdialgebra.cli.scheduler import open_executor\n"
            "c = Campaign(load_elements('table1'), {'a': 10.0}, n=1, years=0.002, force_model=ForceModel(degree=0))\n"
            "with open_executor() as ex:\n    run_campaign(c, executor=ex.map)\n"
            "assert not [m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed')], 'campaign'\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    out = subprocess.run([sys.executable, "-X", "importtime", "-m", "tdialgebra.cli", "--help"],
                         capture_output=True, text=True)
    assert out.returncode == 0 and "dask" not in out.stderr


def test_pso_on_a_dask_client_equals_serial():
    """The swarm's per-iteration evaluation through a LocalCluster(2) map gives the serial run's optimum."""
    pytest.importorskip("distributed")
    from orbits import optimize as opt
    from tdialgebra.cli.scheduler import open_executor

    lower, upper = opt.PAPER_LOWER, opt.PAPER_UPPER
    settings = opt.PSOSettings(n_particles=5, n_iterations=3, seed=3)
    serial = opt.pso(opt.ConstellationObjective(years=0.003, force_model=LIGHT), lower, upper, settings, progress=False)
    with open_executor("threads", 2) as ex:
        obj = opt.ConstellationObjective(years=0.003, force_model=LIGHT, executor=ex.map, batch=2,
                                         threads=ex.task_threads)
        parallel = opt.pso(obj, lower, upper, settings, progress=False)
    assert obj.n_calls == 3
    assert parallel.history == serial.history and np.array_equal(parallel.best_x, serial.best_x)
    assert np.array_equal(parallel.state["f"], serial.state["f"])


def test_running_cluster_by_address():
    """--scheduler tcp://HOST:PORT: a client on a running scheduler (here a local one started for the test)."""
    distributed = pytest.importorskip("distributed")
    import logging

    from tdialgebra.cli.scheduler import open_executor

    c = _campaign(n=2, years=0.003)
    serial = json.dumps(run_campaign(c, batch=2))
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp://",
                                  dashboard_address=":0", silence_logs=logging.ERROR) as cluster:
        assert cluster.scheduler_address.startswith("tcp://")
        with open_executor(cluster.scheduler_address) as ex:
            assert ex.n_workers == 1 and ex.describe()["scheduler"] == cluster.scheduler_address
            assert json.dumps(run_campaign(c, batch=1, executor=ex.map, threads=ex.task_threads)) == serial


def test_unreachable_scheduler_is_an_input_error():
    pytest.importorskip("distributed")
    import socket

    from tdialgebra.cli.scheduler import open_executor

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(InputError, match="cannot start or reach"):
        with open_executor(f"tcp://127.0.0.1:{port}", timeout=1.0):
            pass
