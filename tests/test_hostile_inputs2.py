"""Hostile inputs, second independent pass (benchmarks/hostile_pass2.py): every case it found mishandled, as a test.

- special files at every kind of input path (a FIFO blocked ``tqtdi orbit metrics --orbit fifo.npz`` forever; a
  loop of symbolic links gave an internal error from ``Path.resolve``): refused at once, one line naming the path;
- the public workflow functions called from Python with hostile arguments: InputError naming the argument,
  never a TypeError/AttributeError from inside, never ``True`` taken as a path (``open(True)`` is standard output);
- strain tables sampled too coarsely for their wave (aliased) or used at a sampling below their band, and
  lisaorbits files whose velocities are not the derivative of their positions: refused.
"""

import contextlib
import io
import json
import os
from pathlib import Path

import numpy as np
import pytest
from fuzz_corpus import craft, make_fixtures, transform

from orbits.base.errors import InputError
from tdialgebra.cli import main

LOOP_X = "->3'322' <-33'2'2"


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("hostile2")
    p = make_fixtures(folder)
    p["folder"] = folder
    return p


def _special(folder, ext):
    """(kind, path) of hostile special files with extension ``ext``."""
    d = Path(folder) / f"special{ext.replace('.', '_')}"
    d.mkdir(exist_ok=True)
    fifo, zero, adir, loop, sparse = (d / f"{k}{ext}" for k in ("fifo", "zero", "adir", "loop", "sparse"))
    if not fifo.exists():
        os.mkfifo(fifo)
        os.symlink("/dev/zero", zero)
        adir.mkdir()
        os.symlink(loop.name, loop)
        with open(sparse, "wb") as fh:
            fh.truncate(10 << 30)  # 10 GB, no block written
    return [("fifo", fifo), ("dev_zero", zero), ("directory", adir), ("symlink_loop", loop), ("sparse_10GB", sparse)]


def _run(argv):
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        code = main([str(a) for a in argv])
    return code, err.getvalue()


USES = [
    ("orbit metrics", ".npz", lambda p, x, o: ["orbit", "metrics", x]),
    ("orbit fit", ".npz", lambda p, x, o: ["orbit", "fit", x, "-o", o / "f.npz"]),
    ("orbit fit --reference", ".npz", lambda p, x, o: ["orbit", "fit", p["traj"], "--report", "--reference", x,
                                                       "-o", o / "f.npz"]),
    ("orbit integrate --elements", ".json", lambda p, x, o: ["orbit", "integrate", "--elements", x, "-o", o / "i.npz"]),
    ("orbit integrate --ephemeris", ".bsp", lambda p, x, o: ["orbit", "integrate", "--ephemeris", x, "-o", o / "i.npz"]),
    ("orbit campaign --elements", ".json", lambda p, x, o: ["orbit", "campaign", "--elements", x, "--sigma", "a_km=1",
                                                            "-o", o / "c.json"]),
    ("orbit optimize --checkpoint", ".json", lambda p, x, o: ["orbit", "optimize", "--checkpoint", x, "--resume",
                                                              "-o", o / "o.json"]),
    ("dt --orbit", ".npz", lambda p, x, o: ["dt", "X16-1", "--orbit", x]),
    ("check --orbit", ".npz", lambda p, x, o: ["check", LOOP_X, "--orbit", x]),
    ("catalog rank --dt-table", ".csv", lambda p, x, o: ["catalog", "rank", "--by", "dt", "--dt-table", x]),
    ("snr SOURCES", ".json", lambda p, x, o: ["snr", x, "--orbit", p["cheb"]]),
    ("tdi --data", ".h5", lambda p, x, o: ["tdi", "X", "--data", x, "-o", o / "t.h5"]),
]


@pytest.mark.timeout(60)
@pytest.mark.parametrize("label,ext,make", USES, ids=[u[0] for u in USES])
def test_special_files_refused_at_once(files, label, ext, make):
    """A FIFO, /dev/zero, a folder, a loop of symbolic links, a 10 GB sparse file at an input path: exit 2 at
    once with one line naming the path (before: the FIFO blocked, the loop was an internal
    error)."""
    for kind, path in _special(files["folder"], ext):
        code, err = _run(make(files, path, files["folder"]))
        lines = err.strip().splitlines()
        assert code == 2 and len(lines) == 1 and lines[0].startswith("tqtdi: error: "), (label, kind, err)
        assert path.name in lines[0], (label, kind, err)


