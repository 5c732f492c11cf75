"""Tire (Simple): a tire that rolls without slipping, optionally compliant and with inertia."""

from drivetrain.core import Component, Param, Rotational, Translational, rules
from drivetrain.library.tires._magic_formula import dynamics_parameters, wheel


class TireSimple(Component):
    """Wheel of rolling radius r on the axle A that rolls without slip and drives its hub H.

    Without compliance the hub moves with the rim, v_H = r Omega (Omega = w_A), a kinematic
    constraint whose reaction is the thrust F on the hub (f_H = -F: what the network applies
    to the block), with no limit on the torque it transfers.  With compliance, a spring-damper
    (C, b) sits between rim and hub: its deformation u (starting at 0) follows du/dt = r Omega
    - v_H and the thrust is F = C u + b du/dt.  The wheel: I dOmega/dt = t_A - r F, or
    t_A = r F without inertia (the ideal wheel then conserves power, t_A Omega + f_H v_H = 0).

    Energy: stored I Omega^2 / 2 + C u^2 / 2; dissipated b (du/dt)^2 (compliance only, logged
    as ``power_dissipated``).  Logged: ``w`` (Omega), ``v`` (v_H), ``f`` (F), ``u``.
    The reference prints a longitudinal damping default of 100 N/(m/s) (the other tires: 1000).
    """

    library = "tires"
    ports = (Rotational("A", "tire axle"), Translational("H", "tire hub"))
    parameters = (
        Param("rolling_radius", 0.3, "m", "Rolling radius", rule=rules.positive()),
    ) + dynamics_parameters(damping_default=100.0)

    def build(self, b):
        p = b.p
        A, H = b.port("A"), b.port("H")
        r = p.rolling_radius
        v = b.variable("v", "m/s")
        b.equation(v - H.v)
        thrust = b.variable("f", "N")
        omega, stored = wheel(b, A, thrust)
        if b.option("compliance") == "specify_stiffness_and_damping":
            u = b.state("u", "m", start=0.0)
            rate = r * omega - v
            b.equation(b.der(u) - rate)
            b.equation(thrust - (p.longitudinal_stiffness * u + p.longitudinal_damping * rate))
            b.equation(H.f + thrust)
            stored = stored + 0.5 * p.longitudinal_stiffness * u * u
            loss = p.longitudinal_damping * rate * rate
            b.output("power_dissipated", loss, "W")
            b.energy(stored=stored, dissipated=loss)
        else:
            reaction = b.constraint("lam", H.v - r * A.w, "N")
            b.equation(H.f - reaction)
            b.equation(thrust + reaction)
            if b.option("inertia") == "specify_inertia_and_initial_velocity":
                b.energy(stored=stored)
