"""Physical constants and conventions of the toolkit, each with its source.

SI units throughout (m, s, rad). Time is seconds TDB from the epoch ``T0_MJD_TDB``.
GM values of the Sun, Moon and planets are *not* here: they come from the ephemeris'
own constants (see :mod:`orbits.ephemeris`). The Earth's GM and radius used by the
geopotential come from the EGM2008 file header (see :mod:`orbits.earth`).
"""

import math

C_LIGHT = 299_792_458.0  # [m/s] exact, SI definition of the metre (CGPM 1983)

# Epoch of the initial elements: MJD 64104.5 TDB = 2034-05-22 12:00:00 TDB (Zhou et al. 2021, Sec. II A).
T0_MJD_TDB = 64104.5
T0_JD_TDB = T0_MJD_TDB + 2_400_000.5  # [day] Julian date TDB

DAY = 86_400.0  # [s]
JULIAN_YEAR = 365.25 * DAY  # [s] IAU Julian year

# Obliquity of the ecliptic at J2000, 84381.448 arcsec (IAU 1976 value, used by the DE ephemerides
# to relate their ICRF-aligned equator to the J2000 ecliptic; Standish 1998, JPL IOM 312.F-98-048).
OBLIQUITY_J2000 = math.radians(84381.448 / 3600.0)  # [rad]

# RX J0806.3+1527, the reference source of the detector-plane normal (ecliptic J2000;
# the value TianQin papers use: Luo et al. 2016, CQG 33, 035010).
RXJ0806_ECL_LON = math.radians(120.5)  # [rad]
RXJ0806_ECL_LAT = math.radians(-4.7)  # [rad]

# Nominal constellation (Zhou et al. 2021, Sec. II A): radius 1e5 km, arm sqrt(3) x 1e5 km.
NOMINAL_RADIUS = 1.0e8  # [m]
NOMINAL_ARM = math.sqrt(3.0) * NOMINAL_RADIUS  # [m]
