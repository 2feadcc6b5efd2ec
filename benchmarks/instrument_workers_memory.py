"""Peak memory of ``tqtdi tdi`` on a long full-measurement file: one process against chunk tasks (issue 25 item 5).

A LISA Instrument 2.3 run of ``--minutes`` (default 10) on LISA Instrument's default configuration is stretched
to ``--hours`` by tiling every dataset (mprs, beatnotes, offsets; the metadata's size set to match): the
numbers are then not a physical run, but every dataset has the length of a long one, which is what memory
depends on. Each variant runs in its own process ,
so the peaks do not mix (``os.wait4``'s usage of that child):

    python benchmarks/instrument_workers_memory.py --hours 24

prints the peak RSS [MB] and wall time [s] of ``tqtdi tdi X16-1`` in one process and with ``--scheduler
threads --workers 2`` (both the chunk tasks of :mod:`tdialgebra.io.instrumentchunks`; the workers are threads
of the same process, so its peak includes them and Dask),
and whether the two outputs are the same bytes.

Measured (2026-12-23, the shared 2-core machine at load ~6, ``--chunk 65536``): 24 h (397 MB file): one process
366 MB, 2 thread workers 496 MB; 144 h (2.1 GB file): 374 MB and 539 MB; same bytes. Before the chunk tasks
(every dataset read whole by ``lisainstrument.Pipeline``) one process took 578 MB and 1779 MB.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import warnings

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def make_file(folder, minutes, hours):
    import h5py
    import numpy as np
    from lisainstrument import Instrument

    sys.path.insert(0, os.path.join(ROOT, "tests"))
    from _interop import tianqin_flexing_orbit

    from orbits.lighttime import LightTimes
    from tdialgebra.io.lisaorbits import write_lisaorbits

    o = tianqin_flexing_orbit(hours=1.0)
    orbit = os.path.join(folder, "orbit.h5")
    write_lisaorbits(orbit, o, dt=10.0, light_times=LightTimes(o))
    short = os.path.join(folder, "short.h5")
    size = int(minutes * 60 * 4)
    ins = Instrument(size=size, dt=0.25, orbits=orbit, orbit_dataset="tcb/ltt", seed=9, delay_isc_min=0.5,
                     delay_isc_max=0.7)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ins.export_hdf5(short, overwrite=True)
    n = int(hours * 3600 * 4)
    long = os.path.join(folder, "long.h5")
    with h5py.File(short, "r") as src, h5py.File(long, "w") as dst:
        for key, value in src.attrs.items():
            dst.attrs[key] = value
        md = json.loads(src.attrs["metadata_json"])
        md["size"] = n
        dst.attrs["metadata_json"] = json.dumps(md)

        def copy(name, obj):
            if isinstance(obj, h5py.Dataset):
                if obj.ndim == 1 and obj.shape[0] == size:
                    reps = -(-n // size)
                    ds = dst.create_dataset(name, shape=(n,), dtype=obj.dtype, chunks=(min(n, 1 << 16),))
                    values = obj[()]
                    for r in range(reps):
                        a, b = r * size, min((r + 1) * size, n)
                        ds[a:b] = values[:b - a]
                else:
                    ds = dst.create_dataset(name, data=obj[()])
                for key, value in obj.attrs.items():
                    ds.attrs[key] = n if key == "index_stop" else value
            else:
                dst.require_group(name)

        src.visititems(copy)
    del np
    return long


def run(data, out, extra, chunk):
    cmd = [sys.executable, "-m", "tdialgebra.cli", "tdi", "X16-1", "--data", data, "-o", out, "--no-progress",
           "--chunk", str(chunk), *extra]
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    t = time.perf_counter()
    child = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(child.pid, 0)  # this child's own peak, not the largest child so far
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode:
        raise SystemExit(f"{' '.join(cmd)} failed ({child.returncode})")
    return time.perf_counter() - t, usage.ru_maxrss / 1024.0


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--minutes", type=float, default=10.0)
    p.add_argument("--hours", type=float, default=24.0)
    p.add_argument("--variant", choices=("one", "workers", "both"), default="both")
    p.add_argument("--chunk", type=int, default=1 << 16, help="samples per chunk (tqtdi tdi --chunk)")
    p.add_argument("--make", default=None, help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.make:  # the child that builds the file (the parent stays small: a forked child's peak starts at ours)
        print(make_file(args.make, args.minutes, args.hours))
        return
    with tempfile.TemporaryDirectory() as folder:
        env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
        made = subprocess.run([sys.executable, __file__, "--make", folder, "--minutes", str(args.minutes),
                               "--hours", str(args.hours)], check=True, env=env, capture_output=True, text=True)
        data = made.stdout.strip().splitlines()[-1]
        size_mb = os.path.getsize(data) / 1e6
        results = {"hours": args.hours, "chunk": args.chunk, "file_MB": round(size_mb, 1), "load": os.getloadavg()}
        if args.variant in ("workers", "both"):
            w, rss = run(data, os.path.join(folder, "two.h5"), ["--scheduler", "threads", "--workers", "2"], args.chunk)
            results["workers2_threads"] = {"wall_s": round(w, 1), "peak_rss_MB": round(rss)}
        if args.variant in ("one", "both"):
            w, rss = run(data, os.path.join(folder, "one.h5"), [], args.chunk)
            results["one_process"] = {"wall_s": round(w, 1), "peak_rss_MB": round(rss)}
        if args.variant == "both":
            from tdialgebra.io.hdf5 import read_tdi

            a, _ = read_tdi(os.path.join(folder, "one.h5"))
            b, _ = read_tdi(os.path.join(folder, "two.h5"))
            results["same_bytes"] = a.tobytes() == b.tobytes()
    print(json.dumps(results))


if __name__ == "__main__":
    main()
