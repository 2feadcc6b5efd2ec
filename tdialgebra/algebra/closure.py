"""The five closure levels of a TDI combination, by exact integer arithmetic and by symbolic expansion.

DESIGN.md, "Closure levels"; Zhou et al. 2021, Sec. III (Eqs. 13-14: L-closed) and Sec. IV B
(Ldot-closed); Vallisneri, PRD 72, 042003 (2005) for the L- and Ldot-closed loops. Each link's light time
is written ``L_l(t) = L_l + Ldot_l t + Lddot_l t^2 / 2`` with t measured from the anchor event; the time
difference ``Delta t = sum_k s_k L_{l_k}(t_k)`` (t_k the reception time of step k) is expanded order by
order in the number of time derivatives ("weight": L has weight 0, Ldot 1, Lddot 2):

* weight 0: ``Delta t_0 = sum_l n_l L_l`` with ``n`` the signed count of traversals of each link;
* weight 1: ``Delta t_1 = sum_{a,b} M[a, b] Ldot_a L_b`` with ``M[a, b] = sum_k s_k [l_k = a] tau_k[b]``,
  ``tau_k`` the integer vector of the zero-order offset (anchor to the reception event of step k);
* weight 2: ``L^2 Lddot`` and ``Ldot^2 L`` terms, the leading residual of second-generation loops.

Levels (in order, each implying the previous): ``spatial`` (the path returns to its start), ``L3``
(``Delta t_0 = 0`` with ``L_l = L_l'``), ``L6`` (``n = 0``), ``Ldot3`` (``L6`` and ``Delta t_1 = 0`` with
``L_l = L_l'``, ``Ldot_l = Ldot_l'``), ``Ldot6`` (``L6`` and ``M = 0``). Moving the anchor adds
``outer(n, c)`` to ``M``, which vanishes whenever ``n = 0``: the levels do not depend on the anchor.

>>> from tdialgebra.algebra.loops import Loop
>>> closure_levels(Loop.parse("->213 <-2'1'3'"))
{'spatial': True, 'L3': True, 'L6': False, 'Ldot3': False, 'Ldot6': False}
"""

from orbits.base.errors import InputError
from orbits.links import LINK_INDEX, LINKS

#: The five closure levels of DESIGN.md, weakest first.
LEVELS = ("spatial", "L3", "L6", "Ldot3", "Ldot6")
#: Arm (0, 1, 2) of each link index in :data:`LINKS` order (l and l' share an arm).
_ARM_OF_INDEX = tuple(i % 3 for i in range(6))


def _as_loop(loop):
    from tdialgebra.algebra.loops import Loop

    if isinstance(loop, Loop):
        return loop
    if isinstance(loop, str):
        return Loop.parse(loop)
    raise InputError(f"expected a Loop or its arrow notation, got {type(loop).__name__}")


def count_vector(loop):
    """Signed traversal count ``n_l`` of each link in :data:`LINKS` order: ``Delta t_0 = n . L``."""
    return _as_loop(loop).count_vector


def first_order_matrix(loop, anchor=0):
    """Integer 6x6 matrix ``M`` with ``Delta t_1 = sum M[a][b] Ldot_a L_b`` (a, b in :data:`LINKS` order).

    ``anchor`` is the event (0..n) at time t. ``M[a][b] = sum_k s_k [l_k = a] tau_k[b]`` where
    ``tau_k`` counts, with signs, the links between the anchor and the reception event of step k
    (forward step: its end event; backward step: its start event).

    >>> first_order_matrix("->213 <-2'1'3'", anchor=3)[0]  # L_{1,3} = L_1 - Ldot_1 L_3 (Eq. 14)
    (0, 0, -1, 0, 0, 0)
    """
    steps = _as_loop(loop).steps
    n = len(steps)
    if isinstance(anchor, bool) or not isinstance(anchor, int) or not 0 <= anchor <= n:
        raise InputError(f"anchor event {anchor!r} out of range; this loop has events 0..{n}")
    counts, m0 = _start_anchored(steps)
    # moving the anchor from event 0 to event j subtracts outer(n, c_j), c_j the count from event 0 to j
    base = [0] * 6
    for link, s in steps[:anchor]:
        base[LINK_INDEX[link]] += s
    return tuple(tuple(m0[6 * a + b] - counts[a] * base[b] for b in range(6)) for a in range(6))


