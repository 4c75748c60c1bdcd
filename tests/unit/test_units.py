"""jbopt.units: quantity strings -> SI floats, and back."""
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jbopt.units import DIMENSIONS, QuantityError, format_quantity, parse_quantity

# Tolerances: a unit conversion is one or two float multiplications by a prefix factor, so the
# result is within a few ulp of the exact value; rel=1e-14 is ~50 ulp, far below any physical
# meaning and far above rounding noise. Where the conversion factor is 1 the result is exact.
REL = 1e-14


@pytest.mark.parametrize(
    "text, dimension, expected",
    [
        ("48 mm", "length", 0.048),
        ("24 um", "length", 24e-6),
        ("0.25 um", "length", 0.25e-6),
        ("0.25 µm", "length", 0.25e-6),  # U+00B5 micro sign
        ("0.25 μm", "length", 0.25e-6),  # U+03BC greek mu
        ("3000 rpm", "angular_speed", 3000 * 2 * math.pi / 60),
        ("3000 rev/min", "angular_speed", 3000 * 2 * math.pi / 60),
        ("314.159 rad/s", "angular_speed", 314.159),
        ("10 mPa*s", "viscosity", 0.01),
        ("10 mPa s", "viscosity", 0.01),
        ("10 cP", "viscosity", 0.01),
        ("90 degC", "temperature", 363.15),
        ("-40 degC", "temperature", 233.15),
        ("363.15 K", "temperature", 363.15),
        ("194 degF", "temperature", 363.15),
        ("900 K", "temperature_difference", 900.0),
        ("1.5 GPa", "pressure", 1.5e9),
        ("0.05 MPa", "pressure", 5e4),
        ("53.3 GPa", "pressure", 53.3e9),
        ("2 kN", "force", 2000.0),
        ("180 deg", "angle", math.pi),
        ("0.5 turn", "angle", math.pi),
        ("10 N*m", "torque", 10.0),
        ("850 kg/m^3", "density", 850.0),
        ("5e-3 kg*m^2", "moment_of_inertia", 5e-3),
        ("5e-3 kg m**2", "moment_of_inertia", 5e-3),
        ("2 kg", "mass", 2.0),
        ("0.5 s", "time", 0.5),
        ("500 ms", "time", 0.5),
        ("1 mm/s", "speed", 1e-3),
        (0.02, "dimensionless", 0.02),
        (4, "dimensionless", 4.0),
        ("2 %", "dimensionless", 0.02),
    ],
)
def test_conversions(text, dimension, expected):
    value = parse_quantity(text, dimension, "k")
    assert isinstance(value, float)
    assert value == pytest.approx(expected, rel=REL)


def test_exact_where_factor_is_one():
    # "90 degC" is 90 + 273.15, a single addition: exact in binary to the same rounding as 363.15
    assert parse_quantity("90 degC", "temperature", "k") == 363.15
    assert parse_quantity("3.141592653589793 rad", "angle", "k") == 3.141592653589793


@pytest.mark.parametrize(
    "text, dimension, fragment",
    [
        (24, "length", 'needs a length with a unit, e.g. "24 um"'),
        (24.0, "length", "needs a length"),
        ("24", "length", "needs a length"),
        ("24 s", "length", "[time]"),
        ("10 Pa", "viscosity", "needs a dynamic viscosity"),
        ("3000 Hz", "angular_speed", "Hz is ambiguous"),
        ("3000", "angular_speed", "needs an angular speed"),
        ("3.14", "angle", 'needs an angle with a unit, e.g. "180 deg"'),
        ("1 deg", "dimensionless", "needs a dimensionless number"),
        ("48 mm*rad", "length", "angle unit"),
        ("90 degC", "temperature_difference", "offset scale"),
        ("90 delta_degC", "temperature", "temperature difference"),
        ("3 furlongz", "length", "cannot be read"),
        ("3 m +", "length", "cannot be read"),
        ("m", "length", "has no number"),
        ("", "length", "has no number"),
        ("1e400 m", "length", "finite"),
        (float("nan"), "dimensionless", "finite"),
        (float("inf"), "dimensionless", "finite"),
        (True, "dimensionless", "needs a dimensionless number"),
        (True, "length", "needs a length"),
        ([1, 2], "length", "needs a length"),
    ],
)
def test_rejections_name_key_value_and_expectation(text, dimension, fragment):
    with pytest.raises(QuantityError) as info:
        parse_quantity(text, dimension, "bearing.radial_clearance")
    err = info.value
    assert err.key == "bearing.radial_clearance"
    assert err.value is text or err.value == text
    message = str(err)
    assert message.startswith("bearing.radial_clearance = ")
    assert fragment in message
    if isinstance(text, str):
        assert f'"{text}"' in message


def test_quantity_error_is_value_error():
    assert issubclass(QuantityError, ValueError)


@settings(max_examples=200, deadline=None)
@given(
    x=st.floats(allow_nan=False, allow_infinity=False),
    dimension=st.sampled_from(sorted(DIMENSIONS)),
)
def test_format_parse_round_trip_is_exact(x, dimension):
    # The writer uses repr precision and the SI unit, so the reader must give back the same float
    # bit for bit (no tolerance).
    written = format_quantity(x, dimension)
    assert parse_quantity(written, dimension, "k") == x
