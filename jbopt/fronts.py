"""Drive fronts: what each drive buys in wear per start (docs/optimise.md, "Motor sizing").

    front = jbopt.drive_front(problem, torque_limits=[6, 10, 20, 40], power_limits=[500, 1000],
                              ramp_times=[0.25, 0.5, 1, 2], grid="auto", workers=2,
                              out="results/front")

Each point is one start-up simulated on one grid (default the problem's own):

* ``torque T``: the fastest start a drive of torque limit T allows, full torque from rest to top
  speed (under the problem's own power limit, if it has one);
* ``power P``: the fastest start at the problem's torque limit with a power limit P (constant
  torque to the base speed P/T_max, then constant power);
* ``linear t``: the linear ramp to top speed in t seconds, with the drive torque it needs.

Why the fastest start: where the ramp is a lever (the mixed phase nearly quasi-static, a heavy
bearing on thin oil) the least-wear ramp *is* full torque until top speed (jbopt optimise finds
it; docs/optimise.md), so the front of the fastest starts is the optimum's at the cost of one
simulation per point instead of one optimisation. Where the shaft lifts off squeeze-limited (the
test rig) every ramp wears within a few per cent of the optimum and the front shows how little the
drive matters. :func:`jbopt.optimise.tradeoff` optimises per point, which is affordable on coarse
grids only.

Every start is followed by a hold at top speed to a common end time, ``window`` = the longest of
the problem's ramp_up and the ``ramp_times``, plus :data:`TAIL` (a start slower than that is held
for TAIL): the start-up wear (all made before lift-off) and the friction energy of the window are
compared over equal times. ``friction_energy_to_top_speed`` is the friction work of the start
alone. The time to top speed of a fastest start is :func:`jbopt.optimise.fastest_ramp`'s on the
:data:`DURATION_GRID` grid: it depends on the grid only through the friction torque after lift-off,
where the film is thick and coarse grids are exact to well below a per cent; the torque-driven
start then ends within that of top speed and the hold keeps its speed.

On the automatic grid (``grid="auto"``, or a problem without [grid]) the grid is the one for the
fastest start of the front (:func:`jbopt.autogrid.auto_grid` of the problem with the largest torque
limit and the shortest ramp time): one grid for every point, so the points compare.

Cases run in parallel on the Dask machinery of ``jbopt study`` (:mod:`jbopt.studies`), each row
appended to ``front.csv`` as its case ends; a run killed at any moment and restarted on the same
``out`` runs only the points without a row (and more points can be added to it). Units: SI (s, N
m, W, m³, rad/s, J). A value that does not exist is an empty cell with its flag (``lifted_off``,
``status``), never NaN.
"""
from __future__ import annotations

import dataclasses
import hashlib
import math
import os
import socket
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["FRONT_FILE", "FRONT_PLOT", "FRONT_UNITS", "FrontResult", "drive_front", "front_case",
           "front_problem", "fastest_start", "padded_start", "start_up_row"]

FRONT_FILE, FRONT_PLOT, FINGERPRINT_FILE = "front.csv", "front.png", "front.json"
KINDS = ("torque", "power", "linear")
TAIL = 0.05  # s at top speed after the common end time: lift-off is inside every window
DURATION_GRID = (48, 8)  # cells of the fastest start's duration (module docstring)
#: columns of front.csv and their units (SI)
FRONT_UNITS = {
    "kind": "-",                       # torque | power | linear
    "status": "-",
    "torque_limit": "N m",             # the drive's (linear: the problem's, for within_drive)
    "power_limit": "W",                # empty: none
    "ramp_time": "s",                  # time to top speed
    "window": "s",                     # the start and its hold: what wear and energy cover
    "start_up_wear": "m^3",
    "lift_off_speed": "rad/s",         # empty when lifted_off is false
    "lifted_off": "-",
    "peak_drive_torque": "N m",        # of the start (to top speed)
    "peak_drive_power": "W",
    "within_drive": "-",               # peak torque and power within the limits (1e-3)
    "friction_energy_to_top_speed": "J",
    "friction_energy": "J",            # of the whole window
    "cpu_time": "s",                   # of the case (its share of the model build included)
    "wall_time": "s",
    "worker": "-",
}
_TEXT = {"case_id", "kind", "status", "worker"}
_BOOLS = {"lifted_off", "within_drive"}
RPM = math.pi / 30


