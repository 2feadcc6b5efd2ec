"""Every HDF5 data and orbit file validated by content before any numeric use (issue 19), one function per format.

=================================  ==========================================  ==========================================
format                             validator                                   called by
=================================  ==========================================  ==========================================
measurement file (``simulate``)    :func:`check_measurement_file`              :class:`tdialgebra.io.hdf5.MeasurementFile`
its samples, window by window      :func:`check_samples`                       ``MeasurementFile.read``
TDI file (``tdi``)                 :func:`check_tdi_file`                      :func:`tdialgebra.io.hdf5.read_tdi`
lisaorbits orbit file              :func:`check_lisaorbits_file`               :class:`tdialgebra.io.lisaorbits.LisaOrbitsArms`
LISA Instrument measurement file   :func:`check_instrument_file`               ``InstrumentMeasurements.__init__``
=================================  ==========================================  ==========================================

What is checked, for every object read:

- **links**: each component of a dataset's path is a hard link, or a soft link that resolves inside the same
  file (followed at most :data:`MAX_SOFT_LINKS` deep, so a cycle is refused); external links (to other files,
  in any folder) are refused, and so are datasets whose raw data live in another file (``external`` storage)
  or are assembled from other files (virtual datasets);
- **kinds**: a dataset where a dataset is expected, a group where a group is;
- **types and shapes**: real floating-point samples (complex, boolean, integer, string and compound data are
  refused: a complex sample's imaginary part would be silently dropped), the shape the format prescribes,
  zero-length and 0-d datasets refused where a series is expected;
- **values**: finite, inside the physical ranges of :mod:`orbits.base.validate` (light times positive and below
  :data:`orbits.base.validate.LIGHT_TIME_S`, rates below :data:`orbits.base.validate.LIGHT_TIME_RATE`, sampling
  frequencies in :data:`orbits.base.validate.FS_HZ`, fractional-frequency samples at most
  :data:`orbits.base.validate.MAX_FRACTIONAL_FREQUENCY` in magnitude);
- **attributes**: real numbers (not text, not booleans) for numbers, UTF-8 text of bounded size
  (:data:`MAX_ATTRIBUTE_BYTES`; ``metadata_json`` up to :data:`orbits.base.validate.MAX_JSON_BYTES`) for text,
  enumerated attributes one of their values (``model``: "paper" or "physical"; a lisaorbits ``version`` of a
  supported major version).

A bad file raises :class:`orbits.base.errors.InputError` naming the file, the dataset or attribute, the value and
what is allowed (one line ``tqtdi: error: ...``, exit 2, at the command line). The checks are vectorised and
read large series in blocks of :data:`BLOCK` samples (bounded memory).
"""

import math
import posixpath
import re

import numpy as np

from orbits.base import validate as v
from orbits.base.errors import InputError
from orbits.links import LINK_OF_LISA, LINKS, LISA_LINK_ORDER
from tdialgebra.algebra.available import available_links, missing_links
from tdialgebra.io.instrument_metadata import check_instrument_metadata, check_unique_keys

#: Soft links followed inside a file before giving up (a cycle ``a -> b -> a`` is refused, not followed forever).
MAX_SOFT_LINKS = 8
#: Largest text or numeric attribute read [bytes] (our files' attributes are a few hundred bytes; LISA
#: Instrument's ``metadata_json`` may be longer and is bounded by :data:`orbits.base.validate.MAX_JSON_BYTES`).
MAX_ATTRIBUTE_BYTES = 1 << 20
#: Samples per block when a series is checked (8 MB of float64).
BLOCK = 1 << 20
#: Largest HDF5 chunk [bytes] of a series: reading any window decompresses whole chunks, so one chunk of
#: gigabytes would make every small read a gigabyte read (ours are 512 kB: 2**16 float64 samples).
MAX_CHUNK_BYTES = 256 << 20
#: Sample times [s] from the epoch: at most 1e11 s (3,000 years) in magnitude.
MAX_TIME_S = 1e11
#: Models of a measurement file (tdialgebra.evaluation.timedomain.simulate.MODELS, TM_MODELS).
MODELS = ("paper", "physical")
TM_MODELS = ("paper", "per-arm")
#: lisaorbits file versions read: the 2.x and 3.x layouts (the 1.x layout lacks ``tcb/ltt``).
LISAORBITS_MAJOR = (2, 3)
_VERSION = re.compile(r"^v?(\d{1,3})\.(\d{1,3})(?:\.(\d{1,4}))?(?:[.+\-]?[A-Za-z0-9.+\-]{0,40})?$")


def _h5py():
    import h5py

    return h5py


class _Said(str):
    """A description shown as is in a message (not quoted)."""

    def __repr__(self):
        return str(self)


def _show(value, limit=60):
    if isinstance(value, np.generic) and not isinstance(value, (np.bytes_, np.str_)):
        value = value.item()
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + f"... ({len(text)} characters)"


def _refuse(path, what, value, allowed):
    return InputError(f"{str(path)!r}: {what} = {_show(value)}; allowed: {allowed}")


# ----------------------------------------------------------------------------------------------- objects

