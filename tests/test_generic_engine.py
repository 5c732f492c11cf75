"""Generic Engine, checked against independent truths.

The torque and power at the speeds of a speed ramp against the page's polynomial (spark
ignition and diesel), the peak power at the speed at maximum power, the throttle clipping, the
stall blending, the tabulated torque and power curves against numpy / scipy interpolation, the
first-order throttle lag against its exponential, an engine spinning a load up to the steady
state where its torque equals the load torque (both solvers, energy balance), the maximum-speed
fault at the time an independent integration predicts (partial results kept), the defaults of
the page, and every validation rule with its message.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import PchipInterpolator

import drivetrain as dt
from drivetrain.library import catalog

RPM = math.pi / 30.0
P_MAX, W0 = 150000.0, 4500 * RPM
COEFFICIENTS = {"spark_ignition": (1.0, 1.0, 1.0), "diesel": (0.6526, 1.6948, 1.3474)}
INERTIA = dict(inertia_type="specify_inertia_and_initial_velocity")
LAG = dict(engine_time_constant_type="specify_engine_time_constant_and_initial_throttle")


def page_torque(w, throttle=1.0, engine_type="spark_ignition", p_max=P_MAX, w0=W0):
    """tau = T * (P_max / W0) * p(x) / x with p(x) = p1 x + p2 x^2 - p3 x^3, x = w / W0."""
    p1, p2, p3 = COEFFICIENTS[engine_type]
    x = np.asarray(w) / w0
    return throttle * p_max / w0 * (p1 + p2 * x - p3 * x * x)


def blend(w, stall=500 * RPM, width=100 * RPM):
    s = np.clip((np.asarray(w) - stall) / width, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def speed_rig(speed, throttle, **values):
    """The engine's speed imposed by a velocity source on F (B grounded).

    ``speed``/``throttle``: (signal block type, its parameters) in rad/s and 1."""
    model = dt.Model("engine_speed")
    model.add("e", "GenericEngine", **values)
    model.add("src", "IdealAngularVelocitySource")
    model.add("g", "MechanicalRotationalReference")
    model.add("speed", speed[0], unit="rad/s", **speed[1])
    model.add("throttle", throttle[0], **throttle[1])
    model.connect("src.R", "e.F")
    model.connect("src.C", "e.B", "g.W")
    model.connect("speed.out", "src.S")
    model.connect("throttle.out", "e.T")
    return model


def ramp_run(slope, throttle=1.0, stop_time=1.0, **values):
    """Engine speed w = slope * t, constant throttle; output every millisecond."""
    model = speed_rig(("Ramp", dict(slope=slope)), ("Constant", dict(value=throttle)), **values)
    return model.simulate(stop_time=stop_time, output_interval=1e-3)


def load_rig(c, J_load=1.0, throttle=1.0, **values):
    """Engine with crankshaft inertia on a load inertia with a viscous load c*w to ground."""
    model = dt.Model("engine_load")
    model.add("e", "GenericEngine", **INERTIA, **values)
    model.add("J", "Inertia", inertia=J_load)
    model.add("d", "RotationalDamper", damping_coefficient=c)
    model.add("g", "MechanicalRotationalReference")
    model.add("throttle", "Constant", value=throttle)
    model.connect("e.F", "J.I", "d.R")
    model.connect("e.B", "d.C", "g.W")
    model.connect("throttle.out", "e.T")
    return model


# ---- torque and power curves -----------------------------------------------------------------

@pytest.mark.parametrize("engine_type", ["spark_ignition", "diesel"])
@pytest.mark.parametrize("throttle, effective", [(1.0, 1.0), (0.35, 0.35), (1.7, 1.0),
                                                 (-0.2, 0.0)])
def test_polynomial_torque_and_power_over_the_speed_range(engine_type, throttle, effective):
    result = ramp_run(600.0, throttle, engine_type=engine_type)   # 0 .. 600 rad/s (5730 rpm)
    w = result["e.w"]
    assert np.allclose(w, 600.0 * result.time, atol=1e-9)
    expected = page_torque(w, effective, engine_type) * blend(w)
    assert np.allclose(result["e.t"], expected, rtol=1e-9, atol=1e-9)
    # P is an algebraic unknown of the solver (t an output of the states): solver accuracy
    assert np.allclose(result["e.P"], expected * w, rtol=1e-5, atol=1e-6)
    assert np.allclose(result["e.throttle"], effective)
    # the torque acts on F, its reaction on B (through variables: what the network applies)
    assert np.allclose(result["e.F.t"], -expected, atol=1e-9)
    assert np.allclose(result["e.B.t"], expected, atol=1e-9)
    # no torque at or below the stall speed, the full curve one threshold above it
    assert np.all(result["e.t"][w <= 500 * RPM] == 0.0)
    above = w >= 600 * RPM
    assert np.allclose(result["e.t"][above], page_torque(w[above], effective, engine_type),
                       rtol=1e-12)
    # the engine supplies the power it generates, which the velocity source takes up: their
    # declared supplied powers cancel
    assert np.allclose(result["src.t"] * result["src.w"], -expected * w, rtol=1e-6, atol=1e-6)
    work = np.trapezoid(expected * w, result.time)
    assert abs(result.energy_balance()["supplied"][-1]) < 1e-6 * max(work, 1.0)


def test_stall_blending_is_smooth_between_stall_speed_and_one_threshold_above():
    result = ramp_run(100.0, stop_time=0.7, stall_speed=400, speed_threshold=150)
    w = result["e.w"]
    s = np.clip((w - 400 * RPM) / (150 * RPM), 0.0, 1.0)
    assert np.allclose(result["e.t"], page_torque(w) * (3 * s ** 2 - 2 * s ** 3), atol=1e-9)
    mid = np.argmin(np.abs(w - 475 * RPM))
    assert result["e.t"][mid] == pytest.approx(0.5 * page_torque(w[mid]), rel=2e-2)


@pytest.mark.parametrize("engine_type", ["spark_ignition", "diesel"])
def test_power_peaks_at_the_speed_at_maximum_power(engine_type):
    # w reaches the speed at maximum power (3000 rpm here) at t = 0.75 s, a sample time
    w0 = 3000 * RPM
    result = ramp_run(w0 / 0.75, 0.8, stop_time=0.99, engine_type=engine_type,
                      maximum_power="90 kW", speed_at_maximum_power=3000, maximum_speed=4000)
    peak = int(np.argmax(result["e.P"]))
    assert result.time[peak] == pytest.approx(0.75, abs=1e-9)
    assert result["e.P"][peak] == pytest.approx(0.8 * 90000.0, rel=1e-12)
    assert result["e.t"][peak] == pytest.approx(0.8 * 90000.0 / w0, rel=1e-12)
    assert np.allclose(result["e.t"][200:], page_torque(result["e.w"][200:], 0.8, engine_type,
                                                         90000.0, w0), rtol=1e-12)


SPEEDS_RPM = [800.0, 1500.0, 2500.0, 3500.0, 4500.0, 5500.0]
TORQUES = [180.0, 260.0, 300.0, 290.0, 250.0, 170.0]
POWERS = [15e3, 40e3, 75e3, 105e3, 118e3, 98e3]


@pytest.mark.parametrize("method", ["linear", "smooth"])
@pytest.mark.parametrize("data", ["torque", "power"])
def test_tabulated_data_is_interpolated(method, data):
    values = dict(model_parametrization=f"tabulated_{data}_data", speed_vector=SPEEDS_RPM,
                  interpolation_method=method, speed_threshold=50)
    values[f"{data}_vector"] = TORQUES if data == "torque" else POWERS
    result = ramp_run(560.0, 0.6, **values)          # up to 560 rad/s = 5348 rpm
    w = result["e.w"]
    speeds = np.array(SPEEDS_RPM) * RPM
    table = np.array(TORQUES if data == "torque" else POWERS)
    curve = (np.interp(w, speeds, table) if method == "linear"
             else PchipInterpolator(speeds, table)(np.clip(w, speeds[0], speeds[-1])))
    if data == "power":
        curve = curve / np.maximum(w, speeds[0])
    expected = 0.6 * curve * blend(w, speeds[0], 50 * RPM)
    assert np.allclose(result["e.t"], expected, rtol=1e-9, atol=1e-9)
    assert np.allclose(result["e.P"], expected * w, rtol=1e-5, atol=1e-6)


# ---- dynamics ----------------------------------------------------------------------------------

@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_throttle_lag_is_first_order(solver):
    """Engine held at 3000 rpm, throttle steps 0.2 -> 0.9 at 0.1 s, time constant 0.15 s."""
    model = speed_rig(("Constant", dict(value=3000 * RPM)),
                      ("Step", dict(step_time=0.1, initial_value=0.2, final_value=0.9)),
                      **LAG, engine_time_constant=0.15, initial_normalized_throttle=0.2)
    settings = dict(relative_tolerance=1e-9, absolute_tolerance=1e-12) if solver == "variable" \
        else dict(fixed_step=1e-3, local_solver="trapezoidal")
    result = model.simulate(stop_time=1.0, solver=solver, output_interval=1e-3, **settings)
    t = result.time
    lagged = np.where(t < 0.1, 0.2, 0.9 - 0.7 * np.exp(-(t - 0.1) / 0.15))
    # the fixed-step rule smears the input step over one step: an O(h / tc) error there
    tolerance = 1e-6 if solver == "variable" else 3e-3
    assert np.max(np.abs(result["e.throttle"] - lagged)) < tolerance
    assert np.max(np.abs(result["e.throttle"] - lagged)[t > 0.5]) < tolerance / 3
    assert np.allclose(result["e.t"], lagged * page_torque(3000 * RPM), atol=tolerance * 400)
    # one time constant after the step the throttle has made 1 - 1/e of its way
    k = np.argmin(np.abs(t - 0.25))
    assert result["e.throttle"][k] == pytest.approx(0.9 - 0.7 / math.e, abs=tolerance)


def test_lagged_throttle_starts_at_the_initial_throttle_and_stays_clipped():
    model = speed_rig(("Constant", dict(value=2000 * RPM)), ("Constant", dict(value=3.0)),
                      **LAG, initial_normalized_throttle=0.5, engine_time_constant=0.1)
    result = model.simulate(stop_time=0.5)
    t = result.time
    assert result["e.throttle"][0] == pytest.approx(0.5, abs=1e-12)
    assert np.allclose(result["e.throttle"], 1.0 - 0.5 * np.exp(-t / 0.1), atol=1e-5)


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_engine_spins_a_load_up_to_where_its_torque_meets_the_load(solver):
    w_star = 1.1 * W0
    c = float(page_torque(w_star)) / w_star              # the load c*w equals tau at 1.1 W0
    model = load_rig(c, J_load=1.0, initial_velocity=800)
    settings = dict(relative_tolerance=1e-8, absolute_tolerance=1e-10) if solver == "variable" \
        else dict(fixed_step=5e-3, local_solver="trapezoidal")
    result = model.simulate(stop_time=12.0, solver=solver, output_interval=5e-3, **settings)
    assert result["e.w"][0] == pytest.approx(800 * RPM, rel=1e-9)
    assert np.all(np.diff(result["e.w"]) > -1e-9)            # it only speeds up
    assert result["e.w"][-1] == pytest.approx(w_star, rel=1e-4)
    assert result["e.t"][-1] == pytest.approx(result["d.t"][-1], rel=1e-4)
    assert result["e.t"][-1] == pytest.approx(float(page_torque(w_star)), rel=1e-4)
    balance = result.energy_balance()
    assert balance["supplied"][-1] > 0.0
    assert balance["relative_closure"] < (1e-6 if solver == "variable" else 1e-4)
    # supplied = change of kinetic energy (engine 0.2 + load 1.0 kg*m^2) + damper heat
    kinetic = 0.5 * 1.2 * (result["e.w"][-1] ** 2 - result["e.w"][0] ** 2)
    heat = np.trapezoid(c * result["e.w"] ** 2, result.time)
    assert balance["supplied"][-1] == pytest.approx(kinetic + heat, rel=1e-3)


def test_no_torque_below_the_stall_speed():
    result = load_rig(0.0, J_load=0.5, initial_velocity=450).simulate(stop_time=0.5)
    assert np.allclose(result["e.w"], 450 * RPM, rtol=1e-12)
    assert np.all(result["e.t"] == 0.0)


def overspeed_time(J, w_start, w_max, torque, points=None):
    """t at which J dw/dt = torque(w) reaches w_max from w_start."""
    return quad(lambda w: J / torque(w), w_start, w_max, epsabs=1e-12, epsrel=1e-12,
                points=points)[0]


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_above_the_maximum_speed_the_run_stops_and_keeps_its_results(solver):
    model = load_rig(0.0, J_load=0.3, throttle=0.5, initial_velocity=1000)
    settings = {} if solver == "variable" else dict(fixed_step=1e-4)
    with pytest.raises(dt.SimulationError) as info:
        model.simulate(stop_time=5.0, solver=solver, **settings)
    message = str(info.value)
    assert message.startswith("e: ") and "maximum speed" in message and "'maximum_speed'" in message
    expected = overspeed_time(0.5, 1000 * RPM, 6000 * RPM, lambda w: page_torque(w, 0.5))
    partial = info.value.partial_result
    assert partial is not None and len(partial) > 10
    tolerance = 1e-4 if solver == "variable" else 2e-4
    assert partial.time[-1] == pytest.approx(expected, abs=tolerance)
    assert f"t = {partial.time[-1]:.6g} s" in message
    assert partial["e.w"][-1] == pytest.approx(6000 * RPM, rel=1e-3)
    assert np.all(partial["e.w"][:-1] < 6000 * RPM)


def test_tabulated_data_stops_above_its_last_speed():
    model = load_rig(0.0, J_load=0.3, initial_velocity=1000, model_parametrization=
                     "tabulated_torque_data", speed_vector=SPEEDS_RPM, torque_vector=TORQUES)
    with pytest.raises(dt.SimulationError, match="last element of 'speed_vector'") as info:
        model.simulate(stop_time=5.0)
    expected = overspeed_time(0.5, 1000 * RPM, 5500 * RPM,
                              lambda w: np.interp(w, np.array(SPEEDS_RPM) * RPM, TORQUES),
                              points=np.array(SPEEDS_RPM[1:-1]) * RPM)
    assert info.value.partial_result.time[-1] == pytest.approx(expected, abs=1e-4)


def test_model_file_with_the_documented_names(tmp_path):
    path = tmp_path / "engine.yaml"
    path.write_text("""
