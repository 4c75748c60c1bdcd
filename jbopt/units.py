"""Quantities with units, as they appear in problem files, turned into SI floats.

One pint registry (``ureg``) serves the whole package. It is built on first use (pint and
its registry take ~0.5 s to import and build, more than the rest of ``import jbopt``): the module
attribute ``ureg`` is resolved lazily (PEP 562), and only parsing a quantity needs it. Inside
jbopt every number is SI (see docs/conventions.md); unit strings exist only in problem files and
in printed output.

``parse_quantity(text, dimension, key)`` is the single entry point of the problem reader::

    parse_quantity("48 mm", "length", "bearing.diameter")        -> 0.048
    parse_quantity("3000 rpm", "angular_speed", "cycle.top_speed") -> 314.159...
    parse_quantity("90 degC", "temperature", "lubricant.temperature") -> 363.15

A bare number (int or float, not bool) is accepted only for the ``"dimensionless"`` dimension;
for a dimensioned key the error names the dimension expected and gives an example.

Angles and angular speeds: pint treats the radian as dimensionless, so ``"3000 Hz"`` would silently
become 3000 rad/s. To avoid that trap an angle must carry an angle unit (rad, deg, turn, …) and an
angular speed must carry one too (rpm, rad/s, deg/s, revolution/s, rev/min); dimensions other than
angles reject angle units.

Conversions are remembered between runs. A problem file's units are few ("mm", "kN", "rpm",
"degC"), and importing pint and building its registry costs half a second of every
``jbopt simulate``. So the scale and offset that pint finds for a (unit, dimension) pair are
stored in ``units-<key>.json`` under :func:`cache_dir`. Once a pair is stored, a quantity in it is
read without pint, as ``number * scale + offset``. That is the same float operation pint performs.
A pair is stored only after pint has accepted it (every check below passed) and the stored form
has given pint's float bit for bit. Anything else (an expression, a new unit, an error) goes
through pint as before. The file's key changes with pint's installation and with
:data:`DIMENSIONS`. ``JBOPT_CACHE_DIR`` moves the cache; ``JBOPT_CACHE_DIR=off`` turns it off.
"""
from __future__ import annotations

import functools
import json
import math
import numbers
import os
import re
import sys
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # annotations only: pint itself is imported on first use
    import pint

# ureg: a lazy module attribute (__getattr__ below)
__all__ = ["ureg", "Dimension", "DIMENSIONS", "QuantityError", "parse_quantity",  # noqa: F822
           "format_quantity"]


@functools.lru_cache(maxsize=None)
def _registry():
    """The package's pint registry, built once, on first use."""
    import pint

    # Offset units (degC, degF) are multiplied by their magnitude when a string such as
    # "90 degC" is parsed; autoconvert makes that one product well defined (it converts to
    # kelvin) instead of raising OffsetUnitCalculusError. No other arithmetic on temperatures
    # happens here.
    reg = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    try:
        reg.Unit("rev")
    except pint.errors.UndefinedUnitError:  # pragma: no branch - depends on pint's definitions
        reg.define("rev = revolution")
    return reg


def __getattr__(name):  # PEP 562: ``jbopt.units.ureg`` builds the registry when first asked for
    if name == "ureg":
        return _registry()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass(frozen=True)
class Dimension:
    """What a key needs: a pint dimensionality, its SI unit, a description and an example."""

    name: str
    dimensionality: str  # pint dimensionality expression; "" = dimensionless
    si_unit: str  # unit in which the SI float is returned and written
    noun: str  # "a length", used in messages
    example: str  # a valid value, used in messages
    angle: bool = False  # the unit must contain an angle (rad, deg, rpm, ...)


