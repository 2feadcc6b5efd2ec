"""``tqtdi orbit export``: an interpolated orbit written in another tool's format (lisaorbits HDF5).

    tqtdi orbit export orbit_cheb.npz --format lisaorbits -o tianqin.h5 [--dt 10] [--start S] [--duration D]

The file is read by LISA Instrument, PyTDI's ``Data.from_orbits`` and lisaorbits as one of theirs; what
differs from a LISA file (geocentric frame, TDB seconds from the project's epoch, zero proper-time
deviations, the Earth's Shapiro delay) is stated in its attributes (:mod:`tdialgebra.io.lisaorbits`).
"""

from orbits.base import validate as v
from orbits.base.errors import InputError
from orbits.base.progress import Progress

FORMATS = ("lisaorbits",)
#: --dt [s]: 1 s (below it a 5-year file exceeds the sample bound of the writer) to 1e6 s (11.6 days: the
#: 3.65-day TianQin orbit would be sampled less than once per revolution; lisaorbits' LISA default is 1e5 s).
EXPORT_DT_S = (1.0, 1e6, "s")
OUTPUT_EXTENSIONS = (".h5", ".hdf5")
#: Bytes per sample of a lisaorbits file (:func:`tdialgebra.io.lisaorbits.write_lisaorbits`): float64 tcb/x, v, a
#: (3 x 3 each), tcb/n (6 x 3), tcb/ltt, d_ltt, tcb/ppr, d_ppr, tps/ppr, d_ppr (6 each), tcb/delta_tau and
#: tps/delta_t (3 each): 87 numbers. The HDF5 headers add a few kB.
BYTES_PER_SAMPLE = 8 * (3 * 9 + 18 + 6 * 6 + 2 * 3)


def planned_size(span, dt, start=None, duration=None):
    """(first sample [s], number of samples, bytes) that an export of the light times' ``span`` would write,
    by the rule of :func:`tdialgebra.io.lisaorbits.write_lisaorbits` (first sample: the first multiple of
    ``dt`` in the span unless ``start`` is given; to the end of the span or ``start + duration``)."""
    import math

    lo, hi = span
    first = math.ceil(lo / dt) * dt if start is None else float(start)
    end = hi if duration is None else min(hi, first + duration)
    size = max(int(math.floor((end - first) / dt + 1e-9)) + 1, 1)
    return first, size, size * BYTES_PER_SAMPLE


def _human(n_bytes):
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.3g} {unit}"
    return f"{n_bytes} B"


def register(subparsers):
    """Add ``export`` to the ``tqtdi orbit`` sub-commands."""
    from tdialgebra.io.lisaorbits import DEFAULT_DT

    p = subparsers.add_parser("export", help="write an interpolated orbit as a lisaorbits HDF5 orbit file")
    p.add_argument("orbit", help="interpolated-orbit file (.npz written by 'tqtdi orbit fit')")
    p.add_argument("--format", default="lisaorbits", help="output format: lisaorbits (default)")
    p.add_argument("-o", "--output", required=True, help="file to write (.h5 or .hdf5)")
    p.add_argument("--dt", type=float, default=DEFAULT_DT, help=f"sampling [s], {EXPORT_DT_S[0]:g}..{EXPORT_DT_S[1]:g} (default {DEFAULT_DT:g})")
    p.add_argument("--start", type=float, default=None,
                   help="first sample [s, TDB from t0] (default: the start of the light times' span)")
    p.add_argument("--duration", default=None,
                   help="length to export, e.g. 1d, 6h, 3600s or 3600 (default: the whole orbit; 5 years at --dt 10 "
                        "is ~11 GB, the size is printed before writing)")
    p.add_argument("--shapiro", default="earth", help="Shapiro delays: earth (default), sun, earth,sun or none")
    p.add_argument("--progress", action="store_true", help="force the progress bar")
    p.add_argument("--no-progress", action="store_true", help="never show the progress bar")
    p.set_defaults(func=run_export)


