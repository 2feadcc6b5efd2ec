"""A lost link or arm (issue 26 item 3): generation, closure, enumeration and the catalog over a subset of links.

Independent truth: a brute-force search written here, apart from :mod:`tdialgebra.algebra.enumerate` (a depth-first
walk over every step sequence, the closure levels from their definition in DESIGN.md, "Closure levels", and a
canonical form by trying every rotation and the reversal), must give the generator's counts for every level. Anchors
from the literature: Muratore, Vetrugno & Vitale 2020 (CQG 37, 185019): 12 Ldot-closed loops of 12 links and 174 of
16 with all links; Dhurandhar, Nayak & Vinet 2010 (CQG 27, 135013): with one arm lost only the Michelson X of the
opposite vertex survives among the first-generation combinations.
"""

import json

import h5py
import numpy as np
import pytest

from orbits.base.errors import InputError
from orbits.links import LINK_ENDS, LINKS, SYMMETRIES
from tdialgebra.algebra import enumerate as en
from tdialgebra.algebra.available import ARM_LINKS, SYMMETRIC_CASES, available_links, symmetric_case
from tdialgebra.algebra.closure import LEVELS, closure_levels
from tdialgebra.algebra.first_generation import surviving_first_generation
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.splice import second_generation_named, splice_family
from tdialgebra.cli import main

# --- the brute force, written apart from the generator ------------------------------------------------------------


def _levels(seq):
    """Closure levels L3, L6, Ldot3, Ldot6 of a rooted sequence [(link, sign)], from DESIGN.md's definitions: the
    zero-order Delta t is sum_k s_k L_{l_k}; the first-order coefficient of Ldot_a L_b is sum over steps on link a
    of s_k times the signed count of link b from the start to the step's reception event."""
    idx = {link: i for i, link in enumerate(LINKS)}
    at = [0] * 6
    m = [[0] * 6 for _ in range(6)]
    for link, s in seq:
        a = idx[link]
        if s > 0:
            at[a] += 1
        tau = list(at)
        if s < 0:
            at[a] -= 1
        for b in range(6):
            m[a][b] += s * tau[b]
    n = at
    l3 = all(n[i] + n[i + 3] == 0 for i in range(3))
    l6 = not any(n)
    ldot3 = l6 and all(m[a][b] + m[a][b + 3] + m[a + 3][b] + m[a + 3][b + 3] == 0 for a in range(3) for b in range(3))
    ldot6 = l6 and not any(any(row) for row in m)
    return {"L3": l3, "L6": l6, "Ldot3": ldot3, "Ldot6": ldot6}


def _canonical(seq):
    reverse = [(link, -s) for link, s in reversed(seq)]
    return min(tuple(x[k:] + x[:k]) for x in (list(seq), reverse) for k in range(len(seq)))


def brute_force(n_steps, available, spatial=False):
    """{level: set of canonical loops} of every closed non-backtracking walk of ``n_steps`` steps on ``available``."""
    steps = []
    for link in available:
        a, b = LINK_ENDS[link]
        steps += [(link, +1, a, b), (link, -1, b, a)]
    found = {level: set() for level in LEVELS}

    def walk(seq, sat, arms, start):
        k = len(seq)
        if k == n_steps:
            if sat != start or (seq[0][0] == seq[-1][0] and seq[0][1] == -seq[-1][1]):
                return
            loop = [(link, s) for link, s, _, _ in seq]
            key = _canonical(loop)
            found["spatial"].add(key)
            if not any(arms):
                for level, ok in _levels(loop).items():
                    if ok:
                        found[level].add(key)
            return
        if not spatial and sum(abs(x) for x in arms) > n_steps - k:  # the arms can no longer balance
            return
        for step in steps:
            link, s, a, b = step
            if a != sat or (seq and seq[-1][0] == link and seq[-1][1] == -s):
                continue
            arms[int(link[0]) - 1] += s
            seq.append(step)
            walk(seq, b, arms, start)
            seq.pop()
            arms[int(link[0]) - 1] -= s

    for step in steps:
        arms = [0, 0, 0]
        arms[int(step[0][0]) - 1] += step[1]
        walk([step], step[3], arms, step[2])
    if not spatial:
        del found["spatial"]
    return found


CASES = list(SYMMETRIC_CASES.items())


@pytest.mark.parametrize("case,available", CASES)
def test_counts_equal_a_brute_force_search(case, available):
    """Every level, every length up to 16 links for a loss (12 with all six links), spatial up to 8."""
    longest = 12 if len(available) == 6 else 16
    for n in range(2, longest + 1, 2):
        brute = brute_force(n, available)
        counts = en.count_loops(n, ("L3", "L6", "Ldot3", "Ldot6"), available=available)
        assert counts == {level: len(v) for level, v in brute.items()}, (case, n)
    for n in range(1, 9):
        assert en.count_loops(n, ("spatial",), available)["spatial"] == len(brute_force(n, available, True)["spatial"])


