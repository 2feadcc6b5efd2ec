"""Exhaustive enumeration of closed TDI loops of n links at each closure level (geometric TDI).

Implements the exhaustive search of Vallisneri (PRD 72, 042003, 2005) and Muratore, Vetrugno & Vitale
(CQG 37, 185019, 2020) in the notation of Zhou et al. 2021 (PRD 103, 103026), Sec. IV B and DESIGN.md.

Counting convention
-------------------
A *loop* of n links is a cyclic sequence of n signed link traversals (link, +1 forward / -1 backward)
such that consecutive steps join at a satellite, the last step returns to the first step's satellite,
and no step immediately retraces the previous one (a step (l, -s) right after (l, s)), including across
the wrap-around (the last step followed by the first).  Loops that differ only by the start event
(rotation) or by the direction of traversal (reversal: steps in reverse order, every sign flipped) are
the same observable and count once.  Relabellings of the satellites (the six symmetries of the triangle)
give different loops and count separately.  A loop that repeats a shorter loop (e.g. alpha twice) counts
as a loop of n links.  Counts are *cumulative*: a loop counted at level "Ldot3" is also counted at
"spatial", "L3" and "L6".

Closure levels (DESIGN.md), in integer form
-------------------------------------------
For a loop with steps (l_k, s_k), k = 1..n, let n_l = sum_k s_k [l_k = l] (net traversals per link) and
let ``M[a, b]`` be the integer coefficient of ``Ldot_a L_b`` in the first-order Delta t::

    M[a, b] = sum_{j < k} s_k s_j [l_k = a][l_j = b] + [a = b] * (number of forward steps on link a)

(the light time is evaluated at the reception event, which is the later event of a forward step and the
earlier event of a backward step).  With the 3x6 matrix P folding each link onto its arm:

- spatial: the walk returns to its start satellite;
- L3: P n = 0 (zero-order Delta t vanishes for L_l = L_l');
- L6: n = 0;
- Ldot3: n = 0 and P M P^T = 0 (first order vanishes for L_l = L_l', Ldot_l = Ldot_l');
- Ldot6: n = 0 and M = 0.

When n = 0 the matrix M does not depend on the start event or the anchor.  For a concatenation A + B
(B starting where A ends) ``n = n_A + n_B`` and ``M = M_A + M_B + outer(n_B, n_A)``.

Method
------
Counting uses Burnside's lemma over the dihedral group of order 2n acting on rooted loops (loops with a
marked start step and direction).  A reflection would have to map some step onto the step next to it
with the sign flipped, i.e. a backtrack, so no rooted non-backtracking loop is fixed by a reflection;
a rotation by k fixes exactly the loops that repeat a rooted loop of d = gcd(k, n) links, and such a
repetition is closed at a level exactly when the d-link loop is.  Hence::

    count(n) = (1 / 2n) * sum_{d | n} phi(n / d) * N(d)

where N(d) is the number of rooted loops of d links at the level.  N(d) at the spatial level is
tr(B^d), B the 12x12 non-backtracking transfer matrix of the link graph.  At the other levels N(d) is a
meet-in-the-middle join of all half-walks of d/2 steps: a first half A and a second half B close at the
level exactly when ``key(B) = complement(A)`` (``n_B = -n_A``, ``M_B = outer(n_A, n_A) - M_A``, or the
folded analogues), their ends meet, and the two junctions do not backtrack (inclusion-exclusion over
the two junctions).  Listing (for the catalogs) takes the same join, builds every matched pair, and
keeps one canonical representative (lexicographically smallest rotation/reversal) per loop.

Lost links (issue 26; DESIGN.md, "Operations")
-----------------------------------------------
Every function that counts or lists takes ``available``: the links left (default all six;
:mod:`tdialgebra.algebra.available`). The search then runs over the steps of those links only: the
transfer matrix loses the rows and columns of the missing steps, the half-walks those that use one. The
group argument is unchanged (a rotation or reversal of a loop uses the same links), so Burnside's count
holds on any subset. Dhurandhar, Nayak & Vinet 2010 (CQG 27, 135013) find that with one arm lost only the
Michelson X from the opposite vertex survives among the first-generation combinations (here: one L3
loop of 8 links, and 4 Ldot-closed loops of 16 links, X16-1 and its kin, all Ldot6); Muratore, Vetrugno &
Vitale 2020 (CQG 37, 185019) count 12 Ldot-closed loops of 12 links and 174 of 16 on six links, as here.
tests/test_lost_links.py checks every count against a brute-force search over step sequences written apart
from this module.

>>> counts = count_loops(12)
>>> counts["Ldot3"]
12
>>> count_loops(16, ("Ldot3",), available=("1", "2", "1'", "2'"))["Ldot3"]
4
"""

