"""Meshing and viscous losses shared by the gear blocks.

A mesh couples two wheel velocities u1, u2 (absolute, or relative to a carrier) by the ideal
constraint ``c1*u1 + c2*u2 = 0``; its reaction ``lam`` gives the ideal torques ``c1*lam`` and
``c2*lam`` at the wheels (the transpose of the constraint, so the ideal mesh conserves power).
Torques here are in our through-variable convention: what the network applies to the gear at
that wheel, so ``t*u`` is the power entering the gear there.

With losses, power still flows through the mesh, but the side it flows out of receives only the
fraction eta of it (our reading of the reference: efficiency means P_out = eta * P_in in the
direction of power flow, forward and reverse; see model-format.md, "Clarifications").  Power
enters at wheel 1 (forward flow) when ``c1*lam*u1 > 0``; then the torque on wheel 2 is scaled by
the forward efficiency, otherwise the torque on wheel 1 by the reverse efficiency.

Near standstill the loss fades out smoothly: the efficiency used is
``1 - (1 - eta) * tanh(4*|speed| / threshold)``, so it is eta well above the threshold and tends
to one at rest.  A negative reverse efficiency (self-locking) makes the mesh hold a back-driving
load: the regularised efficiency crosses zero at a speed below the threshold, where the load
finds its equilibrium instead of driving the gear.
"""

import math

import casadi as ca


def regularised(efficiency, speed, threshold):
    """The efficiency applied at ``speed``: tends to 1 at rest, to ``efficiency`` above the
    threshold."""
    return 1 - (1 - efficiency) * ca.tanh(4 * ca.fabs(speed) / threshold)


def mesh_torques(lam, c1, u1, c2, u2, forward, reverse, speed, threshold):
    """Torques (t1, t2) at the two wheels of a lossy mesh with reaction ``lam``.

    ``forward``/``reverse`` are the efficiencies for power entering at wheel 1 / wheel 2;
    ``speed`` is the velocity whose magnitude regularises the loss near standstill."""
    power_in_at_1 = c1 * lam * u1
    forward_flow = power_in_at_1 >= 0
    t1 = c1 * lam * ca.if_else(forward_flow, 1.0, regularised(reverse, speed, threshold))
    t2 = c2 * lam * ca.if_else(forward_flow, regularised(forward, speed, threshold), 1.0)
    return t1, t2


def thread_efficiencies(alpha, lead, k, cos=math.cos, tan=math.tan):
    """(driving, back-driving) efficiencies of a thread (worm or screw) with pressure or half
    angle alpha, lead angle ``lead`` and friction coefficient k:

        forward = (cos a - k tan l) / (cos a + k / tan l)
        reverse = (cos a - k / tan l) / (cos a + k tan l)     (< 0: self-locking)

    Works on floats, and on CasADi symbols with ``cos=ca.cos, tan=ca.tan``."""
    forward = (cos(alpha) - k * tan(lead)) / (cos(alpha) + k / tan(lead))
    reverse = (cos(alpha) - k / tan(lead)) / (cos(alpha) + k * tan(lead))
    return forward, reverse


def thread_mesh_efficiencies(b, angle, forward, reverse):
    """The (forward, reverse) efficiency symbols of a thread mesh: the parameters ``forward``
    and ``reverse`` when efficiencies are given, else those of its geometry (the angle parameter
    ``angle``, the lead angle and the friction coefficient)."""
    if b.option("friction_parametrization") == "efficiencies":
        return getattr(b.p, forward), getattr(b.p, reverse)
    return thread_efficiencies(getattr(b.p, angle), b.p.lead_angle, b.p.friction_coefficient,
                               cos=ca.cos, tan=ca.tan)


def require_driving_thread(component, angle, driver, driven):
    """validate(): a thread given by its geometry must let ``driver`` drive ``driven``."""
    if not component.visible("lead_angle"):
        return
    forward, _ = thread_efficiencies(component.values[angle], component.values["lead_angle"],
                                     component.values["friction_coefficient"])
    if not forward > 0:
        raise component.error(
            f"with this friction coefficient and these thread angles the {driver} cannot drive "
            f"the {driven}: the {driver}-{driven} efficiency (cos a - k tan l)/(cos a + k/tan l) "
            f"is {forward:.6g}; it must be greater than zero (lower the friction coefficient or "
            "the lead angle)", "friction_coefficient")
