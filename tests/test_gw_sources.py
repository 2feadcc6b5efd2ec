"""GW sources as data: conventions (frame, basis, polarisation), the verification-binary table, SOURCES parsing."""

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from orbits.base.errors import InputError
from orbits.constants import OBLIQUITY_J2000, RXJ0806_ECL_LAT, RXJ0806_ECL_LON
from tdialgebra.evaluation.gw import sources as S
from tdialgebra.io.gwsources import amplitude_from, gr_fdot, load_sources, verification_binaries


def test_obliquity_is_the_projects():
    assert S.OBLIQUITY_J2000 == OBLIQUITY_J2000


def test_ecliptic_pole_and_equinox_in_the_equatorial_frame():
    # the ecliptic pole is at RA 18 h, Dec 90 deg - obliquity; the equinox (lambda = 0) is the x axis in both frames
    k, u, v = S.sky_basis(math.pi / 2, 0.0)
    omega = -k
    assert np.allclose(omega, [0.0, -math.sin(OBLIQUITY_J2000), math.cos(OBLIQUITY_J2000)], atol=1e-15)
    k, u, v = S.sky_basis(0.0, 0.0)
    assert np.allclose(-k, [1.0, 0.0, 0.0], atol=1e-15)


def test_basis_is_orthonormal_and_right_handed_over_the_sky():
    rng = np.random.default_rng(1)
    beta = np.arcsin(rng.uniform(-1, 1, 200))
    lam = rng.uniform(0, 2 * np.pi, 200)
    for frame in ("ecliptic", "equatorial"):
        k, u, v = S.sky_basis(beta, lam, frame)
        for a in (k, u, v):
            assert np.allclose(np.linalg.norm(a, axis=-1), 1.0, atol=1e-15)
        assert np.allclose(np.einsum("ij,ij->i", u, v), 0.0, atol=1e-15)
        assert np.allclose(np.cross(u, v), k, atol=1e-15)


def test_j0806_direction_is_the_designs_pointing_within_rounding():
    vb = load_sources("vb:J0806")[0]
    ref = -S.sky_basis(RXJ0806_ECL_LAT, RXJ0806_ECL_LON)[0]
    angle = math.degrees(math.acos(float(vb.direction() @ ref)))
    assert angle < 0.06  # 120.4425 vs the rounded 120.5 deg at latitude -4.7 deg


def _binary(**kw):
    base = dict(name="b", amplitude=1e-22, frequency=3e-3, fdot=1e-16, ecliptic_latitude=0.3, ecliptic_longitude=1.2,
                polarisation=0.4, inclination=0.7, phase=0.5, t_ref=100.0)
    base.update(kw)
    return S.GalacticBinary(**base)


def test_complex_amplitudes_reproduce_the_strain():
    b = _binary()
    t = np.linspace(-1e4, 1e6, 5000)
    hp, hc = b.strain(t)
    pp, px = b.complex_amplitudes()
    e = np.exp(1j * b.phase_at(t))
    assert np.allclose((pp * e).real, hp, rtol=0, atol=1e-36)
    assert np.allclose((px * e).real, hc, rtol=0, atol=1e-36)


def test_face_on_binary_is_circular_and_psi_rotates_by_twice_psi():
    b = _binary(inclination=0.0, polarisation=0.0)
    t = np.linspace(0, 1e4, 1000)
    hp, hc = b.strain(t)
    assert np.allclose(hp ** 2 + hc ** 2, b.amplitude ** 2, rtol=1e-12)
    # a polarisation angle psi rotates (h+, hx) by 2 psi
    b2 = _binary(inclination=1.1, polarisation=0.3)
    b0 = _binary(inclination=1.1, polarisation=0.0)
    hp0, hc0 = b0.strain(t)
    hp2, hc2 = b2.strain(t)
    c, s = math.cos(0.6), math.sin(0.6)
    assert np.allclose(hp2, c * hp0 - s * hc0, rtol=0, atol=1e-36)
    assert np.allclose(hc2, s * hp0 + c * hc0, rtol=0, atol=1e-36)


