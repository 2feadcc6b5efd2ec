"""Clock-noise reduction (issue 18 item 3): the algebra against PyTDI's LISAClockCorrection term by term, and
the numeric correction on synthetic clock noise (exact analytic clocks and modulation noise on flexing arms)."""

import logging

import numpy as np
import pytest
from _beatnotes import FS, MOSAS, T0, N, Tones, flexing_arms

from orbits.links import LINK_OF_LISA, LINKS
from tdialgebra.algebra.clock import (
    DEFAULT_MODULATION_FREQS,
    clock_difference,
    correction_terms,
    eta_clock_coupling,
    sideband_clock_model,
)
from tdialgebra.algebra.intervar import MeasurementSum
from tdialgebra.algebra.operators import Combination
from tdialgebra.evaluation.timedomain.clock import clock_corrected, coupling_series

X16 = "->3'322'[22'3'3 <-2'233']33'2'2"

pytdi = pytest.importorskip("pytdi")
logging.getLogger("pytdi").setLevel(logging.ERROR)


def _rename(msum, old, new):
    return MeasurementSum({(w, n.replace(old, new, 1)): c for (w, n), c in msum.terms.items()})


@pytest.mark.parametrize("reduction", [True, False])
def test_clock_differences_equal_pytdi_rc(reduction):
    from pytdi import LISAClockCorrection
    from pytdi.michelson import X2_ETA

    theirs = LISAClockCorrection(X2_ETA, modulation_freqs=DEFAULT_MODULATION_FREQS, modulation_reduction=reduction)
    for mosa in MOSAS:
        ours = clock_difference(mosa, reduction=reduction)
        mine = MeasurementSum.from_pytdi(theirs.rc[mosa])
        # the same terms; coefficients 1/nu and 1/(2 nu) equal to PyTDI's float division (<= 1 ulp)
        assert set(ours.terms) == set(mine.terms)
        for key, c in ours.terms.items():
            assert float(c) == pytest.approx(float(mine.terms[key]), rel=2.3e-16, abs=0)


@pytest.mark.parametrize("mosa", MOSAS)
def test_sidebands_measure_the_clock_difference(mosa):
    """r_ij of the sideband model = D_ij q_j - q_i + left-MOSA modulation noise (the right-sided is reduced)."""
    r = clock_difference(mosa, "symbols").compose(sideband_clock_model())
    i, j = mosa
    clocks = r.restricted(("q",))
    assert clocks == MeasurementSum.symbol(f"q_{j}").delay((LINK_OF_LISA[mosa], 1)) - MeasurementSum.symbol(f"q_{i}")
    left = {"12", "23", "31"}
    assert {n[2:] for _, _, n in r.restricted(("m",))} <= left
    # without the reduction the right-sided modulation noise stays
    raw = clock_difference(mosa, "symbols", reduction=False).compose(sideband_clock_model())
    assert {n[2:] for _, _, n in raw.restricted(("m",))} & {"13", "32", "21"}


def test_eta_coupling_is_pytdis_with_odd_reference_frequencies():
    """Our derived weights equal PyTDI's (a_ref_jk - a_sci_ij, a_ref_jk; -(a_ref_ij + a_sci_ik), 0) once
    a_ref_ik = -a_ref_ij and a_tmi = a_ref (LISA Instrument's reference/test-mass beatnotes)."""
    from tdialgebra.algebra.clock import A_SYM

    odd = {}
    for ij in ("12", "23", "31"):
        ik = ij[0] + str(6 - int(ij[0]) - int(ij[1]))
        odd[A_SYM[("ref", ik)]] = -A_SYM[("ref", ij)]
    same = {A_SYM[("tmi", m)]: A_SYM[("ref", m)] for m in MOSAS}
    for i, j, k in ((1, 2, 3), (2, 3, 1), (3, 1, 2)):
        b, c = (x.subs(same).subs(odd) for x in eta_clock_coupling(f"{i}{j}"))
        a_ref_jk = A_SYM[("ref", f"{j}{k}")].subs(odd)
        assert b - (a_ref_jk - A_SYM[("sci", f"{i}{j}")]) == 0 and c - a_ref_jk == 0
        b, c = (x.subs(same).subs(odd) for x in eta_clock_coupling(f"{i}{k}"))
        assert b + (A_SYM[("ref", f"{i}{j}")] + A_SYM[("sci", f"{i}{k}")]) == 0 and c == 0


