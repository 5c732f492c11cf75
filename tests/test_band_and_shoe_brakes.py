"""Band Brake and Double-Shoe Brake: braking torque against the reference's formulas (the
double-shoe brake also against long-shoe theory integrated numerically from the pressure
distribution), a spinning drum braked to rest with its energy balance on both solvers, the
self-locking error, defaults and validation rules."""

import logging
import math
import re

import numpy as np
import pytest
from scipy.integrate import quad

import drivetrain as dt
from drivetrain.library import catalog

DEG = math.pi / 180.0
TIGHT = dict(relative_tolerance=1e-9, absolute_tolerance=1e-12)
# The fixed-step runs use a wider velocity threshold: the fixed number of Newton iterations per
# step does not converge on the tanh of the default 0.01 rad/s threshold when the friction
# slope 4 T / w_th exceeds J / h by far (the drum then hangs near rest; see the report).
FIXED = dict(fixed_step=5e-4)


def drum(block, w0, force=1000.0, inertia=1e6, **values):
    """A drum (inertia) on the brake's shaft S, the brake's force a constant signal."""
    model = dt.Model("drum")
    model.add("J", "Inertia", inertia=inertia, initial_velocity=w0)
    model.add("b", block, **values)
    model.add("F", "Constant", value=force, unit="N")
    model.connect("J.I", "b.S")
    model.connect("F.out", "b.F")
    return model


def band_torque(force, w, r=0.15, wrap=130 * DEG, mu=0.3, visc=0.01, threshold=0.01):
    return max(force, 0.0) * math.tanh(4 * w / threshold) * (math.exp(mu * wrap) - 1) * r \
        + visc * w


def shoe_torque(force, w, r_d=0.15, r_a=0.1, r_p=0.125, pin=15 * DEG, begin=5 * DEG,
                span=130 * DEG, visc=0.01, mu_c=0.3, threshold=0.01):
    """Long-shoe theory from the pressure distribution p = p_max sin(theta)/sin(theta_a),
    integrated numerically: moments about the pin of the normal and friction forces, the
    pressures from the moment balance of each shoe, and the friction torque on the drum."""
    theta_1, theta_2 = begin, begin + span
    theta_a = min(theta_2, math.pi / 2)
    mu = mu_c * math.tanh(4 * w / threshold)

    def shape(theta):
        return math.sin(theta) / math.sin(theta_a)

    normal = quad(lambda q: shape(q) * r_d * r_p * math.sin(q), theta_1, theta_2)[0]
    friction = quad(lambda q: shape(q) * r_d * (r_d - r_p * math.cos(q)), theta_1, theta_2)[0]
    torque = quad(lambda q: shape(q) * r_d * r_d, theta_1, theta_2)[0]
    arm = r_a + r_p * math.cos(pin)
    moment = max(force, 0.0) * arm
    p_leading = moment / (normal - mu * friction)
    p_trailing = moment / (normal + mu * friction)
    return mu * (p_leading + p_trailing) * torque + visc * w


# ---- declarations ---------------------------------------------------------------------------

@pytest.mark.parametrize("block, expected", [
    ("BandBrake", {
        "drum_radius": (150.0, "mm"), "wrap_angle": (130.0, "deg"),
        "viscous_friction_coefficient": (0.01, "N*m/(rad/s)"),
        "contact_friction_coefficient": (0.3, "1"),
        "angular_velocity_threshold": (0.01, "rad/s")}),
    ("DoubleShoeBrake", {
        "drum_radius": (150.0, "mm"), "actuator_location_radius": (100.0, "mm"),
        "pin_location_radius": (125.0, "mm"), "pin_location_angle": (15.0, "deg"),
        "shoe_beginning_angle": (5.0, "deg"), "shoe_span_angle": (130.0, "deg"),
        "viscous_friction_coefficient": (0.01, "N*m/(rad/s)"),
        "contact_friction_coefficient": (0.3, "1"),
        "angular_velocity_threshold": (0.01, "rad/s")}),
])
def test_declarations_and_defaults(block, expected):
    module, folder = catalog.entries()[block]
    assert folder == "brakes"
    cls = catalog.load(block)
    assert [p.name for p in cls.ports] == ["F", "S"]
    force = cls.port_declaration("F")
    assert force.is_signal and force.direction == "in" and force.unit == "N"
    assert cls.port_declaration("S").domain.across_unit == "rad/s"
    assert [d.name for d in cls.parameters] == list(expected)
    for name, (default, unit) in expected.items():
        declaration = cls.declaration(name)
        assert (declaration.default, declaration.unit) == (default, unit)
    assert cls("b").values["drum_radius"] == pytest.approx(0.15)


