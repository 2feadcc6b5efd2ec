"""``tqtdi orbit integrate``: elements -> five-year trajectory (.npz), with a progress bar and a summary.

    tqtdi orbit integrate --elements table1 --years 5 -o orbit.npz

``--elements`` takes a preset (``table1``, ``nominal``) or a JSON file (see :mod:`orbits.presets`).
Bad input (unknown preset, non-positive span, e >= 1, a span outside the ephemeris, an unreadable file)
is an :class:`orbits.base.errors.InputError`: one line on stderr, exit status 2.
"""

import math
import time

import numpy as np

from orbits.base import validate as v
from orbits.base.errors import InputError
from orbits.constants import JULIAN_YEAR, R_EARTH_EGM2008


def register(subparsers):
    p = subparsers.add_parser("integrate", help="integrate the constellation's orbits (RKF7(8), full force model)",
                              description="Integrate the three satellites from their elements at t0 = MJD 64104.5 TDB.")
    p.add_argument("--elements", default="table1", help="preset (table1, nominal, optimized) or a JSON elements file [table1]")
    p.add_argument("--years", type=float, default=5.0,
                   help="duration in Julian years, > 0, at least one --step, within the ephemeris (DE421 ends in "
                        "2050: at most 15.6) [5]")
    p.add_argument("--step", type=float, default=3600.0,
                   help=f"fixed step in seconds, {v.STEP_S[0]:g}..{v.STEP_S[1]:g}, at most {v.MAX_SAMPLES} steps "
                        "in the span [3600]")
    p.add_argument("--degree", type=int, default=8, help="EGM2008 degree, 0..30 (< 2: off) [8]")
    p.add_argument("--order", type=int, default=None, help="EGM2008 order, <= degree [= degree]")
    p.add_argument("--bodies", default="all", help="comma-separated third bodies, 'all' or 'none' [all]")
    p.add_argument("--no-relativity", action="store_true", help="switch off the 1PN term (Eq. 6)")
    p.add_argument("--ephemeris", default="de421", help="de421 or a path to an SPK .bsp file [de421]")
    p.add_argument("-o", "--output", default="orbit.npz", help="output trajectory file (.npz) [orbit.npz]")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _bodies(text):
    from orbits.ephemeris import BODIES

    if text == "all":
        return BODIES
    if text == "none":
        return ()
    return tuple(b.strip().lower() for b in text.split(",") if b.strip())


def run(args):
    from orbits.ephemeris import load_ephemeris
    from orbits.forces import ForceModel
    from orbits.integrate import integrate
    from orbits.presets import load_elements

    if not (math.isfinite(args.years) and args.years > 0):
        raise InputError(f"--years {args.years!r}; allowed: a finite number > 0")
    years = args.years  # the upper bound is the ephemeris' span (checked below, before the work)
    step = v.check_number(args.step, "--step", *v.STEP_S)
    check_span_and_step(years * JULIAN_YEAR, step)
    output = v.check_output(args.output, (".npz",), "--output",
                            inputs=[args.elements, args.ephemeris])
    elements = check_elements(load_elements(args.elements))
    fm = ForceModel(degree=args.degree, order=args.order, bodies=_bodies(args.bodies), relativity=not args.no_relativity)
    eph = load_ephemeris(args.ephemeris)
    eph.check_span(np.array([0.0, args.years * JULIAN_YEAR]))
    start = time.perf_counter()
    traj = integrate(elements, years=years, step=step, force_model=fm, ephemeris=eph,
                     progress=False if args.no_progress else None)
    wall = time.perf_counter() - start
    try:
        traj.save(output, inputs=[args.elements])
    except OSError as exc:
        raise InputError(f"cannot write {output}: {exc.strerror or exc}") from None
    print(summary(traj, wall, output))
    return 0


def check_span_and_step(span, step):
    """InputError unless the span [s] holds at least one step [s] and at most :data:`orbits.base.validate.MAX_SAMPLES`."""
    if step > span:
        raise InputError(f"--step {step:g} s is longer than the span {span:g} s ({span / JULIAN_YEAR:.4g} yr)")
    if span / step > v.MAX_SAMPLES:
        raise InputError(f"--years / --step gives {span / step:.3g} steps; allowed: at most {v.MAX_SAMPLES} "
                         "(raise --step or shorten --years)")


