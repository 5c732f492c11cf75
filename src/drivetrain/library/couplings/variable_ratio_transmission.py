"""Variable Ratio Transmission: a compliant gearbox whose ratio is a physical signal."""

import casadi as ca

from drivetrain.core import Choice, Component, Param, Rotational, SignalIn, rules
from drivetrain.library.gears._losses import regularised

CONSTANT = {"losses_model": "constant_efficiency"}
SAME = "in_same_direction_as_input_shaft"


class VariableRatioTransmission(Component):
    """Base B and follower F coupled through a ratio g = g_FB(t) read at the signal port r and
    a compliance (stiffness k_p, damping k_v) at the base.

    With s = +1 when the output shaft turns in the same direction as the input, -1 otherwise,
    phi the compliance's deflection (a state starting where the initial base torque puts it):

        d(phi)/dt = s g w_F - w_B
        t = -k_p phi - k_v d(phi)/dt                  (the torque at the base, tau_B)
        t_B = t + mu_B w_B,   t_F = -s g t * e + mu_F w_F

    (through variables: what the network applies to the block; without compliance this is
    w_B = s g w_F, t_F = -s g t_B, power conserving).  ``no_losses``: e = 1.  With
    ``constant_efficiency`` the side power flows out of gets the fraction eta of what enters
    (model-format.md, "Clarifications": efficiency means P_out = eta P_in, forward and reverse;
    the printed tau_Coul = |tau_F| (1 - eta) is not used literally): forward flow (power
    t * s g w_F > 0 passing from the compliance to the ratio stage) e = eta_r, reverse flow
    e = 1 / eta_r, where eta_r = 1 - (1 - eta) tanh(4 |w_F| / w_th) is the efficiency faded
    to one near standstill by the follower angular velocity threshold (as in Simple Gear).
    The viscous bearing losses mu_B, mu_F act at each shaft on its own velocity (the reference adds
    both to the follower's torque balance; a drag at the base belongs on the base).

    The initial input torque at base tau_0 sets the initial deflection, -k_p phi(0) = tau_0
    (a must when set): it is the torque at B at t = 0 when the shafts start in step (a damping
    torque k_v d(phi)/dt adds to it when they do not; holding the port torque itself would
    pre-deflect the compliance to cancel that damping torque).  The run stops with an error
    when the ratio signal becomes zero or negative (the results up to then are kept).
    Energy: stored k_p phi^2 / 2; dissipated t_B w_B + t_F w_F minus the change of stored
    energy (k_v (d phi/dt)^2, the Coulomb and the viscous losses), logged as
    ``power_dissipated``.  Logged: ``phi``, ``t``, ``ratio`` (g).

    The reference prints no defaults for the efficiency and the threshold; ours are 0.95 and
    0.001 rad/s, with the rules 0 < eta <= 1 and w_th > 0; k_p > 0 and k_v >= 0.
    """

    library = "couplings"
    ports = (Rotational("B", "base (input) driveshaft"),
             Rotational("F", "follower (output) driveshaft"),
             SignalIn("r", "1", "gear ratio g_FB (> 0)"))
    parameters = (
        Choice("output_shaft_rotates", (SAME, "in_opposite_direction_to_input_shaft"),
               "Output shaft rotates"),
        Param("transmission_compliance_at_base", 30000.0, "N*m/rad",
              "Transmission compliance at base (B)", rule=rules.positive()),
        Param("transmission_damping_at_base", 0.05, "N*m/(rad/s)",
              "Transmission damping at base (B)", rule=rules.nonnegative()),
        Param("initial_input_torque_at_base", 0.0, "N*m", "Initial input torque at base (B)"),
        Choice("losses_model", ("no_losses", "constant_efficiency"), "Losses model"),
        Param("efficiency", 0.95, "1", "Efficiency",
              rule=rules.in_range(0.0, 1.0, low_open=True), visible=CONSTANT),
        Param("follower_angular_velocity_threshold", 0.001, "rad/s",
              "Follower angular velocity threshold", rule=rules.positive(), visible=CONSTANT),
        Param("viscous_friction_coefficients_at_base_and_follower", [0.0, 0.0], "N*m/(rad/s)",
              "Viscous friction coefficients at base (B) and follower (F)",
              rule=rules.nonnegative(), size=2),
    )

    def build(self, b):
        p = b.p
        base, follower = b.port("B"), b.port("F")
        g = b.port("r").u
        s = 1.0 if b.option("output_shaft_rotates") == SAME else -1.0
        phi = b.variable("phi", "rad")  # its initial value follows from the base torque
        rate = s * g * follower.w - base.w
        b.equation(b.der(phi) - rate)
        t = -p.transmission_compliance_at_base * phi - p.transmission_damping_at_base * rate
        b.output("t", t, "N*m")
        b.output("ratio", g, "1")
        if b.option("losses_model") == "no_losses":
            scale = 1.0
        else:
            eta = regularised(p.efficiency, follower.w, p.follower_angular_velocity_threshold)
            forward = t * s * g * follower.w >= 0
            scale = ca.if_else(forward, eta, 1.0 / eta)
        mu = p.viscous_friction_coefficients_at_base_and_follower
        b.equation(base.t - (t + mu[0] * base.w))
        b.equation(follower.t - (-s * g * t * scale + mu[1] * follower.w))
        b.initial(-p.transmission_compliance_at_base * phi, "initial_input_torque_at_base",
                  label="initial input torque at base")
        b.fail_if(-g, "the gear ratio at port r became zero or negative; it must stay greater "
                      "than zero")

        stored = 0.5 * p.transmission_compliance_at_base * phi * phi
        loss = base.t * base.w + follower.t * follower.w \
            - p.transmission_compliance_at_base * phi * rate
        b.output("power_dissipated", loss, "W")
        b.energy(stored=stored, dissipated=loss)
