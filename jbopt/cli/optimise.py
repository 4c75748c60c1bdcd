"""``jbopt optimise PROBLEM``: the start-up (or stopping) ramp of least wear under the drive's
torque limit; writes optimum.json, optimum.png and optimal_ramp.toml (docs/optimise.md,
docs/cli.md)."""
from __future__ import annotations

import sys
from pathlib import Path

from jbopt.cli.common import (
    EXIT_FAILED,
    EXIT_OK,
    EXIT_USAGE,
    count_type,
    figure_step,
    grid_type,
    make_out_dir,
    quantity_type,
    read_problem,
    say,
    stop_if_interrupted,
    torque_type,
    version,
    write_in_order,
)


def add_parser(sub):
    p = sub.add_parser(
        "optimise", help="optimal start-up (or stopping) ramp of least wear (Ipopt over IDAS)",
        description="Find the ramp of piecewise-constant drive torque that wears the bearing "
                    "least under the drive's torque limit (Ipopt, gradients from IDAS forward "
                    "sensitivities); compare it with the linear and the fastest ramp, re-simulate "
                    "it, write optimum.json, optimum.png and optimal_ramp.toml, the problem "
                    "with the optimal cycle as [[cycle.segments]] that 'jbopt simulate' runs as is "
                    "(docs/optimise.md, docs/cli.md).")
    p.add_argument("problem", metavar="PROBLEM", help="problem file (TOML, docs/problem-format.md)")
    p.add_argument("--segments", type=count_type("segments"), default=8, metavar="K",
                   help="pieces of the ramp, each of constant drive torque (default 8)")
    p.add_argument("--torque-limit", type=torque_type("--torque-limit"),
                   metavar="TORQUE", help="drive torque limit with a unit, e.g. 10Nm "
                                          "(default: the problem's cycle.drive_torque_limit)")
    p.add_argument("--ramp-time", type=quantity_type("time", "--ramp-time"), metavar="TIME",
                   help="ramp duration with a unit, e.g. 0.5s (default: the problem's ramp_up, "
                        "or ramp_down with --phase stopping)")
    p.add_argument("--phase", choices=("start-up", "stopping", "both"), default="start-up",
                   help="which ramp to optimise (default start-up)")
    p.add_argument("--objective", choices=("wear_volume", "max_wear_depth"),
                   default="wear_volume", help="what to minimise (default wear_volume)")
    p.add_argument("--grid", type=grid_type, metavar="NCxNA",
                   help="film grid: NCxNA cells (uniform), or auto (jbopt.auto_grid); "
                        "default: the problem's [grid], automatic without one")
    p.add_argument("--max-iter", type=count_type("iterations"), metavar="N",
                   help="at most N Ipopt iterations (default 40)")
    p.add_argument("--sensitivity-corrector", choices=("auto", "exact"), default="auto",
                   help="IDAS's forward-sensitivity corrector: auto (the fast one, the exact "
                        "one if IDAS fails with it) or exact (default auto; docs/optimise.md)")
    p.add_argument("--check-grid", type=grid_type, metavar="NCxNA|auto",
                   help="after the optimum, re-simulate it, the linear and the fastest ramp on "
                        "this grid ('auto': the automatic, converged grid; start-up: through its "
                        "hold only) and write grid_check.json: an optimiser's grid is coarse, "
                        "this is where its answer is checked")
    p.add_argument("--out", metavar="DIR", type=Path,
                   help="output directory (default: results/<problem name>-optimise)")
    p.add_argument("--no-plots", action="store_true", help="write optimum.json only")
    p.add_argument("--quiet", action="store_true", help="no header and no progress lines")
    p.add_argument("--verbose", action="store_true",
                   help="also Ipopt's iteration log and CasADi's timing table")
    p.set_defaults(run=run)


#: The optimal cycle as a problem file, written by ``jbopt optimise`` into its --out directory.
OPTIMAL_PROBLEM_FILE = "optimal_ramp.toml"


