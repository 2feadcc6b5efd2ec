"""The same physics as LISA Instrument 2.3 (issue 25 items 3 and 6): noise spectra of every measurement family.

Truth: LISA Instrument 2.3 on the same lisaorbits-format flexing TianQin orbit file and configuration (its
defaults, our ``preset="lisa"``; locking N1-12; the noises it has and we leave out disabled on its side). The
harness and the statistics are in tests/_lisa_compare.py: for each family (sci, ref, tmi carrier and upper
sideband fluctuations, mprs) the noise part of each MOSA (run minus the same simulator's noise-free run), the
Welch PSD ratio ours / LISA Instrument's over all six MOSAs, and the criterion: median within 0.95 .. 1.05 and
at least 95 % of the bins inside the 99.7 % interval of the F(nu, nu) distribution of two independent Welch
estimates. Here 20 min at 4 Hz per run (fixed seeds), Welch segments of 512 samples (128 s) from 200 s on:
K = 14 segments, nu = 26.6, scatter 0.30 .. 3.3, the band 15.6 mHz .. 1 Hz (what 20 min resolve with 14
averages: the 1e-4 Hz end of the issue's band needs hours; benchmarks/instrument_statistics.py runs them).
Locked beatnotes are zero to rounding on both sides (< 1e-9 Hz rms) and must be locked on both.

The median. On 20 minutes the median of the ratio scatters by 3 to 4 % by itself (tests/_lisa_compare.py, "The
median's own scatter": LISA Instrument against itself with other seeds gives 0.899 .. 1.018 on laser noise), so
these tests hold it to 3 of its estimated standard deviations where that is wider than 0.95 .. 1.05; the issue's
0.95 .. 1.05 is met on longer runs (benchmarks/instrument_statistics.py, 2026-12-23: 1 h, every family with all
noises and with laser, clock or OMS alone, 0.963 .. 1.016; 30 h with all noises, 9.8e-5 .. 1 Hz, 0.995 .. 1.003).

X16-1 (clock-corrected) from both files, processed by ``tqtdi tdi`` (TdiJob) and by PyTDI 2.2.1 (X2 minus its
LISAClockCorrection), meets the same criterion with all noises on; by ``tqtdi`` also with each noise alone,
bar laser and reciprocal-backlink noise alone (``CANCELLED``: residuals of a cancellation, realisation-dependent
beyond the criterion's scatter, held to the reference's own spread instead).
"""

import _lisa_compare as lc
import numpy as np
import pytest
from _interop import write_flexing_orbit

pytest.importorskip("lisainstrument")
pytest.importorskip("pytdi")
pytestmark = pytest.mark.slow

