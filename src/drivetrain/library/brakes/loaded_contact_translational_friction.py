"""Loaded-Contact Translational Friction: locking friction between two sliding bodies pressed
together by a normal force."""

from drivetrain.core import Choice, Param, SignalIn, Translational, rules
from drivetrain.library.clutches._friction_clutch import FrictionClutchBase
from drivetrain.library.clutches._kinetic_coefficient import (
    LOADED_CONTACT_NAMES, kinetic_coefficient_parameters, kinetic_coefficient_tables,
    loaded_friction, validate_kinetic_coefficient)

# The reference prints 9 velocities and 10 coefficients; the table keeps the 9 velocities and
# the printed coefficients without their last (repeated) 0.19.
SPEEDS = (0, 0.1, 0.2, 0.3, 0.4, 0.5, 1, 2, 5)
COEFFICIENTS = (0.29, 0.28, 0.26, 0.22, 0.21, 0.2, 0.19, 0.19, 0.19)


class LoadedContactTranslationalFriction(FrictionClutchBase):
    """Friction between the sliding bodies B and F loaded with the normal force N (signal).

    The normal force acts on the contact only while it exceeds the threshold force F_th:
    F_N = N for N > F_th, else 0.  With it

        F_K = mu_K(|v|) * F_N       (kinetic, while sliding; mu_K fixed or a table of |v|)
        F_S = mu_S * F_N            (static limits +-F_S while locked)

    plus the viscous drag mu_visc * v.  While sliding, the force passed from B to F is
    f = -M * F_K - mu_visc * v, opposing the relative velocity v = v_F - v_B.  The contact
    can lock only while N > F_th: it locks when |v| enters the velocity tolerance band (or v
    reverses) and breaks away when the force it holds leaves [-F_S, F_S].  The state machine is
    FrictionClutchBase's in its translational form (slip ``v`` in m/s, force ``f`` in N); it
    starts locked unless ``initial_state`` is ``unlocked``.  Mode logged as ``mode`` (+1
    forward, 0 locked, -1 reverse); dissipated power -f * v while sliding.

    The reference prints the default table with 9 velocities (m/s) and 10 coefficients; the
    block drops the last, repeated, 0.19: [0.29 0.28 0.26 0.22 0.21 0.2 0.19 0.19 0.19].
    """

    library = "brakes"
    tolerance_parameter = "velocity_tolerance"
    ports = (Translational("B", "base"), Translational("F", "follower"),
             SignalIn("N", "N", "normal force"))
    across, through = "v", "f"
    kinetic_coefficient_names = LOADED_CONTACT_NAMES
    parameters = kinetic_coefficient_parameters(
        LOADED_CONTACT_NAMES, speed_unit="m/s", speeds=SPEEDS, coefficients=COEFFICIENTS) + (
        Param("static_friction_coefficient", 0.35, "1", "Static friction coefficient",
              rule=rules.positive()),
        Param("velocity_tolerance", 0.001, "m/s", "Velocity tolerance", rule=rules.positive()),
        Param("threshold_force", 1.0, "N", "Threshold force", rule=rules.nonnegative()),
        Param("viscous_drag_force_coefficient", 0.0, "N/(m/s)", "Viscous drag force coefficient",
              rule=rules.nonnegative()),
        Choice("initial_state", ("locked", "unlocked"), "Initial state"),
    )

    def validate(self):
        validate_kinetic_coefficient(self, self.values["static_friction_coefficient"],
                                     "static_friction_coefficient")

    def derived_parameters(self):
        return kinetic_coefficient_tables(self)

    def friction(self, b, v):
        force_k, force_s, margin = loaded_friction(self, b, v)
        return force_k, force_s, -force_s, b.p.viscous_drag_force_coefficient * v, margin
