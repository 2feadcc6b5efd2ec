"""PyTDI combinations both ways (issue 13, part 3), against pytdi 2.2.1 itself.

PyTDI's own Michelson and Sagnac combinations (first and second generation, and their rotations) are
read into the project's algebra term by term and identified with catalog entries (name, relabelling,
sign); the sign and relabelling are checked independently by Delta t on asymmetric linear arms. Every
catalog entry exported as a path string is rebuilt by PyTDI's ``from_string`` into the same components.
"""

import json
import logging

import numpy as np
import pytest

from orbits.base.errors import InputError, ParseError
from orbits.links import LINKS, symmetry
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.operators import Combination
from tdialgebra.cli import main
from tdialgebra.evaluation.compile import compile_loop
from tdialgebra.io.catalog import catalog_entries, resolve_entry
from tdialgebra.io.pytdi import (
    combination_to_components,
    components_to_combination,
    entry_to_pytdi,
    identify,
    loop_to_string,
    parse_string,
)

pytdi = pytest.importorskip("pytdi")
from _interop import pytdi_combinations  # noqa: E402
from pytdi.core import LISATDICombination  # noqa: E402

# PyTDI's definitions (pytdi/michelson.py, pytdi/sagnac.py): the object and the path string it is built from
PYTDI_COMBINATIONS = pytdi_combinations()


@pytest.fixture(autouse=True)
def _quiet_pytdi():
    logging.getLogger("pytdi").setLevel(logging.WARNING)  # PyTDI logs every operation at INFO


class _QuadraticArms:
    """Asymmetric arms L + Ldot t + Lddot t^2 / 2 on six links (a test of signs and relabellings: Delta t of a
    second-generation loop is of second order, L Lddot and Ldot^2)."""

    span = (-1e6, 1e6)
    L0 = dict(zip(LINKS, (0.571, 0.583, 0.577, 0.579, 0.569, 0.581)))
    L1 = dict(zip(LINKS, (3e-8, -2e-8, 1e-8, -4e-8, 2.5e-8, -1.5e-8)))
    L2 = dict(zip(LINKS, (2e-12, -3e-12, 1e-12, 4e-12, -1e-12, 2.5e-12)))

    def L(self, link, t):
        t = np.asarray(t, dtype=float)
        return self.L0[link] + self.L1[link] * t + 0.5 * self.L2[link] * t * t

    def Ldot(self, link, t):
        return self.L1[link] + self.L2[link] * np.asarray(t, dtype=float)


def _arms():
    return _QuadraticArms()


def _dt(loop, anchor):
    return compile_loop(loop, anchor=anchor)(_arms(), np.array([0.0, 1000.0, 5000.0]))


@pytest.mark.parametrize("name", sorted(PYTDI_COMBINATIONS))
def test_pytdi_combination_is_the_loop_term_by_term(name):
    obj, string = PYTDI_COMBINATIONS[name]
    loop, anchor = parse_string(string)
    assert loop_to_string(loop) == string
    assert components_to_combination(obj.components) == Combination.from_loop(loop, anchor)
    # and back: our components rebuild PyTDI's combination
    back = LISATDICombination(combination_to_components(Combination.from_loop(loop, anchor)))
    assert back == obj


@pytest.mark.parametrize("name, expected", [
    ("X1", ("X", "identity", 1)),
    ("X2", ("X16-1", "identity", -1)),
    ("ALPHA1", ("alpha", "identity", 1)),
    ("ALPHA2", ("alpha12-1", "identity", -1)),
])
def test_pytdi_combinations_identified_in_the_catalog(name, expected):
    _, string = PYTDI_COMBINATIONS[name]
    loop, anchor = parse_string(string)
    ident = identify(loop)
    assert (ident["name"], ident["relabelling"], ident["sign"]) == expected
    # independent check of sign and relabelling: Delta t on asymmetric arms (the anchor moves only the time)
    entry = resolve_entry(ident["name"])
    image = Loop.parse(entry["loop"]).relabel(symmetry(ident["relabelling"]))
    ours = ident["sign"] * _dt(image, entry["anchor"])
    theirs = _dt(loop, anchor)
    assert np.max(np.abs(theirs)) > 1e-14
    np.testing.assert_allclose(theirs, ours, rtol=1e-3)


