"""Tire (Friction Parameterized), Rolling Resistance and Vehicle Body: closed-form coast-down,
normal-force split and load transfer, rolling-resistance forces at operating points, the tire's
traction limit, break-away, kinetic sliding and regained traction, energy balance, both solvers,
defaults and validation rules."""

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline, PchipInterpolator

import drivetrain as dt

VARIABLE = dict(solver="variable")
FIXED = dict(solver="fixed", fixed_step=1e-3, local_solver="trapezoidal")
SOLVERS = {"variable": VARIABLE, "fixed": FIXED}
both_solvers = pytest.mark.parametrize("solver", list(SOLVERS))
TIGHT = dict(relative_tolerance=1e-9, absolute_tolerance=1e-10)
G, RHO = 9.81, 1.2
# formulas at operating points are checked on the fixed-step solver, where every result row
# is a solved step (variable-step rows are interpolated, which blurs the kinks of tables)
POINTS = dict(solver="fixed", fixed_step=4e-3, output_interval=4e-3)


def settings(solver, **more):
    base = dict(SOLVERS[solver])
    if solver == "variable":
        base.update(TIGHT)
    base.update(more)
    return base


def state_events(result, block):
    return [(e.time, e.change) for e in result.events
            if e.block == block and e.change.startswith("state")]


def closure(result):
    return result.energy_balance()["relative_closure"]


# ---- Vehicle Body -------------------------------------------------------------------------
def vehicle(wind=0.0, incline=0.0, hold=None, force=None, **values):
    """A vehicle body alone (coasting), held at a velocity (``hold``) or pushed by a constant
    force at H."""
    model = dt.Model("vehicle")
    model.add("car", "VehicleBody", **values)
    model.add("w", "Constant", value=wind, unit="m/s")
    model.add("beta", "Constant", value=incline, unit="rad")
    model.connect("w.out", "car.W")
    model.connect("beta.out", "car.beta")
    if hold is not None or force is not None:
        model.add("g", "MechanicalTranslationalReference")
        if hold is not None:
            model.add("src", "IdealTranslationalVelocitySource")
            model.add("s", "Constant", value=hold, unit="m/s")
        else:
            model.add("src", "IdealForceSource")
            model.add("s", "Constant", value=force, unit="N")
        model.connect("s.out", "src.S")
        model.connect("src.R", "car.H")
        model.connect("src.C", "g.V")
    return model


def page_normal_forces(m, n, a, b, h, drag, beta, accel):
    pitch = h * (drag + m * G * math.sin(beta) + m * accel)
    front = (-pitch + b * m * G * math.cos(beta)) / (n * (a + b))
    rear = (pitch + a * m * G * math.cos(beta)) / (n * (a + b))
    return front, rear


@both_solvers
@pytest.mark.parametrize("wind", [0.0, 5.0, -4.0])
def test_coast_down_follows_the_quadratic_drag_solution(solver, wind, record_property):
    """m dv/dt = -k (v + W)^2 for v + W > 0: u = v + W decays as u0 / (1 + k u0 t / m)."""
    v0, m = 30.0, 1200.0
    result = vehicle(wind=wind, initial_velocity=v0).simulate(
        stop_time=20.0, **settings(solver, fixed_step=0.01, output_interval=0.02))
    k = 0.5 * 0.4 * RHO * 3.0
    u0 = v0 + wind
    truth = u0 / (1.0 + k * u0 * result.time / m) - wind
    error = np.max(np.abs(result["car.v"] - truth))
    record_property("coast_down_max_velocity_error_m_per_s", float(error))
    assert error < (1e-6 if solver == "variable" else 1e-4)
    assert np.allclose(result["car.V"], result["car.v"], rtol=0, atol=1e-12)
    u = result["car.v"] + wind
    assert np.allclose(result["car.drag_force"], k * u * u, rtol=1e-7)
    assert np.allclose(result["car.power_dissipated"], k * u ** 3, rtol=1e-7)
    # coasting on the flat: F_d + m dV/dt = 0, so the static split remains
    assert np.allclose(result["car.NF"], 1.6 * m * G / (2 * 3.0), rtol=1e-6)
    assert np.allclose(result["car.NR"], 1.4 * m * G / (2 * 3.0), rtol=1e-6)
    assert closure(result) < (1e-8 if solver == "variable" else 1e-5)


def test_a_tailwind_at_the_vehicle_speed_leaves_no_drag():
    result = vehicle(wind=-12.0, initial_velocity=12.0).simulate(stop_time=5.0)
    assert np.allclose(result["car.v"], 12.0, rtol=0, atol=1e-12)
    assert np.allclose(result["car.drag_force"], 0.0, atol=1e-12)


@pytest.mark.parametrize("incline", [0.0, 0.1, -0.2])
def test_static_normal_forces_on_an_incline(incline):
    values = dict(mass=1500.0, number_of_wheels_per_axle=2,
                  horizontal_distance_from_cg_to_front_axle=1.2,
                  horizontal_distance_from_cg_to_rear_axle=1.5, cg_height_above_ground=0.6)
    result = vehicle(incline=incline, hold=0.0, **values).simulate(stop_time=0.1)
    front, rear = page_normal_forces(1500.0, 2, 1.2, 1.5, 0.6, 0.0, incline, 0.0)
    assert result["car.NF"][-1] == pytest.approx(front, rel=1e-12)
    assert result["car.NR"][-1] == pytest.approx(rear, rel=1e-12)
    total = result["car.NF"][-1] + result["car.NR"][-1]
    assert total == pytest.approx(1500.0 * G * math.cos(incline) / 2, rel=1e-12)
    # the ground holds the weight's downhill component: f_H = m g sin(beta)
    assert result["car.H.f"][-1] == pytest.approx(1500.0 * G * math.sin(incline), abs=1e-9)
    if incline > 0:   # uphill: the load moves to the rear wheels
        assert rear > 1.2 / 1.5 * front


