"""GW files in LISA GW Response's layout: the six link responses on a regular grid, which LISA Instrument
accepts as ``Instrument(gws=path)``.

The layout is the one ``lisagwresponse.Response.write`` 3.0.2 writes (``init_response_file``,
``_write_metadata``) and LISA Instrument 2.3 reads (``lisainstrument.gwsource.gw_file.GWFileV2``, for
format versions 2.* and 3.*). Attributes: ``version`` (the layout's lisagwresponse version, "3.0.2"),
``dt`` [s], ``fs`` [Hz], ``size``, ``t0`` [s], ``duration`` [s] (= size dt), ``gw_count``, ``timeframe``
("both" or "tcb"), the writer's metadata (``git_url``, ``classname``, ``orbits_path``, ...), and per source
``gw<i>_*`` (its name, class and parameters, in LISA GW Response's terms where it has them: ``A``, ``f``,
``df``, ``phi0``, ``iota``, ``psi``, ``ra``, ``dec``; and in this project's, ``tqtdi_json``), the first
source's also without prefix (as LISA GW Response writes the metadata of the source that creates the file;
``classname`` is then that source's class). Datasets,
time first, links in LISA's order 12, 23, 31, 13, 32, 21 (received at i, emitted by j):

==========  =========  ============================================================================
dataset     shape      content
==========  =========  ============================================================================
``tcb/y``   (size, 6)  link responses [fractional frequency] at ``t0 + dt * arange(size)`` (TCB in
                       LISA files; here the orbit's time axis, TDB seconds from t0 for the project's)
``tps/y``   (size, 6)  the same on the receivers' proper-time grid; = ``tcb/y`` when the orbit has no
                       proper-time deviations (the project's orbits and exports); not written otherwise
==========  =========  ============================================================================

Our link l is LISA's ``LISA_INDEX[l]`` with the same sign (:mod:`tdialgebra.evaluation.gw.response`).
"""

import json

import numpy as np

from orbits.base.errors import InputError
from orbits.links import LINK_OF_LISA, LISA_LINK_ORDER
from tdialgebra.evaluation.gw.sources import GalacticBinary, lisagwresponse_parameters
from tdialgebra.io.hdf5 import open_hdf5

LAYOUT_VERSION = "3.0.2"
GENERATOR = "tianqin-tdi (tdialgebra.io.gwfile)"
_ORDER = [LINK_OF_LISA[i] for i in LISA_LINK_ORDER]


def _source_attrs(i, source):
    from tdialgebra.io.gwsources import source_record

    p = lisagwresponse_parameters(source)
    out = {f"gw{i}_name": source.name, f"gw{i}_tqtdi_json": json.dumps(source_record(source)),
           f"gw{i}_ra": p["ra"], f"gw{i}_dec": p["dec"], f"gw{i}_psi": p["psi"]}
    if isinstance(source, GalacticBinary):
        out[f"gw{i}_classname"] = "GalacticBinary"
        for key in ("A", "f", "df", "phi0", "iota", "t_init"):
            out[f"gw{i}_{key}"] = float(p[key])
    else:
        out[f"gw{i}_classname"] = "ReadStrain"
    return out


