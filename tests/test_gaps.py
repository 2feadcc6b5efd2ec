"""Gaps in measurement files (issue 26, item 1; DESIGN "Operations"; docs/howto/gaps.md).

A NaN sample, or a 0 in a file's ``mask``, is missing. The truth the processor is held to, computed apart from
its prefix-sum implementation: output sample i is lost exactly when, for some term k (link l_k, event offset
s_k(i) samples), the stencil's nodes ``i + floor(s_k) - (N - 1)/2 .. i + floor(s_k) + (N + 1)/2`` meet a missing
sample of l_k (interval arithmetic per term, :func:`rule_lost`); every other sample equals the ungapped run's
bit for bit. Gaps of one sample, one second and one hour at 4 Hz; one month at 0.01 Hz (cheap: 79,000
samples). Then the files: this toolkit's (NaN runs and the mask, through ``tqtdi tdi``) and LISA Instrument's
(the mask dataset we define, and NaN runs), and the hostile-file rules (inf and lying masks refused by name).
"""

import json
import logging
import math
import shutil
import warnings

import h5py
import numpy as np
import pytest
from _interop import tianqin_flexing_orbit, tianqin_like_orbit

from orbits.base.errors import InputError
from orbits.links import LINKS
from tdialgebra.cli import main
from tdialgebra.evaluation.compile import SinusoidalArms, compile_loop
from tdialgebra.evaluation.timedomain.process import Processor, apply_combination
from tdialgebra.io.hdf5 import read_tdi
from tdialgebra.workflows.deltat import combination_entry

ORDER = 31


def compiled(name="X16-1"):
    e = combination_entry(name)
    return compile_loop(e["loop"], anchor=e.get("anchor"), name=name)


def rule_lost(proc, gaps, i0=0, i1=None, order=ORDER):
    """Lost outputs by the DESIGN rule, from the processor's own shifts: {link: [(g0, g1)]} missing samples."""
    i1 = proc.n if i1 is None else i1
    shifts, _ = proc.shifts(i0, i1)
    i = np.arange(i0, i1)
    npt, first_node = order + 1, -(order - 1) // 2
    lost = np.zeros(i1 - i0, dtype=bool)
    for k, (link, _, _) in enumerate(proc.terms):
        first = i + np.floor(shifts[k]).astype(np.int64) + first_node
        for g0, g1 in gaps.get(link, ()):
            lost |= (first < g1) & (first + npt > g0)
    return lost


def with_gaps(y, gaps):
    out = {link: v.copy() for link, v in y.items()}
    for link, runs in gaps.items():
        for g0, g1 in runs:
            out[link][g0:g1] = np.nan
    return out


def noise(n, seed=5):
    rng = np.random.default_rng(seed)
    return {link: rng.standard_normal(n) for link in LINKS}


@pytest.mark.parametrize("shift", [0.0, 2.0, -3.3, 0.5])  # on a node (one sample read) and between nodes
def test_the_primitive_flags_the_whole_stencil(shift):
    from tdialgebra.evaluation.timedomain.lagrange import timeshift

    order, n, g = 7, 200, 100
    x = np.sin(0.05 * np.arange(n))
    y = x.copy()
    y[g] = np.nan
    a, b = timeshift(x, shift, order), timeshift(y, shift, order)
    first = np.arange(n) + math.floor(shift) - (order - 1) // 2  # the stencil: first .. first + order
    hit = (first <= g) & (first + order >= g)
    assert np.array_equal(np.isnan(b) & ~np.isnan(a), hit) and hit.sum() == order + 1
    keep = ~np.isnan(b)
    assert a[keep].tobytes() == b[keep].tobytes()


