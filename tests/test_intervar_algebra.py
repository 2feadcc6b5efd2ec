"""The intermediary variables xi and eta in the algebra (issue 18 item 2): derived from the beatnote model,
reduced to the three-laser one-way measurements, and equal term by term to PyTDI's XI_SET and ETA_SET."""

import logging

import pytest

from orbits.links import LINK_ENDS, LINK_OF_LISA, LINKS, LISA_INDEX
from tdialgebra.algebra.intervar import (
    MOSAS,
    MeasurementSum,
    beatnote_model,
    combination_in_beatnotes,
    eta,
    eta_by_link,
    eta_set,
    secondary_noise,
    three_laser_model,
    three_laser_residual,
    xi,
    xi_set,
)
from tdialgebra.algebra.operators import Combination

pytdi = pytest.importorskip("pytdi")
logging.getLogger("pytdi").setLevel(logging.ERROR)


def _pytdi_terms(combination):
    """PyTDI's simplified components as a set of (measurement, coefficient, tuple of operators)."""
    simple = combination.simplified()
    return {(m, float(c), tuple(ops)) for m, poly in simple.components.items() for c, ops in poly}


@pytest.mark.parametrize("mosa", MOSAS)
def test_xi_and_eta_equal_pytdi_term_by_term(mosa):
    from pytdi.intervar import ETA_SET, ETA_XI_SET, XI_SET

    # ours -> PyTDI's components: the same set of (measurement, coefficient, delay chain)
    for ours, theirs in ((xi(mosa), XI_SET[f"xi_{mosa}"]), (eta(mosa), ETA_SET[f"eta_{mosa}"]),
                         (eta(mosa, beatnotes=False), ETA_XI_SET[f"eta_{mosa}"])):
        mine = {(m, c, tuple(ops)) for m, poly in ours.to_pytdi().items() for c, ops in poly}
        assert mine == _pytdi_terms(theirs)
        # and PyTDI's -> ours, exactly (rational coefficients, reduced words)
        assert MeasurementSum.from_pytdi(theirs) == ours
        assert MeasurementSum.from_pytdi(theirs).terms == ours.terms


def test_the_sets_cover_the_six_mosas_with_pytdi_keys():
    from pytdi.intervar import ETA_SET, XI_SET

    assert set(eta_set()) == set(ETA_SET) and set(xi_set()) == set(XI_SET)
    assert {LISA_INDEX[link] for link in eta_by_link()} == set(MOSAS)


def test_delay_of_each_eta_is_its_own_link():
    """PyTDI's D_ij is the project's D_l of the link received at MOSA ij (the design notes' table)."""
    for mosa in MOSAS:
        link = LINK_OF_LISA[mosa]
        receiver, sender = int(mosa[0]), int(mosa[1])
        assert LINK_ENDS[link] == (sender, receiver)
        words = {w for (w, _) in eta(mosa).terms}
        assert words <= {(), ((link, 1),)}


@pytest.mark.parametrize("mosa", MOSAS)
def test_eta_reduces_six_lasers_to_three(mosa):
    """Beatnote model -> eta: every laser and optical-bench term cancels except D_ij C_j - C_i."""
    assert three_laser_residual(mosa) == MeasurementSum()
    full = eta(mosa).compose(beatnote_model())
    lasers = full.restricted(("p",))
    assert lasers == three_laser_model()[f"eta_{mosa}"]
    assert full.restricted(("x",)) == MeasurementSum()  # MOSA motion removed by xi
    # what stays: test masses, non-reciprocal backlink, readout; the reciprocal backlink cancels
    kinds = {name.split("_")[0] for _, name in secondary_noise(mosa).terms}
    assert kinds <= {"tm", "bl", "osci", "oref", "otmi"}
    assert "tm" in kinds


def test_xi_removes_optical_bench_motion_but_keeps_two_lasers():
    for mosa in MOSAS:
        full = xi(mosa).compose(beatnote_model())
        assert full.restricted(("x", "bl", "rbl")) == MeasurementSum()
        ji = mosa[1] + mosa[0]
        expected = MeasurementSum.symbol(f"p_{ji}").delay((LINK_OF_LISA[mosa], 1)) - MeasurementSum.symbol(f"p_{mosa}")
        assert full.restricted(("p",)) == expected


def test_three_laser_model_is_designs_one_way_measurement():
    """eta of MOSA ij is y_l = D_l C_sender - C_receiver with l = LINK_OF_LISA[ij] (docs/design.md) and C_i = p_{i,i+1}."""
    primary = {1: "12", 2: "23", 3: "31"}
    model = three_laser_model()
    for link in LINKS:
        sender, receiver = LINK_ENDS[link]
        y = MeasurementSum.symbol(f"p_{primary[sender]}").delay((link, 1)) - MeasurementSum.symbol(f"p_{primary[receiver]}")
        assert model[f"eta_{LISA_INDEX[link]}"] == y


def test_x16_1_in_beatnotes_is_minus_pytdi_x2():
    """Our X16-1 (anchor e8) as a y combination, composed with eta, equals -(PyTDI michelson.X2) term by term."""
    from pytdi.michelson import X2

    x16 = Combination.from_loop("->3'322'[22'3'3 <-2'233']33'2'2", anchor=8)
    ours = combination_in_beatnotes(x16)
    assert ours == -MeasurementSum.from_pytdi(X2)
    assert {(m, c, tuple(o)) for m, p in (-ours).to_pytdi().items() for c, o in p} == _pytdi_terms(X2)
    # and the laser noise cancels in the beatnote model for six lasers (up to the second-generation commutator)
    residual = ours.compose(beatnote_model()).restricted(("x",))
    assert residual == MeasurementSum()
