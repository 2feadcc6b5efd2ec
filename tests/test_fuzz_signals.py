"""Issue 10: a writer killed mid-save (SIGTERM, SIGKILL) leaves the old file intact; Ctrl-C at any moment,
start-up included, is one line and exit 130; SIGTERM is one line and exit 143 with no temporary file left.

Each test runs the real command line in a subprocess (signals need one). To hit the save itself, the child
replaces ``numpy.savez_compressed`` by a writer that writes part of the data, reports "ready" and sleeps.
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from orbits.base.atomic import TEMP_PREFIX, atomic_directory, atomic_output, remove_stale_temporaries

ROOT = Path(__file__).resolve().parents[1]

SLOW_SAVE = """
import sys, time
import numpy as np
def slow(fh, **arrays):
    fh.write(b"PK partial data of the new file")
    fh.flush()
    print("ready", flush=True)
    time.sleep(60)
np.savez_compressed = slow
from tdialgebra.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _spawn(code, *args):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-c", code, *map(str, args)], cwd=ROOT, env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _wait_ready(proc, timeout=60):
    line = proc.stdout.readline()  # blocks until the child prints (or exits)
    assert line.strip() == "ready", (line, proc.stderr.read() if proc.poll() is not None else "")


def _integrate_args(target):
    return ["orbit", "integrate", "--years", "0.001", "--degree", "0", "--bodies", "none", "--no-progress",
            "-o", target]


def _temporaries(folder):
    return [p for p in Path(folder).iterdir() if p.name.startswith(TEMP_PREFIX)]


@pytest.mark.timeout(120)
def test_sigterm_during_save_keeps_old_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "orbit.npz"
    target.write_bytes(b"the old trajectory")
    proc = _spawn(SLOW_SAVE, *_integrate_args(target))
    _wait_ready(proc)
    assert _temporaries(tmp_path)  # the save is under way, into a temporary file beside the target
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 143
    assert err.strip() == "tqtdi: terminated"
    assert target.read_bytes() == b"the old trajectory"
    assert _temporaries(tmp_path) == []


@pytest.mark.timeout(180)
def test_sigkill_during_save_keeps_old_file_and_next_writer_cleans_up(tmp_path):
    target = tmp_path / "orbit.npz"
    target.write_bytes(b"the old trajectory")
    proc = _spawn(SLOW_SAVE, *_integrate_args(target))
    _wait_ready(proc)
    proc.kill()
    proc.communicate(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert target.read_bytes() == b"the old trajectory"  # rename semantics: never half written
    stale = _temporaries(tmp_path)
    assert len(stale) == 1
    # the next writer of the same target removes the dead writer's temporary file
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-m", "tdialgebra.cli", *_integrate_args(target)], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert _temporaries(tmp_path) == []
    assert target.read_bytes()[:2] == b"PK"  # the complete new file


def test_stale_temporaries_of_live_writers_are_kept(tmp_path):
    target = tmp_path / "x.txt"
    mine = tmp_path / f"{TEMP_PREFIX}{os.getpid()}-x.txt-abc.txt"  # this process is alive
    dead = tmp_path / f"{TEMP_PREFIX}999999999-x.txt-abc.txt"
    other = tmp_path / f"{TEMP_PREFIX}999999999-y.txt-abc.txt"  # another target's
    for p in (mine, dead, other):
        p.write_text("partial")
    assert remove_stale_temporaries(target) == [dead]
    assert mine.exists() and other.exists() and not dead.exists()


@pytest.mark.timeout(120)
@pytest.mark.parametrize("delay", [0.3, 0.8, 1.6])
def test_ctrl_c_at_any_moment_is_one_line_exit_130(delay):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "tdialgebra.cli", "check", "->" + "11'" * 400],
                            cwd=ROOT, env=env, text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    time.sleep(delay)  # start-up (imports of sympy and the commands) takes a few seconds
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert "Traceback" not in err
    if proc.returncode == 0:  # finished before the signal: nothing to check
        return
    assert proc.returncode == 130, err
    assert err.strip() == "tqtdi: interrupted"


@pytest.mark.timeout(120)
def test_sigterm_while_working_is_one_line_exit_143():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "tdialgebra.cli", "check", "->" + "11'" * 512],
                            cwd=ROOT, env=env, text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert "Traceback" not in err
    if proc.returncode != 0:
        assert proc.returncode == 143 and err.strip() == "tqtdi: terminated", err


SLOW_FOLDER = """
import sys, time, signal
from tdialgebra.cli import _on_sigterm
from orbits.base.atomic import atomic_directory
signal.signal(signal.SIGTERM, _on_sigterm)
try:
    with atomic_directory(sys.argv[1]) as tmp:
        (tmp / "report.md").write_text("new")
        print("ready", flush=True)
        time.sleep(60)
except KeyboardInterrupt:
    sys.exit(143)
"""


@pytest.mark.timeout(120)
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_folder_output_killed_midway_keeps_old_folder(tmp_path, sig):
    out = tmp_path / "results"
    out.mkdir()
    (out / "report.md").write_text("old")
    (out / "fig5.png").write_text("old figure")
    proc = _spawn(SLOW_FOLDER, out)
    _wait_ready(proc)
    proc.send_signal(sig)
    proc.communicate(timeout=60)
    assert sorted(p.name for p in out.iterdir()) == ["fig5.png", "report.md"]
    assert (out / "report.md").read_text() == "old"
    if sig == signal.SIGTERM:
        assert _temporaries(tmp_path) == []
    with atomic_directory(out) as tmp:  # the next writer cleans up and swaps the new folder in whole
        (tmp / "report.md").write_text("new")
    assert [p.name for p in out.iterdir()] == ["report.md"] and (out / "report.md").read_text() == "new"
    assert _temporaries(tmp_path) == []


def test_atomic_directory_failure_leaves_old_folder(tmp_path):
    out = tmp_path / "results"
    out.mkdir()
    (out / "a.txt").write_text("old")
    with pytest.raises(RuntimeError), atomic_directory(out) as tmp:
        (tmp / "a.txt").write_text("half")
        raise RuntimeError("failed midway")
    assert (out / "a.txt").read_text() == "old" and _temporaries(tmp_path) == []


def test_atomic_output_exception_keeps_old_file(tmp_path):
    target = tmp_path / "t.csv"
    target.write_text("old")
    with pytest.raises(KeyboardInterrupt), atomic_output(target) as tmp:
        Path(tmp).write_text("partial")
        raise KeyboardInterrupt
    assert target.read_text() == "old" and _temporaries(tmp_path) == []
