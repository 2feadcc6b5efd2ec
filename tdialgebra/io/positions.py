"""Spacecraft positions from an orbit file: the optional position provider of
:mod:`tdialgebra.evaluation.provider` (``position(sat, t)``, ``span``), for GW responses.

- A Chebyshev orbit (``tqtdi orbit fit``) or a trajectory (fitted on load): the orbit's own series,
  :meth:`orbits.chebyshev.ChebyshevOrbit.position` (geocentric, ICRF-aligned axes).
- A lisaorbits-format file (``tqtdi orbit export``, lisaorbits' own, LISA's, Taiji's): cubic Hermite
  interpolation of its ``tcb/x`` with the velocities ``tcb/v`` as slopes, error <= dt^4 / 384 max|d4x/dt4|
  (de Boor 1978, Ch. II): 4e-10 m on TianQin at dt = 10 s (|d4x/dt4| ~ omega^4 r, omega = 2 pi / 3.65 d),
  8e-7 m at 60 s. Frame and time axis are the file's (ICRS axes; the project's exports are geocentric).
"""

import numpy as np

from orbits.base.errors import InputError

#: Largest relative disagreement of ``|x_i - x_j| / c`` with a file's light time of link ij (FilePositions).
GEOMETRY_TOLERANCE = 1e-3
C_LIGHT = 299_792_458.0


def _check_geometry(x, light_times, path, name):
    """InputError unless the positions x (size, 3, 3) [m] span the file's light times (size, 6) [s] (LISA's link
    order 12, 23, 31, 13, 32, 21: received at i, emitted by j) to GEOMETRY_TOLERANCE (FilePositions)."""
    for k, (i, j) in enumerate(((1, 2), (2, 3), (3, 1), (1, 3), (3, 2), (2, 1))):
        d = np.sqrt(np.sum((x[:, i - 1, :] - x[:, j - 1, :]) ** 2, axis=1)) / C_LIGHT
        rel = np.abs(d - light_times[:, k]) / light_times[:, k]
        n = int(np.argmax(rel))
        if rel[n] > GEOMETRY_TOLERANCE:
            raise InputError(f"{str(path)!r}: tcb/x puts S{i} and S{j} {d[n]:.6g} light-seconds apart at sample {n}, but "
                             f"{name} of link {i}{j} is {light_times[n, k]:.6g} s; allowed: positions that agree with the "
                             f"light times to {GEOMETRY_TOLERANCE:g} (relative)")


def _check_velocities(x, vel, dt, path):
    """InputError unless ``tcb/v`` is the time derivative of ``tcb/x`` (FilePositions interpolates the positions
    with both as cubic Hermite values and slopes, so inconsistent velocities bend every interpolated position):
    :func:`tdialgebra.io.filecheck.derivative_mismatch`, the central differences of the positions against the
    velocities within their own truncation error."""
    from tdialgebra.io.filecheck import derivative_mismatch

    err, tol, k, central = derivative_mismatch(x, vel, dt)
    if err > tol:
        n, sat, axis = k[0], k[1] + 1, "xyz"[k[2]]
        raise InputError(f"{str(path)!r}: tcb/v of S{sat} ({axis}) at sample {n} = {float(vel[k]):.6g} m/s, but "
                         f"the central difference of tcb/x gives {central:.6g} m/s; allowed: velocities that "
                         f"agree with the positions' finite differences to {tol:.3g} m/s")


class OrbitPositions:
    """Positions of a :class:`orbits.chebyshev.ChebyshevOrbit`: ``position(sat, t)`` -> (3,) + t.shape [m]."""

    def __init__(self, orbit):
        self.orbit = orbit
        self.span = tuple(float(x) for x in orbit.span)

    def position(self, sat, t):
        return self.orbit.position(np.asarray(t, dtype=float), sat=int(sat))


