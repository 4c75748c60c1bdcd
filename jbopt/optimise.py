"""Optimal start-up and stopping ramps: Ipopt over the IDAS model (issue 5, docs/optimise.md).

The decision variables are the accelerations a_k of ``segments`` piecewise-constant pieces of
equal length Δt = ramp_time/segments. Each piece is one call of the same IDAS integrator on the
scaled segment time τ ∈ [0, 1] (the accelerations are integrator *parameters*), chained from the
shaft at rest, so the NLP is built once: a CasADi expression graph u → (wear, drive torques).

Gradients come from IDAS *forward* sensitivities (``ad_weight = 0`` on the chain): there are few
parameters (K accelerations) and many outputs (a drive-torque sample per output time plus the
wear), and the adjoint mode of CasADi's IDAS interface with algebraic states and many output
times is unreliable. The wear is a slack variable s with the equality constraint
wear(u)/wear_ref − s = 0, so each Ipopt iteration integrates the chain once for g and once with
sensitivities for its Jacobian (nothing is integrated for f or ∇f).

Scaling: u_k = a_k / a_lin (a_lin = ω_top/ramp_time, the linear ramp is u = 1), the wear is
divided by the linear ramp's wear, the torques by the torque limit: everything is of order 1.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from jbopt.cycle import Segment, _quiet_stdout, simulate_cycle
from jbopt.model import N_RING, BearingModel
from jbopt.steady import rest_equilibrium

PHASES = ("start-up", "stopping", "both")
OBJECTIVES = ("wear_volume", "max_wear_depth")
ACTIVE_TOL = 1e-3  # a scaled constraint within this of its bound counts as active


@dataclass(frozen=True)
class RampOptimum:
    """The optimal ramp(s) and how they compare (SI units: s, rad/s, rad/s², N m, m³)."""

    phase: str
    objective: str
    accelerations: np.ndarray  # rad/s², one per segment (start-up first for phase "both")
    times: np.ndarray  # s, knot times of each ramp from its own start (segments + 1 per ramp)
    speed_profile: np.ndarray  # rad/s at the knots
    wear_volume: float  # m³, the optimiser's wear of the optimised phase(s)
    baseline_wear_volume: float  # m³, linear ramp(s) of the same duration
    fastest_ramp_wear_volume: float  # m³, full torque until top speed (nan if not computed)
    fastest_ramp_time: float  # s, duration of that fastest ramp (nan if not computed)
    objective_value: float  # m³ or m (max wear depth) of the optimum
    baseline_objective_value: float
    constraint_activity: dict  # which constraints are active at the optimum
    ipopt_status: str
    iterations: int
    cpu_time: float  # s, Ipopt solve (process time)
    wall_time: float  # s
    torque_limit: float
    ramp_time: float
    sample_times: np.ndarray  # s, where the drive torque is constrained
    drive_torque: np.ndarray  # N m at those samples (optimiser's bookkeeping)
    segments: tuple  # jbopt.cycle.Segment of the whole cycle, ready for simulate_cycle
    resimulated: dict = field(default_factory=dict)  # simulate_cycle summary + rel. difference
    history: list = field(default_factory=list, repr=False)  # Ipopt iterates (objective, inf_pr)
    grid: tuple = (0, 0)
    resimulated_cycle: object = field(default=None, repr=False, compare=False)  # CycleResult

    @property
    def wear_reduction(self) -> float:
        """1 − wear/baseline (fraction of the linear ramp's wear avoided)."""
        return 1.0 - self.wear_volume / self.baseline_wear_volume

    def to_dict(self) -> dict:
        def conv(v):
            if isinstance(v, np.ndarray):
                return [conv(x) for x in v.tolist()]
            if isinstance(v, float) and not np.isfinite(v):
                return None
            if isinstance(v, dict):
                return {k: conv(x) for k, x in v.items()}
            if isinstance(v, (list, tuple)):
                return [conv(x) for x in v]
            if isinstance(v, (np.floating, np.integer, np.bool_)):
                return v.item()
            return v

        d = {k: getattr(self, k) for k in self.__dataclass_fields__
             if k not in ("segments", "resimulated_cycle")}
        d["segments"] = [dict(duration=s.duration, accel_start=s.accel_start,
                              accel_end=s.accel_end, drive_torque=s.drive_torque,
                              torque_driven=s.torque_driven, phase=s.phase)
                         for s in self.segments]
        d["wear_reduction"] = self.wear_reduction
        return conv(d)

    def __str__(self) -> str:
        rs = self.resimulated or {}
        lines = [
            f"optimal {self.phase} ramp ({len(self.accelerations)} segments, objective "
            f"{self.objective}) on {self.grid[0]} x {self.grid[1]}",
            f"  Ipopt: {self.ipopt_status}, {self.iterations} iterations, "
            f"{self.cpu_time:.1f} s CPU, {self.wall_time:.1f} s wall",
            f"  ramp time {self.ramp_time:.4g} s, torque limit {self.torque_limit:.4g} N m",
            f"  {'':26s}{'wear volume':>14s}",
            f"  {'optimum':26s}{self.wear_volume:14.4g} m^3",
            f"  {'linear ramp (baseline)':26s}{self.baseline_wear_volume:14.4g} m^3"
            f"   ({100 * self.wear_reduction:+.1f} % avoided)",
        ]
        if np.isfinite(self.fastest_ramp_wear_volume):
            lines.append(f"  {f'fastest ramp ({self.fastest_ramp_time:.3g} s)':26s}"
                         f"{self.fastest_ramp_wear_volume:14.4g} m^3")
        if rs:
            lines.append(f"  {'re-simulated optimum':26s}{rs.get('phase_wear_volume', np.nan):14.4g}"
                         f" m^3   (rel. difference {rs.get('relative_difference', np.nan):.2e})")
        lines.append("  accelerations [rad/s^2]: "
                     + " ".join(f"{a:.4g}" for a in self.accelerations))
        act = self.constraint_activity
        lines.append(f"  active: torque limit at {act.get('torque_limit_active_samples', 0)} "
                     f"samples (max drive torque {act.get('max_drive_torque', np.nan):.4g} N m), "
                     f"acceleration bounds {act.get('accel_lower_active', [])} lower / "
                     f"{act.get('accel_upper_active', [])} upper")
        return "\n".join(lines)


# ----------------------------------------------------------------------------------------------
# limits and feasibility (before any Ipopt)
# ----------------------------------------------------------------------------------------------
def breakaway_torque(problem) -> float:
    """μ·W·R [N m]: the Coulomb friction of the shaft resting on its asperities."""
    return problem.contact.boundary_friction * problem.shaft.load * problem.bearing.diameter / 2


def check_feasible(problem, ramp_time: float, torque_limit: float, phase: str = "start-up"):
    """Raise ValueError for requests no ramp can satisfy; cheap, analytic bounds only.

    * start-up: the drive must overcome breakaway, T_max > μWR (the shaft rests on its asperities
      with Coulomb friction μWR; at or below it no acceleration is possible).
    * ramp time: J dω/dt = T − M_f ≤ T_max (M_f ≥ 0 while turning forward), so ω_top needs
      t ≥ J·ω_top/T_max, a rigorous bound. While the asperities still carry the load the friction
      is ≈ μWR, which makes J·ω_top/(T_max − μWR) the time of the fastest ramp if the shaft never
      lifted off; lift-off lowers the friction, so the true minimum lies between the two (the
      fastest-ramp simulation in optimise_ramp finds it).
    """
    J, w = problem.shaft.polar_inertia, problem.cycle.top_speed
    mu_wr = breakaway_torque(problem)
    if not np.isfinite(torque_limit) or torque_limit <= 0:
        raise ValueError(f"torque_limit = {torque_limit!r} N m: must be a positive torque")
    if not np.isfinite(ramp_time) or ramp_time <= 0:
        raise ValueError(f"ramp_time = {ramp_time!r} s: must be a positive time")
    if phase in ("start-up", "both") and torque_limit <= mu_wr:
        need = mu_wr + J * w / ramp_time
        raise ValueError(
            f"torque_limit = {torque_limit:.4g} N m: below the breakaway torque mu*W*R = "
            f"{mu_wr:.4g} N m (boundary_friction {problem.contact.boundary_friction:g} x load "
            f"{problem.shaft.load:g} N x radius {problem.bearing.diameter / 2:g} m): the shaft "
            f"cannot start. The smallest feasible limit is above {mu_wr:.4g} N m; a ramp to "
            f"{w:.4g} rad/s in {ramp_time:.4g} s needs about mu*W*R + J*omega/t = {need:.4g} N m")
    t_rig = J * w / torque_limit
    if ramp_time < t_rig:
        est = J * w / (torque_limit - mu_wr) if torque_limit > mu_wr else np.inf
        raise ValueError(
            f"ramp_time = {ramp_time:.4g} s: too short for torque_limit = {torque_limit:.4g} N m; "
            f"reaching {w:.4g} rad/s needs at least J*omega/T_max = {t_rig:.4g} s (J = {J:g} "
            f"kg m^2), about J*omega/(T_max - mu*W*R) = {est:.4g} s while in contact")


# ----------------------------------------------------------------------------------------------
# the chain of integrators
# ----------------------------------------------------------------------------------------------
def _taus(n_out: int) -> np.ndarray:
    """Output times τ_i = (i/n)² of a segment: clustered after the knot, where the acceleration
    jumps and (first segment) the breakaway friction peaks, so the torque path constraint sees
    the transient (equally spaced samples missed a 2.4 % overshoot at breakaway, measured)."""
    return (np.arange(1, n_out + 1) / n_out) ** 2


def _integrator(model: BearingModel, n_out: int):
    """IDAS on τ ∈ [0, 1] with outputs at _taus(n_out); the cycle's settings (cached)."""
    key = ("optimise-idas", n_out)
    if key not in model._cache:
        s = model.problem.solver
        opts = {"abstol": s.atol, "reltol": s.rtol, "linear_solver": s.linear_solver,
                "max_num_steps": 200000, "calc_ic": False, "max_order": 5,
                "suppress_algebraic": True}
        tgrid = list(_taus(n_out))
        with _quiet_stdout():
            model._cache[key] = ca.integrator("optimise_segment", "idas", model.dae, 0.0,
                                              tgrid, opts)
    return model._cache[key]


def _friction(model, z):
    """M_f [N m] from the algebraic states (the last ring-group total of the torque sum)."""
    i = N_RING * (model.sum_groups - 1) + 2
    return z[i, :] * model.load_ref * model.radius


@dataclass
class _Plan:
    """What is integrated: blocks of ('opt', k, dt, phase) or ('fixed', Segment)."""

    blocks: list
    n_opt: int
    w_start: float  # ω at the start of the first optimised block (0 or ω_top)


def _plan(problem, phase, K, ramp_time):
    c = problem.cycle
    blocks, k = [], 0
    if phase in ("start-up", "both"):
        T = ramp_time if phase == "start-up" or ramp_time else c.ramp_up
        for _ in range(K):
            blocks.append(("opt", k, T / K, "start-up"))
            k += 1
        if c.hold > 0:
            blocks.append(("fixed", Segment(c.hold, 0.0, phase="start-up")))
    if phase in ("stopping", "both"):
        T = ramp_time if phase == "stopping" else c.ramp_down
        for _ in range(K):
            blocks.append(("opt", k, T / K, "stopping"))
            k += 1
    return _Plan(blocks, k, c.top_speed if phase == "stopping" else 0.0)


def _start_state(model, phase):
    """(x, z) where the optimised part begins: rest, or the end of the hold at top speed."""
    x, z = rest_equilibrium(model)
    if phase != "stopping":
        return np.asarray(x).ravel(), np.asarray(z).ravel()
    c = model.problem.cycle
    F = _integrator(model, 10)
    for seg in (Segment(c.ramp_up, c.top_speed / c.ramp_up), Segment(c.hold, 0.0)) if c.hold > 0 \
            else (Segment(c.ramp_up, c.top_speed / c.ramp_up),):
        pv = model.parameters(duration=seg.duration, accel_start=seg.accel_start)
        with _quiet_stdout():
            r = F(x0=x, z0=z, p=pv)
        x, z = r["xf"][:, -1], r["zf"][:, -1]
    return np.asarray(x).ravel(), np.asarray(z).ravel()


def _build_chain(model, plan, x0, z0, n, a_ref, objective):
    """MX graph u → (wear [m³], max-depth field [m], drive torques [N m], sample times)."""
    L, J = model.layout, model.problem.shaft.polar_inertia
    u = ca.MX.sym("u", plan.n_opt)
    a = u * a_ref
    F = _integrator(model, n)
    Ff = _integrator(model, 4)
    x, z = ca.DM(x0), ca.DM(z0)
    wear = 0
    depth = 0
    torques, t_samples, t = [], [], 0.0
    mf_prev = _friction(model, z)
    iq = L.q_index("wear_volume")
    for blk in plan.blocks:
        if blk[0] == "opt":
            _, k, dt, _phase = blk
            pv = ca.DM(model.parameters(duration=dt))
            i0, i1 = L.p_index("accel_start"), L.p_index("accel_end")
            p = ca.vertcat(pv[:i0], a[k], a[k], pv[i1 + 1:])
            r = F(x0=x, z0=z, p=p)
            mf = _friction(model, r["zf"])
            # drive torque on both sides of every knot and at every output sample
            torques += [J * a[k] + mf_prev, (J * a[k] + mf).T]
            t_samples += [t] + list(t + dt * _taus(n))
            t += dt
        else:
            seg = blk[1]
            p = ca.DM(model.parameters(duration=seg.duration, accel_start=seg.accel_start))
            r = Ff(x0=x, z0=z, p=p)
            mf = _friction(model, r["zf"])
            t += seg.duration
        wear = wear + r["qf"][iq, -1]
        if objective == "max_wear_depth":
            depth = depth + r["qf"][L.wear_depth_q, -1]
        x, z = r["xf"][:, -1], r["zf"][:, -1]
        mf_prev = mf[-1]
    tq = ca.vertcat(*torques)
    outs = [wear, depth if objective == "max_wear_depth" else ca.MX(0), tq]
    f = ca.Function("ramp_chain", [u], outs, ["u"], ["wear", "depth", "torque"],
                    {"ad_weight": 0, "ad_weight_sp": 0})
    return f, np.array(t_samples)


def ramp_chain(model, segments, phase="start-up", ramp_time=None, samples_per_segment=5,
               objective="wear_volume"):
    """The chain optimise_ramp differentiates: (Function u → wear [m³], wear-depth field [m]
    (zero unless objective "max_wear_depth"), drive torques [N m]; a_ref [rad/s²] with a = u·a_ref;
    sample times [s]). For tests and studies (gradients: ``ca.jacobian`` of its outputs)."""
    c = model.problem.cycle
    T = (c.ramp_up if phase != "stopping" else c.ramp_down) if ramp_time is None else ramp_time
    plan = _plan(model.problem, phase, int(segments), None if phase == "both" else T)
    a_ref = np.array([c.top_speed / (blk[2] * segments) for blk in plan.blocks if blk[0] == "opt"])
    x0, z0 = _start_state(model, phase)
    f, ts = _build_chain(model, plan, x0, z0, int(samples_per_segment), a_ref, objective)
    return f, a_ref, ts


# ----------------------------------------------------------------------------------------------
# fastest ramp
# ----------------------------------------------------------------------------------------------
def fastest_ramp(model, torque_limit, phase="start-up", x0=None, z0=None, n=80):
    """Duration [s] of full drive torque until top speed (start-up) or full braking torque until
    standstill (stopping), from rest or (x0, z0): at every instant it maximises |dω/dt| for
    J dω/dt = T − M_f with |T| ≤ T_max, the time-optimal ramp. Interpolated on n samples."""
    c, J = model.problem.cycle, model.problem.shaft.polar_inertia
    L = model.layout
    w_top = c.top_speed
    up = phase == "start-up"
    if x0 is None:
        x0, z0 = rest_equilibrium(model)
    mu_wr = breakaway_torque(model.problem)
    T_guess = 1.5 * J * w_top / max(torque_limit - (mu_wr if up else -0.0), 1e-9 * torque_limit)
    F = _integrator(model, n)
    for _ in range(6):
        pv = model.parameters(duration=T_guess, drive_torque=torque_limit if up else -torque_limit,
                              torque_driven=True)
        with _quiet_stdout():
            r = F(x0=x0, z0=z0, p=pv)
        w = np.asarray(r["xf"])[L.speed, :] * model.speed_ref
        tt = T_guess * _taus(n)
        hit = np.flatnonzero(w >= w_top) if up else np.flatnonzero(w <= 0)
        if hit.size:
            break
        T_guess *= 2
    else:
        return np.nan
    i = hit[0]
    w_prev = (0.0 if up else w_top) if i == 0 else w[i - 1]
    t_prev = 0.0 if i == 0 else tt[i - 1]
    target = w_top if up else 0.0
    return float(t_prev + (tt[i] - t_prev) * (target - w_prev) / (w[i] - w_prev))


def fastest_cycle_segments(problem, t_fast, torque_limit, phase, ramp_time) -> tuple:
    """The cycle with the ramp replaced by full torque for t_fast and a hold (at top speed or at
    rest) for the rest of the ramp time, so that its phase wear compares at equal duration."""
    c = problem.cycle
    pad = max(ramp_time - t_fast, 0.0)
    if phase == "start-up":
        segs = [Segment(t_fast, drive_torque=torque_limit, torque_driven=True, phase="start-up")]
        if pad + c.hold > 0:
            segs.append(Segment(pad + c.hold, 0.0, phase="start-up"))
        segs.append(Segment(c.ramp_down, -c.top_speed / c.ramp_down, phase="stopping"))
    else:
        segs = [Segment(c.ramp_up, c.top_speed / c.ramp_up, phase="start-up")]
        if c.hold > 0:
            segs.append(Segment(c.hold, 0.0, phase="start-up"))
        segs.append(Segment(t_fast, drive_torque=-torque_limit, torque_driven=True,
                            phase="stopping"))
    if phase == "stopping" and pad + c.rest > 0:
        segs.append(Segment(pad + c.rest, 0.0, phase="stopping"))
    elif phase == "start-up" and c.rest > 0:
        segs.append(Segment(c.rest, 0.0, phase="stopping"))
    return tuple(segs)


# ----------------------------------------------------------------------------------------------
# the optimisation
# ----------------------------------------------------------------------------------------------
def optimise_ramp(problem, segments: int = 8, grid=None, *, ramp_time=None, torque_limit=None,
                  phase: str = "start-up", objective: str = "wear_volume", accel_bounds=None,
                  samples_per_segment: int = 5, ipopt_options=None, progress: bool = True,
                  initial=None, model: BearingModel | None = None, resimulate: bool = True,
                  fastest: bool = True) -> RampOptimum:
    """The piecewise-constant acceleration ramp of least wear under the drive's limits.

    ``segments`` pieces of equal length on the ramp (``ramp_time``, default the problem's
    ramp_up / ramp_down); ``torque_limit`` [N m] (default the problem's drive_torque_limit) bounds
    the drive torque J·a + M_f at every output sample (``samples_per_segment`` per piece, plus
    both sides of every knot); ``accel_bounds`` (lo, hi) in rad/s² (default: [0, T_max/J] for a
    start-up, [−T_max/J, 0] for a stop); the speed is ≥ 0 at every knot and the ramp ends at top
    speed (start-up) or standstill (stopping). ``phase`` "both" optimises the start-up and the stop
    together (``segments`` each, their own ramp times from the problem). ``objective`` is
    "wear_volume" (Archard volume of the optimised phase) or "max_wear_depth" (its deepest cell).
    ``initial``: scaled start point u (a/a_lin), e.g. a previous optimum (warm start).

    Infeasible requests raise ValueError before Ipopt (see :func:`check_feasible`).
    """
    wall0 = time.perf_counter()
    if phase not in PHASES:
        raise ValueError(f"phase = {phase!r}: must be one of {', '.join(PHASES)}")
    if objective not in OBJECTIVES:
        raise ValueError(f"objective = {objective!r}: must be one of {', '.join(OBJECTIVES)}")
    if int(segments) != segments or segments < 1:
        raise ValueError(f"segments = {segments!r}: must be a whole number >= 1")
    if int(samples_per_segment) != samples_per_segment or samples_per_segment < 1:
        raise ValueError(f"samples_per_segment = {samples_per_segment!r}: must be >= 1")
    K, n = int(segments), int(samples_per_segment)
    c = problem.cycle
    J, w_top = problem.shaft.polar_inertia, c.top_speed
    T_max = c.drive_torque_limit if torque_limit is None else float(torque_limit)
    if phase == "both" and ramp_time is not None:
        raise ValueError("ramp_time: with phase 'both' the problem's ramp_up and ramp_down are "
                         "used; set them in the problem (or optimise the phases separately)")
    T_ramp = (c.ramp_up if phase != "stopping" else c.ramp_down) if ramp_time is None \
        else float(ramp_time)
    ramps = {"start-up": c.ramp_up if phase == "both" else T_ramp,
             "stopping": c.ramp_down if phase == "both" else T_ramp}
    for ph in (("start-up", "stopping") if phase == "both" else (phase,)):
        if ramps[ph] <= 0:
            raise ValueError(f"ramp_time = {ramps[ph]!r} s: the {ph} ramp must last > 0 s")
        check_feasible(problem, ramps[ph], T_max, ph)
    a_max = T_max / J
    if accel_bounds is None:
        bounds = {"start-up": (0.0, a_max), "stopping": (-a_max, 0.0)}
    else:
        lo, hi = (float(v) for v in accel_bounds)
        if not lo < hi:
            raise ValueError(f"accel_bounds = {accel_bounds!r}: need lower < upper (rad/s^2)")
        bounds = {"start-up": (lo, hi), "stopping": (lo, hi)}
    for ph in (("start-up", "stopping") if phase == "both" else (phase,)):
        lo, hi = bounds[ph]
        need = w_top / ramps[ph]
        if ph == "start-up" and hi < need:
            raise ValueError(f"accel_bounds = {accel_bounds!r}: upper bound {hi:.4g} rad/s^2 "
                             f"cannot reach {w_top:.4g} rad/s in {ramps[ph]:.4g} s; the "
                             f"smallest feasible upper bound is {need:.4g} rad/s^2")
        if ph == "stopping" and lo > -need:
            raise ValueError(f"accel_bounds = {accel_bounds!r}: lower bound {lo:.4g} rad/s^2 "
                             f"cannot stop from {w_top:.4g} rad/s in {ramps[ph]:.4g} s; the "
                             f"largest feasible lower bound is {-need:.4g} rad/s^2")

    if model is None:
        model = BearingModel(problem, grid)
    out = sys.stdout if progress else None
    say = (lambda *m: print(*m, file=out, flush=True)) if progress else (lambda *m: None)

    # the plan: ramps and their scaled variables
    c_up = _plan(problem, phase, K, T_ramp if phase != "both" else None)
    plan = c_up
    a_lin = np.array([(w_top if blk[3] == "start-up" else -w_top) / (blk[2] * K)
                      for blk in plan.blocks if blk[0] == "opt"])
    a_ref = np.abs(a_lin)
    x0, z0 = _start_state(model, phase)

    # fastest ramp (full torque) from the same start: the real minimum ramp time
    t_fast, w_fast = np.nan, np.nan
    if fastest and phase != "both":
        say(f"fastest ramp (full {T_max:.4g} N m) ...")
        t_fast = fastest_ramp(model, T_max, phase, x0, z0)
        if np.isfinite(t_fast) and T_ramp < t_fast * (1 - 1e-3):
            raise ValueError(
                f"ramp_time = {T_ramp:.4g} s: too short for torque_limit = {T_max:.4g} N m; "
                f"the fastest {phase} ramp (full torque throughout) takes {t_fast:.4g} s, the "
                f"smallest feasible ramp time (piecewise-constant ramps need a little more)")

    t_build = time.perf_counter()
    chain, t_samples = _build_chain(model, plan, x0, z0, n, a_ref, objective)
    # baseline: the linear ramp(s), the same chain at u = ±1
    u_lin = a_lin / a_ref
    with _quiet_stdout():
        base = chain(u_lin)
    base_wear = float(base[0])
    base_depth = float(np.max(np.asarray(base[1]))) if objective == "max_wear_depth" else np.nan
    base_obj = base_wear if objective == "wear_volume" else base_depth
    if not base_obj > 0:
        raise ValueError(f"objective {objective}: the linear ramp wears nothing ({base_obj!r}); "
                         "nothing to optimise (smooth surfaces or archard_coefficient = 0?)")
    say(f"linear ramp: wear {base_wear:.4g} m^3")

    # NLP: x = [u; s], f = s, g = [objective slack(s); ramp end; speed at knots; torques]
    u = ca.MX.sym("u", plan.n_opt)
    s = ca.MX.sym("s")
    wear, depth, tq = chain(u)
    opt_blocks = [blk for blk in plan.blocks if blk[0] == "opt"]
    dts = np.array([blk[2] for blk in opt_blocks])
    g, lbg, ubg, names = [], [], [], []
    if objective == "wear_volume":
        g.append(wear / base_wear - s)
        lbg.append([0.0])
        ubg.append([0.0])
        names += ["objective"]
    else:
        nc = model.grid.n_cells
        g.append(depth / base_depth - s)
        lbg.append(np.full(nc, -np.inf))
        ubg.append(np.zeros(nc))
        names += ["objective"] * nc
    # speeds at the knots (linear in u): ω_k = ω_start + Σ a_j Δt_j within each ramp
    for ph in ("start-up", "stopping"):
        idx = [i for i, blk in enumerate(opt_blocks) if blk[3] == ph]
        if not idx:
            continue
        w0 = 0.0 if ph == "start-up" else w_top
        wk = w0 + ca.cumsum(u[idx] * a_ref[idx] * dts[idx])
        g.append((wk[-1] - (w_top if ph == "start-up" else 0.0)) / w_top)
        lbg.append([0.0])
        ubg.append([0.0])
        names += [f"{ph} end speed"]
        if len(idx) > 1:
            g.append(wk[:-1] / w_top)
            lbg.append(np.zeros(len(idx) - 1))
            ubg.append(np.full(len(idx) - 1, np.inf))
            names += [f"{ph} speed >= 0"] * (len(idx) - 1)
    g.append(tq / T_max)
    lbg.append(np.full(tq.numel(), -1.0))
    ubg.append(np.full(tq.numel(), 1.0))
    names += ["torque"] * tq.numel()
    G = ca.vertcat(*g)
    lbg, ubg = np.concatenate([np.ravel(v) for v in lbg]), np.concatenate([np.ravel(v) for v in ubg])
    lbu = np.array([bounds[blk[3]][0] for blk in opt_blocks]) / a_ref
    ubu = np.array([bounds[blk[3]][1] for blk in opt_blocks]) / a_ref
    opts = {"ipopt.hessian_approximation": "limited-memory", "ipopt.tol": 1e-6,
            "ipopt.acceptable_tol": 1e-4, "ipopt.acceptable_iter": 3, "ipopt.max_iter": 60,
            "ipopt.print_level": 5 if progress else 0, "print_time": bool(progress),
            "ipopt.sb": "yes", "ipopt.nlp_scaling_method": "none"}
    for k_, v in (ipopt_options or {}).items():
        opts[k_ if k_.startswith("ipopt.") or k_ in ("print_time",) else f"ipopt.{k_}"] = v
    history = []

    solver = ca.nlpsol("ramp", "ipopt", {"x": ca.vertcat(u, s), "f": s, "g": G}, opts)
    build_time = time.perf_counter() - t_build
    if initial is None:
        u0 = np.clip(u_lin, lbu, ubu)
    else:
        u0 = np.clip(np.asarray(initial, float).ravel(), lbu, ubu)
        if u0.size != plan.n_opt:
            raise ValueError(f"initial: {u0.size} values, expected {plan.n_opt} (scaled "
                             "accelerations a/a_lin, one per segment)")
    s0 = 1.0
    say(f"Ipopt: {plan.n_opt} accelerations, {G.numel()} constraints "
        f"({tq.numel()} drive-torque samples), forward IDAS sensitivities")
    cpu1, wall1 = time.process_time(), time.perf_counter()
    sol = solver(x0=np.r_[u0, s0], lbx=np.r_[lbu, -np.inf], ubx=np.r_[ubu, np.inf],
                 lbg=lbg, ubg=ubg)
    cpu_solve, wall_solve = time.process_time() - cpu1, time.perf_counter() - wall1
    st = solver.stats()
    status = st.get("return_status", "unknown")
    iters = int(st.get("iter_count", -1))
    hist = st.get("iterations", {}) or {}
    if hist:
        history = [dict(objective=float(o), inf_pr=float(p)) for o, p in
                   zip(hist.get("obj", []), hist.get("inf_pr", []))]
    uopt = np.asarray(sol["x"]).ravel()[: plan.n_opt]
    gopt = np.asarray(sol["g"]).ravel()
    if status in ("Infeasible_Problem_Detected", "Restoration_Failed") and \
            np.max(np.maximum(gopt - ubg, lbg - gopt)) > 1e-4:
        raise ValueError(
            f"torque_limit = {T_max:.4g} N m with ramp_time = {T_ramp:.4g} s and {K} "
            f"piecewise-constant segments: Ipopt found no feasible ramp ({status}); the fastest "
            f"ramp under this limit takes {t_fast:.4g} s: lengthen the ramp, raise the limit or "
            "use more segments")
    with _quiet_stdout():
        wear_o, depth_o, tq_o = (np.asarray(v) for v in chain(uopt))
    wear_opt = float(wear_o.ravel()[0])
    obj_opt = wear_opt if objective == "wear_volume" else float(depth_o.max())
    accel = uopt * a_ref
    torque = tq_o.ravel()

    # activity
    tq_scaled = torque / T_max
    act_t = np.flatnonzero(np.abs(tq_scaled) >= 1 - ACTIVE_TOL)
    activity = {
        "torque_limit_active_samples": int(act_t.size),
        "torque_limit_active_times": t_samples[act_t].tolist(),
        "max_drive_torque": float(torque.max()),
        "min_drive_torque": float(torque.min()),
        "accel_lower_active": np.flatnonzero(uopt - lbu <= ACTIVE_TOL * np.maximum(1, abs(lbu))).tolist(),
        "accel_upper_active": np.flatnonzero(ubu - uopt <= ACTIVE_TOL * np.maximum(1, abs(ubu))).tolist(),
        "multipliers_torque": np.asarray(sol["lam_g"]).ravel()[-tq.numel():].tolist(),
    }
    # knots and speeds per ramp
    times, speeds = [], []
    for ph in ("start-up", "stopping"):
        idx = [i for i, blk in enumerate(opt_blocks) if blk[3] == ph]
        if idx:
            times.append(np.r_[0, np.cumsum(dts[idx])])
            w0 = 0.0 if ph == "start-up" else w_top
            speeds.append(w0 + np.r_[0, np.cumsum(accel[idx] * dts[idx])])
    times, speeds = np.concatenate(times), np.concatenate(speeds)
    segs = cycle_segments(problem, accel, phase, dts)
    result = RampOptimum(
        phase=phase, objective=objective, accelerations=accel, times=times,
        speed_profile=speeds, wear_volume=wear_opt, baseline_wear_volume=base_wear,
        fastest_ramp_wear_volume=w_fast, fastest_ramp_time=t_fast, objective_value=obj_opt,
        baseline_objective_value=base_obj, constraint_activity=activity, ipopt_status=status,
        iterations=iters, cpu_time=cpu_solve, wall_time=wall_solve, torque_limit=T_max,
        ramp_time=T_ramp, sample_times=t_samples, drive_torque=torque, segments=segs,
        history=history, grid=(model.grid.circumferential, model.grid.axial))
    if fastest and np.isfinite(t_fast):
        say("fastest ramp: simulate_cycle ...")
        fres = simulate_cycle(problem, model=model, segments=fastest_cycle_segments(
            problem, t_fast, T_max, phase, T_ramp))
        key = "wear_volume_start_up" if phase == "start-up" else "wear_volume_stopping"
        object.__setattr__(result, "fastest_ramp_wear_volume", float(fres.summary[key]))
    if resimulate:
        say("re-simulating the optimum with simulate_cycle ...")
        resim, cyc = resimulate_optimum(problem, result, model=model, keep=True)
        object.__setattr__(result, "resimulated", resim)
        object.__setattr__(result, "resimulated_cycle", cyc)
    say(f"done in {time.perf_counter() - wall0:.1f} s (model/NLP build {build_time:.1f} s)")
    return result


def cycle_segments(problem, accelerations, phase, dts) -> tuple:
    """The whole cycle as Segments: optimised ramp(s), the problem's other parts."""
    c = problem.cycle
    acc = list(np.asarray(accelerations, float))
    dts = list(dts)
    segs = []
    if phase in ("start-up", "both"):
        K = len(acc) if phase == "start-up" else len(acc) // 2
        segs += [Segment(dts[i], acc[i], phase="start-up") for i in range(K)]
        acc, dts = acc[K:], dts[K:]
    else:
        segs.append(Segment(c.ramp_up, c.top_speed / c.ramp_up, phase="start-up"))
    if c.hold > 0:
        segs.append(Segment(c.hold, 0.0, phase="start-up"))
    if phase in ("stopping", "both"):
        segs += [Segment(dt, a, phase="stopping") for dt, a in zip(dts, acc)]
    else:
        segs.append(Segment(c.ramp_down, -c.top_speed / c.ramp_down, phase="stopping"))
    if c.rest > 0:
        segs.append(Segment(c.rest, 0.0, phase="stopping"))
    return tuple(segs)


def resimulate_optimum(problem, opt: RampOptimum, model=None, keep=False):
    """simulate_cycle of the optimal cycle, independently of the optimiser's chain: its summary
    with ``phase_wear_volume`` and ``relative_difference`` to the optimiser's wear (and the
    CycleResult too if ``keep``)."""
    res = simulate_cycle(problem, model=model, segments=opt.segments,
                         grid=None if model is not None else opt.grid)
    s = dict(res.summary)
    if opt.phase == "start-up":
        w = s["wear_volume_start_up"]
    elif opt.phase == "stopping":
        w = s["wear_volume_stopping"]
    else:
        w = s["wear_volume"]
    s["phase_wear_volume"] = float(w)
    s["relative_difference"] = float((w - opt.wear_volume) / opt.wear_volume)
    s["max_drive_torque_resimulated"] = float(np.max(np.abs(res.drive_torque)))
    s.pop("idas", None)
    return (s, res) if keep else s


def baseline_cycle(problem, opt: RampOptimum, model=None):
    """simulate_cycle of the linear ramp(s) of the same duration (for plots)."""
    c, w = problem.cycle, problem.cycle.top_speed
    K = len(opt.accelerations)
    if opt.phase == "both":
        K //= 2
        dts = np.r_[np.full(K, c.ramp_up / K), np.full(K, c.ramp_down / K)]
        lin = np.r_[np.full(K, w / c.ramp_up), np.full(K, -w / c.ramp_down)]
    else:
        dts = np.full(K, opt.ramp_time / K)
        lin = np.full(K, (w if opt.phase == "start-up" else -w) / opt.ramp_time)
    return simulate_cycle(problem, model=model, segments=cycle_segments(problem, lin, opt.phase, dts),
                          grid=None if model is not None else opt.grid)


def save_optimum(opt: RampOptimum, out, baseline=None, plots=True) -> list:
    """optimum.json (and, with plots, optimum.png) in ``out``; returns the file paths."""
    import json
    from pathlib import Path

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "optimum.json"]
    paths[0].write_text(json.dumps(opt.to_dict(), indent=2) + "\n")
    if plots and opt.resimulated_cycle is not None:
        paths.append(plot_optimum(opt, baseline, out / "optimum.png"))
    return paths