def test_listed_loops_are_the_brute_force_loops():
    available = SYMMETRIC_CASES["without 1"]
    rows = en.list_loops(16, "Ldot3", available=available)
    listed = {_canonical(list(en.decode_steps(r))) for r in rows}
    assert listed == brute_force(16, available)["Ldot3"] and len(listed) == 16
    assert all("1" not in Loop.from_steps(en.decode_steps(r)).links_used for r in rows)


def test_the_literature_anchors():
    full = en.count_loops(12, ("Ldot3",))["Ldot3"], en.count_loops(16, ("Ldot3",))["Ldot3"]
    assert full == (12, 174)  # Muratore, Vetrugno & Vitale 2020
    for arm, name in ((1, "X"), (2, "Y"), (3, "Z")):  # Dhurandhar, Nayak & Vinet 2010: the opposite vertex's X
        assert [c.name for c in surviving_first_generation(available_links(without_arm=arm))] == [name]
    arm1 = available_links(without_arm=1)
    assert sorted(second_generation_named(available=arm1)) == ["X16-1", "X16-2", "X16-3", "X16-4"]
    assert en.count_loops(16, ("Ldot3", "Ldot6"), arm1) == {"Ldot3": 4, "Ldot6": 4}
    assert en.count_loops(16, ("Ldot3",), SYMMETRIC_CASES["without 1"])["Ldot3"] == 16
    assert all(en.count_loops(n, ("Ldot3",), SYMMETRIC_CASES["without 1"])["Ldot3"] == 0 for n in (12, 14))


def test_the_symmetric_cases_cover_every_loss():
    """Every single link lost gives link 1's counts, every arm arm 1's; the loops are the relabelled ones."""
    ref = {n: en.count_loops(n, LEVELS, SYMMETRIC_CASES["without 1"]) for n in (8, 12, 16)}
    for link in LINKS:
        av = available_links(without=link)
        assert symmetric_case(av)[0] == "without 1"
        assert {n: en.count_loops(n, LEVELS, av) for n in ref} == ref
        name, sym = symmetric_case(av)
        images = en.canonical_rows(en.relabel_rows(en.list_loops(16, "Ldot3", SYMMETRIC_CASES[name]), sym))
        assert {tuple(r) for r in images} == {tuple(r) for r in en.list_loops(16, "Ldot3", av)}
    for arm in ARM_LINKS:
        av = available_links(without_arm=arm)
        assert symmetric_case(av)[0] == "without arm 1"
        assert en.count_loops(16, LEVELS, av) == en.count_loops(16, LEVELS, SYMMETRIC_CASES["without arm 1"])
    assert len(SYMMETRIES) == 6


def test_closure_and_splicing_over_the_links_left():
    alpha = Loop.parse("->213 <-2'1'3'")
    assert closure_levels(alpha, available_links(without="3'")) == dict.fromkeys(LEVELS, False)
    assert closure_levels(alpha, LINKS) == closure_levels(alpha)
    assert alpha.missing_links(available_links(without_arm=2)) == ("2", "2'")
    fam = splice_family("alpha", available=available_links(without="1"))
    assert fam.missing == ("1",) and fam.loops == {} and fam.candidates == 0
    assert len(splice_family("X", available=available_links(without_arm=1)).loops) == 4
    for bad, kw in (("4", {"without": "4"}), ("arm 5", {"without_arm": 5})):
        with pytest.raises(InputError, match="unknown"):
            available_links(**kw)
    with pytest.raises(InputError, match="no link is left"):
        available_links(without_arm=(1, 2, 3))


