r"""Intermediary variables xi and eta: the six-laser beatnotes of LISA-like instruments reduced to three lasers.

A LISA-like satellite S_i carries two movable optical sub-assemblies (MOSAs), ``ij`` facing S_j and ``ik``
facing S_k, each with its own laser ``p_ij`` and three interferometers (LISA Instrument 2.x and PyTDI 2.x
names; Otto 2015, PhD thesis, Hannover; Bayle et al. 2019, PRD 99, 084023; Hartwig & Bayle 2021, PRD 103,
123027): science ``sci_ij`` (distant beam from S_j against the local laser), reference ``ref_ij`` (adjacent laser
``p_ik`` against the local one) and test-mass ``tmi_ij`` (adjacent laser, reflected by the test mass, against the
local one), plus the upper-sideband versions ``sci_sb_ij`` and ``ref_sb_ij`` that carry the clock (see
:mod:`tdialgebra.algebra.clock`). MOSA ``ij`` is where the light of link ``ij`` (LISA index: received at S_i,
emitted by S_j) is received, i.e. the project link :data:`orbits.links.LINK_OF_LISA` ``[ij]``; the delay
``D_ij`` of PyTDI is the project's ``D_l`` of that link (:data:`operators.DELAY`), so the same non-commuting
operator words as the loops (:mod:`.operators`) act on the beatnotes.

The beatnote model (LISA Instrument 2.3, ``instru/instru_formulas.py`` and ``instru_model.py``; frequency
fluctuations [Hz], each displacement written as the frequency it imprints, nu_0 x / c; first order; the Doppler
factor ``1 - Ldot`` of a delayed term belongs to the Doppler-aware delay of the numeric kernel,
:mod:`tdialgebra.evaluation.timedomain.intervar`, as in the processor):

    sci_ij = D_ij (p_ji + x_ji) + x_ij - p_ij + o^sci_ij                 (distant minus local beam)
    ref_ij = p_ik + b_ij + b_i - p_ij + o^ref_ij                          (adjacent minus local beam)
    tmi_ij = p_ik + b_ij + b_i - p_ij + 2 (x_ij - tm_ij) + o^tmi_ij        (the same, bounced off the test mass)

with x_ij the MOSA (optical bench) displacement along the link, tm_ij the test-mass displacement, b_ij the
non-reciprocal and b_i the reciprocal backlink noise, o the readout noises (:func:`beatnote_model`). The
sign of each beatnote is LISA Instrument's (``tps_sci_carrier_fluctuations = distant - local``,
``tps_ref/tmi = adjacent - local``, the test-mass term ``local - 2 nu_0 (x - tm) / c`` of
``local_tmi_carrier_fluctuations``).

xi removes the MOSA motion (Otto 2015, Eq. 5.14; PyTDI ``intervar.XI_12``):

    xi_ij = sci_ij + (ref_ij - tmi_ij) / 2 + D_ij (ref_ji - tmi_ji) / 2
          = D_ij p_ji - p_ij + tm_ij + D_ij tm_ji + readout          (x_ij, x_ji, the backlink cancel)

eta removes the second laser of each satellite (Otto 2015, Eqs. 5.18-19; PyTDI ``ETA_12_XI``, ``ETA_13_XI``).
With (i, j, k) a cyclic permutation of (1, 2, 3), MOSA ij is a *left* MOSA (12, 23, 31: links 3, 1, 2) and
ik a *right* one (13, 32, 21: links 2', 1', 3'):

    eta_ij = xi_ij + D_ij (ref_ji - ref_jk) / 2  = D_ij p_jk - p_ij + ...
    eta_ik = xi_ik + (ref_ij - ref_ik) / 2       = D_ik p_ki - p_ij + ...

so with the three lasers ``C_i = p_ij`` (the left MOSAs' lasers: C_1 = p_12, C_2 = p_23, C_3 = p_31)
every eta is the three-laser one-way measurement of its link, the design notes' ``y_l = D_l C_send - C_recv``
(in frequency units the Doppler-aware ``(1 - Ldot) C_send(t - L) - C_recv``): :func:`three_laser_residual`
shows it term by term, and what remains of the other terms is the test-mass, non-reciprocal backlink and
readout noise (the reciprocal backlink cancels in eta, the non-reciprocal one does not).

>>> str(xi("12"))
'sci_12 + (1/2)*ref_12 - (1/2)*tmi_12 + (1/2)*ref_21;3 - (1/2)*tmi_21;3'
>>> str(eta("13", beatnotes=False))
'xi_13 + (1/2)*ref_12 - (1/2)*ref_13'
>>> str(three_laser_residual("12"))
'0'
"""

