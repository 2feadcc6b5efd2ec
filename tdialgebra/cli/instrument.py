"""``tqtdi simulate --model instrument``: the full instrument simulation (six lasers, clocks, sidebands, ranging)
into a LISA Instrument 2.3-layout file (:mod:`tdialgebra.workflows.instrument`).

``tqtdi simulate --model instrument --orbit tianqin_lisaorbits.h5 --duration 1d [--fs 4] [--seed 1]
[--preset tianqin|lisa] [--locking N1-12] [--noises laser,clock,...|none] [--orbit-dataset tcb/ltt|tps/ppr]
[--gw SOURCES] [--schedule tianqin] [--chunk N] [--scheduler ... --workers N] -o sim.h5``

Prints the size of the file and a time estimate before it starts, a progress bar while it runs, and a
summary at the end; the file is written atomically.
"""

from orbits.base import validate as v
from tdialgebra.cli import scheduler

#: output samples per chunk (the instrument's halo is short; 2^14 keeps ~250 MB of working arrays)
CHUNK = 1 << 14


def add_arguments(p):
    p.add_argument("--preset", choices=("tianqin", "lisa"), default="tianqin",
                   help="--model instrument: the defaults, TianQin's noise budget or LISA Instrument 2.3's (tianqin)")
    p.add_argument("--locking", default="N1-12", metavar="N1-12|...|six|three",
                   help="--model instrument: the laser locking configuration (N1-12)")
    p.add_argument("--noises", default=None, metavar="LIST",
                   help="--model instrument: the noises on, comma-separated, of laser, modulation, clock, test-mass, "
                        "backlink, reciprocal_backlink, oms, ranging; 'none' for the deterministic run (all)")
    p.add_argument("--orbit-dataset", choices=("tcb/ltt", "tps/ppr"), default="tcb/ltt",
                   help="--model instrument: the orbit file's delays, light times in TCB or pseudo-ranges in TPS")


def run(args, duration, progress_factory):
    """The ``--model instrument`` branch of ``tqtdi simulate``."""
    from tdialgebra.io.gwsources import strain_files
    from tdialgebra.workflows.instrument import estimate_instrument, instrument_config, simulate_instrument

    noises = None if args.noises is None else ("none" if args.noises.strip() == "none" else args.noises)
    gw_file = [args.gw] if args.gw and not str(args.gw).lower().startswith("vb:") else []
    v.check_output(args.output, (".h5", ".hdf5"), "--output", inputs=[args.orbit] + gw_file)
    chunk = CHUNK if args.chunk == 1 << 17 else args.chunk  # the simulate default means: ours
    config = instrument_config(args.orbit, duration, args.fs, seed=args.seed, start=args.start,
                               preset=args.preset, lock=args.locking, noises=noises,
                               orbit_dataset=args.orbit_dataset, gw=args.gw)
    if config.gws is not None:
        gw_file += strain_files(config.gws.signal.sources)
    est = estimate_instrument(config)
    print(f"tqtdi simulate --model instrument: {config.size} samples at {args.fs:g} Hz, {len(config.noises)} "
          f"noise(s) on ({', '.join(config.noises) or 'none'}), locking {args.locking}, preset {args.preset}; "
          f"file ~{est['bytes'] / 1e9:.2f} GB, estimated {est['seconds']:.0f} s in one process", flush=True)
    from tdialgebra.cli.estimates import check_output_size

    # as every simulate: the size bounded (--allow-large past 2 GB) and checked against the free disk first
    check_output_size(est["bytes"], args.output, f"126 datasets x {config.size:.3g} samples x 8 bytes",
                      "tqtdi simulate --model instrument", allow=args.allow_large)
    executor = scheduler.open_executor(args.scheduler, args.workers)
    with executor, progress_factory(args, config.size, "tqtdi simulate --model instrument") as bar:
        simulate_instrument(config, args.output, progress=bar, chunk=chunk, inputs=[args.orbit] + gw_file,
                            schedule=getattr(args, "schedule", None),
                            executor=None if isinstance(executor, scheduler.InProcess) else executor)
    print(f"wrote {args.output}: LISA Instrument 2.3 layout, {config.size} samples at {args.fs:g} Hz from t0 = "
          f"{config.t0:.1f} s (seed {args.seed}, locking {args.locking}, preset {args.preset}, noises "
          f"{', '.join(config.noises) or 'none'}" + (f", gw {args.gw})" if args.gw else ")"))
    return 0
