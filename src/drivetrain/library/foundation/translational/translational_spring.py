"""Linear translational spring between ports R and C."""

from drivetrain.core import Param, TwoPortTranslational, rules


class TranslationalSpring(TwoPortTranslational):
    """Ideal linear spring: f = k * x.

    x is the deformation of R relative to C: dx/dt = v = v_R - v_C, starting at the initial
    deformation.  f is the through variable at R (f_R = f, f_C = -f): a stretched spring
    (x > 0) pulls R back towards C.  Holds the potential energy k*x^2/2.
    """

    library = "foundation/translational"
    with_displacement = True
    displacement_start = "initial_deformation"
    parameters = (
        Param("spring_rate", 1000.0, "N/m", "Spring rate", rule=rules.nonnegative()),
        Param("initial_deformation", 0.0, "m", "Initial deformation"),
    )

    def relation(self, b, v, f, x):
        b.equation(f - b.p.spring_rate * x)
        b.energy(stored=0.5 * b.p.spring_rate * x * x)