def _start_anchored(steps):
    """(n, M) of ``steps`` with the anchor at event 0: n the signed link counts (list of 6), M flat (36).

    ``M[6 a + b] = sum_k s_k [l_k = a] tau_k[b]``, tau_k the signed count from event 0 to the reception
    event of step k (forward step: after it; backward step: before it). Plain Python ints: the fast path.
    """
    index = LINK_INDEX
    at = [0, 0, 0, 0, 0, 0]  # signed count from event 0 to the current event
    m = [0] * 36
    for link, s in steps:
        a = index[link]
        off = 6 * a
        if s > 0:
            at[a] += 1
            for b in range(6):
                m[off + b] += at[b]
        else:
            for b in range(6):
                m[off + b] -= at[b]
            at[a] -= 1
    return at, m


def closure_levels(loop, available=None):
    """Which of the five closure levels a single loop passes: ``{level: bool}`` (exact integer path).

    ``available``: the links left after a loss (default all six; :mod:`tdialgebra.algebra.available`). A
    loop that traverses a missing link cannot be formed and closes at no level; otherwise its levels are
    those on the full constellation (issue 26; DESIGN.md, "Operations").

    Zero order: the signed count vector n must vanish (L6) or its arm-folded version (L3). First order:
    the integer matrix M of :func:`first_order_matrix` must vanish (Ldot6) or its arm-folded version
    (Ldot3), in both cases together with L6 (DESIGN.md levels 4 and 5).

    >>> closure_levels("->3'322'[22'3'3 <-2'233']33'2'2")["Ldot6"]
    True
    """
    loop = _as_loop(loop)
    if available is not None:
        from tdialgebra.algebra.available import uses_only

        if not uses_only(loop, available):
            return {level: False for level in LEVELS}
    n6, m = _start_anchored(loop.steps)  # M[a][b] at 6 a + b, anchor at event 0
    l3 = n6[0] + n6[3] == 0 and n6[1] + n6[4] == 0 and n6[2] + n6[5] == 0
    l6 = l3 and not any(n6)
    ldot3 = ldot6 = False
    if l6:
        ldot6 = not any(m)
        if ldot6:
            ldot3 = True
        else:
            ldot3 = True
            for a in range(3):
                for b in range(3):
                    if (m[6 * a + b] + m[6 * a + b + 3] + m[6 * (a + 3) + b] + m[6 * (a + 3) + b + 3]) != 0:
                        ldot3 = False
                        break
                if not ldot3:
                    break
    return {"spatial": True, "L3": l3, "L6": l6, "Ldot3": ldot3, "Ldot6": ldot6}


def highest_level(levels):
    """Name of the highest level passed in a ``closure_levels`` result, or None if none is."""
    best = None
    for name in LEVELS:
        if not levels.get(name):
            break
        best = name
    return best


# ---------------------------------------------------------------------------------------------------------
# Symbolic path: event times as polynomials in L, Ldot, Lddot/2 split by order (sympy sparse polynomials)
# ---------------------------------------------------------------------------------------------------------
#
# A truncated series is a list [p_0, ..., p_W] of polynomials over ZZ in the generators L_l, Ldot_l and
# H_l = Lddot_l / 2 (integer coefficients keep the arithmetic fast); p_w holds the terms with w time
# derivatives (weight: Ldot counts 1, Lddot 2). Products only form the pairs whose weights fit.

_RING = None


