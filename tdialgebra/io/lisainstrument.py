"""LISA Instrument measurement files in: every measurement, on the time axis its samples represent.

The file. LISA Instrument 2.x (lisainstrument 2.3; Bayle & Hartwig 2023, PRD 107, 083019) writes an HDF5
file with the simulation's parameters as JSON in the attribute ``metadata_json`` (``t0`` [s], ``dt`` [s],
``size``, ``central_freq`` [Hz], ``aafilter_group_delay`` [s], ``orbit_file``, ``orbit_dataset``,
``lock_config``, the clock parameters, ...) and one dataset per measurement and MOSA ``ij`` (the optical
bench on S_i facing S_j): the beatnote frequencies [Hz] of the three interferometers ``sci`` (inter-
spacecraft), ``ref`` (reference) and ``tmi`` (test mass), each for the ``carrier`` and the upper sideband
(``usb``), split into ``debug/<kind>_<band>_offsets`` and ``debug/<kind>_<band>_fluctuations`` (their sum is
``<kind>_<band>s`` at the root), and the measured pseudo-ranges ``mprs/<ij>`` [s]. Each is sampled on the
grid ``t0 + dt * arange(index_start, index_stop)`` (the dataset's attributes; a scalar dataset is a
constant series). :func:`read_measurements` maps MOSA ij to the project's link
(:data:`orbits.links.LINK_OF_LISA`: received at S_i from S_j); the names and signs are LISA Instrument's
and PyTDI's (``sci_ij``, ``ref_ij``, ``tmi_ij``, ``sci_sb_ij``, ``ref_sb_ij`` of ``pytdi.Data``), unchanged.

The time axis. A sample's timestamp is not the time it represents:

- LISA Instrument simulates the physics at ``physics_fs`` (4x the output rate), filters it with a causal,
  symmetric FIR anti-aliasing filter and then decimates (``lisainstrument.instru.instru_filter.init_aafilter``:
  group delay ``(taps - 1) / (2 physics_fs)``, 4.5 s for the default Kaiser filter, recorded as
  ``aafilter_group_delay``). A linear-phase FIR delays every in-band component by its group delay, so the
  sample stamped ``t0 + k dt`` is the measurement at ``t0 + k dt - aafilter_group_delay``. The measured
  pseudo-ranges pass through the same filter, so their sample k is the pseudo-range at the same instant
  (measured: ``mprs_ij[k] = L_ij(t0 + k dt - 4.5 s)`` to 3e-16 s, while ``L_ij(t0 + k dt)`` differs by up to
  5e-9 s on TianQin's flexing arms).
- The time frame: the stamps are each satellite's clock time (SCET). With the clock parameters of the
  metadata all zero (``clock_asds``, ``clock_offsets``, ``clock_freqoffsets``, ``clock_freqlindrifts``,
  ``clock_freqquaddrifts``) the SCET is the satellite's proper time TPS, which is the orbit file's TCB when
  the run read ``tcb/ltt`` (LISA Instrument then takes the light times as the pseudo-ranges). With clock
  deviations on, the pseudo-ranges ``mprs = SCET_i(t) - SCET_j(t - L)`` carry the clock differences
  (``instru_formulas.tps_iprs``; Bayle & Hartwig 2023, Sec. III), which is why TDI on SCET-stamped data uses
  them, and an orbit's light times do not.

:meth:`InstrumentMeasurements.delays` returns the light-time provider a processor must use on that axis:
the file's ``mprs`` (:class:`SampledDelays`, the delays the instrument saw, PyTDI's own choice in
``Data.from_instrument``), or the orbit file the run read, in the dataset it read, at the corrected times.
``axis_t0 = t0 - aafilter_group_delay`` is the time sample 0 represents; every time the processor evaluates
a delay at is on that axis.

Gaps (issue 26; docs/howto/gaps.md). A NaN in a beatnote dataset is a missing sample of that beatnote; the root
dataset ``mask`` (this toolkit's convention, which a LISA Instrument file may carry: uint8 or boolean, shape
(size,), 1 valid, 0 missing) marks samples missing in every beatnote. The measured pseudo-ranges carry no gaps
(they are the delays; a file whose ranging is interrupted is processed with ``--orbit``). Every stage (the
intermediary variables, the combination, the clock correction) loses the samples whose stencils touch a gap.

The beatnote sign. The inter-spacecraft carrier beatnote is distant minus local laser, the distant one
received through the moving link, so in units of the central frequency

    y_ij(t) = sci_carrier_fluctuations_ij(t) / central_freq ~ (1 - Ldot) C_j(t - L) - C_i(t),

the design notes' physical model (the processor's ``doppler=True``).

One laser per satellite. The project's combinations assume one laser per satellite, C_i. A run whose two
lasers per satellite are locked to each other (e.g. the default locking ``N1-12``) with the reference-
interferometer noises off has zero reference fluctuations: the inter-spacecraft beatnotes are then the
one-way measurements of the three-laser model, which :meth:`InstrumentMeasurements.one_way` returns (and it
refuses files where they are not, naming the largest reference fluctuation).
"""

import math
import os

import numpy as np

from orbits.base import validate
from orbits.base.errors import InputError
from orbits.links import LINK_OF_LISA, LISA_INDEX, LISA_LINK_ORDER
from tdialgebra.evaluation.timedomain.intervar import IntervarStage
from tdialgebra.evaluation.timedomain.process import Processor
from tdialgebra.io.filecheck import check_instrument_file, check_instrument_measurements
from tdialgebra.io.hdf5 import open_hdf5

KINDS = ("sci", "tmi", "ref")
BANDS = ("carrier", "usb")
PARTS = ("fluctuations", "offsets")
#: clock parameters of the metadata; any non-zero value makes the stamps (SCET) deviate from TPS
CLOCK_KEYS = ("clock_asds", "clock_offsets", "clock_freqoffsets", "clock_freqlindrifts", "clock_freqquaddrifts")
#: Lagrange order of the pseudo-range interpolation (PyTDI's default ``build(order=5)`` for its delays)
DELAY_ORDER = 5
DELAY_SOURCES = ("mprs", "orbit")


