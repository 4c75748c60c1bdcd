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


# ----------------------------------------------------------------------------------------------
# pressure and shear-rate laws (Barus, Roelands, Cross, Carreau)
# ----------------------------------------------------------------------------------------------
from jbopt.laws import (  # noqa: E402
    BarusPressureFactor,
    CarreauShearThinning,
    CrossShearThinning,
    RoelandsPressureFactor,
)
from jbopt.laws.viscosity import MAX_LOG_FACTOR, ROELANDS_PRESSURE, ROELANDS_VISCOSITY  # noqa: E402

# η₀ with ln(η₀/η_r) = ln η₀ + 9.67 = 5 exactly up to rounding: η₀ = exp(5 − 9.67) = exp(−4.67)
ETA0_R = math.exp(-4.67)   # 0.009372269527006058 Pa·s


def sym_eval(fun, *values):
    """fun(*symbols) evaluated through a CasADi Function (SX), as a flat numpy array."""
    syms = [ca.SX.sym(f"a{i}", np.size(v)) for i, v in enumerate(values)]
    f = ca.Function("f", syms, [fun(*syms)])
    return np.asarray(f(*[np.ravel(np.asarray(v, float)) for v in values])).ravel()


def test_barus_against_hand_values():
    law = BarusPressureFactor(2e-8)
    # α·p = 2e-8 · 5e7 = 1 → e; α·p = 2 → e²; p = 0 → 1
    assert law.factor(5e7) == pytest.approx(2.718281828459045, rel=1e-15)
    assert law.factor(1e8) == pytest.approx(7.38905609893065, rel=1e-15)
    assert law.factor(0.0) == 1.0
    # negative gauge pressure: the exact formula (α·p = −0.2), < 1
    assert law.factor(-1e7) == pytest.approx(math.exp(-0.2), rel=1e-15)
    # α = 0: no pressure dependence at all
    assert np.array_equal(BarusPressureFactor(0.0).factor(np.array([0.0, 1e8, 1e9])), np.ones(3))


def test_roelands_against_hand_values():
    law = RoelandsPressureFactor(0.6)
    assert law.p_r == ROELANDS_PRESSURE == 1.96e8
    assert math.log(law.eta_r) == pytest.approx(-9.67, rel=1e-15)
    # ln(η₀/η_r) = 5; at p = p_r: 5·(2^0.6 − 1) = 5·0.515716566510398 = 2.57858283255199,
    # factor e^2.57858283255199 = 13.178448851119352
    assert law.factor(1.96e8, eta0=ETA0_R) == pytest.approx(13.178448851119352, rel=1e-12)
    # at p = 3·p_r: 5·(4^0.6 − 1) = 5·1.2973967099940698 → factor 656.5399533290445
    assert law.factor(5.88e8, eta0=ETA0_R) == pytest.approx(656.5399533290445, rel=1e-12)
    assert law.factor(0.0, eta0=ETA0_R) == 1.0
    # −p_r < p < 0: the exact formula, factor < 1
    expected = math.exp(5 * (0.5**0.6 - 1))
    assert law.factor(-0.98e8, eta0=ETA0_R) == pytest.approx(expected, rel=1e-12)


def test_roelands_from_alpha_has_the_barus_initial_slope():
    alpha, eta0 = 2e-8, 0.01
    law = RoelandsPressureFactor.from_alpha(alpha, eta0)
    # Z = α·p_r/(ln η₀ + 9.67) = 2e-8·1.96e8/(ln 0.01 + 9.67) = 3.92/5.064829... = 0.77396
    assert law.z == pytest.approx(3.92 / (math.log(0.01) + 9.67), rel=1e-12)
    assert law.alpha(eta0) == pytest.approx(alpha, rel=1e-14)
    # d ln(factor)/dp at p = 0 (CasADi derivative) is α, as for Barus
    p = ca.SX.sym("p")
    for pl in (law, BarusPressureFactor(alpha)):
        slope = ca.Function("s", [p], [ca.jacobian(ca.log(pl.factor(p, eta0=eta0)), p)])
        assert float(slope(0.0)) == pytest.approx(alpha, rel=1e-12)
    # low pressure: the two laws agree to second order (1 MPa: α·p = 0.02)
    assert law.factor(1e6, eta0=eta0) == pytest.approx(BarusPressureFactor(alpha).factor(1e6),
                                                       rel=1e-4)
    # at high pressure Roelands rises more slowly than Barus (Z < 1 in this case)
    assert law.factor(5e8, eta0=eta0) < BarusPressureFactor(alpha).factor(5e8)


