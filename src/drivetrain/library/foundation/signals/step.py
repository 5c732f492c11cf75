"""Step signal source."""

import casadi as ca

from drivetrain.core import Component, Param, SignalOut
from drivetrain.library.foundation.signals._source import emit, unit_parameter


class Step(Component):
    """out = initial_value for t < step_time and final_value for t >= step_time.

    At t = step_time exactly the final value applies; step_time is a time event, so the
    variable-step solver stops there and restarts from the new value.  ``unit`` is the unit of
    both values and of the output, converted to SI on the way out.
    """

    library = "foundation/signals"
    ports = (SignalOut("out"),)
    parameters = (
        Param("step_time", 1.0, "s", "Step time"),
        Param("initial_value", 0.0, "1", "Initial value"),
        Param("final_value", 1.0, "1", "Final value"),
        unit_parameter("Unit of the initial and final values and of the output"),
    )

    def signal_unit(self, port_name):
        return self.values["unit"]

    def build(self, b):
        emit(b, self, ca.if_else(b.time >= b.p.step_time, b.p.final_value, b.p.initial_value))

    def time_events(self, stop_time):
        step = self.values["step_time"]
        return (step,) if step <= stop_time else ()
