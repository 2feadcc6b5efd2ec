"""The fifteen first-generation TDI combinations as loops, zeta, and the optimal A, E, T.

Zhou et al. 2021 (PRD 103, 103026), Sec. III A: (alpha, beta, gamma), (X, Y, Z), (U, V, W), (E, F, G),
(P, Q, R).  The paper gives alpha, X, U, P, E (its Fig. 4 and the paths "_1" of Sec. IV B); the other
two of each triple follow by the cyclic relabelling 1 -> 2 -> 3 -> 1 of the satellites (links 1 -> 2 ->
3 -> 1, primes kept).  The paper's Delta t formulas (Sec. III A, first-generation comma notation, all
delays evaluated at t) are kept verbatim in :data:`PAPER_DELTA_T` and checked against the loops to
first order in Ldot (:func:`paper_delta_t_first_order`, :func:`loop_delta_t_first_order`).

zeta (the fully symmetric Sagnac combination, Armstrong, Estabrook & Tinto 1999; Tinto & Dhurandhar,
Living Rev. Rel. 8, 4, 2005) is also a closed six-link loop, L-closed for three arms:
``zeta = y32,2 - y23,3 + y13,3 - y31,1 + y21,1 - y12,2`` is the loop ``->3' <-1 ->2' <-3 ->1' <-2``.
The optimal combinations of Prince, Tinto, Larson & Armstrong (PRD 66, 122002, 2002) are the linear
combinations ``A = (gamma - alpha) / sqrt 2``, ``E = (alpha - 2 beta + gamma) / sqrt 6``,
``T = (alpha + beta + gamma) / sqrt 3`` (named ``A_opt``, ``E_opt``, ``T_opt`` here, since E is also
a first-generation loop).

>>> FIRST_GENERATION["X"].loop.n_links, FIRST_GENERATION["beta"].loop.start
(8, 2)
"""

import re
from dataclasses import dataclass

import sympy as sp

from orbits.base.errors import InputError, ParseError
from orbits.links import CYCLIC, CYCLIC2, LINKS, normalize_link
from tdialgebra.algebra.closure import closure_levels, first_order_matrix
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.paper import FIRST_GENERATION_PRINTED


@dataclass(frozen=True)
class Combination:
    """A named loop with the event at time t (``anchor``) and where it comes from."""

    name: str
    family: str
    loop: Loop
    anchor: int
    source: str


#: The five representative loops, read off the paper's paths "_1" (Sec. IV B, Eqs. 17-27) with the
#: anchor (event at time t) that reproduces the printed Delta t.  P's printed Delta t puts t at no event
#: of the loop (its subscripts are first-generation sums); anchor 3 (S2, where two beams meet) is used.
BASE = {
    "alpha": (FIRST_GENERATION_PRINTED["alpha"], 3, "Sec. III A Eq. 9 and Sec. IV B path alpha_1"),
    "X": (FIRST_GENERATION_PRINTED["X"], 4, "Sec. III A Delta t_X and Sec. IV B path X_1"),
    "U": (FIRST_GENERATION_PRINTED["U"], 4, "Sec. III A Delta t_U and Sec. IV B path U_1"),
    "E": (FIRST_GENERATION_PRINTED["E"], 3, "Sec. III A Delta t_E and Sec. IV B path E_1"),
    "P": (FIRST_GENERATION_PRINTED["P"], 3, "Sec. III A Delta t_P and Sec. IV B path P_1"),
}
#: Names of each triple under the cyclic relabelling 1 -> 2 -> 3 -> 1 (paper Sec. III A).
TRIPLES = {
    "alpha": ("alpha", "beta", "gamma"),
    "X": ("X", "Y", "Z"),
    "U": ("U", "V", "W"),
    "E": ("E", "F", "G"),
    "P": ("P", "Q", "R"),
}
#: zeta as a loop (see the module docstring). Its textbook form delays every term once, which puts t at
#: no event of the loop; event 0 (S1) is used as anchor.
ZETA = ("->3' <-1 ->2' <-3 ->1' <-2", 0, "Armstrong, Estabrook & Tinto 1999; Tinto & Dhurandhar 2005")

