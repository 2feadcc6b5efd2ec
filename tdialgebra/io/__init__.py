"""File formats and interop: the committed catalogs (:mod:`.catalog`), orbit files as light-time providers
(:mod:`.orbitfile`), result tables (:mod:`.tables`), SPK export (:mod:`.spk`); the HDF5 data files, the
lisaorbits orbit files and PyTDI combinations live here too.

Uses the algebra, the evaluation layer and :mod:`orbits`; only the application (:mod:`tdialgebra.cli`)
uses it.
"""
