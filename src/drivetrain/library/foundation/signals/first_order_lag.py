"""First-order lag (low-pass filter) of a physical signal."""

from drivetrain.core import Param, SignalIn, SignalOut, rules
from drivetrain.library.foundation.signals._math import MathBlock, unit_parameter


class FirstOrderLag(MathBlock):
    """time_constant * d(out)/dt + out = in, out(0) = initial_output (SI numbers); for a
    constant input u: out(t) = u + (initial_output - u) * exp(-t / time_constant).

    The initial output is a must when it is set explicitly and a guess otherwise.
    """

    ports = (SignalIn("in"), SignalOut("out"))
    parameters = (
        Param("time_constant", 1.0, "s", "Time constant", rule=rules.positive()),
        Param("initial_output", 0.0, "1", "Initial output (SI)"),
        unit_parameter(),
    )

    def build(self, b):
        out = b.port("out").u
        b.equation(b.p.time_constant * b.der(out) + out - b.port("in").u)
        b.initial(out, "initial_output")
