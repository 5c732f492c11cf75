"""Translational foundation blocks, checked against independent truths.

Closed-form solutions (free and damped oscillators, a force on a mass, a damper driven at a
known velocity, contact of a mass with a stop, wheel-and-axle dynamics), a separate ODE
integration with scipy (the no-pull contact law), the published reference trajectory of the
Modelica "Oscillator" example, energy balances, the defaults and rules of MODEL_FORMAT.md.
"""

import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import drivetrain as dt
from drivetrain.library import catalog

SHARED = pathlib.Path(__file__).resolve().parents[1].parent / "shared"
TIGHT = dict(relative_tolerance=1e-9, absolute_tolerance=1e-12)


# ---- the table of MODEL_FORMAT.md ("Foundation blocks") -----------------------------------

TABLE = {
    "Mass": (["M"], {"mass": (1.0, "kg"), "initial_velocity": (0.0, "m/s")}, ["v", "x"]),
    "TranslationalSpring": (["R", "C"], {"spring_rate": (1000.0, "N/m"),
                                         "initial_deformation": (0.0, "m")}, ["x", "v", "f"]),
    "TranslationalDamper": (["R", "C"], {"damping_coefficient": (100.0, "N/(m/s)")}, ["v", "f"]),
    "TranslationalHardStop": (["R", "C"], {
        "upper_bound": (0.1, "m"), "lower_bound": (-0.1, "m"),
        "contact_stiffness": (1e6, "N/m"), "contact_damping": (0.1, "N/(m/s)"),
        "contact_law": ("spring_damper", ("spring_damper", "no_pull")),
        "initial_relative_position": (0.0, "m")}, ["x", "v", "f"]),
    "TranslationalFriction": (["R", "C"], {
        "breakaway_friction_force": (25.0, "N"), "coulomb_friction_force": (20.0, "N"),
        "viscous_friction_coefficient": (100.0, "N/(m/s)"),
        "breakaway_friction_velocity": (0.1, "m/s")}, ["v", "f"]),
    "MechanicalTranslationalReference": (["V"], {}, []),
    "IdealForceSource": (["R", "C", "S"], {}, ["f", "v"]),
    "IdealTranslationalVelocitySource": (["R", "C", "S"],
                                         {"input_filter_time_constant": (0.0, "s")}, ["f", "v"]),
    "IdealTranslationalMotionSensor": (["R", "C", "V", "P"], {"initial_position": (0.0, "m")}, []),
    "IdealForceSensor": (["R", "C", "F"], {}, []),
    "WheelAndAxle": (["A", "P"], {"wheel_radius": (0.05, "m"),
                                  "mounting": ("axle_up", ("axle_up", "axle_down"))}, ["w", "v"]),
}
SIGNAL_UNITS = {("IdealForceSource", "S"): ("in", "N"),
                ("IdealTranslationalVelocitySource", "S"): ("in", "m/s"),
                ("IdealTranslationalMotionSensor", "V"): ("out", "m/s"),
                ("IdealTranslationalMotionSensor", "P"): ("out", "m"),
                ("IdealForceSensor", "F"): ("out", "N")}


def snake(name):
    return "".join("_" + c.lower() if c.isupper() else c for c in name).lstrip("_")


@pytest.mark.parametrize("type_name", sorted(TABLE))
def test_declarations_match_the_table(type_name):
    ports, parameters, _ = TABLE[type_name]
    module, folder = catalog.entries()[type_name]
    assert folder == "foundation/translational"
    assert module.rsplit(".", 1)[1] == snake(type_name)
    cls = catalog.load(type_name)
    assert [p.name for p in cls.ports] == ports
    for (owner, port), (direction, unit) in SIGNAL_UNITS.items():
        if owner == type_name:
            declaration = cls.port_declaration(port)
            assert declaration.is_signal and declaration.direction == direction
            assert declaration.unit == unit
    assert [d.name for d in cls.parameters] == list(parameters)
    block = cls("b")
    for name, (default, unit) in parameters.items():
        declaration = cls.declaration(name)
        if declaration.is_choice:
            assert declaration.default == default and declaration.options == unit
            assert block.values[name] == default
        else:
            assert declaration.default == default and declaration.unit == unit
            assert block.values[name] == pytest.approx(default)
    assert (cls.__doc__ or "").strip(), "every block documents its equations"


def test_every_table_variable_is_logged():
    """One model with every block; each variable of the table is a result column."""
    model = kitchen_sink()
    result = model.simulate(stop_time=0.05)
    for name, block in KITCHEN_BLOCKS.items():
        for variable in TABLE[block][2]:
            assert f"{name}.{variable}" in result.names
    for column in ("motion.V", "motion.P", "sensor.F", "stop.mode"):
        assert column in result.names


# ---- oscillators against closed form ------------------------------------------------------

def oscillator(m=2.0, k=50.0, d=0.0, v0=1.0, x0=0.1):
    model = dt.Model("translational_oscillator")
    model.add("mass", "Mass", mass=m, initial_velocity=v0)
    model.add("spring", "TranslationalSpring", spring_rate=k, initial_deformation=x0)
    model.add("damper", "TranslationalDamper", damping_coefficient=d)
    model.add("ground", "MechanicalTranslationalReference")
    model.connect("mass.M", "spring.R", "damper.R")
    model.connect("spring.C", "damper.C", "ground.V")
    return model


def oscillator_truth(t, m, k, d, v0, x0):
    """Deformation and velocity of m x'' + d x' + k x = 0, x(0) = x0, x'(0) = v0 (underdamped)."""
    sigma = d / (2 * m)
    wd = math.sqrt(k / m - sigma ** 2)
    a, b = x0, (v0 + sigma * x0) / wd
    decay = np.exp(-sigma * t)
    x = decay * (a * np.cos(wd * t) + b * np.sin(wd * t))
    v = decay * ((b * wd - sigma * a) * np.cos(wd * t) - (a * wd + sigma * b) * np.sin(wd * t))
    return x, v


