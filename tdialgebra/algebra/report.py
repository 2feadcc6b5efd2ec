"""The closure report of a loop or a y expression: what ``tqtdi check`` prints, as a dict.

A loop in the paper's arrow notation (Zhou et al. 2021, Sec. III A) or a y expression is turned into its
combination of the one-way measurements y_ij (:class:`~tdialgebra.algebra.operators.Combination`), the five
closure levels it passes (:func:`~tdialgebra.algebra.closure.closure_levels`: spatial closure, then the
residual Delta t vanishing to first order in L for three and for six links, and in Ldot: the paper's
Eq. 14 expanded order by order) and its leading residual Delta t with six independent links and with three
arms (L_l = L_l').

>>> report = closure_report("->213 <-2'1'3'")
>>> report["highest"], report["levels"]["spatial"]
('L3', True)
>>> print(report["y"])
y_{23;13} + y_{12;3} + y_{31} - y_{21} - y_{13;2'} - y_{32;1'2'}
"""

from orbits.base.errors import InputError
from tdialgebra.algebra.closure import LEVELS, closure_levels, closure_levels_symbolic, highest_level, leading_residual
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.operators import Combination, default_anchor

__all__ = ["closure_report", "is_trivial"]



def _residual_entry(loop, anchor, arms):
    order, expr = leading_residual(loop, anchor=anchor, arms=arms)
    return {"order": order, "expression": str(expr)}


def _trivial_report(report):
    """Mark a report whose y combination is identically zero: no level passes, nothing to expand."""
    report.update({"trivial": True, "levels": {name: False for name in LEVELS}, "highest": None})
    if "residual" in report:
        report["residual"] = {key: {"order": None, "expression": "0"} for key in report["residual"]}
    return report


def is_trivial(loop, anchor=None):
    """True if a loop's combination is identically zero, e.g. ``->1 <-1``, which retraces its own steps.

    Parameters
    ----------
    loop : Loop or str
        A :class:`~tdialgebra.algebra.loops.Loop` or arrow notation.
    anchor : int, optional
        The event at time t (default :func:`~tdialgebra.algebra.operators.default_anchor`).

    Examples
    --------
    >>> is_trivial("->1 <-1"), is_trivial("->213 <-2'1'3'")
    (True, False)
    """
    loop = Loop.parse(loop) if isinstance(loop, str) else loop
    return not Combination.from_loop(loop, anchor).terms


def closure_report(text, anchor=None):
    """The closure report of a loop (arrow notation) or of a y expression, as a dict.

    Parameters
    ----------
    text : str
        A loop in the paper's arrow notation, e.g. ``"->213[3'1'2' <-312]2'1'3'"`` (Unicode arrows and the
        prime sign are accepted), or a y expression such as ``"y_{23,13} - y_{32,1'2'}"``.
    anchor : int, optional
        For a loop: the event at time t, 0..n (default: where the first forward beam meets the backward one,
        :func:`~tdialgebra.algebra.operators.default_anchor`). A y expression carries its own delays.

    Returns
    -------
    dict
        ``kind`` ("loop" or "combination"), ``trivial``, ``y`` and ``y_ascii`` (the combination in the
        paper's notation and in ASCII), ``laser_residual``, ``levels`` ({level: bool} for
        :data:`~tdialgebra.algebra.closure.LEVELS`) and ``highest``; for a loop also ``loop``,
        ``canonical_key``, ``start``, ``n_links``, ``n_beams``, ``links_used``, ``anchor`` and ``residual``
        (``six_links`` and ``three_arms``: the leading order of Delta t and its expression).
        A combination that is identically zero (``->1 <-1``) is reported with ``trivial: True``, no closure
        level and no residual, not as one passing every level.

    Raises
    ------
    orbits.base.errors.InputError
        Text that is neither a closed loop nor a y expression, or an anchor outside 0..n.

    Examples
    --------
    The paper's X16-1 passes every level, its Delta t starts at second order (the Lddot and Ldot^2 terms):

    >>> r = closure_report("->3'322'[22'3'3 <-2'233']33'2'2")
    >>> r["highest"], r["n_links"], r["residual"]["three_arms"]["order"]
    ('Ldot6', 16, 2)
    """
    if not isinstance(text, str) or not text.strip():
        raise InputError("give a loop in arrow notation (e.g. \"->213 <-2'1'3'\") or a y expression")
    if "y" in text:
        comb = Combination.parse(text)
        if anchor is not None:
            raise InputError("--anchor applies to loops only; a y expression carries its own delays")
        if not comb.terms:
            return _trivial_report({"kind": "combination", "y": "0", "y_ascii": "0", "laser_residual": "0"})
        levels = closure_levels_symbolic(comb)
        return {
            "trivial": False,
            "kind": "combination",
            "y": comb.format("paper"),
            "y_ascii": comb.format("ascii"),
            "laser_residual": comb.laser_residual().format(),
            "levels": levels,
            "highest": highest_level(levels),
        }
    loop = Loop.parse(text)
    anchor = default_anchor(loop) if anchor is None else anchor
    comb = Combination.from_loop(loop, anchor)  # validates the anchor
    if not comb.terms:
        return _trivial_report({
            "kind": "loop", "loop": str(loop), "canonical_key": loop.canonical_key(), "start": loop.start,
            "n_links": loop.n_links, "n_beams": loop.n_beams, "links_used": list(loop.links_used), "anchor": anchor,
            "y": "0", "y_ascii": "0", "laser_residual": "0",
            "residual": {"six_links": None, "three_arms": None}})
    levels = closure_levels(loop)
    return {
        "trivial": False,
        "kind": "loop",
        "loop": str(loop),
        "canonical_key": loop.canonical_key(),
        "start": loop.start,
        "n_links": loop.n_links,
        "n_beams": loop.n_beams,
        "links_used": list(loop.links_used),
        "anchor": anchor,
        "y": comb.format("paper"),
        "y_ascii": comb.format("ascii"),
        "laser_residual": comb.laser_residual().format(),
        "levels": levels,
        "highest": highest_level(levels),
        "residual": {
            "six_links": _residual_entry(loop, anchor, 6),
            "three_arms": _residual_entry(loop, anchor, 3),
        },
    }
