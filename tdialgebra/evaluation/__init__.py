"""Numeric evaluation of combinations against a light-time provider.

Delta t of a loop (:mod:`.compile`), the noise comparison (:mod:`.noise`); the time-domain processor and
simulator and the sensitivity (GW response over secondary noise) live here too. Depends on the algebra and
on the provider protocol (:mod:`.provider`), never on the internals of :mod:`orbits`.
"""
