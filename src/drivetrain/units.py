"""Units at the boundary: parsing parameter values and converting them to SI numbers.

pint is imported on first use only, so that commands which never parse a unit start quickly.
Inside the engine every number is SI; this module is the only place where units are handled.
"""

import functools
import math
import numbers

from .errors import ParameterError


@functools.lru_cache(maxsize=1)
def registry():
    import pint

    ureg = pint.UnitRegistry()
    # rpm is defined by pint as revolution / minute already; make sure 'rev' converts exactly.
    return ureg


@functools.lru_cache(maxsize=512)
def _unit(text):
    return registry().Unit(text)


def parse_unit(text, where):
    """Return the pint unit for ``text`` or raise a ParameterError that names ``where``."""
    if not isinstance(text, str) or not text.strip():
        raise ParameterError(f"{where}: a unit must be a non-empty string, got {text!r}")
    try:
        return _unit(text.strip())
    except Exception as problem:  # pint raises several unrelated exception types
        raise ParameterError(f"{where}: unknown unit {text!r} ({problem})") from None


def dimensionality(unit_text, where="unit"):
    return str(parse_unit(unit_text, where).dimensionality)


def si_factor(unit_text, where="unit"):
    """Factor and offset that convert a value in ``unit_text`` to SI: si = factor * x + offset."""
    return _si_factor(unit_text.strip(), where)


@functools.lru_cache(maxsize=512)
def _si_factor(unit_text, where):
    unit = parse_unit(unit_text, where)
    ureg = registry()
    try:
        zero = ureg.Quantity(0.0, unit).to_base_units()
        one = ureg.Quantity(1.0, unit).to_base_units()
        factor, offset = float(one.magnitude - zero.magnitude), float(zero.magnitude)
    except (OverflowError, ZeroDivisionError, ValueError) as problem:
        raise ParameterError(f"{where}: unit {unit_text!r} cannot be converted to SI "
                             f"({problem})") from None
    if not (math.isfinite(factor) and math.isfinite(offset)) or factor == 0.0:
        raise ParameterError(f"{where}: unit {unit_text!r} cannot be converted to SI "
                             "(its factor overflows)")
    return factor, offset


def si_unit(unit_text):
    """The SI unit that numbers converted from ``unit_text`` are in: ``unit_text`` itself when
    it is SI already (``N*m``, ``rad/s``), else the SI unit of its dimension (``rpm`` ->
    ``rad/s``, ``mm`` -> ``m``, ``bar`` -> ``Pa``, ``deg`` -> ``rad``, ``percent`` -> ``1``)."""
    factor, offset = si_factor(unit_text)
    if factor == 1.0 and offset == 0.0:
        return unit_text
    base = registry().Quantity(1.0, _unit(unit_text.strip())).to_base_units().units
    for name in ("N", "N*m", "W", "Pa"):  # the names engineers use for these dimensions
        if base.dimensionality == _unit(name).dimensionality:
            return name
    return f"{base:~C}".replace("**", "^") or "1"


def same_dimension(unit_a, unit_b, where="unit"):
    return parse_unit(unit_a, where).dimensionality == parse_unit(unit_b, where).dimensionality


def _check_number(value, where):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{where}: expected a number, got {value!r}")
    try:
        value = float(value)
    except OverflowError:
        raise ParameterError(f"{where}: {value!r} is too large") from None
    if not math.isfinite(value):
        raise ParameterError(f"{where}: expected a finite number, got {value!r}")
    return value


def _split_number_and_unit(text, where):
    text = text.strip()
    # the longest leading part that parses as a float is the number, the rest is the unit
    for cut in range(len(text), 0, -1):
        head = text[:cut].strip()
        try:
            number = float(head)
        except ValueError:
            continue
        return number, text[cut:].strip()
    raise ParameterError(f"{where}: cannot read {text!r} as a number with a unit (e.g. '150 mm')")


def to_si(value, default_unit, where, *, vector=False):
    """Convert a parameter value to SI.

    ``value`` is a bare number (or list of numbers) in ``default_unit``, a string "150 mm", or a
    mapping {value: ..., unit: ...}.  Returns a float, or a tuple of floats when ``vector``.
    A unit whose dimension differs from ``default_unit``'s raises ParameterError naming both.
    """
    unit = default_unit
    if isinstance(value, dict):
        unknown = set(value) - {"value", "unit"}
        if unknown or "value" not in value:
            raise ParameterError(
                f"{where}: a value mapping takes the keys 'value' and 'unit', got {sorted(value)}")
        unit = value.get("unit", default_unit)
        value = value["value"]
        if not isinstance(unit, str):
            raise ParameterError(f"{where}: unit must be a string, got {unit!r}")
    elif isinstance(value, str):
        if vector:
            raise ParameterError(
                f"{where}: expected a list of numbers, got the string {value!r} "
                "(write lists as YAML lists, with {value: [...], unit: ...} for a unit)")
        value, given_unit = _split_number_and_unit(value, where)
        if given_unit:
            unit = given_unit
    if vector:
        if isinstance(value, (list, tuple)):
            numbers_ = [_check_number(v, f"{where}[{i}]") for i, v in enumerate(value)]
        else:
            raise ParameterError(f"{where}: expected a list of numbers, got {value!r}")
    else:
        if isinstance(value, (list, tuple)):
            raise ParameterError(f"{where}: expected a single number, got the list {value!r}")
        numbers_ = [_check_number(value, where)]
    factor, offset = _convert(unit, default_unit, where)
    converted = tuple(factor * v + offset for v in numbers_)
    for v in converted:
        if not math.isfinite(v):
            raise ParameterError(f"{where}: value {value!r} {unit} overflows when converted to SI")
    return converted if vector else converted[0]


def _convert(unit, default_unit, where):
    if default_unit in ("1", "", None):
        default_unit = "dimensionless"
    if unit in ("1", ""):
        unit = "dimensionless"
    given = parse_unit(unit, where)
    expected = parse_unit(default_unit, where)
    if given.dimensionality != expected.dimensionality:
        raise ParameterError(
            f"{where}: unit {unit!r} has dimension {given.dimensionality}, "
            f"expected a unit of dimension {expected.dimensionality} (like {default_unit!r})")
    return si_factor(unit, where)