def write_gw_file(path, sources, t0, dt, size, compute, orbit_path="", both=True, chunk=1 << 16, progress=None,
                  inputs=()):
    """Write a GW file (module docstring) atomically: ``compute(t)`` -> {link: y(t)} for a block of times.

    t0 [s], dt [s] > 0, size >= 1 samples; ``both``: also write ``tps/y`` (= ``tcb/y``; only for orbits without
    proper-time deviations). Returns {"t0", "dt", "size", "rms": {LISA link: rms}}.
    """
    import h5py

    from orbits.base.atomic import atomic_output

    size = int(size)
    if size < 1 or not dt > 0:
        raise InputError(f"a GW file needs size >= 1 and dt > 0, got size {size}, dt {dt}")
    sumsq = np.zeros(6)
    with atomic_output(path, inputs=inputs) as tmp, h5py.File(tmp, "w") as f:
        a = f.attrs
        a["git_url"] = "https://gitlab.in2p3.fr/lisa-simulation/gw-response (layout); written by tianqin-tdi"
        a["version"] = LAYOUT_VERSION
        a["generator"] = GENERATOR
        a["classname"] = "tqtdi gw-response"
        a["orbits_path"] = str(orbit_path)
        a["orbit_interp_order"] = np.int64(0)
        a["dt"] = float(dt)
        a["fs"] = 1.0 / float(dt)
        a["size"] = np.int64(size)
        a["t0"] = float(t0)
        a["duration"] = float(size * dt)
        a["gw_count"] = np.int64(len(sources))
        a["timeframe"] = "both" if both else "tcb"
        a["link_order"] = ", ".join(LISA_LINK_ORDER) + " (LISA: received at i, emitted by j)"
        a["project_links"] = ", ".join(_ORDER)
        a["units"] = "fractional frequency (link response)"
        for i, s in enumerate(sources):
            for key, value in _source_attrs(i, s).items():
                a[key] = value
                if i == 0:  # LISA GW Response also writes its first source's metadata without prefix
                    a[key[len("gw0_"):]] = value
        names = ["tcb/y"] + (["tps/y"] if both else [])
        ds = {n: f.create_dataset(n, (size, 6), dtype="f8", chunks=(min(size, 1 << 14), 6)) for n in names}
        for i0 in range(0, size, int(chunk)):
            i1 = min(size, i0 + int(chunk))
            t = float(t0) + float(dt) * np.arange(i0, i1, dtype=np.int64).astype(float)
            y = compute(t)
            block = np.stack([np.asarray(y[link], dtype=float) for link in _ORDER], axis=1)
            sumsq += np.sum(block ** 2, axis=0)
            for n in names:
                ds[n][i0:i1] = block
            if progress is not None:
                progress.update(i1 - i0)
    rms = {LISA_LINK_ORDER[j]: float(np.sqrt(sumsq[j] / size)) for j in range(6)}
    return {"t0": float(t0), "dt": float(dt), "size": size, "rms": rms}


def read_gw_file(path):
    """(t [s], {project link: y}, attrs) of a GW file of this layout (lisagwresponse >= 2.0 or this module's),
    validated by content before use (issue 19, :mod:`tdialgebra.io.filecheck`): ``version`` UTF-8 text, ``t0``
    finite within filecheck.MAX_TIME_S, ``dt`` in the range of 1 / :data:`orbits.base.validate.FS_HZ`, ``size`` an
    integer from 1 to :data:`orbits.base.validate.MAX_FILE_SAMPLES`; ``tcb/y`` a real (size, 6) dataset inside the
    file (no external or dangling links), finite and at most :data:`orbits.base.validate.MAX_FRACTIONAL_FREQUENCY`
    in magnitude. ``attrs``: the readable scalar attributes (text decoded)."""
    from orbits.base import validate as v
    from tdialgebra.io import filecheck as fc

    p = str(path)
    f = open_hdf5(path, "GW file", kind="an HDF5 GW file")
    try:
        missing = [k for k in ("version", "t0", "dt", "size") if k not in f.attrs]
        if missing or fc.dataset(f, "tcb/y", p, required=False) is None:
            raise InputError(f"{p!r} is not a LISA GW Response file (missing {', '.join(missing) or 'tcb/y'})")
        fc.attr_text(f, "version", p, max_chars=64)
        t0 = fc.attr_number(f, "t0", p, -fc.MAX_TIME_S, fc.MAX_TIME_S, "s")
        dt = fc.attr_number(f, "dt", p, 1.0 / v.FS_HZ[1], 1.0 / v.FS_HZ[0], "s")
        size = fc.attr_number(f, "size", p, 1, v.MAX_FILE_SAMPLES, integer=True)
        ds = fc.float_dataset(fc.dataset(f, "tcb/y", p), "tcb/y", p, shape=(size, 6))
        y = fc.read_checked(ds, "tcb/y", p, abs_max=v.MAX_FRACTIONAL_FREQUENCY)
        attrs = {}
        for key in list(f.attrs)[:4096]:
            value = fc._plain_attr(f, key, p)
            if value is not None:
                attrs[key] = value
    except InputError:
        raise
    except Exception as exc:  # a damaged file can fail anywhere inside h5py
        raise InputError(f"{p!r} is damaged or truncated: {' '.join(str(exc).split())[:200]}") from None
    finally:
        f.close()
    attrs.update(t0=t0, dt=dt, size=size)
    t = t0 + dt * np.arange(size)
    return t, {link: y[:, j] for j, link in enumerate(_ORDER)}, attrs


__all__ = ["LAYOUT_VERSION", "write_gw_file", "read_gw_file"]
