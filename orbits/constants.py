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

# Earth GM and reference radius of EGM2008 (Pavlis et al. 2012, JGR 117, B04406; the header of
# orbits/data/egm2008_degree30.txt). Used for elements -> state, the monopole and the geopotential.
GM_EARTH_EGM2008 = 3.986004415e14  # [m^3/s^2]
R_EARTH_EGM2008 = 6_378_136.3  # [m]

# UT1 for 2034-2039 (orbits.earth): no Earth orientation data exist, so UT1 - UTC = 0 and
# TAI - UTC = 37 s (the value since 2017-01-01, IERS Bulletin C; no new leap seconds assumed);
# with TT - TAI = 32.184 s this gives UT1 = TT - 69.184 s.
TT_MINUS_UT1_ASSUMED = 69.184  # [s]