@pytest.mark.timeout(30)
def test_strain_table_special_files(files):
    """A sources file naming a strain table that is a FIFO or device: refused, the table's path named."""
    folder = files["folder"]
    for kind, path in _special(folder, ".txt"):
        doc = folder / f"src_{kind}.json"
        doc.write_text(json.dumps([{"type": "strain_table", "name": "T", "file": str(path)}]))
        code, err = _run(["snr", doc, "--orbit", files["cheb"]])
        assert code == 2 and path.name in err and len(err.strip().splitlines()) == 1, (kind, err)


# ------------------------------------------------------------------------------------------------- the API

@pytest.fixture(scope="module")
def api(files):
    import tdialgebra as td

    track = td.load_track(files["cheb"])
    return {"td": td, "track": track, "config": td.simulation_config(files["cheb"], 60.0, fs=1.0)}


def _api_cases(files, api):
    td, o = api["td"], files["folder"]
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.lighttime import light_time_table

    orbit = ChebyshevOrbit.load(files["cheb"])
    return [
        ("duration", lambda: td.simulation_config(files["cheb"], None, fs=1.0)),
        ("fs", lambda: td.simulation_config(files["cheb"], 60.0, fs=1e30)),
        ("fs", lambda: td.simulation_config(files["cheb"], 60.0, fs=True)),
        ("seed", lambda: td.simulation_config(files["cheb"], 60.0, fs=1.0, seed="x")),
        ("laser", lambda: td.simulation_config(files["cheb"], 60.0, fs=1.0, laser="no")),
        ("orbit", lambda: td.simulation_config(1.5, 60.0, fs=1.0)),
        ("config", lambda: td.simulate_to_file(None, o / "s.h5")),
        ("chunk", lambda: td.simulate_to_file(api["config"], o / "s.h5", chunk=1e30)),
        ("output", lambda: td.simulate_to_file(api["config"], None)),
        ("duration", lambda: td.simulate_to_file(api["config"], o / "s.h5", duration=1e300)),
        ("data", lambda: td.apply_to_file("X", True, o / "t.h5")),
        ("measurement file", lambda: td.open_measurements(1)),
        ("generation", lambda: td.rank_catalog("beams", generation=True)),
        ("cadence", lambda: td.rank_catalog("dt", orbit=files["cheb"], cadence=0)),
        ("generation", lambda: td.select_entries(generation=True)),
        ("orbit", lambda: light_time_table(files["cheb"])),
        ("shapiro", lambda: light_time_table(orbit, cadence=21600.0, shapiro=1.0)),
        ("entries", lambda: td.sensitivity_table([], td.nominal_geometry(), [1e-2])),
        ("f", lambda: td.sensitivity_table([td.sensitivity_entry("X16-1")], td.nominal_geometry(), [1e300])),
        ("track", lambda: td.snr_table(td.load_sources("vb:J0806"), td.snr_entries(), "x", 0.0, 86400.0)),
        ("duration", lambda: td.snr_table(td.load_sources("vb:J0806"), td.snr_entries(), api["track"], 0.0, 1e300)),
        ("n", lambda: td.gw_response_to_file("vb:J0806", files["cheb"], o / "g.h5", 1.5, 1.0)),
        ("fs", lambda: td.gw_response_to_file("vb:J0806", files["cheb"], o / "g.h5", 60, [1.0])),
        ("sources", lambda: td.gw_response_to_file(1.5, files["cheb"], o / "g.h5", 60, 1.0)),
        ("orbit", lambda: td.load_track({})),
        ("data", lambda: td.TdiJob("X", "x.h5")),
    ]


@pytest.mark.timeout(60)
def test_api_hostile_arguments(files, api):
    """Each raises InputError naming the argument (before: TypeError, AttributeError, ValueError from int(),
    OverflowError, or an accepted absurd value; ``open_measurements(1)`` opened file descriptor 1)."""
    for name, call in _api_cases(files, api):
        with pytest.raises(InputError) as info:
            call()
            raise AssertionError(f"accepted: {name}")
        assert name in str(info.value), (name, str(info.value))


