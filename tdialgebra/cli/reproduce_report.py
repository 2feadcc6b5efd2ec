"""``report.md`` of ``tqtdi reproduce``: the paper's claims first, then the toolkit's own checks, figures, timings.

Application layer, beside :mod:`tdialgebra.cli.reproduce` (the stages and their numbers) and
:mod:`tdialgebra.cli.reproduce_claims` (the rows). Each section is ``section(result) -> list of Markdown lines``
(empty: left out); :data:`REPORT_SECTIONS` is their order. Figure numbers are the paper's own (Zhou et al. 2021
has Figs. 1-13 and Table I); the toolkit's figures beyond the paper carry names, not numbers.
"""

import os

from tdialgebra.evaluation.compile import PAPER_LOOPS

#: The paper's figures the run draws: key -> caption (the paper's numbering).
PAPER_FIGURES = {
    "fig2": "Fig. 2 (Sec. II B): armlength variations, breathing angles, range rates, pointing deviation",
    "fig5": "Fig. 5 (Sec. III A): Delta t of alpha, with the Sagnac estimate",
    "fig6": "Fig. 6 (Sec. III A): Delta t of X, U, P, E, with the required Delta t at 10^-2.2 and 1e-3 Hz",
    "fig7": "Fig. 7 (Sec. III A): secondary and residual laser noise of X, U, P; the required Delta t",
    "fig8": "Fig. 8 (Sec. III B): the largest and smallest Delta t of the alpha12 loops",
    "fig9": "Fig. 9 (Sec. III B): the largest and smallest Delta t of the X16 loops",
    "fig10": "Fig. 10 (Sec. III B): the largest and smallest Delta t of the U16 loops",
    "fig11": "Fig. 11 (Sec. III B): the largest and smallest Delta t of the P16 loops",
    "fig12": "Fig. 12 (Sec. III B): the largest and smallest Delta t of the E16 loops",
    "fig13": "Fig. 13 (Sec. III B): secondary and residual laser noise of alpha12-1 and X16-1; the required Delta t",
}
#: The toolkit's own figures (not in the paper): key -> caption.
OWN_FIGURES = {
    "time_domain": "simulated one-way measurements processed: measured laser residual against 2 pi f rms(Delta t) C",
    "sensitivity": "sensitivity S_h of the paper's 15 second-generation loops",
    "snr_accumulation": "SNR of RX J0806.3+1527 accumulated along the orbit",
    "snr_signal": "RX J0806.3+1527's signal and the noise of each combination",
}


def _cells(cells):
    return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"


def _verdict(ok, reason=None):
    if ok is None:
        return "not evaluated (span too short)"
    return "yes" if ok else f"NO: {reason or 'outside the criterion'}"


def _section_head(result):
    return ["# Orbital effects on TDI for TianQin: reproduction report", "",
            f"Zhou et al. 2021, PRD 103, 103026, reproduced by `tqtdi reproduce` on the embedded defaults "
            f"(elements `{result['elements']}`, DE421), {result['years']:g} yr, Delta t sampled every "
            f"{result['cadence_s']:g} s.", "",
            "First the paper's claims, each with where the paper states it (its sections, Figs. 1-13, Table I and "
            "equations) and the criterion that decides *agrees*. Then, apart, the toolkit's own checks beyond the "
            "paper: they answer questions the paper does not ask and are never scored as agreement with it."]


def _section_claims(result):
    claims = result.get("claims", [])
    if not claims:
        return []
    lines = ["", "## The paper's claims", "",
             "| where in the paper | quantity | toolkit | paper | criterion | agrees |",
             "| --- | --- | --- | --- | --- | --- |"]
    for r in claims:
        lines.append(_cells((r["where"], r["quantity"], r["toolkit"], r["paper"], r["criterion"],
                             _verdict(r["agrees"], r.get("reason")))))
    failed = [r for r in claims if r["agrees"] is False]
    skipped = [r for r in claims if r["agrees"] is None]
    held = sum(1 for r in claims if r["agrees"])
    lines += ["", f"{held} of {len(claims)} claims agree" + (f", {len(failed)} disagree{'s' if len(failed) == 1 else ''}" if failed else "")
              + (f", {len(skipped)} not evaluated on this span" if skipped else "") + "."]
    for r in failed:
        reason = r["reason"][0].upper() + r["reason"][1:]
        lines += ["", f"**Disagreement: {r['quantity']}** ({r['where']}). {reason}."]
        lines += _why_real(r, result)
    return lines


