"""Mass: a rigid body moving along a line, on one port."""

from drivetrain.core import Component, Param, Translational, rules


class Mass(Component):
    """Point mass m on port M, moving along one axis.

    Newton's second law with our through-variable convention: m * dv/dt = f_M, where f_M is the
    force the network applies to the mass at M.  The velocity v equals the node velocity and x
    is the distance travelled, dx/dt = v with x(0) = 0.  The initial velocity is a must when it
    is set explicitly and a guess otherwise.  Kinetic energy m*v^2/2 is declared as stored.
    """

    library = "foundation/translational"
    ports = (Translational("M", "mass port"),)
    parameters = (
        Param("mass", 1.0, "kg", "Mass", rule=rules.positive()),
        Param("initial_velocity", 0.0, "m/s", "Initial velocity"),
    )

    def build(self, b):
        port = b.port("M")
        v = b.state("v", "m/s", start="initial_velocity")
        b.equation(v - port.v)
        x = b.state("x", "m", start=0.0)
        b.equation(b.der(x) - v)
        b.equation(b.p.mass * b.der(v) - port.f)
        b.energy(stored=0.5 * b.p.mass * v * v)
