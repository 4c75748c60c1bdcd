"""Start–stop cycles: speed profiles as segments, integrated with IDAS one segment at a time.

A cycle is a sequence of :class:`Segment`s. Within a segment the acceleration is linear in time
(prescribed-speed mode) or the drive torque is constant (torque-driven mode); each segment is one
call of the same IDAS integrator on the scaled segment time τ ∈ [0, 1] with its duration and
accelerations as parameters, so a different ramp is a different parameter vector, never a new
model. Segments are split into chunks for progress reports and output sampling; the state and the
quadratures are carried across exactly.

A problem file gives the cycle as explicit ``[[cycle.segments]]`` (run as they are; see
:func:`problem_segments` and :func:`with_segments`) or as the trapezoid: ramp_up (0 → top speed,
constant acceleration), hold, ramp_down (top speed → 0), rest (shaft settles on its squeeze
film). "Start-up" wear is the wear before ramp_down begins (segments: of the "start-up" ones),
"stopping" wear the rest.
"""
from __future__ import annotations

import time

import numpy as np

from jbopt import interrupt
from jbopt.autogrid import grid_call
from jbopt.model import BearingModel
from jbopt.profile import Segment  # the one segment type; jbopt.cycle.Segment stays importable
from jbopt.progress import reporter
from jbopt.results import CycleResult
from jbopt.simulator import Simulator, uniform_taus
from jbopt.steady import GAP_RESIDUAL_TOL, rest_equilibrium


class CycleError(RuntimeError):
    """Integration failed; ``partial`` holds the CycleResult computed up to the failure."""

    def __init__(self, message, partial=None):
        super().__init__(message)
        self.partial = partial


def trapezoidal_segments(cycle) -> tuple[Segment, ...]:
    """ramp_up → hold → ramp_down → rest from a problem's [cycle] table."""
    return cycle.trapezoid()


def problem_segments(cycle) -> tuple[Segment, ...]:
    """The Segments a problem's [cycle] table describes: its ``[[cycle.segments]]`` as given, or
    (none given) :func:`trapezoidal_segments`. What :func:`simulate_cycle` runs by default."""
    return cycle.profile()


def with_segments(problem, segments):
    """A copy of ``problem`` whose cycle is ``segments`` (jbopt.profile.Segment), written as
    ``[[cycle.segments]]``: save_problem() of it is a file ``jbopt simulate`` runs as is.
    top_speed and drive_torque_limit are kept; ramp_up ... rest follow from the segments. The
    problem's checks apply (a ProblemError if the profile reverses the shaft, ...)."""
    return problem.with_segments(segments)


def segment_integrator(model: BearingModel, n_out: int):
    """IDAS on τ ∈ [0, 1] with n_out equally spaced outputs (the model's Simulator builds it)."""
    return Simulator.of(model).integrator(uniform_taus(n_out))


def cycle_pieces(seg: Segment) -> list[tuple[float, float, tuple]]:
    """(τ_a, τ_b, output τs) calls of a segment: speed ramps are sampled densely near zero
    speed, where lift-off and touch-down happen; 10 equally spaced outputs per call."""
    taus = uniform_taus(10)
    ramp = seg.accel_start != 0 or seg.accel_end != 0 or seg.torque_driven
    if not ramp:
        return [(0.0, 0.25, taus), (0.25, 1.0, taus)]
    # clustered towards the low-speed end, where lift-off and touch-down happen
    edges = np.array([0, 0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 1.0])
    if seg.accel_start < 0 or (seg.accel_start == 0 and seg.accel_end < 0):
        edges = 1 - edges[::-1]
    return [(a, b, taus) for a, b in zip(edges[:-1], edges[1:])]


def _other_integrator_hint(problem) -> str:
    """Where CasADi's IDAS failed, SUNDIALS' IDAS with KLU may not: it did on the one such
    failure of the robustness study (docs/study.md)."""
    if problem.solver.linear_solver == "klu":
        return ""
    return ('. Another integrator may get through: [solver] linear_solver = "klu" (IDAS with '
            "KLU, pip install 'jbopt[klu]'; docs/speed.md)")


