"""Benchmark: optimal start-up ramp of the test rig end to end (issue 5).

    /tmp/venv/bin/python benchmarks/bench_optimise.py [--grid 32x8] [--segments 8] [--max-iter 40]

Reports Ipopt iterations, time per iteration, the cost of one chain Jacobian (forward IDAS
sensitivities, all K directions) against one plain integration of the same chain, and the wear
against the linear and the fastest ramp.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import casadi as ca
import numpy as np

from jbopt import load_problem
from jbopt.grid import parse_grid
from jbopt.model import BearingModel
from jbopt.optimise import optimise_ramp, ramp_chain

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--grid", default="32x8")
    ap.add_argument("--segments", type=int, default=8)
    ap.add_argument("--samples", type=int, default=5)
    ap.add_argument("--max-iter", type=int, default=40)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args()
    grid = parse_grid(a.grid)
    pr = load_problem(ROOT / "problems" / "testrig.toml")
    model = BearingModel(pr, grid)

    # gradient / simulation cost ratio on the chain Ipopt differentiates
    chain, a_ref, _ = ramp_chain(model, a.segments, samples_per_segment=a.samples)
    u = ca.MX.sym("u", a.segments)
    w, _, tq = chain(u)
    jac = ca.Function("chain_jacobian", [u], [ca.jacobian(ca.vertcat(w, tq), u)])
    u0 = np.linspace(1.5, 0.5, a.segments)
    u0 *= a.segments / u0.sum()
    chain(u0), jac(u0)  # warm-up (builds the sensitivity integrators)
    t_sim, t_jac = [], []
    for _ in range(a.repeats):
        t = time.perf_counter(); chain(u0); t_sim.append(time.perf_counter() - t)
        t = time.perf_counter(); jac(u0); t_jac.append(time.perf_counter() - t)
    sim, jc = float(np.median(t_sim)), float(np.median(t_jac))
    print(f"grid {a.grid}, {a.segments} segments: chain integration {sim:.3f} s, Jacobian "
          f"{jc:.3f} s, ratio {jc / sim:.1f}")

    t = time.perf_counter()
    opt = optimise_ramp(pr, a.segments, model=model, samples_per_segment=a.samples,
                        ipopt_options={"max_iter": a.max_iter}, progress=True)
    wall = time.perf_counter() - t
    print(opt)
    rec = dict(grid=a.grid, segments=a.segments, samples_per_segment=a.samples,
               chain_seconds=sim, jacobian_seconds=jc, jacobian_to_simulation=jc / sim,
               iterations=opt.iterations, ipopt_status=opt.ipopt_status,
               ipopt_wall=opt.wall_time, ipopt_cpu=opt.cpu_time,
               seconds_per_iteration=opt.wall_time / max(opt.iterations, 1),
               end_to_end_wall=wall, wear_volume=opt.wear_volume,
               baseline_wear_volume=opt.baseline_wear_volume,
               fastest_ramp_wear_volume=opt.fastest_ramp_wear_volume,
               wear_reduction=opt.wear_reduction,
               resimulated_relative_difference=opt.resimulated.get("relative_difference"),
               accelerations=opt.accelerations.tolist())
    print(json.dumps(rec, indent=2))
    if a.json:
        a.json.write_text(json.dumps(rec, indent=2) + "\n")


if __name__ == "__main__":
    main()
