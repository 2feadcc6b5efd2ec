"""Reading numbers and polynomials from user text without evaluating it (no ``eval``, no ``sympify``).

Every place where text from a user or a file becomes a sympy number or expression goes through this module:
the coefficients of a y expression (``(1/2) y_{12}``, ``-0.5 y13``) and the stored leading residuals of a
catalog (``Ldot1*(2*L1' - L2)``). ``sympy.sympify`` and ``sympy.parse_expr`` run Python on their input
(``(__import__('os').getpid())`` executes); the readers here accept only

* numbers: an integer ``12``, a decimal ``0.25``, ``1e-3``, ``2.5E+2``, a fraction ``a/b`` of two of those,
  each with an optional sign; at most :data:`MAX_DIGITS` digits per number and an exponent of magnitude at most
  :data:`MAX_EXPONENT`; a zero denominator is refused;
* coefficients (:func:`read_coefficient`, the parenthesised coefficients of a y expression): a signed product
  and quotient of at most :data:`MAX_FACTORS` numbers and square roots ``sqrt(n)`` of non-negative numbers, as
  the catalog's optimal A, E, T carry (``(sqrt(6)/6)*y12``);
* polynomials (:func:`parse_polynomial`): numbers and the given symbol names joined by ``+ - * /`` (division by
  a nonzero number only), ``**`` with a non-negative integer exponent up to :data:`MAX_POWER` and
  parentheses nested at most :data:`MAX_DEPTH` deep, in at most :data:`MAX_POLYNOMIAL_CHARS` characters.

Anything else is an :class:`orbits.base.errors.ParseError` whose one-line message names the offending text and
its position. The readers are iterative or depth-bounded, so no input can exhaust the recursion limit, and
every result is an exact sympy Rational (decimals are read exactly: ``0.1`` is 1/10).

>>> parse_number("3/4")
3/4
>>> parse_number("-2.5e-1")
-1/4
>>> parse_number("1+1")
Traceback (most recent call last):
...
orbits.base.errors.ParseError: unexpected '+1' in number (allowed: an integer, a decimal or a fraction a/b) at position 1 of '1+1'
"""

import re
from fractions import Fraction

import sympy

from orbits.base.errors import ParseError

#: Limits on what is read (numbers and polynomials); far beyond any TDI coefficient, far below a hang.
MAX_DIGITS = 40
MAX_EXPONENT = 40
MAX_POWER = 16
MAX_DEPTH = 64
MAX_POLYNOMIAL_CHARS = 200_000

