"""Rack & Pinion: a pinion P turning and a rack R translating in a fixed ratio."""

import math

from drivetrain.core import Choice, Component, Param, Rotational, Translational, rules
from drivetrain.library.gears._losses import mesh_torques

RADIUS = {"parameterize_by": "pinion_radius"}
TEETH = {"parameterize_by": "tooth_parameters"}
LOSSY = {"friction_model": "constant_efficiency"}


class RackAndPinion(Component):
    """Rack and pinion: the rack moves r_P metres per radian of the pinion.

    The effective pinion radius is ``pinion_radius`` or, with ``tooth_parameters``,
    r_P = N_P * x_R / (2 pi) (one pinion turn advances the rack by N_P tooth spacings); the
    ratio is R_RP = 1 / r_P.  With s = +1 for ``positive_for_positive_pinion_rotation`` and
    s = -1 for ``negative_for_positive_pinion_rotation``, the kinematics are::

        w_P - s * R_RP * v_R = 0          (v_R = s * r_P * w_P)

    The constraint's reaction lam is the ideal torque at P; the ideal torque and force are its
    transpose, t_P = lam and f_R = -s * R_RP * lam (through variables: what the network applies
    to the gear), so an ideal rack and pinion conserves power exactly.

    With ``constant_efficiency`` the shared mesh rule of ``gears/_losses.py`` applies with
    (wheel 1, wheel 2) = (P, R) and the same efficiency eta in both directions: the side the
    power leaves by receives eta times the power entering at the other side (the reference's
    reverse loss R_RP |tau_P| (1 - eta) / eta says the same; model-format.md,
    "Clarifications").  The direction is read from the sign of the power entering at P.  Near
    standstill of the rack the loss fades out: the efficiency applied is
    1 - (1 - eta) * tanh(4 |v_R| / v_th).

    Viscous losses: t_P gets mu_P * w_P added and f_R gets mu_R * v_R.  The block dissipates all
    the power entering it, t_P w_P + f_R v_R (``power_dissipated``).
    """

    library = "gears/rotational_translational"
    ports = (Rotational("P", "pinion"), Translational("R", "rack"))
    parameters = (
        Choice("parameterize_by", ("pinion_radius", "tooth_parameters"), "Parameterize by"),
        Param("pinion_radius", 100.0, "mm", "Pinion radius", rule=rules.positive(),
              visible=RADIUS),
        Param("number_of_pinion_teeth", 20.0, "1", "Number of pinion teeth",
              rule=rules.positive(), visible=TEETH),
        Param("rack_tooth_spacing", 5.0, "mm", "Rack tooth spacing", rule=rules.positive(),
              visible=TEETH),
        Choice("rack_direction", ("positive_for_positive_pinion_rotation",
                                  "negative_for_positive_pinion_rotation"), "Rack direction"),
        Choice("friction_model", ("no_meshing_losses", "constant_efficiency"), "Friction model"),
        Param("efficiency", 0.8, "1", "Efficiency", rule=rules.in_range(0.0, 1.0, low_open=True),
              visible=LOSSY),
        Param("rack_translational_velocity_threshold", 0.001, "m/s",
              "Rack translational velocity threshold", rule=rules.positive(), visible=LOSSY),
        Param("pinion_rotational_viscous_friction_coefficient", 0.0, "N*m/(rad/s)",
              "Pinion rotational viscous friction coefficient", rule=rules.nonnegative()),
        Param("rack_translational_viscous_friction_coefficient", 0.0, "N/(m/s)",
              "Rack translational viscous friction coefficient", rule=rules.nonnegative()),
    )

    def build(self, b):
        P, R = b.port("P"), b.port("R")
        if b.option("parameterize_by") == "pinion_radius":
            radius = b.p.pinion_radius
        else:
            radius = b.p.number_of_pinion_teeth * b.p.rack_tooth_spacing / (2 * math.pi)
        s = 1.0 if b.option("rack_direction") == "positive_for_positive_pinion_rotation" else -1.0
        c_P, c_R = 1.0, -s / radius
        lam = b.constraint("lam", c_P * P.w + c_R * R.v, "N*m")
        if b.option("friction_model") == "no_meshing_losses":
            t_P, f_R = c_P * lam, c_R * lam
        else:
            eta = b.p.efficiency
            t_P, f_R = mesh_torques(lam, c_P, P.w, c_R, R.v, eta, eta, R.v,
                                    b.p.rack_translational_velocity_threshold)
        b.equation(P.t - (t_P + b.p.pinion_rotational_viscous_friction_coefficient * P.w))
        b.equation(R.f - (f_R + b.p.rack_translational_viscous_friction_coefficient * R.v))
        loss = P.t * P.w + R.f * R.v
        b.output("power_dissipated", loss, "W")
        b.energy(dissipated=loss)