def _infeasible(problem, args, torque_limit) -> str | None:
    """Why the request cannot be met, from the analytic checks (no model), or None.

    optimise.check_feasible decides; the message names the flag (or the problem's key when the
    flag is not given) and the smallest feasible value, or its bounds where only a simulation
    could give it exactly (the fastest full-torque ramp, run by optimise_ramp before Ipopt)."""
    from jbopt.optimise import InfeasibleRequest, check_feasible, ramp_time_bounds

    c = problem.cycle
    if args.phase == "both":
        ramps = [("start-up", c.ramp_up, "cycle.ramp_up"), ("stopping", c.ramp_down,
                                                             "cycle.ramp_down")]
    else:
        key = "cycle.ramp_up" if args.phase == "start-up" else "cycle.ramp_down"
        ramps = [(args.phase, c.ramp_up if args.phase == "start-up" else c.ramp_down, key)]
        if args.ramp_time is not None:
            ramps = [(args.phase, args.ramp_time, key)]
    torque_flag = ("argument --torque-limit" if args.torque_limit is not None
                   else f"{args.problem}: cycle.drive_torque_limit (no --torque-limit given)")
    for phase, ramp_time, key in ramps:
        time_flag = ("argument --ramp-time" if args.ramp_time is not None
                     else f"{args.problem}: {key} (no --ramp-time given)")
        if not ramp_time > 0:
            return f"{time_flag}: the {phase} ramp lasts {ramp_time:.4g} s; it must last > 0 s"
        try:
            check_feasible(problem, ramp_time, torque_limit, phase)
        except InfeasibleRequest as err:
            msg = " ".join(str(err).split())
            if err.argument == "torque_limit":
                return f"{torque_flag}: {msg}"
            lo, hi = ramp_time_bounds(problem, torque_limit, phase)
            if phase == "start-up":  # friction opposes the drive: J·ω/T_max is rigorous
                what = key if args.phase == "both" else "--ramp-time"
                msg += (f"; the smallest feasible ramp time lies between {lo:.4g} s and "
                        f"about {hi:.4g} s (a {what} in that range is checked against "
                        "the simulated full-torque ramp, which gives it exactly)")
            else:  # friction helps the brake: the bound is what the optimiser accepts
                msg += (f"; the smallest feasible stopping time accepted is J*omega/T_max = "
                        f"{lo:.4g} s")
            return f"{time_flag}: {msg}"
    return None


def run(args, prog="jbopt optimise") -> int:
    problem = read_problem(args.problem, prog, args.grid)
    if problem is None:
        return EXIT_USAGE
    if args.phase == "both" and args.ramp_time is not None:
        print(f"{prog}: error: argument --ramp-time: with --phase both the problem's "
              "cycle.ramp_up and cycle.ramp_down are the ramp times; optimise one phase or edit "
              f"the problem (see '{prog} --help')", file=sys.stderr)
        return EXIT_USAGE
    tl = problem.cycle.drive_torque_limit if args.torque_limit is None else args.torque_limit
    why = _infeasible(problem, args, tl)
    if why is not None:  # before any model is built
        print(f"{prog}: error: infeasible: {why}", file=sys.stderr)
        return EXIT_USAGE
    out = args.out if args.out is not None else Path("results") / f"{problem.name}-optimise"
    if not make_out_dir(out, prog):
        return EXIT_USAGE
    from jbopt.convergence import warn_grid

    warn_grid(problem, prog=prog)
    from jbopt import optimise as op
    from jbopt.cycle import CycleError
    from jbopt.model import BearingModel
    from jbopt.steady import EquilibriumError

    flags = {"torque_limit": "--torque-limit", "ramp_time": "--ramp-time",
             "accel_bounds": "--accel-bounds", "segments": "--segments"}
    g, cyc = problem.grid, problem.cycle
    ramp = args.ramp_time if args.ramp_time is not None else (
        cyc.ramp_down if args.phase == "stopping" else cyc.ramp_up)
    say(args.quiet,
         f"jbopt {version()}: optimal {args.phase} ramp of '{problem.name}' ({args.problem})",
         f"  {args.segments} segments, ramp time {ramp:.4g} s, torque limit {tl:.4g} N m, "
         f"objective {args.objective}, grid {g.circumferential} x {g.axial}")
    sys.stdout.flush()
    opts = {} if args.max_iter is None else {"max_iter": args.max_iter}
    try:
        model = BearingModel(problem)
        opt = op.optimise_ramp(problem, args.segments, model=model, ramp_time=args.ramp_time,
                               torque_limit=args.torque_limit, phase=args.phase,
                               objective=args.objective, ipopt_options=opts,
                               progress=not args.quiet, verbose=args.verbose,
                               sensitivity_corrector=args.sensitivity_corrector)
    except ValueError as err:  # infeasible request, detected before Ipopt
        msg = str(err)
        for name, flag in flags.items():
            if msg.startswith(name + " ="):
                msg = f"argument {flag}: " + msg
                break
        print(f"{prog}: error: infeasible: {msg}", file=sys.stderr)
        return EXIT_USAGE
    except (CycleError, EquilibriumError, RuntimeError) as err:
        stop_if_interrupted()
        print(f"{prog}: error: {str(err).splitlines()[-1][:400]}", file=sys.stderr)
        return EXIT_FAILED
    stop_if_interrupted()  # Ipopt ends on the failed evaluation a Ctrl-C causes
    print(opt)
    base = None
    if not args.no_plots:
        try:
            base = op.baseline_cycle(problem, opt, model=model)
        except CycleError as err:
            print(f"{prog}: warning: baseline re-simulation failed ({err}); plotting the "
                  "optimum only", file=sys.stderr)
    ok = opt.ipopt_status in ("Solve_Succeeded", "Solved_To_Acceptable_Level",
                              "Maximum_Iterations_Exceeded")
    names = _write(opt, base, out, not args.no_plots, ok)
    if not ok:
        print(f"results written to {out}: {', '.join(names)}")
        print(f"{prog}: error: Ipopt did not converge ({opt.ipopt_status}); no "
              f"{OPTIMAL_PROBLEM_FILE} written", file=sys.stderr)
        return EXIT_FAILED
    wrote = write_in_order([lambda: _problem_file(problem, opt, tl, out, prog)], out,
                           [OPTIMAL_PROBLEM_FILE])
    names += wrote
    written = out / OPTIMAL_PROBLEM_FILE if wrote else None
    print(f"results written to {out}: {', '.join(names)}")
    if written is None:
        return EXIT_FAILED
    print(f"optimal cycle as a problem file: {written} (run it with: jbopt simulate {written})")
    if args.check_grid is not None:
        return _check_grid(problem, opt, args, out, prog)
    return EXIT_OK


