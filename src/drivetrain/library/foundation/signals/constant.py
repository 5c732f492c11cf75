"""Constant signal source."""

from drivetrain.core import Component, Param, SignalOut
from drivetrain.library.foundation.signals._source import emit, unit_parameter


class Constant(Component):
    """out = value, given in ``unit`` and converted to SI (1000 rpm -> 104.72 rad/s)."""

    library = "foundation/signals"
    ports = (SignalOut("out"),)
    parameters = (
        Param("value", 1.0, "1", "Constant value"),
        unit_parameter("Unit of the value and the output"),
    )

    def signal_unit(self, port_name):
        return self.values["unit"]

    def build(self, b):
        emit(b, self, b.p.value)
