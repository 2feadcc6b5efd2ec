"""Laser locking and the frequency plan: which of the six lasers follows which, and at what offset.

Six lasers, one per optical bench (MOSA) ``ij``: on satellite S_i, facing S_j (LISA Instrument's and PyTDI's
names; this project's links map to them through :data:`orbits.links.LINK_OF_LISA`). On each bench the laser is
either free (locked to its reference cavity), or offset-phase-locked to the *adjacent* laser (the other bench of
the same satellite, through the reference interferometer) or to the *distant* laser (the beam received from
S_j, through the inter-spacecraft interferometer). The locking beatnote of a locked laser is held at the
frequency plan's value f_ij (Bayle's thesis 2019, Sec. 3.2; Heinzel et al. 2018, the LISA frequency plan;
LISA Instrument 2.3, ``instru_locking.py``).

The named configurations are LISA Instrument's: topologies ``N1`` .. ``N6`` written with ``12`` as the primary
(free) laser, any other primary obtained by relabelling the benches with the constellation's symmetries
(``N1-12`` ... ``N6-21``), ``six`` (six free lasers) and ``three`` (one free laser per satellite, its neighbour
locked to it). :func:`lock_types` returns ``{mosa: "cavity" | "adjacent" | "distant"}``; :func:`lock_order` the
order in which the lasers can be computed (each after the one it follows); :func:`distant_depth` the number of
inter-spacecraft hops between a laser and the free one (a chunk's halo grows with it).
"""

import re

from orbits.base.errors import InputError

#: The benches in LISA Instrument's file order.
MOSAS = ("12", "23", "31", "13", "32", "21")
#: satellite carrying bench ij (i)
SAT = {m: m[0] for m in MOSAS}
#: the other bench on the same satellite (ij -> ik)
ADJACENT = {"12": "13", "13": "12", "23": "21", "21": "23", "31": "32", "32": "31"}
#: the bench at the far end of the link (ij -> ji)
DISTANT = {m: m[::-1] for m in MOSAS}
LOCK_KINDS = ("cavity", "adjacent", "distant")

#: The six topologies with 12 as primary laser (LISA Instrument 2.3, ``LOCK_TOPOLOGIES``; Bayle's thesis,
#: Table 3.1). Each bench's lock kind.
TOPOLOGIES = {
    "N1": {"12": "cavity", "23": "adjacent", "31": "distant", "13": "adjacent", "32": "adjacent", "21": "distant"},
    "N2": {"12": "cavity", "23": "adjacent", "31": "distant", "13": "adjacent", "32": "distant", "21": "distant"},
    "N3": {"12": "cavity", "23": "adjacent", "31": "adjacent", "13": "adjacent", "32": "distant", "21": "distant"},
    "N4": {"12": "cavity", "23": "distant", "31": "distant", "13": "adjacent", "32": "adjacent", "21": "distant"},
    "N5": {"12": "cavity", "23": "distant", "31": "distant", "13": "adjacent", "32": "adjacent", "21": "adjacent"},
    "N6": {"12": "cavity", "23": "adjacent", "31": "adjacent", "13": "distant", "32": "distant", "21": "distant"},
}

#: Relabellings taking primary 12 to each primary: bench m of the new configuration plays the role of bench
#: ``CYCLES[primary][m]`` of the 12-primary one (the three rotations and three reflections of the triangle).
CYCLES = {
    "12": {"12": "12", "23": "23", "31": "31", "13": "13", "32": "32", "21": "21"},
    "21": {"12": "21", "23": "13", "31": "32", "13": "23", "32": "31", "21": "12"},
    "31": {"12": "23", "23": "31", "31": "12", "13": "21", "32": "13", "21": "32"},
    "32": {"12": "32", "23": "21", "31": "13", "13": "31", "32": "12", "21": "23"},
    "23": {"12": "31", "23": "12", "31": "23", "13": "32", "32": "21", "21": "13"},
    "13": {"12": "13", "23": "32", "31": "21", "13": "12", "32": "23", "21": "31"},
}

