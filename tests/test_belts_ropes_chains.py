"""Belt Drive, Belt Pulley, Rope Drum and Chain Drive, checked against independent truths.

Belt Pulley: the capstan law at operating points in full slip (belt held, pulley spinning:
T_B = T_A exp(f theta), flat band and V-belt) and in the regularised no-slip regime (a mass
and damper on the tight end, the steady state solved here by root finding, centrifugal tension
included); an Atwood machine over a pulley with inertia (closed-form acceleration, energy).
Belt Drive: speed ratio of open and crossed drives; the closed-form tensions when pulley B is
held and A slides (T1 + T2 = 2 T0, T2 / T1 = exp(f theta_A)); wrap angles from geometry; energy
balance of a driven, braked drive with pulley inertias.  Rope Drum: kinematics of both windup
types and an Atwood machine.  Chain Drive: the slack phase in closed form (time at which the
chain becomes taut), the steady taut stretch, events.  All: tension faults stopping the run
with partial results, tension warnings, defaults, visibility and every validation rule.
"""

import logging
import math
import re

import numpy as np
import pytest
from scipy.optimize import brentq

import drivetrain as dt

G = 9.81
TIGHT = dict(relative_tolerance=1e-8, absolute_tolerance=1e-10)
SOLVERS = {"variable": {}, "fixed": dict(solver="fixed", fixed_step=2e-4,
                                         local_solver="trapezoidal")}
both_solvers = pytest.mark.parametrize("solver", ["variable", "fixed"])


# ---- rig helpers -------------------------------------------------------------------------

def velocity_source(model, name, node, value, kind="Constant"):
    """An angular velocity source (rad/s) driving ``node`` against ground ``g.W``."""
    signal = {"value": value} if kind == "Constant" else {"slope": value}
    model.add(f"{name}_cmd", kind, unit="rad/s", **signal)
    model.add(name, "IdealAngularVelocitySource")
    model.connect(f"{name}_cmd.out", f"{name}.S")
    model.connect(f"{name}.R", node)
    model.connect(f"{name}.C", "g.W")


def force(model, name, node, value, kind="Constant", **signal):
    """A force source applying ``value`` N to ``node`` (negative: away from the pulley)."""
    model.add(f"{name}_cmd", kind, unit="N", **({"value": value} if kind == "Constant" else
                                                 signal))
    model.add(name, "IdealForceSource")
    model.connect(f"{name}_cmd.out", f"{name}.S")
    model.connect(f"{name}.R", node)
    model.connect(f"{name}.C", "t0.V")


def grounds(model):
    model.add("g", "MechanicalRotationalReference")
    model.add("t0", "MechanicalTranslationalReference")


def hanging(model, name, node, mass, v0=0.0):
    """A mass on ``node`` with its weight pulling away from the pulley (down)."""
    model.add(name, "Mass", mass=mass, initial_velocity=v0)
    model.connect(f"{name}.M", node)
    force(model, f"{name}_weight", node, -mass * G)


# ---- Belt Pulley -----------------------------------------------------------------------

def held_belt(tail=100.0, w=10.0, **params):
    """Belt end B fixed, end A pulled with ``tail`` N, pulley spinning at w: full slip."""
    model = dt.Model("held_belt")
    grounds(model)
    model.add("p", "BeltPulley", **params)
    velocity_source(model, "drive", "p.S", w)
    force(model, "tail", "p.A", -tail)
    model.connect("p.B", "t0.V")
    return model


@pytest.mark.parametrize("params, f", [
    ({}, 0.5),
    ({"belt_type": "v_belt", "v_belt_sheave_angle": 40.0, "number_of_v_belts": 2.4,
      "wrap_angle": 200.0, "contact_friction_coefficient": 0.3}, 0.3 / math.sin(math.radians(20))),
])
def test_belt_pulley_capstan_in_full_slip(params, f):
    result = held_belt(**params).simulate(stop_time=0.05)
    theta = math.radians(params.get("wrap_angle", 180.0))
    tight = 100.0 * math.exp(f * theta)
    assert result["p.v_rel"][-1] == pytest.approx(1.5)          # w R, belt at rest
    assert result["p.tension_a"][-1] == pytest.approx(100.0, rel=1e-12)
    assert result["p.tension_b"][-1] == pytest.approx(tight, rel=1e-9)
    torque = (tight - 100.0) * 0.15 + 0.001 * 10.0
    assert result["p.S.t"][-1] == pytest.approx(torque, rel=1e-9)
    assert result["p.power_dissipated"][-1] == pytest.approx(torque * 10.0, rel=1e-9)


def loaded_end(c, w=10.0, v0=1.5, **params):
    """End A held by 100 N, end B on a 1 kg mass with a damper c to ground."""
    model = dt.Model("loaded_end")
    grounds(model)
    model.add("p", "BeltPulley", **params)
    velocity_source(model, "drive", "p.S", w)
    force(model, "tail", "p.A", -100.0)
    model.add("m", "Mass", mass=1.0, initial_velocity=v0)
    model.add("d", "TranslationalDamper", damping_coefficient=c)
    model.connect("p.B", "m.M", "d.R")
    model.connect("d.C", "t0.V")
    return model