@both_solvers
def test_load_transfer_while_accelerating_uphill(solver):
    """A constant force F on an incline with drag: v = v_inf tanh(t / tau)."""
    m, force, beta = 1200.0, 3000.0, 0.05
    result = vehicle(incline=beta, force=force).simulate(
        stop_time=30.0, **settings(solver, fixed_step=0.01, output_interval=0.03))
    k = 0.5 * 0.4 * RHO * 3.0
    net = force - m * G * math.sin(beta)
    v_inf, tau = math.sqrt(net / k), m / math.sqrt(net * k)
    v = v_inf * np.tanh(result.time / tau)
    accel = (net - k * v * v) / m
    assert np.max(np.abs(result["car.v"] - v)) < (1e-6 if solver == "variable" else 1e-4)
    front, rear = page_normal_forces(m, 2, 1.4, 1.6, 0.5, k * v * v, beta, accel)
    tol = 1e-6 if solver == "variable" else 1e-3
    assert np.max(np.abs(result["car.NF"] - front)) < tol * front[0]
    assert np.max(np.abs(result["car.NR"] - rear)) < tol * front[0]
    # pushing: the rear axle carries more than the static split while accelerating
    static_front, _ = page_normal_forces(m, 2, 1.4, 1.6, 0.5, 0.0, beta, 0.0)
    assert result["car.NF"][1] < static_front - 100.0
    assert np.allclose(result["car.NF"] + result["car.NR"], m * G * math.cos(beta) / 2,
                       rtol=1e-9)
    assert closure(result) < (1e-8 if solver == "variable" else 1e-5)


def test_vehicle_body_defaults_follow_the_reference():
    from drivetrain.library.tires.vehicle_body import VehicleBody

    expected = {"mass": (1200, "kg"), "number_of_wheels_per_axle": (2, "1"),
                "horizontal_distance_from_cg_to_front_axle": (1.4, "m"),
                "horizontal_distance_from_cg_to_rear_axle": (1.6, "m"),
                "cg_height_above_ground": (0.5, "m"), "frontal_area": (3, "m^2"),
                "drag_coefficient": (0.4, "1"), "initial_velocity": (0, "m/s")}
    assert [d.name for d in VehicleBody.parameters] == list(expected)
    for name, (value, unit) in expected.items():
        declaration = VehicleBody.declaration(name)
        assert (declaration.default, declaration.unit) == (value, unit)
    assert [p.name for p in VehicleBody.ports] == ["H", "W", "beta", "V", "NF", "NR"]


@pytest.mark.parametrize("values, text", [
    (dict(mass=0), r"VehicleBody block 'car', parameter 'mass': Mass must be greater than zero, "
                   r"got 0 kg"),
    (dict(number_of_wheels_per_axle=0),
     r"'number_of_wheels_per_axle': Number of wheels per axle must be greater than or equal to "
     r"1, got 0"),
    (dict(number_of_wheels_per_axle=1.5),
     r"'number_of_wheels_per_axle': must be a whole number of wheels \(1, 2, ...\), got 1.5"),
    (dict(horizontal_distance_from_cg_to_front_axle=-1),
     r"'horizontal_distance_from_cg_to_front_axle': .* must be greater than or equal to zero, "
     r"got -1 m"),
    (dict(horizontal_distance_from_cg_to_front_axle=0, horizontal_distance_from_cg_to_rear_axle=0),
     r"'horizontal_distance_from_cg_to_rear_axle': the wheelbase \(front 0 m \+ rear 0 m "
     r"distance\) must be greater than zero"),
    (dict(horizontal_distance_from_cg_to_rear_axle=-0.5),
     r"'horizontal_distance_from_cg_to_rear_axle': Horizontal distance from CG to rear axle "
     r"must be greater than or equal to zero, got -0.5 m"),
    (dict(cg_height_above_ground=-0.1), r"'cg_height_above_ground': CG height above ground "
                                        r"must be greater than or equal to zero, got -0.1 m"),
    (dict(frontal_area=-3), r"'frontal_area': Frontal area must be greater than or equal to "
                            r"zero, got -3 m\^2"),
    (dict(drag_coefficient=-0.4), r"'drag_coefficient': Drag coefficient must be greater than "
                                  r"or equal to zero, got -0.4"),
])
def test_vehicle_body_rules(values, text):
    with pytest.raises(dt.ParameterError, match=text):
        vehicle(**values).check()


# ---- Rolling Resistance -------------------------------------------------------------------
def hub_driven(velocity, normal, **values):
    """The hub driven along ``velocity`` (slope, start) by a velocity source, N a ramp
    (slope, start)."""
    model = dt.Model("rolling")
    model.add("rr", "RollingResistance", **values)
    model.add("src", "IdealTranslationalVelocitySource")
    model.add("g", "MechanicalTranslationalReference")
    model.add("v", "Ramp", slope=velocity[0], initial_output=velocity[1], unit="m/s")
    model.add("n", "Ramp", slope=normal[0], initial_output=normal[1], unit="N")
    model.connect("v.out", "src.S")
    model.connect("src.R", "rr.H")
    model.connect("src.C", "g.V")
    model.connect("n.out", "rr.N")
    return model


def test_constant_coefficient_resistance_at_operating_points():
    """F = mu0 N tanh(4 v / v_th), through v = 0 and for N from negative to positive."""
    values = dict(constant_coefficient=0.015, velocity_threshold=0.5)
    result = hub_driven((1.0, -2.0), (1000.0, -500.0), **values).simulate(
        stop_time=4.0, **POINTS)
    v, n = result["rr.v"], result["n.out"]
    assert np.allclose(v, -2.0 + result.time, atol=1e-9)
    truth = np.where(n > 0, 0.015 * n, 0.0) * np.tanh(4.0 * v / 0.5)
    assert np.max(np.abs(result["rr.f"] - truth)) < 1e-9
    assert np.allclose(result["rr.H.f"], result["rr.f"], atol=1e-12)
    assert np.all(result["rr.f"][n <= 0] == 0.0)
    assert np.allclose(result["rr.power_dissipated"], truth * v, atol=1e-9)
    assert np.all(result["rr.power_dissipated"] >= -1e-12)
    # one operating point by hand: t = 3 s, v = 1 m/s, N = 2500 N
    i = int(np.argmin(np.abs(result.time - 3.0)))
    assert result["rr.f"][i] == pytest.approx(0.015 * 2500 * math.tanh(8.0), rel=1e-9)


