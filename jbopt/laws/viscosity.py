"""Lubricant viscosity laws η(T, p, γ̇) in Pa·s; temperature T in K, pressure p in Pa (gauge),
shear rate γ̇ in 1/s.

Every law has the method ``viscosity(temperature, pressure=None, shear_rate=None)`` and evaluates
on numbers (numpy, elementwise) and on CasADi SX/MX (elementwise) with the same code. Laws that
depend on temperature only (:class:`ConstantViscosity`, :class:`VogelViscosity`) accept and
ignore pressure and shear rate, so the model calls every law the same way.

Pressure (Barus, Roelands) and shear-rate (Cross, Carreau) dependence are added by composition,
without changing the temperature laws: :class:`ViscosityLaw` multiplies the temperature law by a
``pressure_law.factor(pressure, temperature)`` (= η(T, p)/η(T, 0)) and then passes the result to
``shear_law.apparent_viscosity(eta, shear_rate, temperature)``. No such law exists yet; the
protocols :class:`PressureViscosityFactor` and :class:`ShearThinning` fix their interface.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from jbopt.laws import _backend as bk

__all__ = [
    "TemperatureViscosity",
    "PressureViscosityFactor",
    "ShearThinning",
    "ConstantViscosity",
    "VogelViscosity",
    "ViscosityLaw",
]


@runtime_checkable
class TemperatureViscosity(Protocol):
    def viscosity(self, temperature, pressure=None, shear_rate=None): ...


@runtime_checkable
class PressureViscosityFactor(Protocol):
    """η(T, p)/η(T, 0), dimensionless (e.g. Barus exp(α·p))."""

    def factor(self, pressure, temperature): ...


@runtime_checkable
class ShearThinning(Protocol):
    """Apparent viscosity from the low-shear viscosity η₀ (Pa·s) and the shear rate (1/s)."""

    def apparent_viscosity(self, eta, shear_rate, temperature): ...


def _check(name: str, value, ok: bool, accepted: str) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and ok):
        raise ValueError(f"{name} = {value!r} is out of range: expected a finite value {accepted}")


@dataclass(frozen=True)
class ConstantViscosity:
    """η = value (Pa·s) at every temperature, pressure and shear rate."""

    value: float

    def __post_init__(self):
        _check("value", self.value, isinstance(self.value, (int, float)) and self.value > 0, "> 0 Pa·s")

    def viscosity(self, temperature, pressure=None, shear_rate=None):
        return bk.full_like(temperature, self.value)


@dataclass(frozen=True)
class VogelViscosity:
    """Vogel law η = a·exp(b/(T − c)).

    a: Pa·s (> 0), b: K (> 0: viscosity falls with temperature), c: K (≥ 0, absolute
    temperature scale); valid for T > c. Numeric temperatures ≤ c raise ValueError; symbolic
    ones cannot be checked: there T − c is clamped to ≥ 1 K only to keep the expression finite
    should a solver iterate stray there (the law has no meaning at such temperatures).
    """

    a: float
    b: float
    c: float

    _MIN_DT = 1.0   # K, symbolic guard only

    def __post_init__(self):
        _check("a", self.a, isinstance(self.a, (int, float)) and self.a > 0, "> 0 Pa·s")
        _check("b", self.b, isinstance(self.b, (int, float)) and self.b > 0, "> 0 K")
        _check("c", self.c, isinstance(self.c, (int, float)) and self.c >= 0, "≥ 0 K")

    def viscosity(self, temperature, pressure=None, shear_rate=None):
        if bk.is_casadi(temperature):
            return self.a * bk.exp(self.b / bk.fmax(temperature - self.c, self._MIN_DT))
        t = np.asarray(temperature, dtype=float)
        if not np.all(np.isfinite(t)) or np.any(t <= self.c):
            bad = t[~(np.isfinite(t) & (t > self.c))] if t.ndim else t
            raise ValueError(f"temperature = {np.min(bad)!r} K is out of range of this Vogel law: "
                             f"expected T > c = {self.c} K")
        return self.a * np.exp(self.b / (t - self.c))

    @classmethod
    def from_two_points(cls, t1: float, eta1: float, t2: float, eta2: float, c: float) -> "VogelViscosity":
        """The Vogel law with given c (K) through (T1, η1) and (T2, η2) (K, Pa·s), e.g. the
        kinematic-viscosity data sheet values at 40 °C and 100 °C times density."""
        _check("c", c, c >= 0, "≥ 0 K")
        for name, t in (("t1", t1), ("t2", t2)):
            _check(name, t, t > c, f"> c = {c} K")
        for name, eta in (("eta1", eta1), ("eta2", eta2)):
            _check(name, eta, eta > 0, "> 0 Pa·s")
        if t1 == t2:
            raise ValueError(f"t2 = {t2!r} is out of range: expected a temperature ≠ t1 = {t1!r} K")
        b = math.log(eta1 / eta2) / (1.0 / (t1 - c) - 1.0 / (t2 - c))
        _check("b", b, b > 0, "> 0 K (η must fall with temperature: eta1 > eta2 for t1 < t2)")
        return cls(a=eta1 * math.exp(-b / (t1 - c)), b=b, c=c)


@dataclass(frozen=True)
class ViscosityLaw:
    """η(T, p, γ̇) = shear_law(temperature_law(T)·pressure_law.factor(p, T), γ̇, T).

    pressure_law and shear_law are optional; when one is given, its argument must be passed.
    """

    temperature_law: TemperatureViscosity
    pressure_law: PressureViscosityFactor | None = None
    shear_law: ShearThinning | None = None

    def __post_init__(self):
        for name, value, proto in (
            ("temperature_law", self.temperature_law, TemperatureViscosity),
            ("pressure_law", self.pressure_law, PressureViscosityFactor),
            ("shear_law", self.shear_law, ShearThinning),
        ):
            if value is not None and not isinstance(value, proto):
                raise ValueError(f"{name} = {value!r} is not a {proto.__name__}")
        if self.temperature_law is None:
            raise ValueError("temperature_law = None: a temperature law is required")

    def viscosity(self, temperature, pressure=None, shear_rate=None):
        eta = self.temperature_law.viscosity(temperature)
        if self.pressure_law is not None:
            if pressure is None:
                raise ValueError("pressure = None: this viscosity law depends on pressure")
            eta = eta * self.pressure_law.factor(pressure, temperature)
        if self.shear_law is not None:
            if shear_rate is None:
                raise ValueError("shear_rate = None: this viscosity law depends on shear rate")
            eta = self.shear_law.apparent_viscosity(eta, shear_rate, temperature)
        return eta
