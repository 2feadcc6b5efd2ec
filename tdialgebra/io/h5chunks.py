"""Chunked HDF5 for series longer than memory: the workers read windows, one writer writes chunks in order.

Why HDF5 (h5py) and not Zarr: HDF5 is the format of the LISA tools this toolkit interoperates with
(lisaorbits, LISA Instrument and PyTDI read and write it) and of the measurement files of
:mod:`tdialgebra.io.hdf5`; a complete chunked HDF5 file can be opened read-only by any number of processes at
once. Zarr's advantage, concurrent writers into separate chunk files, is not needed, because the writing is
done right in a simpler way: the workers never write. They return their chunk as an array, and the client
writes the chunks *in order* into the one output file (the writers of :mod:`tdialgebra.io.hdf5`, through
:func:`orbits.base.atomic.atomic_output`), which is the single-writer rule HDF5 requires without MPI (parallel
HDF5) or SWMR. The client holds only the chunks in flight (the executor's bounded window).

Inputs are read on the workers: :class:`MeasurementSource` is a small picklable object (a path and link
names) that each worker process opens read-only on first use, so the client ships no data.
"""

import os
import threading

_OPEN = {}
_LOCK = threading.Lock()


def _measurement_file(path):
    """This process's read-only measurement file on ``path``: this toolkit's
    (:class:`tdialgebra.io.hdf5.MeasurementFile`) or LISA Instrument's
    (:class:`tdialgebra.io.lisainstrument.InstrumentMeasurements`); reopened after a fork or when the file
    was replaced."""
    from orbits.base.errors import InputError
    from tdialgebra.io.hdf5 import MeasurementFile
    from tdialgebra.io.lisainstrument import is_instrument_file, read_measurements

    try:
        st = os.stat(path)
    except OSError as exc:
        raise InputError(f"cannot read data file {path}: {exc.strerror or exc}") from None
    key = (os.getpid(), os.path.abspath(path), st.st_ino, st.st_mtime_ns)
    with _LOCK:
        handle = _OPEN.get(key)
        if handle is None:
            for old in [k for k in _OPEN if k[1] == key[1]]:
                _OPEN.pop(old).close()
            handle = _OPEN[key] = read_measurements(path) if is_instrument_file(path) else MeasurementFile(path)
    return handle


class MeasurementSource:
    """Windows of a measurement file: ``source(w0, w1)`` -> {link: y[w0:w1]} for the given links.

    Picklable (only the path and the link names travel); each process opens the file read-only once.
    """

    def __init__(self, path, links):
        self.path = str(path)
        self.links = tuple(links)

    def __call__(self, w0, w1):
        f = _measurement_file(self.path)
        with _LOCK:  # h5py serialises access anyway; the lock keeps the handle's cache consistent
            return f.read(w0, w1, self.links)