def _dataset_group(f, kind, band="carrier", part="fluctuations"):
    for group in (f"debug/{kind}_{band}_{part}", f"{kind}_{band}_{part}"):
        if group in f:
            return group
    return None


def _any_nonzero(value):
    if isinstance(value, dict):
        return any(_any_nonzero(v) for v in value.values())
    try:
        return float(value) != 0.0
    except (TypeError, ValueError):
        return value is not None


try:
    import numba as _numba

    _njit = _numba.njit(cache=True, nogil=True, fastmath=False)
except ImportError:  # pragma: no cover
    def _njit(f):
        return f


@_njit
def _lagrange_at(values, t, t0, dt, half, den, out):
    """out[i] = the centred Lagrange interpolant of ``values`` (sample k at t0 + k dt) at t[i]: nodes
    floor(u) - half .. floor(u) + half + 1 (u = (t - t0) / dt), clipped to the array at its ends; weights
    prod_{k != m} (e - k) / (m - k) with e = u - first node (a node returns its value exactly)."""
    n = values.size
    npt = den.size
    for i in range(t.size):
        out[i] = _lagrange_one(values, (t[i] - t0) / dt, n, npt, half, den)


@_njit
def _lagrange_one(values, u, n, npt, half, den):
    """The interpolant at fractional sample u (the stencil clipped to the array near its ends); outside the
    samples (u < 0 or u > n - 1) the straight line through the two edge samples (bounded slopes, so an
    advancement's fixed-point iteration still contracts there; those outputs are outside the valid span)."""
    if u < 0.0:
        return values[0] + (values[1] - values[0]) * u
    if u > n - 1:
        return values[n - 1] + (values[n - 1] - values[n - 2]) * (u - (n - 1))
    start = int(np.floor(u)) - half
    if start < 0:
        start = 0
    elif start > n - npt:
        start = n - npt
    e = u - start
    acc = 0.0
    for m in range(npt):
        w = den[m]
        for k in range(npt):
            if k != m:
                w *= e - k
        acc += w * values[start + m]
    return acc


@_njit
def _delay_step(values, rates, t, off, fac, t0, dt, half, den, doppler, off_out, fac_out):
    """One delay of a word at every sample, fused: with tau = t + off, ``off_out = off - L(tau)`` and (with
    ``doppler``) ``fac_out = fac (1 - Ldot(tau))``, L and Ldot the Lagrange interpolants of ``values`` and
    ``rates`` (:func:`_lagrange_at`, the same weights for both)."""
    n = values.size
    npt = den.size
    for i in range(t.size):
        u = (t[i] + off[i] - t0) / dt
        if u < 0.0 or u > n - 1:  # outside the samples: the edge lines (_lagrange_one)
            off_out[i] = off[i] - _lagrange_one(values, u, n, npt, half, den)
            fac_out[i] = fac[i] * (1.0 - _lagrange_one(rates, u, n, npt, half, den)) if doppler else fac[i]
            continue
        start = int(np.floor(u)) - half
        if start < 0:
            start = 0
        elif start > n - npt:
            start = n - npt
        e = u - start
        a = 0.0
        b = 0.0
        for m in range(npt):
            w = den[m]
            for k in range(npt):
                if k != m:
                    w *= e - k
            a += w * values[start + m]
            if doppler:
                b += w * rates[start + m]
        off_out[i] = off[i] - a
        fac_out[i] = fac[i] * (1.0 - b) if doppler else fac[i]