def _resolve(h5, name, path, depth=0):
    """The object at absolute ``name`` in ``h5`` (or None if absent), walking each path component and refusing
    external links, dangling soft links and soft-link chains deeper than :data:`MAX_SOFT_LINKS`."""
    h5py = _h5py()
    if depth > MAX_SOFT_LINKS:
        raise InputError(f"{str(path)!r}: {name} is reached through more than {MAX_SOFT_LINKS} soft links (a cycle?); "
                         "allowed: objects inside the file")
    obj = h5["/"]
    here = "/"
    for part in [p for p in name.split("/") if p]:
        if not isinstance(obj, h5py.Group):
            return None
        try:
            link = obj.get(part, getlink=True)
        except (KeyError, OSError, ValueError, TypeError, UnicodeError):
            link = None
        if link is None:
            return None
        where = posixpath.join(here, part)
        if isinstance(link, h5py.ExternalLink):
            raise InputError(f"{str(path)!r}: {where} is an external link to {_show(link.filename)}:{_show(link.path)}; "
                             "allowed: objects inside the file (external links are not followed)")
        if isinstance(link, h5py.SoftLink):
            target = link.path if link.path.startswith("/") else posixpath.join(here, link.path)
            target = posixpath.normpath(target)
            obj = _resolve(h5, target, path, depth + 1)
            if obj is None:
                raise InputError(f"{str(path)!r}: {where} is a soft link to {_show(link.path)}, which does not exist "
                                 "in the file; allowed: links to objects inside the file")
        elif isinstance(link, h5py.HardLink):
            try:
                obj = obj[part]
            except (KeyError, OSError, ValueError) as exc:
                raise InputError(f"{str(path)!r}: {where} cannot be opened ({exc}); the file is damaged") from None
        else:  # user-defined link classes
            raise InputError(f"{str(path)!r}: {where} is a {type(link).__name__}; allowed: datasets and groups")
        here = where
    return obj


def dataset(h5, name, path, required=True):
    """The dataset ``name`` of the open file ``h5`` (links and storage checked, module docstring), or None if it
    is absent and not ``required``."""
    h5py = _h5py()
    obj = _resolve(h5, name, path)
    if obj is None:
        if required:
            raise InputError(f"{str(path)!r} lacks the dataset {name}")
        return None
    if not isinstance(obj, h5py.Dataset):
        raise InputError(f"{str(path)!r}: {name} is a {type(obj).__name__.lower()}; allowed: a dataset")
    try:
        external = obj.external
        virtual = obj.is_virtual
    except (OSError, ValueError, RuntimeError):
        external, virtual = None, False
    if external:
        raise InputError(f"{str(path)!r}: dataset {name} stores its data in another file ({_show(external[0][0])}); "
                         "allowed: data inside the file")
    if virtual:
        raise InputError(f"{str(path)!r}: dataset {name} is a virtual dataset (data mapped from other files or "
                         "datasets); allowed: data stored in the dataset")
    return obj


def group(h5, name, path, required=True):
    """The group ``name`` (links checked), or None if absent and not ``required``."""
    h5py = _h5py()
    obj = _resolve(h5, name, path)
    if obj is None:
        if required:
            raise InputError(f"{str(path)!r} lacks the group {name}")
        return None
    if not isinstance(obj, h5py.Group):
        raise InputError(f"{str(path)!r}: {name} is a dataset; allowed: a group")
    return obj


def float_dataset(ds, name, path, shape=None, allow_scalar=False):
    """``ds`` if its samples are real floating-point numbers (float32 or float64) of ``shape`` (``None`` entries
    match any length; a 0-d dataset only if ``allow_scalar``); else InputError."""
    dt = ds.dtype
    if dt.kind != "f" or dt.itemsize not in (4, 8):
        kind = {"c": "complex", "b": "boolean", "i": "integer", "u": "integer", "S": "byte-string", "O": "string",
                "U": "string", "V": "compound or opaque", "f": f"{8 * dt.itemsize}-bit float"}.get(dt.kind, str(dt))
        raise _refuse(path, f"dataset {name} type", _Said(f"{kind} ({dt})"), "real float32 or float64 samples")
    if ds.shape is None:  # an HDF5 null dataspace
        raise _refuse(path, f"dataset {name} shape", _Said("null (no dataspace)"), f"shape {shape}")
    if ds.ndim == 0 and allow_scalar:
        return _allocated(ds, name, path)
    if shape is not None:
        ok = len(ds.shape) == len(shape) and all(want is None or got == want for got, want in zip(ds.shape, shape))
        if not ok:
            want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
            raise _refuse(path, f"dataset {name} shape", ds.shape, f"{want}" + (" or a scalar" if allow_scalar else ""))
    return _allocated(ds, name, path)


def _allocated(ds, name, path):
    """``ds`` unless it is uncompressed and stores fewer bytes than its shape needs: a dataset declared with
    (say) 1e9 samples whose chunks were never written is a file of a few kB that would read as gigabytes of
    fill values (hours of processing of no data)."""
    try:
        filters = ds.id.get_create_plist().get_nfilters()
        stored = ds.id.get_storage_size()
    except Exception:  # noqa: BLE001 - a damaged dataset: its reads will fail and say so
        return ds
    need = int(np.prod(ds.shape, dtype=np.int64)) * ds.dtype.itemsize
    chunk = int(np.prod(ds.chunks, dtype=np.int64)) * ds.dtype.itemsize if ds.chunks else 0
    if chunk > MAX_CHUNK_BYTES:
        raise _refuse(path, f"dataset {name} chunks", _Said(f"{ds.chunks} ({chunk} bytes)"),
                      f"chunks of at most {MAX_CHUNK_BYTES} bytes (a read decompresses whole chunks)")
    if filters == 0 and stored < need:
        raise _refuse(path, f"dataset {name} storage", _Said(f"{stored} of its {need} bytes"),
                      "every sample written (chunks that were never written hold no data)")
    return ds


def check_regular_file(path, what="file"):
    """InputError unless ``path`` is a path to a readable regular file (:func:`orbits.base.validate.regular_input`: a
    FIFO or a device would block or never end a read, a folder or a symbolic-link loop fails inside h5py); a
    missing path is left to the reader's own message."""
    v.regular_input(path, what, missing_ok=True)


