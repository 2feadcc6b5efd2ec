"""``tqtdi orbit lighttimes`` through the front door: grid, file contents, figure, bad input."""

import json

import numpy as np
import pytest

from orbits.chebyshev import ChebyshevOrbit
from orbits.lighttime import LINK_NAMES, LightTimes
from orbits.trajectory import Trajectory
from tdialgebra.cli import main

DAY = 86400.0


@pytest.fixture()
def cheb_file(tmp_path):
    t = np.arange(0.0, 2 * DAY + 1, 3600.0)
    r, v = [], []
    for k, a in enumerate((1.0e8, 1.0002e8, 0.9999e8)):
        w = np.sqrt(3.986004415e14 / a**3)
        ph = w * t + 2 * np.pi * k / 3
        r.append(a * np.array([np.cos(ph), 0.9 * np.sin(ph), 0.436 * np.sin(ph)]))
        v.append(a * w * np.array([-np.sin(ph), 0.9 * np.cos(ph), 0.436 * np.cos(ph)]))
    path = tmp_path / "cheb.npz"
    ChebyshevOrbit.fit(Trajectory(t, np.array(r), np.array(v))).save(path)
    return path


@pytest.mark.parametrize("exact", [False, True])
def test_lighttimes_command(tmp_path, cheb_file, capsys, exact):
    out = tmp_path / "lt.npz"
    fig = tmp_path / "lt.png"
    argv = ["orbit", "lighttimes", str(cheb_file), "--cadence", "600", "-o", str(out), "--plot", str(fig)]
    assert main(argv + (["--exact"] if exact else [])) == 0
    text = capsys.readouterr().out
    assert "Sagnac" in text and fig.stat().st_size > 10_000
    with np.load(out) as data:
        t, lt, rate = data["t"], data["L"], data["Ldot"]
        assert list(data["links"]) == list(LINK_NAMES)
        meta = json.loads(str(data["meta"]))
    assert t[0] == 600.0 and t[-1] == 2 * DAY and np.all(np.diff(t) == 600.0)
    assert lt.shape == rate.shape == (6, t.size)
    assert meta["shapiro"] == ["earth"] and meta["method"] == ("exact" if exact else "chebyshev")
    provider = LightTimes(ChebyshevOrbit.load(cheb_file))
    for k, link in enumerate(LINK_NAMES):
        assert np.max(np.abs(lt[k] - provider.L(link, t))) <= 3e-16
        assert np.max(np.abs(rate[k] - provider.Ldot(link, t))) < 1e-19


@pytest.mark.parametrize("argv, message", [
    (["--cadence", "-5"], "cadence"),
    (["--cadence", "1e9"], "longer than"),
    (["--shapiro", "jupiter"], "Shapiro"),
])
def test_lighttimes_bad_input(tmp_path, cheb_file, capsys, argv, message):
    assert main(["orbit", "lighttimes", str(cheb_file), "-o", str(tmp_path / "x.npz")] + argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("tqtdi: error:") and message in err


def test_lighttimes_rejects_a_trajectory_file(tmp_path, capsys):
    path = tmp_path / "traj.npz"
    Trajectory(np.arange(3.0), np.zeros((3, 3, 3)), np.zeros((3, 3, 3))).save(path)
    assert main(["orbit", "lighttimes", str(path), "-o", str(tmp_path / "x.npz")]) == 2
    assert "not an interpolated-orbit file" in capsys.readouterr().err