class SampledDelays:
    """Light-time provider from delays sampled on a uniform axis (LISA Instrument's ``mprs``).

    ``t0`` [s] the time sample 0 represents, ``dt`` [s], ``series``: link -> delays [s]. L(link, t) is the
    centred Lagrange interpolant of order :data:`DELAY_ORDER` (the stencil of
    :mod:`tdialgebra.evaluation.timedomain.lagrange`: nodes floor(u) - 2 .. floor(u) + 3; exact at the
    samples), PyTDI's interpolation of its delays at nested times (``pytdi.core.LISATDICombination.
    build_shifts``); Ldot(link, t) the same interpolant of the centred finite differences
    (``numpy.gradient``, PyTDI's ``Data.compute_delay_derivatives``). Beyond the stencils' reach the straight
    line through the two edge samples (those outputs are outside the valid span).
    ``per_sample``: the delays carry noise (ranging noise, the clocks' jitter), so a processor must evaluate its
    event offsets at every sample, not interpolate them between nodes (:func:`processor`).
    """

    def __init__(self, t0, dt, series, order=DELAY_ORDER, per_sample=True):
        self.t0, self.dt = float(t0), float(dt)
        self._L = {link: np.ascontiguousarray(series[link], dtype=float) for link in series}
        sizes = {v.size for v in self._L.values()}
        if len(sizes) != 1:
            raise InputError(f"delay series differ in length: {sorted(sizes)}")
        self.n = sizes.pop()
        self.order = int(order)
        if self.n < self.order + 1:
            raise InputError(f"{self.n} delay samples; at least {self.order + 1} are needed")
        self._Ld = {link: np.gradient(v, self.dt) for link, v in self._L.items()}
        half = (self.order - 1) // 2
        self.span = (self.t0 + half * self.dt, self.t0 + (self.n - 2 - half) * self.dt)
        self.per_sample = bool(per_sample)
        npt = self.order + 1
        self._den = np.array([1.0 / math.prod(m - k for k in range(npt) if k != m) for m in range(npt)])

    def _interp(self, values, t):
        t = np.asarray(t, dtype=float)
        out = np.empty(t.size)
        _lagrange_at(values, np.ascontiguousarray(t.ravel()), self.t0, self.dt, (self.order - 1) // 2, self._den, out)
        return out.reshape(t.shape)

    def L(self, link, t):
        return self._interp(self._L[link], t)

    def delay_step(self, link, t, off, fac, doppler=True):
        """(off - L(t + off), fac (1 - Ldot(t + off))) in one pass (1-D float arrays)."""
        o, f = np.empty(t.size), np.empty(t.size)
        _delay_step(self._L[link], self._Ld[link], t, off, fac, self.t0, self.dt, (self.order - 1) // 2, self._den,
                    bool(doppler), o, f)
        return o, f

    def Ldot(self, link, t):
        return self._interp(self._Ld[link], t)

    def samples(self, link):
        """The stored delays [s] of ``link`` on the axis t0 + dt k."""
        return self._L[link]


class InstrumentMeasurements:
    """The contents of a LISA Instrument measurement file (see the module docstring).

    ``t0`` [s] (the first sample's stamp), ``dt`` [s], ``fs`` [Hz], ``size``, ``central_freq`` [Hz],
    ``group_delay`` [s] (the anti-aliasing filter's), ``axis_t0`` [s] (= t0 - group_delay, the time sample 0
    represents), ``time_frame`` (of the stamps and the axis: "SCET" when the clocks deviate, else
    ``orbit_time_frame``), ``orbit_time_frame`` ("TCB" or "TPS", of the orbit dataset the run read), ``clocks``
    (True if the stamps are clock times that deviate from TPS), ``metadata`` (dict), ``version``;
    :meth:`measurement` [Hz] of every kind, band and part; :meth:`fluctuations`, :meth:`fractional`,
    :meth:`mprs` [s], :meth:`delays` (the provider on the axis), :meth:`times` and :meth:`axis_times` [s].
    Datasets are read when first asked for (one day of every measurement at 4 Hz is ~0.3 GB).
    """

    def __init__(self, path):

        f = open_hdf5(path, "measurement file", kind="an HDF5 measurement file")
        with f:
            if "metadata_json" not in f.attrs:
                raise InputError(f"{path!r} is not a LISA Instrument 2.x measurement file (no metadata_json attribute)")
            self.checked = check_instrument_file(f, str(path))  # issue 19: validated by content before use
            check_instrument_measurements(f, str(path), self.checked)  # sidebands, offsets, mprs too
            # issue 27: the metadata decoded once, every field used checked and cross-checked
            # (tdialgebra.io.instrument_metadata): no repeated key, dt against fs and the physics sampling,
            # the filter's group delay against its coefficients, modulation frequencies and clocks in range
            self.metadata = self.checked["metadata"]
            self.version = self.checked["version"]
            self.t0, self.dt = self.checked["t0"], self.checked["dt"]
            self.size, self.central_freq = int(self.checked["size"]), self.checked["central_freq"]
            self._groups = {}
            for kind in KINDS:
                for band in BANDS:
                    for part in PARTS:
                        group = _dataset_group(f, kind, band, part)
                        if group is not None:
                            self._check_grid(f, group, path)
                            self._groups[(kind, band, part)] = group
            if "mprs" in f:
                self._check_grid(f, "mprs", path)
                self._groups["mprs"] = "mprs"
        if ("sci", "carrier", "fluctuations") not in self._groups:
            raise InputError(f"{path!r} has no sci_carrier_fluctuations datasets")
        self.path = str(path)
        self.fs = 1.0 / self.dt
        md = self.metadata
        self.group_delay = self.checked["group_delay"]
        self.axis_t0 = self.t0 - self.group_delay
        self.orbit_dataset = md.get("orbit_dataset")
        self.clocks = any(_any_nonzero(md.get(k, 0.0)) for k in CLOCK_KEYS)
        # issue 27: the frame of the stamps. With the clocks at TPS the stamps are TPS, which is the orbit's TCB
        # when the run read tcb/ltt; with clock deviations they are each satellite's clock time (SCET), whatever
        # frame the orbit was read in (orbit_time_frame).
        self.orbit_time_frame = "TCB" if self.orbit_dataset == "tcb/ltt" else "TPS"
        self.time_frame = "SCET" if self.clocks else self.orbit_time_frame
        # the interface of tdialgebra.io.hdf5.MeasurementFile, so the time-domain commands read either file
        self.n = self.size
        self.model = "physical"  # LISA Instrument's beatnotes carry the Doppler factor
        self.attrs = {"source": "lisainstrument", "version": self.version, "lock_config": md.get("lock_config"),
                      "laser": _any_nonzero(md.get("laser_asds")), "tm": _any_nonzero(md.get("testmass_asds")),
                      "oms": _any_nonzero(md.get("oms_sci_carrier_asds")), "t0": self.t0, "fs": self.fs,
                      "n": self.n, "model": self.model, "orbit_file": md.get("orbit_file"),
                      "group_delay_s": self.group_delay, "axis_t0": self.axis_t0, "time_frame": self.time_frame,
                      "clocks": self.clocks}
        self._cache = {}
        self._one_way = None

    def _check_grid(self, f, group, path):
        for index in LISA_LINK_ORDER:
            name = f"{group}/{index}"
            if name not in f:
                raise InputError(f"{path!r}: {name} is missing (a LISA Instrument file has all six MOSAs)")
            ds = f[name]
            start = int(ds.attrs.get("index_start", 0))
            stop = int(ds.attrs.get("index_stop", self.size))
            if (start, stop) != (0, self.size):
                raise InputError(f"{path!r}: {name} covers samples [{start}, {stop}), "
                                 f"not the regular grid [0, {self.size})")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self):
        """Nothing to close: each dataset is read whole when first asked for, and the file closed."""

    def _read_group(self, key):
        if key not in self._cache:
            group = self._groups[key]
            series = {}
            import h5py

            with h5py.File(self.path, "r") as f:
                for index in LISA_LINK_ORDER:
                    values = np.asarray(f[f"{group}/{index}"][()], dtype=float)
                    series[LINK_OF_LISA[index]] = np.full(self.size, float(values)) if values.ndim == 0 else values
            mask = self.checked.get("mask")
            if mask is not None and key != "mprs" and not mask.all():  # issue 26: the mask's gaps, NaN in every beatnote
                series = {link: np.where(mask, y, np.nan) for link, y in series.items()}
            self._cache[key] = series
        return self._cache[key]

    def has(self, kind, band="carrier", part="fluctuations"):
        """True if the file holds ``<kind>_<band>_<part>`` (kind sci/tmi/ref, band carrier/usb)."""
        return (kind, band, part) in self._groups

    def measurement(self, kind, band="carrier", part="fluctuations"):
        """Beatnote frequencies [Hz] of ``kind`` (sci, tmi, ref), ``band`` (carrier, usb) and ``part``
        (fluctuations, offsets, or total = their sum) by project link, as the file stores them."""
        if part == "total":
            a, b = self.measurement(kind, band, "fluctuations"), self.measurement(kind, band, "offsets")
            return {link: a[link] + b[link] for link in a}
        if kind not in KINDS or band not in BANDS or part not in PARTS:
            raise InputError(f"no measurement {kind}_{band}_{part}: kinds {', '.join(KINDS)}, bands "
                             f"{', '.join(BANDS)}, parts {', '.join(PARTS)} or total")
        if (kind, band, part) not in self._groups:
            present = sorted("_".join(k) for k in self._groups if k != "mprs")
            raise InputError(f"no {kind}_{band}_{part} in {self.path!r}; present: {', '.join(present)}")
        return dict(self._read_group((kind, band, part)))

    def pytdi_measurements(self):
        """The measurement dictionary of ``pytdi.Data.from_instrument`` (fluctuations [Hz]): ``sci_ij``,
        ``ref_ij``, ``tmi_ij``, ``sci_sb_ij``, ``ref_sb_ij`` by LISA index ij."""
        names = {"sci": ("sci", "carrier"), "ref": ("ref", "carrier"), "tmi": ("tmi", "carrier"),
                 "sci_sb": ("sci", "usb"), "ref_sb": ("ref", "usb")}
        out = {}
        for name, (kind, band) in names.items():
            if not self.has(kind, band):
                continue
            for link, v in self.measurement(kind, band).items():
                out[f"{name}_{LISA_INDEX[link]}"] = v
        return out

    def fluctuations(self, kind="sci"):
        """Carrier beatnote frequency fluctuations [Hz] of ``kind`` (sci, tmi, ref) by project link."""
        if kind not in KINDS or not self.has(kind):
            present = ", ".join(k for k in KINDS if self.has(k))
            raise InputError(f"no {kind}_carrier_fluctuations in {self.path!r}; present: {present}")
        return self.measurement(kind)

    def fractional(self, kind="sci"):
        """The same in units of the central frequency [1] (fractional frequency)."""
        return {link: v / self.central_freq for link, v in self.fluctuations(kind).items()}

    def mprs(self):
        """Measured pseudo-ranges [s] by project link (link l: received at its receiver, LISA's ``mprs_ij``)."""
        if "mprs" not in self._groups:
            raise InputError(f"{self.path!r} has no mprs datasets (measured pseudo-ranges); give the orbit file")
        return dict(self._read_group("mprs"))

    def times(self):
        """The samples' stamps [s]: t0 + k dt (each satellite's clock; the file's frame, module docstring)."""
        return self.t0 + self.dt * np.arange(self.size)

    def axis_times(self):
        """The times the samples represent [s]: the stamps minus the anti-aliasing group delay."""
        return self.axis_t0 + self.dt * np.arange(self.size)

    def stored_arms(self):
        """The light-time provider a processor uses on :attr:`axis_t0` by default (:meth:`delays`)."""
        return self.delays()[0]

    def delays(self, source=None, orbit=None):
        """``(provider, description)``: the delays on the data's time axis (module docstring).

        source : "mprs" (the file's measured pseudo-ranges, :class:`SampledDelays` on the axis), "orbit"
        (``orbit``, default the run's ``orbit_file``, read in the run's ``orbit_dataset``, its time the
        axis's), or None: "orbit" if ``orbit`` is given, else "mprs" if the file has them, else "orbit".
        description : a dict for output attributes (``delay_source``, ``delay_detail``).
        """
        if source is None:
            source = "orbit" if orbit else ("mprs" if "mprs" in self._groups else "orbit")
        if source not in DELAY_SOURCES:
            raise InputError(f"delay source {source!r}; allowed: {', '.join(DELAY_SOURCES)}")
        md = self.metadata
        if source == "mprs":
            if md.get("prn_ambiguity"):
                raise InputError(f"{self.path!r}: its mprs are ambiguous modulo the PRN length "
                                 f"({md['prn_ambiguity']} m); give the orbit file the run used")
            # mprs carry the ranging noise and the clocks' jitter (SCET differences): then the event offsets are
            # evaluated at every sample (node interpolation would low-pass the noise the samples were taken with)
            noisy = [name for name, keys in (("ranging", ("ranging_asds",)), ("clock", ("clock_asds",)))
                     if any(_any_nonzero(md.get(k, 0.0)) for k in keys)]
            provider = SampledDelays(self.axis_t0, self.dt, self.mprs(), per_sample=bool(noisy))
            detail = (f"the file's mprs, sample k at t0 + k dt - {self.group_delay:g} s, Lagrange order "
                      f"{DELAY_ORDER}" + (f" (with {' and '.join(noisy)} noise: offsets at every sample)" if noisy else ""))
            return provider, {"delay_source": "mprs", "delay_detail": detail}
        from tdialgebra.io.lisaorbits import is_lisaorbits_file, load_lisaorbits
        from tdialgebra.io.orbitfile import load_provider

        path = orbit or md.get("orbit_file")
        if not path:
            raise InputError(f"{self.path!r} names no orbit file (static arms?) and "
                             + ("has no mprs" if "mprs" not in self._groups else "the orbit was asked for")
                             + ": give the orbit file the simulation used")
        if not os.path.isfile(path):
            raise InputError(f"orbit file {path!r} (named by {self.path!r}) does not exist; give --orbit")
        if self.clocks:
            raise InputError(f"{self.path!r}: its clocks deviate from TPS ({_clock_summary(md)}), so the samples "
                             "are stamped in clock time and an orbit's light times are not the delays they need; "
                             "use the file's mprs (omit --orbit)")
        dataset = self.orbit_dataset if self.orbit_dataset in ("tcb/ltt", "tps/ppr") else "tcb/ltt"
        provider = load_lisaorbits(path, dataset=dataset) if is_lisaorbits_file(path) else load_provider(path)
        detail = (f"orbit {path} ({dataset if is_lisaorbits_file(path) else 'its light times'}) at t0 + k dt - "
                  f"{self.group_delay:g} s")
        return provider, {"delay_source": "orbit", "delay_detail": detail}

    def one_laser_per_satellite(self):
        """True if the reference and test-mass beatnotes do not fluctuate (or are absent): the science
        beatnotes are then the three-laser one-way measurements themselves (module docstring)."""
        sci = self.measurement("sci")
        for kind in ("ref", "tmi"):
            if not self.has(kind):
                continue
            for link, v in self.measurement(kind).items():
                # a fluctuation, or a missing sample where the science beatnote is known: not confirmed one laser
                if np.any((v != 0.0) & ~np.isnan(v)) or np.any(np.isnan(v) & ~np.isnan(sci[link])):
                    return False
        return True

    def one_way(self, tolerance=0.0):
        """The science beatnotes as one-way measurements y [fractional frequency] by project link, for one
        laser per satellite.

        Raises :class:`InputError` if any reference beatnote fluctuates by more than ``tolerance`` [Hz]:
        the satellite's two lasers differ and the intermediary variables are needed (:func:`prepare`).
        """
        if self.has("ref"):
            ref, sci = self.measurement("ref"), self.measurement("sci")
            unknown = [LISA_INDEX[link] for link, v in ref.items() if np.any(np.isnan(v) & ~np.isnan(sci[link]))]
            if unknown:
                raise InputError(f"{self.path!r}: reference beatnotes ref_{unknown[0]} missing (NaN) where the science "
                                 "beatnotes are not: one laser per satellite cannot be confirmed there; form the "
                                 "intermediary variables (tdialgebra.io.lisainstrument.prepare; tqtdi tdi does)")
            worst = max(float(np.max(np.abs(np.nan_to_num(v)))) for v in ref.values())
            if worst > tolerance:
                raise InputError(
                    f"{self.path!r}: reference beatnotes fluctuate by up to {worst:.3g} Hz (> {tolerance:g} Hz): "
                    "the two lasers of a satellite differ; form the intermediary variables first "
                    "(tdialgebra.io.lisainstrument.prepare, tqtdi tdi does)")
        return self.fractional("sci")

    def read(self, w0, w1, links=None):
        """The processor's input y[w0:w1] [fractional frequency] of ``links`` (default: all six): the
        intermediary variables eta on the default delays when the file has two lasers per satellite
        (:func:`prepare`), else the science beatnotes."""
        if self._one_way is None:
            self._one_way = prepare(self, self.delays()[0], clock=False).y
        names = self._one_way if links is None else links
        return {link: self._one_way[link][int(w0):int(w1)] for link in names}

    def has_clock_noise(self):
        """True if the clocks deviate from TPS and the sideband beatnotes (which measure them) are present."""
        return self.clocks and self.has("sci", "usb") and self.has("ref", "usb")

    def axis_attrs(self, description):
        """Output attributes stating the time axis and the delays used (``description`` from :meth:`delays`);
        ``time_attributes`` says what each time attribute of the output is (issue 27)."""
        frame = (f"SCET: each satellite's clock time, deviating from TPS (the orbit was read in {self.orbit_time_frame})"
                 if self.clocks else self.orbit_time_frame)
        return {"time_axis": f"sample k represents axis_t0 + k/fs = t0 + k/fs - {self.group_delay:g} s (the stamps "
                             "minus LISA Instrument's anti-aliasing group delay)",
                "group_delay_s": self.group_delay, "axis_t0": self.axis_t0, "time_frame": self.time_frame,
                "orbit_time_frame": self.orbit_time_frame, "clock_time": self.clocks,
                "time_attributes": (
                    "t0 [s]: the stamp of sample 0 (the data file's t0), not the time it represents; "
                    "axis_t0 [s]: the time sample 0 represents, t0 - group_delay_s; "
                    "valid_lo, valid_hi: the valid samples [lo, hi), at axis_t0 + k/fs; "
                    f"time_frame: the frame of the stamps and of the axis, {frame}; "
                    "orbit_time_frame: the frame of the orbit dataset the simulation read (tcb/ltt: TCB, tps/ppr: TPS); "
                    "clock_time: True if the stamps are clock times deviating from TPS (then time_frame is SCET)"),
                **description}