def check_values(values, name, path, lo=None, hi=None, unit="", lo_open=False, index0=0, abs_max=None,
                 allow_nan=False):
    """InputError unless every value is finite and inside [lo, hi] (``lo_open``: > lo; ``abs_max``: |value| <=
    abs_max); names the dataset, the first bad sample (its index, offset by ``index0``) and its value.
    ``allow_nan``: a NaN is a missing sample (a gap, :data:`GAP_RULE`) and passes; infinities never do."""
    a = np.asarray(values)
    bad = np.isinf(a) if allow_nan else ~np.isfinite(a)
    if abs_max is not None:
        bad |= np.abs(a) > abs_max
    if lo is not None:
        bad |= (a <= lo) if lo_open else (a < lo)
    if hi is not None:
        bad |= a > hi
    if bad.any():
        flat = int(np.argmax(bad.ravel()))
        where = np.unravel_index(flat, a.shape) if a.ndim > 1 else (flat + index0,)
        if a.ndim > 1:
            where = (where[0] + index0,) + tuple(where[1:])
        if abs_max is not None:
            allowed = f"finite values with |value| <= {abs_max:g}{' ' + unit if unit else ''}"
            allowed += " or NaN (a missing sample)" if allow_nan else ""
        elif lo is None and hi is None:
            allowed = "finite values"
        else:
            allowed = "finite values " + v._allowed(lo, hi, unit, lo_open, what="").strip()
        raise _refuse(path, f"dataset {name}[{', '.join(map(str, where))}]", float(a.ravel()[flat]),
                      f"{allowed} ({int(np.count_nonzero(bad))} bad sample(s))")
    return a


def read_checked(ds, name, path, keep=True, **bounds):
    """The whole dataset as float64, checked block by block along its first axis (:func:`check_values`);
    ``keep=False`` checks it without keeping it (memory: one block), returns None."""
    n = ds.shape[0] if ds.ndim else 1
    if not keep:
        if ds.ndim == 0:
            check_values(np.asarray(ds[()], dtype=float), name, path, **bounds)
            return None
        out = _Discard()
    else:
        out = np.empty(ds.shape, dtype=float)
    if ds.ndim == 0:
        out[()] = check_values(np.asarray(ds[()], dtype=float), name, path, **bounds)
        return out
    rows = max(1, BLOCK // max(1, int(np.prod(ds.shape[1:]))))
    for i in range(0, n, rows):
        try:
            block = np.asarray(ds[i:i + rows], dtype=float)
        except (OSError, ValueError, TypeError) as exc:
            raise InputError(f"{str(path)!r}: dataset {name} cannot be read ({' '.join(str(exc).split())[:200]}); "
                             "the file is damaged or truncated") from None
        out[i:i + rows] = check_values(block, name, path, index0=i, **bounds)
    return out if keep else None


class _Discard:
    """A sink for :func:`read_checked` without ``keep``: assignments are dropped."""

    def __setitem__(self, key, value):
        pass


# -------------------------------------------------------------------------------------------- attributes

_MISSING = object()


def _plain_attr(h5, key, path):
    """Attribute ``key`` as a str (UTF-8 decoded), int, float or bool, or None when it is none of these (an
    unreadable or non-scalar attribute, bytes that are not UTF-8): the attributes worth passing on."""
    try:
        value = _scalar(_attr(h5, key, path))
    except InputError:
        return None
    if isinstance(value, (bytes, np.bytes_)):
        try:
            value = bytes(value).decode("utf-8")
        except UnicodeDecodeError:
            return None
    if isinstance(value, np.generic):
        value = value.item()
    return value if isinstance(value, (str, int, float, bool)) else None


def _attr(obj, name, path, where="", required=True, limit=MAX_ATTRIBUTE_BYTES):
    """The raw value of attribute ``name`` of ``obj`` (size-checked before it is read), or _MISSING."""
    h5py = _h5py()
    label = f"attribute {where}{name}"
    try:
        present = name in obj.attrs
    except (OSError, ValueError, TypeError, UnicodeError):
        present = False
    if not present:
        if required:
            raise InputError(f"{str(path)!r} lacks the {label}")
        return _MISSING
    try:
        size = obj.attrs.get_id(name).get_storage_size()
    except Exception:  # noqa: BLE001 - h5py raises RuntimeError for a null (empty) attribute
        size = 0
    if size > limit:
        raise _refuse(path, f"{label} size", _Said(f"{size} bytes"), f"at most {limit} bytes")
    try:
        value = obj.attrs[name]
    except (OSError, ValueError, TypeError, UnicodeError) as exc:
        raise InputError(f"{str(path)!r}: {label} cannot be read ({' '.join(str(exc).split())[:160]}); "
                         "allowed: a scalar number or UTF-8 text") from None
    if isinstance(value, h5py.Empty):
        raise _refuse(path, label, _Said("an empty (null) attribute"), "a scalar value")
    return value


def _scalar(value):
    if isinstance(value, np.ndarray):
        if value.ndim == 0:
            return value[()]
        return value  # an array: refused by the callers
    return value


def attr_text(obj, name, path, where="", required=True, allowed=None, default=None, limit=MAX_ATTRIBUTE_BYTES,
              max_chars=None):
    """Attribute ``name`` as text: a scalar str or UTF-8 bytes (one of ``allowed`` if given); ``default`` if it
    is absent and not ``required``."""
    raw = _attr(obj, name, path, where, required, limit)
    if raw is _MISSING:
        return default
    value = _scalar(raw)
    label = f"attribute {where}{name}"
    if isinstance(value, (bytes, np.bytes_)):
        try:
            value = bytes(value).decode("utf-8")
        except UnicodeDecodeError as exc:
            raise _refuse(path, label, bytes(value)[:40], f"UTF-8 text (byte {exc.start} is not UTF-8)") from None
    if isinstance(value, str):
        try:
            value.encode("utf-8")  # h5py decodes invalid UTF-8 of a vlen string with surrogate escapes
        except UnicodeEncodeError as exc:
            raise _refuse(path, label, value[:40], f"UTF-8 text (character {exc.start} is not UTF-8)") from None
    if not isinstance(value, str):
        what = f"an array of shape {value.shape}" if isinstance(value, np.ndarray) else type(value).__name__
        raise _refuse(path, f"{label} type", _Said(what), "text" + (f": {', '.join(map(repr, allowed))}" if allowed else ""))
    if len(value) > limit // 4 and len(value.encode("utf-8")) > limit:  # variable-length text: its size is known
        raise _refuse(path, f"{label} size", _Said(f"{len(value.encode('utf-8'))} bytes"), f"at most {limit} bytes")
    if max_chars is not None and len(value) > max_chars:
        raise _refuse(path, f"{label} length", len(value), f"at most {max_chars} characters")
    if allowed is not None and value not in allowed:
        raise _refuse(path, label, value, " or ".join(map(repr, allowed)))
    return value


def _real(value):
    """A Python float/int of a real scalar (not bool, not text), else None."""
    if isinstance(value, (bool, np.bool_)):
        return None
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    return None


def attr_number(obj, name, path, lo=None, hi=None, unit="", lo_open=False, integer=False, where="", required=True,
                default=None):
    """Attribute ``name`` as a finite real number in [lo, hi] (an integer if ``integer``); text, booleans,
    arrays and complex numbers are refused."""
    raw = _attr(obj, name, path, where, required)
    if raw is _MISSING:
        return default
    return number(_scalar(raw), f"attribute {where}{name}", path, lo, hi, unit, lo_open, integer)


def number(value, label, path, lo=None, hi=None, unit="", lo_open=False, integer=False):
    """``value`` (from an attribute or a JSON document) as a finite real number in [lo, hi], else InputError."""
    x = _real(value)
    kind = "an integer" if integer else "a number"
    allowed = v._allowed(lo, hi, unit, lo_open, what=kind)
    if x is None:
        what = _Said(f"an array of shape {value.shape}") if isinstance(value, np.ndarray) else value
        raise _refuse(path, f"{label}", what, f"{allowed} (a number, not {type(value).__name__})")
    ok = math.isfinite(x)
    if ok and lo is not None:
        ok = x > lo if lo_open else x >= lo
    if ok and hi is not None:
        ok = x <= hi
    if ok and integer and isinstance(x, float):
        ok = x.is_integer()
    if not ok:
        raise _refuse(path, label, x if isinstance(x, float) or abs(x) < 10**18 else float(x), allowed)
    return int(x) if integer else x


def attr_bool(obj, name, path, where="", required=False, default=None):
    """Attribute ``name`` as a boolean (stored as a boolean or as the integer 0 or 1)."""
    raw = _attr(obj, name, path, where, required)
    if raw is _MISSING:
        return default
    value = _scalar(raw)
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)) and int(value) in (0, 1):
        return bool(value)
    raise _refuse(path, f"attribute {where}{name}", value, "a boolean (true or false)")


