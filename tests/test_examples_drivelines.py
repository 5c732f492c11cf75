"""Bundled driveline example models (clutches, engines, transmissions, vehicles, belt and chain
drives): each loads, runs, and shows its point against a check worked out by hand or by an
independent integration (lock times, gear ratios, steady speeds, kinematics, energy)."""

import math
import subprocess
import sys

import numpy as np
import pytest
import yaml
from scipy.integrate import solve_ivp

import drivetrain as dt
from drivetrain import examples

NAMES = ["sdl_simple_clutch", "sdl_clutch_engage", "sdl_simple_transmission", "sdl_dual_clutch",
         "sdl_hydraulic_clutch", "sdl_manual_transmission", "sdl_vehicle", "sdl_power_window",
         "sdl_sheet_metal_feeder", "sdl_4wd_dynamics"]
RPM = math.pi / 30.0
G = 9.81                      # the g of the example files and of the Vehicle Body


def load(name):
    return dt.load(examples.path(name))


def at(result, name, t):
    """Value of a logged variable at the output row nearest to t."""
    return float(result[name][np.argmin(np.abs(result.time - t))])


def event_times(result, block, text):
    return [e.time for e in result.events if e.block == block and text in e.change]


def closure(result):
    return float(result.energy_balance()["relative_closure"])


def engine_torque(w, throttle, p_max, n_max_power):
    """Generic Engine, spark ignition, well above the stall speed: throttle * P_max/W0 *
    (1 + x - x^2), x = w / W0."""
    w0 = n_max_power * RPM
    x = w / w0
    return throttle * p_max / w0 * (1.0 + x - x * x)


# ---- every example ----------------------------------------------------------------------------
@pytest.mark.parametrize("name", NAMES)
def test_example_file_is_listed_described_and_complete(name):
    assert name in examples.names()
    text = examples.path(name).read_text(encoding="utf-8")
    first = text.splitlines()[0]
    assert first.startswith("# ") and len(first) > 20
    assert examples.description(name) == first[2:].strip()
    assert examples.missing_blocks(name) == []
    load(name)                                   # parses and validates
    data = yaml.safe_load(text)
    assert data["format_version"] == 2 and data["name"] == name
    assert 0 < float(data["simulation"]["stop_time"]) <= 8
    assert isinstance(data["log"], list) and data["log"]