@pytest.mark.parametrize("d", [0.0, 3.0])
def test_oscillator_variable_step_matches_closed_form(d):
    m, k, v0, x0 = 2.0, 50.0, 1.0, 0.1
    result = oscillator(m, k, d, v0, x0).simulate(stop_time=3.0, **TIGHT)
    x, v = oscillator_truth(result.time, m, k, d, v0, x0)
    amplitude = math.hypot(x0, v0 / math.sqrt(k / m))
    assert np.max(np.abs(result["spring.x"] - x)) < 1e-6 * amplitude
    assert np.max(np.abs(result["mass.v"] - v)) < 1e-6 * abs(v0)
    # the mass position starts at 0; the spring deformation at its initial value
    assert np.max(np.abs(result["mass.x"] - (x - x0))) < 1e-6 * amplitude
    # forces: the spring force acts on R as f = k x, the damper's as d v
    assert np.max(np.abs(result["spring.f"] - k * result["spring.x"])) < 1e-9 * k * amplitude
    assert np.max(np.abs(result["damper.f"] - d * result["damper.v"])) <= 1e-9 * (1 + d)
    assert np.allclose(result["damper.v"], result["mass.v"], atol=1e-12)
    balance = result.energy_balance()
    assert balance["relative_closure"] < 1e-6


@pytest.mark.parametrize("d", [0.0, 3.0])
def test_oscillator_trapezoidal_matches_closed_form(d):
    m, k, v0, x0 = 2.0, 50.0, 1.0, 0.1
    result = oscillator(m, k, d, v0, x0).simulate(stop_time=3.0, solver="fixed", fixed_step=1e-3,
                                                  local_solver="trapezoidal")
    x, v = oscillator_truth(result.time, m, k, d, v0, x0)
    amplitude = math.hypot(x0, v0 / math.sqrt(k / m))
    # second order: phase error about (w h)^2 / 12 per radian, ~4e-5 here
    assert np.max(np.abs(result["spring.x"] - x)) < 2e-4 * amplitude
    assert np.max(np.abs(result["mass.v"] - v)) < 2e-4 * abs(v0) * 5
    assert result.energy_balance()["relative_closure"] < 1e-3


def test_backward_euler_numerical_damping_is_measured_and_shown_by_the_energy_balance(
        record_property):
    """Backward Euler damps an undamped oscillator: each step multiplies the energy by
    1/(1 + (w h)^2).  The measured equivalent damping ratio is reported, and the lost energy
    shows up as a closure error of the energy balance (it is not hidden)."""
    m, k, h, stop = 1.0, 100.0, 1e-3, 5.0
    w = math.sqrt(k / m)
    result = oscillator(m, k, 0.0, 1.0, 0.0).simulate(stop_time=stop, solver="fixed",
                                                      fixed_step=h,
                                                      local_solver="backward_euler")
    energy = 0.5 * m * result["mass.v"] ** 2 + 0.5 * k * result["spring.x"] ** 2
    ratio = energy[-1] / energy[0]
    measured_zeta = -math.log(ratio) / (2 * w * (result.time[-1] - result.time[0]))
    predicted_zeta = math.log(1 + (w * h) ** 2) / (2 * w * h)   # ~ w h / 2
    record_property("backward_euler_damping_ratio", float(measured_zeta))
    print(f"backward Euler, h = {h:g} s, w = {w:g} rad/s: energy ratio after {stop:g} s "
          f"{ratio:.4f}, equivalent damping ratio {measured_zeta:.5f} "
          f"(theory {predicted_zeta:.5f})")
    assert ratio < 0.7                                 # it is damping, clearly
    assert np.all(np.diff(energy) <= 1e-12)            # monotonically
    assert measured_zeta == pytest.approx(predicted_zeta, rel=0.02)
    balance = result.energy_balance()
    assert np.max(np.abs(balance["supplied"])) == 0.0
    assert np.max(np.abs(balance["dissipated"])) == 0.0
    # the loss is visible: closure = energy that vanished numerically
    assert balance["closure"][-1] == pytest.approx(energy[0] - energy[-1], rel=1e-9)
    assert balance["relative_closure"] > 0.3


# ---- sources and sensors -----------------------------------------------------------------

def force_on_mass(force=3.0, m=0.5, with_sensors=True):
    model = dt.Model("force_on_mass")
    model.add("cmd", "Constant", value=force, unit="N")
    model.add("src", "IdealForceSource")
    model.add("mass", "Mass", mass=m)
    model.add("ground", "MechanicalTranslationalReference")
    model.connect("cmd.out", "src.S")
    model.connect("src.C", "ground.V")
    if with_sensors:
        model.add("sensor", "IdealForceSensor")
        model.add("motion", "IdealTranslationalMotionSensor", initial_position=0.25)
        model.connect("src.R", "sensor.R")
        model.connect("sensor.C", "mass.M", "motion.R")
        model.connect("motion.C", "ground.V")
    else:
        model.connect("src.R", "mass.M")
    return model


@pytest.mark.parametrize("with_sensors", [False, True])
def test_force_step_on_mass_accelerates_uniformly(with_sensors):
    force, m = 3.0, 0.5
    result = force_on_mass(force, m, with_sensors).simulate(stop_time=2.0, **TIGHT)
    t = result.time
    assert np.allclose(result["mass.v"], force * t / m, rtol=1e-8, atol=1e-10)
    assert np.allclose(result["mass.x"], force * t ** 2 / (2 * m), rtol=1e-8, atol=1e-10)
    assert np.allclose(result["src.f"], force) and np.allclose(result["src.v"], result["mass.v"])
    assert np.allclose(result["src.R.f"], -force)      # the source acts with +F on R
    balance = result.energy_balance()
    assert balance["supplied"][-1] == pytest.approx(0.5 * m * (force * 2.0 / m) ** 2, rel=1e-7)
    assert balance["relative_closure"] < 1e-6
    if with_sensors:
        # the force sensor is rigid and reads the force passed to the mass; the motion sensor
        # transmits nothing and reads the mass's motion (position from its initial value)
        assert np.allclose(result["sensor.F"], force, rtol=1e-10)
        assert np.allclose(result["motion.V"], result["mass.v"], rtol=1e-10, atol=1e-12)
        assert np.allclose(result["motion.P"], 0.25 + result["mass.x"], rtol=1e-8, atol=1e-10)
        assert np.allclose(result["motion.R.f"], 0.0) and np.allclose(result["motion.C.f"], 0.0)


