"""lisaorbits orbit files, both ways: TianQin's orbit written in their layout, any such file read as a provider.

The layout (written with h5py; lisaorbits itself is not needed) is the one lisaorbits 2.x writes and 3.x
reads (``lisaorbits.orbits.Orbits.write`` in 2.4.2; ``lisaorbits.file.read_orbit_file`` in 3.x, whose
datasets and attributes are the same). Its consumers read it as they read a lisaorbits file:
LISA Instrument 2.3 (``orbiting.orbit_file``, which accepts format 2.* and 3.*), PyTDI 2.2
(``Data.from_orbits``, format >= 2.0) and lisaorbits 2.4 (``ResampledOrbits``). Attributes ``t0`` [s],
``dt`` [s], ``size``; sample times ``t0 + dt * arange(size)``. Datasets, time first:

=================  ============  =======  ================================================================
dataset            shape         unit     this file
=================  ============  =======  ================================================================
``tcb/x``          (size, 3, 3)  m        positions (time, spacecraft, xyz), geocentric
``tcb/v``          (size, 3, 3)  m/s      velocities
``tcb/a``          (size, 3, 3)  m/s^2    accelerations (the Chebyshev series' second derivative)
``tcb/delta_tau``  (size, 3)     s        proper-time deviations tau - t: zero (not modelled)
``tcb/n``          (size, 6, 3)  1        unit vector from the emitter at t - L to the receiver at t
``tcb/ltt``        (size, 6)     s        light times L_l(t) for reception at t (:mod:`orbits.lighttime`)
``tcb/d_ltt``      (size, 6)     s/s      their rates: the project's analytic Ldot
``tcb/ppr``        (size, 6)     s        proper pseudo-ranges: = ltt (zero proper-time deviations)
``tcb/d_ppr``      (size, 6)     s/s      = d_ltt
``tps/delta_t``    (size, 3)     s        coordinate-time deviations: zero
``tps/ppr``        (size, 6)     s        = ltt (proper time = coordinate time)
``tps/d_ppr``      (size, 6)     s/s      = d_ltt
=================  ============  =======  ================================================================

Links run in LISA's order 12, 23, 31, 13, 32, 21 (``ij``: received at S_i, emitted by S_j), i.e. the
project's links 3, 1, 2, 2', 1', 3' (:data:`orbits.links.LISA_INDEX`; docs/design.md, "The LISA tools'
conventions"). The rates are the project's Ldot, not a numerical derivative: LISA Instrument builds its
delays as ``ppr(t0) + integral of d_ppr`` (``OrbitSourceSplines``), so the rate must be the true
derivative of the light times for its delays to equal them.

What differs from a LISA file, stated in the file's attributes (``frame``, ``time_scale``, ...): the
frame is geocentric with ICRF-aligned axes (LISA: barycentric ICRS); times are TDB seconds from the
project's epoch t0 = MJD 64104.5 TDB (LISA: TCB seconds); proper-time deviations are zero (TPS = TDB);
the light times include the Earth's Shapiro delay (``shapiro`` attribute; LISA: the Sun's).

``version`` is ``"2.4.2"``: the file follows lisaorbits 2.4.2's layout, the newest lisaorbits that installs
on Python 3.11 and whose layout 3.x reads unchanged; LISA Instrument reads 2.* and 3.* alike, PyTDI any
version >= 2.0 (it logs a warning, as for lisaorbits' own 2.4 files, that versions above 2.3 "might not be
fully supported").

Reading (:func:`load_lisaorbits`): any file of this layout (lisaorbits >= 2.0, or this module's) becomes a
light-time provider (:mod:`tdialgebra.evaluation.provider`) with the project's link names. Between samples,
L is the cubic Hermite interpolant of the file's ``tcb/ltt`` and ``tcb/d_ltt`` (C1; exact at the samples).
Its error is at most ``dt^4 / 384 * max|d4L/dt4|`` (the Hermite remainder; e.g. de Boor, A Practical
Guide to Splines, 1978, Ch. II) plus ``dt / 4 * max|d_ltt - dL/dt|`` (the Hermite slope basis is at most
u(1 - u) <= 1/4 per unit slope error: a file whose rates are not the exact derivative of its light times).
Both are estimated from the file (third differences of the rates; the derivative of the quintic spline
through the light times) and summed in :attr:`LisaOrbitsArms.error_bound` [s]. Measured: 5e-17 s for
TianQin written here at dt = 10 s (rates exact; the estimate is then the light times' rounding);
lisaorbits 2.4.2's Keplerian LISA files carry rates that differ from the derivative of their light
times (9e-16 s/s at dt = 1000 s; its analytic rate formula), which gives 2.3e-13 s at dt = 100 s and at
dt = 1000 s alike, and 5e-11 s at lisaorbits' default dt = 1e5 s (write LISA files finer for
second-generation work). X's Delta t on the 100 s file (2.1e-7 s) agrees with an independent walk of
its light times (scipy quintic splines) to 8e-14 s.
"""

