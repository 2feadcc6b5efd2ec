"""Shared input checks for every command: numbers by range, output paths, arrays, JSON files (issue 10).

Each check returns the cleaned value or raises :class:`orbits.base.errors.InputError` with a one-line message that
names the option, the bad value and what is allowed, so every command refuses bad input the same way (one
line on stderr, exit status 2) *before* any work starts. New commands should use these rather than
re-implementing them:

* :func:`check_number` / :func:`check_integer`: finite numbers inside a closed (or half-open) range; the
  ranges used by the commands are named constants here (:data:`STEP_S`, :data:`CADENCE_S`, ...), each with
  the physical or machine reason for its bounds, and the commands print them in ``--help``;
* :func:`check_output`: an output path with an allowed extension (so ``-o out`` never silently becomes
  ``out.npz``), in an existing directory, not a directory itself, and not one of the inputs;
* :func:`check_finite`, :func:`check_increasing`: array contents read from files;
* :func:`read_json`: a JSON file as UTF-8 text of bounded size and nesting depth;
* :func:`regular_input`, :func:`read_input`: every input file, before any open, is an existing readable regular
  file of bounded size (not a FIFO, device, folder or symbolic-link loop; a path, not a file descriptor).

>>> check_number("3600", "--step", *STEP_S)
3600.0
>>> check_number(1e-300, "--step", *STEP_S)  # a step of 1e-300 s would never end
Traceback (most recent call last):
...
orbits.base.errors.InputError: --step = 1e-300; allowed: a number from 1 to 86400 [s]
"""

import errno
import json
import math
import os
import re
import stat
from pathlib import Path

from orbits.base.errors import InputError

# --- ranges (lo, hi, unit) -------------------------------------------------------------------------------
#: Integration/sampling step: below 1 s a five-year run has 1.6e8 steps (hours, gigabytes); above one day
#: the 3.65-day TianQin orbit is sampled fewer than four times per revolution.
STEP_S = (1.0, 86400.0, "s")
#: Sampling of Delta t or light times: at least 1 s (the light time is ~0.58 s; finer grids of a five-year
#: span exceed :data:`MAX_SAMPLES`); at most the span (checked against the orbit's span).
CADENCE_S = (1.0, None, "s")
#: Mission span [Julian yr] with the DE421 ephemeris: > 0 (and at least one step, checked with the step) to 15
#: (DE421 ends in 2050; t0 is 2034-05-22). Use with ``lo_open=True``.
YEARS = (0.0, 15.0, "yr")
#: Chebyshev segment: 1 minute to 30 days (TianQin's period is 3.65 d; longer segments cannot be fitted).
SEGMENT_DAYS = (1.0 / 1440.0, 30.0, "day")
#: Samples a command may hold in memory (position and velocity of three satellites: 48 bytes x 3 each).
MAX_SAMPLES = 3_000_000
#: PSO swarm and iterations: each particle-iteration is a multi-year orbit integration (~0.1-1 s).
PARTICLES = (1, 10_000)
ITERATIONS = (1, 100_000)
#: Geocentric semi-major axis [km]: above the Earth's surface, inside the Earth's Hill sphere (~1.5e6 km).
A_KM = (6378.137, 1.5e6, "km")
#: Inclination [deg].
I_DEG = (0.0, 180.0, "deg")


def _fmt(x):
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e16:
        return str(int(x))
    return f"{x:g}" if isinstance(x, float) else str(x)


def _allowed(lo, hi, unit, lo_open=False, what="a number"):
    unit = f" [{unit}]" if unit else ""
    if lo is not None and hi is not None:
        return f"{what} from {_fmt(lo)}{' (exclusive)' if lo_open else ''} to {_fmt(hi)}{unit}"
    if lo is not None:
        return f"{what} {'>' if lo_open else '>='} {_fmt(lo)}{unit}"
    if hi is not None:
        return f"{what} <= {_fmt(hi)}{unit}"
    return f"a finite {what.split()[-1]}{unit}"


def check_number(value, name, lo=None, hi=None, unit="", lo_open=False):
    """``float(value)`` if it is finite and ``lo <= value <= hi`` (``lo < value`` if ``lo_open``), else InputError.

    ``lo``/``hi`` may be None (no bound). The message names ``name``, the value and the allowed range.
    """
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError):
        number = math.nan
    ok = not isinstance(value, bool) and math.isfinite(number)
    if ok and lo is not None:
        ok = number > lo if lo_open else number >= lo
    if ok and hi is not None:
        ok = number <= hi
    if not ok:
        raise InputError(f"{name} = {value!r}; allowed: {_allowed(lo, hi, unit, lo_open)}")
    return number