def test_strain_tensor_is_invariant_under_the_lisagwresponse_mapping():
    """The same h_ij in LISA GW Response's equatorial basis: (ra, dec, psi + delta), A/2, pi - phi0."""
    rng = np.random.default_rng(2)
    t = np.linspace(0, 2e4, 64)
    for _ in range(20):
        b = _binary(ecliptic_latitude=float(np.arcsin(rng.uniform(-1, 1))), ecliptic_longitude=float(rng.uniform(0, 6.28)),
                    polarisation=float(rng.uniform(0, 3.1)), phase=float(rng.uniform(0, 6.2)))
        k, u, v = b.basis()
        hp, hc = b.strain(t)
        ours = hp[:, None, None] * (np.outer(u, u) - np.outer(v, v)) + hc[:, None, None] * (np.outer(u, v) + np.outer(v, u))
        p = S.lisagwresponse_parameters(b)
        ra, dec = p["ra"], p["dec"]
        k2 = -np.array([math.cos(dec) * math.cos(ra), math.cos(dec) * math.sin(ra), math.sin(dec)])
        u2 = np.array([math.sin(ra), -math.cos(ra), 0])
        v2 = np.array([-math.sin(dec) * math.cos(ra), -math.sin(dec) * math.sin(ra), math.cos(dec)])
        assert np.allclose(k2, k, atol=1e-14)
        # LISA GW Response 3.0.2's GalacticBinary strain, written out (lisagwresponse/response.py)
        ph = math.pi * p["df"] * (t - p["t_init"]) ** 2 + 2 * math.pi * p["f"] * (t - p["t_init"]) - p["phi0"]
        sp = -p["A"] * (1 + math.cos(p["iota"]) ** 2) * np.cos(ph)
        sc = -2 * p["A"] * math.cos(p["iota"]) * np.sin(ph)
        gp = sp * math.cos(2 * p["psi"]) - sc * math.sin(2 * p["psi"])
        gc = sp * math.sin(2 * p["psi"]) + sc * math.cos(2 * p["psi"])
        theirs = gp[:, None, None] * (np.outer(u2, u2) - np.outer(v2, v2)) + gc[:, None, None] * (np.outer(u2, v2) + np.outer(v2, u2))
        assert np.allclose(ours, theirs, rtol=0, atol=1e-33)


def test_verification_binaries_table():
    table = verification_binaries()
    assert table[0].name == "RX J0806.3+1527"
    j = table[0]
    assert j.frequency == 6.22e-3 and j.inclination == pytest.approx(math.radians(38))
    # A from the masses and distance: Kupfer et al. 2018 Table 1 quote 6.4e-23 for HM Cnc
    assert j.amplitude == pytest.approx(6.4e-23, rel=0.01)
    # the measured fdot (2 x the orbital 3.57e-16) agrees with GR for these masses within 5 %
    assert gr_fdot(0.55, 0.27, 6.22e-3) == pytest.approx(j.fdot, rel=0.05)
    assert len({s.name for s in table}) == len(table) >= 5
    # the other rows against the amplitudes Kupfer et al. 2018 Table 1 publish (their own evaluation of the same
    # formula from their masses, distances and periods; quoted to 3 digits, in 1e-23)
    kupfer = {"V407 Vul": 11.0e-23, "AM CVn": 28.3e-23, "SDSS J0651+2844": 16.2e-23}
    by_name = {s.name: s for s in table}
    for name, a in kupfer.items():
        assert by_name[name].amplitude == pytest.approx(a, rel=0.01), name
    for s in table:
        assert s.meta.get("references"), s.name
    assert [s.name for s in load_sources("vb:all")] == [s.name for s in table]
    assert load_sources("vb:HM Cnc")[0] == j and load_sources("VB:rxj0806.3+1527")[0] == j
    assert [s.name for s in load_sources("vb:J0806,vb:AM CVn,vb:J0806")] == ["RX J0806.3+1527", "AM CVn"]


def test_amplitude_formula_scales():
    a = amplitude_from(0.6, 0.3, 1e20, 1e-2)
    assert amplitude_from(0.6, 0.3, 2e20, 1e-2) == pytest.approx(a / 2)
    assert amplitude_from(0.6, 0.3, 1e20, 8e-2) == pytest.approx(a * 4)