def velocity_source_model(tau=0.0, d=7.0, m=None, amplitude=0.3, frequency=2.0):
    model = dt.Model("velocity_source")
    model.add("cmd", "Sine", amplitude=amplitude, frequency=frequency, unit="m/s")
    model.add("src", "IdealTranslationalVelocitySource", input_filter_time_constant=tau)
    model.add("damper", "TranslationalDamper", damping_coefficient=d)
    model.add("ground", "MechanicalTranslationalReference")
    model.connect("cmd.out", "src.S")
    model.connect("src.C", "damper.C", "ground.V")
    if m is None:
        model.connect("src.R", "damper.R")
    else:
        model.add("mass", "Mass", mass=m)
        model.connect("src.R", "damper.R", "mass.M")
    return model


def test_velocity_source_driving_a_damper_gives_d_times_v():
    d, amplitude, w = 7.0, 0.3, 4 * math.pi
    # fixed-step rows are solved exactly (variable-step rows are interpolated by the integrator)
    exact = velocity_source_model(d=d).simulate(stop_time=1.0, solver="fixed", fixed_step=1e-3)
    command = amplitude * np.sin(w * exact.time)
    for name in ("src.v", "damper.v"):
        assert np.allclose(exact[name], command, rtol=0, atol=1e-14)
    assert np.allclose(exact["damper.f"], d * command, rtol=0, atol=1e-13)
    # the source pushes R forward with the force the damper resists with
    assert np.allclose(exact["src.f"], d * command, rtol=0, atol=1e-13)
    result = velocity_source_model(d=d).simulate(stop_time=1.0)
    command = amplitude * np.sin(w * result.time)
    assert np.allclose(result["src.v"], command, rtol=0, atol=1e-6 * amplitude)
    assert np.allclose(result["src.f"], d * command, rtol=0, atol=1e-6 * d * amplitude)
    for balance in (exact.energy_balance(), result.energy_balance()):
        assert np.allclose(balance["supplied"], balance["dissipated"], atol=1e-6 * balance["scale"])


def test_velocity_source_on_a_mass_uses_the_signal_derivative():
    """tau = 0: v = S exactly, so the source force is m dS/dt + d S (index reduction)."""
    d, m, amplitude, w = 7.0, 2.0, 0.3, 4 * math.pi
    result = velocity_source_model(d=d, m=m).simulate(stop_time=1.0, **TIGHT)
    t = result.time
    expected = d * amplitude * np.sin(w * t) + m * amplitude * w * np.cos(w * t)
    assert np.max(np.abs(result["src.f"] - expected)) < 1e-6 * np.max(np.abs(expected))
    assert result.energy_balance()["relative_closure"] < 1e-6


def test_filtered_velocity_source_follows_a_first_order_lag():
    tau, d, m, amplitude, w = 0.05, 7.0, 2.0, 0.3, 4 * math.pi
    model = velocity_source_model(tau=tau, d=d, m=m)
    # (tolerances as tight as 1e-9/1e-12 make IDA crawl here: see the report on the error test
    # of dummy derivatives)
    result = model.simulate(stop_time=1.0, relative_tolerance=1e-7, absolute_tolerance=1e-10)
    t = result.time
    # tau v' + v = A sin(w t), v(0) = 0
    v = amplitude / (1 + (w * tau) ** 2) * (np.sin(w * t) - w * tau * np.cos(w * t)
                                             + w * tau * np.exp(-t / tau))
    assert np.max(np.abs(result["src.v"] - v)) < 5e-8
    assert np.max(np.abs(result["mass.v"] - v)) < 5e-8
    assert result.energy_balance()["relative_closure"] < 2e-6
    # another non-zero time constant is a new number, not a new structure; zero is
    compiled = model.compile()
    model.set("src.input_filter_time_constant", 0.2)
    assert model.compile() is compiled
    model.set("src.input_filter_time_constant", 0.0)
    assert model.compile() is not compiled


def test_filtered_velocity_source_starts_settled_and_conflicts_are_reported():
    model = dt.Model("settled")
    model.add("cmd", "Constant", value=0.4, unit="m/s")
    model.add("src", "IdealTranslationalVelocitySource", input_filter_time_constant="100 ms")
    model.add("damper", "TranslationalDamper", damping_coefficient=5.0)
    model.add("mass", "Mass", mass=1.0)
    model.add("ground", "MechanicalTranslationalReference")
    model.connect("cmd.out", "src.S")
    model.connect("src.R", "damper.R", "mass.M")
    model.connect("src.C", "damper.C", "ground.V")
    result = model.simulate(stop_time=0.5)
    assert np.allclose(result["src.v"], 0.4, rtol=1e-9)   # v(0) = S(0): nothing to filter
    assert np.allclose(result["src.f"], 5.0 * 0.4, rtol=1e-8)
    model.set("mass.initial_velocity", 1.0)                # a must that contradicts v(0) = S(0)
    with pytest.raises(dt.InitializationError):
        model.simulate(stop_time=0.1)


# ---- friction ----------------------------------------------------------------------------

def friction_truth(v, brk=25.0, coul=20.0, visc=100.0, v_brk=0.1):
    v_st, v_coul = v_brk * math.sqrt(2), v_brk / 10
    return (math.sqrt(2 * math.e) * (brk - coul) * np.exp(-(v / v_st) ** 2) * (v / v_st)
            + coul * np.tanh(v / v_coul) + visc * v)


