"""Saturation: a physical signal limited to a band."""

import casadi as ca

from drivetrain.core import Param, SignalIn, SignalOut
from drivetrain.library.foundation.signals._math import MathBlock, unit_parameter


class Saturation(MathBlock):
    """out = min(max(in, lower_limit), upper_limit) (SI numbers); upper_limit > lower_limit."""

    ports = (SignalIn("in"), SignalOut("out"))
    parameters = (
        Param("upper_limit", 0.5, "1", "Upper limit (SI)"),
        Param("lower_limit", -0.5, "1", "Lower limit (SI)"),
        unit_parameter(),
    )

    def validate(self):
        upper, lower = self.values["upper_limit"], self.values["lower_limit"]
        if not upper > lower:
            raise self.error(f"must be greater than the lower limit ({lower:g}), got {upper:g}",
                             "upper_limit")

    def build(self, b):
        u = b.port("in").u
        b.equation(b.port("out").u - ca.fmin(ca.fmax(u, b.p.lower_limit), b.p.upper_limit))