def _write(tmp_path, sources, name="s.json"):
    p = tmp_path / name
    p.write_text(json.dumps({"format": "tqtdi-gw-sources/1", "sources": sources}))
    return str(p)


GOOD = {"type": "galactic_binary", "name": "x", "amplitude": 1e-22, "frequency": {"value": 5, "unit": "mHz"},
        "fdot": {"value": 1e-17, "unit": "Hz/s"}, "ecliptic_latitude": {"value": 10, "unit": "deg"},
        "ecliptic_longitude": {"value": 1.0, "unit": "rad"}, "polarisation": {"value": 0.2, "unit": "rad"},
        "inclination": {"value": 30, "unit": "deg"}, "phase": {"value": 1.0, "unit": "rad"}}


def test_json_units_are_converted(tmp_path):
    s = load_sources(_write(tmp_path, [GOOD]))[0]
    assert s.frequency == pytest.approx(5e-3) and s.ecliptic_latitude == pytest.approx(math.radians(10))
    assert s.ecliptic_longitude == 1.0 and s.inclination == pytest.approx(math.radians(30))


@pytest.mark.parametrize("change, needle", [
    ({"frequency": 5e-3}, "frequency must be"),
    ({"frequency": {"value": 5, "unit": "kHz"}}, "unit 'kHz' is not allowed"),
    ({"frequency": {"value": -1, "unit": "Hz"}}, "frequency = -1 Hz"),
    ({"ecliptic_latitude": {"value": 95, "unit": "deg"}}, "ecliptic_latitude = 95 deg"),
    ({"inclination": {"value": 200, "unit": "deg"}}, "inclination = 200 deg"),
    ({"amplitude": 1.0}, "amplitude = 1.0"),
    ({"amplitude": "1e-22"}, "amplitude"),
    ({"colour": 1}, "unknown field 'colour'"),
    ({"type": "pulsar"}, "type 'pulsar'"),
    ({"fdot": {"value": float("nan"), "unit": "Hz/s"}}, "finite number"),
])
def test_json_errors_name_the_field(tmp_path, change, needle):
    src = dict(GOOD)
    src.update(change)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"sources": [src]}))
    with pytest.raises(InputError) as err:
        load_sources(str(path))
    msg = str(err.value)
    assert needle in msg and "\n" not in msg and "'x'" in msg


def test_sources_errors(tmp_path):
    with pytest.raises(InputError, match="no verification binary 'Vega'"):
        load_sources("vb:Vega")
    with pytest.raises(InputError, match="neither an existing JSON file"):
        load_sources(str(tmp_path / "missing.json"))
    with pytest.raises(InputError, match="two sources are named"):
        load_sources(_write(tmp_path, [GOOD, GOOD]))
    with pytest.raises(InputError, match="non-empty list"):
        load_sources(_write(tmp_path, []))


def test_masses_and_distance_give_amplitude_and_gr_fdot(tmp_path):
    src = {k: v for k, v in GOOD.items() if k not in ("amplitude", "fdot", "frequency")}
    src.update(period={"value": 321.53, "unit": "s"}, masses={"value": [0.55, 0.27], "unit": "Msun"},
               distance={"value": 5, "unit": "kpc"})
    s = load_sources(_write(tmp_path, [src]))[0]
    assert s.frequency == pytest.approx(2 / 321.53)
    assert s.amplitude == pytest.approx(amplitude_from(0.55, 0.27, 5e3 * 3.0856775814913673e16, 2 / 321.53), rel=1e-12)
    assert s.fdot == pytest.approx(gr_fdot(0.55, 0.27, 2 / 321.53))


