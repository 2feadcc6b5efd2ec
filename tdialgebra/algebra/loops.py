"""Loops: closed photon paths through the constellation, the geometric form of a TDI combination.

A loop is a start satellite and a sequence of steps ``(link, sign)``: sign +1 traverses the link from
sender to receiver (time increases by the light time), -1 from receiver to sender (time decreases).
Consecutive steps join at a satellite and the last step returns to the start (DESIGN.md, "Loops";
Zhou et al. 2021, Sec. IV B; Vallisneri, PRD 72, 042003, 2005 for the geometric picture).

Events are numbered 0..n for a loop of n steps: step k (1-based) leads from event k-1 to event k;
events 0 and n are at the start satellite. The paper's arrow notation reads ``->abc`` as forward steps
a, b, c and ``<-def`` as backward steps d, e, f, left to right; square brackets are splice marks kept
for display only (they take no part in equality, hashing or the canonical key).

>>> alpha = Loop.parse("->213 <-2'1'3'")
>>> alpha.start, alpha.events, alpha.n_beams
(1, (1, 3, 2, 1, 3, 2, 1), 2)
>>> str(alpha.splice(alpha.reversed().rotate(0), 3))
"->213[3'1'2' <-312]2'1'3'"
"""

from dataclasses import dataclass, field

from orbits.base.errors import LoopError, ParseError
from orbits.links import (
    LINK_ENDS,
    LINK_INDEX,
    LINKS,
    SYMMETRIES,
    check_satellite,
    normalize_link,
)
from orbits.links import symmetry as _symmetry


class LoopParseError(ParseError, LoopError):
    """An arrow-notation string whose steps do not form a closed loop (both a ParseError and a LoopError)."""


#: Longest loop accepted (steps): the symbolic closure and residual cost grows as n^2 (about 4 s at 1024
#: steps), while TDI loops have at most a few dozen; a longer string is refused before any work.
MAX_LOOP_LINKS = 1024

_FORWARD_ARROWS = ("->", "\u2192", "\u27f6")  # ->, rightwards arrow, long rightwards arrow
_BACKWARD_ARROWS = ("<-", "\u2190", "\u27f5")
_PRIMES = ("'", "\u2032", "\u2019")


def _step_from(link, sign):
    """Satellite where a step (link, sign) begins."""
    a, b = LINK_ENDS[link]
    return a if sign > 0 else b


def _step_to(link, sign):
    """Satellite where a step (link, sign) ends."""
    a, b = LINK_ENDS[link]
    return b if sign > 0 else a


def _normalize_steps(steps):
    out = []
    try:
        items = list(steps)
    except TypeError:
        raise LoopError(f"steps must be a sequence of (link, sign) pairs, got {steps!r}") from None
    for k, item in enumerate(items, start=1):
        try:
            link, sign = item
        except (TypeError, ValueError):
            raise LoopError(f"step {k} is {item!r}; each step is a pair (link, +1 or -1)") from None
        link = normalize_link(link)
        if isinstance(sign, bool) or sign not in (1, -1):
            raise LoopError(f"step {k} (link {link}) has sign {sign!r}; the sign is +1 (forward) or -1 (backward)")
        out.append((link, int(sign)))
    return tuple(out)


def walk(start, steps, closed=True):
    """Satellites visited by the path ``start, steps``: a tuple of n+1 satellites, one per event.

    Raises :class:`LoopError` naming the first step that does not join, or (``closed=True``) a path that
    does not return to ``start``.

    >>> walk(1, [("2", 1), ("1", 1), ("3", 1)])
    (1, 3, 2, 1)
    """
    at = check_satellite(start)
    events = [at]
    for k, (link, sign) in enumerate(steps, start=1):
        begin = _step_from(link, sign)
        if begin != at:
            raise LoopError(
                f"step {k} (link {link}{'' if sign > 0 else ', backward'}) starts at S{begin} "
                f"but the path is at S{at}"
            )
        at = _step_to(link, sign)
        events.append(at)
    if closed and at != events[0]:
        raise LoopError(f"the path ends at S{at} but started at S{events[0]}; a loop must return to its start")
    return tuple(events)


