"""LISA Instrument metadata cross-checked: every ``metadata_json`` field the toolkit uses, typed, finite, in range
and consistent with the file's own sampling (issue 27). Part of ``tdialgebra.io``, under
:func:`tdialgebra.io.filecheck.check_instrument_file`.

LISA Instrument 2.x (``lisainstrument.instru.instru_store.SimMetaData``) writes the sampling three ways that must
agree: ``dt`` [s] and ``fs = 1/dt`` [Hz]; ``physics_dt = dt / physics_upsampling`` and ``physics_fs``;
``physics_size = size * physics_upsampling``; ``duration = size * dt``; ``telemetry_dt = dt *
telemetry_downsampling``. A file whose ``dt`` was edited (0.5 s on samples taken at 4 Hz) contradicts the others
and is refused, naming both; when none of them is present (a minimal hand-written file) ``dt`` is taken as given.

The anti-aliasing filter (``lisainstrument.instru.instru_filter.init_aafilter``): a causal, symmetric FIR of
unit DC gain, ``aafilter_coeffs`` (N finite numbers, or null without a filter), whose group delay is
``(N - 1) / (2 physics_fs)`` (a linear-phase FIR of N taps delays by (N - 1)/2 samples; Oppenheim & Schafer,
Discrete-Time Signal Processing, 3rd ed., Sec. 5.7.3). ``aafilter_group_delay`` [s] must equal it, lie in
[0, :data:`MAX_GROUP_DELAY_S`]; without a filter it must be 0.

The clock correction (Hartwig & Bayle 2021, PRD 103, 123027) divides by the sideband ``modulation_freqs``
(six MOSAs, :data:`MODULATION_FREQ_HZ`); the clock parameters ``clock_asds``, ``clock_offsets``,
``clock_freqoffsets``, ``clock_freqlindrifts``, ``clock_freqquaddrifts`` decide whether the stamps are clock time
(each a number or {1, 2, 3: number}, finite, in :data:`CLOCK_BOUNDS`). Noise levels read as on/off
(``laser_asds``, ``ranging_asds``, ``testmass_asds``, ``oms_sci_carrier_asds``) are numbers or {MOSA: number},
finite and >= 0. ``orbit_file`` is text or null, ``orbit_dataset`` one of :data:`ORBIT_DATASETS` or null,
``lock_config`` and ``laser_shape`` text or null, ``laser_knee_frequency`` null or in [0, 1000] Hz,
``prn_ambiguity`` null or a positive number of metres.
"""

import json
import math

from orbits.base.errors import InputError

#: Sideband modulation frequencies [Hz]: LISA's are 2.4 and 2.401 GHz; 1 MHz .. 100 GHz allowed (a GHz
#: sideband on a 282 THz carrier; 1e300 Hz would make the clock correction vanish while claiming it applied).
MODULATION_FREQ_HZ = (1e6, 1e11)
#: Largest anti-aliasing group delay [s]: LISA Instrument's default Kaiser filter gives 4.5 s; 1e4 s would be a
#: filter of 3.2e5 taps at 16 Hz.
MAX_GROUP_DELAY_S = 1e4
#: Most FIR taps read from ``aafilter_coeffs``.
MAX_TAPS = 1_000_000
#: Relative tolerance of the sampling cross-checks (the fields are written from one float each).
SAMPLING_RTOL = 1e-9
#: (lo, hi, unit) of each clock parameter: jitter ASD, time offset, fractional frequency offset and its drifts
#: (LISA Instrument's defaults: 6.32e-14 /sqrt(Hz), 0 s, up to 6.25e-7, 1.6e-15 /s, 9e-24 /s^2).
CLOCK_BOUNDS = {"clock_asds": (0.0, 1e-6, "/sqrt(Hz)"), "clock_offsets": (-1e6, 1e6, "s"),
                "clock_freqoffsets": (-1e-3, 1e-3, ""), "clock_freqlindrifts": (-1e-6, 1e-6, "/s"),
                "clock_freqquaddrifts": (-1e-9, 1e-9, "/s^2")}
#: Noise levels read as on/off; each finite and >= 0.
LEVEL_KEYS = ("laser_asds", "ranging_asds", "testmass_asds", "oms_sci_carrier_asds")
ORBIT_DATASETS = ("tcb/ltt", "tps/ppr")
MOSAS = ("12", "23", "31", "13", "32", "21")
SATELLITES = ("1", "2", "3")


def _show(value, limit=60):
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def _refuse(path, key, value, allowed):
    return InputError(f"{path!r}: metadata_json {key} = {_show(value)}; allowed: {allowed}")


