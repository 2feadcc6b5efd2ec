"""SOURCES arguments: a JSON file of gravitational-wave sources with units, or a built-in name.

``load_sources(spec)`` accepts

- ``vb:NAME`` (a verification binary of the built-in table, by name or alias, case and spaces ignored:
  ``vb:J0806``, ``vb:"HM Cnc"``), ``vb:all`` (the whole table), or several joined by commas;
- a path to a JSON file ``{"format": "tqtdi-gw-sources/1", "sources": [...]}`` (or a bare list).

Each source is an object with ``"type"`` and fields; every dimensional field is ``{"value": x, "unit": u}``
(the amplitude and the masses' unit "Msun" aside, a bare number is refused: units are never guessed).

``"type": "galactic_binary"`` (:class:`tdialgebra.evaluation.gw.sources.GalacticBinary`):

=====================  ===========================  ===================================================
field                  units                        range / meaning
=====================  ===========================  ===================================================
``name``               text                         required, unique in the file
``amplitude``          number (dimensionless)       [0, 1e-10]; or give ``masses`` and ``distance``
``frequency``          Hz, mHz                      (0, 10 Hz]; or ``period`` [s, min, h] (f = 2/P)
``fdot``               Hz/s                         [-1e-6, 1e-6]; default: GR from ``masses``, else 0
``masses``             Msun (two values)            each in (0, 100]; chirp mass for A and fdot
``distance``           pc, kpc                      > 0
``ecliptic_latitude``  rad, deg                     [-90, 90] deg (ecliptic J2000)
``ecliptic_longitude`` rad, deg                     [-360, 360] deg
``polarisation``       rad, deg                     default 0
``inclination``        rad, deg                     [0, 180] deg
``phase``              rad, deg                     initial phase phi0, default 0
``t_ref``              s, d                         time of f, fdot and phi0 [TDB from t0], default 0
=====================  ===========================  ===================================================

With ``masses`` and ``distance`` and no ``amplitude``: ``A = 2 (G Mc)^(5/3) (pi f)^(2/3) / (c^4 d)``
(Kupfer et al. 2018, MNRAS 480, 302, Eq. 3); without ``fdot``: ``fdot = (96/5) pi^(8/3) (G Mc/c^3)^(5/3)
f^(11/3)`` (Peters 1964, the quadrupole formula), Mc = (m1 m2)^(3/5) / (m1 + m2)^(1/5).

``"type": "strain_table"`` (:class:`tdialgebra.evaluation.gw.sources.StrainTable`): ``name``, the sky
position and ``polarisation`` as above, and ``"file"``: a path (relative to the JSON file) to a text table
(three columns t [s TDB from t0], h+, hx; ``#`` comments) or an HDF5 file with datasets ``t``, ``hplus``,
``hcross``.

The built-in table is package data, ``tdialgebra/io/data/verification_binaries.json`` (same format;
each row names its references). Errors are one line naming the source and the field.
"""

import json
import math
import os
from importlib import resources

import numpy as np

from orbits.base.errors import InputError
from orbits.base.validate import MAX_JSON_BYTES, loads_json
from orbits.constants import C_LIGHT, DAY
from tdialgebra.evaluation.gw.sources import GalacticBinary, StrainTable

FORMAT = "tqtdi-gw-sources/1"
#: [m^3/s^2] nominal solar mass parameter (IAU 2015 Resolution B3).
GM_SUN = 1.3271244e20
#: [m] the parsec (IAU 2015 Resolution B2: 648000 / pi au, au = 149597870700 m).
PARSEC = 648_000.0 / math.pi * 149_597_870_700.0
MAX_SOURCES = 100_000
#: Longest source name or alias [characters] (names are printed, written to CSV rows and HDF5 attributes).
MAX_NAME_CHARS = 200
#: Samples of a strain table (three float64 columns: 240 MB) and bytes of its text form.
MAX_STRAIN_SAMPLES = 10_000_000
MAX_STRAIN_TEXT_BYTES = 256 * 1024 * 1024
#: Largest |t| [s from t0] of a strain table (3,000 years; filecheck.MAX_TIME_S).
MAX_TABLE_TIME_S = 1e11

