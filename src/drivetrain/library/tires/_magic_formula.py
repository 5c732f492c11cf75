"""Shared pieces of the Magic Formula tires: the slip with its low-speed regularisation, the
tire characteristic F_x = f(kappa, F_z) in its three parameterisations, the tire dynamics
options (compliance, inertia) and the rolling resistance on the hub.

Used by Tire-Road Interaction (Magic Formula), Tire (Magic Formula) and, for the dynamics
options, Tire (Simple).  All names here are private to the tires package.
"""

import math

import casadi as ca

from drivetrain.core import Choice, Param, rules

PEAK = "peak_longitudinal_force_and_corresponding_slip"
CONSTANT = "constant_magic_formula_coefficients"
LOAD_DEPENDENT = "load_dependent_magic_formula_coefficients"
PEAK_PANEL = {"parametrize_by": PEAK}
CONSTANT_PANEL = {"parametrize_by": CONSTANT}
LOAD_PANEL = {"parametrize_by": LOAD_DEPENDENT}

# The representative curve the peak-force parameterisation scales: the dry-tarmac set of the
# reference's table (B, C, D, E) = (10, 1.9, 1, 0.97).  Only its shape C, E is kept; D and B
# are set so that the peak is F_x0 at the slip kappa_0 under the rated load.
SHAPE_C, SHAPE_E = 1.9, 0.97

# epsilon_x of the load-dependent formula (N): keeps B_x = K / (C D + eps) finite at F_z = 0
EPSILON_X = 1e-6


def _peak_argument(c, e):
    """x = B * kappa at the peak of sin(C atan(x - E (x - atan x))): C atan(phi) = pi/2, i.e.
    phi(x) = (1 - E) x + E atan(x) = tan(pi / (2 C)); phi is increasing for E <= 1."""
    target = math.tan(math.pi / (2.0 * c))
    low, high = 0.0, 1.0
    while (1 - e) * high + e * math.atan(high) < target:
        high *= 2.0
    for _ in range(200):
        mid = 0.5 * (low + high)
        if (1 - e) * mid + e * math.atan(mid) < target:
            low = mid
        else:
            high = mid
    return 0.5 * (low + high)


PEAK_ARGUMENT = _peak_argument(SHAPE_C, SHAPE_E)  # B * kappa_0 at the peak, about 1.8152


def magic_formula_parameters():
    """The Tire Force declarations, in dialog order.

    The load-dependent coefficient labels end in their symbol lists (", [p_Dx1 p_Dx2]"); the
    names drop them, as the naming rule drops parenthesised symbols."""
    return (
        Choice("parametrize_by", (PEAK, CONSTANT, LOAD_DEPENDENT), "Parametrize by"),
        Param("rated_vertical_load", 3e3, "N", "Rated vertical load", rule=rules.positive(),
              visible=PEAK_PANEL),
        Param("peak_longitudinal_force_at_rated_load", 3500.0, "N",
              "Peak longitudinal force at rated load", rule=rules.positive(),
              visible=PEAK_PANEL),
        Param("slip_at_peak_force_at_rated_load", 10.0, "percent",
              "Slip at peak force at rated load (percent)", rule=rules.positive(),
              visible=PEAK_PANEL),
        Param("magic_formula_coefficients", [10.0, 1.9, 1.0, 0.97], "1",
              "Magic formula coefficients [B C D E]", size=4, visible=CONSTANT_PANEL),
        Param("tire_nominal_vertical_load", 4e3, "N", "Tire nominal vertical load",
              rule=rules.positive(), visible=LOAD_PANEL),
        Param("magic_formula_c_coefficient_parameter", 1.685, "1",
              "Magic Formula C-coefficient parameter, p_Cx1", visible=LOAD_PANEL),
        Param("magic_formula_d_coefficient_parameters", [1.21, -0.037], "1",
              "Magic Formula D-coefficient parameters, [p_Dx1 p_Dx2]", size=2,
              visible=LOAD_PANEL),
        Param("magic_formula_e_coefficient_parameters", [0.344, 0.095, -0.02, 0.0], "1",
              "Magic Formula E-coefficient parameters, [p_Ex1 p_Ex2 p_Ex3 p_Ex4]", size=4,
              visible=LOAD_PANEL),
        Param("magic_formula_bcd_coefficient_parameters", [21.51, -0.163, 0.245], "1",
              "Magic Formula BCD-coefficient parameters, [p_Kx1 p_Kx2 p_Kx3]", size=3,
              visible=LOAD_PANEL),
        Param("magic_formula_h_coefficient_parameters", [-0.002, 0.002], "1",
              "Magic Formula H-coefficient parameters, [p_Hx1 p_Hx2]", size=2,
              visible=LOAD_PANEL),
        Param("magic_formula_v_coefficient_parameters", [0.0, 0.0], "1",
              "Magic Formula V-coefficient parameters, [p_Vx1 p_Vx2]", size=2,
              visible=LOAD_PANEL),
    )


