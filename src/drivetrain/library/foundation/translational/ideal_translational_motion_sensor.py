"""Ideal sensor of relative translational motion."""

from drivetrain.core import Component, Param, SignalOut, Translational


class IdealTranslationalMotionSensor(Component):
    """Measures the motion of R relative to C without touching it.

    Output V = v_R - v_C; output P is the relative position, dP/dt = V with
    P(0) = ``initial_position``.  It transmits no force (f_R = f_C = 0), so it neither stores,
    dissipates nor supplies energy.
    """

    library = "foundation/translational"
    ports = (Translational("R", "measured port"), Translational("C", "reference port"),
             SignalOut("V", "m/s", "relative velocity"), SignalOut("P", "m", "relative position"))
    parameters = (
        Param("initial_position", 0.0, "m", "Initial position"),
    )

    def build(self, b):
        R, C = b.port("R"), b.port("C")
        V, P = b.port("V").u, b.port("P").u
        b.equation(R.f)
        b.equation(C.f)
        b.equation(V - (R.v - C.v))
        b.equation(b.der(P) - V)
        b.initial(P, "initial_position", label="P")