# ---- Band Brake -----------------------------------------------------------------------------

@pytest.mark.parametrize("w0, force", [(50.0, 1000.0), (0.002, 1000.0), (-3.0, 250.0),
                                       (20.0, -500.0), (0.0, 800.0)])
def test_band_brake_torque_formula(w0, force):
    result = drum("BandBrake", w0, force).simulate(stop_time=1e-3, **TIGHT)
    expected = band_torque(force, w0)
    assert result["b.t"][0] == pytest.approx(expected, rel=1e-9, abs=1e-12)
    assert result["b.w"][0] == w0
    assert result["b.S.t"][0] == pytest.approx(expected, rel=1e-9, abs=1e-12)
    assert result["b.power_dissipated"][0] == pytest.approx(expected * w0, rel=1e-9, abs=1e-15)


def test_band_brake_torque_with_other_geometry_and_units():
    values = dict(drum_radius="0.2 m", wrap_angle="4 rad", contact_friction_coefficient=0.25,
                  viscous_friction_coefficient=0.5, angular_velocity_threshold="1 rpm")
    result = drum("BandBrake", 10.0, 300.0, **values).simulate(stop_time=1e-3, **TIGHT)
    expected = 300 * math.tanh(4 * 10 / (2 * math.pi / 60)) * (math.exp(0.25 * 4) - 1) * 0.2 \
        + 0.5 * 10
    assert result["b.t"][0] == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_band_brake_stops_a_spinning_drum(solver):
    """J dw/dt = -(T_c + c w) while w >> w_th: w = (w0 + T_c/c) exp(-c t/J) - T_c/c; the drum
    then comes to rest (no torque at rest) and all its energy is heat."""
    J, w0, force = 0.1, 100.0, 200.0
    t_c = force * (math.exp(0.3 * 130 * DEG) - 1) * 0.15
    c = 0.01
    stop = J / c * math.log((w0 + t_c / c) / (t_c / c))  # the coulomb-viscous stopping time
    settings, threshold = (dict(TIGHT), 0.01) if solver == "variable" else (FIXED, 1.0)
    result = drum("BandBrake", w0, force, inertia=J,
                  angular_velocity_threshold=threshold).simulate(
        stop_time=stop * 1.2, solver=solver, output_interval=1e-3, **settings)
    time, w = result.time, result["J.w"]
    fast = w > 2.0  # tanh(4 w/w_th) = 1: the kinetic torque is the full Coulomb value
    truth = (w0 + t_c / c) * np.exp(-c * time[fast] / J) - t_c / c
    assert np.max(np.abs(w[fast] - truth)) < (1e-6 if solver == "variable" else 5e-3)
    assert abs(w[-1]) < 1e-6
    balance = result.energy_balance()
    # (backward Euler's energy error is of first order in the step)
    assert balance["relative_closure"] < (1e-6 if solver == "variable" else 5e-3)
    assert balance["dissipated"][-1] == pytest.approx(0.5 * J * w0 ** 2, rel=1e-6 if
                                                      solver == "variable" else 5e-3)


def test_band_brake_follows_a_varying_force():
    model = dt.Model("ramp")
    model.add("J", "Inertia", inertia=1e6, initial_velocity=5.0)
    model.add("b", "BandBrake")
    model.add("F", "Ramp", slope=1000.0, start_time=0.1, unit="N")
    model.connect("J.I", "b.S")
    model.connect("F.out", "b.F")
    result = model.simulate(stop_time=0.5, output_interval=0.01, **TIGHT)
    expected = [band_torque(f, w) for f, w in zip(result["F.out"], result["J.w"])]
    assert np.allclose(result["b.t"], expected, rtol=1e-8)
    assert result["b.t"][0] == pytest.approx(0.01 * 5.0)


# ---- Double-Shoe Brake ----------------------------------------------------------------------

@pytest.mark.parametrize("w0, force", [(50.0, 1000.0), (0.003, 1000.0), (-7.0, 400.0),
                                       (20.0, -500.0), (0.0, 1000.0)])
def test_double_shoe_brake_torque_matches_long_shoe_theory(w0, force):
    result = drum("DoubleShoeBrake", w0, force).simulate(stop_time=1e-3, **TIGHT)
    expected = shoe_torque(force, w0)
    assert result["b.t"][0] == pytest.approx(expected, rel=1e-9, abs=1e-12)
    assert result["b.power_dissipated"][0] == pytest.approx(expected * w0, rel=1e-9, abs=1e-15)


