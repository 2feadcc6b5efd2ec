"""``tqtdi orbit fit`` (Chebyshev interpolation), ``tqtdi orbit lighttimes`` and ``tqtdi orbit spk``.

Zhou et al. 2021, Sec. II C (interpolation, precision ~1e-10 km) and Sec. III (the six links' light times).

    tqtdi orbit fit orbit.npz -o orbit_cheb.npz [--report]
    tqtdi orbit lighttimes orbit_cheb.npz --cadence 600 -o lt.npz [--plot fig.png]
    tqtdi orbit spk orbit_cheb.npz -o orbit.bsp
"""

import json

import numpy as np

from orbits.base import validate as v
from orbits.base.errors import InputError
from orbits.constants import DAY
from orbits.trajectory import save_tagged_npz
from tdialgebra.cli.figures import check_figure_path, pyplot, write_figure

#: Chebyshev degree per segment: 3 (C1 constraints at both ends) to 200 (the fit matrices stay small; the
#: segment must also hold degree // 2 + 1 samples, checked by the fit).
DEGREE = (3, 200)
#: Relative weight of velocity residuals.
VELOCITY_WEIGHT = (0.0, 1e6, "")

LT_FORMAT = "tianqin-tdi-lighttimes-1"


def register(subparsers):
    """Add ``fit``, ``lighttimes`` and ``spk`` to the ``tqtdi orbit`` sub-commands."""
    f = subparsers.add_parser("fit", help="Chebyshev interpolation of a trajectory (Newhall 1989, paper Sec. II C)")
    f.add_argument("trajectory", help="trajectory file (.npz written by 'tqtdi orbit integrate')")
    f.add_argument("-o", "--output", required=True, help="interpolated-orbit file (.npz) to write")
    f.add_argument("--degree", type=int, default=15,
                   help=f"polynomial degree per segment, {DEGREE[0]}..{DEGREE[1]} (default 15)")
    f.add_argument("--segment-days", type=float, default=0.5,
                   help=f"segment length [day], {v.SEGMENT_DAYS[0]:.4g}..{v.SEGMENT_DAYS[1]:g}, a whole number of "
                        "sampling steps, at most the span (default 0.5)")
    f.add_argument("--velocity-weight", type=float, default=0.4,
                   help="weight of a velocity residual against 1 for a position residual, 0..1e6 (default 0.4)")
    f.add_argument("--report", action="store_true",
                   help="print the fit quality: at the samples, between them against the integrator at a "
                        "finer step, and the jumps at segment boundaries")
    f.add_argument("--reference", metavar="TRAJ",
                   help="reference trajectory for the report (default: re-integrate at --reference-step)")
    f.add_argument("--reference-step", type=float, default=600.0,
                   help=f"step [s] of the re-integration for the report, {v.STEP_S[0]:g}..{v.STEP_S[1]:g} "
                        "(default 600)")
    f.add_argument("--reference-days", type=float, default=30.0,
                   help="span [day] of the re-integration from the first sample, 0..5479 (default 30; 0: all)")
    f.add_argument("--json", action="store_true", help="print the report as JSON")
    f.set_defaults(func=run_fit)

    lt = subparsers.add_parser("lighttimes", help="the six links' light times L_l(t) and dL_l/dt on a time grid")
    lt.add_argument("orbit", help="interpolated-orbit file (.npz written by 'tqtdi orbit fit')")
    lt.add_argument("--cadence", type=float, default=600.0,
                    help=f"time step of the grid [s], >= {v.CADENCE_S[0]:g}, at most the span, at most "
                         f"{v.MAX_SAMPLES} times (default 600)")
    lt.add_argument("-o", "--output", required=True, help="light-time file (.npz) to write")
    lt.add_argument("--shapiro", default="earth",
                    help="Shapiro delays: comma list of earth, sun, or none (default earth)")
    lt.add_argument("--exact", action="store_true",
                    help="solve the light-time equation at every time instead of the Chebyshev fast path")
    lt.add_argument("--plot", metavar="FIG", help="figure: L_l - mean and L_l - L_l' against time")
    lt.set_defaults(func=run_lighttimes)

    s = subparsers.add_parser("spk", help="export an interpolated orbit as an SPK kernel (type 2 or 3)")
    s.add_argument("orbit", help="interpolated-orbit file (.npz written by 'tqtdi orbit fit')")
    s.add_argument("-o", "--output", required=True, help="SPK file (.bsp) to write")
    s.add_argument("--type", type=int, default=2, choices=(2, 3), help="SPK segment type (default 2)")
    s.add_argument("--naif-ids", default=None, help="comma-separated NAIF ids of S1,S2,S3, e.g. --naif-ids=-901,-902,-903 (default -910001..3)")
    s.set_defaults(func=run_spk)


