"""Every bundled example on both solvers: it reaches its stop time, its events are the ones a
careful check found (so that chatter shows as a changed count), and its energy balance closes.

Energy closing (``relative_closure`` of ``energy_balance()``): variable step to 1e-6 at the
example's own settings and to 1e-8 at rtol 1e-10 (atol scaled by the same factor);
backward Euler to first order in the step (its numerical damping is not a loss of the model),
the trapezoidal rule far tighter.  vehicle_ftp75 (1874 s) runs its first 200 s.  The counts
and the cases marked xfail were measured; see docs/guide/events.md.
"""

import pathlib

import numpy as np
import pytest

import drivetrain
from drivetrain.results import Recorder
from drivetrain.solve.initialize import Problem, solve_consistent
from drivetrain.solve.runtime import Runtime

EXAMPLES = pathlib.Path(drivetrain.__file__).parent / "examples"
SHORTENED = {"vehicle_ftp75": 200.0}  # stop time of the runs here (the example's is longer)

# example: (events on the variable-step solver, events on the fixed-step one), own settings
EVENTS = {
    "CoupledClutches": (11, 11), "First": (0, 0), "Oscillator": (0, 0),
    "sdl_4wd_dynamics": (0, 0), "sdl_Ravigneaux_4_speed": (13, 13), "sdl_backlash": (17, 11),
    "sdl_clutch_engage": (3, 3), "sdl_crcr": (8, 8), "sdl_custom_planetary_gear": (0, 0),
    "sdl_dual_clutch": (5, 5), "sdl_epicyclic_gearbox": (1, 1),
    "sdl_gearbox_efficiency": (0, 0), "sdl_hydraulic_clutch": (2, 2),
    "sdl_limited_slip_differential": (4, 4), "sdl_manual_transmission": (20, 15),
    "sdl_power_window": (0, 0), "sdl_sheet_metal_feeder": (4, 4), "sdl_simple_clutch": (2, 2),
    "sdl_simple_gear": (0, 0), "sdl_simple_transmission": (5, 5),
    "sdl_stepping_mechanism": (13, 13), "sdl_stepping_mechanism_with_detents": (0, 0),
    "sdl_torsen_differential": (1, 1), "sdl_variable_gear": (0, 0), "sdl_vehicle": (2, 2),
    "vehicle_ftp75": (0, 0),
}

ACCURACY = "integration error of the variable-step solver at the example's own tolerance"
OPEN_AT_OWN = {  # measured closure at the example's own settings
    "First": ACCURACY + " (4.2e-6, in the supplied energy's integral)",
    "Oscillator": ACCURACY + " (3.6e-5: undamped mass driven at resonance, BDF damping)",
    "sdl_Ravigneaux_4_speed": ACCURACY + " (2.7e-6)",
    "sdl_crcr": ACCURACY + " (2.6e-6)",
    "sdl_custom_planetary_gear": ACCURACY + " (1.1e-6)",
    "sdl_dual_clutch": ACCURACY + " (7.4e-6)",
    "sdl_simple_transmission": ACCURACY + " (3.5e-6)",
    "sdl_stepping_mechanism": ACCURACY + " (3.3e-5)",
    "vehicle_ftp75": ACCURACY + " (rtol 1e-5: 2.9e-6)",
}
OPEN_TIGHT = {  # rtol 1e-10
    "sdl_manual_transmission": "16 events instead of 20: the cone's same-instant break-away "
                               "and relock pairs depend on the tolerance",
}
OPEN_RTOL_1E8 = {}
OPEN_FIXED = {}
# backward Euler at the example's fixed_step: measured closure, checked to 2x (a regression
# bound; the order of the method is checked below)
BACKWARD_EULER_CLOSURE = {
    "CoupledClutches": 2.3e-3, "First": 0.127, "Oscillator": 0.73, "sdl_4wd_dynamics": 3.1e-4,
    "sdl_Ravigneaux_4_speed": 6.1e-4, "sdl_backlash": 3.8e-3, "sdl_clutch_engage": 1.6e-4,
    "sdl_crcr": 7.3e-4, "sdl_custom_planetary_gear": 1.4e-4, "sdl_dual_clutch": 2.8e-4,
    "sdl_epicyclic_gearbox": 3.7e-4, "sdl_gearbox_efficiency": 4.5e-3,
    "sdl_hydraulic_clutch": 3.0e-4, "sdl_limited_slip_differential": 1.6e-4,
    "sdl_manual_transmission": 2.7e-5, "sdl_power_window": 3.9e-3,
    "sdl_sheet_metal_feeder": 1.5e-3, "sdl_simple_clutch": 6.8e-4, "sdl_simple_gear": 1.2e-4,
    "sdl_simple_transmission": 1.2e-4, "sdl_stepping_mechanism": 0.108,
    "sdl_stepping_mechanism_with_detents": 2.6e-2, "sdl_torsen_differential": 9.2e-5,
    "sdl_variable_gear": 3.0e-4, "sdl_vehicle": 1.6e-4, "vehicle_ftp75": 1.1e-4,
}
FORBIDDEN = ("~", "der(", "energy.", "energy (", "slot")