def _clock_summary(md):
    parts = []
    for key in CLOCK_KEYS:
        if _any_nonzero(md.get(key, 0.0)):
            parts.append(key)
    return ", ".join(parts) + " non-zero"


class InstrumentProcessor(Processor):
    """The :class:`Processor` on a LISA Instrument file's axis.

    ``per_sample``: event offsets evaluated by the plan at every sample (:meth:`Processor.exact_shifts`),
    for delays that carry noise (the mprs of a run with ranging noise: interpolating them between the 4-s
    nodes would low-pass the noise the instrument's delays have; PyTDI reads them at every sample).
    ``input_valid``: the samples [a, b) of the input that are defined (the intermediary variables lose their
    own delay at the start); the valid output span shrinks by as much.
    """

    def __init__(self, compiled, t0, fs, provider, n, order=31, doppler=True, per_sample=False, input_valid=None):
        self.per_sample = bool(per_sample)
        self.input_valid = (0, int(n)) if input_valid is None else (int(input_valid[0]), int(input_valid[1]))
        super().__init__(compiled, t0, fs, provider, n, order=order, doppler=doppler)

    def _probe(self):
        super()._probe()
        a, b = self.input_valid
        lo, hi = self.valid
        lo, hi = lo + a, hi - (self.n - b)
        self.valid = (min(lo, self.n), max(min(lo, self.n), hi))

    def _node_block(self, b):
        """(shifts, factors) of *every* event at the nodes of block b (the parent keeps the terms' reception
        events only; the combination in beatnotes also reads the emission events)."""
        from tdialgebra.evaluation.timedomain.process import NODE_BLOCK

        if b in self._blocks:
            return self._blocks[b]
        g = np.arange(b * NODE_BLOCK, min((b + 1) * NODE_BLOCK, self.gmax + 1), dtype=np.int64)
        t = self.t0 + np.minimum(g * self.node_step, self.n - 1).astype(float) / self.fs
        _, off = self.compiled.evaluate(self.provider, t, return_events=True, offsets=True)
        shifts = np.ascontiguousarray(off * self.fs)
        factors = np.ascontiguousarray(self._event_derivatives(t, off)) if self.doppler else None
        if len(self._blocks) > 16:
            self._blocks.clear()
        self._blocks[b] = (shifts, factors)
        return shifts, factors

    def event_shifts(self, i0, i1):
        """(shifts [events, i1 - i0] in samples, Doppler factors d tau_e / dt or None) of every event of the
        plan at global samples [i0, i1): exact at every sample with ``per_sample``, else interpolated from
        the node grid (:meth:`Processor.shifts`). The last chunk's are kept (the clock correction asks again)."""
        key = (int(i0), int(i1))
        if getattr(self, "_last", (None,))[0] != key:
            if self.per_sample:
                t = self.times(i0, i1)
                _, off = self.compiled.evaluate(self.provider, t, return_events=True, offsets=True)
                value = (off * self.fs, self._event_derivatives(t, off) if self.doppler else None)
            else:
                value = super().shifts(i0, i1)
            self._last = (key, value)
        return self._last[1]

    def shifts(self, i0, i1):
        s, f = self.event_shifts(i0, i1)
        recv = [r for _, _, r in self.terms]
        return np.ascontiguousarray(s[recv]), (None if f is None else np.ascontiguousarray(f[recv]))