def test_strain_table_text_and_hdf5(tmp_path):
    import h5py

    t = np.arange(0.0, 2000.0, 5.0)
    hp, hc = 1e-21 * np.sin(2e-3 * t), 1e-21 * np.cos(3e-3 * t)
    np.savetxt(tmp_path / "h.txt", np.column_stack([t, hp, hc]), header="t hplus hcross")
    with h5py.File(tmp_path / "h.h5", "w") as f:
        f["t"], f["hplus"], f["hcross"] = t, hp, hc
    base = {k: GOOD[k] for k in ("ecliptic_latitude", "ecliptic_longitude")}
    srcs = [dict(base, type="strain_table", name="a", file="h.txt"), dict(base, type="strain_table", name="b", file="h.h5")]
    a, b = load_sources(_write(tmp_path, srcs))
    tt = np.linspace(10, 1900, 77)
    for s in (a, b):
        p, c = s.strain(tt)
        assert np.allclose(p, 1e-21 * np.sin(2e-3 * tt), atol=1e-30) and np.allclose(c, 1e-21 * np.cos(3e-3 * tt), atol=1e-30)
        assert s.strain(np.array([-1.0, 3000.0]))[0].tolist() == [0.0, 0.0]
    (tmp_path / "bad.txt").write_text("0 1 2\n1 2\n")
    with pytest.raises(InputError, match="row 2 has 2 columns"):
        load_sources(_write(tmp_path, [dict(base, type="strain_table", name="c", file="bad.txt")], "c.json"))
    np.savetxt(tmp_path / "dec.txt", np.column_stack([t[::-1], hp, hc]))
    with pytest.raises(InputError, match="increase strictly"):
        load_sources(_write(tmp_path, [dict(base, type="strain_table", name="d", file="dec.txt")], "d.json"))


_values = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
                    st.text(max_size=6), st.lists(st.floats(allow_nan=True), max_size=3),
                    st.dictionaries(st.sampled_from(["value", "unit", "x"]),
                                    st.one_of(st.floats(allow_nan=True), st.sampled_from(["deg", "Hz", "mHz", "rad", "kHz", ""])),
                                    max_size=3))


@settings(max_examples=80, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(changes=st.dictionaries(st.sampled_from(sorted(GOOD) + ["masses", "distance", "period", "extra"]), _values, max_size=4))
def test_mutated_sources_give_sources_or_one_line_errors(tmp_path, changes):
    src = dict(GOOD)
    src.update(changes)
    path = tmp_path / "fuzz.json"
    path.write_text(json.dumps({"sources": [src]}))
    try:
        out = load_sources(str(path))
    except InputError as exc:
        assert "\n" not in str(exc) and str(exc)
    else:
        assert len(out) == 1 and np.isfinite(out[0].frequency) and 0 <= out[0].amplitude <= 1e-10


def test_verification_binary_positions_are_their_stated_j2000_ones():
    """Every row whose references state its J2000 position ("sky from J2000 15h39m32.16s +50d27m38.8s") stores the
    ecliptic coordinates of that position (rotated by the obliquity, rotated here independently with math) to
    0.36 arcsec (the 4 decimals of a degree stored); ZTF J1539's position is the one its designation encodes."""
    import re
    from importlib import resources

    rows = json.loads(resources.files("tdialgebra.io.data").joinpath("verification_binaries.json").read_text())
    checked = 0
    for row in rows["sources"]:
        m = re.search(r"J2000 (\d+)h(\d+)m([\d.]+)s ([+-])(\d+)d(\d+)m([\d.]+)s", json.dumps(row["references"]))
        if not m:
            continue
        ra = math.radians(15 * (int(m[1]) + int(m[2]) / 60 + float(m[3]) / 3600))
        dec = math.radians((1 if m[4] == "+" else -1) * (int(m[5]) + int(m[6]) / 60 + float(m[7]) / 3600))
        x, y, z = math.cos(dec) * math.cos(ra), math.cos(dec) * math.sin(ra), math.sin(dec)
        eps = math.radians(84381.448 / 3600)
        ye, ze = y * math.cos(eps) + z * math.sin(eps), -y * math.sin(eps) + z * math.cos(eps)
        lon, lat = math.degrees(math.atan2(ye, x)) % 360, math.degrees(math.asin(ze))
        assert abs(lat - row["ecliptic_latitude"]["value"]) <= 1e-4, row["name"]
        assert abs(lon - row["ecliptic_longitude"]["value"]) * math.cos(math.radians(lat)) <= 1e-4, row["name"]
        if row["name"] == "ZTF J1539+5027":
            assert m.group(0).endswith("15h39m32.16s +50d27m38.8s")  # J153932.16+502738.8
        checked += 1
    assert checked == len(rows["sources"])
