"""Flexible Shaft: a torsionally compliant driveshaft as a chain of N lumped segments."""

import math

from drivetrain.core import Choice, Component, Param, Rotational, rules

MATERIAL = {"parameterization": "by_material_properties"}
STIFFNESS = {"parameterization": "by_stiffness_and_inertia"}
ANNULAR = {"parameterization": "by_material_properties", "shaft_geometry": "annular"}


class FlexibleShaft(Component):
    """A shaft of stiffness k and inertia J between its input B and output F, lumped into N
    equal segments: N + 1 inertias joined by N springs with dampers in parallel.

    Shaft data (``by_material_properties``), d = 0 for a solid shaft:

        J_P = (pi/32) (D^4 - d^4),   J = rho L J_P,   k = G J_P / L

    Lumping: each segment is a spring N k with a damper b_s across it.  The inertia is split
    into N + 1 parts, J/(2N) at each end and J/N at the N - 1 inner nodes (the consistent
    "half a segment at each end" partition of a uniform shaft; the reference's figure is not
    available, only that there are N + 1 parts).  Node 0 is the port B, node N the port F:

        J_0 dw_0/dt = t_B - tau_1 - mu_B w_0,   J_i dw_i/dt = tau_i - tau_{i+1},
        J_N dw_N/dt = tau_N + t_F - mu_F w_N,   dphi_i/dt = w_{i-1} - w_i,
        tau_i = N k phi_i + b_s (w_{i-1} - w_i)

    (through variables are what the network applies to the shaft; phi_i > 0 passes positive
    torque from B towards F).  Internal damping: the reference gives "2 c / w_N", w_N = sqrt(2 k / J)
    (the N = 1 shaft with B held), per segment "2 c N / w_N"; we read these as the factor of
    stiffness-proportional damping, so the damper across a segment is b_s = (2 c / w_N) N k.
    With N = 1 and B held, the single mode then has exactly the damping ratio c.  The viscous
    bearing losses mu_B, mu_F act between each end and the ground.

    Initial state: all nodes turn at the initial velocity (a must when set, as for an
    Inertia) and the initial deflection phi_0 is shared equally, phi_i = phi_0 / N.

    Logged: ``w_0`` .. ``w_N``, ``phi_1`` .. ``phi_N``, the total twist ``phi`` = sum phi_i
    (B relative to F), ``power_dissipated``.  Stored energy sum J_i w_i^2/2 + N k phi_i^2/2;
    dissipated sum b_s (w_{i-1} - w_i)^2 + mu_B w_0^2 + mu_F w_N^2.

    The reference prints no rules for the stiffness, inertia and damping ratio; we require k > 0,
    J > 0, c >= 0, a whole number N >= 1 and, for an annular shaft, d < D.
    """

    library = "couplings"
    ports = (Rotational("B", "shaft input (base)"), Rotational("F", "shaft output (follower)"))
    parameters = (
        Choice("parameterization", ("by_stiffness_and_inertia", "by_material_properties"),
               "Parameterization"),
        Param("stiffness", 2e5, "N*m/rad", "Stiffness", rule=rules.positive(), visible=STIFFNESS),
        Param("inertia", 0.02, "kg*m^2", "Inertia", rule=rules.positive(), visible=STIFFNESS),
        Choice("shaft_geometry", ("solid", "annular"), "Shaft geometry", visible=MATERIAL),
        Param("shaft_outside_diameter", 0.075, "m", "Shaft outside diameter",
              rule=rules.positive(), visible=MATERIAL),
        Param("shaft_inside_diameter", 0.05, "m", "Shaft inside diameter",
              rule=rules.positive(), visible=ANNULAR),
        Param("shaft_length", 1.0, "m", "Shaft length", rule=rules.positive(), visible=MATERIAL),
        Param("material_density", 7.8e3, "kg/m^3", "Material density", rule=rules.positive(),
              visible=MATERIAL),
        Param("shear_modulus", 7.93e10, "Pa", "Shear modulus", rule=rules.positive(),
              visible=MATERIAL),
        Param("damping_ratio_from_internal_losses", 0.01, "1",
              "Damping ratio from internal losses", rule=rules.nonnegative()),
        Param("number_of_segments", 1, "1", "Number of segments", rule=rules.at_least(1)),
        Param("viscous_friction_coefficients_at_base_and_follower", [0.0, 0.0], "N*m/(rad/s)",
              "Viscous friction coefficients at base and follower", rule=rules.nonnegative(),
              size=2),
        Param("initial_shaft_angular_deflection", 0.0, "rad", "Initial shaft angular deflection"),
        Param("initial_shaft_angular_velocity", 0.0, "rpm", "Initial shaft angular velocity"),
    )

    def segments(self):
        return int(round(self.values["number_of_segments"]))

    def validate(self):
        n = self.values["number_of_segments"]
        if n != math.floor(n):
            raise self.error(f"Number of segments must be a whole number (1, 2, ...), got {n:g}",
                             "number_of_segments")
        if self.visible("shaft_inside_diameter"):
            inside, outside = (self.values[name] for name in
                               ("shaft_inside_diameter", "shaft_outside_diameter"))
            if not inside < outside:
                raise self.error(f"Shaft inside diameter must be less than the shaft outside "
                                 f"diameter ({outside:g} m), got {inside:g} m",
                                 "shaft_inside_diameter")

    def signature(self):
        return super().signature() + (("segments", self.segments()),)

    def stiffness_and_inertia(self, b):
        """(k, J) as symbols of the parameters."""
        p = b.p
        if b.option("parameterization") == "by_stiffness_and_inertia":
            return p.stiffness, p.inertia
        outside = p.shaft_outside_diameter
        polar = outside ** 4
        if b.option("shaft_geometry") == "annular":
            polar = polar - p.shaft_inside_diameter ** 4
        polar = math.pi / 32 * polar
        return polar * p.shear_modulus / p.shaft_length, \
            p.material_density * p.shaft_length * polar

    def build(self, b):
        n = self.segments()
        k, inertia = self.stiffness_and_inertia(b)
        p = b.p
        base, follower = b.port("B"), b.port("F")
        mu = p.viscous_friction_coefficients_at_base_and_follower
        k_seg = n * k
        natural = (2 * k / inertia) ** 0.5
        b_seg = 2 * p.damping_ratio_from_internal_losses / natural * k_seg
        parts = [inertia / (2 * n)] + [inertia / n] * (n - 1) + [inertia / (2 * n)]

        w = [b.state(f"w_{i}", "rad/s", start="initial_shaft_angular_velocity")
             for i in range(n + 1)]
        b.equation(w[0] - base.w)
        b.equation(w[n] - follower.w)
        phi = []
        for i in range(1, n + 1):
            deflection = b.variable(f"phi_{i}", "rad")
            b.initial(n * deflection, "initial_shaft_angular_deflection",
                      label=f"initial deflection of segment {i}")
            b.equation(b.der(deflection) - (w[i - 1] - w[i]))
            phi.append(deflection)
        tau = [None] + [k_seg * phi[i - 1] + b_seg * (w[i - 1] - w[i]) for i in range(1, n + 1)]
        b.equation(parts[0] * b.der(w[0]) - (base.t - tau[1] - mu[0] * w[0]))
        for i in range(1, n):
            b.equation(parts[i] * b.der(w[i]) - (tau[i] - tau[i + 1]))
        b.equation(parts[n] * b.der(w[n]) - (tau[n] + follower.t - mu[1] * w[n]))

        total = phi[0]
        for deflection in phi[1:]:
            total = total + deflection
        b.output("phi", total, "rad")
        stored = 0
        for part, speed in zip(parts, w):
            stored = stored + 0.5 * part * speed * speed
        loss = mu[0] * w[0] * w[0] + mu[1] * w[n] * w[n]
        for i in range(1, n + 1):
            stored = stored + 0.5 * k_seg * phi[i - 1] * phi[i - 1]
            loss = loss + b_seg * (w[i - 1] - w[i]) ** 2
        b.output("power_dissipated", loss, "W")
        b.energy(stored=stored, dissipated=loss)