# ----------------------------------------------------------------------------------------------
# one start (also used by benchmarks/bench_ramps.py)
# ----------------------------------------------------------------------------------------------
def fastest_start(problem, torque_limit, duration_grid=DURATION_GRID) -> tuple:
    """Full torque ``torque_limit`` [N m] from rest to top speed as one torque-driven Segment
    (under the problem's drive_power_limit, if any); its duration from
    :func:`jbopt.optimise.fastest_ramp` on ``duration_grid`` (module docstring)."""
    from jbopt.autogrid import silenced_grid_warnings
    from jbopt.model import BearingModel
    from jbopt.optimise.drive import fastest_ramp
    from jbopt.profile import Segment

    with silenced_grid_warnings():  # a duration, not a wear: the coarse grid is enough
        fr = fastest_ramp(BearingModel(problem.with_grid(*duration_grid)), torque_limit)
    if not math.isfinite(fr.duration):
        raise ValueError(f"torque_limit = {torque_limit:.4g} N m: the drive does not reach top "
                         f"speed {problem.cycle.top_speed / RPM:.6g} rpm (breakaway or friction "
                         "torque at least as large)")
    return (Segment(fr.duration, drive_torque=torque_limit, torque_driven=True),)


def padded_start(ramp, window) -> tuple:
    """The start-up ``ramp`` (Segments) held at top speed until ``window`` [s], or for
    :data:`TAIL` if the ramp is at least that long."""
    from jbopt.profile import Segment

    t = sum(s.duration for s in ramp)
    return (*ramp, Segment(window - t if window - t > TAIL else TAIL, 0.0, phase="start-up"))


def start_up_row(problem, ramp, window, model=None) -> dict:
    """Simulate ``ramp`` padded to ``window`` on the problem's grid (or ``model``); the row's
    physics columns (FRONT_UNITS) of the start."""
    from jbopt.autogrid import silenced_grid_warnings
    from jbopt.cycle import simulate_cycle

    segs = padded_start(ramp, window)
    with silenced_grid_warnings():  # the caller warned once for its grid
        res = simulate_cycle(problem, model=model, segments=segs) if model is not None \
            else simulate_cycle(problem, segments=segs)
    s = res.summary
    t_ramp = sum(seg.duration for seg in ramp)
    sel = res.t <= t_ramp * (1 + 1e-12)
    power = np.abs(res.drive_torque[sel] * res.speed_rpm[sel] * RPM)
    peak_t = float(np.max(np.abs(res.drive_torque[sel])))
    c = problem.cycle
    within = peak_t <= c.drive_torque_limit * (1 + 1e-3) and (
        c.drive_power_limit is None or float(np.max(power)) <= c.drive_power_limit * (1 + 1e-3))
    lifted = bool(s["lifted_off"])
    return dict(ramp_time=t_ramp, window=sum(seg.duration for seg in segs),
                start_up_wear=float(s["wear_volume_start_up"]), lifted_off=lifted,
                lift_off_speed=float(s["lift_off_speed"]) * RPM if lifted else None,
                peak_drive_torque=peak_t, peak_drive_power=float(np.max(power)),
                within_drive=bool(within),
                friction_energy_to_top_speed=float(np.interp(t_ramp, res.t,
                                                             res.friction_energy)),
                friction_energy=float(s["friction_energy"]))


