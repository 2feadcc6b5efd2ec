r"""Clock noise in the intermediary variables and its reduction by the sideband beatnotes, symbolically.

Hartwig & Bayle 2021 (PRD 103, 123027; "clock-jitter reduction in LISA time-delay interferometry
combinations"); PyTDI 2.x ``core.LISAClockCorrection`` is the peer. Notation of :mod:`.intervar` (MOSA ij on
S_i facing S_j, (i, j, k) cyclic: ij left, ik right; PyTDI's D_ij is the project's delay of the link received at
MOSA ij).

Clock model (LISA Instrument 2.3, ``instru_formulas.scet_*_fluctuations_preshift``): a beatnote X recorded
on S_i's clock, whose fractional frequency jitter is q_i, reads ``X_tps / (1 + q_i)``; to first order its
fluctuations gain ``- a_X q_i``, with a_X the beatnote's frequency (its offset, [Hz]; :func:`carrier_clock_model`).
The lasers locked to others carry clock noise too (``- fplan q_i`` in their frequency); it is laser noise
and cancels with it. The upper sidebands are the carriers phase-modulated at nu_ij (MOSA ij's modulation
frequency, about 2.4 GHz) by the clock: the local sideband carries ``nu_ij (q_i + m_ij)`` (m the modulation
noise), the distant one ``nu_ji D_ij (q_j + m_ji)``, and the sideband beatnote's frequency is
``a_sci_ij + nu_ji - nu_ij`` (first order in the Doppler shift), so (:func:`sideband_clock_model`)

    sci_sb_ij - sci_ij = nu_ji (D_ij q_j - q_i) + nu_ji D_ij m_ji - nu_ij m_ij,
    ref_sb_ij - ref_ij = nu_ik m_ik - nu_ij m_ij                               (no clock: same satellite).

Clock-difference variables (Hartwig & Bayle 2021, Eqs. 24-27; PyTDI ``LISAClockCorrection.rc``): with
``Delta M_i = (ref_sb_ik - ref_ik - ref_sb_ij + ref_ij) / 2 = nu_ij m_ij - nu_ik m_ik`` (the right-sided
modulation noise, measured on the satellite) :func:`clock_difference` is

    r_ij = (sci_sb_ij - sci_ij + D_ij Delta M_j) / nu_ji     (left MOSA ij)
    r_ik = (sci_sb_ik - sci_ik - Delta M_i) / nu_ki          (right MOSA ik)
         = D q_sender - q_receiver + (left-MOSA modulation noise only).

In frequency units the delays are Doppler-aware, so ``r_l = (1 - Ldot) q_send(t - L) - q_recv(t)``.

Clock noise in eta (:func:`eta_clock_coupling`, derived by composing :func:`.intervar.eta` with the carrier
clock model, not written by hand): eta of MOSA ij carries ``b_ij q_i + c_ij r_ij`` with

    left  ij: b = (a_ref_jk - a_ref_ji)/2 - a_sci_ij,       c = (a_ref_jk - a_ref_ji)/2
    right ik: b = -a_sci_ik - (a_ref_ij - a_ref_ik)/2,      c = 0

(plus ``(a_tmi - a_ref)/2`` terms that vanish because LISA Instrument's test-mass and reference
interferometers beat the same two beams). A reference beatnote's frequency is odd in its MOSA pair
(``a_ref_ik = -a_ref_ij``: adjacent minus local), and then these are PyTDI's weights
``(a_ref_jk - a_sci_ij)``, ``a_ref_jk`` and ``-(a_ref_ij + a_sci_ik)`` (``LISAClockCorrection.build``).

The correction of a combination (used by :mod:`tdialgebra.evaluation.timedomain.clock`): a combination
``sum_k s_k y_k(tau_k)`` (loop steps k, reception events tau_k) leaves ``sum_k s_k (b_k q_k(tau_k) + c_k
r_k(tau_k))``. Along the loop the clocks telescope like the lasers: crossing link l from reception event to
emission event adds ``r_l`` (``q_send(emission) - q_recv(reception) = r_l(reception)``), so
``q(tau_e) = q(t) + Q_e`` with Q_e a signed sum of the r's of the steps between the anchor and event e, all
read at the same events as the y's. Hence the residual is ``(sum_k s_k b_k) q(t) + sum_k s_k (b_k Q_k + c_k
r_k)``: the second sum is measured (the correction), the first vanishes for a loop that uses every link as
often forward as backward (Sagnac-free, e.g. X16-1) with constant beatnote frequencies, and is not
observable otherwise (PyTDI's correction leaves the same term: its R_ij reconstructs ``P_ij q_i`` only up to
it). :func:`correction_terms` gives this for a loop symbolically; a test checks it against PyTDI's
``LISAClockCorrection`` term by term.

>>> str(clock_difference("13", {"13": 2, "21": 3, "31": 5, "12": 7, "23": 11, "32": 13}))
'(1/5)*sci_sb_13 - (1/5)*sci_13 - (1/10)*ref_sb_13 + (1/10)*ref_13 + (1/10)*ref_sb_12 - (1/10)*ref_12'
"""

