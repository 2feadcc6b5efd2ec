"""``tqtdi orbit fit`` and ``tqtdi orbit spk`` through the front door; fit quality on the real integrator."""

import json

import numpy as np
import pytest
from _synthetic import circular

from orbits.chebyshev import ChebyshevOrbit, fit_report
from orbits.trajectory import Trajectory
from tdialgebra.cli import main
from tdialgebra.io.spk import spk_position

DAY = 86400.0




@pytest.fixture()
def traj_file(tmp_path):
    path = tmp_path / "orbit.npz"
    circular(np.arange(0.0, 2 * DAY + 1, 3600.0)).save(path)
    return path


def test_fit_and_spk_commands(tmp_path, traj_file, capsys):
    out = tmp_path / "orbit_cheb.npz"
    ref = tmp_path / "ref.npz"
    circular(np.arange(0.0, 2 * DAY + 1, 600.0)).save(ref)
    assert main(["orbit", "fit", str(traj_file), "-o", str(out), "--report", "--reference", str(ref)]) == 0
    text = capsys.readouterr().out
    assert "4 segments of degree 15" in text and "between samples" in text and "jump at segment" in text
    orbit = ChebyshevOrbit.load(out)
    assert orbit.meta["velocity_weight"] == 0.4 and orbit.meta["trajectory"] == {"source": "test"}
    # without a force model in the metadata the report says why 'between samples' is missing
    assert main(["orbit", "fit", str(traj_file), "-o", str(out), "--report"]) == 0
    assert "give --reference" in capsys.readouterr().out
    assert main(["orbit", "fit", str(traj_file), "-o", str(out), "--report", "--json",
                 "--reference", str(ref)]) == 0
    report = json.loads(capsys.readouterr().out.split("\n", 1)[1])
    assert report["between_samples"]["position"] < 1e-7
    bsp = tmp_path / "orbit.bsp"
    assert main(["orbit", "spk", str(out), "-o", str(bsp), "--type", "3", "--naif-ids=-1,-2,-3"]) == 0
    tt = np.linspace(0, 2 * DAY, 50)
    r, _ = spk_position(bsp, -3, tt)
    assert np.max(np.abs(r - orbit.position(tt, sat=3))) < 1e-6


@pytest.mark.parametrize("argv, message", [
    (["--segment-days", "0"], "segment-days"),
    (["--segment-days", "0.3"], "whole number"),
    (["--degree", "2"], "degree"),
    (["--degree", "100"], "needs at least 51 samples per segment"),  # 13 hourly samples per 0.5 d
])
def test_fit_bad_input(tmp_path, traj_file, capsys, argv, message):
    assert main(["orbit", "fit", str(traj_file), "-o", str(tmp_path / "x.npz")] + argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("tqtdi: error:") and message in err and len(err.strip().splitlines()) == 1


def test_fit_missing_file_and_wrong_kind(tmp_path, traj_file, capsys):
    assert main(["orbit", "fit", str(tmp_path / "none.npz"), "-o", str(tmp_path / "x.npz")]) == 2
    assert "cannot read" in capsys.readouterr().err
    assert main(["orbit", "spk", str(traj_file), "-o", str(tmp_path / "x.bsp")]) == 2
    assert "not an interpolated-orbit file" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["orbit", "spk", str(traj_file), "-o", "x.bsp", "--type", "9"])
    assert exc.value.code == 2


def test_fit_quality_against_the_integrator():
    """Issue 4: fit the integrator's hourly samples, compare with its 10-minute run (paper: ~1e-10 km)."""
    integrate = pytest.importorskip("orbits.integrate").integrate
    fine = integrate("table1", span=3 * DAY, step=600.0, progress=False)
    hourly = Trajectory(fine.t[::6], fine.position[..., ::6], fine.velocity[..., ::6], fine.meta)
    orbit = ChebyshevOrbit.fit(hourly)
    report = fit_report(orbit, hourly, fine)
    assert report["between_samples"]["n_times"] == fine.t.size - hourly.t.size
    assert report["between_samples"]["position"] < 1e-7  # 1e-10 km
    assert report["interpolation_only"]["position"] == report["between_samples"]["position"]
    assert report["at_samples"]["position"] < 1e-7
    assert report["boundary_jump"]["position"] < 1e-7
    assert report["boundary_jump"]["velocity"] < 1e-11


def test_fit_report_reintegrates_from_metadata(tmp_path, capsys):
    """End to end: CLI fit of a real integrated orbit; the report re-integrates at 10 minutes."""
    integrate = pytest.importorskip("orbits.integrate").integrate
    path = tmp_path / "tq.npz"
    integrate("table1", span=1.5 * DAY, progress=False).save(path)
    assert main(["orbit", "fit", str(path), "-o", str(tmp_path / "c.npz"), "--report", "--json"]) == 0
    report = json.loads(capsys.readouterr().out.split("\n", 1)[1])
    assert report["interpolation_only"]["position"] < 1e-7
    # the two runs differ by the integrator's truncation at the 1-h step, not by the interpolation
    assert report["reference_vs_samples"]["n_times"] == 37


def test_spk_refuses_natural_body_ids(tmp_path, traj_file, capsys):
    out = tmp_path / "orbit_cheb.npz"
    assert main(["orbit", "fit", str(traj_file), "-o", str(out)]) == 0
    capsys.readouterr()
    assert main(["orbit", "spk", str(out), "-o", str(tmp_path / "x.bsp"), "--naif-ids", "399,2,3"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("tqtdi: error:") and "negative" in err and not (tmp_path / "x.bsp").exists()