def plot_optimum(opt: RampOptimum, baseline=None, path=None):
    """Speed, acceleration, drive torque against its limit, wear rate and cumulative wear over
    time: the re-simulated optimum against the linear ramp (``baseline`` CycleResult)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 7.5), layout="constrained")
    ax = fig.subplots(2, 3).ravel()
    cyc = opt.resimulated_cycle
    series = [("optimum", cyc, "C0")] + ([("linear ramp", baseline, "C1")] if baseline else [])
    if opt.phase == "stopping":
        t0 = opt.segments[0].duration + (opt.segments[1].duration
                                         if opt.segments[1].accel_start == 0 else 0)
        t_end = t0 + opt.ramp_time * 1.3
    else:
        t0, t_end = 0.0, opt.ramp_time * 1.3 if opt.phase == "start-up" else cyc.t[-1]
    for name, r, col in series:
        sel = (r.t >= t0) & (r.t <= t_end)
        t = r.t[sel]
        ax[0].plot(t, r.speed_rpm[sel], col, label=name)
        ax[1].plot(t, r.acceleration[sel], col, label=name)
        ax[2].plot(t, r.drive_torque[sel], col, label=name)
        rate = np.gradient(r.wear_volume, r.t)
        ax[3].plot(t, rate[sel], col, label=name)
        ax[4].plot(t, r.wear_volume[sel] - np.interp(t0, r.t, r.wear_volume), col, label=name)
        ax[5].plot(t, r.asperity_load_share[sel], col, label=name)
    ax[2].plot(opt.sample_times + t0, opt.drive_torque, "k.", ms=3, label="optimiser samples")
    for lim in (opt.torque_limit, -opt.torque_limit):
        ax[2].axhline(lim, color="r", ls="--", lw=1)
    titles = ["speed [rpm]", "acceleration [rad/s²]", "drive torque J·a + M_f [N m] (limit --)",
              "wear rate [m³/s]", "wear volume [m³]", "asperity load share [-]"]
    for a, ti in zip(ax, titles):
        a.set_title(ti, fontsize=10)
        a.set_xlabel("t [s]")
        a.grid(alpha=0.3)
    ax[0].legend(fontsize=8)
    ax[2].legend(fontsize=8)
    fig.suptitle(f"optimal {opt.phase} ramp, {len(opt.accelerations)} segments: wear "
                 f"{opt.wear_volume:.3g} m³ vs linear {opt.baseline_wear_volume:.3g} m³ "
                 f"({100 * opt.wear_reduction:.1f} % less)", fontsize=11)
    if path is not None:
        fig.savefig(path, dpi=110)
        return path
    return fig


def wear_of_profile(problem, accelerations, phase="start-up", ramp_time=None, model=None,
                    grid=None) -> float:
    """Wear of the optimised phase for a hand-made piecewise-constant profile (simulate_cycle)."""
    c = problem.cycle
    acc = np.asarray(accelerations, float)
    T = (c.ramp_up if phase == "start-up" else c.ramp_down) if ramp_time is None else ramp_time
    dts = np.full(acc.size, T / acc.size)
    res = simulate_cycle(problem, grid, model=model, segments=cycle_segments(problem, acc, phase, dts))
    return float(res.summary["wear_volume_start_up" if phase == "start-up" else
                             "wear_volume_stopping" if phase == "stopping" else "wear_volume"])
