"""Parts shared by the tire blocks: the rolling-resistance parameters (Rolling Resistance and the
Rolling Resistance tab of Tire (Friction Parameterized)) and the tire's stick-slip contact.

The contact is a locking friction between the hub side B and the tread point F of the wheel
(the rim point of a Wheel and Axle), translational, on the shared clutch state machine
(``FrictionClutchBase``): slip velocity v = v_F - v_B = r*Omega - V_x, the force f passed from
the hub to the tread.  While the tire slips, f = -sign(v) * mu_K(kappa) * N_eff; in traction
v = 0 holds while |f| < mu_S * N_eff.  N_eff is the normal force N where it exceeds the
engagement threshold force, 0 below it (no traction then).

The slip ratio kappa = V_sx / |V_x| with V_sx = r*Omega - V_x is the one the Magic Formula tire
of the same library uses, with its low-speed form kappa = 2 V_sx / (V_th + V_x^2 / V_th) for
|V_x| <= V_th; the friction-parameterized tire has no threshold parameter of its own, so the
traction velocity tolerance serves as V_th (below it the tire is normally in traction anyway).
"""

import casadi as ca

from drivetrain.core import Choice, Param, SignalIn, SignalOut, Translational, rules
from drivetrain.library.clutches._friction_clutch import FrictionClutchBase
from drivetrain.library.clutches._kinetic_coefficient import engaged_normal_force
from drivetrain.library.foundation.signals._tables import table_parameters, table_value

# ---- rolling resistance ------------------------------------------------------------------
CONSTANT = "constant_coefficient"
PRESSURE = "pressure_and_velocity_dependent"
RESISTANCE_MODELS = (CONSTANT, PRESSURE)


def rolling_resistance_parameters(default_model, visible=None):
    """The resistance-model choice and its parameters; ``visible`` (a condition on other
    choices) is added to every parameter's own condition."""
    extra = dict(visible or {})

    def when(model=None):
        condition = dict(extra)
        if model:
            condition["resistance_model"] = model
        return condition

    return (
        Choice("resistance_model", RESISTANCE_MODELS, "Resistance model", default=default_model,
               visible=when()),
        Param("constant_coefficient", 255.0, "1", "Constant coefficient", rule=rules.positive(),
              visible=when(CONSTANT)),
        Param("tire_pressure", 250e3, "Pa", "Tire pressure", rule=rules.positive(),
              visible=when(PRESSURE)),
        Param("alpha", -0.003, "1", "Alpha", visible=when(PRESSURE)),
        Param("beta", 0.97, "1", "Beta", visible=when(PRESSURE)),
        Param("coefficient_a", 84e-4, "1", "Coefficient A", rule=rules.positive(),
              visible=when(PRESSURE)),
        Param("coefficient_b", 6.2e-4, "s/m", "Coefficient B", rule=rules.positive(),
              visible=when(PRESSURE)),
        Param("coefficient_c", 1.6e-4, "s^2/m^2", "Coefficient C", rule=rules.positive(),
              visible=when(PRESSURE)),
        Param("velocity_threshold", 1e-3, "m/s", "Velocity threshold", rule=rules.positive(),
              visible=when()),
    )


ROLLING_RESISTANCE_NAMES = ("resistance_model", "constant_coefficient", "tire_pressure", "alpha",
                            "beta", "coefficient_a", "coefficient_b", "coefficient_c",
                            "velocity_threshold")

# ---- the friction contact -----------------------------------------------------------------
FIXED = {"friction_model": "fixed_kinetic_friction_coefficient"}
TABLE = {"friction_model": "table_lookup_kinetic_friction_coefficient"}
SLIPPING, IN_TRACTION = "tire_is_initially_slipping", "tire_is_initially_in_traction"

