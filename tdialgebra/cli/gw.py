"""``tqtdi gw-response``: the six link responses of GW sources on an orbit, in LISA GW Response's file layout.

``tqtdi gw-response SOURCES --orbit ORBIT [--duration 1d] [--fs 4] [--t0 T] -o links.h5`` computes
:func:`tdialgebra.evaluation.gw.response.link_responses` (sources summed) on the grid ``t0 + arange(n) / fs``
and writes it with :func:`tdialgebra.io.gwfile.write_gw_file`, a file LISA Instrument accepts as
``Instrument(gws="links.h5", orbits=<the same orbit exported>)``. SOURCES: a JSON file of sources or
``vb:NAME`` / ``vb:all`` (:mod:`tdialgebra.io.gwsources`).
"""

import json
import math

from orbits.base import validate as v
from orbits.base.errors import InputError, check_positive
from orbits.base.progress import Progress

FS_HZ = (1e-4, 1e3, "Hz")
MAX_SAMPLES = 500_000_000  # two (size, 6) float64 datasets: 48 GB
HDF5_EXTENSIONS = (".h5", ".hdf5")
#: Source-samples (sources x samples) one run may compute: benchmarks/bench_gw.py measured 2.6e6 per second
#: (100 binaries x 1 day at 4 Hz in 13.3 s), so 1e11 is about 11 hours on one core.
MAX_SOURCE_SAMPLES = 1e11
SOURCE_SAMPLES_PER_S = 2.6e6
#: The file's per-source attributes (LISA GW Response's ``gw<i>_*``, 12 per source, tdialgebra.io.gwfile) cost
#: time quadratic in their number in HDF5's default attribute storage: 24,028 attributes (2,000 sources) took
#: 366 s (measured 2026-12-23, load 5, cProfile of ``tqtdi gw-response`` on 60 samples), so about
#: ATTRIBUTE_S * (12 * sources)^2 seconds: 1 s for 100 sources, 90 s for 1,000, 10 days for 100,000.
ATTRIBUTES_PER_SOURCE = 12
ATTRIBUTE_S = 6.3e-7


def estimate_seconds(n_sources, n_samples):
    """Estimated wall time [s] of ``tqtdi gw-response``: the responses (sources x samples at
    :data:`SOURCE_SAMPLES_PER_S`) plus the per-source attributes (:data:`ATTRIBUTE_S`)."""
    return n_sources * n_samples / SOURCE_SAMPLES_PER_S + ATTRIBUTE_S * (ATTRIBUTES_PER_SOURCE * n_sources) ** 2


def check_work(n_sources, n_samples, what="--duration and --fs"):
    """InputError if ``n_sources`` x ``n_samples`` exceeds :data:`MAX_SOURCE_SAMPLES` (the estimate is stated)."""
    work = float(n_sources) * float(n_samples)
    if work > MAX_SOURCE_SAMPLES:
        raise InputError(f"{n_sources} source(s) x {n_samples:.3g} samples = {work:.3g} source-samples (about "
                         f"{work / SOURCE_SAMPLES_PER_S / 3600:.3g} h at the measured {SOURCE_SAMPLES_PER_S:.2g} per "
                         f"second); allowed: at most {MAX_SOURCE_SAMPLES:.0e} (fewer sources, or shorten {what})")


def _cmd_gw_response(args):
    from tdialgebra.cli.durations import parse_duration
    from tdialgebra.io.gwsources import load_sources, strain_files
    from tdialgebra.workflows.gw import gw_response_to_file

    duration = parse_duration(args.duration)
    fs = check_positive(args.fs, "--fs")
    v.check_number(fs, "--fs", *FS_HZ)
    n = int(round(duration * fs))
    if n < 1:
        raise InputError(f"--duration {args.duration} at --fs {fs:g} gives no samples")
    if n > MAX_SAMPLES:
        raise InputError(f"--duration {args.duration} at --fs {fs:g} gives {n:.3g} samples; allowed: at most {MAX_SAMPLES:.0e}")
    spec_is_file = not str(args.sources).lower().startswith("vb:")
    inputs = [args.orbit] + ([args.sources] if spec_is_file else [])
    v.check_output(args.output, HDF5_EXTENSIONS, "--output", inputs=inputs)
    sources = load_sources(args.sources)
    check_work(len(sources), n)
    from tdialgebra.cli.estimates import check_output_size, check_work_time

    # issue 27: the time and the size said (and bounded) before the work
    check_work_time(estimate_seconds(len(sources), n), f"{len(sources)} source(s) x {n:.3g} samples at the "
                    f"measured {SOURCE_SAMPLES_PER_S:.2g} source-samples per second, and {ATTRIBUTES_PER_SOURCE} "
                    "HDF5 attributes per source, whose cost grows as their number squared", "tqtdi gw-response",
                    allow=args.allow_long)
    check_output_size(96.0 * n, args.output, f"two ({n:.3g}, 6) float64 datasets", "tqtdi gw-response",
                      allow=args.allow_large)
    inputs += strain_files(sources)  # the tables a JSON file names are inputs too
    v.check_output(args.output, HDF5_EXTENSIONS, "--output", inputs=inputs)
    enabled = False if args.no_progress else (True if args.progress else None)
    with Progress(n, "tqtdi gw-response", enabled=enabled) as bar:
        summary = gw_response_to_file(sources, args.orbit, args.output, n, fs, t0=args.t0, progress=bar, inputs=inputs)
    summary["output"] = args.output
    if args.json:
        print(json.dumps(summary))
    else:
        worst = max(summary["rms"].values())
        print(f"wrote {args.output}: {len(sources)} source(s), 6 links x {n} samples at {fs:g} Hz from t0 = "
              f"{summary['t0']:.1f} s "
              f"(LISA GW Response layout, timeframe {summary['timeframe']}); largest link rms {worst:.3g}")
    if not math.isfinite(max(summary["rms"].values())):
        raise InputError("the link responses are not finite")
    return 0


def register(subparsers):
    p = subparsers.add_parser("gw-response", help="six link responses to GW sources, in LISA GW Response's file layout")
    p.add_argument("sources", metavar="SOURCES",
                   help="JSON file of sources (README 'Gravitational-wave signals'), vb:NAME (e.g. vb:J0806) or vb:all")
    p.add_argument("--orbit", required=True, help="orbit: 'tqtdi orbit fit' output, a trajectory, or a lisaorbits file")
    p.add_argument("--duration", default="1d", help="length: 1d, 6h, 30m, 3600s (1d)")
    p.add_argument("--fs", type=float, default=4.0, help=f"sampling frequency [Hz], {FS_HZ[0]:g}..{FS_HZ[1]:g} (4)")
    p.add_argument("--t0", type=float, default=None, help="first sample [s on the orbit's time axis] (span start + 60 s)")
    p.add_argument("-o", "--output", required=True, help="output HDF5 file (.h5 or .hdf5)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.add_argument("--allow-long", action="store_true",
                   help="run even if the estimate (sources x samples at 2.6e6 per second, and the sources' attributes) "
                        "exceeds 10 min")
    p.add_argument("--allow-large", action="store_true", help="write even if the output exceeds 2 GB")
    p.add_argument("--progress", action="store_true", help="force the progress bar")
    p.add_argument("--no-progress", action="store_true", help="never show the progress bar")
    p.set_defaults(func=_cmd_gw_response)