#: A strain table is refused as under-sampled when more than this fraction of its power lies above half its
#: Nyquist frequency 1 / (4 dt), i.e. at fewer than 4 samples per cycle: there the table's quintic spline
#: (StrainTable) no longer follows the wave, and a wave above the Nyquist frequency 1 / (2 dt) shows up in the
#: samples folded back below it (aliased), a different signal from the one meant.
MAX_POWER_ABOVE_HALF_NYQUIST = 1e-2
#: A table's band edge [Hz] (checked against a sampling's Nyquist frequency fs / 2 by :func:`check_band`): the
#: frequency below which this fraction of its (Hann-windowed) power lies.
BAND_POWER_FRACTION = 1.0 - 1e-4

_ANGLE = {"rad": 1.0, "deg": math.pi / 180.0}
_UNITS = {
    "frequency": {"Hz": 1.0, "mHz": 1e-3},
    "period": {"s": 1.0, "min": 60.0, "h": 3600.0},
    "fdot": {"Hz/s": 1.0},
    "distance": {"pc": PARSEC, "kpc": 1e3 * PARSEC},
    "ecliptic_latitude": _ANGLE, "ecliptic_longitude": _ANGLE, "polarisation": _ANGLE,
    "inclination": _ANGLE, "phase": _ANGLE,
    "t_ref": {"s": 1.0, "d": DAY},
}
_BINARY_FIELDS = {"type", "name", "aliases", "amplitude", "masses", "references", "note"} | set(_UNITS)
_TABLE_FIELDS = {"type", "name", "aliases", "file", "references", "note", "ecliptic_latitude", "ecliptic_longitude",
                 "polarisation"}


def chirp_mass_seconds(m1, m2):
    """G Mc / c^3 [s] for masses [Msun]."""
    return (m1 * m2) ** 0.6 / (m1 + m2) ** 0.2 * GM_SUN / C_LIGHT ** 3


def amplitude_from(m1, m2, distance, f):
    """A = 2 (G Mc)^(5/3) (pi f)^(2/3) / (c^4 d) (Kupfer et al. 2018, Eq. 3); distance [m], f [Hz]."""
    mc = chirp_mass_seconds(m1, m2)
    return 2.0 * mc ** (5.0 / 3.0) * (math.pi * f) ** (2.0 / 3.0) * C_LIGHT / distance


def gr_fdot(m1, m2, f):
    """fdot = (96/5) pi^(8/3) (G Mc / c^3)^(5/3) f^(11/3) [Hz/s] (Peters 1964; quadrupole, circular)."""
    mc = chirp_mass_seconds(m1, m2)
    return 96.0 / 5.0 * math.pi ** (8.0 / 3.0) * mc ** (5.0 / 3.0) * f ** (11.0 / 3.0)


def _quantity(src, name, key, lo=None, hi=None, lo_open=False):
    """SI value of ``src[key]`` = {"value": x, "unit": u}, checked against [lo, hi] in SI units."""
    q = src[key]
    units = _UNITS[key]
    if not isinstance(q, dict) or set(q) != {"value", "unit"}:
        raise InputError(f"source {name!r}: {key} must be {{\"value\": number, \"unit\": one of "
                         f"{', '.join(units)}}}, got {q!r}")
    unit = q["unit"]
    if unit not in units:
        raise InputError(f"source {name!r}: {key} unit {unit!r} is not allowed; allowed: {', '.join(units)}")
    v = q["value"]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(f"source {name!r}: {key} value must be a finite number, got {v!r}")
    x = float(v) * units[unit]
    bad = (lo is not None and (x < lo or (lo_open and x == lo))) or (hi is not None and x > hi)
    if bad:
        scale = units[unit]
        lo_s = "" if lo is None else f"{'>' if lo_open else '>='} {lo / scale:g} {unit}"
        hi_s = "" if hi is None else f"<= {hi / scale:g} {unit}"
        raise InputError(f"source {name!r}: {key} = {v!r} {unit}; allowed: {' and '.join(s for s in (lo_s, hi_s) if s)}")
    return x


