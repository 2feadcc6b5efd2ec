"""Trajectory: the integrator's samples of the satellites' states, saved and loaded as ``.npz``.

Frame: geocentric, equatorial, ICRF-aligned (the frame of DE421). Units: m, m/s, s TDB from t0.
Array layout follows the habit of ``(3, N)`` vectors: ``position[k]`` is a ``(3, N)`` array for
satellite k (0-based: index 0 is S1).
"""

import json
from dataclasses import dataclass, field

import numpy as np

from orbits.base.errors import InputError
from orbits.base.validate import check_finite, check_increasing

FORMAT = "tianqin-tdi-trajectory-1"


def save_tagged_npz(path, fmt, arrays, meta, inputs=()):
    """Write ``arrays`` to ``path`` (.npz) with a format tag and ``meta`` (a dict) as sorted JSON.

    Atomic (:func:`orbits.base.atomic.atomic_output`): the old file stays whole until the new one is complete; the
    file is written exactly at ``path`` (numpy adds no extension to an open file).
    """
    from orbits.base.atomic import atomic_output

    with atomic_output(path, inputs=inputs) as tmp, open(tmp, "wb") as fh:
        np.savez_compressed(fh, format=np.array(fmt), meta=np.array(json.dumps(meta, sort_keys=True)), **arrays)


def load_tagged_npz(path, fmt, what, required=()):
    """Read a file written by :func:`save_tagged_npz` with tag ``fmt``: (dict of arrays, meta dict).

    ``what`` names the kind of file in the errors ("trajectory", "interpolated-orbit"): a missing file, a
    file with another tag, an empty, truncated or garbage file, metadata that is not a JSON object, a missing
    array of ``required`` or a non-numeric one raise InputError naming the path, never another exception.
    """
    from orbits.base.validate import loads_json

    _check_zip_signature(path, what)
    try:
        with open(path, "rb") as fh, np.load(fh, allow_pickle=False) as data:  # fh: closed even if np.load fails
            if "format" not in data.files or str(data["format"]) != fmt:
                raise InputError(f"{path} is not {_article(what)} {what} file (no '{fmt}' format tag)")
            missing = [k for k in ("meta", *required) if k not in data.files]
            if missing:
                raise InputError(f"{what} file {path} lacks the array(s) {', '.join(missing)}")
            arrays = {k: data[k] for k in data.files if k not in ("format", "meta")}
            meta_text = str(data["meta"])
    except InputError:
        raise
    except FileNotFoundError:
        raise InputError(f"cannot read {what} file {path}: it does not exist") from None
    except IsADirectoryError:
        raise InputError(f"cannot read {what} file {path}: it is a directory") from None
    except MemoryError:
        raise InputError(f"{what} file {path} is too large to read") from None
    except Exception as exc:  # noqa: BLE001 - zip, zlib, format and pickle errors of a damaged file
        raise InputError(f"cannot read {what} file {path}: not a complete .npz file "
                         f"({type(exc).__name__}: {' '.join(str(exc).split())[:120]})") from None
    meta = loads_json(meta_text, f"the metadata of {what} file {path}")
    if not isinstance(meta, dict):
        raise InputError(f"the metadata of {what} file {path} is not a JSON object")
    for key, a in arrays.items():
        if a.dtype.kind not in "fiu" and key not in ("links",):
            raise InputError(f"{what} file {path}: array {key!r} holds {a.dtype} values, expected numbers")
    return arrays, meta


def _check_zip_signature(path, what):
    """InputError unless ``path`` is a readable regular file (:func:`orbits.base.validate.regular_input`: not a FIFO,
    device, folder or symbolic-link loop; at most :data:`orbits.base.validate.MAX_NPZ_BYTES`) starting with the zip
    signature of an .npz file."""
    from orbits.base.validate import MAX_NPZ_BYTES, regular_input

    path = regular_input(path, f"{what} file", MAX_NPZ_BYTES, missing_ok=True)
    try:
        with open(path, "rb") as fh:
            head = fh.read(4)
    except FileNotFoundError:
        raise InputError(f"cannot read {what} file {path}: it does not exist") from None
    except IsADirectoryError:
        raise InputError(f"cannot read {what} file {path}: it is a directory") from None
    except OSError as exc:
        raise InputError(f"cannot read {what} file {path}: {exc.strerror or exc}") from None
    if head != b"PK\x03\x04":
        raise InputError(f"cannot read {what} file {path}: not an .npz file"
                         + (" (it is empty)" if not head else " (no zip signature)"))


def read_format_tag(path, what="orbit"):
    """The format tag of a tagged .npz file (None if it has none); InputError if it is not a readable .npz."""
    _check_zip_signature(path, what)
    try:
        with open(path, "rb") as fh, np.load(fh, allow_pickle=False) as data:
            return str(data["format"]) if "format" in data.files else None
    except FileNotFoundError:
        raise InputError(f"cannot read {what} file {path}: it does not exist") from None
    except IsADirectoryError:
        raise InputError(f"cannot read {what} file {path}: it is a directory") from None
    except Exception as exc:  # noqa: BLE001 - zip, zlib, format and pickle errors of a damaged file
        raise InputError(f"cannot read {what} file {path}: not a complete .npz file ({type(exc).__name__})") from None


def _article(word):
    return "an" if word[:1] in "aeiou" else "a"


@dataclass(frozen=True)
class Trajectory:
    """Sampled states of ``n_sat`` satellites.

    t : array (N,) [s, TDB from t0], strictly monotonic
    position : array (n_sat, 3, N) [m]
    velocity : array (n_sat, 3, N) [m/s]
    meta : dict, JSON-serialisable (elements, force model, ephemeris, step, epoch, version)
    """

    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        t = np.asarray(self.t, dtype=float)
        r = np.asarray(self.position, dtype=float)
        v = np.asarray(self.velocity, dtype=float)
        if t.ndim != 1 or r.ndim != 3 or r.shape[1] != 3 or r.shape[2] != t.size or v.shape != r.shape:
            raise InputError(
                f"trajectory arrays have inconsistent shapes: t {t.shape}, position {r.shape}, "
                f"velocity {v.shape}; expected t (N,), position and velocity (n_sat, 3, N)"
            )
        if t.size < 2 or r.shape[0] < 1:
            raise InputError(f"a trajectory needs at least one satellite and two samples, got {r.shape[0]} and "
                             f"{t.size}")
        check_increasing(t, "trajectory time t", monotonic=True)
        check_finite(r, "trajectory positions")
        check_finite(v, "trajectory velocities")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "position", r)
        object.__setattr__(self, "velocity", v)

    @property
    def n_sat(self):
        return self.position.shape[0]

    @property
    def n_samples(self):
        return self.t.size

    def save(self, path, inputs=()):
        """Write to ``path`` (.npz, atomically) with the metadata as JSON."""
        save_tagged_npz(path, FORMAT, {"t": self.t, "position": self.position, "velocity": self.velocity}, self.meta,
                        inputs=inputs)

    @classmethod
    def load(cls, path):
        """Read a file written by :meth:`save`; a clear InputError for anything else."""
        arrays, meta = load_tagged_npz(path, FORMAT, "trajectory", required=("t", "position", "velocity"))
        try:
            return cls(arrays["t"], arrays["position"], arrays["velocity"], meta)
        except InputError as exc:
            raise InputError(f"trajectory file {path}: {exc}") from None
