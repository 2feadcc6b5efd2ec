"""Gravitational-wave signals on the flexing orbit: sources (:mod:`.sources`) and the six link responses
(:mod:`.response`). docs/design.md, "Gravitational-wave signals"; README, "Gravitational-wave signals"."""

from tdialgebra.evaluation.gw.sources import (
    ECLIPTIC_TO_EQUATORIAL,
    GalacticBinary,
    StrainTable,
    lisagwresponse_parameters,
    sky_basis,
)

__all__ = ["GalacticBinary", "StrainTable", "sky_basis", "ECLIPTIC_TO_EQUATORIAL", "lisagwresponse_parameters"]
