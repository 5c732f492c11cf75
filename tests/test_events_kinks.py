"""Inputs whose derivative jumps (a ramp starting, a saturation reaching its limit): the event
there re-initialises the state, and the velocities that follow the input's rate jump.

Each repro runs on both solvers and is checked against its closed form; the events are counted
(integrator restarts: the start, then one per kink or physical event, no extras).
"""

import pathlib

import numpy as np
import pytest
import yaml

import drivetrain as dt
from drivetrain import update

SOLVERS = [dict(solver="variable"),
           dict(solver="fixed", fixed_step=1e-3, local_solver="trapezoidal")]
IDS = ["variable", "fixed"]


def inside(result, start, stop):
    """Which rows are strictly inside (start, stop)."""
    select = (result.time > start) & (result.time < stop)
    assert select.any()
    return select


def rows(result, name, start, stop):
    """(times, values of ``name``) at the rows strictly inside (start, stop)."""
    select = inside(result, start, stop)
    return result.time[select], result[name][select]


# ---- A: a clutch pressure ramp, the clutch's driven side a massless node -----------------------
RAMP_START = 0.2
SLOPE_A = 1e6      # Pa/s
DAMPING = 10.0     # N*m/(rad/s)
# torque per pascal above the threshold (defaults): mu_k N r A = 0.3 * 4 * 0.130 m * 0.001 m^2
PER_PASCAL = 0.3 * 4 * 0.130 * 0.001
THRESHOLD = 100.0  # Pa
W0 = 100.0         # rad/s, J1 at the start; J1 = J2 = 1 kg*m^2


def clutch_on_a_damper():
    m = dt.Model("clutch ramp")
    m.add("J1", "Inertia", inertia=1.0, initial_velocity=W0)
    m.add("c", "DiskFrictionClutch")
    m.add("d", "RotationalDamper", damping_coefficient=DAMPING)
    m.add("J2", "Inertia", inertia=1.0)
    m.add("p", "Ramp", start_time=RAMP_START, slope=SLOPE_A, unit="Pa")
    m.connect("J1.I", "c.B")
    m.connect("c.F", "d.R")
    m.connect("d.C", "J2.I")
    m.connect("p.out", "c.P")
    return m


@pytest.mark.parametrize("settings", SOLVERS, ids=IDS)
def test_a_pressure_ramp_on_a_clutch_before_a_massless_node(settings):
    result = clutch_on_a_damper().simulate(stop_time=1.5, output_interval=1e-3, **settings)
    # slipping: the massless node passes the clutch torque tau = a s (s = t - t_engage) to the
    # damper; J1 loses what J2 gains, w1 = 100 - a s^2/2, w2 = a s^2/2, node = w2 + tau/d
    a = PER_PASCAL * SLOPE_A
    t_engage = RAMP_START + THRESHOLD / SLOPE_A
    # lock when the node reaches w1 - tolerance: a s^2 + (a/d) s - (100 - 0.001) = 0
    s_lock = (-a / DAMPING + np.sqrt((a / DAMPING) ** 2 + 4 * a * (W0 - 1e-3))) / (2 * a)
    t_lock = t_engage + s_lock
    close = dict(rel=1e-5, abs=1e-6) if settings["solver"] == "variable" else \
        dict(rel=2e-3, abs=2e-3)
    t, w1 = rows(result, "J1.w", 0.0, RAMP_START)
    assert w1 == pytest.approx(W0, **close)
    slipping = inside(result, t_engage + 1e-3, t_lock - 1e-3)
    s = result.time[slipping] - t_engage
    assert result["J1.w"][slipping] == pytest.approx(W0 - a * s ** 2 / 2, **close)
    assert result["J2.w"][slipping] == pytest.approx(a * s ** 2 / 2, **close)
    assert result["c.F.w"][slipping] == pytest.approx(a * s ** 2 / 2 + a * s / DAMPING, **close)
    [lock] = [e for e in result.events if e.after == "locked"]
    assert lock.time == pytest.approx(t_lock, abs=1e-6 if settings["solver"] == "variable"
                                      else 1e-3)
    # locked: J1 and the node turn as one; the damper shares the momentum 100 out
    # exponentially, w1 - w2 = (w1 - w2)(t_lock) exp(-2 d (t - t_lock))
    locked = inside(result, lock.time + 1e-3, 1.5)
    t, w1, w2 = result.time[locked], result["J1.w"][locked], result["J2.w"][locked]
    difference = a * s_lock / DAMPING * np.exp(-2 * DAMPING * (t - lock.time))
    assert w1 + w2 == pytest.approx(W0, **close)
    assert w1 - w2 == pytest.approx(difference, rel=2e-3 if settings["solver"] == "fixed"
                                    else 1e-4, abs=1e-4)
    assert [(e.block, e.after) for e in result.events] == [("c", "reverse"), ("c", "locked")]
    if settings["solver"] == "variable":
        # the start, the ramp's start, the engagement (tau's kink), the lock: nothing else
        assert result.stats["restarts"] == 4
    assert result.energy_balance()["relative_closure"] < (1e-6 if settings["solver"] ==
                                                          "variable" else 1e-3)


