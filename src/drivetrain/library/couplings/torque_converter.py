"""Torque Converter: a hydrodynamic coupling between an impeller I and a turbine T, given by
tables of torque ratio and capacity factor against speed ratio."""

import casadi as ca

from drivetrain.core import Choice, Component, Param, Rotational, rules
from drivetrain.errors import ParameterError
from drivetrain.library.clutches._kinetic_coefficient import EXTRAPOLATIONS, INTERPOLATIONS
from drivetrain.library.foundation.signals._tables import table_parameters, table_value

LAG = {"model_transmission_lag": "specify_time_constant_and_initial_torque_ratio"}
CAPACITY_UNITS = {"k": "rad/s/(N*m)^0.5", "k_star": "N*m/(rad/s)^2"}

# The reference prints no tables; these describe a typical single-stage converter.
DEFAULT_SPEED_RATIOS = (0.0, 0.2, 0.4, 0.6, 0.7, 0.8, 0.87, 0.92, 0.95)
DEFAULT_TORQUE_RATIOS = (2.0, 1.8, 1.6, 1.4, 1.3, 1.2, 1.1, 1.0, 0.98)
DEFAULT_CAPACITY_FACTORS = (12.0, 12.2, 12.5, 13.0, 13.5, 14.5, 16.0, 18.5, 22.0)

SOFT = 1e-4          # regularisation of the square root at the coupling point (see docstring)
SMALLEST_SPEED = 1e-9   # rad/s: the speed ratio's denominator never goes below it
SMALLEST_K = 1e-12      # capacity factors are kept above it (a table extrapolated through 0)


def _capacity_declaration(unit):
    return Param("capacity_factor_vector", DEFAULT_CAPACITY_FACTORS, unit,
                 "Capacity factor vector", size="any", min_size=2, rule=rules.positive())


_CAPACITY = {option: _capacity_declaration(unit) for option, unit in CAPACITY_UNITS.items()}


def _default_capacity(option):
    if option == "k":
        return DEFAULT_CAPACITY_FACTORS
    return tuple(1.0 / k ** 2 for k in DEFAULT_CAPACITY_FACTORS)  # K* = 1/K^2


