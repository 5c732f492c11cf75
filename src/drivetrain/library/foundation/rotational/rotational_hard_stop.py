"""Rotational hard stop: a free gap between two angular bounds, elastic contact outside it."""

import casadi as ca

from drivetrain.core import Choice, Param, TwoPortRotational, rules

FREE, UPPER, LOWER = 0, 1, -1
BAND = 1e-9   # half-width (rad, relative to the bound when |bound| > 1) of the band at a bound
SLOW = 1e-9   # rad/s: in the band, a |w| below this keeps the current region


class RotationalHardStop(TwoPortRotational):
    """Double-sided angular stop between ports R and C, with contact regions as modes.

    phi is the relative angle R minus C plus ``initial_relative_angle`` (d(phi)/dt = w =
    w_R - w_C) and is the quantity the bounds apply to; the torque t acts as the through
    variable at R (t_R = t, t_C = -t), so a positive t pushes R back towards the gap.  The mode
    ``mode`` is 0 (free, lower <= phi <= upper), 1 (upper contact, phi > upper) or -1 (lower
    contact, phi < lower).  With the penetration p = phi - upper (upper contact) or
    p = phi - lower (lower contact), k the contact stiffness and d the contact damping:

    * free:                     t = 0
    * ``spring_damper``:        t = k*p + d*w while in contact
    * ``no_pull``:              t = k*p + clamp(d*w, -|k*p|, |k*p|) while in contact, so the
      damping part never exceeds the spring part and t never pulls the bodies together
      (t >= 0 at the upper bound, t <= 0 at the lower one, t = 0 at separation).

    Stored energy k*p^2/2 in contact (0 when free); dissipated power (t - k*p)*w, which is
    d*w^2 for ``spring_damper`` and clamp(d*w, ...)*w >= 0 for ``no_pull``, logged as
    ``power_dissipated``.  A bound may be put out of reach (e.g. 1e6 rad) for a one-sided stop.

    Entering and leaving contact are events: zero crossings of phi - upper and phi - lower stop
    the integrator and the ``transition`` rule decides the region from phi.  Within a band of
    1e-9 rad (relative for bounds beyond 1 rad) around a bound, where round-off decides the
    side, the direction of w decides instead (outward: contact, inward: free, |w| below
    1e-9 rad/s: unchanged, settled by two further zero crossings at the band edges), and a
    contact lasts while the bodies still move outward.  A stop may start in contact: the
    initial region follows from ``initial_relative_angle`` and the bounds, a structural choice
    (changing which region the stop starts in recompiles the model).
    """

    library = "foundation/rotational"
    with_displacement = True
    displacement_start = "initial_relative_angle"
    parameters = (
        Param("upper_bound", 0.1, "rad", "Upper bound"),
        Param("lower_bound", -0.1, "rad", "Lower bound"),
        Param("contact_stiffness", 1e6, "N*m/rad", "Contact stiffness", rule=rules.nonnegative()),
        Param("contact_damping", 0.1, "N*m/(rad/s)", "Contact damping", rule=rules.nonnegative()),
        Choice("contact_law", ("spring_damper", "no_pull"), "Contact law",
               default="spring_damper"),
        Param("initial_relative_angle", 0.0, "rad", "Initial relative angle"),
    )

    def validate(self):
        upper, lower = self.values["upper_bound"], self.values["lower_bound"]
        if not upper > lower:
            raise self.error(f"Upper bound must be greater than the lower bound, got upper "
                             f"{upper:g} rad and lower {lower:g} rad", "upper_bound")

    def initial_region(self):
        """The contact region at the start, from the initial relative angle."""
        phi, upper, lower = (self.values[name] for name in
                             ("initial_relative_angle", "upper_bound", "lower_bound"))
        return UPPER if phi > upper else LOWER if phi < lower else FREE

    def signature(self):
        # the initial region is part of the structure: a stop that starts in contact is
        # initialised in contact, not projected into it after a free start
        return super().signature() + (("initial_region", self.initial_region()),)

    def relation(self, b, w, t, phi):
        k, d = b.p.contact_stiffness, b.p.contact_damping
        upper, lower = b.p.upper_bound, b.p.lower_bound
        mode = b.mode("mode", initial=self.initial_region(),
                      labels={FREE: "free", UPPER: "upper contact", LOWER: "lower contact"})
        in_upper = mode == UPPER
        in_lower = mode == LOWER
        penetration = ca.if_else(in_upper, phi - upper, ca.if_else(in_lower, phi - lower, 0.0))
        if b.option("contact_law") == "no_pull":
            # a penetration of the wrong sign (round-off right at a bound) gives no torque
            penetration = ca.if_else(in_upper, ca.fmax(penetration, 0.0),
                                     ca.fmin(penetration, 0.0))
        # the spring and damping parts are unknowns of their own, and the stiffness enters
        # only a row scaled by 1/(1 + k): no Jacobian entry grows with a stiff contact, which
        # keeps the consistent-state solve at events well conditioned
        spring = b.variable("spring_torque", "N*m", log=False)
        damping = b.variable("damping_torque", "N*m", log=False)
        b.equation((spring - k * penetration) / (1.0 + k))
        if b.option("contact_law") == "spring_damper":
            b.equation(damping - ca.if_else(in_upper + in_lower, d * w, 0.0))
        else:
            limit = ca.fabs(spring)
            b.equation(damping - ca.fmin(ca.fmax(d * w, -limit), limit))
        b.equation(t - (spring + damping))
        dissipated = b.output("power_dissipated", damping * w, "W")
        b.energy(stored=0.5 * k * penetration * penetration, dissipated=dissipated)
        b.zero_crossing(phi - upper, "upper bound")
        b.zero_crossing(phi - lower, "lower bound")
        # the edges of the narrow band around each bound in which the sign of w decides
        # (see transition): they catch a body that crosses a bound too slowly for its
        # direction to tell
        band_upper = BAND * ca.fmax(1.0, ca.fabs(upper))
        band_lower = BAND * ca.fmax(1.0, ca.fabs(lower))
        b.zero_crossing(ca.if_else(in_upper, phi - (upper - band_upper),
                                   phi - (upper + band_upper)), "upper bound band")
        b.zero_crossing(ca.if_else(in_lower, phi - (lower + band_lower),
                                   phi - (lower - band_lower)), "lower bound band")

    def transition(self, state):
        current = int(state.mode("mode"))
        region = contact_region(state["phi"], state["w"], current,
                                self.values["upper_bound"], self.values["lower_bound"])
        return {"mode": region} if region != current else None

    def mode_quantities(self, state):
        """(what, value, unit) of the quantities its contact region is decided on."""
        return [("angle", state["phi"], "rad"), ("velocity", state["w"], "rad/s"),
                ("contact torque", state["t"], "N*m")]