SIX = {m: "cavity" for m in MOSAS}
THREE = {"12": "cavity", "13": "adjacent", "23": "cavity", "21": "adjacent", "31": "cavity", "32": "adjacent"}

#: LISA Instrument 2.3's static frequency plan (``LOCKING_BEATNOTES_HZ``) [Hz]: the locking beatnote of each
#: locked bench (sign: the beatnote the lock holds, local minus the beam it follows, as LISA Instrument's).
LISA_FPLAN_HZ = {"12": 8e6, "23": 9e6, "31": 10e6, "13": -8.2e6, "32": -8.5e6, "21": -8.7e6}
#: LISA Instrument 2.3's offsets of the free lasers from the central frequency [Hz] (``OFFSET_FREQS``).
LISA_OFFSET_FREQS_HZ = {"12": 0.0, "23": 11e6, "31": 7.5e6, "13": 16e6, "32": -12e6, "21": -7e6}

_NAMED = re.compile(r"^(N[1-6])-(12|23|31|13|32|21)$")


def lock_types(lock):
    """``{mosa: kind}`` of a named configuration (``"N1-12"`` .. ``"N6-21"``, ``"six"``, ``"three"``) or of a
    dict giving each of the six benches ``"cavity"``, ``"adjacent"`` or ``"distant"``.

    >>> lock_types("N1-12")["21"]
    'distant'
    >>> sorted(set(lock_types("six").values()))
    ['cavity']
    """
    if isinstance(lock, dict):
        if set(lock) != set(MOSAS) or not set(lock.values()) <= set(LOCK_KINDS):
            raise InputError(f"lock = {lock!r}; allowed: a dict of the six benches {MOSAS} to one of {LOCK_KINDS}")
        kinds = dict(lock)
    elif lock == "six":
        kinds = dict(SIX)
    elif lock == "three":
        kinds = dict(THREE)
    else:
        match = _NAMED.match(str(lock))
        if not match:
            raise InputError(f"lock = {lock!r}; allowed: N1-12 .. N6-21 (topology N1..N6, primary bench 12, 23, 31, "
                             "13, 32 or 21), six, three, or a dict of the six benches")
        topology, primary = match.group(1), match.group(2)
        kinds = {m: TOPOLOGIES[topology][CYCLES[primary][m]] for m in MOSAS}
    lock_order(kinds)  # refuses cycles
    return kinds


def lock_config_name(lock):
    """The metadata's ``lock_config``: the name for ``N*-**`` configurations, None otherwise (LISA Instrument)."""
    return lock if isinstance(lock, str) and _NAMED.match(lock) else None


def followed(kinds, mosa):
    """The bench whose laser ``mosa`` follows (None for a free laser)."""
    kind = kinds[mosa]
    return None if kind == "cavity" else ADJACENT[mosa] if kind == "adjacent" else DISTANT[mosa]


def lock_order(kinds):
    """The benches in an order where each comes after the laser it follows (breadth first from the free ones,
    LISA Instrument's order). Raises InputError on a configuration with no free laser or with a cycle."""
    done, order = set(), []
    while len(order) < len(MOSAS):
        ready = [m for m in MOSAS if m not in done and (followed(kinds, m) is None or followed(kinds, m) in done)]
        if not ready:
            rest = [m for m in MOSAS if m not in done]
            raise InputError(f"lock = {kinds!r}: the lasers of benches {rest} follow each other in a cycle; "
                             "at least one laser of every chain must be locked to its cavity")
        for m in ready:
            done.add(m)
            order.append(m)
    return order


def distant_depth(kinds):
    """The largest number of inter-spacecraft (distant) locks between any laser and its free laser."""
    depth = {}
    for m in lock_order(kinds):
        up = followed(kinds, m)
        depth[m] = 0 if up is None else depth[up] + (kinds[m] == "distant")
    return max(depth.values())