def capstan_steady_speed(c, w=10.0, R=0.15, f=0.5, theta=math.pi, rho=0.6, vt=1e-3):
    """Belt speed v_B at which the damper force c v_B is the tight tension of the page's law."""
    def residual(v):
        mu = -f * math.tanh(4 * (w * R - v) / vt)
        fc = rho * v * v
        return (100.0 - fc) - (c * v - fc) * math.exp(mu * theta)
    return brentq(residual, 1e-6, w * R + 0.1, xtol=1e-15, rtol=1e-14)


@pytest.mark.parametrize("c, regime", [(200.0, "no slip"), (1000.0, "slip")])
def test_belt_pulley_capstan_steady_states(c, regime):
    result = loaded_end(c).simulate(stop_time=0.6, **TIGHT)
    expected = capstan_steady_speed(c)
    v_rel = 1.5 - expected
    assert result["p.B.v"][-1] == pytest.approx(expected, rel=1e-7)
    assert result["p.v_rel"][-1] == pytest.approx(v_rel, rel=1e-5, abs=1e-10)
    assert result["p.centrifugal_force"][-1] == pytest.approx(0.6 * expected ** 2, rel=1e-6)
    if regime == "no slip":   # inside the regularisation band, tight side below 100 e^(f pi)
        assert 0 < v_rel < 1e-3
        assert result["p.tension_b"][-1] < 100.0 * math.exp(0.5 * math.pi)
    else:
        assert v_rel > 1.0
        ratio = (result["p.tension_b"][-1] - 0.6 * expected ** 2) / (100.0 - 0.6 * expected ** 2)
        assert ratio == pytest.approx(math.exp(0.5 * math.pi), rel=1e-9)


def atwood_pulley(m_a=2.0, m_b=3.0, **params):
    model = dt.Model("atwood")
    grounds(model)
    values = dict(inertia="specify_inertia_and_initial_velocity", pulley_inertia=0.05,
                  bearing_viscous_friction_coefficient=0.0)
    values.update(params)
    model.add("p", "BeltPulley", **values)
    model.add("axle", "Inertia", inertia=1e-6)   # the shaft needs a node; negligible inertia
    model.connect("p.S", "axle.I")
    hanging(model, "ma", "p.A", m_a)
    hanging(model, "mb", "p.B", m_b)
    return model


@both_solvers
def test_belt_pulley_atwood_machine(solver):
    """The heavier mass on B falls (v_B < 0; a positive rotation would draw B in), the pulley
    turns negatively, with the no-slip Atwood acceleration including the pulley inertia."""
    result = atwood_pulley().simulate(stop_time=0.5, **(SOLVERS[solver] or TIGHT))
    J, R = 0.05 + 1e-6, 0.15
    a_b = -(3.0 - 2.0) * G / (2.0 + 3.0 + J / R ** 2)
    t = result.time
    assert result["mb.v"][-1] == pytest.approx(a_b * t[-1], rel=1e-4)
    # the belt creeps on the pulley by the constant v_rel of the regularised friction
    assert result["p.w"][-1] == pytest.approx((result["mb.v"][-1] + result["p.v_rel"][-1]) / R,
                                              rel=1e-9)
    assert np.max(np.abs(result["p.v_rel"])) < 1e-3          # no slip
    assert result["p.tension_b"][-1] == pytest.approx(3.0 * (G + a_b), rel=1e-4)
    assert result["p.tension_a"][-1] == pytest.approx(2.0 * (G - a_b), rel=1e-4)
    balance = result.energy_balance()
    assert balance["relative_closure"] < (1e-5 if solver == "variable" else 1e-3)


def test_belt_pulley_initial_velocity_slips_until_the_belt_catches_up():
    """The pulley starts at -2 rad/s under a belt at rest: it slides (v_rel = -0.3 m/s), the
    friction brings belt and pulley together, then they move without slip."""
    result = atwood_pulley(pulley_initial_velocity=-2.0).simulate(stop_time=0.2)
    assert result["p.w"][0] == -2.0 and result["mb.v"][0] == pytest.approx(0.0, abs=1e-12)
    assert result["p.v_rel"][0] == pytest.approx(-0.3)
    assert abs(result["p.v_rel"][-1]) < 1e-3
    assert result.energy_balance()["relative_closure"] < 1e-5


@both_solvers
def test_belt_pulley_maximum_tension_stops_the_run_with_partial_results(solver):
    model = held_belt(tail=50.0, maximum_tension="specify_maximum_tension",
                      belt_maximum_tension=500.0)
    model.add("ramp", "Ramp", slope=-100.0, unit="N")
    model.add("extra", "IdealForceSource")
    model.connect("ramp.out", "extra.S")
    model.connect("extra.R", "p.A")
    model.connect("extra.C", "t0.V")
    # tension_b = (50 + 100 t) e^(pi/2) reaches 500 N at t = (500 / e^(pi/2) - 50) / 100
    t_fail = (500.0 / math.exp(0.5 * math.pi) - 50.0) / 100.0
    with pytest.raises(dt.SimulationError) as info:
        model.simulate(stop_time=2.0, **SOLVERS[solver])
    assert str(info.value).startswith("p: belt tension at end B reached the belt maximum "
                                      "tension at t = 0.539")
    partial = info.value.partial_result
    if solver == "variable":  # located exactly
        assert t_fail <= partial.time[-1] + 1e-12 and partial.time[-1] < t_fail + 1e-9
    else:  # located inside the step, on the discrete solution
        assert partial.time[-1] == pytest.approx(t_fail, abs=1e-5)
    assert partial["p.tension_b"][-1] == pytest.approx(500.0, rel=1e-5)
    assert np.all(partial["p.tension_b"][:-1] < 500.0)
    assert len(partial.time) > 100                      # the rows before the failure


