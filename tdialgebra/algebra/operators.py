"""The delay-operator algebra: TDI combinations as sums of coefficient x operator word x y_ij (sympy).

Delay ``(D_l f)(t) = f(t - L_l(t))`` and advancement ``(A_l f)(t) = f(t')`` with ``t' - L_l(t') = t``
(the paper's overline index, Zhou et al. 2021, Eq. 21; Vallisneri, PRD 72, 042003, 2005). Operators do not
commute; a product acts left first on time: ``D_3 D_1 y23 = y23(t - L_3(t) - L_1(t - L_3(t)))``, the
paper's ``y_{23;13}`` (its subscript lists the same indices right to left). ``D_l A_l = A_l D_l = 1``
exactly, so words are reduced as in a free group.

A *word* is a tuple of ``(link, +1)`` (delay) and ``(link, -1)`` (advancement) in operator order.
One-way measurements ``y_ij(t) = C_k(t - L_l(t)) - C_j(t)`` (link l from S_k to S_j, docs/design.md) turn a
combination into its laser-noise residual, a sum of coefficient x word x C_i.

Notation read and written (``Combination.parse`` / ``Combination.format``):

* paper: ``y_{23;13}``, ``y_{32;\\overline{3'}2}``, ``y_{31;\\overline{33'}2}``, first-generation ``y_{23,13}``;
* ASCII: ``y23;13``, ``y32;~3'2``, ``y31;~3~3'2`` (``~`` marks an advanced index).

>>> from tdialgebra.algebra.loops import Loop
>>> alpha = Combination.from_loop(Loop.parse("->213 <-2'1'3'"), anchor=3)
>>> alpha.format("paper")
"y_{23;13} + y_{12;3} + y_{31} - y_{21} - y_{13;2'} - y_{32;1'2'}"
>>> alpha.laser_residual().format()
"C1;213 - C1;3'1'2'"
"""

import sympy

from orbits.base.errors import InputError, ParseError
from orbits.links import (
    LINK_ENDS,
    LINK_INDEX,
    LINKS,
    MEASUREMENTS,
    link_of,
    normalize_link,
)
from orbits.links import measurement as _measurement
from tdialgebra.algebra.numbers import MAX_DIGITS, read_coefficient, read_number, sympy_value

#: Non-commuting delay operators D_l and advancements A_l (the paper's overline), one per link.
DELAY = {l: sympy.Symbol(f"D{l}", commutative=False) for l in LINKS}
ADVANCE = {l: sympy.Symbol(f"A{l}", commutative=False) for l in LINKS}
#: Non-commuting measurement symbols y_ij and laser-noise symbols C_i (operators act on them from the left).
Y = {name: sympy.Symbol(name, commutative=False) for name in MEASUREMENTS}
C = {i: sympy.Symbol(f"C{i}", commutative=False) for i in (1, 2, 3)}
#: Commuting symbols for light times and their derivatives at the anchor time, and time itself.
L_SYM = {l: sympy.Symbol(f"L{l}") for l in LINKS}
LDOT_SYM = {l: sympy.Symbol(f"Ldot{l}") for l in LINKS}
LDDOT_SYM = {l: sympy.Symbol(f"Lddot{l}") for l in LINKS}
T = sympy.Symbol("t")
#: Laser-noise functions C_i(t) for expressions in time.
C_FUNC = {i: sympy.Function(f"C{i}") for i in (1, 2, 3)}

_OP_BY_SYMBOL = {}
for _l in LINKS:
    _OP_BY_SYMBOL[DELAY[_l]] = (_l, 1)
    _OP_BY_SYMBOL[ADVANCE[_l]] = (_l, -1)
_Y_BY_SYMBOL = {s: n for n, s in Y.items()}
_C_BY_SYMBOL = {s: i for i, s in C.items()}


def reduce_word(word):
    """Free reduction of an operator word: cancel adjacent ``D_l A_l`` and ``A_l D_l``.

    >>> reduce_word((("1", 1), ("2", -1), ("2", 1), ("1", -1), ("3", 1)))
    (('3', 1),)
    """
    out = []
    for link, e in word:
        if out and out[-1][0] == link and out[-1][1] == -e:
            out.pop()
        else:
            out.append((link, e))
    return tuple(out)


