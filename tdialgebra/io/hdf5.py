"""HDF5 data files of the time domain (h5py; the format family of lisaorbits, LISA Instrument and PyTDI).

A *measurement file* (``tqtdi simulate``) holds, at its root:

- one 1-D float64 dataset per link, named by the project's link names ``1, 2, 3, 1', 2', 3'`` (docs/design.md
  table), y_link [fractional frequency] at fs from t0, chunked (:data:`CHUNK`) so that it can be
  read window by window;
- attributes ``format = "tqtdi-measurements"``, ``version``, ``t0`` [s, TDB from the orbit's epoch],
  ``fs`` [Hz], ``n``, ``units``, ``model`` ("paper" or "physical"), ``tm_model`` ("paper" or "per-arm";
  files written before it existed used "per-arm"), ``seed``, the noise switches ``laser``, ``tm``,
  ``oms``, ``orbit`` (JSON of the orbit's metadata) and ``lisa_index`` (JSON of the
  project-to-LISA link map, :data:`orbits.links.LISA_INDEX`);
- group ``light_times``: ``t`` [s] (a 60 s grid over the data) and per link ``L/<link>`` [s] and
  ``Ldot/<link>``: enough to process the file without the orbit (:class:`StoredArms`, cubic Hermite,
  the same interpolation as :class:`tdialgebra.evaluation.compile.ResampledArms`).

Gaps (issue 26; docs/howto/gaps.md). A measurement file marks missing samples two ways, either or both:

- NaN in a link's series: that link's sample is missing (a NaN run is a gap of that link);
- the optional root dataset ``mask`` (uint8 or boolean, shape (n,), 1 = valid, 0 = missing): a 0 marks the
  sample missing in every link. A mask of another length or type, or holding values other than 0 and 1, is
  refused by name (:func:`tdialgebra.io.filecheck.mask_dataset`). :meth:`MeasurementFile.read` returns NaN at
  every missing sample, the processor's mark of a gap. ``tqtdi simulate --schedule tianqin`` writes the off
  months as a gap (:class:`ScheduleMask`: NaN in every link and 0 in the mask) and the attributes
  ``schedule``, ``schedule_convention`` and ``observed_fraction``; the on-window samples are those of the
  unscheduled run, bit for bit.

A *TDI file* (``tqtdi tdi``) holds dataset ``tdi`` (the output) with attributes ``format = "tqtdi-tdi"``,
``name``, ``loop``, ``anchor``, ``order``, ``doppler``, ``valid_lo``, ``valid_hi`` (the valid index range) and
the measurement file's ``t0``, ``fs``, ``model``; and dataset ``mask`` (uint8, 1 where the output is valid).
Outside [valid_lo, valid_hi) the output is NaN (the edges, where a stencil leaves the data); inside, a sample
that a gap reached (a term's stencil touched a missing sample) holds 0, never a NaN-propagated value, with
mask 0. Attributes ``gap_lost_samples`` (those samples), ``valid_samples``, ``valid_windows`` (runs of valid
output), ``lost_fraction`` (of all samples
not valid: edges and gaps), ``span_s``, ``span_light_times`` and ``gap_widening_s`` (how far a gap reaches:
:meth:`tdialgebra.evaluation.timedomain.process.Processor.gap_widening`) state what was lost and why.

Writers go through :func:`orbits.base.atomic.atomic_output` (a partial file never replaces a complete one).
Readers validate every file by content before any numeric use (:mod:`tdialgebra.io.filecheck`: types, shapes,
finiteness, physical ranges, attributes, links); a file that is not one of ours, is truncated or fails a
check raises InputError naming the file, the dataset or attribute, the value and what is allowed.
"""

import json
import os

import numpy as np

from orbits.base.atomic import atomic_output
from orbits.base.errors import InputError
from orbits.links import LINKS, LISA_INDEX
from tdialgebra.evaluation.compile import ResampledArms

MEASUREMENTS_FORMAT = "tqtdi-measurements"
TDI_FORMAT = "tqtdi-tdi"
VERSION = 1
CHUNK = 1 << 16  # [samples] HDF5 chunk of every series


def _h5py():
    import h5py

    return h5py


def open_hdf5(path, what, kind="HDF5", hint=""):
    """``h5py.File(path, "r")``, or an InputError naming the file: ``what`` says what it should be (e.g.
    "orbit file"), ``kind`` what it could not be read as, ``hint`` how to make one when it is missing."""
    from tdialgebra.io.filecheck import check_regular_file

    check_regular_file(path, what)
    try:
        return _h5py().File(str(path), "r")
    except FileNotFoundError:
        raise InputError(f"{what} {str(path)!r} does not exist{hint}") from None
    except OSError as exc:
        raise InputError(f"cannot read {str(path)!r} as {kind}: {exc}") from None


