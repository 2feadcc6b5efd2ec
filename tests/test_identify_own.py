"""``identify_loop`` names an entry's own loop as that entry (issue 27: beta's loop was "alpha (cyclic)",
Y16-1's "X16-1 (cyclic)"), and a relabelled image as the entry it is the image of."""

from orbits.links import SYMMETRIES
from tdialgebra.algebra.loops import Loop
from tdialgebra.io.catalog import catalog_entries
from tdialgebra.io.pytdi import identify


def test_every_entry_is_itself():
    entries = catalog_entries()
    for e in entries:
        got = identify(e["loop"], entries)
        assert (got["name"], got["relabelling"], got["sign"], got["rotation"]) == (e["name"], "identity", 1, 0), e["name"]


def test_images_map_back_to_an_entry_with_the_same_loop():
    """Every relabelled, reversed or rotated image of X16-1 is identified as an entry whose relabelled loop is
    the image (the round trip: relabel the named entry by the reported symmetry and compare)."""
    entries = {e["name"]: e for e in catalog_entries()}
    base = Loop.parse(entries["X16-1"]["loop"]).without_marks()
    for sym in SYMMETRIES:
        for image in (base.relabel(sym).without_marks(), base.relabel(sym).reversed().without_marks().rotate(3)):
            got = identify(image)
            back = Loop.parse(entries[got["name"]]["loop"]).without_marks().relabel(got["relabelling"]).without_marks()
            if got["sign"] == -1:
                back = back.reversed().without_marks()
            assert back.rotate(got["rotation"]) == image
