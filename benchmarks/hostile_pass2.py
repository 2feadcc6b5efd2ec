"""Hostile inputs, second independent pass: special files at every input path, GW file consistency, API arguments.

Run by hand from the worktree root::

    PYTHONPATH=$PWD /work/venv/bin/python benchmarks/hostile_pass2.py [--only special|gw|api] [--timeout 20]

Three categories, each printed as ``tried / refused cleanly / mishandled`` with the mishandled cases listed:

- ``special``: every file input of every subcommand (trajectory and Chebyshev ``.npz``, elements, checkpoints,
  ``--dt-table``, sources and the strain tables they name, SPK ``--ephemeris``, measurement ``--data``) given a
  FIFO, ``/dev/zero``, ``/dev/urandom``, a folder, a symlink loop and a 10 GB sparse file (and a file without
  read permission when not run as root: root reads everything). Each case runs ``tdialgebra.cli.main`` in a forked
  child with a deadline; clean = exit 2 with one stderr line ``tqtdi: error: ...`` naming the path.
- ``gw``: GW strain tables whose signal is above the Nyquist frequency of their sampling (would alias), and
  LISA GW Response files whose stored velocities disagree with the finite differences of the positions.
- ``api``: the public API functions of ``tdialgebra.workflows`` called from Python with hostile arguments
  (wrong types, NaN/inf, negative/huge sizes, empty strings, names with path separators, bools for ints); clean
  = :class:`orbits.base.errors.InputError` raised within the deadline.

The cases are seeded (``--seed``, default 20); the fixtures are written to a temporary folder.

Measured (2026-12-17, seed 20, ``--timeout 10``, run as root so no unreadable-file cases), mishandled of tried:

=========  ========================  =======================  ==============================================
category   before (main at 62ed01e)  after (branch h20user)   what the mishandled were
=========  ========================  =======================  ==============================================
special    40 of 162                 0 of 162                 24 hangs (12 FIFO, 5 /dev/zero, 5 /dev/urandom,
                                                              2 sparse 10 GB), 16 symlink loops: internal
                                                              error (Path.resolve RuntimeError, exit 70)
gw         14 of 14                  0 of 14                  all accepted (no aliasing or derivative check)
api        285 of 536                0 of 536                 TypeError/AttributeError/ValueError/Overflow
                                                              from inside, absurd values accepted, True or an
                                                              int taken as a file descriptor
=========  ========================  =======================  ==============================================
"""

import argparse
import json
import os
import random
import signal
import sys
import tempfile
import time
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import numpy as np  # noqa: E402

DAY = 86400.0
SPARSE_BYTES = 10 << 30


# ----------------------------------------------------------------------------------------------- fixtures

def fixtures(folder):
    from fuzz_corpus import make_fixtures

    from tdialgebra.cli import main

    p = make_fixtures(folder)
    folder = Path(folder)
    sim = folder / "sim.h5"
    if main(["simulate", "--orbit", p["cheb"], "--duration", "300s", "--fs", "1", "-o", str(sim), "--no-progress",
             "--scheduler", "threads"]) != 0:
        raise SystemExit("fixture simulate failed")
    p["sim"] = str(sim)
    dt_csv = folder / "dt.csv"
    if main(["dt", "--all", "--orbit", p["cheb"], "--cadence", "21600", "--csv", str(dt_csv)]) != 0:
        raise SystemExit("fixture dt failed")
    p["dt_csv"] = str(dt_csv)
    return p


def special_files(folder, ext):
    """(kind, path) of hostile special files named with extension ``ext``."""
    folder = Path(folder) / f"special_{ext.strip('.') or 'none'}"
    folder.mkdir(exist_ok=True)
    out = []
    fifo = folder / f"fifo{ext}"
    if not fifo.exists():
        os.mkfifo(fifo)
    out.append(("fifo", fifo))
    for dev in ("zero", "urandom"):
        link = folder / f"dev_{dev}{ext}"
        if not link.is_symlink():
            os.symlink(f"/dev/{dev}", link)
        out.append((f"dev_{dev}", link))
    adir = folder / f"adir{ext}"
    adir.mkdir(exist_ok=True)
    out.append(("directory", adir))
    loop = folder / f"loop{ext}"
    if not loop.is_symlink():
        os.symlink(loop.name, loop)
    out.append(("symlink_loop", loop))
    sparse = folder / f"sparse{ext}"
    if not sparse.exists():
        with open(sparse, "wb") as fh:
            fh.truncate(SPARSE_BYTES)
    out.append(("sparse_10GB", sparse))
    if os.geteuid() != 0:
        locked = folder / f"unreadable{ext}"
        if not locked.exists():
            locked.write_bytes(b"x" * 64)
            locked.chmod(0)
        out.append(("unreadable", locked))
    return out