import math
from functools import lru_cache

import networkx as nx
import numpy as np

from orbits.base.errors import InputError
from orbits.links import LINK_ENDS, LINK_INDEX, LINKS, SYMMETRIES
from tdialgebra.algebra.available import check_available
from tdialgebra.algebra.closure import LEVELS
from tdialgebra.algebra.loops import Loop

MAX_LINKS = 24

#: The twelve signed steps; step index e = 2 * link_index + (0 forward, 1 backward); e ^ 1 retraces e.
STEPS = tuple((link, sign) for link in LINKS for sign in (+1, -1))
STEP_INDEX = {step: e for e, step in enumerate(STEPS)}
#: Satellite where each step starts and ends.
STEP_FROM = np.array([LINK_ENDS[l][0] if s > 0 else LINK_ENDS[l][1] for l, s in STEPS], dtype=np.int8)
STEP_TO = np.array([LINK_ENDS[l][1] if s > 0 else LINK_ENDS[l][0] for l, s in STEPS], dtype=np.int8)
STEP_LINK = np.array([LINK_INDEX[l] for l, _ in STEPS], dtype=np.int8)
STEP_SIGN = np.array([s for _, s in STEPS], dtype=np.int8)
#: Fold of the six links onto the three arms (arm index 0..2 for arms 1..3).
FOLD = np.array([[1 if int(link[0]) == arm + 1 else 0 for link in LINKS] for arm in range(3)], dtype=np.int64)

COUNTING_CONVENTION = (
    "a loop is a cyclic sequence of signed link traversals with no immediate backtracking (also across "
    "the wrap-around); rotations of the start event and reversal count once; relabellings of the "
    "satellites count separately; counts are cumulative over the levels spatial > L3 > L6 > Ldot3 > Ldot6"
)


def walk_graph():
    """The link graph: a networkx MultiDiGraph on satellites 1..3 with one edge per signed step.

    Edge keys are step indices (see :data:`STEPS`); attribute ``step`` holds ``(link, sign)``.

    >>> g = walk_graph()
    >>> g.number_of_nodes(), g.number_of_edges()
    (3, 12)
    """
    graph = nx.MultiDiGraph()
    graph.add_nodes_from((1, 2, 3))
    for e, step in enumerate(STEPS):
        graph.add_edge(int(STEP_FROM[e]), int(STEP_TO[e]), key=e, step=step)
    return graph


@lru_cache(maxsize=1)
def transfer_matrix():
    """12x12 non-backtracking transfer matrix: ``B[e, f] = 1`` if step f may follow step e.

    Built from the line digraph of :func:`walk_graph` with the backtracking pairs (e, e ^ 1) removed.

    >>> transfer_matrix().sum(axis=1).tolist() == [3] * 12
    True
    """
    graph = walk_graph()
    line = nx.line_graph(graph)  # nodes (u, v, key); edge when the head of one is the tail of the next
    matrix = np.zeros((12, 12), dtype=np.int64)
    for (_, _, e), (_, _, f) in line.edges():
        if f != e ^ 1:
            matrix[e, f] = 1
    matrix.setflags(write=False)
    return matrix


def allowed_steps(available=None):
    """Boolean mask over the twelve steps: True where the step's link is ``available`` (None: all six)."""
    left = set(check_available(available))
    return np.array([link in left for link, _ in STEPS], dtype=bool)


def _key(available):
    """Hashable form of ``available`` for the caches (None for all six links)."""
    links = check_available(available)
    return None if len(links) == 6 else links


def encode_steps(steps):
    """Step indices (ints 0..11) of a sequence of ``(link, sign)`` pairs."""
    try:
        return tuple(STEP_INDEX[(str(link), int(sign))] for link, sign in steps)
    except KeyError as exc:
        raise InputError(f"unknown step {exc.args[0]!r}; a step is (link, +1 or -1) with link in {LINKS}") from None


