"""The gear and mechanism example models (sdl_*), each checked against an independent truth.

Every example loads, names only library blocks, and simulates (both solvers where the model
allows it); each then shows its point against a hand calculation: gear ratios from the teeth
ratios (Willis equation for the planetary sets), steady speeds and first-order responses of the
drives, efficiencies from the ordinary mesh efficiencies, the torque bias ratio of a worm-gear
differential, the clutch-limited torque split and the lock instants of a slipping clutch or
brake (the closed-form solution of J dw/dt = G tK - c w), the backlash's first contact time,
the ratchet's advance per cycle, the detent stepping positions, and the energy balance.
"""

import functools
import math

import numpy as np
import pytest

import drivetrain as dt
from drivetrain import examples
from drivetrain.modelfile import read_document

NAMES = ["sdl_simple_gear", "sdl_backlash", "sdl_gearbox_efficiency",
         "sdl_custom_planetary_gear", "sdl_epicyclic_gearbox", "sdl_torsen_differential",
         "sdl_limited_slip_differential", "sdl_variable_gear", "sdl_stepping_mechanism",
         "sdl_stepping_mechanism_with_detents", "sdl_crcr", "sdl_Ravigneaux_4_speed"]
SOLVERS = ["variable", "fixed"]
# energy closure: the variable-step solver at the files' tolerances, the fixed-step backward
# Euler at its default 1 ms step (first order, so a looser bound)
CLOSURE = {"variable": 1e-5, "fixed": 1e-2}


@functools.lru_cache(maxsize=None)
def run(name, solver="variable", local_solver=None):
    """The example simulated with its own settings (log: all), cached per solver."""
    model = dt.load(examples.path(name))
    extra = {"local_solver": local_solver} if local_solver else {}
    return model.simulate(solver=solver, log="all", **extra)


def at(result, name, time):
    """The value of ``name`` at the last output row at or before ``time``."""
    index = int(np.searchsorted(result.time, time, side="right")) - 1
    return float(result[name][index])


def event_times(result, block, change):
    return [e.time for e in result.events if e.block == block and change in e.change]


# ---- all examples -------------------------------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_example_file_is_listed_and_complete(name):
    assert name in examples.names()
    assert examples.missing_blocks(name) == []
    text = examples.path(name).read_text(encoding="utf-8").splitlines()
    assert text[0].startswith("# ") and len(text[0]) > 30
    assert examples.description(name) == text[0][2:].strip()
    assert sum(line.startswith("#") for line in text[:12]) >= 4  # what to look at
    data = read_document(examples.path(name))
    assert data["format_version"] == 2
    assert data["name"] == name
    assert 0 < float(data["simulation"]["stop_time"]) <= 3
    assert isinstance(data["log"], list) and data["log"]
    # every logged name is a variable of the model
    result = run(name)
    for pattern in data["log"]:
        assert pattern in result.names, pattern
    assert result.time[-1] == pytest.approx(float(data["simulation"]["stop_time"]))


# ---- sdl_simple_gear ----------------------------------------------------------------------

@pytest.mark.parametrize("solver", SOLVERS)
def test_simple_gear_ratio_and_first_order_spin_up(solver, record_property):
    r = run("sdl_simple_gear", solver)
    g, torque, c, j_motor, j_load = 3.0, 10.0, 2.0, 0.01, 0.5
    # ratio, opposite directions, at every output time
    assert np.allclose(r["gear.F.w"], -r["gear.B.w"] / g, rtol=0, atol=1e-9)
    # power conservation of the ideal gear: t_B w_B + t_F w_F = 0
    assert np.allclose(r["gear.B.t"] * r["gear.B.w"] + r["gear.F.t"] * r["gear.F.w"], 0,
                       atol=1e-6)
    tau = (j_load + g ** 2 * j_motor) / c
    w_end = g * torque / c
    worst = 0.0
    for t in (0.2, 0.4, 0.8, 1.5, 2.5):
        expected = -w_end * (1 - math.exp(-(t - 0.1) / tau))
        worst = max(worst, abs(at(r, "load.w", t) - expected))
    record_property("load_speed_error", float(worst))
    assert worst < (1e-4 if solver == "variable" else 0.05)
    assert at(r, "load.w", 0.099) == pytest.approx(0.0, abs=1e-9)  # before the step
    assert r.energy_balance()["relative_closure"] < CLOSURE[solver]


# ---- sdl_backlash -------------------------------------------------------------------------