@pytest.mark.parametrize("rot", [1, 2])
def test_rotated_pytdi_combinations_identified(rot):
    for name in ("X1", "X2", "ALPHA1", "ALPHA2"):
        obj, string = PYTDI_COMBINATIONS[name]
        rotated = obj.rotated(rot)  # PyTDI's Y, Z (beta, gamma): indices 1 -> 2 -> 3 -> 1
        loop, anchor = parse_string(string)
        sym = symmetry("cyclic" if rot == 1 else "cyclic2")
        image = loop.relabel(sym)
        assert components_to_combination(rotated.components) == Combination.from_loop(image, anchor)
        ident = identify(image)
        assert ident is not None and ident["sign"] == identify(loop)["sign"]


def test_exported_strings_rebuild_in_pytdi():
    n_string = 0
    for e in catalog_entries():
        d = entry_to_pytdi(e)
        ours = components_to_combination(d["components"])
        assert ours == Combination.from_loop(Loop.parse(d["loop"]), d["anchor"]), e["name"]
        if d["pytdi_string"] is not None:
            n_string += 1
            assert components_to_combination(LISATDICombination.from_string(d["pytdi_string"]).components) == ours
    assert n_string >= 10  # X, alpha families, X16-1, ...


def test_pytdi_combination_of_an_exported_entry(tmp_path):
    from tdialgebra.io.pytdi import pytdi_combination

    out = tmp_path / "x.json"
    assert main(["catalog", "export", "--format", "pytdi", "P16-1", "-o", str(out)]) == 0
    exported = json.loads(out.read_text())["entries"][0]
    comb = pytdi_combination(exported)  # the JSON lists read back into PyTDI
    assert comb == pytdi_combination("P16-1")
    entry = resolve_entry("P16-1")
    assert components_to_combination(comb.components) == Combination.from_loop(Loop.parse(entry["loop"]),
                                                                               exported["anchor"])


def test_parse_errors():
    for bad, where in (("12131 -2131", "starts at S2"), ("1241", "not a satellite"), ("1", "at least two"),
                       ("1213", "must close"), ("11", "not a link"), ("", "PyTDI path")):
        with pytest.raises(ParseError, match=where):
            parse_string(bad)
    with pytest.raises(InputError):
        components_to_combination({"eta_11": [(1, [])]})
    with pytest.raises(InputError):
        components_to_combination({"eta_12": [(1, ["D_44"])]})


def test_cli_catalog_export_and_check_pytdi(tmp_path, capsys):
    out = tmp_path / "pytdi.json"
    assert main(["catalog", "export", "--format", "pytdi", "X", "X16-1", "P16-1", "-o", str(out)]) == 0
    data = json.loads(out.read_text())
    assert [e["name"] for e in data["entries"]] == ["X", "X16-1", "P16-1"]
    x = data["entries"][0]
    assert x["pytdi_string"] == "12131 -12131" and "eta_21" in x["components"]
    assert data["entries"][2]["pytdi_string"] is None and data["entries"][2]["form"] == "components"
    assert "received at S_i" in data["convention"]
    capsys.readouterr()
    assert main(["check", "--pytdi", "131212131 -121313121", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["catalog"]["name"] == "X16-1" and report["catalog"]["sign"] == -1
    assert report["levels"]["Ldot6"] and report["anchor"] == 8
    assert main(["check", "--pytdi", "131212131 -121313121"]) == 0
    assert "-X16-1 relabelled by identity" in capsys.readouterr().out
    assert main(["check", "--pytdi", "1213 -2131"]) == 2
    assert main(["check", "->213 <-2'1'3'", "--pytdi", "1321 -1321"]) == 2
    assert main(["catalog", "export", "--format", "lisa"]) == 2
