"""Shared fixtures of the interop tests: a short TianQin-like orbit and its lisaorbits-format export.

The orbit is analytic (three satellites on one circular geocentric orbit of radius 1e8 m, 120 deg apart,
period 3.65 d: TianQin's size, arms ~0.577 s), fitted by the project's Chebyshev interpolation, so the
fixture costs a fraction of a second instead of an integration.
"""

import numpy as np

RADIUS = 1.0e8  # [m]
#: PyTDI's own definitions (pytdi/michelson.py, pytdi/sagnac.py): name -> (module, attribute, the path string
#: the object is built from).
PYTDI_DEFINITIONS = {
    "X1": ("michelson", "X1_ETA", "12131 -12131"),
    "X2": ("michelson", "X2_ETA", "131212131 -121313121"),
    "ALPHA1": ("sagnac", "ALPHA1_ETA", "1321 -1321"),
    "ALPHA2": ("sagnac", "ALPHA2_ETA", "1231321 -1321231"),
}
PERIOD = 3.65 * 86400.0  # [s]


def tianqin_like_orbit(days=1.0, inclination=0.3):
    """A :class:`orbits.chebyshev.ChebyshevOrbit` of an equilateral, rigidly rotating TianQin-sized triangle."""
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.trajectory import Trajectory

    t = np.arange(0.0, days * 86400.0 + 1.0, 3600.0)
    w = 2 * np.pi / PERIOD
    r, v = [], []
    ci, si = np.cos(inclination), np.sin(inclination)
    for k in range(3):
        ph = w * t + 2 * np.pi * k / 3
        x, y = RADIUS * np.cos(ph), RADIUS * np.sin(ph)
        vx, vy = -RADIUS * w * np.sin(ph), RADIUS * w * np.cos(ph)
        r.append([x, ci * y, si * y])
        v.append([vx, ci * vy, si * vy])
    return ChebyshevOrbit.fit(Trajectory(t, np.array(r), np.array(v)))


def pytdi_combinations():
    """{name: (PyTDI combination object, path string)} of :data:`PYTDI_DEFINITIONS` (needs pytdi)."""
    import importlib

    return {name: (getattr(importlib.import_module(f"pytdi.{mod}"), attr), string)
            for name, (mod, attr, string) in PYTDI_DEFINITIONS.items()}