# ------------------------------------------------------------------------------------------------ fit

def _reference_trajectory(traj, step, days):
    """Re-integrate from the trajectory's first state with its force model at ``step`` (for the report)."""
    fm_meta = traj.meta.get("force_model")
    if not fm_meta:
        return None, "no force model in the trajectory's metadata (give --reference)"
    from orbits.forces import ForceModel
    from orbits.integrate import integrate_states
    from orbits.trajectory import Trajectory

    fm = ForceModel(monopole=fm_meta["monopole"], degree=fm_meta["degree"], order=fm_meta["order"],
                    bodies=tuple(fm_meta["third_bodies"]), relativity=fm_meta["relativity_1pn"],
                    earth_orientation=fm_meta["earth_orientation"])
    t_end = traj.t[-1] if days <= 0 else min(traj.t[-1], traj.t[0] + days * DAY)
    t, r, v = integrate_states(traj.position[:, :, 0], traj.velocity[:, :, 0], t_end, step, fm,
                               t_start=traj.t[0])
    return Trajectory(t, r, v, {"step_s": step}), None


#: Largest position difference [m] between a --reference trajectory and the fitted samples at their common or
#: interpolated times: the integrator at another step or tolerance differs by millimetres, the fit by 1e-7 m;
#: a kilometre means another constellation (other elements, epoch or force model), whose "error" is no fit error.
REFERENCE_TOLERANCE_M = 1e3


def _constellation_trajectory(path, what):
    """The trajectory file ``path``, refused unless it holds the constellation's three satellites (S1, S2, S3)
    with states light times can be computed for (:func:`orbits.base.validate.check_constellation`)."""
    from orbits.trajectory import Trajectory

    traj = Trajectory.load(path)
    if traj.n_sat != 3:
        raise InputError(f"{what} {path!r} holds {traj.n_sat} satellite(s); allowed: the constellation's three "
                         "(S1, S2, S3), as 'tqtdi orbit integrate' writes")
    v.check_constellation(traj.position, traj.velocity, f"{what} {path!r}")
    return traj


def _check_reference(reference, orbit, path):
    """Refuse a --reference that is not the fitted constellation: it must overlap the fit's span and agree with
    the fit to :data:`REFERENCE_TOLERANCE_M` at its times inside it."""
    lo, hi = orbit.span
    inside = (reference.t >= lo) & (reference.t <= hi)
    if not inside.any():
        raise InputError(f"--reference {path!r} spans {reference.t[0]:.0f} .. {reference.t[-1]:.0f} s, outside the "
                         f"fitted span {lo:.0f} .. {hi:.0f} s; allowed: a trajectory of the same constellation over "
                         "the same times")
    t = reference.t[inside]
    worst = float(np.max(np.linalg.norm(orbit.position(t) - reference.position[..., inside], axis=1)))
    if not worst <= REFERENCE_TOLERANCE_M:
        raise InputError(f"--reference {path!r} differs from the fitted trajectory by up to {worst:.3g} m; allowed: "
                         f"at most {REFERENCE_TOLERANCE_M:g} m (the same constellation integrated at another step: "
                         "same elements, epoch and force model)")


def run_fit(args):
    """Fit, then (``--report``) check the reference and compute the report, all before the output is written: a
    failed command leaves an old output intact."""
    from orbits.chebyshev import ChebyshevOrbit, fit_report, format_report

    output = v.check_output(args.output, (".npz",), "--output", inputs=[args.trajectory, args.reference])
    degree = v.check_integer(args.degree, "--degree", *DEGREE)
    seg = v.check_number(args.segment_days, "--segment-days", *v.SEGMENT_DAYS) * DAY
    v.check_number(args.velocity_weight, "--velocity-weight", *VELOCITY_WEIGHT)
    if args.report:
        v.check_number(args.reference_step, "--reference-step", *v.STEP_S)
        v.check_number(args.reference_days, "--reference-days", 0.0, 15 * 365.25, "day")
    traj = _constellation_trajectory(args.trajectory, "trajectory")
    reference = None
    if args.report and args.reference:
        reference = _constellation_trajectory(args.reference, "--reference")
    span = float(traj.t[-1] - traj.t[0])
    if seg > span:
        raise InputError(f"--segment-days {args.segment_days:g} is longer than the trajectory's span "
                         f"{span / DAY:.4g} days")
    orbit = ChebyshevOrbit.fit(traj, degree=degree, segment=seg, velocity_weight=args.velocity_weight)
    report = note = None
    if args.report:
        if reference is not None:
            _check_reference(reference, orbit, args.reference)
        else:
            reference, note = _reference_trajectory(traj, args.reference_step, args.reference_days)
        report = fit_report(orbit, traj, reference)
    orbit.save(output, inputs=[args.trajectory, args.reference])
    print(f"wrote {output}: {traj.n_sat} satellites, {orbit.n_segments} segments of degree {orbit.degree}, "
          f"span {orbit.span[0]:.0f} .. {orbit.span[1]:.0f} s")
    if report is not None:
        if args.json:
            print(json.dumps(report, indent=1))
        else:
            print(format_report(report))
            if note:
                print(f"(between samples: {note})")
    return 0