def test_pressure_and_velocity_dependent_resistance_at_operating_points():
    """F = P^alpha N^beta (A + B|v| + C v^2) tanh(4 v / v_th) (P0 = 1 Pa, N0 = 1 N)."""
    values = dict(resistance_model="pressure_and_velocity_dependent", velocity_threshold=0.2,
                  tire_pressure="2.2 bar")
    result = hub_driven((10.0, -20.0), (2000.0, -1000.0), **values).simulate(
        stop_time=4.0, **POINTS)
    v, n = result["rr.v"], result["n.out"]
    p = 2.2e5
    magnitude = np.where(n > 0, p ** -0.003 * np.abs(n) ** 0.97
                         * (84e-4 + 6.2e-4 * np.abs(v) + 1.6e-4 * v * v), 0.0)
    truth = magnitude * np.tanh(4.0 * v / 0.2)
    assert np.max(np.abs(result["rr.f"] - truth)) < 1e-9
    assert np.all(result["rr.f"][n <= 0] == 0.0)
    # t = 3 s: v = 10 m/s, N = 5000 N
    i = int(np.argmin(np.abs(result.time - 3.0)))
    hand = 220000 ** -0.003 * 5000 ** 0.97 * (84e-4 + 6.2e-3 + 1.6e-2)
    assert hand == pytest.approx(0.963769 * 3872.58 * 0.0306, rel=1e-5)
    assert result["rr.f"][i] == pytest.approx(hand, rel=1e-9)


@both_solvers
def test_a_mass_rolls_out_under_constant_rolling_resistance(solver):
    """m dv/dt = -mu N (for v >> v_th): v falls linearly to near zero, then creeps."""
    model = dt.Model("roll_out")
    model.add("car", "Mass", mass=1000.0, initial_velocity=2.0)
    model.add("rr", "RollingResistance", constant_coefficient=0.02)
    model.add("n", "Constant", value=9810.0, unit="N")
    model.connect("car.M", "rr.H")
    model.connect("n.out", "rr.N")
    result = model.simulate(stop_time=12.0, **settings(solver, fixed_step=4e-3))
    decel = 0.02 * 9810.0 / 1000.0
    early = result.time < 9.0
    error = np.max(np.abs(result["car.v"][early] - (2.0 - decel * result.time[early])))
    assert error < (1e-6 if solver == "variable" else 1e-4)
    assert abs(result["car.v"][-1]) < 1e-3     # the tanh lets it creep to a stop
    assert closure(result) < (1e-7 if solver == "variable" else 1e-5)


def test_rolling_resistance_defaults_follow_the_reference():
    from drivetrain.library.tires.rolling_resistance import RollingResistance

    expected = {"constant_coefficient": (255, "1"), "tire_pressure": (250e3, "Pa"),
                "alpha": (-0.003, "1"), "beta": (0.97, "1"), "coefficient_a": (84e-4, "1"),
                "coefficient_b": (6.2e-4, "s/m"), "coefficient_c": (1.6e-4, "s^2/m^2"),
                "velocity_threshold": (1e-3, "m/s")}
    for name, (value, unit) in expected.items():
        declaration = RollingResistance.declaration(name)
        assert (declaration.default, declaration.unit) == (value, unit)
    model = RollingResistance.declaration("resistance_model")
    assert model.options == ("constant_coefficient", "pressure_and_velocity_dependent")
    assert model.default == "constant_coefficient"
    assert [p.name for p in RollingResistance.ports] == ["H", "N"]


@pytest.mark.parametrize("values, text", [
    (dict(constant_coefficient=0), r"RollingResistance block 'rr', parameter "
                                   r"'constant_coefficient': Constant coefficient must be "
                                   r"greater than zero, got 0"),
    (dict(velocity_threshold=0), r"'velocity_threshold': Velocity threshold must be greater "
                                 r"than zero, got 0 m/s"),
    (dict(resistance_model="pressure_and_velocity_dependent", tire_pressure=-1),
     r"'tire_pressure': Tire pressure must be greater than zero, got -1 Pa"),
    (dict(resistance_model="pressure_and_velocity_dependent", coefficient_a=0),
     r"'coefficient_a': Coefficient A must be greater than zero, got 0"),
    (dict(resistance_model="pressure_and_velocity_dependent", coefficient_b=0),
     r"'coefficient_b': Coefficient B must be greater than zero, got 0 s/m"),
    (dict(resistance_model="pressure_and_velocity_dependent", coefficient_c=-1e-4),
     r"'coefficient_c': Coefficient C must be greater than zero, got -0.0001 s\^2/m\^2"),
    (dict(tire_pressure=2e5), r"'tire_pressure': is hidden by the current options; it is used "
                              r"only when resistance_model: pressure_and_velocity_dependent"),
    (dict(resistance_model="sae"), r"'sae' is not an option; valid: constant_coefficient, "
                                   r"pressure_and_velocity_dependent"),
])
def test_rolling_resistance_rules(values, text):
    with pytest.raises(dt.ParameterError, match=text):
        hub_driven((0.0, 1.0), (0.0, 100.0), **values).check()


# ---- Tire (Friction Parameterized) ---------------------------------------------------------
NO_RR = dict(rolling_resistance="no_rolling_resistance")
INERTIA = dict(inertia="specify_inertia_and_initial_velocity")


def driven_car(torque, normal=1000.0, mass=100.0, car_v0=None, **tire):
    """A tire (inertia 1 kg*m^2 unless set) on a car of mass ``mass``, its axle driven by the
    torque ``torque`` (a signal block type and its values)."""
    model = dt.Model("tire_car")
    values = dict(INERTIA, **NO_RR)
    values.update(tire)
    model.add("tire", "TireFrictionParameterized", **values)
    model.add("car", "Mass", mass=mass, **({} if car_v0 is None else
                                            dict(initial_velocity=car_v0)))
    model.add("src", "IdealTorqueSource")
    model.add("g", "MechanicalRotationalReference")
    kind, signal = torque
    model.add("T", kind, unit="N*m", **signal)
    model.add("n", "Constant", value=normal, unit="N")
    model.connect("T.out", "src.S")
    model.connect("src.R", "tire.A")
    model.connect("src.C", "g.W")
    model.connect("tire.H", "car.M")
    model.connect("n.out", "tire.N")
    return model


