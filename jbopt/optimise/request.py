"""What the ramp optimiser is asked: :class:`RampRequest`, checked when it is made (the
argument, its value and what is accepted), and against a problem by :meth:`RampRequest.limits`
(the analytic feasibility bounds), before any model is built. SI units: s, N m, rad/s².
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from jbopt.optimise.chain import plan
from jbopt.optimise.drive import check_feasible

PHASES = ("start-up", "stopping", "both")
OBJECTIVES = ("wear_volume", "max_wear_depth")
# "auto": the fast forward-sensitivity corrector, and the exact one if IDAS fails with it (the
# failed attempt costs its time); "exact": the exact one from the start
# (jbopt.simulator.Simulator.integrator, jbopt.optimise.nlp.RampNLP._solve)
SENSITIVITY_CORRECTORS = ("auto", "exact")


def _whole(v) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, np.integer, float)) and \
        np.isfinite(v) and int(v) == v and v >= 1


@dataclass(frozen=True)
class RampRequest:
    """What to optimise: ``segments`` torque pieces per ramp of ``phase``, ``objective``, and
    the options of :func:`jbopt.optimise.optimise_ramp`. ``ramp_time`` [s] and ``torque_limit``
    [N m] default (None) to the problem's; :meth:`limits` resolves and checks them against it."""

    phase: str = "start-up"
    segments: int = 8
    ramp_time: float | None = None
    torque_limit: float | None = None
    objective: str = "wear_volume"
    samples_per_segment: int = 5
    accel_bounds: tuple | None = None  # (lower, upper) rad/s² on dω/dt at the samples
    friction_energy_weight: float = 0.0
    free_durations: bool = False
    ipopt_options: dict = field(default_factory=dict)
    sensitivity_corrector: str = "auto"

    def __post_init__(self):
        if self.phase not in PHASES:
            raise ValueError(f"phase = {self.phase!r}: must be one of {', '.join(PHASES)}")
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective = {self.objective!r}: must be one of "
                             f"{', '.join(OBJECTIVES)}")
        if self.sensitivity_corrector not in SENSITIVITY_CORRECTORS:
            raise ValueError(f"sensitivity_corrector = {self.sensitivity_corrector!r}: must be "
                             f"one of {', '.join(SENSITIVITY_CORRECTORS)}")
        if not _whole(self.segments):
            raise ValueError(f"segments = {self.segments!r}: must be a whole number >= 1")
        if not _whole(self.samples_per_segment):
            raise ValueError(f"samples_per_segment = {self.samples_per_segment!r}: must be a "
                             "whole number >= 1")
        wE = self.friction_energy_weight
        if isinstance(wE, bool) or not isinstance(wE, (int, float, np.number)) or \
                not np.isfinite(wE) or wE < 0:
            raise ValueError(f"friction_energy_weight = {wE!r}: must be a finite number >= 0")
        if self.phase == "both" and self.ramp_time is not None:
            raise ValueError("ramp_time: with phase 'both' the problem's ramp_up and ramp_down "
                             "are used; set them in the problem (or optimise the phases "
                             "separately)")
        for name, v, unit in (("ramp_time", self.ramp_time, "s"),
                              ("torque_limit", self.torque_limit, "N m")):
            if v is not None and not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v!r} {unit}: must be positive (> 0 {unit})")
        if self.accel_bounds is not None:
            lo, hi = self.accel
            if not lo < hi:
                raise ValueError(f"accel_bounds = {self.accel_bounds!r}: need lower < upper "
                                 "(rad/s^2)")

    @property
    def accel(self):
        """(lower, upper) acceleration bounds [rad/s²] as floats, or None."""
        if self.accel_bounds is None:
            return None
        try:
            lo, hi = (float(v) for v in self.accel_bounds)
        except (TypeError, ValueError):
            raise ValueError(f"accel_bounds = {self.accel_bounds!r}: expected (lower, upper) in "
                             "rad/s^2") from None
        return lo, hi

    def limits(self, problem, ramp_time=None, torque_limit=None):
        """(torque limit [N m], {phase: ramp time [s]}) for ``problem``, ``ramp_time`` and
        ``torque_limit`` overriding the request's; raises ValueError for an infeasible request
        (analytic bounds, :func:`jbopt.optimise.check_feasible`)."""
        c = problem.cycle
        T_max = float(torque_limit if torque_limit is not None else self.torque_limit
                      if self.torque_limit is not None else c.drive_torque_limit)
        T_r = ramp_time if ramp_time is not None else self.ramp_time
        if self.phase == "both" and ramp_time is not None:
            raise ValueError("ramp_time: with phase 'both' the problem's ramp_up and ramp_down "
                             "are used")
        ramps = plan(problem, self.phase, 1, None if T_r is None else float(T_r)).ramp_times
        for ph, t in ramps.items():
            if not np.isfinite(t) or t <= 0:
                raise ValueError(f"ramp_time = {t!r} s: the {ph} ramp must last a positive time")
            check_feasible(problem, t, T_max, ph)
        if self.accel_bounds is not None:
            lo, hi = self.accel
            w = c.top_speed
            for ph, t in ramps.items():
                if ph == "start-up" and hi < w / t:
                    raise ValueError(
                        f"accel_bounds = {self.accel_bounds!r}: upper bound {hi:.4g} rad/s^2 "
                        f"cannot reach {w:.4g} rad/s in {t:.4g} s; the smallest feasible upper "
                        f"bound is {w / t:.4g} rad/s^2")
                if ph == "stopping" and lo > -w / t:
                    raise ValueError(
                        f"accel_bounds = {self.accel_bounds!r}: lower bound {lo:.4g} rad/s^2 "
                        f"cannot stop from {w:.4g} rad/s in {t:.4g} s; the largest feasible "
                        f"lower bound is {-w / t:.4g} rad/s^2")
        return T_max, ramps
