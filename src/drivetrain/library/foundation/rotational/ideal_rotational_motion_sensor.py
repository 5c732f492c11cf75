"""Ideal sensor of relative angular velocity and angle between ports R and C."""

from drivetrain.core import Component, Param, Rotational, SignalOut


class IdealRotationalMotionSensor(Component):
    """Measures the motion of R relative to C and transmits no torque (t_R = t_C = 0).

    W = w_R - w_C (rad/s); A is the relative angle (rad), a state with dA/dt = w_R - w_C and
    A(0) = ``initial_angle``.
    """

    library = "foundation/rotational"
    ports = (Rotational("R", "measured port"), Rotational("C", "reference port"),
             SignalOut("W", "rad/s", "relative angular velocity"),
             SignalOut("A", "rad", "relative angle"))
    parameters = (
        Param("initial_angle", 0.0, "rad", "Initial angle"),
    )

    def build(self, b):
        R, C = b.port("R"), b.port("C")
        W, A = b.port("W").u, b.port("A").u
        b.equation(R.t)
        b.equation(C.t)
        b.equation(W - (R.w - C.w))
        b.equation(b.der(A) - (R.w - C.w))
        b.initial(A, "initial_angle", label="initial angle")
