"""Units at the boundary: parsing parameter values and converting them to SI numbers.

pint is imported on first use only, so that commands which never parse a unit start quickly.
Inside the engine every number is SI; this module is the only place where units are handled.

Parsing is bounded: a value's number is split from its unit by one regular expression (linear
in the text), and a unit's text is checked before pint evaluates it: it is at most
``limits.MAX_UNIT_LENGTH`` characters, and every power (``^`` or ``**``) has a plain number of
at most ``limits.MAX_POWER`` as its exponent, with no power of a power, so that pint never
computes a huge integer such as ``9**9**9``.
"""

import functools
import math
import numbers
import re

from . import limits
from .errors import ParameterError
from .limits import shorten

# the leading number of a value like "150 mm", "-1.5e3 rpm" or "1_000 N" (what float() reads)
NUMBER = re.compile(r"\s*([-+]?(?:\d(?:_?\d)*(?:\.(?:\d(?:_?\d)*)?)?|\.\d(?:_?\d)*)"
                    r"(?:[eE][-+]?\d(?:_?\d)*)?|[-+]?(?:infinity|inf|nan))", re.IGNORECASE)
POWER = re.compile(r"\*\*|\^")
EXPONENT = re.compile(r"\s*\(?\s*([-+]?\s*\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)\s*\)?")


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
        raise ParameterError(f"{where}: a unit must be a non-empty string, got {shorten(text)}")
    check_unit_text(text, where)
    try:
        return _unit(text.strip())
    except Exception as problem:  # pint raises several unrelated exception types
        raise ParameterError(f"{where}: unknown unit {shorten(text)} "
                             f"({shorten(str(problem), 200)})") from None


def check_unit_text(text, where):
    """Reject a unit text that pint could not evaluate quickly: longer than
    ``limits.MAX_UNIT_LENGTH``, or with a power whose exponent is not a plain number of at most
    ``limits.MAX_POWER``, a power of a power, or a power of a bracket that holds a power."""
    if len(text) > limits.MAX_UNIT_LENGTH:
        raise ParameterError(f"{where}: a unit of {limits.count(len(text))} characters "
                             f"({shorten(text, 30)}) is longer than the limit of "
                             f"{limits.MAX_UNIT_LENGTH}")
    for power in POWER.finditer(text):
        exponent = EXPONENT.match(text, power.end())
        problem = None
        if exponent is None:
            problem = "its exponent must be a plain number"
        elif POWER.match(text, exponent.end()):
            problem = "a power of a power is not allowed"
        elif abs(float(exponent.group(1).replace(" ", ""))) > limits.MAX_POWER:
            problem = f"its exponent must be at most {limits.MAX_POWER} in size"
        elif text[:power.start()].rstrip().endswith(")") and \
                POWER.search(_bracket_before(text, power.start())):
            problem = "a power of a bracket that holds a power is not allowed"
        if problem:
            raise ParameterError(f"{where}: unit {shorten(text)}: the power at character "
                                 f"{power.start() + 1}: {problem}")


def _bracket_before(text, end):
    """The text of the bracket group that closes just before ``end``."""
    close = text[:end].rstrip()
    depth = 0
    for index in range(len(close) - 1, -1, -1):
        depth += {")": 1, "(": -1}.get(close[index], 0)
        if depth == 0:
            return close[index:]
    return close


def dimensionality(unit_text, where="unit"):
    return str(parse_unit(unit_text, where).dimensionality)


def si_factor(unit_text, where="unit"):
    """Factor and offset that convert a value in ``unit_text`` to SI: si = factor * x + offset."""
    parse_unit(unit_text, where)  # the error for an unknown unit names ``where``
    try:
        factor, offset = _si_factor(unit_text.strip())
    except (OverflowError, ZeroDivisionError, ValueError) as problem:
        raise ParameterError(f"{where}: unit {shorten(unit_text)} cannot be converted to SI "
                             f"({problem})") from None
    if not (math.isfinite(factor) and math.isfinite(offset)) or factor == 0.0:
        raise ParameterError(f"{where}: unit {shorten(unit_text)} cannot be converted to SI "
                             "(its factor overflows)")
    return factor, offset


@functools.lru_cache(maxsize=512)
def _si_factor(unit_text):
    """(factor, offset) of a known unit, cached by its text (not by where it is used)."""
    ureg = registry()
    unit = _unit(unit_text)
    zero = ureg.Quantity(0.0, unit).to_base_units()
    one = ureg.Quantity(1.0, unit).to_base_units()
    return float(one.magnitude - zero.magnitude), float(zero.magnitude)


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
        raise ParameterError(f"{where}: expected a number, got {shorten(value)}")
    try:
        value = float(value)
    except OverflowError:
        raise ParameterError(f"{where}: {shorten(value)} is too large") from None
    if not math.isfinite(value):
        raise ParameterError(f"{where}: expected a finite number, got {value!r}")
    return value


def _split_number_and_unit(text, where):
    """``"150 mm"`` -> ``(150.0, "mm")``: the longest leading number, then the unit."""
    number = NUMBER.match(text)
    if number is None:
        raise ParameterError(f"{where}: cannot read {shorten(text)} as a number with a unit "
                             "(e.g. '150 mm')")
    try:
        value = float(number.group(1))
    except (ValueError, OverflowError):
        raise ParameterError(f"{where}: cannot read {shorten(text)} as a number with a unit "
                             "(e.g. '150 mm')") from None
    return value, text[number.end():].strip()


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
                f"{where}: a value mapping takes the keys 'value' and 'unit', got "
                f"{shorten(sorted(map(str, value)))}")
        unit = value.get("unit", default_unit)
        value = value["value"]
        if not isinstance(unit, str):
            raise ParameterError(f"{where}: unit must be a string, got {shorten(unit)}")
    elif isinstance(value, str):
        if vector:
            raise ParameterError(
                f"{where}: expected a list of numbers, got the string {shorten(value)} "
                "(write lists as YAML lists, with {value: [...], unit: ...} for a unit)")
        value, given_unit = _split_number_and_unit(value, where)
        if given_unit:
            unit = given_unit
    if vector:
        if isinstance(value, (list, tuple)):
            numbers_ = [_check_number(v, f"{where}[{i}]") for i, v in enumerate(value)]
        else:
            raise ParameterError(f"{where}: expected a list of numbers, got {shorten(value)}")
    else:
        if isinstance(value, (list, tuple)):
            raise ParameterError(f"{where}: expected a single number, got the list "
                                 f"{shorten(value)}")
        numbers_ = [_check_number(value, where)]
    factor, offset = _convert(unit, default_unit, where)
    converted = tuple(factor * v + offset for v in numbers_)
    for v in converted:
        if not math.isfinite(v):
            raise ParameterError(f"{where}: value {shorten(value)} {shorten(unit)} overflows when "
                                 "converted to SI")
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
