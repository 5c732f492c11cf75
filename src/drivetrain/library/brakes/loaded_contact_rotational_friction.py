"""Loaded-Contact Rotational Friction: locking friction between two rotating bodies pressed
together by a normal force."""

from drivetrain.core import Choice, Param, SignalIn, rules
from drivetrain.library.clutches._friction_clutch import FrictionClutchBase
from drivetrain.library.clutches._kinetic_coefficient import (
    LOADED_CONTACT_NAMES, kinetic_coefficient_parameters, kinetic_coefficient_tables,
    loaded_friction, validate_kinetic_coefficient)

EFFECTIVE = {"force_action_region": "define_effective_radius"}
ANNULAR = {"force_action_region": "define_annular_region"}


class LoadedContactRotationalFriction(FrictionClutchBase):
    """Friction between the rotating bodies B and F loaded with the normal force N (signal).

    The normal force acts on the contact only while it exceeds the threshold force F_th:
    F_N = N for N > F_th, else 0.  It acts at the effective radius r_eff, given directly or,
    with the annular region, r_eff = 2/3 (r_o^3 - r_i^3) / (r_o^2 - r_i^2) for the outside and
    inside radii r_o, r_i (half the diameters), the normal force spread uniformly.  With it

        tau_K = mu_K(|w|) * F_N * r_eff     (kinetic, while sliding; mu_K fixed or a table)
        tau_S = mu_S * F_N * r_eff          (static limits +-tau_S while locked)

    plus the viscous drag mu_visc * w.  While sliding, the torque passed from B to F is
    t = -M * tau_K - mu_visc * w, opposing the relative velocity w = w_F - w_B.  The contact
    can lock only while N > F_th: it locks when |w| enters the velocity tolerance band (or w
    reverses) and breaks away when the torque it holds leaves [-tau_S, tau_S].  The state
    machine is FrictionClutchBase's (the reference builds this block on the Fundamental
    Friction Clutch); it starts locked unless ``initial_state`` is ``unlocked``.  Mode logged
    as ``mode`` (+1 forward, 0 locked, -1 reverse); dissipated power -t * w while sliding.

    The reference prints the default kinetic coefficient vector with 11 values for its 12
    velocities; the block uses the 12 values of the Disk Friction Clutch's table (the printed
    list with the last 0.19 repeated once more).
    """

    library = "brakes"
    tolerance_parameter = "velocity_tolerance"
    ports = FrictionClutchBase.ports + (SignalIn("N", "N", "normal force"),)
    kinetic_coefficient_names = LOADED_CONTACT_NAMES
    parameters = (
        Choice("force_action_region", ("define_effective_radius", "define_annular_region"),
               "Force action region"),
        Param("effective_torque_radius", 130.0, "mm", "Effective torque radius",
              rule=rules.positive(), visible=EFFECTIVE),
        Param("friction_disk_outside_diameter", 150.0, "mm", "Friction disk outside diameter",
              rule=rules.positive(), visible=ANNULAR),
        Param("friction_disk_inside_diameter", 100.0, "mm", "Friction disk inside diameter",
              rule=rules.positive(), visible=ANNULAR),
    ) + kinetic_coefficient_parameters(LOADED_CONTACT_NAMES) + (
        Param("static_friction_coefficient", 0.35, "1", "Static friction coefficient",
              rule=rules.positive()),
        Param("velocity_tolerance", 0.001, "rad/s", "Velocity tolerance", rule=rules.positive()),
        Param("threshold_force", 1.0, "N", "Threshold force", rule=rules.nonnegative()),
        Param("viscous_drag_torque_coefficient", 0.0, "N*m/(rad/s)",
              "Viscous drag torque coefficient", rule=rules.nonnegative()),
        Choice("initial_state", ("locked", "unlocked"), "Initial state"),
    )

    def validate(self):
        if self.values["force_action_region"] == "define_annular_region":
            outside = self.values["friction_disk_outside_diameter"]
            inside = self.values["friction_disk_inside_diameter"]
            if not inside < outside:
                raise self.error(f"must be less than the friction disk outside diameter "
                                 f"({outside * 1e3:g} mm), got {inside * 1e3:g} mm",
                                 "friction_disk_inside_diameter")
        validate_kinetic_coefficient(self, self.values["static_friction_coefficient"],
                                     "static_friction_coefficient")

    def derived_parameters(self):
        return kinetic_coefficient_tables(self)

    def friction(self, b, w):
        p = b.p
        if b.option("force_action_region") == "define_effective_radius":
            radius = p.effective_torque_radius
        else:
            r_o = p.friction_disk_outside_diameter / 2
            r_i = p.friction_disk_inside_diameter / 2
            radius = 2.0 / 3.0 * (r_o ** 3 - r_i ** 3) / (r_o ** 2 - r_i ** 2)
        tau_k, tau_s, margin = loaded_friction(self, b, w, radius)
        return tau_k, tau_s, -tau_s, p.viscous_drag_torque_coefficient * w, margin