def test_the_command_line_runs_an_example(tmp_path):
    out = tmp_path / "clutch.csv"
    done = subprocess.run([sys.executable, "-m", "drivetrain.cli", "examples", "sdl_simple_clutch",
                           "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    header = out.read_text().splitlines()[0].split(",")
    assert header[0] == "time" and "clutch.mode" in header and "load.w" in header


# ---- sdl_simple_clutch ------------------------------------------------------------------------
@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_simple_clutch_locks_when_the_hand_computed_slip_vanishes(solver):
    result = load("sdl_simple_clutch").simulate(solver=solver)
    j1, j2, drive, w0, t_on = 0.5, 2.0, 50.0, 2000 * RPM, 0.1
    tk = 0.3 * 2 * 0.100 * 0.002 * (1.0e6 - 100.0)      # mu_k N r_eff A (p - p_th)
    w1_on = w0 + drive / j1 * t_on                        # the flywheel speeds up until t_on
    slip_rate = tk * (1 / j1 + 1 / j2) - drive / j1
    t_lock = t_on + w1_on / slip_rate
    locks = event_times(result, "clutch", "-> locked")
    step = 1e-3 if solver == "fixed" else 0.0
    assert len(locks) == 1 and locks[0] == pytest.approx(t_lock, abs=2e-5 + 2 * step)
    lock_speed = tk / j2 * (t_lock - t_on)
    assert at(result, "load.w", locks[0] + 1e-6) == pytest.approx(lock_speed, rel=2e-3)
    # locked: both accelerate at drive / (J1 + J2); the clutch carries J2 times that
    late = result.time > locks[0] + 0.01
    assert np.allclose(result["clutch.t"][late], j2 * drive / (j1 + j2), rtol=1e-6)
    assert np.all(result["clutch.mode"][late] == 0)
    assert np.allclose(result["engine.w"][late], result["load.w"][late], rtol=1e-7)
    end = result.time[-1]
    assert result["load.w"][-1] == pytest.approx(
        lock_speed + drive / (j1 + j2) * (end - t_lock), rel=2e-3)
    assert closure(result) < (1e-5 if solver == "variable" else 2e-3)


# ---- sdl_clutch_engage ------------------------------------------------------------------------
def test_clutch_engage_locks_and_settles_at_the_torque_balance():
    result = load("sdl_clutch_engage").simulate()
    locks = event_times(result, "clutch", "-> locked")
    assert len(locks) == 1 and 1.0 < locks[0] < 3.0
    assert np.all(result["clutch.w"][result.time < locks[0] - 0.01] < 0)   # load lags: mode -1
    assert np.all(result["clutch.mode"][result.time > locks[0] + 1e-3] == 0)
    # the engine is pulled down but stays well above its stall speed plus threshold (600 rpm)
    assert result["engine.w"].min() > 1000 * RPM
    # steady state: 0.6 P_max/W0 (1 + x - x^2) = c w, x = w/W0 -> a quadratic in w
    w0 = 5000 * RPM
    a = 0.6 * 100e3 / w0
    c = 1.0
    roots = np.roots([a / w0 ** 2, c - a / w0, -a])
    w_ss = float(max(r.real for r in roots))
    assert result["load.w"][-1] == pytest.approx(w_ss, rel=1e-3)
    assert result["engine.w"][-1] == pytest.approx(w_ss, rel=1e-3)
    assert result["engine.t"][-1] == pytest.approx(c * w_ss, rel=2e-3)
    assert closure(result) < 1e-5


def test_clutch_engage_fixed_step_agrees():
    variable = load("sdl_clutch_engage").simulate(stop_time=3)
    fixed = load("sdl_clutch_engage").simulate(stop_time=3, solver="fixed", fixed_step=2e-3)
    lock_v = event_times(variable, "clutch", "-> locked")[0]
    lock_f = event_times(fixed, "clutch", "-> locked")[0]
    assert lock_f == pytest.approx(lock_v, abs=5e-3)
    assert fixed["load.w"][-1] == pytest.approx(variable["load.w"][-1], rel=2e-3)
    assert closure(fixed) < 5e-3


# ---- sdl_simple_transmission ------------------------------------------------------------------
@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_simple_transmission_ratios_and_shift(solver):
    result = load("sdl_simple_transmission").simulate(solver=solver)
    w_in = 1500 * RPM
    first = event_times(result, "clutch1", "-> locked")
    release = event_times(result, "clutch1", "locked -> forward")
    second = event_times(result, "clutch2", "-> locked")
    assert len(first) == 1 and len(release) == 1 and len(second) == 1
    assert first[0] < 2.5 < release[0] < second[0] < 5.0
    in_first = (result.time > first[0] + 0.01) & (result.time < 2.5)
    in_second = result.time > second[0] + 0.01
    assert np.allclose(result["load.w"][in_first], w_in / 3.0, rtol=1e-6)
    assert np.allclose(result["load.w"][in_second], w_in / 1.5, rtol=1e-6)
    # locked in a gear, the clutch carries the drag c w_out; the open one nothing
    assert np.allclose(result["clutch1.t"][in_first], 0.5 * w_in / 3.0, rtol=1e-6)
    assert np.allclose(result["clutch2.t"][in_first], 0.0, atol=1e-9)
    assert np.allclose(result["clutch2.t"][in_second], 0.5 * w_in / 1.5, rtol=1e-6)
    # independent: J dw/dt = tK(t) - c w, tK = mu_k N r A (p(t) - p_th), p ramping 0.1-0.3 s
    def rhs(t, y):
        p = np.interp(t, [0, 0.1, 0.3], [0, 0, 8e5])
        return [(0.3 * 2 * 0.1 * 0.002 * max(p - 1e4, 0.0) - 0.5 * y[0]) / 2.0]
    reach = lambda t, y: y[0] - w_in / 3.0  # noqa: E731
    reach.terminal = True
    ivp = solve_ivp(rhs, (0, 2.5), [0.0], events=reach, rtol=1e-10, atol=1e-12, max_step=0.01)
    step = 1e-3 if solver == "fixed" else 0.0
    assert first[0] == pytest.approx(float(ivp.t_events[0][0]), abs=1e-4 + 2 * step)
    assert closure(result) < (5e-5 if solver == "variable" else 1e-3)


# ---- sdl_hydraulic_clutch ---------------------------------------------------------------------
def hydraulic_lock_time():
    """The same system integrated here: actuator lag, threshold, engine curve, load drag."""
    j_e, j_l = 0.2, 1.2

    def rhs(t, y):
        p, w_e, w_l = y
        supply = 2e6 if t >= 0.2 else 0.0
        tk = 0.3 * 2 * 0.1 * 0.0015 * max(p - 2e5, 0.0)
        return [(supply - p) / 0.1, (engine_torque(w_e, 0.5, 100e3, 5000) - tk) / j_e,
                (tk - 0.8 * w_l) / j_l]

    meet = lambda t, y: y[1] - y[2]  # noqa: E731
    meet.terminal = True
    y0 = [0.0, 2500 * RPM, 0.0]
    part = solve_ivp(rhs, (0, 0.2), y0, rtol=1e-10, atol=1e-10)
    rest = solve_ivp(rhs, (0.2, 2.5), part.y[:, -1], events=meet, rtol=1e-10, atol=1e-10,
                     max_step=0.005)
    return float(rest.t_events[0][0]), float(rest.y_events[0][0][1]), rest


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_hydraulic_clutch_lock_time_matches_an_independent_integration(solver):
    t_lock, w_lock, ivp = hydraulic_lock_time()
    # the engine stays above stall + threshold, so its full curve applies throughout
    assert np.all(ivp.y[1] > 600 * RPM)
    kw = {"solver": "fixed", "fixed_step": 2e-3} if solver == "fixed" else {}
    result = load("sdl_hydraulic_clutch").simulate(**kw)
    locks = event_times(result, "clutch", "-> locked")
    assert len(locks) == 1
    assert locks[0] == pytest.approx(t_lock, abs=2e-4 if solver == "variable" else 6e-3)
    assert at(result, "load.w", locks[0] + 1e-6) == pytest.approx(
        w_lock, rel=2e-3 if solver == "variable" else 5e-3)
    # the pressure is the first-order lag of the valve step; no torque below the preload
    t = result.time
    expected = np.where(t > 0.2, 2e6 * (1 - np.exp(-(t - 0.2) / 0.1)), 0.0)
    assert np.allclose(result["pressure_line.out"], expected,
                       atol=2e3 if solver == "variable" else 6e4)
    below = result["pressure_line.out"] < 2e5 * 0.999
    assert np.allclose(result["clutch.t"][below], 0.0, atol=1e-9)
    assert closure(result) < (1e-5 if solver == "variable" else 1e-3)


# ---- sdl_dual_clutch --------------------------------------------------------------------------
def test_dual_clutch_launch_and_power_shift():
    result = load("sdl_dual_clutch").simulate()
    odd_lock = event_times(result, "odd_clutch", "-> locked")
    odd_open = event_times(result, "odd_clutch", "locked -> forward")
    even_lock = event_times(result, "even_clutch", "-> locked")
    assert len(odd_lock) == 1 and len(odd_open) == 1 and len(even_lock) == 1
    assert odd_lock[0] < 2.5 < odd_open[0] < even_lock[0] < 4.5
    ratio = result["engine.w"] / result["out_shaft.w"]
    first = (result.time > odd_lock[0] + 0.01) & (result.time < 2.5)
    second = result.time > even_lock[0] + 0.01
    assert np.allclose(ratio[first], 3.2, rtol=1e-6)
    assert np.allclose(ratio[second], 1.9, rtol=1e-6)
    # the engine speed drops across the shift by about the step of the ratios (the car's
    # speed barely changes in 0.5 s)
    before, after = at(result, "engine.w", 2.5), at(result, "engine.w", even_lock[0] + 1e-3)
    v_before, v_after = at(result, "body.v", 2.5), at(result, "body.v", even_lock[0] + 1e-3)
    assert after / before == pytest.approx(1.9 / 3.2 * v_after / v_before, rel=2e-2)
    # wheel kinematics: tire slip (r w - v) / |v| from the logged speeds, small when rolling
    moving = result.time > 1.0
    slip = (0.3 * result["rear.w"][moving] - result["body.v"][moving]) / result["body.v"][moving]
    assert np.allclose(result["rear.S"][moving], slip, rtol=1e-5, atol=1e-7)
    assert np.all((slip > 0) & (slip < 0.05))
    # final drive: wheel = out_shaft / 3.7
    assert np.allclose(result["rear.w"][first] * 3.7, result["out_shaft.w"][first], rtol=1e-7)
    assert result["body.v"][-1] > result["body.v"][0] + 8.0
    assert closure(result) < 1e-5


def test_dual_clutch_fixed_step_agrees():
    variable = load("sdl_dual_clutch").simulate(stop_time=3.2)
    fixed = load("sdl_dual_clutch").simulate(stop_time=3.2, solver="fixed", fixed_step=1e-3)
    for block in ("odd_clutch", "even_clutch"):
        for v, f in zip(event_times(variable, block, "->"), event_times(fixed, block, "->")):
            assert f == pytest.approx(v, abs=3e-3)
    assert fixed["engine.w"][-1] / fixed["out_shaft.w"][-1] == pytest.approx(1.9, rel=1e-6)
    assert fixed["body.v"][-1] == pytest.approx(variable["body.v"][-1], rel=2e-3)
    assert closure(fixed) < 1e-3


# ---- sdl_manual_transmission ------------------------------------------------------------------
def test_manual_transmission_synchronizer_matches_speeds_before_the_dog_engages():
    result = load("sdl_manual_transmission").simulate(stop_time=1.2)
    cone_lock = event_times(result, "sync.cone_b", "forward -> locked")
    dog_in = [e.time for e in result.events
              if e.block == "sync.dog_b" and (e.change.endswith("-> locked")
                                             or e.change.endswith("locked by others"))]
    clutch_lock = event_times(result, "clutch", "-> locked")
    assert len(cone_lock) == 1 and dog_in and len(clutch_lock) == 1
    assert 0.1 < cone_lock[0] < dog_in[0] < 0.7 < clutch_lock[0]
    # nothing happens on the first-gear side
    assert not [e for e in result.events if e.block in ("sync.cone_a", "sync.dog_a")
                and "-> locked" in e.change]
    # synchronised: the second-gear wheel turns with the output shaft, the input shaft at
    # twice its speed
    t_sync = cone_lock[0] + 0.005
    assert at(result, "second_wheel.w", t_sync) == pytest.approx(
        at(result, "output.w", t_sync), rel=1e-4)
    assert at(result, "input.w", t_sync) == pytest.approx(2.0 * at(result, "output.w", t_sync),
                                                          rel=1e-4)
    # the dog ring stays engaged beyond clearance + overlap (5 + 3 mm) after the lever is let go
    late = result.time > 0.75
    assert np.all(result["sync.dog_b.x"][late] > 0.008)
    # in gear with the clutch locked: engine = 2.0 * 3.9 * wheel speed
    locked = result.time > clutch_lock[0] + 0.01
    assert np.allclose(result["engine.w"][locked], 7.8 * result["rear.w"][locked], rtol=1e-6)
    assert result["body.v"][-1] > result["body.v"][locked][0]        # the engine pulls
    assert closure(result) < 1e-5


# ---- sdl_vehicle ------------------------------------------------------------------------------
SR = [0, 0.2, 0.4, 0.6, 0.7, 0.8, 0.87, 0.92, 0.95]
TR = [2, 1.8, 1.6, 1.4, 1.3, 1.2, 1.1, 1, 0.98]
K = [12, 12.2, 12.5, 13, 13.5, 14.5, 16, 18.5, 22]


def assert_converter_follows_its_tables(result, times):
    """Impeller torque (w_I / K(SR))^2 and turbine torque TR(SR) times it, SR = w_T / w_I below
    the tables' last point (the converter of sdl_vehicle and sdl_4wd_dynamics)."""
    for t in times:
        w_i, w_t = at(result, "engine.w", t), at(result, "turbine.w", t)
        sr = w_t / w_i
        assert sr < 0.95
        tau_i = (w_i / np.interp(sr, SR, K)) ** 2
        assert at(result, "converter.impeller_torque", t) == pytest.approx(tau_i, rel=1e-6)
        assert at(result, "converter.turbine_torque", t) == pytest.approx(
            np.interp(sr, SR, TR) * tau_i, rel=1e-6)


def fixed_step_run_agreeing_with_variable_step(name):
    """The first 2 s on the fixed-step solver (2 ms), checked against the variable-step run."""
    variable = load(name).simulate(stop_time=2)
    fixed = load(name).simulate(stop_time=2, solver="fixed", fixed_step=2e-3)
    assert fixed["body.v"][-1] == pytest.approx(variable["body.v"][-1], rel=5e-3)
    assert fixed["engine.w"][-1] == pytest.approx(variable["engine.w"][-1], rel=5e-3)
    assert closure(fixed) < 5e-3
    return fixed


def test_vehicle_converter_differential_and_lockup():
    result = load("sdl_vehicle").simulate()
    locks = event_times(result, "lockup", "-> locked")
    assert len(locks) == 1 and 4.0 < locks[0] < 4.5
    assert_converter_follows_its_tables(result, (0.5, 1.0, 2.0, 3.0))
    # torque multiplication at launch: turbine torque about twice the impeller torque
    assert at(result, "converter.torque_ratio", 0.3) > 1.85
    # open differential: w_D = (3.6 / 2) (w_S1 + w_S2), side shafts on the rear tires
    sides = result["rear_left.w"] + result["rear_right.w"]
    assert np.allclose(result["gearbox.F.w"], 1.8 * sides, rtol=1e-7, atol=1e-7)
    assert np.allclose(result["turbine.w"], 2.1 * result["gearbox.F.w"], rtol=1e-7, atol=1e-7)
    # locked up: engine and turbine turn together
    after = result.time > locks[0] + 0.01
    assert np.allclose(result["engine.w"][after], result["turbine.w"][after], rtol=1e-7)
    # the body carries its weight on the four wheels (level road)
    assert np.allclose(2 * (result["body.NF"] + result["body.NR"]), 1500 * G, rtol=1e-9)
    # load transfer to the rear while accelerating: above the static share a/(a+b) of m g
    assert at(result, "body.NR", 1.0) > 1.02 * 1500 * G * 1.3 / 2.8 / 2
    assert result["body.v"][-1] > 15.0
    assert closure(result) < 1e-5


def test_vehicle_fixed_step_agrees():
    fixed_step_run_agreeing_with_variable_step("sdl_vehicle")


# ---- sdl_4wd_dynamics -------------------------------------------------------------------------
def test_4wd_open_differentials_split_speed_and_torque():
    result = load("sdl_4wd_dynamics").simulate(log="all")
    assert_converter_follows_its_tables(result, (0.5, 1.0, 2.0))
    assert at(result, "converter.torque_ratio", 0.3) > 1.85       # torque multiplied at launch
    # gearbox 2.5 and the open center differential (ratio 1): w_D = (w_front + w_rear) / 2
    front, rear = result["front_shaft.R.w"], result["rear_shaft.R.w"]
    assert np.allclose(result["turbine.w"], 2.5 * result["gearbox.F.w"], rtol=1e-7, atol=1e-7)
    assert np.allclose(result["gearbox.F.w"], 0.5 * (front + rear), rtol=1e-7, atol=1e-7)
    # the axle differentials (final drive 3.6): w_D = 1.8 (w_left + w_right)
    assert np.allclose(front, 1.8 * (result["front_left.w"] + result["front_right.w"]),
                       rtol=1e-7, atol=1e-7)
    assert np.allclose(rear, 1.8 * (result["rear_left.A.w"] + result["rear_right.A.w"]),
                       rtol=1e-7, atol=1e-7)
    # an open differential passes equal torques to its two sides: front and rear shafts carry
    # the same torque, half of what the gearbox delivers; the driving torque is not small
    assert np.allclose(result["front_shaft.T"], result["rear_shaft.T"], rtol=1e-7, atol=1e-6)
    assert at(result, "front_shaft.T", 0.6) > 200.0
    # the body carries its weight on the four wheels (level road), with load transfer to the
    # rear while accelerating: the pitch balance about the front contact points gives
    # 2 (a + b) NR = h (F_drag + m dv/dt) + a m g
    m, a, b, h = 1600.0, 1.3, 1.4, 0.6
    assert np.allclose(2 * (result["body.NF"] + result["body.NR"]), m * G, rtol=1e-9)
    dv = np.gradient(result["body.v"], result.time)
    drag = 0.5 * 0.38 * 1.2 * 2.6 * result["body.v"] ** 2
    expected_nr = (h * (drag + m * dv) + a * m * G) / (2 * (a + b))
    middle = (result.time > 1.0) & (result.time < 2.9)
    assert np.allclose(result["body.NR"][middle], expected_nr[middle], rtol=2e-3)
    # all four tires drive: Magic Formula slips forward, friction-parameterized tires grip
    assert at(result, "front_left.S", 1.0) > 0.005
    assert result["body.v"][-1] > 10.0
    assert closure(result) < 1e-5


def test_4wd_fixed_step_agrees():
    fixed = fixed_step_run_agreeing_with_variable_step("sdl_4wd_dynamics")
    assert np.allclose(fixed["front_shaft.T"], fixed["rear_shaft.T"], rtol=1e-6, atol=1e-6)


# ---- sdl_power_window -------------------------------------------------------------------------
@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_power_window_lifts_the_glass_at_the_hand_computed_speed(solver):
    result = load("sdl_power_window").simulate(solver=solver)
    r_drum, ratio, eta, t_stall, w_free = 0.03, 60.0, 0.65, 0.5, 4000 * RPM
    mass, c, k, x0, bearing = 3.5, 40.0, 50.0, 0.6867, 1e-4
    t = 1.0
    x = at(result, "glass.x", t)
    # quasi-steady: T_stall (1 - w_m / w_free) * ratio * eta = (m g + c v - F_B) R + b w_drum,
    # w_m = ratio * v / R, F_B = k (x0 - x) the balance spring: linear in v
    lhs0, lhs1 = t_stall * ratio * eta, t_stall * ratio * eta * ratio / (r_drum * w_free)
    rhs0, rhs1 = (mass * G - k * (x0 - x)) * r_drum, c * r_drum + bearing / r_drum
    v = (lhs0 - rhs0) / (lhs1 + rhs1)
    assert at(result, "glass.v", t) == pytest.approx(v, rel=3e-3)
    # the glass goes up; the cable does not slip on the drum (capstan grip, two turns)
    moving = result.time > 0.2
    assert np.all(result["glass.v"][moving] > 0.19)
    assert np.allclose(result["glass.v"][moving], -r_drum * result["drive.S.w"][moving],
                       rtol=1e-3)
    assert np.all(result["drive.tension_a"] > 0) and np.all(result["drive.tension_b"] > 0)
    # end B is held by the balance spring: its tension is the spring force
    assert np.allclose(result["drive.tension_b"], result["balance_spring.f"], rtol=1e-9,
                       atol=1e-3 if solver == "variable" else 1e-2)
    assert closure(result) < (1e-5 if solver == "variable" else 1e-2)


# ---- sdl_sheet_metal_feeder -------------------------------------------------------------------
@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_sheet_metal_feeder_ratio_chain_force_and_feed(solver):
    result = load("sdl_sheet_metal_feeder").simulate(solver=solver)
    r_a, r_b, r_roll, slack, drag = 0.08, 0.04, 0.05, 0.01, 400.0
    w_a = 100 * RPM
    taut = event_times(result, "chain", "slack -> taut (x > S/2)")
    slackened = event_times(result, "chain", "-> slack")
    assert len(taut) == 2 and len(slackened) == 2
    # the slack is taken up during the ramp: R_A * alpha t^2 / 2 = S/2 with the roll at rest
    # gives the earliest possible instant; the chain damping drags the roll a little before
    earliest = 0.1 + math.sqrt(slack / (r_a * w_a / 0.1))
    step = 5e-4 if solver == "fixed" else 0.0
    assert earliest - step <= taut[0] < earliest + 0.003
    # steady feed: the roll at R_A/R_B times sprocket A, the chain carries the guide drag
    hold = (result.time > 0.4) & (result.time < 0.5)
    v = r_roll * r_a / r_b * w_a
    assert np.allclose(result["sheet.v"][hold], v, rtol=5e-3)
    assert np.allclose(np.abs(result["chain.f"][hold]), drag * v * r_roll / r_b, rtol=1e-2)
    # feed per index: the sheet advances r_roll/R_B times the chain travel at A less the change
    # of the chain displacement; about r_roll * R_A/R_B * (angle of A)
    angle = w_a * 0.4
    x_end = at(result, "sheet.x", 1.0)
    dx = at(result, "chain.x", 1.0)
    assert x_end == pytest.approx(r_roll / r_b * (r_a * angle - dx), rel=1e-3)
    assert x_end == pytest.approx(r_roll * r_a / r_b * angle, abs=slack / 2 * r_roll / r_b)
    assert result["sheet.x"][-1] == pytest.approx(2 * x_end, rel=5e-3)
    assert closure(result) < (1e-5 if solver == "variable" else 5e-3)
