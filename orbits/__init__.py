"""orbits: TianQin's three satellites, from Kepler elements to the six links' light travel times.

Zhou et al. 2021 (PRD 103, 103026), Sec. II: force model, RKF7(8) integration, constellation
stability, particle-swarm optimisation, Chebyshev interpolation; plus the light-time equation.

The bottom layer (ARCHITECTURE.md): imports nothing of :mod:`tdialgebra`. It is also the one home of what
every layer shares: the error types (:mod:`orbits.errors`), the link table of which satellite sends and
receives on each link (:mod:`orbits.links`) and the progress reporter (:mod:`orbits.progress`).
"""

__version__ = "0.1.0"