def test_friction_curve_at_operating_points():
    model = dt.Model("friction")
    model.add("cmd", "Sine", amplitude=0.5, frequency=1.0, unit="m/s")
    model.add("src", "IdealTranslationalVelocitySource")
    model.add("friction", "TranslationalFriction")
    model.add("ground", "MechanicalTranslationalReference")
    model.connect("cmd.out", "src.S")
    model.connect("src.R", "friction.R")
    model.connect("src.C", "friction.C", "ground.V")
    # fixed-step rows are solved, not interpolated: the curve holds to rounding on each row
    result = model.simulate(stop_time=1.0, solver="fixed", fixed_step=1e-3)
    v = result["friction.v"]
    assert np.allclose(v, 0.5 * np.sin(2 * math.pi * result.time), atol=1e-12)
    assert np.allclose(result["friction.f"], friction_truth(v), rtol=1e-12, atol=1e-12)
    assert np.allclose(result["friction.power_dissipated"], result["friction.f"] * v, rtol=1e-12)
    assert np.allclose(result["friction.R.f"], result["friction.f"])
    assert np.allclose(result["friction.C.f"], -result["friction.f"])
    # the curve's landmarks: F_brk + c v_brk at the breakaway velocity (tanh(10) ~ 1), odd
    assert friction_truth(0.1) == pytest.approx(25.0 + 100.0 * 0.1, abs=1e-7)
    assert friction_truth(-0.3) == pytest.approx(-friction_truth(0.3))
    balance = result.energy_balance()
    assert np.all(np.diff(balance["dissipated"]) >= -1e-12)
    assert np.allclose(balance["supplied"], balance["dissipated"], atol=1e-6 * balance["scale"])


def test_friction_parameters_change_without_recompiling():
    model = dt.Model("friction_values")
    model.add("cmd", "Constant", value=0.2, unit="m/s")
    model.add("src", "IdealTranslationalVelocitySource")
    model.add("friction", "TranslationalFriction", breakaway_friction_force=40,
              coulomb_friction_force=10, viscous_friction_coefficient="2 N*s/m",
              breakaway_friction_velocity="50 mm/s")
    model.add("ground", "MechanicalTranslationalReference")
    model.connect("cmd.out", "src.S")
    model.connect("src.R", "friction.R")
    model.connect("src.C", "friction.C", "ground.V")
    compiled = model.compile()
    result = model.simulate(stop_time=0.01)
    assert result["friction.f"][-1] == pytest.approx(
        friction_truth(0.2, 40.0, 10.0, 2.0, 0.05), rel=1e-12)
    model.set("friction.viscous_friction_coefficient", 5.0)
    assert model.compile() is compiled
    result = model.simulate(stop_time=0.01)
    assert result["friction.f"][-1] == pytest.approx(
        friction_truth(0.2, 40.0, 10.0, 5.0, 0.05), rel=1e-12)


# ---- hard stop ---------------------------------------------------------------------------

def impact_model(v0=1.3, k=1e4, c=20.0, law="spring_damper", m=1.0, **stop):
    model = dt.Model("impact")
    model.add("mass", "Mass", mass=m, initial_velocity=v0)
    model.add("stop", "TranslationalHardStop", contact_stiffness=k, contact_damping=c,
              contact_law=law, **stop)
    model.add("ground", "MechanicalTranslationalReference")
    model.connect("mass.M", "stop.R")
    model.connect("stop.C", "ground.V")
    return model


def events_of(result, block="stop"):
    return [(e.time, e.change) for e in result.events if e.block == block]


def test_hard_stop_impact_with_damping_matches_closed_form():
    """Free flight at v0 to the upper bound, then m p'' + c p' + k p = 0 from p = 0, p' = v0
    until p = 0 again: contact lasts pi/wd and the rebound speed is v0 exp(-sigma pi/wd)."""
    m, k, c, v0, upper = 1.0, 1e4, 20.0, 1.3, 0.1
    result = impact_model(v0, k, c).simulate(stop_time=0.3, output_interval=1e-3, **TIGHT)
    sigma = c / (2 * m)
    wd = math.sqrt(k / m - sigma ** 2)
    t_in = upper / v0
    t_out = t_in + math.pi / wd
    v_out = -v0 * math.exp(-sigma * math.pi / wd)
    events = events_of(result)
    assert [what for _, what in events][:2] == ["mode free -> upper contact",
                                                "mode upper contact -> free"]
    assert events[0][0] == pytest.approx(t_in, abs=1e-9)
    assert events[1][0] == pytest.approx(t_out, abs=1e-8)
    # event rows are in the result (values after the event)
    for t_event, _ in events[:2]:
        assert np.min(np.abs(result.time - t_event)) < 1e-12
    t, v, x = result.time, result["mass.v"], result["stop.x"]
    free_before = t < t_in - 1e-9
    assert np.allclose(v[free_before], v0, rtol=1e-9)
    assert np.allclose(result["stop.f"][free_before], 0.0)
    contact = (t > t_in + 1e-9) & (t < t_out - 1e-9)
    tc = t[contact] - t_in
    penetration = v0 / wd * np.exp(-sigma * tc) * np.sin(wd * tc)
    assert np.max(np.abs(x[contact] - upper - penetration)) < 1e-7 * v0 / wd
    assert np.all(result["stop.mode"][contact] == 1)
    assert np.allclose(result["stop.power_dissipated"][contact], c * v[contact] ** 2, rtol=1e-6)
    assert np.all(result["stop.power_dissipated"][~contact & (np.abs(t - t_in) > 1e-9)
                                                  & (np.abs(t - t_out) > 1e-9)] == 0.0)
    after = (t > t_out + 1e-9) & (t < 0.3)
    assert np.allclose(v[after], v_out, rtol=1e-6)
    assert np.allclose(result["stop.f"][after], 0.0)
    # the energy lost is exactly what the contact damping dissipated
    balance = result.energy_balance()
    lost = 0.5 * m * (v0 ** 2 - v_out ** 2)
    assert balance["dissipated"][-1] == pytest.approx(lost, rel=1e-6)
    assert balance["relative_closure"] < 1e-6


