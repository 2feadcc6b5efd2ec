"""Noise module against the paper's printed numbers (Zhou et al. 2021, Sec. III) and analytic limits."""

import math
import re

import numpy as np
import pytest

from orbits.base.errors import InputError
from tdialgebra.evaluation import noise

C = 299_792_458.0


def _steps(text):
    """Minimal independent reader of the paper's arrow notation (brackets ignored)."""
    steps, sign = [], None
    for tok in re.findall(r"->|<-|\d'?", text.replace("[", "").replace("]", "")):
        if tok == "->":
            sign = 1
        elif tok == "<-":
            sign = -1
        else:
            steps.append((tok, sign))
    return steps


def test_single_link_coefficients_derived_match_paper():
    m = noise.PAPER_MODEL
    # (1e-15 / (2 pi c))^2 = 2.818e-49 against the printed 2.8e-49: 0.66 % apart (rounding to 2 digits).
    assert m.s_accel_coefficient == pytest.approx(noise.PAPER_S_ACCEL, rel=0.007)
    # (2 pi 1e-12 / c)^2 = 4.393e-40 against 4.4e-40: 0.17 % apart.
    assert m.s_opt_coefficient == pytest.approx(noise.PAPER_S_OPT, rel=0.002)
    # (10 Hz / (c / 1064 nm))^2 = 1.2596e-27 against 1.26e-27: 0.03 % apart.
    assert m.laser_c2 == pytest.approx(noise.PAPER_C2, rel=4e-4)
    assert m.L == pytest.approx(math.sqrt(3) * 1e8 / C, rel=1e-15)
    assert float(m.s_accel(2.0)) == pytest.approx(m.s_accel_coefficient / 4, rel=1e-15)
    assert float(m.s_opt(2.0)) == pytest.approx(m.s_opt_coefficient * 4, rel=1e-15)


@pytest.mark.parametrize("model", [noise.PAPER_MODEL, noise.PRINTED_MODEL])
def test_dt_alpha_is_paper_value(model):
    dt, f = noise.required_dt_minimum("alpha", model=model)
    assert round(dt, 8) == pytest.approx(2.3e-7, rel=1e-12)
    # Above ~1e-2 Hz only optical noise matters: dt -> sqrt(6 S_opt / (4 pi^2 f^2 |C|^2)), f-independent.
    asym = math.sqrt(6 * model.s_opt_coefficient / (4 * math.pi ** 2 * model.laser_c2))
    assert dt == pytest.approx(asym, rel=1e-4)


@pytest.mark.parametrize("name", ["X", "U", "P", "E"])
def test_requirement_minimum_near_10_to_minus_2_2(name):
    dt, f = noise.required_dt_minimum(name)
    assert abs(math.log10(f) - (-2.2)) < 0.1
    assert 5e-9 < dt < 2e-8  # the paper's Fig. 6 red dashed lines sit at about 1e-8 s


def test_first_generation_band_with_paper_like_dt():
    # With dt of a few 1e-8 s (the paper's Fig. 6) the first generation fails between ~1e-3 and ~1e-1 Hz
    # and works below and above (up to the X null near 1/(2L) = 0.87 Hz).
    for name in ["X", "U", "P"]:
        bad = noise.ineffective_bands(name, 4e-8, band=(1e-4, 0.5))
        assert len(bad) == 1
        lo, hi = bad[0]
        assert 5e-4 < lo < 3e-3 and 2e-2 < hi < 1e-1
    good = noise.effective_bands("X", 4e-8, band=(1e-4, 0.5))
    assert good[0][0] == pytest.approx(1e-4) and good[-1][1] == pytest.approx(0.5)


def test_residual_laser_noise_equals_psd_at_required_dt():
    f = np.logspace(-4, -1, 50)
    for name in ["alpha", "X", "U", "P", "X16", "alpha12-1"]:
        dt = noise.required_dt(name, f)
        res = np.array([noise.residual_laser_psd(fi, d) for fi, d in zip(f, dt)])
        np.testing.assert_allclose(res, noise.secondary_psd(name, f), rtol=1e-12)


def test_second_generation_factors_are_papers():
    f = np.logspace(-4, 0, 30)
    L = noise.PAPER_MODEL.L
    np.testing.assert_allclose(noise.secondary_psd("alpha12-1", f),
                               4 * np.sin(3 * np.pi * f * L) ** 2 * noise.secondary_psd("alpha", f), rtol=1e-14)
    np.testing.assert_allclose(noise.secondary_psd("X16", f),
                               4 * np.sin(4 * np.pi * f * L) ** 2 * noise.secondary_psd("X", f), rtol=1e-14)
    np.testing.assert_allclose(noise.secondary_psd("E", f), noise.secondary_psd("P", f), rtol=0)
    np.testing.assert_allclose(noise.secondary_psd("Y", f), noise.secondary_psd("X", f), rtol=0)
    # second-generation requirements are > 1e-10 s in the band (paper, Sec. III B)
    for name in ["alpha12-1", "X16-1"]:
        assert noise.required_dt_minimum(name)[0] > 1e-10


PAPER_FIRST = {
    "alpha": "->213 <-2'1'3'",
    "X": "->3'322' <-33'2'2",
    "U": "->2'3'1'1 <-3'2'1'1",
    "P": "->3'1'1 <-3' ->2 <-1'12",
    "E": "->1'13 <-2'1'1 ->2' <-3",
}
PAPER_SECOND_1 = {
    "alpha": "->213[3'1'2' <-312]2'1'3'",
    "X": "->3'322'[22'3'3 <-2'233']33'2'2",
    "U": "->2'3'1'1 <-3'2'1'[3'2' ->11'2'3' <-11']1",
    "P": "->3'1'1[1' <-2 ->3' <-11'3' ->21] <-3' ->2 <-1'12",
    "E": "->1[1'13 <-2'1'1 ->2' <-3] ->1'2' <-311' ->3 <-2'",
}


@pytest.mark.parametrize("fam", sorted(PAPER_FIRST))
def test_splice_factor_of_paper_loops_is_family_default(fam):
    m, sign, shift = noise.splice_factor(_steps(PAPER_SECOND_1[fam]), _steps(PAPER_FIRST[fam]))
    assert m == noise.FAMILY_SPLICE_DELAY[fam]
    assert sign in (1, -1)


def test_splice_factor_rejects_non_splices():
    assert noise.splice_factor(_steps(PAPER_FIRST["X"]), _steps(PAPER_FIRST["alpha"])) is None
    # a first-generation loop is not (1 - z^m) times itself
    assert noise.splice_factor(_steps(PAPER_FIRST["X"]), _steps(PAPER_FIRST["X"])) is None


def test_equal_arm_polynomials_of_alpha():
    # alpha = y23 D^2 + y12 D + y31 - y21 - y13 D - y32 D^2 (paper Eq. 15), anchored at the meeting event e3.
    p = noise.equal_arm_polynomials(1, _steps(PAPER_FIRST["alpha"]), anchor=3)
    assert p == {"2": {2: 1}, "1": {1: 1}, "3": {0: 1}, "2'": {0: -1}, "1'": {1: -1}, "3'": {2: -1}}


def test_bad_input():
    with pytest.raises(InputError):
        noise.secondary_psd("Q17", 1e-3)
    with pytest.raises(InputError):
        noise.required_dt("X", [0.0, 1e-3])
    with pytest.raises(InputError):
        noise.required_dt_minimum("X", band=(1e-1, 1e-4))