import math

import numpy as np

from orbits.base.errors import InputError, check_positive
from orbits.constants import T0_MJD_TDB
from orbits.links import LINK_ENDS, LINK_OF_LISA, LINKS, LISA_INDEX, LISA_LINK_ORDER
from tdialgebra.evaluation.compile import ResampledArms
from tdialgebra.io.hdf5 import open_hdf5

#: lisaorbits version whose file layout this module writes (see the module docstring).
LAYOUT_VERSION = "2.4.2"
GENERATOR = "tianqin-tdi (tdialgebra.io.lisaorbits)"
#: [s] sampling of an exported file. On the integrated TianQin orbit, PyTDI's and LISA Instrument's quintic
#: splines and this module's reader return the light times to 6e-16 s at 10 s and at 60 s alike (2.9e-15 s
#: at 300 s); 60 s keeps a 5-year file at ~1.8 GB (87 float64 per sample), 10 s would take 11 GB.
DEFAULT_DT = 60.0
_CHUNK = 1 << 15  # samples computed per block


def _attrs_for(shapiro, source):
    bodies = ",".join(shapiro) if shapiro else "none"
    return {
        "version": LAYOUT_VERSION,
        "generator": GENERATOR,
        "ignore_shapiro": not bool(shapiro),
        "frame": "geocentric, axes of the ICRF (the frame of DE421); lisaorbits files are barycentric (ICRS/BCRS)",
        "time_scale": "TDB",
        "time_origin": f"seconds TDB from t0 = MJD {T0_MJD_TDB} TDB (2034-05-22 12:00:00 TDB); "
                       "lisaorbits files use TCB seconds",
        "epoch_mjd_tdb": T0_MJD_TDB,
        "proper_time_deviations": "zero: proper times are not modelled (TPS = TDB), so delta_tau = delta_t = 0, "
                                  "ppr = ltt and d_ppr = d_ltt in both groups",
        "shapiro": f"{bodies}: Shapiro delays included in ltt (orbits.lighttime); lisaorbits includes the Sun's",
        "shapiro_bodies": bodies,
        "ltt_method": "light-time equation c L = |r_recv(t) - r_send(t - L)| + c S solved by Newton's method on the "
                      "Chebyshev orbit (orbits.lighttime.LightTimes)",
        "d_ltt_method": "the analytic rate of the light-time equation (implicit-function theorem), "
                        "the project's Ldot",
        "link_order": ", ".join(LISA_LINK_ORDER) + " (LISA: received at i, emitted by j)",
        "project_links": ", ".join(LINK_OF_LISA[i] for i in LISA_LINK_ORDER),
        "source": str(source),
    }


