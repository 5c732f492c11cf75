"""The friction-clutch state machine (Fundamental Friction Clutch): locking, break-away, slip
reversal, holding without chatter, one-way behaviour and energy, with both solvers."""

import numpy as np
import pytest

import drivetrain as dt

SOLVERS = [dict(solver="variable"),
           dict(solver="fixed", fixed_step=1e-3, local_solver="trapezoidal")]


def two_inertias(J1=1.0, J2=2.0, w1=10.0, w2=0.0, tolerance=1e-9, **clutch):
    model = dt.Model("clutch")
    model.add("J1", "Inertia", inertia=J1, initial_velocity=w1)
    model.add("J2", "Inertia", inertia=J2, initial_velocity=w2)
    model.add("c", "FundamentalFrictionClutch", clutch_velocity_tolerance=tolerance, **clutch)
    model.connect("J1.I", "c.B")
    model.connect("J2.I", "c.F")
    return model


def signals(model, tK, t_plus=20.0, t_minus=-20.0, tK_step=None):
    if tK_step is None:
        model.add("tk", "Constant", value=tK, unit="N*m")
    else:
        model.add("tk", "Step", step_time=tK_step, initial_value=0.0, final_value=tK, unit="N*m")
    model.add("tp", "Constant", value=t_plus, unit="N*m")
    model.add("tm", "Constant", value=t_minus, unit="N*m")
    model.connect("tk.out", "c.tK")
    model.connect("tp.out", "c.t+")
    model.connect("tm.out", "c.t-")
    return model


def drive_J1(model, signal, **values):
    """A torque source, commanded by a ``signal`` block, driving J1 against the ground."""
    model.add("src", "IdealTorqueSource")
    model.add("g", "MechanicalRotationalReference")
    model.add("T", signal, **values)
    model.connect("T.out", "src.S")
    model.connect("src.R", "J1.I")
    model.connect("src.C", "g.W")


def locked_clutch(model, name, limit):
    """A Fundamental clutch starting locked, static limits +-limit, kinetic torque from tk."""
    model.add(name, "FundamentalFrictionClutch", initial_state="locked")
    model.add(f"{name}p", "Constant", value=limit, unit="N*m")
    model.add(f"{name}m", "Constant", value=-limit, unit="N*m")
    model.connect(f"{name}p.out", f"{name}.t+")
    model.connect(f"{name}m.out", f"{name}.t-")
    model.connect("tk.out", f"{name}.tK")


def state_changes(result, block="c"):
    return [e for e in result.events if e.block == block and e.change.startswith("state")]


@pytest.mark.parametrize("settings", SOLVERS, ids=["variable", "fixed"])
def test_slip_falls_linearly_and_locks_at_the_predicted_time(settings):
    model = signals(two_inertias(), tK=5.0, tK_step=0.5)
    result = model.simulate(stop_time=3.0, **settings)
    rate = 5.0 * (1 / 1.0 + 1 / 2.0)
    expected = 0.5 + 10.0 / rate
    changes = state_changes(result)
    assert [c.change for c in changes] == ["state initial unlocked -> reverse",
                                           "state reverse -> locked"]
    step = settings.get("fixed_step", 1e-6)
    assert abs(changes[1].time - expected) <= step
    slipping = (result.time > 0.5) & (result.time < expected - 0.01)
    assert np.allclose(result["c.S"][slipping], -10.0 + rate * (result.time[slipping] - 0.5),
                       atol=1e-5 if settings["solver"] == "variable" else 1e-2)
    after = result.time > expected + 0.01
    assert np.allclose(result["J1.w"][after], result["J2.w"][after], atol=1e-8)
    assert np.all(result["c.M"][after] == 0)
    assert np.all(result["c.M"][result.time < expected - 0.01] == -1)
    # momentum is conserved: J1 w1 + J2 w2 = 10
    assert result["J1.w"][-1] + 2.0 * result["J2.w"][-1] == pytest.approx(10.0, rel=1e-6)