def test_belt_pulley_tension_warning(caplog):
    model = held_belt(tail=10.0, tension_warning="warn_if_either_belt_end_loses_tension")
    model.add("ramp", "Ramp", slope=20.0, unit="N")  # tail tension 10 - 20 t: zero at 0.5 s
    model.add("extra", "IdealForceSource")
    model.connect("ramp.out", "extra.S")
    model.connect("extra.R", "p.A")
    model.connect("extra.C", "t0.V")
    # end B is held, so its tension is e^(f theta) times A's: both reach zero together
    lost = r"BeltPulley block 'p'.*end A and B lost tension at t = 0\.5"
    with caplog.at_level(logging.WARNING, logger="drivetrain"):
        result = model.simulate(stop_time=1.0)
    assert [r.levelname for r in caplog.records] == ["WARNING"]
    assert re.match(lost, caplog.records[0].getMessage())
    caplog.clear()
    times = [e.time for e in result.events if e.block == "p" and "tension lost" in e.change]
    assert times == [pytest.approx(0.5, abs=1e-6)]
    with caplog.at_level(logging.WARNING, logger="drivetrain"):
        held_belt().simulate(stop_time=0.1)   # default: no check, no warning
    assert caplog.records == []


# ---- Belt Drive --------------------------------------------------------------------------

def drive_rig(w=20.0, load=0.01, **params):
    """A velocity source on A (constant w), an inertia and a small damper on B."""
    model = dt.Model("belt_drive")
    grounds(model)
    model.add("d", "BeltDrive", **params)
    velocity_source(model, "drive", "d.A", w)
    model.add("J", "Inertia", inertia=0.02)
    model.add("brake", "RotationalDamper", damping_coefficient=load)
    model.connect("d.B", "J.I", "brake.R")
    model.connect("brake.C", "g.W")
    return model


@pytest.mark.parametrize("drive_type, sign", [("open_belt", 1.0), ("crossed_belt", -1.0)])
def test_belt_drive_speed_ratio(drive_type, sign):
    params = dict(drive_type=drive_type)
    if drive_type == "crossed_belt":
        params["pulley_center_separation"] = 1.0
    model = drive_rig(**params)
    model.set("J.initial_velocity", sign * 10.0)
    result = model.simulate(stop_time=1.0)
    assert result["d.B.w"][-1] == pytest.approx(sign * 20.0 * 0.15 / 0.3, rel=2e-4)
    assert abs(result["d.slip_a"][-1]) < 1e-3 and abs(result["d.slip_b"][-1]) < 1e-3


def held_drive(**params):
    """Pulley B held, A spun up from rest at 5 rad/s^2: A slides, B holds the belt."""
    model = dt.Model("held_drive")
    grounds(model)
    model.add("d", "BeltDrive", **params)
    velocity_source(model, "drive", "d.A", 5.0, kind="Ramp")
    model.connect("d.B", "g.W")
    return model


@pytest.mark.parametrize("params, f, belts", [
    ({}, 0.5, 1),
    ({"belt_type": "v_belt", "number_of_v_belts": 2.0, "v_belt_sheave_angle": 36.0,
      "contact_friction_coefficient": 0.2}, 0.2 / math.sin(math.radians(18)), 2),
])
def test_belt_drive_slip_on_the_smaller_pulley(params, f, belts):
    result = held_drive(**params).simulate(stop_time=1.5)
    theta_a = math.pi - 2 * math.asin(0.15 / 0.5)
    ratio = math.exp(f * theta_a)
    T1, T2 = 2 * 100.0 / (1 + ratio), 2 * 100.0 * ratio / (1 + ratio)
    assert result["d.tension_1"][-1] == pytest.approx(T1, rel=1e-6)
    assert result["d.tension_2"][-1] == pytest.approx(T2, rel=1e-6)
    # B holds the belt within its regularisation band; the belt creeps at -slip_b
    assert 0 < -result["d.slip_b"][-1] < 1e-3
    assert result["d.slip_a"][-1] == pytest.approx(5.0 * 1.5 * 0.15 + result["d.slip_b"][-1],
                                                   rel=1e-6)
    assert result["d.A.t"][-1] == pytest.approx(belts * (T2 - T1) * 0.15, rel=1e-6)
    assert result["d.B.t"][-1] == pytest.approx(-belts * (T2 - T1) * 0.3, rel=1e-6)
    assert result["d.x"][-1] == pytest.approx((T2 - T1) / 2 / 1e4, rel=1e-5)