@pytest.mark.parametrize("solver", SOLVERS)
def test_backlash_dead_band_and_first_contact(solver, record_property):
    r = run("sdl_backlash", solver)
    amplitude, f, g, b = 20.0, 1.0, 2.0, math.radians(0.5)
    omega = 2 * math.pi * f
    # follower angle -(A/g)(1 - cos(omega t))/omega reaches -b
    t_contact = math.acos(1 - omega * g * b / amplitude) / omega
    contacts = event_times(r, "backlash", "free -> lower contact")
    record_property("first_contact_time", float(contacts[0]))
    assert contacts[0] == pytest.approx(t_contact, abs=1e-5 if solver == "variable" else 1.5e-3)
    # before the play is taken up the load stands still and no torque passes
    before = r.time < contacts[0] - 1e-3
    assert np.all(np.abs(r["load.w"][before]) < 1e-12)
    assert np.all(np.abs(r["backlash.t"][before]) < 1e-9)
    # free flight inside the play: no torque; contact only beyond the bounds
    phi, torque = r["backlash.phi"], r["backlash.t"]
    inside = np.abs(phi) < b * (1 - 1e-6)
    assert np.all(np.abs(torque[inside]) < 1e-9)
    assert np.max(np.abs(phi)) > b                     # the stops are reached
    knocks = [e.time for e in r.events if e.block == "backlash" and "free ->" in e.change]
    assert len(knocks) >= 4                            # knocking as the motion reverses
    # the follower still turns at half the motor speed (gear ratio 2, opposite directions)
    assert np.allclose(r["gear.F.w"], -r["gear.B.w"] / g, atol=1e-9)
    assert r.energy_balance()["relative_closure"] < CLOSURE[solver]


# ---- sdl_gearbox_efficiency ---------------------------------------------------------------

@pytest.mark.parametrize("solver", SOLVERS)
def test_gearbox_efficiency_forward_and_reverse(solver, record_property):
    r = run("sdl_gearbox_efficiency", solver)
    eta = 0.9
    p_in, p_out = r["p_in.out"], r["p_out.out"]
    # the sensors measure what the gear's ports say
    assert np.allclose(p_in, r["gear.B.t"] * r["gear.B.w"], rtol=1e-5, atol=1e-6)
    assert np.allclose(p_out, -r["gear.F.t"] * r["gear.F.w"], rtol=1e-5, atol=1e-6)
    t = r.time
    forward = (t > 0.05) & (t < 0.6)
    reverse = (t > 0.65) & (t < 0.95)
    assert np.all(p_in[forward] > 0) and np.all(p_in[reverse] < 0)   # power flow turns round
    errors = np.abs(r["efficiency.out"][forward | reverse] - eta)
    record_property("efficiency_error", float(np.max(errors)))
    assert np.max(errors) < 1e-6
    assert np.allclose(p_out[forward], eta * p_in[forward], rtol=1e-6)
    assert np.allclose(p_in[reverse], eta * p_out[reverse], rtol=1e-6)
    assert np.allclose(r["gear.power_dissipated"], np.abs(p_in - p_out), atol=1e-6)
    assert r.energy_balance()["relative_closure"] < CLOSURE[solver]


# ---- sdl_custom_planetary_gear ------------------------------------------------------------

@pytest.mark.parametrize("solver", SOLVERS)
def test_custom_planetary_matches_block_and_willis(solver, record_property):
    r = run("sdl_custom_planetary_gear", solver)
    for a, b in (("ref_sun.w", "custom_sun.w"), ("ref_load.w", "custom_load.w"),
                 ("ref_gear.w_P", "sun_planet.P.w")):
        assert np.allclose(r[a], r[b], rtol=1e-6, atol=1e-6)
    k = 4.0                                               # N_R / N_S = 80 / 20
    moving = r.time > 0.05
    assert np.allclose(r["custom_sun.w"][moving], (1 + k) * r["custom_load.w"][moving],
                       rtol=1e-9)
    # planet speed (Willis, carrier frame): w_P - w_C = -(N_S/N_P)(w_S - w_C)
    assert np.allclose(r["sun_planet.P.w"] - r["custom_load.w"],
                       -(r["custom_sun.w"] - r["custom_load.w"]) / 1.5, atol=1e-6)
    eta = (1 + k * 0.97 * 0.99) / (1 + k)
    carrier_power = -(r["sun_planet.C.t"] + r["ring_planet.C.t"]) * r["custom_load.w"]
    sun_power = r["sun_planet.S.t"] * r["custom_sun.w"]
    measured = carrier_power[moving] / sun_power[moving]
    record_property("efficiency", float(np.mean(measured)))
    assert np.allclose(measured, eta, rtol=1e-6)
    # first-order spin-up: (J_C + (1+k)^2 eta J_S) dw/dt = (1+k) eta T - c w
    tau = (0.1 + (1 + k) ** 2 * eta * 0.002) / 0.5
    w_inf = (1 + k) * eta * 5 / 0.5
    worst = max(abs(at(r, "custom_load.w", t) - w_inf * (1 - math.exp(-t / tau)))
                for t in (0.3, 0.8, 2.0))
    record_property("speed_error", float(worst))
    assert worst < (0.01 if solver == "variable" else 0.2)
    assert r.energy_balance()["relative_closure"] < CLOSURE[solver]