class InstrumentStage(IntervarStage):
    """:class:`IntervarStage` (the intermediary variables' kernel) with the per-sample option of
    :class:`InstrumentProcessor`."""

    def __init__(self, sums, t0, fs, provider, n, order=31, doppler=True, per_sample=False):
        self.per_sample = bool(per_sample)
        super().__init__(sums, t0, fs, provider, n, order=order, doppler=doppler)

    def _step(self, link, t, o, f):
        """One delay step, by the provider's fused ``delay_step`` when it has one (the prefix cache of
        :meth:`.IntervarStage._offsets` evaluates each prefix once)."""
        fused = getattr(self.provider, "delay_step", None)
        if fused is not None:
            return fused(link, t, o, f, self.doppler)
        return super()._step(link, t, o, f)

    def shifts(self, i0, i1):
        if not self.per_sample:
            return super().shifts(i0, i1)
        off, fac = self._offsets(self.times(i0, i1))
        return np.ascontiguousarray(off * self.fs), fac


def processor(compiled, data, provider, order=31, doppler=True, input_valid=None):
    """The time-domain processor for ``data`` (an :class:`InstrumentMeasurements`) on its axis (``axis_t0``),
    per sample when ``provider.per_sample`` (:class:`InstrumentProcessor`)."""
    return InstrumentProcessor(compiled, data.axis_t0, data.fs, provider, data.n, order=order, doppler=doppler,
                               per_sample=getattr(provider, "per_sample", False), input_valid=input_valid)


