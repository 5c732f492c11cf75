"""Inertia: a rigid rotating body on one port."""

from drivetrain.core import Component, Param, Rotational, rules


class Inertia(Component):
    """Rotational inertia J on port I: J * dw/dt = t_I; phi is its angle, starting at 0.

    Stored energy J*w^2/2.  The initial velocity is a must when it is set explicitly, and a
    guess (that constraints such as a gear on the same shaft may override) otherwise.
    """

    library = "foundation/rotational"
    ports = (Rotational("I", "flange"),)
    parameters = (
        Param("inertia", 0.01, "kg*m^2", "Inertia", rule=rules.positive()),
        Param("initial_velocity", 0.0, "rad/s", "Initial velocity"),
    )

    def build(self, b):
        port = b.port("I")
        w = b.state("w", "rad/s", start="initial_velocity")
        b.equation(w - port.w)
        phi = b.state("phi", "rad", start=0.0)
        b.equation(b.der(phi) - w)
        b.equation(b.p.inertia * b.der(w) - port.t)
        b.energy(stored=0.5 * b.p.inertia * w * w)