# ---- B: a saturated torque ramp on a spring through a massless node ---------------------------
K, D, J = 100.0, 2.0, 0.5          # spring N*m/rad, damper N*m/(rad/s), inertia kg*m^2
T0, SLOPE_B, LIMIT = 0.1, 40.0, 10.0  # ramp start s, N*m/s, saturation N*m
T1 = T0 + LIMIT / SLOPE_B          # the torque reaches the limit: 0.35 s


def spring_driven_by(build_torque):
    """source -> spring -> massless node -> damper -> inertia, the torque from the signal
    blocks that ``build_torque(model)`` adds (it returns the signal output that drives)."""
    m = dt.Model("kinked torque")
    m.add("g", "MechanicalRotationalReference")
    m.add("src", "IdealTorqueSource")
    m.add("k", "RotationalSpring", spring_rate=K)
    m.add("d", "RotationalDamper", damping_coefficient=D)
    m.add("J", "Inertia", inertia=J)
    m.connect(build_torque(m), "src.S")
    m.connect("src.C", "g.W")
    m.connect("src.R", "k.R")
    m.connect("k.C", "d.R")
    m.connect("d.C", "J.I")
    return m


def saturated_ramp(m):
    m.add("ramp", "Ramp", start_time=T0, slope=SLOPE_B, unit="N*m")
    m.add("sat", "Saturation", upper_limit=LIMIT, lower_limit=-LIMIT)
    m.connect("ramp.out", "sat.in")
    return "sat.out"


def torque_b(t):
    return np.clip(SLOPE_B * (t - T0), 0.0, LIMIT)