def special_invocations(p, folder):
    """(label, argv, hostile path) for every file input of every subcommand."""
    o = str(Path(folder) / "out")
    uses = [
        ("orbit fit TRAJ", ".npz", lambda x: ["orbit", "fit", x, "-o", o + ".npz"]),
        ("orbit fit --reference", ".npz", lambda x: ["orbit", "fit", p["traj"], "--report", "--reference", x,
                                                                 "-o", o + ".npz"]),
        ("orbit metrics TRAJ", ".npz", lambda x: ["orbit", "metrics", x]),
        ("orbit lighttimes ORBIT", ".npz", lambda x: ["orbit", "lighttimes", x, "--cadence", "21600",
                                                          "-o", o + "_lt.npz"]),
        ("orbit spk ORBIT", ".npz", lambda x: ["orbit", "spk", x, "-o", o + ".bsp"]),
        ("orbit export ORBIT", ".npz", lambda x: ["orbit", "export", x, "-o", o + ".h5", "--no-progress"]),
        ("orbit integrate --elements", ".json", lambda x: ["orbit", "integrate", "--elements", x, "--years", "0.01",
                                                           "-o", o + ".npz"]),
        ("orbit integrate --ephemeris", ".bsp", lambda x: ["orbit", "integrate", "--ephemeris", x, "--years", "0.01",
                                                           "-o", o + ".npz"]),
        ("orbit campaign --elements", ".json", lambda x: ["orbit", "campaign", "--elements", x, "--sigma", "a_km=1",
                                                          "--n", "2", "--years", "0.01", "-o", o + ".json"]),
        ("orbit optimize --checkpoint", ".json", lambda x: ["orbit", "optimize", "--checkpoint", x, "--resume",
                                                            "-o", o + ".json"]),
        ("check --orbit", ".npz", lambda x: ["check", "->3'322' <-33'2'2", "--orbit", x]),
        ("dt --orbit", ".npz", lambda x: ["dt", "X16-1", "--orbit", x]),
        ("catalog rank --orbit", ".npz", lambda x: ["catalog", "rank", "--by", "dt", "--orbit", x]),
        ("catalog rank --dt-table csv", ".csv", lambda x: ["catalog", "rank", "--by", "dt", "--dt-table", x]),
        ("catalog rank --dt-table json", ".json", lambda x: ["catalog", "rank", "--by", "dt", "--dt-table", x]),
        ("sensitivity --orbit", ".npz", lambda x: ["sensitivity", "X16-1", "--orbit", x]),
        ("simulate --orbit", ".npz", lambda x: ["simulate", "--orbit", x, "--duration", "60s", "--fs", "1",
                                                "-o", o + ".h5", "--no-progress"]),
        ("simulate --gw", ".json", lambda x: ["simulate", "--orbit", p["cheb"], "--gw", x, "--duration", "60s",
                                              "--fs", "1", "-o", o + ".h5", "--no-progress"]),
        ("tdi --data", ".h5", lambda x: ["tdi", "X", "--data", x, "-o", o + ".h5", "--no-progress"]),
        ("tdi --orbit", ".npz", lambda x: ["tdi", "X", "--data", p["sim"], "--orbit", x, "-o", o + ".h5",
                                           "--no-progress"]),
        ("gw-response SOURCES", ".json", lambda x: ["gw-response", x, "--orbit", p["cheb"], "--duration", "60s",
                                                    "--fs", "1", "-o", o + ".h5", "--no-progress"]),
        ("gw-response --orbit", ".npz", lambda x: ["gw-response", "vb:J0806", "--orbit", x, "--duration", "60s",
                                                   "--fs", "1", "-o", o + ".h5", "--no-progress"]),
        ("gw-response --orbit h5", ".h5", lambda x: ["gw-response", "vb:J0806", "--orbit", x, "--duration", "60s",
                                                     "--fs", "1", "-o", o + ".h5", "--no-progress"]),
        ("snr SOURCES", ".json", lambda x: ["snr", x, "--orbit", p["cheb"]]),
        ("snr --orbit", ".npz", lambda x: ["snr", "vb:J0806", "--orbit", x]),
    ]
    out = []
    cache = {}
    for label, ext, make in uses:
        if ext not in cache:
            cache[ext] = special_files(folder, ext)
        for kind, path in cache[ext]:
            out.append((f"{label} <- {kind}", make(str(path)), str(path)))
    # a strain table named by a sources file: the table itself is the hostile file
    for ext in (".txt", ".h5"):
        for kind, path in special_files(folder, ext):
            src = Path(folder) / f"sources_{kind}{ext.strip('.')}.json"
            src.write_text(json.dumps([{"type": "strain_table", "name": "T", "ecliptic_latitude": 0.1,
                                        "ecliptic_longitude": 0.2, "polarisation": 0.0, "file": str(path)}]))
            out.append((f"snr strain table {ext} <- {kind}", ["snr", str(src), "--orbit", p["cheb"]], str(path)))
    return out


