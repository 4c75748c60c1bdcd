from jbopt.problem import load_problem, ProblemError  # noqa: F401
from jbopt.wear_scar import grow_wear  # noqa: F401
from jbopt.optimise import RampOptimum, optimise_ramp  # noqa: F401