# ---- sdl_epicyclic_gearbox ----------------------------------------------------------------

@pytest.mark.parametrize("solver", SOLVERS)
def test_epicyclic_gearbox_ratio_and_efficiency(solver, record_property):
    r = run("sdl_epicyclic_gearbox", solver)
    r1, r2, eta_mesh = 60 / 20, 63 / 18, 0.98
    moving = r.time > 0.05
    w_c, w_out = r["mesh1.C.w"][moving], r["mesh2.R.w"][moving]
    assert np.allclose(w_out, w_c * (1 - r1 / r2), rtol=1e-9)          # 7:1
    assert w_c[-1] / w_out[-1] == pytest.approx(7.0, rel=1e-9)
    p_in = (r["mesh1.C.t"] + r["mesh2.C.t"])[moving] * w_c
    p_out = -r["mesh2.R.t"][moving] * w_out
    expected = (1 - r1 / r2) / (1 - eta_mesh ** 2 * r1 / r2)
    record_property("efficiency", float(np.mean(p_out / p_in)))
    assert np.allclose(p_out / p_in, expected, rtol=1e-6)
    assert expected == pytest.approx(0.808, abs=1e-3)
    assert at(r, "mesh1.C.w", 1.0) == pytest.approx(150.0, rel=1e-6)
    assert r.energy_balance()["relative_closure"] < CLOSURE[solver]


# ---- sdl_torsen_differential --------------------------------------------------------------

@pytest.mark.parametrize("solver", SOLVERS)
def test_torsen_torque_bias_and_kinematics(solver, record_property):
    r = run("sdl_torsen_differential", solver)
    w_c, w1, w2 = r["crown.F.w"], r["wheel1.w"], r["wheel2.w"]
    assert np.allclose(w_c, (w1 + w2) / 2, atol=1e-7)                   # differential
    assert np.allclose(r["crown.B.w"], 3 * w_c, atol=1e-7)              # crown wheel 3:1
    bias = 1 / (0.7 * 0.5)                                               # 2.857
    t_end = r.time[-1]
    ratio = at(r, "road2.t", t_end) / at(r, "road1.t", t_end)
    record_property("torque_bias_ratio", float(ratio))
    assert ratio == pytest.approx(bias, rel=1e-5)
    # steady state: w1 + w2 = 2 w_C and c2 w2 = bias c1 w1
    w_carrier = 100.0
    w1_expected = 2 * w_carrier / (1 + bias * 1 / 10)
    assert at(r, "wheel1.w", t_end) == pytest.approx(w1_expected, rel=1e-5)
    assert at(r, "wheel2.w", t_end) == pytest.approx(2 * w_carrier - w1_expected, rel=1e-5)
    # the torques the suns pass to the wheels carry the same ratio
    assert at(r, "worm2.S.t", t_end) / at(r, "worm1.S.t", t_end) == pytest.approx(bias, rel=1e-5)
    assert r.energy_balance()["relative_closure"] < CLOSURE[solver]


# ---- sdl_limited_slip_differential --------------------------------------------------------

