"""Outputs honour the umask (issue 27): before, every output was 0600 and ``results/`` 0700 whatever the umask
(``mkstemp``/``mkdtemp`` temporaries renamed as they were). With umask 022 a file is 0644 and a folder 0755,
with 077 0600 and 0700, as ``open`` and ``mkdir`` give; the truth is the mode a plain ``open`` creates."""

import contextlib
import io
import os
import stat

import numpy as np
import pytest
from _synthetic import DAY, circular

from orbits.base.atomic import atomic_directory, atomic_output, current_umask
from tdialgebra.cli import main


@contextlib.contextmanager
def umask(mask):
    old = os.umask(mask)
    try:
        yield
    finally:
        os.umask(old)


def _mode(path):
    return stat.S_IMODE(os.stat(path).st_mode)


def _plain_modes(d):
    """The modes a plain open() and mkdir() give under the current umask (the independent truth)."""
    with open(d / "plain.txt", "w"):
        pass
    (d / "plain_dir").mkdir()
    modes = _mode(d / "plain.txt"), _mode(d / "plain_dir")
    os.unlink(d / "plain.txt")
    os.rmdir(d / "plain_dir")
    return modes


@pytest.mark.parametrize("mask,file_mode,dir_mode", [(0o022, 0o644, 0o755), (0o077, 0o600, 0o700),
                                                     (0o027, 0o640, 0o750)])
def test_outputs_honour_the_umask(tmp_path, mask, file_mode, dir_mode):
    traj = tmp_path / "traj.npz"
    circular(np.arange(0.0, DAY + 1, 3600.0)).save(traj)
    with umask(mask):
        assert current_umask() == mask
        assert _plain_modes(tmp_path) == (file_mode, dir_mode)
        with atomic_output(tmp_path / "a.txt") as tmp:
            with open(tmp, "w") as fh:
                fh.write("x")
        with atomic_directory(tmp_path / "results") as d:
            (d / "inner.txt").write_text("y")
        with contextlib.redirect_stdout(io.StringIO()):
            assert main(["orbit", "fit", str(traj), "-o", str(tmp_path / "cheb.npz")]) == 0
        assert current_umask() == mask  # reading it did not change it
    assert _mode(tmp_path / "a.txt") == file_mode
    assert _mode(tmp_path / "cheb.npz") == file_mode
    assert _mode(tmp_path / "results") == dir_mode
    assert _mode(tmp_path / "results" / "inner.txt") == file_mode