def test_double_shoe_brake_closed_forms_at_the_defaults():
    """The reference's closed forms at the defaults (theta_2 = 135 deg, theta_a = 90 deg)."""
    r_d, r_p, mu = 0.15, 0.125, 0.3
    t1, t2 = 5 * DEG, 135 * DEG
    m_n = r_p * r_d * ((t2 - t1) / 2 - (math.sin(2 * t2) - math.sin(2 * t1)) / 4)
    m_f = mu * r_d * (r_d * (math.cos(t1) - math.cos(t2))
                      + r_p / 4 * (math.cos(2 * t2) - math.cos(2 * t1)))
    c = 0.1 + r_p * math.cos(15 * DEG)
    p_a, p_b = 1000 * c / (m_n - m_f), 1000 * c / (m_n + m_f)
    torque = mu * (p_a + p_b) * r_d ** 2 * (math.cos(t1) - math.cos(t2)) + 0.01 * 100.0
    result = drum("DoubleShoeBrake", 100.0, 1000.0).simulate(stop_time=1e-3, **TIGHT)
    assert result["b.t"][0] == pytest.approx(torque, rel=1e-12)
    assert shoe_torque(1000.0, 100.0) == pytest.approx(torque, rel=1e-9)
    # the leading shoe carries more than the trailing one
    assert p_a / p_b == pytest.approx((m_n + m_f) / (m_n - m_f)) and p_a > 2 * p_b


def test_double_shoe_brake_short_shoes_and_other_geometry():
    """theta_2 below 90 deg: the pressure peaks at the lining's end (theta_a = theta_2)."""
    geometry = dict(drum_radius=200, actuator_location_radius=150, pin_location_radius=160,
                    pin_location_angle=0, shoe_beginning_angle=20, shoe_span_angle=60,
                    contact_friction_coefficient=0.4)
    result = drum("DoubleShoeBrake", 30.0, 600.0, **geometry).simulate(stop_time=1e-3, **TIGHT)
    expected = shoe_torque(600.0, 30.0, r_d=0.2, r_a=0.15, r_p=0.16, pin=0.0, begin=20 * DEG,
                           span=60 * DEG, mu_c=0.4)
    assert result["b.t"][0] == pytest.approx(expected, rel=1e-9)


def test_double_shoe_brake_torque_is_odd_in_the_velocity():
    forward = drum("DoubleShoeBrake", 12.0).simulate(stop_time=1e-3, **TIGHT)["b.t"][0]
    reverse = drum("DoubleShoeBrake", -12.0).simulate(stop_time=1e-3, **TIGHT)["b.t"][0]
    assert reverse == pytest.approx(-forward, rel=1e-12)


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_double_shoe_brake_stops_a_spinning_drum(solver):
    J, w0, force = 0.2, 60.0, 300.0
    settings, threshold = (dict(TIGHT), 0.01) if solver == "variable" else (FIXED, 1.0)
    coulomb = shoe_torque(force, 1e6) - 0.01 * 1e6  # full-friction torque, viscous removed
    stop = J / 0.01 * math.log((w0 + coulomb / 0.01) / (coulomb / 0.01))
    result = drum("DoubleShoeBrake", w0, force, inertia=J,
                  angular_velocity_threshold=threshold).simulate(
        stop_time=1.2 * stop, solver=solver, output_interval=1e-3, **settings)
    time, w = result.time, result["J.w"]
    fast = w > 2.0
    truth = (w0 + coulomb / 0.01) * np.exp(-0.01 * time[fast] / J) - coulomb / 0.01
    assert np.max(np.abs(w[fast] - truth)) < (1e-6 if solver == "variable" else 5e-3)
    assert abs(w[-1]) < 1e-6
    balance = result.energy_balance()
    # (backward Euler's energy error is of first order in the step)
    assert balance["relative_closure"] < (1e-6 if solver == "variable" else 5e-3)
    assert balance["dissipated"][-1] == pytest.approx(0.5 * J * w0 ** 2, rel=1e-6 if
                                                      solver == "variable" else 5e-3)


