"""Smoke test of ``tqtdi reproduce`` on a short span (the full 5-yr run is the README's main command)."""

import json

import pytest

from tdialgebra.cli import main
from tdialgebra.cli.reproduce import sagnac_estimate


def test_sagnac_estimate_is_papers():
    # 4 Omega A / c^2 with A = sqrt(3) L^2 / 4, L = sqrt(3) x 1e5 km, Omega = 1 cycle / 3.65 d (Sec. III A)
    assert sagnac_estimate() == pytest.approx(1.15e-5, rel=0.005)


@pytest.mark.slow
def test_reproduce_short_span(tmp_path, capsys):
    out = tmp_path / "results"
    out.mkdir()  # an earlier run's folder: replaced whole, nothing old left in it
    (out / "results.json").write_text("{}")
    (out / "stale_figure.png").write_text("old")
    # 0.1 d of time domain (its smallest: one Welch segment of 4096 samples and a band 1e-3..1e-1 Hz)
    assert main(["reproduce", "--out", str(out), "--years", "0.05", "--cadence", "1800", "--td-days", "0.1"]) == 0
    captured = capsys.readouterr()
    assert f"report: {out / 'report.md'}" in captured.out
    # every stage shows its time on stderr as it ends, and the total on stdout
    from tdialgebra.cli.reproduce import STAGES

    for k, stage in enumerate(STAGES):
        assert f"[{k + 1}/{len(STAGES)}] {stage.title}: " in captured.err
    assert "done in " in captured.out
    assert not (out / "stale_figure.png").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["results"]  # no temporary folder left
    report = (out / "report.md").read_text()
    assert "| Sec. III A, Fig. 5 | alpha: max abs Delta t (Sagnac term) [s] |" in report
    assert "### SNR of RX J0806.3+1527 per combination" in report and "| X16-1 |" in report
    for fig in ("fig2_constellation.png", "fig5_alpha.png", "fig6_first_generation.png", "fig7_noise_first.png",
                "fig9_X16.png", "fig13_noise_second.png", "time_domain.png", "sensitivity_second_generation.png",
                "snr_accumulation.png", "snr_signal.png"):
        assert (out / fig).stat().st_size > 1000, fig
        assert f"({fig})" in report
    res = json.loads((out / "results.json").read_text())
    claims = {r["quantity"]: r for r in res["claims"]}
    # numbers that hold on any span: the Sagnac term, the paper's second generation below 5e-12 s, X16 the largest
    assert claims["alpha: max abs Delta t (Sagnac term) [s]"]["agrees"]
    assert claims["X16: max abs Delta t [s]"]["agrees"]
    assert claims["the largest of the paper's second-generation loops"]["agrees"]
    assert claims["required dt_alpha (min over 1e-4..1e-1 Hz) [s]"]["agrees"]
    # 0.05 yr covers no window of requirements (a)-(c): stated, not scored
    assert all(r["agrees"] is None for r in res["claims"] if r["quantity"][:3] in ("(a)", "(b)", "(c)"))
    rows = json.loads((out / "dt_table.json").read_text())
    assert {"alpha", "X", "U", "P", "E", "X16-1", "P16-1"} <= {r["name"] for r in rows}
    # each claim states where the paper makes it and its criterion; each disagreement gives a reason
    for r in res["claims"]:
        assert r["where"] and r["criterion"], r["quantity"]
        assert r["agrees"] is not False or len(r["reason"]) > 20, r["quantity"]
    assert "| where in the paper | quantity | toolkit | paper | criterion | agrees |" in report
    assert "## Beyond the paper: the toolkit's own checks" in report and res["checks"]
    assert "## Constellation stability" in report
    # the entries that vanish on equal arms are named, and never a figure's "smallest"
    null = {r["name"] for r in rows if r["vanishes_on_equal_arms"]}
    assert len(null) == 15 and "X16-4" in null and set(res["vanishing_on_equal_arms"]) == null
    assert "**Vanishing on equal arms.** 15 entries" in report and "X16-4" in report
    # the timings of every stage, with the machine's load
    assert set(res["timings_s"]) == {st.key for st in STAGES} | {"total"}
    assert "| total |" in report and "load average" in report


def test_stages_are_a_list_with_progress_lines_and_timings(tmp_path, monkeypatch, capsys):
    """A section is one more Stage (and one report function): it is run in order, timed, announced on stderr
    unless --no-progress, and listed in the report's timings."""
    from tdialgebra.cli import reproduce as R

    def first(ctx):
        ctx.value = 41
        ctx.status("half way")

    def second(ctx):
        ctx.result["extra_section"] = {"value": ctx.value + 1}

    monkeypatch.setattr(R, "STAGES", [R.Stage("first", "the first stage", first),
                                      R.Stage("skipped", "never run", first, lambda ctx: False),
                                      R.Stage("second", "the second stage", second)])
    from tdialgebra.cli.reproduce_report import _section_timings

    monkeypatch.setattr(R, "REPORT_SECTIONS", [_section_timings,
                                               lambda result: [f"extra: {result['extra_section']['value']}"]])
    res = R.run(out=str(tmp_path / "a"), years=0.05, progress=None, plots=False)
    err = capsys.readouterr().err
    assert "[1/2] the first stage: " in err and "[2/2] the second stage: " in err and "never run" not in err
    assert set(res["timings_s"]) == {"first", "second", "total"} and res["extra_section"] == {"value": 42}
    report = (tmp_path / "a" / "report.md").read_text()
    assert "| the second stage |" in report and "extra: 42" in report and "load average" in report
    R.run(out=str(tmp_path / "b"), years=0.05, progress=False, plots=False)  # --no-progress: nothing on stderr
    assert capsys.readouterr().err == ""