def test_belt_drive_wrap_angles():
    open_drive = held_drive().simulate(stop_time=0.01)
    assert math.degrees(open_drive["d.wrap_angle_a"][0]) == pytest.approx(145.08, abs=0.01)
    assert math.degrees(open_drive["d.wrap_angle_b"][0]) == pytest.approx(214.92, abs=0.01)
    crossed = held_drive(drive_type="crossed_belt", pulley_center_separation=0.9).simulate(
        stop_time=0.01)
    expected = math.pi + 2 * math.asin(0.45 / 0.9)
    assert crossed["d.wrap_angle_a"][0] == pytest.approx(expected, rel=1e-12)
    assert crossed["d.wrap_angle_b"][0] == pytest.approx(expected, rel=1e-12)
    given = held_drive(wrap_calculations="specify_wrap_angles", pulley_a_wrap_angle=170.0,
                       pulley_b_wrap_angle=190.0).simulate(stop_time=0.01)
    assert math.degrees(given["d.wrap_angle_a"][0]) == pytest.approx(170.0)
    assert math.degrees(given["d.wrap_angle_b"][-1]) == pytest.approx(190.0)


def braked_drive(**params):
    """A torque ramp drives pulley A (with inertia); a damper brakes B (with inertia)."""
    model = dt.Model("braked")
    grounds(model)
    values = dict(pulley_a_inertia_type="specify_inertia_and_initial_velocity",
                  pulley_b_inertia_type="specify_inertia_and_initial_velocity",
                  pulley_a_bearing_viscous_friction_coefficient=0.01)
    values.update(params)
    model.add("d", "BeltDrive", **values)
    model.add("cmd", "Sine", amplitude=30.0, frequency=2.0, bias=10.0, unit="N*m")
    model.add("motor", "IdealTorqueSource")
    model.connect("cmd.out", "motor.S")
    model.connect("motor.R", "d.A")
    model.connect("motor.C", "g.W")
    model.add("brake", "RotationalDamper", damping_coefficient=0.5)
    model.connect("d.B", "brake.R")
    model.connect("brake.C", "g.W")
    return model


@both_solvers
def test_belt_drive_energy_balance_driven_and_braked(solver):
    result = braked_drive().simulate(stop_time=0.6, **(SOLVERS[solver] or TIGHT))
    balance = result.energy_balance()
    assert balance["relative_closure"] < (1e-6 if solver == "variable" else 1e-3)
    assert np.max(np.abs(result["d.slip_a"])) > 1e-3        # the sine makes A slide at times
    assert np.min(result["d.power_dissipated"]) > -1e-9
    assert result["d.w_a"][-1] == pytest.approx(result["d.A.w"][-1])


def test_belt_drive_starts_at_the_pulleys_initial_velocities():
    result = braked_drive(pulley_a_initial_velocity=30.0, pulley_b_initial_velocity=15.0,
                          pulley_a_inertia=0.02).simulate(stop_time=0.05)
    assert result["d.w_a"][0] == 30.0 and result["d.w_b"][0] == 15.0
    assert result["d.slip_a"][0] == pytest.approx(0.0, abs=1e-12)
    assert result["d.tension_1"][0] == pytest.approx(100.0)
    assert result.energy_balance()["relative_closure"] < 1e-4


def test_belt_drive_maximum_tension_fault():
    model = held_drive(maximum_tension="specify_maximum_tension", belt_maximum_tension=140.0)
    # the held drive settles at T2 = 200 ratio / (1 + ratio) = 155.3 N: it passes 140 N
    with pytest.raises(dt.SimulationError) as info:
        model.simulate(stop_time=1.5)
    message = str(info.value)
    assert message.startswith("d: belt tension in branch 2 reached the belt maximum tension")
    partial = info.value.partial_result
    assert 0 < partial.time[-1] < 1.5
    assert partial["d.tension_2"][-1] == pytest.approx(140.0, rel=1e-3)
    assert np.all(partial["d.tension_2"][:-1] < 140.0)


def test_belt_drive_from_a_model_file(tmp_path):
    """The names of the contract in a YAML file: units, tab-prefixed names, options."""
    path = tmp_path / "belt.yaml"
    path.write_text("""
format_version: 2
blocks:
  belt:
    type: BeltDrive
    drive_type: crossed_belt
    pulley_a_radius: 100 mm
    pulley_b_radius: 0.25
    pulley_center_separation: 80 cm
    pulley_b_inertia_type: specify_inertia_and_initial_velocity
    pulley_b_initial_velocity: -120 rpm
  drive: {type: IdealAngularVelocitySource}
  speed: {type: Constant, value: 300, unit: rpm}
  ground: {type: MechanicalRotationalReference}
connections:
  - [speed.out, drive.S]
  - [drive.R, belt.A]
  - [drive.C, ground.W]
simulation: {stop_time: 0.2}
""")
    result = dt.load(path).simulate()
    w_a = 300 * 2 * math.pi / 60
    assert result["belt.B.w"][-1] == pytest.approx(-w_a * 0.1 / 0.25, rel=1e-4)
    assert result["belt.w_b"][0] == pytest.approx(-120 * 2 * math.pi / 60)
    assert result["belt.wrap_angle_a"][0] == pytest.approx(math.pi + 2 * math.asin(0.35 / 0.8))


# ---- Rope Drum ---------------------------------------------------------------------------

@pytest.mark.parametrize("windup, sign", [("ends_move_in_the_same_direction", 1.0),
                                          ("ends_move_in_opposite_direction", -1.0)])