def test_correction_terms_equal_pytdi_R_and_P_for_x2():
    """Our X16-1 (= -X2, anchor e8) clock residual in r's: the b-weighted sums are PyTDI's R_ij, the c-weighted
    its P_ij, term by term (with the sign of X16-1 = -X2)."""
    from pytdi import LISAClockCorrection
    from pytdi.michelson import X2_ETA

    theirs = LISAClockCorrection(X2_ETA)
    ours = correction_terms(Combination.from_loop(X16, anchor=8))
    assert {k[2:] for k in ours["r"]} == {"12", "21", "13", "31"} and len(R_nonzero(theirs)) == 4
    for mosa in MOSAS:
        R = _rename(MeasurementSum.from_pytdi(theirs.R_rc[mosa]), "rc_", "r_")
        P = _rename(MeasurementSum.from_pytdi({f"rc_{mosa}": theirs.P_component[mosa]}), "rc_", "r_")
        assert ours["r"].get(f"b_{mosa}", MeasurementSum()) == -R
        assert ours["r"].get(f"c_{mosa}", MeasurementSum()) == -P
        assert ours["anchor"].get(f"b_{mosa}", 0) == 0  # Sagnac-free: the unobservable q(t) term vanishes


def R_nonzero(correction):
    return [m for m in MOSAS if correction.R_rc[m].components]


def synthetic_clock(seed=4, drift=0.0, modulation=(0.0, 0.0), lasers=False, clock=1e-12):
    """Beatnotes with clock noise only (analytic q_i, exact retarded times, Doppler factors) on flexing arms,
    LISA Instrument's clock model (tdialgebra.algebra.clock.sideband_clock_model); optional modulation noise
    (left, right amplitudes) and slowly drifting beatnote frequencies (drift [Hz/s])."""
    rng = np.random.default_rng(seed)
    arms = flexing_arms()
    t = T0 + np.arange(N) / FS
    q = {s: Tones(rng, clock) for s in "123"}
    mod = {m: Tones(rng, modulation[0] if m in ("12", "23", "31") else modulation[1]) for m in MOSAS}
    nu = DEFAULT_MODULATION_FREQS
    a_sci = {m: float(rng.uniform(5e6, 25e6) * rng.choice([-1, 1])) + drift * (t - T0) for m in MOSAS}
    a_ref = {}
    for ij in ("12", "23", "31"):
        ik = ij[0] + str(6 - int(ij[0]) - int(ij[1]))
        a_ref[ij] = float(rng.uniform(5e6, 25e6)) + 0.3 * drift * (t - T0)
        a_ref[ik] = -a_ref[ij]
    p = {m: Tones(rng, 1e3) if lasers else (lambda s: 0.0 * s) for m in MOSAS}

    def delayed(f, mosa):
        link = LINK_OF_LISA[mosa]
        return (1.0 - arms.Ldot(link, t)) * f(t - arms.L(link, t))

    data = {}
    for ij in MOSAS:
        i, ji, ik = ij[0], ij[::-1], ij[0] + str(6 - int(ij[0]) - int(ij[1]))
        qi = q[i](t)
        sci = delayed(p[ji], ij) - p[ij](t) - a_sci[ij] * qi
        ref = p[ik](t) - p[ij](t) - a_ref[ij] * qi
        data["sci_" + ij], data["ref_" + ij], data["tmi_" + ij] = sci, ref, ref.copy()
        data["sci_sb_" + ij] = (sci + nu[ji] * delayed(lambda s, j=ji: q[j[0]](s) + mod[j](s), ij)
                                - nu[ij] * (qi + mod[ij](t)) - (nu[ji] - nu[ij]) * qi)
        data["ref_sb_" + ij] = (ref + nu[ik] * (qi + mod[ik](t)) - nu[ij] * (qi + mod[ij](t)) - (nu[ik] - nu[ij]) * qi)
    offsets = {**{"sci_" + m: a_sci[m] for m in MOSAS}, **{"ref_" + m: a_ref[m] for m in MOSAS}}
    synthetic_clock.q = q  # the analytic clocks, for tests that need q itself
    return arms, data, offsets


#: Floor of the synthetic comparisons: the sidebands carry nu q ~ 1e-2 Hz computed analytically at retarded times,
#: whose phase 2 pi f t (t <= 3000 s, f <= 0.2 Hz) rounds at eps 2 pi f t ~ 8e-13 relative (x4 margin); the
#: Lagrange remainder is ~1e-27.
FLOOR = 4 * np.finfo(float).eps * 2 * np.pi * 0.2 * (T0 + N / FS)


def _rms(x):
    return float(np.sqrt(np.nanmean(x ** 2)))


