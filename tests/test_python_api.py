"""Python habits of the public API: what the package lists, type hints, printed forms, the
DataFrame indexed by time, events as records, unsetting parameters, pint quantities and
results without round-off noise."""

import dataclasses
import inspect
import math
import pathlib

import numpy as np
import pytest

import drivetrain as dt
from drivetrain.results import SimulationResult, without_round_off

EXAMPLES = pathlib.Path(dt.__file__).parent / "examples"


def decay(inertia=2.0, damping=0.5, w0=10.0):
    """An inertia spinning down through a damper to ground: w = w0 exp(-d t / J)."""
    model = dt.Model("decay")
    model.add("J", "Inertia", inertia=inertia, initial_velocity=w0)
    model.add("d", "RotationalDamper", damping_coefficient=damping)
    model.add("ground", "MechanicalRotationalReference")
    model.connect("J.I", "d.R")
    model.connect("d.C", "ground.W")
    return model


# ---- what the package offers -------------------------------------------------------------
def test_dir_and_all_list_the_public_api():
    public = {"Model", "load", "SimulationResult", "Event", "ModelError", "ParameterError",
              "ConnectionError", "StructureError", "InitializationError", "SimulationError"}
    assert public <= set(dir(dt))
    assert public <= set(dt.__all__)
    for name in dt.__all__:
        assert getattr(dt, name) is not None
    namespace = {}
    exec("from drivetrain import *", namespace)
    assert {"Model", "load"} <= set(namespace)
    assert "importlib" not in dir(dt)


def test_public_methods_carry_type_hints():
    for function in (dt.load, dt.Model.simulate, dt.Model.compile, dt.Model.check,
                     dt.Model.settings, dt.Model.set, dt.Model.add, dt.Model.connect,
                     SimulationResult.quantity, SimulationResult.to_dataframe,
                     SimulationResult.__getitem__, SimulationResult.mode_history):
        signature = inspect.signature(function)
        assert signature.return_annotation is not inspect.Signature.empty, function
    assert dt.Model.simulate.__annotations__["return"] == "SimulationResult"
    assert dt.load.__annotations__["return"] == "Model"


# ---- printed forms ---------------------------------------------------------------------------
def test_short_reprs_and_html():
    model = decay()
    assert repr(model) == "<Model 'decay': 3 blocks, 2 connections>"
    page = model._repr_html_()
    assert "<table>" in page and "RotationalDamper" in page and "J.I, d.R" in page
    block = dt.Model("b").add("clutch", "DiskFrictionClutch", effective_torque_radius="150 mm")
    # the value as the user writes it: in the parameter's default unit
    assert repr(block) == "<DiskFrictionClutch block 'clutch': effective_torque_radius=150 mm>"
    assert "effective_torque_radius" in block._repr_html_() and "<td>set</td>" in \
        block._repr_html_()
    outer = dt.Model("outer")
    outer.add("spinner", model)
    assert repr(outer.blocks["spinner"]) == \
        "<subsystem 'decay' block 'spinner': 3 blocks, ports none>"
    result = model.simulate(stop_time=1.0, output_interval=0.1)
    count = len(result.names)
    assert repr(result) == f"<SimulationResult t = 0 to 1 s, 11 rows, {count} variables, 0 events>"
    table = result._repr_html_()
    assert "J.w" in table and "rad/s" in table and f"{10 * math.exp(-0.25):.6g}" in table


# ---- the DataFrame ---------------------------------------------------------------------------
def test_dataframe_is_indexed_by_time():
    result = decay().simulate(stop_time=1.0, output_interval=0.25)
    frame = result.to_dataframe()
    assert frame.index.name == "time" and "time" not in frame.columns
    assert np.array_equal(frame.index.to_numpy(), result.time)
    assert list(frame.columns) == result.names
    assert frame.attrs["units"]["J.w"] == "rad/s"
    assert frame.loc[1.0, "J.w"] == pytest.approx(10 * math.exp(-0.25), rel=1e-5)


# ---- events ----------------------------------------------------------------------------------
def test_events_are_readable_records_with_their_cause():
    result = dt.load(str(EXAMPLES / "sdl_simple_clutch.yaml")).simulate()
    start, lock = result.events
    assert (start.time, start.block, start.mode, start.cause) == (0.0, "clutch", "state", "start")
    # the slip 2000 rpm + 100 rad/s^2 * 0.1 s closes at 140 + 60 rad/s^2 once 120 N*m act
    torque = 0.3 * 2 * 0.1 * 0.002 * (1e6 - 100)
    slip = 2000 * math.pi / 30 + 50 / 0.5 * 0.1
    expected = 0.1 + slip / ((torque - 50) / 0.5 + torque / 2)
    assert lock.time == pytest.approx(expected, abs=1e-5)
    assert (lock.before, lock.after, lock.cause) == ("reverse", "locked", "zero crossing")
    assert lock.change == "state reverse -> locked"
    assert str(lock) == f"t = {lock.time:.6g} s: clutch state reverse -> locked (zero crossing)"
    with pytest.raises(dataclasses.FrozenInstanceError):
        lock.time = 0.0
    assert isinstance(lock, dt.Event)


