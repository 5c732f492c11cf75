"""Rotational foundation blocks: hard stop, friction, velocity source, motion and torque sensors.

Each behaviour is checked against an independent truth (closed-form solutions, an ODE solved
separately with scipy, the friction formula at chosen velocities, energy bookkeeping) and run
once with the variable-step solver and once with the fixed-step trapezoidal rule.
"""

import math

import numpy as np
import pytest

import drivetrain as dt
from drivetrain.library import catalog

VARIABLE = dict(relative_tolerance=1e-9, absolute_tolerance=1e-11)
FIXED = dict(solver="fixed", local_solver="trapezoidal", fixed_step=1e-3)
SOLVERS = {"variable": VARIABLE, "fixed": FIXED}


def settings(solver, interval):
    """Solver settings; the fixed-step run records every step."""
    if solver == "fixed":
        return dict(FIXED, output_interval=FIXED["fixed_step"])
    return dict(VARIABLE, output_interval=interval)


def tolerance(solver, variable, fixed):
    return variable if solver == "variable" else fixed


both_solvers = pytest.mark.parametrize("solver", list(SOLVERS))


# ---- hard stop ----------------------------------------------------------------------------
J, K, D = 0.01, 100.0, 0.5          # omega_n = 100 rad/s, damping ratio 0.25
W0 = 1.3                            # impact speed (rad/s); the gap 0.1 rad is crossed in 1/13 s


def impact_model(w0=W0, law="spring_damper", damping=D, stiffness=K, initial=0.0,
                 upper=0.1, lower=-0.1):
    model = dt.Model("impact")
    model.add("J", "Inertia", inertia=J, initial_velocity=w0)
    model.add("hs", "RotationalHardStop", upper_bound=upper, lower_bound=lower,
              contact_stiffness=stiffness, contact_damping=damping, contact_law=law,
              initial_relative_angle=initial)
    model.add("ground", "MechanicalRotationalReference")
    model.connect("J.I", "hs.R")
    model.connect("hs.C", "ground.W")
    return model


def contact_rows(result):
    """Row indices from the contact event to the release event (both included)."""
    entry, release = (event.time for event in result.events[:2])
    return np.flatnonzero((result.time >= entry) & (result.time <= release))


def damped_contact(w0, k=K, d=D, inertia=J):
    """Closed form of a spring_damper contact entered at speed w0: (duration, rebound speed,
    penetration(tau), torque(tau))."""
    wn = math.sqrt(k / inertia)
    zeta = d / (2.0 * math.sqrt(k * inertia))
    wd = wn * math.sqrt(1.0 - zeta * zeta)
    duration = math.pi / wd
    rebound = -w0 * math.exp(-zeta * wn * duration)

    def penetration(tau):
        return w0 / wd * np.exp(-zeta * wn * tau) * np.sin(wd * tau)

    def rate(tau):
        return w0 / wd * np.exp(-zeta * wn * tau) * (wd * np.cos(wd * tau)
                                                      - zeta * wn * np.sin(wd * tau))

    def torque(tau):
        return k * penetration(tau) + d * rate(tau)

    return duration, rebound, penetration, torque


