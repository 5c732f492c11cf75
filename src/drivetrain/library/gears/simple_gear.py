"""Simple Gear: a base wheel B and a follower wheel F turning in a fixed ratio, optionally lossy."""

import casadi as ca

from drivetrain.core import Choice, Component, Param, Rotational, rules
from drivetrain.library.gears._losses import mesh_torques

CONSTANT = {"friction_model": "constant_efficiency"}
LOAD_DEPENDENT = {"friction_model": "load_dependent_efficiency"}
LOSSY = {"friction_model": ("constant_efficiency", "load_dependent_efficiency")}


class SimpleGear(Component):
    """Two meshing wheels: the follower F turns g times slower than the base B.

    Kinematics, with g = N_F/N_B (``follower_to_base_teeth_ratio``) and s = +1 when the output
    shaft turns in the opposite direction, s = -1 in the same direction::

        w_B + s * g * w_F = 0          (the reference's r_F w_F = r_B w_B, with the sign)

    The constraint's reaction lam is the ideal mesh torque at B; the ideal torques are its
    transpose, t_B = lam and t_F = s * g * lam, so t_B w_B + t_F w_F = 0 exactly (an ideal gear
    conserves power).  Through variables are what the network applies to the gear.

    Meshing losses (``constant_efficiency``, ``load_dependent_efficiency``) use the shared
    rule of ``gears/_losses.py`` with (wheel 1, wheel 2) = (B, F): the port through which
    power leaves the mesh gets only eta times the power that enters at the other one, in both
    directions of power flow (model-format.md, "Clarifications": efficiency means P_out =
    eta * P_in, so the printed tau_Coul = |tau_F| (1 - eta) is not used literally).  The flow
    direction is read from the sign of the power entering at B.  The follower angular velocity
    threshold w_th fades the meshing loss out near |w_F| = 0 in both loss options (also a
    clarification; the reference shows the threshold only in the load-dependent panel): the
    efficiency applied is 1 - (1 - eta) * tanh(4 |w_F| / w_th).

    Load-dependent efficiency: the Coulomb loss, in follower torque, is
    tau_Coul = g * tau_idle + k * |tau_F| in either direction of power flow, with k from the
    efficiency eta_nom at the nominal output torque tau_nom, k = 1/eta_nom - 1 - g tau_idle /
    tau_nom (the data must give k >= 0).  It is built from two parts, each regularised by
    w_th: the no-load torque tau_idle acting at the input shaft B against its motion,
    tau_idle * tanh(4 w_B / (g w_th)) (|w_B| / g = |w_F|), and the mesh rule with efficiency
    1/(1 + k) from B to F and 1 - k from F to B.  Forward (B drives F) this gives exactly the
    reference's eta(tau_F) = tau_F / (g tau_idle + (k + 1) tau_F) at the output torque tau_F;
    reverse (F drives B) the base receives (1 - k) tau_F - g tau_idle, again a loss of
    g tau_idle + k tau_F.  Feeding eta(tau_F) itself into the mesh rule would make the output
    torque a function of the transmitted torque with a flat dead band (no output until the
    input exceeds the idle torque) and a jump at zero torque, which leaves the equations
    singular at rest and whenever the load crosses zero; the split form is continuous and
    gives the same efficiency forward and the same loss both ways.  Below the idle torque the
    idle friction draws power from both shafts.

    Viscous losses act at each port on its own velocity: the port torques are the mesh torques
    plus mu_B * w_B and mu_F * w_F.  The block stores no energy; it dissipates the total power
    entering it, t_B w_B + t_F w_F, logged as ``power_dissipated``.

    The reference prints no defaults for the loss parameters; ours are efficiency 0.98,
    tau_idle 0.01 N*m, tau_nom 1 N*m, eta_nom 0.95 and w_th 0.001 rad/s.
    """

    library = "gears"
    ports = (Rotational("B", "base gear wheel"), Rotational("F", "follower gear wheel"))
    parameters = (
        Param("follower_to_base_teeth_ratio", 2.0, "1", "Follower (F) to base (B) teeth ratio",
              rule=rules.positive()),
        Choice("output_shaft_rotates", ("in_opposite_direction_to_input_shaft",
                                        "in_same_direction_as_input_shaft"),
               "Output shaft rotates"),
        Choice("friction_model", ("no_meshing_losses", "constant_efficiency",
                                  "load_dependent_efficiency"), "Friction model"),
        Param("efficiency", 0.98, "1", "Efficiency",
              rule=rules.in_range(0.0, 1.0, low_open=True), visible=CONSTANT),
        Param("input_shaft_torque_at_no_load", 0.01, "N*m", "Input shaft torque at no load",
              rule=rules.nonnegative(), visible=LOAD_DEPENDENT),
        Param("nominal_output_torque", 1.0, "N*m", "Nominal output torque",
              rule=rules.positive(), visible=LOAD_DEPENDENT),
        Param("efficiency_at_nominal_output_torque", 0.95, "1",
              "Efficiency at nominal output torque",
              rule=rules.in_range(0.0, 1.0, low_open=True, high_open=True), visible=LOAD_DEPENDENT),
        Param("follower_angular_velocity_threshold", 0.001, "rad/s",
              "Follower angular velocity threshold", rule=rules.positive(), visible=LOSSY),
        Param("viscous_friction_coefficients_at_base_and_follower", [0.0, 0.0], "N*m/(rad/s)",
              "Viscous friction coefficients at base (B) and follower (F)",
              rule=rules.nonnegative(), size=2),
    )

    def validate(self):
        if self.values["friction_model"] != "load_dependent_efficiency":
            return
        g = self.values["follower_to_base_teeth_ratio"]
        idle = self.values["input_shaft_torque_at_no_load"]
        nominal = self.values["nominal_output_torque"]
        eta = self.values["efficiency_at_nominal_output_torque"]
        k = 1.0 / eta - 1.0 - g * idle / nominal
        if k < 0:
            raise self.error(
                f"the load-dependent efficiency data give a negative load-loss constant "
                f"k = 1/eta - 1 - g*tau_idle/tau_nom = {k:.6g}: with teeth ratio {g:g}, input "
                f"shaft torque at no load {idle:g} N*m and nominal output torque {nominal:g} N*m "
                f"the efficiency at nominal output torque must be at most "
                f"{nominal / (nominal + g * idle):.6g}, got {eta:g}",
                "efficiency_at_nominal_output_torque")

    def build(self, b):
        B, F = b.port("B"), b.port("F")
        g = b.p.follower_to_base_teeth_ratio
        s = 1.0 if b.option("output_shaft_rotates") == "in_opposite_direction_to_input_shaft" \
            else -1.0
        c_B, c_F = 1.0, s * g
        lam = b.constraint("lam", c_B * B.w + c_F * F.w, "N*m")
        model = b.option("friction_model")
        if model == "no_meshing_losses":
            t_B, t_F = c_B * lam, c_F * lam
        else:
            threshold = b.p.follower_angular_velocity_threshold
            if model == "constant_efficiency":
                forward = reverse = b.p.efficiency
            else:
                k = (1.0 / b.p.efficiency_at_nominal_output_torque - 1.0
                     - g * b.p.input_shaft_torque_at_no_load / b.p.nominal_output_torque)
                forward, reverse = 1.0 / (1.0 + k), 1.0 - k
            t_B, t_F = mesh_torques(lam, c_B, B.w, c_F, F.w, forward, reverse, F.w, threshold)
            if model == "load_dependent_efficiency":
                t_B = t_B + b.p.input_shaft_torque_at_no_load * ca.tanh(
                    4 * B.w / (g * threshold))
        mu = b.p.viscous_friction_coefficients_at_base_and_follower
        b.equation(B.t - (t_B + mu[0] * B.w))
        b.equation(F.t - (t_F + mu[1] * F.w))
        loss = B.t * B.w + F.t * F.w
        b.output("power_dissipated", loss, "W")
        b.energy(dissipated=loss)
