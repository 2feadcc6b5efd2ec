"""Constellation geometry and stability of TianQin's triangle: arms, breathing angles, range rates, pointing.

Zhou et al. 2021 (PRD 103, 103026), Sec. II B and Fig. 2; requirements from Luo et al. 2016 (CQG 33,
035010) and Ye et al. 2019 (IJMPD 28, 1950121), as quoted in the paper's Sec. II:

(a) armlength variation below 0.5 % of sqrt(3) x 1e5 km (866 km);
(b) breathing-angle variation below 0.1 deg over the first 2 years and below 0.2 deg over 5 years;
(c) range rate (the paper's "Doppler velocity") below 5 m/s over 2 years and below 10 m/s over 5.

Definitions used throughout (all from the instantaneous positions of one :class:`~orbits.trajectory.Trajectory`,
geocentric equatorial ICRF-aligned frame, no light-time correction):

- Arm k is the arm opposite S_k (docs/design.md): arm 1 joins S2 and S3, arm 2 joins S3 and S1, arm 3 joins S1
  and S2. ``L_k(t) = |r_j(t) - r_i(t)|`` [m].
- Armlength variation: ``L_k(t) - L_k(0)`` [m], the quantity squared and summed in the objective of
  Eq. (7). Requirement (a) is applied to it. (Deviation from the nominal sqrt(3) x 1e5 km is reported too.)
- Breathing angle at S_k: the interior angle of the triangle at S_k, between the directions to the other
  two satellites [rad]. Its *variation* is the deviation from 60 deg, ``theta_k(t) - 60 deg``: the TianQin
  reading (Ye et al. 2019 plot the angles as "60 deg +- ..."). Requirement (b) is applied to
  ``max |theta_k - 60 deg|``. The deviation from the initial angle, ``theta_k(t) - theta_k(0)``, is reported
  as well. The two readings differ by at most the initial offset (Table 1 elements: -0.005, +0.015,
  -0.010 deg at t0), so both make the paper's Table 1 orbit pass: integrated 5 yr with the full model
  (EGM2008 8x8, ten bodies, 1PN, 1 h RKF7(8)) it gives max |theta - 60 deg| = 0.0886 deg in 2 yr and
  0.1244 deg in 5 yr, and max |theta - theta(0)| = 0.0890 and 0.1340 deg (limits 0.1 and 0.2 deg).
- Range rate of arm k: ``dL_k/dt = (r_ij . v_ij) / |r_ij|`` [m/s] with ``r_ij = r_j - r_i`` and
  ``v_ij = v_j - v_i``, the relative velocity projected on the line of sight: exact derivative of the
  instantaneous distance (no finite differences).
- Detector-plane normal: ``n = (r2 - r1) x (r3 - r1) / |...|``, oriented by the satellite order, which for
  the nominal constellation (M_k = 60, 180, 300 deg) is the orbital angular momentum, pointing *toward*
  RX J0806.3+1527 (paper Fig. 1, z' axis). Pointing deviation: the angle between n and the source direction
  [rad].

Every function is vectorised over time: arrays ``(N,)`` or ``(3, N)`` per arm, no Python loop per sample.

>>> import numpy as np
>>> from orbits.trajectory import Trajectory
>>> t = np.array([0.0, 3600.0])
>>> ang = np.radians([0.0, 120.0, 240.0])
>>> r = 1e8 * np.stack([np.stack([np.cos(a) + 0 * t, np.sin(a) + 0 * t, 0 * t]) for a in ang])
>>> traj = Trajectory(t, r, 0 * r)
>>> np.round(armlengths(traj) / 1e8, 6)[:, 0]
array([1.732051, 1.732051, 1.732051])
>>> np.round(np.degrees(breathing_angles(traj)), 9)[:, 0]
array([60., 60., 60.])
"""

import math

import numpy as np

from orbits.base.errors import InputError
from orbits.constants import DAY, JULIAN_YEAR, NOMINAL_ARM, OBLIQUITY_J2000, RXJ0806_ECL_LAT, RXJ0806_ECL_LON

