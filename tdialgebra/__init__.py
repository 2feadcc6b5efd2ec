"""tdialgebra: TDI combinations for TianQin, from their algebra to numbers on orbits and data.

Layers, each using only those below it (enforced by the import-linter contracts in ``pyproject.toml``;
see ARCHITECTURE.md):

- :mod:`tdialgebra.cli`: the application (every ``tqtdi`` command, ``reproduce``, figures);
- :mod:`tdialgebra.io`: file formats and interop (catalog JSON, npz and HDF5 files, SPK, LISA tools);
- :mod:`tdialgebra.evaluation`: numbers (Delta t, noise, time domain, sensitivity) from a light-time
  provider (:mod:`tdialgebra.evaluation.provider`);
- :mod:`tdialgebra.algebra`: links, loops, delay operators, closure, generation, enumeration;
- :mod:`orbits`: the orbit physics, plus the shared error types and link table.
"""

__version__ = "0.1.0"