def test_self_locking_brake_stops_the_run_with_an_error():
    # with the default geometry A_N / A_F = 0.794: mu_C = 1 self-locks at full friction
    model = drum("DoubleShoeBrake", 10.0, contact_friction_coefficient=1.0, inertia=1.0)
    with pytest.raises(dt.SimulationError) as info:
        model.simulate(stop_time=0.1)
    message = str(info.value)
    assert "b:" in message and "self-locks" in message
    assert info.value.partial_result is not None
    # the same brake is fine with mu_C = 0.75 < 0.794
    result = drum("DoubleShoeBrake", 10.0, contact_friction_coefficient=0.75,
                  inertia=1e6).simulate(stop_time=1e-3)
    assert result["b.t"][0] == pytest.approx(shoe_torque(1000.0, 10.0, mu_c=0.75), rel=1e-6)


# ---- validation -----------------------------------------------------------------------------

@pytest.mark.parametrize("block, values, parameter, text", [
    ("BandBrake", dict(drum_radius=0), "drum_radius", "greater than zero, got 0"),
    ("BandBrake", dict(wrap_angle=-10), "wrap_angle", "greater than zero"),
    ("BandBrake", dict(viscous_friction_coefficient=-1), "viscous_friction_coefficient",
     "greater than or equal to zero"),
    ("BandBrake", dict(contact_friction_coefficient=0), "contact_friction_coefficient",
     "greater than zero"),
    ("BandBrake", dict(angular_velocity_threshold=0), "angular_velocity_threshold",
     "greater than zero"),
    ("DoubleShoeBrake", dict(drum_radius=-1), "drum_radius", "greater than zero"),
    ("DoubleShoeBrake", dict(actuator_location_radius=0), "actuator_location_radius",
     "greater than zero"),
    ("DoubleShoeBrake", dict(pin_location_radius=0), "pin_location_radius", "greater than zero"),
    ("DoubleShoeBrake", dict(pin_location_angle=-1), "pin_location_angle",
     "greater than or equal to zero"),
    ("DoubleShoeBrake", dict(shoe_beginning_angle=-1), "shoe_beginning_angle",
     "0 <= angle <= 180 deg - pin location angle (165 deg), got -1 deg"),
    ("DoubleShoeBrake", dict(shoe_beginning_angle=170), "shoe_beginning_angle",
     "(165 deg), got 170 deg"),
    ("DoubleShoeBrake", dict(shoe_span_angle=0), "shoe_span_angle",
     "0 < angle <= 180 deg - pin location angle - shoe beginning angle (160 deg), got 0 deg"),
    ("DoubleShoeBrake", dict(shoe_span_angle=161), "shoe_span_angle", "(160 deg), got 161 deg"),
    ("DoubleShoeBrake", dict(viscous_friction_coefficient=-1), "viscous_friction_coefficient",
     "greater than or equal to zero"),
    ("DoubleShoeBrake", dict(contact_friction_coefficient=0), "contact_friction_coefficient",
     "greater than zero"),
    ("DoubleShoeBrake", dict(angular_velocity_threshold=-1), "angular_velocity_threshold",
     "greater than zero"),
])
def test_validation_rules(block, values, parameter, text):
    with pytest.raises(dt.ParameterError) as info:
        drum(block, 1.0, **values).check()
    message = str(info.value)
    assert f"{block} block 'b'" in message and parameter in message and text in message


def test_the_largest_allowed_angles_are_accepted():
    drum("DoubleShoeBrake", 1.0, pin_location_angle=10, shoe_beginning_angle=160,
         shoe_span_angle=10).check()
    drum("DoubleShoeBrake", 1.0, shoe_beginning_angle=0, shoe_span_angle=165).check()


def test_fixed_step_warns_when_its_newton_iteration_does_not_converge(caplog):
    # a drum braked to rest with the default 0.01 rad/s threshold: at 0.5 ms the fixed-step
    # solver's three Newton iterations cannot follow the steep tanh near standstill and the
    # drum hangs at a few hundredths of a rad/s; the run says so and counts the steps
    model = dt.Model("hang")
    model.add("J", "Inertia", inertia=0.1, initial_velocity=10.0)
    model.add("brake", "BandBrake")
    model.add("F", "Constant", value=200.0, unit="N")
    model.connect("J.I", "brake.S")
    model.connect("F.out", "brake.F")
    with caplog.at_level(logging.WARNING, logger="drivetrain"):
        result = model.simulate(stop_time=1.0, solver="fixed", fixed_step=5e-4)
    assert re.search(r"had not converged at the end of \d+ of 2000 steps", caplog.text)
    assert result.stats["unconverged_steps"] > 0.1 * result.stats["steps"]
    assert result["J.w"][-1] > 0.01  # the hang the warning is about
    settled = model.simulate(stop_time=1.0)  # the variable step brings the drum to rest
    assert abs(settled["J.w"][-1]) < 0.01
