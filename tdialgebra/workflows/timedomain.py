"""The time domain: ``tqtdi simulate`` (measurement files) and ``tqtdi tdi`` (a combination on data).

Library calls, one per command (the command line, :mod:`tdialgebra.cli`, is a thin layer over them): each
takes Python objects or file names and returns numbers, arrays or JSON-ready dicts; none prints, parses
arguments or writes a figure. Public through :mod:`tdialgebra.api`.
"""




from orbits.base import validate as v
from orbits.base.errors import InputError
from tdialgebra.evaluation.compile import compile_loop
from tdialgebra.io.orbitfile import load_provider
from tdialgebra.workflows.deltat import combination_entry

__all__ = ["open_measurements", "simulation_config", "simulate_to_file", "TdiJob", "tdi_job", "apply_to_file"]


def open_measurements(path):
    """Open a measurement file: this toolkit"s (``tqtdi simulate``) or LISA Instrument"s (its one-way links).

    Returns an object with ``t0`` [s], ``fs`` [Hz], ``n``, ``model``, ``attrs``, ``read(i0, i1, links)`` ->
    ``{link: y}`` (the six links ``"1" .. "3""``) and ``stored_arms()`` (the light times stored with the data,
    or None); use it as a context manager to close the file:
    :class:`tdialgebra.io.hdf5.MeasurementFile` or :class:`tdialgebra.io.lisainstrument.InstrumentMeasurements`.
    """
    from tdialgebra.io.filekind import require_measurements
    from tdialgebra.io.hdf5 import MeasurementFile
    from tdialgebra.io.lisainstrument import is_instrument_file, read_measurements

    path = v.input_path(path, "measurement file")
    require_measurements(path)  # issue 27: an orbit or TDI output named as such, not h5py's "signature not found"
    return read_measurements(path) if is_instrument_file(path) else MeasurementFile(path)



#: Extensions of this toolkit"s HDF5 files (measurements, TDI outputs).
HDF5_EXTENSIONS = (".h5", ".hdf5")
#: ``tqtdi simulate``"s first sample [s] after the orbit"s span start when no start is given.
SIMULATION_START_MARGIN = 60.0


def _gw_signal(spec, orbit, provider):
    """``--gw SOURCES``: the GW term of the links (:class:`tdialgebra.evaluation.gw.response.LinkSignal`) or None."""
    if not spec:
        return None
    from tdialgebra.evaluation.gw.response import LinkSignal
    from tdialgebra.io.gwsources import load_sources, source_record
    from tdialgebra.io.positions import load_positions

    sources = load_sources(spec)
    return LinkSignal(sources, provider, load_positions(orbit), description=[source_record(s) for s in sources])


