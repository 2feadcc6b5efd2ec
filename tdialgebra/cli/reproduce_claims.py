"""The claims ``tqtdi reproduce`` tests: the paper's own, and the toolkit's checks beyond it.

Application layer, beside :mod:`tdialgebra.cli.reproduce` (which computes the numbers) and
:mod:`tdialgebra.cli.reproduce_report` (which writes them). Zhou et al. 2021, PRD 103, 103026 has
Figs. 1-13 and Table I; every claim row names where the paper states it (section, figure, table or equation)
and the paper's own words or number. What the paper does not say (the whole catalog, per-family band edges,
sensitivity, the symbolic expansion, the time domain, the SNR) is a *check of the toolkit's own*, listed apart
and never scored as an agreement or a disagreement with the paper.

A claim row: ``where`` (in the paper), ``quantity``, ``toolkit``, ``paper``, ``criterion`` (the test that
decides ``agrees``, in words), ``agrees`` (True, False, or None when the span is too short to evaluate it)
and, when it fails, ``reason`` (one line from the numbers). A check row: ``check``, ``toolkit``,
``criterion`` (None for a figure reported without a test), ``holds`` (True, False or None) and ``note``.
"""

import math

from tdialgebra.evaluation import noise
from tdialgebra.evaluation.compile import PAPER_LOOPS

SECOND_FAMILIES = (("alpha", "alpha12", 8), ("X", "X16", 9), ("U", "U16", 10), ("P", "P16", 11), ("E", "E16", 12))

#: The paper's numbers, each with where it is stated.
PAPER = {
    "alpha_dt_s": 1.15e-5,  # Delta t_Sag = 4 Omega . A ~ 1.15e-5 s (Sec. III A, Fig. 5)
    "first_generation_dt_s": 1e-8,  # X, U, P, E "~1e-8 s" (Sec. III A, Fig. 6; abstract)
    "alpha_over_first_generation": 1e3,  # alpha "about three orders of magnitude worse" (Sec. III A)
    "second_generation_bound_s": 5e-12,  # "all ... below 5e-12 s" (Sec. III B)
    "second_generation_typical_s": 1e-12,  # "~1e-12 s" (abstract, Sec. III B, Sec. IV)
    "required_dt_alpha_s": 2.3e-7,  # "delta t_alpha <= 2.3e-7 s" (Sec. III A)
    "requirement_min_log10_f": -2.2,  # lowest required time differences at f ~ 10^-2.2 Hz (Fig. 6 caption)
    "ineffective_band_hz": (1e-3, 1e-1),  # first generation fails for 1e-3 <~ f <~ 1e-1 Hz (Sec. III A, Fig. 7)
    "second_generation_requirement_s": 1e-10,  # requirements "> 1e-10 s" (Sec. III B, Fig. 13)
    "chebyshev_precision_km": 1e-10,  # interpolation precision ~1e-10 km (Sec. II C)
}

#: Half a decade: the paper states band edges as powers of ten, so an edge "is" 1e-3 Hz when it rounds to it.
HALF_DECADE = math.sqrt(10.0)


def sagnac_estimate():
    """The paper's Delta t_Sag = 4 |Omega| |A| / c^2 [s]: A = sqrt(3) L^2 / 4, L = sqrt(3) x 1e5 km,
    |Omega| = 1 cycle / 3.65 d (Sec. III A)."""
    arm = noise.PAPER_MODEL.arm  # [m] sqrt(3) x 1e5 km
    area = math.sqrt(3.0) * arm ** 2 / 4.0
    omega = 2.0 * math.pi / (3.65 * 86400.0)
    return 4.0 * omega * area / noise.C_LIGHT ** 2


def _within(value, target, factor):
    return target / factor <= value <= target * factor


