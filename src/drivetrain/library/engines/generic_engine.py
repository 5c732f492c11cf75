"""Generic Engine: an internal combustion engine driven by a normalised throttle."""

import math

import casadi as ca

from drivetrain.core import Choice, Component, Param, Rotational, SignalIn, SignalOut, rules
from drivetrain.library.foundation.signals._tables import table_parameters, table_value

POLYNOMIAL = "normalized_3rd_order_polynomial_matched_to_peak_power"
TORQUE_TABLE = "tabulated_torque_data"
POWER_TABLE = "tabulated_power_data"
TABLES = (TORQUE_TABLE, POWER_TABLE)

# power-demand coefficients (p1, p2, p3) of p(w) = p1 w + p2 w^2 - p3 w^3 by engine type
COEFFICIENTS = {"spark_ignition": (1.0, 1.0, 1.0), "diesel": (0.6526, 1.6948, 1.3474)}
# the table interpolation of the shared table helpers that each option uses
TABLE_METHOD = {"linear": "linear", "smooth": "cubic"}

# default tables (not in the reference): the default spark-ignition curve sampled and rounded
DEFAULT_SPEEDS = (500.0, 1000.0, 2000.0, 3000.0, 4000.0, 4500.0, 5000.0, 6000.0)
DEFAULT_TORQUES = (350.0, 373.0, 397.0, 389.0, 350.0, 318.0, 279.0, 177.0)
DEFAULT_POWERS = (18300.0, 39100.0, 83100.0, 122200.0, 146500.0, 150000.0, 146100.0, 111100.0)

SHOW_POLYNOMIAL = {"model_parametrization": POLYNOMIAL}
SHOW_TABLE = {"model_parametrization": TABLES}
SHOW_INERTIA = {"inertia_type": "specify_inertia_and_initial_velocity"}
SHOW_LAG = {"engine_time_constant_type": "specify_engine_time_constant_and_initial_throttle"}

RPM = math.pi / 30.0


def positive_root(p1, p2, p3):
    """w+ > 0 where p(w)/w = p1 + p2 w - p3 w^2 turns negative."""
    return (p2 + math.sqrt(p2 * p2 + 4.0 * p1 * p3)) / (2.0 * p3)