def test_hard_stop_without_damping_rebounds_elastically_on_both_bounds():
    m, k, v0, upper, lower = 1.0, 1e4, 1.3, 0.1, -0.1
    result = impact_model(v0, k, 0.0).simulate(stop_time=0.5, output_interval=1e-3, **TIGHT)
    duration = math.pi * math.sqrt(m / k)
    t1 = upper / v0
    t2 = t1 + duration
    t3 = t2 + (upper - lower) / v0
    t4 = t3 + duration
    expected = [(t1, "mode free -> upper contact"), (t2, "mode upper contact -> free"),
                (t3, "mode free -> lower contact"), (t4, "mode lower contact -> free")]
    events = events_of(result)
    for (t_event, what), (t_true, what_true) in zip(events, expected):
        assert what == what_true
        assert t_event == pytest.approx(t_true, abs=1e-7)
    between = (result.time > t2 + 1e-6) & (result.time < t3 - 1e-6)
    assert np.allclose(result["mass.v"][between], -v0, rtol=1e-6)
    after = (result.time > t4 + 1e-6) & (result.time < t4 + 0.05)
    assert np.allclose(result["mass.v"][after], v0, rtol=1e-6)
    balance = result.energy_balance()
    assert np.max(np.abs(balance["dissipated"])) < 1e-12
    assert balance["relative_closure"] < 1e-6


def no_pull_truth(m, k, c, v0):
    """Contact duration and exit velocity of the no-pull law, integrated by scipy."""
    from scipy.integrate import solve_ivp

    def rhs(t, y):
        p, v = y
        spring = k * max(p, 0.0)
        force = spring + min(max(c * v, -spring), spring)
        return [v, -force / m]

    def leave(t, y):
        return y[0]

    leave.terminal, leave.direction = True, -1
    solution = solve_ivp(rhs, (0.0, 1.0), [0.0, v0], events=leave, rtol=1e-12, atol=1e-15,
                         method="DOP853", first_step=1e-8)
    return float(solution.t_events[0][0]), float(solution.y_events[0][0][1])


def test_no_pull_contact_never_pulls_and_matches_an_independent_integration():
    m, k, c, v0, upper = 1.0, 1e4, 60.0, 1.3, 0.1
    result = impact_model(v0, k, c, law="no_pull", lower_bound=-10.0).simulate(
        stop_time=0.2, output_interval=2e-4, **TIGHT)
    duration, v_out = no_pull_truth(m, k, c, v0)
    events = events_of(result)
    assert [what for _, what in events] == ["mode free -> upper contact",
                                            "mode upper contact -> free"]
    assert events[1][0] - events[0][0] == pytest.approx(duration, abs=1e-7)
    after = result.time > events[1][0] + 1e-9
    assert np.allclose(result["mass.v"][after], v_out, rtol=1e-6)
    contact = result["stop.mode"] == 1
    f = result["stop.f"][contact]
    assert np.all(f >= -1e-9)                          # never pulls
    # the damping part is capped by the spring part: 0 <= f <= 2 k p
    p = result["stop.x"][contact] - upper
    assert np.all(f <= 2 * k * p * (1 + 1e-9) + 1e-9)
    # just before release the force has gone to zero with the penetration
    assert abs(f[-1]) < 2 * k * abs(p[-1]) + 1e-6
    # a spring-damper with the same c pulls at separation: the no-pull law keeps more energy
    sd = impact_model(v0, k, c, lower_bound=-10.0).simulate(stop_time=0.2, **TIGHT)
    assert np.min(sd["stop.f"]) < -0.5 * c * abs(v_out)
    assert abs(v_out) > abs(sd["mass.v"][-1])
    balance = result.energy_balance()
    assert balance["dissipated"][-1] == pytest.approx(0.5 * m * (v0 ** 2 - v_out ** 2), rel=1e-6)
    assert balance["relative_closure"] < 1e-6


def test_hard_stop_may_start_in_contact_and_be_one_sided():
    """x(0) = 0.12 beyond the upper bound 0.1: in contact from t = 0, pushed out following the
    damped oscillator from p = 0.02, p' = 0; the far lower bound is never reached."""
    m, k, c, p0 = 1.0, 1e4, 20.0, 0.02
    model = impact_model(0.0, k, c, initial_relative_position=0.12, lower_bound=-1e3)
    result = model.simulate(stop_time=0.5, output_interval=1e-3, **TIGHT)
    assert result["stop.mode"][0] == 1
    assert result["stop.x"][0] == pytest.approx(0.12)
    events = events_of(result)
    assert events[0] == (0.0, "mode free -> upper contact")
    assert [what for _, what in events] == ["mode free -> upper contact",
                                            "mode upper contact -> free"]
    sigma = c / (2 * m)
    wd = math.sqrt(k / m - sigma ** 2)
    # p(t) = p0 e^(-sigma t) (cos wd t + sigma/wd sin wd t) reaches 0 where tan(wd t) = -wd/sigma
    t_out = (math.pi - math.atan(wd / sigma)) / wd
    assert events[1][0] == pytest.approx(t_out, abs=1e-8)
    contact = result.time < t_out - 1e-9
    tc = result.time[contact]
    p = p0 * np.exp(-sigma * tc) * (np.cos(wd * tc) + sigma / wd * np.sin(wd * tc))
    assert np.max(np.abs(result["stop.x"][contact] - 0.1 - p)) < 1e-8
    v_out = -p0 * (sigma ** 2 + wd ** 2) / wd * math.exp(-sigma * t_out) * math.sin(wd * t_out)
    assert result["mass.v"][-1] == pytest.approx(v_out, rel=1e-6)
    assert result.energy_balance()["relative_closure"] < 1e-6