class ScheduleMask:
    """An observing schedule's off windows written as a gap into an open HDF5 file being written (issue 26).

    ``ScheduleMask(h5, t0, fs, n, schedule)`` creates the root dataset ``mask`` (uint8, 1 observed) and the
    attributes ``schedule``, ``schedule_convention`` and ``observed_fraction``; ``apply(i0, series)`` returns
    ``{name: y}`` with NaN at the off samples of [i0, i0 + len) (the schedule's
    :func:`tdialgebra.evaluation.schedule.observed_samples`) and writes that part of the mask. Any writer of
    chunked series calls it (this module's measurement files; an end-to-end simulator's files).
    """

    def __init__(self, h5, t0, fs, n, schedule="tianqin"):
        from tdialgebra.evaluation.schedule import CONVENTION, check_schedule, observed_samples, on_time

        self.t0, self.fs, self.n, self.schedule = float(t0), float(fs), int(n), check_schedule(schedule)
        self._observed = observed_samples
        self.dataset = h5.create_dataset("mask", shape=(self.n,), dtype="u1", chunks=(min(CHUNK, self.n),))
        h5.attrs["schedule"] = self.schedule
        h5.attrs["schedule_convention"] = CONVENTION[self.schedule]
        span = self.n / self.fs
        seen = float(on_time(self.t0 + span) - on_time(self.t0)) if self.schedule == "tianqin" else span
        h5.attrs["observed_fraction"] = seen / span

    def apply(self, i0, series):
        """``series`` ({name: array of m samples from i0}) with NaN at the off samples; the mask written."""
        m = len(next(iter(series.values()))) if series else 0
        on = self._observed(self.t0, self.fs, i0, i0 + m, self.schedule)
        self.dataset[i0:i0 + m] = on.astype(np.uint8)
        if on.all():
            return series
        return {name: np.where(on, np.asarray(y, dtype=float), np.nan) for name, y in series.items()}


def write_measurements(path, config, produce, inputs=(), light_times=None, schedule=None):
    """Write a measurement file, chunk by chunk: ``produce(write)`` calls ``write(i0, {link: y})``.

    ``config``: the :class:`tdialgebra.evaluation.timedomain.simulate.SimulationConfig`; ``light_times``:
    (t, {link: L}, {link: Ldot}) to store (optional); ``schedule``: "tianqin" writes the off windows as a gap
    (:class:`ScheduleMask`), None or "continuous" none.
    """
    h5py = _h5py()
    with atomic_output(path, inputs=inputs) as tmp:
        with h5py.File(tmp, "w") as h5:
            a = h5.attrs
            a["format"] = MEASUREMENTS_FORMAT
            a["version"] = VERSION
            a["t0"] = float(config.t0)
            a["fs"] = float(config.fs)
            a["n"] = int(config.n)
            a["units"] = "fractional frequency"
            a["model"] = config.model
            a["tm_model"] = config.tm_model
            a["seed"] = int(config.seed)
            for switch in ("laser", "tm", "oms"):
                a[switch] = bool(getattr(config, switch))
            a["orbit"] = json.dumps(config.meta, default=str)
            a["lisa_index"] = json.dumps(LISA_INDEX)
            if getattr(config, "gw", None) is not None:  # the injected GW sources (tqtdi simulate --gw)
                a["gw_sources"] = json.dumps(config.gw.description, default=str)
            dsets = {link: h5.create_dataset(link, shape=(config.n,), dtype="f8",
                                             chunks=(min(CHUNK, config.n),)) for link in LINKS}
            if light_times is not None:
                t, L, Ld = light_times
                g = h5.create_group("light_times")
                g.create_dataset("t", data=np.asarray(t, dtype=float))
                for link in LINKS:
                    g.create_dataset(f"L/{link}", data=np.asarray(L[link], dtype=float))
                    g.create_dataset(f"Ldot/{link}", data=np.asarray(Ld[link], dtype=float))

            gaps = None if schedule in (None, "continuous") else ScheduleMask(h5, config.t0, config.fs, config.n,
                                                                               schedule)

            def write(i0, y):
                if gaps is not None:
                    y = gaps.apply(i0, {link: y[link] for link in LINKS})
                for link in LINKS:
                    v = np.asarray(y[link], dtype=float)
                    dsets[link][i0:i0 + v.size] = v

            produce(write)
            a["complete"] = True
    return path


