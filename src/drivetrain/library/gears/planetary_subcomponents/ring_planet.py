"""Ring-Planet: a planet wheel P, held by a carrier C, meshing inside a ring wheel R."""

from drivetrain.core import Choice, Component, Param, Rotational, rules
from drivetrain.library.gears._losses import mesh_torques

CONSTANT = {"friction_model": "constant_efficiency"}


class RingPlanet(Component):
    """Internal mesh of planet P and ring R, the planet's axle fixed in the carrier C.

    With g = N_R/N_P (``ring_to_planet_teeth_ratio``, greater than one) and the velocities
    relative to the carrier u_P = w_P - w_C, u_R = w_R - w_C, the mesh imposes::

        u_P - g * u_R = 0,   i.e.   g * w_R = w_P + (g - 1) * w_C

    (the reference's key constraint; the geometry is r_R = r_C + r_P).  Its reaction lam is the
    ideal mesh torque at the planet.  The ideal torques are the transpose of the constraint,
    t_P = lam, t_R = -g * lam and t_C = (g - 1) * lam: they add up to zero (the element is
    massless) and t_P w_P + t_R w_R + t_C w_C = 0 exactly.  This is the reference's torque
    transfer g * tau_P + tau_R = 0.  Through variables are what the network applies to the
    gear.

    ``constant_efficiency``: the shared mesh rule of ``gears/_losses.py`` with (wheel 1,
    wheel 2) = (P, R) and the carrier-relative velocities: whichever of P and R power leaves
    the mesh through gets eta (``ordinary_efficiency``) times the power that enters at the
    other one, in both flow directions (model-format.md, "Clarifications").  The flow direction
    is the sign of the power lam * u_P entering at the planet; the loss fades out near
    standstill through 1 - (1 - eta) * tanh(4 |u_P| / w_th) with w_th the planet-carrier
    velocity threshold.  The carrier always takes t_C = -(t_P + t_R).

    Viscous losses: the planet-carrier coefficient mu_P adds mu_P * u_P to t_P (and its
    reaction to t_C).  The block dissipates t_P w_P + t_R w_R + t_C w_C (= t_P u_P + t_R u_R),
    logged as ``power_dissipated``.
    """

    library = "gears/planetary_subcomponents"
    ports = (Rotational("C", "carrier"), Rotational("P", "planet gear wheel"),
             Rotational("R", "ring gear wheel"))
    parameters = (
        Param("ring_to_planet_teeth_ratio", 2.0, "1", "Ring (R) to planet (P) teeth ratio",
              rule=rules.greater_than(1.0)),
        Choice("friction_model", ("no_meshing_losses", "constant_efficiency"), "Friction model"),
        Param("ordinary_efficiency", 0.98, "1", "Ordinary efficiency",
              rule=rules.in_range(0.0, 1.0, low_open=True), visible=CONSTANT),
        Param("planet_carrier_velocity_threshold", 0.01, "rad/s",
              "Planet-carrier velocity threshold", rule=rules.positive(), visible=CONSTANT),
        Param("planet_carrier_viscous_friction_coefficient", 0.0, "N*m/(rad/s)",
              "Planet-carrier viscous friction coefficient", rule=rules.nonnegative()),
    )

    def build(self, b):
        C, P, R = b.port("C"), b.port("P"), b.port("R")
        g = b.p.ring_to_planet_teeth_ratio
        u_P, u_R = P.w - C.w, R.w - C.w
        c_P, c_R = 1.0, -g
        lam = b.constraint("lam", c_P * u_P + c_R * u_R, "N*m")
        if b.option("friction_model") == "constant_efficiency":
            eta = b.p.ordinary_efficiency
            t_P, t_R = mesh_torques(lam, c_P, u_P, c_R, u_R, eta, eta, u_P,
                                    b.p.planet_carrier_velocity_threshold)
        else:
            t_P, t_R = c_P * lam, c_R * lam
        b.equation(P.t - (t_P + b.p.planet_carrier_viscous_friction_coefficient * u_P))
        b.equation(R.t - t_R)
        b.equation(C.t + P.t + R.t)
        loss = P.t * P.w + R.t * R.w + C.t * C.w
        b.output("power_dissipated", loss, "W")
        b.energy(dissipated=loss)
