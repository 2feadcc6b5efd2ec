"""TianQin's three-month windows in the time domain (issue 26, item 2).

The windows have one home (tdialgebra.evaluation.schedule): the SNR's cell weights, the observed intervals and the
simulator's sample mask are the same formula, checked against each other. Then ``tqtdi simulate --schedule
tianqin`` across the first on -> off boundary (t = Q = 91.3125 d; the paper's Table-1 constellation on two-body
Kepler orbits over those days, cheap: no integration), two days at 0.05 Hz with a loud binary: the off day is a
gap (NaN and mask), the on day is the unscheduled run's bit for bit; ``tqtdi tdi`` processes the window and says
what it lost; ``tqtdi snr --data`` gives the API's answers, and the matched-filter SNR over seeds scatters as
N(rho, 1) around the optimal SNR predicted on the valid samples, which is the schedule-weighted optimal SNR less
the few samples the edges and the gap's widening took.
"""

import json
import math

import h5py
import numpy as np
import pytest

from orbits.links import LINKS
from tdialgebra.cli import main
from tdialgebra.evaluation.schedule import (
    QUARTER,
    observed_runs,
    observed_samples,
    observing_windows,
    on_time,
    schedule_weights,
)

FS = 0.05  # [Hz]
T0 = QUARTER - 86400.0  # one day before the first off window
SOURCE = {"format": "tqtdi-gw-sources/1", "sources": [{
    "type": "galactic_binary", "name": "loud J0806", "frequency": {"value": 6.22, "unit": "mHz"},
    "amplitude": 3e-21, "inclination": {"value": 38.0, "unit": "deg"},
    "ecliptic_latitude": {"value": -4.704, "unit": "deg"}, "ecliptic_longitude": {"value": 120.4425, "unit": "deg"}}]}
SEEDS = (1, 2, 3, 4)


def test_the_three_views_of_the_windows_agree():
    fs, t0 = 1.0 / 3600.0, -2.5 * QUARTER  # hourly samples over a year and a half, from before the epoch
    n = int(6 * QUARTER * fs)
    on = observed_samples(t0, fs, 0, n, "tianqin")
    t = t0 + np.arange(n) / fs
    # each sample against the windows listed by observing_windows (half-open)
    listed = np.zeros(n, dtype=bool)
    for lo, hi in observing_windows(t0, t0 + n / fs, "tianqin"):
        listed |= (t >= lo) & (t < hi)
    assert np.array_equal(on, listed)
    # the sample count against the weights' on-time, to a sample per window edge
    seen = float(schedule_weights(np.array([t0, t0 + n / fs]), "tianqin")[0]) * n / fs
    assert abs(on.sum() / fs - seen) <= 2 * len(observed_runs(on)) / fs
    assert seen == pytest.approx(float(on_time(t0 + n / fs) - on_time(t0)))
    assert observed_samples(0.0, 1.0, 0, 5, "continuous").all()
    assert len(observed_runs(on)) == 3 and on[int((0.5 * QUARTER - t0) * fs)]  # the first quarter is on


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.presets import load_elements
    from orbits.trajectory import Trajectory

    d = tmp_path_factory.mktemp("schedule")
    elements = load_elements("table1")
    t = np.arange(T0 - 86400.0, T0 + 3 * 86400.0 + 1.0, 600.0)
    states = [elements.to_state(dt=float(x)) for x in t]
    r, v = (np.stack([s[k] for s in states], axis=-1) for k in (0, 1))
    orbit = d / "orbit_cheb.npz"
    ChebyshevOrbit.fit(Trajectory(t, r, v)).save(orbit)
    src = d / "loud.json"
    src.write_text(json.dumps(SOURCE))
    return d, orbit, src


def _simulate(files, name, seed, *extra):
    d, orbit, src = files
    out = d / name
    assert main(["simulate", "--orbit", str(orbit), "--start", repr(T0), "--duration", "2d", "--fs", repr(FS),
                 "--no-laser", "--gw", str(src), "--seed", str(seed), "-o", str(out), "--no-progress", *extra]) == 0
    return out


def test_simulate_writes_the_off_window_as_a_gap(files, capsys):
    plain = _simulate(files, "plain.h5", 1)
    capsys.readouterr()
    windowed = _simulate(files, "windowed_1.h5", 1, "--schedule", "tianqin")
    assert "50% observed" in capsys.readouterr().out
    with h5py.File(plain) as a, h5py.File(windowed) as b:
        n = int(b.attrs["n"])
        on = observed_samples(T0, FS, 0, n, "tianqin")
        assert np.array_equal(b["mask"][()].astype(bool), on) and on[:4320].all() and not on[4320:].any()
        assert b.attrs["schedule"] == "tianqin" and b.attrs["observed_fraction"] == pytest.approx(0.5)
        for link in LINKS:
            assert a[link][()][on].tobytes() == b[link][()][on].tobytes()  # the on day: bit for bit
            assert np.isnan(b[link][()][~on]).all()


