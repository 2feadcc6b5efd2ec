"""Trajectory: the integrator's samples of the satellites' states, saved and loaded as ``.npz``.

Frame: geocentric, equatorial, ICRF-aligned (the frame of DE421). Units: m, m/s, s TDB from t0.
Array layout follows the habit of ``(3, N)`` vectors: ``position[k]`` is a ``(3, N)`` array for
satellite k (0-based: index 0 is S1).
"""

import json
from dataclasses import dataclass, field

import numpy as np

from orbits.errors import InputError

FORMAT = "tianqin-tdi-trajectory-1"


def save_tagged_npz(path, fmt, arrays, meta):
    """Write ``arrays`` to ``path`` (.npz) with a format tag and ``meta`` (a dict) as sorted JSON."""
    np.savez_compressed(path, format=np.array(fmt), meta=np.array(json.dumps(meta, sort_keys=True)), **arrays)


def load_tagged_npz(path, fmt, what):
    """Read a file written by :func:`save_tagged_npz` with tag ``fmt``: (dict of arrays, meta dict).

    ``what`` names the kind of file in the errors ("trajectory", "interpolated-orbit"): a file with another
    tag, or one that is not a readable .npz, raises InputError naming the path.
    """
    try:
        with np.load(path, allow_pickle=False) as data:
            if "format" not in data.files or str(data["format"]) != fmt:
                raise InputError(f"{path} is not {_article(what)} {what} file (no '{fmt}' format tag)")
            arrays = {k: data[k] for k in data.files if k not in ("format", "meta")}
            return arrays, json.loads(str(data["meta"]))
    except (OSError, ValueError, KeyError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"cannot read {what} file {path}: {exc}") from None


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
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "position", r)
        object.__setattr__(self, "velocity", v)

    @property
    def n_sat(self):
        return self.position.shape[0]

    @property
    def n_samples(self):
        return self.t.size

    def save(self, path):
        """Write to ``path`` (.npz) with the metadata as JSON."""
        save_tagged_npz(path, FORMAT, {"t": self.t, "position": self.position, "velocity": self.velocity}, self.meta)

    @classmethod
    def load(cls, path):
        """Read a file written by :meth:`save`; a clear InputError for anything else."""
        arrays, meta = load_tagged_npz(path, FORMAT, "trajectory")
        try:
            return cls(arrays["t"], arrays["position"], arrays["velocity"], meta)
        except KeyError as exc:
            raise InputError(f"trajectory file {path} lacks the array {exc}") from None