def run_export(args):
    """Handler of ``tqtdi orbit export``."""
    import math

    from orbits.chebyshev import ChebyshevOrbit
    from orbits.lighttime import LightTimes
    from tdialgebra.io.lisaorbits import write_lisaorbits

    if args.format not in FORMATS:
        raise InputError(f"--format {args.format!r} is not known; formats: {', '.join(FORMATS)}")
    if not (isinstance(args.dt, float) and math.isfinite(args.dt) and args.dt > 0):
        raise InputError(f"--dt {args.dt!r} must be a positive number of seconds")
    v.check_number(args.dt, "--dt", *EXPORT_DT_S)
    if args.start is not None:
        v.check_number(args.start, "--start", -1e11, 1e11, "s")
    if args.duration is not None:
        from tdialgebra.cli.durations import parse_duration

        v.check_number(parse_duration(args.duration), "--duration", 0.0, 1e11, "s", lo_open=True)
    v.check_output(args.output, OUTPUT_EXTENSIONS, "--output", inputs=[args.orbit])
    if not isinstance(args.shapiro, str) or len(args.shapiro) > 100:
        raise InputError(f"--shapiro {str(args.shapiro)[:40]!r}...; allowed: earth, sun, earth,sun or none")
    from tdialgebra.io.lisaorbits import is_lisaorbits_file

    if is_lisaorbits_file(args.orbit):
        raise InputError(f"{args.orbit!r} is an HDF5 (lisaorbits) file already; export reads an interpolated orbit "
                         "(.npz from 'tqtdi orbit fit')")
    try:
        orbit = ChebyshevOrbit.load(args.orbit)
    except FileNotFoundError:
        raise InputError(f"orbit file {args.orbit!r} does not exist (make one with 'tqtdi orbit fit')") from None
    from tdialgebra.cli.durations import parse_duration

    duration = None if args.duration is None else parse_duration(args.duration)
    lt = LightTimes(orbit, shapiro=args.shapiro)
    first, total, n_bytes = planned_size(lt.span, args.dt, args.start, duration)
    if duration is not None and first + duration > lt.span[1] + args.dt:
        raise InputError(f"--duration {args.duration} from {first:.0f} s ends at {first + duration:.6g} s, beyond the "
                         f"orbit's light-time span {lt.span[0]:.0f} .. {lt.span[1]:.0f} s; allowed: at most "
                         f"{lt.span[1] - first:.0f} s (omit --duration for the whole orbit)")
    _check_free_space(args.output, n_bytes)
    print(f"writing {args.output}: {total} samples every {args.dt:g} s ({(total - 1) * args.dt / 86400.0:.4g} d), "
          f"about {_human(n_bytes)}" + ("" if duration is not None else " (the whole orbit; --duration exports less)"),
          flush=True)
    enabled = False if args.no_progress else (True if args.progress else None)
    with Progress(total, "tqtdi orbit export", enabled=enabled) as bar:
        info = write_lisaorbits(args.output, orbit, dt=args.dt, t_start=args.start, duration=duration,
                                light_times=lt, source=args.orbit, progress=bar, inputs=[args.orbit])
    print(f"wrote {args.output}: {info['size']} samples from t0 = {info['t0']:g} s every {info['dt']:g} s "
          f"(lisaorbits layout {info['version']}; links {', '.join(info['links'])})")
    return 0


def _check_free_space(output, n_bytes):
    """InputError if the output's file system has less free space than the file needs (with 5 % margin)."""
    import os
    import shutil

    folder = os.path.dirname(os.path.abspath(output))
    try:
        free = shutil.disk_usage(folder).free
    except OSError:  # a missing folder is reported by the writer, with its name
        return
    if n_bytes * 1.05 > free:
        raise InputError(f"the export needs about {_human(n_bytes)} and {folder!r} has {_human(free)} free: give a "
                         "larger --dt or a --duration")
