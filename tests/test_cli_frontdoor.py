"""The command line's front door: bad input is one line and exit status 2, never a traceback."""

import subprocess
import sys

import numpy as np
import pytest

from orbits.base.errors import InputError
from orbits.trajectory import Trajectory
from tdialgebra.cli import main


def test_unknown_command_exits_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["no-such-command"])
    assert exc.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


def test_module_entry_point_runs():
    out = subprocess.run([sys.executable, "-m", "tdialgebra.cli", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "tqtdi" in out.stdout


def test_trajectory_round_trip(tmp_path):
    t = np.arange(5.0) * 3600.0
    r = np.random.default_rng(1).normal(size=(3, 3, 5))
    traj = Trajectory(t, r, 2 * r, {"step": 3600.0})
    traj.save(tmp_path / "x.npz")
    back = Trajectory.load(tmp_path / "x.npz")
    assert np.array_equal(back.position, r) and back.meta == {"step": 3600.0}


def test_trajectory_rejects_other_files(tmp_path):
    np.savez(tmp_path / "y.npz", a=np.zeros(3))
    with pytest.raises(InputError, match="not a trajectory file"):
        Trajectory.load(tmp_path / "y.npz")
    (tmp_path / "z.npz").write_text("garbage")
    with pytest.raises(InputError, match="cannot read"):
        Trajectory.load(tmp_path / "z.npz")


def test_closed_pipe_is_not_a_traceback():
    """A reader that has gone before the first write (`| true`) must not cause a BrokenPipeError traceback."""
    cmd = f"{sys.executable} -m tdialgebra.cli catalog show X16-1 | true"
    out = subprocess.run(["bash", "-c", "set -o pipefail; " + cmd], capture_output=True, text=True)
    assert "Traceback" not in out.stderr and "BrokenPipe" not in out.stderr
    assert out.returncode == 1


def test_unwritable_output_is_one_line_exit_2(tmp_path, capsys):
    """An output path in a missing directory: one line naming the path, exit 2, no traceback."""
    t = np.arange(0.0, 86_400.0 + 1, 3600.0)
    ph = 2 * np.pi * t / (3.65 * 86_400.0)
    r = np.array([1e8 * np.array([np.cos(ph + k), np.sin(ph + k), 0 * ph]) for k in range(3)])
    v = np.array([1e8 * 2 * np.pi / (3.65 * 86_400.0) * np.array([-np.sin(ph + k), np.cos(ph + k), 0 * ph])
                  for k in range(3)])
    Trajectory(t, r, v).save(tmp_path / "traj.npz")
    missing = tmp_path / "no-such-dir" / "out.npz"
    assert main(["orbit", "fit", str(tmp_path / "traj.npz"), "-o", str(missing)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(missing) in err and err.startswith("tqtdi: error:")


def _registered(names):
    import argparse
    import importlib

    table = {}
    for name in names:
        sub = argparse.ArgumentParser().add_subparsers()
        importlib.import_module(name).register(sub)
        table.update({word: name for word in sub.choices})
    return table


def test_command_tables_are_what_the_modules_register():
    """build_parser(argv) registers only the module of the command argv names: the tables must be exact."""
    from tdialgebra import cli

    assert cli.COMMAND_MODULES == _registered(cli.TOP_LEVEL_COMMANDS)
    assert cli.ORBIT_COMMAND_MODULES == _registered(cli.ORBIT_COMMANDS)


@pytest.mark.parametrize("argv", [["dt", "--help"], ["orbit", "fit", "--help"], ["orbit", "--help"], ["--help"]])
def test_one_command_parser_is_the_full_parsers_part(argv):
    """A command's own parser (selected by its words) gives exactly the help of the full parser's."""
    from tdialgebra.cli import build_parser

    def help_of(parser, words):
        for word in words:
            sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
            parser = sub.choices[word]
        return parser.format_help()

    words = [w for w in argv if not w.startswith("-")]
    assert help_of(build_parser(argv), words) == help_of(build_parser(), words)


def test_version_loads_no_command():
    """``tqtdi --version`` prints the version without importing any command's modules (0.1 s, not 2.4 s)."""
    probe = ("import sys, contextlib, io\nfrom tdialgebra.cli import main\n"
             "with contextlib.redirect_stdout(io.StringIO()):\n    try:\n        main(['--version'])\n"
             "    except SystemExit:\n        pass\nprint(sorted(m for m in ('sympy', 'numba', 'scipy', 'networkx') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr
    out = subprocess.run([sys.executable, "-m", "tdialgebra.cli", "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.startswith("tqtdi (tianqin-tdi) ")


@pytest.mark.timeout(60)
@pytest.mark.parametrize("exc, status, line", [("KeyboardInterrupt", 130, "tqtdi: interrupted"),
                                               ("Terminated", 143, "tqtdi: terminated")])
def test_interrupt_inside_a_finalizer_still_stops_with_one_line(exc, status, line):
    """A signal handled while Python runs a finalizer (a weakref callback, a __del__: seen under load, Ctrl-C
    landing in WeakValueDictionary's callback) cannot raise there: Python would print "Exception ignored in"
    with a traceback and the command would go on. The front door delivers it again outside, so the command
    stops: one line, 130 or 143."""
    code = f"""
import gc, sys, time
from tdialgebra import cli
from tdialgebra.cli import Terminated

class Finalized:
    def __del__(self):
        raise {exc}()  # as the signal handler raises when the signal arrives here

def work(args):
    Finalized()  # collected at once: the interrupt is raised inside __del__
    gc.collect()
    end = time.monotonic() + 20
    while time.monotonic() < end:
        sum(range(1000))
    return 0

def register(subparsers):
    subparsers.add_parser("work").set_defaults(func=work)

sys.modules["fake_cmd"] = sys.modules[__name__]
cli.COMMAND_MODULES["work"] = "fake_cmd"
cli.TOP_LEVEL_COMMANDS.append("fake_cmd")
sys.exit(cli.main(["work"]))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=50)
    assert (out.returncode, out.stderr.strip()) == (status, line), out.stderr
