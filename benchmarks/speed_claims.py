"""Every comparative speed figure README states, measured side by side: both sides, the same input, one run.

Benchmarks layer (run by hand, not by the tests). The claims (:data:`CLAIMS`), each at the size README states
unless told otherwise:

- ``pytdi``: "30x PyTDI" (README, "With the LISA tools", speed): one day of LISA Instrument 2.3's default
  output at 4 Hz (all noises, locking N1-12, clocks), the toolkit's read + eta + X16-1 against PyTDI 2.2.1's
  ``Data.from_instrument`` + ``X2``, twice: **X2 only** (no clock correction on either side) and
  **clock-corrected** (the toolkit's sideband correction; PyTDI's ``LISAClockCorrection(X2_ETA)`` evaluated
  as in ``tests/_interop.py``, its array bug patched). The two ratios are reported apart: the clock-corrected
  one is mostly PyTDI's correction.
- ``gw``: "75x LISA GW Response" (README, "Link responses", speed): 100 random galactic binaries, one day at
  4 Hz, the six link responses summed, on the same lisaorbits file: the toolkit's ``link_responses`` against
  LISA GW Response 3.0.2 (its source set-up, which interpolates the orbit, and ``compute_gw_response``) in a
  Python 3.12 interpreter (``--gwr-python``, or ``TQTDI_LISAGWRESPONSE_PYTHON``).

Each side runs in processes of its own. **cold**: a new process with a fresh, empty ``NUMBA_CACHE_DIR``
(numba compiles every kernel the task needs); **warm**: a new process on the cache the cold one filled, and
the second call inside a process. For every run: the task's wall and CPU time (inside the process), and the
whole process's wall and CPU time (interpreter, imports and all; CPU from ``getrusage(RUSAGE_CHILDREN)``).
PyTDI and LISA GW Response use no numba: their first process is their cold one. The outputs are compared
(in band for PyTDI, per link for LISA GW Response) so that both sides did the same work.

Writes ``OUT.json`` and ``OUT.md``: the date, the machine (``nproc``, CPU model), the load (``uptime``
before and after) and a table per claim. On a shared machine, timings under load are upper bounds and the
ratios of CPU times are the fairer measure.

    python benchmarks/speed_claims.py --out speed_claims                      # both claims at README's sizes
    python benchmarks/speed_claims.py --out s --claims pytdi --days 0.25      # 6 h instead of one day
    python benchmarks/speed_claims.py --out s --claims gw --sources 10 --hours 6
"""

import argparse
import datetime
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))

#: The claims: name -> (README's figure, what is compared).
CLAIMS = {
    "pytdi": ("30x PyTDI in CPU from a fresh process (51x warm, 27x wall) on one day of LISA Instrument's "
              "default output, clock-corrected X16-1 against PyTDI's X2 and LISAClockCorrection",
              "read + eta + X16-1 (+ clock correction) against from_instrument + X2 (+ LISAClockCorrection)"),
    "gw": ("75x LISA GW Response on 100 binaries x one day at 4 Hz",
           "link_responses of the summed sources against LISA GW Response's set-up + compute_gw_response"),
}


# --- the tasks, run in child processes -------------------------------------------------------------------------

def _task_ours(path, clock):
    from tdialgebra.evaluation.compile import compile_loop
    from tdialgebra.io.catalog import resolve_entry
    from tdialgebra.io.lisainstrument import Pipeline, read_measurements

    entry = resolve_entry("X16-1")
    pipe = Pipeline(read_measurements(path), compile_loop(entry["loop"], anchor=entry.get("anchor")), clock=clock)
    return pipe.run(), {"valid": [int(v) for v in pipe.valid]}


def _task_pytdi(path, clock):
    import logging

    import h5py
    import pytdi
    from _interop import pytdi_clock_correction  # the same fixed evaluation as the tests
    from pytdi.michelson import X2, X2_ETA

    logging.getLogger("pytdi").setLevel(logging.ERROR)
    data = pytdi.Data.from_instrument(path)
    with h5py.File(path, "r") as f:
        md = json.loads(f.attrs["metadata_json"])
        freqs = {f"{kind}_{m}": np.asarray(f[f"debug/{kind}_carrier_offsets/{m}"][()], dtype=float)
                 for kind in ("sci", "ref", "tmi") for m in ("12", "23", "31", "13", "32", "21")} if clock else None
    x2 = np.asarray(X2.build(**data.args)(data.measurements))
    if clock:
        corr = pytdi_clock_correction(pytdi.LISAClockCorrection(X2_ETA, modulation_freqs=md["modulation_freqs"]),
                                      data, freqs)
        x2 = x2 - corr
    return -x2 / md["central_freq"], {}  # X16-1 = -X2, in fractional frequency


