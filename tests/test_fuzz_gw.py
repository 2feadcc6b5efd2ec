"""Issue 19, second pass: the GW and SNR inputs (SOURCES JSON, strain tables, lisaorbits positions, LISA GW
Response files) and the options landed since the first corpus either refuse cleanly (exit 2, one line naming
the file and the field) or give a checked result; never a traceback, exit 70, a silently wrong exit 0, a
hang on a FIFO or a device, or a replaced input. The cases are data in ``tests/fuzz_gw_corpus.py`` (also
tallied by ``benchmarks/fuzz_cli.py``)."""

import hashlib
import json
import math
from pathlib import Path

import h5py
import numpy as np
import pytest
from fuzz_corpus import run, tally
from fuzz_gw_corpus import BINARY, _doc, _quiet, gw_invocations, hostile_positions, hostile_sources, hostile_strain

from orbits.base.errors import InputError
from tdialgebra.evaluation.gw.sources import GalacticBinary
from tdialgebra.io.gwfile import read_gw_file
from tdialgebra.io.gwsources import check_band, load_sources


@pytest.fixture(scope="module")
def fx(tmp_path_factory):
    from fuzz_corpus import make_fixtures

    folder = tmp_path_factory.mktemp("gwfuzz")
    fixtures = make_fixtures(folder / "fx")
    lo = folder / "lo.h5"
    assert _quiet(["orbit", "export", fixtures["cheb"], "-o", lo, "--dt", "600", "--duration", "2d", "--no-progress"]) == 0
    fixtures["lo"] = str(lo)
    fixtures["folder"] = folder
    return fixtures


def _refused(argv, *words):
    code, out, err, tb = run([str(a) for a in argv])
    assert tb is None and "Traceback" not in err, tb or err
    assert code == 2 and len(err.splitlines()) == 1 and err.startswith("tqtdi: error: "), (code, err)
    for w in words:
        assert w in err, (w, err)
    return err


def _gw(fx, sources, orbit=None, out=None):
    return ["gw-response", sources, "--orbit", orbit or fx["cheb"], "--duration", "1h", "--fs", "0.1", "--no-progress",
            "-o", out or str(fx["folder"] / "g.h5")]


@pytest.mark.timeout(300)
def test_hostile_sources_files_refused_by_name(fx):
    """Every crafted SOURCES file the corpus expects refused is one line naming the file or the source; the
    valid variants give a file."""
    cases = hostile_sources(fx["folder"] / "src")
    for name, path, _, expect in cases:
        if expect == "refuse":
            err = _refused(_gw(fx, path))
            assert "src_" in err or "source 'b'" in err or "b:" in err, (name, err)
        elif expect == "ok":
            code, out, err, tb = run(_gw(fx, path))
            assert code == 0 and tb is None, (name, err)


@pytest.mark.timeout(300)
def test_hostile_strain_tables_refused_by_name(fx):
    """Strain tables: FIFOs and devices refused before any open (they would block or never end), HDF5 datasets
    checked by filecheck (types, shapes, links, finiteness), text rows checked; each message names the table."""
    for name, path, expect in hostile_strain(fx["folder"] / "strain"):
        if expect == "refuse":
            err = _refused(_gw(fx, path))
            assert "table" in err or ".h5" in err or ".txt" in err, (name, err)
        elif expect == "ok":
            code, out, err, tb = run(_gw(fx, path))
            assert code == 0 and tb is None, (name, err)


@pytest.mark.timeout(300)
def test_hostile_positions_refused(fx):
    """lisaorbits files whose tcb/x, tcb/v are NaN, text, complex, of the wrong shape, external, not a
    constellation, or inconsistent with the file's light times: refused naming the file and the dataset."""
    for name, path, expect in hostile_positions(fx["lo"], fx["folder"] / "pos"):
        if expect == "refuse":
            err = _refused(["snr", "vb:J0806", "--orbit", path, "--duration", "1d", "--combinations", "X16-1"])
            assert Path(path).name in err, (name, err)


def test_positions_scaled_against_light_times(fx, tmp_path):
    """Positions 1 % larger than the light times say are refused (the check is relative 1e-3); the exported
    file itself passes (its positions and light times come from one orbit)."""
    from tdialgebra.io.positions import GEOMETRY_TOLERANCE, FilePositions

    FilePositions(fx["lo"])
    bad = tmp_path / "scaled.h5"
    bad.write_bytes(Path(fx["lo"]).read_bytes())
    with h5py.File(bad, "r+") as f:
        x = f["tcb/x"][()]
        f["tcb/x"][...] = x * (1 + 10 * GEOMETRY_TOLERANCE)
    with pytest.raises(InputError, match="agree with the light times"):
        FilePositions(bad)


