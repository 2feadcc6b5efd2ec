"""An SPK (.bsp) file through orbits.ephemeris: a small type-2 SPK written from DE421's own
coefficients (the layout of JPL's DE SPK files: barycentres, Sun, EMB->Moon, EMB->Earth) must give
the positions of the package path, which evaluates the same polynomials by a different code path."""

import struct

import numpy as np
import pytest

from orbits.base.errors import EphemerisRangeError
from orbits.constants import DAY, T0_JD_TDB
from orbits.ephemeris import BODIES, load_ephemeris

J2000_JD = 2451545.0
_SERIES = {1: "mercury", 2: "venus", 3: "earthmoon", 4: "mars", 5: "jupiter", 6: "saturn", 7: "uranus",
           8: "neptune", 9: "pluto", 10: "sun"}


def _empty_daf(path):
    """A little-endian DAF/SPK with ND = 2, NI = 6 and one empty summary record (NAIF DAF Required Reading)."""
    from jplephem.daf import FTPSTR

    rec = struct.pack("<8sII60sIII8s603s28s297s", b"DAF/SPK ", 2, 6, b"test kernel".ljust(60), 2, 2,
                      3 * 128 + 1, b"LTL-IEEE", b"\0" * 603, FTPSTR, b"\0" * 297)
    summary = struct.pack("<ddd", 0.0, 0.0, 0.0).ljust(1024, b"\0")
    names = b" " * 1024
    path.write_bytes(rec + summary + names)


def _write_spk(path, jpl, first_day, last_day):
    from jplephem.daf import DAF

    _empty_daf(path)
    span = jpl.jomega - jpl.jalpha

    def segment(daf, coef, target, center, scale=1.0):
        n_sets, _, n_coef = coef.shape
        dps = span / n_sets
        i0 = int(np.floor((T0_JD_TDB + first_day - jpl.jalpha) / dps))
        i1 = int(np.ceil((T0_JD_TDB + last_day - jpl.jalpha) / dps))
        init = (jpl.jalpha + i0 * dps - J2000_JD) * DAY
        intlen = dps * DAY
        records = []
        for k, i in enumerate(range(i0, i1)):
            mid = init + (k + 0.5) * intlen
            records.append(np.concatenate([[mid, intlen / 2], scale * coef[i].ravel()]))
        data = np.concatenate(records + [[init, intlen, 2 + 3 * n_coef, len(records)]])
        start, end = init, init + (i1 - i0) * intlen
        daf.add_array(f"DE421 {target} wrt {center}".encode(), (start, end, target, center, 1, 2), data)

    with open(path, "r+b") as f:
        daf = DAF(f)
        for target, name in _SERIES.items():
            segment(daf, jpl.load(name), target, 0)
        moon = jpl.load("moon")
        segment(daf, moon, 301, 3, jpl.EMRAT / (1.0 + jpl.EMRAT))
        segment(daf, moon, 399, 3, -1.0 / (1.0 + jpl.EMRAT))


def test_spk_file_matches_package(tmp_path):
    import de421
    from jplephem.ephem import Ephemeris

    path = tmp_path / "de421_piece.bsp"
    _write_spk(path, Ephemeris(de421), -40.0, 80.0)
    spk = load_ephemeris(str(path))
    pkg = load_ephemeris()
    assert spk.span[0] <= -32 * DAY and spk.span[1] >= 64 * DAY
    assert spk.gm == pkg.gm  # an SPK carries no constants: DE421's GM values
    t = np.linspace(-30 * DAY, 60 * DAY, 301)
    a, b = spk.positions(BODIES, t), pkg.positions(BODIES, t)
    rel = np.max(np.linalg.norm(a - b, axis=1) / np.linalg.norm(b, axis=1), axis=1)
    assert np.all(rel < 1e-13), dict(zip(BODIES, rel))
    with pytest.raises(EphemerisRangeError, match="outside the span of de421_piece.bsp"):
        spk.positions(["sun"], np.array([200 * DAY]))