def test_rope_drum_kinematics(windup, sign):
    model = dt.Model("drum")
    grounds(model)
    model.add("r", "RopeDrum", rope_windup_type=windup)
    velocity_source(model, "drive", "r.S", 4.0)
    model.add("ma", "Mass", mass=1.0, initial_velocity=0.4)
    model.add("mb", "Mass", mass=1.0, initial_velocity=0.4 * sign)
    model.connect("r.A", "ma.M")
    model.connect("r.B", "mb.M")
    result = model.simulate(stop_time=0.1)
    assert result["r.A.v"][-1] == pytest.approx(0.4)
    assert result["r.B.v"][-1] == pytest.approx(sign * 0.4)
    assert result["r.S.t"][-1] == pytest.approx(0.001 * 4.0, abs=1e-9)


def rope_atwood(**params):
    model = dt.Model("rope_atwood")
    grounds(model)
    values = dict(rope_windup_type="ends_move_in_opposite_direction",
                  inertia="specify_drum_inertia_and_initial_velocity", drum_inertia=0.02,
                  bearing_viscous_friction_coefficient=0.0)
    values.update(params)
    model.add("r", "RopeDrum", **values)
    model.add("axle", "Inertia", inertia=1e-6)
    model.connect("r.S", "axle.I")
    hanging(model, "ma", "r.A", 1.0)
    hanging(model, "mb", "r.B", 1.5)
    return model


@both_solvers
def test_rope_drum_atwood_machine(solver):
    result = rope_atwood().simulate(stop_time=0.5, **(SOLVERS[solver] or TIGHT))
    J, R = 0.02 + 1e-6, 0.1
    alpha = G * R * (1.5 - 1.0) / (J + 2.5 * R * R)
    assert result["r.w"][-1] == pytest.approx(alpha * 0.5, rel=1e-6)
    assert result["ma.v"][-1] == pytest.approx(alpha * R * 0.5, rel=1e-6)
    assert result["r.tension_a"][-1] == pytest.approx(1.0 * (G + alpha * R), rel=1e-6)
    assert result["r.tension_b"][-1] == pytest.approx(1.5 * (G - alpha * R), rel=1e-6)
    assert result.energy_balance()["relative_closure"] < 1e-6


def test_rope_drum_bearing_loss_and_tension_warning(caplog):
    model = dt.Model("slack_rope")
    grounds(model)
    model.add("r", "RopeDrum", tension_warning="warn_if_either_rope_end_loses_tension",
              bearing_viscous_friction_coefficient=0.2)
    velocity_source(model, "drive", "r.S", 5.0)
    model.add("ma", "Mass", mass=1.0, initial_velocity=0.5)
    model.connect("r.A", "ma.M")
    force(model, "pull", "r.A", 0.0, kind="Ramp", slope=10.0, initial_output=-2.0)
    model.add("mb", "Mass", mass=1.0, initial_velocity=0.5)
    model.connect("r.B", "mb.M")
    force(model, "hold", "r.B", -3.0)
    lost = r"RopeDrum block 'r'.*rope end A lost tension at t = 0\.2"
    with caplog.at_level(logging.WARNING, logger="drivetrain"):
        result = model.simulate(stop_time=0.5)
    assert [re.match(lost, r.getMessage()) is not None for r in caplog.records] == [True]
    assert result["r.tension_a"][-1] == pytest.approx(2.0 - 10.0 * 0.5)
    assert result["r.power_dissipated"][-1] == pytest.approx(0.2 * 25.0)
    assert [e.change for e in result.events if e.block == "r"] == [
        "tension_lost in tension -> tension lost"]


# ---- Chain Drive -------------------------------------------------------------------------

def chain_rig(w=10.0, load=0.0, J=0.01, **params):
    model = dt.Model("chain")
    grounds(model)
    values = dict(viscous_friction_coefficient_of_sprocket_b=0.0)
    values.update(params)
    model.add("c", "ChainDrive", **values)
    velocity_source(model, "drive", "c.A", w)
    model.add("J", "Inertia", inertia=J)
    model.connect("c.B", "J.I")
    if load:
        model.add("brake", "RotationalDamper", damping_coefficient=load)
        model.connect("c.B", "brake.R")
        model.connect("brake.C", "g.W")
    return model


@both_solvers
def test_chain_slack_phase_in_closed_form(solver):
    """Within the slack only the chain damping b drags B: w_B = (V/R_B)(1 - exp(-t/tau)),
    tau = J / (b R_B^2), x = V tau (1 - exp(-t/tau)); taut when x = S/2."""
    result = chain_rig().simulate(stop_time=0.045, **(SOLVERS[solver] or TIGHT))
    V, tau = 10.0 * 0.08, 0.01 / (5.0 * 0.04 ** 2)
    t_taut = -tau * math.log(1 - 0.025 / (V * tau))
    slack = result.time < t_taut - 1e-4
    x = V * tau * (1 - np.exp(-result.time[slack] / tau))
    assert np.max(np.abs(result["c.x"][slack] - x)) < 1e-7
    assert np.all(result["c.mode"][slack] == 0)
    changes = [(e.time, e.change) for e in result.events if e.block == "c"]
    assert changes[0][1] == "mode slack -> taut (x > S/2)"
    assert changes[0][0] == pytest.approx(t_taut, abs=1e-6 if solver == "variable" else 2e-4)


