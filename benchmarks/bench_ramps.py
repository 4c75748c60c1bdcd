"""Benchmark: start-up ramps of one bearing compared on a converged grid, and the motor-sizing
front (the fastest start each drive allows).

The optimiser needs many integrations per iteration, so it runs on a grid far coarser than
converged; this script re-simulates what it found, and the ramps a designer would compare it
with, on the grid a claim needs (default: the automatic grid). Start-up only: the ramp, padded
by a hold at top speed to a common length (the problem's ramp time, or the ramp itself if
longer), then 0.05 s more at top speed; the wear after lift-off is nil, so the start-up wear is
the cycle's (each row says whether the shaft lifted off). Not a test: one JSON line per run
(for the record), a markdown table at the end. CPU = time.process_time of the run (the model
build included). Run from the repository root:

    python benchmarks/bench_ramps.py problems/heavy_thin_oil.toml
    python benchmarks/bench_ramps.py problems/heavy_thin_oil.toml --ramps fastest linear \\
        --optimum results/opt/optimal_ramp.toml
    python benchmarks/bench_ramps.py problems/heavy_thin_oil.toml --ramps front \\
        --torque-limits 6 10 20 40     # motor sizing: the fastest start under each limit

Ramps: ``linear`` (the problem's ramp time), ``slow`` (157 rad/s², the study's slow start),
``fastest`` (full torque, the problem's torque limit), the hand-made ramps of
jbopt.optimise.hand_made_ramps, ``optimum`` (the start-up pieces of an ``optimal_ramp.toml``
written by ``jbopt optimise``), ``front`` (the fastest start at each --torque-limits) and
``power`` (the fastest start at the problem's torque limit under each --power-limits: constant
torque to the base speed P/T_max, then constant power) and ``linears`` (linear ramps of each
--ramp-times). The fronts (``front``, ``power``, ``linears``) are also a command of their own,
``jbopt front`` (jbopt.fronts, on Dask, resumable), which this script shares its simulation with.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import jbopt  # noqa: E402
from jbopt.autogrid import on_grid  # noqa: E402
from jbopt.fronts import TAIL, fastest_start, start_up_row  # noqa: E402
from jbopt.optimise.drive import hand_made_ramps  # noqa: E402
from jbopt.problem import Problem  # noqa: E402
from jbopt.profile import Segment  # noqa: E402

SLOW = 157.0  # rad/s²: 2 s to 3000 rpm (notebook 04's slow start)


def optimum_start(path):
    """The start-up pieces of an optimal_ramp.toml (its torque-driven start-up segments)."""
    p = jbopt.load_problem(path)
    segs = p.cycle.profile()
    return tuple(s for s in segs if s.phase == "start-up" and s.torque_driven)


def ramps_of(problem, names, torque_limits, optimum, power_limits=(), ramp_times=()):
    c = problem.cycle
    T_lim = c.drive_torque_limit
    hand = hand_made_ramps(problem, c.ramp_up, T_lim)
    out = {}
    for name in names:
        if name == "linear":
            out["linear"] = (Segment(c.ramp_up, c.top_speed / c.ramp_up),)
        elif name == "linears":  # the ramp-time front of the linear ramp
            for T in ramp_times:
                out[f"linear {T:g} s"] = (Segment(T, c.top_speed / T),)
        elif name == "slow":
            out["slow"] = (Segment(c.top_speed / SLOW, SLOW),)
        elif name == "fastest":
            out[f"fastest ({T_lim:g} N m)"] = fastest_start(problem, T_lim)
        elif name == "optimum":
            if optimum is None:
                raise SystemExit("--ramps optimum needs --optimum PATH (an optimal_ramp.toml)")
            out["optimum"] = optimum_start(optimum)
        elif name == "front":
            for T in torque_limits:
                out[f"fastest ({T:g} N m)"] = fastest_start(problem, T)
        elif name == "power":  # the problem's torque limit, then constant power
            for P in power_limits:
                pp = dataclasses.replace(problem, cycle=dataclasses.replace(
                    c, drive_power_limit=P))
                out[f"fastest ({T_lim:g} N m, {P:g} W)"] = (fastest_start(pp, T_lim), pp)
        elif name in hand:
            out[name] = hand[name]
        else:
            raise SystemExit(f"--ramps {name}: not one of linear, slow, fastest, optimum, front, "
                             f"{', '.join(hand)}")
    return out


def run(problem, grid, name, ramp, length):
    """One ramp on ``grid``, padded to ``length`` + TAIL (jbopt.fronts.start_up_row)."""
    t0 = time.process_time()
    row = start_up_row(on_grid(problem, grid), ramp, length + TAIL)
    lift = row["lift_off_speed"]
    return dict(ramp=name, grid=str(grid), ramp_duration=row["ramp_time"],
                wear=row["start_up_wear"], lift_off_rpm=None if lift is None else lift * 30 / np.pi,
                lifted_off=row["lifted_off"], peak_drive_torque=row["peak_drive_torque"],
                friction_energy=row["friction_energy"],
                cpu_s=round(time.process_time() - t0, 1))


def table(rows) -> str:
    ref = next((r["wear"] for r in rows if r["ramp"] == "linear"), None)
    head = ["| ramp | to top speed [s] | start-up wear [1e-13 m³] | vs linear | lift-off [rpm] | "
            "peak drive torque [N m] | friction energy [J] | CPU [s] |", "|" + "---|" * 8]
    for r in rows:
        rel = "-" if ref is None else f"{r['wear'] / ref:.3f}"
        lo = f"{r['lift_off_rpm']:.1f}" if r["lifted_off"] else "no lift-off"
        head.append(f"| {r['ramp']} | {r['ramp_duration']:.4g} | {r['wear'] * 1e13:.4f} | {rel} "
                    f"| {lo} | {r['peak_drive_torque']:.3g} | {r['friction_energy']:.4g} | "
                    f"{r['cpu_s']:.0f} |")
    return "\n".join(head)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("problem")
    ap.add_argument("--grid", default="auto", help="NxM or auto (default)")
    ap.add_argument("--ramps", nargs="+", default=["linear", "slow", "fastest", "fast-then-slow",
                                                   "exponential", "two-step"])
    ap.add_argument("--torque-limits", type=float, nargs="+", default=[6.0, 10.0, 20.0, 40.0],
                    help="N m, for --ramps front")
    ap.add_argument("--power-limits", type=float, nargs="+", default=[500.0, 1000.0, 2000.0],
                    help="W, for --ramps power (at the problem's torque limit)")
    ap.add_argument("--ramp-times", type=float, nargs="+", default=[0.25, 1.0],
                    help="s, for --ramps linears (linear ramps of these durations)")
    ap.add_argument("--optimum", help="an optimal_ramp.toml, for --ramps optimum")
    ap.add_argument("--workers", type=int, default=1, help="runs side by side (processes)")
    args = ap.parse_args(argv)
    problem = jbopt.load_problem(args.problem)
    grid = jbopt.auto_grid(problem) if args.grid == "auto" else args.grid
    ramps = ramps_of(problem, args.ramps, args.torque_limits, args.optimum, args.power_limits,
                     args.ramp_times)
    length = problem.cycle.ramp_up
    jobs = []
    for name, ramp in ramps.items():
        # a ramp under a power limit comes with its problem (the drive curve is the cycle's)
        ramp, p = ramp if isinstance(ramp[-1], Problem) else (ramp, problem)
        jobs.append((p, grid, name, ramp, length))
    wall = time.perf_counter()
    if args.workers > 1:  # independent runs side by side (one process each: CPU times stay theirs)
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(args.workers) as pool:
            futures = [pool.submit(run, *job) for job in jobs]
            rows = []
            for f in futures:
                rows.append(f.result())
                print(json.dumps(rows[-1]), flush=True)
    else:
        rows = []
        for job in jobs:
            rows.append(run(*job))
            print(json.dumps(rows[-1]), flush=True)
    print(table(rows))
    print(f"{len(rows)} runs in {time.perf_counter() - wall:.0f} s wall on {args.workers} "
          f"worker(s), {sum(r['cpu_s'] for r in rows):.0f} s CPU")


if __name__ == "__main__":
    main()