def _masses(src, name):
    q = src["masses"]
    ok = (isinstance(q, dict) and set(q) == {"value", "unit"} and q["unit"] == "Msun" and isinstance(q["value"], list)
          and len(q["value"]) == 2)
    if not ok:
        raise InputError(f"source {name!r}: masses must be {{\"value\": [m1, m2], \"unit\": \"Msun\"}}, got {q!r}")
    out = []
    for m in q["value"]:
        if isinstance(m, bool) or not isinstance(m, (int, float)) or not (0 < m <= 100):
            raise InputError(f"source {name!r}: masses value {m!r}; allowed: numbers in (0, 100] Msun")
        out.append(float(m))
    return out


def _sky(src, name):
    for key in ("ecliptic_latitude", "ecliptic_longitude"):
        if key not in src:
            raise InputError(f"source {name!r}: {key} is required ({{\"value\": x, \"unit\": \"deg\" or \"rad\"}})")
    return dict(
        ecliptic_latitude=_quantity(src, name, "ecliptic_latitude", -math.pi / 2, math.pi / 2),
        ecliptic_longitude=_quantity(src, name, "ecliptic_longitude", -2 * math.pi, 2 * math.pi),
        polarisation=_quantity(src, name, "polarisation", -2 * math.pi, 2 * math.pi) if "polarisation" in src else 0.0,
    )


def _binary(src, name):
    unknown = sorted(set(src) - _BINARY_FIELDS)
    if unknown:
        raise InputError(f"source {name!r}: unknown field {unknown[0]!r}; allowed: {', '.join(sorted(_BINARY_FIELDS))}")
    if ("frequency" in src) == ("period" in src):
        raise InputError(f"source {name!r}: give exactly one of frequency and period")
    if "frequency" in src:
        f = _quantity(src, name, "frequency", 0.0, 10.0, lo_open=True)
    else:
        f = 2.0 / _quantity(src, name, "period", 0.2, 1e9, lo_open=True)
    masses = _masses(src, name) if "masses" in src else None
    if "amplitude" in src:
        a = src["amplitude"]
        if isinstance(a, bool) or not isinstance(a, (int, float)) or not (0 <= a <= 1e-10):
            raise InputError(f"source {name!r}: amplitude = {a!r}; allowed: a number in [0, 1e-10] (dimensionless strain)")
        amplitude = float(a)
    elif masses is not None and "distance" in src:
        amplitude = amplitude_from(*masses, _quantity(src, name, "distance", 0.0, None, lo_open=True), f)
    else:
        raise InputError(f"source {name!r}: give amplitude, or masses and distance")
    if "fdot" in src:
        fdot = _quantity(src, name, "fdot", -1e-6, 1e-6)
    else:
        fdot = gr_fdot(*masses, f) if masses is not None else 0.0
    if "inclination" not in src:
        raise InputError(f"source {name!r}: inclination is required ({{\"value\": x, \"unit\": \"deg\" or \"rad\"}})")
    meta = {k: src[k] for k in ("aliases", "references", "note") if k in src}
    if masses is not None:
        meta["masses_msun"] = masses
    return GalacticBinary(
        name=name, amplitude=amplitude, frequency=f, fdot=fdot,
        inclination=_quantity(src, name, "inclination", 0.0, math.pi),
        phase=_quantity(src, name, "phase", -4 * math.pi, 4 * math.pi) if "phase" in src else 0.0,
        t_ref=_quantity(src, name, "t_ref", -1e10, 1e10) if "t_ref" in src else 0.0,
        meta=meta, **_sky(src, name))


def _regular_file(path, name):
    """InputError unless ``path`` is an existing regular file (a FIFO or a device would block or never end)."""
    from orbits.base.validate import regular_input

    return os.stat(regular_input(path, f"{name}: file")).st_size