@dataclass(frozen=True)
class Loop:
    """An immutable closed photon path: ``start`` satellite and ``steps`` ((link, +1|-1), ...).

    ``marks`` (optional, display only) are splice brackets as ``((position, "[" or "]"), ...)``, a mark at
    position p standing between steps p and p+1 (0-based: before step index p).

    >>> Loop(1, (("2", 1), ("1", 1), ("3", 1), ("2'", -1), ("1'", -1), ("3'", -1))).n_links
    6
    """

    start: int
    steps: tuple
    marks: tuple = field(default=(), compare=False)

    def __post_init__(self):
        steps = _normalize_steps(self.steps)
        if not steps:
            raise LoopError("a loop needs at least one step")
        if len(steps) > MAX_LOOP_LINKS:
            raise LoopError(f"a loop of {len(steps)} steps; allowed: at most {MAX_LOOP_LINKS}")
        start = check_satellite(self.start)
        events = walk(start, steps)
        marks = tuple((int(p), str(c)) for p, c in self.marks)
        for p, c in marks:
            if c not in "[]" or len(c) != 1 or not 0 <= p <= len(steps):
                raise LoopError(f"splice mark {(p, c)!r} must be '[' or ']' at a position 0..{len(steps)}")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "steps", steps)
        object.__setattr__(self, "marks", marks)
        object.__setattr__(self, "_events", events)

    # -- construction ---------------------------------------------------------------------------------
    @classmethod
    def from_steps(cls, steps, marks=()):
        """A loop whose start is where its first step begins."""
        steps = _normalize_steps(steps)
        if not steps:
            raise LoopError("a loop needs at least one step")
        return cls(_step_from(*steps[0]), steps, marks)

    @classmethod
    def parse(cls, text):
        """Read the paper's arrow notation, e.g. ``"->213[3'1'2' <-312]2'1'3'"``.

        Arrows ``->``/``<-`` (or the Unicode arrows), links 1..3 each with an optional prime (``'`` or the
        prime sign), square brackets kept as splice marks; spaces and ``~`` are ignored. The start
        satellite is where the first step begins. Raises :class:`ParseError` with the position; so do an
        arrow with no link after it, unbalanced or empty splice brackets, and more than
        :data:`MAX_LOOP_LINKS` steps.

        >>> Loop.parse("\u219221[1'2' \u2190312 \u21923']3 \u21902'1'3'").n_links
        12
        """
        if not isinstance(text, str):
            raise ParseError(f"a loop must be given as a string, got {type(text).__name__}")
        steps, positions, marks = [], [], []
        sign = 0
        arrow_at = None  # position of an arrow not yet followed by a link
        opened = []  # positions of '[' not yet closed, with the step count at each
        i, n = 0, len(text)
        while i < n:
            ch = text[i]
            if ch.isspace() or ch == "~":
                i += 1
                continue
            arrow = next((a for a in _FORWARD_ARROWS if text.startswith(a, i)), None)
            back = None if arrow else next((a for a in _BACKWARD_ARROWS if text.startswith(a, i)), None)
            if arrow or back:
                if arrow_at is not None:
                    raise ParseError("an arrow with no link after it", text, arrow_at)
                sign = 1 if arrow else -1
                arrow_at = i
                i += len(arrow or back)
                continue
            if ch in "[]":
                if ch == "[":
                    opened.append((i, len(steps)))
                else:
                    if not opened:
                        raise ParseError("splice bracket ']' closes no '['", text, i)
                    at, count = opened.pop()
                    if count == len(steps):
                        raise ParseError("empty splice brackets '[]' (a splice mark encloses links)", text, at)
                marks.append((len(steps), ch))
                i += 1
                continue
            if ch in "123":
                if sign == 0:
                    raise ParseError("expected an arrow '->' or '<-' before the first link", text, i)
                link = ch
                j = i + 1
                if j < n and text[j] in _PRIMES:
                    link += "'"
                    j += 1
                steps.append((link, sign))
                positions.append(i)
                arrow_at = None
                if len(steps) > MAX_LOOP_LINKS:
                    raise ParseError(f"the loop has more than {MAX_LOOP_LINKS} steps", text, i)
                i = j
                continue
            if ch.isdigit():
                raise ParseError(f"no link {ch!r}; links are 1, 2, 3 with an optional prime", text, i)
            if ch in _PRIMES:
                raise ParseError("a prime must follow a link number 1, 2 or 3", text, i)
            raise ParseError(
                f"unexpected character {ch!r}; a loop is written with arrows '->', '<-', links 1, 2, 3, "
                "primes and brackets",
                text,
                i,
            )
        if arrow_at is not None and steps:
            raise ParseError("an arrow with no link after it", text, arrow_at)
        if opened:
            raise ParseError("splice bracket '[' is never closed", text, opened[-1][0])
        if not steps:
            raise ParseError("the loop has no steps", text, n)
        at = _step_from(*steps[0])
        for k, (link, s) in enumerate(steps, start=1):
            begin = _step_from(link, s)
            if begin != at:
                raise LoopParseError(
                    f"step {k} (link {link}{'' if s > 0 else ', backward'}) starts at S{begin} "
                    f"but the path is at S{at}",
                    text,
                    positions[k - 1],
                )
            at = _step_to(link, s)
        if at != _step_from(*steps[0]):
            raise LoopParseError(
                f"the path ends at S{at} but started at S{_step_from(*steps[0])}; a loop must return to its start",
                text,
                n,
            )
        return cls(_step_from(*steps[0]), tuple(steps), tuple(marks))

    # -- display --------------------------------------------------------------------------------------
    def __str__(self):
        """The ASCII arrow notation with the splice marks, e.g. ``->213[3'1'2' <-312]2'1'3'``."""
        opens, closes = {}, {}
        for p, c in self.marks:
            (opens if c == "[" else closes).setdefault(p, []).append(c)
        parts = []
        prev = 0
        n = len(self.steps)
        for k, (link, sign) in enumerate(self.steps):
            if sign != prev:
                parts.extend(closes.get(k, ()))
                if k:
                    parts.append(" ")
                parts.append("->" if sign > 0 else "<-")
                parts.extend(opens.get(k, ()))
            else:
                parts.extend(closes.get(k, ()))
                parts.extend(opens.get(k, ()))
            parts.append(link)
            prev = sign
        parts.extend(closes.get(n, ()))
        parts.extend(opens.get(n, ()))
        return "".join(parts)

    def __repr__(self):
        return f"Loop.parse({str(self)!r})"

    def unicode(self):
        """The arrow notation with Unicode arrows and prime signs."""
        return str(self).replace("->", "\u2192").replace("<-", "\u2190").replace("'", "\u2032")

    # -- properties -----------------------------------------------------------------------------------
    @property
    def events(self):
        """Satellite at each event 0..n (n+1 entries; the first and the last are the start)."""
        return self._events

    @property
    def n_links(self):
        """Number of steps (links traversed, counted with repetition)."""
        return len(self.steps)

    def __len__(self):
        return len(self.steps)

    @property
    def links_used(self):
        """The distinct directed links traversed, in the order of :data:`orbits.links.LINKS`."""
        used = {link for link, _ in self.steps}
        return tuple(link for link in LINKS if link in used)

    def missing_links(self, available):
        """The links this loop traverses that are not ``available`` (a loss; :mod:`tdialgebra.algebra.available`).

        >>> Loop.parse("->213 <-2'1'3'").missing_links(("1", "2", "3", "2'", "3'"))
        ("1'",)
        """
        from tdialgebra.algebra.available import check_available

        left = set(check_available(available))
        return tuple(link for link in self.links_used if link not in left)

    @property
    def signs(self):
        """The step signs (+1 forward, -1 backward)."""
        return tuple(s for _, s in self.steps)

    @property
    def n_beams(self):
        """Number of beams: maximal runs of same-sign steps, counted cyclically (the loop is a ring).

        The two interfering beams of a first-generation combination are the forward and the backward run
        (alpha: 2); the paper calls X16-1 a two-beam, X16-2/3 and U16 four-beam, P16 and E16 eight-beam
        interferometers (Sec. IV B). A loop whose steps all have one sign counts as one beam.
        """
        signs = self.signs
        changes = sum(1 for k in range(len(signs)) if signs[k] != signs[k - 1])
        return changes if changes else 1

    @property
    def count_vector(self):
        """Signed number of traversals of each link, in :data:`LINKS` order (zero for six-link L-closure)."""
        counts = [0] * 6
        for link, s in self.steps:
            counts[LINK_INDEX[link]] += s
        return tuple(counts)

    # -- operations -----------------------------------------------------------------------------------
    def rotate(self, k):
        """The same loop started at event ``k`` (0 <= k <= n; negative k counts from the end). Drops marks."""
        n = len(self.steps)
        if isinstance(k, bool) or not isinstance(k, int) or not -n <= k <= n:
            raise LoopError(f"event {k!r} out of range; this loop has events 0..{n}")
        k %= n
        if k == 0:
            return Loop(self.start, self.steps)
        return Loop(self._events[k], self.steps[k:] + self.steps[:k])

    def reversed(self):
        """The loop traversed the other way: steps in reverse order, every sign flipped (Delta t negated)."""
        n = len(self.steps)
        steps = tuple((link, -s) for link, s in reversed(self.steps))
        marks = tuple((n - p, "]" if c == "[" else "[") for p, c in reversed(self.marks))
        return Loop(self.start, steps, marks)

    def relabel(self, sym):
        """The loop with satellites relabelled by symmetry ``sym`` (a Symmetry, its name, or images of 1, 2, 3)."""
        sym = _symmetry(sym)
        return Loop(sym.satellite(self.start), tuple((sym.link(l), s) for l, s in self.steps), self.marks)

    def splice(self, other, k, other_event=None):
        """Insert loop ``other`` into this loop at event ``k`` (Zhou et al. 2021, Sec. IV B).

        ``other`` is first rotated to start at the satellite of event ``k``: at its event ``other_event``
        if given, else at its first event there. The result carries splice marks around the insertion.

        >>> a1 = Loop.parse("->213 <-2'1'3'")
        >>> str(a1.splice(Loop.parse("->3'1'2' <-312"), 3))
        "->213[3'1'2' <-312]2'1'3'"
        """
        if not isinstance(other, Loop):
            other = Loop.parse(other)
        n = len(self.steps)
        if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k <= n:
            raise LoopError(f"splice event {k!r} out of range; this loop has events 0..{n}")
        sat = self._events[k]
        if other_event is None:
            hits = [j for j, e in enumerate(other.events[:-1]) if e == sat]
            if not hits:
                raise LoopError(f"cannot splice {other} at event {k} (S{sat}): it never visits S{sat}")
            other_event = hits[0]
        elif other.events[other_event] != sat:
            raise LoopError(
                f"event {other_event} of {other} is at S{other.events[other_event]}, not at S{sat} (event {k})"
            )
        inner = other.rotate(other_event)
        m = len(inner.steps)
        marks = [(p, c) for p, c in self.marks if p <= k] + [(k, "[")]
        marks += [(k + m, "]")] + [(p + m, c) for p, c in self.marks if p > k]
        return Loop(self.start, self.steps[:k] + inner.steps + self.steps[k:], tuple(marks))

    def without_marks(self):
        """The same loop with no splice marks."""
        return Loop(self.start, self.steps) if self.marks else self

    # -- canonical form -------------------------------------------------------------------------------
    def variants(self, relabel=False):
        """All equivalent loops: every rotation of the loop and of its reversal (and of every relabelling)."""
        syms = SYMMETRIES if relabel else SYMMETRIES[:1]
        out = []
        for sym in syms:
            base = self.relabel(sym) if relabel else self
            for loop in (base, base.reversed()):
                out.extend(loop.rotate(k) for k in range(len(loop.steps)))
        return out

    def canonical(self, relabel=False):
        """The representative loop of :meth:`canonical_key`."""
        return Loop.parse(self.canonical_key(relabel))

    def canonical_key(self, relabel=False):
        """A string equal for loops that differ only by rotation and reversal (and relabelling if asked).

        It is the ASCII notation of the variant whose step sequence, encoded as (link index, sign index)
        pairs in :data:`LINKS` order with forward before backward, is the smallest.

        >>> Loop.parse("->213 <-2'1'3'").canonical_key() == Loop.parse("->3'1'2' <-312").canonical_key()
        True
        """
        codes = [(LINK_INDEX[l], 0 if s > 0 else 1) for l, s in self.steps]
        n = len(codes)
        perms = [tuple(range(6))]
        if relabel:
            perms = [tuple(LINK_INDEX[sym.link(l)] for l in LINKS) for sym in SYMMETRIES]
        best = None
        for perm in perms:
            forward = [perm[i] * 2 + s for i, s in codes]
            backward = [perm[i] * 2 + (1 - s) for i, s in reversed(codes)]
            for seq in (forward, backward):
                for k in range(n):
                    cand = tuple(seq[k:] + seq[:k])
                    if best is None or cand < best:
                        best = cand
        steps = tuple((LINKS[c // 2], 1 if c % 2 == 0 else -1) for c in best)
        return str(Loop.from_steps(steps))