def _ring():
    """The ring Z[L_l, Ldot_l, H_l] (H_l = Lddot_l / 2), its generators by block, and H -> Lddot/2."""
    global _RING
    if _RING is None:
        import sympy
        from sympy import ZZ
        from sympy.polys.rings import ring

        from tdialgebra.algebra.operators import L_SYM, LDDOT_SYM, LDOT_SYM

        halves = [sympy.Symbol(f"Hhalf{l}") for l in LINKS]
        symbols = [L_SYM[l] for l in LINKS] + [LDOT_SYM[l] for l in LINKS] + halves
        r, *gens = ring(symbols, ZZ)
        to_lddot = {h: LDDOT_SYM[l] / 2 for h, l in zip(halves, LINKS)}
        _RING = (r, gens[:6], gens[6:12], gens[12:18], to_lddot)
    return _RING


def _poly_expr(p):
    """Sympy expression of a ring polynomial, with H_l written as Lddot_l / 2."""
    return p.as_expr().xreplace(_ring()[4]) if p else 0


class _Series:
    """Light times and event times as order-split polynomials truncated at ``max_order``."""

    def __init__(self, max_order):
        self.max_order = int(max_order)
        self.ring, self.L, self.Ld, self.H, _ = _ring()
        zero = self.ring.zero
        self.zero = [zero] * (self.max_order + 1)
        self._cache = {(): self.zero}

    def mul(self, a, b):
        """Truncated product of two series."""
        w = self.max_order
        out = [self.ring.zero] * (w + 1)
        for i, p in enumerate(a):
            if not p:
                continue
            for j in range(w + 1 - i):
                q = b[j]
                if q:
                    out[i + j] += p * q
        return out

    def light_time(self, link, t):
        """``L_l(t) = L_l + Ldot_l t + Lddot_l t^2 / 2`` truncated."""
        i = LINK_INDEX[link]
        w = self.max_order
        out = [self.ring.zero] * (w + 1)
        out[0] = self.L[i]
        for k in range(w):
            if t[k]:
                out[k + 1] += self.Ld[i] * t[k]
        if w >= 2:
            sq = self.mul(t[: w - 1] + [self.ring.zero] * 2, t[: w - 1] + [self.ring.zero] * 2)
            for k in range(w - 1):
                if sq[k]:
                    out[k + 2] += self.H[i] * sq[k]
        return out

    def delay(self, link, t):
        """Time after the delay D_l: ``t - L_l(t)``."""
        lt = self.light_time(link, t)
        return [a - b for a, b in zip(t, lt)]

    def advance(self, link, t):
        """Time after the advancement A_l: the t' with ``t' - L_l(t') = t`` (fixed point, one order per pass)."""
        tp = list(t)
        tp[0] = t[0] + self.L[LINK_INDEX[link]]
        for _ in range(self.max_order):
            tp = [a + b for a, b in zip(t, self.light_time(link, tp))]
        return tp

    def word_time(self, word):
        """Time of the event reached from the anchor (t = 0) by an operator word (memoised on prefixes;
        iterative, so a word of any length needs no recursion)."""
        cache = self._cache
        k = len(word)
        while word[:k] not in cache:  # the longest cached prefix (the empty word is always cached)
            k -= 1
        t = cache[word[:k]]
        for j in range(k, len(word)):
            link, e = word[j]
            t = self.delay(link, t) if e > 0 else self.advance(link, t)
            cache[word[: j + 1]] = t
        return t


def _fold_poly(p):
    """Identify primed with unprimed links: ``L_l' -> L_l``, ``Ldot_l' -> Ldot_l``, ``Lddot_l' -> Lddot_l``."""
    if not p:
        return p
    r = p.ring
    out = {}
    for m, c in p.items():
        e = list(m)
        for block in (0, 6, 12):
            for a in range(3):
                e[block + a] += e[block + a + 3]
                e[block + a + 3] = 0
        key = tuple(e)
        out[key] = out.get(key, 0) + c
    return r.from_dict({k: v for k, v in out.items() if v})