def decode_steps(indices):
    """``(link, sign)`` pairs of a sequence of step indices."""
    return tuple(STEPS[int(e)] for e in indices)


def format_ascii(indices):
    """ASCII arrow form of a loop given by step indices: runs of forward (``->``) and backward (``<-``) links.

    >>> format_ascii(encode_steps([("2", 1), ("1", 1), ("3", 1), ("2'", -1), ("1'", -1), ("3'", -1)]))
    "->213 <-2'1'3'"
    """
    parts = []
    previous = 0
    for e in indices:
        link, sign = STEPS[int(e)]
        if sign != previous:
            parts.append(("->" if sign > 0 else "<-"))
            previous = sign
        parts[-1] += link
    return " ".join(parts)


def is_cyclic_nonbacktracking(indices):
    """True when the step indices join up, close, and never retrace the previous step (cyclically)."""
    n = len(indices)
    if n == 0:
        return False
    for k in range(n):
        e, f = indices[k], indices[(k + 1) % n]
        if STEP_TO[e] != STEP_FROM[f] or f == e ^ 1:
            return False
    return True


def link_counts(indices):
    """Net signed traversals n_l of each link (vector over :data:`LINKS`)."""
    n = np.zeros(6, dtype=np.int64)
    for e in indices:
        n[STEP_LINK[e]] += STEP_SIGN[e]
    return n


def first_order_matrix(indices):
    """Integer matrix M[a, b]: coefficient of Ldot_a L_b in the first-order Delta t, start-anchored.

    Delta t = sum_l n_l L_l + T0 sum_l n_l Ldot_l + sum_ab M[a, b] Ldot_a L_b + O(L Ldot^2, L^2 Lddot),
    T0 the time of the start event (see the module docstring).
    """
    n = np.zeros(6, dtype=np.int64)
    m = np.zeros((6, 6), dtype=np.int64)
    for e in indices:
        a, s = STEP_LINK[e], int(STEP_SIGN[e])
        m[a, :] += s * n
        if s > 0:
            m[a, a] += 1
        n[a] += s
    return m


def levels_of(indices):
    """Closure levels of a loop given by step indices: dict level name -> bool (integer fast path)."""
    indices = tuple(int(e) for e in indices)
    spatial = len(indices) > 0 and all(
        STEP_TO[indices[k]] == STEP_FROM[indices[(k + 1) % len(indices)]] for k in range(len(indices))
    )
    n = link_counts(indices)
    m = first_order_matrix(indices)
    l3 = spatial and not (FOLD @ n).any()
    l6 = spatial and not n.any()
    ldot3 = l6 and not (FOLD @ m @ FOLD.T).any()
    ldot6 = l6 and not m.any()
    return {"spatial": bool(spatial), "L3": bool(l3), "L6": bool(l6), "Ldot3": bool(ldot3), "Ldot6": bool(ldot6)}


def check_level(level):
    """Return ``level`` if it names a closure level (case-insensitive), else raise InputError."""
    for name in LEVELS:
        if str(level).lower() == name.lower():
            return name
    raise InputError(f"unknown closure level {level!r}; levels are {', '.join(LEVELS)}")


def check_links(n_links):
    """Return ``n_links`` as an int if it is an allowed loop length (2..24), else raise InputError."""
    try:
        value = int(n_links)
    except (TypeError, ValueError):
        value = None
    if value is None or value != n_links or not 1 <= value <= MAX_LINKS:
        raise InputError(f"number of links {n_links!r} must be an integer from 1 to {MAX_LINKS}")
    return value


# --------------------------------------------------------------------------------------------------
# half-walks and the meet-in-the-middle join


