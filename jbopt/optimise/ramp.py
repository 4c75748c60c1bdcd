"""``optimise_ramp``: the ramp of least wear under the drive's limits (docs/optimise.md).

Request (checked before any model is built) → NLP (built once) → best start → Ipopt → verified
by simulate_cycle. The parametrisation and the NLP are described in jbopt.optimise.nlp.
"""
from __future__ import annotations

import time

from jbopt.autogrid import grid_call
from jbopt.model import BearingModel
from jbopt.optimise.chain import plan
from jbopt.optimise.nlp import RampNLP
from jbopt.optimise.request import RampRequest
from jbopt.optimise.results import RampOptimum
from jbopt.optimise.starts import initial_guess
from jbopt.optimise.study import verified
from jbopt.simulator import Simulator


@grid_call
def optimise_ramp(problem, segments: int = 8, grid=None, *, ramp_time=None, torque_limit=None,
                  phase: str = "start-up", objective: str = "wear_volume", accel_bounds=None,
                  samples_per_segment: int = 5, ipopt_options=None, progress: bool = True,
                  initial=None, model: BearingModel | None = None, resimulate: bool = True,
                  fastest: bool = True, friction_energy_weight: float = 0.0,
                  free_durations: bool = False,
                  sensitivity_corrector: str = "auto", verbose: bool = False,
                  wear_depth=None) -> RampOptimum:
    """The ramp of least wear under the drive's limits: ``segments`` pieces of constant drive
    torque T_k per optimised ramp, of equal duration or, with ``free_durations``, of durations
    d_k that are decision variables too (Σ d_k = ramp time; twice the sensitivity directions).

    ``torque_limit`` [N m] (default the problem's drive_torque_limit) bounds the torques,
    0 ≤ T_k ≤ T_max on a start-up (the drive drives) and −T_max ≤ T_k ≤ 0 on a stop (it brakes
    or lets the shaft coast), so the drive torque J·dω/dt + M_f = T_k is within the limit at
    every instant of the trajectory. The ramp ends at top speed (start-up) or standstill
    (stopping) at exactly ``ramp_time`` (default the problem's ramp_up / ramp_down), and
    0 ≤ ω ≤ ω_top at every output sample (``samples_per_segment`` per piece, clustered after the
    knots: no reversal, no overspeed). ``accel_bounds`` (lo, hi) in rad/s² optionally bounds
    dω/dt = (T_k − M_f)/J at the samples. ``phase`` "both" optimises the start-up and the stop
    together (``segments`` each, the problem's ramp times). ``objective`` "wear_volume" (Archard
    volume of the optimised phase) or "max_wear_depth" (its deepest cell);
    ``friction_energy_weight`` w adds w·E_f/E_f,lin (the friction energy of the phase relative to
    the linear ramp's) to the objective.

    Start point: the fastest ramp expressed in this parametrisation (full torque for the
    fastest-ramp time), a constant-torque ramp, the hand-made ramps, and ``initial`` (a previous
    RampOptimum or a pair (torques [N m], durations [s]); a warm start) are evaluated; Ipopt
    starts from the one with the least objective among those that meet the constraints best.
    ``fastest``: simulate the fastest ramp too; ``resimulate``: re-simulate the optimum
    (simulate_cycle, ``resimulated``). ``sensitivity_corrector``: "auto" (IDAS's forward
    sensitivities without the second-order term, 2.6-4.5x faster on the rig's own grid, and the
    exact corrector if IDAS fails with them: the failed attempt costs its time) or "exact" (from
    the start; on coarse grids where the fast one stalls, docs/optimise.md).
    ``progress``: jbopt's own progress lines; ``verbose``: Ipopt's iteration log and CasADi's
    timing table too (off by default: print_level 0, print_time off). If IDAS gives up inside
    the optimiser, one line says where (phase, time, speed) and what to change, instead of
    CasADi's dump of the integrator's inputs.

    ``wear_depth``: the worn shell to optimise on, one depth [m] per cell of ``grid``, flat or
    (Nc, Na) (e.g. ``WearResult.wear_depth[-1]``); default the new shell (or ``model``'s own
    ``shell_wear``: give one or the other). The optimum's verification runs on the same shell.

    Infeasible requests raise ValueError before Ipopt (see :func:`check_feasible`).
    """
    wall0 = time.perf_counter()
    request = RampRequest(
        phase=phase, segments=segments, ramp_time=ramp_time, torque_limit=torque_limit,
        objective=objective, samples_per_segment=samples_per_segment, accel_bounds=accel_bounds,
        friction_energy_weight=friction_energy_weight, free_durations=free_durations,
        ipopt_options=dict(ipopt_options or {}), sensitivity_corrector=sensitivity_corrector)
    T_max, ramps = request.limits(problem)
    if initial is not None:  # shape and value checks before any work
        K = int(segments)
        initial_guess(initial, plan(problem, phase, K, ramps.get(phase)), T_max, K)
    if model is not None and wear_depth is not None:
        raise ValueError("wear_depth: give the worn shell either as wear_depth or as the "
                         "model's shell_wear (BearingModel(..., shell_wear=...)), not both")
    model = model if model is not None else BearingModel(problem, grid, shell_wear=wear_depth)
    say = (lambda *m: print(*m, flush=True)) if progress else (lambda *m: None)
    t_build = time.perf_counter()
    nlp = RampNLP(Simulator.of(model), request, progress=progress, verbose=verbose)
    build_time = time.perf_counter() - t_build
    opt = nlp.solve(initial)
    opt = verified(problem, opt, model, fastest=fastest, resimulate=resimulate, say=say)
    say(f"done in {time.perf_counter() - wall0:.1f} s (chain/NLP build {build_time:.1f} s)")
    return opt
