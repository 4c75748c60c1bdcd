"""The ``jbopt`` command (also ``python -m jbopt``). See docs/cli.md.

    jbopt simulate PROBLEM [--grid 64x16] [--out DIR] [--no-plots] [--quiet]
    jbopt steady PROBLEM --speed 3000rpm [--load 5kN] [--grid 64x16] [--json]
    jbopt wear PROBLEM --cycles 10000 [--grid 32x8] [--out DIR] [--block-fraction 0.1]
    jbopt wear --resume DIR [--cycles N]
    jbopt optimise PROBLEM [--segments 8] [--torque-limit 10Nm] [--ramp-time 0.5s] [--grid 32x8]
                   [--out DIR]
        (writes optimal_ramp.toml: the optimal cycle as [[cycle.segments]], for jbopt simulate)
    jbopt --version

Exit codes: 0 success; 1 the computation failed (IDAS, Newton), after saving what there is;
2 bad input (flags, problem file), reported in one line before any expensive work;
130 interrupted (Ctrl-C, told from a solver failure by jbopt.interrupt): simulate writes the
partial result as on a failure, wear keeps every completed block.

Subcommands are registered in :data:`COMMANDS` (name → function adding its subparser); a
subparser's ``run(args) -> int`` does the work. Flags are checked by argparse ``type=`` functions,
so that a bad value is reported as ``jbopt steady: error: argument --speed: ...`` naming the flag,
the value and what is accepted, before any problem file is read.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from jbopt import convergence as _convergence
from jbopt import interrupt

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class _UsageError(Exception):
    """Raised instead of argparse's SystemExit so that main() returns the exit code."""

    def __init__(self, code: int):
        super().__init__(code)
        self.code = code


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line and do not exit the interpreter."""

    def error(self, message):  # noqa: D401 - argparse API
        print(f"{self.prog}: error: {message} (see '{self.prog} --help')", file=sys.stderr)
        raise _UsageError(EXIT_USAGE)

    def exit(self, status=0, message=None):
        if message:
            print(message, file=sys.stderr, end="" if message.endswith("\n") else "\n")
        raise _UsageError(status)


def version() -> str:
    try:
        from importlib.metadata import PackageNotFoundError
        from importlib.metadata import version as _v

        return _v("jbopt")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "unknown"


# ----------------------------------------------------------------------------------------------
# flag types (cheap checks, before any work)
# ----------------------------------------------------------------------------------------------
def grid_type(text: str) -> tuple[int, int]:
    """``--grid 64x16`` → (64, 16)."""
    from jbopt.grid import parse_grid

    try:
        return parse_grid(text)
    except ValueError as err:
        why = str(err)
        prefix = f"grid = {text!r}: "
        why = why[len(prefix):] if why.startswith(prefix) else why
        if "e.g." not in why:
            why += " (CIRCUMFERENTIALxAXIAL cells, e.g. 64x16)"
        raise argparse.ArgumentTypeError(f"{text!r}: {why}") from None


def _quantity_type(dimension: str, flag: str, positive: bool = True):
    def parse(text: str) -> float:
        from jbopt.units import QuantityError, parse_quantity

        try:
            value = parse_quantity(text, dimension, flag)
        except QuantityError as err:
            raise argparse.ArgumentTypeError(f"{text!r}: {err.accepted}") from None
        if positive and not value > 0:
            from jbopt.units import DIMENSIONS

            d = DIMENSIONS[dimension]
            raise argparse.ArgumentTypeError(
                f"{text!r}: must be positive; needs {d.noun} with a unit, e.g. {d.example}")
        return value

    parse.__name__ = dimension  # argparse names the type in some messages
    return parse


def _load_problem(path: str, prog: str, grid=None):
    """The problem, on ``grid`` (circumferential, axial) when given, or None after a one-line
    message (missing file, bad key, bad value, a compliance file that does not fit the grid)."""
    from jbopt.problem import ProblemError, load_problem

    try:
        problem = load_problem(path)
        return problem if grid is None else problem.with_grid(*grid)
    except ProblemError as err:
        print(f"{prog}: error: {err}", file=sys.stderr)
    except OSError as err:
        print(f"{prog}: error: cannot read problem file {path!r}: {err.strerror or err}",
              file=sys.stderr)
    return None


def _stop_if_interrupted():
    """In a failure branch: a failure caused by Ctrl-C is an interruption (exit 130), not an
    error to diagnose."""
    if interrupt.requested():
        raise interrupt.Interrupted()


def _say(quiet: bool, *lines):
    if not quiet:
        for line in lines:
            print(line)


# ----------------------------------------------------------------------------------------------
# simulate
# ----------------------------------------------------------------------------------------------
def _add_simulate(sub):
    p = sub.add_parser(
        "simulate", help="integrate one start-stop cycle and write its results and plots",
        description="Integrate the start-stop cycle of a problem file with IDAS; print its "
                    "summary and write summary.json, timeseries.csv, fields.npz, problem.toml "
                    "and PNG plots (docs/cli.md).")
    p.add_argument("problem", metavar="PROBLEM", help="problem file (TOML, docs/problem-format.md)")
    p.add_argument("--grid", type=grid_type, metavar="NCxNA",
                   help="film grid, circumferential x axial cells (default: the problem's [grid])")
    p.add_argument("--out", metavar="DIR", type=Path,
                   help="output directory (default: results/<problem name>)")
    p.add_argument("--no-plots", action="store_true", help="write the data files only")
    p.add_argument("--quiet", action="store_true",
                   help="no header and no progress bar (the summary is still printed)")
    p.set_defaults(run=run_simulate)


def _write(result, out, problem, plots, prog) -> list[str]:
    from jbopt.io import save_cycle

    names = [p.name for p in save_cycle(result, out, problem).values()]
    if plots:
        from jbopt.plots import save_cycle_plots

        names += [p.name for p in save_cycle_plots(result, out).values()]
    return names


def run_simulate(args, prog="jbopt simulate") -> int:
    problem = _load_problem(args.problem, prog, args.grid)
    if problem is None:
        return EXIT_USAGE
    out = args.out if args.out is not None else Path("results") / problem.name
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        print(f"{prog}: error: --out {str(out)!r}: cannot create the output directory "
              f"({err.strerror or err})", file=sys.stderr)
        return EXIT_USAGE
    _convergence.warn_grid(problem, prog=prog)

    from jbopt.cycle import CycleError, simulate_cycle
    from jbopt.model import BearingModel
    from jbopt.steady import EquilibriumError

    g, cyc = problem.grid, problem.cycle
    if cyc.segments:
        what = (f"  cycle: {len(cyc.segments)} segments ([[cycle.segments]]), {cyc.duration:.4g} s"
                f" (ramp up {cyc.ramp_up:.4g} s, hold {cyc.hold:.4g} s, down {cyc.ramp_down:.4g} s,"
                f" rest {cyc.rest:.4g} s); load {problem.shaft.load:.6g} N")
    else:
        what = (f"  cycle: 0 -> {cyc.top_speed_rpm:.6g} rpm in {cyc.ramp_up:.4g} s, hold "
                f"{cyc.hold:.4g} s, down in {cyc.ramp_down:.4g} s, rest {cyc.rest:.4g} s; load "
                f"{problem.shaft.load:.6g} N")
    _say(args.quiet,
         f"jbopt {version()}: start-stop cycle of '{problem.name}' ({args.problem})",
         what,
         f"  grid:  {g.circumferential} x {g.axial} cells"
         f"{' (--grid)' if args.grid else ' (problem file)'}")
    t0 = time.perf_counter()
    model = BearingModel(problem)
    _say(args.quiet, f"  model built in {time.perf_counter() - t0:.2f} s: "
         + str(model).splitlines()[-1].strip())
    sys.stdout.flush()
    code = EXIT_OK
    try:
        result = simulate_cycle(problem, model=model, progress=not args.quiet)
    except interrupt.Interrupted as err:  # Ctrl-C: the partial result is kept as on a failure
        print(f"{prog}: {err}", file=sys.stderr)
        result, code = err.partial, EXIT_INTERRUPTED
    except CycleError as err:
        print(f"{prog}: error: {err}", file=sys.stderr)
        result, code = err.partial, EXIT_FAILED
    except EquilibriumError as err:
        _stop_if_interrupted()
        print(f"{prog}: error: {err}", file=sys.stderr)
        return EXIT_FAILED
    if result is None:
        return code
    print(result)
    names = _write(result, out, problem, not args.no_plots, prog)
    what = "partial result" if code else "results"
    print(f"{what} written to {out}: {', '.join(names)}")
    return code


# ----------------------------------------------------------------------------------------------
# steady
# ----------------------------------------------------------------------------------------------
def _add_steady(sub):
    p = sub.add_parser(
        "steady", help="steady equilibrium at a constant speed and load",
        description="Solve for the shaft equilibrium at constant speed and load (Newton on the "
                    "same discretised equations the cycle integrates).")
    p.add_argument("problem", metavar="PROBLEM", help="problem file (TOML, docs/problem-format.md)")
    p.add_argument("--speed", required=True, type=_quantity_type("angular_speed", "--speed"),
                   metavar="SPEED", help='shaft speed with a unit, e.g. 3000rpm or "314 rad/s"')
    p.add_argument("--load", type=_quantity_type("force", "--load"), metavar="LOAD",
                   help="load with a unit, e.g. 5kN (default: the problem's shaft.load)")
    p.add_argument("--grid", type=grid_type, metavar="NCxNA",
                   help="film grid, circumferential x axial cells (default: the problem's [grid])")
    p.add_argument("--json", action="store_true",
                   help="print the scalars as JSON (SI units, NaN as null) instead of text")
    p.set_defaults(run=run_steady)


def run_steady(args, prog="jbopt steady") -> int:
    import math

    problem = _load_problem(args.problem, prog, args.grid)
    if problem is None:
        return EXIT_USAGE
    from jbopt.newton import NewtonError
    from jbopt.steady import EquilibriumError, steady_state

    rpm = args.speed * 30 / math.pi
    try:
        state = steady_state(problem, speed=args.speed, load_N=args.load)
    except (EquilibriumError, NewtonError) as err:
        _stop_if_interrupted()
        print(f"{prog}: error: no equilibrium at {rpm:.6g} rpm: {err}", file=sys.stderr)
        return EXIT_FAILED
    if args.json:
        from jbopt.io import steady_json

        sys.stdout.write(steady_json(state))
    else:
        g = problem.grid
        print(f"'{problem.name}' on a {g.circumferential} x {g.axial} grid")
        print(state)
    return EXIT_OK


# ----------------------------------------------------------------------------------------------
# wear
# ----------------------------------------------------------------------------------------------
def _count_type(what: str):
    def parse(text: str) -> int:
        try:
            value = int(text.replace("_", ""))
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{text!r}: expected a whole number of {what}, e.g. 10000") from None
        if value < 1:
            raise argparse.ArgumentTypeError(f"{text!r}: must be at least 1 ({what})")
        return value

    parse.__name__ = what
    return parse


def _fraction_type(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected a number in (0, 1], e.g. 0.1") from None
    if not 0 < value <= 1:
        raise argparse.ArgumentTypeError(
            f"{text!r}: must be in (0, 1] (largest depth increment per block as a fraction of "
            "the combined roughness), e.g. 0.1")
    return value


def _add_wear(sub):
    p = sub.add_parser(
        "wear", help="grow the shell's wear scar over many start-stop cycles (resumable)",
        description="Grow the wear scar of the shell over many start-stop cycles in adaptive "
                    "blocks (one cycle integrated per block, its wear extrapolated over the "
                    "block). The state is saved after every block; --resume DIR continues a "
                    "run (docs/wear.md).")
    p.add_argument("problem", metavar="PROBLEM", nargs="?",
                   help="problem file (TOML); optional with --resume (the run's own copy is used)")
    p.add_argument("--cycles", type=_count_type("cycles"), metavar="N",
                   help="start-stop cycles to reach (required for a new run; with --resume "
                        "default: the saved run's target)")
    p.add_argument("--grid", type=grid_type, metavar="NCxNA",
                   help="film grid, circumferential x axial cells (default: the problem's [grid])")
    p.add_argument("--out", metavar="DIR", type=Path,
                   help="output directory (default: results/<problem name>-wear)")
    p.add_argument("--resume", metavar="DIR", type=Path,
                   help="continue the run saved in DIR from its last saved block")
    p.add_argument("--block-fraction", type=_fraction_type, metavar="F",
                   help="largest wear depth increment per block as a fraction of the combined "
                        "roughness (default 0.1)")
    p.add_argument("--max-block", type=_count_type("cycles per block"), metavar="N",
                   help="at most N cycles per block (default: no limit)")
    p.add_argument("--max-blocks", type=_count_type("blocks"), metavar="K",
                   help="stop after K blocks in this call (resumable with --resume)")
    p.add_argument("--no-plots", action="store_true", help="write the data files only")
    p.add_argument("--quiet", action="store_true", help="no header and no progress bar")
    p.set_defaults(run=run_wear)


def run_wear(args, prog="jbopt wear") -> int:
    from jbopt import wear_scar as ws

    def usage(msg):
        print(f"{prog}: error: {msg} (see '{prog} --help')", file=sys.stderr)
        return EXIT_USAGE

    saved = None
    if args.resume is not None:
        out = args.resume
        if args.out is not None and args.out.resolve() != out.resolve():
            return usage(f"--out {str(args.out)!r} and --resume {str(out)!r}: a resumed run "
                         "writes to its own directory; give one of them")
        state = out / ws.STATE_FILE
        if not state.is_file():
            return usage(f"--resume {str(out)!r}: no saved wear run there ({ws.STATE_FILE} "
                         "missing)")
        try:
            saved = ws.load_wear(out)
        except (OSError, ValueError, KeyError) as err:
            print(f"{prog}: error: --resume {str(out)!r}: cannot read {ws.STATE_FILE}: {err}",
                  file=sys.stderr)
            return EXIT_USAGE
        own = _load_problem(str(out / ws.PROBLEM_FILE), prog)
        if own is None:
            return EXIT_USAGE
        if args.problem is not None:
            given = _load_problem(args.problem, prog, args.grid or tuple(saved.grid_shape))
            if given is None:
                return EXIT_USAGE
            if given != own:
                return usage(f"{args.problem}: differs from the problem of the saved run "
                             f"({out / ws.PROBLEM_FILE}); omit PROBLEM to continue that run")
        if args.grid is not None and tuple(args.grid) != tuple(saved.grid_shape):
            return usage(f"argument --grid: {args.grid[0]}x{args.grid[1]}: the saved run is on "
                         f"{saved.grid_shape[0]}x{saved.grid_shape[1]}; a resumed run keeps its "
                         "grid")
        for flag, value, old in (("--block-fraction", args.block_fraction, saved.block_fraction),
                                 ("--max-block", args.max_block, saved.max_block)):
            if value is not None and value != old:
                return usage(f"argument {flag}: {value}: the saved run has {old}; a resumed run "
                             "keeps its settings")
        problem = own
        cycles = args.cycles if args.cycles is not None else saved.target_cycles
        fraction, max_block = saved.block_fraction, saved.max_block
    else:
        if args.problem is None:
            return usage("the following arguments are required: PROBLEM (or --resume DIR)")
        if args.cycles is None:
            return usage("the following arguments are required: --cycles")
        problem = _load_problem(args.problem, prog, args.grid)
        if problem is None:
            return EXIT_USAGE
        cycles = args.cycles
        fraction = args.block_fraction if args.block_fraction is not None else ws.BLOCK_FRACTION
        max_block = args.max_block
        out = args.out if args.out is not None else Path("results") / f"{problem.name}-wear"
        if (out / ws.STATE_FILE).exists():
            return usage(f"--out {str(out)!r}: holds a saved wear run already; continue it "
                         f"with --resume {out} or choose another directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        print(f"{prog}: error: --out {str(out)!r}: cannot create the output directory "
              f"({err.strerror or err})", file=sys.stderr)
        return EXIT_USAGE

    _convergence.warn_grid(problem, prog=prog)
    g = problem.grid
    done = int(saved.cycles[-1]) if saved is not None and len(saved.cycles) else 0
    _say(args.quiet,
         f"jbopt {version()}: wear scar of '{problem.name}' over {cycles} start-stop cycles"
         + (f", resuming {out} at {done} cycles ({saved.n_blocks} blocks saved)"
            if saved is not None else ""),
         f"  grid {g.circumferential} x {g.axial}; block: max depth increment <= {fraction:g} x "
         f"sigma = {fraction * problem.surfaces.combined_rms_roughness * 1e9:.3g} nm"
         + (f", at most {max_block} cycles" if max_block else ""),
         f"  state saved after every block in {out}")
    sys.stdout.flush()
    try:
        result = ws.grow_wear(problem, cycles, block_fraction=fraction, max_block=max_block,
                              out=out, resume=saved is not None, max_blocks=args.max_blocks,
                              progress=not args.quiet)
    except ws.WearError as err:
        if not interrupt.requested():
            print(f"{prog}: error: {err}", file=sys.stderr)
            return EXIT_FAILED
        result = None  # the block's cycle failed because of Ctrl-C
    except KeyboardInterrupt:
        result = None
    if result is None:
        print(f"{prog}: interrupted; every completed block is saved in {out}: continue with "
              f"'jbopt wear --resume {out}'", file=sys.stderr)
        return EXIT_INTERRUPTED
    print(result)
    names = [ws.STATE_FILE, ws.HISTORY_FILE, ws.CSV_FILE, ws.PROBLEM_FILE]
    if not args.no_plots:
        cmp = None
        if result.complete:
            cmp = ws.compare_new_worn(problem, result)
            print(cmp)
        names += [p.name for p in ws.save_wear_plots(result, out, cmp).values()]
    what = "results" if result.complete else (
        f"partial run ({int(result.cycles[-1])} of {cycles} cycles; continue with "
        f"'jbopt wear --resume {out}')")
    print(f"{what} written to {out}: {', '.join(names)}")
    return EXIT_OK


# ----------------------------------------------------------------------------------------------
# optimise
# ----------------------------------------------------------------------------------------------
def _torque_type(text: str) -> float:
    """``--torque-limit 10Nm``: "Nm" is read as newton metre (pint alone reads it as nanometre)."""
    import re

    fixed = re.sub(r"(?<![A-Za-z])Nm\s*$", "N*m", text.strip())
    return _quantity_type("torque", "--torque-limit")(fixed)


_torque_type.__name__ = "torque"


def _add_optimise(sub):
    p = sub.add_parser(
        "optimise", help="optimal start-up (or stopping) ramp of least wear (Ipopt over IDAS)",
        description="Find the ramp of piecewise-constant drive torque that wears the bearing "
                    "least under the drive's torque limit (Ipopt, gradients from IDAS forward "
                    "sensitivities); compare it with the linear and the fastest ramp, re-simulate "
                    "it, write optimum.json, optimum.png and optimal_ramp.toml, the problem "
                    "with the optimal cycle as [[cycle.segments]] that 'jbopt simulate' runs as is "
                    "(docs/optimise.md, docs/cli.md).")
    p.add_argument("problem", metavar="PROBLEM", help="problem file (TOML, docs/problem-format.md)")
    p.add_argument("--segments", type=_count_type("segments"), default=8, metavar="K",
                   help="pieces of the ramp, each of constant drive torque (default 8)")
    p.add_argument("--torque-limit", type=_torque_type,
                   metavar="TORQUE", help="drive torque limit with a unit, e.g. 10Nm "
                                          "(default: the problem's cycle.drive_torque_limit)")
    p.add_argument("--ramp-time", type=_quantity_type("time", "--ramp-time"), metavar="TIME",
                   help="ramp duration with a unit, e.g. 0.5s (default: the problem's ramp_up, "
                        "or ramp_down with --phase stopping)")
    p.add_argument("--phase", choices=("start-up", "stopping", "both"), default="start-up",
                   help="which ramp to optimise (default start-up)")
    p.add_argument("--objective", choices=("wear_volume", "max_wear_depth"),
                   default="wear_volume", help="what to minimise (default wear_volume)")
    p.add_argument("--grid", type=grid_type, metavar="NCxNA",
                   help="film grid, circumferential x axial cells (default: the problem's [grid])")
    p.add_argument("--max-iter", type=_count_type("iterations"), metavar="N",
                   help="at most N Ipopt iterations (default 40)")
    p.add_argument("--sensitivity-corrector", choices=("auto", "exact"), default="auto",
                   help="IDAS's forward-sensitivity corrector: auto (the fast one, the exact "
                        "one if IDAS fails with it) or exact (default auto; docs/optimise.md)")
    p.add_argument("--out", metavar="DIR", type=Path,
                   help="output directory (default: results/<problem name>-optimise)")
    p.add_argument("--no-plots", action="store_true", help="write optimum.json only")
    p.add_argument("--quiet", action="store_true", help="no header and no Ipopt progress")
    p.set_defaults(run=run_optimise)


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


def run_optimise(args, prog="jbopt optimise") -> int:
    problem = _load_problem(args.problem, prog, args.grid)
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
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        print(f"{prog}: error: --out {str(out)!r}: cannot create the output directory "
              f"({err.strerror or err})", file=sys.stderr)
        return EXIT_USAGE
    _convergence.warn_grid(problem, prog=prog)
    from jbopt import optimise as op
    from jbopt.cycle import CycleError
    from jbopt.model import BearingModel
    from jbopt.steady import EquilibriumError

    flags = {"torque_limit": "--torque-limit", "ramp_time": "--ramp-time",
             "accel_bounds": "--accel-bounds", "segments": "--segments"}
    g, cyc = problem.grid, problem.cycle
    ramp = args.ramp_time if args.ramp_time is not None else (
        cyc.ramp_down if args.phase == "stopping" else cyc.ramp_up)
    _say(args.quiet,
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
                               progress=not args.quiet,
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
        _stop_if_interrupted()
        print(f"{prog}: error: {str(err).splitlines()[-1][:400]}", file=sys.stderr)
        return EXIT_FAILED
    _stop_if_interrupted()  # Ipopt ends on the failed evaluation a Ctrl-C causes
    print(opt)
    base = None
    if not args.no_plots:
        try:
            base = op.baseline_cycle(problem, opt, model=model)
        except CycleError as err:
            print(f"{prog}: warning: baseline re-simulation failed ({err}); plotting the "
                  "optimum only", file=sys.stderr)
    names = [p.name for p in op.save_optimum(opt, out, base, plots=not args.no_plots)]
    ok = opt.ipopt_status in ("Solve_Succeeded", "Solved_To_Acceptable_Level",
                              "Maximum_Iterations_Exceeded")
    if not ok:
        print(f"results written to {out}: {', '.join(names)}")
        print(f"{prog}: error: Ipopt did not converge ({opt.ipopt_status}); no "
              f"{OPTIMAL_PROBLEM_FILE} written", file=sys.stderr)
        return EXIT_FAILED
    written = _write_optimal_problem(problem, opt, tl, out, prog)
    names += [] if written is None else [written.name]
    print(f"results written to {out}: {', '.join(names)}")
    if written is None:
        return EXIT_FAILED
    print(f"optimal cycle as a problem file: {written} (run it with: jbopt simulate {written})")
    return EXIT_OK


def _write_optimal_problem(problem, opt, torque_limit, out, prog):
    """``optimal_ramp.toml``: the problem as optimised (grid, torque limit) with the optimal cycle
    as [[cycle.segments]]; its path, or None after a message on stderr."""
    import dataclasses

    from jbopt.cycle import with_segments
    from jbopt.problem import ProblemError, save_problem

    try:
        p = dataclasses.replace(problem, cycle=dataclasses.replace(
            problem.cycle, drive_torque_limit=float(torque_limit)))
        p = with_segments(p, opt.segments)
        path = out / OPTIMAL_PROBLEM_FILE
        save_problem(p, path)
    except (ProblemError, OSError) as err:
        print(f"{prog}: error: cannot write {OPTIMAL_PROBLEM_FILE}: {err}", file=sys.stderr)
        return None
    return path


# ----------------------------------------------------------------------------------------------
# registry
# ----------------------------------------------------------------------------------------------
from jbopt import studies as _studies  # noqa: E402 - jbopt study: parser and runner live there

#: subcommand name → function(subparsers) adding it.
COMMANDS = {
    "simulate": _add_simulate,
    "steady": _add_steady,
    "wear": _add_wear,
    "optimise": _add_optimise,
    "study": _studies.add_parser,
    "convergence": _convergence.add_parser,
}


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="jbopt",
        description="Start-stop cycles of lubricated journal bearings: mixed lubrication, "
                    "Greenwood-Tripp contact, Archard wear (docs/cli.md).")
    parser.add_argument("--version", action="version", version=f"jbopt {version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for add in COMMANDS.values():
        add(sub)
    return parser


def main(argv=None) -> int:
    """Entry point of ``jbopt`` and ``python -m jbopt``; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except _UsageError as err:
        return err.code
    if getattr(args, "run", None) is None:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    prog = f"jbopt {args.command}"
    try:
        with interrupt.watch(quiet_casadi=True):
            return args.run(args, prog=prog)
    except KeyboardInterrupt as err:
        print(f"{prog}: {err if isinstance(err, interrupt.Interrupted) else 'interrupted'}",
              file=sys.stderr)
        return EXIT_INTERRUPTED