# ------------------------------------------------------------------------------------------------ light times

def run_lighttimes(args):
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.lighttime import LINK_NAMES, light_time_table

    cadence = v.check_number(args.cadence, "--cadence", *v.CADENCE_S)
    output = v.check_output(args.output, (".npz",), "--output", inputs=[args.orbit])
    check_figure_path(args.plot, inputs=[args.orbit, args.output])
    table = light_time_table(ChebyshevOrbit.load(args.orbit), cadence, shapiro=args.shapiro, exact=args.exact)
    t, lt, rate, meta = table["t"], table["L"], table["Ldot"], table["meta"]
    save_tagged_npz(output, LT_FORMAT, {"t": t, "links": np.array(LINK_NAMES), "L": lt, "Ldot": rate}, meta,
                    inputs=[args.orbit])
    print(f"wrote {output}: {t.size} times x 6 links, cadence {cadence:g} s, Shapiro {meta['shapiro'] or 'none'}")
    print("link   mean L [s]          min - mean [s]   max - mean [s]   max |dL/dt|")
    for k, link in enumerate(LINK_NAMES):
        m = lt[k].mean()
        print(f"{link:4s}  {m:.15f}  {lt[k].min() - m:+.6e}   {lt[k].max() - m:+.6e}   {np.abs(rate[k]).max():.3e}")
    sag = (lt[:3] - lt[3:]).sum(axis=0)
    print(f"Sagnac sum_l (L_l - L_l'): mean {sag.mean():+.6e} s, range {np.ptp(sag):.3e} s")
    if args.plot:
        _plot_lighttimes(t, lt, args.plot)
        print(f"wrote {args.plot}")
    return 0


def _plot_lighttimes(t, lt, path):
    """Two panels: L_l(t) - mean (six links), and L_l - L_l' (Sagnac asymmetry), against time in days."""
    from orbits.lighttime import LINK_NAMES

    plt = pyplot()

    days = t / DAY
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for k, link in enumerate(LINK_NAMES):
        ax1.plot(days, (lt[k] - lt[k].mean()) * 1e3, lw=0.8, ls="-" if k < 3 else "--", label=f"$L_{{{link}}}$")
    ax1.set_ylabel(r"$L_l(t) - \langle L_l \rangle$ [ms]")
    ax1.legend(ncol=6, fontsize=8, loc="upper right")
    for k in range(3):
        ax2.plot(days, (lt[k] - lt[k + 3]) * 1e6, lw=0.8, label=f"$L_{k + 1} - L_{{{k + 1}'}}$")
    ax2.set_ylabel(r"$L_l - L_{l'}$ [$\mu$s]")
    ax2.set_xlabel("time since t0 = MJD 64104.5 TDB [day]")
    ax2.legend(ncol=3, fontsize=8, loc="upper right")
    fig.tight_layout()
    write_figure(fig, path, dpi=120)


# ------------------------------------------------------------------------------------------------ spk

def run_spk(args):
    from orbits.chebyshev import ChebyshevOrbit
    from tdialgebra.io.spk import write_spk

    output = v.check_output(args.output, (".bsp",), "--output", inputs=[args.orbit])
    ids = None
    if args.naif_ids is not None:
        ids = [v.check_integer(x.strip(), "--naif-ids entry", -(2**31), 2**31 - 1) for x in args.naif_ids.split(",")]
    orbit = ChebyshevOrbit.load(args.orbit)
    write_spk(orbit, output, naif_ids=ids, data_type=args.type)  # atomic
    print(f"wrote {output}: SPK type {args.type}, {orbit.n_sat} targets, centre 399 (Earth), frame J2000")
    return 0