@pytest.mark.parametrize("method", ["trapezoidal", "backward_euler"])
def test_hard_stop_events_with_the_fixed_step_solver(method):
    """Contact and release are decided at the step after the crossing."""
    h, v0 = 1e-4, 1.3
    result = impact_model(v0, 1e4, 20.0).simulate(stop_time=0.2, solver="fixed", fixed_step=h,
                                                  local_solver=method)
    events = events_of(result)
    assert [what for _, what in events] == ["mode free -> upper contact",
                                            "mode upper contact -> free"]
    t_in = 0.1 / v0
    t_out = t_in + math.pi / math.sqrt(1e4 - 100.0)
    assert t_in <= events[0][0] <= t_in + h * 1.001
    assert abs(events[1][0] - t_out) <= 3 * h


def piecewise_truth(m, ks, k, c, v0, upper, lower, stop_time):
    """Event times of a mass on a spring (rate ks) against a spring-damper stop, integrated
    region by region with scipy (an independent implementation of the same physics)."""
    from scipy.integrate import solve_ivp

    def rhs(region):
        def f(t, y):
            x, v = y
            contact = 0.0
            if region == 1:
                contact = k * (x - upper) + c * v
            elif region == -1:
                contact = k * (x - lower) + c * v
            return [v, -(ks * x + contact) / m]
        return f

    def crossing(bound, direction):
        def g(t, y):
            return y[0] - bound
        g.terminal, g.direction = True, direction
        return g

    t, y, region, events = 0.0, [0.0, v0], 0, []
    while t < stop_time:
        if region == 0:
            watch = [crossing(upper, 1), crossing(lower, -1)]
        else:
            watch = [crossing(upper if region == 1 else lower, -region)]
        solution = solve_ivp(rhs(region), (t, stop_time), y, events=watch, rtol=1e-12,
                             atol=1e-14, method="DOP853", max_step=1e-3)
        hits = [(te[0], i) for i, te in enumerate(solution.t_events) if te.size]
        if not hits:
            break
        t, which = min(hits)
        y = solution.y_events[which][0]
        region = (1 if which == 0 else -1) if region == 0 else 0
        events.append((t, region))
    return events


STIFF = dict(m=2.0, ks=50.0, k=1e5, c=30.0, v0=0.5, upper=0.0301, lower=-0.01)


def stiff_contact_result(m, ks, k, c, v0, upper, lower):
    model = dt.Model("stiff_contact")
    model.add("mass", "Mass", mass=m, initial_velocity=v0)
    model.add("spring", "TranslationalSpring", spring_rate=ks)
    model.add("stop", "TranslationalHardStop", upper_bound=upper, lower_bound=lower,
              contact_stiffness=k, contact_damping=c)
    model.add("ground", "MechanicalTranslationalReference")
    model.connect("mass.M", "spring.R", "stop.R")
    model.connect("spring.C", "stop.C", "ground.V")
    return model.simulate(stop_time=0.3, **TIGHT)


def test_stiff_contact_beside_a_spring_matches_a_piecewise_integration():
    """A stiff damped stop with a spring in parallel: each contact and release happens once,
    at the times a region-by-region scipy integration gives (regression: the state
    projection after the mode change must not switch the contact straight back off)."""
    result = stiff_contact_result(**STIFF)
    truth = piecewise_truth(stop_time=0.3, **STIFF)
    events = events_of(result)
    labels = {1: "upper contact", -1: "lower contact", 0: "free"}
    assert len(events) == len(truth) >= 4
    previous = "free"
    for (t_event, what), (t_true, region) in zip(events, truth):
        assert what == f"mode {previous} -> {labels[region]}"
        # 1e-5 s, not 1e-7: the core's projection at each contact shifts the stop's x by
        # ~4e-7 m (see test_projection_keeps_unconstrained_states below)
        assert t_event == pytest.approx(t_true, abs=1e-5)
        previous = labels[region]
    assert result.energy_balance()["relative_closure"] < 1e-6


def test_projection_keeps_unconstrained_states():
    result = stiff_contact_result(**STIFF)
    drift = result["stop.x"] - result["mass.x"]     # both integrate the same velocity
    assert np.max(np.abs(drift)) < 1e-9


def test_contact_exactly_at_an_output_time():
    """Regression: a contact located within rounding of an output time (0.1 m at 1 m/s, output
    every 1 ms) once made IDA fail with 'tout too close to t0'."""
    result = impact_model(1.0, 1e4, 20.0).simulate(stop_time=0.2, output_interval=1e-3)
    events = events_of(result)
    assert [what for _, what in events][:2] == ["mode free -> upper contact",
                                                "mode upper contact -> free"]
    assert events[0][0] == pytest.approx(0.1, abs=1e-9)
    assert np.all(np.diff(result.time) > 0)


# ---- wheel and axle ----------------------------------------------------------------------

@pytest.mark.parametrize("mounting, sign", [("axle_up", 1.0), ("axle_down", -1.0)])
def test_wheel_and_axle_kinematics_and_power(mounting, sign):
    """A force F on a mass at P, an inertia J on A: (m + J/r^2) dv/dt = F for both mountings
    (with the wrong torque sign it would be m - J/r^2), and w = sign * v / r."""
    F, m, J, r = 2.0, 3.0, 0.02, 0.1
    model = dt.Model("wheel")
    model.add("cmd", "Constant", value=F, unit="N")
    model.add("src", "IdealForceSource")
    model.add("mass", "Mass", mass=m)
    model.add("wheel", "WheelAndAxle", wheel_radius=r, mounting=mounting)
    model.add("J", "Inertia", inertia=J)
    model.add("ground", "MechanicalTranslationalReference")
    model.connect("cmd.out", "src.S")
    model.connect("src.R", "mass.M", "wheel.P")
    model.connect("src.C", "ground.V")
    model.connect("wheel.A", "J.I")
    result = model.simulate(stop_time=1.0, **TIGHT)
    t = result.time
    v = F * t / (m + J / r ** 2)
    assert np.allclose(result["mass.v"], v, rtol=1e-8, atol=1e-12)
    assert np.allclose(result["wheel.v"], v, rtol=1e-8, atol=1e-12)
    assert np.allclose(result["wheel.w"], sign * v / r, rtol=1e-8, atol=1e-12)
    assert np.allclose(result["J.w"], sign * v / r, rtol=1e-8, atol=1e-12)
    torque, force = result["wheel.A.t"], result["wheel.P.f"]
    assert np.allclose(torque, -sign * r * force, rtol=1e-10, atol=1e-12)
    power = torque * result["wheel.A.w"] + force * result["wheel.P.v"]
    assert np.max(np.abs(power)) < 1e-10
    assert result.energy_balance()["relative_closure"] < 1e-6