@both_solvers
def test_chain_steady_taut_stretch_and_torques(solver):
    result = chain_rig(load=0.05, chain_damping=300.0).simulate(stop_time=1.0,
                                                                 **SOLVERS[solver])
    w_b = 10.0 * 0.08 / 0.04
    F = -0.05 * w_b / 0.04
    assert result["J.w"][-1] == pytest.approx(w_b, rel=1e-5)
    assert result["c.f"][-1] == pytest.approx(F, rel=1e-4)
    assert result["c.x"][-1] == pytest.approx(0.025 - F / 1e5, rel=1e-6)
    assert result["c.A.t"][-1] == pytest.approx(-F * 0.08 + 0.001 * 10.0, rel=1e-4)
    assert result["c.mode"][-1] == 1
    balance = result.energy_balance()
    assert balance["relative_closure"] < (1e-5 if solver == "variable" else 1e-3)


def test_chain_zero_slack_and_negative_side():
    """Driven backwards with no slack, the other leg is taut at once."""
    result = chain_rig(w=-10.0, load=0.05, chain_damping=300.0, chain_slack_length=0.0
                       ).simulate(stop_time=1.0)
    F = 0.05 * 20.0 / 0.04
    assert result["c.x"][-1] == pytest.approx(-F / 1e5, rel=1e-5)
    assert result["c.mode"][-1] == -1


def test_chain_starting_stretched():
    """Initial displacement 30 mm beyond the 25 mm half slack: taut from the start, the
    spring force k (x - S/2) = 500 N acting; B (free inertia) is pulled forward."""
    result = chain_rig(w=0.0, chain_initial_displacement=30.0).simulate(stop_time=0.002)
    assert result["c.x"][0] == pytest.approx(0.030)
    assert result["c.f"][0] == pytest.approx(-500.0)
    assert result["c.mode"][0] == 1
    assert result["J.w"][-1] > 0
    assert result["c.B.t"][0] == pytest.approx(-500.0 * 0.04)


def test_chain_maximum_tension_fault():
    """The chain snaps taut at about 0.0316 s (see the slack test); the impact force passes
    the 20 N limit soon after."""
    model = chain_rig(load=0.05, maximum_tension="specify_maximum_tension",
                      chain_maximum_tension=20.0)
    with pytest.raises(dt.SimulationError) as info:
        model.simulate(stop_time=2.0)
    assert 0.0316 < info.value.partial_result.time[-1] < 0.04
    assert "c: chain tension reached the chain maximum tension" in str(info.value)
    partial = info.value.partial_result
    assert abs(partial["c.f"][-1]) == pytest.approx(20.0, rel=1e-3)
    assert np.all(np.abs(partial["c.f"][:-1]) < 20.0)


# ---- defaults, visibility, validation -----------------------------------------------------

DEFAULTS = {
    "BeltDrive": {
        "drive_type": "open_belt", "belt_type": "flat_band", "v_belt_sheave_angle": (30, "deg"),
        "number_of_v_belts": (1, "1"), "belt_mass_per_unit_length": (0.6, "kg/m"),
        "longitudinal_stiffness": (1e4, "N/m"), "longitudinal_damping": (1000, "N/(m/s)"),
        "pre_tension": (100, "N"), "maximum_tension": "no_maximum_tension",
        "belt_maximum_tension": (1e5, "N"), "pulley_a_radius": (0.15, "m"),
        "pulley_a_bearing_viscous_friction_coefficient": (0, "N*m/(rad/s)"),
        "pulley_a_inertia_type": "no_inertia", "pulley_a_inertia": (0.01, "kg*m^2"),
        "pulley_a_initial_velocity": (0, "rad/s"), "pulley_b_radius": (0.3, "m"),
        "pulley_b_bearing_viscous_friction_coefficient": (0.001, "N*m/(rad/s)"),
        "pulley_b_inertia_type": "no_inertia", "pulley_b_inertia": (0.03, "kg*m^2"),
        "pulley_b_initial_velocity": (0, "rad/s"), "contact_friction_coefficient": (0.5, "1"),
        "wrap_calculations": "specify_pulley_center_separation",
        "pulley_center_separation": (0.5, "m"), "pulley_a_wrap_angle": (145, "deg"),
        "pulley_b_wrap_angle": (215, "deg"), "friction_velocity_threshold": (0.001, "m/s")},
    "BeltPulley": {
        "belt_type": "flat_band", "v_belt_sheave_angle": (30, "deg"),
        "number_of_v_belts": (1, "1"), "belt_mass_per_unit_length": (0.6, "kg/m"),
        "maximum_tension": "no_maximum_tension", "belt_maximum_tension": (1e5, "N"),
        "tension_warning": "do_not_check_belt_tension", "pulley_radius": (0.15, "m"),
        "bearing_viscous_friction_coefficient": (0.001, "N*m/(rad/s)"),
        "inertia": "no_inertia", "pulley_inertia": (0.01, "kg*m^2"),
        "pulley_initial_velocity": (0, "rad/s"), "contact_friction_coefficient": (0.5, "1"),
        "wrap_angle": (180, "deg"), "friction_velocity_threshold": (0.001, "m/s")},
    "RopeDrum": {
        "drum_radius": (0.1, "m"), "rope_windup_type": "ends_move_in_the_same_direction",
        "tension_warning": "do_not_check_rope_tension",
        "bearing_viscous_friction_coefficient": (0.001, "N*m/(rad/s)"),
        "inertia": "no_inertia", "drum_inertia": (0.01, "kg*m^2"),
        "drum_initial_velocity": (0, "rad/s")},
    "ChainDrive": {
        "sprocket_a_pitch_radius": (80, "mm"), "sprocket_b_pitch_radius": (40, "mm"),
        "chain_slack_length": (50, "mm"), "chain_initial_displacement": (0, "mm"),
        "chain_stiffness": (1e5, "N/m"), "chain_damping": (5, "N/(m/s)"),
        "viscous_friction_coefficient_of_sprocket_a": (0.001, "N*m/(rad/s)"),
        "viscous_friction_coefficient_of_sprocket_b": (0.001, "N*m/(rad/s)"),
        "maximum_tension": "no_maximum_tension", "chain_maximum_tension": (1e6, "N")},
}
PORTS = {"BeltDrive": ["A", "B"], "BeltPulley": ["S", "A", "B"], "RopeDrum": ["S", "A", "B"],
         "ChainDrive": ["A", "B"]}


