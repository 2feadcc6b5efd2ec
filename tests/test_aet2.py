"""Second-generation A, E, T (issue 26 item 4): A2, E2, T2 of X16-1, Y16-1, Z16-1 as catalog entries, on data, in
Delta t and in the SNR.

Independent truth: PyTDI 2.2.1's ``pytdi.ortho`` A2, E2, T2 on the same LISA Instrument file (default noise: six
lasers, locking, clocks, ranging; 5 min at 4 Hz), to <= 1e-6 of the in-band rms (measured 3e-7, 5e-7, 6e-8 on the
10-minute file of tests/test_instrument_fullnoise.py); the exact y algebra (A2's y is (X16-1 - Z16-1)/sqrt 2 term
by term); and the network SNR, which does not depend on the basis of the channel space (A2, E2, T2 and X16-1,
Y16-1, Z16-1 span the same space, tdialgebra.evaluation.snr).
"""

import json
import logging
import warnings

import numpy as np
import pytest
import sympy as sp
from _interop import write_flexing_orbit

from tdialgebra.algebra.operators import Combination
from tdialgebra.algebra.orthogonal import ORTHOGONAL2, effective_delta_t, label
from tdialgebra.cli import main
from tdialgebra.io.catalog import find_entry

pytest.importorskip("lisainstrument")
pytdi = pytest.importorskip("pytdi")

FS = 4.0
N = 1200  # 5 min


@pytest.fixture(autouse=True)
def _quiet():
    logging.getLogger("pytdi").setLevel(logging.ERROR)
    logging.getLogger("lisainstrument").setLevel(logging.ERROR)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    from lisainstrument import Instrument

    d = tmp_path_factory.mktemp("aet2")
    orbit = write_flexing_orbit(d / "tianqin_flex.h5", hours=1.0)
    ins = Instrument(size=N, dt=1 / FS, orbits=str(orbit), orbit_dataset="tcb/ltt", seed=9, delay_isc_min=0.5,
                     delay_isc_max=0.7)
    path = d / "default_noise.h5"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ins.export_hdf5(str(path), overwrite=True)
    return orbit, path


def test_catalog_entries():
    for name, parts in ORTHOGONAL2.items():
        e = find_entry(name)
        assert e["generation"] == 2 and e["family"] == "optimal" and e["highest_level"] == "Ldot6"
        assert {c["name"]: sp.sympify(c["coefficient"]) for c in e["components"]} == parts
        assert all(e["sensitivity"]["S_h_per_hz"].values()) and e["links_used"] == ["1", "2", "3", "1'", "2'", "3'"]
        expected = None
        for c in e["components"]:
            term = Combination.from_loop(c["loop"], c["anchor"]) * sp.sympify(c["coefficient"])
            expected = term if expected is None else expected + term
        assert Combination.parse(e["y"]) == expected
    assert find_entry("A_opt")["generation"] == 1 and "first-generation" in find_entry("A_opt")["provenance"]["note"]
    assert label("E_opt") == "E_opt (first generation)" and label("E2") == "E2"


def test_catalog_show_names_the_generation(capsys):
    assert main(["catalog", "show", "T_opt"]) == 0
    assert capsys.readouterr().out.startswith("T_opt: first-generation")
    assert main(["catalog", "show", "T2"]) == 0
    assert capsys.readouterr().out.startswith("T2: second-generation")


def _inband_rel(ours, theirs, lo, hi):
    from tdialgebra.evaluation.timedomain.spectra import lowpass_taps

    h = lowpass_taps(0.4, 0.6, FS)
    d = np.convolve(ours[lo:hi] - theirs[lo:hi], h, "valid")
    r = np.convolve(theirs[lo:hi], h, "valid")
    return float(np.sqrt(np.mean(d ** 2) / np.mean(r ** 2)))


@pytest.mark.slow
def test_tdi_a2_e2_t2_equal_pytdi_ortho(files, tmp_path):
    from pytdi import ortho

    from tdialgebra.io.hdf5 import read_tdi
    from tdialgebra.io.lisainstrument import read_measurements

    _, path = files
    m = read_measurements(path)
    data = pytdi.Data.from_instrument(str(path))
    for name in ("A2", "E2", "T2"):
        out = tmp_path / f"{name}.h5"
        assert main(["tdi", name, "--data", str(path), "-o", str(out), "--no-progress", "--no-clock-correction"]) == 0
        ours, attrs = read_tdi(out)
        theirs = np.asarray(getattr(ortho, name).build(**data.args)(data.measurements)) / m.central_freq
        lo, hi = attrs["valid_lo"] + 50, attrs["valid_hi"] - 50
        assert hi - lo > N - 200 and np.all(np.isfinite(ours[lo:hi]))
        assert _inband_rel(ours, theirs, lo, hi) <= 1e-6, name
        assert json.loads(attrs["combination"]) == {c["name"]: c["weight"] for c in find_entry(name)["components"]}