def _why_real(row, result):
    """For the eight-beam claim: the gap against the numeric accuracy of Delta t (the expansion check)."""
    if not row["quantity"].startswith("eight-beam"):
        return []
    by = {r["name"]: r for r in result.get("rows", [])}
    paper = [r for r in by.values() if r["name"] in PAPER_LOOPS and r["generation"] == 2
             and not r.get("vanishes_on_equal_arms")]
    eight = [r for r in paper if r["n_beams"] == 8]
    if not eight:
        return []
    best8 = min(eight, key=lambda r: r["max_abs_dt_s"])
    lo = min(paper, key=lambda r: r["max_abs_dt_s"])
    gap = best8["max_abs_dt_s"] - lo["max_abs_dt_s"]
    lr = result.get("leading_residual") or {}
    diffs = [lr[n]["through_order_2"]["max_abs_difference_s"] for n in (lo["name"], best8["name"])
             if n in lr and lr[n].get("through_order_2")]
    text = (f"The gap is {gap:.2e} s. The paper prints no Delta t per loop (Figs. 8-12 show each family's largest "
            "and smallest), so this is a disagreement with its statement, not with a number")
    if diffs:
        text += (f"; it is {gap / max(diffs):.0f} x the largest difference between the numeric Delta t of the two "
                 f"loops and their symbolic expansion through order 2 ({max(diffs):.1e} s, below), so it is not a "
                 "numerical artefact")
    return ["", text + "."]