def _task_gw(job_path):
    from tdialgebra.evaluation.gw.response import link_responses
    from tdialgebra.io.orbitfile import load_provider
    from tdialgebra.io.positions import load_positions

    job = np.load(job_path)
    spec = json.loads(str(job["ours"]))
    from bench_gw import random_binaries

    sources = random_binaries(spec["sources"])
    lt, pos = load_provider(spec["orbit"]), load_positions(spec["orbit"])
    y = link_responses(sources, job["t"], lt, pos)
    return np.stack([y[link] for link in sorted(y)]), {"links": sorted(y)}


def child(args):
    import warnings

    warnings.simplefilter("ignore")
    runs = []
    for _ in range(args.repeat):
        w, c = time.perf_counter(), time.process_time()
        if args.child == "gw":
            out, info = _task_gw(args.file)
        else:
            side, kind = args.child.split("_")
            out, info = (_task_ours if side == "ours" else _task_pytdi)(args.file, kind == "clock")
        runs.append({"wall_s": time.perf_counter() - w, "cpu_s": time.process_time() - c})
    np.save(args.save, out)
    print(json.dumps(dict(info, runs=runs)))  # no ru_maxrss: Linux carries the parent's peak across fork + exec
    return 0


# --- the parent: processes, caches, tables -----------------------------------------------------------------------

