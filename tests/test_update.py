"""drivetrain update: first-generation (format_version 1) models and libraries -> format 2.

Each first-generation type is converted and the result read by the ordinary model reader; the
converted clutch model simulates exactly like the same model written directly in format 2; the
structural blocks (Driveline Environment, Initial Condition, Rotational Coupling) do what the
reference says; dropped parameters warn; the Variable Ratio Gear is refused; a library is
converted and a model linked to it takes its subsystems; the command line's exit codes.
"""

import pathlib
import subprocess
import sys

import numpy as np
import pytest
import yaml

import drivetrain as dt
from drivetrain import cli, update
from drivetrain.errors import ModelError
from drivetrain.library import catalog

EXAMPLES = pathlib.Path(update.__file__).resolve().parent / "examples" / "first_generation"


def v1(blocks, connections=(), **top):
    data = {"format_version": 1, "name": "m", "blocks": blocks,
            "connections": [list(c) for c in connections]}
    data.update(top)
    return data


def convert(data, **kw):
    return update.convert_model(data, "old.yaml", **kw)


def load_v2(tmp_path, data, name="new.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return dt.load(path)


def run_cli(*args):
    """cli.main in this process; (exit status, stdout lines, stderr lines)."""
    import contextlib
    import io

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main([str(a) for a in args])
    return code, out.getvalue().splitlines(), err.getvalue().splitlines()


def need(*types):
    missing = [t for t in types if t not in catalog.entries()]
    if missing:
        pytest.skip(f"block type(s) {', '.join(missing)} not in the catalog yet")


# ---- every first-generation type ------------------------------------------------------------
# type: (its v1 values, the v2 blocks expected: name -> a subset of the body); every signal input
# gets a Constant, so that the result is a complete network that loads
TYPES = {
    "ControllableFrictionClutch": (
        {"peak_normal_force": "4 kN", "effective_radius": "0.12 m",
         "number_of_friction_surfaces": 6,
         "kinetic_friction_coefficient_table": [[0, 0.4], [50, 0.3]],
         "static_friction_peak_factor": 1.5,
         "engagement_threshold_for_normalized_pressure": 0.05},
        {"x": {"type": "DiskFrictionClutch", "engagement_piston_area": 0.001,
               "number_of_friction_surfaces": 6,
               "effective_torque_radius": "0.12 m",
               "friction_model": "table_lookup_kinetic_friction_coefficient",
               "kinetic_friction_coefficient_relative_velocity_vector": [0, 50],
               "kinetic_friction_coefficient_vector": [0.4, 0.3],
               "static_friction_coefficient": 0.6,
               # Fmax/A = 4000/0.001 = 4e6 Pa per unit of normalised pressure
               "engagement_threshold_pressure": 200000},
         "x_P_signal": {"type": "Gain", "gain": 4000000, "unit": "Pa"}}),
    "FundamentalFrictionClutch": (
        {"clutch_velocity_tolerance": 0.01},
        {"x": {"type": "FundamentalFrictionClutch", "clutch_velocity_tolerance": 0.01},
         "x_tK_signal": {"type": "Gain", "gain": 1, "unit": "N*m"},
         "x_t_plus_signal": {"type": "Gain", "unit": "N*m"},
         "x_t_minus_signal": {"type": "Gain", "unit": "N*m"}}),
    "TorqueConverter": (
        {"speed_ratio_vector": [0, 0.5, 0.9], "torque_ratio_vector": [2.2, 1.5, 1],
         "capacity_factor_vector": [10, 11, 15]},
        {"x": {"type": "TorqueConverter", "torque_ratio_vector": [2.2, 1.5, 1]}}),
    "TorsionalSpringDamper": (
        {"spring_stiffness": 500, "damping_coefficient": 2, "initial_deformation": 0.1},
        {"x": {"type": "TorsionalSpringDamper", "restoring_spring_stiffness": 500,
               "viscous_friction_coefficient": 2,
               # the first-generation default unit is rad, the second-generation deg
               "initial_deformation": "0.1 rad"}}),
    "DieselEngine": (
        {"maximum_power": 90, "speed_at_maximum_power": 3800, "maximum_speed": 5000},
        {"x": {"type": "GenericEngine", "engine_type": "diesel",
               "maximum_power": "90 kW", "speed_at_maximum_power": 3800},
         "x_reference": {"type": "MechanicalRotationalReference"}}),
    "GasolineEngine": (
        {"maximum_power": "120000 W"},
        {"x": {"type": "GenericEngine", "engine_type": "spark_ignition",
               "maximum_power": "120000 W"},
         "x_reference": {"type": "MechanicalRotationalReference"}}),
    "Tire": (
        {"rated_vertical_load": 4000, "tire_radius": 0.31},
        {"x": {"type": "TireMagicFormula", "rated_vertical_load": 4000, "rolling_radius": 0.31},
         "x_N_signal": {"type": "Gain", "gain": 1, "unit": "N"}}),
    "LongitudinalVehicleDynamics": (
        {"mass": 1500, "frontal_area": 2.2},
        {"x": {"type": "VehicleBody", "mass": 1500, "frontal_area": 2.2},
         "x_W_signal": {"type": "Gain", "unit": "m/s"},
         "x_beta_signal": {"type": "Gain", "unit": "rad"}}),
    "Housing": ({}, {"x": {"type": "MechanicalRotationalReference"}}),
    "HardStop": (
        {"upper_bound": 0.5, "lower_bound": -0.2, "contact_stiffness": 1e5},
        {"x": {"type": "RotationalHardStop", "upper_bound": 0.5, "lower_bound": -0.2,
               "contact_stiffness": 1e5}}),
    "Inertia": ({"inertia": 3}, {"x": {"type": "Inertia", "inertia": 3}}),
    "IdealTorqueSensor": ({}, {"x": {"type": "IdealTorqueSensor"}}),
    "TorqueActuator": ({}, {"x": {"type": "IdealTorqueSource"},
                            "x_reference": {"type": "MechanicalRotationalReference"},
                            "x_S_signal": {"type": "Gain", "gain": 1, "unit": "N*m"}}),
    "MotionActuator": ({}, {"x": {"type": "IdealAngularVelocitySource"},
                            "x_reference": {"type": "MechanicalRotationalReference"},
                            "x_S_signal": {"type": "Gain", "gain": 1, "unit": "rad/s"}}),
    "MotionSensor": ({}, {"x": {"type": "IdealRotationalMotionSensor"},
                          "x_reference": {"type": "MechanicalRotationalReference"}}),
    "SimpleGear": ({"follower_to_base_teeth_ratio": 5},
                   {"x": {"type": "SimpleGear", "follower_to_base_teeth_ratio": 5}}),
    "PlanetaryGear": ({}, {"x": {"type": "PlanetaryGear"}}),
    "RingPlanet": ({}, {"x": {"type": "RingPlanet"}}),
    "Differential": ({}, {"x": {"type": "Differential"}}),
    "WormGear": ({}, {"x": {"type": "WormGear"}}),
}


def test_the_table_covers_every_first_generation_type_of_the_vocabulary():
    structural = {"DrivelineEnvironment", "SharedEnvironment", "InitialCondition",
                  "RotationalCoupling", "VariableRatioGear"}
    assert set(TYPES) | structural == set(update.V1_TYPES)


@pytest.mark.parametrize("v1_type", sorted(TYPES))
def test_each_first_generation_type_converts_and_loads(tmp_path, v1_type):
    values, expected = TYPES[v1_type]
    need(*{body["type"] for body in expected.values()})
    inputs = update.V1_TYPES[v1_type].adapters
    blocks = {"x": {"type": v1_type, **values}}
    blocks.update({f"u{i}": {"type": "Constant", "value": 1} for i, _ in enumerate(inputs)})
    data = v1(blocks, [[f"u{i}.out", f"x.{port}"] for i, port in enumerate(inputs)])
    out, warnings = convert(data)
    assert warnings == []
    assert out["format_version"] == 2
    for name, subset in expected.items():
        body = out["blocks"][name]
        for key, value in subset.items():
            assert body[key] == pytest.approx(value) if isinstance(value, float) else \
                body[key] == value, (name, key, body)
    # the adapters feed the block's ports; references hold the grounded port
    for name, body in out["blocks"].items():
        if body["type"] == "Gain":
            assert any(c[0] == f"{name}.out" and c[1].startswith("x.") for c in out["connections"])
        if name == "x_reference":
            assert any(f"{name}.W" in c for c in out["connections"])
    load_v2(tmp_path, out)  # a valid v2 model


def test_converted_engine_compiles_with_the_housing_grounded(tmp_path):
    need("GenericEngine")
    data = v1({"engine": {"type": "GasolineEngine", "maximum_power": 100},
               "throttle": {"type": "Constant", "value": 0.5},
               "flywheel": {"type": "Inertia", "inertia": 0.5}},
              [["throttle.out", "engine.T"], ["engine.F", "flywheel.I"]])
    out, _ = convert(data)
    # the throttle is normalised in both generations: no adapter
    assert ["throttle.out", "engine.T"] in out["connections"]
    assert not any(b["type"] == "Gain" for b in out["blocks"].values())
    load_v2(tmp_path, out).compile()


def test_converted_tire_and_vehicle_compile(tmp_path):
    need("TireMagicFormula", "VehicleBody")
    data = v1({"tire": {"type": "Tire", "relaxation_length_at_rated_load": 0.3},
               "car": {"type": "LongitudinalVehicleDynamics", "mass": 1000},
               "axle": {"type": "Inertia", "inertia": 1},
               "load": {"type": "Gain", "gain": 4}},
              [["axle.I", "tire.A"], ["tire.H", "car.H"], ["car.NF", "load.in"],
               ["load.out", "tire.N"]])
    out, warnings = convert(data)
    assert warnings == ["old.yaml: warning: block 'tire' (Tire): parameter "
                        "'relaxation_length_at_rated_load' has no second-generation counterpart "
                        "and is dropped"] + [
        f"old.yaml: warning: block 'car': signal input {port!r} is not connected; it reads 0 as "
        f"in the first generation (a Constant 0 {unit} is added)"
        for port, unit in (("W", "m/s"), ("beta", "rad"))]
    assert out["blocks"]["car_W_zero"] == {"type": "Constant", "value": 0, "unit": "m/s"}
    assert ["car_W_zero.out", "car.W"] in out["connections"]
    assert ["load.out", "tire_N_signal.in"] in out["connections"]
    assert ["tire_N_signal.out", "tire.N"] in out["connections"]
    load_v2(tmp_path, out).compile()


def test_gear_parameters_are_checked_against_the_equivalent_block():
    with pytest.raises(ModelError, match="unknown parameter 'teeth_ratio'.*did you mean "
                                         "follower_to_base_teeth_ratio"):
        convert(v1({"g": {"type": "SimpleGear", "teeth_ratio": 2}}))


# ---- the clutch model: converted == written directly -----------------------------------------
CLUTCH_V1 = v1(
    {"env": {"type": "DrivelineEnvironment"},
     "torque": {"type": "Constant", "value": 50},
     "actuator": {"type": "TorqueActuator"},
     "flywheel": {"type": "Inertia", "inertia": 0.2},
     "start": {"type": "InitialCondition", "initial_velocity": 100},
     "pressure": {"type": "Step", "step_time": 0.1, "initial_value": 0, "final_value": 1},
     "clutch": {"type": "ControllableFrictionClutch", "number_of_friction_surfaces": 2,
                "effective_radius": 100, "peak_normal_force": 2000,
                "kinetic_friction_coefficient_table": [[0, 0.3], [100, 0.3]],
                "static_friction_peak_factor": 1.2,
                "engagement_threshold_for_normalized_pressure": 0.01},
     "load": {"type": "Inertia", "inertia": 0.5}},
    [["env.D", "flywheel.I"], ["torque.out", "actuator.S"],
     ["actuator.F", "flywheel.I", "start.I", "clutch.B"], ["pressure.out", "clutch.P"],
     ["clutch.F", "load.I"]],
    simulation={"stop_time": 0.5, "output_interval": 0.005})

CLUTCH_V2 = """\
format_version: 2
blocks:
  torque: {type: Constant, value: 50, unit: "N*m"}
  actuator: {type: IdealTorqueSource}
  ground: {type: MechanicalRotationalReference}
  flywheel: {type: Inertia, inertia: 0.2, initial_velocity: 100}
  pressure: {type: Step, step_time: 0.1, initial_value: 0, final_value: 2e6, unit: Pa}
  clutch:
    type: DiskFrictionClutch
    number_of_friction_surfaces: 2
    effective_torque_radius: 100 mm
    engagement_piston_area: 0.001
    kinetic_friction_coefficient: 0.3
    static_friction_coefficient: 0.36
    engagement_threshold_pressure: 2e4
  load: {type: Inertia, inertia: 0.5}
connections:
  - [torque.out, actuator.S]
  - [actuator.R, flywheel.I, clutch.B]
  - [actuator.C, ground.W]
  - [pressure.out, clutch.P]
  - [clutch.F, load.I]
simulation: {stop_time: 0.5, output_interval: 0.005}
"""


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_converted_clutch_model_matches_the_same_model_written_in_v2(tmp_path, solver,
                                                                     record_property):
    out, warnings = convert(CLUTCH_V1)
    assert warnings == []
    assert out["blocks"]["clutch_P_signal"] == {"type": "Gain", "gain": 2000000, "unit": "Pa"}
    converted = load_v2(tmp_path, out)
    direct_path = tmp_path / "direct.yaml"
    direct_path.write_text(CLUTCH_V2, encoding="utf-8")
    direct = dt.load(direct_path)
    settings = dict(solver=solver, fixed_step=1e-4) if solver == "fixed" else {}
    a = converted.simulate(**settings)
    b = direct.simulate(**settings)
    # the same equations (the Gain only scales the signal): the same rows and trajectories,
    # up to the solver's rounding (the lock event is found to ~1e-9 s in both)
    assert a.time.shape == b.time.shape and np.allclose(a.time, b.time, rtol=0, atol=1e-7)
    for name in ("flywheel.w", "load.w", "clutch.t", "clutch.mode"):
        assert np.allclose(a[name], b[name], rtol=1e-6, atol=1e-6), name
    record_property("max_velocity_difference",
                    float(np.max(np.abs(a["flywheel.w"] - b["flywheel.w"]))))
    # independent truth: slipping torque N*mu*r*Fmax*(u - u_th) = 2*0.3*0.1*2000*0.99
    tau = 118.8
    slipping = (a.time > 0.11) & (a["clutch.mode"] != 0)
    assert slipping.any()
    assert np.allclose(a["clutch.t"][slipping], tau, rtol=1e-6)
    # lock when the slip closes: flywheel 100 + 250*0.1 = 125 rad/s at engagement, then
    # flywheel decelerates at (50 - tau)/0.2, load accelerates at tau/0.5
    # (it locks when the slip enters the clutch velocity tolerance band, 1e-3 rad/s)
    t_lock = 0.1 + (125.0 - 1e-3) / ((tau - 50) / 0.2 + tau / 0.5)
    locked = a.time[a["clutch.mode"] == 0]
    assert locked[0] == pytest.approx(t_lock, abs=2e-3 if solver == "fixed" else 1e-6)
    record_property("lock_time_error", float(abs(locked[0] - t_lock)))
    # locked: both turn as one, driven by 50 N*m
    end = a["flywheel.w"][-1]
    assert end == pytest.approx(a["load.w"][-1], abs=1e-6)
    w_lock = 125.0 - (tau - 50) / 0.2 * (t_lock - 0.1)
    assert end == pytest.approx(w_lock + 50 / 0.7 * (0.5 - t_lock), rel=1e-3)


def test_driveline_environment_becomes_the_simulation_section():
    data = v1({"env": {"type": "DrivelineEnvironment", "simulation_mode": "fixed_step",
                       "fixed_step_size": "2 ms"},
               "j": {"type": "Inertia"}}, [["env.D", "j.I"]],
              simulation={"stop_time": 3})
    out, _ = convert(data)
    assert "env" not in out["blocks"]
    assert out["simulation"] == {"stop_time": 3, "solver": "fixed", "fixed_step": 0.002}
    assert "connections" not in out  # the only connection led to the environment
    conflicting = dict(data, simulation={"solver": "variable"})
    with pytest.raises(ModelError, match="simulation: solver is 'variable' but the Driveline "
                                         "Environment sets 'fixed'"):
        convert(conflicting)


def test_shared_environment_disappears():
    out, warnings = convert(v1({"a": {"type": "DrivelineEnvironment"},
                                "s": {"type": "SharedEnvironment"},
                                "j": {"type": "Inertia"}},
                               [["a.D", "s.D", "j.I"]]))
    assert set(out["blocks"]) == {"j"} and warnings == []


# ---- Initial Condition and Rotational Coupling -----------------------------------------------
def test_initial_condition_sets_the_inertias_of_its_node_only(tmp_path):
    data = v1({"j1": {"type": "Inertia", "inertia": 1}, "j2": {"type": "Inertia", "inertia": 2},
               "j3": {"type": "Inertia", "inertia": 3},
               "ic": {"type": "InitialCondition", "initial_velocity": "600 rpm"},
               "k": {"type": "TorsionalSpringDamper", "spring_stiffness": 10}},
              [["j1.I", "ic.I", "j2.I", "k.B"], ["k.F", "j3.I"]])
    out, _ = convert(data)
    w0 = 600 * 2 * np.pi / 60
    assert out["blocks"]["j1"]["initial_velocity"] == pytest.approx(w0)
    assert out["blocks"]["j2"]["initial_velocity"] == pytest.approx(w0)
    assert "initial_velocity" not in out["blocks"]["j3"]
    result = load_v2(tmp_path, out).simulate(stop_time=0.01)
    assert result["j1.w"][0] == pytest.approx(w0) and result["j3.w"][0] == pytest.approx(0.0)


def test_initial_condition_without_an_inertia_is_an_error():
    data = v1({"ic": {"type": "InitialCondition", "initial_velocity": 5},
               "h": {"type": "Housing"}}, [["ic.I", "h.H"]])
    with pytest.raises(ModelError, match="block 'ic' \\(Initial Condition\\): no Inertia on its "
                                         "node"):
        convert(data)


def test_rotational_coupling_merges_its_two_nodes(tmp_path):
    data = v1({"torque": {"type": "Constant", "value": 6}, "act": {"type": "TorqueActuator"},
               "j1": {"type": "Inertia", "inertia": 1},
               "c1": {"type": "RotationalCoupling"}, "c2": {"type": "RotationalCoupling"},
               "j2": {"type": "Inertia", "inertia": 2}, "j3": {"type": "Inertia", "inertia": 3}},
              [["torque.out", "act.S"], ["act.F", "j1.I", "c1.B"], ["c1.F", "c2.B"],
               ["c2.F", "j2.I"], ["j3.I", "c1.F"]])
    out, _ = convert(data)
    assert "c1" not in out["blocks"] and "c2" not in out["blocks"]
    node = [c for c in out["connections"] if "j1.I" in c]
    assert len(node) == 1 and set(node[0]) == {"act.R", "j1.I", "j2.I", "j3.I"}
    result = load_v2(tmp_path, out).simulate(stop_time=0.5, output_interval=0.1)
    # one body of 6 kg*m^2 driven by 6 N*m: w = t
    assert np.allclose(result["j2.w"], result.time, atol=1e-6)
    assert np.allclose(result["j3.w"], result.time, atol=1e-6)


# ---- dropped parameters, errors ---------------------------------------------------------------
def test_parameters_without_counterpart_warn_naming_block_and_parameter():
    data = v1({"env": {"type": "DrivelineEnvironment", "default_clutch_velocity_tolerance": 0.01,
                       "DefaultUseAutoClutchVelocityTolerance": True},
               "c": {"type": "FundamentalFrictionClutch", "UseAutomaticVelocityTolerance": True,
                     "use_default_clutch_velocity_tolerance_from_the_driveline_environment_block":
                         False, "clutch_velocity_tolerance": 0.002},
               "t": {"type": "Tire", "sigma_k": 0.4}})
    out, warnings = convert(data)
    warnings = [w for w in warnings if "is not connected" not in w]  # c's and t's inputs
    assert out["blocks"]["c"] == {"type": "FundamentalFrictionClutch",
                                  "clutch_velocity_tolerance": 0.002}
    expected = [
        ("env", "Driveline Environment", "default_clutch_velocity_tolerance"),
        ("env", "Driveline Environment",
         "use_automatic_clutch_velocity_tolerance_for_variable_step_solvers"),
        ("c", "Fundamental Friction Clutch",
         "use_automatic_clutch_velocity_tolerance_for_variable_step_solvers"),
        ("c", "Fundamental Friction Clutch",
         "use_default_clutch_velocity_tolerance_from_the_driveline_environment_block"),
        ("t", "Tire", "relaxation_length_at_rated_load")]
    assert warnings == [f"old.yaml: warning: block {b!r} ({title}): parameter {p!r} has no "
                        "second-generation counterpart and is dropped" for b, title, p in expected]


def test_variable_ratio_gear_has_no_equivalent():
    with pytest.raises(ModelError) as caught:
        convert(v1({"vrg": {"type": "VariableRatioGear"}, "j": {"type": "Inertia"}},
                   [["vrg.B", "j.I"]]))
    assert caught.value.problems == [
        "old.yaml: block 'vrg': Variable Ratio Gear (VariableRatioGear) has no second-generation "
        "equivalent or replacement; replace it by hand, e.g. with a VariableRatioTransmission "
        "block, then convert again"]


@pytest.mark.parametrize("blocks, connections, parts", [
    ({"c": {"type": "ControlableFrictionClutch"}}, [],
     ["block 'c'", "unknown first-generation block type 'ControlableFrictionClutch'",
      "did you mean ControllableFrictionClutch"]),
    ({"c": {"type": "ControllableFrictionClutch", "peak_force": 10}}, [],
     ["block 'c' (Controllable Friction Clutch): unknown parameter 'peak_force'",
      "did you mean peak_normal_force"]),
    ({"c": {"type": "ControllableFrictionClutch", "peak_normal_force": "10 m"}}, [],
     ["block 'c', parameter 'peak_normal_force'", "unit 'm'"]),
    ({"c": {"type": "ControllableFrictionClutch",
            "kinetic_friction_coefficient_table": [[0, 0.3], [0, 0.2]]}}, [],
     ["parameter 'kinetic_friction_coefficient_table'", "strictly increasing"]),
    ({"e": {"type": "DrivelineEnvironment", "simulation_mode": "fixed"}}, [],
     ["parameter 'simulation_mode'", "'fixed' is not valid", "variable_step, fixed_step"]),
    ({"j": {"type": "Inertia"}, "a": {"type": "TorqueActuator"}}, [["a.B", "j.I"]],
     ["block 'a' (Torque Actuator) has no port 'B'", "ports: F, S"]),
    ({"j": {"type": "Inertia"}}, [["jj.I", "j.I"]], ["no block 'jj'", "did you mean j"]),
    ({"g": {"type": "other.Gear"}}, [],
     ["library 'other'", "--library OLD_LIB.yaml=NEW_LIB.yaml"]),
])
def test_problems_name_block_parameter_and_valid_choices(blocks, connections, parts):
    with pytest.raises(ModelError) as caught:
        convert(v1(blocks, connections))
    assert len(caught.value.problems) == 1
    for part in parts:
        assert part in caught.value.problems[0], caught.value.problems


def test_file_problems_name_the_file_and_line(tmp_path):
    old = tmp_path / "old.yaml"
    old.write_text("format_version: 1\nblocks:\n  j: {type: Inertia}\n"
                   "  c:\n    type: FundamentalFrictionClutch\n    tolerance: 3\n"
                   "  v: {type: VariableRatioGear}\n", encoding="utf-8")
    with pytest.raises(ModelError) as caught:
        update.update_file(old, tmp_path / "new.yaml")
    assert caught.value.problems[0].startswith(f"{old}, line 6: block 'c' (Fundamental Friction "
                                               "Clutch): unknown parameter 'tolerance'")
    assert caught.value.problems[1].startswith(f"{old}, line 7: block 'v'")
    old.write_text("format_version: 1\nblocks:\n  j: {type: Inertia,,}\n", encoding="utf-8")
    with pytest.raises(ModelError, match=r"old.yaml, line 3, column \d+: YAML syntax error"):
        update.update_file(old, tmp_path / "new.yaml")
    assert not (tmp_path / "new.yaml").exists()


def test_a_second_generation_file_is_not_converted():
    with pytest.raises(ModelError, match="format_version 2: 'drivetrain update' converts "
                                         "format_version 1 files .it is already"):
        convert({"format_version": 2, "blocks": {}})


# ---- files, libraries, the command line ---------------------------------------------------
def test_example_clutch_model_converts_to_a_file_with_a_header(tmp_path):
    new = tmp_path / "drive_clutch_v2.yaml"
    code, out, err = run_cli("update", EXAMPLES / "drive_clutch.yaml", "-o", new)
    assert (code, err) == (0, [])
    assert out == [f"{EXAMPLES / 'drive_clutch.yaml'}: first-generation model converted to {new}"]
    text = new.read_text(encoding="utf-8")
    assert text.startswith("# Converted by 'drivetrain update'")
    assert "first-generation (format_version 1) model drive_clutch.yaml" in text.splitlines()[0]
    model = dt.load(new)
    result = model.simulate(stop_time=0.6, output_interval=0.01)
    # before engagement the actuator's 50 N*m spins the 0.2 kg*m^2 flywheel up from 100 rad/s
    before = result.time <= 0.5
    assert np.allclose(result["flywheel.w"][before], 100 + 250 * result.time[before], rtol=1e-6)
    # after it the sensor reads the clutch's kinetic torque 2*0.3*0.1 m*2000 N*(1 - 0.01)
    assert result["sensor.T"][result.time > 0.52][0] == pytest.approx(118.8, rel=1e-6)
    assert not list(tmp_path.glob(".*.tmp"))  # written atomically, nothing left behind


def test_library_and_a_model_linked_to_it(tmp_path):
    lib = tmp_path / "drive_efficiency_v2.yaml"
    code, out, err = run_cli("update", EXAMPLES / "drive_efficiency.yaml", "-o", lib)
    assert (code, err) == (0, []), err
    library = yaml.safe_load(lib.read_text(encoding="utf-8"))
    assert library["format_version"] == 2 and library["library"] == "drive_efficiency"
    gear = library["subsystems"]["LossyGear"]
    # the coupling at the port B is gone: B is the inertia's node
    assert gear["ports"] == {"B": "wheel.I", "F": "gear.F"}
    assert gear["connections"] == [["wheel.I", "gear.B"]]

    new = tmp_path / "lossy_v2.yaml"
    code, out, err = run_cli("update", EXAMPLES / "drive_sgear_lossy.yaml", "-o", new)
    assert code == 1 and len(err) == 1 and "drive_efficiency" in err[0] and "--library" in err[0]
    assert not new.exists()
    code, out, err = run_cli("update", EXAMPLES / "drive_sgear_lossy.yaml", "-o", new,
                             "--library", f"{EXAMPLES / 'drive_efficiency.yaml'}={lib}")
    assert (code, err) == (0, []), err
    data = yaml.safe_load(new.read_text(encoding="utf-8"))
    assert data["blocks"]["gearbox"] == {"type": "drive_efficiency_LossyGear"}
    assert data["subsystems"]["drive_efficiency_LossyGear"] == gear
    assert data["simulation"]["solver"] == "fixed"
    result = dt.load(new).simulate(stop_time=0.2)
    # motor+wheel 0.06 kg*m^2 at 4x the load's speed, efficiency 0.9 forward, load 1 kg*m^2:
    # a_load = 10 / (0.06*4 + 1/(4*0.9))
    a = 10 / (0.06 * 4 + 1 / 3.6)
    assert result["load.w"][-1] == pytest.approx(a * 0.2, rel=2e-3)


def test_linked_library_mismatch_is_reported(tmp_path):
    lib = tmp_path / "lib_v2.yaml"
    assert run_cli("update", EXAMPLES / "drive_efficiency.yaml", "-o", lib)[0] == 0
    other = tmp_path / "other.yaml"
    other.write_text("format_version: 1\nlibrary: other\nsubsystems:\n  S:\n    blocks: "
                     "{j: {type: Inertia}}\n    ports: {I: j.I}\n", encoding="utf-8")
    code, _, err = run_cli("update", EXAMPLES / "drive_sgear_lossy.yaml", "-o",
                           tmp_path / "x.yaml", "--library", f"{other}={lib}")
    assert code == 1 and len(err) == 1
    assert "holds library 'drive_efficiency'" in err[0] and "library 'other'" in err[0]


def test_failed_conversion_leaves_an_existing_output_alone(tmp_path):
    old = tmp_path / "old.yaml"
    old.write_text("format_version: 1\nblocks: {v: {type: VariableRatioGear}}\n",
                   encoding="utf-8")
    new = tmp_path / "new.yaml"
    new.write_text("keep me\n", encoding="utf-8")
    code, out, err = run_cli("update", old, "-o", new)
    assert code == 1 and out == [] and len(err) == 1
    assert "VariableRatioTransmission" in err[0]
    assert new.read_text(encoding="utf-8") == "keep me\n"


def test_warnings_go_to_stderr_one_line_each(tmp_path):
    old = tmp_path / "old.yaml"
    old.write_text("format_version: 1\nblocks:\n  j: {type: Inertia}\n"
                   "  env:\n    type: DrivelineEnvironment\n"
                   "    DefaultClutchVelocityTolerance: 0.1\n"
                   "  a: {type: TorqueActuator}\n"
                   "connections: [[env.D, j.I, a.F]]\n", encoding="utf-8")
    code, out, err = run_cli("update", old, "-o", tmp_path / "new.yaml")
    assert code == 0
    assert err == [f"{old}, line 6: warning: block 'env' (Driveline Environment): parameter "
                   "'default_clutch_velocity_tolerance' has no second-generation counterpart and "
                   "is dropped",
                   f"{old}, line 7: warning: block 'a': signal input 'S' is not connected; it "
                   "reads 0 as in the first generation (a Constant 0 N*m is added)"]
    assert out[0].endswith("(2 warnings)")


@pytest.mark.parametrize("args, part", [
    (["update", "OLD"], "-o/--output"),
    (["update", "OLD", "-o", "OLD"], "same file as an input"),
    (["update", "OLD", "-o", "new.yaml", "--library", "lib.yaml"],
     "write --library OLD_LIB.yaml=NEW_LIB.yaml"),
])
def test_usage_errors_exit_2(tmp_path, args, part):
    old = tmp_path / "old.yaml"
    old.write_text("format_version: 1\nblocks: {j: {type: Inertia}}\n", encoding="utf-8")
    code, out, err = run_cli(*[old if a == "OLD" else tmp_path / a if a.endswith(".yaml")
                               else a for a in args])
    assert code == 2
    assert any(part in line for line in err), err


def test_missing_input_is_a_model_error_without_traceback(tmp_path):
    done = subprocess.run([sys.executable, "-m", "drivetrain.cli", "update",
                           str(tmp_path / "nothing.yaml"), "-o", str(tmp_path / "new.yaml")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 1
    assert done.stderr.splitlines() == [f"{tmp_path / 'nothing.yaml'}: no such file"]


def test_a_library_port_on_a_normalised_input_gets_the_adapter_inside(tmp_path):
    library = {"format_version": 1, "library": "packs", "subsystems": {"ClutchPack": {
        "blocks": {"c": {"type": "ControllableFrictionClutch", "peak_normal_force": 500},
                   "j": {"type": "Inertia", "inertia": 0.1}},
        "connections": [["c.F", "j.I"]],
        "ports": {"B": "c.B", "F": "j.I", "P": "c.P"}}}}
    converted, warnings = update.convert_library(library, "lib.yaml")
    assert warnings == []
    pack = converted["subsystems"]["ClutchPack"]
    assert pack["ports"] == {"B": "c.B", "F": "j.I", "P": "c_P_signal.in"}
    assert pack["blocks"]["c_P_signal"] == {"type": "Gain", "gain": 500000, "unit": "Pa"}
    assert ["c_P_signal.out", "c.P"] in pack["connections"]
    model = v1({"act": {"type": "TorqueActuator"}, "t": {"type": "Constant", "value": 1},
                "j": {"type": "Inertia"}, "pack": {"type": "packs.ClutchPack"},
                "p": {"type": "Constant", "value": 1}},
               [["t.out", "act.S"], ["act.F", "j.I", "pack.B"], ["p.out", "pack.P"]])
    out, _ = convert(model, libraries={"packs": converted["subsystems"]})
    assert out["subsystems"] == {"packs_ClutchPack": pack}
    load_v2(tmp_path, out).compile()


def test_two_initial_conditions_that_disagree_are_an_error():
    data = v1({"j": {"type": "Inertia"}, "a": {"type": "InitialCondition", "initial_velocity": 1},
               "b": {"type": "InitialCondition", "initial_velocity": 2}},
              [["j.I", "a.I"], ["b.I", "j.I"]])
    with pytest.raises(ModelError, match="block 'b' \\(Initial Condition\\): sets inertia 'j' to "
                                         "2 rad/s, another Initial Condition to 1 rad/s"):
        convert(data)


def test_a_value_the_second_generation_block_refuses_is_reported_before_writing(tmp_path):
    need("GenericEngine")
    old = tmp_path / "old.yaml"
    old.write_text("format_version: 1\nblocks:\n  e: {type: DieselEngine, maximum_power: -5}\n"
                   "  j: {type: Inertia}\nconnections: [[e.F, j.I]]\n", encoding="utf-8")
    new = tmp_path / "new.yaml"
    code, out, err = run_cli("update", old, "-o", new)
    assert code == 1 and out == [] and len(err) == 1, err  # (warnings only on success)
    assert err[0].startswith(f"{new} (converted from {old}): ")
    assert "maximum_power" in err[0] and "greater than zero" in err[0] and "-5 kW" in err[0]
    assert not new.exists()


# ---- Transmission Templates ----------------------------------------------------------------
def crcr_model(selected, **gearbox):
    """A first-generation model: 100 N*m on the input of a ThreeSpeedCRCR template, a 2 kg*m^2
    vehicle inertia on its output, one of its three elements applied (normalised pressure 1)."""
    blocks = {"drive": {"type": "Constant", "value": 100}, "engine": {"type": "TorqueActuator"},
              "gearbox": {"type": "TransmissionTemplates.ThreeSpeedCRCR", **gearbox},
              "vehicle": {"type": "Inertia", "inertia": 2}}
    connections = [["drive.out", "engine.S"], ["engine.F", "gearbox.B"],
                   ["gearbox.F", "vehicle.I"]]
    for element in ("first", "second", "third"):
        blocks[element] = {"type": "Constant", "value": 1 if element == selected else 0}
        connections.append([f"{element}.out", f"gearbox.{element}"])
    return v1(blocks, connections, simulation={"stop_time": 1})


def test_transmission_templates_are_a_library_the_conversion_knows():
    out, warnings = convert(crcr_model("first"))
    assert warnings == []
    assert out["blocks"]["gearbox"] == {"type": "TransmissionTemplates_ThreeSpeedCRCR"}
    sub = out["subsystems"]["TransmissionTemplates_ThreeSpeedCRCR"]
    types = {name: body["type"] for name, body in sub["blocks"].items()}
    # unmasked: the template's own blocks, each replaced by its second-generation counterpart
    assert types["set1"] == types["set2"] == "PlanetaryGear"
    assert types["brake_1"] == types["brake_2"] == types["direct"] == "DiskFrictionClutch"
    assert types["housing"] == "MechanicalRotationalReference"
    assert set(sub["ports"]) == {"B", "F", "first", "second", "third"}
    # the normalised pressures reach the clutches through the Fmax/A gains inside
    assert sub["ports"]["second"] == "brake_2_P_signal.in"
    assert sub["blocks"]["brake_2_P_signal"] == {"type": "Gain", "gain": 4e6, "unit": "Pa"}


@pytest.mark.parametrize("solver", ["variable", "fixed"])
@pytest.mark.parametrize("selected, ratio", [("first", 3.5), ("second", 1 + 2.5 - 2.5 ** 2 / 3.5),
                                             ("third", 1.0)])
def test_converted_template_shifts_to_the_ratio_of_the_applied_element(tmp_path, solver,
                                                                       selected, ratio):
    out, _ = convert(crcr_model(selected))
    result = load_v2(tmp_path, out).simulate(solver=solver, log="all")
    w_in, w_out = result["gearbox.input.w"], result["vehicle.w"]
    assert w_in[-1] / w_out[-1] == pytest.approx(ratio, rel=1e-9)
    if selected == "first":
        # rigid in first gear: 100 N*m t / J_eff, J_eff referred to the input (ring 1 and
        # carrier 2 held, sun 2 at -2.5 times the output): 0.01 + 2.02/3.5^2 + 0.005 (2.5/3.5)^2
        j_eff = 0.01 + 2.02 / 3.5 ** 2 + 0.005 * (2.5 / 3.5) ** 2
        assert w_in[-1] == pytest.approx(100 / j_eff, rel=1e-6)
    assert result.energy_balance()["relative_closure"] < (1e-6 if solver == "variable" else 2e-3)


def test_a_template_block_sets_inner_parameters_in_a_subsystem_of_its_own(tmp_path):
    out, _ = convert(crcr_model("first", **{"set1.ring_to_sun_teeth_ratio": 3}))
    assert out["blocks"]["gearbox"] == {"type": "TransmissionTemplates_ThreeSpeedCRCR_gearbox"}
    sub = out["subsystems"]["TransmissionTemplates_ThreeSpeedCRCR_gearbox"]
    assert sub["blocks"]["set1"]["ring_to_sun_teeth_ratio"] == 3
    result = load_v2(tmp_path, out).simulate(log="all")
    assert result["gearbox.input.w"][-1] / result["vehicle.w"][-1] == pytest.approx(4.0)


@pytest.mark.parametrize("gearbox, parts", [
    ({"type": "TransmissionTemplates.ThreeSpeedCRRC"},
     ["no template 'ThreeSpeedCRRC'", "ThreeSpeedCRCR", "TwoSpeedPlanetary"]),
    ({"type": "TransmissionTemplates.ThreeSpeedCRCR", "set9.ring_to_sun_teeth_ratio": 3},
     ["'set9.ring_to_sun_teeth_ratio'", "inner blocks: input, output", "set1"]),
    ({"type": "TransmissionTemplates.ThreeSpeedCRCR", "brake_1.peak_normal_force": "4 kg"},
     ["block 'gearbox'", "brake_1", "peak_normal_force"]),
])
def test_template_problems_name_the_block_and_what_is_valid(gearbox, parts):
    data = crcr_model("first")
    data["blocks"]["gearbox"] = gearbox
    with pytest.raises(update.UpdateError) as caught:
        convert(data)
    text = "\n".join(caught.value.problems)
    for part in parts:
        assert part in text, text


def test_two_speed_template_low_and_high(tmp_path):
    blocks = {"drive": {"type": "Constant", "value": 20}, "engine": {"type": "TorqueActuator"},
              "box": {"type": "TransmissionTemplates.TwoSpeedPlanetary"},
              "load": {"type": "Inertia", "inertia": 1},
              "low": {"type": "Constant", "value": 1}, "high": {"type": "Constant", "value": 0}}
    connections = [["drive.out", "engine.S"], ["engine.F", "box.B"], ["box.F", "load.I"],
                   ["low.out", "box.low"], ["high.out", "box.high"]]
    model = load_v2(tmp_path, convert(v1(blocks, connections,
                                         simulation={"stop_time": 0.5}))[0])
    result = model.simulate(log="all")
    assert result["box.input.w"][-1] / result["load.w"][-1] == pytest.approx(1.5, rel=1e-9)
    model.set("low.value", 0)
    model.set("high.value", 1)
    result = model.simulate(log="all")
    assert result["box.input.w"][-1] / result["load.w"][-1] == pytest.approx(1.0, rel=1e-9)


# ---- how the file is written -------------------------------------------------------------------
def test_a_new_file_gets_the_mode_of_the_umask_and_an_existing_one_keeps_its_mode(tmp_path):
    import os
    import stat

    new = tmp_path / "new.yaml"
    old_umask = os.umask(0o027)
    try:
        assert run_cli("update", EXAMPLES / "drive_clutch.yaml", "-o", new)[0] == 0
    finally:
        os.umask(old_umask)
    assert stat.S_IMODE(new.stat().st_mode) == 0o640
    new.chmod(0o604)
    assert run_cli("update", EXAMPLES / "drive_clutch.yaml", "-o", new)[0] == 0
    assert stat.S_IMODE(new.stat().st_mode) == 0o604


def test_writing_through_a_symlink_keeps_the_link_and_writes_its_target(tmp_path):
    target = tmp_path / "models" / "clutch_v2.yaml"
    target.parent.mkdir()
    target.write_text("old\n", encoding="utf-8")
    link = tmp_path / "link.yaml"
    link.symlink_to(target)
    code, _, err = run_cli("update", EXAMPLES / "drive_clutch.yaml", "-o", link)
    assert (code, err) == (0, [])
    assert link.is_symlink() and link.resolve() == target.resolve()
    assert target.read_text(encoding="utf-8").startswith("# Converted by 'drivetrain update'")
    assert not list(tmp_path.rglob(".*.tmp"))


def test_an_output_that_links_to_the_input_is_refused(tmp_path):
    source = tmp_path / "drive_clutch.yaml"
    source.write_text((EXAMPLES / "drive_clutch.yaml").read_text(encoding="utf-8"))
    link = tmp_path / "out.yaml"
    link.symlink_to(source)
    code, _, err = run_cli("update", source, "-o", link)
    assert code == 1 and len(err) == 1 and "never overwrites its sources" in err[0]
    assert source.read_text(encoding="utf-8").startswith("# First") or \
        "format_version: 1" in source.read_text(encoding="utf-8")


def test_a_template_value_the_gear_refuses_is_reported_before_writing(tmp_path):
    data = crcr_model("first", **{"set1.ring_to_sun_teeth_ratio": 0.5})
    old, new = tmp_path / "old.yaml", tmp_path / "new.yaml"
    old.write_text(yaml.safe_dump(data), encoding="utf-8")
    code, _, err = run_cli("update", old, "-o", new)
    assert code == 1 and not new.exists()
    text = "\n".join(err)
    assert "set1" in text and "ring_to_sun_teeth_ratio" in text and "0.5" in text
