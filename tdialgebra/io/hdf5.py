"""HDF5 data files of the time domain (h5py; the format family of lisaorbits, LISA Instrument and PyTDI).

A *measurement file* (``tqtdi simulate``) holds, at its root:

- one 1-D float64 dataset per link, named by the project's link names ``1, 2, 3, 1', 2', 3'`` (DESIGN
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

A *TDI file* (``tqtdi tdi``) holds dataset ``tdi`` (the output, NaN outside the valid span) with attributes
``format = "tqtdi-tdi"``, ``name``, ``loop``, ``anchor``, ``order``, ``doppler``, ``valid_lo``, ``valid_hi``
(the valid index range) and the measurement file's ``t0``, ``fs``, ``model``.

Writers go through :func:`orbits.base.atomic.atomic_output` (a partial file never replaces a complete one).
Readers validate every file by content before any numeric use (:mod:`tdialgebra.io.filecheck`: types, shapes,
finiteness, physical ranges, attributes, links); a file that is not one of ours, is truncated or fails a
check raises InputError naming the file, the dataset or attribute, the value and what is allowed.
"""

import json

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


def write_measurements(path, config, produce, inputs=(), light_times=None):
    """Write a measurement file, chunk by chunk: ``produce(write)`` calls ``write(i0, {link: y})``.

    ``config``: the :class:`tdialgebra.evaluation.timedomain.simulate.SimulationConfig`; ``light_times``:
    (t, {link: L}, {link: Ldot}) to store (optional).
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

            def write(i0, y):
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

    def read(self, w0, w1, links=LINKS):
        """{link: y[w0:w1]} (a window; bounded memory), each checked finite and at most
        :data:`orbits.base.validate.MAX_FRACTIONAL_FREQUENCY` in magnitude (InputError naming the sample)."""
        from tdialgebra.io.filecheck import check_samples

        w0, w1 = int(w0), int(w1)
        lost = [link for link in links if link in self.lost_links]
        if lost:
            raise InputError(f"{self.path!r}: link(s) {', '.join(lost)} flagged lost (attribute lost_links); "
                             "allowed: the other links")
        try:
            out = {link: self._h5[link][w0:w1] for link in links}
        except (OSError, ValueError) as exc:
            raise InputError(f"{self.path!r} is damaged or truncated: {' '.join(str(exc).split())[:200]}") from None
        for link, y in out.items():
            check_samples(y, link, self.path, index0=max(w0, 0))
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


def write_tdi(path, values_writer, n, attrs, inputs=()):
    """Write a TDI file: ``values_writer(write)`` calls ``write(i0, values)``; ``attrs`` as in the module docstring."""
    h5py = _h5py()
    with atomic_output(path, inputs=inputs) as tmp:
        with h5py.File(tmp, "w") as h5:
            h5.attrs["format"] = TDI_FORMAT
            h5.attrs["version"] = VERSION
            for k, v in attrs.items():
                h5.attrs[k] = v
            d = h5.create_dataset("tdi", shape=(int(n),), dtype="f8", chunks=(min(CHUNK, int(n)),))

            def write(i0, values):
                d[i0:i0 + len(values)] = values

            values_writer(write)
            h5.attrs["complete"] = True
    return path


def read_tdi(path):
    """(values, attrs) of a TDI file, validated by content (:func:`tdialgebra.io.filecheck.check_tdi_file`;
    InputError if it is not one, or is damaged)."""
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
    return values, attrs