def write_lisaorbits(path, orbit, dt=DEFAULT_DT, t_start=None, duration=None, shapiro=("earth",),
                     light_times=None, source="", progress=None, inputs=()):
    """Write ``orbit`` (a 3-satellite :class:`orbits.chebyshev.ChebyshevOrbit`) as a lisaorbits-format file.

    dt : sampling [s]; t_start : first sample [s, TDB from t0] (default: the first multiple of ``dt`` in the
    light times' span); duration : length [s] (default: to the end of the span); shapiro : bodies of the
    light times (:class:`orbits.lighttime.LightTimes`); light_times : a ready LightTimes of ``orbit``
    (default: built here); progress : an :class:`orbits.base.progress.Progress`-like bar or None.
    Returns a dict with ``t0``, ``dt``, ``size``. The file is written atomically.
    """
    import h5py

    from orbits.base.atomic import atomic_output
    from orbits.lighttime import LightTimes

    dt = check_positive(dt, "--dt")
    lt = light_times if light_times is not None else LightTimes(orbit, shapiro=shapiro)
    lo, hi = lt.span
    if t_start is None:
        t0 = math.ceil(lo / dt) * dt
    else:
        t0 = float(t_start)
        if not lo <= t0 <= hi:
            raise InputError(f"--start {t_start!r} s is outside the light times' span {lo:.1f} .. {hi:.1f} s")
    end = hi if duration is None else min(hi, t0 + check_positive(duration, "--duration"))
    size = int(math.floor((end - t0) / dt + 1e-9)) + 1
    if size < 6:
        raise InputError(f"the file would have {size} samples; lisaorbits readers interpolate with quintic splines "
                         "and need at least 6: choose a smaller --dt or a longer --duration")
    order = [LINK_OF_LISA[i] for i in LISA_LINK_ORDER]
    with atomic_output(path, inputs=inputs) as tmp, h5py.File(tmp, "w") as f:
        for key, value in _attrs_for(tuple(lt.shapiro), source).items():
            f.attrs[key] = value
        f.attrs["t0"] = float(t0)
        f.attrs["dt"] = float(dt)
        f.attrs["size"] = np.int64(size)
        f.attrs["t_init"] = float(t0)
        ds = {name: f.create_dataset(name, shape, dtype="f8") for name, shape in (
            ("tcb/x", (size, 3, 3)), ("tcb/v", (size, 3, 3)), ("tcb/a", (size, 3, 3)),
            ("tcb/n", (size, 6, 3)), ("tcb/ltt", (size, 6)), ("tcb/d_ltt", (size, 6)))}
        for start in range(0, size, _CHUNK):
            stop = min(size, start + _CHUNK)
            t = t0 + dt * np.arange(start, stop)
            ds["tcb/x"][start:stop] = np.moveaxis(orbit.position(t), -1, 0)
            ds["tcb/v"][start:stop] = np.moveaxis(orbit.velocity(t), -1, 0)
            ds["tcb/a"][start:stop] = np.moveaxis(orbit.acceleration(t), -1, 0)
            ltt = np.empty((stop - start, 6))
            dltt = np.empty((stop - start, 6))
            n = np.empty((stop - start, 6, 3))
            for k, link in enumerate(order):
                L, Ld = lt.state(link, t)
                ltt[:, k], dltt[:, k] = L, Ld
                send, recv = LINK_ENDS[link]
                d = orbit.position(t, sat=recv) - orbit.position(t, sat=send, delay=L)
                n[:, k, :] = (d / np.linalg.norm(d, axis=0)).T
            ds["tcb/ltt"][start:stop] = ltt
            ds["tcb/d_ltt"][start:stop] = dltt
            ds["tcb/n"][start:stop] = n
            if progress is not None:
                progress.update(stop - start)
        zeros3 = np.zeros((size, 3))
        f["tcb/delta_tau"] = zeros3
        f["tps/delta_t"] = zeros3
        # zero proper-time deviations: every pseudo-range equals the light time, in both time scales
        for name in ("tcb/ppr", "tps/ppr"):
            f[name] = ds["tcb/ltt"][...]
        for name in ("tcb/d_ppr", "tps/d_ppr"):
            f[name] = ds["tcb/d_ltt"][...]
    return {"t0": float(t0), "dt": float(dt), "size": size, "links": list(LISA_LINK_ORDER), "version": LAYOUT_VERSION}


def is_lisaorbits_file(path):
    """True if ``path`` is an HDF5 file (by its signature), the container of lisaorbits files; InputError if it
    exists but is not a regular file (a FIFO or device would block the read)."""
    from tdialgebra.io.filecheck import check_regular_file

    check_regular_file(path, "orbit file")
    try:
        with open(path, "rb") as fh:
            return fh.read(8) == b"\x89HDF\r\n\x1a\n"
    except OSError:
        return False


