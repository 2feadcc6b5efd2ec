"""Trajectory: the integrator's samples of the satellites' states, saved and loaded as ``.npz``.

Frame: geocentric, equatorial, ICRF-aligned (the frame of DE421). Units: m, m/s, s TDB from t0.
Array layout follows the habit of ``(3, N)`` vectors: ``position[k]`` is a ``(3, N)`` array for
satellite k (0-based: index 0 is S1).
"""

import json
from dataclasses import dataclass, field

import numpy as np

from .errors import InputError

FORMAT = "tianqin-tdi-trajectory-1"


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
        np.savez_compressed(
            path,
            format=np.array(FORMAT),
            t=self.t,
            position=self.position,
            velocity=self.velocity,
            meta=np.array(json.dumps(self.meta, sort_keys=True)),
        )

    @classmethod
    def load(cls, path):
        """Read a file written by :meth:`save`; a clear InputError for anything else."""
        try:
            with np.load(path, allow_pickle=False) as data:
                if "format" not in data.files or str(data["format"]) != FORMAT:
                    raise InputError(f"{path} is not a trajectory file (no '{FORMAT}' format tag)")
                return cls(data["t"], data["position"], data["velocity"], json.loads(str(data["meta"])))
        except (OSError, ValueError, KeyError) as exc:
            if isinstance(exc, InputError):
                raise
            raise InputError(f"cannot read trajectory file {path}: {exc}") from None
