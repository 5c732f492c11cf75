"""Wheel and axle: converts rotation at A into translation at P."""

from drivetrain.core import Choice, Component, Param, Rotational, Translational, rules


class WheelAndAxle(Component):
    """A wheel of radius r on an axle: the rim point P moves with v_P = s * r * w_A.

    s = +1 for ``axle_up`` and -1 for ``axle_down``.  The torque follows from power
    conservation, t_A * w_A + f_P * v_P = 0 (through variables are what the network applies to
    the block), i.e. t_A = -s * r * f_P: the torque at A is r times the force at P.  The wheel
    is ideal: massless and lossless, no energy is stored, dissipated or supplied.  Logged:
    w = w_A and v = v_P.
    """

    library = "foundation/translational"
    ports = (Rotational("A", "axle"), Translational("P", "rim point"))
    parameters = (
        Param("wheel_radius", 0.05, "m", "Wheel radius", rule=rules.positive()),
        Choice("mounting", ("axle_up", "axle_down"), "Mounting", default="axle_up"),
    )

    def build(self, b):
        A, P = b.port("A"), b.port("P")
        sign = 1.0 if b.option("mounting") == "axle_up" else -1.0
        r = b.p.wheel_radius
        w = b.variable("w", "rad/s")
        v = b.variable("v", "m/s")
        b.equation(w - A.w)
        b.equation(v - P.v)
        b.equation(v - sign * r * w)
        b.equation(A.t + sign * r * P.f)