def test_wheel_and_axle_transmits_a_rotational_damper():
    """An inertia spinning at w0 on A, a mass and a damper at P: effective inertia J + m r^2,
    effective damping d r^2, so w = w0 exp(-d r^2 t / (J + m r^2))."""
    m, J, r, d, w0 = 3.0, 0.02, 0.1, 4.0, 10.0
    for mounting, sign in (("axle_up", 1.0), ("axle_down", -1.0)):
        model = dt.Model("wheel_damper")
        model.add("J", "Inertia", inertia=J, initial_velocity=w0)
        model.add("wheel", "WheelAndAxle", wheel_radius=f"{r * 1000} mm", mounting=mounting)
        model.add("mass", "Mass", mass=m)
        model.add("damper", "TranslationalDamper", damping_coefficient=d)
        model.add("ground", "MechanicalTranslationalReference")
        model.connect("J.I", "wheel.A")
        model.connect("wheel.P", "mass.M", "damper.R")
        model.connect("damper.C", "ground.V")
        result = model.simulate(stop_time=2.0, **TIGHT)
        w = w0 * np.exp(-d * r ** 2 * result.time / (J + m * r ** 2))
        assert np.allclose(result["J.w"], w, rtol=1e-7)
        assert np.allclose(result["mass.v"], sign * r * w, rtol=1e-7)
        assert result.energy_balance()["relative_closure"] < 1e-6


# ---- energy balance of a network with every kind of element -------------------------------

KITCHEN_BLOCKS = {
    "mass1": "Mass", "mass2": "Mass", "spring": "TranslationalSpring",
    "damper": "TranslationalDamper", "friction": "TranslationalFriction",
    "stop": "TranslationalHardStop", "ground": "MechanicalTranslationalReference",
    "force": "IdealForceSource", "vsrc": "IdealTranslationalVelocitySource",
    "motion": "IdealTranslationalMotionSensor", "sensor": "IdealForceSensor",
    "wheel": "WheelAndAxle",
}


def kitchen_sink(with_stop=True):
    """A sine force on mass1 (through a force sensor), spring and damper to ground; friction
    from mass1 to mass2; mass2 on a wheel with an inertia and (optionally) a wide hard stop; a
    filtered velocity source pushing mass2 through a spring."""
    model = dt.Model("kitchen_sink")
    model.add("sine", "Sine", amplitude=30.0, frequency=2.0, unit="N")
    model.add("force", "IdealForceSource")
    model.add("sensor", "IdealForceSensor")
    model.add("mass1", "Mass", mass=1.0, initial_velocity=0.2)
    model.add("spring", "TranslationalSpring", spring_rate=400.0, initial_deformation=0.01)
    model.add("damper", "TranslationalDamper", damping_coefficient=2.0)
    model.add("friction", "TranslationalFriction", breakaway_friction_force=3.0,
              coulomb_friction_force=2.0, viscous_friction_coefficient=1.0,
              breakaway_friction_velocity=1.0)
    model.add("mass2", "Mass", mass=2.0)
    model.add("wheel", "WheelAndAxle", wheel_radius=0.2, mounting="axle_down")
    model.add("J", "Inertia", inertia=0.05)
    model.add("vcmd", "Sine", amplitude=0.1, frequency=1.0, unit="m/s")
    model.add("vsrc", "IdealTranslationalVelocitySource", input_filter_time_constant=0.01)
    model.add("coupling", "TranslationalSpring", spring_rate=50.0)
    model.add("motion", "IdealTranslationalMotionSensor")
    model.add("ground", "MechanicalTranslationalReference")
    model.connect("sine.out", "force.S")
    model.connect("vcmd.out", "vsrc.S")
    model.connect("force.R", "sensor.R")
    model.connect("sensor.C", "mass1.M", "spring.R", "damper.R", "friction.R", "motion.R")
    model.connect("friction.C", "mass2.M", "wheel.P", "coupling.R")
    model.connect("wheel.A", "J.I")
    model.connect("coupling.C", "vsrc.R")
    model.connect("ground.V", "force.C", "spring.C", "damper.C", "vsrc.C", "motion.C")
    if with_stop:
        model.add("stop", "TranslationalHardStop", upper_bound=0.03, lower_bound=-0.01,
                  contact_stiffness=1e5, contact_damping=30.0)
        model.connect("mass2.M", "stop.R")
        model.connect("stop.C", "ground.V")
    return model


def test_energy_balance_closes_with_the_variable_step_solver():
    result = kitchen_sink().simulate(stop_time=2.0, **TIGHT)
    balance = result.energy_balance()
    print(f"variable step: relative closure {balance['relative_closure']:.2e}, "
          f"scale {balance['scale']:.3g} J, {len(result.events)} events")
    assert len(events_of(result)) >= 2                  # the stop is hit
    assert balance["relative_closure"] < 1e-6
    assert np.all(np.diff(balance["dissipated"]) >= -1e-9)


