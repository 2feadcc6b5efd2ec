"""``tqtdi snr``: the command's numbers are the library's, its options, figures and one-line errors."""

import csv
import json

import numpy as np
import pytest

from tdialgebra import load_track
from tdialgebra.cli import main
from tdialgebra.cli.snr import parse_duration, resolve_channels
from tdialgebra.evaluation import snr
from tdialgebra.io.gwsources import load_sources


@pytest.fixture(scope="module")
def orbit_file(tmp_path_factory):
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.integrate import integrate

    path = tmp_path_factory.mktemp("snr") / "orbit_cheb.npz"
    ChebyshevOrbit.fit(integrate("table1", years=0.004, progress=False)).save(path)
    return path


def test_durations():
    assert parse_duration("3mo") == pytest.approx(snr.QUARTER)
    assert parse_duration("5yr") == parse_duration("5y") == 5 * snr.JULIAN_YEAR
    assert parse_duration("2w") == 14 * 86400.0 and parse_duration("1d") == 86400.0
    assert parse_duration("30min") == 1800.0 and parse_duration("3600") == 3600.0
    for bad in ("abc", "3 months", "-1d", "0s", "1e400s"):
        with pytest.raises(Exception, match="duration"):
            parse_duration(bad)


def test_json_is_the_librarys_numbers(orbit_file, capsys):
    assert main(["snr", "vb:J0806", "--orbit", str(orbit_file), "--duration", "1d", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    res = out["sources"]["RX J0806.3+1527"]
    assert list(res["combinations"]) == ["X16-1", "A2", "E2", "T2"]
    track = load_track(orbit_file)
    lib = snr.snr_track(load_sources("vb:J0806")[0], resolve_channels(), track, track.span[0], 86400.0)
    assert np.allclose(list(res["combinations"].values()), lib["snr"], rtol=1e-12)
    comb = res["combined"]
    # T2 is nearly null at 6 mHz, so its small noise correlation with A2, E2 on the flexing orbit is a larger
    # coherence (measured 2.5e-2 here; A2-E2 alone 2e-6, below) than the first-generation T_opt's
    assert comb["names"] == ["A2", "E2", "T2"]
    assert comb["sum_of_squares_snr"] == pytest.approx(comb["network_snr"], rel=1e-3)
    assert out["schedule"] == "continuous" and out["duration_s"] == 86400.0
    for names in ("A2,E2", "A_opt,E_opt,T_opt"):
        assert main(["snr", "vb:J0806", "--orbit", str(orbit_file), "--duration", "1d", "--json",
                     "--combinations", names]) == 0
        assert json.loads(capsys.readouterr().out)["sources"]["RX J0806.3+1527"]["combined"]["max_noise_coherence"] < 1e-2
    # the first three months are on: a day from t0 is the same with the schedule
    assert main(["snr", "vb:J0806", "--orbit", str(orbit_file), "--duration", "1d", "--json",
                 "--schedule", "tianqin"]) == 0
    sched = json.loads(capsys.readouterr().out)
    assert "[0, 3), [6, 9)" in sched["schedule_convention"]
    assert sched["sources"]["RX J0806.3+1527"]["combinations"] == res["combinations"]


def test_table_figures_and_text(orbit_file, tmp_path, capsys):
    table, fig = tmp_path / "snr.csv", tmp_path / "snr.png"
    assert main(["snr", "vb:J0806", "--orbit", str(orbit_file), "--duration", "12h", "--combinations",
                 "X16-1,A_opt,E_opt", "-o", str(table), "--plot", str(fig)]) == 0
    text = capsys.readouterr().out
    assert "X16-1" in text and "A_opt+E_opt" in text and "largest coherence" in text
    with open(table, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["combination"] for r in rows] == ["X16-1", "A_opt", "E_opt", "A_opt+E_opt (sum of squares)",
                                               "A_opt+E_opt (network)"]
    assert fig.stat().st_size > 1000 and (tmp_path / "snr_signal.png").stat().st_size > 1000


@pytest.mark.parametrize("argv, message", [
    (["--duration", "3mo"], "do not fit in the orbit's span"),
    (["--duration", "soon"], "is not a duration"),
    (["--combinations", "X16-1,,A_opt"], "empty name"),
    (["--combinations", "X16-1,X16-1"], "twice"),
    (["--combinations", "nonsense"], "nonsense"),
    (["--paper", "--combinations", "X16-1"], "not both"),
    (["--step", "1"], "--step"),
    (["--start", "nan"], "--start"),
])
def test_bad_input_is_one_line(orbit_file, capsys, argv, message):
    base = ["snr", "vb:J0806", "--orbit", str(orbit_file)] + ([] if "--duration" in argv else ["--duration", "1d"])
    assert main(base + argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("tqtdi: error:") and message in err and err.count("\n") == 1


def test_bad_sources_are_one_line(orbit_file, tmp_path, capsys):
    assert main(["snr", "vb:NoSuchBinary", "--orbit", str(orbit_file)]) == 2
    assert capsys.readouterr().err.startswith("tqtdi: error:")
    table = tmp_path / "h.txt"
    t = np.arange(0.0, 1000.0, 10.0)
    np.savetxt(table, np.stack([t, 1e-21 * np.sin(t), 1e-21 * np.cos(t)], axis=1))
    doc = {"format": "tqtdi-gw-sources/1", "sources": [{"type": "strain_table", "name": "burst", "file": "h.txt",
           "ecliptic_latitude": {"value": 0, "unit": "deg"}, "ecliptic_longitude": {"value": 0, "unit": "deg"}}]}
    (tmp_path / "s.json").write_text(json.dumps(doc))
    assert main(["snr", str(tmp_path / "s.json"), "--orbit", str(orbit_file), "--duration", "1h"]) == 2
    assert "strain table" in capsys.readouterr().err


def test_a_lisaorbits_export_of_the_orbit_gives_the_same_snr(orbit_file, tmp_path, capsys):
    """The orbit as a lisaorbits file (tqtdi orbit export: positions by cubic Hermite of x, v; light times from the
    file) gives the SNR of the Chebyshev orbit itself."""
    h5 = tmp_path / "tq.h5"
    assert main(["orbit", "export", str(orbit_file), "--format", "lisaorbits", "-o", str(h5), "--dt", "60"]) == 0
    capsys.readouterr()
    got = {}
    for path in (orbit_file, h5):
        assert main(["snr", "vb:J0806", "--orbit", str(path), "--start", "600", "--duration", "1d", "--json"]) == 0
        got[path] = json.loads(capsys.readouterr().out)["sources"]["RX J0806.3+1527"]["combinations"]
    for name in ("X16-1", "A2", "E2"):
        assert got[h5][name] == pytest.approx(got[orbit_file][name], rel=1e-6)
