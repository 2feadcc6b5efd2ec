"""Compiled Delta t against independent truth: printed formulas, linear arms, first-order algebra, symmetry."""

import numpy as np
import pytest

from orbits.base.errors import InputError, LoopError
from orbits.links import LINKS
from tdialgebra.algebra.closure import closure_levels, first_order_matrix
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.paper import CORRECTIONS, FIRST_GENERATION_PRINTED, SECOND_GENERATION_PRINTED
from tdialgebra.evaluation.compile import (
    LinearArms,
    PolynomialArms,
    SinusoidalArms,
    compile_loop,
    default_anchor,
    delta_t,
    statistics,
)

FIRST = dict(FIRST_GENERATION_PRINTED)
# The paper's printed second-generation loops (Sec. IV B); E16-3 is printed with a forward arrow where the
# loop needs a backward one (it would not close), so it is left out.
SECOND = {name: text for name, text in SECOND_GENERATION_PRINTED.items() if name not in CORRECTIONS}


@pytest.fixture(scope="module")
def flexing():
    return SinusoidalArms.tianqin_like(seed=3)


@pytest.fixture(scope="module")
def times():
    return np.linspace(0.0, 30 * 86400.0, 4001)


def _max_ldot(provider, t):
    return max(float(np.abs(provider.Ldot(l, t)).max()) for l in LINKS)


# --- the paper's printed first-generation formulas (Sec. III A, Eqs. 16 and 22's companions) ------------

def _nested(provider, link, delays, t):
    """L_{link, d1 d2 ... dn}(t) with the rightmost delay applied first, at t (the design notes' y notation)."""
    tau = np.array(t, dtype=float)
    for d in reversed(delays):
        tau = tau - provider.L(d, tau)
    return provider.L(link, tau)


def _printed(provider, name, t):
    n = lambda link, *delays: _nested(provider, link, list(delays), t)  # noqa: E731
    if name == "alpha":  # Delta t_alpha = L_{2,13} + L_{1,3} + L_3 - L_{2'} - L_{1',2'} - L_{3',1'2'}
        return n("2", "1", "3") + n("1", "3") + n("3") - n("2'") - n("1'", "2'") - n("3'", "1'", "2'")
    if name == "X":
        return (n("3'", "3", "2", "2'") + n("3", "2", "2'") + n("2", "2'") + n("2'")
                - n("3") - n("3'", "3") - n("2'", "3'", "3") - n("2", "2'", "3'", "3"))
    if name == "U":
        return (n("2'", "3'", "1'", "1") + n("3'", "1'", "1") + n("1'", "1") + n("1")
                - n("3'") - n("2'", "3'") - n("1'", "2'", "3'") - n("1", "1'", "2'", "3'"))
    if name == "P":
        return (n("3'", "1'", "1", "2") + n("1'", "1", "2") + n("1", "2") - n("3'", "2")
                + n("2", "3'") - n("1'", "3'") - n("1", "1'", "3'") - n("2", "1", "1'", "3'"))
    if name == "E":
        return (n("1'", "1", "3") + n("1", "3") + n("3") - n("2'") - n("1'", "2'") - n("1", "1'", "2'")
                + n("2'", "1'", "1") - n("3", "1", "1'"))
    raise KeyError(name)


@pytest.mark.parametrize("name", ["alpha", "X", "U"])
def test_first_generation_equals_printed_formula_exactly(flexing, times, name):
    # alpha, X, U: the printed nesting is exactly the loop's plan anchored at the meeting event.
    compiled = compile_loop(FIRST[name])
    assert compiled.n_advancements == 0
    got = compiled(flexing, times)
    want = _printed(flexing, name, times)
    assert np.max(np.abs(got - want)) <= 1e-15
    assert np.max(np.abs(want)) > 1e-9  # not trivially zero


