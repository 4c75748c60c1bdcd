"""Benchmark: wear scar growth in adaptive blocks — time per block, blocks per 1000 cycles.

Not a test: prints a table. Run from the repository root:

    python benchmarks/bench_wear.py                          # 24x6 and 32x8, 2000 cycles, f = 0.1
    python benchmarks/bench_wear.py --grids 32x8 --cycles 10000 --fractions 0.1 0.05

"block" = one cycle integration on the current geometry plus its extrapolation (a run of B
blocks integrates B + 1 cycles: the last on the final shell). Times are wall-clock seconds on this
machine; "build" is the CasADi model construction; "per block" is the mean wall time of a cycle
integration in the run (IDAS setup included once, in the first). Blocks per 1000 cycles are given
for the whole run and for its first and last 1000 cycles (blocks grow as the scar conforms).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from jbopt import grow_wear, load_problem  # noqa: E402
from jbopt.grid import parse_grid  # noqa: E402
from jbopt.model import BearingModel  # noqa: E402


def bench(problem, grid, cycles, fraction):
    p = problem.with_grid(*grid)
    t0 = time.perf_counter()
    model = BearingModel(p)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    r = grow_wear(p, cycles, block_fraction=fraction, model=model)
    total = time.perf_counter() - t0
    c = r.cycles
    first = np.count_nonzero(c[1:] <= min(1000, cycles))
    last = np.count_nonzero(c[1:] > max(cycles - 1000, 0))
    return dict(grid=f"{grid[0]}x{grid[1]}", f=fraction, cycles=cycles, blocks=r.n_blocks,
                build=t_build, total=total, per_block=float(np.mean(r.wall_time)),
                per_1000=1000 * r.n_blocks / cycles, first=first * 1000 / min(1000, cycles),
                last=last * 1000 / min(1000, cycles), depth=r.max_wear_depth[-1],
                volume=r.wear_volume[-1], centre=r.scar_centre_angle_deg[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default=str(ROOT / "problems" / "testrig.toml"))
    ap.add_argument("--grids", nargs="+", default=["24x6", "32x8"])
    ap.add_argument("--cycles", type=int, default=2000)
    ap.add_argument("--fractions", nargs="+", type=float, default=[0.1])
    args = ap.parse_args(argv)
    problem = load_problem(args.problem)
    print(f"problem {problem.name}, {args.cycles} cycles; sigma = "
          f"{problem.surfaces.combined_rms_roughness * 1e6:.3f} um")
    head = (f"{'grid':>6s} {'f':>5s} {'blocks':>6s} {'build s':>8s} {'total s':>8s} "
            f"{'s/block':>8s} {'blk/1000':>8s} {'first':>6s} {'last':>6s} {'depth um':>9s} "
            f"{'vol mm3':>9s} {'centre':>7s}")
    print(head)
    print("-" * len(head))
    for g in args.grids:
        for f in args.fractions:
            b = bench(problem, parse_grid(g), args.cycles, f)
            print(f"{b['grid']:>6s} {b['f']:5.3g} {b['blocks']:6d} {b['build']:8.2f} "
                  f"{b['total']:8.1f} {b['per_block']:8.2f} {b['per_1000']:8.2f} "
                  f"{b['first']:6.1f} {b['last']:6.1f} {b['depth'] * 1e6:9.4f} "
                  f"{b['volume'] * 1e9:9.5f} {b['centre']:+7.2f}", flush=True)


if __name__ == "__main__":
    main()