class MeasurementFile:
    """An open measurement file: ``t0``, ``fs``, ``n``, ``model``, ``attrs``; ``read(w0, w1)`` -> {link: y}.

    Use as a context manager. Raises InputError for a file that is missing, not HDF5, not ours, or truncated.
    """

    def __init__(self, path):
        self.path = str(path)
        self._h5 = open_hdf5(self.path, "data file", hint=" (make one with 'tqtdi simulate')")
        try:
            self._check()
        except InputError:
            self._h5.close()
            raise
        except Exception as exc:  # a damaged file can fail anywhere inside h5py
            self._h5.close()
            raise InputError(f"{self.path!r} is damaged or truncated: {exc}") from None

    def _check(self):
        """Validate the file by content (:func:`tdialgebra.io.filecheck.check_measurement_file`)."""
        from tdialgebra.io.filecheck import check_measurement_file

        info = check_measurement_file(self._h5, self.path, MEASUREMENTS_FORMAT)
        self.t0, self.fs, self.n, self.model = info["t0"], info["fs"], info["n"], info["model"]
        self.attrs = info["attrs"]
        self.lost_links = info["lost_links"]  # flagged lost (attribute lost_links) or absent: never read
        self._light_times = info["light_times"]
        from tdialgebra.io.filecheck import mask_dataset

        self._mask = mask_dataset(self._h5, self.path, self.n)
        from tdialgebra.io.filecheck import attr_text

        for key in ("schedule", "schedule_convention", "gw_sources"):  # descriptive: passed on only as UTF-8 text
            try:
                value = attr_text(self._h5, key, self.path, required=False, max_chars=100_000)
            except InputError:
                value = None
            if value is not None:
                self.attrs[key] = value

    def read(self, w0, w1, links=LINKS):
        """{link: y[w0:w1]} (a window; bounded memory), each checked at most
        :data:`orbits.base.validate.MAX_FRACTIONAL_FREQUENCY` in magnitude or NaN (InputError naming the sample);
        NaN at every missing sample (the file's NaN and its ``mask``'s zeros: module docstring, "Gaps")."""
        from tdialgebra.io.filecheck import check_mask_values, check_samples

        w0, w1 = int(w0), int(w1)
        lost = [link for link in links if link in self.lost_links]
        if lost:
            raise InputError(f"{self.path!r}: link(s) {', '.join(lost)} flagged lost (attribute lost_links); "
                             "allowed: the other links")
        try:
            out = {link: self._h5[link][w0:w1] for link in links}
            mask = None if self._mask is None else self._mask[w0:w1]
        except (OSError, ValueError) as exc:
            raise InputError(f"{self.path!r} is damaged or truncated: {' '.join(str(exc).split())[:200]}") from None
        for link, y in out.items():
            check_samples(y, link, self.path, index0=max(w0, 0))
        if mask is not None:
            valid = check_mask_values(mask, self.path, index0=max(w0, 0))
            if not valid.all():
                out = {link: np.where(valid, y, np.nan) for link, y in out.items()}
        return out

    def stored_arms(self):
        """The stored light times as a provider (:class:`StoredArms`), or None if the file has none."""
        if self._light_times is None:
            return None
        return StoredArms(*self._light_times)

    def close(self):
        self._h5.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class _Samples:
    """Light times known on a uniform grid (the provider protocol at the grid points only)."""

    def __init__(self, t, L, Ldot):
        self.t, self._L, self._Ld = np.asarray(t, dtype=float), L, Ldot
        self.span = (float(self.t[0]), float(self.t[-1]))

    def L(self, link, t):
        return np.interp(t, self.t, self._L[link])

    def Ldot(self, link, t):
        return np.interp(t, self.t, self._Ld[link])


class StoredArms(ResampledArms):
    """Light times stored in a measurement file, cubic Hermite between the grid points (as ResampledArms)."""

    def __init__(self, t, L, Ldot):
        t = np.asarray(t, dtype=float)
        if t.size < 2:
            raise InputError("stored light times need at least two grid points")
        step = float(t[1] - t[0])
        super().__init__(_Samples(t, L, Ldot), span=(float(t[0]), float(t[-1])), step=step * (1 + 1e-12))