# Arm k (1-based, opposite S_k) joins satellites (i, j) (0-based indices into the trajectory).
ARM_ENDS = {1: (1, 2), 2: (2, 0), 3: (0, 1)}

# Requirements (paper Sec. II, from Luo et al. 2016 and Ye et al. 2019).
ARM_VARIATION_LIMIT = 0.005 * NOMINAL_ARM  # [m] 0.5 % of sqrt(3) x 1e5 km = 866.03 km
BREATHING_LIMITS = ((2.0 * JULIAN_YEAR, math.radians(0.1)), (5.0 * JULIAN_YEAR, math.radians(0.2)))  # [s], [rad]
RANGE_RATE_LIMITS = ((2.0 * JULIAN_YEAR, 5.0), (5.0 * JULIAN_YEAR, 10.0))  # [s], [m/s]
ARM_WINDOW = 5.0 * JULIAN_YEAR  # [s] mission lifetime over which (a) is checked

SIXTY_DEG = math.pi / 3.0


def _check(traj):
    if traj.n_sat != 3:
        raise InputError(f"constellation metrics need exactly 3 satellites, the trajectory has {traj.n_sat}")
    if traj.n_samples < 1:
        raise InputError("the trajectory has no samples")


def ecliptic_to_equatorial(vec_ecl, obliquity=OBLIQUITY_J2000):
    """Rotate vectors from the J2000 ecliptic to the equatorial (ICRF-aligned) frame: R_x(-eps).

    vec_ecl : array (3, ...) ; obliquity [rad], default 84381.448 arcsec (orbits.constants).
    Standard rotation, e.g. Montenbruck & Gill 2000, Eq. (2.96) (inverse direction).
    """
    v = np.asarray(vec_ecl, dtype=float)
    c, s = math.cos(obliquity), math.sin(obliquity)
    return np.stack([v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]])


def source_direction(lon=RXJ0806_ECL_LON, lat=RXJ0806_ECL_LAT):
    """Unit vector (3,) toward a source at ecliptic (lon, lat) [rad], in the equatorial frame.

    Default: RX J0806.3+1527, lambda = 120.5 deg, beta = -4.7 deg (orbits.constants).
    """
    ecl = np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)])
    return ecliptic_to_equatorial(ecl)


def arm_vectors(traj):
    """Separation vectors r_j - r_i of arms 1, 2, 3 [m], array (3 arms, 3, N)."""
    _check(traj)
    r = traj.position
    return np.stack([r[j] - r[i] for i, j in (ARM_ENDS[k] for k in (1, 2, 3))])


def armlengths(traj):
    """Instantaneous armlengths ``L_k(t) = |r_j - r_i|`` of arms k = 1, 2, 3 (opposite S_k) [m], array (3, N)."""
    return np.linalg.norm(arm_vectors(traj), axis=1)


def armlength_variations(traj):
    """L_k(t) - L_k(t_0) [m], array (3, N): the change from the initial armlength (paper Eq. 7, Fig. 2a)."""
    L = armlengths(traj)
    return L - L[:, :1]


def range_rates(traj):
    """Range rates ``dL_k/dt = (r_ij . v_ij) / |r_ij|`` of arms k = 1, 2, 3 [m/s], array (3, N).

    The relative velocity along the line of sight (paper's Doppler velocity, Fig. 2c); analytic from the
    sampled positions and velocities.
    """
    _check(traj)
    r, v = traj.position, traj.velocity
    out = []
    for k in (1, 2, 3):
        i, j = ARM_ENDS[k]
        d = r[j] - r[i]
        out.append(np.einsum("an,an->n", d, v[j] - v[i]) / np.linalg.norm(d, axis=0))
    return np.stack(out)