class Prepared:
    """A file's measurements reduced to the processor's input: ``y`` {link: fractional frequency, n samples,
    NaN outside ``valid``}, ``valid`` (a, b), and for the clock correction ``r`` {link: [1]} and the weights
    ``b``, ``c`` {link: Hz, float or series} (None without it); ``attrs``: what was applied."""

    def __init__(self, y, valid, r=None, b=None, c=None, attrs=None):
        self.y, self.valid, self.r, self.b, self.c = y, valid, r, b, c
        self.attrs = attrs or {}


def prepare(data, provider, order=31, clock=None, reduction=True, chunk=1 << 18, eta=True):
    """Reduce ``data``'s beatnotes to the three-laser one-way measurements (and the clock correction's inputs).

    One laser per satellite (:meth:`InstrumentMeasurements.one_laser_per_satellite`): y = sci / central_freq.
    Otherwise y = eta (:mod:`tdialgebra.algebra.intervar`: xi and eta of the sci, ref and tmi carrier
    beatnotes, PyTDI's ``ETA_SET``), evaluated on the axis with ``provider``'s delays
    (:class:`InstrumentStage`). ``clock``: also the clock-correction inputs (Hartwig & Bayle 2021; r_ij from
    the sidebands, :func:`tdialgebra.algebra.clock.clock_differences` with the file's ``modulation_freqs``,
    ``reduction`` of the right-sided modulation noise, and the coupling weights of the carrier offsets,
    :func:`tdialgebra.evaluation.timedomain.clock.coupling_series`); None: when the file has clock noise
    (:meth:`InstrumentMeasurements.has_clock_noise`). ``eta=False``: only the clock-correction inputs (y None).
    """
    from tdialgebra.algebra.clock import clock_differences
    from tdialgebra.algebra.intervar import eta_by_link
    from tdialgebra.evaluation.timedomain.clock import coupling_series

    clock = data.has_clock_noise() if clock is None else bool(clock)
    per_sample = getattr(provider, "per_sample", False)
    if clock and not data.has_clock_noise():
        raise InputError(f"{data.path!r}: no clock correction possible: "
                         + ("its clocks do not deviate from TPS" if not data.clocks else
                            "it lacks the sideband beatnotes (sci_usb, ref_usb) that measure the clocks"))
    if data.one_laser_per_satellite() and not clock:
        return Prepared(data.fractional("sci"), (0, data.n),
                        attrs={"intermediary": "none (reference and test-mass beatnotes zero: one laser per "
                                               "satellite, y = sci / central_freq)", "clock_correction": "none"})
    if not eta and not clock:
        return Prepared(None, (0, data.n), attrs={"clock_correction": "none"})
    sums = {("eta", link): s for link, s in eta_by_link().items()} if eta else {}
    if clock:
        md = data.metadata
        sums.update({("r", link): s for link, s in clock_differences(md.get("modulation_freqs"), reduction).items()})
    stage = InstrumentStage(sums, data.axis_t0, data.fs, provider, data.n, order=order, doppler=True,
                            per_sample=per_sample)
    beat = data.pytdi_measurements()
    missing = [k for k in stage.inputs if k not in beat]
    if missing:
        raise InputError(f"{data.path!r} lacks {', '.join(sorted(missing))} (the intermediary variables"
                         + (" and the clock correction" if clock else "") + " need them)")
    values = stage.run(lambda w0, w1: {k: beat[k][w0:w1] for k in stage.inputs}, chunk=chunk)
    scale = 1.0 / data.central_freq
    y = {link: values[("eta", link)] * scale for link in LINK_OF_LISA.values()} if eta else None
    attrs = {"intermediary": "eta (xi and eta of the sci, ref and tmi carrier beatnotes; Otto 2015, PyTDI ETA_SET)",
             "clock_correction": "none"}
    r = b = c = None
    if clock:
        r = {link: values[("r", link)] for link in LINK_OF_LISA.values()}
        offsets = {kind: {LISA_INDEX[link]: v for link, v in data.measurement(kind, "carrier", "offsets").items()}
                   for kind in ("sci", "ref", "tmi") if data.has(kind, "carrier", "offsets")}
        b, c = coupling_series(offsets)
        attrs["clock_correction"] = ("sideband (Hartwig & Bayle 2021, PRD 103, 123027), modulation reduction "
                                     + ("on" if reduction else "off"))
    return Prepared(y, stage.valid, r, b, c, attrs)


