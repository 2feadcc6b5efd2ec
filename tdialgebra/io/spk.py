"""Export an interpolated orbit as a NASA SPICE SPK kernel (DAF file, segment type 2 or 3).

The file is written here byte by byte following NAIF's "DAF Required Reading" and "SPK Required
Reading" (Chebyshev position-only segments, type 2; Chebyshev position and velocity, type 3), so that any
SPK reader (jplephem, SPICE, Skyfield) can use TianQin's orbit. Layout:

- record 1: file record (``DAF/SPK``, ND=2, NI=6, little-endian ``LTL-IEEE``, the FTP validation string);
- records 2..: the comment area (text, lines ended by NUL, terminated by EOT), if a comment is given;
- summary/name record pairs (25 summaries of 5 double words each per record);
- the segments' data: for each interval ``MID, RADIUS, X coefficients, Y, Z [, VX, VY, VZ]``, then
  ``INIT, INTLEN, RSIZE, N``.

SPK times are seconds TDB past J2000 (JD 2451545.0 TDB); positions km, velocities km/s. A type 2/3
segment needs intervals of one length, so the orbit's segments are grouped in runs of equal length
(normally one run, plus one for a shorter last segment); each run and satellite becomes one SPK segment,
the longest run written last (readers that key segments by (center, target), such as jplephem's
``kernel[center, target]``, keep the last one). The orbit's series are copied without refitting: type 2 is
exact up to the conversion to km.

Satellite NAIF ids are negative (spacecraft); TianQin has none assigned, so the defaults
:data:`DEFAULT_NAIF_IDS` are arbitrary and may be overridden. The centre is the Earth (399), the frame
J2000 (1; ICRF-aligned equatorial, the frame of the orbit).
"""

import struct

import numpy as np
from numpy.polynomial import chebyshev as _cheb

from orbits.base.atomic import atomic_output
from orbits.base.errors import InputError
from orbits.constants import DAY, T0_JD_TDB

J2000_JD_TDB = 2_451_545.0  # [day] J2000.0, the origin of SPK times (NAIF SPK Required Reading)
T0_SECONDS_PAST_J2000 = (T0_JD_TDB - J2000_JD_TDB) * DAY  # [s] 12560 days, exact in float64
DEFAULT_NAIF_IDS = (-910001, -910002, -910003)  # arbitrary spacecraft ids for S1, S2, S3
EARTH = 399
FRAME_J2000 = 1

_RECORD = 1024
_WORDS = 128
_FTPSTR = b"FTPSTR:\r:\n:\r\n:\r\x00:\x81:\x10\xce:ENDFTP"  # DAF Required Reading, FTP validation string
_SUMMARIES_PER_RECORD = 25  # (128 - 3) // 5 double words


def _runs(lengths):
    """Index ranges [i, j) of consecutive equal interval lengths."""
    runs, start = [], 0
    for i in range(1, lengths.size + 1):
        if i == lengths.size or lengths[i] != lengths[start]:
            runs.append((start, i))
            start = i
    return runs


def _comment_records(text):
    raw = text.replace("\r", "").encode("ascii", "replace").replace(b"\n", b"\0") + b"\4"
    chunks = [raw[i:i + 1000] for i in range(0, len(raw), 1000)] or [b"\4"]
    return [c.ljust(_RECORD, b"\0") for c in chunks]