@pytest.mark.parametrize("settings", SOLVERS, ids=IDS)
def test_a_saturated_torque_ramp_makes_the_spring_velocity_jump_at_each_kink(settings):
    result = spring_driven_by(saturated_ramp).simulate(stop_time=1.0, output_interval=1e-3,
                                                       log="all", **settings)
    # the spring holds the source's torque: k phi = T, so its velocity is w = T'/k: 0 before
    # the ramp, slope/k on it, 0 once saturated; it jumps by +-slope/k at the two kinks
    jump = SLOPE_B / K
    assert rows(result, "k.w", 0.0, T0)[1] == pytest.approx(0.0, abs=1e-9)
    assert rows(result, "k.w", T0, T1 - 1e-9)[1] == pytest.approx(jump, rel=1e-9)
    assert rows(result, "k.w", T1 + 1e-9, 1.0)[1] == pytest.approx(0.0, abs=1e-9)
    assert result["k.w"][-1] == pytest.approx(0.0, abs=1e-9)
    [limit] = result.events
    assert (limit.block, limit.before, limit.after) == ("sat", "linear", "upper limit")
    assert limit.time == pytest.approx(T1, abs=1e-9 if settings["solver"] == "variable"
                                       else 1e-6)
    after = result.time >= limit.time
    assert result["k.w"][after] == pytest.approx(0.0, abs=1e-9)
    # the rest follows T itself: phi = T/k, damper velocity T/d, the inertia J w' = T
    t = result.time
    assert result["k.phi"] == pytest.approx(torque_b(t) / K, abs=1e-6)
    assert result["d.w"] == pytest.approx(torque_b(t) / D, abs=1e-6)
    ramp = SLOPE_B * np.clip(t - T0, 0.0, T1 - T0) ** 2 / 2
    held = LIMIT * np.clip(t - T1, 0.0, None)
    exact = (ramp + held) / J
    if settings["solver"] == "variable":
        assert result["J.w"] == pytest.approx(exact, rel=1e-6, abs=1e-6)
        # the start, the ramp's start, the limit reached: nothing else
        assert result.stats["restarts"] == 3
    else:
        assert result["J.w"] == pytest.approx(exact, rel=1e-3, abs=1e-3)
    # source power = d/dt(kinetic + spring energy) + damper loss
    balance = result.energy_balance()
    assert balance["relative_closure"] < (1e-6 if settings["solver"] == "variable" else 1e-3)
    stored_end = 0.5 * J * exact[-1] ** 2 + LIMIT ** 2 / (2 * K)
    assert balance["stored"][-1] == pytest.approx(stored_end, rel=1e-3)
    dissipated_end = (SLOPE_B ** 2 * (T1 - T0) ** 3 / 3 + LIMIT ** 2 * (1.0 - T1)) / D
    assert balance["dissipated"][-1] == pytest.approx(dissipated_end, rel=1e-3)


@pytest.mark.parametrize("settings", SOLVERS, ids=IDS)
def test_a_saturation_leaves_its_limit_when_the_input_comes_back(settings):
    """The input rises through the upper limit and falls back: two events, the spring velocity
    jumping to 0 and back to the input's rate."""
    def triangle(m):
        m.add("up", "Ramp", start_time=0.0, slope=SLOPE_B, unit="N*m")
        m.add("down", "Ramp", start_time=0.5, slope=-2 * SLOPE_B, unit="N*m")
        m.add("sum", "Add")
        m.add("sat", "Saturation", upper_limit=LIMIT, lower_limit=-LIMIT)
        m.connect("up.out", "sum.in1")
        m.connect("down.out", "sum.in2")
        m.connect("sum.out", "sat.in")
        return "sat.out"

    result = spring_driven_by(triangle).simulate(stop_time=1.0, output_interval=1e-3,
                                                 log="all", **settings)
    # input 40 t up to 0.5 s (20 N*m), then 40 - 40 t: at the limit from 0.25 s to 0.75 s
    changes = [(e.before, e.after) for e in result.events]
    assert changes == [("linear", "upper limit"), ("upper limit", "linear")]
    assert [e.time for e in result.events] == pytest.approx([0.25, 0.75], abs=1e-6)
    assert rows(result, "k.w", 0.0, 0.25 - 1e-6)[1] == pytest.approx(SLOPE_B / K, rel=1e-9)
    assert rows(result, "k.w", 0.25 + 1e-6, 0.75 - 1e-6)[1] == pytest.approx(0.0, abs=1e-9)
    assert rows(result, "k.w", 0.75 + 1e-6, 1.0)[1] == pytest.approx(-SLOPE_B / K, rel=1e-9)
    assert result["sat.out"][-1] == pytest.approx(LIMIT - SLOPE_B * 0.25, rel=1e-6)


