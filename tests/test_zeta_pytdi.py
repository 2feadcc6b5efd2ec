"""PyTDI's ZETA1 is not the catalog's zeta written out (issue 27: a docstring said they were equal when delays
commute). With commuting delays z_ij (static arms) the two, as polynomials of the delays per measurement, agree
up to the sign and the overall delay D_12 D_13 exactly when z_ij = z_ji for every arm, and not otherwise."""

import pytest

sp = pytest.importorskip("sympy")
pytdi_sagnac = pytest.importorskip("pytdi.sagnac")

MOSAS = ("12", "23", "31", "13", "32", "21")


def _commuting(components, z):
    out = {}
    for meas, terms in components.items():
        total = 0
        for coeff, ops in terms:
            mono = 1
            for op in ops:
                kind, mosa = op.split("_")
                mono *= z[mosa] if kind == "D" else 1 / z[mosa]
            total += coeff * mono
        out[meas] = total
    return out


def test_pytdi_zeta1_equals_the_loop_only_on_symmetric_arms():
    from tdialgebra.io.catalog import catalog_entries
    from tdialgebra.io.pytdi import entry_to_pytdi

    z = {m: sp.Symbol(f"z{m}", positive=True) for m in MOSAS}
    entry = next(e for e in catalog_entries() if e["name"] == "zeta")
    ours = _commuting(entry_to_pytdi(entry)["components"], z)
    theirs = _commuting(pytdi_sagnac.ZETA1_ETA.components, z)
    assert sorted(ours) == sorted(theirs)
    shift = -z["12"] * z["13"]
    diff = {k: sp.simplify(ours[k] * shift - theirs[k]) for k in theirs}
    assert any(d != 0 for d in diff.values())  # different combinations on unequal directions
    symmetric = {z["21"]: z["12"], z["32"]: z["23"], z["13"]: z["31"]}
    assert all(sp.simplify(d.subs(symmetric)) == 0 for d in diff.values())
    # one asymmetric arm is enough to separate them
    one = {z["21"]: z["12"], z["32"]: z["23"]}
    assert any(sp.simplify(d.subs(one)) != 0 for d in diff.values())