class FilePositions:
    """Cubic Hermite interpolation of a lisaorbits file's ``tcb/x`` (values) and ``tcb/v`` (slopes).

    The file is validated by content before any numeric use (issue 19): its header and light times by
    :func:`tdialgebra.io.filecheck.check_lisaorbits_file` (the validator :class:`tdialgebra.io.lisaorbits.
    LisaOrbitsArms` uses), ``tcb/x`` and ``tcb/v`` as real (size, 3, 3) datasets inside the file, finite, within
    :data:`orbits.base.validate.MAX_DISTANCE_M` and :data:`orbits.base.validate.MAX_SPEED_M_S`, a constellation
    (:func:`orbits.base.validate.check_constellation`), and consistent with the file's own light times: at every
    sample ``|x_i - x_j| / c`` agrees with ``tcb/ltt`` of link ij to :data:`GEOMETRY_TOLERANCE` (the distance
    at one instant differs from c L by the motion during the light time, v L / (c L) = v / c <= 1e-4 for LISA's
    30 km/s, and by the Shapiro delay, 1e-5 s of LISA's 8 s), so positions scaled, shifted or swapped against
    the light times are refused instead of giving a silently wrong response.
    """

    def __init__(self, path):
        from orbits.base import validate as v
        from tdialgebra.io import filecheck as fc
        from tdialgebra.io.hdf5 import open_hdf5

        f = open_hdf5(path, "orbit file", kind="an HDF5 orbit file")
        try:
            light = "tcb/ltt" if fc.dataset(f, "tcb/ltt", str(path), required=False) is not None else "tps/ppr"
            info = fc.check_lisaorbits_file(f, str(path), light, {"tcb/ltt": "tcb/d_ltt", "tps/ppr": "tps/d_ppr"}[light])
            size = info["size"]
            arrays = {}
            for name, bound, unit in (("tcb/x", v.MAX_DISTANCE_M, "m"), ("tcb/v", v.MAX_SPEED_M_S, "m/s")):
                ds = fc.float_dataset(fc.dataset(f, name, str(path)), name, str(path), shape=(size, 3, 3))
                arrays[name] = fc.read_checked(ds, name, str(path), abs_max=bound, unit=unit)
        except InputError:
            raise
        except Exception as exc:  # a damaged file can fail anywhere inside h5py
            raise InputError(f"{str(path)!r} is damaged or truncated: {' '.join(str(exc).split())[:200]}") from None
        finally:
            f.close()
        self.t0, self.dt = info["t0"], info["dt"]
        x, vel = arrays["tcb/x"], arrays["tcb/v"]
        v.check_constellation(np.moveaxis(x, 0, -1), np.moveaxis(vel, 0, -1), f"orbit file {str(path)!r} tcb/x, tcb/v")
        _check_geometry(x, info["values"], path, light)
        _check_velocities(x, vel, self.dt, path)
        self.x, self.v = x, vel
        self.span = (self.t0, self.t0 + self.dt * (size - 1))

    def position(self, sat, t):
        t = np.asarray(t, dtype=float)
        flat = t.ravel()
        lo, hi = self.span
        if flat.size and (flat.min() < lo - 1e-9 or flat.max() > hi + 1e-9):
            raise InputError(f"times {flat.min():.3f} .. {flat.max():.3f} s outside the orbit file's span {lo:.3f} .. {hi:.3f} s")
        s = (flat - self.t0) / self.dt
        j = np.clip(np.floor(s).astype(np.int64), 0, self.x.shape[0] - 2)
        u = s - j
        h00 = (1 + 2 * u) * (1 - u) ** 2
        h10 = u * (1 - u) ** 2
        h01 = u * u * (3 - 2 * u)
        h11 = u * u * (u - 1)
        i = int(sat) - 1
        x0, x1 = self.x[j, i, :].T, self.x[j + 1, i, :].T
        v0, v1 = self.v[j, i, :].T, self.v[j + 1, i, :].T
        out = h00 * x0 + h01 * x1 + self.dt * (h10 * v0 + h11 * v1)
        return out.reshape((3,) + t.shape)


def load_positions(path):
    """The position provider of an orbit file (module docstring)."""
    from orbits import chebyshev, trajectory
    from orbits.chebyshev import ChebyshevOrbit
    from tdialgebra.io.filekind import require_orbit
    from tdialgebra.io.lisaorbits import is_lisaorbits_file

    if path is None or not str(path).strip():
        raise InputError("give an orbit file (make one with 'tqtdi orbit fit')")
    require_orbit(path)  # issue 27: a file of another kind named as such
    if is_lisaorbits_file(path):
        return FilePositions(path)
    tag = trajectory.read_format_tag(path, "orbit")
    if tag == trajectory.FORMAT:
        return OrbitPositions(ChebyshevOrbit.fit(trajectory.Trajectory.load(path)))
    if tag == chebyshev.FORMAT:
        return OrbitPositions(ChebyshevOrbit.load(path))
    raise InputError(f"{path} is neither an interpolated orbit ('tqtdi orbit fit') nor a trajectory: format tag {tag!r}")


__all__ = ["OrbitPositions", "FilePositions", "load_positions"]