class GenericEngine(Component):
    """Engine torque between the block B and the crankshaft F, set by the throttle T.

    Engine speed w = w_F - w_B.  The throttle is clipped to [0, 1] (and, with a time constant
    tc, lagged: tc * dT_e/dt = clip(T) - T_e, T_e(0) = initial normalised throttle; only the
    throttle lags, as the reference says).  The torque is

        t = T_e * tau_max(w) * blend(w),      P = t * w  (the generated power, output P)

    * polynomial: tau_max = (P_max / W0) * (p1 + p2 x - p3 x^2) with x = w / W0, i.e. the power
      P_max * p(x), p(x) = p1 x + p2 x^2 - p3 x^3, p(1) = 1, p'(1) = 0; spark ignition
      p = (1, 1, 1), diesel p = (0.6526, 1.6948, 1.3474);
    * tabulated torque: tau_max = table(w); tabulated power: tau_max = table(w) / w.  The first
      and last speeds of ``speed_vector`` are the stall and the maximum speed.  ``linear``
      interpolates linearly, ``smooth`` with the shape-preserving cubic (pchip), so positive
      data stay positive (the reference names only Linear; Smooth is our second option).

    blend rises smoothly (3 s^2 - 2 s^3, s = (w - w_stall) / speed_threshold clipped to [0, 1])
    from 0 at the stall speed to 1 one speed threshold above it, so no torque is made at or
    below the stall speed ("minimum speed at which the engine can generate torque").  Above the
    maximum speed the run stops with an error (b.fail_if), keeping the results up to it.

    The torque acts on F (t_F = -t, plus J dw_F/dt with the crankshaft inertia J, which turns
    with F) and reacts on B (t_B = t).  The engine supplies t * w; the inertia stores
    J w_F^2 / 2.  Its initial velocity is the engine speed w(0).

    Choices where the reference is silent or wrong: the reference's root formula
    w+ = (-p2 + sqrt(p2^2 + 4 p1 p3)) / 2 is not a root of p (it would reject the defaults);
    the positive root of p(w)/w, w+ = (p2 + sqrt(p2^2 + 4 p1 p3)) / (2 p3) (1.618 for spark
    ignition, 1.567 for diesel), limits the maximum speed.  The stall speed must lie below the
    maximum speed (so p(w_stall) >= 0 holds as well).  Table values must be >= 0 everywhere (the
    reference asks for non-negative power at the ends and keeps the power from turning negative), a
    power table needs a stall speed > 0 (torque = power / speed).  Defaults not in the reference:
    inertia 0.2 kg*m^2, and tables that sample the default spark-ignition curve.  The reference's
    output P is the engine power; it lists no fuel-consumption or speed-control options.
    """

    library = "engines"
    ports = (
        Rotational("B", "engine block"),
        Rotational("F", "engine crankshaft"),
        SignalIn("T", "1", "normalised throttle, clipped to [0, 1]"),
        SignalOut("P", "W", "generated engine power"),
    )
    parameters = (
        Choice("model_parametrization", (POLYNOMIAL, TORQUE_TABLE, POWER_TABLE),
               "Model parametrization"),
        Choice("engine_type", tuple(COEFFICIENTS), "Engine type", visible=SHOW_POLYNOMIAL),
        Param("maximum_power", 150000.0, "W", "Maximum power", rule=rules.positive(),
              visible=SHOW_POLYNOMIAL),
        Param("speed_at_maximum_power", 4500.0, "rpm", "Speed at maximum power",
              rule=rules.positive(), visible=SHOW_POLYNOMIAL),
        Param("maximum_speed", 6000.0, "rpm", "Maximum speed", rule=rules.positive(),
              visible=SHOW_POLYNOMIAL),
        Param("stall_speed", 500.0, "rpm", "Stall speed", rule=rules.nonnegative(),
              visible=SHOW_POLYNOMIAL),
        Param("speed_vector", DEFAULT_SPEEDS, "rpm", "Speed vector", size="any", min_size=2,
              increasing=True, rule=rules.nonnegative(), visible=SHOW_TABLE),
        Param("torque_vector", DEFAULT_TORQUES, "N*m", "Torque vector", size="any", min_size=2,
              rule=rules.nonnegative(), visible={"model_parametrization": TORQUE_TABLE}),
        Param("power_vector", DEFAULT_POWERS, "W", "Power vector", size="any", min_size=2,
              rule=rules.nonnegative(), visible={"model_parametrization": POWER_TABLE}),
        Choice("interpolation_method", tuple(TABLE_METHOD), "Interpolation method",
               visible=SHOW_TABLE),
        Choice("inertia_type", ("no_inertia", "specify_inertia_and_initial_velocity"),
               "Inertia"),
        Param("inertia", 0.2, "kg*m^2", "Inertia", rule=rules.positive(), visible=SHOW_INERTIA),
        Param("initial_velocity", 800.0, "rpm", "Initial velocity", visible=SHOW_INERTIA),
        Choice("engine_time_constant_type",
               ("no_time_constant", "specify_engine_time_constant_and_initial_throttle"),
               "Engine time constant"),
        Param("engine_time_constant", 0.2, "s", "Engine time constant", rule=rules.positive(),
              visible=SHOW_LAG),
        Param("initial_normalized_throttle", 0.0, "1", "Initial normalized throttle",
              rule=rules.in_range(0.0, 1.0), visible=SHOW_LAG),
        Param("speed_threshold", 100.0, "rpm", "Speed threshold", rule=rules.positive()),
    )

    # ---- parameters -------------------------------------------------------------------------
    def _table(self):
        parametrization = self.values["model_parametrization"]
        return "torque_vector" if parametrization == TORQUE_TABLE else "power_vector"

    def validate(self):
        v = self.values
        parametrization = v["model_parametrization"]
        if parametrization == POLYNOMIAL:
            stall, top, base = v["stall_speed"], v["maximum_speed"], v["speed_at_maximum_power"]
            if not stall < top:
                raise self.error(f"must be less than the maximum speed ({top / RPM:g} rpm), got "
                                 f"{stall / RPM:g} rpm", "stall_speed")
            limit = positive_root(*COEFFICIENTS[v["engine_type"]]) * base
            if top > limit * (1.0 + 1e-12):
                raise self.error(
                    f"must not exceed the speed at which the {v['engine_type']} engine's power "
                    f"turns negative ({limit / RPM:.6g} rpm for a speed at maximum power of "
                    f"{base / RPM:g} rpm), got {top / RPM:g} rpm", "maximum_speed")
            return
        speeds, name = v["speed_vector"], self._table()
        if len(v[name]) != len(speeds):
            raise self.error(f"has {len(v[name])} elements but speed_vector has {len(speeds)}; "
                             "they must have the same length", name)
        if parametrization == POWER_TABLE and not speeds[0] > 0.0:
            raise self.error("the first speed (the stall speed) must be greater than zero with "
                             f"tabulated power data (torque = power / speed), got "
                             f"{speeds[0] / RPM:g} rpm", "speed_vector")

    def derived_parameters(self):
        if self.values["model_parametrization"] == POLYNOMIAL:
            return {}
        return table_parameters(self.values["speed_vector"], self.values[self._table()],
                                TABLE_METHOD[self.values["interpolation_method"]],
                                "from_last_point", prefix="curve_")

    # ---- equations --------------------------------------------------------------------------
    def build(self, b):
        B, F, P = b.port("B"), b.port("F"), b.port("P").u
        w = b.output("w", F.w - B.w, "rad/s")
        p = b.p
        parametrization = b.option("model_parametrization")
        if parametrization == POLYNOMIAL:
            p1, p2, p3 = COEFFICIENTS[b.option("engine_type")]
            x = w / p.speed_at_maximum_power
            full = p.maximum_power / p.speed_at_maximum_power * (p1 + p2 * x - p3 * x * x)
            stall, top = p.stall_speed, p.maximum_speed
            limit_text = "parameter 'maximum_speed'"
        else:
            speeds = p.speed_vector
            stall, top = speeds[0], speeds[speeds.shape[0] - 1]
            method = TABLE_METHOD[b.option("interpolation_method")]
            full = table_value(w, b.derived, method, prefix="curve_")
            if parametrization == POWER_TABLE:
                full = full / ca.fmax(w, stall)
            limit_text = "the last element of 'speed_vector'"
        s = ca.fmin(ca.fmax((w - stall) / p.speed_threshold, 0.0), 1.0)
        blend = s * s * (3.0 - 2.0 * s)

        clipped = ca.fmin(ca.fmax(b.port("T").u, 0.0), 1.0)
        if b.option("engine_time_constant_type") == "no_time_constant":
            throttle = b.output("throttle", clipped, "1")
        else:
            throttle = b.state("throttle", "1", start="initial_normalized_throttle")
            b.equation(p.engine_time_constant * b.der(throttle) - (clipped - throttle))

        t = b.output("t", throttle * full * blend, "N*m")
        if b.option("inertia_type") == "no_inertia":
            b.equation(F.t + t)
        else:
            b.equation(F.t + t - p.inertia * b.der(F.w))
            b.initial(w, "initial_velocity", label="initial engine speed")
            b.energy(stored=0.5 * p.inertia * F.w * F.w)
        b.equation(B.t - t)
        b.equation(P - t * w)
        b.energy(supplied=t * w)
        b.fail_if(w - top, f"engine speed w_F - w_B exceeded the maximum speed ({limit_text})")