def _check_word(word):
    out = []
    for item in word:
        try:
            link, e = item
        except (TypeError, ValueError):
            raise InputError(f"word entry {item!r} is not a pair (link, +1 delay | -1 advancement)") from None
        if isinstance(e, bool) or e not in (1, -1):
            raise InputError(f"word entry {item!r}: +1 is a delay, -1 an advancement")
        out.append((normalize_link(link), int(e)))
    return tuple(out)


def word_offset(word):
    """Zero-order time offset of a word as a signed count per link (:data:`LINKS` order): D_l gives -1."""
    off = [0] * 6
    for link, e in word:
        off[LINK_INDEX[link]] -= e
    return tuple(off)


def word_to_sympy(word):
    """The word as a product of the non-commuting symbols :data:`DELAY` / :data:`ADVANCE`."""
    return sympy.Mul(*[DELAY[l] if e > 0 else ADVANCE[l] for l, e in word]) if word else sympy.Integer(1)


def format_subscript(word, style="paper"):
    """Paper subscript of a word (indices right to left, advanced runs under one ``\\overline``)."""
    tokens = list(reversed(word))
    out = []
    if style == "paper":
        i = 0
        while i < len(tokens):
            if tokens[i][1] < 0:
                j = i
                while j < len(tokens) and tokens[j][1] < 0:
                    j += 1
                out.append("\\overline{" + "".join(l for l, _ in tokens[i:j]) + "}")
                i = j
            else:
                out.append(tokens[i][0])
                i += 1
    else:
        out = [("~" if e < 0 else "") + l for l, e in tokens]
    return "".join(out)


def _format_coeff(coeff, style):
    """Sign and magnitude text for a term; returns (sign, text before the y)."""
    coeff = sympy_value(coeff)
    sign = "+"
    if coeff.could_extract_minus_sign():
        sign, coeff = "-", -coeff
    if coeff == 1:
        return sign, ""
    if style == "latex" or style == "paper":
        text = sympy.latex(coeff)
        return sign, (f"\\left({text}\\right)" if coeff.is_Add else text) + " "
    text = str(coeff)
    return sign, (f"({text})" if not (coeff.is_Integer or coeff.is_Symbol) else text) + "*"


class _TermSum:
    """A sum of ``coefficient x word x symbol`` kept as a canonical dict ``{(word, symbol): coefficient}``
    with zero coefficients dropped; shared by :class:`Combination` (symbols y_ij) and :class:`LaserResidual`
    (lasers C_i)."""

    def _add(self, word, symbol, coeff):
        key = (word, symbol)
        self._terms[key] = sympy_value(self._terms.get(key, 0)) + sympy_value(coeff)

    def _prune(self):
        self._terms = {k: v for k, v in self._terms.items() if v != 0}
        return self

    @property
    def terms(self):
        """``{(word, symbol): coefficient}`` (a copy)."""
        return dict(self._terms)

    def __len__(self):
        return len(self._terms)

    def __iter__(self):
        """Iterate ``(coefficient, word, symbol)``."""
        return iter([(c, w, s) for (w, s), c in self._terms.items()])


def _join_terms(parts):
    """Join ``(sign, body)`` pairs into ``a + b - c`` text (a leading minus kept, no leading plus)."""
    text = ("-" if parts[0][0] == "-" else "") + parts[0][1]
    for sign, body in parts[1:]:
        text += f" {sign} {body}"
    return text


class _WordSum(_TermSum):
    """The linear-combination algebra shared by :class:`Combination` and :class:`.intervar.MeasurementSum`:
    equality, hashing, sums, negation, scaling and delaying by an operator word.

    Each direct subclass is its own ``_family``: results are built as that class, and only that class (plus
    ``_also_not_scalar``) is refused as a scalar factor. ``_scaled`` gives the coefficient times a scalar.
    """

    _also_not_scalar = ()

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if _WordSum in cls.__bases__:
            cls._family = cls

    @staticmethod
    def _scaled(coeff, scalar):
        return coeff * scalar

    def __eq__(self, other):
        if not isinstance(other, self._family):
            return NotImplemented
        return (self - other)._terms == {}

    def __hash__(self):
        return hash(frozenset((k, sympy_value(v)) for k, v in self._terms.items()))

    def __add__(self, other):
        if not isinstance(other, self._family):
            return NotImplemented
        out = self._family(self._terms)
        for (w, n), c in other._terms.items():
            out._add(w, n, c)
        return out._prune()

    def __neg__(self):
        return self._family({k: -v for k, v in self._terms.items()})

    def __sub__(self, other):
        if not isinstance(other, self._family):
            return NotImplemented
        return self + (-other)

    def __mul__(self, scalar):
        if isinstance(scalar, (self._family, *self._also_not_scalar)):
            return NotImplemented
        s = sympy_value(scalar)
        return self._family({k: self._scaled(v, s) for k, v in self._terms.items()})

    __rmul__ = __mul__

    def delay(self, *word):
        """Apply an operator word on the left."""
        w = _check_word(word)
        out = self._family()
        for (v, n), c in self._terms.items():
            out._add(reduce_word(w + v), n, c)
        return out._prune()

    def __str__(self):
        return self.format("ascii")