import re

import sympy

from orbits.base.errors import InputError
from orbits.links import LINK_OF_LISA, LISA_INDEX, LISA_LINK_ORDER, link_of, normalize_link
from tdialgebra.algebra.numbers import sympy_value
from tdialgebra.algebra.operators import Combination, _check_word, _format_coeff, _join_terms, _WordSum, format_subscript, reduce_word

#: MOSAs in the LISA tools' order (lisaorbits, LISA Instrument, PyTDI): 12, 23, 31 (left), 13, 32, 21 (right).
MOSAS = LISA_LINK_ORDER
LEFT_MOSAS = ("12", "23", "31")
RIGHT_MOSAS = ("13", "32", "21")
#: Beatnote kinds: carrier science, reference, test-mass interferometers; upper sidebands of science and reference.
CARRIER_KINDS = ("sci", "ref", "tmi")
SIDEBAND_KINDS = ("sci_sb", "ref_sb")
KINDS = CARRIER_KINDS + SIDEBAND_KINDS

_NAME_RE = re.compile(r"^([A-Za-z][A-Za-z_]*?)_?([123]{1,2})$")


def check_mosa(mosa):
    """``mosa`` as the LISA index string "ij" (received at S_i from S_j); also accepts a project link ("3'").

    >>> check_mosa(12), check_mosa("3'"), check_mosa("31")
    ('12', '21', '31')
    """
    text = str(mosa).strip()
    if text in LINK_OF_LISA:
        return text
    try:
        return LISA_INDEX[normalize_link(mosa)]
    except InputError:
        raise InputError(f"unknown MOSA {mosa!r}; MOSAs are {', '.join(MOSAS)} (or the project links 1 .. 3')") from None


def link_of_mosa(mosa):
    """The project link received at MOSA ij (:data:`orbits.links.LINK_OF_LISA`)."""
    return LINK_OF_LISA[check_mosa(mosa)]


def mosa_of_link(link):
    """The MOSA (LISA index) that receives project link ``link``."""
    return LISA_INDEX[normalize_link(link)]


def distant_mosa(mosa):
    """MOSA ji, the one that sends the light MOSA ij receives."""
    m = check_mosa(mosa)
    return m[1] + m[0]


def adjacent_mosa(mosa):
    """MOSA ik, the other MOSA on the same satellite as ij."""
    m = check_mosa(mosa)
    return m[0] + str(6 - int(m[0]) - int(m[1]))


def is_left(mosa):
    """True for the left MOSAs 12, 23, 31 (ij with (i, j, k) cyclic), whose lasers are the three lasers C_i."""
    return check_mosa(mosa) in LEFT_MOSAS


def primary_mosa(sat):
    """The left MOSA of satellite ``sat`` (1 -> 12, 2 -> 23, 3 -> 31): its laser is C_sat of the three-laser model."""
    return {1: "12", 2: "23", 3: "31"}[int(sat)]


def delay_word(mosa):
    """The operator word of PyTDI's D_ij: the project delay D_l of link l = :func:`link_of_mosa` (ij)."""
    return ((link_of_mosa(mosa), 1),)


def name(kind, mosa):
    """Measurement name ``kind_ij`` (PyTDI's, e.g. ``sci_12``, ``ref_sb_13``, ``eta_12``)."""
    return f"{kind}_{check_mosa(mosa)}"