@pytest.mark.parametrize("settings", SOLVERS, ids=["variable", "fixed"])
def test_locked_clutch_breaks_away_when_the_torque_reaches_the_static_limit(settings):
    model = dt.Model("unlock")
    model.add("J1", "Inertia", inertia=1.0)
    model.add("J2", "Inertia", inertia=3.0)
    drive_J1(model, "Ramp", slope=10.0, unit="N*m")
    model.add("c", "FundamentalFrictionClutch", initial_state="locked")
    model.connect("J1.I", "c.B")
    model.connect("J2.I", "c.F")
    signals(model, tK=4.0, t_plus=6.0, t_minus=-6.0)
    result = model.simulate(stop_time=2.0, **settings)
    # locked: the clutch passes T*J2/(J1+J2) = 7.5 t, which reaches 6 at t = 0.8
    changes = state_changes(result)
    assert [c.change for c in changes] == ["state locked -> reverse"]
    assert abs(changes[0].time - 0.8) <= settings.get("fixed_step", 1e-6) + 1e-9
    before = result.time < 0.79
    assert np.allclose(result["c.t"][before], 7.5 * result.time[before], atol=1e-6)
    after = result.time > 0.81
    assert np.allclose(result["c.t"][after], 4.0)  # kinetic torque, the follower lags
    assert np.all(result["c.M"][after] == -1) and np.all(result["c.S"][after] < 0)


def test_held_under_a_sine_torque_no_event_after_locking():
    model = dt.Model("hold")
    model.add("J1", "Inertia", inertia=1.0)
    model.add("J2", "Inertia", inertia=3.0)
    drive_J1(model, "Sine", amplitude=5.0, frequency=1.0, unit="N*m")
    model.add("c", "FundamentalFrictionClutch", initial_state="locked")
    model.connect("J1.I", "c.B")
    model.connect("J2.I", "c.F")
    signals(model, tK=4.0, t_plus=6.0, t_minus=-6.0)
    for settings in SOLVERS:
        result = model.simulate(stop_time=10.0, **settings)
        assert result.events == []
        assert np.max(np.abs(result["c.S"])) < 1e-9
        # the fixed step's torque follows its trapezoidal accelerations: O(h^2) off
        atol = 1e-6 if settings["solver"] == "variable" else 1e-5
        assert np.allclose(result["c.t"], 0.75 * 5.0 * np.sin(2 * np.pi * result.time),
                           atol=atol)


def reversal_model(tK, limit):
    """J1 starts slower than J2 and is driven up by a constant torque through zero slip."""
    model = two_inertias(J1=1.0, J2=1.0, w1=0.0, w2=1.0)
    drive_J1(model, "Constant", value=10.0, unit="N*m")
    return signals(model, tK=tK, t_plus=limit, t_minus=-limit)


@pytest.mark.parametrize("settings", SOLVERS, ids=["variable", "fixed"])
def test_slip_reversal(settings):
    # tK = 0: the slip passes zero without locking; M follows the sign of the slip
    free = reversal_model(0.0, 20.0).simulate(stop_time=0.3, **settings)
    assert [c.change for c in state_changes(free)] == ["state initial unlocked -> forward",
                                                       "state forward -> reverse"]
    assert free["c.S"][-1] < 0 and free["c.M"][-1] == -1
    # tK > 0 and the holding torque (5 N*m) inside the limits: it locks at the reversal
    held = reversal_model(2.0, 20.0).simulate(stop_time=0.5, **settings)
    assert [c.change for c in state_changes(held)][-1] == "state forward -> locked"
    assert abs(held["c.S"][-1]) < 1e-8 and held["c.t"][-1] == pytest.approx(5.0, rel=1e-6)
    # holding would need 5 N*m but the limit is 3: it slips through into reverse
    through = reversal_model(2.0, 3.0).simulate(stop_time=0.5, **settings)
    assert [c.change for c in state_changes(through)][-2:] == ["state forward -> locked",
                                                               "state locked -> reverse"]
    assert through["c.M"][-1] == -1 and through["c.S"][-1] < 0


def test_number_of_mode_changes_is_what_the_physics_implies():
    result = reversal_model(2.0, 3.0).simulate(stop_time=1.0)
    assert len(state_changes(result)) == 3  # initial decision, lock at reversal, break-away


