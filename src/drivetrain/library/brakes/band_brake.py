"""Band Brake: a flexible band tightened around a rotating drum by an actuating force."""

import casadi as ca

from drivetrain.core import Component, Param, Rotational, SignalIn, rules


class BandBrake(Component):
    """Braking torque of a band wrapped around the drum on shaft S, pulled by the force F.

    With the band's tense-branch force F_TB = F_A * exp(mu * phi) (the capstan relation for the
    contact friction coefficient mu and the wrap angle phi), the braking torque is

        T = (F_TB - F_A) * r_D + mu_visc * w = F_A * (exp(mu * phi) - 1) * r_D + mu_visc * w,
        F_A = F * tanh(4 w / w_th),

    r_D the drum radius, mu_visc the viscous friction coefficient, w the shaft velocity and w_th
    the angular velocity threshold: the tanh makes the friction pass smoothly through zero
    velocity (no stick state).  T is the through variable at S (t_S = T, logged as ``t``): it
    opposes the rotation.  The brake turns all of T * w into heat (``power_dissipated``).

    Choices where the reference is silent or slips: a band cannot push, so a negative force
    signal brakes like zero force (F is taken as max(F, 0)); the wrap angle's default, printed
    as "130 mm", is 130 deg.
    """

    library = "brakes"
    ports = (SignalIn("F", "N", "belt tensioning force"),
             Rotational("S", "drum shaft"))
    parameters = (
        Param("drum_radius", 150.0, "mm", "Drum radius", rule=rules.positive()),
        Param("wrap_angle", 130.0, "deg", "Wrap angle", rule=rules.positive()),
        Param("viscous_friction_coefficient", 0.01, "N*m/(rad/s)",
              "Viscous friction coefficient", rule=rules.nonnegative()),
        Param("contact_friction_coefficient", 0.3, "1", "Contact friction coefficient",
              rule=rules.positive()),
        Param("angular_velocity_threshold", 0.01, "rad/s", "Angular velocity threshold",
              rule=rules.positive()),
    )

    def build(self, b):
        p = b.p
        shaft = b.port("S")
        w = b.variable("w", "rad/s")
        b.equation(w - shaft.w)
        force = ca.fmax(b.port("F").u, 0.0) * ca.tanh(4.0 * w / p.angular_velocity_threshold)
        gain = (ca.exp(p.contact_friction_coefficient * p.wrap_angle) - 1.0) * p.drum_radius
        t = b.variable("t", "N*m")
        b.equation(t - (force * gain + p.viscous_friction_coefficient * w))
        b.equation(shaft.t - t)
        dissipated = b.output("power_dissipated", t * w, "W")
        b.energy(dissipated=dissipated)