def _section_constellation(result):
    rep = result.get("constellation") or {}
    checks = rep.get("checks")
    if not checks:
        return []
    lines = ["", "## Constellation stability (Sec. II, II B, Table I, Fig. 2)", "",
             "The paper's requirements (a)-(c) on the integrated Table I orbit; full text: `constellation.txt`.", "",
             "| requirement | quantity | largest | limit | where | day | result |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for c in checks:
        covered = c.get("covered", True)
        lines.append(_cells((c["name"], c["quantity"], f"{c['extreme']:.4g} {c['unit']}" if covered else "-",
                             f"{c['limit']:.4g} {c['unit']}", c["which"] if covered else "-",
                             f"{c['t_day']:.1f}" if covered else "-", c["status"])))
    info = rep.get("info") or {}
    extra = []
    if "pointing_deviation_max_deg" in info:
        p = info["pointing_deviation_max_deg"]
        extra.append(f"largest pointing deviation from RX J0806.3+1527 {p['extreme']:.4f} deg (day {p['t_day']:.1f})")
    if rep.get("objective_km2") is not None:
        extra.append(f"objective O (Eq. 7) = {rep['objective_km2']:.6e} km^2 over {rep['n_samples']} samples, step "
                     f"{rep['step_s']:g} s")
    if extra:
        text = "; ".join(extra)
        lines += ["", text[0].upper() + text[1:] + f"; all requirements met: {'yes' if rep.get('all_passed') else 'no'}."]
    return lines


def _section_delta_t(result):
    rows = result.get("rows", [])
    if not rows:
        return []
    second = [r for r in rows if r["generation"] == 2]
    lines = ["", f"## Delta t of every combination ({len(rows)}; {len(second)} second generation; Figs. 5, 6, 8-12)",
             "", "The paper's named loops; full table: `dt_table.csv`, `dt_table.json`.", "",
             "| name | links | beams | max abs Delta t [s] | RMS [s] | loop |", "| --- | --- | --- | --- | --- | --- |"]
    shown = [r for r in rows if r["name"] in PAPER_LOOPS] or rows[:40]
    for r in shown:
        lines.append(f"| {r['name']} | {r['n_links']} | {r['n_beams']} | {r['max_abs_dt_s']:.3e} | "
                     f"{r['rms_dt_s']:.3e} | `{r['loop']}` |")
    null = [r for r in rows if r.get("vanishes_on_equal_arms")]
    if null:
        dts = [r["max_abs_dt_s"] for r in null]
        lines += ["", f"**Vanishing on equal arms.** {len(null)} entries are identically zero on equal static arms "
                  f"(catalogs/SCHEMA.md, `vanishes_on_equal_arms`): {', '.join(r['name'] for r in null)}. They "
                  f"carry no GW signal there, so their small Delta t (max abs {min(dts):.1e} to {max(dts):.1e} s on "
                  "this orbit) is no mark of quality: they are left out of every \"smallest\", of the "
                  "figures' highlights and of `tqtdi catalog rank` (unless `--include-null`)."]
    return lines


def _section_checks(result):
    checks = result.get("checks", [])
    lines = ["", "## Beyond the paper: the toolkit's own checks", "",
             "Questions the paper does not ask, answered on the same orbit. A \"no\" here is a finding of the "
             "toolkit's, not a disagreement with the paper."]
    if checks:
        lines += ["", "| check | toolkit | criterion | result | note |", "| --- | --- | --- | --- | --- |"]
        for r in checks:
            res = "-" if r["holds"] is None else ("yes" if r["holds"] else "no")
            lines.append(_cells((r["check"], r["toolkit"], r["criterion"] or "- (a figure)", res, r["note"] or "")))
    return lines


def _section_leading_residual(result):
    if "leading_residual" not in result:
        return []
    lines = ["", "### Symbolic expansion against numeric Delta t", "",
             "The closure module's expansion evaluated with the orbit's L, Ldot, Lddot at the anchor time: the "
             "leading residual (first non-vanishing order, six independent links) and the sum of orders 0-2. "
             "Entries: the paper's named loops; the summary line covers every second-generation entry.", "",
             "| name | leading order | max abs Delta t [s] | leading: max abs diff [s] | relative | "
             "orders 0-2: max abs diff [s] | relative |", "| --- | --- | --- | --- | --- | --- | --- |"]
    lr = result["leading_residual"]
    for name, r in lr.items():
        if name not in PAPER_LOOPS:
            continue
        o2 = r.get("through_order_2")
        tail = f"{o2['max_abs_difference_s']:.2e} | {o2['relative']:.2e}" if o2 else "- | -"
        lines.append(f"| {name} | {r['order']} | {r['max_abs_dt_s']:.3e} | "
                     f"{r['leading']['max_abs_difference_s']:.2e} | {r['leading']['relative']:.2e} | {tail} |")
    six = [r for r in lr.values() if r["order"] == 2]
    if six:
        worst = max(r["leading"]["max_abs_difference_s"] for r in six)
        rel = max(r["leading"]["relative"] for r in six)
        lines += ["", f"Over all {len(six)} entries whose leading order is 2 (Ldot-closed for six links): "
                  f"max abs difference {worst:.2e} s, max relative {rel:.2e}."]
    return lines


def _section_time_domain(result):
    td = result.get("time_domain") or {}
    if not td.get("combinations"):
        return []
    lines = ["", f"### Time domain: {td['days']:.2f} d simulated at {td['fs_hz']:g} Hz", "",
             "| name | rms Delta t [s] | measured / predicted laser residual ASD | band [Hz] |",
             "| --- | --- | --- | --- |"]
    for name, r in td["combinations"].items():
        ratio = r["measured_over_predicted_asd"]
        ratio = "below the floor" if ratio is None else f"{ratio:.3f}"
        band = "-" if r["band_hz"] is None else f"{r['band_hz'][0]:.1e} .. {r['band_hz'][1]:.1e}"
        lines.append(f"| {name} | {r['rms_dt_s']:.3e} | {ratio} | {band} |")
    return lines


def _section_sensitivity(result):
    rk = result.get("sensitivity")
    if not rk:
        return []
    rows = result.get("rows", [])
    lines = ["", "### Sensitivity of the paper's second-generation loops", "",
             f"S_h = S_n / R [1/Hz] ({rk['geometry']}; sky- and polarisation-averaged response, the paper's "
             "secondary noise through the same plan), ranked by S_h at each frequency and by max |Delta t| (the "
             "paper's ranking, scored above).", "",
             "| name | beams | S_h(1e-3 Hz) | S_h(1e-2 Hz) | S_h(1e-1 Hz) | rank S_h(1e-2 Hz) | max abs Delta t [s] | "
             "rank Delta t |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    order = rk["by_sensitivity"]["1e-02"]["order"]
    dt_order = rk.get("by_dt", {}).get("order", [])
    dts = {r["name"]: r["max_abs_dt_s"] for r in rows}
    for r in rk["rows"]:
        vals = " | ".join(f"{r[f'S_h_{fr}_per_hz']:.4e}" for fr in ("1e-03", "1e-02", "1e-01"))
        dtr = dt_order.index(r["name"]) + 1 if r["name"] in dt_order else "-"
        dtv = f"{dts[r['name']]:.3e}" if r["name"] in dts else "-"
        lines.append(f"| {r['name']} | {r['n_beams']} | {vals} | {order.index(r['name']) + 1} | {dtv} | {dtr} |")
    return lines


def _section_snr(result):
    from tdialgebra.cli.snr import report_lines

    return [("#" + line) if line.startswith("## ") else line for line in report_lines(result.get("snr"))]


def _section_figures(result):
    figs = result.get("figures") or {}
    if not figs:
        return []
    lines = ["", "## Figures"]
    paper = [k for k in PAPER_FIGURES if k in figs]
    own = [k for k in OWN_FIGURES if k in figs]
    if paper:
        lines += ["", "### The paper's figures, reproduced", ""]
        for k in paper:
            lines += [f"{PAPER_FIGURES[k]}:", "", f"![{k}]({figs[k]})", ""]
    if own:
        lines += ["", "### The toolkit's own figures (not in the paper)", ""]
        for k in own:
            lines += [f"{OWN_FIGURES[k][0].upper()}{OWN_FIGURES[k][1:]}:", "", f"![{k}]({figs[k]})", ""]
    return lines


def _section_timings(result):
    m = result.get("machine") or {}
    load, peak = m.get("load_average_1min_at_start"), m.get("peak_memory_gb")
    machine = f"{m.get('cpus', '?')} CPUs" + (f", 1-minute load average {load:.2f} at the start" if load is not None
                                             else "") + (f"; peak memory {peak:.2f} GB" if peak is not None else "")
    lines = ["", "## Timings", "", machine + ".", "", "| stage | seconds |", "| --- | --- |"]
    for st in result.get("stages", []):
        lines.append(f"| {st['title']} | {st['seconds']:.1f} |")
    lines.append(f"| total | {result['timings_s']['total']:.1f} |")
    return lines


#: The report's sections in order: each ``section(result) -> list of Markdown lines`` (empty: left out).
REPORT_SECTIONS = [_section_head, _section_claims, _section_constellation, _section_delta_t, _section_checks,
                   _section_leading_residual, _section_time_domain, _section_sensitivity, _section_snr,
                   _section_figures, _section_timings]


def write_report(out, result, sections=None):
    """``report.md`` in ``out`` from ``sections`` (default :data:`REPORT_SECTIONS`); returns its path."""
    lines = [line for section in (REPORT_SECTIONS if sections is None else sections) for line in section(result)]
    path = os.path.join(out, "report.md")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return path
