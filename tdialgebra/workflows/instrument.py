"""The instrument simulation (``tqtdi simulate --model instrument``): TianQin's full measurement chain in LISA
Instrument 2.3's file layout.

Public entry points (also in :mod:`tdialgebra.api`):

- :func:`instrument_config(orbit, duration, fs=4.0, seed=1, start=None, preset="tianqin", lock=None,
  noises=None, orbit_dataset="tcb/ltt", gw=None, **parameters) <instrument_config>` -> an
  :class:`~tdialgebra.evaluation.instrument.config.InstrumentConfig`;
- :func:`simulate_instrument(config, output, progress=None, executor=None, chunk=CHUNK) <simulate_instrument>`
  -> the output path: the HDF5 file, streamed chunk by chunk (memory independent of the duration),
  byte-identical for any chunking and with or without an executor (``map`` and ``share``, e.g. ``tqtdi``'s
  Dask executors);
- :func:`estimate_instrument(config)` -> {``samples``, ``bytes``, ``seconds``}: the size of the file and a time
  estimate, printed by the command line before it runs.

The model (:mod:`tdialgebra.evaluation.instrument`): six lasers with LISA Instrument's locking configurations
and frequency plan; on each bench the inter-spacecraft, reference and test-mass interferometers, carrier and
upper sideband, as beatnote offsets plus fluctuations [Hz]; pseudo-ranging against the satellites' clocks
(offsets, frequency offsets, drifts, clock noise) with ranging noise and biases; test-mass, readout (OMS),
backlink, modulation, laser and clock noises; the physics at 4x the output rate, LISA Instrument's Kaiser
anti-aliasing filter and the decimation (its group delay in the file); light times from a lisaorbits-format
orbit file (``tcb/ltt`` or ``tps/ppr``); GW link responses (``gw``: the toolkit's response,
:mod:`tdialgebra.evaluation.gw.response`) on the received beams, where LISA Instrument adds its ``gws``. Left
out: angular jitters, tilt-to-length, DWS, longitudinal jitters, glitches, MOC time-correlation noise.
"""

import copy
import threading

from orbits.base import validate as v
from orbits.base.errors import InputError

__all__ = ["instrument_config", "simulate_instrument", "estimate_instrument", "CHUNK", "PRESETS"]

PRESETS = ("tianqin", "lisa")
#: output samples per chunk (2^14: 68 min at 4 Hz; ~250 MB of working arrays with every noise on)
CHUNK = 1 << 14
#: chunks per executor task: a task's window reaches into the noise blocks before and after its chunks (the
#: halo), which it must generate whole; four chunks (8 blocks) a task make that 25 % more noise, not 100 %
TASK_CHUNKS = 4
#: LISA Instrument's first sample after the orbit file's start [s] (``orbit_t0_margin``)
START_MARGIN = 75.0
#: measured wall time [s per output sample] of the default noise set in one process on 2 cores, beyond the ~4 s
#: of start-up (benchmarks/instrument_dask_year.py and bench_instrument_sim.py, 2026-12-23: one day in 8-11 s;
#: a LocalCluster of 2 workers on the same 2 cores: 7.4 s per day)
SECONDS_PER_SAMPLE = 1.9e-5
HDF5_EXTENSIONS = (".h5", ".hdf5")


def _gw_callable(spec, orbit_path, dataset):
    if not spec:
        return None
    from orbits.links import LISA_INDEX
    from tdialgebra.evaluation.gw.response import LinkSignal
    from tdialgebra.io.gwsources import load_sources
    from tdialgebra.io.orbitfile import load_provider
    from tdialgebra.io.positions import load_positions

    sources = load_sources(spec)
    return GWLinks(LinkSignal(sources, load_provider(orbit_path), load_positions(orbit_path)), LISA_INDEX)


class GWLinks:
    """The GW link responses {mosa: y(t)} of a :class:`tdialgebra.evaluation.gw.response.LinkSignal` (picklable,
    for an executor's workers)."""

    def __init__(self, signal, index):
        self.signal = signal
        self.index = dict(index)

    def __call__(self, t):
        return {self.index[link]: y for link, y in self.signal.chunk(t).items()}