@pytest.mark.parametrize("name, anchor", [("P", 5), ("E", 3)])
def test_first_generation_equals_printed_formula_to_first_order(flexing, times, name, anchor):
    # P's printed formula is anchored at a time that is no event (t = e5 + L3'), E's replaces an
    # advancement-delay pair by nothing; both shift some arguments by O(L Ldot), changing each term by
    # O(L Ldot^2). Bound: 8 terms x (4 L |Ldot|) x |Ldot|.
    t_printed = times
    anchor_times = t_printed - flexing.L("3'", t_printed) if name == "P" else t_printed
    got = compile_loop(FIRST[name], anchor=anchor)(flexing, anchor_times)
    want = _printed(flexing, name, t_printed)
    ld = _max_ldot(flexing, times)
    bound = 8 * (4 * 0.58 * ld) * ld + 1e-15
    assert np.max(np.abs(got - want)) <= bound
    assert np.max(np.abs(want)) > 1e3 * bound


# --- linear arms: Ldot-closed loops vanish, first generation equals the first-order algebra -------------

def _linear(seed, ldot_scale=1e-8):
    rng = np.random.default_rng(seed)
    L = {l: 0.5775 + 1e-3 * rng.standard_normal() for l in LINKS}
    Ld = {l: ldot_scale * rng.standard_normal() for l in LINKS}
    return LinearArms(L, Ld, tc=0.0), L, Ld


@pytest.mark.parametrize("name", sorted(SECOND))
def test_ldot6_closed_loops_vanish_on_linear_arms(name):
    loop = Loop.parse(SECOND[name])
    levels = closure_levels(loop)
    arms, L, Ld = _linear(11)
    t = np.linspace(-1e6, 1e6, 2001)  # |Ldot t| up to 1e-2 s
    dt = compile_loop(loop)(arms, t)
    if levels["Ldot6"]:
        # exact result is O(Ldot^2 L) ~ 1e-16 s; the floor of 16 light times is a few 1e-16 s
        assert np.max(np.abs(dt)) <= 1e-15
    else:  # three-arm loops (alpha12) cancel Ldot only when L_l = L_l' and Ldot_l = Ldot_l'
        sym = LinearArms({l: L[l[0]] for l in LINKS}, {l: Ld[l[0]] for l in LINKS})
        assert levels["Ldot3"]
        assert np.max(np.abs(compile_loop(loop)(sym, t))) <= 1e-15


@pytest.mark.parametrize("name", sorted(FIRST))
@pytest.mark.parametrize("anchor", [None, 0, 2])
def test_first_generation_on_linear_arms_equals_first_order_expression(name, anchor):
    loop = Loop.parse(FIRST[name])
    arms, L, Ld = _linear(5)
    t = np.linspace(-1e6, 1e6, 101)
    compiled = compile_loop(loop, anchor=anchor)
    dt = compiled(arms, t)
    m = first_order_matrix(loop, anchor=compiled.anchor)
    n_vec = loop.count_vector
    Lt = np.array([arms.L(l, t) for l in LINKS])  # L_l at the anchor time
    Ldt = np.array([arms.Ldot(l, t) for l in LINKS])
    first = np.einsum("a,at->t", np.array(n_vec, float), Lt) + np.einsum("ab,at,bt->t", np.array(m, float), Ldt, Lt)
    # neglected: O(Ldot^2 L) terms, at most (8 steps x 4 links x |Ldot|)^2 x L ~ 1e-14 s
    ld = max(abs(v) for v in Ld.values())
    bound = (8 * 4 * ld) ** 2 * 0.6 + 1e-15
    assert np.max(np.abs(dt - first)) <= bound
    assert np.max(np.abs(first - np.einsum("a,at->t", np.array(n_vec, float), Lt))) > 100 * bound


# --- exact nesting, advancements, plan -------------------------------------------------------------------

