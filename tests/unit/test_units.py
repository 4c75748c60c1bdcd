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


# -- conversions remembered between runs (jbopt/units.py, module docstring) ----------------------
@pytest.fixture
def unit_cache(tmp_path, monkeypatch):
    """A cache of its own, empty; the cache state of the session is restored afterwards."""
    from jbopt import units

    monkeypatch.setenv("JBOPT_CACHE_DIR", str(tmp_path / "cache"))
    units.forget_cache()
    yield tmp_path / "cache"
    units.forget_cache()


CACHEABLE = ["48 mm", "0.25 µm", "0.25 μm", "3000 rpm", "3000 rev/min", "10 mPa*s", "10 mPa s",
             "10 cP", "90 degC", "-40 degC", "194 degF", "1.5 GPa", "2 kN", "180 deg",
             "850 kg/m^3", "5e-3 kg*m^2", "5e-3 kg m**2", "500 ms", "1 mm/s", "2 %", "2e-8 1/Pa",
             "1.5 kW", "+7.25e+2 um"]


def _dimension_of(text):
    for name, dim in DIMENSIONS.items():
        try:
            parse_quantity(text, name, "k")
            return name
        except QuantityError:
            continue
    raise AssertionError(text)


@pytest.mark.parametrize("text", CACHEABLE)
def test_a_remembered_unit_gives_pints_float_to_the_bit(text, unit_cache):
    """The first read goes through pint and stores the unit; the second is read from the cache,
    by the stored scale and offset. Both must be the same float (==, not approx): problem files
    written with repr and read back must stay bit-exact, and goldens were made through pint."""
    from jbopt import units

    dimension = _dimension_of(text)
    first = parse_quantity(text, dimension, "k")  # through pint
    units.forget_cache()
    split = units._number_and_unit(text)
    assert split is not None and units._from_cache(split, dimension) is not None, text
    again = parse_quantity(text, dimension, "k")
    assert again == first and isinstance(again, float)
    for number in ("0", "-3.5", "1e-300", "123456789.123"):  # other numbers in the same unit
        other = f"{number} {split[1]}"
        units.forget_cache()
        cached = parse_quantity(other, dimension, "k")
        with_pint = units._to_si(units._registry().parse_expression(other),
                                 DIMENSIONS[dimension], "k", other)
        assert cached == with_pint, other


@pytest.mark.parametrize("text, dimension", [
    ("3000 Hz", "angular_speed"), ("90 degC", "temperature_difference"),
    ("10 mPa*s", "length"), ("180 deg", "length"), ("2 foobars", "length"),
])
def test_a_refused_quantity_is_never_remembered(text, dimension, unit_cache):
    """Only quantities pint accepted are stored: the same mistake fails the same way twice."""
    from jbopt import units

    for _ in range(2):
        with pytest.raises(QuantityError, match="k = "):
            parse_quantity(text, dimension, "k")
        units.forget_cache()
    assert units._from_cache(units._number_and_unit(text), dimension) is None


@pytest.mark.parametrize("text", ["(1/3) mm", "2 * 3 mm", "3 mm + 2 mm", "1e3", "mm"])
def test_expressions_go_to_pint(text):
    from jbopt import units

    assert units._number_and_unit(text) is None


def test_a_cached_problem_file_is_read_without_pint(tmp_path):
    """The point of the cache: the second `load_problem` of a problem file imports no pint."""
    import os
    import subprocess
    import sys

    from _paths import ROOT, TESTRIG

    code = ("import sys; from jbopt import load_problem; load_problem(sys.argv[1]); "
            "print('pint' in sys.modules)")
    env = dict(os.environ, JBOPT_CACHE_DIR=str(tmp_path / "cache"))
    runs = [subprocess.run([sys.executable, "-c", code, str(TESTRIG)], capture_output=True,
                           text=True, env=env, cwd=ROOT, check=True).stdout.split()
            for _ in range(2)]
    assert runs == [["True"], ["False"]]


def test_the_cache_can_be_off_or_unwritable(tmp_path, monkeypatch):
    """JBOPT_CACHE_DIR=off writes nothing; a folder that cannot be written, or a damaged cache
    file, leaves every quantity to pint, with the same answers."""
    from jbopt import units

    monkeypatch.setenv("JBOPT_CACHE_DIR", "off")
    units.forget_cache()
    assert units.cache_dir() is None and parse_quantity("48 mm", "length") == 0.048
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("JBOPT_CACHE_DIR", str(blocker / "cache"))
    units.forget_cache()
    assert parse_quantity("48 mm", "length") == 0.048
    monkeypatch.setenv("JBOPT_CACHE_DIR", str(tmp_path / "cache"))
    units.forget_cache()
    parse_quantity("48 mm", "length")
    units._cache_file().write_text("{ damaged")
    units.forget_cache()
    assert parse_quantity("24 um", "length") == 24e-6
    units.forget_cache()
