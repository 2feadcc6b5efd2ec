"""``tqtdi orbit fit`` on hostile trajectories (issue 27): a trajectory that is not the three-satellite
constellation, as the fitted file or as ``--reference``, and a ``--reference`` of another constellation, are
refused with one line (exit 2); a refused ``orbit fit --report --reference`` leaves an old output byte for byte
(every check runs before the output is written). The trajectories are tests/_synthetic.py's circular orbit."""


import numpy as np
import pytest
from _cli import run_cli
from _synthetic import DAY, circular

from orbits.trajectory import Trajectory

_run = run_cli


@pytest.fixture(scope="module")
def trajs(tmp_path_factory):
    d = tmp_path_factory.mktemp("fit_hostile")
    t = np.arange(0.0, 2 * DAY + 1, 3600.0)
    base = circular(t)
    paths = {"traj": d / "traj.npz", "two": d / "two.npz", "dense": d / "dense.npz", "other": d / "other.npz",
             "later": d / "later.npz"}
    base.save(paths["traj"])
    Trajectory(t, base.position[:2], base.velocity[:2], {}).save(paths["two"])
    circular(np.arange(0.0, 2 * DAY + 1, 600.0)).save(paths["dense"])
    # another constellation: the same shape, the satellites 10 degrees further along (1.7e4 km away)
    shifted = circular(t + 3.65 * DAY / 36)
    Trajectory(t, shifted.position, shifted.velocity, {}).save(paths["other"])
    circular(t + 10 * DAY).save(paths["later"])
    return d, paths


def test_two_satellites_refused(trajs):
    d, p = trajs
    code, err, _ = _run(["orbit", "fit", p["two"], "-o", d / "f.npz"])
    assert code == 2 and "holds 2 satellite(s); allowed: the constellation's three" in err, err
    assert not (d / "f.npz").exists()


@pytest.mark.parametrize("name,match", [("two", "holds 2 satellite"), ("other", r"differs from the fitted trajectory by "
                                                                                  r"up to 1\.\d+e\+07 m"),
                                        ("later", "outside the fitted span")])
def test_bad_reference_refused_and_old_output_intact(trajs, name, match):
    """Before: the two-satellite reference was an internal error, another constellation printed a report, and
    the output had been replaced before the reference failed."""
    import re

    d, p = trajs
    out = d / f"old_{name}.npz"
    out.write_bytes(b"old output, must survive")
    code, err, _ = _run(["orbit", "fit", p["traj"], "--report", "--reference", p[name], "-o", out])
    assert code == 2 and len(err.strip().splitlines()) == 1 and re.search(match, err), err
    assert out.read_bytes() == b"old output, must survive"


def test_dense_reference_reports(trajs):
    """The same constellation sampled every 600 s: accepted, the report printed, the output written."""
    d, p = trajs
    code, err, out = _run(["orbit", "fit", p["traj"], "--report", "--reference", p["dense"], "-o", d / "ok.npz"])
    assert code == 0, err
    assert "wrote" in out and (d / "ok.npz").exists()