def test_advancements_solve_light_time_equation(flexing, times):
    compiled = compile_loop(SECOND["alpha12-2"], anchor=4)
    assert compiled.n_advancements > 0
    dt, ev = compiled(flexing, times, return_events=True, offsets=True)
    steps = compiled.steps
    for k, (link, s) in enumerate(steps):
        recv = k + 1 if s > 0 else k
        other = k if s > 0 else k + 1
        # light-time equation of every step: t_recv - t_send = L(t_recv), to float64 resolution of offsets
        resid = (ev[recv] - ev[other]) - flexing.L(link, times + ev[recv])
        assert np.max(np.abs(resid)) <= 4e-16
    # Delta t is the end-to-end offset, accumulated without epochs
    assert np.max(np.abs(dt - (ev[-1] - ev[0]))) <= 2e-15
    assert ev[compiled.anchor].max() == 0.0


def test_event_times_absolute_and_anchor(flexing, times):
    compiled = compile_loop(FIRST["X"])
    dt, ev = compiled(flexing, times, return_events=True)
    assert ev.shape == (9, times.size)
    np.testing.assert_array_equal(ev[compiled.anchor], times)
    assert np.all(ev[0] < times) and np.all(ev[0] > times - 4 * 0.6)


def test_plan_is_readable():
    text = compile_loop(SECOND["alpha12-2"], anchor=4).plan()
    assert text.splitlines()[0] == "anchor e4 = t (S1)"
    assert "advancement" in text
    assert text.splitlines()[-1].startswith("Delta t = + L2(e1) + L1(e2)")


def test_default_anchor_is_meeting_event():
    assert default_anchor(Loop.parse(FIRST["alpha"]).steps) == 3
    assert default_anchor(Loop.parse(SECOND["X16-1"]).steps) == 8


def test_scalar_and_shape(flexing):
    c = compile_loop(FIRST["X"])
    t2 = np.linspace(0, 1e5, 12).reshape(3, 4)
    out = c(flexing, t2)
    assert out.shape == (3, 4)
    np.testing.assert_array_equal(out.ravel(), c(flexing, t2.ravel()))
    assert c(flexing, 5.0).shape == ()
    # chunking does not change the result
    t = np.linspace(0, 1e6, 1000)
    np.testing.assert_array_equal(c.evaluate(flexing, t, chunk=7), c(flexing, t))


# --- symmetry: rotation and reversal ------------------------------------------------------------------

@pytest.mark.parametrize("name", ["alpha", "X", "P", "alpha12-1", "X16-2", "P16-1", "E16-1"])
def test_reversal_negates(flexing, times, name):
    loop = Loop.parse({**FIRST, **SECOND}[name])
    c = compile_loop(loop)
    r = compile_loop(loop.reversed(), anchor=len(loop.steps) - c.anchor)
    assert np.max(np.abs(c(flexing, times) + r(flexing, times))) <= 1e-15


@pytest.mark.parametrize("name", ["alpha", "X", "U", "E", "alpha12-1", "X16-1", "U16-3", "P16-2"])
def test_rotation_is_a_time_shift(flexing, times, name):
    loop = Loop.parse({**FIRST, **SECOND}[name])
    n = len(loop.steps)
    c = compile_loop(loop)
    dt, ev = c(flexing, times, return_events=True)
    ld = _max_ldot(flexing, times)
    for k in range(1, n):
        rot = loop.rotate(k)
        cr = compile_loop(rot)  # its own default anchor: event (a' + k) % n of the original loop
        j = (cr.anchor + k) % n
        # re-anchoring moves the doubled event by one loop: the k moved steps see their light times
        # Delta t later, a change of at most k |Ldot| |Delta t|
        bound = k * ld * float(np.max(np.abs(dt))) + 1e-15
        got = cr(flexing, ev[j])
        assert np.max(np.abs(got - dt)) <= bound, k


# --- inputs ---------------------------------------------------------------------------------------------

