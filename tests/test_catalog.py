"""Catalogs: byte-for-byte regeneration, sympy re-check of the recorded levels, keys, CLI."""

import json
import random

import pytest

from orbits.base.errors import InputError
from tdialgebra.algebra.closure import closure_levels_symbolic, delta_t_series, leading_residual
from tdialgebra.algebra.enumerate import count_loops
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.operators import Combination
from tdialgebra.cli import main
from tdialgebra.io import catalog


@pytest.fixture(scope="module")
def entries():
    return catalog.load_catalog()


def test_committed_catalogs_equal_build_output():
    directory = catalog.source_catalog_dir()
    assert directory is not None
    texts = catalog.generate_catalogs(reuse_from=directory)
    for fname, text in texts.items():
        assert (directory / fname).read_text(encoding="utf-8") == text, f"{fname} is stale: run tqtdi catalog build"


def _levels_from_series(loop, anchor):
    six = delta_t_series(loop, anchor=anchor, max_order=1, arms=6)
    three = delta_t_series(loop, anchor=anchor, max_order=1, arms=3)
    l3, l6 = three[0] == 0, six[0] == 0
    return {"spatial": True, "L3": l3, "L6": l6, "Ldot3": l6 and three[1] == 0, "Ldot6": l6 and six[1] == 0}


def test_every_entry_passes_its_levels_under_sympy(entries):
    for e in entries:
        if e["loop"] is None:
            continue
        loop = Loop.parse(e["loop"])
        assert _levels_from_series(loop, e["anchor"]) == e["closure_levels"], e["name"]


def test_sample_entries_recomputed_by_laser_residual(entries):
    # independent sympy path: laser-noise residual of the y expression, and the leading residual
    rng = random.Random(6)
    sample = [e for e in entries if e["name"] in ("alpha", "zeta", "alpha12-2", "X16-1", "E16-3", "T_opt")]
    sample += rng.sample([e for e in entries if e["loop"] is not None], 4)
    for e in sample:
        comb = Combination.parse(e["y"])
        assert closure_levels_symbolic(comb) == e["closure_levels"], e["name"]
        if e["loop"] is not None:
            assert Combination.from_loop(Loop.parse(e["loop"]), e["anchor"]) == comb
    for e in sample[:3]:
        if e["leading_residual"] is None:
            continue
        order, expr = leading_residual(Loop.parse(e["loop"]), anchor=e["anchor"], arms=3)
        assert {"order": order, "expression": str(expr)} == e["leading_residual"]["arms3"]


def test_keys_and_names_unique_and_counts(entries):
    names = [e["name"] for e in entries]
    keys = [e["canonical_key"] for e in entries if e["canonical_key"] is not None]
    assert len(names) == len(set(names))
    assert len(keys) == len(set(keys))
    second = [e for e in entries if e["generation"] == 2]
    for n in (12, 14, 16):
        assert sum(e["n_links"] == n for e in second) == count_loops(n, ["Ldot3"])["Ldot3"]
    for e in entries:
        if e["loop"] is not None:
            assert Loop.parse(e["loop"]).canonical_key() == e["canonical_key"]


def test_paper_entries_present(entries):
    by_name = {e["name"]: e for e in entries}
    for name in ("alpha", "gamma", "X", "R", "zeta", "A_opt", "E_opt", "T_opt",
                 "alpha12-1", "alpha12-3", "X16-1", "X16-3", "U16-2", "P16-1", "E16-3", "beta12-1", "Z16-2", "V16-3"):
        assert name in by_name
    e163 = by_name["E16-3"]["provenance"]["paper"]
    assert e163["valid"] is False and "<-311'" in e163["correction"]
    assert by_name["X16-1"]["n_beams"] == 2 and by_name["P16-1"]["n_beams"] == 8


def test_cli_catalog(capsys, tmp_path):
    assert main(["catalog", "show", "X16-1"]) == 0
    out = capsys.readouterr().out
    assert "->3'322'[22'3'3 <-2'233']33'2'2" in out
    assert main(["catalog", "list", "--generation", "2", "--family", "X"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert any(line.startswith("X16-4") for line in lines) and all("16 links" in line for line in lines)
    assert main(["catalog", "list", "--generation", "1"]) == 0
    assert len(capsys.readouterr().out.strip().splitlines()) == 19
    assert main(["catalog", "show", "X99-1"]) == 2
    assert main(["catalog", "show", "alpha", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["anchor"] == 3
    with pytest.raises(InputError):
        catalog.load_catalog(generation=3)


def test_vanishing_on_equal_arms_exact_algebra_equals_numeric_link_coefficients(entries):
    # two methods of one fact: exact cancellation of each y_ij's polynomial in one commuting delay, and the
    # numeric link coefficients c_l(f) of the sensitivity module on the nominal equilateral constellation
    import numpy as np

    from orbits.constants import NOMINAL_ARM
    from tdialgebra.evaluation import sensitivity as S

    exact = [catalog.vanishes_on_equal_arms(Combination.parse(e["y"])) for e in entries]
    assert exact == [e["vanishes_on_equal_arms"] for e in entries]
    numeric = S.sensitivity_of(entries, S.Geometry.nominal(NOMINAL_ARM), np.array([1e-3, 3e-2, 0.7]))["vanishes"]
    assert exact == numeric.tolist()
    names = {e["name"] for e, v in zip(entries, exact) if v}
    assert len(names) == 15 and {"X16-4", "Y16-4", "Z16-4"} <= names
    assert not names & {"X", "alpha", "A_opt", "X16-1", "P16-1"}
    for e in entries:  # a null entry records no sensitivity
        assert (e["sensitivity"]["S_h_per_hz"]["1e-02"] is None) == e["vanishes_on_equal_arms"]


def test_rank_leaves_out_null_entries_unless_asked(tmp_path, capsys):
    table = tmp_path / "dt.csv"
    table.write_text("name,max_abs_dt_s\nX16-4,1e-15\nX16-2,3e-12\nX16-1,1e-12\n")
    assert main(["catalog", "rank", "--by", "dt", "--dt-table", str(table), "--family", "X", "--top", "2"]) == 0
    text = capsys.readouterr().out
    assert "X16-4" in text.split("left out")[1] and "X16-4" not in text.split("left out")[0]
    assert main(["catalog", "rank", "--by", "dt", "--dt-table", str(table), "--family", "X", "--top", "2",
                 "--include-null", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in rows] == ["X16-4", "X16-1"] and rows[0]["vanishes_on_equal_arms"]
    assert main(["catalog", "rank", "--json"]) == 0
    assert not any(r["vanishes_on_equal_arms"] for r in json.loads(capsys.readouterr().out))
