"""Issue 10: outputs are written exactly where named, in the format their extension names, atomically, never
over an input; a failing command replaces nothing; the PSO checkpoint records the code version it was made
with and resuming with other code needs --force."""

import json
from pathlib import Path

import numpy as np
import pytest

from orbits import optimize as opt
from orbits.base.atomic import TEMP_PREFIX
from orbits.trajectory import Trajectory
from tdialgebra.cli import main

DAY = 86400.0


def _traj(path, days=3.0):
    t = np.arange(0.0, days * DAY + 1, 3600.0)
    w = 2 * np.pi / (3.65 * DAY)
    r, v = [], []
    for k in range(3):
        ph = w * t + 2 * np.pi * k / 3
        r.append(1e8 * np.array([np.cos(ph), np.sin(ph), 0 * t]))
        v.append(1e8 * w * np.array([-np.sin(ph), np.cos(ph), 0 * t]))
    Trajectory(t, np.array(r), np.array(v), {"source": "test"}).save(path)
    return path


def _one_line_refusal(capsys, *words):
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("tqtdi: error:"), err
    for w in words:
        assert w in err, err
    return err


def _no_temporaries(folder):
    assert [p for p in Path(folder).iterdir() if p.name.startswith(TEMP_PREFIX)] == []


def test_output_is_the_named_file_or_refused(tmp_path, capsys):
    traj = _traj(tmp_path / "traj.npz")
    for bad in ("out", "out.txt", "out.NPZ.bak"):
        assert main(["orbit", "fit", str(traj), "-o", str(tmp_path / bad)]) == 2
        _one_line_refusal(capsys, "must end in .npz")
        assert not (tmp_path / bad).exists() and not (tmp_path / (bad + ".npz")).exists()
    assert main(["orbit", "fit", str(traj), "-o", str(tmp_path / "c.npz")]) == 0
    assert f"wrote {tmp_path / 'c.npz'}" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.npz", "traj.npz"]


def test_output_equal_to_an_input_is_refused_and_input_kept(tmp_path, capsys):
    traj = _traj(tmp_path / "traj.npz")
    before = traj.read_bytes()
    assert main(["orbit", "fit", str(traj), "-o", str(traj)]) == 2
    _one_line_refusal(capsys, "also an input")
    cheb = tmp_path / "c.npz"
    assert main(["orbit", "fit", str(traj), "-o", str(cheb)]) == 0
    capsys.readouterr()
    for argv in (["orbit", "lighttimes", str(cheb), "-o", str(cheb)],
                 ["orbit", "lighttimes", str(cheb), "-o", str(tmp_path / "lt.npz"), "--plot", str(cheb)],
                 ["orbit", "spk", str(cheb), "-o", str(cheb)],
                 ["orbit", "metrics", str(traj), "--plot", str(traj)]):
        code = main(argv)
        err = capsys.readouterr().err
        assert code == 2 and err.count("\n") == 1, err
    assert traj.read_bytes() == before
    assert Trajectory.load(traj).n_samples > 0


def test_failing_command_replaces_nothing(tmp_path, capsys):
    traj = _traj(tmp_path / "traj.npz")
    old = tmp_path / "c.npz"
    old.write_bytes(b"old fit")
    # a segment that is not a whole number of steps fails inside the fit: the old output stays
    assert main(["orbit", "fit", str(traj), "-o", str(old), "--segment-days", "0.3"]) == 2
    capsys.readouterr()
    assert old.read_bytes() == b"old fit"
    _no_temporaries(tmp_path)


@pytest.mark.parametrize("ext, magic", [(".png", b"\x89PNG"), (".pdf", b"%PDF"), (".svg", b"<?xml"),
                                        (".jpg", b"\xff\xd8")])
def test_figures_in_the_format_of_their_extension(tmp_path, capsys, ext, magic):
    traj = _traj(tmp_path / "traj.npz")
    fig = tmp_path / f"fig{ext}"
    assert main(["orbit", "metrics", str(traj), "--plot", str(fig)]) == 0
    capsys.readouterr()
    assert fig.read_bytes()[: len(magic)] == magic
    _no_temporaries(tmp_path)


def test_unsupported_figure_extension_refused_before_work(tmp_path, capsys):
    traj = _traj(tmp_path / "traj.npz")
    assert main(["orbit", "metrics", str(traj), "--plot", str(tmp_path / "fig.xyz")]) == 2
    _one_line_refusal(capsys, ".png")
    assert not (tmp_path / "fig.xyz").exists()


def _two_body(r0, v0, t_end, step, force_model):
    """Exact Kepler motion in place of the integrator (keeps the optimizer runs fast)."""
    from orbits.elements import KeplerElements

    el = KeplerElements.from_state(r0, v0)
    t = np.arange(0.0, t_end + 0.5 * step, step)
    states = [el.to_state(dt=tk) for tk in t]
    return t, np.stack([s[0] for s in states], axis=-1), np.stack([s[1] for s in states], axis=-1)


def test_checkpoint_records_code_version_and_resume_needs_force(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(opt.ConstellationObjective, "integrator", lambda self: _two_body)
    out = tmp_path / "e.json"
    common = ["orbit", "optimize", "--particles", "3", "--iterations", "2", "--years", "0.002",
              "--reference", "none", "-o", str(out)]
    assert main(common) == 0
    capsys.readouterr()
    ck = tmp_path / "e.json.checkpoint.json"
    doc = json.loads(ck.read_text())
    assert doc["code_version"] == opt.code_version() and "+" in doc["code_version"]
    assert main(common + ["--resume"]) == 0  # same code: resumes
    capsys.readouterr()
    doc["code_version"] = "0.0.1+000000000000"
    ck.write_text(json.dumps(doc))
    assert main(common + ["--resume"]) == 2
    _one_line_refusal(capsys, "--force", "0.0.1+000000000000")
    assert main(common + ["--resume", "--force"]) == 0
    capsys.readouterr()
    for key in ("state", "rng", "settings"):
        broken = {k: v for k, v in doc.items() if k != key}
        ck.write_text(json.dumps(broken))
        assert main(common + ["--resume", "--force"]) == 2
        _one_line_refusal(capsys, key)
    _no_temporaries(tmp_path)


def test_catalog_build_garbage_folder_is_one_line(tmp_path, capsys):
    (tmp_path / "first_generation.json").write_bytes(b"\xff\xfe garbage")
    assert main(["catalog", "build", "--output", str(tmp_path)]) == 2
    _one_line_refusal(capsys, "--fresh")
    assert (tmp_path / "first_generation.json").read_bytes() == b"\xff\xfe garbage"