def run_forked(argv, timeout):
    """(exit status or None on timeout, stderr text, seconds) of ``tdialgebra.cli.main(argv)`` in a forked child."""
    from tdialgebra.cli import main

    err = tempfile.TemporaryFile()
    start = time.monotonic()
    pid = os.fork()
    if pid == 0:  # child
        try:
            os.dup2(err.fileno(), 2)
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 1)
            code = main(argv)
        except BaseException:  # noqa: BLE001
            traceback.print_exc()
            code = 99
        sys.stderr.flush()
        os._exit(code if isinstance(code, int) else 98)
    deadline = start + timeout
    status = None
    while time.monotonic() < deadline:
        done, st = os.waitpid(pid, os.WNOHANG)
        if done:
            status = os.waitstatus_to_exitcode(st)
            break
        time.sleep(0.02)
    if status is None:
        os.killpg(pid, signal.SIGKILL) if False else os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
    err.seek(0)
    text = err.read().decode("utf-8", "replace")
    return status, text, time.monotonic() - start


def clean_refusal(status, text, path):
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if status is None:
        return "hang (killed at the deadline)"
    if status != 2:
        return f"exit {status}: {text.strip().splitlines()[-1][:200] if text.strip() else ''}"
    if len(lines) != 1 or not lines[0].startswith("tqtdi: error: "):
        return f"stderr not one 'tqtdi: error:' line: {text[:300]!r}"
    if Path(path).name not in lines[0]:
        return f"message does not name the path: {lines[0][:200]}"
    return None


def category_special(p, folder, timeout):
    cases = special_invocations(p, folder)
    bad = []
    for label, argv, path in cases:
        status, text, secs = run_forked(argv, timeout)
        why = clean_refusal(status, text, path)
        if why is None and secs > 5:
            why = f"refused after {secs:.1f} s (not at once)"
        if why:
            bad.append((label, why))
    return len(cases), bad


# ------------------------------------------------------------------------------------------- GW consistency

