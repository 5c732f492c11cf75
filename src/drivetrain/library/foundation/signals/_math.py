"""What the math blocks share: they compute on the SI numbers of their inputs, and their
optional ``unit`` text declares the unit of their output for checking against the port it feeds.

The empty text (the default) means "no declared unit": the output is then accepted by any input.
"""

from drivetrain import units
from drivetrain.core import Component, Text


def check_optional_unit(text, where):
    if text.strip():
        units.parse_unit(text.strip() if text.strip() != "1" else "dimensionless", where)


def optional_unit(text):
    """The unit a text declares, or None for the empty text (no check)."""
    text = text.strip()
    if not text:
        return None
    return "dimensionless" if text == "1" else text


def unit_parameter(name="unit", description=None):
    return Text(name, "", description or "Unit of the output, checked against the input it "
                "feeds (empty: no check)", check=check_optional_unit)


class MathBlock(Component):
    """Base of the math blocks: library folder and the declared output unit."""

    library = "foundation/signals"

    def signal_unit(self, port_name):
        return optional_unit(self.values["unit"])
