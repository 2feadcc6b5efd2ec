"""``tqtdi dt`` and ``tqtdi noise`` through the front door, on a short integrated orbit."""

import csv
import json

import numpy as np
import pytest

from tdialgebra.cli import main
from tdialgebra.evaluation.compile import PAPER_LOOPS, compile_loop


@pytest.fixture(scope="module")
def orbit_file(tmp_path_factory):
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.integrate import integrate

    path = tmp_path_factory.mktemp("orbit") / "orbit_cheb.npz"
    ChebyshevOrbit.fit(integrate("table1", years=0.02, progress=False)).save(path)
    return str(path)


def test_dt_one_json(orbit_file, capsys):
    assert main(["dt", "X16-1", "--orbit", orbit_file, "--cadence", "3600", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["name"] == "X16-1" and out["n"] > 100
    assert 1e-14 < out["max_abs"] < 5e-12  # the paper: second generation below 5e-12 s
    assert out["rms"] <= out["max_abs"]
    assert out["loop"] == PAPER_LOOPS["X16-1"]


def test_dt_resampled_equals_exact(orbit_file, capsys):
    from tdialgebra.evaluation.compile import sample_times
    from tdialgebra.io.orbitfile import load_provider

    fast, exact = load_provider(orbit_file), load_provider(orbit_file, exact=True)
    t = sample_times(exact, 1800.0)
    for name in ("alpha", "X", "X16-1", "P16-1", "alpha12-2"):
        c = compile_loop(PAPER_LOOPS[name])
        # the resampling error is below the rounding floor of 16 light times (~1e-15 s)
        assert np.max(np.abs(c(fast, t) - c(exact, t))) <= 2e-15


def test_dt_text_plan_and_plot(orbit_file, tmp_path, capsys):
    fig = tmp_path / "alpha.png"
    assert main(["dt", "alpha", "--orbit", orbit_file, "--cadence", "3600", "--plot", str(fig), "--plan"]) == 0
    text = capsys.readouterr().out
    assert "anchor e3 = t (S1)" in text and "max |Delta t|" in text
    assert fig.stat().st_size > 1000
    # a loop in arrow notation works as a name
    assert main(["dt", "->3'322' <-33'2'2", "--orbit", orbit_file, "--cadence", "3600"]) == 0


def test_dt_all_writes_tables(orbit_file, tmp_path, capsys):
    c, j = tmp_path / "dt.csv", tmp_path / "dt.json"
    assert main(["dt", "--all", "--orbit", orbit_file, "--cadence", "7200", "--csv", str(c), "--json-out", str(j)]) == 0
    rows = json.loads(j.read_text())
    names = {r["name"] for r in rows}
    assert set(PAPER_LOOPS) <= names
    with open(c) as fh:
        assert len(list(csv.DictReader(fh))) == len(rows)
    by = {r["name"]: r for r in rows}
    assert by["alpha"]["max_abs_dt_s"] == pytest.approx(1.15e-5, rel=0.03)  # Sagnac term, paper Sec. III A


def test_dt_errors(orbit_file, tmp_path, capsys):
    assert main(["dt", "X16-1"]) == 2
    assert main(["dt", "nonexistent-7", "--orbit", orbit_file]) == 2
    assert main(["dt", "X16-1", "--orbit", str(tmp_path / "missing.npz")]) == 2
    assert main(["dt", "X16-1", "--all", "--orbit", orbit_file]) == 2
    assert main(["dt", "X16-1", "--orbit", orbit_file, "--cadence", "-5"]) == 2
    err = capsys.readouterr().err
    assert "tqtdi: error:" in err and "Traceback" not in err


@pytest.mark.parametrize("argv, message", [
    (["dt", "X16-1", "--years", "-1"], "--years"),
    (["dt", "X16-1", "--years", "nan"], "--years"),
    (["dt", "X16-1", "--cadence", "inf"], "--cadence"),
    (["noise", "--dt", "-1"], "--dt"),
    (["noise", "--dt", "nan"], "--dt"),
])
def test_bad_numbers_are_one_line(argv, message, orbit_file, capsys):
    if argv[0] == "dt":
        argv = argv + ["--orbit", orbit_file]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("tqtdi: error:") and message in err and len(err.strip().splitlines()) == 1


def test_reproduce_refuses_bad_years_before_writing(tmp_path):
    from orbits.base.errors import InputError
    from tdialgebra.cli.reproduce import run

    with pytest.raises(InputError, match="--years"):
        run(out=str(tmp_path / "out"), years=-1.0)
    assert not (tmp_path / "out").exists()


def test_noise_command(capsys):
    assert main(["noise", "--json", "--dt", "4e-8"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)}
    assert round(rows["alpha"]["min_required_dt_s"], 8) == 2.3e-7
    assert rows["X"]["ineffective_bands_hz"]
    assert main(["noise", "X", "P"]) == 0
    assert "10^-2.2" in capsys.readouterr().out
    assert main(["noise", "Q17"]) == 2
