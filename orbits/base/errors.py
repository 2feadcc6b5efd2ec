"""Typed errors shared by the whole toolkit (one home, at the bottom of the layers).

Every error raised for bad user input is an :class:`InputError`; its message names the
bad value and what is allowed. The command line turns it into one line on stderr and
exit status 2, never a traceback.
"""

import math


class InputError(ValueError):
    """Bad input from a user: the message says what was wrong and what is allowed."""


class LoopError(InputError):
    """A loop (photon path) that is malformed: steps that do not join, or a path that does not close."""


class ParseError(InputError):
    """A string in the paper's arrow or y notation that cannot be read.

    ``position`` is the 0-based character offset where reading failed.
    """

    def __init__(self, message, text=None, position=None):
        if text is not None and position is not None:
            shown = text if len(text) <= 120 else text[:100] + f"... ({len(text)} characters)"
            message = f"{message} at position {position} of {shown!r}"
        super().__init__(message)
        self.text = text
        self.position = position


def check_positive(value, name):
    """``float(value)`` if it is a finite number > 0, else :class:`InputError` naming ``name``.

    >>> check_positive(600, "--cadence")
    600.0
    """
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if isinstance(value, bool) or not (math.isfinite(number) and number > 0):
        raise InputError(f"{name} = {value!r}; allowed: a positive number")
    return number


class EphemerisRangeError(InputError):
    """Times outside the span an ephemeris (or interpolated orbit) covers."""
