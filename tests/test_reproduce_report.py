"""The structure of ``tqtdi reproduce``'s report (fast: no orbit is integrated).

The paper (Zhou et al. 2021, PRD 103, 103026) has Figs. 1-13 and Table I. The report must score only the
paper's claims, each with where the paper states it, keep the toolkit's own checks apart (never a "NO"
against the paper), cite no figure or table the paper lacks, no file outside the project and no internal issue
number, carry the constellation's stability metrics, and give one row per disagreement.
The rows fed in are made from the paper's loops (their links and beams parsed from the loop strings) with
Delta t chosen to exercise each branch; the noise rows are the noise model's own, computed here.
"""

import re

import numpy as np
import pytest

from tdialgebra.algebra.loops import Loop
from tdialgebra.cli import reproduce as R
from tdialgebra.cli import reproduce_claims as C
from tdialgebra.cli import reproduce_report as W
from tdialgebra.evaluation.compile import PAPER_LOOPS

# max |Delta t| [s] per paper loop, of the size the 5-year Table I orbit gives (first generation ~1e-8 s,
# second ~1e-12 s); alpha12-2 and alpha12-3 below the best eight-beam loop, as on that orbit.
DT = {"alpha": 1.157e-5, "X": 6.39e-8, "U": 4.72e-8, "P": 3.20e-8, "E": 3.20e-8,
      "alpha12-1": 1.69e-12, "alpha12-2": 5.59e-13, "alpha12-3": 5.67e-13,
      "X16-1": 4.59e-12, "X16-2": 2.29e-12, "X16-3": 2.30e-12, "U16-1": 9.09e-13, "U16-2": 1.82e-12,
      "U16-3": 2.73e-12, "P16-1": 5.73e-13, "P16-2": 5.76e-13, "P16-3": 1.15e-12, "E16-1": 5.731e-13,
      "E16-2": 5.75e-13, "E16-3": 1.15e-12}
PAPER_FIGURES_AND_TABLES = {f"Fig. {k}" for k in range(1, 14)} | {"Table I"}


def _rows(dt):
    rows = []
    for name, v in dt.items():
        loop = Loop.parse(PAPER_LOOPS[name])
        fam = name.rstrip("-0123456789").replace("12", "").replace("16", "")
        rows.append({"name": name, "loop": PAPER_LOOPS[name], "family": fam, "generation": 1 if loop.n_links <= 8
                     else 2, "n_links": loop.n_links, "n_beams": loop.n_beams, "max_abs_dt_s": v, "rms_dt_s": v / 3,
                     "vanishes_on_equal_arms": False})
    return rows


def _constellation(extreme_a=297.3, covered=True):
    def check(name, quantity, limit, extreme, unit):
        return {"name": name, "quantity": quantity, "limit": limit, "extreme": extreme, "which": "arm 3",
                "t_day": 1428.2, "covered": covered, "passed": abs(extreme) < limit if covered else None,
                "unit": unit, "status": ("pass" if abs(extreme) < limit else "FAIL") if covered else "not evaluated"}
    return {"checks": [check("(a) armlength variation", "L_k - L_k(0)", 866.0, extreme_a, "km"),
                       check("(b) breathing angle, 5 yr", "theta_k - 60 deg", 0.2, 0.124, "deg"),
                       check("(c) range rate, 5 yr", "dL_k/dt", 10.0, -5.24, "m/s")],
            "all_passed": True, "objective_km2": 4.0e8, "n_samples": 43831, "step_s": 3600.0,
            "info": {"pointing_deviation_max_deg": {"extreme": 3.2, "t_day": 1826.1}}}


def _result(dt=DT, constellation=None):
    rows = _rows(dt)
    noise_rows = R.noise_summary({r["name"]: r for r in rows})
    result = {"elements": "table1", "years": 5.0, "cadence_s": 600.0, "rows": rows, "noise": noise_rows,
              "constellation": constellation or _constellation(),
              "chebyshev": {"at_samples": {"position": 1.0e-7}},
              "timings_s": {"total": 1.0}, "stages": [], "machine": {"cpus": 2}}
    result["claims"] = C.paper_claims(rows, noise_rows, result["constellation"], result["chebyshev"])
    result["checks"] = C.toolkit_checks(rows, noise_rows)
    return result


def _report(tmp_path, result):
    with open(W.write_report(str(tmp_path), result)) as fh:
        return fh.read()


def test_claims_cite_only_what_the_paper_has(tmp_path):
    result = _result()
    for r in result["claims"]:
        cited = set(re.findall(r"(?:Fig\.|Table) [0-9IVX]+", r["where"]))
        assert cited <= PAPER_FIGURES_AND_TABLES, r
        assert re.search(r"Sec\. I|Fig\. |Table I|abstract", r["where"]), r
    report = _report(tmp_path, result)
    for bad in (r"Figs?\. 1[4-9]", r"Table I[IV]", r"DESIGN\.md", r"[Ii]ssue \d"):
        assert not re.search(bad, report), bad
    cited = set(re.findall(r"Fig\. \d+", report))
    assert cited <= PAPER_FIGURES_AND_TABLES, cited - PAPER_FIGURES_AND_TABLES