def test_inputs():
    loop = Loop.parse(FIRST["alpha"])
    arms = LinearArms(0.58)
    for form in (loop, str(loop), (1, loop.steps), {"loop": str(loop), "anchor": 3, "name": "alpha"}):
        c = compile_loop(form)
        assert c.anchor == 3 and c.steps == loop.steps
    assert compile_loop({"loop": str(loop), "anchor": 1, "name": "alpha"}).name == "alpha"
    with pytest.raises(LoopError):
        compile_loop(loop, anchor=7)
    with pytest.raises(InputError):
        compile_loop(42)
    assert delta_t(loop, arms, [0.0]).shape == (1,)
    s = statistics([0.0, 1.0, 2.0], [1e-9, -3e-9, 2e-9])
    assert s["max_abs"] == 3e-9 and s["t_max"] == 1.0
    assert s["rms"] == pytest.approx(np.sqrt(14 / 3) * 1e-9)


@pytest.mark.parametrize("name", sorted({**FIRST, **SECOND}))
def test_quadratic_arms_equal_leading_residual(name):
    # closure.leading_residual: first non-vanishing order (L^2 Lddot and Ldot^2 L for Ldot6 loops) with
    # L, Ldot, Lddot at the anchor; the neglected next order is ~|Ldot| ~ 1e-8 relative, the rounding
    # floor ~4e-16 s against |Delta t| >= 3e-13 s: 1% is the bound.
    from tdialgebra.algebra import closure

    rng = np.random.default_rng(2)
    L = {l: 0.5775 + 1e-3 * rng.standard_normal() for l in LINKS}
    Ld = {l: 1e-8 * rng.standard_normal() for l in LINKS}
    Ldd = {l: 1e-12 * rng.standard_normal() for l in LINKS}
    arms = PolynomialArms(L, Ld, Ldd, tc=1e5)
    t = np.linspace(0.0, 2e5, 9)
    c = compile_loop({**FIRST, **SECOND}[name])
    order, expr = closure.leading_residual(c.loop, anchor=c.anchor)
    pred = closure.evaluate(expr, {l: arms.L(l, t) for l in LINKS}, {l: arms.Ldot(l, t) for l in LINKS},
                            {l: arms.Lddot(l, t) for l in LINKS})
    dt = c(arms, t)
    assert order == (0 if name == "alpha" else 1 if name in FIRST or name.startswith("alpha") else 2)
    assert np.min(np.abs(dt)) > 1e-13
    assert np.max(np.abs(dt - pred) / np.abs(dt)) <= 0.01


def test_resampled_arms_match_analytic():
    from tdialgebra.evaluation.compile import ResampledArms

    src = SinusoidalArms.tianqin_like(seed=4)
    r = ResampledArms(src, (0.0, 40 * 86400.0), 300.0)
    t = np.linspace(10.0, 40 * 86400.0 - 10.0, 7777)
    # cubic Hermite error <= h^4/384 max|d4L/dt4| = h^4/384 A w^4 (~1e-15 s here), plus rounding;
    # its derivative error <= sqrt(3)/216 h^3 max|d4L/dt4| (Birkhoff, Schultz & Varga 1968), plus the
    # samples' rounding (1.1e-16 s) differentiated over a cell: 3 x 1.1e-16 / h
    h = r.h
    for l in LINKS:
        d4 = src.A[l] * src.w[l] ** 4
        assert np.max(np.abs(r.L(l, t) - src.L(l, t))) <= h ** 4 / 384 * d4 + 3e-16
        assert np.max(np.abs(r.Ldot(l, t) - src.Ldot(l, t))) <= np.sqrt(3) / 216 * h ** 3 * d4 + 3.3e-16 / h
    assert r.span == (0.0, 40 * 86400.0)
    c = compile_loop(SECOND["X16-1"])
    assert np.max(np.abs(c(r, t) - c(src, t))) <= 2e-15
    with pytest.raises(InputError):
        r.L("1", np.array([-100.0]))