def test_dt_of_a_linear_combination(files, capsys):
    """``tqtdi dt A2``: Delta t_eff from the parts' own ``tqtdi dt`` series (X16-1 starts at S1, Z16-1 at S3: independent
    lasers, so their weighted Delta t add in quadrature)."""
    orbit, _ = files
    got = {}
    for name in ("A2", "X16-1", "Z16-1"):
        assert main(["dt", name, "--orbit", str(orbit), "--cadence", "60", "--json"]) == 0
        got[name] = json.loads(capsys.readouterr().out)
    assert got["A2"]["components"] == {"X16-1": pytest.approx(2 ** -0.5), "Z16-1": pytest.approx(-(2 ** -0.5))}
    assert got["A2"]["parts_max_abs_s"]["X16-1"] == got["X16-1"]["max_abs"]
    rms = np.sqrt(0.5 * got["X16-1"]["rms"] ** 2 + 0.5 * got["Z16-1"]["rms"] ** 2)
    assert got["A2"]["rms"] == pytest.approx(rms, rel=1e-12)
    assert 0 < got["A2"]["max_abs"] < 1e-12
    assert main(["dt", "A_opt", "--orbit", str(orbit), "--cadence", "60"]) == 0
    assert "A_opt (first generation)" in capsys.readouterr().out
    assert float(effective_delta_t([(1.0, 1, np.array([1.0])), (1.0, 1, np.array([-1.0]))])[0]) == 0.0


def test_snr_default_network_is_second_generation(files, capsys):
    orbit, _ = files
    argv = ["snr", "vb:J0806", "--orbit", str(orbit), "--duration", "30min", "--step", "60", "--json"]
    assert main(argv) == 0
    res = json.loads(capsys.readouterr().out)["sources"]["RX J0806.3+1527"]
    assert list(res["combinations"]) == ["X16-1", "A2", "E2", "T2"] and res["combined"]["names"] == ["A2", "E2", "T2"]
    from tdialgebra.evaluation import snr
    from tdialgebra.io.gwsources import load_sources
    from tdialgebra.workflows.gw import load_track, snr_entries

    track = load_track(orbit)
    (src,) = load_sources("vb:J0806")
    lo = track.span[0] + 10.0
    xyz = snr.snr_track(src, snr_entries(["X16-1", "Y16-1", "Z16-1"]), track, lo, 1800.0, step=60.0,
                        combine=["X16-1", "Y16-1", "Z16-1"])["combined"]["network_snr"]
    aet = snr.snr_track(src, snr_entries(["A2", "E2", "T2"]), track, lo, 1800.0, step=60.0)["combined"]["network_snr"]
    assert aet == pytest.approx(xyz, rel=1e-9)


def test_a2_on_a_simulated_file_is_its_parts_combined(tmp_path):
    """On a ``tqtdi simulate`` file (stored light times, the paper's model): ``tdi A2`` equals (X16-1 - Z16-1)/sqrt 2
    of two separate ``tdi`` runs, sample for sample (the same processor per part; rounding only)."""
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.integrate import integrate
    from tdialgebra.io.hdf5 import read_tdi

    orbit = tmp_path / "orbit_cheb.npz"
    ChebyshevOrbit.fit(integrate("table1", years=0.001, progress=False)).save(orbit)
    sim = tmp_path / "sim.h5"
    assert main(["simulate", "--orbit", str(orbit), "--duration", "10m", "--seed", "4", "-o", str(sim)]) == 0
    out = {}
    for name in ("A2", "X16-1", "Z16-1"):
        assert main(["tdi", name, "--data", str(sim), "-o", str(tmp_path / f"{name}.h5"), "--no-progress"]) == 0
        out[name] = read_tdi(tmp_path / f"{name}.h5")
    a2, attrs = out["A2"]
    lo, hi = attrs["valid_lo"], attrs["valid_hi"]
    assert lo == max(out[n][1]["valid_lo"] for n in ("X16-1", "Z16-1")) and hi > lo
    expected = (out["X16-1"][0] - out["Z16-1"][0]) / np.sqrt(2)
    assert np.max(np.abs(a2[lo:hi] - expected[lo:hi])) <= 1e-14 * np.std(expected[lo:hi])
    assert np.all(np.isnan(a2[:lo])) and np.all(np.isnan(a2[hi:]))