# ------------------------------------------------------------------------------------------- GW consistency

def _table(folder, name, t, hp, hc):
    path = Path(folder) / f"{name}.txt"
    np.savetxt(path, np.column_stack([t, hp, hc]))
    doc = Path(folder) / f"{name}.json"
    doc.write_text(json.dumps([{"type": "strain_table", "name": name, "file": path.name,
                                "ecliptic_latitude": {"value": 10, "unit": "deg"},
                                "ecliptic_longitude": {"value": 20, "unit": "deg"}}]))
    return str(doc)


@pytest.mark.timeout(30)
def test_strain_table_aliasing(files):
    """A 0.03 Hz wave sampled every 10 s (3.3 samples per cycle; half Nyquist 0.025 Hz) and a wave above the
    Nyquist frequency (0.07 Hz, seen folded to 0.03 Hz) are refused as under-sampled; a 1 mHz wave on the same
    grid (100 samples per cycle) is read, its band edge near 1 mHz, and refused only at a sampling whose Nyquist
    frequency is below it."""
    from tdialgebra.io.gwsources import check_band, load_sources

    folder = files["folder"]
    t = np.arange(0.0, 40_000.0, 10.0)
    for f in (0.03, 0.07):
        doc = _table(folder, f"tone{f}", t, 1e-21 * np.sin(2 * np.pi * f * t), 0 * t)
        with pytest.raises(InputError, match=r"under-sampled.*allowed"):
            load_sources(doc)
    doc = _table(folder, "slow", t, 1e-21 * np.sin(2 * np.pi * 1e-3 * t), 1e-21 * np.cos(2 * np.pi * 1e-3 * t))
    (src,) = load_sources(doc)
    assert 0.9e-3 <= src.meta["band_hz"] < 2e-3
    check_band([src], 0.0, t[-1], fs=0.01)  # Nyquist 5 mHz: fine
    with pytest.raises(InputError, match=r"Nyquist frequency 0.001 Hz.*alias"):
        check_band([src], 0.0, t[-1], fs=0.002)


@pytest.mark.timeout(60)
def test_lisaorbits_velocities_must_match_positions(files):
    """``tcb/v`` reversed, doubled or one sample late against ``tcb/x``: refused, naming tcb/v, the sample and the
    tolerance; the exported file itself (velocities the derivative of the positions) is accepted."""
    from tdialgebra.io.positions import FilePositions

    folder = files["folder"]
    ok = folder / "exported.h5"
    assert _run(["orbit", "export", files["cheb"], "-o", ok, "--dt", "3600", "--no-progress"])[0] == 0
    FilePositions(ok)
    for label, change in (("reversed", lambda v: -v), ("doubled", lambda v: 2.0 * v),
                          ("late", lambda v: np.concatenate([v[:1], v[:-1]]))):
        bad = craft(ok, folder / f"v_{label}.h5", transform("tcb/v", change))
        with pytest.raises(InputError, match=r"tcb/v of S\d \([xyz]\) at sample \d+ .* allowed: velocities"):
            FilePositions(bad)


@pytest.mark.timeout(60)
def test_lisaorbits_light_time_rates_must_match(files):
    """``tcb/d_ltt`` reversed or doubled against ``tcb/ltt`` (the light-time provider interpolates both as cubic
    Hermite values and slopes): refused, naming the datasets; the exported file is accepted."""
    from tdialgebra.io.lisaorbits import load_lisaorbits

    folder = files["folder"]
    ok = folder / "exported_lt.h5"
    assert _run(["orbit", "export", files["cheb"], "-o", ok, "--dt", "3600", "--no-progress"])[0] == 0
    load_lisaorbits(ok)
    for label, change in (("reversed", lambda v: -v), ("doubled", lambda v: 2.0 * v)):
        bad = craft(ok, folder / f"dltt_{label}.h5", transform("tcb/d_ltt", change))
        with pytest.raises(InputError, match=r"tcb/d_ltt at sample \d+, column \d .* finite differences of tcb/ltt"):
            load_lisaorbits(bad)
