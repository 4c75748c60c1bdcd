"""The results of the ramp optimiser: :class:`RampOptimum` and :class:`TradeOff` (SI units:
s, rad/s, rad/s², N m, J, m³). Both are frozen and built complete; ``to_dict()`` is JSON-ready
(arrays as lists, NaN as None)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from jbopt.io import json_safe

# what an Ipopt status means for the returned ramp, in the printed summary
STATUS_MEANING = {
    "Solve_Succeeded": "converged to a local optimum",
    "Solved_To_Acceptable_Level": "converged to Ipopt's acceptable level",
    "Maximum_Iterations_Exceeded": "stopped at the iteration limit: the best ramp so far, "
                                   "not a converged optimum",
}


@dataclass(frozen=True)
class RampOptimum:
    """The optimal ramp(s) and how they compare (SI units: s, rad/s, rad/s², N m, m³)."""

    phase: str
    objective: str
    accelerations: np.ndarray  # rad/s², mean Δω/Δt of each segment (start-up first for "both")
    times: np.ndarray  # s, knot times of each ramp from its own start (segments + 1 per ramp)
    speed_profile: np.ndarray  # rad/s at the knots
    wear_volume: float  # m³, the optimiser's wear of the optimised phase(s)
    baseline_wear_volume: float  # m³, linear ramp(s) of the same duration (simulate_cycle)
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
    sample_times: np.ndarray  # s, output samples of the optimised pieces (speed constraints)
    drive_torque: np.ndarray  # N m at those samples (= the piece's torque, torque-driven)
    segments: tuple  # jbopt.cycle.Segment of the whole cycle, ready for simulate_cycle
    resimulated: dict = field(default_factory=dict)  # simulate_cycle summary + rel. difference
    history: list = field(default_factory=list, repr=False)  # Ipopt iterates (objective, inf_pr)
    grid: tuple = (0, 0)
    resimulated_cycle: object = field(default=None, repr=False, compare=False)  # CycleResult
    drive_torques: np.ndarray = None  # N m, the decision variables: torque of each piece
    durations: np.ndarray = None  # s, the decision variables: duration of each piece
    speed_samples: np.ndarray = None  # rad/s at sample_times (optimiser's bookkeeping)
    friction_energy: float = np.nan  # J, friction energy of the optimised phase(s)
    baseline_friction_energy: float = np.nan  # J, of the linear ramp(s)
    baseline_max_drive_torque: float = np.nan  # N m, the linear ramp's peak (may exceed the limit)
    start_point: str = ""  # which start point Ipopt was given (see optimise_ramp)
    # CasADi's warnings during the run, {message: count}: IDAS trial steps that met a NaN/Inf
    # and were retried with a smaller step (recovered; kept here, not printed)
    solver_messages: dict = field(default_factory=dict, repr=False)
    parametrisation: str = "piecewise-constant drive torque"  # and how the durations are set
    # IDAS's corrector of the forward sensitivities: "fast" (no second-order term), "exact"
    # (asked for), or "exact (the fast one failed)" (jbopt.optimise.nlp.RampNLP._solve)
    sensitivity_corrector: str = "fast"

    @property
    def pieces_per_ramp(self) -> int:
        """Pieces of each optimised ramp (half the pieces when both ramps are optimised)."""
        return len(self.durations) // (2 if self.phase == "both" else 1)

    def ramp_windows(self) -> list:
        """(start, end, phase) times [s] of the optimised ramp(s) in ``segments``."""
        from jbopt.profile import ramp_windows

        return ramp_windows(self.segments, self.phase, self.pieces_per_ramp)

    @property
    def wear_reduction(self) -> float:
        """1 − wear/baseline (fraction of the linear ramp's wear avoided)."""
        return 1.0 - self.wear_volume / self.baseline_wear_volume

    def to_dict(self) -> dict:
        d = {k: getattr(self, k) for k in self.__dataclass_fields__
             if k not in ("segments", "resimulated_cycle")}
        d["segments"] = [dict(duration=s.duration, accel_start=s.accel_start,
                              accel_end=s.accel_end, drive_torque=s.drive_torque,
                              torque_driven=s.torque_driven, phase=s.phase)
                         for s in self.segments]
        d["wear_reduction"] = self.wear_reduction
        return json_safe(d)

    def __str__(self) -> str:
        rs = self.resimulated or {}
        grid = f"{self.grid[0]} x {self.grid[1]}"
        lines = [
            f"optimal {self.phase} ramp ({len(self.durations)} pieces: {self.parametrisation}; "
            f"objective {self.objective}) on the {grid} film grid",
            f"  Ipopt: {self.ipopt_status} ({STATUS_MEANING.get(self.ipopt_status, 'see Ipopt')})"
            f", {self.iterations} iterations, {self.cpu_time:.1f} s CPU, "
            f"{self.wall_time:.1f} s wall (start: {self.start_point})",
            f"  ramp time {self.ramp_time:.4g} s, torque limit {self.torque_limit:.4g} N m",
            f"  {'':26s}{'wear volume':>14s}",
            f"  {'optimum':26s}{self.wear_volume:14.4g} m^3",
            f"  {'linear ramp (baseline)':26s}{self.baseline_wear_volume:14.4g} m^3"
            f"   ({100 * self.wear_reduction:+.1f} % avoided on {grid}; peak drive torque "
            f"{self.baseline_max_drive_torque:.4g} N m)",
        ]
        if np.isfinite(self.fastest_ramp_wear_volume):
            lines.append(f"  {f'fastest ramp ({self.fastest_ramp_time:.3g} s)':26s}"
                         f"{self.fastest_ramp_wear_volume:14.4g} m^3")
        if rs:
            lines.append(f"  {'re-simulated optimum':26s}"
                         f"{rs.get('phase_wear_volume', np.nan):14.4g}"
                         f" m^3   (rel. difference {rs.get('relative_difference', np.nan):.2e}; "
                         f"max drive torque {rs.get('max_drive_torque_resimulated', np.nan):.6g} "
                         "N m)")
        for label, values in (("drive torques [N m]:", self.drive_torques),
                              ("durations [s]:", self.durations),
                              ("mean accel. [rad/s^2]:", self.accelerations)):
            lines.append(f"  {label:25s}" + " ".join(f"{a:.4g}" for a in values))
        act = self.constraint_activity
        lines.append(f"  active: torque limit on pieces {act.get('torque_limit_active', [])}, "
                     f"top speed at {act.get('top_speed_active_samples', 0)} samples, "
                     f"standstill at {act.get('standstill_active_samples', 0)} samples, "
                     f"shortest duration on pieces {act.get('duration_lower_active', [])}")
        lines.append("  caveat: the wear avoided depends strongly on the film grid (coarse grids "
                     "overstate it, docs/optimise.md); the wear is resolved to ~1e-3 (rtol)")
        return "\n".join(lines)


@dataclass(frozen=True)
class TradeOff:
    """Optimal wear per cycle along two sweeps, by warm-started re-solves (SI units).

    Along ``ramp_times`` the torque limit is ``torque_limit``; along ``torque_limits`` the ramp
    time is ``ramp_time``. Infeasible requests have ``*_feasible`` False, nan wear and the reason
    in ``*_status``; ``smallest_feasible_ramp_time`` (the fastest ramp at ``torque_limit``) and
    ``smallest_feasible_torque_limit`` (whose fastest ramp takes ``ramp_time``) bound them.
    ``*_violation`` is the largest scaled constraint violation of each returned ramp (Ipopt's
    acceptable level is 1e-5), ``*_status`` Ipopt's status."""

    phase: str
    segments: int
    grid: tuple
    torque_limit: float
    ramp_time: float
    ramp_times: np.ndarray
    ramp_time_wear: np.ndarray  # m³, optimum (optimiser's bookkeeping)
    ramp_time_linear_wear: np.ndarray  # m³, linear ramp of that duration
    ramp_time_fastest_wear: np.ndarray  # m³, fastest ramp padded to that duration
    ramp_time_feasible: np.ndarray
    ramp_time_violation: np.ndarray
    ramp_time_status: tuple
    ramp_time_iterations: np.ndarray
    torque_limits: np.ndarray
    torque_limit_wear: np.ndarray
    torque_limit_linear_wear: np.ndarray
    torque_limit_fastest_wear: np.ndarray
    torque_limit_feasible: np.ndarray
    torque_limit_violation: np.ndarray
    torque_limit_status: tuple
    torque_limit_iterations: np.ndarray
    smallest_feasible_ramp_time: float
    smallest_feasible_torque_limit: float
    wall_time: float
    optima: tuple = field(default=(), repr=False, compare=False)  # RampOptimum or None per point

    def to_dict(self) -> dict:
        return json_safe({k: getattr(self, k) for k in self.__dataclass_fields__
                          if k != "optima"})
