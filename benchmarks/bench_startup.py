"""Benchmark: start-up cost of jbopt — imports, and where a `jbopt simulate` run spends its time.

Not a test: prints tables. Run from the repository root:

    python benchmarks/bench_startup.py                       # this tree, 5 runs of each
    python benchmarks/bench_startup.py --repeat 3 --baseline OTHER_CHECKOUT   # before / after

Each row runs in fresh subprocesses (``--repeat`` times; the table gives the median and the
smallest): ``import numpy, scipy, casadi`` (the floor no jbopt import can go below),
``import jbopt``, ``jbopt simulate problems/testrig.toml --no-plots --out TMP`` and the same
with its plots. Times are wall-clock seconds and the CPU seconds (user + system) of the child
process; on a shared machine the wall times are inflated by the others, the CPU times much less.
``--baseline DIR`` runs the same rows with ``PYTHONPATH=DIR`` (another checkout of jbopt, e.g.
before a change) and prints both.

The second table takes one simulate run apart (one subprocess per repetition, the same steps as
the command: jbopt.problem.load_problem, jbopt.model.BearingModel, jbopt.cycle.simulate_cycle,
jbopt.io.save_cycle and the plot workers of jbopt.plots.workers, forked after the model build as
the command forks them): the import of jbopt and its command line, the problem load, the model
build, the integration (rest equilibrium and the cycle), writing the files, the plots (from the
end of the integration to the last figure saved). A tree from before the plot workers draws its
plots in-process (jbopt.plots.save_cycle_plots). The last lines give each figure's CPU seconds
in its worker and the plots' share of the command (the two simulate rows' difference).

The unit conversions that jbopt.units remembers are read from the user's cache (the first run
of the first row stores them; ``JBOPT_CACHE_DIR`` moves it, docs/cli.md).
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = "problems/testrig.toml"

# the phases of one simulate run, timed in the child (wall, CPU of the process)
PHASES = r"""
import json, sys, time
marks = [("start", time.perf_counter(), time.process_time())]
def mark(name):
    marks.append((name, time.perf_counter(), time.process_time()))
import jbopt, jbopt.cli
mark("import")
from jbopt.cycle import simulate_cycle
from jbopt.io import save_cycle
from jbopt.model import BearingModel
from jbopt import load_problem
problem = load_problem(sys.argv[1])
mark("problem load")
model = BearingModel(problem)
mark("model build")
from pathlib import Path
try:  # as jbopt simulate: the plot workers are forked now and get ready during the integration
    from jbopt.plots.workers import PlotWorkers
    workers = PlotWorkers(model)
except ImportError:  # a tree from before jbopt.plots.workers: the plots are drawn in-process
    workers = None
result = simulate_cycle(problem, model=model)
mark("integration")
save_cycle(result, sys.argv[2], problem)
mark("writing")
if workers is None:
    from jbopt.plots import save_cycle_plots
    save_cycle_plots(result, sys.argv[2])
else:
    workers.draw(result, Path(sys.argv[2]), workers.names(result))
mark("plots")
if workers is not None:
    workers.close()
print(json.dumps({} if workers is None else workers.cpu_seconds))
print(json.dumps([(n, t - t0, c - c0) for (n, t, c), (_, t0, c0) in zip(marks[1:], marks)]))
"""


def _run(argv, pythonpath, cwd):
    """(wall s, CPU s, stdout) of one child process."""
    import time

    env = dict(os.environ, PYTHONPATH=str(pythonpath))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, argv))} failed:\n{done.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.stdout


def rows(tree: Path, repeat: int) -> dict:
    """{row name: [(wall, cpu), ...]} of the start-up rows, and the phase times, for one tree."""
    py = sys.executable
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        cases = {
            "import numpy, scipy, casadi": [py, "-c", "import numpy, scipy, casadi"],
            "import jbopt": [py, "-c", "import jbopt"],
            "simulate --no-plots": [py, "-m", "jbopt", "simulate", PROBLEM, "--no-plots",
                                    "--quiet", "--out", str(Path(tmp) / "a")],
            "simulate (with plots)": [py, "-m", "jbopt", "simulate", PROBLEM, "--quiet",
                                      "--out", str(Path(tmp) / "b")],
        }
        for name, argv in cases.items():
            out[name] = [_run(argv, tree, tree)[:2] for _ in range(repeat)]
        phases, figures = [], []
        for _ in range(repeat):
            stdout = _run([py, "-c", PHASES, PROBLEM, str(Path(tmp) / "c")], tree, tree)[2]
            lines = stdout.strip().splitlines()
            phases.append(json.loads(lines[-1]))
            figures.append(json.loads(lines[-2]) if len(lines) > 1 else {})
    return {"rows": out, "phases": phases, "figures": figures}


def _stats(values):
    return statistics.median(values), min(values)


def show(label: str, res: dict):
    print(f"\n{label}")
    print(f"  {'':30} {'wall s (median / min)':>22} {'CPU s (median / min)':>22}")
    for name, runs in res["rows"].items():
        wm, wn = _stats([w for w, _ in runs])
        cm, cn = _stats([c for _, c in runs])
        print(f"  {name:30} {wm:>11.3f} / {wn:<8.3f} {cm:>11.3f} / {cn:<8.3f}")
    floor = _stats([c for _, c in res["rows"]["import numpy, scipy, casadi"]])[0]
    jb = _stats([c for _, c in res["rows"]["import jbopt"]])[0]
    print(f"  import jbopt above numpy, scipy, casadi: {jb - floor:+.3f} s CPU (medians)")
    print("  one simulate run, by phase (median over the runs; in-process timers):")
    names = [n for n, _, _ in res["phases"][0]]
    for i, name in enumerate(names):
        wm = statistics.median(run[i][1] for run in res["phases"])
        cm = statistics.median(run[i][2] for run in res["phases"])
        print(f"    {name:16} {wm:>8.3f} s wall {cm:>8.3f} s CPU")
    figures = [f for f in res.get("figures", []) if f]
    if figures:  # the trees with jbopt.plots.workers: CPU s of each figure in its worker
        cpu = {n: statistics.median(f.get(n, 0.0) for f in figures) for n in figures[0]}
        print("  the figures, CPU s in the plot workers (median): "
              + ", ".join(f"{n} {c:.2f}" for n, c in cpu.items())
              + f"; all {sum(cpu.values()):.2f}")
    rows_ = res["rows"]
    plots = (statistics.median(w for w, _ in rows_["simulate (with plots)"])
             - statistics.median(w for w, _ in rows_["simulate --no-plots"]))
    print(f"  the plots' share of jbopt simulate: {plots:.3f} s wall (with plots - --no-plots)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="runs of each row (default 5)")
    ap.add_argument("--baseline", type=Path, metavar="DIR",
                    help="another jbopt checkout, timed the same way (PYTHONPATH=DIR)")
    args = ap.parse_args(argv)
    if args.baseline is not None:
        show(f"before: {args.baseline}", rows(args.baseline.resolve(), args.repeat))
    show(f"after: {ROOT}", rows(ROOT, args.repeat))


if __name__ == "__main__":
    main()
