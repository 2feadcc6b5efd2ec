"""tdialgebra: symbolic TDI combinations (loops, delay operators, closure) and their numeric Delta t.

Never imports :mod:`orbits`: numeric evaluation needs only a light-time provider, any object with
``L(link, t)`` returning light times [s] for reception times ``t`` [s, TDB from t0].
"""

__version__ = "0.1.0"
