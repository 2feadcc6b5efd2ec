"""Typed errors of the orbits package."""

from tdialgebra.errors import InputError


class EphemerisRangeError(InputError):
    """Times outside the span an ephemeris (or interpolated orbit) covers."""


__all__ = ["InputError", "EphemerisRangeError"]