def gw_cases(p, folder, rng):
    """(label, callable) that must raise InputError: under-sampled (aliased) strain tables, a table whose band
    is above the Nyquist frequency of the requested sampling, lisaorbits files whose stored velocities disagree
    with the finite differences of their positions (the positions the GW response is computed on)."""
    from fuzz_corpus import craft, transform

    from tdialgebra.cli import main
    from tdialgebra.io import gwsources
    from tdialgebra.io.positions import FilePositions

    folder = Path(folder)
    cases = []

    def table(name, t, hp, hc):
        path = folder / f"strain_{name}.txt"
        np.savetxt(path, np.column_stack([t, hp, hc]))
        doc = folder / f"strain_{name}.json"
        doc.write_text(json.dumps([{"type": "strain_table", "name": name, "file": path.name,
                                    "ecliptic_latitude": {"value": 10, "unit": "deg"},
                                    "ecliptic_longitude": {"value": 20, "unit": "deg"}}]))
        return str(doc)

    t = np.arange(0.0, 4000.0, 10.0)  # Nyquist 0.05 Hz, half Nyquist 0.025 Hz
    for f in (0.03, 0.04, 0.06, 0.07):  # 0.06, 0.07 Hz: above Nyquist, seen folded to 0.04, 0.03 Hz
        hp = 1e-21 * np.sin(2 * np.pi * f * t)
        doc = table(f"tone{f}", t, hp, 0.5 * hp)
        cases.append((f"strain table, a {f} Hz wave sampled every 10 s (< 4 samples per cycle)",
                      lambda d=doc: gwsources.load_sources(d)))
    alt = 1e-21 * (-1.0) ** np.arange(t.size)
    doc = table("alternating", t, alt, 0 * alt)
    cases.append(("strain table alternating samples (at Nyquist)", lambda d=doc: gwsources.load_sources(d)))
    noise = 1e-21 * rng.standard_normal(t.size)
    doc = table("white", t, noise, noise[::-1].copy())
    cases.append(("strain table of white noise (half its power above half Nyquist)",
                  lambda d=doc: gwsources.load_sources(d)))
    t1 = np.arange(0.0, 4000.0, 1.0)
    doc = table("tone0.2", t1, 1e-21 * np.sin(2 * np.pi * 0.2 * t1), 0 * t1)

    def band():
        src = gwsources.load_sources(doc)
        gwsources.check_band(src, 0.0, 3999.0, fs=0.1)  # a 0.2 Hz table sampled at 0.1 Hz would alias

    cases.append(("strain table with a 0.2 Hz wave requested at fs = 0.1 Hz (check_band)", band))

    # lisaorbits files: velocities reversed, doubled, or shifted by one sample
    ok = folder / "orbit_ok.h5"
    if main(["orbit", "export", p["cheb"], "-o", str(ok), "--dt", "3600", "--no-progress"]) != 0:
        raise SystemExit("fixture orbit export failed")
    for label, change in (("reversed", lambda v: -v), ("doubled", lambda v: 2.0 * v),
                          ("one sample late", lambda v: np.concatenate([v[:1], v[:-1]])),
                          ("zeroed", lambda v: 0.0 * v)):
        dst = folder / f"orbit_v_{label.replace(' ', '_')}.h5"
        craft(ok, dst, transform("tcb/v", change))
        cases.append((f"lisaorbits tcb/v {label} (inconsistent with tcb/x)", lambda d=dst: FilePositions(d)))
    from tdialgebra.io.lisaorbits import load_lisaorbits

    for label, change in (("reversed", lambda v: -v), ("doubled", lambda v: 2.0 * v), ("zeroed", lambda v: 0.0 * v)):
        dst = folder / f"orbit_dltt_{label}.h5"
        craft(ok, dst, transform("tcb/d_ltt", change))
        cases.append((f"lisaorbits tcb/d_ltt {label} (inconsistent with tcb/ltt)", lambda d=dst: load_lisaorbits(d)))
    return cases


def category_gw(p, folder, rng):
    from orbits.base.errors import InputError

    cases = gw_cases(p, folder, rng)
    bad = []
    for label, fn in cases:
        try:
            fn()
        except InputError:
            continue
        except Exception as exc:  # noqa: BLE001
            bad.append((label, f"{type(exc).__name__}: {str(exc)[:160]}"))
            continue
        bad.append((label, "accepted"))
    return len(cases), bad


# ---------------------------------------------------------------------------------------------- API arguments

HOSTILE = [None, True, False, float("nan"), float("inf"), -float("inf"), -1, 0, -1.0, 1e300, 10**30, "", " ",
           "../etc/passwd", "a/b", "\x00", [], {}, object(), b"bytes", 1.5, "nan", "1e999", [1, 2], -(10**20)]


def api_cases(p, folder, rng):
    """(label, callable): each public workflow function with one argument replaced by a hostile value."""
    import inspect

    import tdialgebra as w
    from orbits.chebyshev import ChebyshevOrbit
    from tdialgebra.evaluation.sensitivity import frequency_grid

    o = Path(folder) / "api_out"
    track = w.load_track(p["cheb"])
    config = w.simulation_config(p["cheb"], 60.0, fs=1.0)
    base = {
        "simulation_config": dict(orbit=p["cheb"], duration=60.0, fs=1.0),
        "simulate_to_file": dict(config=config, output=str(o) + ".h5"),
        "apply_to_file": dict(combination="X", data=p["sim"], output=str(o) + "_tdi.h5"),
        "open_measurements": dict(path=p["sim"]),
        "rank_catalog": dict(by="dt", dt_table=p["dt_csv"]),
        "read_dt_table": dict(path=p["dt_csv"]),
        "select_entries": dict(),
        "light_time_table": dict(orbit=ChebyshevOrbit.load(p["cheb"]), cadence=21600.0),
        "sensitivity_table": dict(entries=[w.sensitivity_entry("X16-1")], geometry=w.nominal_geometry(),
                                  f=frequency_grid(n=5), n_sky=48),
        "snr_table": dict(sources=w.load_sources("vb:J0806"), entries=w.snr_entries(["X16-1"]), track=track,
                          t_start=track.span[0] + 100.0 if hasattr(track, "span") else 100.0, duration=DAY),
        "gw_response_to_file": dict(sources="vb:J0806", orbit=p["cheb"], output=str(o) + "_gw.h5", n=60, fs=1.0),
        "load_track": dict(path=p["cheb"]),
        "TdiJob": dict(combination="X", data=w.open_measurements(p["sim"])),
    }
    cases = []
    for fname, kwargs in base.items():
        fn = getattr(w, fname, None)
        if fn is None:
            cases.append((f"{fname}: missing from tdialgebra", None, False))
            continue
        try:
            sig = inspect.signature(fn)
        except (TypeError, ValueError):
            continue
        params = [q for q in sig.parameters.values() if q.kind in (q.POSITIONAL_OR_KEYWORD, q.KEYWORD_ONLY)
                  and q.name not in ("self", "progress", "inputs")]
        required = {q.name for q in params if q.default is q.empty}
        kw = {k: v for k, v in kwargs.items() if k in sig.parameters}
        if not required <= set(kw):
            cases.append((f"{fname}: fixture lacks {sorted(required - set(kw))}", None, False))
            continue
        for q in params:
            values = rng.sample(HOSTILE, 8)
            for value in values:
                args = dict(kw, **{q.name: value})
                plausible = _plausible(value, q.default, q.name)
                cases.append((f"{fname}({q.name}={value!r:.40})", lambda f=fn, a=args: f(**a), plausible))
    return cases