@both_solvers
def test_tire_breaks_away_at_the_static_limit_and_then_slides(solver, record_property):
    """Ramp torque 100 t on J = 1, r = 0.3, m = 100: in traction F_x = m T / (J/r + m r) =
    300 t, until mu_S N = 900 N at t = 3 s; then F_x = mu_K N = 700 N, the car accelerates at
    7 m/s^2 and the wheel spins up."""
    result = driven_car(("Ramp", dict(slope=100.0))).simulate(stop_time=3.5, **settings(solver))
    events = state_events(result, "tire.contact")
    assert [what for _, what in events] == ["state initial unlocked -> locked",
                                            "state locked -> forward"]
    t_break = events[1][0]
    record_property("break_away_time_error_s", float(t_break - 3.0))
    assert t_break == pytest.approx(3.0, abs=1e-6 if solver == "variable" else 1.1e-3)
    t, f = result.time, -result["tire.contact.f"]
    before, after = t < t_break - 1e-3, t > t_break + 1e-3
    assert np.allclose(f[before], 300.0 * t[before], rtol=1e-6, atol=1e-6)
    assert np.max(np.abs(f[before])) < 0.9 * 1000.0
    assert np.allclose(f[after], 0.7 * 1000.0, rtol=1e-9)
    assert np.allclose(result["car.v"][before], 0.3 * result["tire.wheel.w"][before],
                       atol=1e-9)
    assert np.all(result["tire.contact.mode"][before] == 0)
    assert np.all(result["tire.contact.mode"][after] == 1)
    # v(t) = 150 t^2 / 100 / 2 until 3 s (F_x / m integrated), then + 7 m/s^2
    v_break = 1.5 * 3.0 ** 2
    expected = v_break + 7.0 * (t[after] - 3.0)
    assert np.max(np.abs(result["car.v"][after] - expected)) < (1e-5 if solver == "variable"
                                                                 else 1e-2)
    # the wheel spins: slip velocity r w - v > 0, slip ratio S = (r w - v) / v
    slip = 0.3 * result["tire.wheel.w"] - result["car.v"]
    assert np.all(slip[after] > 0)
    assert np.allclose(result["tire.contact.v"], slip, atol=1e-9)
    assert np.allclose(result["tire.contact.S"][after], slip[after] / result["car.v"][after],
                       rtol=1e-9)
    assert np.allclose(result["tire.contact.power_dissipated"][after], 700.0 * slip[after],
                       rtol=1e-9)
    assert closure(result) < (1e-7 if solver == "variable" else 1e-4)


@both_solvers
def test_tire_regains_traction_when_the_slip_closes(solver):
    """400 N*m for 1 s (more than the 300 N*m the tire can hold): it slides from the start,
    the slip velocity growing at 57 - 7 = 50 m/s^2; with the torque gone it closes at
    63 + 7 = 70 m/s^2 and the tire grips when it reaches the tolerance 0.01 m/s, at
    t = 1 + (50 - 0.01)/70; then the car and the wheel roll on together at constant speed."""
    torque = ("Step", dict(step_time=1.0, initial_value=400.0, final_value=0.0))
    result = driven_car(torque).simulate(stop_time=2.5, **settings(solver))
    events = state_events(result, "tire.contact")
    kinds = [what for _, what in events]
    assert kinds[-2:] == ["state locked -> forward", "state forward -> locked"]
    assert events[-2][0] == 0.0
    t_lock = events[-1][0]
    assert t_lock == pytest.approx(1.0 + (50.0 - 0.01) / 70.0,
                                   abs=1e-6 if solver == "variable" else 2e-3)
    t = result.time
    slide = (t > 1e-3) & (t < t_lock - 1e-3)
    assert np.allclose(-result["tire.contact.f"][slide], 700.0, rtol=1e-9)
    rolled = t > t_lock + 1e-3
    v_lock = 7.0 * t_lock
    assert np.allclose(result["car.v"][rolled], result["car.v"][rolled][0], rtol=0, atol=1e-6)
    assert result["car.v"][rolled][0] == pytest.approx(v_lock, abs=0.011)
    assert np.allclose(result["car.v"][rolled], 0.3 * result["tire.wheel.w"][rolled],
                       atol=1e-9)
    assert np.allclose(result["tire.contact.f"][rolled], 0.0, atol=1e-6)
    assert np.all(result["tire.contact.mode"][rolled] == 0)
    assert closure(result) < (1e-7 if solver == "variable" else 1e-4)


def tire_between_sources(axle_speed, hub_speed, normal=1000.0, **tire):
    """Axle and hub both driven by velocity sources (a ramp of the axle speed, a constant hub
    speed): the tire slides at a known slip throughout."""
    model = dt.Model("slide")
    values = dict(NO_RR)
    values.update(tire)
    model.add("tire", "TireFrictionParameterized", **values)
    model.add("wsrc", "IdealAngularVelocitySource")
    model.add("vsrc", "IdealTranslationalVelocitySource")
    model.add("gw", "MechanicalRotationalReference")
    model.add("gv", "MechanicalTranslationalReference")
    # the ramp starts before t = 0: a ramp whose slope starts at t = 0 itself makes the
    # variable-step start fail with a slipping friction contact (see the report)
    model.add("w", "Ramp", slope=axle_speed[0], initial_output=axle_speed[1] - axle_speed[0],
              start_time=-1.0, unit="rad/s")
    model.add("v", "Constant", value=hub_speed, unit="m/s")
    model.add("n", "Constant", value=normal, unit="N")
    model.connect("w.out", "wsrc.S")
    model.connect("v.out", "vsrc.S")
    model.connect("wsrc.R", "tire.A")
    model.connect("wsrc.C", "gw.W")
    model.connect("vsrc.R", "tire.H")
    model.connect("vsrc.C", "gv.V")
    model.connect("n.out", "tire.N")
    return model


SLIPS = [0.0, 0.1, 0.5, 1.0]
MUS = [0.8, 0.85, 0.75, 0.6]
TABLE = dict(friction_model="table_lookup_kinetic_friction_coefficient", tire_slip_vector=SLIPS,
             kinetic_friction_coefficient_vector=MUS)


def table_truth(method, slip, slips=SLIPS, mus=MUS):
    if method == "linear":
        inside = np.interp(slip, slips, mus)
    elif method == "cubic":
        inside = PchipInterpolator(slips, mus)(slip)
    else:
        inside = CubicSpline(slips, mus, bc_type="not-a-knot")(slip)
    # from last 2 points: linear beyond the table
    above = mus[-1] + (mus[-1] - mus[-2]) / (slips[-1] - slips[-2]) * (slip - slips[-1])
    return np.where(slip > slips[-1], above, inside)


@pytest.mark.parametrize("method", ["linear", "cubic", "spline"])
@pytest.mark.parametrize("direction", [1, -1])
def test_tire_kinetic_friction_follows_the_slip_table(method, direction):
    """Hub at 10 m/s; the axle speed swept so that kappa = (r w - V)/V runs over 0.05 ... 1.5
    (driving) or -0.05 ... -0.95 (braking; the table of nonnegative slips is symmetric)."""
    r, hub = 0.3, 10.0
    if direction > 0:
        start, stop = 1.05, 2.5
    else:
        start, stop = 0.95, 0.05
    w0, slope = start * hub / r, (stop - start) * hub / r
    model = tire_between_sources((slope, w0), hub, interpolation_method=method, **TABLE)
    result = model.simulate(stop_time=1.0, **POINTS)
    kappa = (r * result["wsrc.w"] - hub) / hub
    assert np.allclose(result["tire.contact.S"], kappa, rtol=1e-12, atol=1e-12)
    assert np.all(result["tire.contact.mode"] == direction)
    force = -result["tire.contact.f"]           # F_x on the hub
    truth = direction * table_truth(method, np.abs(kappa)) * 1000.0
    assert np.max(np.abs(force - truth)) < 1e-9
    assert np.max(kappa) > 1.0 or direction < 0  # the sweep covers the extrapolation
    assert closure(result) < 1e-7


