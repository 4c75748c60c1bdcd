from jbopt.problem import load_problem, ProblemError  # noqa: F401