@pytest.mark.parametrize("settings", SOLVERS, ids=IDS)
def test_a_linear_lookup_makes_the_spring_velocity_jump_at_each_breakpoint(settings):
    """torque = f(ramp), f linear through (0, 0), (0.2, 8), (0.6, 4), held beyond: its rate is
    40, -10, then 0 N*m/s; the spring's velocity T'/k jumps where the input crosses a
    breakpoint (a state event: the block does not know when its input gets there)."""
    def lookup_of_a_ramp(m):
        m.add("u", "Ramp", slope=1.0)
        m.add("f", "Lookup1D", breakpoints=[0.0, 0.2, 0.6], table=[0.0, 8.0, 4.0],
              extrapolation="from_last_point")
        m.connect("u.out", "f.in")
        return "f.out"

    result = spring_driven_by(lookup_of_a_ramp).simulate(stop_time=1.0, output_interval=1e-3,
                                                         log="all", **settings)
    assert rows(result, "k.w", 0.0, 0.2 - 1e-6)[1] == pytest.approx(40 / K, rel=1e-9)
    assert rows(result, "k.w", 0.2 + 1e-6, 0.6 - 1e-6)[1] == pytest.approx(-10 / K, rel=1e-9)
    assert rows(result, "k.w", 0.6 + 1e-6, 1.0)[1] == pytest.approx(0.0, abs=1e-9)
    # J w' = T: 40 t^2/2 up to 0.2 s (0.8 N*m*s), then 8 s - 5 s^2 up to s = 0.4 (2.4), then
    # 4 N*m for 0.4 s (1.6)
    exact = (0.8 + 2.4 + 1.6) / J
    close = dict(rel=1e-6) if settings["solver"] == "variable" else dict(rel=1e-3)
    assert result["J.w"][-1] == pytest.approx(exact, **close)
    assert result.events == []  # the pieces of a table are not modes a user reads
    if settings["solver"] == "variable":
        assert result.stats["restarts"] == 3  # the start and two breakpoints
    assert result.energy_balance()["relative_closure"] < (1e-6 if settings["solver"] ==
                                                          "variable" else 1e-3)


def abs_of_a_ramp(m):
    m.add("ramp", "Ramp", slope=40.0, initial_output=-4.0)
    m.add("torque", "Abs")
    m.connect("ramp.out", "torque.in")
    return "torque.out"


def expression_min(m):
    m.add("torque", "Expression", expression="min(40*t, 10)")
    return "torque.out"


@pytest.mark.parametrize("settings", SOLVERS, ids=IDS)
@pytest.mark.parametrize("source, kink, rates", [
    (abs_of_a_ramp, 0.1, (-40.0, 40.0)),    # |40 t - 4|
    (expression_min, 0.25, (40.0, 0.0)),    # min(40 t, 10)
], ids=["Abs", "Expression min"])
def test_kinks_of_abs_and_of_an_expression_are_events(settings, source, kink, rates):
    result = spring_driven_by(source).simulate(stop_time=0.5, output_interval=1e-3, log="all",
                                               **settings)
    assert rows(result, "k.w", 0.0, kink - 1e-6)[1] == pytest.approx(rates[0] / K, rel=1e-9)
    assert rows(result, "k.w", kink + 1e-6, 0.5)[1] == pytest.approx(rates[1] / K, rel=1e-9,
                                                                       abs=1e-9)
    if settings["solver"] == "variable":
        assert result.stats["restarts"] == 2  # the start and the kink
    assert result.energy_balance()["relative_closure"] < (1e-6 if settings["solver"] ==
                                                          "variable" else 1e-3)