format_version: 2
blocks:
  engine:
    type: GenericEngine
    maximum_power: 150 kW
    inertia_type: specify_inertia_and_initial_velocity
    inertia: 0.2
    initial_velocity: 800 rpm
    engine_time_constant_type: specify_engine_time_constant_and_initial_throttle
    engine_time_constant: 0.1
  load: {type: Inertia, inertia: 2}
  ground: {type: MechanicalRotationalReference}
  throttle: {type: Constant, value: 1}
connections:
  - [engine.B, ground.W]
  - [engine.F, load.I]
  - [throttle.out, engine.T]
simulation: {stop_time: 0.2}
""")
    result = dt.load(path).simulate()
    assert result["engine.w"][0] == pytest.approx(800 * RPM)
    assert result["engine.throttle"][-1] == pytest.approx(1.0 - math.exp(-2.0), rel=1e-4)
    assert result["engine.w"][-1] > result["engine.w"][0]
    assert result.energy_balance()["relative_closure"] < 1e-6


# ---- declarations: the page --------------------------------------------------------------------

POLYNOMIAL = "normalized_3rd_order_polynomial_matched_to_peak_power"
# (default, unit) or (default option, options), in dialog order; "not on the page" marked
PARAMETERS = {
    "model_parametrization": (POLYNOMIAL, (POLYNOMIAL, "tabulated_torque_data",
                                           "tabulated_power_data")),
    "engine_type": ("spark_ignition", ("spark_ignition", "diesel")),
    "maximum_power": (150000.0, "W"),
    "speed_at_maximum_power": (4500.0, "rpm"),
    "maximum_speed": (6000.0, "rpm"),
    "stall_speed": (500.0, "rpm"),
    "speed_vector": ([500.0, 1000.0, 2000.0, 3000.0, 4000.0, 4500.0, 5000.0, 6000.0], "rpm"),
    "torque_vector": ([350.0, 373.0, 397.0, 389.0, 350.0, 318.0, 279.0, 177.0], "N*m"),
    "power_vector": ([18300.0, 39100.0, 83100.0, 122200.0, 146500.0, 150000.0, 146100.0,
                      111100.0], "W"),                                 # tables: not on the page
    "interpolation_method": ("linear", ("linear", "smooth")),
    "inertia_type": ("no_inertia", ("no_inertia", "specify_inertia_and_initial_velocity")),
    "inertia": (0.2, "kg*m^2"),                                        # not on the page
    "initial_velocity": (800.0, "rpm"),
    "engine_time_constant_type": ("no_time_constant", (
        "no_time_constant", "specify_engine_time_constant_and_initial_throttle")),
    "engine_time_constant": (0.2, "s"),
    "initial_normalized_throttle": (0.0, "1"),
    "speed_threshold": (100.0, "rpm"),
}
SI = {"W": 1.0, "rpm": RPM, "N*m": 1.0, "kg*m^2": 1.0, "s": 1.0, "1": 1.0}


def test_declarations_and_defaults_match_the_page():
    module, folder = catalog.entries()["GenericEngine"]
    assert folder == "engines" and module.endswith("engines.generic_engine")
    cls = catalog.load("GenericEngine")
    assert [p.name for p in cls.ports] == ["B", "F", "T", "P"]
    assert [cls.port_declaration(n).unit for n in ("T", "P")] == ["1", "W"]
    assert [d.name for d in cls.parameters] == list(PARAMETERS)
    block = cls("e")
    for name, (default, unit) in PARAMETERS.items():
        declaration = cls.declaration(name)
        if declaration.is_choice:
            assert declaration.options == unit and block.values[name] == default
        else:
            assert declaration.unit == unit
            assert np.allclose(block.values[name], np.asarray(default) * SI[unit], rtol=1e-15)
    block.finalize()
    # the default tables sample the default spark-ignition curve
    speeds = np.array(PARAMETERS["speed_vector"][0]) * RPM
    assert np.allclose(PARAMETERS["torque_vector"][0], page_torque(speeds), atol=0.5)
    assert np.allclose(PARAMETERS["power_vector"][0], page_torque(speeds) * speeds, atol=60.0)
    for parametrization in ("tabulated_torque_data", "tabulated_power_data"):
        cls("e", model_parametrization=parametrization).finalize()


def test_default_engine_without_inertia_or_lag_follows_the_imposed_speed():
    result = speed_rig(("Constant", dict(value=2500 * RPM)),
                       ("Constant", dict(value=1.0))).simulate(stop_time=0.1)
    assert result.names.count("e.throttle") == 1
    assert np.allclose(result["e.t"], page_torque(2500 * RPM), rtol=1e-12)


def engine(**values):
    model = dt.Model("check")
    model.add("e", "GenericEngine", **values)
    model.add("g", "MechanicalRotationalReference")
    model.add("J", "Inertia", inertia=1.0)
    model.add("throttle", "Constant", value=1.0)
    model.connect("e.B", "g.W")
    model.connect("e.F", "J.I")
    model.connect("throttle.out", "e.T")
    return model


TORQUE_TABLE = dict(model_parametrization="tabulated_torque_data")
POWER_TABLE = dict(model_parametrization="tabulated_power_data")


@pytest.mark.parametrize("values, parameter, texts", [
    (dict(maximum_power=0), "maximum_power", ["must be greater than zero", "got 0"]),
    (dict(speed_at_maximum_power=-100), "speed_at_maximum_power",
     ["must be greater than zero", "got -100"]),
    (dict(maximum_speed=0), "maximum_speed", ["must be greater than zero", "got 0"]),
    (dict(stall_speed=-1), "stall_speed", ["greater than or equal to zero", "got -1"]),
    (dict(speed_threshold=0), "speed_threshold", ["must be greater than zero", "got 0"]),
    (dict(**INERTIA, inertia=0), "inertia", ["must be greater than zero", "got 0"]),
    (dict(**LAG, engine_time_constant=0), "engine_time_constant",
     ["must be greater than zero", "got 0"]),
    (dict(**LAG, initial_normalized_throttle=1.5), "initial_normalized_throttle",
     ["must be in [0, 1]", "got 1.5"]),
    (dict(**LAG, initial_normalized_throttle=-0.1), "initial_normalized_throttle",
     ["must be in [0, 1]", "got -0.1"]),
    (dict(**TORQUE_TABLE, speed_vector=[1000, 900, 2000], torque_vector=[1, 2, 3]),
     "speed_vector", ["strictly increasing", "[104.7"]),
    (dict(**TORQUE_TABLE, speed_vector=[1000]), "speed_vector",
     ["at least 2 elements", "got 1"]),
    (dict(**TORQUE_TABLE, speed_vector=[-10, 1000]), "speed_vector",
     ["greater than or equal to zero (element 1)"]),
    (dict(**TORQUE_TABLE, torque_vector=[100, -5, 100]), "torque_vector",
     ["greater than or equal to zero (element 2)", "[100.0, -5.0, 100.0]"]),
    (dict(**POWER_TABLE, power_vector=[-1, 5]), "power_vector",
     ["greater than or equal to zero (element 1)"]),
    (dict(engine_type="petrol"), "engine_type", ["'petrol' is not an option",
                                                 "spark_ignition, diesel"]),
    (dict(interpolation_method="cubic", **TORQUE_TABLE), "interpolation_method",
     ["'cubic' is not an option", "linear, smooth"]),
])
def test_parameter_rules(values, parameter, texts):
    with pytest.raises(dt.ParameterError) as info:
        engine(**values)
    message = str(info.value)
    assert message.startswith(f"GenericEngine block 'e', parameter '{parameter}': ")
    for text in texts:
        assert text in message


@pytest.mark.parametrize("values, parameter, texts", [
    (dict(stall_speed=6000), "stall_speed",
     ["must be less than the maximum speed (6000 rpm), got 6000 rpm"]),
    (dict(stall_speed=800, maximum_speed=700), "stall_speed",
     ["must be less than the maximum speed (700 rpm), got 800 rpm"]),
    # w+ = 1.618 W0 (spark ignition): 7281 rpm for W0 = 4500 rpm
    (dict(maximum_speed=7300), "maximum_speed",
     ["power turns negative (7281.15 rpm", "got 7300 rpm", "spark_ignition"]),
    # w+ = 1.567 W0 (diesel): 7051 rpm; 7200 rpm is fine for spark ignition (next case)
    (dict(maximum_speed=7200, engine_type="diesel"), "maximum_speed",
     ["power turns negative (7051.19 rpm", "got 7200 rpm", "diesel"]),
    (dict(maximum_speed=5000, speed_at_maximum_power=3000), "maximum_speed",
     ["(4854.1 rpm for a speed at maximum power of 3000 rpm), got 5000 rpm"]),
    (dict(**TORQUE_TABLE, torque_vector=[1, 2, 3]), "torque_vector",
     ["has 3 elements but speed_vector has 8", "same length"]),
    (dict(**POWER_TABLE, speed_vector=[1000, 2000], power_vector=[1, 2, 3]), "power_vector",
     ["has 3 elements but speed_vector has 2"]),
    (dict(**POWER_TABLE, speed_vector=[0, 2000], power_vector=[0, 2]), "speed_vector",
     ["must be greater than zero with tabulated power data", "got 0 rpm"]),
])
def test_rules_between_parameters(values, parameter, texts):
    with pytest.raises(dt.ParameterError) as info:
        engine(**values).check()
    message = str(info.value)
    assert message.startswith(f"GenericEngine block 'e', parameter '{parameter}': ")
    for text in texts:
        assert text in message


@pytest.mark.parametrize("values", [
    dict(maximum_speed=7200), dict(maximum_speed=7281), dict(stall_speed=0),
    dict(**TORQUE_TABLE, speed_vector=[0, 2000], torque_vector=[0, 2]),
])
def test_valid_edges_are_accepted(values):
    engine(**values).check()


@pytest.mark.parametrize("values, parameter, needed", [
    (dict(**TORQUE_TABLE, maximum_power=1e5), "maximum_power",
     "model_parametrization: normalized_3rd_order_polynomial_matched_to_peak_power"),
    (dict(**POWER_TABLE, engine_type="diesel"), "engine_type", "normalized_3rd_order"),
    (dict(speed_vector=[1, 2]), "speed_vector",
     "tabulated_torque_data or tabulated_power_data"),
    (dict(**POWER_TABLE, torque_vector=[1] * 8), "torque_vector", "tabulated_torque_data"),
    (dict(**TORQUE_TABLE, power_vector=[1] * 8), "power_vector", "tabulated_power_data"),
    (dict(interpolation_method="smooth"), "interpolation_method", "tabulated_torque_data"),
    (dict(inertia=1.0), "inertia", "inertia_type: specify_inertia_and_initial_velocity"),
    (dict(initial_velocity=900), "initial_velocity", "specify_inertia_and_initial_velocity"),
    (dict(engine_time_constant=0.3), "engine_time_constant",
     "engine_time_constant_type: specify_engine_time_constant_and_initial_throttle"),
    (dict(initial_normalized_throttle=0.3), "initial_normalized_throttle",
     "specify_engine_time_constant_and_initial_throttle"),
])
def test_hidden_parameters_name_the_option_that_shows_them(values, parameter, needed):
    with pytest.raises(dt.ParameterError) as info:
        engine(**values).check()
    message = str(info.value)
    assert f"parameter '{parameter}'" in message and "hidden by the current options" in message
    assert needed in message


def test_changed_values_take_effect_in_the_next_run():
    model = speed_rig(("Constant", dict(value=3000 * RPM)), ("Constant", dict(value=1.0)),
                      model_parametrization="tabulated_torque_data", speed_vector=SPEEDS_RPM,
                      torque_vector=TORQUES)
    first = model.simulate(stop_time=0.01)
    assert first["e.t"][-1] == pytest.approx(295.0, rel=1e-12)   # halfway 2500 -> 3500 rpm
    model.set("e.torque_vector", [t * 2 for t in TORQUES])
    model.set("e.speed_vector", [s + 500 for s in SPEEDS_RPM])
    second = model.simulate(stop_time=0.01)
    assert second["e.t"][-1] == pytest.approx(2 * 300.0, rel=1e-12)  # now the 3rd breakpoint
    polynomial = speed_rig(("Constant", dict(value=3000 * RPM)), ("Constant", dict(value=1.0)))
    polynomial.simulate(stop_time=0.01)
    polynomial.set("e.maximum_power", "100 kW")
    polynomial.set("e.speed_at_maximum_power", 4000)
    assert polynomial.simulate(stop_time=0.01)["e.t"][-1] == pytest.approx(
        float(page_torque(3000 * RPM, p_max=1e5, w0=4000 * RPM)), rel=1e-12)


def test_engine_on_a_free_mount_conserves_momentum_and_energy():
    """No ground: the torque spins the crankshaft forward and the engine block back."""
    model = dt.Model("free_mount")
    model.add("e", "GenericEngine", **INERTIA, initial_velocity=1000)
    model.add("mount", "Inertia", inertia=5.0, initial_velocity=0.0)
    model.add("J", "Inertia", inertia=1.0)
    model.add("throttle", "Constant", value=0.8)
    model.connect("e.B", "mount.I")
    model.connect("e.F", "J.I")
    model.connect("throttle.out", "e.T")
    result = model.simulate(stop_time=0.5, relative_tolerance=1e-9, absolute_tolerance=1e-12)
    w_B, w_F = result["mount.w"], result["J.w"]
    assert w_F[0] == pytest.approx(1000 * RPM, rel=1e-9) and abs(w_B[0]) < 1e-9
    assert np.allclose(result["e.w"], w_F - w_B, rtol=1e-12)
    assert w_B[-1] < -10.0 and result["e.w"][-1] > 200.0
    momentum = 5.0 * w_B + 1.2 * w_F
    assert np.allclose(momentum, momentum[0], rtol=1e-7)
    assert np.allclose(result["e.t"], 0.8 * page_torque(result["e.w"]), rtol=1e-12)
    balance = result.energy_balance()
    assert balance["relative_closure"] < 1e-6
    work = np.trapezoid(result["e.t"] * result["e.w"], result.time)
    assert balance["supplied"][-1] == pytest.approx(work, rel=1e-5)
