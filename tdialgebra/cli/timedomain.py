"""``tqtdi simulate`` and ``tqtdi tdi``: one-way measurements on an orbit, and any combination applied to them.

``tqtdi simulate --orbit orbit_cheb.npz --duration 1d --fs 4 --seed 1 [--no-laser/--no-tm/--no-oms]
[--model paper|physical] [--tm-model paper|per-arm] [--chunk N]
-o sim.h5`` writes the six y series (HDF5, :mod:`tdialgebra.io.hdf5`)
chunk by chunk (bounded memory, any duration; the bytes do not depend on ``--chunk``).
``--model instrument`` simulates the full measurement chain instead (six lasers, locking, clocks, sidebands,
ranging; LISA Instrument 2.3's file layout; ``--preset``, ``--locking``, ``--noises``, ``--orbit-dataset``):
:mod:`tdialgebra.cli.instrument`.

``tqtdi tdi NAME|LOOP --data sim.h5 [--orbit orbit_cheb.npz] [--order 31] -o out.h5 [--plot asd.png]``
applies a catalog entry or an arrow-notation loop, with delays from the orbit (or the light times stored
in the data file), the Doppler-aware delay operator when the data follow the physical model, and writes
the output, its valid span and optionally an ASD figure with the prediction 2 pi f rms(Delta t) C(f)
(laser noise on) and the secondary-noise PSD (tm/oms on). A LISA Instrument file is processed on the time
axis its samples represent (stamps minus the anti-aliasing group delay) with the delays it was simulated
with (its measured pseudo-ranges; the orbit with ``--orbit``), and the output's attributes say so
(:mod:`tdialgebra.io.lisainstrument`).

Gaps and windows (issue 26; docs/howto/gaps.md): ``simulate --schedule tianqin`` writes TianQin's off months as a
gap; ``tdi`` loses exactly the output samples whose stencils touch a gap (0 in the file, ``mask`` 0), reports the
combination's span, how far a gap reaches, the fraction of time lost and the valid windows, draws the spectrum of
the longest valid run and, when there are gaps, ``PNG_gaps`` (the output beside its lost spans and the schedule).
"""

import json
import math

import numpy as np

from orbits.base import validate as v
from orbits.base.errors import InputError, check_positive
from orbits.base.progress import Progress
from tdialgebra.cli import scheduler
from tdialgebra.cli.durations import parse_duration  # noqa: F401 - also the name other commands imported from here
from tdialgebra.cli.figures import check_figure_path, pyplot, write_figure
from tdialgebra.cli.losses import add_loss_options
from tdialgebra.evaluation import noise
from tdialgebra.evaluation.compile import compile_loop
from tdialgebra.evaluation.timedomain import process, simulate
from tdialgebra.evaluation.timedomain.lagrange import check_order

PLOT_MAX_SAMPLES = 1 << 23  # the ASD figure uses at most this many samples of the output
#: Input ranges (issue 10): sampling frequency [Hz], samples per file (six float64 links: 1e9 samples = 48 GB),
#: chunk length [samples] (at least 256: shorter chunks cost more in per-chunk work than in memory saved; at
#: most 2**26: a chunk holds several six-link float64 arrays), output extensions.
FS_HZ = (1e-3, 1e3, "Hz")
MAX_FILE_SAMPLES = 1_000_000_000
CHUNK = (256, 1 << 26)
HDF5_EXTENSIONS = (".h5", ".hdf5")


def _progress(args, total, label):
    if getattr(args, "no_progress", False):
        return Progress(total, label, enabled=False)
    return Progress(total, label, enabled=True if getattr(args, "progress", False) else None)


