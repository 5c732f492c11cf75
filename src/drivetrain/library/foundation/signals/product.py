"""Product of two physical signals."""

from drivetrain.core import SignalIn, SignalOut
from drivetrain.library.foundation.signals._math import MathBlock, unit_parameter


class Product(MathBlock):
    """out = in1 * in2 (SI numbers)."""

    ports = (SignalIn("in1"), SignalIn("in2"), SignalOut("out"))
    parameters = (unit_parameter(),)

    def build(self, b):
        b.equation(b.port("out").u - b.port("in1").u * b.port("in2").u)