FRICTION_PARAMETERS = (
    Param("static_friction_coefficient", 0.9, "1", "Static friction coefficient",
          rule=rules.positive()),
    Choice("friction_model", ("fixed_kinetic_friction_coefficient",
                              "table_lookup_kinetic_friction_coefficient"), "Friction model"),
    Param("kinetic_friction_coefficient", 0.7, "1", "Kinetic friction coefficient",
          rule=rules.positive(), visible=FIXED),
    Param("tire_slip_vector", (0.0, 0.02, 0.06, 0.15, 0.6, 1.0), "1", "Tire slip vector",
          size="any", min_size=2, increasing=True, visible=TABLE),
    Param("kinetic_friction_coefficient_vector", (0.89, 0.88, 0.8, 0.75, 0.7, 0.7), "1",
          "Kinetic friction coefficient vector", size="any", min_size=2, rule=rules.positive(),
          visible=TABLE),
    Choice("interpolation_method", ("linear", "cubic", "spline"), "Interpolation method",
           visible=TABLE),
    Choice("extrapolation_method", ("from_last_2_points", "from_last_point"),
           "Extrapolation method", visible=TABLE),
)
ADVANCED_PARAMETERS = (
    Param("traction_velocity_tolerance", 0.01, "m/s", "Traction velocity tolerance",
          rule=rules.positive()),
    Param("engagement_threshold_force", 10.0, "N", "Engagement threshold force",
          rule=rules.positive()),
    Choice("initial_traction_state", (SLIPPING, IN_TRACTION), "Initial traction state"),
)


def uses_table(component):
    return component.values["friction_model"] == "table_lookup_kinetic_friction_coefficient"


def validate_friction(component):
    """Equal table sizes, enough points for cubic/spline, mu_S above every kinetic value."""
    v = component.values
    if uses_table(component):
        slips, values = v["tire_slip_vector"], v["kinetic_friction_coefficient_vector"]
        if len(values) != len(slips):
            raise component.error(
                f"has {len(values)} elements but tire_slip_vector has {len(slips)}; the two "
                "vectors must have the same size", "kinetic_friction_coefficient_vector")
        if v["interpolation_method"] != "linear" and len(slips) < 3:
            raise component.error(
                f"{v['interpolation_method']} interpolation needs at least 3 points, got "
                f"{len(slips)}", "tire_slip_vector")
        kinetic, name = max(values), "the largest kinetic_friction_coefficient_vector value"
    else:
        kinetic, name = v["kinetic_friction_coefficient"], "kinetic_friction_coefficient"
    static = v["static_friction_coefficient"]
    if not static > kinetic:
        raise component.error(f"must be greater than {name} ({kinetic:g}), got {static:g}",
                              "static_friction_coefficient")


def slip_ratio(v_slip, v_hub, threshold):
    """kappa = V_sx / |V_x|, with the low-speed form below the threshold V_th."""
    speed = ca.fabs(v_hub)
    low = 0.5 * (threshold + v_hub * v_hub / threshold)
    return v_slip / ca.if_else(speed > threshold, speed, low)


class _TireContact(FrictionClutchBase):
    """The stick-slip contact of Tire (Friction Parameterized) (an inner block of it).

    Ports: B the hub side, F the tread (rim point of the wheel), signal N the normal force, S
    the slip ratio.  See the module docstring for the equations; logged: v (slip velocity
    r*Omega - V_x), f (force from hub to tread), mode (+1 wheel spinning faster than it rolls,
    0 traction, -1 wheel slower, braking), power_dissipated."""

    type_label = "TireFrictionParameterized contact"
    library = "tires"
    tolerance_parameter = "traction_velocity_tolerance"
    ports = (Translational("B", "hub side"), Translational("F", "tread"),
             SignalIn("N", "N", "normal force"), SignalOut("S", "1", "slip ratio"))
    across, through = "v", "f"
    parameters = FRICTION_PARAMETERS + ADVANCED_PARAMETERS

    def starts_locked(self):
        return self.values["initial_traction_state"] == IN_TRACTION

    def validate(self):
        validate_friction(self)

    def derived_parameters(self):
        if not uses_table(self):
            return {}
        v = self.values
        return table_parameters(v["tire_slip_vector"], v["kinetic_friction_coefficient_vector"],
                                v["interpolation_method"], v["extrapolation_method"],
                                prefix="k_")

    def friction(self, b, v):
        p = b.p
        kappa = slip_ratio(v, b.port("B").v, p.traction_velocity_tolerance)
        b.equation(b.port("S").u - kappa)
        if uses_table(self):
            # a table of nonnegative slips describes a curve symmetric in the slip
            symmetric = min(self.values["tire_slip_vector"]) >= 0.0
            mu_k = table_value(ca.fabs(kappa) if symmetric else kappa, b.derived,
                               b.option("interpolation_method"), prefix="k_")
        else:
            mu_k = p.kinetic_friction_coefficient
        normal, margin = engaged_normal_force(b.port("N").u, p.engagement_threshold_force)
        b.output("normal_force", normal, "N")
        force_s = p.static_friction_coefficient * normal
        return ca.fmax(mu_k, 0.0) * normal, force_s, -force_s, 0.0, margin
