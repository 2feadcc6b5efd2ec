"""The quasi-orthogonal channels A, E, T as linear combinations of loops, first and second generation.

First generation (Prince, Tinto, Larson & Armstrong, PRD 66, 122002, 2002): ``A_opt``, ``E_opt``, ``T_opt``
of the Sagnac alpha, beta, gamma (:data:`tdialgebra.algebra.first_generation.OPTIMAL`). They are L-closed
only: on TianQin's flexing orbit they leave laser noise (Zhou et al. 2021, the paper's point), which is why
they are called first-generation wherever they appear.

Second generation: PyTDI's ``pytdi.ortho`` (Hartwig, Bayle et al., PyTDI 1.x/2.x) defines
``A2 = (Z2 - X2) / sqrt 2``, ``E2 = (X2 - 2 Y2 + Z2) / sqrt 6``, ``T2 = (X2 + Y2 + Z2) / sqrt 3`` from its
second-generation Michelson X2, Y2, Z2 (Vallisneri 2005; Tinto & Dhurandhar, Living Rev. Rel. 24, 1, 2021,
Sec. 5). The catalog's X16-1 is PyTDI's X2 with the opposite sign, term by term (tests/test_interop_*,
tests/test_instrument_fullnoise.py: "X16-1 = -X2"), and Y16-1, Z16-1 are its cyclic relabellings 1 -> 2 -> 3,
as PyTDI's Y2, Z2 are X2's rotations. So ``A2 = (X16-1 - Z16-1) / sqrt 2``, ``E2 = -(X16-1 - 2 Y16-1 +
Z16-1) / sqrt 6``, ``T2 = -(X16-1 + Y16-1 + Z16-1) / sqrt 3`` are PyTDI's A2, E2, T2, sign included. They are
second generation because their parts are (DESIGN.md, "Operations"): each part cancels laser noise to the
Ldot order on its own, and the parts' residual laser noises are those of different lasers (X16-1's loop
starts at S1, Y16-1's at S2, Z16-1's at S3).

Delta t of a linear combination (``tqtdi dt A2``). A loop's residual laser noise is that of the laser at its
start satellite s, ``C_s(t_first) - C_s(t_last) ~ -Delta t Cdot_s`` (DESIGN.md, "Loops"). For
``sum_j w_j loop_j`` the residual is ``-sum_s Cdot_s sum_{j: start_j = s} w_j Delta t_j``; with independent
lasers of equal spectra its power is that of one laser times ``sum_s (sum_{j: start_j = s} w_j Delta t_j)^2``,
so the equivalent time difference is ``Delta t_eff = sqrt(sum_s (sum_{j at s} w_j Delta t_j)^2)`` (>= 0), the
figure a single loop's |Delta t| is compared with (:func:`effective_delta_t`).

>>> sorted(ORTHOGONAL2), ORTHOGONAL2["A2"]
(['A2', 'E2', 'T2'], {'X16-1': sqrt(2)/2, 'Z16-1': -sqrt(2)/2})
>>> is_linear("E2"), is_linear("E_opt"), is_linear("X16-1"), generation_of("T2")
(True, True, False, 2)
"""

import numpy as np
import sympy as sp

from orbits.base.errors import InputError
from tdialgebra.algebra.first_generation import OPTIMAL

#: PyTDI's A2, E2, T2 (``pytdi.ortho``) in the catalog's loops: {name: {loop name: coefficient}} (module doc).
ORTHOGONAL2 = {
    "A2": {"X16-1": 1 / sp.sqrt(2), "Z16-1": -1 / sp.sqrt(2)},
    "E2": {"X16-1": -1 / sp.sqrt(6), "Y16-1": 2 / sp.sqrt(6), "Z16-1": -1 / sp.sqrt(6)},
    "T2": {"X16-1": -1 / sp.sqrt(3), "Y16-1": -1 / sp.sqrt(3), "Z16-1": -1 / sp.sqrt(3)},
}
#: Every linear combination the catalogs hold: name -> (generation, {part: coefficient}, source).
LINEAR = {
    **{name: (1, parts, "Prince, Tinto, Larson & Armstrong, PRD 66, 122002 (2002)") for name, parts in OPTIMAL.items()},
    **{name: (2, parts, "PyTDI pytdi.ortho (A2, E2, T2 of X2, Y2, Z2); X16-1 = -X2") for name, parts in ORTHOGONAL2.items()},
}
#: The second-generation counterpart of each first-generation channel (for messages and tables).
SECOND_GENERATION_OF = {"A_opt": "A2", "E_opt": "E2", "T_opt": "T2"}


def is_linear(name):
    """True if ``name`` is one of the catalog's linear combinations (A_opt, E_opt, T_opt, A2, E2, T2)."""
    return isinstance(name, str) and name in LINEAR


def generation_of(name):
    """1 for A_opt, E_opt, T_opt; 2 for A2, E2, T2."""
    if not is_linear(name):
        raise InputError(f"{name!r} is not a linear combination; names are {', '.join(LINEAR)}")
    return LINEAR[name][0]


def parts_of(name):
    """{part name: sympy coefficient} of a linear combination."""
    if not is_linear(name):
        raise InputError(f"{name!r} is not a linear combination; names are {', '.join(LINEAR)}")
    return dict(LINEAR[name][1])


def label(name):
    """A channel's name with its generation when that may be unclear: ``"A_opt (first generation)"``, else ``name``.

    >>> label("A_opt"), label("A2"), label("X16-1")
    ('A_opt (first generation)', 'A2', 'X16-1')
    """
    return f"{name} (first generation)" if is_linear(name) and LINEAR[name][0] == 1 else name


def effective_delta_t(parts):
    """``Delta t_eff`` [s] of a linear combination (module docstring): ``parts`` is a list of
    ``(weight, start satellite, Delta t array [s])``; returns ``sqrt(sum_s (sum_{j at s} w_j Delta t_j)^2)``.

    >>> float(effective_delta_t([(1.0, 1, np.array([3.0])), (1.0, 2, np.array([4.0]))])[0])
    5.0
    >>> float(effective_delta_t([(1.0, 1, np.array([3.0])), (-1.0, 1, np.array([3.0]))])[0])
    0.0
    """
    by_start = {}
    for weight, start, dt in parts:
        dt = float(weight) * np.asarray(dt, dtype=float)
        by_start[start] = by_start.get(start, 0.0) + dt
    if not by_start:
        raise InputError("a linear combination needs at least one part")
    return np.sqrt(sum(v * v for v in by_start.values()))