# ----------------------------------------------------------------------------------------------
# the task: one point → one row (runs on a Dask worker)
# ----------------------------------------------------------------------------------------------
def _case_problem(problem, kind, value):
    """(the problem of the point, the start's Segments)."""
    from jbopt.profile import Segment

    c = problem.cycle
    if kind == "linear":
        return problem, (Segment(value, c.top_speed / value, phase="start-up"),)
    if kind == "power":
        p = dataclasses.replace(problem, cycle=dataclasses.replace(c, drive_power_limit=value))
        return p, fastest_start(p, c.drive_torque_limit)
    p = dataclasses.replace(problem, cycle=dataclasses.replace(c, drive_torque_limit=value))
    return p, fastest_start(p, value)


def front_case(problem_doc: dict, kind: str, value: float, window: float) -> dict:
    """One point of the front (module docstring): its row (FRONT_UNITS); a jbopt error is a row
    with ``status = "error: ..."``. The model is built once per worker process and problem."""
    from jbopt.cycle import CycleError
    from jbopt.newton import NewtonError
    from jbopt.problem import ProblemError
    from jbopt.problem_io import problem_from_dict
    from jbopt.steady import EquilibriumError
    from jbopt.studies import _model_for, _one_line

    cpu0, t0 = time.process_time(), time.perf_counter()
    row = {"case_id": case_id(kind, value), "kind": kind}
    try:
        base = problem_from_dict(problem_doc, f"<front: {row['case_id']}>")
        model = _model_for(base, problem_doc, repr(base.grid))
        problem, ramp = _case_problem(base, kind, value)
        c = problem.cycle
        row.update(torque_limit=c.drive_torque_limit, power_limit=c.drive_power_limit)
        row.update(start_up_row(problem, ramp, window, model=model), status="ok")
    except (ProblemError, CycleError, EquilibriumError, NewtonError, ValueError) as err:
        row["status"] = f"error: {_one_line(err)}"
    row["cpu_time"] = time.process_time() - cpu0
    row["wall_time"] = time.perf_counter() - t0
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


def case_id(kind: str, value: float) -> str:
    unit = {"torque": "N m", "power": "W", "linear": "s"}[kind]
    return f"{kind} {value:.6g} {unit}"


# ----------------------------------------------------------------------------------------------
# the result
# ----------------------------------------------------------------------------------------------
def _parse(column, text):
    from jbopt.studies import parse_cell

    return parse_cell(text, column in _TEXT, column in _BOOLS)


@dataclass(frozen=True)
class FrontResult:
    """The points of a drive front: ``rows`` (one dict per point, FRONT_UNITS, None where a
    value does not exist), in the order kind (torque, power, linear) then value; the ``grid``
    (circumferential, axial) cells, the problem's own torque limit and where the files are."""

    problem_name: str
    grid: tuple
    torque_limit: float
    rows: list
    out: Path | None = None

    def of(self, kind: str) -> list:
        """The rows of one kind (``torque``, ``power``, ``linear``)."""
        return [r for r in self.rows if r["kind"] == kind]

    def reference(self) -> dict | None:
        """The row the ratios refer to: the fastest start at the problem's own torque limit if
        the front has it, else its first successful torque row."""
        ok = [r for r in self.of("torque") if r["status"] == "ok"]
        same = [r for r in ok if abs(r["torque_limit"] - self.torque_limit)
                <= 1e-9 * self.torque_limit]
        return (same or ok or [None])[0]

    def __str__(self) -> str:
        ref = self.reference()
        lines = [f"drive front of '{self.problem_name}' ({self.grid[0]} x {self.grid[1]} grid): "
                 "start-up wear per start", f"  {'point':18s} {'to top speed':>12s} "
                 f"{'start-up wear':>13s} {'/ ref':>6s} {'lift-off':>8s} {'peak torque':>11s} "
                 f"{'peak power':>10s} {'friction to top':>15s}",
                 f"  {'':18s} {'[s]':>12s} {'[m^3]':>13s} {'':>6s} {'[rpm]':>8s} "
                 f"{'[N m]':>11s} {'[W]':>10s} {'[J]':>15s}"]
        for r in self.rows:
            if r["status"] != "ok":
                lines.append(f"  {r['case_id']:18s} {r['status']}")
                continue
            rel = "" if ref is None else f"{r['start_up_wear'] / ref['start_up_wear']:.3f}"
            lift = "none" if r["lift_off_speed"] is None else f"{r['lift_off_speed'] / RPM:.1f}"
            flag = "" if r["within_drive"] else "  (beyond the drive)"
            lines.append(
                f"  {r['case_id']:18s} {r['ramp_time']:12.4g} {r['start_up_wear']:13.4e} "
                f"{rel:>6s} {lift:>8s} {r['peak_drive_torque']:11.4g} "
                f"{r['peak_drive_power']:10.4g} {r['friction_energy_to_top_speed']:15.4g}{flag}")
        ok = [r for r in self.of("torque") if r["status"] == "ok"]
        if len(ok) > 1:  # what the drive's torque buys over the front
            gain = ok[-1]["start_up_wear"] / ok[0]["start_up_wear"]
            lines.append(f"  {ok[0]['torque_limit']:g} -> {ok[-1]['torque_limit']:g} N m: "
                         f"start-up wear x{gain:.3f} ({100 * (gain - 1):+.1f} %)")
        if ref is not None:
            lines.append(f"  ref: {ref['case_id']}; each start held at top speed to "
                         f"{ref['window']:.4g} s (wear and the window's friction energy in "
                         f"{FRONT_FILE})")
        return "\n".join(lines)