def test_correction_removes_clock_noise_to_the_floor():
    arms, data, offsets = synthetic_clock()
    out = clock_corrected(X16, data, offsets, T0, FS, arms, anchor=8)
    lo, hi = out["valid"]
    tdi, corrected = out["tdi"][lo:hi], out["corrected"][lo:hi]
    assert abs(out["anchor_weight"]) <= 1e-14 * 16 * 3e7  # sum_k s_k b_k: 0 up to the rounding of 16 weights ~1e7 Hz
    assert _rms(tdi) > 1e-6  # clock noise of order a q ~ 1e7 Hz x 1e-12, times the loop's gain
    # measured 2.8e-13 of the uncorrected clock noise: the analytic reference's own phase rounding
    assert _rms(corrected) <= FLOOR * _rms(tdi)


def test_modulation_noise_reduction():
    """Right-sided modulation noise is removed by the reference sidebands; left-sided stays (as in PyTDI)."""
    arms, data, offsets = synthetic_clock(seed=5, modulation=(0.0, 3e-13))
    on = clock_corrected(X16, data, offsets, T0, FS, arms, anchor=8)
    off = clock_corrected(X16, data, offsets, T0, FS, arms, anchor=8, reduction=False)
    lo, hi = on["valid"]
    tdi = _rms(on["tdi"][lo:hi])
    assert _rms(on["corrected"][lo:hi]) <= FLOOR * tdi
    assert _rms(off["corrected"][lo:hi]) > 1e-3 * tdi
    arms, data, offsets = synthetic_clock(seed=5, modulation=(3e-13, 0.0))
    left = clock_corrected(X16, data, offsets, T0, FS, arms, anchor=8)
    assert _rms(left["corrected"][lo:hi]) > 1e-3 * _rms(left["tdi"][lo:hi])


def test_drifting_beatnote_frequencies_and_lasers():
    """Beatnote frequencies drifting by 20 Hz/s (LISA Instrument's Doppler offsets drift ~10 Hz/s on TianQin) and
    six 1 kHz lasers: the clock part (the same data with and without clocks, processed alike, subtracted; the
    lasers cancel exactly in the difference) is removed to the drift's ``sum_k s_k (b_k(tau_k) - b_k(t)) q(t)``."""
    arms, data, offsets = synthetic_clock(seed=6, drift=20.0, lasers=True)
    _, free, _ = synthetic_clock(seed=6, drift=20.0, lasers=True, clock=0.0)
    out = clock_corrected(X16, data, offsets, T0, FS, arms, anchor=8)
    ref = clock_corrected(X16, free, offsets, T0, FS, arms, anchor=8)
    lo, hi = out["valid"]
    clock_part = out["tdi"][lo:hi] - ref["tdi"][lo:hi]
    left = out["corrected"][lo:hi] - ref["corrected"][lo:hi]
    assert _rms(clock_part) > 1e-6
    # measured 1.6e-7 (the weights drift by ~100 Hz over the loop's ~4.6 s of events: ~1e-5 of b)
    assert _rms(left) <= 1e-6 * _rms(clock_part)


def test_weights_need_the_offsets():
    from orbits.base.errors import InputError

    with pytest.raises(InputError, match="sci_12"):
        coupling_series({"ref_12": 1.0})
    b, c = coupling_series({**{f"sci_{m}": 1e7 for m in MOSAS}, **{f"ref_{m}": 0.0 for m in MOSAS}})
    assert set(b) == set(LINKS) and all(c[LINK_OF_LISA[m]] == 0.0 for m in MOSAS)


@pytest.mark.parametrize("name", ["alpha", "X", "X16-2", "E16-3", "P16-1"])
def test_any_catalog_entry_leaves_only_its_anchor_term(name):
    """Any catalog entry (with advancements, Sagnac-type or not): after the correction what is left is exactly
    the unobservable ``(sum_k s_k b_k) q(t)`` of the anchor satellite, to the floor (0 for Sagnac-free loops; for
    alpha with these arbitrary beatnote frequencies 1.3e8 Hz x q, larger than the raw clock noise: with a
    physical frequency plan it is the combination applied to the eta frequencies, the Doppler sum)."""
    from tdialgebra.evaluation.compile import compile_loop
    from tdialgebra.io.catalog import resolve_entry

    entry = resolve_entry(name)
    compiled = compile_loop(entry["loop"], anchor=entry["anchor"])
    arms, data, offsets = synthetic_clock(seed=7)
    q = synthetic_clock.q
    out = clock_corrected(compiled, data, offsets, T0, FS, arms)
    lo, hi = out["valid"]
    t = out["t0"] + np.arange(lo, hi) / FS
    sat = str(compiled.loop.events[compiled.anchor])
    left = out["corrected"][lo:hi] - out["anchor_weight"] * q[sat](t)
    # measured 1.2e-13 (alpha) .. 1.1e-12 (X16-2) of the uncorrected clock noise
    assert _rms(left) <= FLOOR * _rms(out["tdi"][lo:hi]), name