@lru_cache(maxsize=4)
def _half_walks(h):
    """All non-backtracking walks of h steps: steps (N, h) int8, n (N, 6) int16, M (N, 6, 6) int16.

    N = 12 * 3**(h - 1).  Built by extension, tracking n and M incrementally (M[l, :] += s n_prev,
    M[l, l] += 1 for a forward step).
    """
    if h < 1:
        raise InputError(f"half-walk length {h} must be at least 1")
    steps = np.arange(12, dtype=np.int8)[:, None]
    n = np.zeros((12, 6), dtype=np.int16)
    m = np.zeros((12, 6, 6), dtype=np.int16)
    rows = np.arange(12)
    n[rows, STEP_LINK] = STEP_SIGN
    m[rows, STEP_LINK, STEP_LINK] = (STEP_SIGN > 0).astype(np.int16)
    successors = np.array([np.flatnonzero(transfer_matrix()[e]) for e in range(12)], dtype=np.int8)  # (12, 3)
    for _ in range(h - 1):
        last = steps[:, -1].astype(np.intp)
        nxt = successors[last].reshape(-1)  # (3N,)
        parent = np.repeat(np.arange(len(steps)), 3)
        steps = np.concatenate([steps[parent], nxt[:, None]], axis=1)
        n_prev = n[parent]
        m = m[parent]
        link = STEP_LINK[nxt].astype(np.intp)
        sign = STEP_SIGN[nxt].astype(np.int16)
        idx = np.arange(len(nxt))
        m[idx, link, :] += sign[:, None] * n_prev
        m[idx, link, link] += (sign > 0).astype(np.int16)
        n = n_prev
        n[idx, link] += sign
    for arr in (steps, n, m):
        arr.setflags(write=False)
    return steps, n, m


def _available_half_walks(h, available):
    """:func:`_half_walks` restricted to the walks whose steps all use ``available`` links."""
    steps, n, m = _half_walks(h)
    if available is None:
        return steps, n, m
    keep = allowed_steps(available)[steps.astype(np.intp)].all(axis=1)
    return steps[keep], n[keep], m[keep]


def _level_keys(level, n, m):
    """Own key and complement key (rows of ints) of half-walks at ``level`` (not spatial)."""
    if level == "L3":
        own = n.astype(np.int32) @ FOLD.T.astype(np.int32)
        return own, -own
    own_n = n.astype(np.int32)
    if level == "L6":
        return own_n, -own_n
    if level == "Ldot3":
        fold = FOLD.astype(np.int32)
        f = np.einsum("ia,nab,jb->nij", fold, m.astype(np.int32), fold, optimize=True)
        pn = own_n @ fold.T
        comp = np.einsum("ni,nj->nij", pn, pn) - f
        own = np.concatenate([own_n, f.reshape(len(f), -1)], axis=1)
        return own, np.concatenate([-own_n, comp.reshape(len(f), -1)], axis=1)
    if level == "Ldot6":
        mm = m.astype(np.int32)
        comp = np.einsum("na,nb->nab", own_n, own_n) - mm
        own = np.concatenate([own_n, mm.reshape(len(mm), -1)], axis=1)
        return own, np.concatenate([-own_n, comp.reshape(len(mm), -1)], axis=1)
    raise InputError(f"no half-walk key for level {level!r}")


def _group_ids(own, comp):
    """Integer group ids of the rows of ``own`` and ``comp`` in one shared space (exact)."""
    both = np.concatenate([own, comp], axis=0).astype(np.int32, copy=False)
    lo = both.min(axis=0).astype(np.int64)
    span = both.max(axis=0).astype(np.int64) - lo + 1
    bits = np.ceil(np.log2(np.maximum(span, 1))).astype(int)
    if bits.sum() <= 62:
        packed = np.zeros(len(both), dtype=np.int64)
        for col, b in enumerate(bits):
            packed = (packed << int(b)) | (both[:, col].astype(np.int64) - lo[col])
        _, ids = np.unique(packed, return_inverse=True)
    else:
        narrow = (both - lo.astype(np.int32)).astype(np.uint8 if span.max() <= 256 else np.uint16)
        del both
        narrow = np.ascontiguousarray(narrow)
        view = narrow.view(np.dtype((np.void, narrow.dtype.itemsize * narrow.shape[1]))).ravel()
        _, ids = np.unique(view, return_inverse=True)
    ids = ids.ravel()
    return ids[: len(own)], ids[len(own):]


def _junction_columns(steps):
    """Per half-walk: start sat, end sat (coded 12..14), first step, last step, and their retraces."""
    first = steps[:, 0].astype(np.int32)
    last = steps[:, -1].astype(np.int32)
    start = STEP_FROM[first].astype(np.int32) + 11
    end = STEP_TO[last].astype(np.int32) + 11
    return start, end, first, last, first ^ 1, last ^ 1


