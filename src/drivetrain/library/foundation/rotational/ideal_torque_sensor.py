"""Ideal torque sensor: a rigid connection between R and C that measures the torque through it."""

from drivetrain.core import Component, Rotational, SignalOut


class IdealTorqueSensor(Component):
    """Rigid joint w_R = w_C that reports the torque it transmits.

    T = t_R, the through variable at R: the sign a spring in its place would show as its t
    (positive when R is twisted forward relative to C); t_C = -t_R.  No energy is stored,
    dissipated or supplied.
    """

    library = "foundation/rotational"
    ports = (Rotational("R", "base"), Rotational("C", "follower"),
             SignalOut("T", "N*m", "transmitted torque"))

    def build(self, b):
        R, C, T = b.port("R"), b.port("C"), b.port("T").u
        b.equation(R.w - C.w)
        b.equation(T - R.t)
        b.equation(C.t + R.t)