@pytest.mark.parametrize("seconds", [0.25, 1.0, 3600.0])  # one sample, one second, one hour at 4 Hz
def test_a_gap_loses_exactly_its_stencils_and_nothing_else(seconds):
    fs, n = 4.0, 40_000
    arms = SinusoidalArms.tianqin_like()
    c = compiled()
    y = noise(n)
    g = int(round(seconds * fs))
    g0 = 20_000 - g // 2
    gaps = {link: [(g0, g0 + g)] for link in LINKS}
    ref, (lo, hi) = apply_combination(c, y, 0.0, fs, arms)
    out, _ = apply_combination(c, with_gaps(y, gaps), 0.0, fs, arms, chunk=7_777)  # chunked too
    proc = Processor(c, 0.0, fs, arms, n)
    lost = np.isnan(out)
    lost[:lo] = lost[hi:] = False
    assert np.array_equal(lost, rule_lost(proc, gaps))  # the DESIGN rule, no more, no less
    keep = ~lost
    keep[:lo] = keep[hi:] = False
    assert ref[keep].tobytes() == out[keep].tobytes()  # bit for bit outside the affected samples
    # the gap widened by the combination's span plus the stencil (X16-1 reads y over 7 light times)
    w = proc.gap_widening()
    assert w["span_light_times"] == pytest.approx(7.0, abs=0.01)
    assert abs(int(lost.sum()) - (g + round(w["widening_s"] * fs))) <= 1


def test_a_gap_in_one_link_loses_only_that_links_terms():
    fs, n = 4.0, 6_000
    arms = SinusoidalArms.tianqin_like()
    c = compiled()
    y = noise(n)
    gaps = {"2'": [(3_000, 3_004)]}
    out, (lo, hi) = apply_combination(c, with_gaps(y, gaps), 0.0, fs, arms)
    ref, _ = apply_combination(c, y, 0.0, fs, arms)
    proc = Processor(c, 0.0, fs, arms, n)
    lost = np.isnan(out[lo:hi])
    assert np.array_equal(lost, rule_lost(proc, gaps)[lo:hi])
    assert 0 < lost.sum() < 4 + round(proc.gap_widening()["widening_s"] * fs)
    assert ref[lo:hi][~lost].tobytes() == out[lo:hi][~lost].tobytes()


def test_a_month_gap_on_a_cheap_configuration():
    fs = 0.01  # [Hz]: three months in 78,894 samples
    month = 365.25 * 86400.0 / 12
    n = int(3 * month * fs)
    arms = SinusoidalArms.tianqin_like()
    c = compiled()
    y = noise(n, seed=9)
    g0, g = int(month * fs), int(month * fs)
    gaps = {link: [(g0, g0 + g)] for link in LINKS}
    ref, (lo, hi) = apply_combination(c, y, 0.0, fs, arms)
    out, _ = apply_combination(c, with_gaps(y, gaps), 0.0, fs, arms)
    proc = Processor(c, 0.0, fs, arms, n)
    lost = np.isnan(out[lo:hi])
    assert np.array_equal(lost, rule_lost(proc, gaps)[lo:hi])
    assert ref[lo:hi][~lost].tobytes() == out[lo:hi][~lost].tobytes()
    assert int(lost.sum()) == g + round(proc.gap_widening()["widening_s"] * fs)  # 4.6 s < 1 sample: g + 31 (+1)


def test_distributed_chunks_carry_the_same_gaps():
    """The chunks a scheduler's workers compute (--workers: distribute.process_chunks) are the in-memory run's,
    lost samples included (the executor here is the builtin map: the same code the workers run)."""
    from tdialgebra.evaluation.timedomain import distribute

    fs, n = 4.0, 20_000
    arms = SinusoidalArms.tianqin_like()
    c = compiled()
    gapped = with_gaps(noise(n), {link: [(9_000, 9_400)] for link in LINKS})
    ref, _ = apply_combination(c, gapped, 0.0, fs, arms)
    proc = Processor(c, 0.0, fs, arms, n)
    out = np.full(n, -1.0)
    for i0, values in distribute.process_chunks(proc, distribute.ArraySource(gapped), chunk=3_001):
        out[i0:i0 + values.size] = values
    assert out.tobytes() == ref.tobytes()


# ------------------------------------------------------------------------------------------ this toolkit's files

@pytest.fixture(scope="module")
def sim(tmp_path_factory):
    d = tmp_path_factory.mktemp("gaps")
    orbit = d / "orbit_cheb.npz"
    tianqin_flexing_orbit(hours=2.0).save(orbit)
    path = d / "sim.h5"
    assert main(["simulate", "--orbit", str(orbit), "--duration", "1h", "--seed", "4", "-o", str(path),
                 "--no-progress"]) == 0
    return d, path


def _copy(src, dst, edit):
    shutil.copy(src, dst)
    with h5py.File(dst, "r+") as h5:
        edit(h5)
    return dst