def test_paper_claims_come_first_and_own_checks_apart(tmp_path):
    report = _report(tmp_path, _result())
    heads = [line for line in report.splitlines() if line.startswith("## ")]
    assert heads.index("## The paper's claims") < heads.index("## Beyond the paper: the toolkit's own checks")
    claims, beyond = report.split("## Beyond the paper")
    # the sensitivity question and the per-family bands are the toolkit's, and never scored as "NO"
    assert "S_h" not in claims.split("## Delta t of every")[0] and "NO:" not in beyond
    assert "X alone: bands where its measured Delta t fails" in beyond
    assert "every catalogued second-generation combination" in beyond


def test_one_row_per_disagreement(tmp_path):
    result = _result()
    failed = [r for r in result["claims"] if r["agrees"] is False]
    assert [r["quantity"] for r in failed] == ["eight-beam loops (P16, E16) are better than the other "
                                               "second-generation loops"]
    reason = failed[0]["reason"]
    # both loops below the best eight-beam one, with their gaps from the numbers fed in
    assert f"alpha12-2 (12 links, 4 beams) {100 * (1 - 5.59e-13 / 5.73e-13):.1f} %" in reason
    assert "alpha12-3" in reason and "E16-1" not in reason.split(":")[1].split(";")[0]
    report = _report(tmp_path, result)
    assert report.count("NO:") == 1 and "**Disagreement: eight-beam loops" in report


def test_no_disagreement_when_an_eight_beam_loop_is_smallest():
    result = _result(dict(DT, **{"alpha12-2": 6e-13, "alpha12-3": 6e-13}))
    eight = [r for r in result["claims"] if r["quantity"].startswith("eight-beam")]
    assert eight[0]["agrees"] and "reason" not in eight[0]


def test_first_generation_band_is_the_four_together():
    # the paper states one band for X, U, P, E (Sec. III A, Fig. 7); each alone goes to the toolkit's checks
    result = _result()
    row = next(r for r in result["claims"] if r["quantity"].startswith("X, U, P, E together"))
    (lo, hi), merged = C.first_generation_band(result["noise"])
    assert row["agrees"] and len(merged) == 1
    xs = [b for b in result["noise"]["X"]["ineffective_bands_hz"] if b[0] < 0.5]
    assert hi == max(b[1] for n in "XUPE" for b in result["noise"][n]["ineffective_bands_hz"] if b[0] < 0.5)
    assert hi == xs[0][1]  # X, with the largest Delta t, fails up to the highest frequency
    # the upper edge scales with Delta t: with every first-generation Delta t ten times smaller the band shrinks
    small = _result({k: (v / 10 if k in "XUPE" else v) for k, v in DT.items()})
    row = next(r for r in small["claims"] if r["quantity"].startswith("X, U, P, E together"))
    assert not row["agrees"]


def test_stability_metrics_are_in_the_report(tmp_path):
    report = _report(tmp_path, _result())
    section = report.split("## Constellation stability (Sec. II, II B, Table I, Fig. 2)")[1].split("\n## ")[0]
    for text in ("(a) armlength variation", "(b) breathing angle, 5 yr", "(c) range rate, 5 yr", "297.3 km",
                 "866 km", "pointing deviation", "Eq. 7"):
        assert text in section, text
    claims = _result(constellation=_constellation(extreme_a=900.0))["claims"]
    a = next(r for r in claims if r["quantity"].startswith("(a)"))
    assert a["agrees"] is False and "900 km exceeds the limit 866 km" in a["reason"]
    short = _result(constellation=_constellation(covered=False))
    assert all(r["agrees"] is None for r in short["claims"] if r["where"].startswith("Sec. II, II B"))
    assert "not evaluated (span too short)" in _report(tmp_path, short)


def test_every_claim_has_a_criterion_and_every_failure_a_reason():
    for r in _result(dict(DT, X=5e-10, **{"X16-1": 6e-12}))["claims"]:
        assert r["criterion"] and r["where"], r
        assert r["agrees"] is not False or len(r["reason"]) > 20, r


def test_figures_are_numbered_as_the_papers(tmp_path):
    result = dict(_result(), figures={"fig5": "fig5_alpha.png", "fig13": "fig13_noise_second.png",
                                      "time_domain": "time_domain.png", "snr_signal": "snr_signal.png"})
    section = _report(tmp_path, result).split("## Figures")[1]
    paper, own = section.split("### The toolkit's own figures (not in the paper)")
    assert "Fig. 5 (Sec. III A)" in paper and "(fig13_noise_second.png)" in paper
    assert "(time_domain.png)" in own and "(snr_signal.png)" in own and "Fig." not in own


def test_alpha_figure_line_on_the_curves_side_and_inside_the_axes():
    from tdialgebra.cli.figures import pyplot

    plt = pyplot()
    days = np.linspace(0.0, 20.0, 500)
    for sign in (-1.0, 1.0):
        dt = sign * (1.157e-5 + 2e-9 * np.sin(2 * np.pi * days / 3.65))
        fig = R.alpha_figure(plt, days, dt)
        ax = fig.axes[0]
        ref = ax.lines[1].get_ydata()[0]
        assert np.sign(ref) == sign and abs(ref) == pytest.approx(C.sagnac_estimate())
        lo, hi = ax.get_ylim()
        span = max(dt.max(), ref) - min(dt.min(), ref)
        # curve and line inside, a fifth of their range from either edge
        assert lo == pytest.approx(min(dt.min(), ref) - 0.2 * span) and hi == pytest.approx(max(dt.max(), ref) + 0.2 * span)
        plt.close(fig)
