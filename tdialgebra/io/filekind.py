"""What a file is, read from its content, for the message when an option is given the wrong kind of file (issue
27: a measurement file as ``--orbit`` said "not a lisaorbits file", an orbit ``.npz`` as ``--data`` gave h5py's
"file signature not found"). Part of ``tdialgebra.io``, used by the orbit and measurement openers.

:func:`file_kind` looks at the first bytes (the HDF5 and zip signatures) and then at the one attribute or entry
that names the format: LISA Instrument's ``metadata_json``, this toolkit's ``format`` attribute
(:data:`tdialgebra.io.hdf5.MEASUREMENTS_FORMAT`, :data:`~tdialgebra.io.hdf5.TDI_FORMAT`), lisaorbits' ``version``
with ``tcb/ltt``, and the ``format`` entry of a tagged ``.npz``. It reads nothing else, so it is cheap and never
replaces the validation by content (:mod:`tdialgebra.io.filecheck`) of the file an option does accept.
:func:`require_orbit` and :func:`require_measurements` refuse a file of another kind, saying what the option
wants and what the file is.
"""

import os

from orbits.base.errors import InputError

HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
ZIP_SIGNATURE = b"PK\x03\x04"

#: kind -> how the message names it
DESCRIPTIONS = {
    "measurements": "a measurement file of 'tqtdi simulate' (HDF5)",
    "instrument": "a LISA Instrument measurement file (HDF5)",
    "tdi": "a TDI output of 'tqtdi tdi' (HDF5)",
    "lisaorbits": "a lisaorbits orbit file (HDF5)",
    "hdf5": "an HDF5 file of none of the toolkit's formats",
    "chebyshev": "an interpolated orbit of 'tqtdi orbit fit' (.npz)",
    "trajectory": "a trajectory of 'tqtdi orbit integrate' (.npz)",
    "lighttimes": "a light-time table of 'tqtdi orbit lighttimes' (.npz)",
    "npz": "an .npz file of none of the toolkit's orbit formats",
    "other": "neither HDF5 nor .npz",
}
ORBIT_KINDS = ("chebyshev", "trajectory", "lisaorbits")
MEASUREMENT_KINDS = ("measurements", "instrument")
ORBIT_WANTS = ("an orbit: an interpolated orbit (.npz, 'tqtdi orbit fit'), a trajectory (.npz, 'tqtdi orbit "
               "integrate') or a lisaorbits orbit file (.h5, 'tqtdi orbit export')")
MEASUREMENT_WANTS = "a measurement file (HDF5) of 'tqtdi simulate' or of LISA Instrument"


def _hdf5_kind(path):
    import h5py

    from tdialgebra.io.hdf5 import MEASUREMENTS_FORMAT, TDI_FORMAT

    try:
        with h5py.File(path, "r") as f:
            attrs = f.attrs
            if "metadata_json" in attrs:
                return "instrument"
            fmt = attrs.get("format")
            fmt = fmt.decode("utf-8", "replace") if isinstance(fmt, bytes) else fmt
            if fmt == MEASUREMENTS_FORMAT:
                return "measurements"
            if fmt == TDI_FORMAT:
                return "tdi"
            if "version" in attrs and ("tcb" in f or "tps" in f):
                return "lisaorbits"
    except Exception:  # noqa: BLE001 - a damaged file: the opener's own check names the damage
        return None
    return "hdf5"


def _npz_kind(path):
    import numpy as np

    from orbits import chebyshev, trajectory

    lighttimes = "tianqin-tdi-lighttimes-1"  # tdialgebra.cli.orbit_fit.LT_FORMAT (the application layer's)
    try:
        with open(path, "rb") as fh, np.load(fh, allow_pickle=False) as data:
            tag = str(data["format"]) if "format" in data.files else None
    except Exception:  # noqa: BLE001 - a damaged archive: the opener's own check names the damage
        return None
    return {trajectory.FORMAT: "trajectory", chebyshev.FORMAT: "chebyshev", lighttimes: "lighttimes"}.get(tag, "npz")


def file_kind(path):
    """One of :data:`DESCRIPTIONS`' kinds, or None if ``path`` is not a readable regular file or is damaged
    (then the opener's own message applies)."""
    try:
        if not os.path.isfile(path):
            return None
        with open(path, "rb") as fh:
            head = fh.read(8)
    except (OSError, TypeError, ValueError):
        return None
    if head == HDF5_SIGNATURE:
        return _hdf5_kind(path)
    if head[:4] == ZIP_SIGNATURE:
        return _npz_kind(path)
    return "other"


def _require(path, option, kinds, wants):
    kind = file_kind(path)
    if kind is not None and kind not in kinds:
        raise InputError(f"{option} {str(path)!r} is {DESCRIPTIONS[kind]}; {option} wants {wants}")
    return kind


def require_orbit(path, option="--orbit"):
    """Refuse ``path`` if it is a file of another of the toolkit's kinds than an orbit (a measurement file, a TDI
    output, a light-time table) or neither HDF5 nor .npz; an unknown HDF5 or .npz goes on to the loaders, whose
    messages name what is missing."""
    return _require(path, option, ORBIT_KINDS + ("hdf5", "npz"), ORBIT_WANTS)  # those two: the loaders' own words


def require_measurements(path, option="--data"):
    """Refuse ``path`` if it is a file of another of the toolkit's kinds than a measurement file (an orbit, a TDI
    output) or not HDF5; an unknown HDF5 file goes on to the reader, whose message names what is missing."""
    return _require(path, option, MEASUREMENT_KINDS + ("hdf5",), MEASUREMENT_WANTS)


__all__ = ["file_kind", "require_orbit", "require_measurements", "DESCRIPTIONS"]