def instrument_config(orbit, duration, fs=4.0, seed=1, start=None, preset="tianqin", lock=None, noises=None,
                      orbit_dataset="tcb/ltt", gw=None, **parameters):
    """An instrument simulation of ``duration`` [s] at ``fs`` [Hz] on a lisaorbits-format ``orbit`` file.

    Parameters
    ----------
    orbit : path
        A lisaorbits 2.x/3.x file (``tqtdi orbit export``; lisaorbits' own files).
    duration : float
        [s]; ``round(duration * fs)`` samples.
    fs : float
        Output rate [Hz]; the physics runs at ``physics_upsampling`` (4) times it.
    seed : int
        Noise seed (non-negative); with the configuration it fixes every sample.
    start : float, optional
        t0 [s, the orbit file's time scale] (default: the file's start + 75 s, as LISA Instrument).
    preset : ``"tianqin"`` or ``"lisa"``
        The defaults (:func:`tdialgebra.evaluation.instrument.config.preset_parameters`): TianQin's noise
        budget, or LISA Instrument 2.3's own defaults.
    lock : str or dict, optional
        Locking configuration (``N1-12`` .. ``N6-21``, ``six``, ``three``, or {mosa: kind}); default N1-12.
    noises : iterable of str, optional
        The noises on (default: all): any of
        :data:`tdialgebra.evaluation.instrument.config.NOISES`; ``[]`` gives the noise-free (deterministic) run.
    orbit_dataset : ``"tcb/ltt"`` or ``"tps/ppr"``
    gw : str, optional
        GW sources (``vb:NAME``, ``vb:all``, a JSON file; :func:`tdialgebra.io.gwsources.load_sources`).
    **parameters
        Any parameter of the preset (e.g. ``laser_asds={...}``, ``clock_offsets={...}``, ``fplan={...}``,
        ``delay_isc_min``, ``delay_isc_max``), replacing its value; dicts are merged key by key.
    """
    from tdialgebra.evaluation.instrument.config import ABSENT_NOISES, NOISES, InstrumentConfig, preset_parameters
    from tdialgebra.io.instrumentfile import read_orbit

    path = v.input_path(orbit, "orbit file")
    duration = v.check_number(duration, "duration", 0.0, None, "s", lo_open=True)
    fs = v.check_number(fs, "fs", 1e-3, 1e3, "Hz")
    seed = v.check_integer(seed, "seed", 0, 2**63 - 1)
    if preset not in PRESETS:
        raise InputError(f"preset = {preset!r}; allowed: {', '.join(PRESETS)}")
    params = preset_parameters(preset)
    isc = {k: parameters.pop(k) for k in ("delay_isc_min", "delay_isc_max") if k in parameters}
    for key, value in parameters.items():
        if key not in params:
            raise InputError(f"parameter {key!r} is unknown; allowed: {', '.join(sorted(params))}, delay_isc_min, "
                             "delay_isc_max")
        if isinstance(params[key], dict) and isinstance(value, dict):
            merged = copy.deepcopy(params[key])
            merged.update(value)
            params[key] = merged
        elif isinstance(params[key], dict) and isinstance(value, (int, float)) and key != "oms_asds":
            params[key] = {k: float(value) for k in params[key]}
        else:
            params[key] = value
    if lock is not None:
        params["lock"] = lock
    if noises is None:
        noises = NOISES
    elif isinstance(noises, str):
        noises = tuple(x for x in noises.split(",") if x) if noises not in ("none", "") else ()
    noises = tuple(noises)
    bad = [x for x in noises if x not in NOISES + ABSENT_NOISES]
    if bad:
        raise InputError(f"noises {bad}; allowed: {', '.join(NOISES)} (and, always off here, "
                         f"{', '.join(ABSENT_NOISES)})")
    noises = tuple(x for x in NOISES if x in noises)
    orb = read_orbit(path, orbit_dataset)
    t0 = orb.t0 + START_MARGIN if start is None else v.check_number(start, "start", unit="s")
    size = int(round(duration * fs))
    if size < 1:
        raise InputError(f"duration x fs = {duration * fs:g} samples; allowed: at least 1")
    cfg = InstrumentConfig(t0=float(t0), size=size, dt=1.0 / fs, seed=seed, orbit=orb, orbit_file=str(orbit),
                           orbit_dataset=orbit_dataset, preset=preset, noises=noises, params=params,
                           gws=_gw_callable(gw, path, orbit_dataset), gw_file=gw, **isc)
    from tdialgebra.evaluation.instrument.model import InstrumentModel

    model = InstrumentModel(cfg)  # its halo: the span the physics needs
    lo, hi = orb.span
    need_lo = t0 - model.margin_back * cfg.physics_dt
    need_hi = t0 + (cfg.physics_size + model.margin_fwd) * cfg.physics_dt
    if need_lo < lo or need_hi > hi:
        raise InputError(f"the orbit file spans {lo:.0f} .. {hi:.0f} s; the run needs {need_lo:.1f} .. {need_hi:.1f} s "
                         f"(t0 = {t0:.0f} s, {duration:g} s, and the filter, delay and clock halo): use a longer "
                         "orbit file, a later start or a shorter duration")
    return cfg