def _cmd_simulate(args):
    from tdialgebra.io.gwsources import strain_files
    from tdialgebra.workflows.timedomain import simulate_to_file, simulation_config

    duration = parse_duration(args.duration)
    if args.model == "instrument":  # the full measurement chain, LISA Instrument's layout (cli/instrument.py)
        from tdialgebra.cli import instrument

        return instrument.run(args, duration, _progress)
    fs = check_positive(args.fs, "--fs")
    v.check_number(fs, "--fs", *FS_HZ)
    if args.chunk < 1:
        raise InputError(f"--chunk must be a positive number of samples, got {args.chunk}")
    v.check_integer(args.chunk, "--chunk", *CHUNK)
    if args.seed < 0:
        raise InputError(f"--seed must be a non-negative integer, got {args.seed}")
    v.check_integer(args.seed, "--seed", 0, 2**63 - 1)
    if args.start is not None:
        v.check_number(args.start, "--start", unit="s")
    n = int(round(duration * fs))
    if n < 1:
        raise InputError(f"--duration {args.duration} at --fs {fs:g} gives no samples")
    if n > MAX_FILE_SAMPLES:
        raise InputError(f"--duration {args.duration} at --fs {fs:g} gives {n:.3g} samples; allowed: at most "
                         f"{MAX_FILE_SAMPLES:.0e} (48 GB)")
    gw_file = [args.gw] if args.gw and not str(args.gw).lower().startswith("vb:") else []
    v.check_output(args.output, HDF5_EXTENSIONS, "--output", inputs=[args.orbit] + gw_file)
    config = simulation_config(args.orbit, duration, fs, seed=args.seed, start=args.start, gw=args.gw,
                               laser=not args.no_laser, tm=not args.no_tm, oms=not args.no_oms, model=args.model,
                               tm_model=args.tm_model)
    gw = config.gw
    if gw is not None:  # the work bound, and the strain tables the JSON names are inputs too
        from tdialgebra.cli.gw import check_work

        check_work(len(gw.sources), n)
        gw_file += strain_files(gw.sources)
        v.check_output(args.output, HDF5_EXTENSIONS, "--output", inputs=[args.orbit] + gw_file)
    executor = scheduler.open_executor(args.scheduler, args.workers)
    with executor, _progress(args, n, "tqtdi simulate") as bar:
        simulate_to_file(config, args.output, chunk=args.chunk, progress=bar,
                         executor=None if isinstance(executor, scheduler.InProcess) else executor,
                         inputs=[args.orbit] + gw_file, duration=duration, schedule=args.schedule)
    observed = ""
    if args.schedule != "continuous":
        from tdialgebra.evaluation.schedule import on_time

        seen = float(on_time(config.t0 + n / fs) - on_time(config.t0)) / (n / fs)
        observed = f"; schedule {args.schedule}: {100 * seen:.4g}% observed, the off windows written as a gap (mask)"
    print(f"wrote {args.output}: 6 links x {n} samples at {fs:g} Hz from t0 = {config.t0:.1f} s "
          f"(model {args.model}, seed {args.seed}, laser {'on' if config.laser else 'off'}, "
          f"tm {'on (' + config.tm_model + ')' if config.tm else 'off'}, oms {'on' if config.oms else 'off'}"
          + (f", gw {len(gw.sources)} source(s))" if gw is not None else ")") + observed)
    return 0


def _cmd_tdi(args):
    from tdialgebra.algebra.orthogonal import is_linear
    from tdialgebra.cli.losses import available_from
    from tdialgebra.workflows.deltat import combination_entry
    from tdialgebra.workflows.linear import linear_entry_named
    from tdialgebra.workflows.timedomain import open_measurements, tdi_job

    order = check_order(args.order)
    if args.chunk < 1:
        raise InputError(f"--chunk must be a positive number of samples, got {args.chunk}")
    v.check_integer(args.chunk, "--chunk", *CHUNK)
    v.check_output(args.output, HDF5_EXTENSIONS, "--output", inputs=[args.data, args.orbit])
    check_figure_path(args.plot, inputs=[args.data, args.orbit, args.output])
    available = available_from(args)
    # names and loops fail before the data file is opened
    entry = linear_entry_named(args.name) if is_linear(args.name) else combination_entry(args.name)
    with open_measurements(args.data) as data:
        distributed = args.workers is not None or args.scheduler not in (None, "threads")
        job = tdi_job(entry, data, orbit=args.orbit, order=order, clock=False if args.no_clock_correction else None,
                      distributed=distributed, available=available)
        keep = data.n <= PLOT_MAX_SAMPLES
        kept = []

        def keep_for_plot(i0, values):
            if args.plot and (keep or i0 < PLOT_MAX_SAMPLES):
                kept.append(values)

        opened = scheduler.open_executor(args.scheduler, args.workers)
        with opened, _progress(args, data.n, "tqtdi tdi") as bar:
            summary = job.write(args.output, chunk=args.chunk, progress=bar, on_chunk=keep_for_plot,
                                executor=None if isinstance(opened, scheduler.InProcess) else opened)
        summary["output"] = args.output
        lo, hi = job.valid
        if args.plot:
            from tdialgebra.cli.gapsplot import gaps_path, plot_gaps
            from tdialgebra.evaluation.schedule import observed_runs

            out = np.concatenate(kept)[:min(data.n, PLOT_MAX_SAMPLES)]
            span = out[lo:min(hi, out.size)]
            runs = observed_runs(np.isfinite(span))  # with gaps: the spectrum of the longest valid run
            a, b = max(runs, key=lambda r: r[1] - r[0]) if runs else (0, 0)
            _plot_asd(args.plot, job.entry, job.compiled, span[a:b], data, job.provider)
            summary["plot"] = args.plot
            if summary.get("gap_lost_samples") or "schedule" in summary:
                summary["plot_gaps"] = plot_gaps(gaps_path(args.plot), out, data.t0, data.fs, job.entry["name"],
                                                 summary, summary.get("schedule"))
    print(json.dumps(summary) if args.json else
          f"wrote {args.output}: {job.entry['name']} on {data.n} samples, valid [{lo}, {hi}) "
          f"= {(hi - lo) / data.fs / 3600:.2f} h; span {summary['span_light_times']:.2f} light times "
          f"({summary['span_s']:.3g} s): a gap loses itself + {summary['gap_widening_s']:.3g} s; lost "
          f"{100 * summary['lost_fraction']:.4g}% of the time ({summary['gap_lost_samples']} samples to gaps; "
          f"{summary['valid_windows']} valid window(s))"
          + (f"; figure {args.plot}" if args.plot else "")
          + (f" and {summary['plot_gaps']}" if summary.get("plot_gaps") else ""))
    return 0