@pytest.mark.parametrize("block", sorted(DEFAULTS))
def test_defaults_units_and_ports_follow_the_reference(block):
    component = dt.Model("m").add("x", block)
    cls = type(component)
    assert [d.name for d in cls.parameters] == list(DEFAULTS[block])
    for name, expected in DEFAULTS[block].items():
        declaration = cls.declaration(name)
        if isinstance(expected, str):
            assert declaration.is_choice and declaration.default == expected, name
        else:
            assert (declaration.default, declaration.unit) == expected, name
    assert [p.name for p in cls.ports] == PORTS[block]
    assert cls.library == "couplings"


@pytest.mark.parametrize("block, hidden, option", [
    ("BeltDrive", "v_belt_sheave_angle", "belt_type: v_belt"),
    ("BeltDrive", "number_of_v_belts", "belt_type: v_belt"),
    ("BeltDrive", "belt_maximum_tension", "maximum_tension: specify_maximum_tension"),
    ("BeltDrive", "pulley_a_inertia", "pulley_a_inertia_type: specify_inertia_and_initial"),
    ("BeltDrive", "pulley_b_initial_velocity", "pulley_b_inertia_type: specify_inertia"),
    ("BeltDrive", "pulley_a_wrap_angle", "wrap_calculations: specify_wrap_angles"),
    ("BeltDrive", "pulley_b_wrap_angle", "wrap_calculations: specify_wrap_angles"),
    ("BeltPulley", "v_belt_sheave_angle", "belt_type: v_belt"),
    ("BeltPulley", "belt_maximum_tension", "maximum_tension: specify_maximum_tension"),
    ("BeltPulley", "pulley_inertia", "inertia: specify_inertia_and_initial_velocity"),
    ("RopeDrum", "drum_inertia", "inertia: specify_drum_inertia_and_initial_velocity"),
    ("RopeDrum", "drum_initial_velocity", "inertia: specify_drum_inertia_and_initial_velocity"),
    ("ChainDrive", "chain_maximum_tension", "maximum_tension: specify_maximum_tension"),
])
def test_hidden_parameters_name_the_option_that_shows_them(block, hidden, option):
    model = dt.Model("m")
    model.add("x", block, **{hidden: 1.0})
    with pytest.raises(dt.ModelError, match=f"parameter '{hidden}'.*{option}"):
        model.compile()


def test_center_separation_hidden_when_angles_are_given():
    model = dt.Model("m")
    model.add("x", "BeltDrive", wrap_calculations="specify_wrap_angles",
              pulley_center_separation=1.0)
    with pytest.raises(dt.ModelError, match="specify_pulley_center_separation"):
        model.compile()