def _check_grid(problem, opt, args, out, prog) -> int:
    """``--check-grid``: jbopt.optimise.check_on_grid, printed and written as grid_check.json."""

    from jbopt.autogrid import grid_warning, silenced_grid_warnings
    from jbopt.cycle import CycleError
    from jbopt.io import write_json
    from jbopt.optimise import check_on_grid

    if opt.phase == "both":
        print(f"{prog}: warning: --check-grid checks one phase; optimise the start-up and the "
              "stop separately to check them", file=sys.stderr)
        return EXIT_OK
    msg = grid_warning(problem, args.check_grid)
    if msg is not None:  # said once, as a line of ours (not a Python warning as well)
        print(f"{prog}: --check-grid {msg}", file=sys.stderr)
    try:
        with silenced_grid_warnings():
            check = check_on_grid(problem, opt, args.check_grid,
                                  say=lambda m: say(args.quiet, m))
    except CycleError as err:
        stop_if_interrupted()
        print(f"{prog}: error: --check-grid: {str(err).splitlines()[-1][:400]}", file=sys.stderr)
        return EXIT_FAILED
    print(check)
    path = write_json(out / "grid_check.json", check.to_dict())
    print(f"grid check written to {path}")
    return EXIT_OK


def _write(opt, baseline, out, plots, ok) -> list[str]:
    """optimum.json and optimum.png (what jbopt.optimise.save_optimum writes), one file at a
    time: a Ctrl-C finishes the file in progress and names those not written (and
    optimal_ramp.toml, written after them when Ipopt ended usably)."""
    from jbopt.io import save_optimum_json

    steps, expected = [lambda: [save_optimum_json(opt, out).name]], ["optimum.json"]
    if plots and opt.resimulated_cycle is not None:
        from jbopt.plots.optimise import plot_optimum

        steps.append(figure_step(lambda o, path: plot_optimum(o, baseline, path), opt,
                                 out / "optimum.png"))
        expected.append("optimum.png")
    return write_in_order(steps, out, expected + ([OPTIMAL_PROBLEM_FILE] if ok else []))


def _problem_file(problem, opt, torque_limit, out, prog) -> list[str]:
    written = _write_optimal_problem(problem, opt, torque_limit, out, prog)
    return [] if written is None else [written.name]


def _write_optimal_problem(problem, opt, torque_limit, out, prog):
    """``optimal_ramp.toml``: the problem as optimised (grid, torque limit) with the optimal cycle
    as [[cycle.segments]] and the name ``<name>_optimal_ramp`` (jbopt.optimise.optimal_problem:
    ``jbopt simulate`` of it writes results/<name>_optimal_ramp/, not over results/<name>/);
    its path, or None after a message on stderr."""
    from jbopt.optimise import optimal_problem
    from jbopt.problem import ProblemError
    from jbopt.problem_io import save_problem

    try:
        p = optimal_problem(problem, opt, torque_limit)
        path = out / OPTIMAL_PROBLEM_FILE
        save_problem(p, path)
    except (ProblemError, OSError) as err:
        print(f"{prog}: error: cannot write {OPTIMAL_PROBLEM_FILE}: {err}", file=sys.stderr)
        return None
    return path