def _fold(series):
    return [_fold_poly(p) for p in series]


def _anchor_for(loop, anchor):
    from tdialgebra.algebra.operators import _check_anchor, default_anchor

    return default_anchor(loop) if anchor is None else _check_anchor(loop, anchor)


def _delta_t_parts(loop, anchor, max_order):
    """Delta t of a loop, order by order: ``sum_k s_k L_{l_k}(t_k)`` with exact event times."""
    from tdialgebra.algebra.operators import event_words

    series = _Series(max_order)
    words = event_words(loop, anchor)
    total = list(series.zero)
    for k, (link, s) in enumerate(loop.steps, start=1):
        lt = series.light_time(link, series.word_time(words[k] if s > 0 else words[k - 1]))
        total = [a + b for a, b in zip(total, lt)] if s > 0 else [a - b for a, b in zip(total, lt)]
    return total, series, words


def _check_order(max_order, allowed=None):
    if isinstance(max_order, bool) or not isinstance(max_order, int) or max_order < 0 or (
            allowed is not None and max_order not in allowed):
        raise InputError(f"max_order must be an integer {'in ' + str(allowed) if allowed else '>= 0'}, got {max_order!r}")


def delta_t_series(loop, anchor=None, max_order=2, arms=6):
    """Delta t of a loop order by order: ``[order 0, order 1, ...]`` as sympy expressions.

    Order 0 is linear in L, order 1 holds ``Ldot L``, order 2 ``Lddot L^2`` and ``Ldot^2 L``. The light
    times and their derivatives are taken at the anchor event's time (default :func:`default_anchor`);
    ``arms=3`` identifies each link with its partner on the arm.

    >>> delta_t_series("->213 <-2'1'3'", anchor=3, max_order=0, arms=3)
    [0]
    """
    loop = _as_loop(loop)
    if arms not in (3, 6):
        raise InputError(f"arms must be 3 or 6, got {arms!r}")
    _check_order(max_order)
    parts, _, _ = _delta_t_parts(loop, _anchor_for(loop, anchor), max_order)
    if arms == 3:
        parts = _fold(parts)
    return [_poly_expr(p) for p in parts]


def _as_combination(obj, anchor):
    from tdialgebra.algebra.loops import Loop
    from tdialgebra.algebra.operators import Combination

    if isinstance(obj, Combination):
        return obj
    if isinstance(obj, str) and "y" not in obj:
        obj = Loop.parse(obj)
    if isinstance(obj, Loop):
        return Combination.from_loop(obj, anchor)
    if isinstance(obj, str):
        return Combination.parse(obj)
    raise InputError(f"expected a Loop, a Combination or their text, got {type(obj).__name__}")


def residual_orders(obj, anchor=None, max_order=1, arms=6):
    """Laser-noise residual of a combination, grouped and expanded order by order.

    Each residual term ``c x word x C_i`` is ``c C_i(t + T)`` with T the word's event time, split into
    orders ``T = T_0 + T_1 + T_2``; ``C_i(t + T) = C_i(t + T_0) + Cdot_i(t + T_0) (T_1 + T_2) +
    Cddot_i(t + T_0) T_1^2 / 2 + ...``. Terms are grouped by laser and zero-order time ``T_0``. Returns a list
    over orders 0..max_order of dicts ``{(laser, T_0): value}`` (T_0 a sympy expression): order 0 the
    summed coefficient, order 1 ``sum c T_1`` (coefficient of Cdot), order 2 the pair
    ``(sum c T_2, sum c T_1^2 / 2)`` (coefficients of Cdot and Cddot), all sympy expressions.
    ``arms=3`` identifies primed and unprimed light times first.
    """
    raw = _residual_groups(obj, anchor, max_order, arms)
    out = [dict() for _ in range(max_order + 1)]
    for key, values in raw.items():
        k = (key[0], _poly_expr(key[1]))
        out[0][k] = values[0]
        if max_order >= 1:
            out[1][k] = _as_expr(values[1])
        if max_order >= 2:
            out[2][k] = (_as_expr(values[2][0]), _as_expr(values[2][1]) / 2)
    return out