@interrupt.watched
@grid_call
def simulate_cycle(problem, grid=None, *, model: BearingModel | None = None, segments=None,
                   wear_depth=None, progress=False) -> CycleResult:
    """Integrate one start–stop cycle with IDAS from the shaft at rest.

    ``grid=(circumferential, axial)`` overrides the problem's grid; ``segments`` overrides the
    problem's cycle (default :func:`problem_segments`: its [[cycle.segments]], else the
    trapezoid); ``wear_depth`` is the shell wear field (flat, m) of a worn shell (default: the
    model's ``shell_wear``, the new shell unless the model was built worn). ``progress``:
    True (a text bar), a callback of :class:`jbopt.progress.ProgressEvent` or False.
    Returns a :class:`jbopt.results.CycleResult`; on a solver failure raises :class:`CycleError`
    whose ``partial`` holds everything computed up to then.
    """
    cpu0, wall0 = time.process_time(), time.perf_counter()
    sim = Simulator.for_problem(problem, grid, model)
    model = sim.model
    segments = problem_segments(problem.cycle) if segments is None else tuple(segments)
    if not segments:
        raise ValueError("segments: at least one segment is needed")
    L = model.layout
    wear = model.shell_wear if wear_depth is None else np.asarray(wear_depth, float)
    if wear.shape != (model.grid.n_cells,):
        raise ValueError(f"wear_depth: shape {wear.shape}, expected ({model.grid.n_cells},)")
    for taus in {taus for seg in segments for (_, _, taus) in cycle_pieces(seg)}:
        sim.simulation_integrator(taus)  # IDAS setup (symbolic Jacobian) is build
    build_time = time.perf_counter() - wall0
    x, z = rest_equilibrium(model, wear_depth=wear)
    bar = reporter(progress, "cycle", total=sum(s.duration for s in segments), unit="s")

    def on_piece(t, x):
        bar.update(t, f"{x[L.speed] * model.speed_ref * 30 / np.pi:7.1f} rpm")

    try:
        tr = sim.integrate(x, z, segments, pieces=cycle_pieces, wear_depth=wear,
                           on_piece=on_piece if bar is not None else None,
                           drive_power_limit=problem.cycle.drive_power_limit)
    finally:
        if bar is not None:
            bar.close()
    failure = tr.failure
    x = tr.x[-1]
    result = CycleResult.from_trajectory(
        model, np.array(tr.t), np.array(tr.x), np.array(tr.z), np.array(tr.q), np.array(tr.p),
        np.array(tr.phase), np.array(tr.tau), idas_stats=tr.stats,
        cpu_time=time.process_time() - cpu0, build_time=build_time, complete=failure is None,
    )
    if failure is None and result.summary["elastic_gap_residual"] > GAP_RESIDUAL_TOL:
        i = int(np.argmax(np.asarray(result.max_elastic_deformation)))
        raise CycleError(
            f"the local elastic equation did not converge along the cycle (largest residual "
            f"{result.summary['elastic_gap_residual']:.3g} c, limit {GAP_RESIDUAL_TOL:g} c; "
            f"largest deformation at t = {result.t[i]:.6g} s, {result.speed_rpm[i]:.6g} rpm): "
            f"the result is kept in the exception's .partial but is not to be trusted", result)
    if failure is not None:
        interrupt.check(result, result.t[-1], result.speed_rpm[-1])  # Ctrl-C, not IDAS
        t_f, piece, err = failure
        eps = float(np.hypot(*x[L.eccentricity]))
        rpm = float(x[L.speed] * model.speed_ref * 30 / np.pi)
        reason = str(err).splitlines()[-1][:300]
        raise CycleError(
            f"IDAS failed in the segment starting at t = {t_f:.6g} s (speed {rpm:.6g} rpm, "
            f"eccentricity ratio {eps:.4f}, acceleration {piece.accel_start:.6g} rad/s²): "
            f"{reason}. "
            f"The result up to t = {t_f:.6g} s is kept in the exception's .partial"
            + _other_integrator_hint(problem), result)
    return result