def test_every_bundled_example_is_listed():
    assert sorted(p.stem for p in EXAMPLES.glob("*.yaml")) == sorted(EVENTS)


def _cases(open_cases):
    return [pytest.param(name, marks=pytest.mark.xfail(strict=True, reason=open_cases[name]))
            if name in open_cases else name for name in sorted(EVENTS)]


def _run(name, **overrides):
    model = drivetrain.load(EXAMPLES / f"{name}.yaml")
    stop = SHORTENED.get(name, model.settings()["stop_time"])
    return model.simulate(stop_time=stop, **overrides), stop


def _check_run(result, stop, events):
    assert result.time[-1] == pytest.approx(stop, rel=1e-12, abs=1e-12)
    assert len(result.events) == events, [str(e) for e in result.events]


@pytest.mark.parametrize("name", _cases(OPEN_AT_OWN))
def test_variable_step_at_own_settings(name):
    result, stop = _run(name)
    _check_run(result, stop, EVENTS[name][0])
    assert result.energy_balance()["relative_closure"] < 1e-6


@pytest.mark.parametrize("name", _cases(OPEN_TIGHT))
def test_variable_step_closes_to_1e8_at_rtol_1e10(name):
    settings = drivetrain.load(EXAMPLES / f"{name}.yaml").settings()
    factor = 1e-10 / settings["relative_tolerance"]
    result, stop = _run(name, relative_tolerance=1e-10,
                        absolute_tolerance=settings["absolute_tolerance"] * factor)
    _check_run(result, stop, EVENTS[name][0])
    assert result.energy_balance()["relative_closure"] < 1e-8


@pytest.mark.parametrize("name", _cases(OPEN_RTOL_1E8))
def test_variable_step_runs_at_rtol_1e8(name):
    """relative_tolerance 1e-8 set alone, as a user would (absolute_tolerance as the example's)."""
    result, stop = _run(name, relative_tolerance=1e-8)
    _check_run(result, stop, EVENTS[name][0])


@pytest.mark.parametrize("name", _cases(OPEN_FIXED))
def test_fixed_step_at_own_settings(name):
    result, stop = _run(name, solver="fixed")
    _check_run(result, stop, EVENTS[name][1])
    assert result.energy_balance()["relative_closure"] < 2 * BACKWARD_EULER_CLOSURE[name]


@pytest.mark.parametrize("name", ["First", "CoupledClutches"])
def test_backward_euler_closure_is_first_order_in_the_step(name):
    """Backward Euler damps numerically by about h/2 * (the solution's second derivative)
    per unit time: halving the step halves the closure."""
    step = drivetrain.load(EXAMPLES / f"{name}.yaml").settings()["fixed_step"]
    coarse, _ = _run(name, solver="fixed", fixed_step=step)
    fine, _ = _run(name, solver="fixed", fixed_step=step / 2)
    ratio = fine.energy_balance()["relative_closure"] / coarse.energy_balance()["relative_closure"]
    assert 0.4 < ratio < 0.6


