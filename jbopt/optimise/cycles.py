"""Whole cycles around an optimised ramp, as jbopt.cycle.Segment tuples, and where its parts lie.

A cycle is the problem's trapezoid (ramp_up, hold, ramp_down, rest) with the optimised ramp(s)
put in: torque-driven pieces (the optimiser's) or pieces of linear acceleration (hand-made
ramps). Times in s, accelerations in rad/s², torques in N m.
"""
from __future__ import annotations

import numpy as np

from jbopt.profile import Segment
from jbopt.simulator import Simulator, clustered_taus
from jbopt.steady import rest_equilibrium


def trapezoid_parts(cycle):
    """(ramp_up, hold, ramp_down, rest) Segments of the problem's trapezoid
    (jbopt.problem.Cycle.trapezoid); hold and rest None when their time is 0."""
    segs = cycle.trapezoid()
    down = next(s for s in segs if s.phase == "stopping")
    return (segs[0], segs[1] if cycle.hold > 0 else None, down,
            segs[-1] if cycle.rest > 0 else None)


def _joined(*parts) -> tuple:
    """The segments of ``parts`` (Segments, sequences of them, or None) in order."""
    out = []
    for part in parts:
        if part is None:
            continue
        out += [part] if isinstance(part, Segment) else list(part)
    return tuple(out)


def rest_segment(duration):
    """The rest after an optimised stop: drive off (torque-driven, T = 0), so that a residual
    speed left by the stop (within the solver tolerances) is braked by friction instead of being
    held, as a prescribed-speed rest would hold it, sliding on the asperities."""
    return Segment(duration, drive_torque=0.0, torque_driven=True, phase="stopping")


def start_state(model, phase):
    """(x, z) where the optimised part begins: rest, or the end of the hold at top speed."""
    x, z = rest_equilibrium(model)
    if phase != "stopping":
        return np.asarray(x).ravel(), np.asarray(z).ravel()
    sim = Simulator.of(model)
    up, hold, _, _ = trapezoid_parts(model.problem.cycle)
    for seg in _joined(up, hold):
        pv = model.parameters(duration=seg.duration, accel_start=seg.accel_start)
        _, (xf, zf, _) = sim.step(x, z, pv, clustered_taus(10))
        x, z = xf[:, -1], zf[:, -1]
    return np.asarray(x).ravel(), np.asarray(z).ravel()


def cycle_segments(problem, accelerations, phase, dts, drive_torques=None) -> tuple:
    """The whole cycle as Segments: optimised ramp(s), the problem's other parts. With
    ``drive_torques`` [N m] the ramp pieces are torque-driven (the optimiser's profile), else
    pieces of constant acceleration."""
    c = problem.cycle
    acc = list(np.asarray(accelerations, float))
    dts = list(dts)
    tqs = None if drive_torques is None else list(np.asarray(drive_torques, float))

    def piece(i, ph):
        if tqs is None:
            return Segment(dts[i], acc[i], phase=ph)
        return Segment(dts[i], drive_torque=tqs[i], torque_driven=True, phase=ph)

    up, hold, down, rest = trapezoid_parts(c)
    K = len(acc) if phase != "both" else len(acc) // 2
    off = K if phase == "both" else 0
    if phase in ("start-up", "both"):
        up = [piece(i, "start-up") for i in range(K)]
    if phase in ("stopping", "both"):
        down = [piece(off + i, "stopping") for i in range(K)]
        if rest is not None and tqs is not None:
            rest = rest_segment(c.rest)
    return _joined(up, hold, down, rest)


def fastest_cycle_segments(problem, t_fast, torque_limit, phase, ramp_time) -> tuple:
    """The cycle with the ramp replaced by full torque for t_fast and a hold (at top speed or at
    rest) for the rest of the ramp time, so that its phase wear compares at equal duration."""
    c = problem.cycle
    pad = max(ramp_time - t_fast, 0.0)
    up, hold, down, rest = trapezoid_parts(c)
    if phase == "start-up":
        up = Segment(t_fast, drive_torque=torque_limit, torque_driven=True, phase="start-up")
        hold = Segment(pad + c.hold, 0.0, phase="start-up") if pad + c.hold > 0 else None
    else:
        down = Segment(t_fast, drive_torque=-torque_limit, torque_driven=True, phase="stopping")
        rest = Segment(pad + c.rest, 0.0, phase="stopping") if pad + c.rest > 0 else None
    return _joined(up, hold, down, rest)


def cycle_with_ramp(problem, ramp, phase):
    """The problem's cycle with the ``phase`` ramp replaced by ``ramp`` (Segments)."""
    up, hold, down, rest = trapezoid_parts(problem.cycle)
    return _joined(ramp if phase == "start-up" else up, hold,
                   ramp if phase == "stopping" else down, rest)


def phase_wear(summary, phase):
    """The wear [m³] of ``phase`` in a simulate_cycle summary."""
    return float(summary["wear_volume_start_up" if phase == "start-up" else
                         "wear_volume_stopping" if phase == "stopping" else "wear_volume"])