def _read_strain_hdf5(path, name):
    """(t, hplus, hcross) of an HDF5 strain table, validated by content (tdialgebra.io.filecheck's checks: links
    inside the file, real float 1-d datasets of one length <= MAX_STRAIN_SAMPLES, finite, |h| <= 1e-10)."""
    from tdialgebra.io import filecheck as fc
    from tdialgebra.io.hdf5 import open_hdf5

    where = str(path)  # filecheck's messages name the file, the dataset, the value and what is allowed
    f = open_hdf5(path, f"{name} file")
    try:
        missing = [d for d in ("t", "hplus", "hcross") if fc.dataset(f, d, where, required=False) is None]
        if missing:
            raise InputError(f"{name}: HDF5 file {str(path)!r} lacks dataset(s) {', '.join(missing)} (needs t, hplus, hcross)")
        ds = {d: fc.float_dataset(fc.dataset(f, d, where), d, where, shape=(None,)) for d in ("t", "hplus", "hcross")}
        n = ds["t"].shape[0]
        for d in ("hplus", "hcross"):
            if ds[d].shape != (n,):
                raise InputError(f"{name}: {where!r}: dataset {d} has {ds[d].shape[0]} samples and t has {n}; allowed: the same length")
        if n > MAX_STRAIN_SAMPLES:
            raise InputError(f"{name}: {where!r}: {n} samples; allowed: at most {MAX_STRAIN_SAMPLES}")
        out = (fc.read_checked(ds["t"], "t", where, abs_max=MAX_TABLE_TIME_S, unit="s"),
               fc.read_checked(ds["hplus"], "hplus", where, abs_max=1e-10),
               fc.read_checked(ds["hcross"], "hcross", where, abs_max=1e-10))
    except InputError:
        raise
    except Exception as exc:  # a damaged file can fail anywhere inside h5py
        raise InputError(f"{name}: {where!r} is damaged or truncated: {' '.join(str(exc).split())[:200]}") from None
    finally:
        f.close()
    return out


def read_strain_file(path, name="strain table"):
    """(t, hplus, hcross) from a text table (3 columns) or an HDF5 file (datasets t, hplus, hcross), validated
    by content: a regular file, bounded (MAX_STRAIN_SAMPLES, MAX_STRAIN_TEXT_BYTES), real finite numbers."""
    from tdialgebra.io.lisaorbits import is_lisaorbits_file

    size = _regular_file(path, name)
    if is_lisaorbits_file(path):
        return _read_strain_hdf5(path, name)
    if size > MAX_STRAIN_TEXT_BYTES:
        raise InputError(f"{name}: strain table {str(path)!r} is {size} bytes; allowed: at most {MAX_STRAIN_TEXT_BYTES}")
    try:
        with open(path, encoding="utf-8") as fh:
            rows = [line.split("#", 1)[0].replace(",", " ").split() for line in fh]
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{name}: cannot read strain table {path!r}: {getattr(exc, 'strerror', None) or exc}") from None
    rows = [r for r in rows if r]
    if len(rows) > MAX_STRAIN_SAMPLES:
        raise InputError(f"{name}: strain table {path!r} has {len(rows)} rows; allowed: at most {MAX_STRAIN_SAMPLES}")
    data = []
    for i, r in enumerate(rows):
        if len(r) != 3:
            raise InputError(f"{name}: {path!r} data row {i + 1} has {len(r)} columns; expected 3 (t [s], h+, hx)")
        try:
            data.append([float(x) for x in r])
        except ValueError:
            raise InputError(f"{name}: {path!r} data row {i + 1} is not three numbers: {' '.join(r)[:80]!r}") from None
    if not data:
        raise InputError(f"{name}: strain table {path!r} has no data rows")
    a = np.array(data)
    bad = ~np.isfinite(a) | (np.abs(a) > np.array([MAX_TABLE_TIME_S, 1e-10, 1e-10]))
    if bad.any():
        i, j = (int(k) for k in np.argwhere(bad)[0])
        allowed = f"|t| <= {MAX_TABLE_TIME_S:g} s" if j == 0 else "|h| <= 1e-10 (a strain)"
        raise InputError(f"{name}: {path!r} data row {i + 1} column {j + 1} ({('t', 'h+', 'hx')[j]}) = {float(a[i, j])!r}; "
                         f"allowed: finite numbers, {allowed}")
    return a[:, 0], a[:, 1], a[:, 2]


