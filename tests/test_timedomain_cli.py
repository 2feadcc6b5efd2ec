"""``tqtdi simulate`` and ``tqtdi tdi`` through the front door; the HDF5 files; bad input is one line, exit 2."""

import h5py
import numpy as np
import pytest

from orbits.links import LINKS
from tdialgebra.cli import main
from tdialgebra.cli.timedomain import parse_duration


@pytest.fixture(scope="module")
def orbit_file(tmp_path_factory):
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.integrate import integrate

    path = tmp_path_factory.mktemp("td") / "orbit_cheb.npz"
    ChebyshevOrbit.fit(integrate("table1", years=0.003, progress=False)).save(path)
    return path


@pytest.fixture(scope="module")
def sim_file(orbit_file, tmp_path_factory):
    path = tmp_path_factory.mktemp("sim") / "sim.h5"
    assert main(["simulate", "--orbit", str(orbit_file), "--duration", "1h", "--seed", "3", "--chunk", "5000",
                 "-o", str(path)]) == 0
    return path


def test_simulate_file_layout_and_chunk_independence(sim_file, orbit_file, tmp_path):
    with h5py.File(sim_file) as h5:
        assert h5.attrs["format"] == "tqtdi-measurements"
        assert h5.attrs["model"] == "paper" and h5.attrs["seed"] == 3 and h5.attrs["fs"] == 4.0
        assert h5.attrs["tm_model"] == "paper"
        assert '"1": "23"' in h5.attrs["lisa_index"]
        for link in LINKS:
            assert h5[link].shape == (14400,)
        assert "light_times/L/1'" in h5
        first = {l: h5[l][()] for l in LINKS}
    other = tmp_path / "sim2.h5"
    assert main(["simulate", "--orbit", str(orbit_file), "--duration", "3600s", "--seed", "3", "--chunk", "14400",
                 "-o", str(other)]) == 0
    with h5py.File(other) as h5:
        for l in LINKS:
            assert h5[l][()].tobytes() == first[l].tobytes()


def test_simulate_tm_model_is_recorded(orbit_file, tmp_path):
    path = tmp_path / "arm.h5"
    assert main(["simulate", "--orbit", str(orbit_file), "--duration", "10m", "--no-laser", "--tm-model", "per-arm",
                 "-o", str(path)]) == 0
    with h5py.File(path) as h5:
        assert h5.attrs["tm_model"] == "per-arm"


def test_tdi_stored_light_times_equal_orbit(sim_file, orbit_file, tmp_path, capsys):
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    assert main(["tdi", "X16-1", "--data", str(sim_file), "-o", str(a), "--plot", str(tmp_path / "asd.png")]) == 0
    assert main(["tdi", "X16-1", "--data", str(sim_file), "--orbit", str(orbit_file), "-o", str(b), "--chunk", "999"]) == 0
    assert (tmp_path / "asd.png").stat().st_size > 1000
    with h5py.File(a) as ha, h5py.File(b) as hb:
        lo, hi = int(ha.attrs["valid_lo"]), int(ha.attrs["valid_hi"])
        x, y = ha["tdi"][lo:hi], hb["tdi"][lo:hi]
        assert np.all(np.isfinite(x)) and np.all(np.isnan(ha["tdi"][:lo]))
        # stored 60 s light-time grid vs the orbit's 300 s resampling: both cubic Hermite of the same arms
        assert np.max(np.abs(x - y)) < 1e-6 * np.std(x)
    assert main(["tdi", "->3'322' <-33'2'2", "--data", str(sim_file), "-o", str(tmp_path / "c.h5"), "--json"]) == 0
    assert '"valid"' in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["simulate", "--orbit", "{orbit}", "--duration=0h", "-o", "{tmp}/x.h5"], "duration"),
    (["simulate", "--orbit", "{orbit}", "--duration", "1y", "-o", "{tmp}/x.h5"], "duration"),
    (["simulate", "--orbit", "{orbit}", "--duration", "30d", "-o", "{tmp}/x.h5"], "too short"),
    (["simulate", "--orbit", "{orbit}", "--fs", "0", "-o", "{tmp}/x.h5"], "--fs"),
    (["simulate", "--orbit", "{orbit}", "--chunk", "0", "-o", "{tmp}/x.h5"], "--chunk"),
    (["simulate", "--orbit", "{orbit}", "--seed", "-2", "-o", "{tmp}/x.h5"], "--seed"),
    (["tdi", "X16-1", "--data", "{sim}", "--order", "30", "-o", "{tmp}/x.h5"], "odd"),
    (["tdi", "X99", "--data", "{sim}", "-o", "{tmp}/x.h5"], "no combination"),
    (["tdi", "X", "--data", "{orbit}", "-o", "{tmp}/x.h5"], "HDF5"),
    (["tdi", "X", "--data", "{tmp}/missing.h5", "-o", "{tmp}/x.h5"], "does not exist"),
    (["tdi", "X", "--data", "{foreign}", "-o", "{tmp}/x.h5"], "not a tqtdi"),
    (["tdi", "X", "--data", "{truncated}", "-o", "{tmp}/x.h5"], "HDF5"),
])
def test_bad_input_is_one_line(argv, message, orbit_file, sim_file, tmp_path, capsys):
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as h5:
        h5.create_dataset("x", data=np.zeros(3))
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(sim_file.read_bytes()[:5000])
    subs = {"orbit": str(orbit_file), "sim": str(sim_file), "tmp": str(tmp_path), "foreign": str(foreign),
            "truncated": str(truncated)}
    assert main([a.format(**subs) for a in argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "x.h5").exists()


def test_parse_duration():
    assert parse_duration("1d") == 86400.0
    assert parse_duration("6h") == 21600.0
    assert parse_duration("3600s") == parse_duration("3600") == 3600.0
    assert parse_duration("30m") == 1800.0