def check_integer(value, name, lo=None, hi=None):
    """``int(value)`` if ``value`` is an integer (an int, or a float/text with an integral value) in [lo, hi]."""
    number = None
    if not isinstance(value, bool):
        try:
            number = int(value)
            if isinstance(value, float) and value != number:
                number = None
        except (TypeError, ValueError, OverflowError):
            try:
                f = float(value)
                number = int(f) if math.isfinite(f) and f.is_integer() else None
            except (TypeError, ValueError, OverflowError):
                number = None
    if number is None or (lo is not None and number < lo) or (hi is not None and number > hi):
        raise InputError(f"{name} = {value!r}; allowed: {_allowed(lo, hi, '', what='an integer')}")
    return number


def check_flag(value, name, optional=False):
    """``value`` if it is a bool (or None when ``optional``), else InputError: a switch given ``"no"`` or ``[]``
    is a mistake, not a truth value.

    >>> check_flag(False, "laser")
    False
    """
    import numpy as np

    if isinstance(value, np.bool_):
        value = bool(value)
    if not (isinstance(value, bool) or optional and value is None):
        raise InputError(f"{name} = {value!r:.60}; allowed: True or False" + (" or None" if optional else ""))
    return value


#: Largest .npz input [bytes]: a trajectory of :data:`MAX_ORBIT_SAMPLES` samples (time, three satellites'
#: positions and velocities: 19 float64 values each) is 3 GB; a Chebyshev orbit is far smaller.
MAX_NPZ_BYTES = 4 << 30
#: Largest SPK kernel [bytes]: DE440 (1550-2650, all bodies) is 115 MB; a TianQin kernel of 15 years a few MB.
MAX_SPK_BYTES = 2 << 30
#: HDF5 inputs are read dataset by dataset (bounded by tdialgebra.io.filecheck), so their size is not capped.
_KINDS = ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def input_path(path, what):
    """``os.fspath(path)`` if ``path`` names a file: a non-empty ``str`` or ``os.PathLike`` without NUL bytes;
    InputError otherwise (an ``int`` or ``bool`` would be taken by ``open`` as a file descriptor: ``True`` is
    standard output).

    >>> input_path(Path("a.npz"), "orbit file")
    'a.npz'
    >>> input_path(True, "orbit file")
    Traceback (most recent call last):
    ...
    orbits.base.errors.InputError: orbit file = True; allowed: a path (a non-empty str or os.PathLike)
    """
    try:
        text = os.fspath(path) if isinstance(path, (str, os.PathLike)) else None
    except TypeError:
        text = None
    if not isinstance(text, str) or not text.strip() or "\x00" in text:
        shown = repr(path) if len(repr(path)) <= 80 else repr(path)[:60] + "..."
        raise InputError(f"{what} = {shown}; allowed: a path (a non-empty str or os.PathLike"
                         + (" without NUL bytes)" if isinstance(text, str) and "\x00" in text else ")"))
    return text


def regular_input(path, what, max_bytes=None, missing_ok=False):
    """The path (``str``) of an existing, readable regular file of at most ``max_bytes`` bytes, checked before any
    open: a FIFO would block the reader forever, a device (``/dev/zero``) never ends, a folder or a symbolic-link
    loop fails deep inside a reader, a 10 GB sparse file where kilobytes are expected is read for minutes.
    InputError naming ``what``, the path, what it is and what is allowed; with ``missing_ok`` a path that does
    not exist is returned for the reader to report."""
    text = input_path(path, what)
    try:
        st = os.stat(text)
    except FileNotFoundError:
        if missing_ok:
            return text
        raise InputError(f"cannot read {what} {text!r}: it does not exist; allowed: an existing regular file") from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise InputError(f"{what} {text!r} is a loop of symbolic links; allowed: a regular file") from None
        if missing_ok and exc.errno in (errno.ENOTDIR, errno.ENAMETOOLONG):
            return text
        raise InputError(f"cannot read {what} {text!r}: {exc.strerror or exc}") from None
    except ValueError as exc:
        raise InputError(f"{what} {text!r}: {exc}; allowed: a path") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(f"{what} {text!r} is a directory; allowed: a regular file")
    if not stat.S_ISREG(st.st_mode):
        kind = next((name for test, name in _KINDS if test(st.st_mode)), "a special file")
        raise InputError(f"{what} {text!r} is not a regular file ({kind}); allowed: a regular file")
    if max_bytes is not None and st.st_size > max_bytes:
        raise InputError(f"{what} {text!r} is {st.st_size} bytes; allowed: at most {max_bytes} bytes")
    if not os.access(text, os.R_OK):
        raise InputError(f"cannot read {what} {text!r}: permission denied; allowed: a readable regular file")
    return text


