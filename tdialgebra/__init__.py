"""tdialgebra: TDI combinations for TianQin, from their algebra to numbers on orbits and data.

The public API is the names of :mod:`tdialgebra.api`, available here (``import tdialgebra as td``;
``td.closure_report``, ``td.delta_t_series``, ``td.simulate``, ``td.integrate``, ...), each imported on first
use, so ``import tdialgebra`` is instant:

>>> import tdialgebra as td
>>> td.Loop.parse("->213 <-2'1'3'").n_links
6
>>> "delta_t_series" in dir(td) and "delta_t_series" in td.__all__
True

Layers, each using only those below it (enforced by the import-linter contracts in ``pyproject.toml``;
see ARCHITECTURE.md):

- :mod:`tdialgebra.cli`: the application (every ``tqtdi`` command, ``reproduce``, figures);
- :mod:`tdialgebra.api`: the public names (a table over the layers below);
- :mod:`tdialgebra.io`: file formats and interop (catalog JSON, npz and HDF5 files, SPK, LISA tools), and
  one call per command (:mod:`tdialgebra.workflows`, by capability);
- :mod:`tdialgebra.evaluation`: numbers (Delta t, noise, time domain, sensitivity) from a light-time
  provider (:mod:`tdialgebra.evaluation.provider`);
- :mod:`tdialgebra.algebra`: links, loops, delay operators, closure, generation, enumeration;
- :mod:`orbits`: the orbit physics, plus the shared error types and link table.
"""

from orbits.base.lazy import attach
from tdialgebra import api as _api

__version__ = _api.__version__

__getattr__, __dir__, __all__ = attach(globals(), _api.EXPORTS, _api.DEPRECATED)
