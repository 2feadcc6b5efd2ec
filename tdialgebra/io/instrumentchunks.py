"""Full-measurement files (LISA Instrument 2.3's layout) processed chunk by chunk: ``tqtdi tdi --workers N``.

Where it sits: the io layer, beside :mod:`tdialgebra.io.lisainstrument` (whose :class:`~.lisainstrument.Pipeline`
processes a file in one process, every dataset read whole) and :mod:`tdialgebra.io.h5chunks` (the workers'
reads of this toolkit's one-way files). :class:`InstrumentPlan` is the same computation cut into independent
tasks: output samples [i0, i1) of the combination are a pure function of the file's samples in a window
around them, read on the worker, so the client ships no data and holds nothing of length n.

The halos. One output chunk [i0, i1) needs (all windows clipped to [0, n)):

- the combination's own window [w0, w1) = :meth:`Processor.window` (its largest event offset plus the
  Lagrange half-width and a margin): the sci, ref and tmi carrier beatnotes there, from which the
  intermediary variables eta are composed into the combination (eta of link l = x0_l + D_l x1_l, the parts
  linear combinations of the beatnotes at the same sample, :func:`.lisainstrument.eta_parts`);
- with the clock correction (Hartwig & Bayle 2021, PRD 103, 123027), the clock differences r_l on [w0, w1),
  which are themselves delayed sums of the sideband beatnotes (:func:`tdialgebra.algebra.clock.clock_differences`):
  their stage's window [s0, s1) = :meth:`.intervar.IntervarStage.window` of [w0, w1) (one light time more
  before w0); and the carrier offsets on [w0, w1) for the coupling weights b, c;
- the delays: the measured pseudo-ranges ``mprs`` near every event the chunk evaluates
  (:class:`FileDelays`, which reads only the pages it is asked for).

Bit for bit. Every number a task computes is the arithmetic of the one-process pipeline on the same
samples: eta's parts, the coupling weights and sci / central_freq are element-wise; the fractional delays
(:func:`.lagrange.shifted_window`) and the intermediary variables' kernel are exact on any window that covers
their stencils (their own docstrings); the event offsets are fixed to the global sample index (node grid) or
evaluated per sample on the same chunk boundaries as the one-process run (an advancement's fixed-point
iteration stops on a chunk-wide criterion, so the tasks keep :meth:`.lisainstrument.Pipeline.run`'s chunks);
and :class:`FileDelays` interpolates the same stored samples with the same kernels as
:class:`.lisainstrument.SampledDelays` (its pages hold exactly the samples and the centred differences
``numpy.gradient`` gives). tests/test_instrument_workers.py checks byte equality with 2 workers.

Gaps (issue 26). A file's ``mask`` (0: missing) puts NaN in every beatnote window there, as
:class:`.lisainstrument.InstrumentMeasurements` does for the whole series; NaN samples then propagate by the
kernels' gap rule exactly as in one process.

Memory. A task holds its windows (~50 series of chunk + 2 halo samples) and the pages of mprs it touched;
the client holds the plan (no series) and the chunks in flight. Independent of the file's length.
"""

import copy
import math
import mmap
import threading

import numpy as np

from orbits.base.errors import InputError
from orbits.links import LINK_OF_LISA, LISA_INDEX, LISA_LINK_ORDER
from tdialgebra.io.lisainstrument import (
    DELAY_ORDER,
    InstrumentStage,
    SampledDelays,
    _delay_step,
    _lagrange_at,
    processor,
    sum_composed,
)

#: mprs samples per page of :class:`FileDelays` (8 KB of float64 per page and link).
PAGE = 1024
#: pages a :class:`FileDelays` holds per link at most (4 MB): a call reaching further is cut into groups.
MAX_PAGES = 512
#: samples per read when the client scans a file (the one-laser check)
SCAN_BLOCK = 1 << 16


def _lazy_zeros(n):
    """n float64 zeros in an anonymous memory map: a page costs memory only once written (``numpy.zeros``
    may come from the heap, whose pages malloc clears, i.e. touches, at sizes below its mmap threshold)."""
    return np.frombuffer(mmap.mmap(-1, 8 * max(int(n), 1)), dtype=float, count=int(n))