@pytest.mark.parametrize("solver", SOLVERS)
def test_limited_slip_differential_phases(solver, record_property):
    r = run("sdl_limited_slip_differential", solver)
    c1, c2, w_c = 1.0, 10.0, 100.0
    tol = dict(rel=1e-5) if solver == "variable" else dict(rel=1e-3)
    # open: equal torques, c1 w1 = c2 w2, w1 + w2 = 2 w_C
    assert at(r, "wheel1.w", 0.55) == pytest.approx(2 * w_c * c2 / (c1 + c2), **tol)
    assert at(r, "road1.t", 0.55) == pytest.approx(at(r, "road2.t", 0.55), **tol)
    # slipping clutch with kinetic torque tK: c2 w2 - c1 w1 = 2 tK
    t_k = 0.12 * 6 * 0.1 * 0.003 * (1.389e6 - 100)     # mu N r_e A (P - P_threshold)
    assert at(r, "clutch.t", 1.15) == pytest.approx(t_k, rel=1e-9)
    w2 = (2 * t_k + 2 * w_c * c1) / (c1 + c2)
    assert at(r, "wheel2.w", 1.15) == pytest.approx(w2, **tol)
    assert at(r, "wheel1.w", 1.15) == pytest.approx(2 * w_c - w2, **tol)
    record_property("slipping_wheel1_speed", at(r, "wheel1.w", 1.15))
    # 30 bar: locks after 1.2 s; the locked clutch carries (c2 - c1) w_C / 2 = 450 N*m
    locks = event_times(r, "clutch", "-> locked")
    assert len(locks) == 1 and 1.2 < locks[0] < 1.3
    assert at(r, "wheel1.w", 1.75) == pytest.approx(w_c, **tol)
    assert at(r, "wheel2.w", 1.75) == pytest.approx(w_c, **tol)
    assert at(r, "clutch.t", 1.75) == pytest.approx((c2 - c1) * w_c / 2, **tol)
    assert at(r, "clutch.mode", 1.75) == 0
    # differential kinematics throughout: w_D = 3 (w1 + w2) / 2
    assert np.allclose(r["differential.gear.B.w"], 1.5 * (r["wheel1.w"] + r["wheel2.w"]),
                       atol=1e-6)
    assert r.energy_balance()["relative_closure"] < CLOSURE[solver]


# ---- sdl_variable_gear --------------------------------------------------------------------

@pytest.mark.parametrize("solver", SOLVERS)
def test_variable_gear_steady_speeds(solver, record_property):
    r = run("sdl_variable_gear", solver)
    torque, c_e, c_l = 100.0, 0.05, 5.0
    for t, g in ((1.19, 3.0), (2.29, 1.0)):
        assert at(r, "vrt.ratio", t) == pytest.approx(g, rel=1e-9)
        w_b = torque / (c_e + c_l / g ** 2)
        assert at(r, "engine.w", t) == pytest.approx(w_b, rel=2e-3)
        assert at(r, "load.w", t) == pytest.approx(w_b / g, rel=2e-3)
        assert at(r, "engine.w", t) / at(r, "load.w", t) == pytest.approx(g, rel=1e-4)
        record_property(f"engine_speed_g{g:g}", at(r, "engine.w", t))
    # during the ratio ramp the follower keeps following w_B / g
    assert at(r, "engine.w", 1.35) / at(r, "load.w", 1.35) == pytest.approx(2.0, rel=1e-3)
    assert r.energy_balance()["relative_closure"] < CLOSURE[solver]


# ---- sdl_stepping_mechanism ---------------------------------------------------------------

@pytest.mark.parametrize("solver", SOLVERS)
def test_stepping_mechanism_ratchets_one_way(solver, record_property):
    # fixed step: trapezoidal, as backward Euler damps the stiff arm mode (35 Hz) numerically
    # and would lose ~10 % of the energy at a 1 ms step
    r = run("sdl_stepping_mechanism", solver, "trapezoidal" if solver == "fixed" else None)
    lead, amplitude, f = 0.005, 20.0, 2.0
    step = lead * (2 * amplitude / (2 * math.pi * f)) / (2 * math.pi)      # 2.533 mm
    x = r["load.x"]
    for n in (1, 2, 3):
        assert at(r, "load.x", n / f) == pytest.approx(n * step, rel=0.01)
    record_property("advance_per_cycle_mm", at(r, "load.x", 1.5) / 3 * 1e3)
    assert np.min(np.diff(x)) > -1e-6                     # never goes down
    assert np.min(r["screw.w"]) > -1e-6                   # the screw never turns back
    # forward stroke: drive locked, hold free; return stroke: drive free, hold locked
    for t in (0.1, 0.6, 1.1):
        assert at(r, "drive.mode", t) == 0 and at(r, "hold.mode", t) == 1
    for t in (0.375, 0.875, 1.375):
        assert at(r, "drive.mode", t) == 1 and at(r, "hold.mode", t) == 0
        assert at(r, "screw.w", t) == pytest.approx(0.0, abs=1e-6)
    # the lifted weight's potential energy is what the crank put in (no friction losses)
    assert r.energy_balance()["relative_closure"] < (1e-4 if solver == "variable" else 1e-3)