DIMENSIONS: dict[str, Dimension] = {
    d.name: d
    for d in (
        Dimension("length", "[length]", "m", "a length", '"24 um"'),
        Dimension("pressure", "[pressure]", "Pa", "a pressure", '"0.05 MPa"'),
        Dimension(
            "inverse_pressure", "1/[pressure]", "1/Pa", "a pressure-viscosity coefficient",
            '"2e-8 1/Pa"',
        ),
        Dimension("viscosity", "[viscosity]", "Pa*s", "a dynamic viscosity", '"10 mPa*s"'),
        Dimension("temperature", "[temperature]", "K", "an (absolute) temperature", '"90 degC"'),
        Dimension(
            "temperature_difference", "[temperature]", "K", "a temperature difference", '"900 K"'
        ),
        Dimension("density", "[density]", "kg/m**3", "a density", '"850 kg/m^3"'),
        Dimension("mass", "[mass]", "kg", "a mass", '"2 kg"'),
        Dimension(
            "moment_of_inertia", "[mass]*[length]**2", "kg*m**2", "a moment of inertia",
            '"5e-3 kg*m^2"',
        ),
        Dimension("force", "[force]", "N", "a force", '"2 kN"'),
        Dimension("time", "[time]", "s", "a time", '"0.5 s"'),
        Dimension("speed", "[length]/[time]", "m/s", "a (surface) speed", '"1 mm/s"'),
        Dimension("torque", "[force]*[length]", "N*m", "a torque", '"10 N*m"'),
        Dimension("power", "[power]", "W", "a power", '"1.5 kW"'),
        Dimension("angle", "", "rad", "an angle", '"180 deg"', angle=True),
        Dimension(
            "angular_speed", "1/[time]", "rad/s", "an angular speed", '"3000 rpm"', angle=True
        ),
        Dimension("dimensionless", "", "", "a dimensionless number", "0.02"),
    )
}


class QuantityError(ValueError):
    """A value that cannot be read as the quantity its key needs.

    ``key``: the dotted key, ``value``: the value as given, ``accepted``: what would be accepted.
    The problem reader turns it into a :class:`jbopt.problem.ProblemError` naming the file.
    """

    def __init__(self, key: str, value: object, accepted: str):
        self.key = key
        self.value = value
        self.accepted = accepted
        super().__init__(f"{key} = {format_value(value)}: {accepted}")


