"""What the source blocks share: their ``unit`` text parameter and its conversion to SI.

A source block's numeric parameters (value, amplitude, table values, ...) are numbers in the
block's ``unit``; the output is converted to SI on the way out: ``out = factor * value + offset``
with the factor and offset of that unit (``1000 rpm`` -> 104.72 rad/s, ``20 degC`` -> 293.15 K).
"""

from drivetrain import units
from drivetrain.core import Text


def _normal(text):
    text = text.strip()
    return "dimensionless" if text in ("1", "") else text


def check_unit(text, where):
    units.parse_unit(_normal(text), where)


def scale(component):
    """(factor, offset) that turn a value in the block's unit into SI."""
    return units.si_factor(_normal(component.values["unit"]), component.where("unit"))


def unit_parameter(description="Unit of the numeric parameters and of the output"):
    """The ``unit`` text of a source block (default "1", dimensionless)."""
    return Text("unit", "1", description, check=check_unit)


def emit(b, component, value):
    """Write out = value converted from the block's unit to SI."""
    factor, offset = scale(component)
    b.equation(b.port("out").u - (factor * value + offset))