def test_energy_balance_closes_with_trapezoidal_at_1ms():
    """Without the stiff stop (a contact decided one step late creates spring energy at the
    1 ms step) the trapezoidal rule at 1 ms keeps the balance to 1e-3 of its scale."""
    result = kitchen_sink(with_stop=False).simulate(stop_time=2.0, solver="fixed",
                                                    fixed_step=1e-3, local_solver="trapezoidal")
    balance = result.energy_balance()
    print(f"trapezoidal 1 ms: relative closure {balance['relative_closure']:.2e}")
    assert balance["relative_closure"] < 1e-3


# ---- the published reference: Modelica's Oscillator --------------------------------------

def test_oscillator_reference_case(tmp_path, both_paths):
    reference = SHARED / "reference"
    if not reference.is_dir():
        pytest.skip("../shared/reference is not present")
    import yaml

    settings = yaml.safe_load((reference / "Oscillator.yaml").read_text())["simulation"]
    model = dt.Model("Oscillator")
    model.add("ground", "MechanicalTranslationalReference")
    for i in (1, 2):
        model.add(f"sine{i}", "Sine", amplitude=1, frequency=15.9155, unit="N")
        model.add(f"force{i}", "IdealForceSource")
        model.add(f"mass{i}", "Mass", mass=1, initial_velocity=0)
        model.add(f"spring{i}", "TranslationalSpring", spring_rate=1.0e4, initial_deformation=0)
    model.add("damper1", "TranslationalDamper", damping_coefficient=10)
    model.connect("sine1.out", "force1.S")
    model.connect("sine2.out", "force2.S")
    model.connect("force1.R", "mass1.M", "spring1.R")
    model.connect("force2.R", "mass2.M", "spring2.R", "damper1.R")
    model.connect("ground.V", "force1.C", "force2.C", "spring1.C", "spring2.C", "damper1.C")
    result = model.simulate(stop_time=float(settings["stop_time"]), solver=settings["solver"],
                            relative_tolerance=float(settings["relative_tolerance"]),
                            absolute_tolerance=float(settings["absolute_tolerance"]),
                            output_interval=float(settings["output_interval"]))
    csv = result.to_csv(tmp_path / "Oscillator.csv")
    run = subprocess.run([sys.executable, str(SHARED / "tools" / "compare_reference.py"),
                          str(reference / "Oscillator.compare.json"), str(csv)],
                         capture_output=True, text=True)
    print(run.stdout)
    assert run.returncode == 0, run.stdout + run.stderr


# ---- validation rules --------------------------------------------------------------------

RULES = [
    ("Mass", "mass", 0.0, "must be greater than zero"),
    ("Mass", "mass", -1.0, "must be greater than zero"),
    ("TranslationalSpring", "spring_rate", -1.0, "must be greater than or equal to zero"),
    ("TranslationalDamper", "damping_coefficient", -0.1, "must be greater than or equal to zero"),
    ("TranslationalHardStop", "contact_stiffness", -1.0, "must be greater than or equal to zero"),
    ("TranslationalHardStop", "contact_damping", -1.0, "must be greater than or equal to zero"),
    ("TranslationalHardStop", "contact_law", "elastic", "is not an option"),
    ("TranslationalFriction", "breakaway_friction_force", -1.0,
     "must be greater than or equal to zero"),
    ("TranslationalFriction", "coulomb_friction_force", -1.0,
     "must be greater than or equal to zero"),
    ("TranslationalFriction", "viscous_friction_coefficient", -1.0,
     "must be greater than or equal to zero"),
    ("TranslationalFriction", "breakaway_friction_velocity", 0.0, "must be greater than zero"),
    ("IdealTranslationalVelocitySource", "input_filter_time_constant", -0.01,
     "must be greater than or equal to zero"),
    ("WheelAndAxle", "wheel_radius", 0.0, "must be greater than zero"),
    ("WheelAndAxle", "wheel_radius", -0.05, "must be greater than zero"),
    ("WheelAndAxle", "mounting", "sideways", "is not an option"),
]


@pytest.mark.parametrize("type_name, parameter, value, text", RULES)
def test_parameter_rules(type_name, parameter, value, text):
    model = dt.Model("rules")
    with pytest.raises(dt.ParameterError) as caught:
        model.add("blk", type_name, **{parameter: value})
    message = str(caught.value)
    assert f"{type_name} block 'blk'" in message
    assert f"parameter {parameter!r}" in message
    assert text in message


def single_block_model(type_name, **values):
    model = dt.Model("cross_rules")
    model.add("blk", type_name, **values)
    model.add("ground", "MechanicalTranslationalReference")
    model.add("mass", "Mass")
    model.connect("blk.R", "mass.M")
    model.connect("blk.C", "ground.V")
    return model


@pytest.mark.parametrize("upper, lower", [(0.1, 0.1), (-0.2, 0.1)])
def test_hard_stop_upper_bound_must_exceed_lower_bound(upper, lower):
    model = single_block_model("TranslationalHardStop", upper_bound=upper, lower_bound=lower)
    with pytest.raises(dt.ParameterError) as caught:
        model.compile()
    message = str(caught.value)
    assert "TranslationalHardStop block 'blk', parameter 'upper_bound'" in message
    assert "must be greater than the lower bound" in message


def test_friction_breakaway_must_not_be_below_coulomb():
    model = single_block_model("TranslationalFriction", breakaway_friction_force=15,
                               coulomb_friction_force=20)
    with pytest.raises(dt.ParameterError) as caught:
        model.compile()
    message = str(caught.value)
    assert "TranslationalFriction block 'blk', parameter 'breakaway_friction_force'" in message
    assert "greater than or equal to the Coulomb friction force" in message
    # equal is allowed (no Stribeck hump)
    single_block_model("TranslationalFriction", breakaway_friction_force=20,
                       coulomb_friction_force=20).compile()


def test_wrong_unit_dimension_is_an_error():
    with pytest.raises(dt.ParameterError) as caught:
        dt.Model("units").add("m", "Mass", mass="3 m")
    assert "Mass block 'm', parameter 'mass'" in str(caught.value)