def _plot_asd(path, entry, compiled, values, data, provider):
    from tdialgebra.evaluation.timedomain.spectra import asd

    if values.size < 64:
        raise InputError("the valid span is too short for a spectrum")
    plt = pyplot()
    fs = data.fs
    fig, ax = plt.subplots(figsize=(7, 4.5))
    f, a = asd(values, fs, nperseg=min(values.size, 1 << 14))
    ax.loglog(f, a, lw=0.6, color="0.6", label="measured (full band)")
    f_lp = min(0.1, 0.2 * fs)
    if values.size > 4 * fs / f_lp * 64:
        f2, a2 = asd(values, fs, f_max=f_lp, nperseg=1 << 10)
        ax.loglog(f2, a2, lw=1.0, color="C0", label=f"measured (low-passed below {f_lp:g} Hz)")
    attrs = data.attrs
    ff = np.logspace(math.log10(max(f[0], 1e-5)), math.log10(f[-1]), 300)
    from tdialgebra.io.lisainstrument import InstrumentMeasurements, laser_noise_psd

    # a LISA Instrument file: the laser level it was simulated with, not the paper's
    metadata = data.metadata if isinstance(data, InstrumentMeasurements) else None
    c2 = laser_noise_psd(metadata, ff) if metadata is not None else None
    if bool(attrs.get("laser", True)):
        t = getattr(data, "axis_t0", data.t0) + np.linspace(0, data.n - 1, 400) / fs
        dt = compiled(provider, t)
        rms = float(np.sqrt(np.mean(dt ** 2)))
        source = "the paper's C" if c2 is None else "C of the file's laser_asds"
        c = math.sqrt(noise.PAPER_MODEL.laser_c2) if c2 is None else np.sqrt(c2)
        ax.loglog(ff, 2 * np.pi * ff * rms * c, "r--", lw=1,
                  label=f"2 pi f rms(Delta t) C, {source}, rms(Delta t) = {rms:.2e} s")
    if bool(attrs.get("tm", True)) or bool(attrs.get("oms", True)):
        try:
            ax.loglog(ff, np.sqrt(noise.secondary_psd(entry["name"], ff)), "k:", lw=1,
                      label="secondary noise, TianQin paper model (noise.py)" + (", not the file's" if metadata else ""))
        except InputError:
            pass
    ax.set_xlabel("f [Hz]")
    ax.set_ylabel("ASD [1/sqrt(Hz)]")
    ax.set_title(f"{entry['name']} on {data.path}")
    ax.legend(fontsize=7)
    fig.tight_layout()
    write_figure(fig, path)


