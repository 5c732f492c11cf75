"""Quotient of two physical signals."""

import casadi as ca

from drivetrain.core import SignalIn, SignalOut
from drivetrain.library.foundation.signals._math import MathBlock, unit_parameter


class Divide(MathBlock):
    """out = in1 / in2 (SI numbers); in2 must stay away from zero.

    Where in2 is exactly 0 (in practice only the initial guess of the consistent-state search,
    which starts every signal at 0) the block divides by 1 instead, so that the search can
    start; in a simulation a denominator that reaches 0 makes the output grow without bound.
    """

    ports = (SignalIn("in1"), SignalIn("in2"), SignalOut("out"))
    parameters = (unit_parameter(),)

    def build(self, b):
        denominator = b.port("in2").u
        safe = ca.if_else(denominator == 0, 1.0, denominator)
        b.equation(b.port("out").u - b.port("in1").u / safe)
