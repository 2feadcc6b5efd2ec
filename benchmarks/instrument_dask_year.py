"""The instrument simulator on a Dask LocalCluster, from days to a year (issue 25 item 4).

Runs the command a user runs, ``tqtdi simulate --model instrument`` (TianQin preset, every noise, 4 Hz), for
each ``--days`` on a LocalCluster of ``--workers`` processes, and the shortest once in one process; each run in
its own process tree, whose resident memory (driver + Dask workers) is sampled every 0.2 s. Prints, per run:
wall time, the peak of the tree's summed RSS, the file size, the command's own estimate line; whether the
cluster's file has the same dataset bytes as the in-process one; and the year from the per-day slope between
the two longest runs (time and file size; the memory does not grow with the duration).

    python benchmarks/instrument_dask_year.py --days 1 4          # slope from 1 and 4 days
    python benchmarks/instrument_dask_year.py --days 365           # the year itself: needs ~125 GB of disk

Measured: see docs/validation.md ("The end-to-end simulator", processing at scale).
"""

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))


def tree_rss(pid):
    import psutil

    try:
        p = psutil.Process(pid)
        procs = [p] + p.children(recursive=True)
    except psutil.NoSuchProcess:
        return 0
    total = 0
    for q in procs:
        try:
            total += q.memory_info().rss
        except psutil.NoSuchProcess:
            pass
    return total


def run(cmd):
    load = os.getloadavg()[0]
    t = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    peak = [0]
    done = threading.Event()

    def sample():
        while not done.is_set():
            peak[0] = max(peak[0], tree_rss(proc.pid))
            time.sleep(0.2)

    th = threading.Thread(target=sample, daemon=True)
    th.start()
    out = proc.communicate()[0]
    done.set()
    th.join()
    wall = time.perf_counter() - t
    if proc.returncode != 0:
        raise SystemExit(f"failed ({proc.returncode}): {' '.join(cmd)}\n{out[-3000:]}")
    est = [line for line in out.splitlines() if "estimated" in line]
    return {"wall_s": round(wall, 1), "peak_mb": round(peak[0] / 1e6), "load_before": round(load, 2),
            "estimate": est[0].strip() if est else None}


def digest(path):
    import h5py

    h = hashlib.sha256()
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                h.update(name.encode())
                h.update(obj[()].tobytes())
        f.visititems(visit)
    return h.hexdigest()


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--days", type=float, nargs="+", default=[1.0, 4.0])
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--folder", help="where the files go (default: a temporary folder)")
    args = p.parse_args()
    from bench_instrument_sim import make_orbit

    days = sorted(args.days)
    with tempfile.TemporaryDirectory(dir=args.folder) as tmp:
        d = Path(tmp)
        orbit = d / "orbit.h5"
        make_orbit(orbit, days[-1] * 86400 + 3600.0)
        cli = "import sys; from tdialgebra.cli import main; sys.exit(main(sys.argv[1:]))"
        base = [sys.executable, "-c", cli, "simulate", "--model", "instrument", "--orbit", str(orbit)]
        results = {"workers": args.workers, "cores": os.cpu_count(), "runs": []}
        first = d / "inprocess.h5"
        r = run(base + ["--duration", f"{days[0] * 86400:g}s", "-o", str(first), "--allow-large"])
        r.update(days=days[0], mode="in-process", file_gb=round(first.stat().st_size / 1e9, 3))
        results["runs"].append(r)
        print(json.dumps(r), flush=True)
        ref = digest(first)
        for day in days:
            out = d / f"dask_{day:g}.h5"
            r = run(base + ["--duration", f"{day * 86400:g}s", "--workers", str(args.workers), "-o", str(out),
                            "--allow-large"])
            r.update(days=day, mode=f"LocalCluster({args.workers} processes)", file_gb=round(out.stat().st_size / 1e9, 3))
            if day == days[0]:
                r["same_bytes_as_in_process"] = digest(out) == ref
            results["runs"].append(r)
            print(json.dumps(r), flush=True)
            if day != days[-1]:
                out.unlink()
        dask = [r for r in results["runs"] if r["mode"].startswith("Local")]
        if len(dask) >= 2 and dask[-1]["days"] > dask[-2]["days"]:
            a, b = dask[-2], dask[-1]
            per_day = (b["wall_s"] - a["wall_s"]) / (b["days"] - a["days"])
            gb_day = (b["file_gb"] - a["file_gb"]) / (b["days"] - a["days"])
            results["per_day_s"] = round(per_day, 2)
            results["year_estimate_min"] = round((a["wall_s"] + per_day * (365 - a["days"])) / 60, 1)
            results["year_file_gb"] = round(a["file_gb"] + gb_day * (365 - a["days"]), 1)
        results["load_after"] = round(os.getloadavg()[0], 2)
    print(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