def write_tdi(path, values_writer, n, attrs, inputs=(), stats=None):
    """Write a TDI file: ``values_writer(write)`` calls ``write(i0, values)`` (NaN: not valid); ``attrs`` as in
    the module docstring (``valid_lo``, ``valid_hi`` among them). Inside the valid span a NaN (a sample a gap
    reached) is written as 0 with mask 0 (module docstring); ``stats`` (a dict, optional) receives
    ``gap_lost_samples``, ``valid_samples``, ``valid_windows`` (runs of valid output: one per observing window)
    and ``lost_fraction``, also stored as attributes. The chunks come in order."""
    h5py = _h5py()
    n = int(n)
    lo, hi = int(attrs.get("valid_lo", 0)), int(attrs.get("valid_hi", n))
    counts = {"gap_lost_samples": 0, "valid_samples": 0, "valid_windows": 0}
    last = {"i": 0, "valid": False}  # the chunks arrive in order: a window may continue across a chunk boundary
    with atomic_output(path, inputs=inputs) as tmp:
        with h5py.File(tmp, "w") as h5:
            h5.attrs["format"] = TDI_FORMAT
            h5.attrs["version"] = VERSION
            for k, v in attrs.items():
                h5.attrs[k] = v
            d = h5.create_dataset("tdi", shape=(n,), dtype="f8", chunks=(min(CHUNK, n),))
            m = h5.create_dataset("mask", shape=(n,), dtype="u1", chunks=(min(CHUNK, n),))

            def write(i0, values):
                values = np.array(values, dtype=float)
                idx = np.arange(i0, i0 + values.size)
                inside = (idx >= lo) & (idx < hi)
                lost = inside & np.isnan(values)
                values[lost] = 0.0  # a sample a gap reached: 0, flagged by the mask (never a NaN inside the span)
                valid = inside & ~lost
                counts["gap_lost_samples"] += int(np.count_nonzero(lost))
                counts["valid_samples"] += int(np.count_nonzero(valid))
                if values.size:
                    prev = np.concatenate([[last["valid"] and last["i"] == i0], valid[:-1]])
                    counts["valid_windows"] += int(np.count_nonzero(valid & ~prev))
                    last.update(i=i0 + values.size, valid=bool(valid[-1]))
                d[i0:i0 + values.size] = values
                m[i0:i0 + values.size] = valid.astype(np.uint8)

            values_writer(write)
            if counts["valid_samples"] == 0 and hi > lo:
                raise InputError(f"{os.path.basename(str(path))}: the gaps leave no valid output sample (all {hi - lo} samples of "
                                 "the valid span need a missing input sample: NaN or mask 0); nothing written")
            counts["lost_fraction"] = 1.0 - counts["valid_samples"] / n if n else 0.0
            for k, v in counts.items():
                h5.attrs[k] = v
            h5.attrs["complete"] = True
    if stats is not None:
        stats.update(counts)
    return path


def write_job(job, output, chunk, progress=None, executor=None, on_chunk=None):
    """Write a processing job's output to a TDI file with :func:`write_tdi` (atomic); ``job`` has ``run(write,
    chunk=, progress=, executor=)``, ``data`` (its ``n``, ``path``), ``attrs()`` and ``orbit``; ``on_chunk(i0,
    values)`` also sees every chunk. Sets and returns ``job.stats`` (the counts of :func:`write_tdi`)."""

    def run(write):
        def both(i0, values):
            write(i0, values)
            if on_chunk is not None:
                on_chunk(i0, values)

        job.run(both, chunk=chunk, progress=progress, executor=executor)

    job.stats = {}
    write_tdi(output, run, job.data.n, job.attrs(), inputs=[job.data.path, job.orbit], stats=job.stats)
    return job.stats


def read_tdi(path, with_mask=False):
    """(values, attrs) of a TDI file, validated by content (:func:`tdialgebra.io.filecheck.check_tdi_file`;
    InputError if it is not one, or is damaged); with ``with_mask`` (values, attrs, mask): mask True where the
    output is valid (from the file's ``mask``; files written before it existed: the valid span)."""
    from tdialgebra.io.filecheck import check_tdi_file

    h5 = open_hdf5(path, "TDI file", hint=" (make one with 'tqtdi tdi')")
    try:
        attrs, values = check_tdi_file(h5, str(path), TDI_FORMAT)
    except InputError:
        raise
    except Exception as exc:  # a damaged file can fail anywhere inside h5py
        raise InputError(f"{str(path)!r} is damaged or truncated: {' '.join(str(exc).split())[:200]}") from None
    finally:
        h5.close()
    mask = attrs.pop("mask", None)
    if not with_mask:
        return values, attrs
    if mask is None:
        mask = np.zeros(values.size, dtype=bool)
        mask[attrs["valid_lo"]:attrs["valid_hi"]] = True
    return values, attrs, mask
