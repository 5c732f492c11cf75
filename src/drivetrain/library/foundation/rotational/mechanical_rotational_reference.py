"""The rotational ground: a port whose angular velocity is zero."""

from drivetrain.core import Component, Rotational


class MechanicalRotationalReference(Component):
    """Fixed reference frame: w_W = 0; it takes whatever torque the network applies."""

    library = "foundation/rotational"
    ports = (Rotational("W", "reference"),)

    def build(self, b):
        b.equation(b.port("W").w)
