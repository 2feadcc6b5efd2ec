"""The first hour without a trap (issue 27): the notes and messages a new user meets.

- ``catalog rank --by dt`` tops with loops whose S_h is ~3e8 times X16-1's: a ``/ X16-1`` column and a note;
- a file of the wrong kind for an option (a measurement file as ``--orbit``, an orbit ``.npz`` as ``--data``):
  the message says what the option wants and what the file is;
- ``--years`` past the orbit's span and ``--sky`` with a leading minus: said, with the fix.
"""

import contextlib
import io

import numpy as np
import pytest
from _cli import run_cli
from _synthetic import DAY, circular

from tdialgebra.cli import main

_run = run_cli


@pytest.fixture(scope="module")
def orbit(tmp_path_factory):
    from orbits.chebyshev import ChebyshevOrbit

    d = tmp_path_factory.mktemp("first_hour")
    traj = circular(np.arange(0.0, 3 * DAY + 1, 3600.0))
    traj.save(d / "traj.npz")
    ChebyshevOrbit.fit(traj).save(d / "cheb.npz")
    return d


def test_rank_by_dt_notes_the_weak_response(orbit):
    from tdialgebra.workflows.catalogs import rank_catalog

    rows, _ = rank_catalog("dt", orbit=str(orbit / "cheb.npz"), top=10)
    x16 = next(r for r in rank_catalog("sensitivity")[0] if r["name"] == "X16-1")
    assert x16["S_h_vs_X16_1"] == 1.0
    for r in rows:  # the column is the ratio of the two recorded S_h
        assert r["S_h_vs_X16_1"] == pytest.approx(r["S_h_1e-02_per_hz"] / x16["S_h_1e-02_per_hz"], rel=1e-12)
    assert max(r["S_h_vs_X16_1"] for r in rows) > 1e8
    code, _, out = _run(["catalog", "rank", "--by", "dt", "--orbit", orbit / "cheb.npz", "--top", "10"])
    assert code == 0 and "/ X16-1" in out and "note: " in out and "times X16-1's" in out and "--by sensitivity" in out


@pytest.fixture(scope="module")
def measurements(orbit):
    out = orbit / "sim.h5"
    code, err, _ = _run(["simulate", "--orbit", orbit / "cheb.npz", "--duration", "10m", "--fs", "1", "-o", out,
                         "--no-progress"])
    assert code == 0, err
    return out


def test_wrong_kind_of_file_named(orbit, measurements):
    """A measurement file as --orbit, an orbit .npz as --data, a TDI output as either, a text file: one line
    with what the option wants and what the file is (before: 'not a lisaorbits orbit file', h5py's 'file
    signature not found')."""
    tdi = orbit / "tdi.h5"
    assert _run(["tdi", "X16-1", "--data", measurements, "--orbit", orbit / "cheb.npz", "-o", tdi])[0] == 0
    text = orbit / "notes.txt"
    text.write_text("not an orbit\n")
    cases = [(["dt", "X16-1", "--orbit", measurements], "is a measurement file of 'tqtdi simulate'", "--orbit wants an orbit"),
             (["snr", "vb:J0806", "--orbit", tdi], "is a TDI output of 'tqtdi tdi'", "--orbit wants an orbit"),
             (["sensitivity", "X16-1", "--orbit", measurements], "is a measurement file", "--orbit wants an orbit"),
             (["dt", "X16-1", "--orbit", text], "is neither HDF5 nor .npz", "--orbit wants an orbit"),
             (["tdi", "X", "--data", orbit / "cheb.npz", "-o", orbit / "t.h5"],
              "is an interpolated orbit of 'tqtdi orbit fit'", "--data wants a measurement file"),
             (["tdi", "X", "--data", orbit / "traj.npz", "-o", orbit / "t.h5"],
              "is a trajectory of 'tqtdi orbit integrate'", "--data wants a measurement file"),
             (["tdi", "X", "--data", tdi, "-o", orbit / "t.h5"], "is a TDI output", "--data wants a measurement file")]
    for argv, what, wants in cases:
        code, err, _ = _run(argv)
        assert code == 2 and len(err.strip().splitlines()) == 1 and what in err and wants in err, (argv, err)


def test_years_beyond_the_orbit_refused(orbit):
    """--years past the orbit's span: refused with the span (before: clamped to it silently)."""
    code, err, _ = _run(["dt", "X16-1", "--orbit", orbit / "cheb.npz", "--years", "0.01"])
    assert code == 2 and "--years 0.01 is longer than the orbit's span of 0.008214 years" in err, err
    code, err, _ = _run(["dt", "X16-1", "--orbit", orbit / "cheb.npz", "--years", "0.008"])
    assert code == 0, err


def test_negative_sky_hint():
    """'--sky -4.7,120' reads -4.7,120 as an option: the message shows the '--sky=' form."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), pytest.raises(SystemExit) as info:
        main(["sensitivity", "X16-1", "--sky", "-4.7,120"])
    err = err.getvalue()
    assert info.value.code == 2 and "--sky=-4.7,120" in err and len(err.strip().splitlines()) == 1, err
    code, _, out = _run(["sensitivity", "X16-1", "--sky=-4.7,120"])
    assert code == 0