def test_trapezoidal_closure_is_second_order_and_small():
    """The trapezoidal rule keeps the energy of a linear system: what is left is the O(h^2)
    error of the accumulated powers."""
    closures = []
    for step in (1e-3, 5e-4):
        result, _ = _run("First", solver="fixed", local_solver="trapezoidal", fixed_step=step)
        closures.append(result.energy_balance()["relative_closure"])
    assert closures[0] < 1e-4
    assert 0.15 < closures[1] / closures[0] < 0.35


def test_fixed_step_rows_stay_on_the_grid_after_events():
    """Issue 10, item 7: after the clutch's events the rows are still k * fixed_step (counted,
    not accumulated) and the last one is exactly the stop time."""
    result, stop = _run("sdl_simple_clutch", solver="fixed")
    step = 1e-3
    assert len(result.events) == 2
    assert result.time[-1] == stop
    event_times = {event.time for event in result.events}
    off_grid = [t for t in result.time
                if t != round(t / step) * step and t not in event_times]
    assert off_grid == []



def _lock_jumps(monkeypatch, name):
    """Run example ``name``, recording at each projection that books energy the state before
    and after it and the (supplied, dissipated) energy booked."""
    jumps = []
    book = Runtime._book_projection_loss

    def spy(runtime, t, y, before_projection, observed):
        accumulators = list(runtime.compiled.accumulators)
        booked_before = y[accumulators].copy()
        book(runtime, t, y, before_projection, observed)
        slot = runtime.compiled.slot_names.index
        jumps.append((slot, before_projection[0], y.copy(), y[accumulators] - booked_before))

    monkeypatch.setattr(Runtime, "_book_projection_loss", spy)
    result, _ = _run(name)
    return result, jumps


def test_a_lock_conserves_momentum_and_books_the_impact_heat(monkeypatch):
    """Issue 10, item 8: sdl_simple_clutch locks with its slip at the velocity band (1e-3
    rad/s).  The projection onto the lock is a plastic impact: J_e w_e + J_l w_l is kept, the
    heat is 1/2 J_e J_l / (J_e + J_l) slip^2, and a torque source does no impulsive work."""
    result, jumps = _lock_jumps(monkeypatch, "sdl_simple_clutch")
    (slot, before, after, (supplied, dissipated)), = jumps
    engine, load = slot("engine.w"), slot("load.w")
    j_engine, j_load = 0.5, 2.0
    slip = before[engine] - before[load]
    assert abs(slip) == pytest.approx(1e-3, rel=1e-6)
    assert after[engine] == pytest.approx(after[load], abs=1e-12)
    momentum = j_engine * before[engine] + j_load * before[load]
    assert j_engine * after[engine] + j_load * after[load] == pytest.approx(momentum, rel=1e-12)
    assert dissipated == pytest.approx(0.5 * j_engine * j_load / (j_engine + j_load) * slip ** 2,
                                       rel=1e-6)
    assert abs(supplied) < 1e-9
    assert result.energy_balance()["relative_closure"] < 1e-9


def test_a_lock_onto_a_velocity_source_books_the_source_work(monkeypatch):
    """sdl_simple_transmission: clutch 1 locks the 2 kg*m^2 load onto gear 1, whose speed the
    motor (a velocity source, 1500 rpm / 3) holds.  The load's speed jumps by its slip dw: the
    heat is 1/2 J dw^2 and the motor does the work J dw * w_gear on the impact."""
    result, jumps = _lock_jumps(monkeypatch, "sdl_simple_transmission")
    j_load, w_gear = 2.0, 1500 * np.pi / 30 / 3
    slot, before, after, (supplied, dissipated) = jumps[0]
    jump = after[slot("load.w")] - before[slot("load.w")]
    assert after[slot("load.w")] == pytest.approx(w_gear, rel=1e-12)
    assert abs(jump) == pytest.approx(1e-3, rel=1e-6)
    assert dissipated == pytest.approx(0.5 * j_load * jump ** 2, rel=1e-6)
    assert supplied == pytest.approx(j_load * jump * w_gear, rel=1e-6)


