"""The ``jbopt`` command (also ``python -m jbopt``). See docs/cli.md.

    jbopt simulate PROBLEM [--grid 64x16] [--out DIR] [--no-plots] [--quiet]
    jbopt steady PROBLEM --speed 3000rpm [--load 5kN] [--grid 64x16] [--json]
    jbopt stribeck PROBLEM [--speeds 3rpm 3000rpm] [--points 25] [--out DIR] [--no-cycle]
    jbopt wear PROBLEM --cycles 10000 [--grid 32x8] [--out DIR] [--block-fraction 0.1]
    jbopt wear --resume DIR [--cycles N]
    jbopt wear PROBLEM --until-depth 2um [--cycles MAX]
    jbopt life PROBLEM --limit-depth DEPTH [--ramps linear fastest slow optimal schedule]
               [--grid 48x4] [--out DIR] [--workers N]
    jbopt front PROBLEM [--torque-limits 6Nm 10Nm] [--power-limits 1kW] [--ramp-times 0.5s]
                [--grid auto] [--out DIR] [--workers N]
    jbopt optimise PROBLEM [--segments 8] [--torque-limit 10Nm] [--ramp-time 0.5s] [--grid 32x8]
                   [--out DIR]
        (writes optimal_ramp.toml: the optimal cycle as [[cycle.segments]], for jbopt simulate)
    jbopt convergence PROBLEM [--directions theta y] [--ratio 2] [--target 1%] [--out DIR]
    jbopt study STUDY.toml --out DIR [--workers N] [--scheduler ADDRESS]
    jbopt --version

Exit codes (:mod:`jbopt.cli.common`): 0 ``EXIT_OK`` success; 1 ``EXIT_FAILED`` the computation
failed (IDAS, Newton), after saving what there is; 2 ``EXIT_USAGE`` bad input (flags, problem
file), reported in one line before any expensive work; 130 ``EXIT_INTERRUPTED`` Ctrl-C, at any
moment (start-up imports, parsing, the run, writing files and plots), reported in one line
without a traceback (a Ctrl-C is told from a solver failure by :mod:`jbopt.interrupt`):
simulate writes the partial result as on a failure, wear keeps every completed block; 143
SIGTERM (``kill``, a batch system's time limit) once the command runs: handled as Ctrl-C, so a
study's, life's or front's Dask workers are stopped with it.

Layout: one module per command, ``jbopt/cli/<command>.py``, with

* ``add_parser(sub)``: adds the command's subparser to ``sub`` (argparse subparsers) and sets
  ``run`` as its default (``p.set_defaults(run=run)``);
* ``run(args, prog) -> int``: does the work and returns the exit code; ``prog`` is
  ``"jbopt <command>"``, the prefix of every message.

:mod:`jbopt.cli.common` holds what every command uses: the exit codes, the one-line parser
(:class:`~jbopt.cli.common.Parser`), flag types (``grid_type``, ``quantity_type``,
``count_type``), problem loading with a one-line error (``read_problem``), output directories.
A command module imports only the standard library and :mod:`jbopt.cli.common` at module level;
the library (numpy, CasADi, the model, plots) is imported inside ``run``, so that ``jbopt
--help`` is quick and a Ctrl-C during those imports is caught by :func:`main`. Library modules
never import from this package: a command calls library functions with keyword arguments.

Adding a command: write ``jbopt/cli/<name>.py`` with ``add_parser`` and ``run`` and add
``"<name>"`` to :data:`COMMANDS` (the order there is the order of ``jbopt --help``).
"""
from __future__ import annotations

import sys

#: the commands: module ``jbopt.cli.<name>`` defines ``add_parser(sub)`` and ``run(args, prog)``
COMMANDS = ("simulate", "steady", "stribeck", "wear", "life", "front", "optimise", "study",
            "convergence")


def build_parser():
    """The ``jbopt`` argument parser with a subparser per command of :data:`COMMANDS`; its
    ``commands`` attribute maps a command's name to its subparser."""
    from importlib import import_module

    from jbopt.cli.common import Parser, version

    parser = Parser(
        prog="jbopt",
        description="Start-stop cycles of lubricated journal bearings: mixed lubrication, "
                    "Greenwood-Tripp contact, Archard wear (docs/cli.md).")
    parser.add_argument("--version", action="version", version=f"jbopt {version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for name in COMMANDS:
        import_module(f"jbopt.cli.{name}").add_parser(sub)
    parser.commands = dict(sub.choices)
    return parser


def main(argv=None) -> int:
    """Entry point of ``jbopt`` and ``python -m jbopt``; returns the exit code.

    Everything here, the imports of the command modules and of the library included, runs
    inside one ``except KeyboardInterrupt``: a Ctrl-C at any moment ends with one line on stderr
    and exit code 130 (commands that write files say which were not written). Before ``main``
    runs, while ``import jbopt`` loads NumPy, SciPy and CasADi, the start-up handler of
    :func:`jbopt.interrupt.quiet_start` does the same."""
    argv = sys.argv[1:] if argv is None else list(argv)
    prog = f"jbopt {argv[0]}" if argv and argv[0] in COMMANDS else "jbopt"
    try:
        from jbopt import interrupt

        interrupt.end_quiet_start()  # from here on a Ctrl-C is a KeyboardInterrupt caught below
        from jbopt.cli.common import EXIT_INTERRUPTED, EXIT_USAGE, UsageError

        parser = build_parser()
        try:
            args, extra = parser.parse_known_args(argv)
            if extra:  # a typo in a command's flag: the command's own parser names it
                target = parser.commands.get(getattr(args, "command", None), parser)
                target.error(f"unrecognized arguments: {' '.join(extra)}")
        except UsageError as err:
            return err.code
        if getattr(args, "run", None) is None:
            parser.print_help(sys.stderr)
            return EXIT_USAGE
        prog = f"jbopt {args.command}"
        with interrupt.terminate_as_interrupt(), interrupt.watch(quiet_casadi=True):
            code = args.run(args, prog=prog)
        # a command that reported its own interruption was ended by SIGTERM: 143, not 130
        return (interrupt.EXIT_TERMINATED if code == EXIT_INTERRUPTED and interrupt.terminated()
                else code)
    except KeyboardInterrupt as err:
        from jbopt import interrupt

        if interrupt.terminated():
            print(f"{prog}: terminated (SIGTERM)", file=sys.stderr)
            return interrupt.EXIT_TERMINATED
        print(f"{prog}: {err if _is_interrupted(err) else 'interrupted'}", file=sys.stderr)
        return 130  # EXIT_INTERRUPTED (jbopt.cli.common may not be imported yet)


def entry() -> None:
    """The ``jbopt`` console script and ``python -m jbopt``: :func:`main`, then a quick exit.

    When the command is done, the exit handlers run (``atexit``: multiprocessing, dask, logging,
    weakref finalizers) and stdout and stderr are flushed, as on a normal exit. Then the process
    ends without tearing the interpreter down object by object. With a built model and CasADi
    loaded that teardown took 0.1-0.25 s of every command, for memory the system frees at
    once anyway. ``main`` itself returns normally, for callers in Python."""
    import atexit
    import os

    code = main()
    atexit._run_exitfuncs()  # noqa: SLF001 - the handlers a normal exit runs
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe: nothing more can be said on it
            pass
    os._exit(code)


def _is_interrupted(err) -> bool:
    """True for a jbopt.interrupt.Interrupted (its message says where the run stood)."""
    module = sys.modules.get("jbopt.interrupt")
    return module is not None and isinstance(err, module.Interrupted)