def estimate_instrument(config):
    """{``samples``: per dataset, ``bytes``: of the file, ``seconds``: the expected wall time (one process)}."""
    n = config.size
    datasets = 6 * (12 + 6 + 1 + 2)  # debug offsets/fluctuations, totals, mprs, dws
    scale = max(len(config.noises), 1) / 8.0
    return {"samples": n, "bytes": int(n * 8 * datasets + 200_000),
            "seconds": float(n * SECONDS_PER_SAMPLE * (0.5 + 0.5 * scale) + 4.0)}


class _SteadyHeap:
    """Keep freed chunk buffers in the heap for the run, and give them back at its end (glibc only).

    A chunk allocates and frees a few hundred arrays of ~0.5 MB. By default glibc serves them with ``mmap`` and
    returns freed memory at once, so every chunk pays fresh page faults (measured: 5 s of system time in a
    one-day run, a quarter of its CPU); returning it after each chunk with ``malloc_trim`` was needed only because
    the heap otherwise crept with the duration. Here ``mallopt`` raises the mmap and trim thresholds while the run
    lasts (the same buffers are reused: 1.2 s of system time), :meth:`check` trims when the resident size passes
    1.25 x its level after the first chunks (bounding the creep), and the exit restores glibc's default
    thresholds (128 kB; their dynamic adjustment stays off for the process) and trims. Nested and concurrent uses
    (a run whose tasks run on threads of the same process, ``--scheduler threads``) share one setting: only the
    outermost enter sets it and only the last exit restores it.

    The parameter numbers are glibc's (``malloc.h``: M_TRIM_THRESHOLD -1, M_MMAP_THRESHOLD -3; default 128 kB
    each); the raised thresholds (256 MB, 1 GB) only need to exceed any one buffer of a chunk (~0.5 MB)."""

    M_TRIM_THRESHOLD, M_MMAP_THRESHOLD, DEFAULT = -1, -3, 128 * 1024
    _depth = 0  # runs inside the process holding the setting
    _depth_lock = threading.Lock()

    def __init__(self):
        try:
            import ctypes

            self.libc = ctypes.CDLL("libc.so.6")
            self.libc.mallopt  # noqa: B018 (glibc's)
            self.libc.malloc_trim  # noqa: B018
        except (OSError, AttributeError):  # not glibc: nothing to do
            self.libc = None
        self.bound = None
        self.seen = 0

    def __enter__(self):
        if self.libc is not None:
            with _SteadyHeap._depth_lock:
                _SteadyHeap._depth += 1
                if _SteadyHeap._depth == 1:
                    self.libc.mallopt(self.M_MMAP_THRESHOLD, 1 << 28)
                    self.libc.mallopt(self.M_TRIM_THRESHOLD, 1 << 30)
        return self

    @staticmethod
    def _rss():
        import os

        try:
            with open("/proc/self/statm") as f:
                return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
        except (OSError, ValueError, IndexError):
            return None

    def check(self):
        """After a chunk: trim if the resident size passed its bound (set after the third chunk)."""
        if self.libc is None:
            return
        self.seen += 1
        rss = self._rss()
        if rss is None:
            return
        if self.seen == 3:
            self.bound = 1.25 * rss
        elif self.bound is not None and rss > self.bound:
            self.libc.malloc_trim(0)

    def __exit__(self, *exc):
        if self.libc is not None:
            with _SteadyHeap._depth_lock:
                _SteadyHeap._depth -= 1
                if _SteadyHeap._depth == 0:
                    self.libc.mallopt(self.M_MMAP_THRESHOLD, self.DEFAULT)
                    self.libc.mallopt(self.M_TRIM_THRESHOLD, self.DEFAULT)
                    self.libc.malloc_trim(0)
        return False


def _task(args):
    """An executor's task: the chunks ``parts`` [(k0, k1), ...] (consecutive) from the generator's state at the
    first one's window, one bank for all (each noise block generated once; the halo's neighbours once per task)."""
    model, parts, snapshot = args
    bank = model.new_bank(max(k1 - k0 for k0, k1 in parts), threads=1)  # one thread: tasks run side by side
    bank.restore(snapshot)
    with _SteadyHeap():  # in the worker too: without it each chunk's buffers fault in afresh (2x the CPU)
        return [(k0, model.chunk(k0, k1, bank)) for k0, k1 in parts]


