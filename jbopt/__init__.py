"""jbopt: start–stop cycles, Archard wear and optimal ramps of lubricated journal bearings.

Pipeline (each stage prints itself)::

    load_problem(path)            → Problem        (frozen dataclasses of SI floats)
    BearingModel(problem, grid)   → the CasADi DAE (film + contact + shaft + friction + wear)
    steady_state(problem, speed)  → SteadyState    (Newton; speed "3000 rpm" or rad/s)
    stribeck(problem)             → StribeckCurve  (steady states over speed, lift-offs)
    simulate_cycle(problem)       → CycleResult    (IDAS, one start–stop cycle from rest)
    grow_wear(problem, cycles)    → WearResult     (wear scar over many cycles, in blocks)
    life(problem, limit_depth)    → LifeResult     (cycles to a wear depth per start-up ramp)
    optimise_ramp(problem)        → RampOptimum    (Ipopt over IDAS sensitivities)
    tradeoff(problem, ...)        → TradeOff       (warm-started optimum fronts)

Elastic shell and shaft: jbopt.elastic (compliance operators, the problem's [elasticity]).

``import jbopt`` loads the numerics only; the optimiser's, the studies' and the figures' names
are imported on first use (matplotlib, dask, pint and tqdm with them: benchmarks/bench_startup.py).
"""
# first: a Ctrl-C while the `jbopt` command starts ends it in one line (jbopt.interrupt)
from jbopt import interrupt as _interrupt  # noqa: F401
from jbopt.autogrid import GridWarning, auto_grid, resolve_grid  # noqa: F401
from jbopt.convergence import GridStudy, grid_study, grid_warning  # noqa: F401
from jbopt.cycle import CycleError, Segment, simulate_cycle  # noqa: F401
from jbopt.life import LifeResult, life  # noqa: F401  (jbopt.life is the function)
from jbopt.model import BearingModel  # noqa: F401
from jbopt.problem import Grid, GridRefine, GridRefineAxial, ProblemError  # noqa: F401
from jbopt.problem_io import load_problem  # noqa: F401
from jbopt.results import CycleResult, SteadyState  # noqa: F401
from jbopt.sensitivities import Sensitivities, sensitivities  # noqa: F401
from jbopt.simulator import Simulator  # noqa: F401
from jbopt.steady import steady_state  # noqa: F401
from jbopt.stribeck import StribeckCurve, stribeck  # noqa: F401  (eager: see _LAZY)
from jbopt.wear import grow_wear  # noqa: F401

# (stribeck is eager although light to import anyway: the function shares its module's name, like
# sensitivities, and a lazy name would be shadowed by the submodule once anything imported
# jbopt.stribeck first.)
# Names whose modules pull in matplotlib (the figures) or the optimiser, imported when first asked
# for (PEP 562): `import jbopt` stays free of matplotlib, dask and pint (tests/unit/
# test_house_rules.py), which cost more than the rest of the package; pint is loaded by the first
# problem read (jbopt.units), dask by the first study.
_LAZY = {
    "RampOptimum": "jbopt.optimise", "TradeOff": "jbopt.optimise",
    "compare_ramps": "jbopt.optimise", "hand_made_ramps": "jbopt.optimise",
    "optimise_ramp": "jbopt.optimise", "plot_tradeoff": "jbopt.optimise",
    "tradeoff": "jbopt.optimise",
    "plot_tornado": "jbopt.plots.sensitivities",
    "StudyPlan": "jbopt.studies", "study": "jbopt.studies",
    "FrontResult": "jbopt.fronts", "drive_front": "jbopt.fronts",
}

__all__ = [
    "GridStudy", "grid_study", "grid_warning", "CycleError", "Segment", "simulate_cycle",
    "BearingModel", "ProblemError", "load_problem", "CycleResult", "SteadyState",
    "Sensitivities", "sensitivities", "Simulator", "steady_state", "StribeckCurve", "stribeck",
    "grow_wear", "Grid", "GridRefine", "GridRefineAxial", "GridWarning", "auto_grid",
    "resolve_grid", "life", "LifeResult", *_LAZY,
]


def __getattr__(name):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value  # once imported, an ordinary attribute
        return value
    if name == "__version__":
        from jbopt._version import __version__ as value

        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | {"__version__"})
