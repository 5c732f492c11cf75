"""Disk Friction Clutch: friction from disks pressed together by a piston."""

import casadi as ca

from drivetrain.core import Choice, Param, SignalIn, rules
from drivetrain.library.clutches._friction_clutch import FrictionClutchBase
from drivetrain.library.clutches._kinetic_coefficient import (
    KINETIC_COEFFICIENT_PARAMETERS, kinetic_coefficient, kinetic_coefficient_tables,
    validate_kinetic_coefficient)

EFFECTIVE = {"force_action_region": "define_effective_radius"}
ANNULAR = {"force_action_region": "define_annular_region"}


class DiskFrictionClutch(FrictionClutchBase):
    """Disk clutch or brake with kinetic and static friction, engaged by the pressure P.

    Friction capacity P_fric = max(P - P_th, 0); normal force P_fric * A on each of N surfaces:

        tau_contact = k_K(|w|) * D * N * r_eff * P_fric * A      (kinetic, while slipping)
        tau_S       = k_S * D * N * r_eff * P_fric * A           (static limits +-tau_S)

    plus the viscous drag mu * w; slipping, the torque passed from B to F is
    t = -M * tau_contact - mu * w (it opposes the slip w = w_F - w_B).  With the annular
    region, r_eff = 2/3 (r_o^3 - r_i^3) / (r_o^2 - r_i^2).  The clutch can lock only while
    P > P_th.  N and A enter the torque in both force-action-region options, so both options
    show them.  The state machine (locking, break-away, modes) is FrictionClutchBase's; the mode
    is logged as ``mode``.
    """

    library = "clutches"
    ports = FrictionClutchBase.ports + (SignalIn("P", "Pa", "engagement pressure"),)
    parameters = (
        Choice("force_action_region", ("define_effective_radius", "define_annular_region"),
               "Force action region"),
        Param("effective_torque_radius", 130.0, "mm", "Effective torque radius",
              rule=rules.positive(), visible=EFFECTIVE),
        Param("friction_disk_outside_diameter", 150.0, "mm", "Friction disk outside diameter",
              rule=rules.positive(), visible=ANNULAR),
        Param("friction_disk_inside_diameter", 100.0, "mm", "Friction disk inside diameter",
              rule=rules.positive(), visible=ANNULAR),
        Param("number_of_friction_surfaces", 4.0, "1", "Number of friction surfaces",
              rule=rules.positive()),
        Param("engagement_piston_area", 0.001, "m^2", "Engagement piston area",
              rule=rules.positive()),
    ) + KINETIC_COEFFICIENT_PARAMETERS + (
        Param("static_friction_coefficient", 0.35, "1", "Static friction coefficient",
              rule=rules.positive()),
        Param("de_rating_factor", 1.0, "1", "De-rating factor", rule=rules.in_range(
            0.0, 1.0, low_open=True)),
        Param("clutch_velocity_tolerance", 0.001, "rad/s", "Clutch velocity tolerance",
              rule=rules.positive()),
        Param("engagement_threshold_pressure", 100.0, "Pa", "Engagement threshold pressure",
              rule=rules.nonnegative()),
        Param("viscous_drag_torque_coefficient", 0.0, "N*m/(rad/s)",
              "Viscous drag torque coefficient", rule=rules.nonnegative()),
        Choice("initial_state", ("unlocked", "locked"), "Initial state"),
    )

    def validate(self):
        if self.values["force_action_region"] == "define_annular_region":
            outside = self.values["friction_disk_outside_diameter"]
            inside = self.values["friction_disk_inside_diameter"]
            if not outside > inside:
                raise self.error(f"must be greater than the inside diameter ({inside * 1e3:g} mm), "
                                 f"got {outside * 1e3:g} mm", "friction_disk_outside_diameter")
        validate_kinetic_coefficient(self, self.values["static_friction_coefficient"],
                                     "static_friction_coefficient")

    def derived_parameters(self):
        derived = kinetic_coefficient_tables(self)
        if self.values["force_action_region"] == "define_annular_region":
            r_o = self.values["friction_disk_outside_diameter"] / 2
            r_i = self.values["friction_disk_inside_diameter"] / 2
            derived["r_eff"] = 2.0 / 3.0 * (r_o ** 3 - r_i ** 3) / (r_o ** 2 - r_i ** 2)
        return derived

    def friction(self, b, w):
        p = b.p
        if b.option("force_action_region") == "define_effective_radius":
            radius = p.effective_torque_radius
        else:
            radius = b.derived("r_eff")
        margin = b.port("P").u - p.engagement_threshold_pressure
        normal = ca.fmax(margin, 0.0) * p.engagement_piston_area
        scale = p.de_rating_factor * p.number_of_friction_surfaces * radius * normal
        tau_k = kinetic_coefficient(self, b, w) * scale
        tau_s = p.static_friction_coefficient * scale
        return tau_k, tau_s, -tau_s, p.viscous_drag_torque_coefficient * w, margin