def paper_claims(rows, noise_rows, constellation=None, chebyshev=None):
    """The paper's claims against the toolkit's numbers, in the paper's order (Secs. II, III A, III B)."""
    by = {r["name"]: r for r in rows}
    table = []

    def add(where, what, value, paper, ok, criterion, reason=None):
        row = {"where": where, "quantity": what, "toolkit": value, "paper": paper, "criterion": criterion,
               "agrees": None if ok is None else bool(ok)}
        if ok is not None and not ok:
            row["reason"] = reason() if callable(reason) else (reason or "outside the criterion")
        table.append(row)

    for c in (constellation or {}).get("checks", []):
        covered = c.get("covered", True)
        add("Sec. II, II B, Fig. 2", f"{c['name']} [{c['unit']}]",
            f"{c['extreme']:.4g} ({c['which']}, day {c['t_day']:.0f})" if covered else "span too short",
            f"< {c['limit']:.4g}; met \"with some margins\"", c["passed"] if covered else None,
            f"largest |{c['quantity']}| below {c['limit']:.4g} {c['unit']}",
            f"{abs(c['extreme']):.4g} {c['unit']} exceeds the limit {c['limit']:.4g} {c['unit']}")
    at = (chebyshev or {}).get("at_samples")
    if at and at.get("position") is not None:
        km = at["position"] / 1e3
        add("Sec. II C", "Chebyshev fit: largest position error at the fitted samples [km]", f"{km:.2e}", "~1e-10",
            km <= 10 * PAPER["chebyshev_precision_km"], "at most 1e-9 km (the paper's ~1e-10 km, a factor 10)",
            f"{km:.1e} km is more than 10 x the paper's precision")

    if "alpha" in by:
        a = by["alpha"]["max_abs_dt_s"]
        add("Sec. III A, Fig. 5", "alpha: max abs Delta t (Sagnac term) [s]", f"{a:.3e}", "1.15e-5",
            abs(a / PAPER["alpha_dt_s"] - 1) < 0.05, "within 5 % of 1.15e-5 s",
            f"{100 * (a / PAPER['alpha_dt_s'] - 1):+.1f} % from the paper's value")
    s = sagnac_estimate()
    add("Sec. III A", "Sagnac estimate 4 Omega A / c^2 [s]", f"{s:.3e}", "1.15e-5",
        abs(s / PAPER["alpha_dt_s"] - 1) < 0.01, "within 1 % of 1.15e-5 s")
    first = [n for n in ("X", "U", "P", "E") if n in by]
    for name in first:
        v = by[name]["max_abs_dt_s"]
        add("Sec. III A, Fig. 6", f"{name}: max abs Delta t [s]", f"{v:.3e}", "~1e-8", _within(v, 1e-8, 10.0),
            "order of magnitude: 1e-9 <= value <= 1e-7 s", f"{v:.1e} s is more than a factor 10 from 1e-8 s")
    if "alpha" in by and first:
        ratios = {n: by["alpha"]["max_abs_dt_s"] / by[n]["max_abs_dt_s"] for n in first}
        lo, hi = min(ratios.values()), max(ratios.values())
        add("Sec. III A", "alpha over X, U, P, E (max abs Delta t)", f"{lo:.0f} .. {hi:.0f}",
            "about three orders of magnitude", all(_within(r, 1e3, 10.0) for r in ratios.values()),
            "every ratio 1e2 .. 1e4 (three orders of magnitude, to the order, as for ~1e-8 s)",
            lambda: ", ".join(f"{n} {r:.0f}" for n, r in ratios.items() if not _within(r, 1e3, 10.0))
            + " outside 1e2 .. 1e4")
    n = noise_rows
    a_min = n["alpha"]["min_required_dt_s"]
    add("Sec. III A, Eq. 13", "required dt_alpha (min over 1e-4..1e-1 Hz) [s]", f"{a_min:.3e}", "<= 2.3e-7",
        round(a_min, 8) == PAPER["required_dt_alpha_s"], "equals 2.3e-7 s to the paper's two digits",
        f"{a_min:.3e} s rounds to {round(a_min, 8):.2e} s")
    for name in ("X", "U", "P", "E"):
        r = n[name]
        add("Sec. III A, Fig. 6 caption", f"{name}: frequency of the lowest required Delta t [log10 Hz]",
            f"{r['log10_f_at_min']:.2f} ({r['min_required_dt_s']:.2e} s)", "-2.2",
            abs(r["log10_f_at_min"] - PAPER["requirement_min_log10_f"]) < 0.15, "within 0.15 of -2.2",
            f"minimum at log10 f = {r['log10_f_at_min']:.2f}")
    union = first_generation_band(n)
    if union is not None:
        (f_lo, f_hi), bands = union
        p_lo, p_hi = PAPER["ineffective_band_hz"]
        text = "none" if f_lo is None else f"{f_lo:.2g} .. {f_hi:.2g}"
        ok = len(bands) == 1 and _within(f_lo, p_lo, HALF_DECADE) and _within(f_hi, p_hi, HALF_DECADE)
        add("Sec. III A, Fig. 7", "X, U, P, E together: band below 0.5 Hz where the measured Delta t fails [Hz]",
            text, "1e-3 <~ f <~ 1e-1", ok,
            "one band whose edges round to the paper's decades (each within a factor sqrt(10) of 1e-3 and 1e-1 Hz)",
            lambda: f"{len(bands)} bands" if len(bands) != 1 else
            f"edges {f_lo:.3g} and {f_hi:.3g} Hz do not round to 1e-3 and 1e-1 Hz")

    second = [r for r in rows if r["generation"] == 2]
    live = [r for r in second if not r.get("vanishes_on_equal_arms")]
    paper_second = [r for r in live if r["name"] in PAPER_LOOPS]
    for _, label, fig in SECOND_FAMILIES:
        members = [r for r in paper_second if r["name"].startswith(label)]
        if members:
            vals = ", ".join(f"{r['name']} {r['max_abs_dt_s']:.2e}" for r in members)
            over = [r["name"] for r in members if r["max_abs_dt_s"] >= PAPER["second_generation_bound_s"]]
            add(f"Sec. III B, Fig. {fig}", f"{label}: max abs Delta t [s]", vals, "< 5e-12",
                not over, "every member below 5e-12 s", f"{', '.join(over)} at or above 5e-12 s")
    if paper_second:
        lo = min(paper_second, key=lambda r: r["max_abs_dt_s"])
        hi = max(paper_second, key=lambda r: r["max_abs_dt_s"])
        add("abstract; Sec. III B; Sec. IV", f"the paper's {len(paper_second)} second-generation loops: range of "
            "max abs Delta t [s]", f"{lo['max_abs_dt_s']:.2e} .. {hi['max_abs_dt_s']:.2e}", "~1e-12",
            all(_within(r["max_abs_dt_s"], PAPER["second_generation_typical_s"], 10.0) for r in paper_second),
            "order of magnitude: every loop 1e-13 .. 1e-11 s",
            lambda: ", ".join(r["name"] for r in paper_second
                              if not _within(r["max_abs_dt_s"], 1e-12, 10.0)) + " outside 1e-13 .. 1e-11 s")
        add("Sec. III B, Fig. 9", "the largest of the paper's second-generation loops",
            f"{hi['name']} ({hi['max_abs_dt_s']:.3e} s)", "an X16 loop", hi["name"].startswith("X16"),
            "the loop with the largest max abs Delta t is X16-1, -2 or -3", f"{hi['name']} is larger than every X16 loop")
        add("Sec. III B", "eight-beam loops (P16, E16) are better than the other second-generation loops",
            f"smallest: {lo['name']} ({lo['n_beams']} beams, {lo['max_abs_dt_s']:.3e} s)", "eight-beam best",
            lo["n_beams"] == 8, "the loop with the smallest max abs Delta t has eight beams",
            lambda: eight_beam_reason(paper_second))
    for name in ("alpha12-1", "X16-1"):
        if name not in n:
            continue
        r = n[name]
        add("Sec. III B, Fig. 13", f"{name}: minimum required Delta t [s]", f"{r['min_required_dt_s']:.2e}",
            "> 1e-10", r["min_required_dt_s"] > PAPER["second_generation_requirement_s"], "above 1e-10 s",
            f"{r['min_required_dt_s']:.2e} s is below the paper's 1e-10 s")
        if r.get("margin"):
            add("Sec. III B, Fig. 13", f"{name}: required over measured Delta t", f"{r['margin']:.0f}",
                "\"substantially lower than the requirements\"", r["margin"] >= 10,
                "the measured max abs Delta t at least 10 x below the required minimum",
                f"the measured Delta t is only {r['margin']:.1f} x below the requirement")
    return table