import sympy

from orbits.base.errors import InputError
from tdialgebra.algebra.intervar import (
    MOSAS,
    MeasurementSum,
    adjacent_mosa,
    check_mosa,
    delay_word,
    distant_mosa,
    eta,
    is_left,
    link_of_mosa,
    name,
)
from tdialgebra.algebra.numbers import sympy_value

#: LISA Instrument's default modulation frequencies [Hz] (``instru_defaults.MODULATION_FREQS``; PyTDI's default).
DEFAULT_MODULATION_FREQS = {"12": 2.4e9, "23": 2.4e9, "31": 2.4e9, "13": 2.401e9, "32": 2.401e9, "21": 2.401e9}

#: Commuting symbols: beatnote frequencies a_<kind>_ij [Hz] and modulation frequencies nu_ij [Hz].
A_SYM = {(kind, m): sympy.Symbol(f"a_{kind}_{m}") for kind in ("sci", "ref", "tmi", "sci_sb", "ref_sb") for m in MOSAS}
NU_SYM = {m: sympy.Symbol(f"nu_{m}") for m in MOSAS}


def _m(kind, mosa, coeff=1):
    return MeasurementSum.symbol(name(kind, mosa), coeff)


def modulation_frequencies(values=None):
    """``{mosa: nu [Hz] as an exact sympy number}``; ``values``: {MOSA or link: Hz}, None for LISA's defaults,
    or ``"symbols"`` for the symbols :data:`NU_SYM`."""
    if isinstance(values, str) and values == "symbols":
        return dict(NU_SYM)
    values = DEFAULT_MODULATION_FREQS if values is None else values
    out = {}
    for key, v in dict(values).items():
        f = sympy.Rational(v) if isinstance(v, float) else sympy_value(v, f"modulation frequency of MOSA {key}")
        if not (f.is_number and f.is_positive):
            raise InputError(f"modulation frequency of MOSA {key} must be a positive number of Hz, got {v!r}")
        out[check_mosa(key)] = f
    missing = [m for m in MOSAS if m not in out]
    if missing:
        raise InputError(f"modulation frequencies missing for MOSA {', '.join(missing)}")
    return out


def modulation_difference(sat):
    """Delta M_i = (ref_sb_ik - ref_ik - ref_sb_ij + ref_ij) / 2 (right-sided minus left-sided modulation
    noise on S_i, read by the reference interferometers; PyTDI ``LISAClockCorrection.delta_M``)."""
    ij = {1: "12", 2: "23", 3: "31"}[int(sat)]
    ik = adjacent_mosa(ij)
    h = sympy.Rational(1, 2)
    return _m("ref_sb", ik, h) - _m("ref", ik, h) - _m("ref_sb", ij, h) + _m("ref", ij, h)


def clock_difference(mosa, modulation_freqs=None, reduction=True):
    """r_ij in beatnotes (module docstring): ``D_ij q_j - q_i`` measured by the sidebands, in units of the
    clock's fractional frequency. ``reduction``: remove the right-sided modulation noise with Delta M."""
    m = check_mosa(mosa)
    nu = modulation_frequencies(modulation_freqs)
    sender = distant_mosa(m)
    base = _m("sci_sb", m) - _m("sci", m)
    if reduction:
        if is_left(m):
            base = base + modulation_difference(int(m[1])).delay(*delay_word(m))
        else:
            base = base - modulation_difference(int(m[0]))
    return base * (1 / nu[sender])


def clock_differences(modulation_freqs=None, reduction=True):
    """``{link: r}`` of the six MOSAs keyed by the project link each receives."""
    return {link_of_mosa(m): clock_difference(m, modulation_freqs, reduction) for m in MOSAS}


def carrier_clock_model():
    """The clock part of each carrier beatnote: ``{"sci_ij": -a_sci_ij q_i, "ref_ij": ..., "tmi_ij": ...}``."""
    out = {}
    for m in MOSAS:
        q = f"q_{m[0]}"
        for kind in ("sci", "ref", "tmi"):
            out[name(kind, m)] = MeasurementSum.symbol(q, -A_SYM[(kind, m)])
    return out


