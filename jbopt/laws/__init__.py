"""Constitutive laws of the bearing model: Greenwood–Tripp contact, Patir–Cheng flow factors,
viscosity. Every law evaluates on numbers (numpy, elementwise) and on CasADi SX/MX expressions
with the same code (see :mod:`jbopt.laws._backend`); details and choices in docs/laws.md."""
from jbopt.laws.contact import (
    GT_CUTOFF,
    asperity_pressure,
    greenwood_tripp_exact,
    greenwood_tripp_f2,
    greenwood_tripp_f52,
)
from jbopt.laws.flow_factors import (
    TABULATED_GAMMAS,
    SurfacePair,
    expected_gap,
    pressure_flow_factor_x,
    pressure_flow_factor_y,
    shear_flow_factor,
    shear_flow_factor_single,
    shear_stress_factor_f,
    shear_stress_factor_f_over_H,
    shear_stress_factor_fp,
    shear_stress_factor_fs,
    shear_stress_factor_fs_over_H,
)
from jbopt.laws.viscosity import (
    ConstantViscosity,
    ViscosityLaw,
    VogelViscosity,
)

__all__ = [
    "GT_CUTOFF",
    "asperity_pressure",
    "greenwood_tripp_exact",
    "greenwood_tripp_f2",
    "greenwood_tripp_f52",
    "TABULATED_GAMMAS",
    "SurfacePair",
    "expected_gap",
    "pressure_flow_factor_x",
    "pressure_flow_factor_y",
    "shear_flow_factor",
    "shear_flow_factor_single",
    "shear_stress_factor_f",
    "shear_stress_factor_f_over_H",
    "shear_stress_factor_fp",
    "shear_stress_factor_fs",
    "shear_stress_factor_fs_over_H",
    "ConstantViscosity",
    "ViscosityLaw",
    "VogelViscosity",
]
