"""``tqtdi sensitivity`` and ``tqtdi catalog rank`` through the front door."""

import csv
import json

import numpy as np
import pytest

from tdialgebra.cli import main
from tdialgebra.evaluation import sensitivity as S
from tdialgebra.io.catalog import find_entry, load_catalog


@pytest.fixture(scope="module")
def rigid_orbit(tmp_path_factory):
    """A rigidly rotating equilateral constellation (radius 1e8 m, period 3.65 d) as a Chebyshev orbit."""
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.trajectory import Trajectory

    r, w = 1e8, 2 * np.pi / (3.65 * 86400)
    t = np.arange(0, 3 * 86400 + 1, 3600.0)
    ang = w * t[None, :] + np.array([0, 2 * np.pi / 3, 4 * np.pi / 3])[:, None]
    pos = np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros_like(ang)], axis=1)
    vel = np.stack([-r * w * np.sin(ang), r * w * np.cos(ang), np.zeros_like(ang)], axis=1)
    path = tmp_path_factory.mktemp("orbit") / "rigid_cheb.npz"
    ChebyshevOrbit.fit(Trajectory(t, pos, vel, {})).save(path)
    return str(path)


def _json(capsys):
    return json.loads(capsys.readouterr().out)


def test_one_combination_json_is_consistent(capsys):
    assert main(["sensitivity", "X16-1", "--json", "--n-freq", "30"]) == 0
    out = _json(capsys)
    c = out["curves"]["X16-1"]
    R, Sn, Sh = (np.array(c[k]) for k in ("R", "S_n_per_hz", "S_h_per_hz"))
    assert np.allclose(Sh, Sn / R, rtol=1e-12)
    row = out["rows"][0]
    assert row["name"] == "X16-1" and row["n_beams"] == 2
    # the catalog records the same number (same geometry, noise and quadrature)
    assert row["S_h_1e-02_per_hz"] == pytest.approx(find_entry("X16-1")["sensitivity"]["S_h_per_hz"]["1e-02"], rel=1e-3)


def test_text_output_loop_and_y_only_entry(capsys):
    assert main(["sensitivity", "->3'322' <-33'2'2", "A_opt", "--n-freq", "20", "--n-sky", "500"]) == 0
    text = capsys.readouterr().out
    assert "A_opt" in text and "->3'322' <-33'2'2" in text
    assert main(["sensitivity", "X", "--n-freq", "20"]) == 0
    assert "best S_h" in capsys.readouterr().out
    assert main(["sensitivity", "X16-4", "--n-freq", "20"]) == 0
    assert "identically zero" in capsys.readouterr().out


def test_all_entries_at_200_frequencies_within_budget(tmp_path, capsys):
    table = tmp_path / "table.csv"
    assert main(["sensitivity", "--all", "-o", str(table), "--json"]) == 0
    out = _json(capsys)
    assert out["seconds"] < 60.0  # issue 15: <= 60 s for the whole catalog at 200 frequencies
    with table.open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(load_catalog()) == 232  # 226 loops + A_opt, E_opt, T_opt (y expressions) + A2, E2, T2
    assert sum(r["vanishes"] == "True" for r in rows) == 15


