"""Absolute value of a physical signal."""

import casadi as ca

from drivetrain.core import SignalIn, SignalOut
from drivetrain.library.foundation.signals._math import MathBlock, unit_parameter


class Abs(MathBlock):
    """out = |in| (SI numbers)."""

    ports = (SignalIn("in"), SignalOut("out"))
    parameters = (unit_parameter(),)

    def build(self, b):
        b.equation(b.port("out").u - ca.fabs(b.port("in").u))
