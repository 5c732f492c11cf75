"""Constant signal source."""

from drivetrain.core import Component, Param, SignalOut, Text
from drivetrain.library.foundation.signals._source import check_unit, scale


class Constant(Component):
    """out = value, given in ``unit`` and converted to SI (1000 rpm -> 104.72 rad/s)."""

    library = "foundation/signals"
    ports = (SignalOut("out"),)
    parameters = (
        Param("value", 1.0, "1", "Constant value"),
        Text("unit", "1", "Unit of the value and the output", check=check_unit),
    )

    def signal_unit(self, port_name):
        return self.values["unit"]

    def build(self, b):
        factor, offset = scale(self)
        b.equation(b.port("out").u - (factor * b.p.value + offset))