def split_name(text):
    """``(kind, index)`` of a name such as ``sci_12``, ``ref_sb_13``, ``q_1`` or ``eta_21``."""
    m = _NAME_RE.match(str(text))
    if not m:
        raise InputError(f"cannot read measurement name {text!r}; names are kind_ij (e.g. sci_12) or kind_i")
    return m.group(1).rstrip("_"), m.group(2)


class MeasurementSum(_WordSum):
    """``sum coeff x word x symbol`` over named measurements or model symbols, terms keyed by ``(word, name)``.

    The beatnote analogue of :class:`.operators.Combination` (same words, same reduction, exact sympy
    coefficients, which may hold commutative symbols such as beatnote frequencies). ``name`` is a string
    ``kind_ij`` (``sci_12``, ``eta_13``) or ``kind_i`` (``q_1``). Compose with :meth:`compose`, read PyTDI's
    combinations with :meth:`from_pytdi`, write them with :meth:`to_pytdi`.

    >>> s = MeasurementSum({((), "sci_12"): 1}).delay(("3", 1)) + MeasurementSum({((), "ref_12"): "1/2"})
    >>> str(s), s.to_pytdi()
    ('sci_12;3 + (1/2)*ref_12', {'sci_12': [(1.0, ['D_12'])], 'ref_12': [(0.5, [])]})
    """

    def __init__(self, terms=None):
        self._terms = {}
        for key, coeff in dict(terms or {}).items():
            try:
                word, label = key
            except (TypeError, ValueError):
                raise InputError(f"term key {key!r} is not (word, name)") from None
            split_name(label)
            self._add(reduce_word(_check_word(word)), str(label), coeff)
        self._prune()

    @classmethod
    def symbol(cls, label, coeff=1):
        """The single term ``coeff x label``."""
        return cls({((), label): coeff})

    @property
    def names(self):
        """The names the sum uses, in first-appearance order."""
        out = []
        for _, n in self._terms:
            if n not in out:
                out.append(n)
        return out

    _also_not_scalar = (Combination,)

    @staticmethod
    def _scaled(coeff, scalar):
        return sympy.expand(coeff * scalar)

    def delay(self, *word):
        """Apply an operator word on the left (``delay(("3", 1))`` = D_3 x self = PyTDI's D_12 x self)."""
        return super().delay(*word)

    def compose(self, mapping):
        """Substitute every name found in ``mapping`` (name -> MeasurementSum) by its sum, delayed by the
        term's word; names not in ``mapping`` stay (PyTDI's ``combination @ mapping``)."""
        out = MeasurementSum()
        for (w, n), c in self._terms.items():
            if n in mapping:
                for (v, m), d in mapping[n]._terms.items():
                    out._add(reduce_word(w + v), m, sympy.expand(c * d))
            else:
                out._add(w, n, c)
        return out._prune()

    def subs(self, values):
        """Coefficients with sympy symbols replaced (``values``: {symbol: value})."""
        return MeasurementSum({k: sympy.expand(sympy_value(v).subs(values)) for k, v in self._terms.items()})

    def restricted(self, prefixes):
        """The terms whose name's kind is in ``prefixes``."""
        return MeasurementSum({k: v for k, v in self._terms.items() if split_name(k[1])[0] in tuple(prefixes)})

    def format(self, style="ascii"):
        """Text: ``sci_12 + (1/2)*ref_21;3`` (the word as a y subscript, :func:`.operators.format_subscript`)."""
        if not self._terms:
            return "0"
        parts = []
        for (w, n), c in self._terms.items():
            sign, ctext = _format_coeff(c, style)
            sub = format_subscript(w, style)
            parts.append((sign, ctext + n + (";" + sub if sub else "")))
        return _join_terms(parts)

    def __repr__(self):
        return f"<MeasurementSum {self.format('ascii')}>"

    # -- PyTDI -------------------------------------------------------------------------------------------
    def to_pytdi(self):
        """PyTDI components ``{name: [(float coefficient, [operators])]}``: our (l, +1) is ``D_ij`` with ij the
        LISA index of link l, our (l, -1) is PyTDI's ``A_ji`` (PyTDI's ``A_ji`` inverts ``D_ij``, ``core.build_shifts``)."""
        out = {}
        for (w, n), c in self._terms.items():
            ops = []
            for link, e in w:
                ij = LISA_INDEX[link]
                ops.append(f"D_{ij}" if e > 0 else f"A_{ij[1]}{ij[0]}")
            out.setdefault(n, []).append((float(c), ops))
        return out

    @classmethod
    def from_pytdi(cls, combination):
        """Read a PyTDI combination (an object with ``components`` or the components dict itself); float
        coefficients are converted exactly (``sympy.Rational`` of the binary value)."""
        components = getattr(combination, "components", combination)
        out = cls()
        for label, polynomial in dict(components).items():
            for coeff, ops in polynomial:
                word = []
                for op in ops:
                    kind, ij = split_name(op)
                    if kind == "D":
                        word.append((LINK_OF_LISA[ij], 1))
                    elif kind == "A":
                        word.append((LINK_OF_LISA[ij[1] + ij[0]], -1))
                    else:
                        raise InputError(f"unknown PyTDI operator {op!r}; operators are D_ij and A_ij")
                value = sympy.Rational(float(coeff)) if isinstance(coeff, float) else sympy_value(coeff)
                out._add(reduce_word(tuple(word)), str(label), value)
        return out._prune()


