"""``jbopt front PROBLEM --torque-limits 6Nm 10Nm 20Nm``: the drive front, what each drive buys
in wear per start. The fastest start under each torque (and power) limit and linear ramps of given
times, each one simulation on one grid, in parallel on Dask, resumable (jbopt.fronts,
docs/optimise.md "Motor sizing", docs/cli.md)."""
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


def add_parser(sub):
    p = sub.add_parser(
        "front", help="wear per start of the fastest start each drive allows (motor sizing)",
        description="Simulate the start-up of the fastest start under each torque limit (and at "
                    "the problem's torque under each power limit) and of linear ramps of given "
                    "times, each held at top speed to a common end time, on one grid. Where the "
                    "ramp is a lever the least-wear ramp is the fastest start, so this is the "
                    "optimum's front at one simulation a point. The points run in parallel on a "
                    "local Dask cluster; DIR/front.csv gets one row per finished point, and a "
                    "rerun on the same DIR runs only the points without one.")
    p.add_argument("problem", metavar="PROBLEM", help="problem file (TOML)")
    p.add_argument("--torque-limits", nargs="+", metavar="TORQUE", default=[],
                   type=torque_type("--torque-limits"),
                   help="drive torque limits with a unit, e.g. 6Nm 10Nm 20Nm")
    p.add_argument("--power-limits", nargs="+", metavar="POWER", default=[],
                   type=quantity_type("power", "--power-limits"),
                   help="drive power limits with a unit (at the problem's torque limit), e.g. "
                        "500W 1kW")
    p.add_argument("--ramp-times", nargs="+", metavar="TIME", default=[],
                   type=quantity_type("time", "--ramp-times"),
                   help="times to top speed of linear ramps, e.g. 0.25s 1s")
    p.add_argument("--grid", type=grid_type, metavar="NCxNA",
                   help="film grid: NCxNA (uniform) or auto (default: the problem's [grid]; an "
                        "automatic grid is sized for the front's fastest start)")
    p.add_argument("--out", metavar="DIR", type=Path,
                   help="output directory (default: results/<problem name>-front)")
    p.add_argument("--workers", type=count_type("worker processes"), metavar="N",
                   help="worker processes of the local Dask cluster (default: the machine's "
                        "cores, at most one per point)")
    p.add_argument("--no-plots", action="store_true", help="write the data files only")
    p.add_argument("--quiet", action="store_true", help="no header and no progress lines")
    p.set_defaults(run=run)


def run(args, prog="jbopt front") -> int:
    """Exit 0 when every point has a row (a failed point is a row with its error), 2 on a bad
    problem, flag, point or output directory (before any simulation)."""

    from jbopt.autogrid import silenced_grid_warnings
    from jbopt.convergence import warn_grid
    from jbopt.fronts import FRONT_FILE, FRONT_PLOT, drive_front, front_problem
    from jbopt.studies import StudyError

    problem = read_problem(args.problem, prog)
    if problem is None:
        return EXIT_USAGE
    points = dict(torque_limits=args.torque_limits, power_limits=args.power_limits,
                  ramp_times=args.ramp_times)
    try:
        problem = front_problem(problem, grid=args.grid, **points)
    except ValueError as err:
        print(f"{prog}: error: {err} (flags --torque-limits, --power-limits, --ramp-times)",
              file=sys.stderr)
        return EXIT_USAGE
    out = args.out if args.out is not None else Path("results") / f"{problem.name}-front"
    if not make_out_dir(out, prog):
        return EXIT_USAGE
    warn_grid(problem, prog=prog)
    g = problem.grid
    n = sum(len(v) for v in points.values())
    say(args.quiet, f"jbopt {version()}: drive front of '{problem.name}', {n} points",
        f"  grid {g.circumferential} x {g.axial}; rows written to {out / FRONT_FILE} as each "
        "point ends")
    sys.stdout.flush()
    try:
        with silenced_grid_warnings():  # said above, in one line
            result = drive_front(problem, workers=args.workers, out=out,
                                 plots=not args.no_plots, progress=not args.quiet, **points)
    except (StudyError, ValueError) as err:
        print(f"{prog}: error: {err}", file=sys.stderr)
        return EXIT_USAGE
    print(result)
    names = [FRONT_FILE, "units.json"] + ([] if args.no_plots else [FRONT_PLOT])
    print(f"results written to {out}: {', '.join(names)}")
    return EXIT_OK