# ---- C: a first-generation model, converted: a normalised pressure ramp on a clutch ------------
FIRST_GENERATION = {
    "format_version": 1, "name": "clutch ramp",
    "blocks": {
        "torque": {"type": "Constant", "value": 50},
        "act": {"type": "TorqueActuator"},
        "flywheel": {"type": "Inertia", "inertia": 0.2},
        "start": {"type": "InitialCondition", "initial_velocity": 100},
        "pressure": {"type": "Ramp", "start_time": 0.2, "slope": 5},
        "clutch": {"type": "ControllableFrictionClutch", "number_of_friction_surfaces": 2,
                   "effective_radius": 100, "peak_normal_force": 2000,
                   "kinetic_friction_coefficient_table": [[0, 0.3], [100, 0.3]],
                   "static_friction_peak_factor": 1.2,
                   "engagement_threshold_for_normalized_pressure": 0.01},
        "shaft": {"type": "TorsionalSpringDamper", "spring_stiffness": 1000,
                  "damping_coefficient": 5},
        "load": {"type": "Inertia", "inertia": 2}},
    "connections": [["torque.out", "act.S"], ["act.F", "flywheel.I", "start.I", "clutch.B"],
                    ["pressure.out", "clutch.P"], ["clutch.F", "shaft.B"],
                    ["shaft.F", "load.I"]],
    "simulation": {"stop_time": 0.5},
}


@pytest.mark.parametrize("settings", SOLVERS, ids=IDS)
def test_a_converted_first_generation_clutch_ramp_runs_on_both_solvers(tmp_path, settings):
    assert update.convert_model(FIRST_GENERATION, "ramp.yaml")[1] == []  # no warnings
    result = converted_first_generation_model(tmp_path).simulate(output_interval=1e-3,
                                                                 log="all", **settings)
    # slipping all along: tau = N mu r Fmax (u - 0.01) = 120 (5 (t - 0.2) - 0.01) = 600 s,
    # s = t - 0.202; the massless node passes it on: the load gains 300 s^2 / 2 kg*m^2, the
    # flywheel (50 N*m on 0.2 kg*m^2) loses 300 s^2 / 0.2 kg*m^2
    close = dict(rel=1e-6, abs=1e-6) if settings["solver"] == "variable" else \
        dict(rel=1e-3, abs=1e-3)
    slipping = inside(result, 0.203, 0.5)
    t = result.time[slipping]
    s = t - 0.202
    assert result["flywheel.w"][slipping] == pytest.approx(100 + 250 * t - 1500 * s ** 2,
                                                           **close)
    assert result["load.w"][slipping] == pytest.approx(150 * s ** 2, **close)
    # the shaft's spring and damper carry the same torque: k phi + c phi' = 600 s from 0,
    # |phi| = (600/k) (s - (c/k)(1 - exp(-k s / c)))
    tau_c = 5 / 1000
    phi = 600 / 1000 * (s - tau_c * (1 - np.exp(-s / tau_c)))
    assert np.abs(result["shaft.phi"][slipping]) == pytest.approx(phi, **close)
    assert result["flywheel.w"][-1] > result["load.w"][-1]  # still slipping at the end
    assert [e.cause for e in result.events] == ["start", "start"]
    # the energy integrals' error at the converted model's rtol 1e-6
    assert result.energy_balance()["relative_closure"] < (2e-6 if settings["solver"] ==
                                                          "variable" else 2e-3)


def converted_first_generation_model(folder):
    converted, _ = update.convert_model(FIRST_GENERATION, "ramp.yaml")
    path = pathlib.Path(folder) / "ramp_v2.yaml"
    path.write_text(yaml.safe_dump(converted, sort_keys=False), encoding="utf-8")
    return dt.load(path)


@pytest.mark.parametrize("repro", ["A", "B", "C"])
def test_the_repros_close_their_energy_balance_at_a_tight_tolerance(tmp_path, repro):
    """The re-initialisation at a kink is exact, so tightening the tolerance tightens the
    balance (rtol 1e-10: the balance closes to 1e-8)."""
    model, stop = {"A": (clutch_on_a_damper, 1.5),
                   "B": (lambda: spring_driven_by(saturated_ramp), 1.0),
                   "C": (lambda: converted_first_generation_model(tmp_path), 0.5)}[repro]
    result = model().simulate(stop_time=stop, relative_tolerance=1e-10)
    assert result.energy_balance()["relative_closure"] < 1e-8
