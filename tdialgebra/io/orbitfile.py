"""Orbit files as light-time providers: a Chebyshev orbit (``tqtdi orbit fit``) or a trajectory ``.npz``.

The one place below the application where an orbit file becomes the provider protocol of
:mod:`tdialgebra.evaluation.provider` (``L(link, t)``, ``Ldot(link, t)``, ``span``).
"""

import numpy as np

from orbits.errors import InputError
from tdialgebra.evaluation.compile import ResampledArms

DEFAULT_RESAMPLE_STEP = 300.0  # [s] grid of ResampledArms (error at the 1e-15 s floor on TianQin)


def load_provider(path, exact=False, resample_step=DEFAULT_RESAMPLE_STEP):
    """Light-time provider from an orbit file: a Chebyshev orbit (``tqtdi orbit fit``) or a trajectory.

    The orbit's :class:`orbits.lighttime.LightTimes` is wrapped in :class:`ResampledArms` (cubic Hermite
    on a ``resample_step`` grid; its difference from the direct provider is at the 1e-15 s rounding floor
    of a 16-link Delta t) unless ``exact``.
    """
    from orbits.chebyshev import ChebyshevOrbit

    try:
        data = np.load(path, allow_pickle=False)
        keys = set(data.files)
        data.close()
    except FileNotFoundError:
        raise InputError(f"orbit file {path!r} does not exist (make one with 'tqtdi orbit fit')") from None
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read orbit file {path!r}: {exc}") from None
    if {"position", "velocity"} <= keys:  # a Trajectory: fit it first
        from orbits.trajectory import Trajectory

        orbit = ChebyshevOrbit.fit(Trajectory.load(path))
    else:
        orbit = ChebyshevOrbit.load(path)
    return provider_from_orbit(orbit, exact=exact, resample_step=resample_step)


def provider_from_orbit(orbit, exact=False, resample_step=DEFAULT_RESAMPLE_STEP):
    """LightTimes of a ChebyshevOrbit, resampled unless ``exact`` (see :func:`load_provider`)."""
    from orbits.lighttime import LightTimes

    lt = LightTimes(orbit)
    if exact:
        return lt
    r = ResampledArms(lt, None, resample_step)
    r.Lddot_source = lt  # second derivatives for the leading-residual comparison
    return r
