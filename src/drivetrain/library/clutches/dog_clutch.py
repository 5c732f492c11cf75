"""Dog Clutch: a ring with rectangular teeth slid by a shift linkage into a toothed hub."""

import math

import casadi as ca

from drivetrain.core import Choice, Param, Rotational, SignalOut, Translational, rules
from drivetrain.library.clutches._dog_teeth import BAND, UnboundedParam, side
from drivetrain.library.clutches._friction_clutch import FrictionClutchBase
from drivetrain.library.foundation.rotational.rotational_hard_stop import contact_region

APPROXIMATION, DYNAMIC = "friction_clutch_approximation", "dynamic_with_backlash"
POSITIVE = "positive_shift_linkage_displacement_engages_clutch"
NEGATIVE = "negative_shift_linkage_displacement_engages_clutch"
BACK_STOP, NO_BACK_STOP = "hard_stop_when_fully_disengaged", "no_hard_stop_when_fully_disengaged"
DYNAMIC_ONLY = {"torque_transmission_model": DYNAMIC}
APPROXIMATION_ONLY = {"torque_transmission_model": APPROXIMATION}

VELOCITY_TOLERANCE = 1e-3   # rad/s: the friction clutch approximation's locking band
VELOCITY_THRESHOLD = 1e-2   # m/s: v_th of the tooth-tooth friction on the shift linkage
FAR = 1e9                   # m: where the back stop is when there is none
FREE, FRONT, BACK = 0, 1, -1
OPEN, BLOCKED = 0, 1
STOP_LABELS = {FREE: "free", FRONT: "front stop", BACK: "back stop"}
CONTACT_LABELS = {0: "in backlash", 1: "upper flank", -1: "lower flank"}