@both_solvers
@pytest.mark.parametrize("direction", [1.0, -1.0], ids=["upper", "lower"])
def test_hard_stop_spring_damper_impact_matches_closed_form(solver, direction):
    w0 = direction * W0
    result = impact_model(w0).simulate(stop_time=0.15, **settings(solver, 2e-5))
    duration, rebound, penetration, torque = damped_contact(w0)
    hit = 0.1 / W0
    side = "upper" if direction > 0 else "lower"
    events = [(round(e.time, 12), e.block, e.change) for e in result.events]
    assert [(b, w) for _, b, w in events] == [("hs", f"mode free -> {side} contact"),
                                             ("hs", f"mode {side} contact -> free")]
    step = 0.0 if solver == "variable" else FIXED["fixed_step"]
    assert result.events[0].time == pytest.approx(hit, abs=1e-9 + step)
    entry, release = result.events[:2]
    assert release.time - entry.time == pytest.approx(duration, abs=1e-8 + 2 * step)
    assert result["J.w"][-1] == pytest.approx(rebound, rel=tolerance(solver, 1e-6, 0.03))
    # the contact torque while in contact follows k*p + d*w of the closed form
    rows = np.flatnonzero(result["hs.mode"] == direction)
    tau = result.time[rows] - result.events[0].time
    expected = torque(tau)
    scale = np.max(np.abs(expected))
    if solver == "variable":
        assert np.max(np.abs(result["hs.t"][rows] - expected)) < 1e-5 * scale
    assert np.all(np.abs(result["hs.t"][result["hs.mode"] == 0]) < 1e-12)
    phi = result["hs.phi"]
    bound = 0.1 * direction
    deepest = np.max(direction * (phi - bound))
    assert deepest == pytest.approx(np.max(np.abs(penetration(tau))),
                                    rel=tolerance(solver, 1e-6, 0.02))
    # contact damping only dissipates: the energy lost is the integral of d*w^2 in contact
    lost = 0.5 * J * (w0 ** 2 - result["J.w"][-1] ** 2)
    contact = contact_rows(result)
    heat = np.trapezoid(D * result["J.w"][contact] ** 2, result.time[contact])
    assert heat == pytest.approx(lost, rel=tolerance(solver, 1e-4, 0.03))
    balance = result.energy_balance()
    assert balance["dissipated"][-1] == pytest.approx(lost, rel=tolerance(solver, 1e-6, 0.03))
    assert np.all(np.diff(balance["dissipated"]) >= -1e-15)
    assert balance["relative_closure"] < tolerance(solver, 1e-6, 0.03)
    in_contact = result["hs.mode"] != 0
    assert np.allclose(result["hs.power_dissipated"], D * result["hs.w"] ** 2 * in_contact)


@both_solvers
@pytest.mark.parametrize("law", ["spring_damper", "no_pull"])
def test_hard_stop_without_damping_rebounds_at_impact_speed(solver, law):
    result = impact_model(law=law, damping=0.0).simulate(stop_time=0.15, **settings(solver, 1e-4))
    duration = math.pi / math.sqrt(K / J)
    assert [e.change for e in result.events] == ["mode free -> upper contact",
                                                 "mode upper contact -> free"]
    step = 0.0 if solver == "variable" else FIXED["fixed_step"]
    entry, release = result.events[:2]
    assert release.time - entry.time == pytest.approx(duration, abs=1e-8 + 2 * step)
    assert result["J.w"][-1] == pytest.approx(-W0, rel=tolerance(solver, 1e-7, 0.03))
    balance = result.energy_balance()
    assert abs(balance["dissipated"][-1]) < 1e-12
    # at the deepest point the whole kinetic energy is held by the contact spring
    deepest = np.max(result["hs.phi"]) - 0.1
    assert 0.5 * K * deepest ** 2 == pytest.approx(0.5 * J * W0 ** 2,
                                                  rel=tolerance(solver, 1e-4, 0.03))
    assert balance["relative_closure"] < tolerance(solver, 1e-7, 0.03)


def no_pull_reference(w0, k=K, d=D, inertia=J):
    """The elasto-gap contact solved independently: (contact duration, separation speed,
    energy dissipated)."""
    from scipy.integrate import solve_ivp

    def rhs(_, state):
        p, v = state
        spring = k * max(p, 0.0)
        damping = min(max(d * v, -spring), spring)
        return [v, -(spring + damping) / inertia]

    def separation(_, state):
        return state[0]

    separation.terminal = True
    separation.direction = -1
    solution = solve_ivp(rhs, (0.0, 1.0), [0.0, w0], method="DOP853", rtol=1e-12, atol=1e-15,
                         events=separation, max_step=1e-4)
    duration = float(solution.t_events[0][0])
    speed = float(solution.y_events[0][0][1])
    return duration, speed, 0.5 * inertia * (w0 ** 2 - speed ** 2)