@pytest.mark.parametrize("settings", SOLVERS, ids=["variable", "fixed"])
def test_unidirectional_clutch_is_a_ratchet(settings):
    # no friction (tK = 0): the one-way part carries the load whenever F would lag
    model = two_inertias(J1=1.0, J2=1.0, w1=0.0, w2=0.0, directionality="unidirectional")
    drive_J1(model, "Sine", amplitude=4.0, frequency=1.0, unit="N*m")
    signals(model, tK=0.0, t_plus=1.0, t_minus=-1.0)
    result = model.simulate(stop_time=1.0, **settings)
    drive = result.time < 0.49  # positive torque on the base: it drives the follower
    assert np.allclose(result["J2.w"][drive], result["J1.w"][drive], atol=1e-6)
    assert np.all(result["c.M"][drive & (result.time > 0)] == 0)
    coast = result.time > 0.55  # the base is braked: the follower free-wheels ahead
    assert np.all(result["c.S"][coast] > 0) and np.all(result["c.M"][coast] == 1)
    assert np.all(result["c.S"] >= -1e-6)
    assert result["J2.w"][-1] == pytest.approx(result["J2.w"][drive][-1], abs=0.02)


@pytest.mark.parametrize("settings", SOLVERS, ids=["variable", "fixed"])
def test_one_way_lock_holding_no_torque_lets_go_when_the_torque_pulls(settings):
    # at rest at t = 0 the one-way part locks carrying nothing; a braking torque on the base
    # from then on: it must let go at once (within one fixed step), the follower free-wheels
    model = two_inertias(J1=1.0, J2=1.0, w1=0.0, w2=0.0, directionality="unidirectional")
    drive_J1(model, "Sine", amplitude=-4.0, frequency=1.0, unit="N*m")
    signals(model, tK=0.0, t_plus=1.0, t_minus=-1.0)
    result = model.simulate(stop_time=0.4, **settings)
    changes = state_changes(result)
    assert [c.change for c in changes] == ["state initial unlocked -> locked",
                                           "state locked -> forward"]
    assert changes[1].time <= settings.get("fixed_step", 1e-6)
    assert np.allclose(result["J2.w"], 0.0, atol=1e-5)  # nothing reaches the follower
    theory = -4.0 / (2 * np.pi) * (1 - np.cos(2 * np.pi * result.time))
    assert np.allclose(result["J1.w"], theory, atol=1e-4)
    assert np.all(result["c.M"][result.time > 0.002] == 1)


def test_energy_of_the_last_instant_of_slip_is_booked_as_dissipated():
    # a wide velocity band (0.5 rad/s): the lock removes 1/2 J_eff w_tol^2 = 0.083 J of
    # kinetic energy, which the friction turns into heat; the balance must still close
    model = signals(two_inertias(tolerance=0.5), tK=5.0)
    result = model.simulate(stop_time=3.0, relative_tolerance=1e-9, absolute_tolerance=1e-12)
    assert [c.change for c in state_changes(result)] == ["state initial unlocked -> reverse",
                                                         "state reverse -> locked"]
    balance = result.energy_balance()
    assert balance["relative_closure"] < 1e-6
    # the heat is the whole loss of kinetic energy: 1/2 * 10^2 - 1/2 * 3 * (10/3)^2
    assert balance["dissipated"][-1] == pytest.approx(50.0 - 50.0 / 3.0, rel=1e-9)


@pytest.mark.parametrize("settings", SOLVERS, ids=["variable", "fixed"])
def test_dissipated_power_and_energy_balance_through_lock_and_unlock(settings):
    model = reversal_model(2.0, 3.0)
    result = model.simulate(stop_time=1.0, relative_tolerance=1e-9, absolute_tolerance=1e-12,
                            **settings)
    assert len(state_changes(result)) == 3  # initial decision, lock at reversal, break-away
    slipping = result["c.M"] != 0
    expected = np.abs(result["c.S"] * 2.0)
    assert np.allclose(result["c.power_dissipated"][slipping], expected[slipping], rtol=1e-6)
    assert np.all(result["c.power_dissipated"][~slipping] == 0)
    assert result.energy_balance()["relative_closure"] < 1e-6


def test_parameter_rules():
    with pytest.raises(dt.ParameterError, match="clutch_velocity_tolerance"):
        two_inertias(tolerance=0.0)
    with pytest.raises(dt.ParameterError, match="did you mean 'unlocked'"):
        two_inertias(initial_state="unlock")
    clutch = dt.Model("m").add("c", "FundamentalFrictionClutch")
    assert clutch.values == {"directionality": "bidirectional",
                             "clutch_velocity_tolerance": 0.001, "initial_state": "unlocked"}