def test_paper_figure(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    fig = tmp_path / "sens.png"
    assert main(["sensitivity", "--paper", "--plot", str(fig), "--n-freq", "40", "--n-sky", "500"]) == 0
    assert fig.stat().st_size > 10_000
    assert capsys.readouterr().out.count("16-") == 12


def test_orbit_geometry_of_a_rigid_triangle_is_the_nominal_one(rigid_orbit, capsys):
    assert main(["sensitivity", "X", "alpha", "--orbit", rigid_orbit, "--epoch", "86400", "--json",
                 "--n-freq", "20"]) == 0
    got = _json(capsys)
    assert got["epoch_s"] == 86400.0
    f = np.array(got["f_hz"])
    ref = S.sensitivity_of([find_entry("X"), find_entry("alpha")], S.Geometry.nominal(1e8 * np.sqrt(3)), f)["S_h"]
    for i, name in enumerate(("X", "alpha")):
        assert np.allclose(got["curves"][name]["S_h_per_hz"], ref[i], rtol=1e-4)


def test_near_null_combinations_have_a_finite_S_h_down_to_1e_5_hz(capsys):
    # issue 19: T_opt's JSON had null S_h at five frequencies <= 2e-4 Hz (R lost to double-precision cancellation)
    assert main(["sensitivity", "T_opt", "zeta", "zeta12-1", "--json", "--f-min", "1e-5", "--n-freq", "60"]) == 0
    out = _json(capsys)
    for name, c in out["curves"].items():
        assert all(v is not None and v > 0 for v in c["S_h_per_hz"]), name
        # R ~ (2 pi f L)^6 for T and zeta at low frequency; zeta12-1 = (1 - D^3) zeta on equal arms: f^8
        R, f = np.array(c["R"]), np.array(out["f_hz"])
        lo = f < 1e-4
        slope = np.diff(np.log(R[lo])) / np.diff(np.log(f[lo]))
        assert np.allclose(slope, 8.0 if name == "zeta12-1" else 6.0, atol=1e-3), name


def test_sky_position_json_is_the_library_direction_response(capsys):
    from orbits.constants import RXJ0806_ECL_LAT, RXJ0806_ECL_LON
    from tdialgebra import nominal_geometry

    for psi in (None, 30.0):
        argv = ["sensitivity", "X16-1", "A_opt", "--sky", "10.5,-20", "--json", "--n-freq", "12", "--n-sky", "300"]
        assert main(argv + ([] if psi is None else ["--psi", str(psi)])) == 0
        out = _json(capsys)
        assert out["sky"]["lat_deg"] == 10.5 and out["sky"]["lon_deg"] == -20.0 and out["sky"]["psi_deg"] == psi
        assert "ecliptic" in out["sky"]["frame"] and "k = -direction" in out["sky"]["frame"]
        f = np.array(out["f_hz"])
        geo = nominal_geometry(facing_j0806=True)
        assert "RX J0806" in out["geometry"]
        for name in ("X16-1", "A_opt"):
            c = out["curves"][name]
            ref = S.direction_response(find_entry(name), geo, f, np.radians(10.5), np.radians(-20.0),
                                       None if psi is None else np.radians(psi))
            assert np.allclose(c["R_sky"], ref, rtol=1e-12, atol=0)
            assert np.allclose(c["S_h_sky_per_hz"], np.array(c["S_n_per_hz"]) / ref, rtol=1e-12, atol=0)
        assert out["rows"][0]["S_h_sky_1e-02_per_hz"] > 0
    # the geometry faces J0806: its plane normal is the source direction
    n = np.cross(geo.positions[1] - geo.positions[0], geo.positions[2] - geo.positions[0])
    omega = S.source_frame(RXJ0806_ECL_LAT, RXJ0806_ECL_LON)[0]
    assert abs(abs(n @ omega) / np.linalg.norm(n) - 1) < 1e-14


def test_sky_position_text(capsys):
    assert main(["sensitivity", "T_opt", "X16-1", "--sky=-4.7,120.5", "--n-freq", "12", "--n-sky", "300"]) == 0
    text = capsys.readouterr().out
    assert "ecliptic latitude -4.7 deg, longitude 120.5 deg" in text and "averaged over polarisation" in text
    assert "a null at this position" in text and "T_opt" in text.split("a null at this position")[1].splitlines()[0]


@pytest.mark.parametrize("sky", ["1", "91,0", "-90.5,3", "0,360", "0,-181", "nan,1", "1,inf", "1,2,3", "1e400,0", " , ",
                                 "0x1,2", "1_0,2", "", "a,b", "1;2"])
def test_bad_sky_is_one_line_exit_2(sky, capsys):
    assert main(["sensitivity", "X16-1", f"--sky={sky}"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("tqtdi: error: --sky") and err.count("\n") == 1


@pytest.mark.parametrize("argv", [
    ["sensitivity", "X16-1", "--psi", "10"],
    ["sensitivity", "X16-1", "--sky", "1,2", "--psi", "nan"],
    ["sensitivity", "X16-1", "--sky", "1,2", "--psi", "1e5"],
    ["sensitivity", "--all", "--sky", "1,2"],
    ["sensitivity", "X16-1", "--n-sky", "5"],
])
def test_bad_sky_options(argv, capsys):
    assert main(argv) == 2
    assert capsys.readouterr().err.count("\n") == 1


@pytest.mark.parametrize("argv", [
    ["sensitivity"],
    ["sensitivity", "X", "--all"],
    ["sensitivity", "X", "-o", "t.csv"],
    ["sensitivity", "X", "--epoch", "100"],
    ["sensitivity", "X", "--f-min", "-1"],
    ["sensitivity", "X", "--test-mass", "three"],
    ["sensitivity", "nonexistent-7"],
    ["sensitivity", "X", "--orbit", "missing.npz"],
    ["catalog", "rank", "--by", "dt"],
    ["catalog", "rank", "--frequency", "3e-2"],
    ["catalog", "rank", "--family", "nosuch"],
])
def test_bad_input_is_exit_2(argv, capsys):
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse's own refusal (a bad choice)
        status = exc.code
    assert status == 2
    assert capsys.readouterr().err.count("\n") <= 2


def test_epoch_outside_the_orbit(rigid_orbit, capsys):
    assert main(["sensitivity", "X", "--orbit", rigid_orbit, "--epoch", "1e9"]) == 2
    assert "span" in capsys.readouterr().err


def test_catalog_rank_by_sensitivity_beams_and_dt(rigid_orbit, tmp_path, capsys):
    assert main(["catalog", "rank", "--json"]) == 0
    rows = _json(capsys)
    values = [r["S_h_1e-02_per_hz"] for r in rows if r["S_h_1e-02_per_hz"] is not None]
    assert values == sorted(values) and len(rows) == 232 - 15  # the 15 that vanish on equal arms: --include-null
    assert main(["catalog", "rank", "--by", "beams", "--generation", "2", "--family", "P", "--json"]) == 0
    beams = [r["n_beams"] for r in _json(capsys)]
    assert beams == sorted(beams, reverse=True)
    assert main(["catalog", "rank", "--by", "dt", "--family", "X", "--generation", "1", "--orbit", rigid_orbit,
                 "--json"]) == 0
    dts = [r["max_abs_dt_s"] for r in _json(capsys)]
    assert dts == sorted(dts) and len(dts) == 3
    table = tmp_path / "dt.csv"
    table.write_text("name,max_abs_dt_s\nX16-2,3e-12\nX16-1,1e-12\n")
    assert main(["catalog", "rank", "--by", "dt", "--dt-table", str(table), "--family", "X", "--top", "2"]) == 0
    text = capsys.readouterr().out
    assert text.index("X16-1") < text.index("X16-2")


def test_paper_ranking_by_sensitivity_and_dt():
    from tdialgebra import nominal_geometry, paper_ranking

    dt = {"P16-1": 3e-13, "X16-1": 3e-12, "alpha12-1": 1e-12}
    rank = paper_ranking(nominal_geometry(), dt, f=S.frequency_grid((1e-4, 1.0), 20))
    at = rank["by_sensitivity"]["1e-02"]
    # on equal arms a second-generation loop keeps its parent's S_h: X < U < P = E < alpha at 1e-2 Hz
    assert at["tied_with_best"] == ["X16-1", "X16-2", "X16-3"]
    fam = [n.split("-")[0] for n in at["order"]]
    assert fam[:3] == ["X16"] * 3 and fam[3:6] == ["U16"] * 3 and set(fam[6:12]) == {"P16", "E16"}
    assert fam[12:] == ["alpha12"] * 3
    assert not rank["eight_beam_best_by_sensitivity"]
    assert rank["by_dt"] == {"order": ["P16-1", "alpha12-1", "X16-1"], "best": "P16-1", "eight_beam_best": True}