def strain_band(t, hplus, hcross):
    """(step [s], fraction of the power above half the Nyquist frequency, band edge [Hz]) of a strain table.

    The spectrum is the periodogram of both polarisations with a Hann window (so the table's abrupt ends do not
    spread power to high frequencies) on the table's median step (a non-uniform table is first interpolated
    linearly onto that grid, at most MAX_STRAIN_SAMPLES points); the band edge is where the cumulative power
    reaches :data:`BAND_POWER_FRACTION`. ``t`` strictly increasing (StrainTable's check)."""
    t = np.asarray(t, dtype=float)
    step = float(np.median(np.diff(t)))
    m = min(int((t[-1] - t[0]) / step) + 1, MAX_STRAIN_SAMPLES)
    step = (t[-1] - t[0]) / (m - 1)
    grid = t[0] + step * np.arange(m)
    window = np.hanning(m)
    power = sum(np.abs(np.fft.rfft(window * np.interp(grid, t, np.asarray(h, dtype=float)))) ** 2 for h in (hplus, hcross))
    f = np.fft.rfftfreq(m, step)
    total = float(power.sum())
    if not total > 0:
        return step, 0.0, 0.0
    above = float(power[f > 0.25 / step].sum()) / total
    edge = float(f[min(int(np.searchsorted(np.cumsum(power) / total, BAND_POWER_FRACTION)), f.size - 1)])
    return step, above, edge


def _check_sampled(t, hp, hc, name, path):
    """The band edge [Hz] of a strain table, or InputError if the table is under-sampled (it aliases)."""
    if t.size < 6 or np.any(np.diff(t) <= 0):
        return None  # StrainTable refuses it with its own message
    step, above, edge = strain_band(t, hp, hc)
    if above > MAX_POWER_ABOVE_HALF_NYQUIST:
        raise InputError(f"{name}: strain table {str(path)!r} has {100 * above:.3g} % of its power above half its Nyquist "
                         f"frequency (1 / (4 dt) = {0.25 / step:.6g} Hz at its step dt = {step:.6g} s): under-sampled, "
                         f"the wave aliases; allowed: at most {100 * MAX_POWER_ABOVE_HALF_NYQUIST:g} % (at least 4 "
                         "samples per cycle of its highest frequency)")
    return edge


def _table(src, name, base):
    unknown = sorted(set(src) - _TABLE_FIELDS)
    if unknown:
        raise InputError(f"source {name!r}: unknown field {unknown[0]!r}; allowed: {', '.join(sorted(_TABLE_FIELDS))}")
    if not isinstance(src.get("file"), str) or not src["file"].strip():
        raise InputError(f"source {name!r}: a strain_table needs \"file\": a path to a text or HDF5 table")
    path = src["file"] if os.path.isabs(src["file"]) else os.path.join(base, src["file"])
    t, hp, hc = read_strain_file(path, f"source {name!r}")
    meta = {k: src[k] for k in ("aliases", "references", "note") if k in src}
    meta["file"] = path
    meta["band_hz"] = _check_sampled(t, hp, hc, f"source {name!r}", path)
    return StrainTable(name=name, t=t, hplus=hp, hcross=hc, meta=meta, **_sky(src, name))


def check_name(name, what):
    """A source name or alias: text of 1..MAX_NAME_CHARS printable characters, not only spaces (names are
    printed on one line and written to CSV rows and HDF5 attributes: no control characters, NUL, surrogates or
    bidirectional overrides)."""
    if not isinstance(name, str) or not name.strip():
        raise InputError(f"{what} needs a \"name\" (text), got {name!r}"[:300])
    if len(name) > MAX_NAME_CHARS:
        raise InputError(f"{what}: name of {len(name)} characters ({name[:40]!r}...); allowed: at most {MAX_NAME_CHARS}")
    if not name.isprintable():
        bad = next(ch for ch in name if not ch.isprintable())
        raise InputError(f"{what}: name {name!r} contains the character {bad!r} (U+{ord(bad):04X}); allowed: printable "
                         "characters (no control, format or surrogate characters)")
    return name


def _unique_keys(what):
    def hook(pairs):
        out = {}
        for key, value in pairs:
            if key in out:
                raise InputError(f"{what}: the key {key!r} appears twice in one object; allowed: each key once "
                                 "(JSON readers would silently keep one of the values)")
            out[key] = value
        return out
    return hook


def decode_document(raw, what):
    """A SOURCES document from bytes: :func:`orbits.base.validate.loads_json`'s checks (UTF-8, size, depth, syntax),
    and every object's keys distinct."""
    loads_json(raw, what)
    return json.loads(raw.decode("utf-8") if isinstance(raw, bytes) else raw, object_pairs_hook=_unique_keys(what))