def register(subparsers):
    p = subparsers.add_parser("simulate", help="simulate the six one-way measurements y_ij on an orbit (HDF5)")
    p.add_argument("--orbit", required=True, help="Chebyshev orbit file from 'tqtdi orbit fit' (or a trajectory .npz)")
    p.add_argument("--duration", default="1d", help="length: 1d, 6h, 30m, 3600s (1d)")
    p.add_argument("--fs", type=float, default=4.0,
                   help=f"sampling frequency [Hz], {FS_HZ[0]:g}..{FS_HZ[1]:g}, at most {MAX_FILE_SAMPLES:.0e} samples (4)")
    p.add_argument("--seed", type=int, default=1, help="noise seed (non-negative integer; 1)")
    p.add_argument("--start", type=float, default=None, help="t0 [s from the orbit's epoch] (span start + 60 s)")
    p.add_argument("--no-laser", action="store_true", help="switch off laser noise")
    p.add_argument("--no-tm", action="store_true", help="switch off test-mass acceleration noise")
    p.add_argument("--no-oms", action="store_true", help="switch off optical-path noise")
    p.add_argument("--model", choices=simulate.MODELS + ("instrument",), default="paper",
                   help="paper: y = C(t - L) - C(t); physical: the delayed term times 1 - Ldot; instrument: six lasers, "
                        "clocks, sidebands and ranging, written in LISA Instrument 2.3's layout (needs a lisaorbits file)")
    p.add_argument("--tm-model", choices=simulate.TM_MODELS, default="paper",
                   help="test masses: paper = one per satellite (AET 1999, noise.py's PSDs); per-arm = one per arm "
                        "(ETA 2000; 4/3 of noise.py's low-frequency test-mass PSD in X, U, P, E)")
    p.add_argument("--chunk", type=int, default=1 << 17, help="samples per chunk, 256..2**26 (memory; not the result)")
    p.add_argument("--schedule", choices=("continuous", "tianqin"), default="continuous",
                   help="tianqin: three months on, three off from the orbit's epoch; the off months written as a gap "
                        "(NaN and the file's mask; docs/howto/gaps.md)")
    p.add_argument("--gw", metavar="SOURCES", help="add GW signals: a JSON file of sources, vb:NAME (e.g. vb:J0806) or vb:all")
    p.add_argument("-o", "--output", required=True, help="output HDF5 file (.h5 or .hdf5)")
    p.add_argument("--progress", action="store_true", help="force the progress bar")
    p.add_argument("--no-progress", action="store_true", help="never show the progress bar")
    from tdialgebra.cli.instrument import add_arguments as add_instrument_arguments

    add_instrument_arguments(p)
    scheduler.add_arguments(p)
    p.set_defaults(func=_cmd_simulate)

    q = subparsers.add_parser("tdi", help="apply a TDI combination (catalog name or loop) to a measurement file")
    q.add_argument("name", help="combination name (e.g. X16-1) or a loop in arrow notation")
    q.add_argument("--data", required=True,
                   help="measurement file from 'tqtdi simulate', or a LISA Instrument measurement file")
    q.add_argument("--orbit", help="orbit file for the delays (default: the light times stored in the data file; for a "
                                   "LISA Instrument file its measured pseudo-ranges, on the file's time axis)")
    q.add_argument("--order", type=int, default=31, help="Lagrange interpolation order (odd, 1..101; 31)")
    q.add_argument("--chunk", type=int, default=1 << 18, help="samples per chunk, 256..2**26 (memory; not the result)")
    q.add_argument("-o", "--output", required=True, help="output HDF5 file (.h5 or .hdf5)")
    q.add_argument("--plot", metavar="PNG", help="write the ASD figure")
    q.add_argument("--no-clock-correction", action="store_true",
                   help="LISA Instrument files with clock noise: leave it (default: removed with the sidebands)")
    q.add_argument("--json", action="store_true", help="print a JSON summary")
    add_loss_options(q, "a combination that needs one is refused, naming the best surviving one")
    q.add_argument("--progress", action="store_true", help="force the progress bar")
    q.add_argument("--no-progress", action="store_true", help="never show the progress bar")
    scheduler.add_arguments(q)
    q.set_defaults(func=_cmd_tdi)


# --- the time-domain section of ``tqtdi reproduce`` -------------------------------------------------------

REPRODUCE_NAMES = ("X", "X16-1", "P16-1")
NUMERICAL_FLOOR = 2e-28  # [1/sqrt(Hz)] rounding floor of a combination's laser residual (tests/test_timedomain_process.py)