class Combination(_WordSum):
    """A TDI combination: ``sum coeff x word x y_ij``, terms keyed by ``(word, measurement name)``.

    Build it from a loop (:meth:`from_loop`), from text (:meth:`parse`), from a sympy expression
    (:meth:`from_sympy`) or from a dict; add, subtract, scale, delay (:meth:`delay`). Words are kept
    reduced; zero terms are dropped; terms keep the order in which they first appeared.

    >>> Combination.parse("y_{32;\\\\overline{3'}2}").terms
    {((('2', 1), ("3'", -1)), 'y32'): 1}
    """

    def __init__(self, terms=None):
        self._terms = {}
        for key, coeff in dict(terms or {}).items():
            try:
                word, name = key
            except (TypeError, ValueError):
                raise InputError(f"term key {key!r} is not (word, measurement)") from None
            name = _measurement(link_of(name))
            self._add(reduce_word(_check_word(word)), name, coeff)
        self._prune()

    def __truediv__(self, scalar):
        return self * (sympy.Integer(1) / sympy_value(scalar))

    def delay(self, *word):
        """Apply an operator word on the left: ``delay(("1", 1))`` is ``D_1 x self``, i.e. self at t - L_1(t)."""
        return super().delay(*word)

    # -- construction from a loop ------------------------------------------------------------------------
    @classmethod
    def from_loop(cls, loop, anchor=None):
        """The combination of a loop (docs/design.md): a forward step gives +y at its reception event, a backward
        step -y at its reception event, each delayed by the word leading from the anchor to that event.

        ``anchor`` (event 0..n) is the event at time t; default :func:`default_anchor`.
        """
        from tdialgebra.algebra.loops import Loop

        if not isinstance(loop, Loop):
            loop = Loop.parse(loop)
        anchor = default_anchor(loop) if anchor is None else _check_anchor(loop, anchor)
        words = event_words(loop, anchor)
        out = cls()
        for k, (link, s) in enumerate(loop.steps, start=1):
            name = _measurement(link)
            if s > 0:
                out._add(words[k], name, 1)
            else:
                out._add(words[k - 1], name, -1)
        return out._prune()

    # -- text --------------------------------------------------------------------------------------------
    def format(self, style="paper", sep=";"):
        """Text of the combination: ``style`` "paper" (``y_{23;13}``), "latex" (same) or "ascii" (``y23;13``)."""
        if style not in ("paper", "latex", "ascii"):
            raise InputError(f"unknown style {style!r}; styles are paper, latex, ascii")
        if not self._terms:
            return "0"
        parts = []
        for (w, n), c in self._terms.items():
            sign, ctext = _format_coeff(c, style)
            sub = format_subscript(w, "paper" if style != "ascii" else "ascii")
            if style == "ascii":
                body = n + (sep + sub if sub else "")
            else:
                body = "y_{" + n[1:] + (sep + sub if sub else "") + "}"
            parts.append((sign, ctext + body))
        return _join_terms(parts)

    def __repr__(self):
        return f"Combination.parse({self.format('ascii')!r})"

    @classmethod
    def parse(cls, text):
        """Read a sum of (optionally scaled) measurements in paper or ASCII notation.

        Terms: ``[+|-] [coefficient [*]] y<ij>[;|,<indices>]`` with the paper's ``y_{ij;...}`` braces or
        ASCII; indices are links 1..3 with optional prime, advanced ones under ``\\overline{...}``,
        ``\\bar{...}`` or after ``~``. Coefficients: integers, decimals, fractions ``a/b``; in parentheses also
        a sign and square roots (``(-1/2)``, ``(sqrt(6)/6)``); they are read as numbers, never evaluated (no
        other expression is accepted; see :mod:`tdialgebra.algebra.numbers`). LaTeX spacing (``\\,``, ``&``, ``\\\\``) is ignored.

        >>> str(Combination.parse("y_{23,13}+y_{12,3}-2y_{31}"))
        'y23;13 + y12;3 - 2*y31'
        """
        return cls(_YParser(text).parse())

    # -- sympy -------------------------------------------------------------------------------------------
    def to_sympy(self):
        """``sum coeff * D.. A.. * y_ij`` with the non-commuting symbols of this module."""
        return sympy.Add(*[c * word_to_sympy(w) * Y[n] for (w, n), c in self._terms.items()])

    @classmethod
    def from_sympy(cls, expr):
        """Read back an expression built from :data:`DELAY`, :data:`ADVANCE` and :data:`Y` symbols."""
        terms = {}
        for coeff, word, sym in _split_nc(expr, _Y_BY_SYMBOL, "a measurement y_ij"):
            key = (word, _Y_BY_SYMBOL[sym])
            out = terms.get(key, 0) + coeff
            terms[key] = out
        return cls(terms)

    # -- laser noise -------------------------------------------------------------------------------------
    def laser_residual(self):
        """Substitute ``y_ij = D_l C_k - C_j`` (link l from S_k to S_j) and reduce: the laser-noise residual."""
        out = LaserResidual()
        for (w, n), c in self._terms.items():
            link = link_of(n)
            k, j = LINK_ENDS[link]
            out._add(reduce_word(w + ((link, 1),)), k, c)
            out._add(w, j, -c)
        return out._prune()