def _tdi(data, out, *extra):
    assert main(["tdi", "X16-1", "--data", str(data), "-o", str(out), "--no-progress", *extra]) == 0
    return read_tdi(out, with_mask=True)


def test_tdi_on_a_file_with_nan_runs_and_a_mask(sim, capsys):
    d, path = sim
    a0, a1 = 5_000, 5_004  # one second: NaN in every link
    b0, b1 = 9_000, 9_004  # one second: the mask's zeros

    def edit(h5):
        for link in LINKS:
            y = h5[link][()]
            y[a0:a1] = np.nan
            h5[link][...] = y
        m = np.ones(h5.attrs["n"], dtype=np.uint8)
        m[b0:b1] = 0
        h5.create_dataset("mask", data=m)

    gapped = _copy(path, d / "gapped.h5", edit)
    ref, attrs, mref = _tdi(path, d / "ref.h5")
    capsys.readouterr()
    out, attrs_g, mask = _tdi(gapped, d / "out.h5", "--json", "--chunk", "1000")  # windows across chunk edges
    summary = json.loads(capsys.readouterr().out)
    lo, hi = attrs["valid_lo"], attrs["valid_hi"]
    assert mref[lo:hi].all() and not mref[:lo].any() and not mref[hi:].any()
    with h5py.File(d / "out.h5") as h5:
        assert h5["mask"].dtype == np.uint8
    lost = ~mask[lo:hi]
    assert np.all(out[lo:hi][lost] == 0.0) and np.all(np.isfinite(out[lo:hi]))  # 0, never NaN, inside the span
    assert ref[lo:hi][~lost].tobytes() == out[lo:hi][~lost].tobytes()
    # the DESIGN rule on the processor of the same file
    from tdialgebra.workflows.timedomain import TdiJob, open_measurements

    with open_measurements(gapped) as data:
        job = TdiJob("X16-1", data)
        expect = rule_lost(job.proc, {link: [(a0, a1), (b0, b1)] for link in LINKS})
    assert np.array_equal(lost, expect[lo:hi])
    assert summary["gap_lost_samples"] == attrs_g["gap_lost_samples"] == int(lost.sum())
    assert summary["valid_windows"] == 3 and attrs["valid_windows"] == 1  # two gaps: three windows
    assert summary["lost_fraction"] == pytest.approx(1 - mask.sum() / mask.size)
    assert summary["span_light_times"] == pytest.approx(7.0, abs=0.01)
    assert attrs_g["gap_widening_s"] == pytest.approx((17 + ORDER) / 4.0, abs=0.25)
    # the same answers from the API as from the command line
    from tdialgebra.workflows.timedomain import apply_to_file

    api = apply_to_file("X16-1", gapped, d / "api.h5")
    assert {k: val for k, val in api.items() if k != "output"} == {k: val for k, val in summary.items() if k != "output"}
    assert read_tdi(d / "api.h5")[0].tobytes() == out.tobytes()


def test_a_linear_channel_loses_what_its_parts_lose(sim, capsys):
    """A2 (a weighted sum of three loops): lost where any part is lost, bit for bit elsewhere."""
    d, path = sim

    def edit(h5):
        m = np.ones(h5.attrs["n"], dtype=np.uint8)
        m[7_000:7_040] = 0
        h5.create_dataset("mask", data=m)

    gapped = _copy(path, d / "gapped_a2.h5", edit)
    capsys.readouterr()
    assert main(["tdi", "A2", "--data", str(path), "-o", str(d / "a2_ref.h5"), "--no-progress"]) == 0
    assert main(["tdi", "A2", "--data", str(gapped), "-o", str(d / "a2.h5"), "--json", "--no-progress"]) == 0
    summary = json.loads(capsys.readouterr().out.splitlines()[-1])
    ref, attrs, _ = read_tdi(d / "a2_ref.h5", with_mask=True)
    out, attrs_g, mask = read_tdi(d / "a2.h5", with_mask=True)
    lo, hi = attrs["valid_lo"], attrs["valid_hi"]
    lost = ~mask[lo:hi]
    assert 40 < lost.sum() <= 40 + round(attrs_g["gap_widening_s"] * 4.0) and summary["valid_windows"] == 2
    assert ref[lo:hi][~lost].tobytes() == out[lo:hi][~lost].tobytes()