def test_tire_table_with_negative_slips_is_used_as_given():
    """A table that contains negative slips is not mirrored: kappa is looked up signed."""
    slips, mus = [-1.0, -0.2, 0.0, 0.3, 1.0], [0.5, 0.65, 0.7, 0.8, 0.6]
    values = dict(friction_model="table_lookup_kinetic_friction_coefficient",
                  tire_slip_vector=slips, kinetic_friction_coefficient_vector=mus,
                  extrapolation_method="from_last_point")
    r, hub = 0.3, 10.0
    result = tire_between_sources((-0.9 * hub / r, 0.95 * hub / r), hub, **values).simulate(
        stop_time=1.0, **POINTS)
    kappa = result["tire.contact.S"]
    assert kappa[-1] == pytest.approx(-0.95, rel=1e-9)
    force = -result["tire.contact.f"]
    assert np.max(np.abs(force + np.interp(kappa, slips, mus) * 1000.0)) < 1e-9
    # the mirror image would give 0.8 at kappa = -0.3, the table gives 0.6625
    i = int(np.argmin(np.abs(kappa + 0.3)))
    assert -force[i] / 1000.0 == pytest.approx(np.interp(kappa[i], slips, mus), rel=1e-12)


def test_tire_fixed_kinetic_coefficient_and_from_last_point_extrapolation():
    fixed = tire_between_sources((0.0, 50.0), 10.0, kinetic_friction_coefficient=0.55)
    result = fixed.simulate(stop_time=0.1)
    assert np.allclose(-result["tire.contact.f"], 550.0, rtol=1e-12)
    held = tire_between_sources((0.0, 100.0), 10.0, extrapolation_method="from_last_point",
                                **TABLE).simulate(stop_time=0.1)
    assert np.allclose(-held["tire.contact.f"], 600.0, rtol=1e-12)   # kappa = 2: last value


def test_tire_slip_at_low_hub_speed_uses_the_low_speed_form():
    """|V_x| <= V_th (the traction velocity tolerance 0.01 m/s): kappa = 2 V_sx / (V_th +
    V_x^2 / V_th), finite for a spinning wheel on a standing hub."""
    result = tire_between_sources((0.0, 10.0), 0.004).simulate(stop_time=0.1)
    v_sx = 0.3 * 10.0 - 0.004
    expected = 2.0 * v_sx / (0.01 + 0.004 ** 2 / 0.01)
    assert result["tire.contact.S"][-1] == pytest.approx(expected, rel=1e-12)
    standing = tire_between_sources((0.0, 10.0), 0.0).simulate(stop_time=0.1)
    assert standing["tire.contact.S"][-1] == pytest.approx(2.0 * 3.0 / 0.01, rel=1e-12)


@pytest.mark.parametrize("normal, expected", [(5.0, 0.0), (10.0, 0.0), (10.5, 7.35),
                                              (-100.0, 0.0)])
def test_tire_normal_force_below_the_engagement_threshold_is_not_applied(normal, expected):
    result = tire_between_sources((0.0, 50.0), 10.0, normal=normal).simulate(stop_time=0.1)
    assert -result["tire.contact.f"][-1] == pytest.approx(expected, rel=1e-12, abs=1e-15)
    assert result["tire.contact.normal_force"][-1] == (normal if expected else 0.0)


def test_tire_initial_traction_state():
    """Initially in traction: locked from the start, no decision event; initially slipping
    with matching speeds: the start decision grips; with a slip: it slides."""
    torque = ("Constant", dict(value=30.0))
    gripping = driven_car(torque, initial_traction_state="tire_is_initially_in_traction")
    result = gripping.simulate(stop_time=0.5)
    assert state_events(result, "tire.contact") == []
    accel = 30.0 / (1.0 / 0.3 + 100.0 * 0.3)      # of the car, m/s^2
    assert result["car.v"][-1] == pytest.approx(accel * 0.5, rel=1e-9)
    assert result["tire.wheel.w"][-1] == pytest.approx(accel * 0.5 / 0.3, rel=1e-9)
    decided = driven_car(torque).simulate(stop_time=0.5)
    assert [w for _, w in state_events(decided, "tire.contact")] == [
        "state initial unlocked -> locked"]
    # the wheel spins at 20 rad/s (6 m/s at the tread) on a car at rest: it slides
    spinning = driven_car(("Constant", dict(value=0.0)), initial_velocity=20.0, car_v0=0.0)
    result = spinning.simulate(stop_time=0.05)
    assert [w for _, w in state_events(result, "tire.contact")] == [
        "state initial unlocked -> forward"]
    assert result["tire.wheel.w"][0] == 20.0
    assert -result["tire.contact.f"][-1] == pytest.approx(700.0, rel=1e-12)


@both_solvers
def test_tire_compliance_settles_to_the_static_deflection(solver):
    """Axle torque 100 N*m on a tire held at the hub: in traction the tread force T / r
    deflects the carcass by x = -T / (r k); spring-damper with the wheel inertia rings down."""
    model = dt.Model("compliant")
    model.add("tire", "TireFrictionParameterized", compliance="specify_stiffness_and_damping",
              longitudinal_stiffness=1e5, longitudinal_damping=1000.0, **INERTIA, **NO_RR)
    model.add("src", "IdealTorqueSource")
    model.add("gw", "MechanicalRotationalReference")
    model.add("gv", "MechanicalTranslationalReference")
    model.add("T", "Step", step_time=0.01, initial_value=0.0, final_value=100.0, unit="N*m")
    model.add("n", "Constant", value=3000.0, unit="N")
    model.connect("T.out", "src.S")
    model.connect("src.R", "tire.A")
    model.connect("src.C", "gw.W")
    model.connect("tire.H", "gv.V")
    model.connect("n.out", "tire.N")
    result = model.simulate(stop_time=0.6, **settings(solver))
    assert [w for _, w in state_events(result, "tire.contact")] == [
        "state initial unlocked -> locked"]
    x = result["tire.spring.x"]
    assert x[0] == 0.0
    assert x[-1] == pytest.approx(-100.0 / 0.3 / 1e5, rel=1e-6)
    # a damped oscillator of mass J / r^2 (the wheel seen at the tread): its step overshoot
    mass = 1.0 / 0.3 ** 2
    zeta = 1000.0 / (2.0 * math.sqrt(1e5 * mass))
    overshoot = math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta * zeta))
    assert np.min(x) / x[-1] - 1.0 == pytest.approx(overshoot, rel=2e-3)
    assert -result["tire.contact.f"][-1] == pytest.approx(100.0 / 0.3, rel=1e-6)
    # (the fixed step resolves the 15 Hz ring-down with 66 steps a period)
    assert closure(result) < (1e-7 if solver == "variable" else 2e-3)


