"""Elements <-> state (paper Eqs. 1-3), presets and the JSON elements format."""

import json

import numpy as np
import pytest

from orbits.base.errors import InputError
from orbits.constants import GM_EARTH_EGM2008, OBLIQUITY_J2000
from orbits.elements import KeplerElements, ecliptic_to_equatorial, equatorial_to_ecliptic, solve_kepler
from orbits.presets import TABLE1, load_elements, preset


def test_kepler_equation_machine_precision():
    rng = np.random.default_rng(3)
    M = rng.uniform(0, 2 * np.pi, 1000)
    e = rng.uniform(0, 0.9, 1000)
    E = solve_kepler(M, e)
    assert np.max(np.abs(E - e * np.sin(E) - M)) < 1e-14


def test_circular_orbit_radius_speed_and_plane():
    el = KeplerElements.constellation([1e8] * 3, 94.7, 0.0)
    r, v = el.to_state(frame="ecliptic")
    assert np.allclose(np.linalg.norm(r, axis=1), 1e8, rtol=1e-15)
    assert np.allclose(np.linalg.norm(v, axis=1), np.sqrt(GM_EARTH_EGM2008 / 1e8), rtol=1e-14)
    # orbit normal in the ecliptic frame: (sin i sin Omega, -sin i cos Omega, cos i)
    i, Om = np.radians(94.7), np.radians(210.5)
    nrm = np.cross(r, v)
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    assert np.allclose(nrm, [np.sin(i) * np.sin(Om), -np.sin(i) * np.cos(Om), np.cos(i)], atol=1e-15)
    # the three satellites 120 deg apart: an equilateral triangle of side sqrt(3) R
    d = [np.linalg.norm(r[a] - r[b]) for a, b in ((0, 1), (1, 2), (2, 0))]
    assert np.allclose(d, np.sqrt(3) * 1e8, rtol=1e-14)


def test_velocity_is_time_derivative_of_position():
    el = preset("table1")
    h = 1.0
    rp, _ = el.to_state(dt=h)
    rm, _ = el.to_state(dt=-h)
    _, v = el.to_state()
    assert np.max(np.abs((rp - rm) / (2 * h) - v)) < 1e-6


def test_round_trip_state_elements():
    el = KeplerElements(a=[1e8, 9.9e7], e=[3e-4, 0.2], i=np.radians([94.7, 30.0]),
                        Omega=np.radians([210.5, 10.0]), omega=np.radians([40.0, 300.0]), M=np.radians([60.0, 180.5]))
    r, v = el.to_state()
    back = KeplerElements.from_state(r, v)
    for f in ("a", "e", "i", "Omega", "omega", "M"):
        assert np.allclose(getattr(back, f), getattr(el, f), rtol=1e-10, atol=1e-9), f


def test_obliquity_rotation():
    z_ecl = np.array([0.0, 0.0, 1.0])
    z_eq = ecliptic_to_equatorial(z_ecl)
    assert np.isclose(z_eq @ [0, 0, 1], np.cos(OBLIQUITY_J2000), rtol=1e-15)
    assert np.allclose(equatorial_to_ecliptic(z_eq), z_ecl, atol=1e-16)
    assert np.isclose(np.degrees(OBLIQUITY_J2000) * 3600, 84381.448)


def test_presets_match_paper_table1():
    el = preset("table1")
    assert np.allclose(el.a / 1e3, [99995.0717, 100010.8914, 99992.5623])
    assert np.allclose(np.degrees(el.i), [94.7473, 95.7094, 94.6469])
    assert np.allclose(el.e, [2.8483e-4, 0.0, 2.0876e-4])
    assert np.allclose(np.degrees(el.M), [60, 180, 300])
    assert np.allclose(np.degrees(el.Omega), 210.5) and np.all(el.omega == 0)
    nom = preset("nominal")
    assert np.all(nom.a == 1e8) and np.all(nom.e == 0) and np.allclose(np.degrees(nom.i), 94.7)


def test_json_elements_ignores_unknown_keys(tmp_path):
    data = {"objective": 1.5, "satellites": [{"a_km": a, "i_deg": i, "e": e, "note": "x"} for a, i, e in TABLE1]}
    p = tmp_path / "el.json"
    p.write_text(json.dumps(data))
    el = load_elements(str(p))
    ref = preset("table1")
    assert np.array_equal(el.a, ref.a) and np.array_equal(el.i, ref.i) and np.array_equal(el.M, ref.M)
    data["Omega_deg"] = 200.0
    data["satellites"][1]["M_deg"] = 10.0
    p.write_text(json.dumps(data))
    el = load_elements(p)
    assert np.allclose(np.degrees(el.Omega), 200.0) and np.isclose(np.degrees(el.M[1]), 10.0)


@pytest.mark.parametrize("text, match", [
    ('{"satellites": [{"a_km": 1e5, "i_deg": 94, "e": 1.0}]}', "0 <= e < 1"),
    ('{"satellites": [{"a_km": -1, "i_deg": 94, "e": 0}]}', "a_km > 0"),
    ('{"satellites": [{"a_km": 1e5, "e": 0}]}', "i_deg"),
    ('{"sats": []}', "satellites"),
    ('{not json', "not valid JSON"),
])
def test_bad_json_elements(tmp_path, text, match):
    p = tmp_path / "bad.json"
    p.write_text(text)
    with pytest.raises(InputError, match=match):
        load_elements(str(p))


def test_bad_preset_and_missing_file(tmp_path):
    with pytest.raises(InputError, match="table1"):
        load_elements("table2")
    with pytest.raises(InputError, match="cannot read"):
        load_elements(str(tmp_path / "missing.json"))
    with pytest.raises(InputError, match="0 <= e < 1"):
        KeplerElements.constellation([1e8], 94.7, 1.2)
