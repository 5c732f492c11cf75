"""Saturation: a physical signal limited to a band."""

import casadi as ca

from drivetrain.core import Param, SignalIn, SignalOut
from drivetrain.library.foundation.signals._math import MathBlock, optional_unit, unit_parameter

LINEAR, UPPER, LOWER = 0, 1, -1
ON_LIMIT = 1e-9  # relative to the limit (absolute below 1): "on the limit"


class Saturation(MathBlock):
    """out = min(max(in, lower_limit), upper_limit) (SI numbers); upper_limit > lower_limit.

    Which of the three pieces holds (``mode``: linear, upper limit, lower limit) is decided at
    events: the input reaching a limit is a zero crossing, and between two events the equation
    is that of one piece, so that its rate (d out/dt = d in/dt, or 0 when limited) never jumps
    inside a step.  A model that differentiates the output (a torque source on a spring: the
    spring's velocity is the torque's rate over the stiffness) gets its velocity jump at the
    event.

    A limit is left again once the input is back inside it by 2e-9 of the limit (absolute for
    limits below 1): the state re-initialised at the event may sit a round-off on either side
    of the limit, and this hysteresis keeps it from switching straight back.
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
        # on a limit, its crossing is watched a band inside it (the way back)
        band_upper, band_lower = _band(upper), _band(lower)
        b.zero_crossing(ca.if_else(mode == UPPER, u - (upper - 2 * band_upper), u - upper),
                        "upper limit")
        b.zero_crossing(ca.if_else(mode == LOWER, u - (lower + 2 * band_lower), u - lower),
                        "lower limit")

    def transition(self, state):
        u, current = state["input"], int(state.mode("mode"))
        upper, lower = self.values["upper_limit"], self.values["lower_limit"]
        new = _piece(u, upper, lower, current)
        return {"mode": new} if new != current else None


def _band(limit):
    """The width of "on the limit" (a number, or an expression of the limit's symbol)."""
    return ON_LIMIT * ca.fmax(1.0, ca.fabs(limit))


def _piece(u, upper, lower, current):
    """The piece that holds for input u: a limit is reached within half its band and left
    once the input is a band inside it (the zero crossings sit at the limit and, while on it,
    two bands inside)."""
    if u >= upper - _band(upper) / 2 or (current == UPPER and u > upper - _band(upper)):
        return UPPER
    if u <= lower + _band(lower) / 2 or (current == LOWER and u < lower + _band(lower)):
        return LOWER
    return LINEAR