def test_tire_rolling_resistance_tab():
    """A rolling car (tire in traction) slowed by the tire's rolling resistance: pressure
    model (the tire's default) and a constant coefficient."""
    for values, formula in [
        ({}, lambda v, n: 250e3 ** -0.003 * n ** 0.97 * (84e-4 + 6.2e-4 * v + 1.6e-4 * v * v)),
        (dict(resistance_model="constant_coefficient", constant_coefficient=0.015),
         lambda v, n: 0.015 * n),
    ]:
        model = driven_car(("Constant", dict(value=0.0)), normal=3000.0, car_v0=20.0,
                           initial_velocity=20.0 / 0.3, rolling_resistance=
                           "specify_rolling_resistance", **values)
        result = model.simulate(stop_time=2.0, **TIGHT)
        v = result["car.v"]
        assert np.allclose(result["tire.rolling_resistance.v"], v, atol=1e-12)
        assert np.allclose(result["tire.rolling_resistance.f"], formula(v, 3000.0), rtol=1e-9)
        assert np.allclose(v, 0.3 * result["tire.wheel.w"], atol=1e-9)
        assert v[-1] < 20.0 - 0.5
        assert closure(result) < 1e-7


@both_solvers
def test_vehicle_on_two_tires_with_load_transfer(solver):
    """Rear-wheel drive up a 5 % incline, the body's NF and NR loading the tires: the loads
    sum to m g cos(beta) / n, the rear gains load while accelerating, energy balances."""
    model = dt.Model("car")
    model.add("body", "VehicleBody", number_of_wheels_per_axle=1)
    model.add("front", "TireFrictionParameterized", **INERTIA)
    model.add("rear", "TireFrictionParameterized", **INERTIA)
    model.add("src", "IdealTorqueSource")
    model.add("g", "MechanicalRotationalReference")
    model.add("T", "Constant", value=800.0, unit="N*m")
    model.add("w", "Constant", value=0.0, unit="m/s")
    model.add("beta", "Constant", value=0.05, unit="rad")
    model.connect("T.out", "src.S")
    model.connect("src.R", "rear.A")
    model.connect("src.C", "g.W")
    model.connect("front.H", "rear.H", "body.H")
    model.connect("body.NF", "front.N")
    model.connect("body.NR", "rear.N")
    model.connect("w.out", "body.W")
    model.connect("beta.out", "body.beta")
    result = model.simulate(stop_time=1.0, **settings(solver))
    total = 1200.0 * G * math.cos(0.05)
    assert np.allclose(result["body.NF"] + result["body.NR"], total, rtol=1e-9)
    static_rear = (1.4 * total) / 3.0
    assert np.all(result["body.NR"][1:] > static_rear)
    assert np.allclose(result["rear.contact.normal_force"], result["body.NR"], rtol=1e-12)
    # both tires grip: the car moves with the tread speed of both wheels
    assert np.all(result["rear.contact.mode"] == 0)
    assert np.allclose(result["body.v"], 0.3 * result["front.wheel.w"], atol=1e-8)
    assert result["body.v"][-1] > 0.5
    assert closure(result) < (1e-7 if solver == "variable" else 1e-4)


def test_tire_defaults_follow_the_reference():
    from drivetrain.library.tires.tire_friction_parameterized import TireFrictionParameterized as T

    numbers = {"rolling_radius": (0.30, "m"), "static_friction_coefficient": (0.9, "1"),
               "kinetic_friction_coefficient": (0.7, "1"),
               "tire_slip_vector": ((0, 0.02, 0.06, 0.15, 0.6, 1), "1"),
               "kinetic_friction_coefficient_vector": ((0.89, 0.88, 0.8, 0.75, 0.7, 0.7), "1"),
               "longitudinal_stiffness": (1e6, "N/m"), "longitudinal_damping": (1000, "N/(m/s)"),
               "tire_inertia": (1, "kg*m^2"), "initial_velocity": (0, "rad/s"),
               "constant_coefficient": (255, "1"), "velocity_threshold": (1e-3, "m/s"),
               "tire_pressure": (250e3, "Pa"), "alpha": (-0.003, "1"), "beta": (0.97, "1"),
               "coefficient_a": (84e-4, "1"), "coefficient_b": (6.2e-4, "s/m"),
               "coefficient_c": (1.6e-4, "s^2/m^2"), "traction_velocity_tolerance": (0.01, "m/s"),
               "engagement_threshold_force": (10, "N")}
    for name, (value, unit) in numbers.items():
        declaration = T.declaration(name)
        assert (tuple(declaration.default) if declaration.is_vector else declaration.default,
                declaration.unit) == (value, unit), name
    choices = {
        "friction_model": ("fixed_kinetic_friction_coefficient",
                           ("fixed_kinetic_friction_coefficient",
                            "table_lookup_kinetic_friction_coefficient")),
        "interpolation_method": ("linear", ("linear", "cubic", "spline")),
        "extrapolation_method": ("from_last_2_points", ("from_last_2_points",
                                                        "from_last_point")),
        "compliance": ("no_compliance", ("no_compliance", "specify_stiffness_and_damping")),
        "inertia": ("no_inertia", ("no_inertia", "specify_inertia_and_initial_velocity")),
        "rolling_resistance": ("specify_rolling_resistance",
                               ("no_rolling_resistance", "specify_rolling_resistance")),
        "resistance_model": ("pressure_and_velocity_dependent",
                             ("constant_coefficient", "pressure_and_velocity_dependent")),
        "initial_traction_state": ("tire_is_initially_slipping",
                                   ("tire_is_initially_slipping",
                                    "tire_is_initially_in_traction")),
    }
    for name, (default, options) in choices.items():
        declaration = T.declaration(name)
        assert (declaration.default, declaration.options) == (default, options), name
    assert [p.name for p in T.ports] == ["A", "H", "N", "S"]
    assert {d.name for d in T.parameters} == set(numbers) | set(choices)


