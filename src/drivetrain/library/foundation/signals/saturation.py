"""Saturation: a physical signal limited to a band."""

import casadi as ca

from drivetrain.core import Param, SignalIn, SignalOut
from drivetrain.library.foundation.signals._math import MathBlock, optional_unit, unit_parameter
from drivetrain.library.foundation.signals._tables import segment_crossings, segment_of

# the pieces, numbered as those of a table with the breakpoints (lower_limit, upper_limit)
LOWER, LINEAR, UPPER = -1, 0, 1


class Saturation(MathBlock):
    """out = min(max(in, lower_limit), upper_limit) (SI numbers); upper_limit > lower_limit.

    Which of the three pieces holds (``mode``: lower limit, linear, upper limit) is decided at
    events: the input crossing a limit is a zero crossing, and between two events the equation
    is that of one piece, so that its rate (d out/dt = d in/dt, or 0 when limited) never jumps
    inside a step.  A model that differentiates the output (a torque source on a spring: the
    spring's velocity is the torque's rate over the stiffness) gets its velocity jump at the
    event.

    The crossings are watched 1e-9 of the limit (absolute for limits below 1) outside the
    piece that holds: an input that starts on a limit, or that the re-initialisation at an
    event leaves a round-off on either side of it, does not switch back and forth.
    """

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
        upper, lower = b.p.upper_limit, b.p.lower_limit
        mode = b.mode("mode", initial=LINEAR,
                      labels={LINEAR: "linear", UPPER: "upper limit", LOWER: "lower limit"})
        b.equation(b.port("out").u - ca.if_else(mode == UPPER, upper,
                                                ca.if_else(mode == LOWER, lower, u)))
        b.output("input", u, optional_unit(self.values["unit"]) or "1", log=False)
        below, above = segment_crossings(u, ca.vertcat(lower, upper), mode)
        b.zero_crossing(below, "lower limit")
        b.zero_crossing(above, "upper limit")

    def transition(self, state):
        current = int(state.mode("mode"))
        limits = (self.values["lower_limit"], self.values["upper_limit"])
        new = segment_of(state["input"], limits, current)
        return {"mode": new} if new != current else None