def velocity_threshold_parameter(name="velocity_threshold"):
    """The slip calculation's V_th (the reference: must be positive)."""
    return Param(name, 0.1, "m/s", "Velocity threshold", rule=rules.positive())


def slip(slip_velocity, hub_velocity, threshold):
    """kappa = V_sx / |V_x| for |V_x| > V_th, else 2 V_sx / (V_th + V_x^2 / V_th).

    Written as V_sx / d with the denominator d of the active branch, so that neither branch
    divides by zero (the two agree at |V_x| = V_th: d = V_th)."""
    speed = ca.fabs(hub_velocity)
    denominator = ca.if_else(speed > threshold, speed,
                             0.5 * (threshold + hub_velocity * hub_velocity / threshold))
    return slip_velocity / denominator


def _shape(b_kappa, c, e):
    """sin(C atan(B kappa - E (B kappa - atan(B kappa)))): the Magic Formula without D."""
    return ca.sin(c * ca.atan(b_kappa - e * (b_kappa - ca.atan(b_kappa))))


def vertical_load(b, normal):
    """F_z = max(N, 0) as the block's variable ``normal_force``: the force vanishes when the
    vertical load is zero or negative (the wheel has left the ground).

    Its own variable with a nonzero guess, because the consistent initialisation starts from
    zero guesses: with F_z = 0 the force would not depend on the slip, and without wheel
    inertia the first Newton step of the initialisation would meet a singular matrix.  (N >= 0
    rather than N > 0 in the switch, so that a Newton step from N = 0 sees the slope 1.)"""
    f_z = b.variable("normal_force", "N", guess=1e3)
    b.equation(f_z - ca.if_else(normal >= 0, normal, 0.0))
    return f_z


def longitudinal_force(b, kappa, f_z):
    """F_x = f(kappa, F_z) of the chosen parameterisation, F_z >= 0 (``vertical_load``)."""
    p = b.p
    option = b.option("parametrize_by")
    if option == PEAK:
        d = p.peak_longitudinal_force_at_rated_load / p.rated_vertical_load
        b_coef = PEAK_ARGUMENT / p.slip_at_peak_force_at_rated_load
        return f_z * d * _shape(b_coef * kappa, SHAPE_C, SHAPE_E)
    if option == CONSTANT:
        k = p.magic_formula_coefficients
        return f_z * k[2] * _shape(k[0] * kappa, k[1], k[3])
    # load-dependent coefficients (Pacejka), with df_z relative to the nominal load
    pd, pe = p.magic_formula_d_coefficient_parameters, p.magic_formula_e_coefficient_parameters
    pk, ph = p.magic_formula_bcd_coefficient_parameters, p.magic_formula_h_coefficient_parameters
    pv = p.magic_formula_v_coefficient_parameters
    f_z0 = p.tire_nominal_vertical_load
    df_z = (f_z - f_z0) / f_z0
    s_h = ph[0] + ph[1] * df_z
    s_v = f_z * (pv[0] + pv[1] * df_z)
    kappa_x = kappa + s_h
    c_x = p.magic_formula_c_coefficient_parameter
    d_x = (pd[0] + pd[1] * df_z) * f_z
    e_x = (pe[0] + pe[1] * df_z + pe[2] * df_z * df_z) * (1.0 - pe[3] * ca.sign(kappa_x))
    k_x = f_z * (pk[0] + pk[1] * df_z) * ca.exp(pk[2] * df_z)
    b_x = k_x / (c_x * d_x + EPSILON_X)
    return d_x * _shape(b_x * kappa_x, c_x, e_x) + s_v


# ---- dynamics options (Tire (Magic Formula), Tire (Simple)) --------------------------------

COMPLIANT = {"compliance": "specify_stiffness_and_damping"}
WITH_INERTIA = {"inertia": "specify_inertia_and_initial_velocity"}