_NUMBER = re.compile(r"(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def _read_unsigned(text, pos, whole):
    """(Fraction, end) of the unsigned decimal at ``text[pos:]``, or ParseError."""
    m = _NUMBER.match(text, pos)
    if m is None:
        raise ParseError(f"not a number: {text[pos:pos + 20]!r} (allowed: an integer, a decimal or a fraction a/b)",
                         whole, pos)
    mantissa, exponent = m.group(1), m.group(2)
    if sum(ch.isdigit() for ch in mantissa) > MAX_DIGITS:
        raise ParseError(f"number {m.group(0)[:24]!r}... has more than {MAX_DIGITS} digits", whole, pos)
    if exponent is not None:
        e = exponent[1:].lstrip("+-").lstrip("0") or "0"
        if len(e) > 3 or int(e) > MAX_EXPONENT:
            raise ParseError(f"number {m.group(0)!r}: exponent beyond +-{MAX_EXPONENT}", whole, pos)
    return Fraction(m.group(0)), m.end()


def read_number(text, pos=0, whole=None):
    """Read ``[sign] number [/ [sign] number]`` at ``text[pos:]``; returns (sympy.Rational, end position).

    Spaces are allowed around the sign and the ``/``. ``whole`` is the text positions refer to in errors.
    """
    whole = text if whole is None else whole
    i = _skip(text, pos)
    sign = 1
    if i < len(text) and text[i] in "+-":
        sign = -1 if text[i] == "-" else 1
        i = _skip(text, i + 1)
    value, i = _read_unsigned(text, i, whole)
    j = _skip(text, i)
    if j < len(text) and text[j] == "/":
        k = _skip(text, j + 1)
        dsign = 1
        if k < len(text) and text[k] in "+-":
            dsign = -1 if text[k] == "-" else 1
            k = _skip(text, k + 1)
        den, i = _read_unsigned(text, k, whole)
        if den == 0:
            raise ParseError("division by zero in a number", whole, j)
        value = value / (dsign * den)
    value = sign * value
    return sympy.Rational(value.numerator, value.denominator), i


MAX_FACTORS = 8


def read_coefficient(text, pos, end, whole=None):
    """The coefficient ``[sign] factor ((*|/) factor)*`` in ``text[pos:end]``, each factor a number
    (:func:`read_number` without sign) or ``sqrt(number)``; exact sympy value. ParseError for anything else.

    >>> read_coefficient("sqrt(6)/6", 0, 9)
    sqrt(6)/6
    """
    whole = text if whole is None else whole
    body = text[:end]
    i = _skip(body, pos)
    sign = 1
    if i < end and body[i] in "+-":
        sign = -1 if body[i] == "-" else 1
        i = _skip(body, i + 1)
    value = sympy.Integer(sign)
    op = "*"
    for _ in range(MAX_FACTORS):
        if body.startswith("sqrt", i):
            j = _skip(body, i + 4)
            if j >= end or body[j] != "(":
                raise ParseError("expected '(' after sqrt", whole, j)
            arg, k = read_number(body, j + 1, whole)
            k = _skip(body, k)
            if k >= end or body[k] != ")":
                raise ParseError("expected ')' closing sqrt(...)", whole, k)
            if arg < 0:
                raise ParseError("sqrt of a negative number", whole, i)
            factor, i = sympy.sqrt(arg), k + 1
        else:
            number, i = _read_unsigned(body, i, whole)
            factor = sympy.Rational(number.numerator, number.denominator)
        if op == "/":
            if factor == 0:
                raise ParseError("division by zero in a coefficient", whole, i)
            value = value / factor
        else:
            value = value * factor
        i = _skip(body, i)
        if i >= end:
            return value
        if body[i] not in "*/":
            raise ParseError(f"unexpected {body[i:i + 20]!r} in a coefficient (allowed: numbers, fractions and "
                             "sqrt(n) joined by * and /)", whole, i)
        op = body[i]
        i = _skip(body, i + 1)
    raise ParseError(f"a coefficient of more than {MAX_FACTORS} factors", whole, pos)


def parse_number(text, what="number"):
    """The whole of ``text`` as an exact sympy Rational (integer, decimal or fraction ``a/b``), else ParseError."""
    if not isinstance(text, str):
        raise ParseError(f"{what} must be text, got {type(text).__name__}")
    if len(text) > 4 * MAX_DIGITS + 16:
        raise ParseError(f"{what} {text[:24]!r}... is too long")
    value, end = read_number(text)
    end = _skip(text, end)
    if end != len(text):
        raise ParseError(f"unexpected {text[end:end + 20]!r} in {what} (allowed: an integer, a decimal or a "
                         "fraction a/b)", text, end)
    return value


def sympy_value(value, what="coefficient"):
    """A sympy value from a number, a sympy expression or text; text is read by :func:`parse_number` only.

    The safe replacement for ``sympy.sympify``: non-text values go through ``sympify(strict=True)``, which
    converts numbers and sympy objects and refuses strings (so nothing is ever parsed as Python).
    """
    if isinstance(value, str):
        return parse_number(value, what)
    if isinstance(value, bool):
        raise ParseError(f"{what} {value!r} is not a number")
    try:
        return sympy.sympify(value, strict=True)
    except (sympy.SympifyError, TypeError, ValueError):
        raise ParseError(f"{what} {value!r} is not a number or sympy expression") from None


def _skip(text, i):
    while i < len(text) and text[i].isspace():
        i += 1
    return i


_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*'?")


def parse_polynomial(text, symbols, what="expression"):
    """A polynomial in the named symbols with rational coefficients, read without evaluating Python.

    symbols : dict name -> sympy Symbol (names may end in a prime ``'``, as ``Ldot1'``).

    >>> x, y = sympy.symbols("x y'")
    >>> parse_polynomial("2*x**2 - (x - y')*3/4", {"x": x, "y'": y})
    2*x**2 - 3*x/4 + 3*y'/4
    >>> parse_polynomial("x.__class__", {"x": x})
    Traceback (most recent call last):
    ...
    orbits.base.errors.ParseError: unexpected '.__class__' in expression at position 1 of 'x.__class__'
    """
    if not isinstance(text, str):
        raise ParseError(f"{what} must be text, got {type(text).__name__}")
    if len(text) > MAX_POLYNOMIAL_CHARS:
        raise ParseError(f"{what} is longer than {MAX_POLYNOMIAL_CHARS} characters")
    reader = _PolynomialReader(text, symbols, what)
    value = reader.expr(0)
    if reader.pos(reader.i) != len(text):
        reader.fail(f"unexpected {text[reader.i:reader.i + 20]!r} in {what}")
    return value


class _PolynomialReader:
    def __init__(self, text, symbols, what):
        self.text, self.symbols, self.what = text, dict(symbols), what
        self.i = 0

    def fail(self, message, pos=None):
        raise ParseError(message, self.text, self.i if pos is None else pos)

    def pos(self, i):
        self.i = _skip(self.text, i)
        return self.i

    def peek(self, s):
        return self.text.startswith(s, self.pos(self.i))

    def expr(self, depth):
        if depth > MAX_DEPTH:
            self.fail(f"parentheses nested deeper than {MAX_DEPTH} in {self.what}")
        terms = [self.term(depth)]
        while True:
            if self.peek("+"):
                self.i += 1
                terms.append(self.term(depth))
            elif self.peek("-"):
                self.i += 1
                terms.append(-self.term(depth))
            else:
                return sympy.Add(*terms)

    def term(self, depth):
        factors = [self.unary(depth)]
        while True:
            if self.peek("**"):
                self.fail(f"misplaced '**' in {self.what}")
            if self.peek("*"):
                self.i += 1
                factors.append(self.unary(depth))
            elif self.peek("/"):
                at = self.i
                self.i += 1
                den = self.unary(depth)
                if not den.is_Number:
                    self.fail(f"division by a non-number in {self.what}", at)
                if den == 0:
                    self.fail(f"division by zero in {self.what}", at)
                factors.append(1 / den)
            else:
                return sympy.Mul(*factors)

    def unary(self, depth):
        sign = 1
        while self.peek("+") or self.peek("-"):
            sign = -sign if self.text[self.i] == "-" else sign
            self.i += 1
        value = self.power(depth)
        return -value if sign < 0 else value

    def power(self, depth):
        base = self.atom(depth)
        if self.peek("**"):
            self.i += 2
            self.pos(self.i)
            m = re.compile(r"\d+").match(self.text, self.i)
            if m is None or len(m.group(0)) > 3 or int(m.group(0)) > MAX_POWER:
                self.fail(f"exponent must be an integer 0..{MAX_POWER} in {self.what}")
            self.i = m.end()
            base = base ** int(m.group(0))
        return base

    def atom(self, depth):
        i = self.pos(self.i)
        t = self.text
        if i >= len(t):
            self.fail(f"{self.what} ends where a number or symbol is expected")
        if t[i] == "(":
            self.i = i + 1
            value = self.expr(depth + 1)
            if not self.peek(")"):
                self.fail(f"expected ')' in {self.what}")
            self.i += 1
            return value
        if t[i].isdigit() or t[i] == ".":
            value, self.i = _read_unsigned(t, i, t)
            return sympy.Rational(value.numerator, value.denominator)
        m = _NAME.match(t, i)
        if m is not None:
            name = m.group(0)
            if name not in self.symbols and name.endswith("'") and name[:-1] in self.symbols:
                name = name[:-1]
            if name not in self.symbols:
                self.fail(f"unknown symbol {name!r} in {self.what}; allowed: " + ", ".join(sorted(self.symbols)[:12])
                          + (" ..." if len(self.symbols) > 12 else ""))
            self.i = i + len(name)
            return self.symbols[name]
        self.fail(f"unexpected {t[i:i + 20]!r} in {self.what}")