def _join_count(own, comp, steps):
    """Number of ordered pairs (A, B) of half-walks closing into a rooted non-backtracking loop."""
    start, end, first, last, rfirst, rlast = _junction_columns(steps)
    total = 0
    # inclusion-exclusion over the junctions A.last -> B.first (X) and B.last -> A.first (Y)
    for sign, b_cols, a_cols in (
        (+1, (start, end), (end, start)),
        (-1, (first, end), (rlast, start)),
        (-1, (start, last), (end, rfirst)),
        (+1, (first, last), (rlast, rfirst)),
    ):
        key_b = np.column_stack(b_cols + (own,))
        key_a = np.column_stack(a_cols + (comp,))
        ids_b, ids_a = _group_ids(key_b, key_a)
        size = int(max(ids_b.max(), ids_a.max())) + 1
        cnt_b = np.bincount(ids_b, minlength=size).astype(np.int64)
        cnt_a = np.bincount(ids_a, minlength=size).astype(np.int64)
        total += sign * int(np.dot(cnt_a, cnt_b))
    return total


def rooted_count(d, level, available=None):
    """N(d): number of rooted loops of d links (marked start step and direction) closed at ``level``,
    using only the ``available`` links (default all six).

    Spatial: tr(B^d).  Other levels: meet-in-the-middle join of half-walks (zero for odd d, since
    every L3-closed loop has an even number of steps).
    """
    return _rooted_count(int(d), check_level(level), _key(available))


