"""Exhaustive loop enumeration: published counts, brute force, two counting methods, symmetry, sympy."""


import numpy as np
import pytest
import sympy as sp

from orbits.base.errors import InputError
from orbits.links import LINKS
from tdialgebra.algebra import enumerate as en
from tdialgebra.cli import main


def test_published_second_generation_counts():
    # Muratore, Vetrugno & Vitale 2020, CQG 37, 185019: 12 loops of 12 links, 174 of 16 links
    assert en.count_loops(12, ["Ldot3"])["Ldot3"] == 12
    assert en.count_loops(16, ["Ldot3"])["Ldot3"] == 174


def _brute_force(n_links):
    """Every cyclic non-backtracking step sequence of n_links steps, by depth-first search."""
    found = set()
    succ = [np.flatnonzero(en.transfer_matrix()[e]).tolist() for e in range(12)]

    def extend(seq):
        if len(seq) == n_links:
            if en.is_cyclic_nonbacktracking(seq):
                found.add(en.canonical_indices(seq))
            return
        for f in succ[seq[-1]]:
            extend(seq + [f])

    for e in range(12):
        extend([e])
    return found


@pytest.mark.parametrize("n_links", [2, 3, 4, 5, 6, 7, 8])
def test_counts_match_brute_force(n_links):
    loops = _brute_force(n_links)
    expected = {level: 0 for level in en.LEVELS}
    for loop in loops:
        for level, ok in en.levels_of(loop).items():
            expected[level] += ok
    assert en.count_loops(n_links) == expected


@pytest.mark.parametrize("n_links,level", [(8, "L6"), (10, "L3"), (12, "Ldot3"), (14, "Ldot3"), (16, "Ldot6")])
def test_listing_agrees_with_burnside(n_links, level):
    rows = en.list_loops(n_links, level)
    assert len(rows) == en.count_loops(n_links, [level])[level]
    for row in rows[:50]:
        assert en.is_cyclic_nonbacktracking(row)
        assert en.levels_of(row)[level]


def test_join_matches_trace_for_spatial_rooted_counts():
    for d in (2, 4, 6, 8):
        steps, _, _ = en._half_walks(d // 2)
        zero = np.zeros((len(steps), 1), dtype=np.int32)
        assert en._join_count(zero, zero, steps) == en.rooted_count(d, "spatial")


@pytest.mark.parametrize("level", ["L6", "Ldot3", "Ldot6"])
def test_enumerated_set_maps_onto_itself_under_relabelling(level):
    n_links = 10 if level == "L6" else 16
    rows = en.list_loops(n_links, level)
    original = {tuple(r) for r in rows.tolist()}
    for image in en.symmetry_images(rows):
        assert {tuple(r) for r in image.tolist()} == original


def test_canonical_keys_unique_and_idempotent():
    rows = en.list_loops(16, "Ldot3")
    assert len({tuple(r) for r in rows.tolist()}) == len(rows)
    again = en.canonical_rows(rows)
    assert np.array_equal(again, rows)
    # every rotation and the reversal map to the same key
    row = rows[7]
    for k in range(16):
        assert en.canonical_indices(np.roll(row, k)) == tuple(row)
    assert en.canonical_indices(row[::-1] ^ 1) == tuple(row)


def _sympy_delta_t(steps):
    """Delta t to first order in Ldot by solving the event times exactly for L_l(t) = L_l + eps Ldot_l t."""
    eps, t0 = sp.symbols("eps t0")
    L = {l: sp.Symbol(f"L{l}") for l in LINKS}
    Ld = {l: sp.Symbol(f"Ld{l}") for l in LINKS}
    t = t0
    for link, sign in steps:
        if sign > 0:  # T_k = T_{k-1} + L(T_k), reception at the later event
            t = (t + L[link]) / (1 - eps * Ld[link])
        else:  # T_k = T_{k-1} - L(T_{k-1}), reception at the earlier event
            t = t - (L[link] + eps * Ld[link] * t)
    series = sp.series(t - t0, eps, 0, 2).removeO()
    return sp.expand(series.subs(eps, 1)), L, Ld, t0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_first_order_matrix_matches_sympy(seed):
    rng = np.random.default_rng(seed)
    succ = [np.flatnonzero(en.transfer_matrix()[e]).tolist() for e in range(12)]
    seq = [int(rng.integers(12))]
    for _ in range(7):
        seq.append(int(rng.choice(succ[seq[-1]])))
    steps = en.decode_steps(seq)
    dt, L, Ld, t0 = _sympy_delta_t(steps)
    n = en.link_counts(seq)
    m = en.first_order_matrix(seq)
    model = sum(int(n[i]) * (L[a] + t0 * Ld[a]) for i, a in enumerate(LINKS))
    model += sum(int(m[i, j]) * Ld[a] * L[b] for i, a in enumerate(LINKS) for j, b in enumerate(LINKS))
    assert sp.expand(dt - model) == 0


def test_levels_of_known_loops():
    alpha = en.encode_steps([("2", 1), ("1", 1), ("3", 1), ("2'", -1), ("1'", -1), ("3'", -1)])
    assert en.levels_of(alpha) == {"spatial": True, "L3": True, "L6": False, "Ldot3": False, "Ldot6": False}
    # X16-1 of the paper is Ldot-closed for six links (docs/design.md)
    x = [("3'", 1), ("3", 1), ("2", 1), ("2'", 1)]
    back = [("2'", -1), ("2", -1), ("3", -1), ("3'", -1)]
    x2 = [("2", 1), ("2'", 1), ("3'", 1), ("3", 1)]
    back2 = [("3", -1), ("3'", -1), ("2'", -1), ("2", -1)]
    x16 = en.encode_steps(x + x2 + back2 + back)
    assert all(en.levels_of(x16).values())


def test_bad_input():
    with pytest.raises(InputError, match="level"):
        en.count_loops(8, ["ldot9"])
    with pytest.raises(InputError, match="links"):
        en.count_loops(26)
    with pytest.raises(InputError):
        en.encode_steps([("4", 1)])


def test_cli_enumerate(capsys):
    assert main(["enumerate", "--links", "12", "--level", "ldot3"]) == 0
    out = capsys.readouterr().out
    assert "no immediate backtracking" in out and "12 loops of 12 links" in out
    assert main(["enumerate", "--links", "16", "--json"]) == 0
    import json

    data = json.loads(capsys.readouterr().out)
    assert data["counts"]["16"]["Ldot3"] == 174 and "convention" in data
    assert main(["enumerate", "--links", "x"]) == 2
