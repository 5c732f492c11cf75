"""Planet-Planet: an inner planet Pi meshing with an outer planet Po, both held by a carrier C."""

from drivetrain.core import Choice, Component, Param, Rotational, rules
from drivetrain.library.gears._losses import mesh_torques

CONSTANT = {"friction_model": "constant_efficiency"}


class PlanetPlanet(Component):
    """External mesh of inner planet Pi and outer planet Po, both axles fixed in the carrier C.

    With g = N_Po/N_Pi (``outer_planet_to_inner_planet_teeth_ratio``) and the velocities
    relative to the carrier u_Pi = w_Pi - w_C, u_Po = w_Po - w_C, the mesh imposes::

        u_Pi + g * u_Po = 0,   i.e.   (1 + g) * w_C = w_Pi + g * w_Po

    (the reference's key constraint; the geometry is r_C = r_Po + r_Pi).  Its reaction lam is
    the ideal mesh torque at the inner planet.  The ideal torques are the transpose of the
    constraint, t_Pi = lam, t_Po = g * lam and t_C = -(1 + g) * lam: they add up to zero (the
    element is massless) and t_Pi w_Pi + t_Po w_Po + t_C w_C = 0 exactly.  Through variables are
    what the network applies to the gear.  Note on signs: the reference prints the torque
    transfer as g * tau_Pi + tau_Po = 0; in our convention that would not conserve power with
    the constraint above, so we follow power conservation (t_Po = g * t_Pi) instead.

    ``constant_efficiency``: the shared mesh rule of ``gears/_losses.py`` with (wheel 1,
    wheel 2) = (Pi, Po) and the carrier-relative velocities: whichever planet power leaves the
    mesh through gets eta (``ordinary_efficiency``) times the power that enters at the other
    one, in both flow directions (model-format.md, "Clarifications").  The flow direction is the
    sign of the power lam * u_Pi entering at the inner planet; the loss fades out near
    standstill through 1 - (1 - eta) * tanh(4 |u_Pi| / w_th) with w_th the inner
    planet-carrier velocity threshold.  The carrier always takes t_C = -(t_Pi + t_Po).

    Viscous losses: the inner planet-carrier coefficient mu_Pi adds mu_Pi * u_Pi to t_Pi (and
    its reaction to t_C).  The block dissipates t_Pi w_Pi + t_Po w_Po + t_C w_C, logged as
    ``power_dissipated``.
    """

    library = "gears/planetary_subcomponents"
    ports = (Rotational("C", "carrier"), Rotational("Po", "outer planet gear wheel"),
             Rotational("Pi", "inner planet gear wheel"))
    parameters = (
        Param("outer_planet_to_inner_planet_teeth_ratio", 2.0, "1",
              "Outer planet (Po) to inner planet (Pi) teeth ratio", rule=rules.positive()),
        Choice("friction_model", ("no_meshing_losses", "constant_efficiency"), "Friction model"),
        Param("ordinary_efficiency", 0.98, "1", "Ordinary efficiency",
              rule=rules.in_range(0.0, 1.0, low_open=True), visible=CONSTANT),
        Param("inner_planet_carrier_velocity_threshold", 0.01, "rad/s",
              "Inner planet-carrier velocity threshold", rule=rules.positive(), visible=CONSTANT),
        Param("inner_planet_carrier_viscous_friction_coefficient", 0.0, "N*m/(rad/s)",
              "Inner planet-carrier viscous friction coefficient", rule=rules.nonnegative()),
    )

    def build(self, b):
        C, Po, Pi = b.port("C"), b.port("Po"), b.port("Pi")
        g = b.p.outer_planet_to_inner_planet_teeth_ratio
        u_Pi, u_Po = Pi.w - C.w, Po.w - C.w
        c_Pi, c_Po = 1.0, g
        lam = b.constraint("lam", c_Pi * u_Pi + c_Po * u_Po, "N*m")
        if b.option("friction_model") == "constant_efficiency":
            eta = b.p.ordinary_efficiency
            t_Pi, t_Po = mesh_torques(lam, c_Pi, u_Pi, c_Po, u_Po, eta, eta, u_Pi,
                                      b.p.inner_planet_carrier_velocity_threshold)
        else:
            t_Pi, t_Po = c_Pi * lam, c_Po * lam
        b.equation(Pi.t - (t_Pi + b.p.inner_planet_carrier_viscous_friction_coefficient * u_Pi))
        b.equation(Po.t - t_Po)
        b.equation(C.t + Pi.t + Po.t)
        loss = Pi.t * Pi.w + Po.t * Po.w + C.t * C.w
        b.output("power_dissipated", loss, "W")
        b.energy(dissipated=loss)