def test_the_lost_link_catalog():
    """catalogs/lost_links.json (rebuilt byte for byte by tests/test_catalog.py): its counts are the generator's,
    its survivors the catalog entries that need none of the lost links, its best X16-1."""
    from tdialgebra.io.catalog import load_catalog, source_catalog_dir
    from tdialgebra.workflows.catalogs import best_surviving, select_entries

    doc = json.loads((source_catalog_dir() / "lost_links.json").read_text(encoding="utf-8"))
    cases = {c["case"]: c for c in doc["cases"]}
    assert set(cases) == set(SYMMETRIC_CASES)
    for name, available in SYMMETRIC_CASES.items():
        c = cases[name]
        assert c["counts"]["16"] == en.count_loops(16, LEVELS, available)
        if len(available) == 6:
            continue
        assert [r["name"] for r in sorted(c["survivors"], key=lambda r: r["name"])] == sorted(
            e["name"] for e in select_entries(available=available))
        assert c["best"] == "X16-1" == best_surviving(available)["name"]
        ranks = [r for r in c["survivors"] if not r["vanishes_on_equal_arms"]]
        sh = [r["sensitivity"]["S_h_per_hz"]["1e-02"] for r in ranks]
        assert sh == sorted(sh)
        full = {e["name"]: e for e in load_catalog()}
        for r in c["survivors"]:  # S_h unchanged by the loss
            assert r["sensitivity"]["S_h_per_hz"] == full[r["name"]]["sensitivity"]["S_h_per_hz"]
    assert cases["without arm 1"]["first_generation"] == ["X"]


def test_command_line(capsys):
    assert main(["enumerate", "--links", "16", "--without-arm", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["counts"]["16"]["Ldot3"] == 4 and out["links"] == "without arm 1 (links 1, 1')"
    assert main(["enumerate", "--links", "8:16", "--without", "1"]) == 0
    assert "without 1" in capsys.readouterr().out
    assert main(["catalog", "rank", "--without-arm", "1", "--generation", "2"]) == 0
    text = capsys.readouterr().out
    assert text.splitlines()[2].split()[1] == "X16-1" and "Y16-1" not in text
    assert main(["catalog", "list", "--without", "1,2"]) == 0
    assert "W16-1" in capsys.readouterr().out
    assert main(["catalog", "list", "--without", "4"]) == 2
    assert "unknown link" in capsys.readouterr().err
    assert main(["check", "->213 <-2'1'3'", "--without", "1", "--json"]) == 0
    loss = json.loads(capsys.readouterr().out)["loss"]
    assert loss["needs_lost"] == ["1"] and not any(loss["levels"].values())


@pytest.fixture(scope="module")
def sim_file(tmp_path_factory):
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.integrate import integrate

    d = tmp_path_factory.mktemp("lost")
    orbit = d / "orbit_cheb.npz"
    ChebyshevOrbit.fit(integrate("table1", years=0.001, progress=False)).save(orbit)
    path = d / "sim.h5"
    assert main(["simulate", "--orbit", str(orbit), "--duration", "10m", "--seed", "3", "-o", str(path)]) == 0
    return path


def test_the_processor_refuses_a_combination_that_needs_a_lost_link(sim_file, tmp_path, capsys):
    """--without, or a file that flags a link lost (attribute lost_links; its series may then be absent): a
    combination that needs it is refused, naming the best survivor; one that does not is processed unchanged."""
    from tdialgebra.io.hdf5 import read_tdi

    capsys.readouterr()
    out = tmp_path / "o.h5"
    assert main(["tdi", "alpha12-1", "--data", str(sim_file), "-o", str(out), "--without", "1"]) == 2
    err = capsys.readouterr().err
    assert "uses link(s) 1" in err and "best surviving combination is X16-1" in err
    assert main(["tdi", "A2", "--data", str(sim_file), "-o", str(out), "--without-arm", "3"]) == 2
    assert "X16-1" not in capsys.readouterr().err  # arm 3 lost: the survivors are Z16-*
    ref = tmp_path / "ref.h5"
    assert main(["tdi", "X16-1", "--data", str(sim_file), "-o", str(ref)]) == 0
    flagged = tmp_path / "flagged.h5"
    flagged.write_bytes(sim_file.read_bytes())
    with h5py.File(flagged, "a") as h5:
        h5.attrs["lost_links"] = "1"
        del h5["1"]
    assert main(["tdi", "X", "--data", str(flagged), "-o", str(out)]) == 0  # X uses 2, 3, 2', 3' only
    assert main(["tdi", "X16-1", "--data", str(flagged), "-o", str(out)]) == 0
    a, _ = read_tdi(ref)
    b, attrs = read_tdi(out)
    assert np.array_equal(a, b, equal_nan=True)
    from tdialgebra.io.hdf5 import MeasurementFile

    with MeasurementFile(flagged) as m:
        assert m.lost_links == ("1",) and m.attrs["lost_links"] == "1"
        with pytest.raises(InputError, match="flagged lost"):
            m.read(0, 10)
    assert main(["tdi", "alpha", "--data", str(flagged), "-o", str(out)]) == 2
    assert "flagged in" in capsys.readouterr().err
    with h5py.File(flagged, "a") as h5:
        h5.attrs["lost_links"] = "7"
    assert main(["tdi", "X", "--data", str(flagged), "-o", str(out)]) == 2
    assert "lost_links" in capsys.readouterr().err
