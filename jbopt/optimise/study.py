"""Verification and studies of optimal ramps, all by simulate_cycle on the optimiser's grid:
the re-simulated optimum, the linear baseline, the comparison with the fastest and hand-made
ramps, and the trade-off of wear against ramp time and torque limit (one NLP, re-solved); and
:func:`check_on_grid`, the optimum against the linear and the fastest ramp on another grid (the
converged one an optimiser's coarse grid stands in for). SI units: s, N m, m³, rad/s.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from jbopt.autogrid import grid_call
from jbopt.cycle import simulate_cycle, with_segments
from jbopt.model import BearingModel
from jbopt.optimise.cycles import (
    cycle_segments,
    cycle_with_ramp,
    fastest_cycle_segments,
    phase_wear,
    start_state,
)
from jbopt.optimise.drive import (
    available_drive_torque,
    breakaway_torque,
    fastest_ramp,
    hand_made_ramps,
    smallest_torque_limit,
)
from jbopt.optimise.messages import SolverMessages, idas_quiet
from jbopt.optimise.nlp import RampNLP
from jbopt.optimise.request import RampRequest
from jbopt.optimise.results import RampOptimum, TradeOff
from jbopt.simulator import Simulator

# J·((T − M_f)/J) + M_f = T up to round-off: relative error of a few ulps of the larger of T and
# M_f, so 1e-9 is far above round-off and far below any physical overshoot
TORQUE_ROUNDOFF = 1e-9


def _own_grid(problem, opt, model):
    """The optimiser's grid for a re-simulation: None (the problem's own, gradings kept) when
    its counts are the problem's, else the uniform (nc, na) it records."""
    if model is not None or tuple(opt.grid) == (problem.grid.circumferential,
                                                problem.grid.axial):
        return None
    return opt.grid


def resimulate_optimum(problem, opt: RampOptimum, model=None, keep=False):
    """simulate_cycle of the optimal cycle, independently of the optimiser's chain: its summary
    with ``phase_wear_volume``, ``relative_difference`` to the optimiser's wear, the peak
    |drive torque| over the optimised ramp(s) (``max_drive_torque_resimulated``, on
    simulate_cycle's own samples) and over the whole cycle, the speed range over the ramp(s) and
    the speed at each ramp's end (and the CycleResult too if ``keep``)."""
    res = simulate_cycle(problem, model=model, segments=opt.segments,
                         grid=_own_grid(problem, opt, model))
    s = dict(res.summary)
    w = phase_wear(s, opt.phase)
    s["phase_wear_volume"] = w
    s["relative_difference"] = float((w - opt.wear_volume) / opt.wear_volume)
    w_rad = res.speed_rpm * np.pi / 30
    sel = np.zeros(res.t.size, bool)
    ends = {}
    for a, b, ph in opt.ramp_windows():
        sel |= (res.t >= a) & (res.t <= b)
        ends[ph] = float(np.interp(b, res.t, w_rad))
    s["max_drive_torque_resimulated"] = float(np.max(np.abs(res.drive_torque[sel])))
    s["max_drive_torque_cycle"] = float(np.max(np.abs(res.drive_torque)))
    s["min_speed_resimulated"] = float(np.min(w_rad[sel]))
    s["max_speed_resimulated"] = float(np.max(w_rad[sel]))
    s["end_speed_resimulated"] = ends
    s.pop("idas", None)
    return (s, res) if keep else s


def verified(problem, opt: RampOptimum, model, fastest=True, resimulate=True,
             say=lambda *m: None) -> RampOptimum:
    """``opt`` with the fastest ramp's wear (simulate_cycle, padded to the ramp time) and the
    re-simulation filled in, and CasADi's messages of both added to its own."""
    extra = {}
    # (idas_quiet: a failed re-simulation's CasADi dump stays off the terminal; the CycleError
    # says where)
    with SolverMessages() as messages, idas_quiet(model):
        if fastest and opt.phase != "both" and np.isfinite(opt.fastest_ramp_time):
            say("fastest ramp: simulate_cycle ...")
            fres = simulate_cycle(problem, model=model, segments=fastest_cycle_segments(
                problem, opt.fastest_ramp_time, opt.torque_limit, opt.phase, opt.ramp_time))
            extra["fastest_ramp_wear_volume"] = phase_wear(fres.summary, opt.phase)
        if resimulate:
            say("re-simulating the optimum with simulate_cycle ...")
            extra["resimulated"], extra["resimulated_cycle"] = resimulate_optimum(
                problem, opt, model=model, keep=True)
    counts = dict(opt.solver_messages)
    for m, k in messages.counts.items():
        counts[m] = counts.get(m, 0) + k
    return replace(opt, **extra, solver_messages=counts)