def _process(cmd, env, cwd=None):
    """Run ``cmd``; (its JSON line or None, whole-process wall [s], whole-process CPU [s])."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    w = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=cwd, check=False)
    wall = time.perf_counter() - w
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if r.returncode:
        raise SystemExit(f"{' '.join(map(str, cmd[:4]))}... failed ({r.returncode}):\n{r.stderr[-3000:]}")
    lines = [x for x in r.stdout.strip().splitlines() if x.startswith("{")]
    return (json.loads(lines[-1]) if lines else None), wall, cpu


def _side(name, path, save, cache, repeat):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache),
               PYTHONPATH=os.pathsep.join([str(ROOT)] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    info, wall, cpu = _process([sys.executable, __file__, "--child", name, "--file", str(path), "--save", str(save),
                                "--repeat", str(repeat)], env)
    return dict(info, process_wall_s=wall, process_cpu_s=cpu)


def _ours_cold_warm(name, path, save, tmp):
    """{cold: one call in a new process on an empty numba cache; warm: a new process on the cache the cold one
    filled, two calls (the second warm in the process); its whole-process figures for one call alone are the
    process's less the second call}."""
    cache = Path(tempfile.mkdtemp(dir=tmp, prefix="numba-"))
    cold, warm = _side(name, path, save, cache, 1), _side(name, path, save, cache, 2)
    warm["process_wall_one_call_s"] = warm["process_wall_s"] - warm["runs"][1]["wall_s"]
    warm["process_cpu_one_call_s"] = warm["process_cpu_s"] - warm["runs"][1]["cpu_s"]
    return {"cold": cold, "warm": warm}


def _ratio(theirs, ours):
    return theirs / ours if ours > 0 else None


def claim_pytdi(tmp, days, data=None, orbit=None):
    """The toolkit against PyTDI on one LISA Instrument file (made here unless ``data`` is given)."""
    from bench_instrument import generate

    from tdialgebra.evaluation.timedomain.spectra import lowpass_taps

    if data is None:
        if orbit is None:
            orbit = os.path.join(tmp, "tianqin.h5")
            _orbit_file(orbit, hours=24 * days + 6)
        data = os.path.join(tmp, "instrument.h5")
        w = time.perf_counter()
        generate(orbit, data, days)
        print(f"LISA Instrument: {days:g} d written in {time.perf_counter() - w:.0f} s", flush=True)
    result = {"input": f"{days:g} d of LISA Instrument 2.3 default output at 4 Hz ({os.path.basename(data)})"}
    for kind in ("x2", "clock"):
        ours_npy, theirs_npy = os.path.join(tmp, f"ours_{kind}.npy"), os.path.join(tmp, f"pytdi_{kind}.npy")
        ours = _ours_cold_warm(f"ours_{kind}", data, ours_npy, tmp)
        print(f"toolkit {kind}: {json.dumps(ours)}", flush=True)
        theirs = _side(f"pytdi_{kind}", data, theirs_npy, Path(tmp) / "unused", 1)  # no compilation cache: one call
        print(f"PyTDI {kind}: {json.dumps(theirs)}", flush=True)
        a, b = np.load(ours_npy), np.load(theirs_npy)
        lo, hi = ours["cold"]["valid"]
        lo, hi = lo + 200, hi - 200
        h = lowpass_taps(0.4, 0.6, 4.0)
        diff = np.convolve(a[lo:hi] - b[lo:hi], h, "valid")
        ref = np.convolve(b[lo:hi], h, "valid")
        result[kind] = {"toolkit": ours, "pytdi": theirs,
                        "in_band_difference_over_rms": float(np.sqrt(np.mean(diff ** 2) / np.mean(ref ** 2)))}
    return result


def _orbit_file(path, hours):
    from bench_gw import orbit_file

    return orbit_file(Path(path), hours)


def claim_gw(tmp, n_sources, hours, fs=4.0, python=None):
    """The toolkit's link responses against LISA GW Response's on the same lisaorbits file and times."""
    from _gwr import RUNNER, lisagwresponse_job, lisagwresponse_python
    from bench_gw import random_binaries

    from orbits.links import LISA_INDEX

    python = python or lisagwresponse_python()
    if python is None:
        return {"skipped": "no Python 3.12 with lisagwresponse 3.x (--gwr-python or TQTDI_LISAGWRESPONSE_PYTHON)"}
    orbit = _orbit_file(os.path.join(tmp, "tianqin_gw.h5"), hours)
    t = 3600.0 + np.arange(int(hours * 3600 * fs)) / fs
    sources = random_binaries(n_sources)
    job, arrays = lisagwresponse_job(sources, orbit, t, orbit_interp_order=2, total=True)
    job_path, out_path = os.path.join(tmp, "gwr_job.npz"), os.path.join(tmp, "gwr_out.npz")
    np.savez(job_path, t=t, job=json.dumps(job), ours=json.dumps({"sources": n_sources, "orbit": orbit}), **arrays)
    ours_npy = os.path.join(tmp, "ours_gw.npy")
    ours = _ours_cold_warm("gw", job_path, ours_npy, tmp)
    print(f"toolkit gw: {json.dumps(ours)}", flush=True)
    _, wall, cpu = _process([python, str(RUNNER), job_path, out_path], dict(os.environ))
    with np.load(out_path) as out:
        y, links, init, comp = out["y"].sum(axis=0), [int(x) for x in out["links"]], out["seconds_init"], out["seconds_compute"]
        version = str(out["version"])
    theirs = {"runs": [{"wall_s": float(init.sum() + comp.sum()), "compute_gw_response_s": float(comp.sum())}],
              "process_wall_s": wall, "process_cpu_s": cpu, "version": version}
    print(f"LISA GW Response: {json.dumps(theirs)}", flush=True)
    a = np.load(ours_npy)
    diff = max(float(np.max(np.abs(a[i] - y[:, links.index(int(LISA_INDEX[link]))]))
                     / np.sqrt(np.mean(y[:, links.index(int(LISA_INDEX[link]))] ** 2)))
               for i, link in enumerate(ours["cold"]["links"]))
    return {"input": f"{n_sources} random binaries x {hours:g} h at {fs:g} Hz, six links", "toolkit": ours,
            "lisagwresponse": theirs, "max_difference_over_rms": diff}


def machine():
    model = "?"
    try:
        with open("/proc/cpuinfo") as fh:
            model = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return {"nproc": os.cpu_count(), "cpu_model": model, "python": platform.python_version(),
            "platform": platform.platform()}


def uptime():
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return "load average: %.2f, %.2f, %.2f" % os.getloadavg()


def _row(label, theirs, ours, key):
    t, o = theirs[key], ours[key]
    return f"| {label} | {t:.2f} | {o:.2f} | {_ratio(t, o):.1f}x |"


def markdown(res):
    m = res["machine"]
    lines = ["# Speed claims, measured side by side", "",
             f"`{res['command']}`, {res['date']}; {m['nproc']} CPUs ({m['cpu_model']}), Python {m['python']}.",
             f"Load: `{res['load_before']}` before, `{res['load_after']}` after. Under load the times are upper "
             "bounds; the CPU ratios are the fairer measure.", ""]
    for key, label in (("x2", "X2 only"), ("clock", "clock-corrected")):
        c = res.get("pytdi", {}).get(key)
        if not c:
            continue
        ours, theirs = c["toolkit"], c["pytdi"]
        run = theirs["runs"][0]
        lines += [f"## PyTDI, {label}: {res['pytdi']['input']}", "",
                  f"README: {CLAIMS['pytdi'][0]}. PyTDI compiles nothing: one call in a new process. Outputs differ "
                  f"in band by {c['in_band_difference_over_rms']:.1e} of PyTDI's rms.", "",
                  "| measure | PyTDI [s] | toolkit [s] | ratio |", "| --- | --- | --- | --- |",
                  _row("task CPU, cold (toolkit: new process, empty numba cache)", run, ours["cold"]["runs"][0], "cpu_s"),
                  _row("task wall, cold", run, ours["cold"]["runs"][0], "wall_s"),
                  _row("task CPU, new process on a warm numba cache", run, ours["warm"]["runs"][0], "cpu_s"),
                  _row("task CPU, warm (toolkit: second call in the process)", run, ours["warm"]["runs"][1], "cpu_s"),
                  _row("task wall, warm (second call)", run, ours["warm"]["runs"][1], "wall_s"),
                  _row("whole process CPU, cold (interpreter, imports, one call)", theirs, ours["cold"], "process_cpu_s"),
                  _row("whole process wall, cold", theirs, ours["cold"], "process_wall_s"),
                  f"| whole process CPU, warm numba cache (one call) | {theirs['process_cpu_s']:.2f} | "
                  f"{ours['warm']['process_cpu_one_call_s']:.2f} | "
                  f"{_ratio(theirs['process_cpu_s'], ours['warm']['process_cpu_one_call_s']):.1f}x |", ""]
    g = res.get("gw")
    if g and "skipped" not in g:
        ours, theirs = g["toolkit"], g["lisagwresponse"]
        run = theirs["runs"][0]
        lines += [f"## LISA GW Response {theirs['version']}: {g['input']}", "",
                  f"README: {CLAIMS['gw'][0]}. Largest difference {g['max_difference_over_rms']:.1e} of a link's rms. "
                  "LISA GW Response's task time is its own (set-up + compute_gw_response, timed inside its process); "
                  "its CPU is the whole process's.", "",
                  "| measure | LISA GW Response [s] | toolkit [s] | ratio |", "| --- | --- | --- | --- |",
                  _row("task wall, cold (toolkit: new process, empty numba cache)", run, ours["cold"]["runs"][0], "wall_s"),
                  _row("task wall, new process on a warm numba cache", run, ours["warm"]["runs"][0], "wall_s"),
                  _row("task wall, warm (toolkit: second call)", run, ours["warm"]["runs"][1], "wall_s"),
                  _row("whole process wall, cold", theirs, ours["cold"], "process_wall_s"),
                  _row("whole process CPU, cold", theirs, ours["cold"], "process_cpu_s"),
                  f"| whole process CPU, warm numba cache (one call) | {theirs['process_cpu_s']:.2f} | "
                  f"{ours['warm']['process_cpu_one_call_s']:.2f} | "
                  f"{_ratio(theirs['process_cpu_s'], ours['warm']['process_cpu_one_call_s']):.1f}x |", ""]
    elif g:
        lines += ["## LISA GW Response", "", f"Not measured: {g['skipped']}.", ""]
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="speed_claims", help="writes OUT.json and OUT.md")
    ap.add_argument("--claims", default="pytdi,gw", help="comma-separated: " + ", ".join(CLAIMS))
    ap.add_argument("--days", type=float, default=1.0, help="pytdi: days of LISA Instrument data (1, README's)")
    ap.add_argument("--data", help="pytdi: an existing LISA Instrument default-output file instead of making one")
    ap.add_argument("--sources", type=int, default=100, help="gw: random binaries (100, README's)")
    ap.add_argument("--hours", type=float, default=24.0, help="gw: hours at 4 Hz (24, README's)")
    ap.add_argument("--gwr-python", help="gw: a Python 3.12 with lisagwresponse 3.x")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--file", help=argparse.SUPPRESS)
    ap.add_argument("--save", help=argparse.SUPPRESS)
    ap.add_argument("--repeat", type=int, default=2, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        return child(args)
    claims = [c.strip() for c in args.claims.split(",") if c.strip()]
    bad = [c for c in claims if c not in CLAIMS]
    if bad:
        ap.error(f"unknown claim {bad}; allowed: {', '.join(CLAIMS)}")
    res = {"command": "python benchmarks/speed_claims.py " + " ".join(argv if argv is not None else sys.argv[1:]),
           "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
           "machine": machine(), "load_before": uptime()}
    print(res["load_before"], flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        if "pytdi" in claims:
            res["pytdi"] = claim_pytdi(tmp, args.days, args.data)
        if "gw" in claims:
            res["gw"] = claim_gw(tmp, args.sources, args.hours, python=args.gwr_python)
    res["load_after"] = uptime()
    Path(args.out + ".json").write_text(json.dumps(res, indent=1) + "\n")
    Path(args.out + ".md").write_text(markdown(res))
    print(markdown(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
