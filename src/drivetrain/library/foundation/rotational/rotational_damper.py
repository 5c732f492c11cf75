"""Rotational viscous damper between ports R and C."""

from drivetrain.core import Param, TwoPortRotational, rules


class RotationalDamper(TwoPortRotational):
    """Linear viscous damper: t = d * w with w = w_R - w_C; dissipates d * w^2."""

    library = "foundation/rotational"
    parameters = (
        Param("damping_coefficient", 0.001, "N*m/(rad/s)", "Damping coefficient",
              rule=rules.nonnegative()),
    )

    def relation(self, b, w, t, phi):
        b.equation(t - b.p.damping_coefficient * w)
        b.energy(dissipated=b.p.damping_coefficient * w * w)