def breathing_angles(traj):
    """Interior angles theta_k(t) of the triangle at S_1, S_2, S_3 [rad], array (3, N).

    ``theta_k = atan2(|u x w|, u . w)`` with u, w the vectors from S_k to the other two satellites (the atan2
    form keeps full precision near any angle). The three sum to pi exactly up to rounding.
    """
    _check(traj)
    r = traj.position
    out = []
    for k in range(3):
        u = r[(k + 1) % 3] - r[k]
        w = r[(k + 2) % 3] - r[k]
        out.append(np.arctan2(np.linalg.norm(np.cross(u, w, axis=0), axis=0), np.einsum("an,an->n", u, w)))
    return np.stack(out)


def detector_normal(traj):
    """Unit normal (r2 - r1) x (r3 - r1) of the detector plane, array (3, N), equatorial frame."""
    _check(traj)
    r = traj.position
    n = np.cross(r[1] - r[0], r[2] - r[0], axis=0)
    return n / np.linalg.norm(n, axis=0)


def pointing_deviation(traj, lon=RXJ0806_ECL_LON, lat=RXJ0806_ECL_LAT):
    """Angle between the detector-plane normal and the source direction [rad], array (N,) (paper Fig. 2d).

    Source at ecliptic J2000 (lon, lat) [rad]; default RX J0806.3+1527. atan2 form for precision at
    small angles.
    """
    n = detector_normal(traj)
    s = source_direction(lon, lat)[:, None]
    return np.arctan2(np.linalg.norm(np.cross(n, s, axis=0), axis=0), np.einsum("an,an->n", n, s))


def objective(traj, unit=1.0e3):
    """Paper Eq. (7): O = sum_k sum_{i=1..N} (L_k,i - L_k,0)^2 over the trajectory samples.

    unit : length unit [m] in which the differences are expressed; default 1 km, so O is in km^2
    (the units of the paper's Table 1). The paper's samples are hourly over the span; O depends on the
    sampling, so compare values only for the same step and span (the trajectory's ``meta['step']``).
    """
    dL = armlength_variations(traj) / unit
    return float(np.sum(dL[:, 1:] ** 2))


def _extreme(values, t, window):
    """Largest |values| over samples with t <= window: (signed value, index k of the row, time [s])."""
    mask = t <= window * (1.0 + 1e-12) + 1.0
    sub = np.abs(values[:, mask])
    flat = int(np.argmax(sub))
    k, n = np.unravel_index(flat, sub.shape)
    return float(values[:, mask][k, n]), int(k), float(t[mask][n])