def _m(kind, mosa, coeff=1):
    return MeasurementSum.symbol(name(kind, mosa), coeff)


HALF = sympy.Rational(1, 2)


def xi(mosa):
    """xi_ij in beatnotes: ``sci_ij + (ref_ij - tmi_ij)/2 + D_ij (ref_ji - tmi_ji)/2`` (PyTDI ``XI_12``)."""
    ij = check_mosa(mosa)
    ji = distant_mosa(ij)
    local = _m("sci", ij) + _m("ref", ij, HALF) - _m("tmi", ij, HALF)
    return local + (_m("ref", ji, HALF) - _m("tmi", ji, HALF)).delay(*delay_word(ij))


def eta(mosa, beatnotes=True):
    """eta_ij: in beatnotes (default) or, with ``beatnotes=False``, in xi_ij and reference beatnotes (PyTDI's
    ``ETA_12_XI``): left MOSA ``xi_ij + D_ij (ref_ji - ref_jk)/2``, right MOSA ``xi_ik + (ref_ij - ref_ik)/2``."""
    m = check_mosa(mosa)
    if is_left(m):
        ji = distant_mosa(m)
        jk = adjacent_mosa(ji)
        extra = (_m("ref", ji, HALF) - _m("ref", jk, HALF)).delay(*delay_word(m))
    else:
        ij = adjacent_mosa(m)  # m = ik
        extra = _m("ref", ij, HALF) - _m("ref", m, HALF)
    base = xi(m) if beatnotes else _m("xi", m)
    return base + extra


def xi_set():
    """``{"xi_ij": xi(ij)}`` for the six MOSAs, in beatnotes (PyTDI's ``XI_SET``)."""
    return {f"xi_{m}": xi(m) for m in MOSAS}


def eta_set():
    """``{"eta_ij": eta(ij)}`` for the six MOSAs (PyTDI's ``ETA_SET``)."""
    return {f"eta_{m}": eta(m) for m in MOSAS}


def eta_by_link():
    """``{link: eta of the MOSA receiving it}``: the project's y_l as beatnotes, ready for the processor."""
    return {link_of_mosa(m): eta(m) for m in MOSAS}


def xi_by_link():
    """``{link: xi of the MOSA receiving it}``."""
    return {link_of_mosa(m): xi(m) for m in MOSAS}


