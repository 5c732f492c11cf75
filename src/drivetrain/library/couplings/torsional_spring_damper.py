"""Torsional Spring-Damper: spring, damper, locking Coulomb friction and optional compliant hard
stops in parallel between a rod and a case."""

import math
from types import SimpleNamespace

import casadi as ca

from drivetrain.core import Choice, Param, Rotational, rules
from drivetrain.library.clutches._friction_clutch import FrictionClutchBase
from drivetrain.library.foundation.rotational.rotational_hard_stop import (
    BAND, FREE, LOWER, UPPER, contact_region)

COMPLIANT = {"hard_stop_model": "compliant_hard_stops"}
CONTACT_LABELS = {FREE: "free", UPPER: "upper contact", LOWER: "lower contact"}


class TorsionalSpringDamper(FrictionClutchBase):
    """Rod R and case C coupled by a spring, a damper, locking Coulomb friction and (optional)
    compliant hard stops, all acting on the same relative motion.

    phi is the deformation (rod relative to case, d(phi)/dt = w = w_R - w_C, starting at the
    initial deformation), t the torque the block transmits, the through variable at R
    (t_R = t, t_C = -t, the sign of a spring's t; the reference's tau, the torque imposed on
    the rod, is -t):

        t = k * phi + mu * w + t_HS - t_fr

    * spring k (``restoring_spring_stiffness``) and damper mu (``viscous_friction_coefficient``);
    * hard stops (``compliant_hard_stops``): outside [lower, upper] the contact adds
      t_HS = k_HS * (phi - bound) + mu_HS * w, the bound being the one passed; 0 inside (and
      always with ``no_hard_stops``).  Entering and leaving contact are events (mode
      ``contact``: 0 free, 1 upper, -1 lower), decided as the Rotational Hard Stop decides them;
    * Coulomb friction t_fr (``friction_torque``, the torque the friction applies to the rod):
      while slipping t_fr = -M * tau_K, opposing w (M = sign of the slip, logged as ``mode``);
      locked (M = 0), w = 0 and t_fr is whatever holds the rod, while it stays within
      +-tau_S = +-R * tau_K, R the ratio of static to kinetic friction.  The friction locks
      when |w| falls into the velocity tolerance band (or w reverses) and breaks away when the
      torque it holds reaches tau_S.  With tau_K = 0 there is no friction and no locking.

    The torque compared with tau_S is the friction's own (the rest of the transmitted torque
    goes through the spring, damper and stops in parallel), as in the reference, which builds
    this block from a Loaded-Contact Rotational Friction in parallel with a spring, a damper
    and a hard stop.  Here it is one block: FrictionClutchBase supplies the friction's state
    machine (its base and follower being the case and the rod, its through variable the
    friction's share of the port torques), and the spring, damper and stop are equations
    added next to it, so that phi, w and t are the block's own variables.

    Energy: stored k phi^2/2 + k_HS p^2/2 (p the penetration); dissipated mu w^2 +
    mu_HS w^2 in contact + |tau_K w| while slipping, the total logged as ``power_dissipated``
    (the friction's alone as ``friction_power_dissipated``).  Which contact region the block
    starts in follows from the initial deformation (a structural choice, as for the hard stop).
    """

    library = "couplings"
    tolerance_parameter = "velocity_tolerance"
    ports = (Rotational("R", "rod"), Rotational("C", "case"))
    across, through = "w", "friction_torque"
    parameters = (
        Param("restoring_spring_stiffness", 1000.0, "N*m/rad", "Restoring spring stiffness",
              rule=rules.positive()),
        Param("viscous_friction_coefficient", 10.0, "N*m/(rad/s)", "Viscous friction coefficient",
              rule=rules.nonnegative()),
        Param("coulomb_friction_torque", 0.0, "N*m", "Coulomb friction torque",
              rule=rules.nonnegative()),
        Param("ratio_of_static_to_kinetic_friction", 1.1, "1",
              "Ratio of static to kinetic friction", rule=rules.greater_than(1.0)),
        Param("velocity_tolerance", 0.001, "rad/s", "Velocity tolerance", rule=rules.positive()),
        Choice("hard_stop_model", ("no_hard_stops", "compliant_hard_stops"), "Hard stop model"),
        Param("upper_bound", 10.0, "deg", "Upper bound", visible=COMPLIANT),
        Param("lower_bound", -10.0, "deg", "Lower bound", visible=COMPLIANT),
        Param("contact_stiffness", 1e6, "N*m/rad", "Contact stiffness", rule=rules.positive(),
              visible=COMPLIANT),
        Param("contact_damping", 10.0, "N*m/(rad/s)", "Contact damping", rule=rules.positive(),
              visible=COMPLIANT),
        Param("initial_deformation", 0.0, "deg", "Initial deformation"),
    )

    def _stops(self):
        return self.values["hard_stop_model"] == "compliant_hard_stops"

    def validate(self):
        if self._stops():
            upper, lower = self.values["upper_bound"], self.values["lower_bound"]
            if not upper > lower:
                raise self.error(f"must be greater than the lower bound "
                                 f"({math.degrees(lower):g} deg), got {math.degrees(upper):g} deg",
                                 "upper_bound")

    def initial_region(self):
        if not self._stops():
            return FREE
        phi, upper, lower = (self.values[name] for name in
                             ("initial_deformation", "upper_bound", "lower_bound"))
        return UPPER if phi > upper else LOWER if phi < lower else FREE

    def signature(self):
        return super().signature() + (("initial_region", self.initial_region()),)

    def friction(self, b, w):
        tau_k = b.p.coulomb_friction_torque
        tau_s = b.p.ratio_of_static_to_kinetic_friction * tau_k
        # engaged (able to lock) when there is friction at all; a constant event function
        return tau_k, tau_s, -tau_s, 0.0, ca.if_else(tau_k > 0, 1.0, -1.0)

    def build(self, b):
        p = b.p
        rod, case = b.port("R"), b.port("C")
        w = rod.w - case.w
        phi = b.state("phi", "rad", start="initial_deformation")
        b.equation(b.der(phi) - w)
        b.output("t", rod.t, "N*m")
        # the torque through spring, damper and stops; the friction carries the rest of the
        # port torques.  FrictionClutchBase writes t_B - t_fr = 0 and t_F + t_fr = 0 for its
        # base B (the case) and follower F (the rod), t_B and t_F being the friction's shares
        # of the port torques: t_R = parallel - t_fr, t_C = -t_R.
        parallel = b.variable("parallel_torque", "N*m", log=False)
        friction_power = self.build_friction(
            b, SimpleNamespace(w=case.w, friction_torque=case.t + parallel),
            SimpleNamespace(w=rod.w, friction_torque=rod.t - parallel),
            dissipation="friction_power_dissipated")
        stored = 0.5 * p.restoring_spring_stiffness * phi * phi
        damper = p.viscous_friction_coefficient * w
        dissipated = damper * w
        if self._stops():
            contact = b.mode("contact", initial=self.initial_region(), labels=CONTACT_LABELS)
            in_upper, in_lower = contact == UPPER, contact == LOWER
            k_hs, d_hs = p.contact_stiffness, p.contact_damping
            upper, lower = p.upper_bound, p.lower_bound
            penetration = ca.if_else(in_upper, phi - upper,
                                     ca.if_else(in_lower, phi - lower, 0.0))
            # the stiff contact enters a row scaled by 1/(1 + k_HS), as in the hard stop, so
            # that the consistent-state solves at events stay well conditioned
            stop_spring = b.variable("stop_spring_torque", "N*m", log=False)
            b.equation((stop_spring - k_hs * penetration) / (1.0 + k_hs))
            stop_damping = ca.if_else(in_upper + in_lower, d_hs * w, 0.0)
            b.equation(parallel - (p.restoring_spring_stiffness * phi + damper + stop_spring
                                   + stop_damping))
            stored = stored + 0.5 * k_hs * penetration * penetration
            dissipated = dissipated + stop_damping * w
            b.zero_crossing(phi - upper, "upper bound")
            b.zero_crossing(phi - lower, "lower bound")
            # the edges of the band around each bound in which the direction of w decides
            # (contact_region)
            band_upper = BAND * ca.fmax(1.0, ca.fabs(upper))
            band_lower = BAND * ca.fmax(1.0, ca.fabs(lower))
            b.zero_crossing(ca.if_else(in_upper, phi - (upper - band_upper),
                                       phi - (upper + band_upper)), "upper bound band")
            b.zero_crossing(ca.if_else(in_lower, phi - (lower + band_lower),
                                       phi - (lower - band_lower)), "lower bound band")
        else:
            b.equation(parallel - (p.restoring_spring_stiffness * phi + damper))
        b.energy(stored=stored, dissipated=dissipated)
        b.output("power_dissipated", dissipated + friction_power, "W")

    def transition(self, state):
        changes = super().transition(state) or {}
        if self._stops():
            current = int(state.mode("contact"))
            region = contact_region(state["phi"], state["w"], current,
                                    self.values["upper_bound"], self.values["lower_bound"])
            if region != current:
                changes["contact"] = region
        return changes or None
