"""Benchmark: what sets the number of IDAS steps of a cycle — cavitation fronts crossing cells.

Not a test: prints a table. Run from the repository root:

    python benchmarks/bench_fronts.py                    # grids 16x4 32x8 64x16
    python benchmarks/bench_fronts.py --grids own 64x16 --samples 2000

For each grid, one start–stop cycle is run as ``simulate_cycle`` runs it; then every segment is
integrated again from the cycle's state at its start, in one IDAS call with ``--samples``
equally spaced outputs, and the film's fill ratio Θ is read at each output. A "front crossing"
is a cell whose Θ passes 1 between two outputs (full film ↔ cavitated): there the pressure law
p = β·w·softplus((Θ − 1)/w) turns from ≈ 0 to β(Θ − 1) within a fill change w, which the
integrator meets as a kink in time (measured: a filling cell crosses w = 1e-4 in ~5 µs, while
the steps are ~0.5 ms). Each row gives, per segment, the crossings next to IDAS's steps,
error-test failures and Newton convergence failures of that call, so whether the steps follow
the fronts can be read off against the grid. Crossings closer together than one output interval
are counted once, so the counts are lower bounds.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from jbopt import load_problem  # noqa: E402
from jbopt.cycle import problem_segments, simulate_cycle  # noqa: E402
from jbopt.grid import parse_grid  # noqa: E402
from jbopt.model import BearingModel  # noqa: E402
from jbopt.simulator import Simulator, uniform_taus  # noqa: E402

NAMES = ("ramp-up", "hold", "ramp-down", "rest")  # the trapezoid's segments


def front_crossings(model, tr) -> int:
    """Cells whose fill ratio passes 1 between consecutive samples of ``tr``, summed."""
    n = len(tr.t)
    f = model.outputs.map(n)
    out = f(np.array(tr.x).T, np.array(tr.z).T, np.array(tr.p).T, np.array(tr.tau)[None, :])
    fill = np.asarray(out[model.output_names.index("fill_ratio")])  # cells × samples
    full = fill >= 1.0
    return int((full[:, 1:] != full[:, :-1]).sum())


def bench(problem, grid, samples):
    model = BearingModel(problem, grid)
    cycle = simulate_cycle(problem, model=model)
    sim = Simulator.of(model)
    segments = problem_segments(problem.cycle)
    starts = np.cumsum([0.0, *(s.duration for s in segments)])
    rows = []
    for k, seg in enumerate(segments):
        i = int(np.argmin(np.abs(cycle.t - starts[k])))
        t0 = time.process_time()
        tr = sim.integrate(cycle.x[i], cycle.z[i], [seg], t0=float(cycle.t[i]),
                           pieces=lambda s: [(0.0, 1.0, uniform_taus(samples))])
        cpu = time.process_time() - t0
        if tr.failure is not None:
            raise RuntimeError(f"segment {k}: IDAS failed at t = {tr.failure[0]:.6g} s")
        st = tr.stats
        rows.append(dict(segment=NAMES[k] if len(segments) == 4 else str(k), cpu=cpu,
                         crossings=front_crossings(model, tr), steps=st["n_steps"],
                         jacs=st["n_jacobian_evals"], etf=st["n_error_test_fails"],
                         ncf=st["n_convergence_fails"]))
    return model.grid.n_cells, rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default=str(ROOT / "problems" / "testrig.toml"))
    ap.add_argument("--grids", nargs="+", default=["16x4", "32x8", "64x16"])
    ap.add_argument("--samples", type=int, default=1000, help="outputs per segment")
    args = ap.parse_args(argv)
    problem = load_problem(args.problem)
    print(f"problem {problem.name}: cavitation width {problem.solver.cavitation_width:g}, "
          f"rtol {problem.solver.rtol:g}; {args.samples} outputs per segment")
    head = (f"{'grid':>8} {'cells':>6} {'segment':>9} {'front crossings':>15} {'steps':>6} "
            f"{'err. fails':>10} {'conv. fails':>11} {'fails/crossing':>14} {'Jacobians':>9} "
            f"{'CPU s':>7}")
    print(head + "\n" + "-" * len(head))
    for text in args.grids:
        cells, rows = bench(problem, None if text == "own" else parse_grid(text), args.samples)
        for r in rows:
            fails = r["etf"] + r["ncf"]
            per = f"{fails / r['crossings']:.2f}" if r["crossings"] else "-"
            print(f"{text:>8} {cells:>6} {r['segment']:>9} {r['crossings']:>15d} "
                  f"{r['steps']:>6d} {r['etf']:>10d} {r['ncf']:>11d} {per:>14} "
                  f"{r['jacs']:>9d} {r['cpu']:>7.2f}", flush=True)


if __name__ == "__main__":
    main()
