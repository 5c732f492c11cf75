"""The translational ground."""

from drivetrain.core import Component, Translational


class MechanicalTranslationalReference(Component):
    """A fixed point in space: its port V does not move (v_V = 0) and reacts any force.

    It holds, takes and gives no energy (its velocity is zero).
    """

    library = "foundation/translational"
    ports = (Translational("V", "reference"),)

    def build(self, b):
        b.equation(b.port("V").v)