def eta_parts(data):
    """{link: (x0, x1)} [Hz]: eta of the MOSA receiving each link split by word, eta_l = x0 + D_l x1, each part a
    linear combination of the file's carrier beatnotes (:func:`tdialgebra.algebra.intervar.eta_by_link`; its
    words are () and the link's own delay only)."""
    from tdialgebra.algebra.intervar import eta_by_link

    beat = data.pytdi_measurements()
    parts = {}
    for link, total in eta_by_link().items():
        x = {(): None, ((link, 1),): None}
        for coeff, word, label in total:
            word = tuple(word)
            if word not in x:
                raise InputError(f"eta of link {link} holds the word {word}; expected () or D_{link}")
            if label not in beat:
                raise InputError(f"{data.path!r} lacks {label} (the intermediary variables need it)")
            v = float(coeff) * beat[label]
            x[word] = v if x[word] is None else x[word] + v
        zero = np.zeros(data.n)
        parts[link] = tuple(zero if x[w] is None else x[w] for w in ((), ((link, 1),)))
    return parts


def sum_composed(steps, window, w0, shifts, factors, i0, i1, order):
    """sum_k s_k (F_recv x0_l(recv) + F_emit x1_l(emit)) for output samples [i0, i1): the loop's steps (link l,
    sign s_k), ``window(l, j)`` the window from sample ``w0`` of the beatnote combination read at the step's
    reception (j = 0) or emission (j = 1) event, the events' ``shifts`` and Doppler ``factors`` (or None). The
    one summation of :class:`Pipeline` and of the chunk tasks (:mod:`tdialgebra.io.instrumentchunks`), so both
    give the same bits."""
    from tdialgebra.evaluation.timedomain.lagrange import shifted_window

    out = np.zeros(i1 - i0)
    for k, (link, sign) in enumerate(steps):
        recv, emit = (k + 1, k) if sign > 0 else (k, k + 1)
        for j, e in enumerate((recv, emit)):
            v = shifted_window(window(link, j), w0, shifts[e], i0, order)
            if factors is not None:
                v *= factors[e]
            if sign > 0:
                out += v
            else:
                out -= v
    return out


class Pipeline:
    """One combination on one LISA Instrument file: the intermediary variables, the combination, the clock
    correction, on the file's axis with the given delays.

    One laser per satellite (reference and test-mass beatnotes zero): the processor on sci / central_freq.
    Two lasers per satellite: the combination with eta composed in (PyTDI's ``combination @ ETA_SET``), for
    any loop: eta of link l is ``x0_l + D_l x1_l`` (:func:`eta_parts`), and ``D_l`` applied at a step's
    reception event lands on the step's emission event (the light-time equation both ways), so each term reads
    x0 at its reception event and x1 at its emission event, with the events' Doppler factors, and every
    beatnote is interpolated once at its total delay. (Forming eta first and interpolating it again at the
    events differs in band by ~1e-5 of the output on LISA Instrument's default noise, as PyTDI's own two
    ways do: an already-interpolated series, whose fractional shifts jitter with the ranging noise.)

    The clock correction (:class:`tdialgebra.evaluation.timedomain.clock.ClockCorrection`) runs on the
    processor's events. ``run(write=None, chunk, progress)`` streams the output [fractional frequency], NaN
    outside ``valid``; ``attrs`` states the axis, the delays and the corrections.
    """

    def __init__(self, data, compiled, provider=None, described=None, order=31, clock=None, reduction=True,
                 doppler=True):
        from tdialgebra.evaluation.timedomain.clock import ClockCorrection

        if provider is None:
            provider, described = data.delays()
        self.data = data
        self.order = order
        self.parts = None if data.one_laser_per_satellite() else eta_parts(data)
        self.prepared = prepare(data, provider, order=order, clock=clock, reduction=reduction, eta=False)
        self.proc = processor(compiled, data, provider, order=order, doppler=doppler, input_valid=self.prepared.valid)
        self.links = self.proc.links
        self.proc.reads_all_events = self.parts is not None  # eta composed in: emission events read (gap reach)
        self.correction = ClockCorrection(self.proc) if self.prepared.r is not None else None
        self.valid = self.proc.valid
        attrs = dict(self.prepared.attrs)
        if self.parts is not None:
            attrs["intermediary"] = ("eta composed into the combination: each term's eta read as its undelayed "
                                     "beatnotes at the reception event and its delayed ones at the emission event "
                                     "(Otto 2015; PyTDI's combination @ ETA_SET)")
        self.attrs = {**data.axis_attrs(described or {}), **attrs}

    def _composed(self, i0, i1):
        """The combination on the beatnotes (eta composed in) for output samples [i0, i1) [Hz]:
        sum_k s_k (F_recv x0_l(recv) + F_emit x1_l(emit)) over the loop's steps (link l, sign s_k), the
        events and factors the processor's own (:meth:`InstrumentProcessor.event_shifts`)."""
        p = self.proc
        w0, w1 = p.window(i0, i1)
        shifts, factors = p.event_shifts(i0, i1)
        return sum_composed(p.compiled.steps, lambda link, j: self.parts[link][j][w0:w1], w0, shifts, factors,
                            i0, i1, self.order)

    def chunk(self, i0, i1):
        """(output [i0, i1) with the correction subtracted, the correction or None) [fractional frequency]."""
        p = self.proc
        if self.parts is None:
            y = self.prepared.y
            w0, w1 = p.window(i0, i1)
            out = p.chunk({link: y[link][w0:w1] for link in p.links}, w0, i0, i1)
        else:
            out = self._composed(i0, i1) / self.data.central_freq
        corr = None
        if self.correction is not None:
            pr = self.prepared
            w0, w1 = p.window(i0, i1)

            def win(table):
                return {link: (x if np.ndim(x) == 0 else x[w0:w1]) for link, x in table.items()}

            corr = self.correction.chunk(win(pr.r), win(pr.b), win(pr.c), w0, i0, i1) / self.data.central_freq
            out = out - corr
        lo, hi = self.valid
        idx = np.arange(i0, i1)
        out[(idx < lo) | (idx >= hi)] = np.nan
        return out, corr

    def run(self, write=None, chunk=1 << 18, progress=None, correction=False):
        """Stream over chunks; returns the output (and the correction if ``correction``) when ``write`` is None."""
        parts, corrs = [], []
        n = self.proc.n
        for i0 in range(0, n, int(chunk)):
            i1 = min(i0 + int(chunk), n)
            out, corr = self.chunk(i0, i1)
            if write is None:
                parts.append(out)
                corrs.append(corr)
            else:
                write(i0, out)
            if progress is not None:
                progress.update(i1 - i0)
        if write is not None:
            return None
        out = np.concatenate(parts) if parts else np.zeros(0)
        if correction:
            return out, (None if self.correction is None else np.concatenate(corrs))
        return out


