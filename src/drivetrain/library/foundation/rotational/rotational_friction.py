"""Rotational friction: Stribeck, Coulomb and viscous friction between ports R and C."""

import math

import casadi as ca

from drivetrain.core import Param, TwoPortRotational, rules


class RotationalFriction(TwoPortRotational):
    """Velocity-dependent friction torque between R and C (no stick state).

    With w = w_R - w_C, T_brk the breakaway and T_C the Coulomb friction torque, f the viscous
    coefficient and w_brk the breakaway friction velocity:

        t = sqrt(2e) * (T_brk - T_C) * exp(-(w/w_St)^2) * (w/w_St)
            + T_C * tanh(w/w_Coul) + f * w,
        w_St = w_brk * sqrt(2),  w_Coul = w_brk / 10,

    the usual curve (as in Simscape's Rotational Friction): the Stribeck term peaks at
    w = w_brk, where t = T_brk + f*w_brk (to within T_C*(1 - tanh 10)); for |w| >> w_brk,
    t -> T_C*sign(w) + f*w.  The tanh regularises the Coulomb step near zero velocity, so the
    friction holds no stuck state (use the clutch blocks for locking).  t acts as the through
    variable at R (t_R = t, t_C = -t) and opposes the relative motion; the dissipated power t*w
    (>= 0) is logged as ``power_dissipated``.  Rules: T_brk >= T_C >= 0, f >= 0, w_brk > 0.
    """

    library = "foundation/rotational"
    parameters = (
        Param("breakaway_friction_torque", 25.0, "N*m", "Breakaway friction torque",
              rule=rules.nonnegative()),
        Param("coulomb_friction_torque", 20.0, "N*m", "Coulomb friction torque",
              rule=rules.nonnegative()),
        Param("viscous_friction_coefficient", 0.001, "N*m/(rad/s)",
              "Viscous friction coefficient", rule=rules.nonnegative()),
        Param("breakaway_friction_velocity", 0.1, "rad/s", "Breakaway friction velocity",
              rule=rules.positive()),
    )

    def validate(self):
        breakaway = self.values["breakaway_friction_torque"]
        coulomb = self.values["coulomb_friction_torque"]
        if breakaway < coulomb:
            raise self.error(
                f"Breakaway friction torque must be greater than or equal to the Coulomb friction "
                f"torque ({coulomb:g} N*m), got {breakaway:g} N*m", "breakaway_friction_torque")

    def relation(self, b, w, t, phi):
        t_brk, t_c = b.p.breakaway_friction_torque, b.p.coulomb_friction_torque
        f, w_brk = b.p.viscous_friction_coefficient, b.p.breakaway_friction_velocity
        w_st = w_brk * math.sqrt(2.0)
        w_coul = w_brk / 10.0
        x = w / w_st
        stribeck = math.sqrt(2.0 * math.e) * (t_brk - t_c) * ca.exp(-x * x) * x
        b.equation(t - (stribeck + t_c * ca.tanh(w / w_coul) + f * w))
        b.energy(dissipated=b.output("power_dissipated", t * w, "W"))
