"""Rotational spring between ports R and C."""

from drivetrain.core import Param, TwoPortRotational, rules


class RotationalSpring(TwoPortRotational):
    """Ideal torsional spring: t = k * phi, with phi the deformation (R relative to C).

    d(phi)/dt = w = w_R - w_C, phi(0) = initial deformation; the torque t acts on R as the
    through variable t_R = t (and t_C = -t).  Stored energy k*phi^2/2.
    """

    library = "foundation/rotational"
    with_displacement = True
    displacement_start = "initial_deformation"
    parameters = (
        Param("spring_rate", 10.0, "N*m/rad", "Spring rate", rule=rules.nonnegative()),
        Param("initial_deformation", 0.0, "rad", "Initial deformation"),
    )

    def relation(self, b, w, t, phi):
        b.equation(t - b.p.spring_rate * phi)
        b.energy(stored=0.5 * b.p.spring_rate * phi * phi)
