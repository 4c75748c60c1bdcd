"""Optimal start-up and stopping ramps: Ipopt over the IDAS model (docs/optimise.md).

Parametrisation: the *drive torque* is piecewise constant on ``segments`` pieces per ramp (of
equal durations with a knot at the end of the fastest ramp, or free durations). The shaft then
follows its own equation of motion J dω/dt = T_k − M_f (the DAE's torque-driven mode), so the
torque limit |T_k| ≤ T_max is a bound on the decision variables and holds at every instant, and
the time-optimal ramp (full torque until top speed) is inside the feasible set.

Modules: ``request`` (RampRequest: what is asked, checked), ``drive`` (breakaway torque,
feasibility, fastest ramp, hand-made ramps), ``cycles`` (cycles around a ramp), ``chain`` (the
integrator chain), ``starts`` (start points), ``point`` (what a ramp time and a torque limit
change), ``nlp`` (RampNLP: built once, re-solved), ``ramp`` (optimise_ramp), ``study``
(re-simulation, comparison, trade-off), ``results``, ``files`` (save_optimum: optimum.json
by ``jbopt.io``, optimum.png drawn by ``jbopt.plots.optimise``). SI units throughout.
"""
from jbopt.optimise.chain import ramp_chain  # noqa: F401
from jbopt.optimise.cycles import cycle_segments, fastest_cycle_segments  # noqa: F401
from jbopt.optimise.drive import (  # noqa: F401
    FastestRamp,
    InfeasibleRequest,
    available_drive_torque,
    breakaway_torque,
    check_feasible,
    fastest_ramp,
    hand_made_ramps,
    ramp_time_bounds,
    smallest_torque_limit,
)
from jbopt.optimise.files import save_optimum  # noqa: F401
from jbopt.optimise.nlp import ACTIVE_TOL, MIN_DURATION, USABLE, RampNLP  # noqa: F401
from jbopt.optimise.ramp import optimise_ramp  # noqa: F401
from jbopt.optimise.request import OBJECTIVES, PHASES, RampRequest  # noqa: F401
from jbopt.optimise.results import RampOptimum, TradeOff  # noqa: F401
from jbopt.optimise.study import (  # noqa: F401
    OPTIMAL_RAMP_SUFFIX,
    TORQUE_ROUNDOFF,
    GridCheck,
    baseline_cycle,
    check_on_grid,
    compare_ramps,
    optimal_problem,
    resimulate_optimum,
    tradeoff,
)


def __getattr__(name):
    """plot_optimum, plot_tradeoff (jbopt.plots.optimise) on first use (PEP 562): the optimiser
    itself does not import matplotlib."""
    if name in ("plot_optimum", "plot_tradeoff"):
        from jbopt.plots import optimise as plots

        return getattr(plots, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
