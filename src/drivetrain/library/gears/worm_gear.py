"""Worm Gear: a worm W driving a gear wheel G in a fixed ratio, with thread friction."""

import math

from drivetrain.core import Choice, Component, Param, Rotational, rules
from drivetrain.library.gears._losses import (
    mesh_torques, require_driving_thread, thread_mesh_efficiencies)

LOSSY = {"friction_model": "constant_efficiency"}
GEOMETRY = {"friction_model": "constant_efficiency",
            "friction_parametrization": "friction_coefficient_and_geometrical_parameters"}
EFFICIENCIES = {"friction_model": "constant_efficiency", "friction_parametrization": "efficiencies"}

ACUTE = rules.Rule(lambda x: 0.0 < x < math.pi / 2,
                   "must be greater than zero and less than 90 deg")


class WormGear(Component):
    """Worm and gear: the worm W turns R_WG times faster than the gear G.

    Kinematics, with s = +1 for a right-handed and s = -1 for a left-handed worm thread (the
    two shafts turn in the same / opposite directions)::

        w_W - s * R_WG * w_G = 0

    The constraint's reaction lam is the ideal torque at W; the ideal torques are its
    transpose, t_W = lam and t_G = -s * R_WG * lam (through variables: what the network
    applies to the gear), so an ideal worm gear conserves power exactly.

    With ``constant_efficiency`` the shared mesh rule of ``gears/_losses.py`` applies with
    (wheel 1, wheel 2) = (W, G): when power enters at the worm, the gear receives eta_WG times
    it; when it enters at the gear, the worm receives eta_GW times it (model-format.md,
    "Clarifications": P_out = eta * P_in in both directions; the printed tau_fr expressions are
    not used literally).  The direction is read from the sign of the power entering at W.  The
    efficiencies are given (``efficiencies``) or follow from the thread geometry
    (``friction_coefficient_and_geometrical_parameters``), with normal pressure angle a, lead
    angle lambda and friction coefficient k::

        eta_WG = (cos a - k tan lambda) / (cos a + k / tan lambda)
        eta_GW = (cos a - k / tan lambda) / (cos a + k tan lambda)

    eta_GW < 0 (k / tan lambda > cos a) is a self-locking worm: the mesh then dissipates power
    at both ports when the gear tries to drive, so a load on the gear cannot turn the worm
    faster than a creep speed below the angular velocity threshold; driving the worm still
    moves the load.  The geometry must leave eta_WG > 0 (a worm that can drive its gear).  The
    loss fades out near standstill of the gear: the efficiency applied is
    1 - (1 - eta) * tanh(4 |w_G| / w_th).

    Viscous losses: the port torques are the mesh torques plus mu_W * w_W and mu_G * w_G.  The
    block dissipates all the power entering it, t_W w_W + t_G w_G (``power_dissipated``).

    Given efficiencies must lie in (0, 1), as the reference says (self-locking then comes from the
    thread geometry); their defaults, 0.74 and 0.64, are not given by the reference.
    """

    library = "gears"
    ports = (Rotational("W", "worm"), Rotational("G", "gear"))
    parameters = (
        Param("gear_ratio", 25.0, "1", "Gear ratio", rule=rules.positive()),
        Choice("worm_thread_type", ("right_handed", "left_handed"), "Worm thread type"),
        Choice("friction_model", ("no_friction_losses", "constant_efficiency"), "Friction model"),
        Choice("friction_parametrization",
               ("friction_coefficient_and_geometrical_parameters", "efficiencies"),
               "Friction parametrization", visible=LOSSY),
        Param("normal_pressure_angle", 17.5, "deg", "Normal pressure angle", rule=ACUTE,
              visible=GEOMETRY),
        Param("lead_angle", 20.0, "deg", "Lead angle", rule=ACUTE, visible=GEOMETRY),
        Param("friction_coefficient", 0.08, "1", "Friction coefficient", rule=rules.positive(),
              visible=GEOMETRY),
        Param("worm_gear_efficiency", 0.74, "1", "Worm-gear efficiency",
              rule=rules.in_range(0.0, 1.0, low_open=True, high_open=True), visible=EFFICIENCIES),
        Param("gear_worm_efficiency", 0.64, "1", "Gear-worm efficiency",
              rule=rules.in_range(0.0, 1.0, low_open=True, high_open=True), visible=EFFICIENCIES),
        Param("angular_velocity_threshold", 0.01, "rad/s", "Angular velocity threshold",
              rule=rules.positive(), visible=LOSSY),
        Param("viscous_friction_coefficients_at_worm_and_gear", [0.0, 0.0], "N*m/(rad/s)",
              "Viscous friction coefficients at worm (W) and gear (G)",
              rule=rules.nonnegative(), size=2),
    )

    def validate(self):
        require_driving_thread(self, "normal_pressure_angle", "worm", "gear")

    def build(self, b):
        W, G = b.port("W"), b.port("G")
        s = 1.0 if b.option("worm_thread_type") == "right_handed" else -1.0
        c_W, c_G = 1.0, -s * b.p.gear_ratio
        lam = b.constraint("lam", c_W * W.w + c_G * G.w, "N*m")
        if b.option("friction_model") == "no_friction_losses":
            t_W, t_G = c_W * lam, c_G * lam
        else:
            forward, reverse = thread_mesh_efficiencies(
                b, "normal_pressure_angle", "worm_gear_efficiency", "gear_worm_efficiency")
            t_W, t_G = mesh_torques(lam, c_W, W.w, c_G, G.w, forward, reverse, G.w,
                                    b.p.angular_velocity_threshold)
        mu = b.p.viscous_friction_coefficients_at_worm_and_gear
        b.equation(W.t - (t_W + mu[0] * W.w))
        b.equation(G.t - (t_G + mu[1] * G.w))
        loss = W.t * W.w + G.t * G.w
        b.output("power_dissipated", loss, "W")
        b.energy(dissipated=loss)
