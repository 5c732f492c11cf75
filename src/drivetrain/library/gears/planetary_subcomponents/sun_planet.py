"""Sun-Planet: a sun wheel S meshing with a planet wheel P that is held by a carrier C."""

from drivetrain.core import Choice, Component, Param, Rotational, rules
from drivetrain.library.gears._losses import mesh_torques

CONSTANT = {"friction_model": "constant_efficiency"}


class SunPlanet(Component):
    """External mesh of sun S and planet P, the planet's axle fixed in the carrier C.

    With g = N_P/N_S (``planet_to_sun_teeth_ratio``) and the velocities relative to the
    carrier u_S = w_S - w_C, u_P = w_P - w_C, the mesh imposes::

        u_S + g * u_P = 0,   i.e.   w_S = -g * w_P + (1 + g) * w_C

    (the reference's key constraint; the geometry is r_C = r_S + r_P).  Its reaction lam is the
    ideal mesh torque at the sun.  The ideal torques are the transpose of the constraint,
    t_S = lam, t_P = g * lam and t_C = -(1 + g) * lam, so the three torques add up to zero
    (the element is massless) and t_S w_S + t_P w_P + t_C w_C = 0 exactly.  Through variables
    are what the network applies to the gear.  Note on signs: the reference prints the torque
    transfer as g * tau_S + tau_P = 0; in our convention that would not conserve power with the
    constraint above, so we follow power conservation (t_P = g * t_S) instead.

    ``constant_efficiency``: the shared mesh rule of ``gears/_losses.py`` with (wheel 1,
    wheel 2) = (S, P) and the carrier-relative velocities: whichever of S and P power leaves
    the mesh through gets eta (``ordinary_efficiency``) times the power that enters at the
    other one, in both flow directions (model-format.md, "Clarifications").  The flow direction
    is the sign of the power lam * u_S entering at the sun; the loss fades out near standstill
    through 1 - (1 - eta) * tanh(4 |u_S| / w_th) with w_th the sun-carrier velocity threshold.
    The carrier always takes t_C = -(t_S + t_P).

    Viscous losses: the sun-carrier coefficient mu_S adds mu_S * u_S to t_S (and its reaction
    to t_C).  The block dissipates t_S w_S + t_P w_P + t_C w_C (= t_S u_S + t_P u_P), logged as
    ``power_dissipated``.
    """

    library = "gears/planetary_subcomponents"
    ports = (Rotational("C", "carrier"), Rotational("P", "planet gear wheel"),
             Rotational("S", "sun gear wheel"))
    parameters = (
        Param("planet_to_sun_teeth_ratio", 2.0, "1", "Planet (P) to sun (S) teeth ratio",
              rule=rules.greater_than(1.0)),
        Choice("friction_model", ("no_meshing_losses", "constant_efficiency"), "Friction model"),
        Param("ordinary_efficiency", 0.98, "1", "Ordinary efficiency",
              rule=rules.in_range(0.0, 1.0, low_open=True), visible=CONSTANT),
        Param("sun_carrier_velocity_threshold", 0.01, "rad/s", "Sun-carrier velocity threshold",
              rule=rules.positive(), visible=CONSTANT),
        Param("sun_carrier_viscous_friction_coefficient", 0.0, "N*m/(rad/s)",
              "Sun-carrier viscous friction coefficient", rule=rules.nonnegative()),
    )

    def planet_sense(self, b):
        """+1: the planet turns against the sun relative to the carrier (u_S + g u_P = 0)."""
        return 1.0

    def build(self, b):
        C, P, S = b.port("C"), b.port("P"), b.port("S")
        g = b.p.planet_to_sun_teeth_ratio
        u_S, u_P = S.w - C.w, P.w - C.w
        c_S, c_P = 1.0, self.planet_sense(b) * g
        lam = b.constraint("lam", c_S * u_S + c_P * u_P, "N*m")
        if b.option("friction_model") == "constant_efficiency":
            eta = b.p.ordinary_efficiency
            t_S, t_P = mesh_torques(lam, c_S, u_S, c_P, u_P, eta, eta, u_S,
                                    b.p.sun_carrier_velocity_threshold)
        else:
            t_S, t_P = c_S * lam, c_P * lam
        b.equation(S.t - (t_S + b.p.sun_carrier_viscous_friction_coefficient * u_S))
        b.equation(P.t - t_P)
        b.equation(C.t + S.t + P.t)
        loss = S.t * S.w + P.t * P.w + C.t * C.w
        b.output("power_dissipated", loss, "W")
        b.energy(dissipated=loss)