def test_tire_with_default_options_drives_a_mass():
    """All defaults (no inertia, no compliance, pressure-model rolling resistance) on an axle
    with a driveline inertia of 0.5 kg*m^2, a torque of 30 N*m: the tire grips (the car moves
    with the tread), the rolling resistance is the formula's, and the car's momentum is the
    integral of the tread force minus the resistance."""
    model = dt.Model("defaults")
    model.add("tire", "TireFrictionParameterized")
    model.add("car", "Mass", mass=100.0)
    model.add("shaft", "Inertia", inertia=0.5)
    model.add("src", "IdealTorqueSource")
    model.add("g", "MechanicalRotationalReference")
    model.add("T", "Constant", value=30.0, unit="N*m")
    model.add("n", "Constant", value=2000.0, unit="N")
    model.connect("T.out", "src.S")
    model.connect("src.R", "tire.A", "shaft.I")
    model.connect("src.C", "g.W")
    model.connect("tire.H", "car.M")
    model.connect("n.out", "tire.N")
    result = model.simulate(stop_time=1.0, **TIGHT)
    rr = result["tire.rolling_resistance.f"]
    v = result["car.v"]
    assert np.allclose(rr, 250e3 ** -0.003 * 2000.0 ** 0.97
                       * (84e-4 + 6.2e-4 * v + 1.6e-4 * v * v) * np.tanh(4.0 * v / 1e-3),
                       rtol=2e-9, atol=1e-9)  # the rows are consistent to the tolerance
    assert np.all(result["tire.contact.mode"] == 0)
    assert np.allclose(v, 0.3 * result["shaft.w"], atol=1e-9)
    push = -result["tire.contact.f"]
    assert np.all(np.abs(push) < 0.9 * 2000.0)
    assert v[-1] == pytest.approx(np.trapezoid(push - rr, result.time) / 100.0, rel=1e-4)
    # a = (T/r - F_rr) / (m + J/r^2); the tread force is T/r less what accelerates the shaft
    accel = (100.0 - rr) / (100.0 + 0.5 / 0.09)
    assert np.allclose(push, 100.0 - 0.5 / 0.09 * accel, rtol=1e-6)
    assert closure(result) < 1e-7


@pytest.mark.parametrize("values, text", [
    (dict(rolling_radius=0), r"TireFrictionParameterized block 'tire', parameter "
                             r"'rolling_radius': Rolling radius must be greater than zero, "
                             r"got 0 m"),
    (dict(static_friction_coefficient=0), r"'static_friction_coefficient': Static friction "
                                          r"coefficient must be greater than zero, got 0"),
    (dict(kinetic_friction_coefficient=-0.7), r"'kinetic_friction_coefficient': Kinetic "
                                              r"friction coefficient must be greater than "
                                              r"zero, got -0.7"),
    (dict(static_friction_coefficient=0.7), r"'static_friction_coefficient': must be greater "
                                            r"than kinetic_friction_coefficient \(0.7\), got 0.7"),
    (dict(TABLE, static_friction_coefficient=0.85),
     r"'static_friction_coefficient': must be greater than the largest "
     r"kinetic_friction_coefficient_vector value \(0.85\), got 0.85"),
    (dict(TABLE, kinetic_friction_coefficient_vector=[0.8, 0.7, 0.6]),
     r"'kinetic_friction_coefficient_vector': has 3 elements but tire_slip_vector has 4; the "
     r"two vectors must have the same size"),
    (dict(TABLE, kinetic_friction_coefficient_vector=[0.8, 0.7, 0.6, 0.0]),
     r"'kinetic_friction_coefficient_vector': Kinetic friction coefficient vector must be "
     r"greater than zero \(element 4\), got \[0.8, 0.7, 0.6, 0.0\]"),
    (dict(TABLE, tire_slip_vector=[0, 0.2, 0.1, 1]),
     r"'tire_slip_vector': Tire slip vector must be strictly increasing, got "
     r"\[0.0, 0.2, 0.1, 1.0\]"),
    (dict(TABLE, tire_slip_vector=[0, 1], kinetic_friction_coefficient_vector=[0.8, 0.7],
          interpolation_method="spline"),
     r"'tire_slip_vector': spline interpolation needs at least 3 points, got 2"),
    (dict(TABLE, tire_slip_vector=[0, 1], kinetic_friction_coefficient_vector=[0.8, 0.7],
          interpolation_method="cubic"),
     r"'tire_slip_vector': cubic interpolation needs at least 3 points, got 2"),
    (dict(TABLE, tire_slip_vector=[0.1]), r"'tire_slip_vector': needs at least 2 elements, "
                                          r"got 1"),
    (dict(compliance="specify_stiffness_and_damping", longitudinal_stiffness=0),
     r"'longitudinal_stiffness': Longitudinal stiffness must be greater than zero, got 0 N/m"),
    (dict(compliance="specify_stiffness_and_damping", longitudinal_damping=0),
     r"'longitudinal_damping': Longitudinal damping must be greater than zero, got 0 N/\(m/s\)"),
    (dict(INERTIA, tire_inertia=0), r"'tire_inertia': Tire inertia must be greater than zero, "
                                    r"got 0 kg\*m\^2"),
    (dict(traction_velocity_tolerance=0), r"'traction_velocity_tolerance': Traction velocity "
                                          r"tolerance must be greater than zero, got 0 m/s"),
    (dict(engagement_threshold_force=0), r"'engagement_threshold_force': Engagement threshold "
                                         r"force must be greater than zero, got 0 N"),
    (dict(constant_coefficient=0.01),
     r"'constant_coefficient': is hidden by the current options; it is used only when "
     r"rolling_resistance: specify_rolling_resistance, resistance_model: constant_coefficient"),
    (dict(resistance_model="constant_coefficient", constant_coefficient=0),
     r"'constant_coefficient': Constant coefficient must be greater than zero, got 0"),
    (dict(tire_pressure=-1), r"'tire_pressure': Tire pressure must be greater than zero, "
                             r"got -1 Pa"),
    (dict(coefficient_a=0), r"'coefficient_a': Coefficient A must be greater than zero"),
    (dict(coefficient_b=0), r"'coefficient_b': Coefficient B must be greater than zero"),
    (dict(coefficient_c=0), r"'coefficient_c': Coefficient C must be greater than zero"),
    (dict(velocity_threshold=0), r"'velocity_threshold': Velocity threshold must be greater "
                                 r"than zero, got 0 m/s"),
    (dict(rolling_resistance="no_rolling_resistance", velocity_threshold=0.01),
     r"'velocity_threshold': is hidden by the current options; it is used only when "
     r"rolling_resistance: specify_rolling_resistance"),
    (dict(longitudinal_stiffness=1e5), r"'longitudinal_stiffness': is hidden by the current "
                                       r"options; it is used only when compliance: "
                                       r"specify_stiffness_and_damping"),
    (dict(tire_inertia=2), r"'tire_inertia': is hidden .* inertia: "
                           r"specify_inertia_and_initial_velocity"),
    (dict(tire_slip_vector=[0, 1]), r"'tire_slip_vector': is hidden .* friction_model: "
                                    r"table_lookup_kinetic_friction_coefficient"),
    (dict(initial_traction_state="traction"), r"'traction' is not an option; valid: "
                                              r"tire_is_initially_slipping, "
                                              r"tire_is_initially_in_traction"),
])
def test_tire_rules(values, text):
    model = dt.Model("rules")
    with pytest.raises(dt.ParameterError, match=text):
        model.add("tire", "TireFrictionParameterized", **values)
        model.add("n", "Constant", value=1000.0, unit="N")
        model.connect("n.out", "tire.N")
        model.check()