def requirements_report(traj):
    """The paper's three stability requirements checked on a trajectory (Sec. II; Fig. 2).

    Returns a dict with ``checks``: a list of dicts, one per criterion, each with ``name``, ``quantity``,
    ``window_s`` (span the criterion covers [s]), ``covered`` (the trajectory reaches the end of the window),
    ``limit``, ``extreme`` (signed value with the largest magnitude), ``which`` (arm k or satellite k,
    1-based), ``t_s`` and ``t_day`` (when), ``passed`` (``|extreme| < limit``) and ``unit``. Also ``objective_km2``
    (Eq. 7), ``all_passed`` (every check passed and covered), and informational extremes: the deviation of
    the breathing angles from their *initial* values and of the arms from the nominal sqrt(3) x 1e5 km.

    A check whose window is longer than the trajectory is evaluated on the samples available and flagged
    ``covered: False`` (a window counts as covered when the last sample is within one sampling step of its
    end); ``all_passed`` is then False. Each check's ``status`` is ``FAIL`` (a failure within the span is
    final), ``pass`` or ``not evaluated`` (passed so far, window not covered); the report's ``status`` is
    ``not met``, ``not evaluated`` or ``met`` accordingly.
    """
    _check(traj)
    t = traj.t - traj.t[0]
    span = float(t[-1])
    dL = armlength_variations(traj)
    theta = breathing_angles(traj)
    rr = range_rates(traj)
    dtheta = np.degrees(theta - SIXTY_DEG)
    checks = []

    step = float(np.median(np.diff(t))) if t.size > 1 else 0.0

    def add(name, quantity, values, window, limit, unit, which_kind):
        ext, k, tk = _extreme(values, t, window)
        checks.append({
            "name": name, "quantity": quantity, "window_s": window, "covered": bool(span >= window - step - 1.0),
            "limit": limit, "extreme": ext, "which": f"{which_kind} {k + 1}", "t_s": tk, "t_day": tk / DAY,
            "passed": bool(abs(ext) < limit), "unit": unit,
        })
        c = checks[-1]  # a failure within the span is final; a pass on a span shorter than the window is not
        c["status"] = "FAIL" if not c["passed"] else ("pass" if c["covered"] else "not evaluated")

    add("(a) armlength variation", "L_k - L_k(0)", dL / 1e3, ARM_WINDOW, ARM_VARIATION_LIMIT / 1e3, "km", "arm")
    for window, limit in BREATHING_LIMITS:
        add(f"(b) breathing angle, {window / JULIAN_YEAR:g} yr", "theta_k - 60 deg", dtheta, window,
            math.degrees(limit), "deg", "S")
    for window, limit in RANGE_RATE_LIMITS:
        add(f"(c) range rate, {window / JULIAN_YEAR:g} yr", "dL_k/dt", rr, window, limit, "m/s", "arm")

    dtheta0 = np.degrees(theta - theta[:, :1])
    info = {}
    for label, values, window in (("breathing_from_initial_2yr_deg", dtheta0, 2 * JULIAN_YEAR),
                                  ("breathing_from_initial_5yr_deg", dtheta0, 5 * JULIAN_YEAR),
                                  ("arm_from_nominal_km", (armlengths(traj) - NOMINAL_ARM) / 1e3, ARM_WINDOW)):
        ext, k, tk = _extreme(values, t, window)
        info[label] = {"extreme": ext, "which": k + 1, "t_day": tk / DAY}
    pd = pointing_deviation(traj)
    n = int(np.argmax(pd))
    info["pointing_deviation_max_deg"] = {"extreme": math.degrees(float(pd[n])), "t_day": float(t[n]) / DAY}
    statuses = {c["status"] for c in checks}
    return {
        "checks": checks,
        "all_passed": bool(all(c["passed"] and c["covered"] for c in checks)),
        "status": "not met" if "FAIL" in statuses else ("not evaluated" if "not evaluated" in statuses else "met"),
        "objective_km2": objective(traj),
        "span_s": span,
        "span_day": span / DAY,
        "step_s": step,
        "n_samples": int(t.size),
        "info": info,
    }


def format_report(report):
    """The requirements table as plain text (one line per criterion), then O."""
    lines = [f"{'requirement':32s} {'extreme':>12s} {'limit':>9s} {'unit':4s} {'where':6s} {'day':>8s}  result"]
    for c in report["checks"]:
        result = c["status"]
        if result == "not evaluated":
            result += f" (span {report['span_day']:.2f} d shorter than the {c['window_s'] / DAY:.0f} d window)"
        lines.append(f"{c['name']:32s} {c['extreme']:12.5g} {c['limit']:9.4g} {c['unit']:4s} {c['which']:6s} "
                     f"{c['t_day']:8.2f}  {result}")
    info = report["info"]
    lines.append(f"max pointing deviation from RX J0806.3+1527: {info['pointing_deviation_max_deg']['extreme']:.4f} deg"
                 f" (day {info['pointing_deviation_max_deg']['t_day']:.2f})")
    lines.append(f"objective O (Eq. 7) = {report['objective_km2']:.6e} km^2 over {report['n_samples']} samples, "
                 f"step {report['step_s']:g} s, span {report['span_day']:.2f} d")
    lines.append("all requirements met: " + requirements_verdict(report))
    return "\n".join(lines)


def requirements_verdict(report):
    """``yes``, ``no`` (a check failed: final, whatever the span) or ``not evaluated (...)`` (every check within
    the span passed, but some windows are longer than the span) for a :func:`requirements_report`."""
    status = report.get("status")
    if status == "not evaluated":
        names = [c["name"] for c in report["checks"] if c["status"] == "not evaluated"]
        return f"not evaluated (span {report['span_day']:.2f} d shorter than the windows of {', '.join(names)})"
    return "yes" if report["all_passed"] else "no"
