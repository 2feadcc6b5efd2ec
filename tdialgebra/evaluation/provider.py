"""The light-time provider protocol: all that numeric evaluation needs from an orbit.

Any object with these members is a provider: :class:`orbits.lighttime.LightTimes` (an interpolated
orbit), :class:`tdialgebra.evaluation.compile.ResampledArms`, the synthetic arms of
:mod:`tdialgebra.evaluation.compile`, or a lisaorbits file read by :mod:`tdialgebra.io`.

Optional: ``per_sample = True`` declares delays that carry noise (a LISA Instrument file's measured
pseudo-ranges: ranging noise, and the jitter of the satellites' clocks when they deviate from TPS); the
time-domain kernels then evaluate them at every sample instead of interpolating between nodes
(:meth:`tdialgebra.evaluation.timedomain.process.Processor.shifts`).

Link names are the project's (``"1"``, ``"2"``, ``"3"``, ``"1'"``, ``"2'"``, ``"3'"``; docs/design.md, "Conventions");
times are reception times [s, TDB from t0].
"""

from typing import Protocol, runtime_checkable


@runtime_checkable
class LightTimeProvider(Protocol):
    """``L(link, t)`` [s] and ``Ldot(link, t)`` [s/s] for reception times ``t`` [s]; ``span`` = (t_lo, t_hi) [s]."""

    span: tuple

    def L(self, link, t): ...

    def Ldot(self, link, t): ...


@runtime_checkable
class PositionProvider(Protocol):
    """Optional, for GW responses (:mod:`tdialgebra.evaluation.gw.response`): spacecraft positions.

    ``position(sat, t)`` -> (3,) + t.shape [m] of spacecraft ``sat`` (1, 2, 3) at times ``t`` [s, TDB from t0],
    in the frame of the orbit: geocentric with ICRF-aligned (equatorial) axes for the project's orbits, the
    lisaorbits file's frame for a lisaorbits file (ICRS axes too). ``span`` = (t_lo, t_hi) [s] where it is
    defined. The evaluation layer never reads an orbit itself: :mod:`tdialgebra.io.positions` makes one from an
    orbit file, and a caller may pass any object with these members (e.g. arrays wrapped in an interpolant).
    """

    span: tuple

    def position(self, sat, t): ...
