"""Gain: a physical signal times a constant."""

from drivetrain.core import Param, SignalIn, SignalOut
from drivetrain.library.foundation.signals._math import MathBlock, unit_parameter


class Gain(MathBlock):
    """out = gain * in (SI numbers)."""

    ports = (SignalIn("in"), SignalOut("out"))
    parameters = (
        Param("gain", 1.0, "1", "Gain"),
        unit_parameter(),
    )

    def build(self, b):
        b.equation(b.port("out").u - b.p.gain * b.port("in").u)