def _no_duplicates(pairs):
    seen = {}
    for key, value in pairs:
        if key in seen:
            raise InputError(f"metadata_json has the key {key!r} twice (values {_show(seen[key], 30)} and "
                             f"{_show(value, 30)}); allowed: each key once")
        seen[key] = value
    return seen


def check_unique_keys(raw, path):
    """Refuse ``raw`` (the ``metadata_json`` text, already checked as JSON) if any object repeats a key: JSON
    decoders keep the last silently (RFC 8259 Sec. 4: names SHOULD be unique)."""
    try:
        json.loads(raw, object_pairs_hook=_no_duplicates)
    except InputError as exc:
        raise InputError(f"{path!r}: {exc}") from None


def _real(value):
    """``float(value)`` for a JSON number (not a bool, a string or a container), else None."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        return float(value)
    except OverflowError:
        return None


def number(md, key, path, lo=None, hi=None, unit="", lo_open=False, required=False):
    """The metadata's ``key`` as a finite float in [lo, hi] (None if absent and not required)."""
    if md.get(key) is None:
        if required:
            raise InputError(f"{path!r}: metadata_json lacks {key!r}")
        return None
    x = _real(md[key])
    ok = x is not None and math.isfinite(x) and (lo is None or (x > lo if lo_open else x >= lo)) and (
        hi is None or x <= hi)
    if not ok:
        lo_text = "" if lo is None else (f"> {lo:g}" if lo_open else f">= {lo:g}")
        hi_text = "" if hi is None else f"<= {hi:g}"
        rng = " and ".join(t for t in (lo_text, hi_text) if t) or "finite"
        raise _refuse(path, key, md[key], f"a number {rng}{' ' + unit if unit else ''}")
    return x


def per_unit(md, key, path, units, lo, hi, unit="", scalar=True):
    """The metadata's ``key`` as {unit: float} (a number: the same for every unit), each finite in [lo, hi];
    None if absent or null."""
    value = md.get(key)
    if value is None:
        return None
    rng = f"in [{lo:g}, {hi:g}]" if hi is not None else f">= {lo:g}"
    allowed = (("a number or " if scalar else "") + f"an object {{{', '.join(units)}: number}}, each finite {rng}"
               + (f" {unit}" if unit else ""))
    if isinstance(value, dict):
        if sorted(value) != sorted(units):
            raise _refuse(path, key, value, allowed)
        items = value.items()
    elif scalar and _real(value) is not None:
        items = [(u, value) for u in units]
    else:
        raise _refuse(path, key, value, allowed)
    out = {}
    for u, v in items:
        x = _real(v)
        if x is None or not math.isfinite(x) or x < lo or (hi is not None and x > hi):
            raise _refuse(path, f"{key}[{u!r}]" if isinstance(value, dict) else key, v, allowed)
        out[u] = x
    return out


def _text(md, key, path, allowed=None):
    value = md.get(key)
    if value is None:
        return None
    if not isinstance(value, str) or (allowed is not None and value not in allowed):
        raise _refuse(path, key, value, "text or null" if allowed is None else f"one of {', '.join(allowed)} or null")
    return value


def _agree(path, key, value, expected, how):
    if value is not None and not math.isclose(value, expected, rel_tol=SAMPLING_RTOL, abs_tol=1e-300):
        raise _refuse(path, key, value, f"{expected!r} ({how}); the file's sampling fields contradict each other")


def check_sampling(md, path, dt, size):
    """Cross-check ``fs``, ``duration``, ``physics_*`` and ``telemetry_*`` against ``dt`` and ``size`` (the
    module docstring); returns ``physics_fs`` [Hz] or None."""
    fs = number(md, "fs", path, 0.0, None, "Hz", lo_open=True)
    _agree(path, "fs", fs, 1.0 / dt, f"1/dt with dt = {dt!r} s")
    _agree(path, "duration", number(md, "duration", path, 0.0, None, "s"), size * dt,
           f"size * dt = {size} * {dt!r} s")
    up = number(md, "physics_upsampling", path, 1, 1e6)
    if up is not None and up != int(up):
        raise _refuse(path, "physics_upsampling", md["physics_upsampling"], "a whole number >= 1")
    pdt = number(md, "physics_dt", path, 0.0, None, "s", lo_open=True)
    pfs = number(md, "physics_fs", path, 0.0, None, "Hz", lo_open=True)
    psize = number(md, "physics_size", path, 0, None)
    if up is not None:
        _agree(path, "physics_dt", pdt, dt / up, f"dt / physics_upsampling = {dt!r} / {int(up)}")
        _agree(path, "physics_fs", pfs, up / dt, f"physics_upsampling / dt = {int(up)} / {dt!r}")
        _agree(path, "physics_size", psize, size * up, f"size * physics_upsampling = {size} * {int(up)}")
    elif pdt is not None:
        _agree(path, "physics_fs", pfs, 1.0 / pdt, f"1 / physics_dt = 1 / {pdt!r}")
    down = number(md, "telemetry_downsampling", path, 1, None)
    if down is not None:
        _agree(path, "telemetry_dt", number(md, "telemetry_dt", path, 0.0, None, "s", lo_open=True), dt * down,
               f"dt * telemetry_downsampling = {dt!r} * {down:g}")
    return pfs