def first_generation_band(noise_rows):
    """((lowest, highest) edge [Hz], merged intervals) of the union of the bands below 0.5 Hz where X, U, P or E's
    measured Delta t fails (residual laser noise, paper Eq. 13, above the secondary noise, Eqs. 14-17); None without them.

    Below 0.5 Hz only: above it the secondary noise of X has a zero at f = 1/(2L) ~ 0.87 Hz (Eq. 14), around
    which any residual fails; the paper's statement is about the band of Fig. 7 away from it."""
    bands = []
    for name in ("X", "U", "P", "E"):
        bands += [tuple(b) for b in noise_rows.get(name, {}).get("ineffective_bands_hz", ()) if b[0] < 0.5]
    if not any("ineffective_bands_hz" in noise_rows.get(n, {}) for n in ("X", "U", "P", "E")):
        return None
    if not bands:
        return (None, None), []
    merged = []
    for lo, hi in sorted(bands):
        if merged and lo <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(hi, merged[-1][1]))
        else:
            merged.append((lo, hi))
    return (merged[0][0], merged[-1][1]), merged


def eight_beam_reason(loops):
    """Why the smallest Delta t among ``loops`` (rows) is not an eight-beam (P16, E16) loop: every loop below the
    best eight-beam one, by how much, and how the eight-beam loops rank among the 16-link loops alone."""
    eight = [r for r in loops if r["n_beams"] == 8]
    if not eight:
        return "no eight-beam loop among them"
    best8 = min(eight, key=lambda r: r["max_abs_dt_s"])
    below = sorted((r for r in loops if r["max_abs_dt_s"] < best8["max_abs_dt_s"]), key=lambda r: r["max_abs_dt_s"])
    gaps = ", ".join(f"{r['name']} ({r['n_links']} links, {r['n_beams']} beams) "
                     f"{100 * (1 - r['max_abs_dt_s'] / best8['max_abs_dt_s']):.1f} %" for r in below)
    sixteen = sorted((r for r in loops if r["n_links"] == 16), key=lambda r: r["max_abs_dt_s"])
    lead = []
    for r in sixteen:
        if r["n_beams"] != 8:
            break
        lead.append(r["name"])
    text = f"below the best eight-beam loop {best8['name']} ({best8['max_abs_dt_s']:.3e} s): {gaps}"
    others16 = [r for r in sixteen if r["n_beams"] != 8]
    if lead:
        text += f"; among the 16-link loops the {len(lead)} smallest are eight-beam ({', '.join(lead)})"
    if others16:
        other = others16[0]
        worse8 = [r["name"] for r in eight if r["max_abs_dt_s"] > other["max_abs_dt_s"]]
        if worse8:
            text += (f", but {', '.join(worse8)} are larger than {other['name']} ({other['n_beams']} beams, "
                     f"{other['max_abs_dt_s']:.3e} s)")
    return text


