"""Translational hard stop: free play between two bounds, a stiff damped contact outside."""

import casadi as ca

from drivetrain.core import Choice, Param, TwoPortTranslational, rules

FREE, UPPER, LOWER = 0, 1, -1
SLOW = 1e-9  # m/s: on a bound, a speed below this is round-off
ON_BOUND = 1e-10  # m (relative to the bound when larger than 1 m): "on the bound"


class TranslationalHardStop(TwoPortTranslational):
    """Double-sided hard stop between R and C.

    x is the relative position R minus C plus ``initial_relative_position`` (dx/dt = v =
    v_R - v_C); the bounds apply to x.  Between ``lower_bound`` and ``upper_bound`` the ports
    move freely and f = 0.  Outside, with penetration p = x - upper (> 0) or p = x - lower
    (< 0), stiffness k and damping d:

    - ``spring_damper``: f = k p + d v while in contact (the damping part may pull at
      separation);
    - ``no_pull``: f = k p + clip(d v, -|k p|, |k p|): the damping part never exceeds the
      spring part in magnitude, so f never pulls the bodies together and is zero at
      separation.

    f is the through variable at R (f_C = -f), so a positive f pushes R back down.  The contact
    region is a mode (0 free, 1 upper contact, -1 lower contact, logged as ``<block>.mode``)
    that changes only at events: zero crossings of x - upper and x - lower stop the integrator
    and ``transition`` decides the region from x and the direction of v (contact begins
    beyond a bound moving outwards and ends inside it moving inwards; at the start the
    position alone decides, with v breaking the tie on a bound).  A stop may start in
    contact, and a far-away bound makes it one-sided.  Stored energy k p^2 / 2 in contact;
    the damping part's power is dissipated (logged as ``power_dissipated``).
    """

    library = "foundation/translational"
    with_displacement = True
    displacement_start = "initial_relative_position"
    parameters = (
        Param("upper_bound", 0.1, "m", "Upper bound"),
        Param("lower_bound", -0.1, "m", "Lower bound"),
        Param("contact_stiffness", 1e6, "N/m", "Contact stiffness", rule=rules.nonnegative()),
        Param("contact_damping", 0.1, "N/(m/s)", "Contact damping", rule=rules.nonnegative()),
        Choice("contact_law", ("spring_damper", "no_pull"), "Contact law",
               default="spring_damper"),
        Param("initial_relative_position", 0.0, "m", "Initial relative position"),
    )

    def validate(self):
        upper, lower = self.values["upper_bound"], self.values["lower_bound"]
        if not upper > lower:
            raise self.error(f"Upper bound must be greater than the lower bound ({lower:g} m), "
                             f"got {upper:g} m", "upper_bound")

    def relation(self, b, v, f, x):
        p = b.p
        k, d = p.contact_stiffness, p.contact_damping
        mode = b.mode("mode", initial=FREE,
                      labels={FREE: "free", UPPER: "upper contact", LOWER: "lower contact"})
        pen_upper = x - p.upper_bound
        pen_lower = x - p.lower_bound
        if b.option("contact_law") == "no_pull":
            # only the penetrating side counts, and damping is capped by the spring part
            pen_upper = ca.fmax(pen_upper, 0.0)
            pen_lower = ca.fmin(pen_lower, 0.0)
            spring_upper, spring_lower = k * pen_upper, k * pen_lower
            damping_upper = ca.fmin(ca.fmax(d * v, -spring_upper), spring_upper)
            damping_lower = ca.fmin(ca.fmax(d * v, spring_lower), -spring_lower)
        else:
            spring_upper, spring_lower = k * pen_upper, k * pen_lower
            damping_upper = damping_lower = d * v

        def by_region(upper, lower):
            return ca.if_else(mode == UPPER, upper, ca.if_else(mode == LOWER, lower, 0.0))

        b.equation(f - by_region(spring_upper + damping_upper, spring_lower + damping_lower))
        # in contact, the bound's event is moved inside by twice the band: a contact held at
        # rest on its bound (kept by the rule below) still lets go where it clearly separates
        release = 2.0 * ON_BOUND
        b.zero_crossing(x - p.upper_bound + ca.if_else(
            mode == UPPER, release * ca.fmax(1.0, ca.fabs(p.upper_bound)), 0.0), "upper bound")
        b.zero_crossing(x - p.lower_bound - ca.if_else(
            mode == LOWER, release * ca.fmax(1.0, ca.fabs(p.lower_bound)), 0.0), "lower bound")
        dissipated = b.output("power_dissipated",
                              by_region(damping_upper * v, damping_lower * v), "W")
        b.energy(stored=by_region(0.5 * k * pen_upper * pen_upper,
                                  0.5 * k * pen_lower * pen_lower),
                 dissipated=dissipated)

    def transition(self, state):
        x, v = state["x"], state["v"]
        upper = self.values["upper_bound"]
        lower = self.values["lower_bound"]
        current = int(state.mode("mode"))
        if state.initial:
            new = _initial_region(x, v, upper, lower)
        else:
            new = _next_region(x, v, upper, lower, current, state["f"])
        return {"mode": new} if new != current else None

    def mode_quantities(self, state):
        """(what, value, unit) of the quantities its contact region is decided on."""
        return [("position", state["x"], "m"), ("velocity", state["v"], "m/s"),
                ("contact force", state["f"], "N")]


def _band(bound):
    return ON_BOUND * max(1.0, abs(bound))


def _on(x, bound):
    return abs(x - bound) <= _band(bound)


def _initial_region(x, v, upper, lower):
    """At the start the position decides; on a bound, the direction of motion does."""
    if x > upper or (_on(x, upper) and v > 0.0):
        return UPPER
    if x < lower or (_on(x, lower) and v < 0.0):
        return LOWER
    return FREE


def _next_region(x, v, upper, lower, current, f):
    """The region after an event: a contact begins when the body is beyond a bound (or on it)
    and moving outwards, and ends when it is back on the bound or inside and not moving
    outwards.

    The velocity condition gives the rule a hysteresis that the event handling needs: the
    state is made consistent after each mode change, and that projection may move x by a
    small amount back across the bound that was just crossed; deciding on position alone
    would then switch the mode straight back, and the same crossing would recur.  On a bound,
    a speed below SLOW is round-off and keeps a contact: one whose force decays to nothing
    while it is held (a massless body coming to rest on the bound) does not let go on the
    sign of that round-off, nor while the contact still pushes (f); it lets go once the body
    is clearly inside (its event is there)."""
    still = abs(v) <= SLOW
    if current == UPPER:
        if v > 0.0 or x > upper + _band(upper) or (_on(x, upper) and (still or f > 0.0)):
            return UPPER
        return LOWER if x < lower and v < 0.0 else FREE
    if current == LOWER:
        if v < 0.0 or x < lower - _band(lower) or (_on(x, lower) and (still or f < 0.0)):
            return LOWER
        return UPPER if x > upper and v > 0.0 else FREE
    if (x > upper and v >= 0.0) or (_on(x, upper) and v > 0.0):
        return UPPER
    if (x < lower and v <= 0.0) or (_on(x, lower) and v < 0.0):
        return LOWER
    return FREE