OPTIMAL_RAMP_SUFFIX = "_optimal_ramp"


def optimal_problem(problem, opt: RampOptimum, torque_limit=None):
    """The problem as optimised, for ``optimal_ramp.toml``: the optimal cycle as
    [[cycle.segments]], the torque limit it was optimised under (default ``opt.torque_limit``)
    and a name of its own, ``<name>_optimal_ramp``, so that simulating it writes
    ``results/<name>_optimal_ramp/`` beside, not over, the original problem's results."""
    T = float(opt.torque_limit if torque_limit is None else torque_limit)
    name = problem.name if problem.name.endswith(OPTIMAL_RAMP_SUFFIX) else (
        problem.name + OPTIMAL_RAMP_SUFFIX)
    p = replace(problem, name=name, cycle=replace(problem.cycle, drive_torque_limit=T))
    return with_segments(p, opt.segments)


def _linear_segments(problem, opt: RampOptimum) -> tuple:
    """The cycle with the linear ramp(s) of the optimised ramps' durations."""
    c, w = problem.cycle, problem.cycle.top_speed
    K = len(opt.durations)
    if opt.phase == "both":
        K //= 2
        dts = np.r_[np.full(K, c.ramp_up / K), np.full(K, c.ramp_down / K)]
        lin = np.r_[np.full(K, w / c.ramp_up), np.full(K, -w / c.ramp_down)]
    else:
        dts = np.full(K, opt.ramp_time / K)
        lin = np.full(K, (w if opt.phase == "start-up" else -w) / opt.ramp_time)
    return cycle_segments(problem, lin, opt.phase, dts)


def baseline_cycle(problem, opt: RampOptimum, model=None):
    """simulate_cycle of the linear ramp(s) of the same duration (for plots)."""
    return simulate_cycle(problem, model=model, segments=_linear_segments(problem, opt),
                          grid=_own_grid(problem, opt, model))


def compare_ramps(problem, opt: RampOptimum, model=None) -> dict:
    """Re-simulated phase wear [m³], peak |drive torque| on the ramp [N m] and whether it keeps
    the torque limit (with a power limit: |T| ≤ P/|ω| at every sample too), of the optimum, the
    fastest ramp and the hand-made ramps of the same duration (all by simulate_cycle, same
    grid): {name: dict(wear, max_drive_torque, feasible)}."""
    if opt.phase == "both":
        raise ValueError("phase = 'both': compare the start-up and the stop separately")
    model = model or BearingModel(problem, opt.grid)
    ramps = dict(hand_made_ramps(problem, opt.ramp_time, opt.torque_limit, opt.phase))
    out = {}
    cycles = {name: cycle_with_ramp(problem, r, opt.phase) for name, r in ramps.items()}
    if np.isfinite(opt.fastest_ramp_time):
        cycles["fastest"] = fastest_cycle_segments(problem, opt.fastest_ramp_time,
                                                   opt.torque_limit, opt.phase, opt.ramp_time)
    t0 = 0.0 if opt.phase == "start-up" else problem.cycle.ramp_up + problem.cycle.hold
    for name, segs in cycles.items():
        with SolverMessages() as messages:
            res = simulate_cycle(problem, model=model, segments=segs)
        sel = (res.t >= t0) & (res.t <= t0 + opt.ramp_time)
        peak = float(np.max(np.abs(res.drive_torque[sel])))
        ok = bool(peak <= opt.torque_limit)
        if problem.cycle.drive_power_limit is not None:  # the curve min(T_max, P/|ω|) decides
            limit = available_drive_torque(problem, res.speed_rpm[sel] * np.pi / 30,
                                           opt.torque_limit)
            ok = bool(np.all(np.abs(res.drive_torque[sel]) <= limit * (1 + TORQUE_ROUNDOFF)))
        out[name] = dict(wear=phase_wear(res.summary, opt.phase), max_drive_torque=peak,
                         feasible=ok, solver_messages=len(messages))
    rs = opt.resimulated or resimulate_optimum(problem, opt, model=model)
    out["optimum"] = dict(wear=rs["phase_wear_volume"],
                          max_drive_torque=rs["max_drive_torque_resimulated"],
                          feasible=bool(rs["max_drive_torque_resimulated"]
                                        <= opt.torque_limit * (1 + TORQUE_ROUNDOFF)))
    return out