def combination_in_beatnotes(combination):
    """A y combination (:class:`.operators.Combination`) written in beatnotes: each ``y_l`` replaced by
    ``eta`` of MOSA ``LISA_INDEX[l]`` (PyTDI's ``X2_ETA @ ETA_SET``)."""
    terms = MeasurementSum()
    for coeff, word, ymeas in combination:
        terms = terms + MeasurementSum({(word, "eta_" + mosa_of_link(link_of(ymeas))): coeff})
    return terms.compose(eta_set())


def beatnote_model():
    """The beatnotes in terms of the instrument's noises (module docstring; LISA Instrument 2.3's model).

    Symbols: ``p_ij`` laser of MOSA ij, ``x_ij`` MOSA (optical bench) displacement, ``tm_ij`` test-mass
    displacement, ``bl_ij`` non-reciprocal and ``rbl_i`` reciprocal backlink, ``osci_ij``, ``oref_ij``,
    ``otmi_ij`` readout noises; all as frequency fluctuations [Hz]. Returns ``{"sci_ij": ..., "ref_ij": ...,
    "tmi_ij": ...}``.
    """
    out = {}
    for ij in MOSAS:
        ji, ik = distant_mosa(ij), adjacent_mosa(ij)
        i = ij[0]
        out[name("sci", ij)] = ((_m("p", ji) + _m("x", ji)).delay(*delay_word(ij)) + _m("x", ij) - _m("p", ij)
                                + _m("osci", ij))
        adjacent = _m("p", ik) + _m("bl", ij) + MeasurementSum.symbol(f"rbl_{i}") - _m("p", ij)
        out[name("ref", ij)] = adjacent + _m("oref", ij)
        out[name("tmi", ij)] = adjacent + _m("x", ij, 2) - _m("tm", ij, 2) + _m("otmi", ij)
    return out


def three_laser_model():
    """``{"eta_ij": D_ij C_j - C_i}`` in the laser symbols ``p``: C_i = p of the left MOSA of S_i
    (:func:`primary_mosa`), i.e. the design notes' y_l = D_l C_send - C_recv with l the link received at MOSA ij."""
    out = {}
    for ij in MOSAS:
        i, j = int(ij[0]), int(ij[1])
        out[f"eta_{ij}"] = _m("p", primary_mosa(j)).delay(*delay_word(ij)) - _m("p", primary_mosa(i))
    return out


def three_laser_residual(mosa):
    """eta_ij of the beatnote model minus the three-laser one-way measurement, restricted to the laser and
    MOSA-motion symbols (``p``, ``x``): identically 0 (the laser and optical-bench cancellation)."""
    m = check_mosa(mosa)
    full = eta(m).compose(beatnote_model())
    return (full - three_laser_model()[f"eta_{m}"]).restricted(("p", "x"))


def secondary_noise(mosa):
    """What eta_ij of the beatnote model keeps besides D_ij C_j - C_i: test mass, non-reciprocal backlink, readout.

    >>> print(secondary_noise("13"))
    osci_13 - (1/2)*bl_13 + tm_13 - (1/2)*otmi_13 + (1/2)*oref_31;2' + tm_31;2' - (1/2)*otmi_31;2' + (1/2)*bl_12 + (1/2)*oref_12
    """
    m = check_mosa(mosa)
    return eta(m).compose(beatnote_model()) - three_laser_model()[f"eta_{m}"]


__all__ = [
    "MOSAS", "LEFT_MOSAS", "RIGHT_MOSAS", "KINDS", "CARRIER_KINDS", "SIDEBAND_KINDS", "MeasurementSum",
    "check_mosa", "link_of_mosa", "mosa_of_link", "distant_mosa", "adjacent_mosa", "is_left", "primary_mosa",
    "delay_word", "name", "split_name", "xi", "eta", "xi_set", "eta_set", "xi_by_link", "eta_by_link",
    "combination_in_beatnotes", "beatnote_model", "three_laser_model", "three_laser_residual", "secondary_noise",
]