#: The paper's printed first-generation time differences (Sec. III A), verbatim (LaTeX subscripts).
PAPER_DELTA_T = {
    "alpha": "L_{2,13}+L_{1,3}+L_{3}-L_{2'}-L_{1',2'}-L_{3',1'2'}",
    "X": "L_{3',322'}+L_{3,22'}+L_{2,2'}+L_{2'}-L_{3}-L_{3',3}-L_{2',3'3}-L_{2,2'3'3}",
    "U": "L_{2',3'1'1}+L_{3',1'1}+L_{1',1}+L_{1}-L_{3'}-L_{2',3'}-L_{1',2'3'}-L_{1,1'2'3'}",
    "P": "L_{3',1'12}+L_{1',12}+L_{1,2}-L_{3',2}+L_{2,3'}-L_{1',3'}-L_{1,1'3'}-L_{2,11'3'}",
    "E": "L_{1',13}+L_{1,3}+L_{3}-L_{2'}-L_{1',2'}-L_{1,1'2'}+L_{2',1'1}-L_{3,11'}",
}


def _build():
    out = {}
    for family, (text, anchor, source) in BASE.items():
        loop = Loop.parse(text)
        for name, sym in zip(TRIPLES[family], (None, CYCLIC, CYCLIC2)):
            image = loop if sym is None else loop.relabel(sym)
            src = source if sym is None else f"{TRIPLES[family][0]} relabelled 1->2->3->1" + (" twice" if sym is CYCLIC2 else "")
            out[name] = Combination(name, family, image, anchor, src)
    return out


#: name -> :class:`Combination` for the fifteen first-generation loops, in the paper's order.
FIRST_GENERATION = _build()
#: zeta as a :class:`Combination`.
ZETA_COMBINATION = Combination("zeta", "zeta", Loop.parse(ZETA[0]), ZETA[1], ZETA[2])

#: The optimal combinations of Prince et al. 2002 as linear combinations {name: {loop name: coefficient}}.
OPTIMAL = {
    "A_opt": {"gamma": 1 / sp.sqrt(2), "alpha": -1 / sp.sqrt(2)},
    "E_opt": {"alpha": 1 / sp.sqrt(6), "beta": -2 / sp.sqrt(6), "gamma": 1 / sp.sqrt(6)},
    "T_opt": {"alpha": 1 / sp.sqrt(3), "beta": 1 / sp.sqrt(3), "gamma": 1 / sp.sqrt(3)},
}


def first_generation(name):
    """The :class:`Combination` named ``name`` (alpha .. gamma, X .. Z, U .. W, E .. G, P .. R, zeta)."""
    if name == "zeta":
        return ZETA_COMBINATION
    try:
        return FIRST_GENERATION[name]
    except KeyError:
        raise InputError(f"unknown first-generation combination {name!r}; names are {', '.join(FIRST_GENERATION)}, zeta") from None


# --------------------------------------------------------------------------------------------------
# Delta t to first order, symbolically

_L = {link: sp.Symbol(f"L_{link}") for link in LINKS}
_LDOT = {link: sp.Symbol(f"Ldot_{link}") for link in LINKS}
T = sp.Symbol("t")


def symbols():
    """The sympy symbols used here: ({link: L_l}, {link: Ldot_l}, t)."""
    return dict(_L), dict(_LDOT), T


_TERM = re.compile(r"([+-]?)L_\{([123]'?)(?:,([123'\s]*))?\}")


