"""Durations on the command line: one parser for every ``--duration`` (and ``--step``-like) option.

Two unit tables, because the commands' natural scales differ and "m" would be ambiguous in the second:

- :data:`CLOCK_UNITS` (``simulate``, ``orbit export``, ``gw-response``): s, m or min, h, d;
- :data:`MISSION_UNITS` (``snr``): also w, mo (1/12 Julian year) and yr or y (the Julian year,
  :data:`orbits.constants.JULIAN_YEAR`); a bare "m" is refused there.

A number without a unit is seconds. The text is matched by one regular expression, never evaluated.
"""

import math
import re

from orbits.base.errors import InputError
from orbits.constants import DAY, JULIAN_YEAR

CLOCK_UNITS = {"": 1.0, "s": 1.0, "m": 60.0, "min": 60.0, "h": 3600.0, "d": DAY}
MISSION_UNITS = {"": 1.0, "s": 1.0, "min": 60.0, "h": 3600.0, "d": DAY, "w": 7 * DAY,
                 "mo": JULIAN_YEAR / 12.0, "yr": JULIAN_YEAR, "y": JULIAN_YEAR}
_EXAMPLES = {id(CLOCK_UNITS): "1d, 6h, 30m or 3600s", id(MISSION_UNITS): "3mo, 5yr, 2w, 1d, 6h, 30min or 3600s"}
_NUMBER = r"([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)"


def parse_duration(text, name="--duration", units=CLOCK_UNITS):
    """Seconds (positive, finite) from ``text`` such as '1d', '6h' or '3600' in the unit table ``units``.

    >>> parse_duration("6h"), parse_duration("3mo", units=MISSION_UNITS) == JULIAN_YEAR / 4
    (21600.0, True)
    """
    names = "|".join(sorted((u for u in units if u), key=len, reverse=True))
    m = re.fullmatch(rf"\s*{_NUMBER}\s*({names})?\s*", str(text))
    if not m:
        raise InputError(f"{name} {str(text)[:60]!r} is not a duration: give e.g. "
                         f"{_EXAMPLES.get(id(units), '1d or 3600s')}")
    value = float(m.group(1)) * units[m.group(2) or ""]
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"{name} must be > 0, got {str(text)[:60]!r}")
    return value