def contact_region(phi, w, current, upper, lower):
    """The contact region for angle phi and relative velocity w, given the current one.

    Beyond a bound by more than the band: contact.  Within the band around a bound (where the
    integrator has located a crossing to within round-off): moving outward is contact, moving
    inward is free, |w| <= SLOW keeps the current region.  A contact also holds while the
    bodies still move outward (w beyond SLOW): it ends only by moving back across the bound.
    This keeps a decision when making the state consistent with the new region moves phi
    slightly back across the bound (the step in torque at the entry into spring_damper
    contact, d*w, is partly taken up by phi)."""
    band_upper = BAND * max(1.0, abs(upper))
    band_lower = BAND * max(1.0, abs(lower))
    if phi >= upper + band_upper:
        return UPPER
    if phi <= lower - band_lower:
        return LOWER
    if current == UPPER and w > SLOW:
        return UPPER
    if current == LOWER and w < -SLOW:
        return LOWER
    if phi > upper - band_upper:
        if w > SLOW:
            return UPPER
        if w < -SLOW:
            return FREE
        return current if current in (FREE, UPPER) else FREE
    if phi < lower + band_lower:
        if w < -SLOW:
            return LOWER
        if w > SLOW:
            return FREE
        return current if current in (FREE, LOWER) else FREE
    return FREE