# ------------------------------------------------------------------------------------ measurement files

#: The gap rule of measurement files (issue 26; docs/howto/gaps.md).
GAP_RULE = ("a sample is missing where a series holds NaN or where the file's root dataset 'mask' (uint8 or "
            "boolean, one value per sample, 1 valid, 0 missing) holds 0; infinities and out-of-range values are refused")
#: Name of the mask dataset, at the root of this toolkit's measurement files and of LISA Instrument files.
MASK_DATASET = "mask"


def check_samples(values, link, path, index0=0):
    """A window of one link's samples [fractional frequency]: |y| <= MAX_FRACTIONAL_FREQUENCY, or NaN (a missing
    sample, :data:`GAP_RULE`); infinities refused."""
    return check_values(values, link, path, index0=index0, abs_max=v.MAX_FRACTIONAL_FREQUENCY, allow_nan=True)


def mask_dataset(h5, path, n):
    """The root dataset :data:`MASK_DATASET` of an open file checked by kind (:func:`dataset`: inside the file),
    type (boolean, or 8-bit integers) and shape (n,), or None if the file has none; its values (0 or 1) are
    checked as they are read (:func:`check_mask_values`). A mask that lies about its length or type is refused."""
    ds = dataset(h5, MASK_DATASET, path, required=False)
    if ds is None:
        return None
    dt = ds.dtype
    if not (dt.kind == "b" or (dt.kind in "ui" and dt.itemsize == 1)):
        raise _refuse(path, f"dataset {MASK_DATASET} type", _Said(str(dt)),
                      "uint8 or boolean samples (1 valid, 0 missing)")
    if ds.shape != (n,):
        raise _refuse(path, f"dataset {MASK_DATASET} shape", ds.shape, f"({n},): one value per sample of the series")
    return _allocated(ds, MASK_DATASET, path)


def check_mask_values(values, path, index0=0):
    """A window of the mask as booleans (True = valid); InputError naming the first value other than 0 or 1."""
    a = np.asarray(values)
    bad = (a != 0) & (a != 1)
    if bad.any():
        k = int(np.argmax(bad))
        raise _refuse(path, f"dataset {MASK_DATASET}[{k + index0}]", int(a[k]),
                      f"0 (missing) or 1 (valid) ({int(np.count_nonzero(bad))} bad value(s))")
    return a.astype(bool)


def _distinct(datasets, path):
    """InputError if two of the named datasets are the same HDF5 object (one dataset hard-linked twice)."""
    seen = {}
    for name, ds in datasets.items():
        key = ds.id
        for other, other_key in seen.items():
            if key == other_key:
                raise InputError(f"{str(path)!r}: datasets {other} and {name} are the same object (one dataset linked "
                                 "twice); allowed: a separate series per link")
        seen[name] = key


