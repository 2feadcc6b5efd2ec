"""orbits: TianQin's three satellites, from Kepler elements to the six links' light travel times.

Zhou et al. 2021 (PRD 103, 103026), Sec. II: force model, RKF7(8) integration, constellation
stability, particle-swarm optimisation, Chebyshev interpolation; plus the light-time equation.
"""

__version__ = "0.1.0"