def test_roelands_domain():
    law = RoelandsPressureFactor(0.6)
    with pytest.raises(ValueError, match=r"^pressure = -196000000.0 Pa is out of range"):
        law.factor(np.array([0.0, -1.96e8]), eta0=0.01)
    with pytest.raises(ValueError, match="eta0 = None"):
        law.factor(1e7)
    with pytest.raises(ValueError, match=r"^eta0 = 5e-05 Pa·s is out of range"):
        law.factor(1e7, eta0=5e-5)
    # symbolic: finite below −p_r (guard) and for absurd pressures (ln factor ≤ MAX_LOG_FACTOR)
    vals = sym_eval(lambda p: law.factor(p, eta0=0.01), [-4e8, 1e13])
    assert np.all(np.isfinite(vals))
    assert vals[1] == pytest.approx(math.exp(MAX_LOG_FACTOR), rel=1e-12)
    big = sym_eval(lambda p: BarusPressureFactor(2e-8).factor(p), [1e12])
    assert big[0] == pytest.approx(math.exp(MAX_LOG_FACTOR), rel=1e-12)


def test_cross_against_hand_values():
    law = CrossShearThinning(1e-6, 0.5)
    eta0 = 0.01
    # λγ̇ = 1: η₀/(1 + 1) = 0.005; λγ̇ = 4: η₀/(1 + √4) = η₀/3
    assert law.apparent_viscosity(eta0, 1e6) == pytest.approx(0.005, rel=1e-15)
    assert law.apparent_viscosity(eta0, 4e6) == pytest.approx(0.01 / 3, rel=1e-15)
    assert law.apparent_viscosity(eta0, 0.0) == eta0
    # with η_∞ = 0.1·η₀ = 0.001: 0.001 + 0.009/2 = 0.0055
    law_inf = CrossShearThinning(1e-6, 0.5, eta_inf_ratio=0.1)
    assert law_inf.apparent_viscosity(eta0, 1e6) == pytest.approx(0.0055, rel=1e-14)
    # very large shear rate → η_∞: (λγ̇)^m = (1e14)^0.5 = 1e7, η = 0.001 + 0.009/(1 + 1e7)
    assert law_inf.apparent_viscosity(eta0, 1e20) == pytest.approx(0.001 + 0.009 / (1 + 1e7),
                                                                   rel=1e-14)
    assert law_inf.apparent_viscosity(eta0, 1e20) == pytest.approx(0.001, rel=1e-6)
    assert law.apparent_viscosity(eta0, 1e20) == pytest.approx(0.0, abs=1e-9)
    # λ = 0 → Newtonian, exactly
    assert np.array_equal(CrossShearThinning(0.0, 0.8).apparent_viscosity(eta0, [0, 1e6, 1e9]),
                          np.full(3, eta0))


def test_carreau_against_hand_values():
    law = CarreauShearThinning(1e-6, 0.5)
    eta0 = 0.01
    # λγ̇ = 1: η₀·(1 + 1)^(−0.25) = 0.01·0.8408964152537145
    assert law.apparent_viscosity(eta0, 1e6) == pytest.approx(0.008408964152537146, rel=1e-14)
    # λγ̇ = √3: η₀·4^(−0.25) = η₀/√2
    assert law.apparent_viscosity(eta0, math.sqrt(3) * 1e6) == pytest.approx(
        0.01 / math.sqrt(2), rel=1e-14)
    # η_∞ = 0.2·η₀: 0.002 + 0.008/√2 = 0.007656854249492381
    law_inf = CarreauShearThinning(1e-6, 0.5, eta_inf_ratio=0.2)
    assert law_inf.apparent_viscosity(eta0, math.sqrt(3) * 1e6) == pytest.approx(
        0.007656854249492381, rel=1e-14)
    assert law_inf.apparent_viscosity(eta0, 1e20) == pytest.approx(0.002, rel=1e-6)
    # power-law region: η ≈ η₀·(λγ̇)^(n−1) for λγ̇ ≫ 1
    assert law.apparent_viscosity(eta0, 1e10) == pytest.approx(eta0 * 1e4**-0.5, rel=1e-7)
    # n = 1 and λ = 0 → Newtonian, exactly
    g = np.array([0.0, 1e6, 1e9])
    assert np.array_equal(CarreauShearThinning(1e-6, 1.0).apparent_viscosity(eta0, g),
                          np.full(3, eta0))
    assert np.array_equal(CarreauShearThinning(0.0, 0.5).apparent_viscosity(eta0, g),
                          np.full(3, eta0))


def test_shear_laws_smooth_and_finite_at_zero_shear_rate():
    g = ca.SX.sym("g")
    for law in (CrossShearThinning(1e-6, 0.5), CrossShearThinning(1e-6, 1.0),
                CarreauShearThinning(1e-6, 0.5)):
        eta = law.apparent_viscosity(0.01, g)
        f = ca.Function("f", [g], [eta, ca.jacobian(eta, g)])
        value, slope = (float(v) for v in f(0.0))
        assert value == 0.01 and math.isfinite(slope)
        # decreasing in γ̇
        assert float(f(1e5)[1]) < 0 and float(f(1e7)[0]) < float(f(1e5)[0])
    # Carreau is smooth at 0: zero slope there
    eta = CarreauShearThinning(1e-6, 0.5).apparent_viscosity(0.01, g)
    assert float(ca.Function("d", [g], [ca.jacobian(eta, g)])(0.0)) == 0.0
    for law in (CrossShearThinning(1e-6, 0.5), CarreauShearThinning(1e-6, 0.5)):
        with pytest.raises(ValueError, match=r"^shear_rate = -1.0 1/s is out of range"):
            law.apparent_viscosity(0.01, np.array([1.0, -1.0]))


