"""SPK export (DAF written by tdialgebra.io.spk) read back by jplephem: agrees with the series to 1e-6 m."""

import numpy as np
import pytest
from jplephem.spk import SPK

from orbits.base.errors import InputError
from orbits.chebyshev import ChebyshevOrbit
from orbits.trajectory import Trajectory
from tdialgebra.io.spk import DEFAULT_NAIF_IDS, T0_SECONDS_PAST_J2000, spk_position, write_spk

DAY = 86400.0


def circular_orbit(t, phase, radius=1.0e8, period=3.65 * DAY, tilt=0.3):
    w = 2 * np.pi / period
    c, s = np.cos(w * t + phase), np.sin(w * t + phase)
    r = radius * np.array([c, np.cos(tilt) * s, np.sin(tilt) * s])
    v = radius * w * np.array([-s, np.cos(tilt) * c, np.sin(tilt) * c])
    return r, v


@pytest.fixture(scope="module")
def orbit():
    t = 2.0e7 + np.arange(0.0, 2.25 * DAY + 1, 3600.0)  # 4.5 segments: a shorter last one
    states = [circular_orbit(t, 2 * np.pi * k / 3) for k in range(3)]
    traj = Trajectory(t, np.array([s[0] for s in states]), np.array([s[1] for s in states]))
    return ChebyshevOrbit.fit(traj)


@pytest.mark.parametrize("data_type", [2, 3])
def test_spk_round_trip(tmp_path, orbit, data_type):
    path = tmp_path / "tq.bsp"
    write_spk(orbit, path, data_type=data_type)
    tt = np.sort(np.random.default_rng(1).uniform(*orbit.span, 3000))
    tt[:2] = orbit.span
    for sat, naif in enumerate(DEFAULT_NAIF_IDS, start=1):
        r, v = spk_position(path, naif, tt)
        assert np.max(np.abs(r - orbit.position(tt, sat=sat))) < 1e-6  # [m]
        assert np.max(np.abs(v - orbit.velocity(tt, sat=sat))) < 1e-9  # [m/s]
    with SPK.open(str(path)) as kernel:
        segs = [s for s in kernel.segments if s.target == DEFAULT_NAIF_IDS[0]]
        assert len(segs) == 2 and {s.data_type for s in segs} == {data_type}
        assert segs[0].center == 399 and segs[0].frame == 1
        assert min(s.start_second for s in segs) == T0_SECONDS_PAST_J2000 + orbit.span[0]
        assert "TianQin" in kernel.comments()
        if data_type == 3:
            # the type-3 velocity series, read directly, equals the derivative of the position series
            seg = kernel[399, DEFAULT_NAIF_IDS[1]]
            day = np.floor(tt / DAY)
            sel = (T0_SECONDS_PAST_J2000 + tt >= seg.start_second) & (T0_SECONDS_PAST_J2000 + tt <= seg.end_second)
            comp = seg.compute(2464105.0 + day[sel], (tt[sel] - day[sel] * DAY) / DAY)
            assert np.max(np.abs(comp[3:] * 1e3 - orbit.velocity(tt[sel], sat=2))) < 1e-9


def test_spk_rejects_bad_arguments(tmp_path, orbit):
    with pytest.raises(InputError, match="data type"):
        write_spk(orbit, tmp_path / "x.bsp", data_type=9)
    with pytest.raises(InputError, match="NAIF ids"):
        write_spk(orbit, tmp_path / "x.bsp", naif_ids=(-1, -1, -2))
