"""``jbopt simulate PROBLEM``: one start-stop cycle, its summary, result files and plots
(docs/cli.md)."""
from __future__ import annotations

import sys
import time
from pathlib import Path

from jbopt import interrupt
from jbopt.cli.common import (
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    grid_type,
    make_out_dir,
    not_written,
    read_problem,
    say,
    stop_if_interrupted,
    version,
    write_in_order,
)


def add_parser(sub):
    p = sub.add_parser(
        "simulate", help="integrate one start-stop cycle and write its results and plots",
        description="Integrate the start-stop cycle of a problem file with IDAS; print its "
                    "summary and write summary.json, timeseries.csv, fields.npz, problem.toml "
                    "and PNG plots (docs/cli.md).")
    p.add_argument("problem", metavar="PROBLEM", help="problem file (TOML, docs/problem-format.md)")
    p.add_argument("--grid", type=grid_type, metavar="NCxNA",
                   help="film grid: NCxNA cells (uniform), or auto (jbopt.auto_grid); "
                        "default: the problem's [grid], automatic without one")
    p.add_argument("--out", metavar="DIR", type=Path,
                   help="output directory (default: results/<problem name>)")
    p.add_argument("--no-plots", action="store_true", help="write the data files only")
    p.add_argument("--quiet", action="store_true",
                   help="no header and no progress bar (the summary is still printed)")
    p.set_defaults(run=run)


def _write(result, out, problem, workers) -> list[str]:
    """The data files, then the plots of jbopt.plots.cycle.PLOTS (as save_cycle_plots) drawn by
    ``workers`` (jbopt.plots.workers; None: no plots). A Ctrl-C ends the writing after the files
    in progress, naming those not written."""
    from jbopt import io

    expected = [io.SUMMARY_FILE, io.TIMESERIES_FILE, io.FIELDS_FILE, io.PROBLEM_FILE]
    try:  # the figures' names come from a worker, which has matplotlib imported
        names = [] if workers is None else workers.names(result)
    except KeyboardInterrupt:
        raise interrupt.Interrupted(not_written(out, expected, note=" and the plots")) from None
    expected += [f"{name}.png" for name in names]
    steps = [lambda: [p.name for p in io.save_cycle(result, out, problem).values()]]
    written = write_in_order(steps, out, expected)
    if workers is None:
        return written
    try:
        return written + workers.draw(result, out, names)
    except KeyboardInterrupt:
        raise interrupt.Interrupted(
            not_written(out, expected, written + workers.written)) from None


def run(args, prog="jbopt simulate") -> int:
    problem = read_problem(args.problem, prog, args.grid)
    if problem is None:
        return EXIT_USAGE
    out = args.out if args.out is not None else Path("results") / problem.name
    if not make_out_dir(out, prog):
        return EXIT_USAGE
    from jbopt.convergence import warn_grid

    warn_grid(problem, prog=prog)

    from jbopt.model import BearingModel

    g, cyc = problem.grid, problem.cycle
    if cyc.segments:
        what = (f"  cycle: {len(cyc.segments)} segments ([[cycle.segments]]), {cyc.duration:.4g} s"
                f" (ramp up {cyc.ramp_up:.4g} s, hold {cyc.hold:.4g} s, down {cyc.ramp_down:.4g} s,"
                f" rest {cyc.rest:.4g} s); load {problem.shaft.load:.6g} N")
    else:
        what = (f"  cycle: 0 -> {cyc.top_speed_rpm:.6g} rpm in {cyc.ramp_up:.4g} s, hold "
                f"{cyc.hold:.4g} s, down in {cyc.ramp_down:.4g} s, rest {cyc.rest:.4g} s; load "
                f"{problem.shaft.load:.6g} N")
    say(args.quiet,
         f"jbopt {version()}: start-stop cycle of '{problem.name}' ({args.problem})",
         what,
         f"  grid:  {g.circumferential} x {g.axial} cells"
         f"{' (--grid)' if args.grid else ' (problem file)'}")
    t0 = time.perf_counter()
    model = BearingModel(problem)
    say(args.quiet, f"  model built in {time.perf_counter() - t0:.2f} s: "
         + str(model).splitlines()[-1].strip())
    sys.stdout.flush()
    with _plot_workers(model, not args.no_plots) as workers:
        return _cycle(problem, model, out, workers, args, prog)


def _plot_workers(model, plots: bool):
    """The processes that draw the plots, forked now so that they get ready while the cycle
    runs (jbopt.plots.workers); a no-op context without plots."""
    import contextlib

    if not plots:
        return contextlib.nullcontext(None)
    from jbopt.plots.workers import PlotWorkers

    return PlotWorkers(model)


def _cycle(problem, model, out, workers, args, prog) -> int:
    from jbopt.cycle import CycleError, simulate_cycle
    from jbopt.steady import EquilibriumError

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
        stop_if_interrupted()
        print(f"{prog}: error: {err}", file=sys.stderr)
        return EXIT_FAILED
    if result is None:
        return code
    print(result)
    names = _write(result, out, problem, workers)
    what = "partial result" if code else "results"
    print(f"{what} written to {out}: {', '.join(names)}")
    return code