# ---- error messages name what the user wrote ------------------------------------------------
def _message(exception_info):
    text = str(exception_info.value)
    for internal in FORBIDDEN:
        assert internal not in text, text
    return text


def _model(tmp_path, text):
    path = tmp_path / "model.yaml"
    path.write_text(text)
    return drivetrain.load(path)


def test_conflicting_initial_values_name_only_the_blocks(tmp_path):
    model = _model(tmp_path, """
format_version: 2
name: conflict
blocks:
  a: {type: Inertia, inertia: 1, initial_velocity: 1}
  b: {type: Inertia, inertia: 1, initial_velocity: 2}
connections:
  - [a.I, b.I]
""")
    with pytest.raises(drivetrain.InitializationError) as info:
        model.simulate(stop_time=0.1)
    text = _message(info)
    assert "b.initial_velocity" in text and "a.initial_velocity" in text


def test_unmet_equations_leave_out_the_energy_bookkeeping():
    """A state where the energy rows are the worst: the message names the blocks' equations."""
    model = drivetrain.load(EXAMPLES / "sdl_simple_clutch.yaml")
    runtime = Runtime(model.compile(), model.flatten())
    runtime.initialize(Recorder(runtime))
    y, yp = runtime.y.copy(), np.zeros(runtime.n)
    yp[list(runtime.compiled.accumulators)] = 1e9
    with pytest.raises(drivetrain.InitializationError) as info:
        solve_consistent(runtime, 0.5, y, yp, Problem([], []), max_iterations=0)
    assert "engine (equation)" in _message(info)


def test_singular_start_names_the_node(tmp_path):
    model = _model(tmp_path, """
format_version: 2
name: open_clutches
blocks:
  ground: {type: MechanicalRotationalReference}
  a: {type: Inertia, inertia: 1, initial_velocity: 10}
  b: {type: Inertia, inertia: 1}
  c1: {type: FundamentalFrictionClutch}
  c2: {type: FundamentalFrictionClutch}
  zero: {type: Constant, value: 0, unit: "N*m"}
connections:
  - [a.I, c1.B]
  - [c1.F, c2.B]
  - [c2.F, b.I]
  - [zero.out, c1.tK, c1.t+, c1.t-, c2.tK, c2.t+, c2.t-]
""")
    with pytest.raises(drivetrain.InitializationError) as info:
        model.simulate(stop_time=0.1)
    assert "node [c1.F, c2.B]" in _message(info)


def test_over_constrained_network_names_the_sources(tmp_path):
    model = _model(tmp_path, """
format_version: 2
name: two_sources
blocks:
  ground: {type: MechanicalRotationalReference}
  w1: {type: Constant, value: 1, unit: rad/s}
  w2: {type: Constant, value: 2, unit: rad/s}
  s1: {type: IdealAngularVelocitySource}
  s2: {type: IdealAngularVelocitySource}
  j: {type: Inertia, inertia: 1}
connections:
  - [w1.out, s1.S]
  - [w2.out, s2.S]
  - [s1.C, s2.C, ground.W]
  - [s1.R, s2.R, j.I]
""")
    with pytest.raises(drivetrain.StructureError) as info:
        model.simulate(stop_time=0.1)
    assert "s1" in _message(info) and "s2" in str(info.value)


def test_compiled_names_are_described_in_user_words():
    from drivetrain.compile.diagnostics import equation_description, unknown_description

    assert unknown_description("der(inertia2.w)") == "the rate of change of inertia2.w"
    assert unknown_description("~energy.dissipated") == "the energy dissipated by the blocks"
    compiled = drivetrain.load(EXAMPLES / "First.yaml").compile()
    for row in range(len(compiled.equation_labels)):
        text = equation_description(compiled, row)
        assert not any(internal in text for internal in FORBIDDEN), text