class DogClutch(FrictionClutchBase):
    """Dog clutch: the ring on R is pushed by the shift linkage S into the hub on H.

    Shift linkage.  x is the position of S (logged as ``x`` and output at X), v = dx/dt;
    z = x (or -x when a negative displacement engages) is the travel towards the hub: 0 fully
    disengaged, z_gap + h fully engaged.  The linkage is massless: the force the network
    applies at S (in the direction of z) balances the end stops and friction,

        f_z = k_stop p + mu_stop v_z (in stop contact) + mu_T v_z
              + k_K F_N tanh(4 v_z / v_th)                (dynamic model only)

    with the penetration p beyond the back stop (z < 0, when there is one) or the front stop.
    The front stop is at z_gap while the teeth may not mesh (|w| >= w_max, or in the dynamic
    model the ring teeth not facing the hub gaps, |phi| > delta/2), and at z_gap + h when they
    may (``blocked``: 1 / 0, decided whenever the ring is not yet among the hub teeth,
    z <= z_gap; a ring already among them stays free to move).  The slip is w = w_R - w_H;
    t is the torque passed from H to R (t_H = t, t_R = -t).  The clutch is engaged when the
    teeth overlap by more than h_o: z > z_gap + h_o (``engaged``).

    Friction clutch approximation.  A friction clutch (FrictionClutchBase's state machine,
    mode ``mode``: +1, 0 locked, -1) whose static and kinetic torque grow linearly with the
    overlap, tau = tau_max * clamp((z - z_gap - h_o) / (h - h_o), 0, 1): zero at the minimum
    overlap, tau_max fully engaged.  The reference gives no kinetic friction and no velocity
    tolerance for it: an engaged clutch that slips transmits the same tau (so it synchronises
    and locks), and it locks within 1e-3 rad/s.

    Dynamic with backlash.  phi is the ring-hub angle within one tooth pitch 2 pi / N (the
    state ``relative_angle`` integrates w; while disengaged phi wraps into [-pi/N, pi/N],
    counted by the mode ``turns``).  Engaged, the teeth apply the contact torque of a
    backlash of width delta: t = 0 for |phi| < delta/2, and otherwise
    t = -(k (phi -+ delta/2) + mu_R w), the flank contact (``contact``) being a mode as in
    the Rotational Hard Stop.  The normal force on the sliding teeth is F_N = |t| / r
    (r the teeth mean radius); the tanh velocity threshold v_th, not a parameter of the reference,
    is 0.01 m/s.  No static friction, no locking.

    Energy: the stops and teeth store k p^2 / 2; the stops' and teeth's damping, the linkage
    drag, the tooth friction and the approximation's slipping dissipate (total logged as
    ``power_dissipated``, which is |w t| + the linkage losses).  Engaging with the teeth
    already past a flank (the ring slid in while the slip carried phi out of the backlash)
    starts a contact with stored energy that no port supplied; the shift then does not
    balance energy exactly (as for the real teeth, whose impact the model does not resolve).

    Where the reference is silent or unclear: its port table names R the hub and H the ring, but
    its slip is w_R - w_H and the synchronizers call R the ring; R is the ring here.  The
    linkage travel direction (a heading without text in the reference) takes the Synchronizer's
    two options.  The teeth face the gaps when |phi| <= delta/2.  Rules the reference does not
    print but the geometry needs: the tooth overlap to engage below the tooth height, a whole
    number of teeth, a backlash below the tooth pitch.  The maximum engagement velocity may
    be ``inf`` (the default).
    """

    library = "clutches"
    # R and H first: the friction-clutch state machine reads its domain from the first port
    ports = (Rotational("R", "clutch ring"), Rotational("H", "clutch hub"),
             Translational("S", "ring shifter handle"),
             SignalOut("X", "m", "shift linkage position"))
    parameters = (
        Choice("torque_transmission_model", (APPROXIMATION, DYNAMIC), "Torque transmission model"),
        Param("maximum_transmitted_torque", 1000.0, "N*m", "Maximum transmitted torque",
              rule=rules.positive(), visible=APPROXIMATION_ONLY),
        Param("clutch_teeth_mean_radius", 50.0, "mm", "Clutch teeth mean radius",
              rule=rules.positive()),
        Param("number_of_teeth", 6.0, "1", "Number of teeth", rule=rules.at_least(1),
              visible=DYNAMIC_ONLY),
        Param("rotational_backlash", 10.0, "deg", "Rotational backlash", rule=rules.positive(),
              visible=DYNAMIC_ONLY),
        Param("torsional_stiffness", 1e7, "N*m/rad", "Torsional stiffness", rule=rules.positive(),
              visible=DYNAMIC_ONLY),
        Param("torsional_damping", 100.0, "N*m/(rad/s)", "Torsional damping",
              rule=rules.positive(), visible=DYNAMIC_ONLY),
        Param("tooth_height", 10.0, "mm", "Tooth height", rule=rules.positive()),
        Choice("hard_stop_at_back_of_shift_linkage", (NO_BACK_STOP, BACK_STOP),
               "Hard stop at back of shift linkage", default=BACK_STOP),
        Param("ring_hub_clearance_when_disengaged", 3.0, "mm", "Ring-hub clearance when disengaged",
              rule=rules.positive()),
        Param("ring_stop_stiffness", 1e6, "N/m", "Ring stop stiffness", rule=rules.positive()),
        Param("ring_stop_damping", 1000.0, "N/(m/s)", "Ring stop damping",
              rule=rules.nonnegative()),
        Param("shift_linkage_viscous_friction_coefficient", 100.0, "N/(m/s)",
              "Shift linkage viscous friction coefficient", rule=rules.positive()),
        Param("tooth_tooth_friction_coefficient", 0.05, "1", "Tooth-tooth friction coefficient",
              rule=rules.positive(), visible=DYNAMIC_ONLY),
        Choice("linkage_travel_direction", (POSITIVE, NEGATIVE), "Linkage travel direction"),
        UnboundedParam("maximum_engagement_velocity", math.inf, "rad/s",
                       "Maximum engagement velocity", rule=rules.positive()),
        Param("tooth_overlap_to_engage", 3.0, "mm", "Tooth overlap to engage",
              rule=rules.positive()),
        Choice("clutch_initial_state", ("disengaged", "engaged"), "Clutch initial state"),
        Param("initial_shift_linkage_position", 0.0, "mm", "Initial shift linkage position"),
        Param("initial_ring_hub_offset_angle", 0.0, "deg", "Initial ring-hub offset angle",
              visible=DYNAMIC_ONLY),
    )

    # ---- parameters ------------------------------------------------------------------------
    def dynamic(self):
        return self.values["torque_transmission_model"] == DYNAMIC

    def direction(self):
        return -1.0 if self.values["linkage_travel_direction"] == NEGATIVE else 1.0

    def starts_engaged(self):
        return self.values["clutch_initial_state"] == "engaged"

    def starts_locked(self):
        return self.starts_engaged()

    def tolerance(self):
        return VELOCITY_TOLERANCE

    def tolerance_symbol(self, b):
        return VELOCITY_TOLERANCE

    def validate(self):
        v = self.values
        h, overlap = v["tooth_height"], v["tooth_overlap_to_engage"]
        gap = v["ring_hub_clearance_when_disengaged"]
        if not overlap < h:
            raise self.error(f"must be smaller than the tooth height ({h * 1e3:g} mm), got "
                             f"{overlap * 1e3:g} mm", "tooth_overlap_to_engage")
        z0 = self.direction() * v["initial_shift_linkage_position"]
        edge = (gap + overlap) * 1e3
        travel = "" if self.direction() > 0 else "minus "
        if self.starts_engaged() and not z0 > gap + overlap:
            raise self.error(
                f"{travel}the position must be greater than the ring-hub clearance plus the "
                f"tooth overlap to engage ({edge:g} mm) when the clutch starts engaged, got "
                f"{v['initial_shift_linkage_position'] * 1e3:g} mm",
                "initial_shift_linkage_position")
        if not self.starts_engaged() and not z0 < gap + overlap:
            raise self.error(
                f"{travel}the position must be smaller than the ring-hub clearance plus the "
                f"tooth overlap to engage ({edge:g} mm) when the clutch starts disengaged, got "
                f"{v['initial_shift_linkage_position'] * 1e3:g} mm",
                "initial_shift_linkage_position")
        if not self.dynamic():
            return
        teeth = v["number_of_teeth"]
        if teeth != round(teeth):
            raise self.error(f"must be a whole number, got {teeth:g}", "number_of_teeth")
        backlash = v["rotational_backlash"]
        pitch = 2.0 * math.pi / teeth
        if not backlash < pitch:
            raise self.error(f"must be smaller than the tooth pitch 360 deg / number_of_teeth "
                             f"({math.degrees(pitch):g} deg), got {math.degrees(backlash):g} deg",
                             "rotational_backlash")
        phi0 = v["initial_ring_hub_offset_angle"]
        limit = backlash / 2.0 if self.starts_engaged() else math.pi / teeth
        if abs(phi0) > limit * (1 + 1e-12):
            what = ("half the rotational backlash" if self.starts_engaged()
                    else "180 deg / number_of_teeth")
            raise self.error(f"must lie within +-{math.degrees(limit):g} deg ({what}) when the "
                             f"clutch starts {v['clutch_initial_state']}, got "
                             f"{math.degrees(phi0):g} deg", "initial_ring_hub_offset_angle")

    def has_back_stop(self):
        return self.values["hard_stop_at_back_of_shift_linkage"] == BACK_STOP

    def initial_stop(self):
        v = self.values
        z0 = self.direction() * v["initial_shift_linkage_position"]
        if self.has_back_stop() and z0 < 0:
            return BACK
        full = v["ring_hub_clearance_when_disengaged"] + v["tooth_height"]
        return FRONT if z0 > full else FREE

    def signature(self):
        return super().signature() + (("initial_stop", self.initial_stop()),)

    # ---- equations -------------------------------------------------------------------------
    def build(self, b):
        if self.dynamic():
            self._build_dynamic(b)
        else:
            # the state machine's base and follower are H and R, so its slip w_F - w_B is the
            # the reference's w_R - w_H; friction() adds the linkage and keeps its power aside
            clutch_power = self.build_friction(b, b.port("H"), b.port("R"),
                                               dissipation="clutch_power_dissipated")
            b.output("power_dissipated", clutch_power + self._linkage_power, "W")

    def friction(self, b, w):
        """The approximation's torques from the overlap; adds the shift linkage."""
        p = b.p
        z, self._linkage_power = self._linkage(b, w, 0.0)
        margin = z - p.ring_hub_clearance_when_disengaged - p.tooth_overlap_to_engage
        fraction = ca.fmin(ca.fmax(margin / (p.tooth_height - p.tooth_overlap_to_engage), 0.0),
                           1.0)
        tau = p.maximum_transmitted_torque * fraction
        b.output("engaged", ca.if_else(margin > 0, 1.0, 0.0), "1")
        return tau, tau, -tau, 0.0, margin

    def _build_dynamic(self, b):
        p = b.p
        R, H = b.port("R"), b.port("H")
        w = b.variable("w", "rad/s")
        b.equation(w - (R.w - H.w))
        t = b.variable("t", "N*m")
        b.equation(H.t - t)
        b.equation(R.t + t)
        angle = b.state("relative_angle", "rad", start="initial_ring_hub_offset_angle")
        b.equation(b.der(angle) - w)
        turns = b.mode("turns", 0, log=False)
        pitch = 2.0 * math.pi / p.number_of_teeth
        phi = b.output("phi", angle - turns * pitch, "rad")
        engaged = b.mode("engaged", 1 if self.starts_engaged() else 0,
                         labels={0: "disengaged", 1: "engaged"})
        contact = b.mode("contact", 0, labels=CONTACT_LABELS)
        half = p.rotational_backlash / 2.0
        in_contact = ca.logic_and(engaged == 1, contact != 0)
        penetration = ca.if_else(in_contact, ca.if_else(contact == 1, phi - half, phi + half), 0.0)
        k = p.torsional_stiffness
        spring = b.variable("tooth_spring_torque", "N*m", log=False)
        damping = b.variable("tooth_damping_torque", "N*m", log=False)
        b.equation((spring - k * penetration) / (1.0 + k))   # scaled: see RotationalHardStop
        b.equation(damping - ca.if_else(in_contact, p.torsional_damping * w, 0.0))
        b.equation(t + spring + damping)
        normal = ca.fabs(t) / p.clutch_teeth_mean_radius
        z, linkage_power = self._linkage(b, w, normal, phi=phi)
        teeth_power = damping * w
        b.output("power_dissipated", teeth_power + linkage_power, "W")
        b.energy(stored=0.5 * k * penetration * penetration, dissipated=teeth_power)
        b.zero_crossing(phi - half, "upper flank")
        b.zero_crossing(phi + half, "lower flank")
        band = BAND * ca.fmax(1.0, half)
        b.zero_crossing(ca.if_else(contact == 1, phi - (half - band), phi - (half + band)),
                        "upper flank band")
        b.zero_crossing(ca.if_else(contact == -1, phi + (half - band), phi + (half + band)),
                        "lower flank band")
        b.zero_crossing(ca.if_else(engaged == 1, 1.0, phi - math.pi / p.number_of_teeth),
                        "pitch wrap up")
        b.zero_crossing(ca.if_else(engaged == 1, 1.0, phi + math.pi / p.number_of_teeth),
                        "pitch wrap down")
        b.zero_crossing(z - p.ring_hub_clearance_when_disengaged - p.tooth_overlap_to_engage,
                        "tooth overlap")

    def _linkage(self, b, w, normal, phi=None):
        """Shift linkage: position, end stops, friction; returns (z, dissipated power)."""
        p = b.p
        S = b.port("S")
        x = b.state("x", "m", start="initial_shift_linkage_position")
        b.equation(b.der(x) - S.v)
        b.equation(b.port("X").u - x)
        v = b.output("v", S.v, "m/s")
        s = self.direction()
        z, v_z = s * x, s * v
        blocked = b.mode("blocked", OPEN, labels={OPEN: "open", BLOCKED: "blocked"})
        b.mode("among_teeth", 0, log=False)   # z > z_gap at the last decision
        stop = b.mode("stop", self.initial_stop(), labels=STOP_LABELS)
        gap = p.ring_hub_clearance_when_disengaged
        front = gap + ca.if_else(blocked == BLOCKED, 0.0, p.tooth_height)
        back = 0.0 if self.has_back_stop() else -FAR
        penetration = ca.if_else(stop == FRONT, z - front, ca.if_else(stop == BACK, z - back, 0.0))
        k = p.ring_stop_stiffness
        spring = b.variable("stop_spring_force", "N", log=False)
        b.equation((spring - k * penetration) / (1.0 + k))
        stop_damping = ca.if_else(stop != FREE, p.ring_stop_damping * v_z, 0.0)
        drag = p.shift_linkage_viscous_friction_coefficient * v_z
        force = spring + stop_damping + drag
        tooth_friction = 0.0
        if self.dynamic():
            tooth_friction = (p.tooth_tooth_friction_coefficient * normal
                              * ca.tanh(4.0 * v_z / VELOCITY_THRESHOLD))
            force = force + tooth_friction
        b.equation(S.f - s * force)
        power = (stop_damping + drag) * v_z + tooth_friction * v_z
        b.energy(stored=0.5 * k * penetration * penetration,
                 dissipated=power)
        b.zero_crossing(z - front, "front stop")
        # the back stop is found by its band edges alone: a linkage at rest on z = 0 (the
        # default start) would otherwise sit on an event function that is identically zero
        band_front = BAND * ca.fmax(1.0, ca.fabs(front))
        b.zero_crossing(ca.if_else(stop == FRONT, z - (front - band_front),
                                   z - (front + band_front)), "front stop band")
        b.zero_crossing(ca.if_else(stop == BACK, z - (back + BAND), z - (back - BAND)),
                        "back stop band")
        b.zero_crossing(z - gap, "teeth reached")
        limit = ca.fmin(p.maximum_engagement_velocity, 1e12)
        b.zero_crossing(ca.fabs(w) - limit, "maximum engagement velocity")
        return z, power

    # ---- modes -----------------------------------------------------------------------------
    def transition(self, state):
        v = self.values
        changes = {}
        dynamic = self.dynamic()
        if not dynamic:
            changes.update(FrictionClutchBase.transition(self, state) or {})
        s = self.direction()
        z, v_z, w = s * state["x"], s * state["v"], state["w"]
        gap, h = v["ring_hub_clearance_when_disengaged"], v["tooth_height"]
        # the slip is below the maximum engagement velocity; at the limit (where its event
        # puts the state) the direction of |w| decides, so that the projection after a mode
        # change cannot flip the decision on round-off
        shrinking = 0.0 if dynamic else -math.copysign(1.0, w) * state["a"]
        allowed = bool(side(v["maximum_engagement_velocity"] - abs(w), shrinking,
                            int(state.mode("blocked")) == OPEN))
        if dynamic:
            teeth = v["number_of_teeth"]
            pitch = 2.0 * math.pi / teeth
            half = v["rotational_backlash"] / 2.0
            engaged = int(state.mode("engaged"))
            engaged_new = side(z - gap - v["tooth_overlap_to_engage"], v_z, engaged)
            if engaged_new != engaged:
                changes["engaged"] = engaged_new
            turns = state.mode("turns")
            phi = state["phi"]
            if not engaged_new:
                edge = math.pi / teeth
                if phi > edge * (1 + 1e-12) or (phi > edge * (1 - 1e-9) and w > 0):
                    turns += 1
                elif phi < -edge * (1 + 1e-12) or (phi < -edge * (1 - 1e-9) and w < 0):
                    turns -= 1
                if turns != state.mode("turns"):
                    changes["turns"] = turns
                    phi = state["relative_angle"] - turns * pitch
            contact = int(state.mode("contact"))
            contact_new = contact_region(phi, w, contact, half, -half)
            if contact_new != contact:
                changes["contact"] = contact_new
            allowed = allowed and contact_new == FREE
        # the teeth are let in or not when the ring arrives at them (also when a fixed step
        # has carried it a little past z_gap); a ring already among them stays free
        blocked = int(state.mode("blocked"))
        among = int(state.mode("among_teeth"))
        if state.initial:
            among = side(z - gap, 0.0, 0)
        if not among:
            blocked_new = OPEN if allowed else BLOCKED
        else:
            blocked_new = OPEN if allowed else blocked
        among_new = side(z - gap, v_z, among)
        if among_new != int(state.mode("among_teeth")):
            changes["among_teeth"] = among_new
        stop = int(state.mode("stop"))
        if blocked_new != blocked:
            changes["blocked"] = blocked_new
            if stop == FRONT:
                stop = FREE   # the front stop moved: decide afresh
        front = gap + (0.0 if blocked_new == BLOCKED else h)
        back = 0.0 if self.has_back_stop() else -FAR
        stop_new = contact_region(z, v_z, stop, front, back)
        if stop_new != int(state.mode("stop")):
            changes["stop"] = stop_new
        return changes or None