def sources_from_document(doc, what="sources", base="."):
    """Sources of a decoded JSON document (module docstring); ``base``: folder of relative table paths."""
    if isinstance(doc, dict):
        if doc.get("format", FORMAT) != FORMAT:
            raise InputError(f"{what}: format {doc.get('format')!r} is not {FORMAT!r}")
        items = doc.get("sources")
    else:
        items = doc
    if not isinstance(items, list) or not items:
        raise InputError(f"{what}: needs a non-empty list of sources (\"sources\": [...])")
    if len(items) > MAX_SOURCES:
        raise InputError(f"{what}: {len(items)} sources; allowed: at most {MAX_SOURCES}")
    out, names = [], set()
    for i, src in enumerate(items):
        if not isinstance(src, dict):
            raise InputError(f"{what}: source {i} is not an object")
        name = check_name(src.get("name"), f"{what}: source {i}")
        aliases = src.get("aliases", [])
        if not isinstance(aliases, list) or len(aliases) > 100:
            raise InputError(f"{what}: source {name!r}: aliases must be a list of at most 100 names, got {_show(aliases)}")
        for a in aliases:
            check_name(a, f"{what}: source {name!r} alias")
        if name in names:
            raise InputError(f"{what}: two sources are named {name!r}")
        names.add(name)
        kind = src.get("type")
        if kind == "galactic_binary":
            out.append(_binary(src, name))
        elif kind == "strain_table":
            out.append(_table(src, name, base))
        else:
            raise InputError(f"{what}: source {name!r} has type {kind!r}; allowed: galactic_binary, strain_table")
    return out


def _show(value, limit=60):
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + f"... ({len(text)} characters)"


def _key(name):
    return "".join(name.lower().split()).replace("_", "").replace("-", "").replace(".", "").replace("+", "")


def verification_binaries():
    """The built-in table (package data): a list of :class:`GalacticBinary`, RX J0806.3+1527 first."""
    raw = resources.files("tdialgebra.io.data").joinpath("verification_binaries.json").read_bytes()
    return sources_from_document(decode_document(raw, "the verification-binary table"), "the verification-binary table")


def verification_binary(name):
    """One row of the built-in table by name or alias (case, spaces, '.', '-', '+', '_' ignored)."""
    table = verification_binaries()
    want = _key(name)
    for vb in table:
        if want in {_key(vb.name)} | {_key(a) for a in vb.meta.get("aliases", [])}:
            return vb
    names = ", ".join(vb.meta.get("aliases", [vb.name])[0] for vb in table)
    raise InputError(f"no verification binary {_show(name)}; allowed: vb:all or vb: followed by one of {names}")


def load_sources(spec):
    """SOURCES argument -> list of sources: ``vb:all``, ``vb:NAME[,vb:NAME...]``, or a JSON file path."""
    if not isinstance(spec, str) or not spec.strip():
        raise InputError("give SOURCES: a JSON file of sources, vb:NAME (e.g. vb:J0806) or vb:all")
    spec = spec.strip()
    if spec.lower().startswith("vb:"):
        out = []
        for part in spec.split(","):
            part = part.strip()
            if not part.lower().startswith("vb:"):
                raise InputError(f"SOURCES {_show(spec)}: every comma-separated item must be vb:NAME, got {_show(part)}")
            name = part[3:].strip().strip('"')
            if name.lower() == "all":
                out.extend(verification_binaries())
            else:
                out.append(verification_binary(name))
        seen, unique = set(), []
        for s in out:
            if s.name not in seen:
                seen.add(s.name)
                unique.append(s)
        return unique
    if not os.path.exists(spec):
        raise InputError(f"SOURCES {spec!r} is neither an existing JSON file nor vb:NAME / vb:all")
    size = _regular_file(spec, "SOURCES")
    if size > MAX_JSON_BYTES:
        raise InputError(f"sources file {spec} is {size} bytes; allowed: at most {MAX_JSON_BYTES}")
    try:
        with open(spec, "rb") as fh:
            raw = fh.read(MAX_JSON_BYTES + 1)
    except OSError as exc:
        raise InputError(f"cannot read sources file {spec}: {exc.strerror or exc}") from None
    doc = decode_document(raw, f"sources file {spec}")
    return sources_from_document(doc, f"sources file {spec}", base=os.path.dirname(os.path.abspath(spec)))