class LaserResidual(_TermSum):
    """Laser-noise residual ``sum coeff x word x C_i`` of a combination, terms keyed by ``(word, i)``."""

    def __init__(self, terms=None):
        self._terms = {}
        for (word, i), c in dict(terms or {}).items():
            self._add(reduce_word(_check_word(word)), int(i), c)
        self._prune()

    @property
    def is_zero(self):
        """True if the residual vanishes identically as an operator expression (exact, any light times)."""
        return not self._terms

    def to_sympy(self):
        """``sum coeff * word * C_i`` with non-commuting symbols."""
        return sympy.Add(*[c * word_to_sympy(w) * C[i] for (w, i), c in self._terms.items()])

    def format(self):
        """ASCII text, e.g. ``C1;~3'2 - C1`` (same index convention as the y notation)."""
        if not self._terms:
            return "0"
        parts = []
        for (w, i), c in self._terms.items():
            sign, ctext = _format_coeff(c, "ascii")
            sub = format_subscript(w, "ascii")
            parts.append((sign, ctext + f"C{i}" + (";" + sub if sub else "")))
        return _join_terms(parts)

    __str__ = format

    def at_constant_delays(self, arms=6):
        """The residual for constant light times: ``sum coeff C_i(t + offset)`` (sympy, Zhou et al. Eq. 13).

        ``arms=3`` identifies ``L_l' = L_l``. Terms at equal times are collected, so an L-closed residual is 0.

        >>> from tdialgebra.algebra.loops import Loop
        >>> Combination.from_loop(Loop.parse("->213 <-2'1'3'"), 3).laser_residual().at_constant_delays()
        C1(-L1 - L2 - L3 + t) - C1(-L1' - L2' - L3' + t)
        """
        if arms not in (3, 6):
            raise InputError(f"arms must be 3 or 6, got {arms!r}")
        collected = {}
        for (w, i), c in self._terms.items():
            off = word_offset(w)
            if arms == 3:
                off = tuple(off[a] + off[a + 3] for a in range(3)) + (0, 0, 0)
            key = (i, off)
            collected[key] = collected.get(key, 0) + c
        return sympy.Add(
            *[c * C_FUNC[i](T + sum(n * L_SYM[LINKS[a]] for a, n in enumerate(off))) for (i, off), c in collected.items() if c != 0]
        )


def from_sympy_residual(expr):
    """Read a laser residual back from a sympy expression of word x C_i symbols."""
    terms = {}
    for coeff, word, sym in _split_nc(expr, _C_BY_SYMBOL, "a laser noise C_i"):
        key = (word, _C_BY_SYMBOL[sym])
        terms[key] = terms.get(key, 0) + coeff
    return LaserResidual(terms)