# ----------------------------------------------------------------------------------------------
# the run
# ----------------------------------------------------------------------------------------------
def _points(torque_limits, power_limits, ramp_times) -> list:
    pts = []
    for kind, name, vals in (("torque", "torque_limits", torque_limits),
                             ("power", "power_limits", power_limits),
                             ("linear", "ramp_times", ramp_times)):
        arr = [float(v) for v in vals]
        bad = [v for v in arr if not (math.isfinite(v) and v > 0)]
        if bad:
            unit = {"torque": "N m", "power": "W", "linear": "s"}[kind]
            raise ValueError(f"{name} = {list(vals)!r}: each must be positive and finite ({unit})")
        pts += [(kind, v) for v in sorted(set(arr))]
    if not pts:
        raise ValueError("torque_limits, power_limits, ramp_times: give at least one point")
    return pts


def _check_drive(problem, points):
    """Refuse, before any simulation, points no drive of the problem can run."""
    c = problem.cycle
    from jbopt.optimise.drive import breakaway_torque

    mu_wr = breakaway_torque(problem)
    for kind, v in points:
        T = v if kind == "torque" else c.drive_torque_limit
        if kind != "linear" and not T > mu_wr:
            raise ValueError(f"{'torque_limits' if kind == 'torque' else 'drive_torque_limit'} "
                             f"= {T:.4g} N m: not above the breakaway torque μWR = {mu_wr:.4g} N m;"
                             " the shaft would not start")


def front_grid_problem(problem, points):
    """The problem whose automatic grid serves every point: its drive's torque limit the largest
    of the front, its ramp_up the shortest ramp time (:func:`jbopt.autogrid.fastest_acceleration`
    reads both)."""
    c = problem.cycle
    T = max([c.drive_torque_limit] + [v for k, v in points if k == "torque"])
    t = min([c.ramp_up] + [v for k, v in points if k == "linear"])
    return dataclasses.replace(problem, cycle=dataclasses.replace(
        c, drive_torque_limit=T, ramp_up=t))


def front_problem(problem, torque_limits=(), power_limits=(), ramp_times=(), grid=None):
    """``problem`` on the grid :func:`drive_front` runs these points on (its automatic grid sized
    for the front's fastest start, module docstring); bad points raise ValueError."""
    points = _points(torque_limits, power_limits, ramp_times)
    _check_drive(problem, points)
    return _on_front_grid(problem, grid, points)