def _residual_groups(obj, anchor, max_order, arms):
    if arms not in (3, 6):
        raise InputError(f"arms must be 3 or 6, got {arms!r}")
    _check_order(max_order, (0, 1, 2))
    comb = _as_combination(obj, anchor)
    series = _Series(max_order)
    groups = {}
    for (word, laser), c in comb.laser_residual().terms.items():
        t = series.word_time(word)
        if arms == 3:
            t = _fold(t)
        groups.setdefault((laser, t[0]), []).append((c, t))
    out = {}
    for key, items in groups.items():
        values = [sum(c for c, _ in items)]
        if max_order >= 1:
            values.append(_combine([(c, t[1]) for c, t in items]))
        if max_order >= 2:
            values.append((_combine([(c, t[2]) for c, t in items]),
                           _combine([(c, t[1] * t[1]) for c, t in items])))
        out[key] = values
    return out


def _combine(pairs):
    """``sum c p`` for sympy numbers c and ring polynomials p: a ring element when every c is an integer,
    else a dict monomial -> sympy coefficient (rational or irrational weights such as 1/sqrt(2))."""
    if all(c.is_Integer for c, _ in pairs):
        total = pairs[0][1].ring.zero
        for c, p in pairs:
            if p:
                total += p * int(c)
        return total
    import sympy

    acc = {}
    for c, p in pairs:
        for m, v in p.items():
            acc[m] = acc.get(m, 0) + c * int(v)
    return {m: v for m, v in acc.items() if sympy.simplify(v) != 0}


def _as_expr(value):
    """Sympy expression of a ring element or a monomial dict from :func:`_combine`."""
    import sympy

    if isinstance(value, dict):
        symbols = _ring()[0].symbols
        expr = sympy.Add(*[c * sympy.Mul(*[s**e for s, e in zip(symbols, m)]) for m, c in value.items()])
        return expr.xreplace(_ring()[4])
    return _poly_expr(value)


def _nonzero(value):
    if isinstance(value, tuple):
        return any(_nonzero(v) for v in value)
    return bool(value)


def closure_levels_symbolic(obj, anchor=None):
    """The five closure levels decided on the laser-noise residual by symbolic expansion.

    ``obj`` is a Loop, a :class:`~tdialgebra.algebra.operators.Combination` (any y expression: sums of loops,
    zeta, A/E/T), or their text. ``spatial``: the coefficients of each laser sum to zero; ``L3``/``L6``:
    the zero-order groups cancel with three arms / six links; ``Ldot3``/``Ldot6``: L6 and the first-order
    groups cancel with three arms / six links (DESIGN.md).

    >>> closure_levels_symbolic("->3'322' <-33'2'2")
    {'spatial': True, 'L3': True, 'L6': True, 'Ldot3': False, 'Ldot6': False}
    """
    comb = _as_combination(obj, anchor)
    per_laser = {}
    for (word, laser), c in comb.laser_residual().terms.items():
        per_laser[laser] = per_laser.get(laser, 0) + c
    spatial = all(v == 0 for v in per_laser.values())
    six = _residual_groups(comb, None, 1, 6)
    three = _residual_groups(comb, None, 1, 3)
    l3 = spatial and not any(_nonzero(v[0]) for v in three.values())
    l6 = l3 and not any(_nonzero(v[0]) for v in six.values())
    ldot6 = l6 and not any(_nonzero(v[1]) for v in six.values())
    ldot3 = l6 and not any(_nonzero(v[1]) for v in three.values())
    return {"spatial": spatial, "L3": l3, "L6": l6, "Ldot3": ldot3, "Ldot6": ldot6}