def format_value(value: object) -> str:
    """A value as it would be written in TOML (strings quoted), for error messages."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, float):
        return repr(value)
    return repr(value)


def _needs(dim: Dimension) -> str:
    if dim.name == "dimensionless":
        return "needs a dimensionless number, e.g. 0.02"
    return f"needs {dim.noun} with a unit, e.g. {dim.example}"


def _has_angle_unit(q: pint.Quantity) -> bool:
    """True if the unit of q contains an angle (radian in its root units, to the first power)."""
    _, root = _registry().get_root_units(q.units)
    return dict(root._units).get("radian", 0) == 1  # noqa: SLF001 - UnitsContainer mapping


def _has_any_angle_unit(q: pint.Quantity) -> bool:
    _, root = _registry().get_root_units(q.units)
    return dict(root._units).get("radian", 0) != 0  # noqa: SLF001


def _is_offset(units) -> bool:
    """degC, degF: zero of the unit is not zero kelvin."""
    return _registry().Quantity(0.0, units).to("K").magnitude != 0.0


def parse_quantity(text: object, dimension: str, key: str = "value") -> float:
    """Read ``text`` (e.g. ``"48 mm"``) as a quantity of ``dimension``; return its SI float.

    ``dimension`` is a key of :data:`DIMENSIONS`. Raises :class:`QuantityError` naming ``key``
    for a wrong type, an unknown unit, a wrong dimension, NaN or infinity.
    """
    dim = DIMENSIONS[dimension]
    if isinstance(text, bool) or not isinstance(text, (str, numbers.Real)):
        raise QuantityError(key, text, _needs(dim))
    if isinstance(text, numbers.Real):
        if dim.name != "dimensionless":
            raise QuantityError(key, text, f"a bare number has no unit: {_needs(dim)}")
        value = float(text)
    else:
        stripped = text.strip()
        if not any(ch.isdigit() for ch in stripped):
            raise QuantityError(key, text, f"has no number; {_needs(dim)}")
        split = _number_and_unit(stripped)
        value = _from_cache(split, dim.name)
        if value is not None:
            if not math.isfinite(value):
                raise QuantityError(
                    key, text, f"must be finite (not NaN or infinite); {_needs(dim)}")
            return value
        ureg = _registry()
        try:
            q = ureg.parse_expression(stripped)
        except Exception as exc:  # pint raises many kinds (undefined unit, syntax, offset, ...)
            why = str(exc) or type(exc).__name__
            raise QuantityError(key, text, f"cannot be read ({why}); {_needs(dim)}") from None
        import pint

        if not isinstance(q, pint.Quantity):  # a plain number in a string, e.g. "0.02"
            q = ureg.Quantity(q)
        value = _to_si(q, dim, key, text)
        if split is not None:
            _remember(split, dim.name, q, value)
    if not math.isfinite(value):
        raise QuantityError(key, text, f"must be finite (not NaN or infinite); {_needs(dim)}")
    return value


def _to_si(q: pint.Quantity, dim: Dimension, key: str, text: str) -> float:
    if dim.name == "dimensionless":
        if not q.dimensionless or _has_any_angle_unit(q):
            raise QuantityError(key, text, f"has unit {q.units:~}; {_needs(dim)}")
        return float(q.to("dimensionless").magnitude)
    ureg = _registry()
    expected = ureg.get_dimensionality(dim.dimensionality) if dim.dimensionality else None
    right_dim = q.dimensionless if expected is None else q.dimensionality == expected
    if not right_dim:
        got = "no unit" if q.dimensionless else f"the dimension {q.dimensionality}"
        raise QuantityError(key, text, f"has {got}; {_needs(dim)}")
    if dim.angle and not _has_angle_unit(q):
        hint = " (a frequency such as Hz is ambiguous: use rpm, rad/s or revolution/s)"
        raise QuantityError(
            key, text, f"{_needs(dim)}{hint if dim.name == 'angular_speed' else ''}"
        )
    if not dim.angle and _has_any_angle_unit(q):
        raise QuantityError(key, text, f"contains an angle unit; {_needs(dim)}")
    if dim.name == "temperature" and "delta_" in str(q.units):
        raise QuantityError(
            key, text,
            "is a temperature difference; needs an absolute temperature, e.g. "
            f"{dim.example}",
        )
    if dim.name == "temperature_difference" and _is_offset(q.units):
        raise QuantityError(
            key, text,
            f"is a temperature on an offset scale; needs a temperature difference in K "
            f"(or delta_degC), e.g. {dim.example}",
        )
    target = ureg.Unit(dim.si_unit)
    if q.units == target:  # no conversion at all: keeps repr-written values bit-exact
        return float(q.magnitude)
    return float(q.to(target).magnitude)


# ----------------------------------------------------------------------------------------------
# conversions remembered between runs (module docstring)
# ----------------------------------------------------------------------------------------------
# "48 mm", "-40 degC", "5e-3 kg*m^2": a plain decimal number, then a unit with no number in it
# other than exponents ("^3", "**2") and a leading "1/"
_NUMBER_UNIT = re.compile(r"([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*)")
_EXPONENT = re.compile(r"(\*\*|\^)\s*[+-]?\d+")


def _number_and_unit(text: str) -> tuple[str, str] | None:
    """(number, unit) of a quantity the cache can hold, or None (pint reads it)."""
    m = _NUMBER_UNIT.fullmatch(text)
    if m is None or not m.group(2):
        return None
    number, unit = m.groups()
    bare = _EXPONENT.sub("", unit[2:] if unit.startswith("1/") else unit)
    if any(ch.isdigit() for ch in bare) or bare[:1] in "*/+-().eE":
        return None
    return number, unit


def cache_dir() -> Path | None:
    """Where jbopt keeps what it computes once per installation (``None``: nowhere).

    ``JBOPT_CACHE_DIR`` if set (``off``: no cache), else the platform's user cache folder."""
    env = os.environ.get("JBOPT_CACHE_DIR")
    if env is not None:
        return None if env.strip().lower() in ("", "off", "0", "no") else Path(env)
    if sys.platform == "win32":
        base = os.environ.get("LOCALAPPDATA") or Path.home() / "AppData" / "Local"
    elif sys.platform == "darwin":
        base = Path.home() / "Library" / "Caches"
    else:
        base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "jbopt"