def toolkit_checks(rows, noise_rows, sensitivity=None):
    """The toolkit's own checks (claims the paper does not make), worded as questions the numbers answer."""
    table = []

    def add(check, value, criterion, holds, note=None):
        table.append({"check": check, "toolkit": value, "criterion": criterion,
                      "holds": None if holds is None else bool(holds), "note": note})

    second = [r for r in rows if r["generation"] == 2]
    if second:
        worst = max(second, key=lambda r: r["max_abs_dt_s"])
        add(f"every catalogued second-generation combination ({len(second)}, the paper's 15 among them): largest "
            "max abs Delta t [s]", f"{worst['max_abs_dt_s']:.3e} ({worst['name']})",
            "below 5e-12 s (the paper's bound, which it states for its own loops)",
            worst["max_abs_dt_s"] < PAPER["second_generation_bound_s"])
    req = [r for r in second if r.get("min_required_dt_s") and r.get("margin")]
    if req:
        worst = min(req, key=lambda r: r["margin"])
        add(f"second-generation entries with a splice-factor requirement ({len(req)} of {len(second)}): smallest "
            "required / measured", f"{worst['margin']:.0f} ({worst['name']}, m = {worst['splice_delay']})",
            "above 1 (measured max abs Delta t below the requirement minimum)", worst["margin"] > 1)
    for name in ("X", "U", "P", "E"):
        r = noise_rows.get(name, {})
        if "ineffective_bands_hz" in r:
            bands = r["ineffective_bands_hz"]
            text = ", ".join(f"{a:.3g} .. {b:.3g}" for a, b in bands) or "none"
            ratio = r["measured_dt_s"] / r["min_required_dt_s"]
            main = [b for b in bands if b[0] < 0.5]
            note = f"measured / lowest required Delta t {ratio:.2f}"
            if main:
                note += (f"; upper edge {main[-1][1]:.3g} Hz, {PAPER['ineffective_band_hz'][1] / main[-1][1]:.1f} x "
                         "below the 1e-1 Hz the paper gives for the four together, and proportional to the measured "
                         "Delta t (the residual ~ f^2 dt^2 meets the optical-path term ~ f^4 of Eqs. 14-17)")
            if any(b[0] >= 0.5 for b in bands):
                note += ("; above 0.5 Hz: around a zero of its secondary noise (Eqs. 14-17"
                         + ("; X's at 1/(2L) = 0.87 Hz)" if name == "X" else ")"))
            add(f"{name} alone: bands where its measured Delta t fails [Hz]", text, None, None, note)
    if sensitivity:
        for fr, v in sensitivity["by_sensitivity"].items():
            key = f"S_h_{fr}_per_hz"
            by_row = {r["name"]: r for r in sensitivity["rows"]}
            best = by_row[v["best"]]
            eight = [r for r in sensitivity["rows"] if r["n_beams"] == 8 and r[key] is not None]
            b8 = min(eight, key=lambda r: r[key]) if eight else None
            note = (f"best {v['best']} ({best['n_beams']} beams); best eight-beam {b8['name']} at "
                    f"{b8[key] / best[key]:.4g} x" if b8 else "no eight-beam loop has a finite S_h")
            add(f"is the paper's Delta t ranking (eight-beam best) also the ranking by sensitivity S_h at {fr} Hz?",
                f"{best[key]:.4e} 1/Hz; tied within {sensitivity.get('tie', 1e-3):g}: {', '.join(v['tied_with_best'])}",
                "every loop within the tie of the smallest S_h is eight-beam", v["eight_beam_best"], note)
    return table