def check_measurement_file(h5, path, fmt):
    """Validate an open measurement file (``tqtdi simulate``; :mod:`tdialgebra.io.hdf5`) and return its metadata:
    ``t0``, ``fs``, ``n``, ``model``, ``tm_model``, ``attrs`` (the known attributes, validated) and
    ``light_times`` (None, or (t, {link: L}, {link: Ldot}) as validated float64 arrays).

    The sample values are checked window by window as they are read (:func:`check_samples`).
    """
    got = attr_text(h5, "format", path, required=False, default=None, max_chars=200)
    if got != fmt:
        raise InputError(f"{str(path)!r} is not a tqtdi measurement file (format {got!r}; expected {fmt!r}, written "
                         "by 'tqtdi simulate')")
    if not attr_bool(h5, "complete", path, default=False):
        raise InputError(f"{str(path)!r} is incomplete (the writer did not finish)")
    attr_number(h5, "version", path, 1, 1, integer=True)
    fs = attr_number(h5, "fs", path, *v.FS_HZ)
    n = attr_number(h5, "n", path, 1, v.MAX_FILE_SAMPLES, integer=True)
    t0 = attr_number(h5, "t0", path, -MAX_TIME_S, MAX_TIME_S, "s")
    model = attr_text(h5, "model", path, allowed=MODELS)
    tm_model = attr_text(h5, "tm_model", path, required=False, default="per-arm", allowed=TM_MODELS)
    attrs = {"format": fmt, "version": 1, "t0": t0, "fs": fs, "n": n, "model": model, "tm_model": tm_model,
             "complete": True}
    units = attr_text(h5, "units", path, required=False, allowed=("fractional frequency",))
    if units is not None:
        attrs["units"] = units
    seed = attr_number(h5, "seed", path, 0, 2**63 - 1, integer=True, required=False)
    if seed is not None:
        attrs["seed"] = seed
    for switch in ("laser", "tm", "oms"):
        value = attr_bool(h5, switch, path)
        if value is not None:
            attrs[switch] = value
    for key in ("orbit", "lisa_index"):
        value = attr_text(h5, key, path, required=False)
        if value is not None:
            attrs[key] = value
    # a lost link (issue 26): flagged by the attribute lost_links ("1,2'"); its series may then be absent
    flagged = attr_text(h5, "lost_links", path, required=False, default="", max_chars=40)
    try:
        lost = set(missing_links(available_links(without=flagged))) if flagged.strip() else set()
    except InputError as exc:
        raise InputError(f"{str(path)!r}: attribute lost_links = {flagged!r}: {exc}") from None
    links = {}
    for link in LINKS:
        ds = dataset(h5, link, path, required=False)
        if ds is None and link not in lost:  # an absent series is a damaged file unless the file says it is lost
            missing = [name for name in LINKS if name not in lost and _resolve(h5, name, path) is None]
            raise InputError(f"{str(path)!r} lacks the series of links {missing} (a lost link is flagged by the "
                             f"attribute lost_links, e.g. {missing[0]!r}; its series may then be absent)")
        if ds is None:
            continue
        if link not in lost:
            links[link] = float_dataset(ds, link, path, shape=(n,))
    if not links:
        raise InputError(f"{str(path)!r} lacks the series of every link")
    lost = tuple(link for link in LINKS if link in lost)
    if lost:
        attrs["lost_links"] = ",".join(lost)
    _distinct(links, path)
    return {"t0": t0, "fs": fs, "n": n, "model": model, "tm_model": tm_model, "attrs": attrs, "lost_links": lost,
            "light_times": _stored_light_times(h5, path, t0, t0 + (n - 1) / fs)}


def _stored_light_times(h5, path, t_first, t_last):
    g = group(h5, "light_times", path, required=False)
    if g is None:
        return None
    t_ds = float_dataset(dataset(h5, "light_times/t", path), "light_times/t", path, shape=(None,))
    m = t_ds.shape[0]
    if not 2 <= m <= v.MAX_SAMPLES:
        raise _refuse(path, "dataset light_times/t length", m, f"2 to {v.MAX_SAMPLES} grid points")
    t = read_checked(t_ds, "light_times/t", path, lo=-MAX_TIME_S, hi=MAX_TIME_S, unit="s")
    step = np.diff(t)
    h = float(step[0])
    if not h > 0 or np.max(np.abs(step - h)) > 1e-9 * max(h, abs(t[0]), abs(t[-1])):
        k = int(np.argmax(np.abs(step - h))) if h > 0 else 0
        raise _refuse(path, f"dataset light_times/t[{k + 1}]", float(t[k + 1]),
                      f"a uniform increasing grid (step {h:g} s from t[0] = {float(t[0]):g} s)")
    if t[0] > t_first or t[-1] < t_last:
        raise InputError(f"{str(path)!r}: stored light times cover {float(t[0]):.6g} .. {float(t[-1]):.6g} s; allowed: "
                         f"a grid covering the data, {t_first:.6g} .. {t_last:.6g} s")
    L, Ld = {}, {}
    lo_L, hi_L, _ = v.LIGHT_TIME_S
    for link in LINKS:
        name = f"light_times/L/{link}"
        L[link] = read_checked(float_dataset(dataset(h5, name, path), name, path, shape=(m,)), name, path,
                               lo=lo_L, hi=hi_L, unit="s")
        name = f"light_times/Ldot/{link}"
        Ld[link] = read_checked(float_dataset(dataset(h5, name, path), name, path, shape=(m,)), name, path,
                                abs_max=v.LIGHT_TIME_RATE, unit="s/s")
    return t, L, Ld


#: At most this many descriptive attributes of a TDI file are passed on (the writer stores about 20).
MAX_DESCRIPTIVE_ATTRS = 100