@functools.lru_cache(maxsize=None)
def _cache_file() -> Path | None:
    """The cache file of this pint installation and these dimension rules."""
    folder = cache_dir()
    if folder is None:
        return None
    import importlib.util

    spec = importlib.util.find_spec("pint")
    try:  # pint's own files identify its version without importing it (or its metadata)
        stamp = f"{spec.origin}|{os.stat(spec.origin).st_mtime_ns}"
    except (AttributeError, TypeError, OSError):
        return None
    key = zlib.crc32(f"{stamp}|{sorted(DIMENSIONS.items())!r}".encode())
    return folder / f"units-{key:08x}.json"


@functools.lru_cache(maxsize=None)
def _stored() -> dict:
    """{"dimension|unit": [scale, offset]} read from the cache file (empty if none)."""
    path = _cache_file()
    try:
        data = json.loads(path.read_text()) if path is not None else {}
    except (OSError, ValueError):
        return {}
    return {k: v for k, v in data.items() if isinstance(v, list) and len(v) == 2}


def forget_cache() -> None:
    """Read the cache location and file again on next use (after ``JBOPT_CACHE_DIR`` changed)."""
    _cache_file.cache_clear()
    _stored.cache_clear()


def _linear(number: str, scale: float, offset: float) -> float:
    # the operation pint performs: magnitude * factor (offset units: then + offset)
    value = float(number)
    if offset == 0.0:
        return value if scale == 1.0 else value * scale
    return value * scale + offset


def _from_cache(split, dimension: str) -> float | None:
    if split is None:
        return None
    entry = _stored().get(f"{dimension}|{split[1]}")
    return None if entry is None else _linear(split[0], *entry)


def _remember(split, dimension: str, q, value: float) -> None:
    """Store the (unit, dimension) pair of an accepted quantity if its linear form is exact."""
    path = _cache_file()
    if path is None or not math.isfinite(value):
        return
    entry = _scale_offset(split[1], DIMENSIONS[dimension])
    if entry is None or _linear(split[0], *entry) != value:
        return  # not pint's operation to the bit: this unit stays with pint
    stored = _stored()
    stored[f"{dimension}|{split[1]}"] = list(entry)
    try:  # written whole and renamed: a concurrent reader sees the old file or the new one
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps(stored, indent=0, sort_keys=True))
        os.replace(tmp, path)
    except OSError:  # a read-only home: every run reads its units with pint, as before
        pass


def _scale_offset(unit: str, dim: Dimension) -> tuple[float, float] | None:
    """pint's factor and offset from ``unit`` (text) to the SI unit of dim, or None."""
    import pint

    ureg = _registry()
    try:
        u = ureg.parse_units(unit)
    except (pint.errors.PintError, ValueError, TypeError, AttributeError):
        return None
    if dim.name == "temperature" and _is_offset(u):
        units = dict(u._units)  # noqa: SLF001 - UnitsContainer mapping
        if len(units) != 1 or next(iter(units.values())) != 1:
            return None
        conv = ureg._units[next(iter(units))].converter  # noqa: SLF001 - pint's definition
        return float(conv.scale), float(conv.offset)
    target = ureg.Unit(dim.si_unit) if dim.si_unit else ureg.Unit("dimensionless")
    if u == target:
        return 1.0, 0.0
    return float(ureg.Quantity(1, u).to(target).magnitude), 0.0


def format_quantity(value: float, dimension: str) -> str | float:
    """The inverse of :func:`parse_quantity` for writing: ``"0.048 m"`` (repr precision, SI unit).

    Dimensionless values are returned as the float itself.
    """
    dim = DIMENSIONS[dimension]
    if dim.name == "dimensionless":
        return float(value)
    return f"{float(value)!r} {dim.si_unit}"