class TorqueConverter(Component):
    """Hydrodynamic coupling of the impeller I (engine side) and the turbine T (load side).

    Speed ratio R_w = w_T / w_I, torque ratio R_t(R_w) and capacity factor K(R_w) (or
    K*(R_w)) from the tables, interpolated (``linear``, ``cubic`` = shape-preserving,
    ``spline``) and extrapolated (``from_last_2_points``, ``from_last_point``) as the
    Lookup1D signal block does.  Steady impeller torque, with w_ref the reference speed:

        tau_I = sgn(1 - R_w) (w_ref / K)^2      (K:  K = w / sqrt(tau))
        tau_I = sgn(1 - R_w) K* w_ref^2         (K*: K* = tau / w^2)

    w_ref is w_I, or with ``impeller_speed_below_1_turbine_speed_above_1`` w_T where R_w > 1.
    Turbine torque tau_T = R_t tau_I.  In our through-variable convention (what the network
    applies to the block) t_I = tau_I and t_T = -tau_T: in normal operation power enters at I
    and the turbine drives its load forward.

    Near R_w = 1: the last table point with R_w < 1 is the locking point L; between it and 1,
    tau_I = (w_I / K_L)^2 sqrt((1 - R_w) / (1 - R_L)), zero at R_w = 1 (the reference's
    continuation).  Above 1 the same continuation runs from 1 up to the first table point U
    with R_w > 1, with (w_ref / K_U)^2 and (R_w - 1)/(R_U - 1), negative (the turbine drives
    the impeller); a table point at exactly 1 gives no K, only its R_t.  Without data above 1
    the continuation of L is mirrored: tau_I = -(w_ref / K_L)^2 sqrt((R_w - 1)/(1 - R_L)) for
    all R_w > 1 (the reference says nothing about this case).  So that the equations stay regular
    where the turbine crosses the impeller speed, sqrt(z) is evaluated as the smooth odd
    function z (1 + d^2)^(1/4) / (z^2 + d^2)^(1/4), d = 1e-4 (exact at z = 1, within
    d^2 / (4 z^2) of sqrt(z), i.e. 1e-6 at z = 0.05; slope 1/sqrt(d) at z = 0).  R_t is
    always the table's, continuation or not.

    Lag (``specify_time_constant_and_initial_torque_ratio``), as the reference prints it: the
    impeller torque lags its steady value, t_c d(tau_I)/dt + tau_I = tau_I,ss, while the
    turbine torque follows the steady value at once, tau_T = R_t tau_I,ss (so tau_T and tau_I
    are no longer tied to one another).  The initial turbine-to-impeller torque ratio rho_0
    sets the initial impeller torque, tau_T(0) = rho_0 tau_I(0).  Its default (not printed)
    is 2, the stall torque ratio of the default table, so that a converter started at stall
    starts in steady state.

    The model is valid for w_I >= 0 only (as the reference states): the run stops with an error
    when w_I becomes negative.  The speed ratio's denominator is kept above 1e-9 rad/s and
    capacity factors above 1e-12, so that a table extrapolated through zero cannot divide by
    zero.  The block stores no energy; it dissipates t_I w_I + t_T w_T
    (``power_dissipated``).  Logged: ``speed_ratio``, ``torque_ratio``, ``impeller_torque``
    tau_I, ``turbine_torque`` tau_T, ``w`` = w_T - w_I.

    Names and defaults the reference does not print: option values ``k`` / ``k_star`` (K and K*)
    and ``impeller_speed`` / ``impeller_speed_below_1_turbine_speed_above_1``; the default
    tables (typical single-stage converter, all R_w < 1); with ``k_star`` and no vector given,
    the default K table as K* = 1/K^2.  The capacity factor vector's default unit depends on
    the parameterization (rad/s/(N*m)^0.5 for K, N*m/(rad/s)^2 for K*).  Rules we add: the
    three vectors have one length, speed ratios strictly increase with at least one below 1,
    capacity factors are positive, cubic and spline need 3 points, t_c > 0, rho_0 > 0.
    """

    library = "couplings"
    ports = (Rotational("I", "impeller (pump), engine side"),
             Rotational("T", "turbine, load side"))
    parameters = (
        Param("speed_ratio_vector", DEFAULT_SPEED_RATIOS, "1", "Speed ratio vector",
              size="any", min_size=2, increasing=True),
        Param("torque_ratio_vector", DEFAULT_TORQUE_RATIOS, "1", "Torque ratio vector",
              size="any", min_size=2),
        Choice("capacity_factor_parameterization", ("k", "k_star"),
               "Capacity factor parameterization"),
        Choice("capacity_factor_reference_speed",
               ("impeller_speed", "impeller_speed_below_1_turbine_speed_above_1"),
               "Capacity factor reference speed"),
        _CAPACITY["k"],
        Choice("interpolation_method", INTERPOLATIONS, "Interpolation method"),
        Choice("extrapolation_method", EXTRAPOLATIONS, "Extrapolation method"),
        Choice("model_transmission_lag",
               ("no_lag", "specify_time_constant_and_initial_torque_ratio"),
               "Model transmission lag"),
        Param("torque_transmission_time_constant", 0.02, "s",
              "Torque transmission time constant", rule=rules.positive(), visible=LAG),
        Param("initial_turbine_to_impeller_torque_ratio", 2.0, "1",
              "Initial turbine-to-impeller torque ratio", rule=rules.positive(), visible=LAG),
    )

    _capacity_given = None      # the value the user gave, parsed in the unit of the option

    # ---- the capacity factor's unit follows its parameterization -----------------------
    def set(self, name, value):
        if name == "capacity_factor_vector":
            self._capacity_given = value
            self.explicit.add(name)
            self._parse_capacity(strict=False)
            return
        super().set(name, value)
        if name == "capacity_factor_parameterization":
            self._parse_capacity(strict=False)

    def _parse_capacity(self, strict):
        option = self.values["capacity_factor_parameterization"]
        given = self._capacity_given
        value = _default_capacity(option) if given is None else given
        try:
            self.values["capacity_factor_vector"] = _CAPACITY[option].parse(
                value, self.where("capacity_factor_vector"))
        except ParameterError:
            if strict:
                raise
            # perhaps in the unit of an option set later: decided in finalize()
            self.values["capacity_factor_vector"] = _default_capacity(option)

    def finalize(self):
        self._parse_capacity(strict=True)
        super().finalize()

    # ---- rules and tables ---------------------------------------------------------------
    def validate(self):
        speeds = self.values["speed_ratio_vector"]
        for name in ("torque_ratio_vector", "capacity_factor_vector"):
            if len(self.values[name]) != len(speeds):
                raise self.error(
                    f"{self.declaration(name).description} has {len(self.values[name])} "
                    f"elements but the speed ratio vector has {len(speeds)}; they must have the "
                    "same length", name)
        if self.values["interpolation_method"] != "linear" and len(speeds) < 3:
            raise self.error("Speed ratio vector needs at least 3 points for cubic and spline "
                             f"interpolation, got {len(speeds)}", "speed_ratio_vector")
        if not speeds[0] < 1.0:
            raise self.error("Speed ratio vector must hold at least one speed ratio below 1 "
                             f"(the locking point), got {list(speeds)!r}", "speed_ratio_vector")

    def _points(self):
        """(R_L, K_L, R_U or None, K_U or None): the table points on either side of 1."""
        speeds = self.values["speed_ratio_vector"]
        capacity = self.values["capacity_factor_vector"]
        below = [i for i, r in enumerate(speeds) if r < 1.0]
        above = [i for i, r in enumerate(speeds) if r > 1.0]
        low = below[-1] if below else 0
        high = above[0] if above else None
        return (speeds[low], capacity[low],
                None if high is None else speeds[high], None if high is None else capacity[high])

    def derived_parameters(self):
        v = self.values
        derived = {}
        for prefix, name in (("tr_", "torque_ratio_vector"), ("cf_", "capacity_factor_vector")):
            derived.update(table_parameters(v["speed_ratio_vector"], v[name],
                                            v["interpolation_method"], v["extrapolation_method"],
                                            prefix=prefix))
        r_low, k_low, r_high, k_high = self._points()
        derived.update(r_low=float(r_low), k_low=float(k_low))
        if r_high is not None:
            derived.update(r_high=float(r_high), k_high=float(k_high))
        return derived

    def signature(self):
        return super().signature() + (("data_above_1", self._points()[2] is not None),)

    # ---- equations ----------------------------------------------------------------------
    def build(self, b):
        impeller, turbine = b.port("I"), b.port("T")
        w_i, w_t = impeller.w, turbine.w
        interpolation = b.option("interpolation_method")
        ratio = w_t / ca.fmax(w_i, SMALLEST_SPEED)
        torque_ratio = table_value(ratio, b.derived, interpolation, prefix="tr_")
        capacity = table_value(ratio, b.derived, interpolation, prefix="cf_")
        star = b.option("capacity_factor_parameterization") == "k_star"

        def absorbed(k, speed):
            if star:
                return ca.fmax(k, SMALLEST_K) * speed * speed
            return (speed / ca.fmax(k, SMALLEST_K)) ** 2

        def root(z):  # sqrt(z) for z >= 0, smoothed at 0 and continued as an odd function
            return z * (1.0 + SOFT ** 2) ** 0.25 / (z * z + SOFT ** 2) ** 0.25

        if b.option("capacity_factor_reference_speed") == "impeller_speed":
            w_above = w_i
        else:
            w_above = w_t
        r_low, k_low = b.derived("r_low"), b.derived("k_low")
        below_1 = ca.if_else(ratio <= r_low, absorbed(capacity, w_i),
                             absorbed(k_low, w_i) * root((1 - ratio) / (1 - r_low)))
        if self._points()[2] is not None:
            r_high, k_high = b.derived("r_high"), b.derived("k_high")
            above_1 = -ca.if_else(ratio >= r_high, absorbed(capacity, w_above),
                                  absorbed(k_high, w_above) * root((ratio - 1) / (r_high - 1)))
        else:
            above_1 = -absorbed(k_low, w_above) * root((ratio - 1) / (1 - r_low))
        steady = ca.if_else(ratio < 1, below_1, above_1)

        if b.option("model_transmission_lag") == "no_lag":
            tau_i = steady
        else:
            tau_i = b.variable("impeller_torque", "N*m")
            b.equation(b.p.torque_transmission_time_constant * b.der(tau_i) + tau_i - steady)
            b.initial(b.p.initial_turbine_to_impeller_torque_ratio * tau_i - torque_ratio * steady,
                      0.0, must="initial_turbine_to_impeller_torque_ratio" in self.explicit,
                      label="initial turbine-to-impeller torque ratio")
        tau_t = torque_ratio * steady if b.option("model_transmission_lag") != "no_lag" \
            else torque_ratio * tau_i
        b.equation(impeller.t - tau_i)
        b.equation(turbine.t + tau_t)
        b.fail_if(-w_i, "impeller speed w_I became negative; the torque converter model is "
                        "valid only for w_I >= 0")

        b.output("speed_ratio", ratio, "1")
        b.output("torque_ratio", torque_ratio, "1")
        if b.option("model_transmission_lag") == "no_lag":
            b.output("impeller_torque", tau_i, "N*m")
        b.output("turbine_torque", tau_t, "N*m")
        b.output("w", w_t - w_i, "rad/s")
        loss = impeller.t * w_i + turbine.t * w_t
        b.output("power_dissipated", loss, "W")
        b.energy(dissipated=loss)