def leading_residual(obj, anchor=None, arms=6, max_order=3):
    """The first non-vanishing order of a loop's Delta t: ``(order, sympy expression)``.

    For a second-generation loop with three arms that is order 2, the paper's ``L^2 Lddot`` and
    ``Ldot^2 L`` terms (Sec. IV B); with six links an alpha12 loop keeps order-1 terms
    ``(L_l - L_l') Ldot`` and ``(Ldot_l - Ldot_l') L``. Returns ``(None, 0)`` if every order up to
    ``max_order`` vanishes. The expression is collected on the derivative symbols.

    >>> leading_residual("->213 <-2'1'3'")
    (0, L1 - L1' + L2 - L2' + L3 - L3')
    """
    loop = _as_loop(obj)
    anchor = _anchor_for(loop, anchor)
    if arms not in (3, 6):
        raise InputError(f"arms must be 3 or 6, got {arms!r}")
    _check_order(max_order)
    for cap in sorted({min(2, max_order), max_order}):
        parts, _, _ = _delta_t_parts(loop, anchor, cap)
        if arms == 3:
            parts = _fold(parts)
        for order, part in enumerate(parts):
            if part:
                return order, _collect(_poly_expr(part))
    return None, 0


def _collect(expr):
    import sympy

    from tdialgebra.algebra.operators import LDDOT_SYM, LDOT_SYM

    derivs = [LDDOT_SYM[l] for l in LINKS] + [LDOT_SYM[l] for l in LINKS]
    return sympy.collect(sympy.expand(expr), derivs)


_LAMBDA_CACHE = {}


def parse_residual(text):
    """A catalog's residual expression (text with primed symbols such as ``Ldot1'``) as a sympy expression.

    The text is read by :func:`tdialgebra.algebra.numbers.parse_polynomial` (a polynomial in the L, Ldot and
    Lddot symbols with rational coefficients; never evaluated as Python, so a tampered catalog cannot run code),
    with the closure module's symbols (:data:`tdialgebra.algebra.operators.L_SYM`, ``LDOT_SYM``, ``LDDOT_SYM``).

    >>> parse_residual("Ldot1'*L2 - L2*Ldot1'")
    0
    """
    from tdialgebra.algebra.numbers import parse_polynomial
    from tdialgebra.algebra.operators import L_SYM, LDDOT_SYM, LDOT_SYM

    symbols = {sym.name: sym for table in (L_SYM, LDOT_SYM, LDDOT_SYM) for sym in table.values()}
    return parse_polynomial(text, symbols, "residual expression")


class _NotPolynomial(Exception):
    """An expression node :func:`_evaluate_tree` does not evaluate (then sympy's lambdify does)."""


def _evaluate_tree(expr, env):
    """The value of a polynomial expression (Add, Mul, integer Pow, numbers, symbols) with numpy, node by node in
    the expression's own structure (a collected residual stays collected, so no cancellation is added), with
    no code printed and compiled: the 89 residuals of ``tqtdi reproduce`` take milliseconds, not the 15 s of
    ``sympy.lambdify``'s printing."""
    if expr.is_Symbol:
        return env[expr]
    if expr.is_Rational:
        return expr.p / expr.q  # Python's int division: correctly rounded, as lambdify's printed p/q
    if expr.is_Float:
        return float(expr)
    if expr.is_Add:
        terms = [_evaluate_tree(a, env) for a in expr.args]
        total = terms[0]
        for term in terms[1:]:
            total = total + term
        return total
    if expr.is_Mul:
        factors = [_evaluate_tree(a, env) for a in expr.args]
        product = factors[0]
        for factor in factors[1:]:
            product = product * factor
        return product
    if expr.is_Pow and expr.exp.is_Integer:
        return _evaluate_tree(expr.base, env) ** int(expr.exp)
    raise _NotPolynomial(type(expr).__name__)


