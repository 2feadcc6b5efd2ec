"""``tqtdi orbit metrics`` (constellation stability of a trajectory) and ``tqtdi orbit optimize`` (PSO).

Zhou et al. 2021, Sec. II B: the requirements table and the objective O of Eq. (7) for a trajectory file,
with the four panels of the paper's Fig. 2; and the particle swarm optimisation of the nine initial
elements (a_k, i_k, e_k), writing the best elements in the JSON format :mod:`orbits.presets` reads.
"""

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from orbits.base import validate as v
from orbits.base.atomic import atomic_output
from orbits.base.errors import InputError
from tdialgebra.cli import scheduler
from tdialgebra.cli.figures import check_figure_path, write_figure

#: At most this many orbit integrations per run (particles x iterations; the paper's run is 4,000) and this much
#: memory for one iteration's batched trajectories (particles x samples x 3 satellites x 6 components x 8 B).
MAX_EVALUATIONS = 1_000_000
MAX_SWARM_BYTES = 4e9
#: Local-search evaluations of --polish, and the --penalty and --vmax ranges.
POLISH_EVALS = (1, 100_000)
PENALTY = (0.0, 1e6, "")


def register(subparsers):
    """Add ``metrics`` and ``optimize`` to the ``tqtdi orbit`` sub-commands."""
    m = subparsers.add_parser("metrics", help="constellation stability requirements and Eq. 7 objective of a trajectory")
    m.add_argument("trajectory", help="trajectory file (.npz written by 'tqtdi orbit integrate')")
    m.add_argument("--json", action="store_true", help="print every figure as JSON instead of the table")
    m.add_argument("--plot", metavar="FIG", help="write the four panels of the paper's Fig. 2 to FIG (png, pdf, ...)")
    m.set_defaults(func=run_metrics)

    o = subparsers.add_parser("optimize", help="particle swarm optimisation of the initial elements (paper Eq. 7)")
    o.add_argument("--particles", type=int, default=40,
                   help=f"swarm size, {v.PARTICLES[0]}..{v.PARTICLES[1]}, its trajectories within "
                        f"{MAX_SWARM_BYTES / 1e9:g} GB (default 40)")
    o.add_argument("--iterations", type=int, default=100,
                   help=f"swarm evaluations, the initial swarm included, {v.ITERATIONS[0]}..{v.ITERATIONS[1]}, "
                        f"particles x iterations <= {MAX_EVALUATIONS:.0e} (default 100)")
    o.add_argument("--seed", type=int, default=1, help="random seed, 0..2**63-1 (default 1)")
    o.add_argument("--years", type=float, default=5.0,
                   help=f"span of the objective [Julian yr], > 0 and at most {v.YEARS[1]:g} (DE421), at least one "
                        "--step (default 5)")
    o.add_argument("--step", type=float, default=3600.0,
                   help=f"integration/sampling step [s], {v.STEP_S[0]:g}..{v.STEP_S[1]:g}, at most the span "
                        "(default 3600)")
    o.add_argument("--force-model", default="full",
                   help="'full' (default: EGM2008 8x8, ten bodies, 1PN) or comma-separated changes of it, "
                        "e.g. 'degree=4,bodies=sun+moon,relativity=off,monopole=on'")
    o.add_argument("-o", "--output", required=True, help="elements JSON file to write")
    o.add_argument("--checkpoint", default=None, help="checkpoint file (default: OUTPUT.checkpoint.json)")
    o.add_argument("--resume", action="store_true", help="continue from the checkpoint")
    o.add_argument("--force", action="store_true",
                   help="with --resume: accept a checkpoint made by another version of the code")
    o.add_argument("--polish", action="store_true", help="refine the best particle with a bounded local search")
    o.add_argument("--polish-method", default="Nelder-Mead", choices=("Nelder-Mead", "Powell"))
    o.add_argument("--polish-evals", type=int, default=100,
                   help=f"objective evaluations for the polish, {POLISH_EVALS[0]}..{POLISH_EVALS[1]} (default 100)")
    o.add_argument("--a-range", nargs=2, type=float, metavar=("LO", "HI"), default=(99900.0, 100100.0),
                   help=f"semi-major axis range [km], within {v.A_KM[0]:g}..{v.A_KM[1]:g} with perigee above "
                        "the Earth (default 99900 100100)")
    o.add_argument("--i-range", nargs=2, type=float, metavar=("LO", "HI"), default=(93.2, 96.2),
                   help="inclination range [deg], within 0..180 (default 93.2 96.2)")
    o.add_argument("--e-range", nargs=2, type=float, metavar=("LO", "HI"), default=(0.0, 1e-3),
                   help="eccentricity range, within 0..0.99 (default 0 0.001)")
    o.add_argument("--refine", metavar="ELEMENTS",
                   help="second stage: search a box centred on these elements (preset or JSON), of half-width "
                        "--refine-width x each range, clipped to the ranges")
    o.add_argument("--refine-width", type=float, default=0.02,
                   help="half-width of the --refine box as a fraction of each range (default 0.02)")
    o.add_argument("--penalty", type=float, default=0.0,
                   help="0 (default): Eq. 7 alone, as the paper; > 0: O x (1 + PENALTY x requirement excess), "
                        "an extension that steers the swarm to elements meeting all requirements")
    o.add_argument("--vmax", type=float, default=None,
                   help="velocity clamp, fraction of each range, 1e-9..1 (default 0.2)")
    o.add_argument("--reference", default="table1",
                   help="elements to compare with under the same force model (preset or JSON; 'none' to skip)")
    o.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar on stderr (default: when stderr is a terminal)")
    o.add_argument("--log", action="store_true", help="one line per iteration on stderr (for log files)")
    scheduler.add_arguments(o)
    o.add_argument("--batch", type=int, default=None,
                   help="with a Dask scheduler: particles per task (default 8); results do not depend on it")
    o.set_defaults(func=run_optimize)