def _descriptive_attrs(h5, path, skip):
    """The TDI file's other attributes that describe the run (the time axis, the delay source, the corrections
    applied to a LISA Instrument file, ...), passed on only as what they are: a boolean, a finite real number, or
    UTF-8 text within the attribute size bound. Anything else is left out, never interpreted."""
    out = {}
    for name in list(h5.attrs.keys())[:MAX_DESCRIPTIVE_ATTRS]:
        if name in skip or not isinstance(name, str) or not name.isidentifier():
            continue
        try:
            raw = _scalar(h5.attrs[name])
        except (OSError, TypeError, ValueError, KeyError):
            continue
        if isinstance(raw, (bool, np.bool_)):
            out[name] = bool(raw)
        elif isinstance(raw, (int, float, np.integer, np.floating)) and np.isfinite(raw):
            out[name] = raw.item() if isinstance(raw, np.generic) else raw
        elif isinstance(raw, (str, bytes, np.bytes_)):
            try:
                out[name] = attr_text(h5, name, path, required=False, max_chars=10_000)
            except InputError:
                continue
    return out


def check_tdi_file(h5, path, fmt):
    """Validate an open TDI file (``tqtdi tdi``) and return ``(attrs, values)``: the known attributes validated,
    the output as float64 (NaN allowed only outside the valid span [valid_lo, valid_hi))."""
    got = attr_text(h5, "format", path, required=False, default=None, max_chars=200)
    if got != fmt:
        raise InputError(f"{str(path)!r} is not a tqtdi TDI file (format {got!r}; expected {fmt!r}, written by "
                         "'tqtdi tdi')")
    if not attr_bool(h5, "complete", path, default=False):
        raise InputError(f"{str(path)!r} is incomplete (the writer did not finish)")
    ds = float_dataset(dataset(h5, "tdi", path), "tdi", path, shape=(None,))
    n = ds.shape[0]
    if not 1 <= n <= v.MAX_FILE_SAMPLES:
        raise _refuse(path, "dataset tdi length", n, f"1 to {v.MAX_FILE_SAMPLES} samples")
    attrs = {"format": fmt, "version": attr_number(h5, "version", path, 1, 1, integer=True), "complete": True,
             "t0": attr_number(h5, "t0", path, -MAX_TIME_S, MAX_TIME_S, "s"),
             "fs": attr_number(h5, "fs", path, *v.FS_HZ),
             "model": attr_text(h5, "model", path, allowed=MODELS)}
    lo = attr_number(h5, "valid_lo", path, 0, n, integer=True)
    hi = attr_number(h5, "valid_hi", path, lo, n, integer=True)
    attrs.update(valid_lo=lo, valid_hi=hi)
    for key in ("name", "loop", "data_file", "units"):
        value = attr_text(h5, key, path, required=False)
        if value is not None:
            attrs[key] = value
    for key in ("anchor", "order"):
        value = attr_number(h5, key, path, 0, 10_000, integer=True, required=False)
        if value is not None:
            attrs[key] = value
    doppler = attr_bool(h5, "doppler", path)
    if doppler is not None:
        attrs["doppler"] = doppler
    attrs.update(_descriptive_attrs(h5, path, skip=set(attrs)))
    try:
        values = np.asarray(ds[()], dtype=float)
    except (OSError, ValueError) as exc:
        raise InputError(f"{str(path)!r}: dataset tdi cannot be read ({exc}); the file is damaged") from None
    check_values(values[lo:hi], "tdi", path, index0=lo, abs_max=v.MAX_FRACTIONAL_FREQUENCY)
    mask = mask_dataset(h5, path, n)
    if mask is not None:  # issue 26: 1 where the output is valid (0 at the edges and where a gap reached)
        attrs["mask"] = check_mask_values(mask[()], path)
    return attrs, values


# ---------------------------------------------------------------------------------------- lisaorbits files

#: Largest disagreement of a file's stored rates with the central differences of its values, relative to the
#: largest stored rate (on top of the differences' own truncation error, estimated from the third differences).
#: lisaorbits 2.4's KeplerianOrbits files (dt = 6 h) use 0.8 % (ltt, d_ltt) and 0.3 % (x, v) of the tolerance.
DERIVATIVE_TOLERANCE = 1e-3


def derivative_mismatch(values, rates, dt):
    """(largest |rate - central difference|, tolerance, its index) of samples ``values`` and their stored time
    derivatives ``rates`` (same shape, time first) on a grid of step ``dt``.

    At the interior samples k the central difference ``(y[k+1] - y[k-1]) / (2 dt)`` equals ``y'[k]`` up to its
    truncation error ``dt**2 / 6 |y'''|`` (Taylor); ``y'''`` is estimated by the third differences. The tolerance is
    ``DERIVATIVE_TOLERANCE max|rate| + dt**2 / 2 max|y'''| + rounding`` (three times the truncation term)."""
    if values.shape[0] < 3:
        return 0.0, math.inf, None, 0.0
    central = (values[2:] - values[:-2]) / (2.0 * dt)
    third = float(np.abs(np.diff(values, n=3, axis=0)).max()) / dt ** 3 if values.shape[0] >= 4 else 0.0
    tol = (DERIVATIVE_TOLERANCE * float(np.abs(rates).max()) + dt ** 2 / 2.0 * third
           + 8 * np.finfo(float).eps * float(np.abs(values).max()) / dt)
    err = np.abs(rates[1:-1] - central)
    k = np.unravel_index(int(np.argmax(err)), err.shape)
    return float(err[k]), tol, (int(k[0]) + 1,) + tuple(int(i) for i in k[1:]), float(central[k])