CAR_YAML = """
format_version: 2
name: coasting_car
blocks:
  body: {type: VehicleBody, mass: 1.5 t, initial_velocity: 36 km/h, frontal_area: 2.2,
         drag_coefficient: 0.3, number_of_wheels_per_axle: 1}
  front: {type: TireFrictionParameterized, rolling_radius: 310 mm,
          inertia: specify_inertia_and_initial_velocity, tire_inertia: 1.2,
          resistance_model: constant_coefficient, constant_coefficient: 0.012}
  rear: {type: TireFrictionParameterized, rolling_radius: 310 mm,
         inertia: specify_inertia_and_initial_velocity, tire_inertia: 1.2,
         tire_pressure: 2.2 bar, initial_traction_state: tire_is_initially_in_traction}
  wind: {type: Constant, value: 0, unit: m/s}
  slope: {type: Constant, value: 2, unit: deg}
connections:
  - [front.H, rear.H, body.H]
  - [body.NF, front.N]
  - [body.NR, rear.N]
  - [wind.out, body.W]
  - [slope.out, body.beta]
simulation: {stop_time: 2, solver: variable}
"""


def test_a_coasting_car_from_a_model_file(tmp_path):
    """Units in the file (t, km/h, mm, bar, deg), both tires on the body's normal forces.  The
    rear tire starts in traction, so its wheel speed (a guess) follows the car's; the front
    wheel starts at rest (initially slipping): it slides (braking, mode -1), spins up and
    grips.  The car coasts uphill slowed by drag, rolling resistance and gravity."""
    path = tmp_path / "car.yaml"
    path.write_text(CAR_YAML)
    result = dt.load(path).simulate()
    v = result["body.v"]
    assert v[0] == pytest.approx(10.0, rel=1e-12)
    assert state_events(result, "rear.contact") == []
    assert np.allclose(0.31 * result["rear.wheel.w"], v, atol=1e-8)
    front = state_events(result, "front.contact")
    assert [w for _, w in front] == ["state initial unlocked -> reverse",
                                     "state reverse -> locked"]
    t_grip = front[1][0]
    sliding = result.time < t_grip - 1e-6
    assert np.allclose(-result["front.contact.f"][sliding],
                       -0.7 * result["body.NF"][sliding], rtol=1e-6)
    # the wheel spins up at r mu_K N / J, starting from rest
    spin = 0.31 * 0.7 * result["body.NF"] / 1.2
    w_front = result["front.wheel.w"]
    assert w_front[0] == pytest.approx(0.0, abs=1e-12)
    assert np.max(np.abs(np.gradient(w_front, result.time)[1:][sliding[1:]][:-2]
                         - spin[1:][sliding[1:]][:-2])) < 1e-2 * spin[0]
    gripping = result.time > t_grip + 1e-6
    assert np.allclose(0.31 * w_front[gripping], v[gripping], atol=1e-8)
    v, t = v[gripping], result.time[gripping]
    beta = math.radians(2.0)
    assert np.allclose(result["body.NF"] + result["body.NR"], 1500.0 * G * math.cos(beta),
                       rtol=1e-9)
    nf, nr = result["body.NF"][gripping], result["body.NR"][gripping]
    front_rr = 0.012 * nf * np.tanh(4.0 * v / 1e-3)
    assert np.allclose(result["front.rolling_resistance.f"][gripping], front_rr, rtol=1e-6)
    rear_rr = 2.2e5 ** -0.003 * nr ** 0.97 * (84e-4 + 6.2e-4 * v + 1.6e-4 * v * v)
    assert np.allclose(result["rear.rolling_resistance.f"][gripping], rear_rr, rtol=1e-6)
    # rolling on both tires: (m + 2 J / r^2) dv/dt = -(drag + resistance + m g sin(beta))
    drag = 0.5 * 0.3 * RHO * 2.2 * v * v
    decel = (drag + front_rr + rear_rr + 1500.0 * G * math.sin(beta)) / (
        1500.0 + 2 * 1.2 / 0.31 ** 2)
    assert np.max(np.abs(np.gradient(v, t)[1:-1] + decel[1:-1])) < 1e-3 * decel[0]
    # decelerating: the front axle carries more than its static share
    static_front = (1.6 * math.cos(beta) - 0.5 * math.sin(beta)) * 1500.0 * G / 3.0
    assert np.all(nf > static_front)
    assert closure(result) < 1e-6


def test_changing_a_tire_value_needs_no_new_structure():
    """Values reach the inner blocks on every run: a new kinetic coefficient or radius takes
    effect with the same compiled structure."""
    model = tire_between_sources((0.0, 50.0), 10.0, kinetic_friction_coefficient=0.55)
    first = model.simulate(stop_time=0.05)
    compiled = model.compile()
    model.set("tire.kinetic_friction_coefficient", 0.6)
    model.set("tire.rolling_radius", "250 mm")
    second = model.simulate(stop_time=0.05)
    assert model.compile() is compiled
    assert -first["tire.contact.f"][-1] == pytest.approx(550.0, rel=1e-12)
    assert -second["tire.contact.f"][-1] == pytest.approx(600.0, rel=1e-12)
    assert second["tire.contact.v"][-1] == pytest.approx(0.25 * 50.0 - 10.0, rel=1e-12)
