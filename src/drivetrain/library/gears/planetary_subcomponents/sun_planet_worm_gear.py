"""Sun-Planet Worm Gear: a worm W, carried by a carrier C, driving a sun wheel S."""

import math

from drivetrain.core import Choice, Component, Param, Rotational, rules
from drivetrain.library.gears._losses import (
    mesh_torques, require_driving_thread, thread_mesh_efficiencies)

CONSTANT = {"friction_model": "constant_efficiency"}
GEOMETRY = {"friction_model": "constant_efficiency",
            "friction_parametrization": "friction_coefficient_and_geometrical_parameters"}
EFFICIENCIES = {"friction_model": "constant_efficiency", "friction_parametrization": "efficiencies"}

_ACUTE = rules.Rule(lambda x: 0.0 < x < math.pi / 2, "must be greater than 0 and less than 90 deg")


class SunPlanetWormGear(Component):
    """Worm W on an axle fixed in the carrier C, meshing with the sun S; two degrees of freedom.

    The worm's axis is square to the main axis, so its port velocity w_W is its spin about its
    own axle in the carrier.  With the signed ratio R = +R_WG for a ``right_handed`` worm and
    R = -R_WG for a ``left_handed`` one (``gear_ratio`` R_WG = worm speed / sun speed, both
    relative to the carrier) and u_S = w_S - w_C, the mesh imposes::

        w_W - R * u_S = 0,   i.e.   w_S = w_W / R + w_C

    (a right-handed worm turning forward turns the sun forward).  Its reaction lam is the ideal
    torque at the worm.  The ideal torques are the transpose of the constraint: t_W = lam,
    t_S = -R * lam, t_C = R * lam = -t_S (the reference's R tau_P + tau_S = 0 and
    tau_C = -tau_S); the worm's reaction acts about a perpendicular axis and does not enter the
    main-axis balance.  t_W w_W + t_S w_S + t_C w_C = 0 exactly.  Through variables are what
    the network applies to the gear.

    ``constant_efficiency``: the shared mesh rule of ``gears/_losses.py`` with (wheel 1,
    wheel 2) = (W, sun relative to the carrier): power entering at the worm reaches the sun
    side (sun and carrier) with eta_WG, power entering from the sun side reaches the worm with
    eta_GW (model-format.md, "Clarifications": P_out = eta * P_in).  Power exchanged between
    sun and carrier with the worm at rest passes without loss, as in the reference's table.  The
    direction is the sign of lam * w_W, the power entering at the worm; the loss fades out near
    standstill through 1 - (1 - eta) * tanh(4 |u_S| / w_th) with w_th the angular velocity
    threshold.  The efficiencies are given (``efficiencies``) or follow from the thread
    (``friction_coefficient_and_geometrical_parameters``) with normal pressure angle a, lead
    angle l and friction coefficient k::

        eta_WG = (cos a - k tan l) / (cos a + k / tan l)
        eta_GW = (cos a - k / tan l) / (cos a + k tan l)

    (the reference prints tan a in the last denominator; we use tan l as it does for the Worm
    Gear).  eta_GW < 0 (cos a < k / tan l, or a negative gear-worm efficiency) is self-locking:
    the sun side cannot drive the worm faster than about the velocity threshold until the worm
    is given the releasing torque.  The carrier always takes t_C = -t_S.

    Viscous losses [mu_WC, mu_SC]: mu_WC * w_W adds to t_W, mu_SC * u_S to t_S (and its
    reaction to t_C).  The block dissipates t_W w_W + t_S w_S + t_C w_C, logged as
    ``power_dissipated``.
    """

    library = "gears/planetary_subcomponents"
    ports = (Rotational("C", "carrier"), Rotational("W", "worm (planet)"),
             Rotational("S", "sun gear wheel"))
    parameters = (
        Param("gear_ratio", 25.0, "1", "Gear ratio", rule=rules.positive()),
        Choice("worm_thread_type", ("right_handed", "left_handed"), "Worm thread type"),
        Choice("friction_model", ("no_friction_losses", "constant_efficiency"), "Friction model"),
        Choice("friction_parametrization",
               ("friction_coefficient_and_geometrical_parameters", "efficiencies"),
               "Friction parametrization", visible=CONSTANT),
        Param("normal_pressure_angle", 17.5, "deg", "Normal pressure angle", rule=_ACUTE,
              visible=GEOMETRY),
        Param("lead_angle", 20.0, "deg", "Lead angle", rule=rules.positive(), visible=GEOMETRY),
        Param("friction_coefficient", 0.08, "1", "Friction coefficient", rule=rules.positive(),
              visible=GEOMETRY),
        Param("worm_gear_efficiency", 0.74, "1", "Worm-gear efficiency",
              rule=rules.in_range(0.0, 1.0, low_open=True, high_open=True), visible=EFFICIENCIES),
        Param("gear_worm_efficiency", 0.64, "1", "Gear-worm efficiency",
              rule=rules.in_range(-1.0, 1.0, low_open=True, high_open=True),
              visible=EFFICIENCIES),
        Param("angular_velocity_threshold", 0.01, "rad/s", "Angular velocity threshold",
              rule=rules.positive(), visible=CONSTANT),
        Param("worm_carrier_and_sun_carrier_viscous_friction_coefficients", [0.0, 0.0],
              "N*m/(rad/s)", "Worm-carrier and sun-carrier viscous friction coefficients",
              rule=rules.nonnegative(), size=2),
    )

    def validate(self):
        if not self.visible("lead_angle"):
            return
        lead = self.values["lead_angle"]
        if not lead < math.pi / 2:
            raise self.error(f"Lead angle must be less than 90 deg, got {math.degrees(lead):g} deg",
                             "lead_angle")
        require_driving_thread(self, "normal_pressure_angle", "worm", "gear")

    def build(self, b):
        C, W, S = b.port("C"), b.port("W"), b.port("S")
        hand = 1.0 if b.option("worm_thread_type") == "right_handed" else -1.0
        R = hand * b.p.gear_ratio
        u_S = S.w - C.w
        c_W, c_S = 1.0, -R
        lam = b.constraint("lam", c_W * W.w + c_S * u_S, "N*m")
        if b.option("friction_model") == "constant_efficiency":
            forward, reverse = thread_mesh_efficiencies(
                b, "normal_pressure_angle", "worm_gear_efficiency", "gear_worm_efficiency")
            t_W, t_S = mesh_torques(lam, c_W, W.w, c_S, u_S, forward, reverse, u_S,
                                    b.p.angular_velocity_threshold)
        else:
            t_W, t_S = c_W * lam, c_S * lam
        mu = b.p.worm_carrier_and_sun_carrier_viscous_friction_coefficients
        b.equation(W.t - (t_W + mu[0] * W.w))
        b.equation(S.t - (t_S + mu[1] * u_S))
        b.equation(C.t + S.t)
        loss = W.t * W.w + S.t * S.w + C.t * C.w
        b.output("power_dissipated", loss, "W")
        b.energy(dissipated=loss)