N = 4800  # 20 min at 4 Hz
NPERSEG = 512
SEED_LISA, SEED_OURS = 7, 8


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The orbit file and a runner ``run(side, noises)`` caching each file."""
    d = tmp_path_factory.mktemp("vslisa")
    orbit = write_flexing_orbit(d / "tianqin_flex.h5", hours=0.7)
    cache = {}

    def run(side, noises):
        key = (side, tuple(noises))
        if key not in cache:
            name = "-".join(noises) if noises else "none"
            path = d / f"{side}_{'all' if tuple(noises) == lc.NOISES else name}.h5"
            if side == "lisa":
                lc.run_lisa(orbit, path, N, SEED_LISA, noises)
            else:
                lc.run_ours(orbit, path, N, SEED_OURS, noises)
            cache[key] = path
        return cache[key]

    return run


def _family_stats(runs, noises, name):
    ours = lc.noise_part(runs("ours", noises), runs("ours", ()), name)
    theirs = lc.noise_part(runs("lisa", noises), runs("lisa", ()), name)
    return lc.compare(ours, theirs, NPERSEG, floor=lc.floor_of(name))


def _check(stats, what):
    if stats["zero"]:  # the noise does not reach this family in LISA Instrument: nor may it in ours
        assert stats["ours_rms"] <= stats["floor"], (what, stats)
        return
    assert not stats["mismatched"], (what, stats)
    assert lc.median_ok(stats, strict=False), (what, stats)  # 20 min: the median's own scatter (see below)
    assert stats["inside"] >= 0.95, (what, stats)


def test_the_scatter_is_stated():
    """The Welch scatter of the ratio for these runs (module docstring's numbers)."""
    nu, k = lc.welch_dof(N - int(lc.SKIP_S * lc.FS), NPERSEG)
    lo, hi = lc.welch_scatter(nu)
    assert k == 14 and round(nu, 1) == 26.6 and (round(lo, 2), round(hi, 1)) == (0.30, 3.3)
    # the F(nu, nu) quantiles against a Monte Carlo of two Welch estimates of white noise
    rng = np.random.default_rng(3)
    r = []
    for _ in range(40):
        a, b = rng.standard_normal((2, N - int(lc.SKIP_S * lc.FS)))
        r.append(lc.welch(a, NPERSEG)[1][4:200] / lc.welch(b, NPERSEG)[1][4:200])
    r = np.concatenate(r)
    assert 0.993 <= np.mean((r >= lo) & (r <= hi)) <= 1.0


@pytest.mark.parametrize("name", lc.FAMILIES)
def test_every_family_with_all_noises(runs, name):
    _check(_family_stats(runs, lc.NOISES, name), f"{name}, all noises")


@pytest.mark.parametrize("noise", lc.NOISES)
def test_every_family_one_noise_at_a_time(runs, noise):
    bad = []
    for name in lc.FAMILIES:
        stats = _family_stats(runs, (noise,), name)
        try:
            _check(stats, f"{name}, {noise}")
        except AssertionError:
            bad.append((name, {k: stats.get(k) for k in ("median", "inside", "zero", "ours_rms", "mismatched")}))
    assert not bad, bad


#: Laser noise alone and reciprocal-backlink noise alone cancel in X16-1 (the latter is common to a satellite's
#: two benches) and leave residuals set by the realisation's few lowest-frequency values: one common factor over
#: all bins, which the F(nu, nu) scatter and the median's estimated sigma (2-8 %) do not describe. Measured on
#: these 20-min runs (benchmarks/x16_cancelled_spread.py, 2026-12-23), median ratio of X16-1 by
#: tqtdi: LISA Instrument against itself with seeds 9 and 10 (against 7) 0.42 and 0.51 (laser), 0.65 and 1.43
#: (reciprocal backlink); ours with seeds 8 .. 11 against LISA Instrument's 7: 0.67 .. 1.32 (laser), 0.70 .. 0.96
#: (reciprocal backlink); ours against itself 0.63 .. 1.21 and 0.88 .. 1.24. So for these two the test holds
#: the median to the reference's own spread, 1/3 .. 3 (a wrong transfer function, or a residual that does not
#: cancel, is off by orders of magnitude), and the bins to the same "mismatched" rule.
CANCELLED = ("laser", "reciprocal_backlink")


@pytest.mark.parametrize("noise", lc.NOISES)
def test_x16_one_noise_at_a_time(runs, noise):
    ours, theirs = lc.x16_tqtdi(runs("ours", (noise,))), lc.x16_tqtdi(runs("lisa", (noise,)))
    n = min(ours.size, theirs.size)
    stats = lc.compare(lc.single(ours[:n]), lc.single(theirs[:n]), NPERSEG)
    if noise in CANCELLED:
        assert not stats["zero"] and not stats["mismatched"], stats
        assert 1 / 3 <= stats["median"] <= 3, (noise, stats)
    else:
        _check(stats, f"X16-1, {noise}")


@pytest.mark.parametrize("processor", ["tqtdi", "pytdi"])
def test_x16_clock_corrected_with_all_noises(runs, processor):
    x16 = lc.x16_tqtdi if processor == "tqtdi" else lc.x16_pytdi
    ours, theirs = x16(runs("ours", lc.NOISES)), x16(runs("lisa", lc.NOISES))
    n = min(ours.size, theirs.size)
    stats = lc.compare(lc.single(ours[:n]), lc.single(theirs[:n]), NPERSEG)
    assert not stats["zero"]  # a real series: rms ~1e-16 (fractional frequency)
    _check(stats, f"X16-1 by {processor}")
