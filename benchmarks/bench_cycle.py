"""Benchmark: model build, one start–stop cycle and one steady state on several grids.

Not a test: prints a table. Run from the repository root:

    python benchmarks/bench_cycle.py                 # grids 32x8, 64x16, 128x32
    python benchmarks/bench_cycle.py --grids own 32x8 64x16 --repeat 3   # own: the file's [grid]
    python benchmarks/bench_cycle.py --problems problems/testrig.toml problems/testrig_elastic.toml
    python benchmarks/bench_cycle.py --problems problems/heavy_thin_oil.toml --grids auto \
        --linear-solvers csparse klu     # klu: pip install -e '.[klu]' (docs/speed.md)

One table row per problem and grid (rigid and elastic test rig side by side).

Times are wall-clock seconds on this machine (the smallest of --repeat runs); "build" is the
CasADi model construction and the IDAS integrators of the cycle, "cycle" includes the rest
equilibrium and the integration of the problem's cycle; "steady" is jbopt.steady_state at the
top speed on an already built model. Where the cycle's time goes, in CPU seconds from CasADi's
timers of the functions IDAS calls: the DAE residual ("resid. s"), its Jacobian at every
refresh ("Jacob. s"), and the rest of the cycle's CPU time ("LU+IDAS s": the LU factorisation
and solves of each refresh, IDAS's own work, the quadratures, the rest equilibrium). A second
table gives IDAS's counters per cycle segment (steps, Jacobian refreshes, error-test and Newton
convergence failures). ``--linear-solvers`` runs every problem with each ``[solver]
linear_solver``; with "klu" (SUNDIALS' IDAS and KLU, jbopt.klu) CasADi's timers do not see the
residual and Jacobian calls, so those two columns are empty and "LU+IDAS s" is the whole CPU.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from jbopt import auto_grid, load_problem  # noqa: E402
from jbopt.cycle import cycle_pieces, problem_segments, simulate_cycle  # noqa: E402
from jbopt.grid import parse_grid  # noqa: E402
from jbopt.model import BearingModel  # noqa: E402
from jbopt.simulator import Simulator  # noqa: E402
from jbopt.steady import steady_state  # noqa: E402


def bench(problem, grid, repeat):
    best = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        model = BearingModel(problem, grid)
        # the cycle's integrators (one per output grid of cycle_pieces), as the cycle builds them
        sim = Simulator.of(model)
        for taus in {taus for seg in problem_segments(problem.cycle)
                     for _, _, taus in cycle_pieces(seg)}:
            sim.simulation_integrator(taus)
        t_build = time.perf_counter() - t0
        t0 = time.perf_counter()
        result = simulate_cycle(problem, model=model)
        t_cycle = time.perf_counter() - t0
        t0 = time.perf_counter()
        st = steady_state(problem, speed=problem.cycle.top_speed, model=model)
        t_steady = time.perf_counter() - t0
        idas = result.summary["idas"]
        row = dict(build=t_build, cycle=t_cycle, total=t_build + t_cycle, steady=t_steady,
                   steps=idas["n_steps"], jacs=idas["n_jacobian_evals"],
                   res=idas["n_residual_evals"], t_res=idas["residual_cpu_time"],
                   t_jac=idas["jacobian_cpu_time"], cpu=result.summary["cpu_time"],
                   newton=st.newton_iterations, wear=result.summary["wear_volume"],
                   lift=result.summary["lift_off_speed"], eps=st.eccentricity_ratio,
                   cells=model.grid.n_cells, segments=idas["segments"])
        if best is None or row["total"] < best["total"]:
            best = row
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", nargs="+", default=[str(ROOT / "problems" / "testrig.toml")])
    ap.add_argument("--grids", nargs="+", default=["32x8", "64x16", "128x32"])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--linear-solvers", nargs="+", default=None,
                    help="run each problem with each [solver] linear_solver (csparse qr klu)")
    args = ap.parse_args(argv)
    problems = [load_problem(p) for p in args.problems]
    if args.linear_solvers:
        problems = [dataclasses.replace(p, solver=dataclasses.replace(p.solver, linear_solver=ls))
                    for p in problems for ls in args.linear_solvers]
    for problem in problems:
        print(f"problem {problem.name}: rtol {problem.solver.rtol:g}, "
              f"atol {problem.solver.atol:g}, "
              f"linear solver {problem.solver.linear_solver}, elasticity "
              f"{problem.elasticity.model}")
    head = (f"{'problem':>16} {'grid':>8} {'cells':>6} {'build s':>8} {'cycle s':>8} "
            f"{'build+cycle':>11} "
            f"{'IDAS steps':>10} {'residuals':>9} {'resid. s':>8} {'Jacobians':>9} "
            f"{'Jacob. s':>8} {'LU+IDAS s':>9} {'steady s':>8} {'Newton it':>9} "
            f"{'wear m^3':>10} {'lift-off rpm':>12} {'eps(top)':>8}")
    print(head)
    print("-" * len(head))
    rows = []
    for text in args.grids:
        for problem in problems:
            grid = (None if text == "own" else auto_grid(problem) if text == "auto"
                    else parse_grid(text))
            r = bench(problem, grid, args.repeat)
            name = problem.name if not args.linear_solvers else \
                f"{problem.name}/{problem.solver.linear_solver}"
            rows.append((name, text, r))
            rest = r["cpu"] - r["t_res"] - r["t_jac"]  # LU, solves, IDAS, quadratures, rest state
            klu = problem.solver.linear_solver == "klu"  # its IDAS calls no CasADi timer
            t_res, t_jac = ("", "") if klu else (f"{r['t_res']:.2f}", f"{r['t_jac']:.2f}")
            print(f"{name:>16} {text:>8} {r['cells']:>6} {r['build']:>8.3f} "
                  f"{r['cycle']:>8.2f} {r['total']:>11.2f} {r['steps']:>10d} {r['res']:>9d} "
                  f"{t_res:>8} {r['jacs']:>9d} {t_jac:>8} {rest:>9.2f} "
                  f"{r['steady']:>8.3f} {r['newton']:>9d} {r['wear']:>10.4g} "
                  f"{r['lift']:>12.1f} {r['eps']:>8.4f}", flush=True)
    print_segments(rows)


def print_segments(rows):
    """Where each cycle's steps go: IDAS's counters of every cycle segment (summary.json's
    idas.segments); a Jacobian refresh is one Jacobian and one LU factorisation."""
    head = (f"{'problem':>16} {'grid':>8} {'segment':>7} {'phase':>9} {'t from-to s':>13} "
            f"{'CPU s':>7} {'steps':>6} {'Jacobians':>9} {'err. fails':>10} {'conv. fails':>11} "
            f"{'Newton it':>9} {'Jacob. s':>8}")
    print("\nper segment of the cycle\n" + head + "\n" + "-" * len(head))
    for name, text, r in rows:
        for i, sg in enumerate(r["segments"]):
            span = f"{sg['t_start']:.3g}-{sg['t_end']:.3g}"
            print(f"{name:>16} {text:>8} {i:>7d} {sg['phase']:>9} {span:>13} "
                  f"{sg['cpu_time']:>7.2f} {sg['n_steps']:>6d} {sg['n_jacobian_evals']:>9d} "
                  f"{sg['n_error_test_fails']:>10d} {sg['n_convergence_fails']:>11d} "
                  f"{sg['n_newton_iters']:>9d} {sg['jacobian_cpu_time']:>8.2f}")


if __name__ == "__main__":
    main()