def write_spk(orbit, path, naif_ids=None, center=EARTH, frame=FRAME_J2000, data_type=2,
              comment=None, internal_name="tianqin-tdi orbit"):
    """Write ``orbit`` (:class:`orbits.chebyshev.ChebyshevOrbit`) as an SPK kernel at ``path``.

    Parameters
    ----------
    naif_ids : one negative int per satellite (default :data:`DEFAULT_NAIF_IDS`)
    data_type : 2 (Chebyshev, position only; velocity is the derivative) or 3 (position and velocity
        series; the velocity series is the exact derivative of the position series)
    comment : text for the comment area (default: a short description with the fit settings)
    """
    if data_type not in (2, 3):
        raise InputError(f"SPK data type must be 2 or 3, got {data_type!r}")
    n_sat = orbit.n_sat
    ids = tuple(DEFAULT_NAIF_IDS[:n_sat]) if naif_ids is None else tuple(int(i) for i in naif_ids)
    if len(ids) != n_sat or len(set(ids)) != n_sat:
        raise InputError(f"need {n_sat} distinct NAIF ids, got {naif_ids!r}")
    if any(i >= 0 for i in ids):
        raise InputError(f"NAIF ids {list(ids)}: a spacecraft's id is negative (NAIF IDs Required Reading); "
                         "positive ids name natural bodies, 399 the Earth itself")
    if comment is None:
        comment = (
            "tianqin-tdi: TianQin satellites' geocentric orbits, Chebyshev series fitted to the integrator's\n"
            f"samples (Newhall 1989). Fit settings: degree {orbit.meta.get('degree')}, segment "
            f"{orbit.meta.get('segment')} s, velocity weight {orbit.meta.get('velocity_weight')}.\n"
            f"Targets {ids} are S1..S{n_sat}; centre {center}; frame J2000 (ICRF-aligned); TDB.\n"
        )
    coef_km = orbit.coefficients / 1e3  # (K, n_seg, n_sat, 3)
    half = orbit.half
    if data_type == 3:
        dc = _cheb.chebder(orbit.coefficients, axis=0) / half[None, :, None, None] / 1e3
        dc = np.concatenate([dc, np.zeros((1,) + dc.shape[1:])], axis=0)
    lengths = np.diff(orbit.boundaries)
    runs = sorted(_runs(lengths), key=lambda r: r[1] - r[0])  # longest run last
    et_bounds = T0_SECONDS_PAST_J2000 + orbit.boundaries

    arrays, summaries, names = [], [], []
    for i, j in runs:
        mid = T0_SECONDS_PAST_J2000 + orbit.mid[i:j]
        for k in range(n_sat):
            parts = [mid[:, None], half[i:j, None], coef_km[:, i:j, k, :].transpose(1, 2, 0).reshape(j - i, -1)]
            if data_type == 3:
                parts.append(dc[:, i:j, k, :].transpose(1, 2, 0).reshape(j - i, -1))
            records = np.hstack(parts)  # (n, rsize)
            rsize = records.shape[1]
            trailer = np.array([et_bounds[i], lengths[i], rsize, j - i], dtype=float)
            arrays.append(np.concatenate([records.ravel(), trailer]))
            summaries.append((et_bounds[i], et_bounds[j], ids[k], center, frame, data_type))
            names.append(f"TIANQIN S{k + 1} {i}-{j}")

    comments = _comment_records(comment) if comment else []
    n_pairs = -(-len(summaries) // _SUMMARIES_PER_RECORD)
    first_summary = 2 + len(comments)
    data_record = first_summary + 2 * n_pairs
    address = (data_record - 1) * _WORDS + 1
    descriptors = []
    for arr, summ in zip(arrays, summaries):
        descriptors.append(summ + (address, address + arr.size - 1))
        address += arr.size
    free = address

    summary_records = []
    for p in range(n_pairs):
        chunk = descriptors[p * _SUMMARIES_PER_RECORD:(p + 1) * _SUMMARIES_PER_RECORD]
        this = first_summary + 2 * p
        nxt = this + 2 if p + 1 < n_pairs else 0
        prev = this - 2 if p > 0 else 0
        body = struct.pack("<ddd", nxt, prev, len(chunk))
        for d in chunk:
            body += struct.pack("<dd6i", *d)
        name_chunk = names[p * _SUMMARIES_PER_RECORD:(p + 1) * _SUMMARIES_PER_RECORD]
        name_body = b"".join(n.encode("ascii")[:40].ljust(40) for n in name_chunk)
        summary_records += [body.ljust(_RECORD, b"\0"), name_body.ljust(_RECORD, b" ")]

    file_record = struct.pack(
        "<8sII60sIII8s603s28s297s",
        b"DAF/SPK ", 2, 6, internal_name.encode("ascii")[:60].ljust(60),
        first_summary, first_summary + 2 * (n_pairs - 1), free, b"LTL-IEEE",
        b"\0" * 603, _FTPSTR, b"\0" * 297,
    )
    data = np.concatenate(arrays).astype("<f8").tobytes()
    data += b"\0" * (-len(data) % _RECORD)
    with atomic_output(path) as tmp, open(tmp, "wb") as fh:  # atomic: the old kernel stays whole
        fh.write(file_record)
        for rec in comments:
            fh.write(rec)
        for rec in summary_records:
            fh.write(rec)
        fh.write(data)
    return path


def spk_position(path, target, t, center=EARTH):
    """Position [m] and velocity [m/s] of ``target`` w.r.t. ``center`` from an SPK file at ``t`` [s from t0].

    Reads with jplephem; the Julian date is split into whole days and a fraction (jplephem's two-part
    ``tdb + tdb2``) so that the time keeps its float64 resolution. Segments of the pair are chosen by time.
    Returns (position (3, N), velocity (3, N)).
    """
    from jplephem.spk import SPK

    t = np.atleast_1d(np.asarray(t, dtype=float))
    whole = np.floor(t / DAY)
    tdb = T0_JD_TDB + whole
    tdb2 = (t - whole * DAY) / DAY
    et = T0_SECONDS_PAST_J2000 + t
    pos = np.full((3, t.size), np.nan)
    vel = np.full((3, t.size), np.nan)
    with SPK.open(str(path)) as kernel:
        for seg in kernel.segments:
            if seg.center != center or seg.target != target:
                continue
            sel = (et >= seg.start_second) & (et <= seg.end_second) & np.isnan(pos[0])
            if sel.any():
                p, v = seg.compute_and_differentiate(tdb[sel], tdb2[sel])
                pos[:, sel] = p[:3] * 1e3
                vel[:, sel] = v[:3] * 1e3 / DAY
    if np.isnan(pos).any():
        raise InputError(f"{path}: no segment for target {target} (centre {center}) at some of the times")
    return pos, vel


__all__ = ["write_spk", "spk_position", "DEFAULT_NAIF_IDS", "T0_SECONDS_PAST_J2000"]