def _on_front_grid(problem, grid, points):
    from jbopt.autogrid import fixed_grid

    # written out: a worker re-deriving an automatic grid would size it for the problem's own
    # drive, not for the front's fastest start
    return fixed_grid(problem, grid, sizing=front_grid_problem(problem, points))


def drive_front(problem, torque_limits=(), power_limits=(), ramp_times=(), grid=None, *,
                workers: int | None = None, out=None, scheduler: str | None = None,
                plots: bool = True, progress: bool = False) -> FrontResult:
    """The start-up wear, lift-off, time to top speed, drive torque and power and friction
    energy of the fastest start under each of ``torque_limits`` [N m], of the fastest start at
    the problem's torque limit under each of ``power_limits`` [W], and of the linear ramp of each
    of ``ramp_times`` [s] (module docstring), on ``grid`` (None: the problem's; "auto", a Grid,
    or (nc, na)), the points in parallel on Dask (``workers`` local processes or the cluster at
    ``scheduler``). ``out`` (default: a temporary directory, removed after) receives front.csv,
    units.json, front.json and front.png; points already in its front.csv are not run again.
    Bad points raise ValueError before any simulation. Scripts using the local cluster need an
    ``if __name__ == "__main__":`` guard."""
    import tempfile

    from jbopt.autogrid import GridWarning, grid_warning
    from jbopt.problem_io import problem_to_dict
    from jbopt.studies import ResultStore, _canonical, check_fingerprint

    points = _points(torque_limits, power_limits, ramp_times)
    _check_drive(problem, points)
    problem = _on_front_grid(problem, grid, points)
    msg = grid_warning(problem)
    if msg is not None:
        warnings.warn(msg, GridWarning, stacklevel=2)
    window = max([problem.cycle.ramp_up] + [v for k, v in points if k == "linear"]) + TAIL
    doc = problem_to_dict(problem)
    with tempfile.TemporaryDirectory(prefix="jbopt-front-") as tmp:
        where = Path(tmp) if out is None else Path(out)
        where.mkdir(parents=True, exist_ok=True)
        check_fingerprint(where / FINGERPRINT_FILE, {
            "problem": hashlib.sha1(_canonical(doc).encode()).hexdigest(), "window": window,
            "duration_grid": list(DURATION_GRID)},
            f"out = {str(where)!r}: holds the front of another problem, grid or window")
        store = ResultStore(where, ["case_id", *FRONT_UNITS], None, name=FRONT_FILE,
                            units=FRONT_UNITS)
        todo = [p for p in points if case_id(*p) not in store.done]
        if todo:
            _run_cases(todo, doc, window, store, workers, scheduler, progress)
        rows = [dict(case_id=case_id(*p), **{c: _parse(c, store.done[case_id(*p)][c])
                                             for c in FRONT_UNITS}) for p in points]
        g = problem.grid
        result = FrontResult(problem.name, (g.circumferential, g.axial),
                             problem.cycle.drive_torque_limit, rows,
                             None if out is None else where)
        if plots and out is not None:
            from jbopt.plots.front import plot_front

            plot_front(result, where / FRONT_PLOT)
    return result


def _run_cases(todo, doc, window, store, workers, scheduler, progress):
    """One Dask task per point, on jbopt study's cluster; each row written as its task ends."""
    from jbopt.studies import run_tasks

    def finished(point, row):
        store.write(row)
        if progress:
            wear = row.get("start_up_wear")
            print(f"front: {row['case_id']}: {row['status']}"
                  + ("" if wear is None else f", start-up wear {wear:.4e} m^3"), flush=True)

    def died(point, err):
        return {"case_id": case_id(*point), "kind": point[0],
                "status": f"error: the worker running this point died ({err})"}

    run_tasks({(kind, value): (front_case, (doc, kind, value, window),
                               f"jbopt-front-{kind}-{value:g}") for kind, value in todo},
              workers, scheduler, finished, died)