def reproduce_section(out, provider, days=1.0, fs=4.0, seed=1, plots=True):
    """Simulate up to ``days`` of laser and secondary noise on the orbit and measure X, X16-1, P16-1.

    Laser and secondary noise are simulated as separate realisations of the same seed (the data are their
    sum: the simulator is linear and its streams independent), so the residual laser noise is measured
    apart from the secondary noise it hides under. Returns the numbers; writes ``fig14_time_domain.png``.
    """
    import os

    from tdialgebra.evaluation.compile import PAPER_LOOPS
    from tdialgebra.evaluation.timedomain.spectra import asd

    lo, hi = provider.span
    duration = min(float(days) * 86400.0, hi - lo - 600.0)
    if duration < 3600.0:
        return {"skipped": f"the orbit spans only {hi - lo:.0f} s"}
    n = int(duration * fs)
    t0 = lo + 60.0
    laser_cfg = simulate.SimulationConfig(provider, t0, fs, n, seed=seed, tm=False, oms=False)
    sec_cfg = simulate.SimulationConfig(provider, t0, fs, n, seed=seed, laser=False)
    y_laser, y_sec = simulate.simulate(laser_cfg), simulate.simulate(sec_cfg)
    c = math.sqrt(noise.PAPER_MODEL.laser_c2)
    result = {"days": duration / 86400.0, "fs_hz": fs, "seed": seed, "combinations": {}}
    curves = {}
    for name in REPRODUCE_NAMES:
        compiled = compile_loop(PAPER_LOOPS[name], name=name)
        res, (a, b) = process.apply_combination(compiled, y_laser, t0, fs, provider)
        sec, _ = process.apply_combination(compiled, y_sec, t0, fs, provider)
        f, a_laser = asd(res[a:b], fs, f_max=0.1, nperseg=1 << 10)
        # the total: low-passed below 0.1 Hz (else the interpolation floor near Nyquist leaks in), full band above
        f_lo, a_lo = asd((res + sec)[a:b], fs, f_max=0.1, nperseg=1 << 10)
        f_hi, a_hi = asd((res + sec)[a:b], fs, nperseg=1 << 12)
        fs_full = np.concatenate((f_lo, f_hi[f_hi > f_lo[-1]]))
        a_total = np.concatenate((a_lo, a_hi[f_hi > f_lo[-1]]))
        dt = compiled(provider, laser_cfg.times(a, b)[::2400])
        rms = float(np.sqrt(np.mean(dt ** 2)))
        pred = 2 * np.pi * f * rms * c
        band = (f >= 1e-3) & (f <= 1e-1) & (pred > 3 * NUMERICAL_FLOOR)
        ratio = float(np.sqrt(np.mean(a_laser[band] ** 2) / np.mean(pred[band] ** 2))) if band.any() else None
        result["combinations"][name] = {"rms_dt_s": rms, "measured_over_predicted_asd": ratio,
                                        "band_hz": [float(f[band][0]), float(f[band][-1])] if band.any() else None,
                                        "valid_samples": [int(a), int(b)]}
        curves[name] = (f, a_laser, pred, fs_full, a_total)
    if plots:
        plt = pyplot()
        fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), sharey=True)
        for ax, name in zip(axes, REPRODUCE_NAMES):
            f, a_laser, pred, f_full, a_total = curves[name]
            ax.loglog(f_full, a_total, color="0.7", lw=0.6, label="measured, laser + secondary")
            ax.loglog(f, a_laser, color="C0", lw=1, label="measured laser residual")
            ax.loglog(f, pred, "r--", lw=1, label="2 pi f rms(Delta t) C")
            ff = f_full[f_full > 0]
            ax.loglog(ff, np.sqrt(noise.secondary_psd(name, ff)), "k:", lw=1, label="secondary noise (noise.py)")
            ax.axhline(NUMERICAL_FLOOR, color="0.5", ls="-.", lw=0.6, label="numerical floor")
            ax.set_title(name)
            ax.set_xlabel("f [Hz]")
        axes[0].set_ylabel("ASD [1/sqrt(Hz)]")
        axes[0].legend(fontsize=7)
        fig.suptitle(f"Time domain: {duration / 86400:.2f} d simulated at {fs:g} Hz on the orbit (seed {seed})")
        fig.tight_layout()
        path = os.path.join(out, "fig14_time_domain.png")
        write_figure(fig, path)
        result["figure"] = "fig14_time_domain.png"
    return result
