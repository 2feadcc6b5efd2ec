"""Issue 10: user text is never evaluated as code; numbers and polynomials are read by our own parser.

The hostile coefficients of the issue (``__import__``, ``1/0``, ``9**9**9``, ``lambda``) are refused with one
line naming the text; a crafted coefficient cannot create or change a file; property tests check that every
number the reader accepts equals Python's exact Fraction of the same text, and that random text is either
read correctly or refused with a ParseError (never another exception, never a hang).
"""

import string
from fractions import Fraction

import pytest
import sympy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from orbits.base.errors import InputError, ParseError
from tdialgebra.algebra.closure import evaluate, parse_residual
from tdialgebra.algebra.numbers import MAX_DEPTH, parse_number, parse_polynomial, sympy_value
from tdialgebra.algebra.operators import Combination
from tdialgebra.cli import main

HOSTILE = [
    "(__import__('os').getpid()) y_{12}",
    "(1/0) y12",
    "(9**9**9) y12",
    "(lambda: 0) y12",
    "(sqrt(x)) y12",
    "(sqrt(2)**2) y12",
    "(x) y12",
    "(1e999) y12",
    "(" + "9" * 5000 + ") y12",
    "9" * 5000 + " y12",
    "(().__class__.__bases__[0].__subclasses__()) y12",
    "1/0 y12",
    "1e-99999 y12",
]


@pytest.mark.timeout(20)
@pytest.mark.parametrize("text", HOSTILE)
def test_hostile_coefficients_are_refused(text, capsys):
    assert main(["check", text]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("tqtdi: error:")
    assert "Traceback" not in err


@pytest.mark.timeout(20)
def test_crafted_coefficient_cannot_create_or_change_a_file(tmp_path, capsys):
    victim = tmp_path / "victim.txt"
    victim.write_text("old")
    created = tmp_path / "created.txt"
    for payload in (
        f"(__import__('pathlib').Path({str(victim)!r}).write_text('pwned')) y12",
        f"(open({str(created)!r}, 'w').write('x')) y12",
        f"(exec(\"open({str(created)!r}, 'w')\")) y12",
    ):
        assert main(["check", payload]) == 2
        with pytest.raises(InputError):
            Combination.parse(payload)
    capsys.readouterr()
    assert victim.read_text() == "old"
    assert not created.exists()
    # the same through the residual reader (catalog text) and the library's value conversion
    for payload in (f"__import__('pathlib').Path({str(victim)!r}).write_text('pwned')", "L1.__class__"):
        with pytest.raises(ParseError):
            parse_residual(payload)
        with pytest.raises(ParseError):
            evaluate(payload, [1.0] * 6)
        with pytest.raises(ParseError):
            sympy_value(payload)
        with pytest.raises(ParseError):
            Combination({((), "y12"): payload})
    assert victim.read_text() == "old"
    assert not created.exists()


def test_numbers_read_exactly():
    assert parse_number("3/4") == sympy.Rational(3, 4)
    assert parse_number("-0.1") == sympy.Rational(-1, 10)
    assert parse_number(" 2.5e+2 / -5 ") == -50
    assert Combination.parse("(-1/2) y12 + 0.25*y13;3").terms == {
        ((), "y12"): sympy.Rational(-1, 2), ((("3", 1),), "y13"): sympy.Rational(1, 4)}
    assert Combination.parse("(sqrt(6)/6)*y12").terms == {((), "y12"): sympy.sqrt(6) / 6}
    assert Combination.parse("(-2*sqrt(2)/4) y12").terms == {((), "y12"): -sympy.sqrt(2) / 2}
    for bad in ("", "1/", "/2", "1//2", "1/0", "0x10", "1_000", "nan", "inf", "1e41", "--1", "1 2"):
        with pytest.raises(ParseError):
            parse_number(bad)


_number_text = st.builds(
    lambda sign, mant, exp: sign + mant + exp,
    st.sampled_from(["", "-", "+"]),
    st.one_of(st.integers(0, 10**12).map(str),
              st.tuples(st.integers(0, 10**6), st.integers(0, 10**6)).map(lambda p: f"{p[0]}.{p[1]}")),
    st.one_of(st.just(""), st.integers(-40, 40).map(lambda e: f"e{e}")),
)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(_number_text, st.one_of(st.none(), _number_text))
def test_property_numbers_match_fraction(num, den):
    text = num if den is None else f"{num}/{den}"
    expected_num = Fraction(num)
    if den is not None and Fraction(den) == 0:
        with pytest.raises(ParseError):
            parse_number(text)
        return
    expected = expected_num if den is None else expected_num / Fraction(den)
    assert parse_number(text) == sympy.Rational(expected.numerator, expected.denominator)


_alphabet = string.digits + "+-*/(). eE_xyLdot'" + "y{};,~\\"


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.text(_alphabet, max_size=60))
def test_property_random_text_is_read_or_refused(text):
    x, y = sympy.symbols("x y")
    for reader in (lambda: parse_number(text), lambda: parse_polynomial(text, {"x": x, "y": y}),
                   lambda: Combination.parse(text)):
        try:
            reader()
        except InputError:
            pass


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.lists(st.tuples(st.integers(-50, 50), st.integers(1, 9), st.sampled_from(["x", "y", "x*y", "x**2"])),
                min_size=1, max_size=8))
