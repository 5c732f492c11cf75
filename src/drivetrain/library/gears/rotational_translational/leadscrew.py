"""Leadscrew: a rotating screw S and a translating nut N coupled by a thread."""

import math

from drivetrain.core import Choice, Component, Param, Rotational, Translational, rules
from drivetrain.library.gears._losses import (
    mesh_torques, require_driving_thread, thread_mesh_efficiencies)

LOSSY = {"friction_model": "constant_efficiency"}
GEOMETRY = {"friction_model": "constant_efficiency",
            "friction_parametrization": "friction_coefficient_and_geometrical_parameters"}
EFFICIENCIES = {"friction_model": "constant_efficiency", "friction_parametrization": "efficiencies"}

LEAD = rules.Rule(lambda x: 0.0 < x < math.pi / 2,
                  "must be greater than zero and less than 90 deg")
HALF_ANGLE = rules.Rule(lambda x: 0.0 <= x < math.pi / 2,
                        "must be greater than or equal to zero and less than 90 deg")


class Leadscrew(Component):
    """Screw and nut: the nut advances one lead L per turn of the screw.

    Kinematics, with s = +1 for a ``right_hand`` and s = -1 for a ``left_hand`` helix (w_S and
    v_N of the same / opposite signs) and R_NS = 2 pi / L::

        w_S - s * R_NS * v_N = 0          (the reference's w_S L = 2 pi v_N, with the sign)

    The constraint's reaction lam is the ideal torque at S; the ideal torque and force are its
    transpose, t_S = lam and f_N = -s * R_NS * lam (through variables: what the network applies
    to the gear), so an ideal leadscrew conserves power exactly.

    With ``constant_efficiency`` the shared mesh rule of ``gears/_losses.py`` applies with
    (wheel 1, wheel 2) = (S, N): power entering at the screw reaches the nut scaled by eta_SN,
    power entering at the nut reaches the screw scaled by eta_NS (model-format.md,
    "Clarifications": P_out = eta * P_in both ways; the printed F_Coul expressions are not used
    literally).  The direction is read from the sign of the power entering at S.  The
    efficiencies are given (``efficiencies``) or follow from the thread (``friction_coefficient_
    and_geometrical_parameters``) with acme half angle a, lead angle lambda and friction
    coefficient k::

        eta_SN = (cos a - k tan lambda) / (cos a + k / tan lambda)
        eta_NS = (cos a - k / tan lambda) / (cos a + k tan lambda)

    The reference prints tan a where these have tan lambda (in the numerator of eta_SN and the
    denominator of eta_NS).  We use tan lambda, as the reference's Worm Gear does for the thread
    relation and as the standard power-screw result has it: only with tan lambda does a square
    thread (a = 0) give the textbook tan(lambda) / tan(lambda + atan k).  Both readings share
    the self-locking point cos a = k / tan lambda.  eta_NS < 0 is a self-locking screw: a force
    on the nut cannot turn the screw faster than a creep speed (the nut stays below the linear
    velocity threshold), while a torque on the screw still drives the nut.  The geometry must
    leave eta_SN > 0.  The loss fades out near standstill of the nut: the efficiency applied is
    1 - (1 - eta) * tanh(4 |v_N| / v_th).

    The acme thread half angle may be zero (the reference's square thread), although the reference
    also says it must be greater than zero.

    Viscous loss on the screw: t_S gets mu * w_S added.  The block dissipates all the power
    entering it, t_S w_S + f_N v_N (``power_dissipated``).

    Given efficiencies must lie in (0, 1), as the reference says; their defaults (0.9, 0.8) and the
    default linear velocity threshold (0.001 m/s) are not given by the reference.
    """

    library = "gears/rotational_translational"
    ports = (Rotational("S", "screw"), Translational("N", "nut"))
    parameters = (
        Param("screw_lead", 0.015, "m", "Screw lead", rule=rules.positive()),
        Choice("screw_helix_type", ("right_hand", "left_hand"), "Screw helix type"),
        Choice("friction_model", ("no_friction_losses", "constant_efficiency"), "Friction model"),
        Choice("friction_parametrization",
               ("friction_coefficient_and_geometrical_parameters", "efficiencies"),
               "Friction parametrization", visible=LOSSY),
        Param("lead_angle", 15.0, "deg", "Lead angle", rule=LEAD, visible=GEOMETRY),
        Param("acme_thread_half_angle", 14.5, "deg", "Acme thread half angle", rule=HALF_ANGLE,
              visible=GEOMETRY),
        Param("friction_coefficient", 0.08, "1", "Friction coefficient", rule=rules.positive(),
              visible=GEOMETRY),
        Param("screw_nut_efficiency", 0.9, "1", "Screw-nut efficiency",
              rule=rules.in_range(0.0, 1.0, low_open=True, high_open=True), visible=EFFICIENCIES),
        Param("nut_screw_efficiency", 0.8, "1", "Nut-screw efficiency",
              rule=rules.in_range(0.0, 1.0, low_open=True, high_open=True), visible=EFFICIENCIES),
        Param("linear_velocity_threshold", 0.001, "m/s", "Linear velocity threshold",
              rule=rules.positive(), visible=LOSSY),
        Param("viscous_friction_coefficient", 0.0, "N*m/(rad/s)", "Viscous friction coefficient",
              rule=rules.nonnegative()),
    )

    def validate(self):
        require_driving_thread(self, "acme_thread_half_angle", "screw", "nut")

    def build(self, b):
        S, N = b.port("S"), b.port("N")
        s = 1.0 if b.option("screw_helix_type") == "right_hand" else -1.0
        c_S, c_N = 1.0, -s * 2 * math.pi / b.p.screw_lead
        lam = b.constraint("lam", c_S * S.w + c_N * N.v, "N*m")
        if b.option("friction_model") == "no_friction_losses":
            t_S, f_N = c_S * lam, c_N * lam
        else:
            forward, reverse = thread_mesh_efficiencies(
                b, "acme_thread_half_angle", "screw_nut_efficiency", "nut_screw_efficiency")
            t_S, f_N = mesh_torques(lam, c_S, S.w, c_N, N.v, forward, reverse, N.v,
                                    b.p.linear_velocity_threshold)
        b.equation(S.t - (t_S + b.p.viscous_friction_coefficient * S.w))
        b.equation(N.f - f_N)
        loss = S.t * S.w + N.f * N.v
        b.output("power_dissipated", loss, "W")
        b.energy(dissipated=loss)