def test_tdi_processes_the_window_and_says_what_it_lost(files, capsys):
    d, _, _ = files
    windowed = _simulate(files, "windowed_1.h5", 1, "--schedule", "tianqin")
    capsys.readouterr()
    out = d / "x.h5"
    assert main(["tdi", "X16-1", "--data", str(windowed), "-o", str(out), "--plot", str(d / "x.png"), "--json",
                 "--no-progress"]) == 0
    summary = json.loads(capsys.readouterr().out)
    from tdialgebra.io.hdf5 import read_tdi

    values, attrs, mask = read_tdi(out, with_mask=True)
    runs = observed_runs(mask)
    assert len(runs) == 1  # the one on window, trimmed at its start by the edge and at its end by the gap's reach
    a, b = runs[0]
    assert a == attrs["valid_lo"] and b < 4320  # the window's first day, less the gap's reach before it
    assert 4320 - b <= round(attrs["gap_widening_s"] * FS)
    assert summary["lost_fraction"] == pytest.approx(1 - mask.mean()) and 0.5 < summary["lost_fraction"] < 0.51
    assert summary["schedule"] == "tianqin" and (d / "x_gaps.png").stat().st_size > 1000
    assert summary["valid_windows"] == attrs["valid_windows"] == 1
    assert np.all(values[attrs["valid_lo"]:attrs["valid_hi"]][~mask[attrs["valid_lo"]:attrs["valid_hi"]]] == 0.0)


def test_snr_from_windowed_data_is_the_schedule_weighted_optimal_snr(files, capsys):
    from tdialgebra.io.gwsources import load_sources
    from tdialgebra.workflows.gw import data_snr, snr_entries

    d, orbit, src = files
    names = ("X16-1", "A_opt", "E_opt")
    z = []
    for seed in SEEDS:
        path = _simulate(files, f"windowed_{seed}.h5", seed, "--schedule", "tianqin")
        api = data_snr(load_sources(str(src)), snr_entries(names), path, orbit)
        if seed == SEEDS[0]:  # the command line gives the API's answers
            capsys.readouterr()
            assert main(["snr", str(src), "--orbit", str(orbit), "--data", str(path), "--combinations",
                         ",".join(names), "--json"]) == 0
            cli = json.loads(capsys.readouterr().out)
            assert cli["combinations"] == json.loads(json.dumps(api["combinations"]))
        for name in names:
            c = api["combinations"][name]
            # the template's SNR on the valid samples is Eq. 2 on them (two routes, no noise)
            assert c["optimal_snr"] == pytest.approx(c["predicted_snr"], rel=1e-3)
            # which is the schedule-weighted optimal SNR less what the edges and the gap's reach took
            assert c["observed_fraction"] == pytest.approx(0.5)
            lost = c["observed_fraction"] - c["valid_fraction"]
            assert 0 < lost < 0.01
            assert c["predicted_snr"] == pytest.approx(c["scheduled_snr"] * math.sqrt(c["valid_fraction"] /
                                                                                       c["observed_fraction"]),
                                                       rel=2e-3)
            dz = c["matched_filter_snr"] - c["optimal_snr"]
            assert abs(dz) < 4.0  # the matched filter scatters as N(0, 1) around the optimal SNR (~70 here)
            if name != "X16-1":  # A and E: independent noises (coherence < 1e-3), so their scatter can be pooled
                z.append(dz)
    z = np.array(z)
    assert abs(z.mean()) < 3.0 / math.sqrt(z.size)


def test_two_windows_across_a_three_month_gap(tmp_path, capsys):
    """Fifteen days before the first off window and fifteen after it (121 d at 0.005 Hz, a 1 mHz binary): the
    output has two valid windows, each processed apart from the 91-day gap, and the SNR sums the windows."""
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.presets import load_elements
    from orbits.trajectory import Trajectory
    from tdialgebra.io.gwsources import load_sources
    from tdialgebra.io.hdf5 import read_tdi
    from tdialgebra.workflows.gw import data_snr, snr_entries

    t0 = QUARTER - 15 * 86400.0
    elements = load_elements("table1")
    t = np.arange(t0 - 86400.0, t0 + 123 * 86400.0, 1800.0)
    states = [elements.to_state(dt=float(x)) for x in t]
    r, v = (np.stack([s[k] for s in states], axis=-1) for k in (0, 1))
    orbit = tmp_path / "orbit_cheb.npz"
    ChebyshevOrbit.fit(Trajectory(t, r, v)).save(orbit)
    source = json.loads(json.dumps(SOURCE))
    source["sources"][0]["frequency"]["value"] = 1.0  # [mHz]: 0.2 fs
    src = tmp_path / "mhz.json"
    src.write_text(json.dumps(source))
    sim = tmp_path / "w.h5"
    assert main(["simulate", "--orbit", str(orbit), "--start", repr(t0), "--duration", "121d", "--fs", "0.005",
                 "--no-laser", "--gw", str(src), "--schedule", "tianqin", "-o", str(sim), "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["tdi", "X16-1", "--data", str(sim), "-o", str(tmp_path / "x.h5"), "--json", "--no-progress"]) == 0
    summary = json.loads(capsys.readouterr().out)
    _, attrs, mask = read_tdi(tmp_path / "x.h5", with_mask=True)
    on = observed_samples(t0, 0.005, 0, mask.size, "tianqin")
    assert summary["valid_windows"] == 2 and len(observed_runs(on)) == 2
    assert not (mask & ~on).any()  # nothing valid off the windows
    for a, b in observed_runs(on):  # each window loses at most the gap's reach at its ends (and the file's edges)
        reach = round(attrs["gap_widening_s"] * 0.005) + attrs["valid_lo"]
        assert mask[a:b].sum() >= (b - a) - 2 * reach
    r = data_snr(load_sources(str(src)), snr_entries(["A_opt", "E_opt"]), sim, orbit)
    for c in r["combinations"].values():
        assert c["observed_fraction"] == pytest.approx((15.0 + 106.0 - QUARTER / 86400.0) / 121.0, rel=1e-12)
        assert abs(c["matched_filter_snr"] - c["optimal_snr"]) < 4.0  # N(rho, 1), rho ~ 9
        assert c["predicted_snr"] == pytest.approx(c["scheduled_snr"] * math.sqrt(c["valid_fraction"] /
                                                                                   c["observed_fraction"]), rel=2e-3)
