"""jbopt.roots.brentq against scipy.optimize.brentq: the same algorithm, so the same floats.

The port exists to keep scipy.optimize out of the cycle path's imports (jbopt/roots.py). It must
give SciPy's roots bit for bit, or graded grids and rest states would move in their last digits
against the regression goldens. So the comparison is exact equality, over functions of every
shape the method meets: smooth, steep, flat near the root, piecewise, and roots at an end.
"""
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import optimize

from jbopt.roots import brentq

CASES = [
    (lambda x: x * x - 2.0, 0.0, 2.0, {}),
    (lambda x: math.cos(x) - x, 0.0, 1.0, {}),
    (lambda x: math.exp(x) - 1e3, 0.0, 10.0, {}),
    (lambda x: (x - 0.3) ** 3, -1.0, 1.0, {"xtol": 1e-6}),  # flat at the root: bisections
    (lambda x: math.tanh(50 * (x - 0.7)), 0.0, 1.0, {}),  # steep
    (lambda x: x - 1.0 if x > 0.5 else -1.0, 0.0, 2.0, {}),  # piecewise
    (lambda x: math.log(x) - 1.0, 0.5, 10.0, {"xtol": 1e-14}),
    (lambda x: x ** 2 - 1e-10, 0.0, 1.0, {"xtol": 1e-14, "rtol": 1e-14}),
    (lambda x: x, 0.0, 1.0, {}),  # root at an end
    (lambda x: x - 1.0, 0.0, 1.0, {}),
    (lambda x: 1.0 / (x - 0.5) if x != 0.5 else 0.0, 0.0, 2.0, {}),  # a pole, no root
]


@pytest.mark.parametrize("f, a, b, kw", CASES)
def test_same_root_as_scipy(f, a, b, kw):
    assert brentq(f, a, b, **kw) == optimize.brentq(f, a, b, **kw)


@settings(max_examples=200, deadline=None)
@given(c=st.floats(-5, 5), p=st.integers(1, 7), s=st.floats(0.01, 100),
       xtol=st.sampled_from([2e-12, 1e-6, 1e-14]))
def test_same_root_on_random_functions(c, p, s, xtol):
    def f(x):
        return math.copysign(abs(x - c) ** p, x - c) * s + 1e-3 * math.sin(7 * x)

    a, b = -7.0, 7.5
    if (f(a) > 0) == (f(b) > 0):
        return
    assert brentq(f, a, b, xtol=xtol) == optimize.brentq(f, a, b, xtol=xtol)


def test_errors_as_scipy():
    with pytest.raises(ValueError, match="different signs"):
        brentq(lambda x: x * x + 1, -1.0, 1.0)
    with pytest.raises(ValueError, match="NaN"):
        brentq(lambda x: math.nan, -1.0, 1.0)
    with pytest.raises(ValueError, match="xtol"):
        brentq(lambda x: x, -1.0, 1.0, xtol=0.0)
    with pytest.raises(ValueError, match="rtol"):
        brentq(lambda x: x, -1.0, 1.0, rtol=1e-17)
    with pytest.raises(RuntimeError, match="converge"):
        brentq(lambda x: (x - 0.3) ** 3, -1.0, 1.0, maxiter=3)
    with pytest.raises(RuntimeError):
        optimize.brentq(lambda x: (x - 0.3) ** 3, -1.0, 1.0, maxiter=3)


def test_gives_up_where_scipy_does():
    """A triple root to 2e-12: neither converges in 100 iterations; both say so."""
    def f(x):
        return (x - 0.3) ** 3

    with pytest.raises(RuntimeError, match="converge"):
        brentq(f, -1.0, 1.0)
    with pytest.raises(RuntimeError, match="converge"):
        optimize.brentq(f, -1.0, 1.0)