def simulation_config(orbit, duration, fs=4.0, seed=1, start=None, gw=None, laser=True, tm=True, oms=True,
                      model="paper", tm_model="paper"):
    """What ``tqtdi simulate --orbit FILE`` simulates: a :class:`~tdialgebra.evaluation.timedomain.simulate.SimulationConfig`.

    The six one-way measurements y of the paper"s model (Zhou et al. 2021, Eq. 3: ``y = C_s(t - L) - C_r(t)``
    plus the secondary noises; ``model="physical"`` puts the Doppler factor ``1 - Ldot`` on the delayed laser)
    on the orbit"s light times, ``round(duration * fs)`` samples from ``start``.

    Parameters
    ----------
    orbit : str or path
        An orbit file (:func:`tdialgebra.io.orbitfile.load_provider`: Chebyshev orbit, trajectory, lisaorbits).
    duration : float
        [s].
    fs : float
        Sampling frequency [Hz].
    seed : int
        Noise seed (non-negative).
    start : float, optional
        t0 [s from the orbit"s epoch] (default: the span"s start + 60 s).
    gw : str, optional
        GW sources added to every link (:func:`tdialgebra.io.gwsources.load_sources`: a JSON file, ``vb:NAME``,
        ``vb:all``), their band checked against the sampling (:func:`tdialgebra.io.gwsources.check_band`).
    laser, tm, oms, model, tm_model
        Noise switches and models (:class:`~tdialgebra.evaluation.timedomain.simulate.SimulationConfig`).

    Examples
    --------
    >>> import orbits
    >>> orbit = orbits.ChebyshevOrbit.fit(orbits.integrate_orbit("table1", span=0.2 * orbits.DAY,
    ...                                   force_model=orbits.ForceModel(degree=0)))
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "orbit_cheb.npz"
    >>> orbit.save(path)
    >>> config = simulation_config(path, 600.0, fs=1.0)
    >>> config.n, config.t0 == config.provider.span[0] + 60.0
    (600, True)
    """
    from tdialgebra.evaluation.timedomain.simulate import SimulationConfig

    v.input_path(orbit, "orbit")
    duration = v.check_number(duration, "duration", 0.0, None, "s", lo_open=True)
    fs = v.check_number(fs, "fs", *v.FS_HZ)
    if duration * fs > v.MAX_FILE_SAMPLES:
        raise InputError(f"duration x fs = {duration:g} s x {fs:g} Hz = {duration * fs:.3g} samples; allowed: at most "
                         f"{v.MAX_FILE_SAMPLES:.0e}")
    seed = v.check_integer(seed, "seed", 0, 2**63 - 1)
    start = None if start is None else v.check_number(start, "start", unit="s")
    laser, tm, oms = (v.check_flag(x, name) for x, name in ((laser, "laser"), (tm, "tm"), (oms, "oms")))
    if gw is not None and not isinstance(gw, str):
        raise InputError(f"gw = {gw!r:.60}; allowed: None or a sources spec (a JSON file, vb:NAME, vb:all)")
    provider = load_provider(orbit)
    lo, hi = provider.span
    t0 = lo + SIMULATION_START_MARGIN if start is None else start
    if t0 + duration > hi:
        raise InputError(f"the orbit spans {(hi - lo) / 86400:.3f} d from {lo:.0f} s: too short for "
                         f"--duration {duration:g} s from t0 = {t0:.0f} s")
    n = int(round(duration * fs))
    signal = _gw_signal(gw, orbit, provider)
    if signal is not None:  # the band of the sampled signal
        from tdialgebra.io.gwsources import check_band

        check_band(signal.sources, t0, t0 + (n - 1) / fs, fs)
    return SimulationConfig(provider, t0, fs, n, seed=seed, laser=laser, tm=tm, oms=oms, model=model, tm_model=tm_model,
                            meta={"orbit_file": str(orbit), "orbit_span_s": [lo, hi]}, gw=signal)


def simulate_to_file(config, output, chunk=1 << 17, progress=None, executor=None, inputs=(), duration=None,
                     schedule=None):
    """Simulate ``config`` into a measurement file chunk by chunk (``tqtdi simulate ... -o FILE``).

    The file (:func:`tdialgebra.io.hdf5.write_measurements`) holds the six links and the light times on a grid
    covering the simulation (:func:`~tdialgebra.evaluation.timedomain.simulate.light_time_grid`, over
    ``duration`` [s], default ``config.duration``), so ``tqtdi tdi`` needs no orbit. Its bytes do not depend on
    ``chunk``, nor on ``executor``: anything with ``map`` and ``share`` (``tqtdi``"s Dask executors) runs the
    chunks as tasks (:func:`tdialgebra.evaluation.timedomain.distribute.run_simulation`), written here in order.
    ``progress``: anything with ``update(n)``. ``schedule`` (``--schedule``): "tianqin" writes TianQin's off
    windows as a gap (NaN and the file's ``mask``; :class:`tdialgebra.io.hdf5.ScheduleMask`, the windows of
    :mod:`tdialgebra.evaluation.schedule`), the on windows' samples unchanged. Returns ``output``.
    """
    from tdialgebra.evaluation.schedule import check_schedule
    from tdialgebra.evaluation.timedomain import simulate
    from tdialgebra.io.hdf5 import write_measurements

    if not isinstance(config, simulate.SimulationConfig):
        raise InputError(f"config = {config!r:.60}; allowed: a SimulationConfig (simulation_config)")
    v.check_output(output, HDF5_EXTENSIONS, "output")
    if schedule is not None:
        check_schedule(schedule)
    chunk = v.check_integer(chunk, "chunk", 256, 1 << 26)
    if duration is not None:  # the light-time grid"s span: at most the orbit"s
        lo, hi = config.provider.span
        duration = v.check_number(duration, "duration", 0.0, hi - lo, "s", lo_open=True)
    if executor is not None and not (callable(getattr(executor, "map", None)) and callable(getattr(executor, "share", None))):
        raise InputError(f"executor = {executor!r:.60}; allowed: None or an object with map and share")
    grid = simulate.light_time_grid(config.provider, config.t0, config.duration if duration is None else duration)
    if executor is None:
        def produce(write):
            simulate.simulate(config, write=write, chunk=chunk, progress=progress)
    else:
        from tdialgebra.evaluation.timedomain.distribute import run_simulation

        def produce(write):
            run_simulation(config, write, chunk, executor.map, executor.share, progress)
    return write_measurements(output, config, produce, inputs=inputs, light_times=grid, schedule=schedule)