#: Largest |angle| accepted for Omega, omega and M [deg]: beyond it a float64 angle keeps less than 1e-9 deg
#: of precision after reduction to one turn.
MAX_ANGLE_DEG = 1e6


def check_elements(elements):
    """InputError if an element set puts a satellite's perigee inside the Earth or its apogee beyond the Earth's
    Hill sphere (bounds :data:`orbits.base.validate.A_KM`), an inclination outside 0..180 deg, or an angle beyond
    :data:`MAX_ANGLE_DEG`."""
    a_km = np.atleast_1d(elements.a) / 1e3
    e = np.atleast_1d(elements.e)
    i_deg = np.degrees(np.atleast_1d(elements.i)) if hasattr(elements, "i") else None
    lo, hi, _ = v.A_KM
    for k, (a, ek) in enumerate(zip(a_km, e), start=1):
        if a * (1 - ek) < lo:
            raise InputError(f"satellite {k}: perigee {a * (1 - ek):.1f} km (a = {a:g} km, e = {ek:g}) is inside "
                             f"the Earth (radius {lo:g} km)")
        if a * (1 + ek) > hi:
            raise InputError(f"satellite {k}: apogee {a * (1 + ek):.4g} km (a = {a:g} km, e = {ek:g}) is beyond "
                             f"the Earth's Hill sphere ({hi:g} km); the orbit would not be geocentric")
    if i_deg is not None:
        for k, inc in enumerate(np.broadcast_to(i_deg, a_km.shape), start=1):
            if not 0.0 <= inc <= 180.0:
                raise InputError(f"satellite {k}: inclination {inc:g} deg; allowed: 0..180 deg")
    for name in ("Omega", "omega", "M"):
        values = np.degrees(np.atleast_1d(getattr(elements, name, 0.0)))
        for k, x in enumerate(np.broadcast_to(values, a_km.shape), start=1):
            if not abs(x) <= MAX_ANGLE_DEG:
                raise InputError(f"satellite {k}: {name} = {x:g} deg; allowed: -{MAX_ANGLE_DEG:g}..{MAX_ANGLE_DEG:g} "
                                 "deg (larger angles lose their precision)")
    return elements


def summary(traj, wall, path):
    """One screen of text: elements, force model, span, armlengths, output."""
    m = traj.meta
    fmd = m["force_model"]
    lines = [
        f"tqtdi orbit integrate: {traj.n_sat} satellites, {traj.n_samples - 1} steps of {m['step_s']:g} s "
        f"({traj.t[-1] / JULIAN_YEAR:.4g} yr from MJD {m['epoch']['mjd_tdb']} TDB) in {wall:.2f} s",
        f"force model: monopole {'on' if fmd['monopole'] else 'off'}, {fmd['geopotential']}, "
        f"{len(fmd['third_bodies'])} third bodies, 1PN {'on' if fmd['relativity_1pn'] else 'off'}; "
        f"ephemeris {m['ephemeris']['name']}",
        "  sat      a [km]      i [deg]        e",
    ]
    for k, s in enumerate(m["elements"]["satellites"], start=1):
        lines.append(f"  S{k}  {s['a_km']:12.4f}  {s['i_deg']:9.4f}  {s['e']:11.4e}")
    if traj.n_sat == 3:
        lines.append("  arm (opposite)   L min [km]     L max [km]    variation [km]")
        r = traj.position
        for k in range(3):
            a, b = (k + 1) % 3, (k + 2) % 3
            L = np.linalg.norm(r[a] - r[b], axis=0) / 1e3
            lines.append(f"  {k + 1} (S{a + 1}-S{b + 1})      {L.min():12.3f}  {L.max():12.3f}  {L.max() - L.min():10.3f}")
    radius = np.linalg.norm(traj.position, axis=1) / 1e3
    lines.append(f"  geocentric radius {radius.min():.3f} .. {radius.max():.3f} km")
    inside = radius * 1e3 < R_EARTH_EGM2008
    if inside.any():
        k, i = np.argwhere(inside)[0]
        lines.append(
            f"  WARNING: S{k + 1} is inside the Earth (r < {R_EARTH_EGM2008 / 1e3:.1f} km) from day "
            f"{traj.t[i] / 86400.0:.2f}: the orbit is not physical from there on (the point-mass force "
            "model has no surface)"
        )
    lines.append(f"written: {path}")
    return "\n".join(lines)
