"""Linear viscous damper between ports R and C."""

from drivetrain.core import Param, TwoPortTranslational, rules


class TranslationalDamper(TwoPortTranslational):
    """Viscous damper: the force is proportional to the relative velocity, f = d * v.

    v = v_R - v_C and f is the through variable at R (f_C = -f), so the damper resists relative
    motion.  All of its power d*v^2 becomes heat.
    """

    library = "foundation/translational"
    parameters = (
        Param("damping_coefficient", 100.0, "N/(m/s)", "Damping coefficient",
              rule=rules.nonnegative()),
    )

    def relation(self, b, v, f, x):
        d = b.p.damping_coefficient
        b.equation(f - d * v)
        b.energy(dissipated=d * v * v)