def check_aafilter(md, path, dt, size, physics_fs):
    """The anti-aliasing group delay [s], checked against the filter's coefficients (module docstring)."""
    hi = MAX_GROUP_DELAY_S
    gd = number(md, "aafilter_group_delay", path, 0.0, hi, "s")
    if "aafilter_coeffs" not in md:
        return 0.0 if gd is None else gd
    coeffs = md["aafilter_coeffs"]
    if coeffs is None:
        if gd not in (None, 0.0):
            raise _refuse(path, "aafilter_group_delay", gd, "0 (aafilter_coeffs is null: no anti-aliasing filter)")
        return 0.0
    allowed = (f"null or a list of 1 to {MAX_TAPS} finite numbers, symmetric, summing to 1 (LISA Instrument's "
               "unit-gain linear-phase FIR)")
    if not isinstance(coeffs, list) or not 1 <= len(coeffs) <= MAX_TAPS:
        raise _refuse(path, "aafilter_coeffs", coeffs, allowed)
    values = [_real(c) for c in coeffs]
    if any(x is None or not math.isfinite(x) for x in values):
        bad = next(k for k, x in enumerate(values) if x is None or not math.isfinite(x))
        raise _refuse(path, f"aafilter_coeffs[{bad}]", coeffs[bad], allowed)
    scale = max(abs(x) for x in values)
    if scale == 0.0 or any(abs(a - b) > 1e-9 * scale for a, b in zip(values, reversed(values))) or \
            abs(math.fsum(values) - 1.0) > 1e-6:
        raise _refuse(path, "aafilter_coeffs", coeffs, allowed)
    if physics_fs is None:
        physics_fs = number(md, "physics_fs", path, 0.0, None, "Hz", lo_open=True)
    if physics_fs is None:
        if gd is None:
            raise InputError(f"{path!r}: metadata_json has aafilter_coeffs but no aafilter_group_delay or physics_fs")
        return gd
    expected = (len(values) - 1) / (2.0 * physics_fs)
    if gd is None:
        if expected > hi:
            raise _refuse(path, "aafilter_coeffs", coeffs, f"a filter whose group delay is <= {hi:g} s")
        return expected
    if not math.isclose(gd, expected, rel_tol=1e-9, abs_tol=1e-12):
        raise _refuse(path, "aafilter_group_delay", gd, f"{expected:g} s = (taps - 1) / (2 physics_fs) = "
                      f"({len(values)} - 1) / (2 * {physics_fs:g} Hz), the group delay of aafilter_coeffs")
    return gd


def check_instrument_metadata(md, path, dt, size):
    """Check every field the toolkit reads from a LISA Instrument ``metadata_json`` (module docstring); returns
    {``group_delay`` [s], ``modulation_freqs`` ({MOSA: Hz} or None), ``clocks`` ({key: {sat: value}})}."""
    physics_fs = check_sampling(md, path, dt, size)
    group_delay = check_aafilter(md, path, dt, size, physics_fs)
    lo, hi = MODULATION_FREQ_HZ
    modulation = per_unit(md, "modulation_freqs", path, MOSAS, lo, hi, "Hz", scalar=False)
    clocks = {key: per_unit(md, key, path, SATELLITES, *bounds) for key, bounds in CLOCK_BOUNDS.items()}
    for key in LEVEL_KEYS:
        per_unit(md, key, path, MOSAS, 0.0, None)
    _text(md, "orbit_file", path)
    _text(md, "orbit_dataset", path, ORBIT_DATASETS)
    _text(md, "lock_config", path)
    _text(md, "laser_shape", path)  # read by laser_noise_psd ("white", "white+infrared...")
    number(md, "laser_knee_frequency", path, 0.0, 1e3, "Hz")
    number(md, "prn_ambiguity", path, 0.0, None, "m", lo_open=True)
    return {"group_delay": group_delay, "modulation_freqs": modulation, "clocks": clocks}


__all__ = ["check_instrument_metadata", "check_unique_keys", "check_sampling", "check_aafilter",
           "MODULATION_FREQ_HZ", "MAX_GROUP_DELAY_S", "CLOCK_BOUNDS"]