POSITIVE = "must be greater than zero"
NONNEGATIVE = "must be greater than or equal to zero"
RULES = [
    ("BeltDrive", "longitudinal_stiffness", 0, POSITIVE),
    ("BeltDrive", "longitudinal_damping", 0, POSITIVE),
    ("BeltDrive", "pre_tension", -1, NONNEGATIVE),
    ("BeltDrive", "belt_mass_per_unit_length", -0.1, NONNEGATIVE),
    ("BeltDrive", "pulley_a_radius", 0, POSITIVE),
    ("BeltDrive", "pulley_b_radius", -1, POSITIVE),
    ("BeltDrive", "pulley_a_bearing_viscous_friction_coefficient", -1, NONNEGATIVE),
    ("BeltDrive", "pulley_b_bearing_viscous_friction_coefficient", -1, NONNEGATIVE),
    ("BeltDrive", "pulley_a_inertia", 0, POSITIVE),
    ("BeltDrive", "pulley_b_inertia", 0, POSITIVE),
    ("BeltDrive", "contact_friction_coefficient", 0, POSITIVE),
    ("BeltDrive", "pulley_center_separation", 0, POSITIVE),
    ("BeltDrive", "pulley_a_wrap_angle", 0, POSITIVE),
    ("BeltDrive", "pulley_b_wrap_angle", -5, POSITIVE),
    ("BeltDrive", "friction_velocity_threshold", 0, POSITIVE),
    ("BeltDrive", "belt_maximum_tension", 0, POSITIVE),
    ("BeltDrive", "number_of_v_belts", 0, POSITIVE),
    ("BeltPulley", "pulley_radius", 0, POSITIVE),
    ("BeltPulley", "bearing_viscous_friction_coefficient", -1, NONNEGATIVE),
    ("BeltPulley", "pulley_inertia", 0, POSITIVE),
    ("BeltPulley", "contact_friction_coefficient", -0.5, POSITIVE),
    ("BeltPulley", "wrap_angle", 0, POSITIVE),
    ("BeltPulley", "friction_velocity_threshold", 0, POSITIVE),
    ("BeltPulley", "belt_mass_per_unit_length", -1, NONNEGATIVE),
    ("BeltPulley", "belt_maximum_tension", -1, POSITIVE),
    ("BeltPulley", "number_of_v_belts", -2, POSITIVE),
    ("RopeDrum", "drum_radius", 0, POSITIVE),
    ("RopeDrum", "bearing_viscous_friction_coefficient", -1, NONNEGATIVE),
    ("RopeDrum", "drum_inertia", 0, POSITIVE),
    ("ChainDrive", "sprocket_a_pitch_radius", 0, POSITIVE),
    ("ChainDrive", "sprocket_b_pitch_radius", -40, POSITIVE),
    ("ChainDrive", "chain_slack_length", -1, NONNEGATIVE),
    ("ChainDrive", "chain_stiffness", 0, POSITIVE),
    ("ChainDrive", "chain_damping", -1, NONNEGATIVE),
    ("ChainDrive", "viscous_friction_coefficient_of_sprocket_a", -1, NONNEGATIVE),
    ("ChainDrive", "viscous_friction_coefficient_of_sprocket_b", -1, NONNEGATIVE),
    ("ChainDrive", "chain_maximum_tension", 0, POSITIVE),
]


@pytest.mark.parametrize("block, name, value, rule", RULES)
def test_validation_rules(block, name, value, rule):
    with pytest.raises(dt.ModelError) as info:
        dt.Model("m").add("x", block, **{name: value})
    message = str(info.value)
    unit = DEFAULTS[block][name][1]
    assert f"{block} block 'x', parameter '{name}'" in message
    assert rule in message and f"got {value}" in message and unit in message


def validated(block, **values):
    model = dt.Model("m")
    model.add("x", block, **values)
    with pytest.raises(dt.ModelError) as info:
        model.compile()
    return str(info.value)


@pytest.mark.parametrize("block", ["BeltDrive", "BeltPulley"])
@pytest.mark.parametrize("angle", [0.0, 180.0, 200.0])
def test_sheave_angle_rule(block, angle):
    message = validated(block, belt_type="v_belt", v_belt_sheave_angle=angle)
    assert f"{block} block 'x', parameter 'v_belt_sheave_angle'" in message
    assert "greater than 0 deg and less than 180 deg" in message and f"got {angle:g} deg" in message


@pytest.mark.parametrize("block", ["BeltDrive", "BeltPulley"])
def test_number_of_v_belts_rounds_to_at_least_one(block):
    message = validated(block, belt_type="v_belt", number_of_v_belts=0.4)
    assert f"{block} block 'x', parameter 'number_of_v_belts'" in message
    assert "rounds to 0" in message and "at least 0.5" in message and "got 0.4" in message
    component = dt.Model("m").add("y", block, belt_type="v_belt", number_of_v_belts=2.5)
    assert component.derived_parameters()["belts"] == 3.0
    flat = dt.Model("m").add("z", block)
    assert flat.derived_parameters()["belts"] == 1.0


@pytest.mark.parametrize("drive_type", ["open_belt", "crossed_belt"])
def test_pulleys_may_not_overlap(drive_type):
    message = validated("BeltDrive", drive_type=drive_type, pulley_center_separation=0.44)
    assert "BeltDrive block 'x', parameter 'pulley_center_separation'" in message
    assert "greater than the sum of the pulley radii (0.45 m)" in message
    assert "got 0.44 m" in message


def test_v_belt_count_scales_mass_and_tension_limit():
    """N V-belts: N times the centrifugal tension and N times the allowed tension."""
    f = 0.5 / math.sin(math.radians(15))
    tight = 100 * math.exp(f * math.pi)                       # 43.3 kN at end B
    limit = dict(belt_type="v_belt", maximum_tension="specify_maximum_tension",
                 belt_maximum_tension=0.75 * tight)
    with pytest.raises(dt.SimulationError, match="end B reached the belt maximum tension"):
        held_belt(**limit).simulate(stop_time=0.01)
    two = held_belt(number_of_v_belts=2, **limit).simulate(stop_time=0.01)
    assert two["p.tension_b"][-1] == pytest.approx(tight, rel=1e-9)
    result = loaded_end(1000.0, belt_type="v_belt", number_of_v_belts=2).simulate(stop_time=0.3)
    v = result["p.B.v"][-1]
    assert result["p.centrifugal_force"][-1] == pytest.approx(2 * 0.6 * v * v, rel=1e-12)