# ---- sdl_stepping_mechanism_with_detents --------------------------------------------------

@pytest.mark.parametrize("solver", SOLVERS)
def test_detent_stepping_positions(solver, record_property):
    r = run("sdl_stepping_mechanism_with_detents", solver)
    radius, speed, pulse = 0.05, 2.0, 0.25
    pitch = radius * speed * pulse                                   # 25 mm per step
    worst = 0.0
    for n, t in enumerate((0.098, 0.548, 1.048, 1.548)):
        worst = max(worst, abs(at(r, "carriage.x", t) - n * pitch))
        assert abs(at(r, "carriage.v", t)) < 1e-4                    # at rest in the notch
    record_property("position_error_mm", float(worst * 1e3))
    assert worst < 5e-5
    # the rope stays taut; at rest it carries the 12 N return force
    assert np.min(r["drum.tension_a"]) > 0
    assert at(r, "drum.tension_a", 1.548) == pytest.approx(12.0, rel=1e-3)
    # while moving between notches the detents act (pull in, push back)
    assert np.max(np.abs(r["detent_25.f"])) > 5.0
    if solver == "variable":
        assert r.energy_balance()["relative_closure"] < 1e-5


# ---- sdl_crcr -----------------------------------------------------------------------------

@pytest.mark.parametrize("solver", SOLVERS)
def test_crcr_ratios_and_shift_lock_times(solver, record_property):
    r = run("sdl_crcr", solver)
    k = 2.5
    ratios = {0.95: 1 + k, 1.95: 1 + k - k * k / (1 + k), 2.95: 1.0}
    for t, ratio in ratios.items():
        assert at(r, "set1.S.w", t) / at(r, "vehicle.w", t) == pytest.approx(ratio, rel=1e-6)
    # the first gear holds the run-up without slipping
    assert event_times(r, "brake_1", "locked ->")[0] == pytest.approx(1.0, abs=1e-6)
    # shift 1-2: J dw/dt = G tK - c w from w(1) = 200/3.5 until w = 200/ratio_2
    j, c, t_k = 2.0, 0.5, 0.12 * 8 * 0.1 * 0.005 * (1e6 - 100)   # mu N r_e A (P - P_th)
    gain = (1 + k) * (1 + k) / k - k                                 # d w_S2 / d w_out = 2.4

    t_direct = 480.0                                  # the direct clutch's tK signal

    def lock_time(start, w0, w1, torque):
        w_inf = torque / c
        return start + j / c * math.log((w_inf - w0) / (w_inf - w1))

    t12 = lock_time(1.0, 200 / (1 + k), 200 / ratios[1.95], gain * t_k)
    t23 = lock_time(2.0, 200 / ratios[1.95], 200.0, t_direct)
    got12 = event_times(r, "brake_2", "-> locked")[0]
    got23 = event_times(r, "direct", "-> locked")[0]
    record_property("lock_time_error_12", float(got12 - t12))
    record_property("lock_time_error_23", float(got23 - t23))
    tol = 1e-4 if solver == "variable" else 2e-3
    assert got12 == pytest.approx(t12, abs=tol)
    assert got23 == pytest.approx(t23, abs=tol)
    # the oncoming brake slips at its kinetic capacity (sun 2 turning backwards, held by -tK)
    assert at(r, "brake_2.t", 1.05) == pytest.approx(-t_k, rel=1e-9)
    assert at(r, "direct.t", 2.2) == pytest.approx(t_direct, rel=1e-9)
    # heat of the 2-3 shift: only the direct clutch slips, tK (200 - w) integrated over the slip
    slipping = (r.time > 2.0) & (r.time < got23)
    heat = np.trapezoid(r["direct.power_dissipated"][slipping], r.time[slipping])
    w_inf, w0 = t_direct / c, 200 / ratios[1.95]
    grid = np.linspace(2.0, t23, 2001)
    speed = w_inf - (w_inf - w0) * np.exp(-(grid - 2.0) * c / j)
    expected_heat = np.trapezoid(t_direct * (200.0 - speed), grid)
    record_property("shift_heat_J", float(heat))
    assert heat == pytest.approx(expected_heat, rel=0.01)
    assert r.energy_balance()["relative_closure"] < CLOSURE[solver]


# ---- sdl_Ravigneaux_4_speed ---------------------------------------------------------------

