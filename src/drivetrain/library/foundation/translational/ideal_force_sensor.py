"""Ideal force sensor."""

from drivetrain.core import Component, SignalOut, Translational


class IdealForceSensor(Component):
    """A rigid link between R and C that reports the force passing through it.

    Kinematics: v_R = v_C.  Forces: f_C = -f_R, and the output F = f_R, the through variable at
    R, i.e. the sign a spring in its place would show as f (a force source pushing R forward
    against a mass on C reads F > 0).  It neither stores, dissipates nor supplies energy.
    """

    library = "foundation/translational"
    ports = (Translational("R", "port R"), Translational("C", "port C"),
             SignalOut("F", "N", "measured force"))

    def build(self, b):
        R, C, F = b.port("R"), b.port("C"), b.port("F").u
        b.equation(R.v - C.v)
        b.equation(R.f + C.f)
        b.equation(F - R.f)