@both_solvers
def test_hard_stop_no_pull_never_pulls_and_matches_reference(solver):
    result = impact_model(law="no_pull").simulate(stop_time=0.15, **settings(solver, 2e-5))
    duration, speed, heat = no_pull_reference(W0)
    assert [e.change for e in result.events] == ["mode free -> upper contact",
                                                 "mode upper contact -> free"]
    step = 0.0 if solver == "variable" else FIXED["fixed_step"]
    entry, release = result.events[:2]
    assert release.time - entry.time == pytest.approx(duration, abs=1e-7 + 2 * step)
    assert result["J.w"][-1] == pytest.approx(speed, rel=tolerance(solver, 1e-5, 0.03))
    t = result["hs.t"]
    assert np.all(t >= -1e-12)               # the upper stop only pushes R back
    contact = np.flatnonzero(result["hs.mode"] == 1)
    # the torque fades to zero at separation; the damping part never exceeds the spring part
    spring = K * (result["hs.phi"][contact] - 0.1)
    assert np.all(t[contact] <= 2 * np.maximum(spring, 0) + 1e-9)
    assert t[contact[-1]] < 0.05 * t.max()
    # the last part of the rebound is free of torque although still in the contact region
    # (the damping part cancels the spring part), unlike spring_damper, which pulls there
    assert np.min(np.abs(t[contact[len(contact) // 2:]])) < 1e-9 * t.max() + 1e-12
    balance = result.energy_balance()
    assert balance["dissipated"][-1] == pytest.approx(heat, rel=tolerance(solver, 1e-5, 0.05))
    assert balance["relative_closure"] < tolerance(solver, 1e-6, 0.03)
    assert np.all(result["hs.power_dissipated"] >= -1e-12)


def test_spring_damper_pulls_at_separation_where_no_pull_does_not():
    sd = impact_model().simulate(stop_time=0.15, output_interval=1e-4, **VARIABLE)
    contact = np.flatnonzero(sd["hs.mode"] == 1)
    assert sd["hs.t"][contact[-1]] < 0.0     # d*w < 0 while the bodies separate
    np_ = impact_model(law="no_pull").simulate(stop_time=0.15, output_interval=1e-4, **VARIABLE)
    assert abs(np_["J.w"][-1]) > abs(sd["J.w"][-1])   # less dissipation at first contact


@both_solvers
@pytest.mark.parametrize("initial, side, p0", [(0.12, "upper", 0.02), (-0.15, "lower", -0.05)])
def test_hard_stop_starting_in_contact(solver, initial, side, p0):
    # one-sided stops: the other bound is out of reach
    upper, lower = (0.1, -1e3) if side == "upper" else (1e3, -0.1)
    model = impact_model(w0=0.0, damping=0.0, initial=initial, upper=upper, lower=lower)
    result = model.simulate(stop_time=0.05, **settings(solver, 1e-4))
    wn = math.sqrt(K / J)
    # it starts in contact (no entry event) with the contact spring compressed by p0
    assert result["hs.mode"][0] == (1 if side == "upper" else -1)
    assert result["hs.phi"][0] == initial
    assert result["hs.t"][0] == pytest.approx(K * p0, rel=1e-12)
    assert [e.change for e in result.events] == [f"mode {side} contact -> free"]
    step = 0.0 if solver == "variable" else FIXED["fixed_step"]
    assert result.events[0].time == pytest.approx(math.pi / (2 * wn), abs=1e-8 + 2 * step)
    # released with the speed of the stored contact energy, then free flight
    assert result["J.w"][-1] == pytest.approx(-p0 * wn, rel=tolerance(solver, 1e-7, 0.03))
    balance = result.energy_balance()
    assert balance["relative_closure"] < tolerance(solver, 1e-7, 0.03)


def test_hard_stop_starting_in_a_stiff_contact_keeps_its_initial_angle():
    model = impact_model(w0=0.0, damping=0.0, stiffness=1e6, initial=0.12, lower=-1e3)
    result = model.simulate(stop_time=1e-3, output_interval=1e-5, **VARIABLE)
    wn = math.sqrt(1e6 / J)
    assert result["hs.phi"][0] == 0.12 and result["hs.t"][0] == pytest.approx(2e4, rel=1e-12)
    assert result.events[0].time == pytest.approx(math.pi / (2 * wn), rel=1e-7)
    assert result["J.w"][-1] == pytest.approx(-0.02 * wn, rel=1e-6)


def test_hard_stop_initial_region_is_structure():
    model = impact_model(w0=0.0, damping=0.0)
    free = model.compile()
    model.set("hs.initial_relative_angle", 0.05)
    assert model.compile() is free
    model.set("hs.initial_relative_angle", 0.12)
    assert model.compile() is not free
    assert model.simulate(stop_time=0.01, output_interval=1e-3)["hs.mode"][0] == 1


def test_hard_stop_with_default_contact_parameters():
    # k = 1e6 N*m/rad on 0.01 kg*m^2: a 0.3 ms contact with damping ratio 5e-4
    model = impact_model(damping=0.1, stiffness=1e6)
    result = model.simulate(stop_time=0.1, output_interval=1e-3, **VARIABLE)
    duration, rebound, _, _ = damped_contact(W0, k=1e6, d=0.1)
    assert [e.change for e in result.events] == ["mode free -> upper contact",
                                                 "mode upper contact -> free"]
    entry, release = result.events[:2]
    assert release.time - entry.time == pytest.approx(duration, rel=1e-3)
    assert result["J.w"][-1] == pytest.approx(rebound, rel=1e-6)
    assert result.energy_balance()["relative_closure"] < 1e-6


def test_stiff_well_damped_impact_keeps_the_energy_balance():
    # omega_n = 1e4 rad/s, damping ratio 0.25: the step in torque at the entry is d*w0 = 65 N*m
    model = impact_model(damping=50.0, stiffness=1e6)
    result = model.simulate(stop_time=0.1, output_interval=1e-3, **VARIABLE)
    duration, rebound, _, _ = damped_contact(W0, k=1e6, d=50.0)
    assert result["J.w"][-1] == pytest.approx(rebound, rel=1e-4)
    assert result.energy_balance()["relative_closure"] < 1e-4


def test_hard_stop_parameters_change_without_recompiling():
    model = impact_model()
    first = model.compile()
    model.set("hs.contact_stiffness", 400.0)
    model.set("hs.upper_bound", "0.05 rad")
    assert model.compile() is first
    result = model.simulate(stop_time=0.1, output_interval=1e-4, **VARIABLE)
    duration, rebound, _, _ = damped_contact(W0, k=400.0)
    assert result.events[0].time == pytest.approx(0.05 / W0, abs=1e-9)
    entry, release = result.events[:2]
    assert release.time - entry.time == pytest.approx(duration, abs=1e-8)
    assert result["J.w"][-1] == pytest.approx(rebound, rel=1e-6)


# ---- friction -----------------------------------------------------------------------------
def friction_curve(w, brk=25.0, coulomb=20.0, viscous=0.001, velocity=0.1):
    w_st = velocity * math.sqrt(2.0)
    w_coul = velocity / 10.0
    return (math.sqrt(2.0 * math.e) * (brk - coulomb) * np.exp(-(w / w_st) ** 2) * (w / w_st)
            + coulomb * np.tanh(w / w_coul) + viscous * w)


def driven(block_type, signal="Constant", tau=None, **block_values):
    """A velocity source (signal 'S') driving ``block_type`` named 'b' between node and ground."""
    model = dt.Model("driven")
    model.add("ground", "MechanicalRotationalReference")
    source = {} if tau is None else {"input_filter_time_constant": tau}
    model.add("src", "IdealAngularVelocitySource", **source)
    model.add("S", signal, unit="rad/s")
    model.add("b", block_type, **block_values)
    model.connect("S.out", "src.S")
    model.connect("src.R", "b.R")
    model.connect("src.C", "b.C", "ground.W")
    return model


FRICTION = dict(breakaway_friction_torque=12.0, coulomb_friction_torque=8.0,
                viscous_friction_coefficient=0.3, breakaway_friction_velocity=0.2)


def curve(w):
    return friction_curve(w, 12.0, 8.0, 0.3, 0.2)


@both_solvers
def test_friction_torque_follows_the_curve_over_a_sweep(solver):
    model = driven("RotationalFriction", "Sine", **FRICTION)
    model.set("S.amplitude", 1.5)
    model.set("S.frequency", 2.0)
    result = model.simulate(stop_time=0.5, **settings(solver, 1e-3))
    w = result["b.w"]
    assert np.allclose(w, 1.5 * np.sin(2 * math.pi * 2.0 * result.time), atol=1e-9)
    assert np.allclose(result["b.t"], curve(w), rtol=1e-7, atol=1e-9)
    assert np.allclose(result["src.t"], result["b.t"], atol=1e-10)   # the source holds it
    assert np.allclose(result["b.power_dissipated"], result["b.t"] * w, atol=1e-10)
    assert np.all(result["b.power_dissipated"] >= -1e-12)
    balance = result.energy_balance()
    assert balance["supplied"][-1] == pytest.approx(balance["dissipated"][-1], rel=1e-9)
    assert balance["supplied"][-1] > 0.0


def test_friction_at_chosen_velocities():
    model = driven("RotationalFriction", **FRICTION)
    # the Stribeck term peaks at the breakaway velocity, where t = T_brk + f*w_brk (tanh 10 ~ 1)
    cases = {0.2: 12.0 + 0.3 * 0.2, -0.2: -(12.0 + 0.3 * 0.2),
             # far above it only Coulomb and viscous friction are left
             5.0: 8.0 + 0.3 * 5.0, -3.0: -(8.0 + 0.3 * 3.0),
             0.0: 0.0}
    for w, expected in cases.items():
        model.set("S.value", w)
        result = model.simulate(stop_time=0.01, output_interval=0.005)
        assert result["b.w"][-1] == pytest.approx(w, abs=1e-12)
        assert result["b.t"][-1] == pytest.approx(expected, rel=1e-7, abs=1e-12)
        assert result["b.t"][-1] == pytest.approx(curve(w), rel=1e-12, abs=1e-12)
    # the breakaway torque is the maximum of the curve at positive velocity
    sweep = np.linspace(0.001, 3.0, 30001)
    assert sweep[np.argmax(curve(sweep))] == pytest.approx(0.2, abs=2e-3)


def test_friction_decelerates_an_inertia_with_the_curve():
    model = dt.Model("coast")
    model.add("J", "Inertia", inertia=2.0, initial_velocity=1.0)
    model.add("f", "RotationalFriction", **FRICTION)
    model.add("ground", "MechanicalRotationalReference")
    model.connect("J.I", "f.R")
    model.connect("f.C", "ground.W")
    result = model.simulate(stop_time=0.1, output_interval=1e-3, **VARIABLE)
    from scipy.integrate import solve_ivp

    reference = solve_ivp(lambda _, w: -curve(w) / 2.0, (0, 0.1), [1.0], rtol=1e-11,
                          atol=1e-13, t_eval=result.time)
    assert np.allclose(result["J.w"], reference.y[0], rtol=1e-6, atol=1e-8)
    assert result.energy_balance()["relative_closure"] < 1e-6


# ---- velocity source ----------------------------------------------------------------------
@both_solvers
def test_velocity_source_driving_a_damper_gives_d_times_w(solver):
    model = driven("RotationalDamper", "Sine", damping_coefficient=0.7)
    for name, value in (("amplitude", 2.0), ("frequency", 3.0), ("bias", 0.4)):
        model.set(f"S.{name}", value)
    result = model.simulate(stop_time=0.5, **settings(solver, 1e-3))
    s = 0.4 + 2.0 * np.sin(2 * math.pi * 3.0 * result.time)
    assert np.allclose(result["src.w"], s, atol=1e-10)
    assert np.allclose(result["b.w"], s, atol=1e-10)
    assert np.allclose(result["src.t"], 0.7 * s, atol=1e-10)
    assert np.allclose(result["src.R.t"], -result["src.t"])      # t_R = -t, t_C = t
    assert np.allclose(result["src.C.t"], result["src.t"])
    balance = result.energy_balance()
    assert balance["supplied"][-1] == pytest.approx(balance["dissipated"][-1],
                                                    rel=tolerance(solver, 1e-8, 1e-3))
    assert balance["supplied"][-1] == pytest.approx(
        np.trapezoid(0.7 * s ** 2, result.time), rel=tolerance(solver, 1e-5, 1e-3))


def inertia_on_source(signal="Sine", tau=None, **signal_values):
    model = dt.Model("spin")
    model.add("ground", "MechanicalRotationalReference")
    source = {} if tau is None else {"input_filter_time_constant": tau}
    model.add("src", "IdealAngularVelocitySource", **source)
    model.add("S", signal, unit="rad/s", **signal_values)
    model.add("J", "Inertia", inertia=0.5)
    model.connect("S.out", "src.S")
    model.connect("src.R", "J.I")
    model.connect("src.C", "ground.W")
    return model


@both_solvers
def test_velocity_source_differentiates_the_signal_for_an_inertia(solver):
    model = inertia_on_source(amplitude=2.0, frequency=1.5, bias=0.8)
    result = model.simulate(stop_time=1.0, **settings(solver, 1e-3))
    omega = 2 * math.pi * 1.5
    t = result.time
    assert np.allclose(result["J.w"], 0.8 + 2.0 * np.sin(omega * t), atol=1e-9)
    # the torque the source applies is J dS/dt, from the symbolic derivative of the signal
    assert np.allclose(result["src.t"], 0.5 * 2.0 * omega * np.cos(omega * t),
                       rtol=tolerance(solver, 1e-6, 1e-2), atol=tolerance(solver, 1e-6, 0.05))
    balance = result.energy_balance()
    assert balance["relative_closure"] < tolerance(solver, 1e-6, 1e-3)


def filtered_sine(t, amplitude, omega, tau):
    """Solution of tau*dw/dt = amplitude*sin(omega*t) - w, w(0) = 0."""
    a = omega * tau
    return amplitude / (1 + a * a) * (np.sin(omega * t) - a * np.cos(omega * t)
                                      + a * np.exp(-t / tau))


@both_solvers
def test_filtered_velocity_source_follows_a_first_order_lag(solver):
    tau, omega = 0.05, 2 * math.pi * 2.0
    model = inertia_on_source(tau=tau, amplitude=3.0, frequency=2.0)
    result = model.simulate(stop_time=0.6, **settings(solver, 1e-3))
    t = result.time
    expected = filtered_sine(t, 3.0, omega, tau)
    assert np.allclose(result["src.w"], expected, atol=tolerance(solver, 1e-7, 1e-3))
    assert np.allclose(result["J.w"], result["src.w"], atol=1e-10)
    assert np.allclose(result["src.w_f"], result["src.w"], atol=1e-12)
    # the torque accelerates the inertia along the filtered velocity: J (S - w_f) / tau
    s = 3.0 * np.sin(omega * t)
    assert np.allclose(result["src.t"], 0.5 * (s - expected) / tau,
                       atol=tolerance(solver, 1e-5, 0.2))
    assert result.energy_balance()["relative_closure"] < tolerance(solver, 1e-6, 1e-3)


def test_filtered_velocity_source_starts_settled_on_its_input():
    model = inertia_on_source("Constant", tau=0.1, value=2.0)
    result = model.simulate(stop_time=0.3, output_interval=0.01, **VARIABLE)
    assert np.allclose(result["J.w"], 2.0, atol=1e-10)
    assert np.allclose(result["src.t"], 0.0, atol=1e-8)


def test_velocity_source_time_constant_zero_or_not_is_structure():
    model = inertia_on_source(amplitude=3.0, frequency=2.0)
    direct = model.compile()
    unfiltered = model.simulate(stop_time=0.3, output_interval=1e-3, **VARIABLE)
    assert np.allclose(unfiltered["J.w"], 3.0 * np.sin(4 * math.pi * unfiltered.time), atol=1e-9)
    model.set("src.input_filter_time_constant", 0.05)
    filtered = model.compile()
    assert filtered is not direct                     # other equations: recompiled
    result = model.simulate(stop_time=0.3, output_interval=1e-3, **VARIABLE)
    assert np.allclose(result["J.w"], filtered_sine(result.time, 3.0, 4 * math.pi, 0.05),
                       atol=1e-7)
    model.set("src.input_filter_time_constant", "20 ms")
    assert model.compile() is filtered                # same equations, another number
    result = model.simulate(stop_time=0.3, output_interval=1e-3, **VARIABLE)
    assert np.allclose(result["J.w"], filtered_sine(result.time, 3.0, 4 * math.pi, 0.02),
                       atol=1e-7)
    model.set("src.input_filter_time_constant", 0)
    assert model.compile() is direct


# ---- motion sensor ------------------------------------------------------------------------
@both_solvers
def test_motion_sensor_integrates_the_relative_velocity(solver):
    model = driven("IdealRotationalMotionSensor", "Sine", initial_angle="30 deg")
    for name, value in (("amplitude", 2.0), ("frequency", 1.5), ("bias", 0.4)):
        model.set(f"S.{name}", value)
    result = model.simulate(stop_time=1.0, **settings(solver, 1e-3))
    t, omega = result.time, 2 * math.pi * 1.5
    assert np.allclose(result["b.W"], 0.4 + 2.0 * np.sin(omega * t), atol=1e-10)
    angle = math.radians(30) + 0.4 * t + 2.0 / omega * (1 - np.cos(omega * t))
    assert np.allclose(result["b.A"], angle, atol=tolerance(solver, 1e-8, 1e-5))
    assert np.allclose(result["b.R.t"], 0.0) and np.allclose(result["b.C.t"], 0.0)
    assert np.allclose(result["src.t"], 0.0, atol=1e-12)


@both_solvers
def test_motion_sensor_transmits_no_torque(solver):
    model = dt.Model("sensed")
    model.add("J", "Inertia", inertia=0.3, initial_velocity=2.5)
    model.add("J2", "Inertia", inertia=0.7, initial_velocity=-1.0)
    model.add("m", "IdealRotationalMotionSensor")
    model.connect("J.I", "m.R")
    model.connect("m.C", "J2.I")
    result = model.simulate(stop_time=0.2, **settings(solver, 1e-3))
    assert np.allclose(result["J.w"], 2.5) and np.allclose(result["J2.w"], -1.0)
    assert np.allclose(result["m.W"], 3.5, atol=1e-12)
    assert np.allclose(result["m.A"], 3.5 * result.time, atol=1e-9)   # initial_angle 0


# ---- torque sensor ------------------------------------------------------------------------
@both_solvers
@pytest.mark.parametrize("placement", ["between inertia and spring", "between spring and ground"])
def test_torque_sensor_reads_the_spring_torque(solver, placement):
    k, inertia, w0 = 40.0, 0.1, 1.2
    model = dt.Model("sensed")
    model.add("J", "Inertia", inertia=inertia, initial_velocity=w0)
    model.add("k", "RotationalSpring", spring_rate=k)
    model.add("s", "IdealTorqueSensor")
    model.add("ground", "MechanicalRotationalReference")
    if placement == "between inertia and spring":
        model.connect("J.I", "s.R")
        model.connect("s.C", "k.R")
        model.connect("k.C", "ground.W")
    else:
        model.connect("J.I", "k.R")
        model.connect("k.C", "s.R")
        model.connect("s.C", "ground.W")
    result = model.simulate(stop_time=0.5, **settings(solver, 1e-3))
    wn = math.sqrt(k / inertia)
    expected = k * w0 / wn * np.sin(wn * result.time)
    assert np.allclose(result["s.T"], result["k.t"], atol=1e-12)
    assert np.allclose(result["s.T"], expected, atol=tolerance(solver, 1e-6, 0.02))
    assert np.allclose(result["s.R.w"], result["s.C.w"])
    assert np.allclose(result["s.C.t"], -result["s.R.t"])
    assert result.energy_balance()["relative_closure"] < tolerance(solver, 1e-6, 1e-3)


# ---- validation ---------------------------------------------------------------------------
@pytest.mark.parametrize("block_type, values, parameter, text, when", [
    ("RotationalHardStop", {"upper_bound": -0.2}, "upper_bound",
     "Upper bound must be greater than the lower bound", "compile"),
    ("RotationalHardStop", {"upper_bound": 0.05, "lower_bound": 0.05}, "upper_bound",
     "Upper bound must be greater than the lower bound", "compile"),
    ("RotationalHardStop", {"contact_stiffness": -1.0}, "contact_stiffness",
     "Contact stiffness must be greater than or equal to zero", "add"),
    ("RotationalHardStop", {"contact_damping": -0.1}, "contact_damping",
     "Contact damping must be greater than or equal to zero", "add"),
    ("RotationalHardStop", {"contact_law": "no-pull"}, "contact_law",
     "'no-pull' is not an option (did you mean 'no_pull'?); valid: spring_damper, no_pull",
     "add"),
    ("RotationalFriction", {"breakaway_friction_torque": 19.0}, "breakaway_friction_torque",
     "Breakaway friction torque must be greater than or equal to the Coulomb friction torque",
     "compile"),
    ("RotationalFriction", {"breakaway_friction_velocity": 0.0}, "breakaway_friction_velocity",
     "Breakaway friction velocity must be greater than zero", "add"),
    ("RotationalFriction", {"coulomb_friction_torque": -1.0}, "coulomb_friction_torque",
     "Coulomb friction torque must be greater than or equal to zero", "add"),
    ("RotationalFriction", {"viscous_friction_coefficient": -1.0},
     "viscous_friction_coefficient",
     "Viscous friction coefficient must be greater than or equal to zero", "add"),
    ("IdealAngularVelocitySource", {"input_filter_time_constant": -0.01},
     "input_filter_time_constant",
     "Input filter time constant must be greater than or equal to zero", "add"),
])
def test_validation_rules_name_block_and_parameter(block_type, values, parameter, text, when):
    model = dt.Model("bad")
    if when == "add":
        with pytest.raises(dt.ParameterError) as error:
            model.add("x", block_type, **values)
    else:
        model.add("x", block_type, **values)
        model.add("J", "Inertia")
        model.add("ground", "MechanicalRotationalReference")
        model.connect("J.I", "x.R")
        model.connect("x.C", "ground.W")
        with pytest.raises(dt.ParameterError) as error:
            model.compile()
    message = str(error.value)
    assert f"{block_type} block 'x', parameter '{parameter}'" in message
    assert text in message


def test_equal_breakaway_and_coulomb_torque_is_valid():
    model = driven("RotationalFriction", breakaway_friction_torque=20.0,
                   coulomb_friction_torque=20.0)
    model.set("S.value", 0.1)
    result = model.simulate(stop_time=0.01, output_interval=0.01)
    assert result["b.t"][-1] == pytest.approx(20.0 * math.tanh(10.0) + 0.001 * 0.1, rel=1e-12)


def test_sensor_signals_must_match_units():
    model = dt.Model("units")
    model.add("src", "IdealTorqueSource")
    model.add("m", "IdealRotationalMotionSensor")
    model.connect("m.A", "src.S")
    with pytest.raises(dt.ConnectionError, match="m.A carries 'rad'"):
        model.compile()


# ---- declarations -------------------------------------------------------------------------
TABLE = {
    "RotationalHardStop": {
        "ports": ["R", "C"],
        "parameters": {"upper_bound": (0.1, "rad"), "lower_bound": (-0.1, "rad"),
                       "contact_stiffness": (1e6, "N*m/rad"),
                       "contact_damping": (0.1, "N*m/(rad/s)"),
                       "contact_law": ("spring_damper", ("spring_damper", "no_pull")),
                       "initial_relative_angle": (0.0, "rad")},
        "variables": ["phi", "w", "t", "mode", "power_dissipated"],
    },
    "RotationalFriction": {
        "ports": ["R", "C"],
        "parameters": {"breakaway_friction_torque": (25.0, "N*m"),
                       "coulomb_friction_torque": (20.0, "N*m"),
                       "viscous_friction_coefficient": (0.001, "N*m/(rad/s)"),
                       "breakaway_friction_velocity": (0.1, "rad/s")},
        "variables": ["w", "t", "power_dissipated"],
    },
    "IdealAngularVelocitySource": {
        "ports": ["R", "C", ("S", "in", "rad/s")],
        "parameters": {"input_filter_time_constant": (0.0, "s")},
        "variables": ["t", "w"],
    },
    "IdealRotationalMotionSensor": {
        "ports": ["R", "C", ("W", "out", "rad/s"), ("A", "out", "rad")],
        "parameters": {"initial_angle": (0.0, "rad")},
        "variables": ["W", "A"],
    },
    "IdealTorqueSensor": {
        "ports": ["R", "C", ("T", "out", "N*m")],
        "parameters": {},
        "variables": ["T"],
    },
}


@pytest.mark.parametrize("type_name", list(TABLE))
def test_declarations_match_the_table(type_name):
    cls = catalog.load(type_name)
    assert cls.library == "foundation/rotational"
    spec = TABLE[type_name]
    ports = []
    for port in cls.ports:
        if port.is_signal:
            ports.append((port.name, port.direction, port.unit))
        else:
            assert port.domain.name == "rotational"
            ports.append(port.name)
    assert ports == spec["ports"]
    assert [p.name for p in cls.parameters] == list(spec["parameters"])
    block = cls("x")
    for declaration in cls.parameters:
        default, unit = spec["parameters"][declaration.name]
        if declaration.is_choice:
            assert declaration.default == default and declaration.options == unit
        else:
            assert declaration.unit == unit
            assert declaration.default == default
        assert block.values[declaration.name] == default
    doc = cls.__doc__
    assert doc and "=" in doc                 # the docstring states the equations


@pytest.mark.parametrize("type_name", list(TABLE))
def test_logged_variables(type_name):
    model = dt.Model("log")
    model.add("x", type_name)
    model.add("ground", "MechanicalRotationalReference")
    model.add("J", "Inertia")
    model.connect("J.I", "x.R")
    model.connect("x.C", "ground.W")
    if type_name == "IdealAngularVelocitySource":
        model.add("S", "Constant", value=0.01, unit="rad/s")
        model.connect("S.out", "x.S")
    result = model.simulate(stop_time=0.01, output_interval=0.005)
    for name in TABLE[type_name]["variables"]:
        assert f"x.{name}" in result.names