def parallel_clutches(limits=(3.0, 4.0), gear=False):
    """J1 driven by a ramp torque 10 t, coupled to J2 by two locked clutches in parallel (or by
    one clutch and a 1:1 gear): the second lock is redundant."""
    model = dt.Model("parallel")
    model.add("J1", "Inertia", inertia=1.0)
    model.add("J2", "Inertia", inertia=1.0)
    drive_J1(model, "Ramp", slope=10.0, unit="N*m")
    model.add("tk", "Constant", value=2.0, unit="N*m")
    names = ["c1"] if gear else ["c1", "c2"]
    for name, limit in zip(names, limits):
        locked_clutch(model, name, limit)
        model.connect("J1.I", f"{name}.B")
        model.connect("J2.I", f"{name}.F")
    if gear:
        model.add("gear", "SimpleGear", follower_to_base_teeth_ratio=1,
                  output_shaft_rotates="in_same_direction_as_input_shaft")
        model.connect("J1.I", "gear.B")
        model.connect("J2.I", "gear.F")
    return model


@pytest.mark.parametrize("settings", SOLVERS, ids=["variable", "fixed"])
def test_redundant_parallel_locks_share_the_torque_by_the_documented_rule(settings):
    """The lock that holds first carries the torque (5 t, half the ramp); the redundant one
    carries none until the first breaks away at its 3 N*m limit (t = 0.6 s); then it takes the
    rest (5 t - 2 N*m of kinetic torque) up to its own 4 N*m limit, reached at t = 1.2 s."""
    result = parallel_clutches().simulate(stop_time=1.5, **settings)
    step = settings.get("fixed_step", 1e-6)
    changes = [(round(e.time / step) * step if step > 1e-6 else e.time, e.block, e.change)
               for e in result.events]
    assert [c[1:] for c in changes] == [("c2", "state locked -> locked by others"),
                                        ("c1", "state locked -> reverse"),
                                        ("c2", "state locked by others -> locked"),
                                        ("c2", "state locked -> reverse")]
    assert changes[1][0] == pytest.approx(0.6, abs=step + 1e-9)
    assert changes[3][0] == pytest.approx(1.2, abs=step + 1e-9)
    early = result.time < 0.59
    assert np.allclose(result["c1.t"][early], 5.0 * result.time[early], atol=1e-5)
    assert np.all(result["c2.t"][early] == 0.0) and np.all(result["c2.M"][early] == 0)
    middle = (result.time > 0.61) & (result.time < 1.19)
    assert np.allclose(result["c1.t"][middle], 2.0)
    assert np.allclose(result["c2.t"][middle], 5.0 * result.time[middle] - 2.0, atol=1e-4)
    assert np.max(np.abs(result["c1.S"][result.time < 1.19])) < 1e-8


def test_a_lock_parallel_to_a_gear_path_carries_nothing():
    result = parallel_clutches(limits=(3.0,), gear=True).simulate(stop_time=1.0)
    assert [e.change for e in result.events] == ["state locked -> locked by others"]
    assert np.max(np.abs(result["c1.t"])) < 1e-15
    assert np.allclose(result["J1.w"], result["J2.w"], atol=1e-9)
    assert np.allclose(result["gear.F.t"], -5.0 * result.time, atol=1e-5)


@pytest.mark.parametrize("settings", SOLVERS, ids=["variable", "fixed"])
def test_two_locked_clutches_in_series_through_a_massless_node(settings):
    """J1 -- c1 -- (no inertia) -- c2 -- J2, both locked, a ramp torque 10 t on J1: both carry
    5 t; c1 (limit 3) breaks away at 0.6 s, then passes its kinetic 2 N*m through c2."""
    model = dt.Model("series")
    model.add("J1", "Inertia", inertia=1.0)
    model.add("J2", "Inertia", inertia=1.0)
    drive_J1(model, "Ramp", slope=10.0, unit="N*m")
    model.add("tk", "Constant", value=2.0, unit="N*m")
    for name, limit in (("c1", 3.0), ("c2", 4.0)):
        locked_clutch(model, name, limit)
    model.connect("J1.I", "c1.B")
    model.connect("c1.F", "c2.B")
    model.connect("c2.F", "J2.I")
    result = model.simulate(stop_time=1.0, **settings)
    step = settings.get("fixed_step", 1e-6)
    assert [(e.block, e.change) for e in result.events] == [("c1", "state locked -> reverse")]
    assert result.events[0].time == pytest.approx(0.6, abs=step + 1e-9)
    tolerance = 1e-6 if settings["solver"] == "variable" else 5e-3
    assert result["J2.w"][-1] == pytest.approx(0.9 + 2.0 * 0.4, abs=tolerance)
    assert result["J1.w"][-1] == pytest.approx(3.3, abs=tolerance)