def process(combination, path, orbit=None, anchor=None, doppler=True, order=31, delays=None, clock=None):
    """Apply a combination to a LISA Instrument measurement file with the time-domain processor.

    combination : catalog name (e.g. ``"X16-1"``), a loop in arrow notation, or a Loop; anchor : its anchor
    event (default: the catalog's, else the compiler's default); path : the measurement file; delays :
    "mprs", "orbit" or None (:meth:`InstrumentMeasurements.delays`: the file's mprs unless ``orbit`` is
    given); orbit : the orbit file the run used (default: the file's ``orbit_file``); clock : apply the clock
    correction (None: when the file has clock noise); doppler : the physical model. Returns ``(times [s],
    output [fractional frequency], (lo, hi), attrs)``: the times the samples represent (stamps minus the group
    delay), NaN outside the valid samples [lo, hi), and the attributes stating the axis, the delays and the
    corrections (:class:`Pipeline`).
    """
    from tdialgebra.evaluation.compile import compile_loop
    from tdialgebra.io.catalog import resolve_entry

    m = read_measurements(path)
    if isinstance(combination, str):
        entry = resolve_entry(combination)
        loop, anchor = entry["loop"], entry.get("anchor") if anchor is None else anchor
    else:
        loop = combination
    provider, described = m.delays(source=delays, orbit=orbit)
    pipe = Pipeline(m, compile_loop(loop, anchor=anchor), provider, described, order=order, clock=clock,
                    doppler=doppler)
    out = pipe.run(chunk=max(m.n, 1))
    return m.axis_times(), out, pipe.valid, pipe.attrs


#: LISA Instrument's laser-noise knee frequency [Hz] (``lisainstrument.noisy.noise_defs_lisa.NoiseDefLaser``'s
#: default ``f_knee_hz``), used when the file's metadata gives no ``laser_knee_frequency``.
LASER_KNEE_HZ = 2e-3


def laser_noise_psd(metadata, f):
    """The fractional laser frequency-noise PSD C^2(f) [1/Hz] a LISA Instrument file was simulated with.

    From its metadata: ``laser_asds`` A [Hz/sqrt(Hz)] (one per laser; their mean), ``central_freq`` nu0 [Hz] and
    ``laser_shape``: LISA Instrument's model S(f) = A^2 [1 + (f_knee / f)^4] for the infrared shapes, A^2 for
    "white" (``NoiseDefLaser``; f_knee from ``laser_knee_frequency`` or :data:`LASER_KNEE_HZ`), divided by nu0^2.
    The "stationary" shape flattens below a cutoff far under the band of any plot here. None if the file states
    no laser level; a stated level that is not a positive finite number is refused by name.
    """
    asds = metadata.get("laser_asds")
    if asds is None:
        return None
    values = list(asds.values()) if isinstance(asds, dict) else [asds]
    if not values:
        raise InputError("metadata laser_asds = {}; allowed: one number [Hz/sqrt(Hz)] per laser")
    values = [validate.check_number(a, "metadata laser_asds", 0.0, None, "Hz/sqrt(Hz)") for a in values]
    nu0 = validate.check_number(metadata.get("central_freq"), "metadata central_freq", 1e12, 1e16, "Hz")
    shape = metadata.get("laser_shape", "white")
    knee = metadata.get("laser_knee_frequency")
    knee = validate.check_number(LASER_KNEE_HZ if knee is None else knee, "metadata laser_knee_frequency", 0.0, 1e3, "Hz")
    f = np.asarray(f, dtype=float)
    level = (float(np.mean(values)) / nu0) ** 2
    if isinstance(shape, str) and "infrared" in shape:
        return level * (1.0 + (knee / f) ** 4)
    return np.full(f.shape, level)


def is_instrument_file(path):
    """True for an HDF5 file with LISA Instrument's ``metadata_json`` attribute."""
    import h5py

    from tdialgebra.io.filecheck import check_regular_file

    check_regular_file(path, "data file")  # issue 19: a FIFO or device would block h5py's open
    try:
        with h5py.File(path, "r") as f:
            return "metadata_json" in f.attrs
    except OSError:
        return False


def read_measurements(path):
    """Open a LISA Instrument measurement file (:class:`InstrumentMeasurements`)."""
    return InstrumentMeasurements(path)


__all__ = ["KINDS", "BANDS", "PARTS", "InstrumentMeasurements", "SampledDelays", "InstrumentProcessor",
           "InstrumentStage", "Prepared", "Pipeline", "prepare", "eta_parts", "processor", "read_measurements", "process", "is_instrument_file"]
