"""Rotational hard stop: a free gap between two angular bounds, elastic contact outside it."""

import casadi as ca

from drivetrain.core import Choice, Param, TwoPortRotational, rules

FREE, UPPER, LOWER = 0, 1, -1


class RotationalHardStop(TwoPortRotational):
    """Double-sided angular stop between ports R and C, with contact regions as modes.

    phi is the relative angle R minus C plus ``initial_relative_angle`` (d(phi)/dt = w =
    w_R - w_C) and is the quantity the bounds apply to; the torque t acts as the through
    variable at R (t_R = t, t_C = -t), so a positive t pushes R back towards the gap.  The mode
    ``mode`` is 0 (free, lower <= phi <= upper), 1 (upper contact, phi > upper) or -1 (lower
    contact, phi < lower); it changes only at the zero crossings of phi - upper and
    phi - lower (and at the start, so a stop may start in contact).  With the penetration
    p = phi - upper (upper contact) or phi - lower (lower contact), k the contact stiffness
    and d the contact damping:

    * free:                     t = 0
    * ``spring_damper``:        t = k*p + d*w while in contact
    * ``no_pull``:              t = k*p + clamp(d*w, -|k*p|, |k*p|) while in contact, so the
      damping part never exceeds the spring part and t never pulls the bodies together
      (t >= 0 at the upper bound, t <= 0 at the lower one, t = 0 at separation).

    Stored energy k*p^2/2 in contact (0 when free); dissipated power (t - k*p)*w, which is
    d*w^2 for ``spring_damper`` and clamp(d*w, ...)*w >= 0 for ``no_pull``; both are logged,
    the latter as ``power_dissipated``.  A bound may be put out of reach (e.g. 1e6 rad) for a
    one-sided stop.  When the contact region is decided exactly at a bound (phi equal to it), the
    sign of w decides: moving outward enters contact, moving inward stays free.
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

    def relation(self, b, w, t, phi):
        k, d = b.p.contact_stiffness, b.p.contact_damping
        upper, lower = b.p.upper_bound, b.p.lower_bound
        mode = b.mode("mode", initial=FREE,
                      labels={FREE: "free", UPPER: "upper contact", LOWER: "lower contact"})
        in_upper = mode == UPPER
        in_lower = mode == LOWER
        penetration = ca.if_else(in_upper, phi - upper, ca.if_else(in_lower, phi - lower, 0.0))
        if b.option("contact_law") == "spring_damper":
            spring = k * penetration
            damping = ca.if_else(in_upper + in_lower, d * w, 0.0)
        else:
            # a penetration of the wrong sign (round-off right at a bound) gives no torque
            penetration = ca.if_else(in_upper, ca.fmax(penetration, 0.0),
                                     ca.fmin(penetration, 0.0))
            spring = k * penetration
            limit = ca.fabs(spring)
            damping = ca.fmin(ca.fmax(d * w, -limit), limit)
        b.equation(t - (spring + damping))
        dissipated = b.output("power_dissipated", damping * w, "W")
        b.energy(stored=0.5 * k * penetration * penetration, dissipated=dissipated)
        b.zero_crossing(phi - upper, "upper bound")
        b.zero_crossing(phi - lower, "lower bound")

    def transition(self, state):
        phi, w, current = state["phi"], state["w"], state.mode("mode")
        upper, lower = self.values["upper_bound"], self.values["lower_bound"]
        if phi > upper or (phi == upper and w > 0):
            region = UPPER
        elif phi < lower or (phi == lower and w < 0):
            region = LOWER
        elif phi == upper or phi == lower:
            region = current if w == 0 else FREE
        else:
            region = FREE
        return {"mode": region} if region != current else None