def test_a_lock_between_two_prescribed_motions_is_a_clear_error():
    # both sides follow velocity sources (10 rad/s and 10 t): when the slip reaches the band at
    # t = 1 - 1e-4 s (the fixed step: reverses at t = 1 s) the lock would be "locked by others"
    # (the sources fix both velocities), yet they drive the slip on: no clutch can hold that,
    # and the run says so, keeping its rows
    model = dt.Model("prescribed")
    model.add("g", "MechanicalRotationalReference")
    model.add("c", "FundamentalFrictionClutch")
    for side, port, slope, start in (("a", "c.B", 0.0, 10.0), ("b", "c.F", 10.0, 0.0)):
        model.add(f"{side}_cmd", "Ramp", slope=slope, initial_output=start, unit="rad/s")
        model.add(f"{side}_src", "IdealAngularVelocitySource")
        model.connect(f"{side}_cmd.out", f"{side}_src.S")
        model.connect(f"{side}_src.C", "g.W")
        model.connect(f"{side}_src.R", port)
    signals(model, tK=5.0)
    for settings in SOLVERS:
        with pytest.raises(dt.SimulationError, match=r"'c': locks at t = (0.9999\d*|1) s") as info:
            model.simulate(stop_time=2.0, **settings)
        assert "prescribe" in str(info.value) and "10 (rad/s)/s" in str(info.value)
        partial = info.value.partial_result
        assert 0.997 <= partial.time[-1] <= 1.0
        assert np.all(partial["c.M"][partial.time > 0] == -1)


@pytest.mark.parametrize("settings", SOLVERS, ids=["variable", "fixed"])
def test_two_one_way_clutches_on_a_speed_driven_screw_ratchet_the_load_up(settings):
    # a crank speed 20 sin(4 pi t) rad/s drives a screw (lead 5 mm, 10 kg load) through one
    # one-way clutch, another holds the screw against the housing: at every reversal both locks
    # fix the same motion; the one whose slip is driven in its free direction lets go, the other
    # holds.  The load rises lead * (40 / (4 pi)) / (2 pi) = 2.533 mm a cycle, never going down
    model = dt.Model("ratchet")
    model.add("ground", "MechanicalRotationalReference")
    model.add("floor", "MechanicalTranslationalReference")
    model.add("stroke", "Sine", amplitude=20.0, frequency=2.0, unit="rad/s")
    model.add("crank", "IdealAngularVelocitySource")
    for name in ("drive", "hold"):
        model.add(name, "UnidirectionalClutch")
    model.add("screw", "Inertia", inertia=1e-4)
    model.add("leadscrew", "Leadscrew", screw_lead="5 mm", friction_model="no_friction_losses")
    model.add("load", "Mass", mass=10.0)
    model.add("weight", "Constant", value=-98.1, unit="N")
    model.add("gravity", "IdealForceSource")
    model.connect("stroke.out", "crank.S")
    model.connect("crank.C", "ground.W", "hold.H")
    model.connect("crank.R", "drive.H")
    model.connect("drive.R", "hold.R", "screw.I", "leadscrew.S")
    model.connect("leadscrew.N", "load.M", "gravity.R")
    model.connect("gravity.C", "floor.V")
    model.connect("weight.out", "gravity.S")
    result = model.simulate(stop_time=1.5, **settings)
    per_cycle = 5e-3 * (40.0 / (4 * np.pi)) / (2 * np.pi)
    assert result["load.x"][-1] == pytest.approx(3 * per_cycle, rel=2e-3)
    assert np.min(result["load.v"]) > -1e-6  # the hold clutch never lets the load down
    holding = (result.time > 0.26) & (result.time < 0.49)  # the return stroke
    assert np.all(result["hold.mode"][holding] == 0) and np.all(result["drive.mode"][holding] == 1)
