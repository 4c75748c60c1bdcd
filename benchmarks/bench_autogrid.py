"""Benchmark: does the automatic grid (jbopt.auto_grid) meet its target?

For each bearing: the automatic grid, its start-up wear [m³], lift-off speed [rpm] and CPU time
[s], and the same on the grid refined in θ alone and in y alone (``Grid.refined(theta=2)``,
``Grid.refined(y=2)``: twice the rings or rows, the gradings kept), with the differences in %.
The target is start-up wear and lift-off within 1 % of the grid-independent values; a grid whose
refinement in either direction changes an output by less than about 1 % (second order: the
remaining error is about a third of the change) meets it.

Start-up only (as notebook 04): constant acceleration from rest to the top speed, then a 0.05 s
hold. Not a test: prints one line per run (JSON, for the record) and a markdown table at the end.
CPU time is time.process_time of the run (the model build included); wall times on a shared
machine are inflated. Run from the repository root, cheapest first:

    python benchmarks/bench_autogrid.py                        # every bearing below
    python benchmarks/bench_autogrid.py rig heavy --accel 157  # some of them, one ramp
    python benchmarks/bench_autogrid.py heavy --no-refine      # the automatic grid alone
    python benchmarks/bench_autogrid.py rig --scheme limited   # [solver] couette_scheme
    python benchmarks/bench_autogrid.py thick --accel 1800 --only theta --rows 4  # θ alone
"""
from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import jbopt  # noqa: E402
from jbopt.problem import Supply  # noqa: E402
from jbopt.profile import Segment  # noqa: E402
from jbopt.sensitivities import with_value  # noqa: E402

SLOW, FAST = 157.0, 1800.0  # rad/s^2: 2 s and 0.175 s to 3000 rpm


def _rig():
    return jbopt.load_problem(ROOT / "problems" / "testrig.toml")


def _hole(p):
    """The rig with its groove replaced by a 5 mm hole at 0.3 MPa (the supply of the docs'
    example bearing)."""
    import dataclasses

    hole = Supply("hole", 3.141592653589793, 5e-3, pressure=0.3e6)
    return dataclasses.replace(p, bearing=dataclasses.replace(p.bearing, supply=(hole,)))


#: name -> (what it is, builder); the auto grid is re-chosen for each variant
BEARINGS = {
    "rig": ("problems/testrig.toml (2 kN, 10 mPa s, L/D 1/3)", _rig),
    "light": ("the rig at 0.5 kN", lambda: with_value(_rig(), "shaft.load", 500.0)),
    "vlight": ("the rig at 0.2 kN (lift-off ratio 90: beyond the ramp factor's fit)",
               lambda: with_value(_rig(), "shaft.load", 200.0)),
    "thick": ("the rig on 30 mPa s", lambda: with_value(_rig(), "lubricant.viscosity", 30e-3)),
    "tilted": ("problems/testrig_tilted.toml",
               lambda: jbopt.load_problem(ROOT / "problems" / "testrig_tilted.toml")),
    "ld025": ("the rig at L/D 0.25 (12 mm wide)",
              lambda: with_value(_rig(), "bearing.width", 12e-3)),
    "ld1": ("the rig at L/D 1 (48 mm wide, 6 kN: the rig's specific load)",
            lambda: with_value(with_value(_rig(), "bearing.width", 48e-3), "shaft.load", 6000.0)),
    "hole": ("the rig fed by a 5 mm hole at 0.3 MPa", lambda: _hole(_rig())),
    "heavy": ("problems/heavy_thin_oil.toml (8 kN, 3 mPa s)",
              lambda: jbopt.load_problem(ROOT / "problems" / "heavy_thin_oil.toml")),
}


def start_up(problem, accel):
    w = problem.cycle.top_speed
    return problem.with_segments([Segment(w / accel, accel), Segment(0.05, 0.0)])


def run(problem, grid):
    t0 = time.process_time()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", jbopt.GridWarning)
        s = jbopt.simulate_cycle(problem, grid).summary
    return s["wear_volume_start_up"], s["lift_off_speed"], time.process_time() - t0


def bench(name, accel, refine=True, say=print, scheme="upwind", only=None, rows=None):
    import dataclasses

    label, build = BEARINGS[name]
    p = build()
    solver = dataclasses.replace(p.solver, couette_scheme=scheme)
    p = start_up(dataclasses.replace(p, solver=solver), accel)
    g = jbopt.auto_grid(p)
    if rows is not None:  # the automatic rings on uniform rows (a θ check at lower cost)
        g = dataclasses.replace(g, axial=rows, refine_axial=None)
    grids = {"auto": g}
    if refine and only != "y":
        grids["theta x2"] = g.refined(theta=2, y=1)
    if refine and only != "theta":
        grids["y x2"] = g.refined(theta=1, y=2)
    out = {}
    for key, grid in grids.items():
        wear, lift, cpu = run(p, grid)
        out[key] = (grid, wear, lift, cpu)
        say(json.dumps({"bearing": name, "accel": accel, "scheme": scheme, "grid_kind": key,
                        "grid": str(grid),
                        "wear": wear, "lift_off_rpm": lift, "cpu_s": round(cpu, 2)}))
    return label, out


def _pct(a, b):
    if a is None or b is None:
        return "-"
    return f"{100 * (b - a) / a:+.2f}"


def table(rows) -> str:
    head = ("| bearing | ramp [rad/s²] | automatic grid | wear [1e-13 m³] | lift-off [rpm] | "
            "CPU [s] | θ×2: wear, lift-off Δ [%] (CPU s) | y×2: wear, lift-off Δ [%] (CPU s) |")
    lines = [head, "|" + "---|" * 8]
    for name, accel, (label, out) in rows:
        g, w, lo, cpu = out["auto"]
        cells = [name, f"{accel:g}", f"{g.circumferential}x{g.axial}", f"{w * 1e13:.4g}",
                 "-" if lo is None else f"{lo:.1f}", f"{cpu:.1f}"]
        for key in ("theta x2", "y x2"):
            if key in out:
                _, w2, lo2, c2 = out[key]
                cells.append(f"{_pct(w, w2)}, {_pct(lo, lo2)} ({c2:.0f})")
            else:
                cells.append("not run")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bearings", nargs="*", default=list(BEARINGS), choices=list(BEARINGS),
                    metavar="BEARING", help=f"some of: {', '.join(BEARINGS)}")
    ap.add_argument("--accel", type=float, nargs="+", default=[SLOW, FAST],
                    help="constant start-up accelerations [rad/s^2]")
    ap.add_argument("--no-refine", action="store_true", help="the automatic grid alone")
    ap.add_argument("--only", choices=["theta", "y"], help="one refinement only")
    ap.add_argument("--scheme", default="upwind", choices=["upwind", "limited"],
                    help="[solver] couette_scheme of every run (the automatic grid follows it)")
    ap.add_argument("--rows", type=int, help="the automatic rings on this many uniform rows "
                    "(the θ error is the same on both grids of a θ×2 pair)")
    args = ap.parse_args(argv)
    rows = []
    for name in args.bearings:
        for accel in args.accel:
            rows.append((name, accel, bench(name, accel, not args.no_refine,
                                            scheme=args.scheme, only=args.only,
                                            rows=args.rows)))
            sys.stdout.flush()
    print(table(rows))


if __name__ == "__main__":
    main()