class TdiJob:
    """One combination on one open measurement file (``tqtdi tdi NAME --data FILE``), ready to stream.

    The delays come from ``orbit`` (an orbit file) or the light times stored in the file; the delay operator is
    Doppler-aware when the data follow the physical model (Zhou et al. 2021, Eq. 14"s Delta t is what remains of
    the laser noise). A LISA Instrument file (:func:`open_measurements`) is processed on the time axis its
    samples represent with the delays it was simulated with, its clock noise corrected unless ``clock=False``
    (:class:`tdialgebra.io.lisainstrument.Pipeline`'s computation, as chunk tasks that read their own windows
    of the file, :class:`tdialgebra.io.instrumentchunks.InstrumentPlan`: the same bytes, in this process or on
    an executor's workers, with memory independent of the file's length); ``axis`` then states the axis and
    corrections. ``distributed`` is accepted for the command line (an executor will run the chunks).

    Attributes
    ----------
    entry : dict
        The catalog entry (:func:`combination_entry`).
    compiled : tdialgebra.evaluation.compile.CompiledLoop
    provider : light-time provider
        The delays used.
    proc : tdialgebra.evaluation.timedomain.process.Processor
        The processor; ``valid`` its valid output samples ``(lo, hi)``.
    axis : dict
        The output attributes a LISA Instrument file adds (empty otherwise).
    """

    def __init__(self, combination, data, orbit=None, order=31, clock=None, distributed=False, available=None):
        from tdialgebra.evaluation.timedomain.lagrange import check_order
        from tdialgebra.evaluation.timedomain.process import Processor

        if not all(callable(getattr(data, name, None)) for name in ("read", "stored_arms")) or not hasattr(data, "model"):
            raise InputError(f"data = {data!r:.60}; allowed: an open measurement file (open_measurements)")
        if orbit is not None:
            v.input_path(orbit, "orbit")
        clock = v.check_flag(clock, "clock", optional=True)
        distributed = v.check_flag(distributed, "distributed")
        self.entry = combination_entry(combination)
        from tdialgebra.workflows.linear import refuse_lost

        refuse_lost(self.entry, data, available)  # a link lost (flagged in the file, or not available): refused
        self.compiled = compile_loop(self.entry["loop"], anchor=self.entry.get("anchor"), name=self.entry.get("name"))
        self.data, self.orbit, self.order = data, orbit, check_order(order)
        self.doppler = data.model == "physical"
        self.axis = {}
        self.plan = None
        if hasattr(data, "delays"):  # a LISA Instrument-layout file: chunk tasks reading their own windows of it
            from tdialgebra.io.instrumentchunks import InstrumentPlan

            self.plan = InstrumentPlan(data, self.compiled, orbit=orbit, order=self.order, clock=clock,
                                       doppler=self.doppler)
            self.proc, self.axis, self.provider = self.plan.proc, self.plan.attrs, self.plan.proc.provider
        else:
            self.provider = load_provider(orbit) if orbit else data.stored_arms()
            if self.provider is None:
                raise InputError(f"{data.path!r} stores no light times: give --orbit")
            self.proc = Processor(self.compiled, data.t0, data.fs, self.provider, data.n, order=self.order,
                                  doppler=self.doppler)

    @property
    def valid(self):
        """The valid output samples ``(lo, hi)`` (NaN outside)."""
        return self.proc.valid

    @property
    def pipe(self):
        """A LISA Instrument-layout file's chunk entry point, ``pipe.chunk(i0, i1)`` -> (output [i0, i1), None),
        as :class:`tdialgebra.io.lisainstrument.Pipeline`'s (the linear channels call it); None otherwise."""
        return None if self.plan is None else _PlanChunks(self.plan)

    def attrs(self):
        """The output file"s attributes (:func:`tdialgebra.io.hdf5.write_tdi`)."""
        data = self.data
        times = ("t0 [s]: the time of sample 0 (the data file's t0; its stamps are the times they represent); "
                 "valid_lo, valid_hi: the valid samples [lo, hi), at t0 + k/fs")
        return {"name": str(self.entry["name"]), "loop": str(self.compiled.loop), "anchor": int(self.compiled.anchor),
                "order": self.order, "doppler": self.doppler, "valid_lo": int(self.valid[0]),
                "valid_hi": int(self.valid[1]), "t0": data.t0, "fs": data.fs, "model": data.model,
                "data_file": str(data.path), "units": "fractional frequency", "time_attributes": times, **self.axis,
                **self.gap_attrs()}

    def gap_attrs(self):
        """How far a gap reaches into the output (:meth:`~tdialgebra.evaluation.timedomain.process.Processor.gap_widening`):
        ``span_s``, ``span_light_times``, ``gap_widening_s``; and the input's schedule, if any."""
        w = self.proc.gap_widening()
        out = {"span_s": w["span_s"], "span_light_times": w["span_light_times"], "gap_widening_s": w["widening_s"]}
        for key in ("schedule", "schedule_convention"):
            if key in getattr(self.data, "attrs", {}):
                out[key] = str(self.data.attrs[key])
        return out

    def run(self, write, chunk=1 << 18, progress=None, executor=None):
        """Stream the output into ``write(i0, values)`` [fractional frequency], in order; ``executor`` (``map``
        and ``share``) runs the chunks as tasks reading the file on the workers."""
        data, proc = self.data, self.proc
        if self.plan is not None:  # chunk tasks reading the file (io.instrumentchunks); builtin map in-process
            from tdialgebra.io.instrumentchunks import run_plan

            run_plan(self.plan, write, chunk, map if executor is None else executor.map,
                     None if executor is None else executor.share, progress)
        elif executor is None:
            proc.run(lambda w0, w1: data.read(w0, w1, proc.links), write=write, chunk=chunk, progress=progress)
        else:
            from tdialgebra.evaluation.timedomain.distribute import run_processor
            from tdialgebra.io.h5chunks import MeasurementSource

            run_processor(proc, MeasurementSource(data.path, proc.links), write, chunk, executor.map,
                          executor.share, progress)

    def write(self, output, chunk=1 << 18, progress=None, executor=None, on_chunk=None):
        """Write the output to a TDI file (:func:`tdialgebra.io.hdf5.write_tdi`, atomic); ``on_chunk(i0, values)``
        also sees every chunk. Returns :meth:`summary`."""
        from tdialgebra.io.hdf5 import write_job

        write_job(self, output, chunk, progress, executor, on_chunk)
        return self.summary(output)

    def summary(self, output):
        """``tqtdi tdi --json``"s summary: name, loop, samples, valid samples and the times they represent [s]
        (``valid_s``, on the axis; a LISA Instrument file's stamps of them too, ``valid_stamps_s``), output, axis;
        the span and gap reach (:meth:`gap_attrs`) and, once written, ``valid_samples``, ``gap_lost_samples`` and
        ``lost_fraction`` (of all samples: the edges and what the gaps took)."""
        data, (lo, hi) = self.data, self.valid
        # issue 27: valid_s on the axis (the times the samples represent), valid_stamps_s on the stamps
        axis0 = getattr(data, "axis_t0", data.t0)
        out = {"name": self.entry["name"], "loop": str(self.compiled.loop), "samples": data.n, "valid": [lo, hi],
               "valid_s": [axis0 + lo / data.fs, axis0 + hi / data.fs], "output": str(output), **self.axis,
               **self.gap_attrs(), **getattr(self, "stats", {})}
        if axis0 != data.t0:
            out["valid_stamps_s"] = [data.t0 + lo / data.fs, data.t0 + hi / data.fs]
        return out