def check_band(sources, t_start, t_end, fs=None):
    """InputError unless every source has a signal in [t_start, t_end] [s] that the request can represent.

    A galactic binary's frequency f(t) = f + fdot (t - t_ref) (the derivative of Phi / 2 pi,
    :class:`tdialgebra.evaluation.gw.sources.GalacticBinary`) is linear in t, so its extremes over the span are
    at the ends: it must stay > 0 (an fdot that drives f through zero is not a binary), and, when the signal is
    sampled at ``fs`` [Hz] (``gw-response``, ``simulate --gw``), below the Nyquist frequency fs / 2 (above it the
    samples would alias it to another frequency without a word). A strain table must overlap the span (outside
    its times it is zero: a table entirely outside gives an all-zero signal).
    """
    for s in sources:
        if isinstance(s, GalacticBinary):
            f0, f1 = (s.frequency + s.fdot * (t - s.t_ref) for t in (t_start, t_end))
            lo, hi = min(f0, f1), max(f0, f1)
            if lo <= 0:
                t_zero = s.t_ref - s.frequency / s.fdot
                raise InputError(f"source {s.name!r}: f = {s.frequency:g} Hz with fdot = {s.fdot:g} Hz/s reaches f = 0 "
                                 f"at t = {t_zero:.6g} s, inside the span {t_start:.6g} .. {t_end:.6g} s; allowed: "
                                 "f(t) = f + fdot (t - t_ref) > 0 over the span")
            if fs is not None and hi >= fs / 2:
                raise InputError(f"source {s.name!r}: frequency up to {hi:g} Hz over the span is not below the Nyquist "
                                 f"frequency {fs / 2:g} Hz of --fs {fs:g} (it would alias); allowed: f(t) < fs / 2 "
                                 "(raise --fs)")
        elif fs is not None and (s.meta.get("band_hz") or 0.0) >= fs / 2:
            raise InputError(f"source {s.name!r}: its strain table has power up to {s.meta['band_hz']:g} Hz "
                             f"({100 * BAND_POWER_FRACTION:g} % below it), not below the Nyquist frequency {fs / 2:g} Hz "
                             f"of --fs {fs:g} (it would alias); allowed: a table band below fs / 2 (raise --fs)")
        elif s.span[1] < t_start or s.span[0] > t_end:
            raise InputError(f"source {s.name!r}: its strain table spans {s.span[0]:.6g} .. {s.span[1]:.6g} s, outside "
                             f"the requested {t_start:.6g} .. {t_end:.6g} s (the signal would be zero); allowed: a table "
                             "that overlaps the span")
    return sources


def strain_files(sources):
    """The files the strain tables among ``sources`` were read from (inputs an output must not replace)."""
    return [s.meta["file"] for s in sources if isinstance(s, StrainTable) and s.meta.get("file")]


def source_record(source):
    """A JSON-ready description of a source (SI values, for file attributes and reports)."""
    rec = {"name": source.name, "type": "galactic_binary" if isinstance(source, GalacticBinary) else "strain_table",
           "ecliptic_latitude_rad": source.ecliptic_latitude, "ecliptic_longitude_rad": source.ecliptic_longitude,
           "polarisation_rad": source.polarisation}
    if isinstance(source, GalacticBinary):
        rec.update(amplitude=source.amplitude, frequency_hz=source.frequency, fdot_hz_per_s=source.fdot,
                   inclination_rad=source.inclination, phase_rad=source.phase, t_ref_s=source.t_ref)
    else:
        rec.update(file=source.meta.get("file", ""), t_span_s=list(source.span))
    return rec


__all__ = ["FORMAT", "load_sources", "check_band", "strain_files", "check_name", "decode_document",
           "verification_binaries", "verification_binary", "sources_from_document", "read_strain_file", "amplitude_from",
           "gr_fdot", "source_record", "GM_SUN", "PARSEC"]