def check_derivative(values, rates, dt, values_name, rates_name, path, unit):
    """InputError unless the dataset ``rates_name`` is the time derivative of ``values_name``
    (:func:`derivative_mismatch`): the readers interpolate with both as cubic Hermite values and slopes, so an
    inconsistent rate bends every interpolated value between samples."""
    out = derivative_mismatch(values, rates, dt)
    err, tol, k = out[:3]
    if err > tol:
        n, rest = k[0], k[1:]
        where = f"sample {n}" + (f", column {rest[0]}" if len(rest) == 1 else f", index {rest}" if rest else "")
        raise InputError(f"{str(path)!r}: {rates_name} at {where} = {float(rates[k]):.6g} {unit}, but the central "
                         f"difference of {values_name} gives {out[3]:.6g} {unit}; allowed: rates that agree with the "
                         f"finite differences of {values_name} to {tol:.3g} {unit}")


def check_lisaorbits_version(text, path):
    """The (major, minor) of a lisaorbits ``version`` attribute, if its major version is supported."""
    m = _VERSION.match(text)
    if not m:
        raise _refuse(path, "attribute version", text, "a lisaorbits version 'MAJOR.MINOR[.PATCH]' of 2.x or 3.x")
    major, minor = int(m.group(1)), int(m.group(2))
    if major not in LISAORBITS_MAJOR:
        raise _refuse(path, "attribute version", text, "a lisaorbits file of version 2.x or 3.x (files of lisaorbits "
                      "1.x lack tcb/ltt and are not supported)")
    return major, minor


def check_lisaorbits_file(h5, path, values_name, rates_name):
    """Validate an open lisaorbits-format orbit file (:mod:`tdialgebra.io.lisaorbits`) and return a dict:
    ``t0`` [s], ``dt`` [s], ``size``, ``version``, ``values`` (size, 6) [s] and ``rates`` (size, 6) [s/s] as
    float64, and ``attrs`` (its text and number attributes that are readable; unreadable others are ignored)."""
    missing = [k for k in ("version", "t0", "dt", "size") if k not in h5.attrs]
    absent = [d for d in (values_name, rates_name) if _resolve(h5, d, path) is None]
    if missing or absent:
        what = ", ".join([f"attribute {k}" for k in missing] + absent)
        raise InputError(f"{str(path)!r} is not a lisaorbits orbit file of version >= 2.0 (missing {what}); "
                         "files of lisaorbits 1.x are not supported")
    version = attr_text(h5, "version", path, max_chars=64)
    check_lisaorbits_version(version, path)
    t0 = attr_number(h5, "t0", path, -MAX_TIME_S, MAX_TIME_S, "s")
    dt = attr_number(h5, "dt", path, *v.ORBIT_DT_S)
    size = attr_number(h5, "size", path, 2, v.MAX_ORBIT_SAMPLES, integer=True)
    if abs(t0 + dt * (size - 1)) > MAX_TIME_S:
        raise _refuse(path, "attributes t0 + dt (size - 1)", t0 + dt * (size - 1),
                      f"sample times at most {MAX_TIME_S:g} s in magnitude")
    out = {"t0": t0, "dt": dt, "size": size, "version": version}
    out["values"] = read_checked(float_dataset(dataset(h5, values_name, path), values_name, path, shape=(size, 6)),
                                 values_name, path, lo=v.LIGHT_TIME_S[0], hi=v.LIGHT_TIME_S[1], unit="s")
    out["rates"] = read_checked(float_dataset(dataset(h5, rates_name, path), rates_name, path, shape=(size, 6)),
                                rates_name, path, abs_max=v.LIGHT_TIME_RATE, unit="s/s")
    check_derivative(out["values"], out["rates"], dt, values_name, rates_name, path, "s/s")
    attrs = {"version": version, "t0": t0, "dt": dt, "size": size}
    for key in list(h5.attrs)[:256]:
        if key in attrs:
            continue
        value = _plain_attr(h5, key, path)
        if value is not None:
            attrs[key] = value
    out["attrs"] = attrs
    return out


# ---------------------------------------------------------------------------------- LISA Instrument files

#: Groups of LISA Instrument's carrier beatnote fluctuations (:mod:`tdialgebra.io.lisainstrument`).
INSTRUMENT_KINDS = ("sci", "tmi", "ref")


def _instrument_group(h5, kind, path):
    for name in (f"debug/{kind}_carrier_fluctuations", f"{kind}_carrier_fluctuations"):
        g = group(h5, name, path, required=False)
        if g is not None:
            return name
    return None