def read_input(path, what, max_bytes):
    """The bytes of the regular file ``path`` (:func:`regular_input`), at most ``max_bytes``: opened
    non-blocking and checked again on the open descriptor, so a FIFO swapped in after the check cannot block."""
    text = regular_input(path, what, max_bytes)
    try:
        fd = os.open(text, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise InputError(f"cannot read {what} {text!r}: {exc.strerror or exc}") from None
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise InputError(f"{what} {text!r} is not a regular file; allowed: a regular file")
        os.set_blocking(fd, True)
        try:
            raw = fh.read(max_bytes + 1)
        except OSError as exc:
            raise InputError(f"cannot read {what} {text!r}: {exc.strerror or exc}") from None
    if len(raw) > max_bytes:
        raise InputError(f"{what} {text!r} is more than {max_bytes} bytes; allowed: at most {max_bytes} bytes")
    return raw


def check_output(path, extensions, name="--output", inputs=()):
    """The output ``Path`` if it ends in one of ``extensions`` (e.g. ``(".npz",)``), its directory exists, it is
    not a directory, and it is none of ``inputs``; else InputError. Writers add no extension of their own."""
    if path is None or not str(path).strip():
        raise InputError(f"{name}: give an output file name")
    p = Path(input_path(path, name))
    try:
        target = p.resolve()
    except (RuntimeError, OSError):  # Python < 3.13 raises RuntimeError on a loop of symbolic links
        raise InputError(f"{name} {str(path)!r} is a loop of symbolic links; give a file name") from None
    exts = tuple(e.lower() for e in extensions)
    if p.suffix.lower() not in exts:
        raise InputError(f"{name} {str(path)!r}: the file name must end in {' or '.join(exts)}")
    if p.is_dir():
        raise InputError(f"{name} {str(path)!r} is a directory; give a file name ending in {' or '.join(exts)}")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"{name} {str(path)!r}: directory {str(parent)!r} does not exist")
    for item in inputs:
        if not isinstance(item, (str, os.PathLike)) or not str(item).strip():
            continue  # not a path: its reader refuses it
        q = Path(item)
        try:
            same = target == q.resolve()
        except (RuntimeError, OSError):
            continue  # a loop of symbolic links: its reader refuses it
        if not same and p.exists() and q.exists():
            same = os.path.samefile(p, q)
        if same:
            raise InputError(f"{name} {str(path)!r} is also an input; write the result to another file")
    return p


#: Geometry a file's constellation must have before light times or metrics are computed from it (numbers that
#: keep every light time finite and meaningful, loose enough for any solar-system constellation, TianQin's or
#: LISA's): distances from the origin up to 1e13 m (67 au), speeds up to 1 % of the speed of light, and
#: satellites 1 km to 1e10 m apart (light times 3.3 us to 33 s). The geocentric bounds of a TianQin orbit are
#: checked on its elements (:data:`A_KM`).
MAX_DISTANCE_M = 1e13
MAX_SPEED_M_S = 2.99792458e6
SEPARATION_M = (1e3, 1e10)


#: Light times [s] of a file (lisaorbits ``tcb/ltt``, a measurement file's ``light_times/L``): the times light
#: takes across :data:`SEPARATION_M` (3.3 us to 33 s); zero or negative light times are refused.
LIGHT_TIME_S = (SEPARATION_M[0] / 299792458.0, SEPARATION_M[1] / 299792458.0, "s")
#: Largest |dL/dt| [s/s] of a file: two satellites each at most :data:`MAX_SPEED_M_S` (2 % of c).
LIGHT_TIME_RATE = 2.0 * MAX_SPEED_M_S / 299792458.0
#: Sampling frequency [Hz] of time series (``simulate --fs``, measurement files, 1 / dt of LISA Instrument
#: files): 1 mHz (a sample every 17 min) to 1 kHz (1e9 samples in 12 days); the CLI's range.
FS_HZ = (1e-3, 1e3, "Hz")
#: Samples per series in a file: six float64 links of 1e9 samples are 48 GB.
MAX_FILE_SAMPLES = 1_000_000_000
#: Largest |y| of a fractional-frequency sample: a Doppler shift of 1 needs a relative speed near c (the
#: constellations of :func:`check_constellation` move at most 1 % of c); 1e308, inf and NaN are refused.
MAX_FRACTIONAL_FREQUENCY = 1.0
#: Sampling dt [s] of a lisaorbits orbit file: 1 ms to 1e7 s (lisaorbits' default is 1e5 s).
ORBIT_DT_S = (1e-3, 1e7, "s")
#: Samples of a lisaorbits orbit file read into memory (two (size, 6) float64 arrays: 1.9 GB at 2e7; five
#: years at 8 s).
MAX_ORBIT_SAMPLES = 20_000_000
#: Central (laser) frequency [Hz] of a LISA Instrument file: far infrared (1e12 Hz) to ultraviolet (1e16 Hz);
#: LISA's and TianQin's 1064 nm lasers are 2.8e14 Hz. Zero would divide the beatnotes by zero.
CENTRAL_FREQ_HZ = (1e12, 1e16, "Hz")


