"""Tire (Magic Formula): an axle-wheel-tire with Magic Formula road contact, optional tread
compliance, optional wheel inertia and optional rolling resistance."""

import casadi as ca

from drivetrain.core import Component, Param, Rotational, SignalIn, SignalOut, Translational, rules
from drivetrain.library.tires._magic_formula import (
    ROLLING_RESISTANCE_PARAMETERS, dynamics_parameters, longitudinal_force,
    magic_formula_parameters, rolling_resistance, slip, velocity_threshold_parameter,
    vertical_load, wheel)

FOLD_MARGIN = 0.05
FOLD = ("with compliance, the contact force falls with the contact slip velocity faster than "
        "the longitudinal damping can balance (past the force peak at low hub speed): the "
        "contact velocity has no continuous solution; increase the longitudinal damping or the "
        "slip calculation velocity threshold, or use no compliance")


class TireMagicFormula(Component):
    """Wheel of rolling radius r on the axle A, its tire on the road, its hub at H.

    The block is the reference's assembly written as one set of equations: a Wheel and Axle
    (rim velocity r Omega, Omega = w_A), optionally a spring-damper (C_Fx, b_Fx) between rim
    and contact patch, the Tire-Road Interaction (Magic Formula) between contact patch and hub,
    optionally the wheel inertia I_w (the reference's mass I_w / r^2 on the rim; an inertia on
    the axle is the same thing), optionally a Rolling Resistance on the hub.

    * Slip: V'_sx = v_c - V_x, V_x = v_H the hub velocity, v_c the contact patch velocity
      (v_c = r Omega without compliance); kappa' = V'_sx / |V_x| above the slip velocity
      threshold V_th, 2 V'_sx / (V_th + V_x^2 / V_th) below it.  S reports kappa' (the slip the
      contact force is computed from; it equals the wheel slip kappa without compliance).
    * Force F_x = f(kappa', max(N, 0)) as in TireRoadInteractionMagicFormula (same three
      parameterisations and parameter names).
    * Compliance: deformation u (rim ahead of the contact patch, starting at 0) with
      du/dt = r Omega - v_c and C_Fx u + b_Fx du/dt = F_x (massless contact patch, as in the
      reference's diagram).  This balance fixes v_c only while b_Fx + dF_x/dV'_sx > 0; past
      the force peak at low hub speed (wheelspin or lock-up near standstill, where the slip
      is V'_sx / (V_th / 2)) the slope can fall below -b_Fx and the model has no continuous
      solution: the run stops with an error saying so (``fail_if``) when b_Fx + dF_x/dV'_sx
      falls to 5 % of b_Fx, instead of failing in the solver at the fold.
    * Wheel: I_w dOmega/dt = t_A - r F_x (without inertia, t_A = r F_x).
    * Hub: f_H = -F_x + F_rr (through variables: what the network applies to the block), the
      tire pushing the hub forward with F_x and the rolling resistance F_rr holding it back:
      constant coefficient F_rr = mu_0 max(N, 0) tanh(4 V_x / v_th), or pressure and velocity
      dependent F_rr = P^alpha N^beta (A + B |V_x| + C V_x^2) tanh(4 V_x / v_th) (P in Pa, N
      in N, the same tanh regularisation); 0 for N <= 0.

    Energy: stored I_w Omega^2 / 2 + C_Fx u^2 / 2; dissipated F_x V'_sx + b_Fx (du/dt)^2 +
    F_rr V_x, logged as ``power_dissipated``.  Logged: ``w`` (Omega), ``v`` (V_x),
    ``slip_velocity`` (V'_sx), ``f`` (F_x), ``normal_force`` (F_z), ``u`` (with compliance),
    ``rolling_resistance_force`` (with rolling resistance), the slip ``S``.

    Names: the Slip Calculation and the Rolling Resistance tabs both have a "Velocity
    threshold"; both get their tab as prefix (``slip_calculation_velocity_threshold``,
    ``rolling_resistance_velocity_threshold``).  The reference names no label for the choice
    between the two resistance models; it is ``resistance_model``, as on the Rolling
    Resistance block.  The constant rolling resistance coefficient defaults to the 255 the reference
    prints (realistic coefficients are about 0.01).  Rules the reference does not print: rolling
    radius, stiffness, damping and inertia must be positive, as for the other tires.
    """

    library = "tires"
    ports = (Rotational("A", "wheel axle"), Translational("H", "wheel hub"),
             SignalIn("N", "N", "vertical load, positive downward"),
             SignalOut("S", "1", "tire slip"))
    parameters = magic_formula_parameters() + (
        Param("rolling_radius", 0.3, "m", "Rolling radius", rule=rules.positive()),
    ) + dynamics_parameters(damping_default=1000.0) + ROLLING_RESISTANCE_PARAMETERS + (
        velocity_threshold_parameter("slip_calculation_velocity_threshold"),
    )

    def build(self, b):
        p = b.p
        A, H, N, S = b.port("A"), b.port("H"), b.port("N").u, b.port("S").u
        r = p.rolling_radius
        v_x = b.variable("v", "m/s")
        b.equation(v_x - H.v)
        f_x = b.variable("f", "N")
        omega, stored = wheel(b, A, f_x)
        v_sx = b.variable("slip_velocity", "m/s")
        dissipated = f_x * v_sx
        if b.option("compliance") == "specify_stiffness_and_damping":
            u = b.state("u", "m", start=0.0)
            contact = b.variable("contact_velocity", "m/s", log=False)
            rate = r * omega - contact
            b.equation(b.der(u) - rate)
            b.equation(p.longitudinal_stiffness * u + p.longitudinal_damping * rate - f_x)
            b.equation(v_sx - (contact - v_x))
            stored = stored + 0.5 * p.longitudinal_stiffness * u * u
            dissipated = dissipated + p.longitudinal_damping * rate * rate
        else:
            b.equation(v_sx - (r * omega - v_x))
        kappa = slip(v_sx, v_x, p.slip_calculation_velocity_threshold)
        b.equation(S - kappa)
        f_z = vertical_load(b, N)
        force = longitudinal_force(b, S, f_z)
        b.equation(f_x - force)
        if b.option("compliance") == "specify_stiffness_and_damping":
            # the contact balance C u + b (r Omega - v_c) = F_x(v_c) fixes v_c only while
            # b + dF_x/dV'_sx > 0; the run stops when that margin falls to FOLD_MARGIN * b,
            # because the variable-step solver's iteration may fail before the fold itself
            slope = ca.jacobian(force, S) * ca.jacobian(kappa, v_sx)
            b_fx = p.longitudinal_damping
            b.fail_if(FOLD_MARGIN * b_fx - (b_fx + slope), FOLD)
        resistance = rolling_resistance(b, v_x, f_z)
        if resistance is None:
            b.equation(H.f + f_x)
        else:
            f_rr = b.output("rolling_resistance_force", resistance, "N")
            b.equation(H.f - (f_rr - f_x))
            dissipated = dissipated + f_rr * v_x
        b.output("power_dissipated", dissipated, "W")
        b.energy(stored=stored, dissipated=dissipated)