def sideband_clock_model():
    """Clock and modulation part of every beatnote, carriers and sidebands (module docstring), with the
    modulation frequencies :data:`NU_SYM` and modulation noises ``m_ij``; ``a_sci_sb_ij = a_sci_ij + nu_ji - nu_ij``,
    ``a_ref_sb_ij = a_ref_ij + nu_ik - nu_ij``."""
    out = carrier_clock_model()
    for m in MOSAS:
        i, ji, ik = m[0], distant_mosa(m), adjacent_mosa(m)
        j = ji[0]
        q_i, q_j = MeasurementSum.symbol(f"q_{i}"), MeasurementSum.symbol(f"q_{j}")
        nu_m, nu_ji, nu_ik = NU_SYM[m], NU_SYM[ji], NU_SYM[ik]
        a_sb = A_SYM[("sci", m)] + nu_ji - nu_m
        out[name("sci_sb", m)] = ((q_j + _m("m", ji)).delay(*delay_word(m)) * nu_ji - (q_i + _m("m", m)) * nu_m
                                  - q_i * a_sb)
        a_rsb = A_SYM[("ref", m)] + nu_ik - nu_m
        out[name("ref_sb", m)] = (q_i + _m("m", ik)) * nu_ik - (q_i + _m("m", m)) * nu_m - q_i * a_rsb
    return out


def eta_clock_coupling(mosa):
    """``(b, c)``: eta of MOSA ij carries ``b q_i + c r_ij`` of clock noise (module docstring), sympy expressions
    in the beatnote frequencies :data:`A_SYM`, derived by composing eta with :func:`carrier_clock_model` and
    writing ``D_ij q_j = r_ij + q_i``."""
    m = check_mosa(mosa)
    i, j = m[0], m[1]
    clock = eta(m).compose(carrier_clock_model())
    here, there = sympy.Integer(0), sympy.Integer(0)
    for coeff, word, label in clock:
        if word == () and label == f"q_{i}":
            here += coeff
        elif word == delay_word(m) and label == f"q_{j}":
            there += coeff
        else:
            raise InputError(f"unexpected clock term {coeff} {word} {label} in eta_{m}")  # pragma: no cover
    return sympy.expand(here + there), sympy.expand(there)


def coupling_weights(expr):
    """``{(kind, mosa): rational}`` of a coupling expression linear in :data:`A_SYM` (for the numeric kernel)."""
    out = {}
    for key, sym in A_SYM.items():
        c = sympy.expand(expr).coeff(sym)
        if c != 0:
            out[key] = c
    rest = sympy.expand(expr - sum(c * A_SYM[k] for k, c in out.items()))
    if rest != 0:
        raise InputError(f"coupling {expr} is not linear in the beatnote frequencies")  # pragma: no cover
    return out


def correction_terms(combination):
    """The measured clock residual of a y combination as sums over r's: ``{"b": {...}, "c": {...}}``.

    For each term ``coeff x word x y_l`` of the combination the residual holds ``coeff x word x (b_l q_recv +
    c_l r_l)``; ``q_recv`` at the event reached by ``word`` is ``q(t)`` plus the r's along ``word``
    (``D_l q_send = r_l + q_recv``, applied one delay at a time). Returns a MeasurementSum over names
    ``r_ij`` per coupling name ``b_ij`` / ``c_ij`` (weights of the eta of MOSA ij), and the coefficient of
    ``q(t)`` at the anchor (the unobservable part) per weight: ``{"r": {weight: MeasurementSum},
    "anchor": {weight: coefficient}}``. Delays only (the loops' advancements are handled numerically).
    """
    from orbits.links import LISA_INDEX, link_of

    r_terms, anchor = {}, {}
    for coeff, word, ymeas in combination:
        mosa = LISA_INDEX[link_of(ymeas)]
        c_key, b_key = f"c_{mosa}", f"b_{mosa}"
        r_terms[c_key] = r_terms.get(c_key, MeasurementSum()) + MeasurementSum({(word, f"r_{mosa}"): coeff})
        # q at the event reached by the word: each delay D_a crossed adds r_a (D_a q_send = r_a + q_recv), so
        # word q = q(t) + sum_n word[:n] r_{word[n]}
        acc = MeasurementSum()
        for n, (step_link, e) in enumerate(word):
            if e < 0:
                raise InputError("correction_terms handles delay words only (the numeric kernel handles advancements)")
            acc = acc + MeasurementSum({(word[:n], f"r_{LISA_INDEX[step_link]}"): 1})
        r_terms[b_key] = r_terms.get(b_key, MeasurementSum()) + acc * coeff
        anchor[b_key] = anchor.get(b_key, 0) + coeff
    return {"r": r_terms, "anchor": anchor}


__all__ = ["DEFAULT_MODULATION_FREQS", "A_SYM", "NU_SYM", "modulation_frequencies", "modulation_difference",
           "clock_difference", "clock_differences", "carrier_clock_model", "sideband_clock_model", "eta_clock_coupling",
           "coupling_weights", "correction_terms"]