def _sweep_points(ramp_times, torque_limits):
    rts = np.asarray(ramp_times, float).ravel()
    tls = np.asarray(torque_limits, float).ravel()
    for name, arr in (("ramp_times", rts), ("torque_limits", tls)):
        if arr.size and not (np.all(np.isfinite(arr)) and np.all(arr > 0)):
            raise ValueError(f"{name} = {arr.tolist()!r}: must be positive and finite")
    if not (rts.size or tls.size):
        raise ValueError("ramp_times, torque_limits: give at least one point to sweep")
    return np.sort(rts), np.sort(tls)


def _sweep(nlp, points, key, fixed, verify, progress):
    """One sweep of ``tradeoff``: re-solves of ``nlp``, each warm-started from the previous
    feasible optimum; infeasible points recorded with their reason."""
    rec = dict(wear=[], lin=[], fast=[], ok=[], status=[], it=[], viol=[], optima=[])
    prev = None
    for val in points:
        try:
            o = verify(nlp.solve(prev, **{key: float(val)}, **fixed))
            rec["status"].append(o.ipopt_status)
            prev = o
        except ValueError as err:
            o = None
            rec["status"].append(f"infeasible: {err}")
        ok = o is not None
        rec["viol"].append(o.constraint_activity["max_constraint_violation"] if ok else np.nan)
        rec["wear"].append(o.wear_volume if ok else np.nan)
        rec["lin"].append(o.baseline_wear_volume if ok else np.nan)
        rec["fast"].append(o.fastest_ramp_wear_volume if ok else np.nan)
        rec["ok"].append(ok)
        rec["it"].append(o.iterations if ok else 0)
        rec["optima"].append(o)
        if progress:
            print(f"{key} = {val:.4g}: {rec['status'][-1][:100]}"
                  + (f", wear {o.wear_volume:.4g} m^3" if ok else ""), flush=True)
    return {k: v if k == "optima" else np.asarray(v) if k != "status" else tuple(v)
            for k, v in rec.items()}


@grid_call
def tradeoff(problem, ramp_times=(), torque_limits=(), *, segments=4, grid=None, ramp_time=None,
             torque_limit=None, phase="start-up", model=None, progress=False, fastest=True,
             resimulate=False, **options):
    """Optimal wear against ramp time (at ``torque_limit``, default the problem's) and against
    torque limit (at ``ramp_time``, default the problem's ramp time of ``phase``): ONE NLP
    (ramp time and torque limit are its parameters) re-solved per point, each sweep in
    increasing order and each solve warm-started from the previous feasible optimum. Infeasible
    points are recorded, not raised. ``fastest``/``resimulate``: per point, simulate the fastest
    ramp / re-simulate the optimum (simulate_cycle); ``options`` are RampRequest's (e.g.
    ipopt_options, samples_per_segment)."""
    wall0 = time.perf_counter()
    if phase not in ("start-up", "stopping"):
        raise ValueError(f"phase = {phase!r}: the trade-off study sweeps one ramp, 'start-up' or "
                         "'stopping'")
    c = problem.cycle
    rts, tls = _sweep_points(ramp_times, torque_limits)
    T_lim = c.drive_torque_limit if torque_limit is None else float(torque_limit)
    T_r = (c.ramp_up if phase == "start-up" else c.ramp_down) if ramp_time is None \
        else float(ramp_time)
    if not (np.isfinite(T_lim) and T_lim > 0):
        raise ValueError(f"torque_limit = {torque_limit!r} N m: must be a positive torque")
    if not (np.isfinite(T_r) and T_r > 0):
        raise ValueError(f"ramp_time = {ramp_time!r} s: must be a positive time")
    request = RampRequest(phase=phase, segments=segments, **options)
    model = model or BearingModel(problem, grid)
    nlp = RampNLP(Simulator.of(model), request)

    def verify(o):
        return verified(problem, o, model, fastest=fastest, resimulate=resimulate)

    a = _sweep(nlp, rts, "ramp_time", {"torque_limit": T_lim}, verify, progress)
    b = _sweep(nlp, tls, "torque_limit", {"ramp_time": T_r}, verify, progress)
    x0, z0 = start_state(model, phase)
    t_min = fastest_ramp(model, T_lim, phase, x0, z0).duration \
        if T_lim > breakaway_torque(problem) or phase == "stopping" else np.inf
    T_min = smallest_torque_limit(model, T_r, phase) if tls.size else np.nan
    return TradeOff(
        phase=phase, segments=int(segments), grid=(model.grid.circumferential, model.grid.axial),
        torque_limit=T_lim, ramp_time=T_r, ramp_times=rts, ramp_time_wear=a["wear"],
        ramp_time_linear_wear=a["lin"], ramp_time_fastest_wear=a["fast"],
        ramp_time_feasible=a["ok"], ramp_time_violation=a["viol"],
        ramp_time_status=a["status"], ramp_time_iterations=a["it"], torque_limits=tls,
        torque_limit_wear=b["wear"], torque_limit_linear_wear=b["lin"],
        torque_limit_fastest_wear=b["fast"], torque_limit_feasible=b["ok"],
        torque_limit_violation=b["viol"], torque_limit_status=b["status"],
        torque_limit_iterations=b["it"], smallest_feasible_ramp_time=float(t_min),
        smallest_feasible_torque_limit=T_min, wall_time=time.perf_counter() - wall0,
        optima=tuple(a["optima"] + b["optima"]))


