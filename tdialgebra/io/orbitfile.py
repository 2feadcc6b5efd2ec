"""Orbit files as light-time providers: a Chebyshev orbit (``tqtdi orbit fit``), a trajectory ``.npz``, or a
lisaorbits-format HDF5 file (lisaorbits' own, LISA's or Taiji's, or ``tqtdi orbit export``; read by
:mod:`tdialgebra.io.lisaorbits`).

The one place below the application where an orbit file becomes the provider protocol of
:mod:`tdialgebra.evaluation.provider` (``L(link, t)``, ``Ldot(link, t)``, ``span``).
"""

from orbits.base.errors import InputError
from tdialgebra.evaluation.compile import ResampledArms

DEFAULT_RESAMPLE_STEP = 300.0  # [s] grid of ResampledArms (error at the 1e-15 s floor on TianQin)


def load_provider(path, exact=False, resample_step=DEFAULT_RESAMPLE_STEP):
    """Light-time provider from an orbit file: a Chebyshev orbit (``tqtdi orbit fit``), a trajectory, or a
    lisaorbits HDF5 file (recognised by its HDF5 signature; its own cubic Hermite interpolation of the file's
    light times and rates, :class:`tdialgebra.io.lisaorbits.LisaOrbitsArms`, whatever ``exact``).

    The orbit's :class:`orbits.lighttime.LightTimes` is wrapped in :class:`ResampledArms` (cubic Hermite
    on a ``resample_step`` grid; its difference from the direct provider is at the 1e-15 s rounding floor
    of a 16-link Delta t) unless ``exact``.

    Parameters
    ----------
    path : str or path
        The orbit file (its format is read from its content, not its name).
    exact : bool
        Return the light-time solution itself, not its resampled form.
    resample_step : float
        Grid of the resampled form [s].

    Returns
    -------
    provider
        ``L(link, t)`` [s], ``Ldot(link, t)``, ``span`` [s] (:mod:`tdialgebra.evaluation.provider`).

    Raises
    ------
    orbits.base.errors.InputError
        A missing, empty, truncated or foreign file, named in one line.
    """
    from orbits import chebyshev, trajectory
    from orbits.chebyshev import ChebyshevOrbit
    from tdialgebra.io.filekind import require_orbit
    from tdialgebra.io.lisaorbits import is_lisaorbits_file, load_lisaorbits

    if path is None or not str(path).strip():
        raise InputError("give an orbit file (make one with 'tqtdi orbit fit')")
    require_orbit(path)  # issue 27: a measurement file or TDI output named as such, not "not a lisaorbits file"
    if is_lisaorbits_file(path):
        return load_lisaorbits(path)
    tag = trajectory.read_format_tag(path, "orbit")
    if tag == trajectory.FORMAT:  # a Trajectory: fit it first
        orbit = ChebyshevOrbit.fit(trajectory.Trajectory.load(path))
    elif tag == chebyshev.FORMAT:
        orbit = ChebyshevOrbit.load(path)
    else:
        raise InputError(f"{path} is neither an interpolated orbit ('tqtdi orbit fit') nor a trajectory "
                         f"('tqtdi orbit integrate'): format tag {tag!r}")
    return provider_from_orbit(orbit, exact=exact, resample_step=resample_step)


def provider_from_orbit(orbit, exact=False, resample_step=DEFAULT_RESAMPLE_STEP):
    """The six links' light times of a :class:`~orbits.chebyshev.ChebyshevOrbit` as a provider.

    :class:`orbits.lighttime.LightTimes` (the light-time equation with the Earth's Shapiro delay, fitted
    piecewise), resampled on a ``resample_step`` grid unless ``exact`` (see :func:`load_provider`).

    Parameters
    ----------
    orbit : orbits.chebyshev.ChebyshevOrbit
        The interpolated orbit.
    exact : bool
        Return the :class:`~orbits.lighttime.LightTimes` itself.
    resample_step : float
        Grid of the resampled form [s].
    """
    from orbits.lighttime import LightTimes

    lt = LightTimes(orbit)
    if exact:
        return lt
    r = ResampledArms(lt, None, resample_step)
    r.Lddot_source = lt  # second derivatives for the leading-residual comparison
    return r