LAWS = [
    BarusPressureFactor(2.2e-8), RoelandsPressureFactor(0.65),
    RoelandsPressureFactor.from_alpha(1.5e-8, 0.02), CrossShearThinning(2e-6, 0.7, 0.05),
    CarreauShearThinning(2e-6, 0.6, 0.1),
]


@pytest.mark.parametrize("law", LAWS, ids=lambda law: type(law).__name__)
@pytest.mark.parametrize("kind", [ca.SX, ca.MX])
def test_casadi_matches_numpy(law, kind):
    x = np.array([0.0, 1e5, 3e6, 2e7, 1.5e8, 4e8])  # pressures (Pa) or shear rates (1/s)
    eta0 = np.array([0.004, 0.01, 0.02, 0.05, 0.1, 0.2])
    if hasattr(law, "factor"):
        numeric = law.factor(x, None, eta0=eta0)
        fun = lambda a, e: law.factor(a, None, eta0=e)  # noqa: E731
    else:
        numeric = law.apparent_viscosity(eta0, x)
        fun = lambda a, e: law.apparent_viscosity(e, a)  # noqa: E731
    a, e = kind.sym("a", len(x)), kind.sym("e", len(x))
    symbolic = np.asarray(ca.Function("f", [a, e], [fun(a, e)])(x, eta0)).ravel()
    assert numeric.shape == x.shape
    assert np.allclose(symbolic, numeric, rtol=1e-14, atol=0)


def test_composed_with_vogel_roelands_and_carreau():
    vogel = VogelViscosity(A, B, C)
    roel, carreau = RoelandsPressureFactor(0.6), CarreauShearThinning(1e-6, 0.5)
    law = ViscosityLaw(vogel, pressure_law=roel, shear_law=carreau)
    T, p, g = 360.0, 1e8, 2e6
    eta0 = A * math.exp(B / (T - C))
    eta_p = eta0 * math.exp((math.log(eta0) + 9.67) * ((1 + p / 1.96e8) ** 0.6 - 1))
    expected = eta_p * (1 + (1e-6 * g) ** 2) ** -0.25
    assert law.viscosity(T, p, g) == pytest.approx(expected, rel=1e-12)
    ts, ps, gs = ca.SX.sym("T"), ca.SX.sym("p"), ca.SX.sym("g")
    f = ca.Function("eta", [ts, ps, gs], [law.viscosity(ts, ps, gs)])  # eta0 symbolic in T
    assert float(f(T, p, g)) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("make, name", [
    (lambda: BarusPressureFactor(-1e-9), "alpha"),
    (lambda: BarusPressureFactor(float("nan")), "alpha"),
    (lambda: BarusPressureFactor(1e-5), "alpha"),        # 1e-5 1/Pa: a unit slip (1/MPa?)
    (lambda: BarusPressureFactor(True), "alpha"),
    (lambda: RoelandsPressureFactor(0.0), "z"),
    (lambda: RoelandsPressureFactor(2.5), "z"),
    (lambda: RoelandsPressureFactor(0.6, p_r=0.0), "p_r"),
    (lambda: RoelandsPressureFactor(0.6, eta_r=-1.0), "eta_r"),
    (lambda: RoelandsPressureFactor.from_alpha(0.0, 0.01), "alpha"),
    (lambda: RoelandsPressureFactor.from_alpha(2e-8, 5e-5), "eta0"),
    (lambda: RoelandsPressureFactor.from_alpha(1e-6, 0.01), "z"),
    (lambda: CrossShearThinning(-1e-6, 0.5), "lambda_"),
    (lambda: CrossShearThinning(1e-6, 0.0), "m"),
    (lambda: CrossShearThinning(1e-6, 1.5), "m"),
    (lambda: CrossShearThinning(1e-6, 0.5, 1.0), "eta_inf_ratio"),
    (lambda: CarreauShearThinning(1e-6, 0.0), "n"),
    (lambda: CarreauShearThinning(1e-6, 1.2), "n"),
    (lambda: CarreauShearThinning(float("inf"), 0.5), "lambda_"),
    (lambda: CarreauShearThinning(1e-6, 0.5, -0.1), "eta_inf_ratio"),
])
def test_new_laws_reject_bad_parameters(make, name):
    with pytest.raises(ValueError, match=rf"^{name} = .* is out of range: expected"):
        make()


def test_new_laws_are_frozen_and_protocol_instances():
    from jbopt.laws.viscosity import PressureViscosityFactor, ShearThinning
    for law in LAWS:
        assert isinstance(law, (PressureViscosityFactor, ShearThinning))
        with pytest.raises(FrozenInstanceError):
            object.__getattribute__(law, "__setattr__")("z", 1.0)
    assert ROELANDS_VISCOSITY == pytest.approx(6.31e-5, rel=1e-3)