#: Values valid for one parameter although the generic rule of :func:`_plausible` would call them hostile.
VALID = {"shapiro": ([], "")}


def _plausible(value, default, name=""):
    """True if accepting ``value`` for a parameter whose default is ``default`` is right (a valid value, not an
    attack): None where None is the default, a bool for a switch, 1.5 for a positive number."""
    if any(value == ok and type(value) is type(ok) for ok in VALID.get(name, ())):
        return True
    if value is None:
        return default is None
    if isinstance(value, bool):
        return isinstance(default, bool) or default is None
    if isinstance(default, bool):
        return False
    if default == () and value == []:
        return True
    return isinstance(value, float) and value == 1.5


class _Deadline(Exception):
    pass


def category_api(p, folder, rng, timeout):
    import warnings

    from orbits.base.errors import InputError

    def alarm(signum, frame):
        raise _Deadline()

    signal.signal(signal.SIGALRM, alarm)
    cases = api_cases(p, folder, rng)
    bad = []
    for label, fn, plausible in cases:
        if fn is None:
            bad.append((label, "no case built"))
            continue
        signal.alarm(int(timeout))
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                fn()
        except InputError:
            continue
        except _Deadline:
            bad.append((label, f"no answer within {timeout} s"))
            continue
        except Exception as exc:  # noqa: BLE001
            tb = traceback.extract_tb(exc.__traceback__)[-1]
            bad.append((label, f"{type(exc).__name__}: {str(exc)[:120]} [{Path(tb.filename).name}:{tb.lineno}]"))
            continue
        finally:
            signal.alarm(0)
        if not plausible:  # a valid value is accepted; anything else must be refused
            bad.append((label, "accepted"))
    return len(cases), bad


# ---------------------------------------------------------------------------------------------------- main

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=("special", "gw", "api"), action="append")
    ap.add_argument("--seed", type=int, default=20)
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("--show", type=int, default=200, help="mishandled cases listed per category")
    args = ap.parse_args(argv)
    only = args.only or ["special", "gw", "api"]
    # a hostile path argument of True or 0 is a file descriptor to open() (fd 1, fd 0): report on a copy
    report = os.fdopen(os.dup(1), "w")
    rng = random.Random(args.seed)
    nrng = np.random.default_rng(args.seed)
    cwd = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="hostile2_") as folder:
        os.chdir(folder)  # a hostile output name ("nan", "a/b") is relative: written here, never into a checkout
        p = fixtures(folder)
        results = {}
        if "special" in only:
            results["special"] = category_special(p, folder, args.timeout)
        if "gw" in only:
            results["gw"] = category_gw(p, folder, nrng)
        if "api" in only:
            results["api"] = category_api(p, folder, rng, args.timeout)
        os.chdir(cwd)
    total_bad = 0
    for cat, (tried, bad) in results.items():
        print(f"{cat:8s} tried {tried:4d}  refused cleanly {tried - len(bad):4d}  mishandled {len(bad):4d}",
              file=report)
        for label, why in bad[: args.show]:
            print(f"    {label}: {why}", file=report)
        total_bad += len(bad)
    report.flush()
    return 1 if total_bad else 0


if __name__ == "__main__":
    sys.exit(main())
