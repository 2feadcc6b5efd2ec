"""Instrument-simulation files in LISA Instrument 2.3's HDF5 layout, written in chunks; orbit files read for it.

The layout (what LISA Instrument 2.3's ``Instrument.export_hdf5`` writes, ``instru/instru_store.py``, and what
``pytdi.Data.from_instrument`` and :mod:`tdialgebra.io.lisainstrument` read):

- root attributes ``version`` = ``version_format`` = ``"2.3.0"`` (the layout's version), ``git_url`` (LISA
  Instrument's repository, as its files carry it) and ``metadata_json`` (every parameter of the run as JSON
  sorted by key, indent 4: ``t0``, ``dt``, ``size``, ``fs``, ``central_freq``, ``aafilter_coeffs``,
  ``aafilter_group_delay``, ``lock``, ``lock_config``, ``fplan``, the clock parameters, every noise level,
  ``seed``, ``orbit_file``, ``orbit_dataset``, ...); this toolkit adds ``simulator`` (who wrote the file) and
  ``tdialgebra_config`` (the configuration as given: preset, noises on, locking) inside ``metadata_json``, and
  the root attribute ``simulator``;
- per MOSA ``ij`` (the groups' members ``12 23 31 13 32 21``), 1-D float64 datasets of ``size`` samples with
  attributes ``index_start`` = 0 and ``index_stop`` = size: ``debug/{sci,ref,tmi}_{carrier,usb}_{offsets,
  fluctuations}`` [Hz], their sums ``{sci,ref,tmi}_{carrier,usb}s`` [Hz], ``mprs`` [s], ``sci_dws_phis`` and
  ``sci_dws_etas`` [rad] (zero: DWS is not modelled); per satellite ``moc_time_correlations`` (telemetry rate,
  one sample a day: SCET - TCB at the telemetry times, no MOC noise).

:class:`InstrumentFileWriter` creates every dataset at its full size and writes each chunk [k0, k1) in place,
so the memory needed is one chunk's, whatever the duration; the file goes through
:func:`orbits.base.atomic.atomic_output` (complete or absent).

:func:`read_orbit` opens a lisaorbits-format orbit file (version 2.x/3.x: ``tcb/ltt``, ``tcb/d_ltt``,
``tps/ppr``, ``tps/d_ppr``, ``tcb/delta_tau``) for the simulation (:class:`.OrbitSplines`).
"""

import json

import numpy as np

from orbits.base import validate
from orbits.base.atomic import atomic_output
from orbits.base.errors import InputError
from tdialgebra.evaluation.instrument.orbit import OrbitSplines
from tdialgebra.io.hdf5 import open_hdf5

LAYOUT_VERSION = "2.3.0"
GIT_URL = "https://gitlab.in2p3.fr/lisa-simulation/instrument"
SIMULATOR = "tianqin-tdi (tdialgebra.evaluation.instrument)"
MOSAS = ("12", "23", "31", "13", "32", "21")
SATS = ("1", "2", "3")
_LINK_COLUMN = {"12": 0, "23": 1, "31": 2, "13": 3, "32": 4, "21": 5}
ORBIT_DATASETS = ("tcb/ltt", "tps/ppr")


def read_orbit(path, dataset="tcb/ltt"):
    """The :class:`OrbitSplines` of a lisaorbits-format file (format 2.x or 3.x) in ``dataset``."""
    if dataset not in ORBIT_DATASETS:
        raise InputError(f"orbit dataset = {dataset!r}; allowed: {', '.join(ORBIT_DATASETS)}")
    path = validate.input_path(path, "orbit file")
    with open_hdf5(path, "orbit file") as f:
        try:
            size, dt, t0 = int(f.attrs["size"]), float(f.attrs["dt"]), float(f.attrs["t0"])
            group, var = dataset.split("/")
            values = np.asarray(f[f"{group}/{var}"][:], dtype=float)
            rates = np.asarray(f[f"{group}/d_{var}"][:], dtype=float)
            tau = np.asarray(f["tcb/delta_tau"][:], dtype=float) if dataset == "tps/ppr" and "tcb/delta_tau" in f \
                else None
        except KeyError as exc:
            raise InputError(f"{path!r} is not a lisaorbits 2.x/3.x orbit file with {dataset} (missing {exc})") from None
    if values.shape != (size, 6) or rates.shape != (size, 6) or size < 6:
        raise InputError(f"{path!r}: {dataset} has shape {values.shape}; expected ({size}, 6) with size >= 6")
    validate.check_finite(values, f"{path} {dataset}")
    validate.check_finite(rates, f"{path} {dataset} rates")
    t = t0 + dt * np.arange(size)
    ppr0 = {m: values[0, _LINK_COLUMN[m]] for m in MOSAS}
    d = {m: rates[:, _LINK_COLUMN[m]] for m in MOSAS}
    taus = None if tau is None else {s: tau[:, i] for i, s in enumerate(SATS)}
    return OrbitSplines(t, ppr0, d, taus, dataset)


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


