"""The paper's printed loops: every one closes except the one recorded as a misprint, whose correction does."""

import pytest

from orbits.base.errors import LoopError
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.paper import CORRECTIONS, FIRST_GENERATION_PRINTED, SECOND_GENERATION_PRINTED, paper_loops


@pytest.mark.parametrize("name", sorted(set(FIRST_GENERATION_PRINTED) | set(SECOND_GENERATION_PRINTED)))
def test_printed_loop_closes_unless_recorded_as_misprint(name):
    text = {**FIRST_GENERATION_PRINTED, **SECOND_GENERATION_PRINTED}[name]
    if name in CORRECTIONS:
        with pytest.raises(LoopError):
            Loop.parse(text)
        Loop.parse(CORRECTIONS[name])
    else:
        Loop.parse(text)


def test_paper_loops_are_first_then_second_generation():
    names = list(paper_loops())
    assert names[:5] == list(FIRST_GENERATION_PRINTED) and len(names) == 20