@lru_cache(maxsize=512)
def _rooted_count(d, level, available):
    if d < 1:
        return 0
    if level == "spatial":
        ok = allowed_steps(available).astype(np.int64)
        matrix = transfer_matrix() * ok[:, None] * ok[None, :]
        power = np.linalg.matrix_power(matrix.astype(object), d)
        return int(sum(power[i, i] for i in range(12)))
    if d % 2:
        return 0
    steps, n, m = _available_half_walks(d // 2, available)
    own, comp = _level_keys(level, n, m)
    return _join_count(own, comp, steps)


def _divisors(n):
    return [d for d in range(1, n + 1) if n % d == 0]


def _phi(k):
    return sum(1 for j in range(1, k + 1) if math.gcd(j, k) == 1)


def count_loops(n_links, levels=LEVELS, available=None):
    """Number of loops of ``n_links`` links closed at each level (counting convention in the module doc),
    using only the ``available`` links (default all six; :mod:`tdialgebra.algebra.available`).

    Burnside over the dihedral group: count = sum_{d | n} phi(n/d) N(d) / (2n).

    >>> count_loops(4)["spatial"], count_loops(16)["Ldot3"]
    (9, 174)
    """
    n_links = check_links(n_links)
    key = _key(available)
    result = {}
    for level in levels:
        level = check_level(level)
        total = sum(_phi(n_links // d) * _rooted_count(d, level, key) for d in _divisors(n_links))
        if total % (2 * n_links):
            raise ArithmeticError(f"Burnside sum {total} for {n_links} links at {level} not divisible by {2 * n_links}")
        result[level] = total // (2 * n_links)
    return result


# --------------------------------------------------------------------------------------------------
# canonical forms and listing


def canonical_indices(indices):
    """Canonical representative of a loop: the smallest (lexicographic) rotation of it or its reversal.

    >>> canonical_indices((2, 4, 0)) == canonical_indices((5, 3, 1))  # a loop and its reversal
    True
    """
    return tuple(int(x) for x in canonical_rows(np.asarray([indices], dtype=np.int8))[0])


def canonical_rows(rows):
    """Vectorised :func:`canonical_indices` over an (N, n) array of step indices."""
    rows = np.asarray(rows, dtype=np.int8)
    count, n = rows.shape
    if count == 0:
        return rows.copy()
    shift = (np.arange(n)[None, :] + np.arange(n)[:, None]) % n  # (n rotations, n)
    reverse = rows[:, ::-1] ^ 1
    variants = np.concatenate([rows[:, shift], reverse[:, shift]], axis=1)  # (N, 2n, n)
    alive = np.ones(variants.shape[:2], dtype=bool)
    big = np.int8(127)
    for p in range(n):
        col = np.where(alive, variants[:, :, p], big)
        best = col.min(axis=1)
        alive &= col == best[:, None]
    pick = alive.argmax(axis=1)
    return variants[np.arange(count), pick]


def relabel_rows(rows, sym):
    """Apply a satellite relabelling (a :class:`orbits.links.Symmetry`) to rows of step indices."""
    table = np.array([STEP_INDEX[(sym.link(link), sign)] for link, sign in STEPS], dtype=np.int8)
    return table[np.asarray(rows, dtype=np.intp)]


def list_loops(n_links, level="Ldot3", available=None):
    """All loops of ``n_links`` links closed at ``level``, as canonical step-index rows (sorted, unique),
    using only the ``available`` links (default all six).

    Meet in the middle: matched half-walk pairs are built explicitly, so this is for levels and lengths
    whose rooted count is moderate (Ldot levels up to 20 links; anything up to 12 links).

    >>> list_loops(12).shape
    (12, 12)
    """
    n_links = check_links(n_links)
    level = check_level(level)
    if n_links % 2:
        if level != "spatial":
            return np.zeros((0, n_links), dtype=np.int8)
        raise InputError("listing spatial loops of odd length is not supported; use count_loops")
    if level == "spatial":
        raise InputError("listing spatial loops is not supported (too many); use count_loops")
    h = n_links // 2
    steps, n, m = _available_half_walks(h, _key(available))
    if len(steps) == 0:
        return np.zeros((0, n_links), dtype=np.int8)
    own, comp = _level_keys(level, n, m)
    start, end, _, _, _, _ = _junction_columns(steps)
    ids_b, ids_a = _group_ids(np.column_stack((start, end, own)), np.column_stack((end, start, comp)))
    order_b = np.argsort(ids_b, kind="stable")
    sorted_b = ids_b[order_b]
    lo = np.searchsorted(sorted_b, ids_a, side="left")
    hi = np.searchsorted(sorted_b, ids_a, side="right")
    sizes = hi - lo
    expected = int(sizes.sum())
    if expected > 50_000_000:
        raise InputError(f"{n_links} links at {level}: {expected} matched pairs is too many to list; use count_loops")
    a_idx = np.repeat(np.arange(len(ids_a)), sizes)
    offsets = np.arange(expected) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    b_idx = order_b[np.repeat(lo, sizes) + offsets]
    a_steps, b_steps = steps[a_idx], steps[b_idx]
    ok = (b_steps[:, 0] != (a_steps[:, -1] ^ 1)) & (a_steps[:, 0] != (b_steps[:, -1] ^ 1))
    loops = np.concatenate([a_steps[ok], b_steps[ok]], axis=1)
    canon = canonical_rows(loops)
    if len(canon) == 0:
        return canon
    return np.unique(canon, axis=0)


def enumerate_loops(n_links, level="Ldot3", available=None):
    """All loops of ``n_links`` links closed at ``level``, as :class:`~tdialgebra.algebra.loops.Loop` objects.

    Parameters
    ----------
    n_links : int
        Loop length, even, 2..24 (:data:`MAX_LINKS`).
    level : str
        A closure level of :data:`~tdialgebra.algebra.closure.LEVELS` above "spatial" (default "Ldot3",
        the second generation).
    available : sequence of str, optional
        The links left (default all six; :func:`tdialgebra.algebra.available.available_links`).

    Returns
    -------
    list of Loop
        One canonical representative per loop (rotations and reversal identified), in the order of
        :func:`list_loops`; relabellings of the satellites are distinct loops (module docstring).

    Examples
    --------
    The twelve 12-link loops closed at Ldot3, one of them:

    >>> loops = enumerate_loops(12)
    >>> len(loops), loops[0].n_links
    (12, 12)
    """
    return [Loop.from_steps(decode_steps(row)) for row in list_loops(n_links, level, available)]


def enumerate_summary(links=range(2, 17, 2), levels=LEVELS, available=None):
    """Counts for several loop lengths ``links``: dict n -> dict level -> count (over the ``available`` links)."""
    return {int(n): count_loops(n, levels, available) for n in links}


def symmetry_images(rows):
    """Canonical rows of every relabelling of ``rows`` (list over :data:`orbits.links.SYMMETRIES`)."""
    return [canonical_rows(relabel_rows(rows, sym)) for sym in SYMMETRIES]
