"""Translational hard stop: free play between two bounds, a stiff damped contact outside."""

import casadi as ca

from drivetrain.core import Choice, Param, TwoPortTranslational, rules
from drivetrain.library.foundation.rotational.rotational_hard_stop import (
    BAND, FREE, LOWER, UPPER, contact_region)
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
    that changes only at events, decided as the Rotational Hard Stop decides them: beyond a
    bound by more than a band of 1e-9 m (relative to bounds beyond 1 m), contact; within the
    band the direction of v decides (outwards: contact, inwards: free), and a |v| below 1e-9
    m/s keeps the current region, so that a contact whose force fades to nothing while the
    body rests on the bound does not end and begin again on round-off.  Zero crossings at the
    bounds and at the band's edges stop the integrator; at the start the position decides,
    with v breaking the tie on a bound.  A stop may start in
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
        b.zero_crossing(x - p.upper_bound, "upper bound")
        b.zero_crossing(x - p.lower_bound, "lower bound")
        # the edges of the band around each bound in which the direction of v decides (see
        # contact_region): they catch a body that crosses a bound too slowly for its
        # direction to tell, or that starts at rest on it
        band_upper = BAND * ca.fmax(1.0, ca.fabs(p.upper_bound))
        band_lower = BAND * ca.fmax(1.0, ca.fabs(p.lower_bound))
        b.zero_crossing(ca.if_else(mode == UPPER, x - (p.upper_bound - band_upper),
                                   x - (p.upper_bound + band_upper)), "upper bound band")
        b.zero_crossing(ca.if_else(mode == LOWER, x - (p.lower_bound + band_lower),
                                   x - (p.lower_bound - band_lower)), "lower bound band")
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
        if state.initial and current == FREE:  # once in contact, the band's rule holds
            new = _initial_region(x, v, upper, lower)
        else:
            new = contact_region(x, v, current, upper, lower)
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