# ------------------------------------------------------------------------------------------------ metrics

def run_metrics(args):
    from orbits import constellation as cst
    from orbits.trajectory import Trajectory

    path = Path(args.trajectory)
    if not path.exists():
        raise InputError(f"trajectory file {path} does not exist")
    check_figure_path(args.plot, inputs=[args.trajectory])
    traj = Trajectory.load(path)
    if traj.n_sat != 3:
        raise InputError(f"{path}: constellation metrics need 3 satellites, the file has {traj.n_sat}")
    if traj.n_samples < 2:
        raise InputError(f"{path}: the trajectory has {traj.n_samples} sample(s); need at least 2")
    if traj.t[-1] < traj.t[0]:  # a backward integration: the metrics' windows and spans assume forward time
        raise InputError(f"{path}: time runs backwards ({float(traj.t[0]):.6g} s to {float(traj.t[-1]):.6g} s); "
                         "allowed: a trajectory with increasing times (integrate forwards)")
    v.check_constellation(traj.position, traj.velocity, f"trajectory {path}")
    report = cst.requirements_report(traj)
    if args.plot:
        plot_figure2(traj, args.plot)
        report["figure"] = str(args.plot)
    if args.json:
        json.dump(report, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(f"trajectory {path}: {traj.n_samples} samples, {report['span_day']:.2f} days")
        print(cst.format_report(report))
        if args.plot:
            print(f"figure written to {args.plot}")
    return 0


def plot_figure2(traj, path):
    """The paper's Fig. 2 for a trajectory: (a) armlength variations [km], (b) breathing angles - 60 deg,
    (c) range rates [m/s], (d) pointing deviation from RX J0806.3+1527 [deg], against time [day]."""
    from orbits import constellation as cst
    from orbits.constants import DAY
    from tdialgebra.cli.figures import pyplot

    plt = pyplot()

    days = (traj.t - traj.t[0]) / DAY
    fig, axes = plt.subplots(2, 2, figsize=(11, 8), sharex=True)
    (a, b), (c, d) = axes
    for k, row in enumerate(cst.armlength_variations(traj) / 1e3):
        a.plot(days, row, lw=0.6, label=f"L{k + 1}")
    a.set_ylabel(r"$L_k - L_{k,0}$ [km]")
    a.set_title("(a) armlength variation")
    for k, row in enumerate(np.degrees(cst.breathing_angles(traj)) - 60.0):
        b.plot(days, row, lw=0.6, label=rf"$\theta_{k + 1}$")
    b.set_ylabel(r"$\theta_k - 60^\circ$ [deg]")
    b.set_title("(b) breathing angles")
    for k, row in enumerate(cst.range_rates(traj)):
        c.plot(days, row, lw=0.6, label=f"arm {k + 1}")
    c.set_ylabel("range rate [m/s]")
    c.set_title("(c) Doppler velocity")
    d.plot(days, np.degrees(cst.pointing_deviation(traj)), lw=0.6, color="k")
    d.set_ylabel("deviation [deg]")
    d.set_title("(d) pointing deviation from RX J0806.3+1527")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    for ax in (a, b, c):
        ax.legend(fontsize=8, loc="upper right")
    for ax in (c, d):
        ax.set_xlabel("time [day]")
    fig.tight_layout()
    write_figure(fig, path, dpi=120)


# ----------------------------------------------------------------------------------------------- optimize

def parse_force_model(spec):
    """ForceModel from 'full' or 'key=value,...' (degree, order: int; bodies: names joined by '+' or
    'none'; relativity, monopole: on/off), each a change of the full model."""
    from orbits.forces import ForceModel

    if spec is None or spec.strip().lower() in ("", "full", "default"):
        return ForceModel()
    changes = {}
    for item in spec.split(","):
        key, sep, value = item.partition("=")
        key, value = key.strip().lower(), value.strip().lower()
        if not sep or not value:
            raise InputError(f"--force-model item {item!r}: expected key=value (degree, order, bodies, "
                             "relativity, monopole)")
        if key in ("degree", "order"):
            try:
                changes[key] = int(value)
            except ValueError:
                raise InputError(f"--force-model {key}={value!r}: expected an integer") from None
        elif key == "bodies":
            changes[key] = () if value == "none" else tuple(b.strip() for b in value.split("+"))
        elif key in ("relativity", "monopole"):
            if value not in ("on", "off", "true", "false", "1", "0"):
                raise InputError(f"--force-model {key}={value!r}: expected on or off")
            changes[key] = value in ("on", "true", "1")
        else:
            raise InputError(f"--force-model key {key!r} unknown; allowed: degree, order, bodies, relativity, monopole")
    return ForceModel().replace(**changes)


def _bounds(args):
    from orbits.optimize import check_bounds

    lo, hi = [], []
    for name, rng, (low, high, unit) in (("--a-range", args.a_range, v.A_KM), ("--i-range", args.i_range, v.I_DEG),
                                         ("--e-range", args.e_range, (0.0, 0.99, ""))):
        for x in rng:
            v.check_number(x, name, low, high, unit)
        if not rng[0] < rng[1]:
            raise InputError(f"{name} {rng[0]:g} {rng[1]:g}: LO must be below HI (reversed or empty range)")
        lo.append(rng[0])
        hi.append(rng[1])
    if args.e_range[0] < 0 or args.e_range[1] >= 1:
        raise InputError(f"--e-range {args.e_range[0]:g} {args.e_range[1]:g}: eccentricity must lie in [0, 1)")
    if args.a_range[0] * (1 - args.e_range[1]) <= v.A_KM[0]:
        raise InputError(f"--a-range {args.a_range[0]:g} km with --e-range up to {args.e_range[1]:g}: the perigee "
                         "would be inside the Earth")
    if args.a_range[1] * (1 + args.e_range[1]) > v.A_KM[1]:
        raise InputError(f"--a-range {args.a_range[1]:g} km with --e-range up to {args.e_range[1]:g}: the apogee "
                         "would be beyond the Earth's Hill sphere")
    lower, upper = check_bounds(np.array(lo * 3), np.array(hi * 3))
    if args.refine:
        from orbits.optimize import vector_from_elements
        from orbits.presets import load_elements

        w = args.refine_width
        if not (math.isfinite(w) and 0 < w <= 0.5):
            raise InputError(f"--refine-width {w}: must be in (0, 0.5]")
        from tdialgebra.cli.orbit_integrate import check_elements

        centre = vector_from_elements(check_elements(load_elements(args.refine)))
        if np.any(centre < lower) or np.any(centre > upper):
            raise InputError(f"--refine {args.refine}: the elements lie outside the search ranges")
        half = w * (upper - lower)
        lower, upper = np.maximum(lower, centre - half), np.minimum(upper, centre + half)
        lower, upper = check_bounds(lower, upper)
    return lower, upper


def run_optimize(args):
    from orbits import optimize as opt
    from orbits.constants import JULIAN_YEAR
    from tdialgebra.cli.orbit_integrate import check_elements, check_span_and_step

    if args.years is None or not math.isfinite(args.years) or args.years <= 0:
        raise InputError(f"--years {args.years}: the span must be a positive number of years")
    if not math.isfinite(args.step) or args.step <= 0:
        raise InputError(f"--step {args.step}: the step must be a positive number of seconds")
    years = v.check_number(args.years, "--years", *v.YEARS, lo_open=True)
    step = v.check_number(args.step, "--step", *v.STEP_S)
    check_span_and_step(years * JULIAN_YEAR, step)
    v.check_integer(args.particles, "--particles", *v.PARTICLES)
    v.check_integer(args.iterations, "--iterations", *v.ITERATIONS)
    if args.particles * args.iterations > MAX_EVALUATIONS:
        raise InputError(f"--particles x --iterations = {args.particles * args.iterations:.3g} orbit integrations; "
                         f"allowed: at most {MAX_EVALUATIONS:.0e} (the paper's run is 40 x 100)")
    swarm_bytes = args.particles * (years * JULIAN_YEAR / step + 1) * 3 * 6 * 8
    if swarm_bytes > MAX_SWARM_BYTES:
        raise InputError(f"--particles {args.particles} over {years:g} yr at --step {step:g} s: the swarm's "
                         f"trajectories need {swarm_bytes / 1e9:.3g} GB (allowed {MAX_SWARM_BYTES / 1e9:g} GB); "
                         "use fewer particles or a longer step")
    v.check_integer(args.seed, "--seed", 0, 2**63 - 1)
    v.check_integer(args.polish_evals, "--polish-evals", *POLISH_EVALS)
    v.check_number(args.penalty, "--penalty", *PENALTY)
    if args.vmax is not None:
        v.check_number(args.vmax, "--vmax", 1e-9, 1.0)  # below 1e-9 of a range no particle moves
    if args.force and not args.resume:
        raise InputError("--force applies only with --resume")
    lower, upper = _bounds(args)
    kwargs = {"n_particles": args.particles, "n_iterations": args.iterations, "seed": args.seed}
    if args.vmax is not None:
        kwargs["vmax"] = args.vmax
    settings = opt.PSOSettings(**kwargs)
    inputs = [x for x in (args.refine, args.reference) if x and Path(x).suffix.lower() == ".json"]
    output = v.check_output(args.output, (".json",), "--output", inputs=inputs)
    checkpoint = Path(args.checkpoint) if args.checkpoint else output.with_name(output.name + ".checkpoint.json")
    v.check_output(checkpoint, (".json",), "--checkpoint")  # a loop of symbolic links refused before resolve()
    if checkpoint.resolve() == output.resolve():
        raise InputError(f"--checkpoint {str(checkpoint)!r} is the --output file; give another name")
    v.check_output(checkpoint, (".json",), "--checkpoint", inputs=inputs)
    reference = None
    if args.reference and args.reference.lower() != "none":
        from orbits.presets import load_elements

        reference = check_elements(load_elements(args.reference))  # fail early on a bad reference

    if args.batch is not None:
        v.check_integer(args.batch, "--batch", 1, 1_000_000)
    executor = scheduler.open_executor(args.scheduler, args.workers)
    with executor:
        return _optimize(args, years, step, lower, upper, settings, inputs, output, checkpoint, reference, executor)


def _optimize(args, years, step, lower, upper, settings, inputs, output, checkpoint, reference, executor):
    from orbits import constellation as cst
    from orbits import optimize as opt

    dask = not isinstance(executor, scheduler.InProcess)
    objective = opt.ConstellationObjective(years=years, step=step,
                                           force_model=parse_force_model(args.force_model), penalty=args.penalty,
                                           executor=executor.map if dask else None, batch=args.batch,
                                           threads=executor.task_threads if dask else None)
    start = time.perf_counter()

    def log(iteration, total, best):
        if args.log:
            print(f"pso iteration {iteration}/{total} best O = {best:.9e} km^2 "
                  f"elapsed {time.perf_counter() - start:.1f} s", file=sys.stderr, flush=True)

    result = opt.pso(objective, lower, upper, settings, checkpoint=checkpoint, resume=args.resume,
                     progress=args.progress, meta=objective.describe(), label="pso", callback=log, force=args.force)
    best_x, best_f = result.best_x, result.best_f
    extra = {"pso": {"O_km2": result.best_f, "x": best_x.tolist(), "history_O_km2": result.history,
                     "n_evaluations": result.n_evaluations, "resumed_from_iteration": result.resumed_from,
                     "wall_s_this_session": result.wall_s},
             "objective": objective.describe(), "checkpoint": str(checkpoint),
             "bounds": {"lower": lower.tolist(), "upper": upper.tolist()}}
    if args.polish:
        pol = opt.polish(objective, best_x, lower, upper, method=args.polish_method,
                         max_evaluations=args.polish_evals, f0=best_f, scale=opt.swarm_scale(result))
        extra["polish"] = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in pol.items()}
        if pol["improved"]:
            best_x, best_f = pol["x"], pol["f"]
        log(result.iterations_done, settings.n_iterations, best_f)
    traj = objective.trajectory(best_x)
    report = cst.requirements_report(traj)
    rep_ref = None
    if reference is not None:
        xr = opt.vector_from_elements(reference)
        rep_ref = cst.requirements_report(objective.trajectory(xr))
        extra["reference"] = {"elements": args.reference, "O_km2": rep_ref["objective_km2"],
                              "requirements": opt.requirements_summary(rep_ref),
                              "best_is_at_least_as_good": bool(best_f <= rep_ref["objective_km2"])}
    extra["wall_s"] = time.perf_counter() - start
    doc = opt.elements_document(best_x, best_f, report, settings, extra)
    try:
        with atomic_output(output, inputs=inputs) as tmp, open(tmp, "w", encoding="utf-8") as fh:
            fh.write(json.dumps(doc, indent=1) + "\n")
    except OSError as exc:
        raise InputError(f"cannot write {output}: {exc.strerror or exc}") from None
    print(f"best O = {best_f:.9e} km^2 after {result.n_evaluations} evaluations"
          + (f" (polish {'improved it' if extra['polish']['improved'] else 'did not help'})" if args.polish else ""))
    for k, sat in enumerate(doc["satellites"], start=1):
        print(f"S{k}: a = {sat['a_km']:.4f} km  i = {sat['i_deg']:.4f} deg  e = {sat['e']:.4e}")
    print(cst.format_report(report))
    if reference is not None:
        print(f"reference {args.reference}: O = {extra['reference']['O_km2']:.9e} km^2, requirements met: "
              + cst.requirements_verdict(rep_ref))
    print(f"elements written to {output}")
    return 0
