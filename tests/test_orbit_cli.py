"""``tqtdi orbit integrate`` through the front door: output file, summary, exit status 2 on bad input."""

import json

import pytest

from orbits.trajectory import Trajectory
from tdialgebra.cli import main


def test_integrate_writes_trajectory_and_summary(tmp_path, capsys):
    out = tmp_path / "orbit.npz"
    code = main(["orbit", "integrate", "--elements", "table1", "--years", "0.01", "--degree", "4",
                 "-o", str(out), "--no-progress"])
    assert code == 0
    text = capsys.readouterr().out
    assert "EGM2008 4x4" in text and "99995.0717" in text and str(out) in text
    assert len(text.splitlines()) <= 24
    traj = Trajectory.load(out)
    assert traj.position.shape[:2] == (3, 3) and traj.t[1] == 3600.0
    assert traj.meta["force_model"]["degree"] == 4


def test_integrate_from_json(tmp_path, capsys):
    el = tmp_path / "el.json"
    el.write_text(json.dumps({"satellites": [{"a_km": 1e5, "i_deg": 94.7, "e": 0.0, "score": 1}] * 3}))
    out = tmp_path / "o.npz"
    assert main(["orbit", "integrate", "--elements", str(el), "--years", "0.002", "--bodies", "sun,moon",
                 "-o", str(out), "--no-progress"]) == 0
    assert Trajectory.load(out).meta["force_model"]["third_bodies"] == ["sun", "moon"]


@pytest.mark.parametrize("argv, message", [
    (["--elements", "table9"], "unknown elements preset 'table9'"),
    (["--years", "-1"], "--years -1.0; allowed: a finite number > 0"),
    (["--years", "200"], "outside the span of DE421"),
    (["--elements", "MISSING.json"], "cannot read elements file"),
    (["--degree", "31"], "degree 31"),
    (["--bodies", "sun,vulcan"], "unknown third body 'vulcan'"),
])
def test_bad_input_one_line_exit_2(tmp_path, capsys, argv, message):
    argv = [a.replace("MISSING", str(tmp_path / "missing")) for a in argv]
    code = main(["orbit", "integrate", *argv, "-o", str(tmp_path / "x.npz"), "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2
    assert message in err and err.startswith("tqtdi: error:") and len(err.strip().splitlines()) == 1


def test_eccentricity_out_of_range(tmp_path, capsys):
    el = tmp_path / "el.json"
    el.write_text(json.dumps({"satellites": [{"a_km": 1e5, "i_deg": 94.7, "e": 1.0}]}))
    assert main(["orbit", "integrate", "--elements", str(el), "-o", str(tmp_path / "x.npz")]) == 2
    assert "0 <= e < 1" in capsys.readouterr().err


def test_argparse_error_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["orbit", "integrate", "--years", "five"])
    assert exc.value.code == 2


def test_summary_warns_when_a_satellite_is_inside_the_earth():
    import numpy as np

    from tdialgebra.cli.orbit_integrate import summary

    t = np.arange(3) * 86400.0
    r = np.zeros((3, 3, 3))
    r[:, 0, :] = 1e8
    r[1, 0, 2] = 5e6  # S2 at 5000 km on day 2
    meta = {"step_s": 86400.0, "epoch": {"mjd_tdb": 64104.5}, "ephemeris": {"name": "DE421"},
            "force_model": {"monopole": True, "geopotential": "EGM2008 8x8", "third_bodies": [], "relativity_1pn": True},
            "elements": {"satellites": [{"a_km": 1e5, "i_deg": 94.7, "e": 0.0}] * 3}}
    text = summary(Trajectory(t, r, r, meta), 0.1, "x.npz")
    assert "WARNING: S2 is inside the Earth" in text and "day 2.00" in text
    r[1, 0, 2] = 1e8
    assert "WARNING" not in summary(Trajectory(t, r, r, meta), 0.1, "x.npz")