def test_tdi_report_and_figure_of_the_gaps(sim, capsys):
    d, path = sim

    def edit(h5):
        m = np.ones(h5.attrs["n"], dtype=np.uint8)
        m[6_000:8_000] = 0
        h5.create_dataset("mask", data=m)

    gapped = _copy(path, d / "gapped_plot.h5", edit)
    capsys.readouterr()
    assert main(["tdi", "X16-1", "--data", str(gapped), "-o", str(d / "o.h5"), "--plot", str(d / "asd.png"),
                 "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "light times" in text and "% of the time" in text and "asd_gaps.png" in text
    assert (d / "asd_gaps.png").stat().st_size > 1000


@pytest.mark.parametrize("edit, message", [
    (lambda h5: h5["2"].__setitem__(slice(10, 11), np.inf), "or NaN (a missing sample)"),
    (lambda h5: h5.create_dataset("mask", data=np.ones(100, dtype=np.uint8)), "dataset mask shape"),
    (lambda h5: h5.create_dataset("mask", data=np.ones(h5.attrs["n"])), "dataset mask type"),
    (lambda h5: h5.create_dataset("mask", data=np.full(h5.attrs["n"], 2, dtype=np.uint8)), "0 (missing) or 1"),
    (lambda h5: h5["3"].__setitem__(slice(10, 11), 1e300), "|value| <="),
])
def test_lying_masks_and_garbage_are_refused_by_name(sim, edit, message, capsys):
    d, path = sim
    bad = _copy(path, d / "bad.h5", edit)
    capsys.readouterr()
    assert main(["tdi", "X16-1", "--data", str(bad), "-o", str(d / "never.h5"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (d / "never.h5").exists()


# ------------------------------------------------------------------------------------- LISA Instrument's files

@pytest.fixture(scope="module")
def instrument_orbit(tmp_path_factory):
    from orbits.lighttime import LightTimes
    from tdialgebra.io.lisaorbits import write_lisaorbits

    d = tmp_path_factory.mktemp("gaps_li")
    orbit = tianqin_like_orbit(days=0.1)
    orbit_path = d / "tianqin.h5"
    write_lisaorbits(orbit_path, orbit, dt=10.0, light_times=LightTimes(orbit))
    return d, orbit_path


def _instrument_files(instrument_orbit, runs):
    from lisainstrument import Instrument

    d, orbit_path = instrument_orbit
    out = {}
    for label, lock, noises in runs:
        ins = Instrument(size=2400, dt=0.25, orbits=str(orbit_path), orbit_dataset="tcb/ltt", seed=7, lock=lock,
                         delay_isc_min=0.5, delay_isc_max=0.7)
        ins.disable_all_noises(excluding=noises)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            logging.getLogger("lisainstrument").setLevel(logging.ERROR)
            ins.export_hdf5(str(d / f"m_{label}.h5"), overwrite=True)
        out[label] = d / f"m_{label}.h5"
    return d, out


@pytest.fixture(scope="module")
def instrument(instrument_orbit):
    return _instrument_files(instrument_orbit, (("N1-12", "N1-12", "laser"), ("six", "six", ["laser", "oms"])))


@pytest.fixture(scope="module")
def instrument_clock(instrument_orbit):
    return _instrument_files(instrument_orbit, (("clock", "N1-12", ["laser", "clock"]),))


def _instrument_run(path, out):
    from tdialgebra.workflows.timedomain import apply_to_file

    summary = apply_to_file("X16-1", path, out)
    values, attrs, mask = read_tdi(out, with_mask=True)
    return summary, values, attrs, mask


def test_lisa_instrument_file_with_a_mask(instrument):
    d, files = instrument
    path = files["N1-12"]
    g0, g1 = 1_200, 1_204

    def edit(h5):
        m = np.ones(2400, dtype=np.uint8)
        m[g0:g1] = 0
        h5.create_dataset("mask", data=m)

    gapped = _copy(path, d / "masked.h5", edit)
    _, ref, attrs, mref = _instrument_run(path, d / "ref.h5")
    summary, out, _, mask = _instrument_run(gapped, d / "out.h5")
    lo, hi = attrs["valid_lo"], attrs["valid_hi"]
    lost = ~mask[lo:hi]
    from tdialgebra.io.lisainstrument import Pipeline, read_measurements

    m = read_measurements(gapped)
    pipe = Pipeline(m, compiled(), *m.delays())
    assert np.array_equal(lost, rule_lost(pipe.proc, {link: [(g0, g1)] for link in LINKS})[lo:hi])
    assert lost.sum() == summary["gap_lost_samples"] > 0
    assert ref[lo:hi][~lost].tobytes() == out[lo:hi][~lost].tobytes()


def test_lisa_instrument_two_lasers_nan_run_in_one_beatnote(instrument):
    """Two lasers per satellite: eta composed into the combination (each beatnote read at reception and emission
    events). A NaN run in one reference beatnote loses a stretch no longer than the gap widened by the span of
    every event (8 light times) and the stencil, and nothing else changes."""
    d, files = instrument
    path = files["six"]
    g0, g1 = 1_200, 1_204

    def edit(h5):
        name = "ref_carrier_fluctuations/12" if "ref_carrier_fluctuations" in h5 else "debug/ref_carrier_fluctuations/12"
        y = h5[name][()]
        y[g0:g1] = np.nan
        h5[name][...] = y

    gapped = _copy(path, d / "nan.h5", edit)
    _, ref, attrs, _ = _instrument_run(path, d / "ref6.h5")
    summary, out, attrs_g, mask = _instrument_run(gapped, d / "out6.h5")
    lo, hi = attrs["valid_lo"], attrs["valid_hi"]
    lost = ~mask[lo:hi]
    assert 0 < lost.sum() <= (g1 - g0) + round(attrs_g["gap_widening_s"] * 4.0) + 1
    assert attrs_g["span_light_times"] == pytest.approx(8.0, abs=0.01)
    where = np.flatnonzero(lost) + lo
    assert where.min() > g0 - 60 and where.max() < g1 + 60  # near the gap only
    assert ref[lo:hi][~lost].tobytes() == out[lo:hi][~lost].tobytes()


def test_lisa_instrument_clock_correction_with_a_mask(instrument_clock):
    """Clock noise on: the sideband clock correction (its r series from the intermediary stage, then read at the
    combination's events) loses the gap widened once more by that stage's delay and stencil, nothing else."""
    d, files = instrument_clock
    path = files["clock"]
    g0, g1 = 1_200, 1_204

    def edit(h5):
        m = np.ones(2400, dtype=np.uint8)
        m[g0:g1] = 0
        h5.create_dataset("mask", data=m)

    gapped = _copy(path, d / "clock_masked.h5", edit)
    _, ref, attrs, _ = _instrument_run(path, d / "refc.h5")
    assert attrs["clock_correction"].startswith("sideband")
    summary, out, attrs_g, mask = _instrument_run(gapped, d / "outc.h5")
    lo, hi = attrs["valid_lo"], attrs["valid_hi"]
    lost = ~mask[lo:hi]
    reach = round(attrs_g["gap_widening_s"] * 4.0) + round(0.7 * 4.0) + 1 + ORDER  # + the r stage's delay, stencil
    assert (g1 - g0) + round(attrs_g["gap_widening_s"] * 4.0) - 1 <= lost.sum() <= (g1 - g0) + reach
    assert ref[lo:hi][~lost].tobytes() == out[lo:hi][~lost].tobytes()


def test_lisa_instrument_inf_and_lying_mask_refused(instrument):
    from tdialgebra.io.lisainstrument import read_measurements

    d, files = instrument
    path = files["N1-12"]

    def inf(h5):
        name = "sci_carrier_fluctuations/12" if "sci_carrier_fluctuations" in h5 else "debug/sci_carrier_fluctuations/12"
        y = h5[name][()]
        y[3] = np.inf
        h5[name][...] = y

    with pytest.raises(InputError, match="NaN"):
        read_measurements(_copy(path, d / "inf.h5", inf))
    with pytest.raises(InputError, match="dataset mask shape"):
        read_measurements(_copy(path, d / "short.h5", lambda h5: h5.create_dataset("mask", data=np.ones(7, "u1"))))
    with pytest.raises(InputError, match="0 \\(missing\\) or 1"):
        read_measurements(_copy(path, d / "three.h5",
                                lambda h5: h5.create_dataset("mask", data=np.full(2400, 3, "u1"))))
