"""Viscosity laws (jbopt.laws.viscosity)."""
from __future__ import annotations

import math
from dataclasses import FrozenInstanceError, dataclass

import casadi as ca
import numpy as np
import pytest

from jbopt.laws import ConstantViscosity, ViscosityLaw, VogelViscosity
from jbopt.laws import _backend as bk

# a VG 46-like oil (illustrative numbers, not a data sheet): a in Pa·s, b and c in K
A, B, C = 5.0e-5, 1000.0, 150.0


def evaluate(law, temperatures, kind=ca.SX):
    t = kind.sym("T", len(temperatures))
    return np.asarray(ca.Function("eta", [t], [law.viscosity(t)])(temperatures)).ravel()


def test_constant_viscosity():
    law = ConstantViscosity(0.04)
    T = np.array([280.0, 330.0, 400.0])
    assert np.array_equal(law.viscosity(T), np.full(3, 0.04))
    assert law.viscosity(300.0) == 0.04
    assert np.array_equal(law.viscosity(T, pressure=1e7, shear_rate=1e5), np.full(3, 0.04))
    for kind in (ca.SX, ca.MX):
        assert np.array_equal(evaluate(law, T, kind), np.full(3, 0.04))
    assert law.viscosity(ca.SX.sym("T", 4)).shape == (4, 1)
    with pytest.raises(FrozenInstanceError):
        law.value = 1.0


@pytest.mark.parametrize("T", [273.15, 313.15, 363.15, 373.15])
def test_vogel_against_formula(T):
    law = VogelViscosity(A, B, C)
    expected = A * math.exp(B / (T - C))     # the documented formula, written out again
    assert law.viscosity(T) == pytest.approx(expected, rel=1e-14)   # rounding only
    assert evaluate(law, [T])[0] == pytest.approx(expected, rel=1e-14)


def test_vogel_decreases_with_temperature_and_vectorises():
    law = VogelViscosity(A, B, C)
    T = np.linspace(280.0, 420.0, 15)
    eta = law.viscosity(T)
    assert eta.shape == T.shape and np.all(np.diff(eta) < 0)
    assert np.allclose(evaluate(law, T, ca.MX), eta, rtol=1e-14)


def test_vogel_from_two_points_reproduces_them():
    eta40, eta100 = 0.040, 0.0060
    law = VogelViscosity.from_two_points(313.15, eta40, 373.15, eta100, c=170.0)
    assert law.viscosity(313.15) == pytest.approx(eta40, rel=1e-13)
    assert law.viscosity(373.15) == pytest.approx(eta100, rel=1e-13)
    assert law.c == 170.0 and law.b > 0


@pytest.mark.parametrize("kwargs, name", [
    (dict(a=0.0), "a"), (dict(a=-1e-4), "a"), (dict(b=-10.0), "b"), (dict(b=float("nan")), "b"),
    (dict(c=-5.0), "c"), (dict(c=float("inf")), "c"),
])
def test_vogel_rejects_bad_parameters(kwargs, name):
    args = dict(a=A, b=B, c=C) | kwargs
    with pytest.raises(ValueError, match=rf"^{name} = "):
        VogelViscosity(**args)


def test_vogel_rejects_temperature_at_or_below_c():
    law = VogelViscosity(A, B, C)
    for T in (C, C - 1.0, np.array([300.0, 120.0])):
        with pytest.raises(ValueError, match=r"temperature = .*T > c = 150"):
            law.viscosity(T)


@pytest.mark.parametrize("value", [0.0, -0.01, float("nan"), "0.04"])
def test_constant_rejects_bad_value(value):
    with pytest.raises(ValueError, match=r"^value = "):
        ConstantViscosity(value)


@pytest.mark.parametrize("args, name", [
    ((300.0, 0.04, 300.0, 0.01, 150.0), "t2"),
    ((140.0, 0.04, 373.0, 0.01, 150.0), "t1"),
    ((313.0, -0.04, 373.0, 0.01, 150.0), "eta1"),
    ((313.0, 0.01, 373.0, 0.04, 150.0), "b"),     # viscosity rising with temperature
])
def test_from_two_points_rejects_bad_data(args, name):
    with pytest.raises(ValueError, match=rf"^{name} = "):
        VogelViscosity.from_two_points(*args)


@dataclass(frozen=True)
class _Barus:
    """Stand-in for the pressure law a later issue adds: exp(α·p)."""

    alpha: float

    def factor(self, pressure, temperature):
        return bk.exp(self.alpha * pressure)


@dataclass(frozen=True)
class _PowerLaw:
    """Stand-in shear-thinning law: η₀/(1 + (λγ̇)^0.5)."""

    time: float

    def apparent_viscosity(self, eta, shear_rate, temperature):
        return eta / (1.0 + bk.sqrt(self.time * shear_rate))


def test_composed_law():
    base = VogelViscosity(A, B, C)
    law = ViscosityLaw(base, pressure_law=_Barus(2e-8), shear_law=_PowerLaw(1e-6))
    T, p, g = 350.0, 5e7, 1e6
    expected = A * math.exp(B / (T - C)) * math.exp(2e-8 * p) / (1.0 + math.sqrt(1e-6 * g))
    assert law.viscosity(T, p, g) == pytest.approx(expected, rel=1e-14)
    # symbolic in all three arguments
    ts, ps, gs = ca.SX.sym("T"), ca.SX.sym("p"), ca.SX.sym("g")
    f = ca.Function("eta", [ts, ps, gs], [law.viscosity(ts, ps, gs)])
    assert float(f(T, p, g)) == pytest.approx(expected, rel=1e-14)
    # temperature-only composition is the temperature law
    assert ViscosityLaw(base).viscosity(T) == base.viscosity(T)
    with pytest.raises(ValueError, match="pressure"):
        law.viscosity(T, shear_rate=g)
    with pytest.raises(ValueError, match="shear_rate"):
        law.viscosity(T, pressure=p)
    with pytest.raises(ValueError, match="pressure_law"):
        ViscosityLaw(base, pressure_law=object())
