"""The contact law that the rotational and translational hard stops share."""

import casadi as ca

FREE, UPPER, LOWER = 0, 1, -1
REGION_LABELS = {FREE: "free", UPPER: "upper contact", LOWER: "lower contact"}


def contact_law(b, mode, position, velocity, through, quantity, unit):
    """The contact ``quantity`` ("force" or "torque", in ``unit``) ``through`` of a stop in
    region ``mode`` at ``position`` relative to the bounds, moving at ``velocity``; returns
    (penetration, damping part).

    With the penetration p beyond the bound of the current contact region (0 when free), k the
    contact stiffness and d the contact damping: ``spring_damper`` gives k p + d v in contact;
    ``no_pull`` gives k p + clamp(d v, -|k p|, |k p|), with p of the penetrating sign only, so
    the damping part never exceeds the spring part and the force never pulls.

    The spring and damping parts are unknowns of their own, and the stiffness enters only a
    row scaled by 1/(1 + k): no Jacobian entry grows with a stiff contact, and the kinks of the
    clamp act on a variable of their own, which keeps the consistent-state solve at events
    well conditioned (several light bodies on stiff contacts that close at once)."""
    k, d = b.p.contact_stiffness, b.p.contact_damping
    in_upper, in_lower = mode == UPPER, mode == LOWER
    penetration = ca.if_else(in_upper, position - b.p.upper_bound,
                             ca.if_else(in_lower, position - b.p.lower_bound, 0.0))
    spring = b.variable(f"spring_{quantity}", unit, log=False)
    damping = b.variable(f"damping_{quantity}", unit, log=False)
    if b.option("contact_law") == "no_pull":
        # a penetration of the wrong sign (round-off right at a bound) gives no force
        penetration = ca.if_else(in_upper, ca.fmax(penetration, 0.0), ca.fmin(penetration, 0.0))
        limit = ca.fabs(spring)
        b.equation(damping - ca.fmin(ca.fmax(d * velocity, -limit), limit))
    else:
        b.equation(damping - ca.if_else(in_upper + in_lower, d * velocity, 0.0))
    b.equation((spring - k * penetration) / (1.0 + k))
    b.equation(through - (spring + damping))
    return penetration, damping