def test_check_band_analytic():
    """f(t) = f + fdot (t - t_ref): f = 1 mHz, fdot = -1e-6 Hz/s reaches zero at t_ref + 1000 s exactly; a span
    ending before it passes, one containing it is refused; the Nyquist bound is strict (f < fs / 2)."""
    b = GalacticBinary(name="b", amplitude=1e-22, frequency=1e-3, fdot=-1e-6, t_ref=500.0)
    check_band([b], 0.0, 1499.0)
    with pytest.raises(InputError, match="reaches f = 0 at t = 1500 s"):
        check_band([b], 0.0, 1501.0)
    c = GalacticBinary(name="c", amplitude=1e-22, frequency=0.05, fdot=0.0)
    check_band([c], 0.0, 10.0, fs=0.1000001)
    with pytest.raises(InputError, match="Nyquist"):
        check_band([c], 0.0, 10.0, fs=0.1)


def _digest(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def test_outputs_never_replace_sources_or_strain_tables(fx, tmp_path):
    """snr -o / --plot onto the SOURCES file, gw-response and simulate --gw -o onto a strain table the JSON
    names: refused, the inputs unchanged."""
    src = tmp_path / "sources.csv"
    src.write_text(json.dumps(_doc(BINARY)))
    before = _digest(src)
    _refused(["snr", src, "--orbit", fx["cheb"], "--duration", "1d", "--combinations", "X16-1", "-o", src], "--output")
    assert _digest(src) == before
    png = tmp_path / "sources.png"  # a JSON file may have any name
    png.write_text(json.dumps(_doc(BINARY)))
    before = _digest(png)
    _refused(["snr", png, "--orbit", fx["cheb"], "--duration", "1d", "--combinations", "X16-1", "--plot", png], "--plot")
    assert _digest(png) == before
    strain = [c for c in hostile_strain(tmp_path / "strain") if c[0] == "h5_ok"][0][1]
    table = Path(strain).parent / "h5_ok.h5"
    before = _digest(table)
    _refused(_gw(fx, strain, out=str(table)), "--output")
    _refused(["simulate", "--gw", strain, "--orbit", fx["cheb"], "--duration", "1h", "--fs", "0.1", "--no-progress",
              "-o", table], "--output")
    assert _digest(table) == before


def test_work_bounds(fx, tmp_path, monkeypatch):
    """sources x samples (gw-response, simulate --gw) and sources x combinations x cells (snr) are bounded, the
    estimate said (the bounds lowered here so that two sources exceed them; the values are the documented ones)."""
    from tdialgebra.cli import gw as gwcli
    from tdialgebra.cli import snr as snrcli

    assert gwcli.MAX_SOURCE_SAMPLES == 1e11 and snrcli.MAX_WORK == 2e9
    two = tmp_path / "two.json"
    two.write_text(json.dumps(_doc(*[dict(BINARY, name=f"b{i}") for i in range(2)])))
    monkeypatch.setattr(gwcli, "MAX_SOURCE_SAMPLES", 500.0)  # 2 sources x 360 samples = 720
    monkeypatch.setattr(snrcli, "MAX_WORK", 40.0)  # 2 x 1 x 24 cells = 48
    _refused(_gw(fx, two), "720 source-samples", " h at the measured")
    _refused(["simulate", "--gw", two, "--orbit", fx["cheb"], "--duration", "1h", "--fs", "0.1", "--no-progress",
              "-o", tmp_path / "s.h5"], "720 source-samples")
    _refused(["snr", two, "--orbit", fx["cheb"], "--duration", "1d", "--combinations", "X16-1"], "= 48 (about")


def _gw_file(path, change=None):
    t = np.arange(100)
    with h5py.File(path, "w") as f:
        f.attrs.update({"version": "3.0.2", "t0": 10.0, "dt": 0.25, "size": np.int64(100)})
        f["tcb/y"] = 1e-21 * np.sin(np.outer(t, np.arange(1, 7)))
        if change:
            change(f)


def test_read_gw_file_round_trip_and_hostile(tmp_path):
    """A GW file's samples and grid read back exactly; damaged ones are InputErrors naming the attribute or
    dataset (no exit 70 from h5py, no NaN or text samples, no external data)."""
    good = tmp_path / "ok.h5"
    _gw_file(good)
    t, y, attrs = read_gw_file(good)
    assert t[0] == 10.0 and t[-1] == 10.0 + 99 * 0.25 and attrs["version"] == "3.0.2"
    with h5py.File(good) as f:
        raw = f["tcb/y"][()]
    assert np.array_equal(np.stack([y[link] for link in y], axis=1), raw)

    def rep(name, data):
        return lambda f: (f.__delitem__(name), f.__setitem__(name, data))

    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["y"] = np.zeros((100, 6))
    hostile = {
        "nan": (rep("tcb/y", np.full((100, 6), np.nan)), "tcb/y"),
        "huge": (rep("tcb/y", np.full((100, 6), 1e300)), "tcb/y"),
        "strings": (rep("tcb/y", np.full((100, 6), b"x")), "type"),
        "complex": (rep("tcb/y", np.zeros((100, 6), complex)), "complex"),
        "shape": (rep("tcb/y", np.zeros((99, 6))), "shape"),
        "external": (lambda f: (f.__delitem__("tcb/y"), f.__setitem__("tcb/y", h5py.ExternalLink(str(other), "/y"))),
                     "external link"),
        "size_text": (lambda f: f.attrs.__setitem__("size", "100"), "size"),
        "dt_zero": (lambda f: f.attrs.__setitem__("dt", 0.0), "dt"),
        "t0_nan": (lambda f: f.attrs.__setitem__("t0", math.nan), "t0"),
        "version_bytes": (lambda f: f.attrs.__setitem__("version", np.bytes_(b"\xff")), "version"),
        "missing": (lambda f: f.__delitem__("tcb/y"), "tcb/y"),
    }
    for name, (change, word) in hostile.items():
        p = tmp_path / f"{name}.h5"
        _gw_file(p, change)
        with pytest.raises(InputError, match=word):
            read_gw_file(p)
    cut = tmp_path / "cut.h5"
    cut.write_bytes(good.read_bytes()[:2000])
    with pytest.raises(InputError):
        read_gw_file(cut)


def test_builtin_names_and_duplicates():
    """vb: names: unknown and overlong ones refused in one short line; repeats collapse to one source."""
    with pytest.raises(InputError, match="no verification binary") as e:
        load_sources("vb:" + "x" * 10_000)
    assert len(str(e.value)) < 2000
    assert [s.name for s in load_sources("vb:J0806,vb:J0806")] == [load_sources("vb:J0806")[0].name]


@pytest.mark.benchmark
@pytest.mark.timeout(1800)
def test_gw_corpus_tally(tmp_path):
    """The whole GW corpus (about 620 invocations, ~3 min): every case refused cleanly or correct."""
    cases, fixtures = gw_invocations(tmp_path)
    counts, failures = tally(cases, fixtures, tmp_path / "out")
    print(f"\ngw corpus: {json.dumps(counts)}")
    assert counts["tried"] == counts["refused"] + counts["correct"], (counts, failures[:10])


# ------------------------------------------------------------------- LISA Instrument: every measurement kind

from fuzz_gw_corpus import instrument_file as _instrument_file  # noqa: E402


def test_instrument_every_measurement_kind_validated(tmp_path):
    """Sidebands, offsets, tmi/ref and mprs go through filecheck like the carrier fluctuations: a valid file reads
    back exactly; NaN, text, complex, huge, external or incomplete groups are InputErrors naming the dataset."""
    from tdialgebra.io.lisainstrument import read_measurements

    good = _instrument_file(tmp_path / "ok.h5")
    data = read_measurements(good)
    with h5py.File(good) as f:
        assert np.array_equal(data.mprs()["3"], f["mprs/12"][()])  # project link 3 = LISA 12
        assert np.array_equal(data.measurement("ref", "usb")["3"], f["debug/ref_usb_fluctuations/12"][()])

    def rep(name, value):
        return lambda f: (f.__delitem__(name), f.__setitem__(name, value))

    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = np.zeros(64)
    hostile = {
        "mprs_nan": (rep("mprs/23", np.full(64, np.nan)), "mprs/23"),
        "mprs_huge": (rep("mprs/23", np.full(64, 1e300)), "mprs/23"),
        "mprs_text": (rep("mprs/23", np.full(64, b"x")), "mprs/23"),
        "mprs_short": (rep("mprs/23", np.zeros(10)), "mprs/23"),
        "mprs_missing": (lambda f: f.__delitem__("mprs/32"), "mprs/32"),
        "mprs_external": (rep("mprs/21", h5py.ExternalLink(str(other), "/x")), "external link"),
        "usb_complex": (rep("debug/ref_usb_fluctuations/13", np.zeros(64, complex)), "complex"),
        "usb_inf": (rep("debug/sci_usb_fluctuations/13", np.full(64, np.inf)), "sci_usb_fluctuations/13"),
        "offset_text": (rep("debug/tmi_carrier_offsets/12", np.bytes_(b"1e7")), "tmi_carrier_offsets/12"),
        "offset_huge": (rep("debug/sci_carrier_offsets/12", np.float64(1e300)), "sci_carrier_offsets/12"),
        "index_text": (lambda f: f["debug/sci_usb_offsets/12"].attrs.__setitem__("index_start", "0"), "index_start"),
        "group_external": (lambda f: (f.__delitem__("debug/tmi_usb_offsets"),
                                      f.__setitem__("debug/tmi_usb_offsets", h5py.ExternalLink(str(other), "/"))),
                           "external link"),
    }
    for name, (change, word) in hostile.items():
        p = _instrument_file(tmp_path / f"{name}.h5", change)
        with pytest.raises(InputError, match=word):
            read_measurements(p)
    bad = _instrument_file(tmp_path / "cli.h5", hostile["mprs_nan"][0])
    _refused(["tdi", "X16-1", "--data", bad, "-o", tmp_path / "t.h5"], "mprs/23", "cli.h5")
