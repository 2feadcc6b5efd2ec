"""A synthetic three-satellite trajectory for tests that need an orbit file without an integration."""

import numpy as np

DAY = 86400.0


def circular(t, source="test"):
    """A :class:`orbits.trajectory.Trajectory` at times ``t`` [s]: three satellites 120 deg apart on one
    inclined, slightly flattened geocentric ellipse of radius 1e8 m and period 3.65 d (TianQin's size)."""
    from orbits.trajectory import Trajectory

    r, v = [], []
    for k in range(3):
        w = 2 * np.pi / (3.65 * DAY)
        ph = w * t + 2 * np.pi * k / 3
        r.append(1e8 * np.array([np.cos(ph), 0.9 * np.sin(ph), 0.436 * np.sin(ph)]))
        v.append(1e8 * w * np.array([-np.sin(ph), 0.9 * np.cos(ph), 0.436 * np.cos(ph)]))
    return Trajectory(t, np.array(r), np.array(v), {"source": source})
