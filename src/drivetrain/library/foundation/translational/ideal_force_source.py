"""Ideal force source between ports R and C."""

from drivetrain.core import Component, SignalIn, Translational


class IdealForceSource(Component):
    """Pushes R forward relative to C with the commanded force S, whatever the motion.

    Through variables: f_R = -S and f_C = +S (the source acts on the network with +S at R and
    -S at C), so S > 0 accelerates a mass on R forward when C is grounded.  Logged: f = S, the
    commanded force, and v = v_R - v_C.  The power it puts into the network is f * v.
    """

    library = "foundation/translational"
    ports = (Translational("R", "driven port"), Translational("C", "reference port"),
             SignalIn("S", "N", "force command"))

    def build(self, b):
        R, C, S = b.port("R"), b.port("C"), b.port("S").u
        f = b.variable("f", "N")
        v = b.variable("v", "m/s")
        b.equation(f - S)
        b.equation(v - (R.v - C.v))
        b.equation(R.f + f)
        b.equation(C.f - f)
        b.energy(supplied=f * v)