def test_property_polynomial_round_trip(terms):
    x, y = sympy.symbols("x y")
    names = {"x": x, "y": y}
    expr = sympy.Add(*[sympy.Rational(a, b) * parse_polynomial(m, names) for a, b, m in terms])
    assert parse_polynomial(str(expr), names) == expr
    assert parse_polynomial(f"({expr}) - ({expr})", names) == 0


@pytest.mark.timeout(20)
def test_deep_nesting_is_refused_not_a_recursion_error():
    x = sympy.Symbol("x")
    ok = "(" * MAX_DEPTH + "x" + ")" * MAX_DEPTH
    assert parse_polynomial(ok, {"x": x}) == x
    for text in ("(" * 100_000 + "x" + ")" * 100_000, "-" * 100_000 + "x", "x" + "*x" * 50_000, "x**99", "x**2**3"):
        try:
            parse_polynomial(text, {"x": x})
        except ParseError:
            pass


def _closed_walk(choices):
    """A closed loop from a list of integers: each picks one of the four steps leaving the current satellite;
    one more step returns to the start (any two satellites share a link)."""
    from orbits.links import LINK_ENDS

    start = 1
    at, steps = start, []
    leaving = {s: [(l, +1) for l, (a, b) in LINK_ENDS.items() if a == s] + [(l, -1) for l, (a, b) in
                                                                             LINK_ENDS.items() if b == s]
               for s in (1, 2, 3)}
    for c in choices:
        link, sign = leaving[at][c % len(leaving[at])]
        steps.append((link, sign))
        a, b = LINK_ENDS[link]
        at = b if sign > 0 else a
    if at != start:
        link, sign = next((l, s) for l, s in leaving[at] if (LINK_ENDS[l][1] if s > 0 else LINK_ENDS[l][0]) == start)
        steps.append((link, sign))
    return steps


@settings(max_examples=80, deadline=None, derandomize=True)
@given(st.lists(st.integers(0, 3), min_size=1, max_size=11), st.lists(st.integers(0, 2**16), max_size=3))
def test_property_random_loops_and_mutations(choices, edits):
    """Random closed loops: the text round-trips, the CLI's report agrees with the integer and the symbolic
    closure checks (two methods), a retracing loop is trivial; mutated text is read to the same kind of loop
    or refused with a ParseError/LoopError."""
    from tdialgebra.algebra.closure import closure_levels, closure_levels_symbolic
    from tdialgebra.algebra.loops import Loop
    from tdialgebra.cli.check import check

    loop = Loop.from_steps(_closed_walk(choices))
    text = str(loop)
    assert Loop.parse(text) == loop
    report = check(text)
    comb = Combination.from_loop(loop, report["anchor"])
    if not comb.terms:
        assert report["trivial"] and report["highest"] is None
    else:
        assert report["levels"] == closure_levels(loop) == closure_levels_symbolic(comb)
    tokens = list(text)
    for e in edits:
        i = e % (len(tokens) + 1)
        op = (e >> 8) % 3
        alphabet = "123'[] -><~"
        if op == 0:
            tokens.insert(i, alphabet[e % len(alphabet)])
        elif tokens:
            if op == 1:
                del tokens[min(i, len(tokens) - 1)]
            else:
                tokens[min(i, len(tokens) - 1)] = alphabet[(e >> 4) % len(alphabet)]
    mutated = "".join(tokens)
    try:
        got = Loop.parse(mutated)
    except InputError:
        return
    assert Loop.parse(str(got)) == got


@pytest.mark.timeout(60)
def test_crafted_coefficient_in_a_real_process_creates_nothing(tmp_path):
    """The issue's exploit through the real command line: exit 2, one line, no file created."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    created = tmp_path / "pwned"
    root = Path(__file__).resolve().parents[1]
    payload = f"(__import__('pathlib').Path({str(created)!r}).write_text('x')) y_{{12}}"
    done = subprocess.run([sys.executable, "-m", "tdialgebra.cli", "check", payload], cwd=root, capture_output=True,
                          text=True, timeout=60, env=dict(os.environ, PYTHONPATH=str(root)))
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert not created.exists()
