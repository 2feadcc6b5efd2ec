"""``tqtdi orbit metrics`` and ``tqtdi orbit optimize`` through the front door (exit codes, outputs)."""

import json
import math

import numpy as np
import pytest

from orbits import optimize as opt
from orbits.constants import DAY, NOMINAL_ARM
from orbits.presets import load_elements
from orbits.trajectory import Trajectory
from tdialgebra.cli import main


def triangle_file(path, days=3.0):
    t = np.arange(0.0, days * DAY, 3600.0)
    w = 2 * math.pi / (3.65 * DAY)
    pos, vel = [], []
    for k in range(3):
        ph = w * t + 2 * math.pi * k / 3
        pos.append(1e8 * np.stack([np.cos(ph), np.sin(ph), 0 * t]))
        vel.append(1e8 * w * np.stack([-np.sin(ph), np.cos(ph), 0 * t]))
    Trajectory(t, np.stack(pos), np.stack(vel), {"step": 3600.0}).save(path)


def test_metrics_table_json_and_plot(tmp_path, capsys):
    f = tmp_path / "tri.npz"
    triangle_file(f)
    assert main(["orbit", "metrics", str(f)]) == 0
    out = capsys.readouterr().out
    assert "(a) armlength variation" in out and "(c) range rate, 5 yr" in out and "objective O" in out
    assert main(["orbit", "metrics", str(f), "--json", "--plot", str(tmp_path / "fig.png")]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert len(rep["checks"]) == 5 and rep["objective_km2"] < 1e-12
    # the triangle lies in the equatorial x-y plane: its normal is the celestial pole, so the deviation is
    # the source's equatorial polar angle
    src = np.array([math.cos(math.radians(-4.7)) * math.cos(math.radians(120.5)),
                    math.cos(math.radians(-4.7)) * math.sin(math.radians(120.5)), math.sin(math.radians(-4.7))])
    from orbits.constellation import ecliptic_to_equatorial

    expected = math.degrees(math.acos(ecliptic_to_equatorial(src)[2]))
    assert rep["info"]["pointing_deviation_max_deg"]["extreme"] == pytest.approx(expected, abs=1e-9)
    assert (tmp_path / "fig.png").stat().st_size > 10_000
    assert rep["info"]["arm_from_nominal_km"]["extreme"] == pytest.approx((math.sqrt(3) * 1e8 - NOMINAL_ARM) / 1e3,
                                                                         abs=1e-6)


def test_metrics_bad_input_is_one_line_exit_2(tmp_path, capsys):
    bad = tmp_path / "x.npz"
    np.savez(bad, a=np.zeros(3))
    text = tmp_path / "x.txt"
    text.write_text("hello")
    for path in (bad, text, tmp_path / "missing.npz"):
        assert main(["orbit", "metrics", str(path)]) == 2
        err = capsys.readouterr().err
        assert err.startswith("tqtdi: error:") and err.count("\n") == 1


def two_body(r0, v0, t_end, step, force_model):
    """Stand-in for orbits.integrate.integrate_states: exact Kepler motion (keeps the CLI tests fast)."""
    from orbits.elements import KeplerElements

    el = KeplerElements.from_state(r0, v0)
    t = np.arange(0.0, t_end + 0.5 * step, step)
    states = [el.to_state(dt=tk) for tk in t]
    return t, np.stack([s[0] for s in states], axis=-1), np.stack([s[1] for s in states], axis=-1)


@pytest.fixture
def fast_integrator(monkeypatch):
    monkeypatch.setattr(opt.ConstellationObjective, "integrator", lambda self: two_body)


def test_optimize_writes_elements_and_resumes(tmp_path, capsys, fast_integrator):
    out = tmp_path / "el.json"
    ck = tmp_path / "ck.json"
    common = ["orbit", "optimize", "--particles", "4", "--iterations", "3", "--seed", "2", "--years", "0.005",
              "--checkpoint", str(ck)]
    assert main(common + ["-o", str(out), "--polish", "--polish-evals", "15"]) == 0
    printed = capsys.readouterr().out
    assert "best O =" in printed and "reference table1" in printed
    doc = json.loads(out.read_text())
    assert doc["seed"] == 2 and doc["settings"]["n_particles"] == 4 and doc["O_km2"] >= 0
    assert doc["polish"]["f0"] == doc["pso"]["O_km2"]
    assert doc["O_km2"] == (doc["polish"]["f"] if doc["polish"]["improved"] else doc["pso"]["O_km2"])
    assert len(doc["requirements"]["checks"]) == 5 and "O_km2" in doc["reference"]
    el = load_elements(str(out))  # the integrator's reader accepts the file
    x = opt.vector_from_elements(el)
    assert np.all(x >= opt.PAPER_LOWER) and np.all(x <= opt.PAPER_UPPER)
    # resume from the finished checkpoint: same PSO result
    out2 = tmp_path / "el2.json"
    assert main(common + ["-o", str(out2), "--resume"]) == 0
    doc2 = json.loads(out2.read_text())
    assert doc2["pso"]["x"] == doc["pso"]["x"] and doc2["pso"]["history_O_km2"] == doc["pso"]["history_O_km2"]


@pytest.mark.parametrize("extra, message", [
    (["--particles", "0"], "particles"),
    (["--iterations", "0"], "iterations"),
    (["--a-range", "100100", "99900"], "reversed"),
    (["--e-range", "0.001", "0"], "reversed"),
    (["--years", "-5"], "positive"),
    (["--reference", "nosuchpreset"], "preset"),
    (["--resume", "--checkpoint", "/nonexistent/ck.json"], "does not exist"),
    (["--checkpoint", "/nonexistent/ck.json"], "does not exist"),
    (["--force-model", "degree=x"], "integer"),
    (["--force-model", "bodies=sun+pluto2"], "pluto2"),
    (["--force-model", "drag=on"], "unknown"),
    (["--step", "0"], "step"),
])
def test_optimize_bad_input_exit_2(tmp_path, capsys, fast_integrator, extra, message):
    argv = ["orbit", "optimize", "--particles", "2", "--iterations", "1", "--years", "0.002",
            "-o", str(tmp_path / "e.json")] + extra
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("tqtdi: error:") and err.count("\n") == 1 and message in err


def test_force_model_spec():
    from tdialgebra.cli.orbit_metrics import parse_force_model

    full = parse_force_model("full").describe()
    fm = parse_force_model("degree=4, bodies=sun+moon, relativity=off").describe()
    assert full["degree"] == 8 and full["relativity_1pn"] and len(full["third_bodies"]) == 10
    assert fm["degree"] == 4 and fm["third_bodies"] == ["sun", "moon"] and not fm["relativity_1pn"]
    assert parse_force_model("bodies=none").describe()["third_bodies"] == []


def test_optimize_refine_box_is_centred_and_clipped(tmp_path, fast_integrator):
    out = tmp_path / "r.json"
    assert main(["orbit", "optimize", "--particles", "3", "--iterations", "2", "--years", "0.002",
                 "--refine", "table1", "--refine-width", "0.01", "-o", str(out), "--reference", "none"]) == 0
    doc = json.loads(out.read_text())
    lo, hi = np.array(doc["bounds"]["lower"]), np.array(doc["bounds"]["upper"])
    centre = opt.vector_from_elements(load_elements("table1"))
    span = opt.PAPER_UPPER - opt.PAPER_LOWER
    np.testing.assert_allclose(hi - lo, np.minimum(centre + 0.01 * span, opt.PAPER_UPPER)
                               - np.maximum(centre - 0.01 * span, opt.PAPER_LOWER), rtol=1e-12)
    assert lo[5] == 0.0  # S2's e = 0 sits on the wall: the box is clipped there
    x = np.array(doc["pso"]["x"])
    assert np.all(x >= lo) and np.all(x <= hi)