def _split_nc(expr, last_symbols, what):
    expr = sympy.expand(sympy_value(expr))
    out = []
    for term in sympy.Add.make_args(expr):
        if term == 0:
            continue
        comm, nc = term.args_cnc()
        coeff = sympy.Mul(*comm)
        factors = []
        for f in nc:
            if f.is_Pow and f.base in _OP_BY_SYMBOL and f.exp.is_Integer:
                link, e = _OP_BY_SYMBOL[f.base]
                n = int(f.exp)
                factors.extend([(link, e if n > 0 else -e)] * abs(n))
            elif f in _OP_BY_SYMBOL:
                factors.append(_OP_BY_SYMBOL[f])
            else:
                factors.append(f)
        if not factors or factors[-1] not in last_symbols:
            raise InputError(f"term {term} must end with {what}")
        word = factors[:-1]
        bad = [f for f in word if not isinstance(f, tuple)]
        if bad:
            raise InputError(f"term {term}: {bad[0]} is not a delay D_l or advancement A_l")
        out.append((coeff, tuple(word), factors[-1]))
    return out


def _check_anchor(loop, anchor):
    n = loop.n_links
    if isinstance(anchor, bool) or not isinstance(anchor, int) or not 0 <= anchor <= n:
        raise InputError(f"anchor event {anchor!r} out of range; this loop has events 0..{n}")
    return anchor


def default_anchor(loop):
    """The default anchor: the first event where a forward step is followed by a backward one.

    That is where the first forward beam meets the backward beam, the paper's anchor for alpha (event 3)
    and alpha12-1 (event 6). Loops with a single sign use event 0; if the only such turn is the closing
    one (last step forward, first backward) it is event 0 as well.
    """
    signs = loop.signs
    for k in range(1, len(signs)):
        if signs[k - 1] > 0 and signs[k] < 0:
            return k
    return 0


def event_words(loop, anchor):
    """Operator word from the anchor event to each event 0..n of a loop (reduced).

    Walking from event k to k-1 undoes step k: a forward step (t_k = t_{k-1} + L(t_k)) gives a delay,
    a backward step (t_k = t_{k-1} - L(t_{k-1})) an advancement; walking forward the roles swap.
    """
    steps = loop.steps
    n = len(steps)
    words = [None] * (n + 1)
    words[anchor] = ()
    for j in range(anchor - 1, -1, -1):
        link, s = steps[j]  # step j+1 (1-based), from event j to j+1
        words[j] = reduce_word(words[j + 1] + ((link, 1 if s > 0 else -1),))
    for j in range(anchor + 1, n + 1):
        link, s = steps[j - 1]
        words[j] = reduce_word(words[j - 1] + ((link, -1 if s > 0 else 1),))
    return words


#: Limits of the y-expression reader: delay indices per term (as many as the longest loop has steps,
#: :data:`tdialgebra.algebra.loops.MAX_LOOP_LINKS`), terms per expression (a loop of n steps has n terms), and
#: delay indices in all (the symbolic closure check costs about a millisecond per index of unrelated words; a
#: loop's words share prefixes and cost far less).
MAX_WORD = 1024
MAX_TERMS = 4096
MAX_TOTAL_INDICES = 32768


