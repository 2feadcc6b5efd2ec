"""The light-time provider protocol: all that numeric evaluation needs from an orbit.

Any object with these members is a provider: :class:`orbits.lighttime.LightTimes` (an interpolated
orbit), :class:`tdialgebra.evaluation.compile.ResampledArms`, the synthetic arms of
:mod:`tdialgebra.evaluation.compile`, or a lisaorbits file read by :mod:`tdialgebra.io`.

Link names are the project's (``"1"``, ``"2"``, ``"3"``, ``"1'"``, ``"2'"``, ``"3'"``; DESIGN, "Conventions");
times are reception times [s, TDB from t0].
"""

from typing import Protocol, runtime_checkable


@runtime_checkable
class LightTimeProvider(Protocol):
    """``L(link, t)`` [s] and ``Ldot(link, t)`` [s/s] for reception times ``t`` [s]; ``span`` = (t_lo, t_hi) [s]."""

    span: tuple

    def L(self, link, t): ...

    def Ldot(self, link, t): ...