def parse_paper_delta_t(text):
    """Read the paper's first-generation Delta t, e.g. ``"L_{2,13}+L_{1,3}+L_{3}"``.

    Returns a list of ``(sign, link, delays)``: ``L_{l,abc}`` is ``L_l(t - L_a - L_b - L_c)`` with all
    delays evaluated at t (paper Sec. III A: "L_{2,13} = L_2(t - L_1(t) - L_3(t))").

    >>> parse_paper_delta_t("L_{2,13}-L_{3'}")
    [(1, '2', ('1', '3')), (-1, "3'", ())]
    """
    terms = []
    pos = 0
    compact = text.replace(" ", "")
    while pos < len(compact):
        match = _TERM.match(compact, pos)
        if not match:
            raise ParseError("expected a term like +L_{2,13}", compact, pos)
        sign = -1 if match.group(1) == "-" else 1
        delays = tuple(normalize_link(d) for d in re.findall(r"[123]'?", match.group(3) or ""))
        terms.append((sign, normalize_link(match.group(2)), delays))
        pos = match.end()
    return terms


def paper_delta_t_first_order(text):
    """First-order (in Ldot) sympy expression of a printed first-generation Delta t.

    ``L_l(t - sum L_d) = L_l + Ldot_l (t - sum L_d) + O(Lddot, Ldot^2)``.
    """
    expr = 0
    for sign, link, delays in parse_paper_delta_t(text):
        expr += sign * (_L[link] + _LDOT[link] * (T - sum((_L[d] for d in delays), sp.Integer(0))))
    return sp.expand(expr)


def loop_delta_t_first_order(loop, anchor=0):
    """First-order Delta t of ``loop`` with event ``anchor`` at time t (sympy).

    ``Delta t = sum_l n_l (L_l + Ldot_l t) + sum_ab M[a, b] Ldot_a L_b`` with M of
    :func:`tdialgebra.algebra.closure.first_order_matrix` (DESIGN, "Closure levels").
    """
    if not isinstance(loop, Loop):
        loop = Loop.parse(loop)
    n = loop.count_vector
    m = first_order_matrix(loop, anchor)
    expr = sum(n[i] * (_L[a] + _LDOT[a] * T) for i, a in enumerate(LINKS))
    expr += sum(m[i][j] * _LDOT[a] * _L[b] for i, a in enumerate(LINKS) for j, b in enumerate(LINKS))
    return sp.expand(expr)


def check_against_paper(name):
    """Difference (sympy, 0 when it agrees) between loop ``name``'s first-order Delta t and the paper's."""
    comb = first_generation(name)
    printed = PAPER_DELTA_T[comb.family]
    if name != comb.family:
        raise InputError(f"the paper prints Delta t only for {', '.join(PAPER_DELTA_T)}")
    return sp.expand(loop_delta_t_first_order(comb.loop, comb.anchor) - paper_delta_t_first_order(printed))


def all_first_generation():
    """The fifteen first-generation combinations and zeta, in catalog order."""
    return list(FIRST_GENERATION.values()) + [ZETA_COMBINATION]


def surviving_first_generation(available=None):
    """The first-generation combinations (fifteen loops and zeta) that use only the ``available`` links.

    Dhurandhar, Nayak & Vinet 2010 (CQG 27, 135013): with one arm lost only the Michelson X from the
    opposite vertex survives (arm 1 lost: X).

    >>> [c.name for c in surviving_first_generation(("2", "3", "2'", "3'"))]
    ['X']
    """
    from tdialgebra.algebra.available import uses_only

    return [c for c in all_first_generation() if uses_only(c.loop, available)]


def levels(name, available=None):
    """Closure levels (integer fast path) of combination ``name`` (over the ``available`` links)."""
    return closure_levels(first_generation(name).loop, available)


def y_expression(name):
    """The y combination (:class:`tdialgebra.algebra.operators.Combination`) of a loop named ``name`` at its anchor."""
    from tdialgebra.algebra.operators import Combination as YCombination

    comb = first_generation(name)
    return YCombination.from_loop(comb.loop, comb.anchor)


def optimal_combination(name):
    """A_opt, E_opt or T_opt of Prince et al. 2002 as a y combination (sum of alpha, beta, gamma)."""
    if name not in OPTIMAL:
        raise InputError(f"unknown optimal combination {name!r}; names are {', '.join(OPTIMAL)}")
    out = None
    for part, coeff in OPTIMAL[name].items():
        term = y_expression(part) * coeff
        out = term if out is None else out + term
    return out