def ravigneaux_ratios(g_rss, g_rsl):
    """Input / output speed of the four gears, from the two Ravigneaux constraints
    (g_RSS - 1) w_C = g_RSS w_R - w_SS and (g_RSL + 1) w_C = g_RSL w_R + w_SL."""
    first = g_rss                                            # w_C = 0, input on SS
    second = g_rss - (g_rss - 1) * g_rsl / (g_rsl + 1)       # w_SL = 0, input on SS
    third = 1.0                                              # SS and C on the input
    fourth = g_rsl / (g_rsl + 1)                             # w_SL = 0, input on C
    return first, second, third, fourth


@pytest.mark.parametrize("solver", SOLVERS)
def test_ravigneaux_four_speeds_and_shift_lock_times(solver, record_property):
    r = run("sdl_Ravigneaux_4_speed", solver)
    g_rss, g_rsl, w_in, j, c = 3.0, 2.0, 200.0, 2.0, 0.5
    ratios = ravigneaux_ratios(g_rss, g_rsl)
    assert ratios == pytest.approx((3.0, 5 / 3, 1.0, 2 / 3))
    for t, ratio in zip((0.74, 1.49, 2.24, 2.99), ratios):
        assert at(r, "input.R.w", t) / at(r, "vehicle.w", t) == pytest.approx(ratio, rel=1e-6)
    # the kinematics of the set hold at every instant: both constraints
    w_c, w_r, w_ss, w_sl = (r[f"gear.{p}.w"] for p in ("C", "R", "SS", "SL"))
    assert np.allclose((g_rss - 1) * w_c, g_rss * w_r - w_ss, atol=1e-6)
    assert np.allclose((g_rsl + 1) * w_c, g_rsl * w_r + w_sl, atol=1e-6)

    # kinetic torque mu_k N r A (P - P_th) of the oncoming element
    def capacity(surfaces, pressure):
        return 0.12 * surfaces * 0.1 * 0.005 * (pressure - 100)

    # each shift: 10 ms of coasting (J dw/dt = -c w), then J dw/dt = G T_k - c w until the
    # output reaches the next gear's speed; G is d w_element / d w_out with the other element held
    def lock_time(shift, ratio_before, ratio_after, gain, torque):
        w0 = w_in / ratio_before * math.exp(-c * 0.01 / j)
        w_inf = gain * torque / c
        return shift + 0.01 + j / c * math.log((w_inf - w0) / (w_inf - w_in / ratio_after))

    gain_12 = (g_rsl + 1) * g_rss / (g_rss - 1) - g_rsl      # SL against the output, SS held
    gain_23 = g_rss / (g_rss - 1)                            # C against the output, SS held
    gain_34 = g_rsl                                          # SL against the output, C held
    assert (gain_12, gain_23, gain_34) == pytest.approx((2.5, 1.5, 2.0))
    expected = {
        "brake_sl": lock_time(0.75, ratios[0], ratios[1], gain_12, capacity(8, 1e6)),
        "direct": lock_time(1.5, ratios[1], ratios[2], gain_23, capacity(12, 1e6)),
        "brake_sl 4th": lock_time(2.25, ratios[2], ratios[3], gain_34, capacity(8, 5e5)),
    }
    sl_locks = event_times(r, "brake_sl", "-> locked")
    got = {"brake_sl": sl_locks[0], "direct": event_times(r, "direct", "-> locked")[0],
           "brake_sl 4th": sl_locks[1]}
    tol = 1e-4 if solver == "variable" else 2e-3
    for key, value in expected.items():
        record_property(f"lock_time_error_{key.replace(' ', '_')}", float(got[key] - value))
        assert got[key] == pytest.approx(value, abs=tol), key
    # the off-going elements let go at the shift instants
    assert event_times(r, "brake_c", "locked ->")[0] == pytest.approx(0.75, abs=1e-6)
    assert event_times(r, "forward", "locked ->")[0] == pytest.approx(2.25, abs=1e-6)
    # while it slips the oncoming brake holds the large sun with its kinetic torque
    assert abs(at(r, "brake_sl.t", 0.8)) == pytest.approx(capacity(8, 1e6), rel=1e-9)
    # 2nd gear holds: the reaction at SL carries the drag, d w_SL / d w_out = 2.5 times less
    assert abs(at(r, "brake_sl.t", 1.4)) == pytest.approx(c * w_in / ratios[1] / gain_12,
                                                          rel=1e-4)
    assert r.energy_balance()["relative_closure"] < CLOSURE[solver]
