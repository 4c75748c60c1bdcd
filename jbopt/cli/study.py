"""``jbopt study STUDY.toml --out DIR [--workers N] [--scheduler ADDRESS]``: the cases of a study
file as Dask tasks, one row per finished case in DIR/results.csv (docs/study.md)."""
from __future__ import annotations

import re
import sys
import time
from pathlib import Path

from jbopt.cli.common import EXIT_FAILED, EXIT_OK, EXIT_USAGE, count_type, grid_type


def add_parser(sub):
    p = sub.add_parser(
        "study", help="run a design study (many cases of one problem) in parallel on Dask",
        description="Run every case of a study file (a problem file and the keys to vary) on "
                    "Dask, one task per case, and write DIR/results.csv (one row per case, "
                    "written as the case ends), DIR/units.json and plots. Rerunning on the same "
                    "DIR runs only the missing cases (docs/study.md).")
    p.add_argument("study_file", metavar="STUDY.toml", help="study file (TOML, docs/study.md)")
    p.add_argument("--out", required=True, type=Path, metavar="DIR", help="results directory")
    p.add_argument("--workers", type=count_type("worker processes"), metavar="N",
                   help="worker processes of the local Dask cluster (default: the machine's cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on the existing Dask cluster at ADDRESS (e.g. tcp://10.0.0.5:8786) "
                        "instead of a local one")
    p.add_argument("--grid", type=grid_type, metavar="NCxNA",
                   help="film grid, circumferential x axial cells (default: the study file's "
                        "grid, else the problem's)")
    p.add_argument("--no-plots", action="store_true", help="write the data files only")
    p.add_argument("--quiet", action="store_true", help="no header and no progress bar")
    p.set_defaults(run=run)


def run(args, prog="jbopt study") -> int:
    """``jbopt study``: exit 0 when every case has a row (failed cases are rows), 1 when the
    study stopped on an unexpected error, 2 on a bad study file or flag (before any case)."""
    from jbopt import studies

    def usage(message):
        print(f"{prog}: error: {message}", file=sys.stderr)
        return EXIT_USAGE

    if args.workers is not None and args.scheduler is not None:
        return usage("argument --workers: the workers of a --scheduler cluster are its own "
                     "(start them with 'dask worker ADDRESS'); give one of the two")
    if args.scheduler is not None and not re.match(r"^(tcp|tls|ucx|inproc)://\S+$|^[^\s/]+:\d+$",
                                                   args.scheduler):
        return usage(f"argument --scheduler: {args.scheduler!r}: expected a scheduler address, "
                     "e.g. tcp://10.0.0.5:8786")
    try:
        plan = studies.StudyPlan.from_file(args.study_file, grid=args.grid)
        store = studies.ResultStore(args.out, plan.columns, plan.fingerprint)
    except studies.StudyError as err:
        return usage(str(err))
    except OSError as err:
        return usage(f"--out {str(args.out)!r}: {err.strerror or err}")
    todo = [c for c in plan.cases if c.id not in store.done]
    coarse = plan.grid_warning() if todo else None
    if coarse is not None:  # once, before any case runs (the cases' own calls stay silent)
        print(f"{prog}: {coarse}", file=sys.stderr)
        sys.stderr.flush()
    if not args.quiet:
        n = studies.local_workers(args.workers, len(todo))
        where = args.scheduler or f"a local cluster of {n} process{'es' if n != 1 else ''}"
        print(f"{plan}\n  {len(todo)} to run on {where}, {len(plan) - len(todo)} already in "
              f"{store.path}")
        sys.stdout.flush()
    t0 = time.perf_counter()
    try:
        if todo:
            studies._run_cases(plan, todo, store, args.workers, args.scheduler, not args.quiet)
    except OSError as err:  # no scheduler at that address (Dask raises OSError after timeout)
        if args.scheduler is None or store.done.keys() & {c.id for c in todo}:
            raise
        return usage(f"argument --scheduler: cannot connect to {args.scheduler!r}: {err}")
    except (KeyboardInterrupt, SystemExit):
        raise
    except Exception as err:  # a bug in a task: the finished rows are kept
        print(f"{prog}: error: the study stopped: {type(err).__name__}: "
              f"{studies._one_line(err)}; every finished case is in {store.path} (rerun the "
              "command to continue)", file=sys.stderr)
        return EXIT_FAILED
    table = store.table(plan)
    print(f"{table} ({len(todo)} run now in {time.perf_counter() - t0:.1f} s)")
    names = [studies.RESULTS_FILE, studies.UNITS_FILE]
    if not args.no_plots:
        from jbopt.plots.study import plot_study

        names += [p.name for p in plot_study(table, plan, args.out).values()]
    print(f"results written to {args.out}: {', '.join(names)}")
    return EXIT_OK
