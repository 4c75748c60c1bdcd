"""``jbopt steady PROBLEM --speed SPEED``: the shaft equilibrium at constant speed and load
(docs/cli.md)."""
from __future__ import annotations

import sys

from jbopt.cli.common import (
    EXIT_FAILED,
    EXIT_OK,
    EXIT_USAGE,
    grid_type,
    quantity_type,
    read_problem,
    stop_if_interrupted,
)


def add_parser(sub):
    p = sub.add_parser(
        "steady", help="steady equilibrium at a constant speed and load",
        description="Solve for the shaft equilibrium at constant speed and load (Newton on the "
                    "same discretised equations the cycle integrates).")
    p.add_argument("problem", metavar="PROBLEM", help="problem file (TOML, docs/problem-format.md)")
    p.add_argument("--speed", required=True, type=quantity_type("angular_speed", "--speed"),
                   metavar="SPEED", help='shaft speed with a unit, e.g. 3000rpm or "314 rad/s"')
    p.add_argument("--load", type=quantity_type("force", "--load"), metavar="LOAD",
                   help="load with a unit, e.g. 5kN (default: the problem's shaft.load)")
    p.add_argument("--grid", type=grid_type, metavar="NCxNA",
                   help="film grid: NCxNA cells (uniform), or auto (jbopt.auto_grid); "
                        "default: the problem's [grid], automatic without one")
    p.add_argument("--json", action="store_true",
                   help="print the scalars as JSON (SI units, NaN as null) instead of text")
    p.set_defaults(run=run)


def run(args, prog="jbopt steady") -> int:
    problem = read_problem(args.problem, prog, args.grid)
    if problem is None:
        return EXIT_USAGE
    from jbopt.newton import NewtonError
    from jbopt.steady import EquilibriumError, steady_state

    try:
        state = steady_state(problem, speed=args.speed, load_N=args.load)
    except (EquilibriumError, NewtonError) as err:
        stop_if_interrupted()
        # the error names the speed and load ("steady state at ... rpm, load ... N ...")
        print(f"{prog}: error: no equilibrium: {err}", file=sys.stderr)
        return EXIT_FAILED
    if args.json:
        from jbopt.io import steady_json

        sys.stdout.write(steady_json(state))
    else:
        g = problem.grid
        print(f"'{problem.name}' on a {g.circumferential} x {g.axial} grid")
        print(state)
    return EXIT_OK