def check_constellation(position, velocity, what):
    """InputError unless the states (n_sat, 3, N) [m, m/s] are a constellation light times can be computed
    for (bounds above). Checked before any light time or metric, so absurd but finite files (satellites at
    1e300 m, coincident, moving near the speed of light) are refused in one line instead of overflowing."""
    import numpy as np

    r = check_finite(position, f"{what} positions")
    v = check_finite(velocity, f"{what} velocities")
    if np.max(np.abs(r)) > MAX_DISTANCE_M:  # before any square: no overflow
        raise InputError(f"{what}: a satellite is {np.max(np.abs(r)):.3g} m from the origin; allowed: at most "
                         f"{MAX_DISTANCE_M:g} m")
    if np.max(np.abs(v)) > MAX_SPEED_M_S:
        raise InputError(f"{what}: a satellite moves at {np.max(np.abs(v)):.3g} m/s; allowed: at most "
                         f"{MAX_SPEED_M_S:g} m/s (1 % of the speed of light)")
    lo, hi = SEPARATION_M
    n = r.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            d = np.sqrt(np.sum((r[i] - r[j]) ** 2, axis=0))
            if d.size and d.min() < lo:
                raise InputError(f"{what}: satellites S{i + 1} and S{j + 1} come within {d.min():.3g} m of each "
                                 f"other; allowed: at least {lo:g} m (no light time between coincident satellites)")
            if d.size and d.max() > hi:
                raise InputError(f"{what}: satellites S{i + 1} and S{j + 1} are {d.max():.3g} m apart; allowed: at "
                                 f"most {hi:g} m")
    return r, v


def check_finite(array, what):
    """InputError if ``array`` holds NaN or infinity (``what`` names the array and file)."""
    import numpy as np

    a = np.asarray(array)
    if a.dtype.kind not in "fiu":
        raise InputError(f"{what} holds {a.dtype} values, expected numbers")
    if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
        bad = int(np.count_nonzero(~np.isfinite(a)))
        raise InputError(f"{what} holds {bad} non-finite value(s) (NaN or infinity)")
    return a


def check_increasing(t, what, monotonic=False):
    """InputError unless the 1-d array ``t`` is finite and strictly increasing (``monotonic``: strictly
    increasing or strictly decreasing, as a backward integration's times)."""
    import numpy as np

    t = check_finite(t, what)
    if t.ndim != 1:
        raise InputError(f"{what} must be a 1-d array of times, got shape {t.shape}")
    if t.size > 1:
        d = np.diff(t)
        if monotonic and d[0] < 0:
            d = -d
        if not np.all(d > 0):
            k = int(np.argmax(~(d > 0)))
            kind = "strictly monotonic" if monotonic else "strictly increasing"
            raise InputError(f"{what} is not {kind} (sample {k + 1}: {float(t[k + 1])!r} after {float(t[k])!r})")
    return t


#: Limits of a JSON input: elements files and checkpoints are kilobytes, catalogs a few megabytes.
MAX_JSON_BYTES = 64 * 1024 * 1024
MAX_JSON_DEPTH = 64


_JSON_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')
_JSON_BRACKETS = re.compile(r"[\[\]{}]")


def json_depth(text):
    """Nesting depth of brackets and braces in JSON text, outside strings (linear: strings are removed by a
    regular expression, then only the brackets are walked; no recursion).

    >>> json_depth('{"a": [1, {"b": "[[["}]}')
    3
    """
    depth = best = 0
    for ch in _JSON_BRACKETS.findall(_JSON_STRING.sub("", text)):
        if ch in "[{":
            depth += 1
            if depth > best:
                best = depth
        else:
            depth -= 1
    return best


def read_json(path, what):
    """The JSON document in ``path`` (a regular file, :func:`read_input`; UTF-8, at most :data:`MAX_JSON_BYTES`,
    nested at most :data:`MAX_JSON_DEPTH` deep); InputError naming ``what`` and the path for anything else."""
    return loads_json(read_input(path, what, MAX_JSON_BYTES), f"{what} {path}")


def loads_json(raw, what):
    """Decode bytes or text as JSON with the checks of :func:`read_json`."""
    if isinstance(raw, bytes):
        try:
            raw = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise InputError(f"{what} is not UTF-8 text (byte {exc.start})") from None
    if json_depth(raw) > MAX_JSON_DEPTH:
        raise InputError(f"{what} is nested deeper than {MAX_JSON_DEPTH} levels")
    try:
        return json.loads(raw)
    except (json.JSONDecodeError, RecursionError, ValueError) as exc:
        raise InputError(f"{what} is not valid JSON: {str(exc).splitlines()[0][:200]}") from None
