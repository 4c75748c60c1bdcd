"""Brent's method for a bracketed root of a scalar function: ``brentq(f, a, b, ...)``.

The same algorithm, step for step and operation for operation, as ``scipy.optimize.brentq``
(Charles Harris's ``brentq.c`` in SciPy: inverse quadratic or secant extrapolation, bisection when
the step would leave the bracket or shrink too slowly). The defaults, the tolerance
``xtol + rtol |x|`` and the errors are SciPy's too, so the roots are SciPy's to the bit
(tests/unit/test_roots.py compares them). The reason for the copy is cost, not function: brentq
is the only part of scipy.optimize that jbopt's cycle path needs. Importing scipy.optimize takes
0.2-0.5 s (its linprog and minimize modules parse their docstrings at import), a tenth of a whole
``jbopt simulate``. Everything else of scipy.optimize (least squares, minimize) stays in SciPy.
"""
from __future__ import annotations

import math
from collections.abc import Callable

__all__ = ["brentq", "XTOL", "RTOL", "MAXITER"]

XTOL = 2e-12  # SciPy's defaults
RTOL = 4 * 2.220446049250313e-16
MAXITER = 100


def brentq(f: Callable[[float], float], a: float, b: float, xtol: float = XTOL,
           rtol: float = RTOL, maxiter: int = MAXITER) -> float:
    """A root of ``f`` in [a, b], where f(a) and f(b) have opposite signs.

    Converged when half the bracket is below ``(xtol + rtol |x|) / 2``. Raises ValueError for
    a bad tolerance, a bracket without a sign change or a NaN value of f, and RuntimeError if
    ``maxiter`` iterations do not converge (as SciPy's brentq with ``disp=True``).
    """
    if xtol <= 0:
        raise ValueError(f"xtol too small ({xtol:g} <= 0)")
    if rtol < RTOL:
        raise ValueError(f"rtol too small ({rtol:g} < {RTOL:g})")
    if maxiter < 0:
        raise ValueError("maxiter must be greater than or equal to 0")
    xpre, xcur = float(a), float(b)
    fpre, fcur = _value(f, xpre), _value(f, xcur)
    if fpre == 0:
        return xpre
    if fcur == 0:
        return xcur
    if math.copysign(1.0, fpre) == math.copysign(1.0, fcur):
        raise ValueError("f(a) and f(b) must have different signs")
    xblk = fblk = spre = scur = 0.0
    for _ in range(maxiter):
        if fpre != 0 and fcur != 0 and math.copysign(1.0, fpre) != math.copysign(1.0, fcur):
            xblk, fblk = xpre, fpre  # the root lies between xcur and xblk
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):  # xcur: the better end
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return xcur
        scur, spre = _step(xpre, xcur, xblk, fpre, fcur, fblk, spre, scur, sbis, delta)
        xpre, fpre = xcur, fcur
        xcur += scur if abs(scur) > delta else (delta if sbis > 0 else -delta)
        fcur = _value(f, xcur)
    raise RuntimeError(f"brentq: failed to converge after {maxiter} iterations, value is {xcur!r}")


def _step(xpre, xcur, xblk, fpre, fcur, fblk, spre, scur, sbis, delta):
    """(this step, the one before) : interpolation if it is short and inside, else bisection."""
    if abs(spre) > delta and abs(fcur) < abs(fpre):
        if xpre == xblk:  # secant
            stry = -fcur * (xcur - xpre) / (fcur - fpre)
        else:  # inverse quadratic extrapolation
            dpre = (fpre - fcur) / (xpre - xcur)
            dblk = (fblk - fcur) / (xblk - xcur)
            stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
        if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):
            return stry, scur
    return sbis, sbis


def _value(f, x: float) -> float:
    v = float(f(x))
    if math.isnan(v):
        raise ValueError(f"the function value at x={x} is NaN; solver cannot continue.")
    return v