def dynamics_parameters(damping_default):
    return (
        Choice("compliance", ("no_compliance", "specify_stiffness_and_damping"), "Compliance"),
        Param("longitudinal_stiffness", 1e6, "N/m", "Longitudinal stiffness",
              rule=rules.positive(), visible=COMPLIANT),
        Param("longitudinal_damping", damping_default, "N/(m/s)", "Longitudinal damping",
              rule=rules.positive(), visible=COMPLIANT),
        Choice("inertia", ("no_inertia", "specify_inertia_and_initial_velocity"), "Inertia"),
        Param("tire_inertia", 1.0, "kg*m^2", "Tire inertia", rule=rules.positive(),
              visible=WITH_INERTIA),
        Param("initial_velocity", 0.0, "rad/s", "Initial velocity", visible=WITH_INERTIA),
    )


def wheel(b, axle, rim_force):
    """The wheel on the axle A: returns (Omega, stored energy).

    ``rim_force`` is the force the wheel's rim passes on forward (to the tread or the tire's
    spring); the axle supplies its reaction r * rim_force, plus I dOmega/dt with inertia."""
    r = b.p.rolling_radius
    if b.option("inertia") == "specify_inertia_and_initial_velocity":
        omega = b.state("w", "rad/s", start="initial_velocity")
        b.equation(omega - axle.w)
        b.equation(b.p.tire_inertia * b.der(omega) - (axle.t - r * rim_force))
        return omega, 0.5 * b.p.tire_inertia * omega * omega
    omega = b.variable("w", "rad/s")
    b.equation(omega - axle.w)
    b.equation(axle.t - r * rim_force)
    return omega, 0.0


# ---- rolling resistance on the hub (Tire (Magic Formula)) ----------------------------------

RESISTANCE = {"rolling_resistance": "specify_rolling_resistance"}
CONSTANT_RR = {"rolling_resistance": "specify_rolling_resistance",
               "resistance_model": "constant_coefficient"}
PRESSURE_RR = {"rolling_resistance": "specify_rolling_resistance",
               "resistance_model": "pressure_and_velocity_dependent"}

ROLLING_RESISTANCE_PARAMETERS = (
    Choice("rolling_resistance", ("no_rolling_resistance", "specify_rolling_resistance"),
           "Rolling resistance"),
    Choice("resistance_model", ("constant_coefficient", "pressure_and_velocity_dependent"),
           "Resistance model", visible=RESISTANCE),
    Param("constant_coefficient", 255.0, "1", "Constant coefficient", rule=rules.positive(),
          visible=CONSTANT_RR),
    Param("tire_pressure", 250e3, "Pa", "Tire pressure", rule=rules.positive(),
          visible=PRESSURE_RR),
    Param("alpha", -0.003, "1", "Alpha", visible=PRESSURE_RR),
    Param("beta", 0.97, "1", "Beta", visible=PRESSURE_RR),
    Param("coefficient_a", 84e-4, "1", "Coefficient A", rule=rules.positive(),
          visible=PRESSURE_RR),
    Param("coefficient_b", 6.2e-4, "s/m", "Coefficient B", rule=rules.positive(),
          visible=PRESSURE_RR),
    Param("coefficient_c", 1.6e-4, "s^2/m^2", "Coefficient C", rule=rules.positive(),
          visible=PRESSURE_RR),
    Param("rolling_resistance_velocity_threshold", 1e-3, "m/s", "Velocity threshold",
          rule=rules.positive(), visible=RESISTANCE),
)


def rolling_resistance(b, hub_velocity, f_z):
    """The rolling resistance force F_rr (N) on the hub, opposing the hub velocity, or None.

    F_z = max(N, 0).  Constant coefficient: F_rr = mu_0 F_z tanh(4 v / v_th).  Pressure and
    velocity dependent (SAE J2452): F_rr = (P/1 Pa)^alpha (F_z/1 N)^beta (A + B |v| + C v^2)
    tanh(4 v / v_th), in N.  Zero for N <= 0."""
    if b.option("rolling_resistance") == "no_rolling_resistance":
        return None
    p = b.p
    direction = ca.tanh(4.0 * hub_velocity / p.rolling_resistance_velocity_threshold)
    if b.option("resistance_model") == "constant_coefficient":
        return p.constant_coefficient * f_z * direction
    speed = ca.fabs(hub_velocity)
    # the load clamped away from 0 inside the power (its value there is discarded by if_else)
    load = ca.if_else(f_z > 0, p.tire_pressure ** p.alpha * ca.fmax(f_z, 1e-300) ** p.beta, 0.0)
    return load * (p.coefficient_a + p.coefficient_b * speed
                   + p.coefficient_c * speed * speed) * direction