def evaluate(expr, L, Ldot=None, Lddot=None):
    """Numeric value of a residual expression for given light times and derivatives.

    ``L``, ``Ldot``, ``Lddot``: dicts link -> value [s, s/s, 1/s] (scalars or arrays, broadcast together),
    or sequences of six in :data:`LINKS` order; missing derivatives are zero.

    >>> evaluate(leading_residual("->213 <-2'1'3'")[1], {"1": 1.0, "2": 1.0, "3": 1.0, "1'": 0.5, "2'": 0.5, "3'": 0.5})
    1.5
    """
    import numpy as np
    import sympy

    from tdialgebra.algebra.operators import L_SYM, LDDOT_SYM, LDOT_SYM

    def values(x, name):
        if x is None:
            return [0.0] * 6
        if isinstance(x, dict):
            unknown = set(x) - set(LINKS)
            if unknown:
                raise InputError(f"{name} has unknown links {sorted(unknown)}; links are " + ", ".join(LINKS))
            return [x.get(l, 0.0) for l in LINKS]
        x = list(x)
        if len(x) != 6:
            raise InputError(f"{name} needs six values in the order " + ", ".join(LINKS) + f", got {len(x)}")
        return x

    args = values(L, "L") + values(Ldot, "Ldot") + values(Lddot, "Lddot")
    if isinstance(expr, str):
        expr = parse_residual(expr)
    expr = sympy.sympify(expr, strict=True)
    symbols = [L_SYM[l] for l in LINKS] + [LDOT_SYM[l] for l in LINKS] + [LDDOT_SYM[l] for l in LINKS]
    extra = expr.free_symbols - set(symbols)
    if extra:
        raise InputError(f"expression has symbols {sorted(map(str, extra))} beyond L, Ldot, Lddot")
    env = {sym: np.asarray(a, dtype=float) for sym, a in zip(symbols, args)}
    try:
        out = _evaluate_tree(expr, env)
    except _NotPolynomial:
        key = sympy.srepr(expr)
        fn = _LAMBDA_CACHE.get(key)
        if fn is None:
            fn = _LAMBDA_CACHE[key] = sympy.lambdify(symbols, expr, modules="numpy")
        out = fn(*env.values())
    out = np.asarray(out, dtype=float)
    shape = np.broadcast(*[np.asarray(a) for a in args]).shape
    out = np.broadcast_to(out, shape)
    return float(out) if out.ndim == 0 else np.array(out)


def taylor_residual(obj, anchor=None, max_order=1, derivatives=1):
    """Laser-noise residual Taylor-expanded about the anchor time t (Zhou et al. 2021, Eq. 14).

    ``sum_i sum_{m <= derivatives} C_i^(m)(t) / m! x sum c T^m`` with the event times T truncated at
    ``max_order`` time derivatives of the light times (weight); a sympy expression in ``C_i(t)`` and
    its t-derivatives.

    >>> import sympy
    >>> from tdialgebra.algebra.operators import C_FUNC, T
    >>> r = taylor_residual("->213 <-2'1'3'", anchor=3, max_order=0)
    >>> sympy.expand(r / sympy.Derivative(C_FUNC[1](T), T))
    -L1 + L1' - L2 + L2' - L3 + L3'
    """
    import sympy

    from tdialgebra.algebra.operators import C_FUNC, T

    _check_order(max_order)
    comb = _as_combination(obj, anchor)
    series = _Series(max_order)
    totals = {}
    for (word, laser), c in comb.laser_residual().terms.items():
        t = series.word_time(word)
        power = [series.ring.one] + [series.ring.zero] * max_order
        for m in range(derivatives + 1):
            key = (laser, m)
            totals[key] = totals.get(key, 0) + c * _poly_expr(sum(power, series.ring.zero)) / sympy.factorial(m)
            power = series.mul(power, t)
    out = 0
    for (laser, m), coeff in totals.items():
        coeff = sympy.expand(coeff)
        if coeff != 0:
            f = C_FUNC[laser](T)
            out += coeff * (sympy.Derivative(f, (T, m)) if m else f)
    return out