def metadata_json(metadata):
    """The ``metadata_json`` text: LISA Instrument's ``json.dumps(metadata, indent=4, sort_keys=True)``."""
    return json.dumps(_jsonable(metadata), indent=4, sort_keys=True)


ROOT_FAMILIES = ("sci_carriers", "sci_usbs", "ref_carriers", "ref_usbs", "tmi_carriers", "tmi_usbs", "mprs",
                 "sci_dws_phis", "sci_dws_etas")


class InstrumentFileWriter:
    """Writes a simulation into ``path`` in LISA Instrument 2.3's layout, chunk by chunk (use as a context
    manager: the file appears at ``path`` only when the block ends without error).

    metadata : dict, the run's parameters (``metadata_json``); size : samples per dataset;
    telemetry : {sat: values} of ``moc_time_correlations``.
    """

    def __init__(self, path, metadata, size, telemetry=None, inputs=()):
        self.path = path
        self.metadata = metadata
        self.size = int(size)
        self.telemetry = telemetry or {}
        self.inputs = inputs
        self._ctx = None
        self._f = None

    def __enter__(self):
        import h5py

        self._ctx = atomic_output(self.path, inputs=self.inputs)
        tmp = self._ctx.__enter__()
        self._f = f = h5py.File(tmp, "w")
        f.attrs["git_url"] = GIT_URL
        f.attrs["metadata_json"] = metadata_json(self.metadata)
        f.attrs["version"] = LAYOUT_VERSION
        f.attrs["version_format"] = LAYOUT_VERSION
        f.attrs["simulator"] = SIMULATOR
        families = [f"debug/{k}_{b}_{p}" for k in ("ref", "sci", "tmi") for b in ("carrier", "usb")
                    for p in ("fluctuations", "offsets")] + list(ROOT_FAMILIES)
        self._ds = {}
        for fam in families:
            g = f.require_group(fam)
            for m in MOSAS:
                ds = self._ds[(fam, m)] = g.create_dataset(m, (self.size,), dtype="f8")
                ds.attrs["index_start"] = np.int64(0)
                ds.attrs["index_stop"] = np.int64(self.size)
                if fam in ("sci_dws_phis", "sci_dws_etas"):
                    ds[...] = 0.0
        g = f.require_group("moc_time_correlations")
        for s in SATS:
            values = np.asarray(self.telemetry.get(s, np.zeros(2)), dtype=float)
            ds = g.create_dataset(s, data=values)
            ds.attrs["index_start"] = np.int64(0)
            ds.attrs["index_stop"] = np.int64(values.size)
        return self

    def write(self, k0, chunk):
        """Write a chunk {family: {mosa: samples}} (:data:`tdialgebra.evaluation.instrument.model.FAMILIES`) at
        samples [k0, k0 + len)."""
        ds = self._ds
        for fam, per in chunk.items():
            group = "mprs" if fam == "mprs" else f"debug/{fam}"
            for m, v in per.items():
                ds[(group, m)][k0:k0 + v.size] = v
        for kind in ("sci", "ref", "tmi"):
            for band in ("carrier", "usb"):
                for m in MOSAS:
                    off = chunk[f"{kind}_{band}_offsets"][m]
                    fl = chunk[f"{kind}_{band}_fluctuations"][m]
                    ds[(f"{kind}_{band}s", m)][k0:k0 + off.size] = off + fl

    def __exit__(self, *exc):
        try:
            self._f.close()
        finally:
            return self._ctx.__exit__(*exc)