@dataclass(frozen=True)
class GridCheck:
    """:func:`check_on_grid`'s answer: per ramp (``optimum``, ``linear``, ``fastest``) the phase
    wear [m³], lift-off speed [rpm] (None without a lift-off) and CPU [s] on ``grid``, beside the
    optimiser's own wear on its grid."""

    grid: str
    phase: str
    rows: tuple  # (name, wear, lift_off_rpm, cpu_s, optimiser_grid_wear)

    def wear(self, name) -> float:
        return next(r[1] for r in self.rows if r[0] == name)

    def to_dict(self) -> dict:
        return {"grid": self.grid, "phase": self.phase, "ramps": {
            r[0]: {"wear_volume": r[1], "lift_off_speed_rpm": r[2], "cpu_s": r[3],
                   "wear_volume_on_optimiser_grid": r[4]} for r in self.rows}}

    def __str__(self) -> str:
        lin = self.wear("linear")
        lines = [f"the {self.phase} re-simulated on {self.grid}:",
                 f"  {'':14s} {'wear [m^3]':>11s} {'/ linear':>9s} {'lift-off [rpm]':>15s} "
                 f"{'on the optimiser grid':>22s} {'CPU [s]':>8s}"]
        for name, w, lo, cpu, w0 in self.rows:
            lo_txt = "none" if lo is None else f"{lo:.1f}"
            lines.append(f"  {name:14s} {w:11.4e} {w / lin:9.3f} {lo_txt:>15s} {w0:22.4e} "
                         f"{cpu:8.1f}")
        return "\n".join(lines)


def _phase_only(segments, phase):
    """A start-up's wear needs the start-up segments alone (the ramp and the hold, the leading
    run of the cycle): the rest of the cycle cannot change it. Another phase needs the cycle."""
    if phase != "start-up":
        return tuple(segments)
    n = next((i for i, s in enumerate(segments) if s.phase != "start-up"), len(segments))
    return tuple(segments[:n])


@grid_call
def check_on_grid(problem, opt: RampOptimum, grid, model=None, say=lambda *m: None):
    """The optimum, the linear ramp and the fastest ramp of ``opt`` re-simulated by
    simulate_cycle on ``grid`` (e.g. "auto", the automatic, converged grid): an optimiser's grid is
    coarse (each iteration costs tens of integrations), so what it found is checked where a
    claim can stand. A start-up is simulated through its hold only (the rest of the cycle cannot
    change its wear); the fastest ramp has the optimiser grid's duration (the friction after
    lift-off, where it differs, makes no wear). Returns a :class:`GridCheck`."""
    if opt.phase == "both":
        raise ValueError("phase = 'both': check the start-up and the stop separately")
    model = model or BearingModel(problem)
    cycles = {"optimum": (opt.segments, opt.wear_volume),
              "linear": (_linear_segments(problem, opt), opt.baseline_wear_volume)}
    if np.isfinite(opt.fastest_ramp_time):
        cycles["fastest"] = (fastest_cycle_segments(problem, opt.fastest_ramp_time,
                                                    opt.torque_limit, opt.phase, opt.ramp_time),
                             opt.fastest_ramp_wear_volume)
    rows = []
    for name, (segs, w0) in cycles.items():
        say(f"{name} on {model.grid.circumferential}x{model.grid.axial}: simulate_cycle ...")
        t0 = time.process_time()
        with idas_quiet(model):
            res = simulate_cycle(problem, model=model, segments=_phase_only(segs, opt.phase))
        s = res.summary
        rows.append((name, phase_wear(s, opt.phase),
                     s["lift_off_speed"] if s["lifted_off"] else None,
                     time.process_time() - t0, float(w0)))
    return GridCheck(grid=str(problem.grid), phase=opt.phase, rows=tuple(rows))