def test_a_break_away_at_a_step_names_the_step():
    model = dt.Model("breakaway")
    model.add("step", "Step", step_time=0.5, initial_value=0, final_value=100, unit="N*m")
    model.add("drive", "IdealTorqueSource")
    model.add("J", "Inertia", inertia=1)
    model.add("clutch", "DiskFrictionClutch")
    model.add("p", "Constant", value=1e5, unit="Pa")
    model.add("ground", "MechanicalRotationalReference")
    model.connect("step.out", "drive.S")
    model.connect("drive.C", "ground.W", "clutch.B")
    model.connect("drive.R", "J.I", "clutch.F")
    model.connect("p.out", "clutch.P")
    events = model.simulate(stop_time=1.0).events
    assert [(e.time, e.change, e.cause) for e in events] == [
        (0.0, "state initial unlocked -> locked", "start"),
        (0.5, "state locked -> forward", "time event of step")]


# ---- unsetting a parameter -------------------------------------------------------------------
def test_set_none_restores_the_default_and_lets_an_option_hide_the_parameter():
    model = dt.Model("worm")
    gear = model.add("g", "WormGear", friction_model="constant_efficiency",
                     friction_parametrization="efficiencies", worm_gear_efficiency=0.8)
    model.set("g.friction_model", "no_friction_losses")
    with pytest.raises(dt.ParameterError, match="friction_parametrization.*hidden"):
        gear.finalize()
    model.set("g.friction_parametrization", None)
    with pytest.raises(dt.ParameterError, match="worm_gear_efficiency.*hidden"):
        gear.finalize()
    model.set("g.worm_gear_efficiency", None)
    gear.finalize()
    assert gear.values["worm_gear_efficiency"] == 0.74 and "worm_gear_efficiency" not in \
        gear.explicit
    model.set("g.friction_model", None)  # a choice: back to its default option
    assert gear.values["friction_model"] == "no_friction_losses"


def test_unset_initial_value_is_a_guess_again():
    model = decay()
    model.add("k", "RotationalSpring")
    model.add("J2", "Inertia", initial_velocity=3.0)
    model.connect("J.I", "k.R")
    model.connect("k.C", "J2.I")
    model.add("gear", "SimpleGear")
    model.add("J3", "Inertia", initial_velocity=5.0)
    model.connect("J2.I", "gear.B")
    model.connect("gear.F", "J3.I")
    with pytest.raises(dt.InitializationError):
        model.simulate(stop_time=0.01)  # J2 and J3 both required: the gear cannot hold both
    model.set("J3.initial_velocity", None)
    result = model.simulate(stop_time=0.01)
    assert result["J2.w"][0] == pytest.approx(3.0)
    assert abs(result["J3.w"][0]) == pytest.approx(3.0 / 2.0)  # follows from the gear ratio 2


# ---- pint quantities -------------------------------------------------------------------------
def test_quantity_carries_the_unit():
    result = decay().simulate(stop_time=1.0, output_interval=0.5)
    speed = result.quantity("J.w")
    assert str(speed.units) == "radian / second"
    assert np.allclose(speed.to("rpm").magnitude, result["J.w"] * 30 / math.pi)
    assert result.quantity("time").to("ms").magnitude[-1] == pytest.approx(1000.0)
    assert result.quantity("d.t").to("N*m").magnitude[0] == pytest.approx(result["d.t"][0])
    with pytest.raises(KeyError, match="did you mean"):
        result.quantity("J.ww")


def test_a_source_in_rpm_gives_a_column_in_rad_per_s():
    model = dt.Model("speed")
    model.add("c", "Constant", value=1000, unit="rpm")
    model.add("g", "Gain", gain=1)
    model.connect("c.out", "g.in")
    result = model.simulate(stop_time=0.1)
    assert result["c.out"][0] == pytest.approx(1000 * math.pi / 30)
    assert result.units["c.out"] == "rad/s"
    assert result.quantity("c.out").to("rpm").magnitude[0] == pytest.approx(1000.0)


# ---- round-off -------------------------------------------------------------------------------
def test_round_off_noise_becomes_exact_zero():
    values = np.array([[40.0, 1e-60, 1.0],
                       [9.7e-53, 2e-60, np.nan],
                       [-1e-10, 1e-310, np.inf],
                       [3e-14, 0.0, 1e-17]])
    clean = without_round_off(values)
    assert clean[:, 0].tolist() == [40.0, 0.0, -1e-10, 3e-14]   # 9.7e-53 is noise next to 40
    assert clean[:, 1].tolist() == [1e-60, 2e-60, 0.0, 0.0]      # a small column is kept,
    assert clean[3, 2] == 0.0 and np.isinf(clean[2, 2])          # subnormals are not
    assert np.isnan(clean[1, 2])
    assert values[1, 0] == 9.7e-53  # the input is left alone
    result = SimulationResult([0.0, 1.0], ["x"], ["N*m"], values[:2, :1], [], {})
    assert result["x"].tolist() == [40.0, 0.0]