class _PlanChunks:
    """:class:`tdialgebra.io.instrumentchunks.InstrumentPlan` behind ``Pipeline.chunk``'s (output, correction)."""

    def __init__(self, plan):
        self.plan = plan

    def chunk(self, i0, i1):
        return self.plan.chunk(i0, i1), None


def tdi_job(combination, data, orbit=None, order=31, clock=None, distributed=False, available=None):
    """The job of ``tqtdi tdi NAME --data FILE``: a :class:`tdialgebra.workflows.linear.LinearTdiJob` for A2, E2,
    T2, A_opt, E_opt, T_opt (a weighted sum of TdiJobs), else a :class:`TdiJob`; both refuse a combination that
    needs a lost link (:func:`tdialgebra.workflows.linear.refuse_lost`)."""
    from tdialgebra.algebra.orthogonal import is_linear
    from tdialgebra.workflows.linear import LinearTdiJob

    name = combination.get("name") if isinstance(combination, dict) else combination
    job = LinearTdiJob if is_linear(name) else TdiJob
    kw = {"part_job": TdiJob} if job is LinearTdiJob else {}
    return job(combination, data, orbit=orbit, order=order, clock=clock, distributed=distributed, available=available,
               **kw)


def apply_to_file(combination, data, output, orbit=None, order=31, chunk=1 << 18, clock=None, progress=None,
                  available=None):
    """Apply a combination to a measurement file and write the output (``tqtdi tdi NAME --data F -o OUT``).

    Parameters
    ----------
    combination : str or dict
        A catalog name (``"X16-1"``), a loop in arrow notation or a catalog entry.
    data : str or path
        A measurement file: ``tqtdi simulate``"s or LISA Instrument"s (:func:`open_measurements`).
    output : str or path
        The TDI file to write (.h5 or .hdf5; read back with :func:`tdialgebra.io.hdf5.read_tdi`).
    orbit : str or path, optional
        An orbit file for the delays (default: the light times stored in the data; see :class:`TdiJob`).
    order : int
        Lagrange interpolation order (odd, 1..101).
    chunk : int
        Samples per chunk (memory only: the output does not depend on it).
    clock : bool, optional
        LISA Instrument files: correct the clock noise (None: when the file has some).
    progress : object, optional
        Anything with ``update(n)``.
    available : sequence of str, optional
        The links left after a loss (``--without``): a combination that needs another is refused, naming the
        best surviving one (:func:`tdialgebra.workflows.linear.refuse_lost`); A2, E2, T2, A_opt, E_opt, T_opt
        run as :class:`tdialgebra.workflows.linear.LinearTdiJob`.

    Returns
    -------
    dict
        :meth:`TdiJob.summary`: name, loop, samples, valid samples ``[lo, hi)`` and their times [s], output.
    """
    data = v.input_path(data, "data")
    if orbit is not None:
        v.input_path(orbit, "orbit")
    v.check_output(output, HDF5_EXTENSIONS, "--output", inputs=[data, orbit])
    chunk = v.check_integer(chunk, "chunk", 256, 1 << 26)
    with open_measurements(data) as measurements:
        job = tdi_job(combination, measurements, orbit=orbit, order=order, clock=clock, available=available)
        return job.write(output, chunk=chunk, progress=progress)
