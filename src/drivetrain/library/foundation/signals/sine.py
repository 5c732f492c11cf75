"""Sine wave source."""

import math

import casadi as ca

from drivetrain.core import Component, Param, SignalOut
from drivetrain.library.foundation.signals._source import emit, unit_parameter


class Sine(Component):
    """out = bias + amplitude * sin(2*pi*frequency*(t - start_time) + phase) for
    t >= start_time, and bias + amplitude * sin(phase) before (the wave starts at start_time).

    ``unit`` is the unit of amplitude and bias and of the output, converted to SI on the way
    out.
    """

    library = "foundation/signals"
    ports = (SignalOut("out"),)
    parameters = (
        Param("amplitude", 1.0, "1", "Amplitude"),
        Param("frequency", 1.0, "Hz", "Frequency"),
        Param("phase", 0.0, "rad", "Phase"),
        Param("bias", 0.0, "1", "Bias"),
        Param("start_time", 0.0, "s", "Start time"),
        unit_parameter("Unit of amplitude, bias and output"),
    )

    def signal_unit(self, port_name):
        return self.values["unit"]

    def build(self, b):
        elapsed = b.time - b.p.start_time
        wave = b.p.amplitude * ca.sin(2 * math.pi * b.p.frequency * elapsed + b.p.phase)
        before = b.p.amplitude * ca.sin(b.p.phase)
        emit(b, self, b.p.bias + ca.if_else(b.time < b.p.start_time, before, wave))

    def time_events(self, stop_time):
        start = self.values["start_time"]
        return (start,) if 0.0 < start < stop_time else ()
