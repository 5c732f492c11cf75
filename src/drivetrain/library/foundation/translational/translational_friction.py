"""Translational friction: Stribeck, Coulomb and viscous, regularised at zero velocity."""

import math

import casadi as ca

from drivetrain.core import Param, TwoPortTranslational, rules


class TranslationalFriction(TwoPortTranslational):
    """Velocity-dependent friction force between R and C, with no stick state.

    With v = v_R - v_C, F_brk the breakaway force, F_C the Coulomb force, c the viscous
    coefficient and v_brk the breakaway velocity:

        f = sqrt(2e) (F_brk - F_C) exp(-(v/v_St)^2) (v/v_St) + F_C tanh(v/v_Coul) + c v,

    v_St = sqrt(2) v_brk (the Stribeck hump peaks at v = v_brk, where f is close to
    F_brk + c v_brk) and v_Coul = v_brk / 10 (the width of the tanh that smooths the Coulomb
    step).  f is odd in v and has the sign of v, so its power f * v is all dissipated (logged
    as ``power_dissipated``).  f is the through variable at R (f_C = -f).  Rules:
    F_brk >= F_C >= 0, c >= 0, v_brk > 0.
    """

    library = "foundation/translational"
    parameters = (
        Param("breakaway_friction_force", 25.0, "N", "Breakaway friction force",
              rule=rules.nonnegative()),
        Param("coulomb_friction_force", 20.0, "N", "Coulomb friction force",
              rule=rules.nonnegative()),
        Param("viscous_friction_coefficient", 100.0, "N/(m/s)", "Viscous friction coefficient",
              rule=rules.nonnegative()),
        Param("breakaway_friction_velocity", 0.1, "m/s", "Breakaway friction velocity",
              rule=rules.positive()),
    )

    def validate(self):
        if self.values["breakaway_friction_force"] < self.values["coulomb_friction_force"]:
            raise self.error(
                "Breakaway friction force must be greater than or equal to the Coulomb friction "
                f"force ({self.values['coulomb_friction_force']:g} N), got "
                f"{self.values['breakaway_friction_force']:g} N", "breakaway_friction_force")

    def relation(self, b, v, f, x):
        p = b.p
        v_st = math.sqrt(2.0) * p.breakaway_friction_velocity
        v_coul = p.breakaway_friction_velocity / 10.0
        ratio = v / v_st
        hump = p.breakaway_friction_force - p.coulomb_friction_force
        stribeck = math.sqrt(2.0 * math.e) * hump * ca.exp(-ratio * ratio) * ratio
        coulomb = p.coulomb_friction_force * ca.tanh(v / v_coul)
        viscous = p.viscous_friction_coefficient * v
        b.equation(f - (stribeck + coulomb + viscous))
        b.energy(dissipated=b.output("power_dissipated", f * v, "W"))