class FileDelays(SampledDelays):
    """:class:`.lisainstrument.SampledDelays` on a file's ``mprs``, read page by page when first needed.

    The arrays are full-length and zero-initialised in anonymous memory maps (untouched pages cost no
    memory: the kernel maps them on first write); each page is filled from the file before any stencil reads it, with the centred
    differences of ``numpy.gradient`` (one sample beyond the page each side; the edge formula at the data's
    ends), so L, Ldot and :meth:`delay_step` return what :class:`SampledDelays` returns on the whole series,
    bit for bit (the kernels are the same and element-wise). At most :data:`MAX_PAGES` pages per link are
    held: a call whose stencils reach more (the processor's halo probe, spread over the whole file) is
    evaluated group by group of its samples, the pages dropped between groups. Pickling keeps the
    description only; :meth:`fresh` gives a copy with no page read (each task's own).
    """

    def __init__(self, path, t0, dt, n, order=DELAY_ORDER, per_sample=True, group="mprs"):
        self.path, self.group = str(path), str(group)
        self.t0, self.dt, self.n = float(t0), float(dt), int(n)
        self.order = int(order)
        if self.n < self.order + 1:
            raise InputError(f"{self.n} delay samples; at least {self.order + 1} are needed")
        half = (self.order - 1) // 2
        self.span = (self.t0 + half * self.dt, self.t0 + (self.n - 2 - half) * self.dt)
        self.per_sample = bool(per_sample)
        npt = self.order + 1
        self._den = np.array([1.0 / math.prod(m - k for k in range(npt) if k != m) for m in range(npt)])
        self._file = None
        self._lock = threading.RLock()
        self._reset()
        self.most_pages = 0

    def _reset(self):
        self._L = {link: _lazy_zeros(self.n) for link in LINK_OF_LISA.values()}
        self._Ld = {link: _lazy_zeros(self.n) for link in LINK_OF_LISA.values()}
        self._have = {link: np.zeros(-(-self.n // PAGE), dtype=bool) for link in LINK_OF_LISA.values()}

    def __getstate__(self):
        state = dict(self.__dict__)
        for key in ("_L", "_Ld", "_have", "_file", "_lock"):
            state.pop(key, None)
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._file = None
        self._lock = threading.RLock()
        self._reset()

    def fresh(self):
        """A copy with no page read and no file open."""
        new = copy.copy(self)
        new.__setstate__(self.__getstate__())
        new.most_pages = 0
        return new

    def close(self):
        if self._file is not None:
            self._file.close()
            self._file = None

    def _read(self, link, a, b):
        if self._file is None:
            from tdialgebra.io.hdf5 import open_hdf5

            self._file = open_hdf5(self.path, "measurement file")
        ds = self._file[f"{self.group}/{LISA_INDEX[link]}"]
        if ds.ndim == 0:
            return np.full(b - a, float(ds[()]))
        return np.asarray(ds[a:b], dtype=float)

    def _fill(self, link, pages):
        have = self._have[link]
        missing = pages[~have[pages]]
        if not missing.size:
            return
        # contiguous runs of missing pages, each read once with one sample of margin for the differences
        cut = np.flatnonzero(np.diff(missing) != 1) + 1
        for run in np.split(missing, cut):
            a, b = int(run[0]) * PAGE, min((int(run[-1]) + 1) * PAGE, self.n)
            ra, rb = max(a - 1, 0), min(b + 1, self.n)
            values = self._read(link, ra, rb)
            grad = np.gradient(values, self.dt)  # interior: (v[k+1] - v[k-1]) / (2 dt), SampledDelays' formula
            self._L[link][a:b] = values[a - ra:b - ra]
            self._Ld[link][a:b] = grad[a - ra:b - ra]
            have[run] = True
        self.most_pages = max(self.most_pages, int(have.sum()))

    def _first_pages(self, t):
        """The page of each sample's first stencil node at times t [s] (the kernels' clipping reproduced;
        the stencil of :data:`DELAY_ORDER` + 1 nodes spans this page and at most the next)."""
        u = (t - self.t0) / self.dt
        u = np.where(np.isfinite(u), u, 0.0)
        half = (self.order - 1) // 2
        start = np.clip(np.floor(np.clip(u, -1.0, float(self.n))) - half, 0, self.n - self.order - 1)
        return start.astype(np.int64) // PAGE, (start.astype(np.int64) + self.order) // PAGE

    def _groups(self, link, t):
        """Fill the pages the stencils at times t need; yield index arrays (or one slice) of t evaluable
        together with the pages held (at most MAX_PAGES)."""
        if not t.size:
            yield slice(None)
            return
        first, last = self._first_pages(t)
        lo, hi = int(first.min()), int(last.max())
        if hi - lo < MAX_PAGES:  # a chunk's events: one contiguous range (a few pages more than needed is harmless)
            pages = np.arange(lo, hi + 1)
        else:
            pages = np.unique(np.concatenate([first, last]))
        if pages.size <= MAX_PAGES:
            groups = [(slice(None), pages)]
        else:
            bucket = first // (MAX_PAGES - 2)
            groups = []
            for b in np.unique(bucket):
                idx = np.flatnonzero(bucket == b)
                groups.append((idx, np.unique(np.concatenate([first[idx], last[idx]]))))
        for idx, need in groups:
            held = self._have[link]
            if int(np.count_nonzero(~held[need])) + int(held.sum()) > MAX_PAGES:
                self._reset()
            self._fill(link, need)
            yield idx

    def _interp_link(self, table, link, t):
        t = np.asarray(t, dtype=float)
        flat = np.ascontiguousarray(t.ravel())
        out = np.empty(flat.size)
        half = (self.order - 1) // 2
        with self._lock:
            for idx in self._groups(link, flat):
                part = np.empty(flat[idx].size)
                _lagrange_at(table()[link], np.ascontiguousarray(flat[idx]), self.t0, self.dt, half, self._den, part)
                out[idx] = part
        return out.reshape(t.shape)

    def L(self, link, t):
        return self._interp_link(lambda: self._L, link, t)

    def Ldot(self, link, t):
        return self._interp_link(lambda: self._Ld, link, t)

    def delay_step(self, link, t, off, fac, doppler=True):
        t, off, fac = (np.ascontiguousarray(a, dtype=float) for a in (t, off, fac))
        o, f = np.empty(t.size), np.empty(t.size)
        half = (self.order - 1) // 2
        with self._lock:
            for idx in self._groups(link, t + off):
                ti, oi, fi = (np.ascontiguousarray(a[idx]) for a in (t, off, fac))
                po, pf = np.empty(ti.size), np.empty(ti.size)
                _delay_step(self._L[link], self._Ld[link], ti, oi, fi, self.t0, self.dt, half, self._den,
                            bool(doppler), po, pf)
                o[idx], f[idx] = po, pf
        return o, f

    def samples(self, link):
        raise InputError("FileDelays reads its mprs page by page; open the file with read_measurements for the "
                         "whole series")


class WindowReader:
    """Windows [a, b) of a LISA Instrument file's datasets, read with h5py slices (a scalar dataset is a
    constant series, as :class:`.lisainstrument.InstrumentMeasurements` reads it)."""

    def __init__(self, path, groups, masked=False):
        from tdialgebra.io.hdf5 import open_hdf5

        self.path = str(path)
        self.file = open_hdf5(path, "measurement file")
        self.groups = groups
        self.mask = self.file["mask"] if masked else None

    def close(self):
        self.file.close()

    def series(self, key, a, b):
        """{project link: values[a:b]} of the group ``key`` ((kind, band, part) or "mprs")."""
        from tdialgebra.io.filecheck import check_mask_values

        out = {}
        for index in LISA_LINK_ORDER:
            ds = self.file[f"{self.groups[key]}/{index}"]
            out[LINK_OF_LISA[index]] = (np.full(b - a, float(ds[()])) if ds.ndim == 0
                                        else np.asarray(ds[a:b], dtype=float))
        if self.mask is not None and key != "mprs":  # the file's gaps: NaN in every beatnote, as the reader does
            mask = check_mask_values(self.mask[a:b], self.path, a)
            out = {link: np.where(mask, y, np.nan) for link, y in out.items()}
        return out

    def pytdi(self, names, a, b):
        """PyTDI's measurement names (``sci_12``, ``ref_sb_23``, ...) on [a, b), only those asked for."""
        kinds = {"sci": ("sci", "carrier"), "ref": ("ref", "carrier"), "tmi": ("tmi", "carrier"),
                 "sci_sb": ("sci", "usb"), "ref_sb": ("ref", "usb")}
        out, read = {}, {}
        for name in names:
            kind, index = name.rsplit("_", 1)
            key = (*kinds[kind], "fluctuations")
            if key not in self.groups:
                continue
            if key not in read:
                read[key] = self.series(key, a, b)
            out[name] = read[key][LINK_OF_LISA[index]]
        return out


def _masked(data):
    """True when the file's ``mask`` marks a gap (the reader then puts NaN in every beatnote there)."""
    mask = getattr(data, "checked", {}).get("mask")
    return mask is not None and not mask.all()


def _one_laser(data):
    """:meth:`.lisainstrument.InstrumentMeasurements.one_laser_per_satellite`, scanning the file by blocks: no
    reference or test-mass fluctuation, and none missing where the science beatnote is known."""
    reader = WindowReader(data.path, data._groups, _masked(data))
    try:
        for kind in ("ref", "tmi"):
            if not data.has(kind):
                continue
            for a in range(0, data.n, SCAN_BLOCK):
                b = min(a + SCAN_BLOCK, data.n)
                values = reader.series((kind, "carrier", "fluctuations"), a, b)
                sci = reader.series(("sci", "carrier", "fluctuations"), a, b)
                for link, v in values.items():
                    if np.any((v != 0.0) & ~np.isnan(v)) or np.any(np.isnan(v) & ~np.isnan(sci[link])):
                        return False
    finally:
        reader.close()
    return True


def file_delays(data, orbit=None):
    """``(provider, description)`` as :meth:`.lisainstrument.InstrumentMeasurements.delays`, the mprs as
    :class:`FileDelays` (no series read) instead of arrays."""
    if orbit or "mprs" not in data._groups:
        return data.delays(orbit=orbit)
    provider, described = data.delays.__func__(_NoMprs(data), source="mprs")
    lazy = FileDelays(data.path, data.axis_t0, data.dt, data.n, per_sample=provider.per_sample)
    return lazy, described


class _NoMprs:
    """``data`` whose :meth:`mprs` returns tiny placeholder series: :meth:`delays` builds its description and
    its per-sample flag from the metadata alone, and the placeholder provider is discarded."""

    def __init__(self, data):
        self._data = data

    def __getattr__(self, name):
        return getattr(self._data, name)

    def mprs(self):
        return {link: np.zeros(DELAY_ORDER + 1) for link in LINK_OF_LISA.values()}


class InstrumentPlan:
    """One combination on one LISA Instrument file as independent chunk tasks (module docstring).

    Built in the client from an open :class:`~.lisainstrument.InstrumentMeasurements` (metadata only; the
    one-laser check scans the reference beatnotes by blocks); the same arguments and results as
    :class:`~.lisainstrument.Pipeline`: :attr:`proc` (the processor, its ``valid``), :attr:`attrs` (the same
    output attributes). :meth:`chunk` computes output samples [i0, i1) [fractional frequency] reading the file
    itself; :meth:`tasks` / :func:`run_plan` run them through any ``map``.
    """

    def __init__(self, data, compiled, orbit=None, order=31, clock=None, reduction=True, doppler=True):
        from tdialgebra.algebra.clock import clock_differences
        from tdialgebra.evaluation.timedomain.clock import ClockCorrection

        self.path, self.groups = data.path, dict(data._groups)
        self.n, self.central_freq, self.order = data.n, data.central_freq, order
        provider, described = file_delays(data, orbit)
        self.clock = data.has_clock_noise() if clock is None else bool(clock)
        if self.clock and not data.has_clock_noise():
            raise InputError(f"{data.path!r}: no clock correction possible: "
                             + ("its clocks do not deviate from TPS" if not data.clocks else
                                "it lacks the sideband beatnotes (sci_usb, ref_usb) that measure the clocks"))
        one = _one_laser(data)
        self.parts = None if one else self._part_terms(data)
        attrs = {"clock_correction": "none"}
        if one and not self.clock:  # the keys in Pipeline's order
            attrs = {"intermediary": "none (reference and test-mass beatnotes zero: one laser per satellite, y = "
                                     "sci / central_freq)", "clock_correction": "none"}
        self.stage, input_valid = None, (0, data.n)
        if self.clock:
            sums = {("r", link): s for link, s in clock_differences(data.metadata.get("modulation_freqs"),
                                                                     reduction).items()}
            self.stage = InstrumentStage(sums, data.axis_t0, data.fs, provider, data.n, order=order, doppler=True,
                                         per_sample=getattr(provider, "per_sample", False))
            have = set(_pytdi_names(self.groups))
            missing = [k for k in self.stage.inputs if k not in have]
            if missing:
                raise InputError(f"{data.path!r} lacks {', '.join(sorted(missing))} (the intermediary variables "
                                 "and the clock correction need them)")
            input_valid = self.stage.valid
            attrs = {"intermediary": "eta (xi and eta of the sci, ref and tmi carrier beatnotes; Otto 2015, PyTDI "
                                     "ETA_SET)",
                     "clock_correction": "sideband (Hartwig & Bayle 2021, PRD 103, 123027), modulation reduction "
                                         + ("on" if reduction else "off")}
        self.proc = processor(compiled, data, provider, order=order, doppler=doppler, input_valid=input_valid)
        self.proc.reads_all_events = self.parts is not None  # eta composed in: emission events read (gap reach)
        self.masked = _masked(data)
        self.correction = ClockCorrection(self.proc) if self.clock else None
        self.valid = self.proc.valid
        if self.parts is not None:
            attrs["intermediary"] = ("eta composed into the combination: each term's eta read as its undelayed "
                                     "beatnotes at the reception event and its delayed ones at the emission event "
                                     "(Otto 2015; PyTDI's combination @ ETA_SET)")
        self.attrs = {**data.axis_attrs(described or {}), **attrs}
        self.links = self.proc.links
        if isinstance(provider, FileDelays):  # the halo probes' pages: not kept by the client
            provider._reset()
            provider.close()

    @staticmethod
    def _part_terms(data):
        """{link: ((coefficient, name) of x0, of x1)}: :func:`.lisainstrument.eta_parts` as terms."""
        from tdialgebra.algebra.intervar import eta_by_link

        have = set(_pytdi_names(data._groups))
        parts = {}
        for link, total in eta_by_link().items():
            x = {(): [], ((link, 1),): []}
            for coeff, word, label in total:
                word = tuple(word)
                if word not in x:
                    raise InputError(f"eta of link {link} holds the word {word}; expected () or D_{link}")
                if label not in have:
                    raise InputError(f"{data.path!r} lacks {label} (the intermediary variables need it)")
                x[word].append((float(coeff), label))
            parts[link] = (tuple(x[()]), tuple(x[((link, 1),)]))
        return parts

    def _composed(self, proc, beat, w0, i0, i1):
        """:meth:`.lisainstrument.Pipeline._composed` on the window's beatnotes (the same order of operations)."""
        size = next(iter(beat.values())).shape[0]
        shifts, factors = proc.event_shifts(i0, i1)

        def window(link, j):
            x = None
            for c, label in self.parts[link][j]:
                v = c * beat[label]
                x = v if x is None else x + v
            return np.zeros(size) if x is None else x

        return sum_composed(proc.compiled.steps, window, w0, shifts, factors, i0, i1, self.order)

    def _task_objects(self):
        """The processor, stage and correction of one task: copies with their own caches and delays."""
        from tdialgebra.evaluation.timedomain.clock import ClockCorrection

        provider = self.proc.provider
        if isinstance(provider, FileDelays):
            provider = provider.fresh()
        proc = copy.copy(self.proc)
        proc.provider, proc._blocks = provider, {}
        proc.__dict__.pop("_last", None)
        stage = None
        if self.stage is not None:
            stage = copy.copy(self.stage)
            stage.provider, stage._blocks = provider, {}
        corr = ClockCorrection(proc) if self.correction is not None else None
        return provider, proc, stage, corr

    def chunk(self, i0, i1):
        """Output samples [i0, i1) [fractional frequency], the clock correction subtracted, NaN outside
        :attr:`valid`; reads the file's windows (module docstring)."""
        from tdialgebra.evaluation.timedomain.clock import coupling_series

        i0, i1 = int(i0), int(i1)
        provider, proc, stage, corr = self._task_objects()
        reader = WindowReader(self.path, self.groups, self.masked)
        try:
            w0, w1 = proc.window(i0, i1)
            if self.parts is None:
                sci = reader.series(("sci", "carrier", "fluctuations"), w0, w1)
                out = proc.chunk({link: sci[link] / self.central_freq for link in proc.links}, w0, i0, i1)
            else:
                names = {label for pair in self.parts.values() for terms in pair for _, label in terms}
                out = self._composed(proc, reader.pytdi(names, w0, w1), w0, i0, i1) / self.central_freq
            if corr is not None:
                s0, s1 = stage.window(w0, w1)
                values = stage.chunk(reader.pytdi(stage.inputs, s0, s1), s0, w0, w1)
                r = {link: values[("r", link)] for link in LINK_OF_LISA.values()}
                offsets = {kind: {LISA_INDEX[link]: v for link, v in
                                  reader.series((kind, "carrier", "offsets"), w0, w1).items()}
                           for kind in ("sci", "ref", "tmi") if (kind, "carrier", "offsets") in self.groups}
                b, c = coupling_series(offsets)
                out = out - corr.chunk(r, b, c, w0, i0, i1) / self.central_freq
        finally:
            reader.close()
            if isinstance(provider, FileDelays):
                provider.close()
        lo, hi = self.valid
        idx = np.arange(i0, i1)
        out[(idx < lo) | (idx >= hi)] = np.nan
        return out

    def bounds(self, chunk):
        """The chunks [(i0, i1), ...]: :meth:`.lisainstrument.Pipeline.run`'s (from 0, ``chunk`` samples)."""
        chunk = int(chunk)
        if chunk < 1:
            raise InputError(f"chunk must be a positive number of samples, got {chunk}")
        return [(i0, min(i0 + chunk, self.n)) for i0 in range(0, self.n, chunk)]


def _pytdi_names(groups):
    """PyTDI's measurement names (``sci_12``, ``ref_sb_23``, ...) of the fluctuation groups a file holds."""
    names = {("sci", "carrier"): "sci", ("ref", "carrier"): "ref", ("tmi", "carrier"): "tmi",
             ("sci", "usb"): "sci_sb", ("ref", "usb"): "ref_sb"}
    return [f"{name}_{index}" for (kind, band), name in names.items() if (kind, band, "fluctuations") in groups
            for index in LISA_LINK_ORDER]


def _plan_task(args):
    plan, i0, i1 = args
    return i0, plan.chunk(i0, i1)


def run_plan(plan, write, chunk=1 << 18, executor=map, share=None, progress=None):
    """Every chunk of ``plan`` through ``executor(func, items)`` (builtin :func:`map`, a Dask client's map of
    :mod:`tdialgebra.cli.scheduler`), written by ``write(i0, values)`` in order from this process only
    (:mod:`tdialgebra.evaluation.timedomain.distribute`, "Writing"); ``share`` ships the plan once."""
    shared = plan if share is None else share(plan)
    for i0, values in executor(_plan_task, [(shared, i0, i1) for i0, i1 in plan.bounds(chunk)]):
        write(i0, values)
        if progress is not None:
            progress.update(values.size)


__all__ = ["FileDelays", "WindowReader", "InstrumentPlan", "run_plan", "PAGE", "MAX_PAGES"]
