"""Cone Clutch: friction between two conical surfaces pressed together by a normal force."""

import math

import casadi as ca

from drivetrain.core import Choice, Param, SignalIn, rules
from drivetrain.library.clutches._friction_clutch import FrictionClutchBase
from drivetrain.library.clutches._kinetic_coefficient import (
    KINETIC_COEFFICIENT_PARAMETERS, kinetic_coefficient_tables, loaded_friction,
    validate_kinetic_coefficient)

RIGHT_ANGLE = math.pi / 2 * (1 + 1e-12)  # rad, with room for the round-off of 90 deg
ENGAGEMENT_BAND = 1e-6  # N: the hysteresis of the engagement at the threshold force


class ConeClutch(FrictionClutchBase):
    """Cone clutch or brake with kinetic and static friction, engaged by the normal force N.

    The cone of half angle alpha carries friction material between the diameters d_i and d_o;
    its friction acts at the effective torque radius

        r_eff = (d_o^3 - d_i^3) / (3 sin(alpha) (d_o^2 - d_i^2))

    (a flat annulus, alpha = 90 deg, gives the disk clutch's 2/3 (r_o^3 - r_i^3)/(r_o^2 - r_i^2);
    a narrower cone wedges harder and carries more torque for the same axial force).  The
    normal force applied is F_N = N while N exceeds the threshold force F_th, and 0 otherwise
    (so a negative N counts as zero); with it

        tau_K = k_K(|w|) * F_N * r_eff      (kinetic, while slipping; k_K fixed or a table)
        tau_S = k_S * F_N * r_eff           (static limits +-tau_S while locked)

    Slipping, the torque passed from B to F is t = -M * tau_K: it opposes the slip
    w = w_F - w_B.  The clutch is engaged (can lock and hold torque) only while N > F_th: a
    mode that changes only where N crosses F_th (an event), so that the torque, which steps by
    k F_th r_eff there, steps exactly at the crossing and not inside an integration step; a
    locked clutch whose N falls through F_th lets go there.  The crossing has a hysteresis of
    1e-6 N (engaged above F_th + 2e-6 N, released below F_th + 1e-6 N), so that a force decaying
    to zero with a zero threshold does not flip it on round-off.  It locks when the slip enters the velocity tolerance band (or reverses) and breaks away when
    the torque it holds leaves [-tau_S, tau_S].  The state machine (locking, break-away, the
    mode logged as ``mode``: +1 forward, 0 locked, -1 reverse) is FrictionClutchBase's;
    dissipated power |w * tau_K| while slipping, zero while locked.

    The reference gives this block no ranges for the geometry; the ones checked here are those its
    cone-clutch tab in the Synchronizer states: both diameters positive, the minimum diameter
    smaller than the maximum, 0 < alpha <= 90 deg.  The reference has no de-rating factor, number of
    surfaces or viscous drag, so neither has the block.
    """

    library = "clutches"
    tolerance_parameter = "velocity_tolerance"
    ports = FrictionClutchBase.ports + (SignalIn("N", "N", "normal force (>= 0)"),)
    parameters = (
        Param("contact_surface_maximum_diameter", 150.0, "mm", "Contact surface maximum diameter",
              rule=rules.positive()),
        Param("contact_surface_minimum_diameter", 100.0, "mm", "Contact surface minimum diameter",
              rule=rules.positive()),
        Param("cone_half_angle", 12.0, "deg", "Cone half angle",
              rule=rules.Rule(lambda x: 0.0 < x <= RIGHT_ANGLE,
                              "must be greater than zero and at most 90 deg")),
    ) + KINETIC_COEFFICIENT_PARAMETERS + (
        Param("static_friction_coefficient", 0.35, "1", "Static friction coefficient",
              rule=rules.positive()),
        Param("velocity_tolerance", 0.001, "rad/s", "Velocity tolerance", rule=rules.positive()),
        Param("threshold_force", 1.0, "N", "Threshold force", rule=rules.nonnegative()),
        Choice("initial_state", ("unlocked", "locked"), "Initial state"),
    )

    def validate(self):
        maximum = self.values["contact_surface_maximum_diameter"]
        minimum = self.values["contact_surface_minimum_diameter"]
        if not minimum < maximum:
            raise self.error(f"must be smaller than the contact surface maximum diameter "
                             f"({maximum * 1e3:g} mm), got {minimum * 1e3:g} mm",
                             "contact_surface_minimum_diameter")
        validate_kinetic_coefficient(self, self.values["static_friction_coefficient"],
                                     "static_friction_coefficient")

    def derived_parameters(self):
        return kinetic_coefficient_tables(self)

    def friction(self, b, w):
        p = b.p
        d_o, d_i = p.contact_surface_maximum_diameter, p.contact_surface_minimum_diameter
        radius = (d_o ** 3 - d_i ** 3) / (3.0 * ca.sin(p.cone_half_angle) * (d_o ** 2 - d_i ** 2))
        engaged = b.mode("engaged", 0, log=False)  # set at the engagement events
        tau_k, tau_s, _ = loaded_friction(self, b, w, radius, engaged)
        # engages above F_th + 2 band, lets go below F_th + band: a normal force that decays
        # to nothing (a linkage at rest on its seat) does not engage and let go on round-off
        band = ca.if_else(engaged == 1, ENGAGEMENT_BAND, 2.0 * ENGAGEMENT_BAND)
        margin = b.port("N").u - p.threshold_force - band
        return tau_k, tau_s, -tau_s, 0.0, margin

    def transition(self, state):
        """The engagement mode follows N against F_th; once it does, the friction state machine
        decides on the limits that it sets."""
        engaged = 1 if state["engagement"] > 0 else 0
        if engaged != state.mode("engaged"):
            return {"engaged": engaged}
        return super().transition(state)