def check_instrument_file(h5, path):
    """Validate an open LISA Instrument 2.x measurement file and return its metadata: ``metadata`` (the decoded
    ``metadata_json``), ``t0`` [s], ``dt`` [s], ``size``, ``central_freq`` [Hz], ``version`` and ``groups``
    ({kind: group name} of the carrier-fluctuation groups present, ``sci`` always).

    ``metadata_json``: UTF-8 JSON of an object, t0 finite, dt with 1/dt in :data:`orbits.base.validate.FS_HZ`,
    size 1 .. :data:`orbits.base.validate.MAX_FILE_SAMPLES`, central_freq in :data:`orbits.base.validate.CENTRAL_FREQ_HZ`.
    Each group present holds all six MOSAs' datasets (12, 23, 31, 13, 32, 21), real floats of shape (size,) or
    scalars, whose ``index_start``/``index_stop`` (if present) are integers spanning the dataset's samples, and
    whose values are finite with |value| <= central_freq (a fractional frequency of at most 1).
    """
    raw = attr_text(h5, "metadata_json", path, limit=v.MAX_JSON_BYTES)
    md = v.loads_json(raw, f"{str(path)!r}: attribute metadata_json")
    if not isinstance(md, dict):
        raise _refuse(path, "attribute metadata_json", _Said(f"a JSON {type(md).__name__}"),
                      "a JSON object of the simulation's parameters")
    check_unique_keys(raw, str(path))  # issue 27: a repeated key (the last silently wins) refused

    def field(key, *bounds, **kw):
        if key not in md:
            raise InputError(f"{str(path)!r}: metadata_json lacks {key!r}; allowed: a LISA Instrument 2.x metadata "
                             "object with t0, dt, size and central_freq")
        return number(md[key], f"metadata_json {key}", path, *bounds, **kw)

    t0 = field("t0", -MAX_TIME_S, MAX_TIME_S, "s")
    dt = field("dt", 1.0 / v.FS_HZ[1], 1.0 / v.FS_HZ[0], "s")
    size = field("size", 1, v.MAX_FILE_SAMPLES, integer=True)
    central = field("central_freq", *v.CENTRAL_FREQ_HZ)
    derived = check_instrument_metadata(md, str(path), dt, size)  # issue 27: every field used, cross-checked
    version = attr_text(h5, "version", path, required=False, default="", max_chars=64)
    groups = {}
    for kind in INSTRUMENT_KINDS:
        name = _instrument_group(h5, kind, path)
        if name is None:
            continue
        groups[kind] = name
        missing = [i for i in LISA_LINK_ORDER if _resolve(h5, f"{name}/{i}", path) is None]
        if missing:
            raise InputError(f"{str(path)!r}: {name} lacks the datasets of MOSA(s) {', '.join(missing)} (project "
                             f"link(s) {', '.join(LINK_OF_LISA[i] for i in missing)}); allowed: all six of "
                             f"{', '.join(LISA_LINK_ORDER)}")
        found = {}
        for index in LISA_LINK_ORDER:
            full = f"{name}/{index}"
            ds = float_dataset(dataset(h5, full, path), full, path, shape=(size,), allow_scalar=True)
            n = ds.shape[0] if ds.ndim else None
            start = attr_number(ds, "index_start", path, -v.MAX_FILE_SAMPLES, v.MAX_FILE_SAMPLES, integer=True,
                                where=f"{full}:", required=False, default=0)
            stop = attr_number(ds, "index_stop", path, start, start + v.MAX_FILE_SAMPLES, integer=True,
                               where=f"{full}:", required=False, default=start + (n if n is not None else size))
            if n is not None and stop - start != n:
                raise _refuse(path, f"attributes {full}:index_start, index_stop", (start, stop),
                              f"a range of the dataset's {n} samples (index_stop - index_start = {n})")
            read_checked(ds, full, path, keep=False, abs_max=central, unit="Hz", allow_nan=True)  # NaN: a gap (GAP_RULE)
            found[index] = ds
        _distinct(found, path)
    if "sci" not in groups:
        raise InputError(f"{str(path)!r} has no sci_carrier_fluctuations datasets; allowed: a LISA Instrument 2.x "
                         "measurement file")
    mask = mask_dataset(h5, path, size)  # issue 26: the toolkit's gap mask, which a LISA Instrument file may carry
    if mask is not None:
        mask = check_mask_values(mask[()], path)
    return {"metadata": md, "t0": t0, "dt": dt, "size": size, "central_freq": central, "version": version,
            "groups": groups, "mask": mask, **derived}


#: Every group a LISA Instrument reader may read besides the carrier fluctuations (issue 19, second pass):
#: (kind, band, part) of tdialgebra.io.lisainstrument.KINDS x BANDS x PARTS, under debug/ or at the root.
INSTRUMENT_BANDS = ("carrier", "usb")
INSTRUMENT_PARTS = ("fluctuations", "offsets")


def check_instrument_measurements(h5, path, checked):
    """Validate the other measurement groups of an open LISA Instrument file that :func:`check_instrument_file`
    accepted (``checked`` its result): every ``<kind>_<band>_<part>`` present (sidebands, offsets, tmi and ref),
    and ``mprs`` (the measured pseudo-ranges), by the same rules as the carrier fluctuations: groups and
    datasets inside the file (no external or dangling links), all six MOSAs, real floats of shape (size,) or
    scalars, integer ``index_start``/``index_stop``, finite values, |value| <= central_freq [Hz] for the
    beatnotes and <= :data:`MAX_TIME_S` [s] for ``mprs`` (pseudo-ranges carry the clock offsets, so their sign
    is free). Returns {name: group path} of the groups present."""
    size, central = checked["size"], checked["central_freq"]
    done = set(checked["groups"].values())
    names = []
    for kind in INSTRUMENT_KINDS:
        for band in INSTRUMENT_BANDS:
            for part in INSTRUMENT_PARTS:
                for name in (f"debug/{kind}_{band}_{part}", f"{kind}_{band}_{part}"):
                    if _resolve(h5, name, path) is not None:
                        names.append(name)
                        break
    if _resolve(h5, "mprs", path) is not None:
        names.append("mprs")
    for name in names:
        if name in done:
            continue
        group(h5, name, path)
        bounds = ({"abs_max": MAX_TIME_S, "unit": "s"} if name == "mprs" else  # delays: no gaps (docs/howto/gaps.md)
                  {"abs_max": central, "unit": "Hz", "allow_nan": True})
        found = {}
        for index in LISA_LINK_ORDER:
            full = f"{name}/{index}"
            ds = float_dataset(dataset(h5, full, path), full, path, shape=(size,), allow_scalar=True)
            for key in ("index_start", "index_stop"):
                attr_number(ds, key, path, -v.MAX_FILE_SAMPLES, 2 * v.MAX_FILE_SAMPLES, integer=True, where=f"{full}:",
                            required=False)
            read_checked(ds, full, path, keep=False, **bounds)
            found[index] = ds
        _distinct(found, path)
    return names


__all__ = ["check_measurement_file", "check_samples", "mask_dataset", "check_mask_values", "GAP_RULE",
           "MASK_DATASET", "check_tdi_file", "check_lisaorbits_file",
           "check_lisaorbits_version", "check_instrument_file", "check_instrument_measurements", "dataset", "group", "float_dataset",
           "attr_text", "attr_number", "attr_bool", "number", "check_values", "read_checked"]
