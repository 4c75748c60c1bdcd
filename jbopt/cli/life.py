"""``jbopt life PROBLEM --limit-depth DEPTH``: start-stop cycles to a wear depth for each
start-up ramp, the ramps in parallel on Dask, resumable (docs/wear.md "Life in starts",
docs/cli.md)."""
from __future__ import annotations

import sys
from pathlib import Path

from jbopt.cli.common import (
    EXIT_OK,
    EXIT_USAGE,
    count_type,
    grid_type,
    make_out_dir,
    quantity_type,
    read_problem,
    say,
    torque_type,
    version,
)

RAMP_NAMES = ("linear", "fastest", "slow", "optimal", "schedule")  # jbopt.life.RAMPS


def add_parser(sub):
    p = sub.add_parser(
        "life", help="start-stop cycles to a wear depth, per start-up ramp (parallel, resumable)",
        description="Grow the wear scar of each start-up ramp until the deepest wear reaches "
                    "DEPTH and report the cycles to it (interpolated within the last block). "
                    "The ramps run in parallel on a local Dask cluster; DIR/life.csv gets one "
                    "row per finished ramp, and a rerun on the same DIR runs only the ramps "
                    "without one, each continuing its saved wear run (docs/wear.md).")
    p.add_argument("problem", metavar="PROBLEM", help="problem file (TOML)")
    p.add_argument("--limit-depth", required=True, metavar="DEPTH",
                   type=quantity_type("length", "--limit-depth"),
                   help="wear depth that ends the life, with a unit, e.g. 2um")
    p.add_argument("--ramps", nargs="+", choices=RAMP_NAMES, metavar="RAMP",
                   default=["linear", "fastest", "slow"],
                   help="start-up ramps, of: " + ", ".join(RAMP_NAMES)
                        + " (default: linear fastest slow)")
    p.add_argument("--cycles", type=count_type("cycles"), metavar="MAX", default=1_000_000,
                   help="most cycles to grow per ramp (default 1000000)")
    p.add_argument("--grid", type=grid_type, metavar="NCxNA",
                   help="film grid: NCxNA (uniform) or auto (default: the problem's [grid])")
    p.add_argument("--out", metavar="DIR", type=Path,
                   help="output directory (default: results/<problem name>-life)")
    p.add_argument("--workers", type=count_type("worker processes"), metavar="N",
                   help="worker processes of the local Dask cluster (default: the machine's "
                        "cores, at most one per ramp)")
    p.add_argument("--torque-limit", type=torque_type("--torque-limit"), metavar="TORQUE",
                   help="drive torque limit of the fastest and optimised ramps, with a unit, "
                        "e.g. 20Nm (default: the problem's cycle.drive_torque_limit)")
    p.add_argument("--segments", type=count_type("pieces"), metavar="K", default=4,
                   help="pieces of the optimised ramps (optimal, schedule; default 4)")
    p.add_argument("--no-plots", action="store_true", help="write the data files only")
    p.add_argument("--quiet", action="store_true", help="no header and no progress lines")
    p.set_defaults(run=run)


def run(args, prog="jbopt life") -> int:
    """Exit 0 when every ramp has a row (a failed ramp is a row with its error), 2 on a bad
    problem, flag or output directory (before any case)."""

    from jbopt.autogrid import silenced_grid_warnings
    from jbopt.convergence import warn_grid
    from jbopt.life import LIFE_FILE, LIFE_PLOT, life, life_grid_problem
    from jbopt.studies import StudyError

    problem = read_problem(args.problem, prog)
    if problem is None:
        return EXIT_USAGE
    try:  # the grid of every ramp (an automatic one sized for --torque-limit's fastest start)
        with silenced_grid_warnings():  # said below, in one line
            problem = life_grid_problem(problem, args.grid, args.torque_limit)
    except ValueError as err:
        print(f"{prog}: error: {err}", file=sys.stderr)
        return EXIT_USAGE
    out = args.out if args.out is not None else Path("results") / f"{problem.name}-life"
    if not make_out_dir(out, prog):
        return EXIT_USAGE
    warn_grid(problem, prog=prog)
    g = problem.grid
    say(args.quiet,
        f"jbopt {version()}: life of '{problem.name}' to a wear depth of "
        f"{args.limit_depth * 1e6:.4g} um, ramps {' '.join(args.ramps)}",
        f"  grid {g.circumferential} x {g.axial}; at most {args.cycles} cycles per ramp; "
        f"rows written to {out / LIFE_FILE} as each ramp ends")
    sys.stdout.flush()
    try:
        with silenced_grid_warnings():  # said above, in one line
            result = life(problem, args.limit_depth, ramps=args.ramps,
                          cycles=args.cycles, workers=args.workers, out=out,
                          segments=args.segments, torque_limit=args.torque_limit,
                          plots=not args.no_plots,
                          progress=not args.quiet)
    except (StudyError, ValueError) as err:
        print(f"{prog}: error: {err}", file=sys.stderr)
        return EXIT_USAGE
    print(result)
    names = [LIFE_FILE, "units.json"] + ([] if args.no_plots else [LIFE_PLOT])
    print(f"results written to {out}: {', '.join(names)} and wear/ (each ramp's run)")
    return EXIT_OK
