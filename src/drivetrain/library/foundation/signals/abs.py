"""Absolute value of a physical signal."""

import casadi as ca

from drivetrain.core import SignalIn, SignalOut
from drivetrain.library.foundation.signals._math import MathBlock, optional_unit, unit_parameter
from drivetrain.library.foundation.signals._tables import segment_crossings, segment_of

NEGATIVE, NON_NEGATIVE = -1, 0  # the pieces of a table with the one breakpoint 0


class Abs(MathBlock):
    """out = |in| (SI numbers).

    The sign of the input (``mode``) is decided at events: the input crossing 0 is a zero
    crossing, watched 1e-9 beyond 0, so that the rate of the output (+-d in/dt) never jumps
    inside a step.
    """

    ports = (SignalIn("in"), SignalOut("out"))
    parameters = (unit_parameter(),)

    def build(self, b):
        u = b.port("in").u
        mode = b.mode("mode", initial=NON_NEGATIVE, log=False)
        b.equation(b.port("out").u - ca.if_else(mode == NEGATIVE, -u, u))
        b.output("input", u, optional_unit(self.values["unit"]) or "1", log=False)
        for crossing in segment_crossings(u, ca.SX(0.0), mode):
            b.zero_crossing(crossing, "zero")

    def transition(self, state):
        current = int(state.mode("mode"))
        new = segment_of(state["input"], (0.0,), current)
        return {"mode": new} if new != current else None
