"""Integrator of a physical signal."""

from drivetrain.core import Param, SignalIn, SignalOut
from drivetrain.library.foundation.signals._math import MathBlock, unit_parameter


class Integrator(MathBlock):
    """d(out)/dt = in, out(0) = initial_output (SI numbers): out(t) = initial_output + the
    integral of in from the start time to t.

    The initial output is a must when it is set explicitly and a guess otherwise.
    """

    ports = (SignalIn("in"), SignalOut("out"))
    parameters = (
        Param("initial_output", 0.0, "1", "Initial output (SI)"),
        unit_parameter(),
    )

    def build(self, b):
        out = b.port("out").u
        b.equation(b.der(out) - b.port("in").u)
        b.initial(out, "initial_output")