def test_quadratic_arms_second_generation_scales_with_lddot():
    # Leading residual of an Ldot-closed loop is linear in Lddot (L^2 Lddot terms) when Ldot = 0.
    loop = Loop.parse(SECOND["X16-1"])
    L = {l: 0.5775 + 1e-3 * i for i, l in enumerate(LINKS)}
    a1 = PolynomialArms(L, 0.0, {l: 1e-16 * (1 + i) for i, l in enumerate(LINKS)})
    a2 = PolynomialArms(L, 0.0, {l: 2e-16 * (1 + i) for i, l in enumerate(LINKS)})
    t = np.array([0.0])
    d1, d2 = compile_loop(loop)(a1, t), compile_loop(loop)(a2, t)
    assert abs(d1[0]) > 1e-17
    assert d2[0] == pytest.approx(2 * d1[0], rel=1e-3)


def _catalog_entries():
    from tdialgebra.io.catalog import load_catalog

    try:
        return [e for e in load_catalog() if e.get("loop")]
    except InputError:  # catalogs not built yet
        return []


def test_every_ldot_closed_catalog_entry_vanishes_on_linear_arms():
    # Linear arms leave only the O(Ldot^2 L) terms: with |Ldot| <= 6e-9 they are < 3e-16 s, so Delta t is
    # zero to the floating-point floor. With TianQin's |Ldot| (up to 1.75e-8) they reach ~2e-15 s for
    # X16-type loops: there Delta t must equal the catalog's leading residual (Lddot = 0) to the floor.
    from tdialgebra.algebra import closure
    from tdialgebra.algebra.closure import parse_residual

    entries = [e for e in _catalog_entries() if e["closure_levels"]["Ldot3"]]
    if not entries:
        pytest.skip("no catalog installed")
    t = np.linspace(-1e6, 1e6, 129)
    small, L, Ld = _linear(17, ldot_scale=2e-9)
    small3 = LinearArms({l: L[l[0]] for l in LINKS}, {l: Ld[l[0]] for l in LINKS})
    big, Lb, Ldb = _linear(17, ldot_scale=1e-8)
    big3 = LinearArms({l: Lb[l[0]] for l in LINKS}, {l: Ldb[l[0]] for l in LINKS})
    worst = worst_pred = 0.0
    for e in entries:
        c = compile_loop(e["loop"], anchor=e["anchor"])
        assert closure_levels(c.loop) == e["closure_levels"], e["name"]
        six = e["closure_levels"]["Ldot6"]
        worst = max(worst, float(np.max(np.abs(c(small if six else small3, t)))))
        arms, key = (big, "arms6") if six else (big3, "arms3")
        res = e["leading_residual"][key]
        assert res["order"] == 2
        pred = closure.evaluate(parse_residual(res["expression"]), {l: arms.L(l, t) for l in LINKS},
                                {l: arms.Ldot(l, t) for l in LINKS})
        worst_pred = max(worst_pred, float(np.max(np.abs(c(arms, t) - pred))))
    assert worst <= 1e-15
    assert worst_pred <= 1e-15


def test_catalog_first_generation_on_linear_arms_equals_first_order():
    entries = [e for e in _catalog_entries() if e["generation"] == 1]
    if not entries:
        pytest.skip("no catalog installed")
    arms, L, Ld = _linear(23)
    t = np.linspace(-1e6, 1e6, 33)
    Lt = np.array([arms.L(l, t) for l in LINKS])
    Ldt = np.array([arms.Ldot(l, t) for l in LINKS])
    ld = max(abs(v) for v in Ld.values())
    for e in entries:
        c = compile_loop(e["loop"], anchor=e["anchor"])
        m = np.array(first_order_matrix(c.loop, anchor=c.anchor), float)
        first = np.array(c.loop.count_vector, float) @ Lt + np.einsum("ab,at,bt->t", m, Ldt, Lt)
        bound = (c.loop.n_links * 4 * ld) ** 2 * 0.6 + 1e-15
        assert np.max(np.abs(c(arms, t) - first)) <= bound, e["name"]