def _pipeline(model, bounds, chunk, threads=None):
    """(k0, values) of every chunk in order, computed in this process on threads: one generates the noise windows
    in order (the generator is sequential), ``threads`` (default: the cores, at most 4) compute chunks from them
    side by side (the compiled kernels and numpy's large-array operations release the GIL). At most
    ``threads`` + 1 chunks are in flight, so the memory is a few chunks' whatever the duration; each chunk's
    arithmetic is its own, so the bytes do not depend on the thread count."""
    import os
    from collections import deque
    from concurrent.futures import ThreadPoolExecutor

    threads = max(1, min(4, os.cpu_count() or 1)) if threads is None else max(1, int(threads))
    bank = model.new_bank(chunk, threads=1)
    with ThreadPoolExecutor(1) as noise_pool, ThreadPoolExecutor(threads) as pool:
        pending = deque()
        todo = iter(bounds)

        def submit():
            k = next(todo, None)
            if k is not None:
                noise = noise_pool.submit(model.noise_window, *k, bank)
                pending.append((k[0], pool.submit(lambda k=k, noise=noise: model.chunk_from(*k, noise.result()))))

        for _ in range(threads + 1):
            submit()
        while pending:
            k0, future = pending.popleft()
            values = future.result()
            submit()
            yield k0, values
            del values


def simulate_instrument(config, output, progress=None, executor=None, chunk=CHUNK, inputs=(), schedule=None):
    """Simulate ``config`` (:func:`instrument_config`) into ``output`` (LISA Instrument 2.3's layout,
    :mod:`tdialgebra.io.instrumentfile`), chunk by chunk; returns ``output``.

    ``progress``: anything with ``update(n)`` (output samples done). ``executor``: None (in-process) or an
    object with ``map(func, items)`` and ``share(obj)`` (``tqtdi``'s Dask executors): the chunks run as tasks,
    each from the noise generator's state at its first block (computed here by a scan), and are written here
    in order; the bytes are the same either way, and for any ``chunk``. ``schedule`` (``--schedule``):
    "tianqin" writes TianQin's off windows as a gap (:class:`tdialgebra.io.hdf5.ScheduleMask`: NaN fluctuations,
    the root ``mask`` 0; :mod:`tdialgebra.evaluation.schedule`), every observed sample unchanged; None or
    "continuous" none.
    """
    from tdialgebra.evaluation.instrument.config import InstrumentConfig
    from tdialgebra.evaluation.instrument.model import InstrumentModel, metadata, telemetry
    from tdialgebra.evaluation.schedule import check_schedule
    from tdialgebra.io.instrumentfile import InstrumentFileWriter

    if not isinstance(config, InstrumentConfig):
        raise InputError(f"config = {config!r:.60}; allowed: an InstrumentConfig (instrument_config)")
    v.check_output(output, HDF5_EXTENSIONS, "output", inputs=inputs)
    chunk = v.check_integer(chunk, "chunk", 64, 1 << 22)
    if executor is not None and not (callable(getattr(executor, "map", None)) and callable(getattr(executor, "share", None))):
        raise InputError(f"executor = {executor!r:.60}; allowed: None or an object with map and share")
    if schedule is not None:
        check_schedule(schedule)
    model = InstrumentModel(config)
    extra = {"simulator": "tianqin-tdi (tdialgebra.evaluation.instrument)",
             "tdialgebra_config": {"preset": config.preset, "noises": list(config.noises),
                                   "lock": config.params["lock"], "seed": int(config.seed), "chunk_independent": True,
                                   "schedule": schedule or "continuous",
                                   "left_out": ["angular-jitters", "ttl", "dws", "longitudinal-jitters", "glitches",
                                                "moc-time-correlation", "electronic-delays", "tdir"]}}
    md = metadata(model, extra)
    bounds = [(k, min(k + chunk, config.size)) for k in range(0, config.size, chunk)]
    with _SteadyHeap() as heap, InstrumentFileWriter(output, md, config.size, telemetry(model), inputs=inputs,
                                                      schedule=schedule) as writer:
        if executor is None:
            for k0, values in _pipeline(model, bounds, chunk):
                writer.write(k0, values)
                heap.check()
                if progress is not None:
                    progress.update(next(iter(values["mprs"].values())).size)
        else:
            scan = model.new_bank(chunk)
            shared = executor.share(model)
            tasks = [bounds[i:i + TASK_CHUNKS] for i in range(0, len(bounds), TASK_CHUNKS)]

            def items():
                for parts in tasks:
                    a, _ = model.window(*parts[0])
                    scan.advance(a // scan.block)
                    yield shared, parts, copy.deepcopy(scan.states())

            for results in executor.map(_task, items()):
                for k0, values in results:
                    writer.write(k0, values)
                    if progress is not None:
                        progress.update(next(iter(values["mprs"].values())).size)
                del results
                heap.check()
    return output
