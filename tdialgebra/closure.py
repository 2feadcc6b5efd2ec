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

>>> from tdialgebra.loops import Loop
>>> closure_levels(Loop.parse("->213 <-2'1'3'"))
{'spatial': True, 'L3': True, 'L6': False, 'Ldot3': False, 'Ldot6': False}
"""

from .errors import InputError
from .links import LINK_INDEX, LINKS

#: The five closure levels of DESIGN.md, weakest first.
LEVELS = ("spatial", "L3", "L6", "Ldot3", "Ldot6")
#: Arm (0, 1, 2) of each link index in :data:`LINKS` order (l and l' share an arm).
_ARM_OF_INDEX = tuple(i % 3 for i in range(6))


def _as_loop(loop):
    from .loops import Loop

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
    loop = _as_loop(loop)
    steps = loop.steps
    n = len(steps)
    if isinstance(anchor, bool) or not isinstance(anchor, int) or not 0 <= anchor <= n:
        raise InputError(f"anchor event {anchor!r} out of range; this loop has events 0..{n}")
    # prefix[j]: signed count of links from event 0 to event j
    prefix = [[0] * 6]
    for link, s in steps:
        row = prefix[-1][:]
        row[LINK_INDEX[link]] += s
        prefix.append(row)
    base = prefix[anchor]
    m = [[0] * 6 for _ in range(6)]
    for k, (link, s) in enumerate(steps, start=1):
        at = prefix[k] if s > 0 else prefix[k - 1]
        row = m[LINK_INDEX[link]]
        for b in range(6):
            row[b] += s * (at[b] - base[b])
    return tuple(tuple(r) for r in m)


def closure_levels(loop):
    """Which of the five closure levels a single loop passes: ``{level: bool}`` (exact integer path).

    Zero order: the signed count vector n must vanish (L6) or its arm-folded version (L3). First order:
    the integer matrix M of :func:`first_order_matrix` must vanish (Ldot6) or its arm-folded version
    (Ldot3), in both cases together with L6 (DESIGN.md levels 4 and 5).

    >>> closure_levels("->3'322'[22'3'3 <-2'233']33'2'2")["Ldot6"]
    True
    """
    steps = _as_loop(loop).steps
    index = LINK_INDEX
    at = [0, 0, 0, 0, 0, 0]  # signed count from event 0 to the current event
    m = [0] * 36  # M[a][b] at 6 a + b, anchor at event 0
    for link, s in steps:
        a = index[link]
        if s > 0:
            at[a] += 1
            off = 6 * a
            for b in range(6):
                m[off + b] += at[b]
        else:
            off = 6 * a
            for b in range(6):
                m[off + b] -= at[b]
            at[a] -= 1
    n6 = at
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