class LisaOrbitsArms(ResampledArms):
    """Light-time provider from a lisaorbits-format file: cubic Hermite of its ``ltt`` and ``d_ltt``.

    ``L(link, t)`` [s], ``Ldot(link, t)`` [s/s] with the project's link names, reception times ``t`` [s in
    the file's time scale]; ``span`` = (t0, t0 + (size - 1) dt); ``error_bound`` [s]: the interpolation
    bound of the module docstring; ``attrs``: the file's attributes; ``dataset``: which pair was read.
    """

    def __init__(self, path, dataset="tcb/ltt"):

        if dataset not in ("tcb/ltt", "tps/ppr"):
            raise InputError(f"dataset {dataset!r} must be 'tcb/ltt' or 'tps/ppr'")
        rate = {"tcb/ltt": "tcb/d_ltt", "tps/ppr": "tps/d_ppr"}[dataset]
        from tdialgebra.io.filecheck import check_lisaorbits_file

        f = open_hdf5(path, "orbit file", kind="an HDF5 orbit file")
        try:
            info = check_lisaorbits_file(f, str(path), dataset, rate)  # by content, before any numeric use
        except InputError:
            raise
        except Exception as exc:  # a damaged file can fail anywhere inside h5py
            raise InputError(f"{str(path)!r} is damaged or truncated: {' '.join(str(exc).split())[:200]}") from None
        finally:
            f.close()
        attrs, size, dt, t0 = info["attrs"], info["size"], info["dt"], info["t0"]
        values, rates = info["values"], info["rates"]
        self.path = str(path)
        self.attrs = attrs
        self.dataset = dataset
        self.t0 = t0
        self.h = dt
        self.span = (t0, t0 + dt * (size - 1))
        self.mean, self.value, self.slope, self.error_bound_by_link = {}, {}, {}, {}
        for k, index in enumerate(LISA_LINK_ORDER):
            link = LINK_OF_LISA[index]
            m = float(np.mean(values[:, k]))
            self.mean[link] = m
            self.value[link] = values[:, k] - m
            self.slope[link] = rates[:, k] * dt
            self.error_bound_by_link[link] = _hermite_bound(t0, dt, values[:, k], rates[:, k])
        self.error_bound = max(self.error_bound_by_link.values())

    @property
    def links(self):
        return LINKS

    def samples(self, link):
        """(times [s], L [s], Ldot [s/s]) of ``link`` exactly as stored in the file."""
        n = self.value[link].size
        t = self.t0 + self.h * np.arange(n)
        return t, self.value[link] + self.mean[link], self.slope[link] / self.h


def _hermite_bound(t0, dt, values, rates):
    """Bound [s] of the cubic Hermite interpolation of one link (module docstring): the remainder
    dt^4/384 max|d4L/dt4| plus dt/4 max|d_ltt - dL/dt|, the slopes' disagreement with the values.

    d4L/dt4 is estimated by third differences of the rates over dt^3; dL/dt by the derivative of the quintic
    interpolating spline through the values (the interpolation PyTDI and LISA Instrument apply to orbit files).
    """
    from scipy.interpolate import make_interp_spline

    n = values.size
    if n < 6:
        return float("inf")
    d4 = np.abs(np.diff(rates, 3)).max() / dt**3
    t = t0 + dt * np.arange(n)
    inner = slice(3, n - 3) if n > 12 else slice(None)  # the spline's end conditions are less accurate
    slope_error = np.abs(make_interp_spline(t, values, 5).derivative()(t[inner]) - rates[inner]).max()
    return float(dt**4 / 384.0 * d4 + dt / 4.0 * slope_error)


def load_lisaorbits(path, dataset="tcb/ltt"):
    """The light-time provider of a lisaorbits-format file (:class:`LisaOrbitsArms`)."""
    return LisaOrbitsArms(path, dataset=dataset)


__all__ = ["LAYOUT_VERSION", "DEFAULT_DT", "write_lisaorbits", "load_lisaorbits", "LisaOrbitsArms",
           "is_lisaorbits_file", "LISA_INDEX"]
