"""Ramp signal source."""

import casadi as ca

from drivetrain.core import Component, Param, SignalOut
from drivetrain.library.foundation.signals._source import emit, unit_parameter


class Ramp(Component):
    """out = initial_output for t < start_time and
    out = initial_output + slope * (t - start_time) for t >= start_time.

    ``unit`` is the unit of initial_output and of the output (slope is in that unit per
    second), converted to SI on the way out.  start_time is a time event (the kink).
    """

    library = "foundation/signals"
    ports = (SignalOut("out"),)
    parameters = (
        Param("start_time", 0.0, "s", "Start time"),
        Param("slope", 1.0, "1/s", "Slope (unit per second)"),
        Param("initial_output", 0.0, "1", "Initial output"),
        unit_parameter("Unit of the initial output and of the output (slope: unit/s)"),
    )

    def signal_unit(self, port_name):
        return self.values["unit"]

    def build(self, b):
        # if_else, not fmax: at t = start_time the slope is the one after the kink (fmax's
        # derivative there is 1/2, which would start the run with half the rate)
        elapsed = ca.if_else(b.time < b.p.start_time, 0.0, b.time - b.p.start_time)
        emit(b, self, b.p.initial_output + b.p.slope * elapsed)

    def time_events(self, stop_time):
        start = self.values["start_time"]
        return (start,) if 0.0 < start <= stop_time else ()