class _YParser:
    """Recursive-descent reader of the y notation (paper LaTeX and ASCII)."""

    _SKIP = ("\\left", "\\right", "\\,", "\\;", "\\!", "\\quad", "\\qquad", "\\\\", "&", "\\ ")

    def __init__(self, text):
        if not isinstance(text, str):
            raise ParseError(f"a y expression must be a string, got {type(text).__name__}")
        self.text = text
        self.i = 0

    def error(self, message, pos=None):
        raise ParseError(message, self.text, self.i if pos is None else pos)

    def skip(self, tilde=True):
        t = self.text
        while self.i < len(t):
            if t[self.i].isspace() or (tilde and t[self.i] == "~"):
                self.i += 1
                continue
            for s in self._SKIP:
                if t.startswith(s, self.i):
                    self.i += len(s)
                    break
            else:
                return

    def peek(self):
        return self.text[self.i] if self.i < len(self.text) else ""

    def parse(self):
        terms = {}
        self.skip()
        if self.i >= len(self.text):
            self.error("empty y expression")
        first = True
        total = 0
        while True:
            self.skip()
            if self.i >= len(self.text):
                break
            sign = 1
            ch = self.peek()
            if ch in "+-":
                sign = 1 if ch == "+" else -1
                self.i += 1
                self.skip()
            elif not first:
                self.error(f"expected '+' or '-' between terms, found {ch!r}")
            if len(terms) >= MAX_TERMS:
                self.error(f"more than {MAX_TERMS} terms")
            coeff = self.coefficient()
            word, name = self.measurement()
            total += len(word)
            if total > MAX_TOTAL_INDICES:
                self.error(f"more than {MAX_TOTAL_INDICES} delay indices in all")
            key = (word, name)
            terms[key] = terms.get(key, 0) + sign * coeff
            first = False
        return terms

    def coefficient(self):
        """An optional coefficient: ``2``, ``0.5``, ``3/4`` or a parenthesised ``(-1/2)``, ``(sqrt(6)/6)``, read
        by :func:`tdialgebra.algebra.numbers.read_number` / ``read_coefficient`` (never evaluated as code), then an
        optional ``*``."""
        t = self.text
        start = self.i
        if self.peek() == "(":
            depth, close = 0, -1
            for j in range(self.i, min(len(t), self.i + 4 * MAX_DIGITS + 18)):
                depth += {"(": 1, ")": -1}.get(t[j], 0)
                if depth == 0:
                    close = j
                    break
            if close < 0:
                self.error("unbalanced or overlong parenthesis in coefficient")
            inner = t[self.i + 1 : close]
            if len(inner) > 4 * MAX_DIGITS + 16 or not inner.strip():
                self.error(f"cannot read coefficient {inner[:24]!r}: allowed numbers, fractions a/b and sqrt(n)",
                           start)
            value = read_coefficient(t, self.i + 1, close, whole=t)
            self.i = close + 1
        else:
            ch = self.peek()
            if not (ch.isdigit() or ch == "."):
                return sympy.Integer(1)
            try:
                value, self.i = read_number(t, self.i)
            except ParseError as exc:
                raise ParseError(f"cannot read coefficient: {exc}") from None
        self.skip()
        if self.peek() == "*":
            self.i += 1
            self.skip()
        return value

    def measurement(self):
        t = self.text
        if self.peek() != "y":
            self.error(f"expected a measurement y_ij, found {self.peek()!r}" if self.peek() else "expected a measurement y_ij")
        self.i += 1
        braced = False
        if self.peek() == "_":
            self.i += 1
            if self.peek() == "{":
                braced = True
                self.i += 1
        pos = self.i
        digits = t[self.i : self.i + 2]
        if len(digits) < 2 or not digits.isdigit():
            self.error("expected two satellite indices ij after y", pos)
        name = "y" + digits
        if name not in MEASUREMENTS:
            self.error(f"no measurement {name}; measurements are " + ", ".join(MEASUREMENTS), pos)
        self.i += 2
        word = ()
        if self.peek() in (";", ","):
            self.i += 1
            word = self.indices(braced)
        if braced:
            self.skip(tilde=False)
            if self.peek() != "}":
                self.error("expected '}' closing the subscript")
            self.i += 1
        return word, name

    def link(self):
        ch = self.peek()
        if ch not in "123":
            self.error(f"expected a link index 1, 2 or 3, found {ch!r}" if ch else "expected a link index")
        link = ch
        self.i += 1
        if self.peek() in ("'", "\u2032", "\u2019"):
            link += "'"
            self.i += 1
        return link

    def indices(self, braced):
        t = self.text
        tokens = []  # reading order: (link, +1 delay | -1 advancement)
        while self.i < len(t):
            if braced:
                self.skip(tilde=False)
            ch = self.peek()
            if ch in "123":
                tokens.append((self.link(), 1))
            elif ch == "~":
                self.i += 1
                tokens.append((self.link(), -1))
            elif t.startswith("\\overline", self.i) or t.startswith("\\bar", self.i):
                self.i += len("\\overline") if t.startswith("\\overline", self.i) else len("\\bar")
                self.skip(tilde=False)
                if self.peek() == "{":
                    self.i += 1
                    self.skip(tilde=False)
                    if self.peek() == "}":
                        self.error("empty overline")
                    while self.peek() and self.peek() != "}":
                        tokens.append((self.link(), -1))
                        self.skip(tilde=False)
                    if self.peek() != "}":
                        self.error("expected '}' closing the overline")
                    self.i += 1
                else:
                    tokens.append((self.link(), -1))
            elif ch.isdigit():
                self.error(f"no link {ch!r}; links are 1, 2, 3 with an optional prime")
            else:
                break
            if len(tokens) > MAX_WORD:
                self.error(f"more than {MAX_WORD} delay indices in one term")
        if not tokens:
            self.error("expected delay indices after ';' or ','")
        return tuple(reversed(tokens))
