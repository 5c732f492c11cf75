"""Contact and lock events (issue 10): contacts closing while others are closed, locks breaking
away together, a one-way lock holding no torque, and no chatter where a contact force or a held
torque fades to zero.  Every case on both solvers, against hand calculations, with the mode
changes counted (no more than the physical events)."""

import math

import numpy as np
import pytest

import drivetrain as dt

VARIABLE = dict(solver="variable")
SOLVERS = {"variable": VARIABLE,
           "fixed": dict(solver="fixed", fixed_step=1e-3, local_solver="trapezoidal")}
both_solvers = pytest.mark.parametrize("solver", list(SOLVERS))


def changes(result, block=None):
    return [(e.block, e.change) for e in result.events if block is None or e.block == block]


def torque_on(model, port, signal, **values):
    """A torque source commanded by a ``signal`` block, acting on ``port`` against the ground."""
    model.add("src", "IdealTorqueSource")
    model.add("ground", "MechanicalRotationalReference")
    model.add("T", signal, unit="N*m", **values)
    model.connect("T.out", "src.S")
    model.connect("src.R", port)
    model.connect("src.C", "ground.W")


# ---- contacts closing in quick succession ----------------------------------------------------
M, K_SPRING, PRELOAD, GAP = 0.01, 1000.0, 0.01, 1e-4     # kg, N/m, m, m
K_CONTACT, D_CONTACT = 1e6, 100.0                          # N/m, N/(m/s)
# the contacts of 10 g masses ring at 1e4 rad/s: steps of 10 us follow them
STIFF_FIXED = dict(solver="fixed", fixed_step=1e-5, local_solver="trapezoidal")


def stacked_masses(count=3, gap=GAP):
    """A preloaded spring (10 N) pushes the first of ``count`` light masses (10 g); each mass
    meets the next across a ``no_pull`` stop with a gap of 0.1 mm, the last meets the wall."""
    model = dt.Model("stack")
    model.add("wall", "MechanicalTranslationalReference")
    model.add("spring", "TranslationalSpring", spring_rate=K_SPRING, initial_deformation=-PRELOAD)
    for i in range(count):
        model.add(f"m{i}", "Mass", mass=M)
    model.connect("spring.C", "wall.V")
    model.connect("spring.R", "m0.M")
    for i in range(count):
        model.add(f"s{i}", "TranslationalHardStop", upper_bound=gap, lower_bound=-1.0,
                  contact_stiffness=K_CONTACT, contact_damping=D_CONTACT, contact_law="no_pull")
        model.connect(f"s{i}.R", f"m{i}.M")
        model.connect(f"s{i}.C", f"m{i + 1}.M" if i < count - 1 else "wall.V")
    return model


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_stops_closing_within_a_millisecond_of_each_other(solver):
    settings = VARIABLE if solver == "variable" else STIFF_FIXED
    result = stacked_masses().simulate(stop_time=0.03, relative_tolerance=1e-8,
                                       absolute_tolerance=1e-12, **settings)
    # the first gap closes when the spring has moved m0 by the gap:
    # x0 = PRELOAD (1 - cos(omega t)), omega = sqrt(k / m)
    first = math.acos(1 - GAP / PRELOAD) / math.sqrt(K_SPRING / M)
    closing = [e.time for e in result.events if e.change == "mode free -> upper contact"]
    step = settings.get("fixed_step", 0.0)
    assert closing[0] == pytest.approx(first, rel=1e-4, abs=2 * step)
    # each gap closes once while the others are closed, 0.34 ms apart; then the stack bounces
    # once off the wall and comes to rest against it: nothing more
    assert changes(result) == [("s0", "mode free -> upper contact"),
                               ("s1", "mode free -> upper contact"),
                               ("s2", "mode free -> upper contact"),
                               ("s2", "mode upper contact -> free"),
                               ("s2", "mode free -> upper contact")]
    assert 0 < closing[1] - closing[0] < 1e-3 and 0 < closing[2] - closing[1] < 1e-3
    # at rest all three stops carry the spring's force, the spring relaxed by the three gaps
    # and the three penetrations f / K: f = k (PRELOAD - 3 GAP) / (1 + 3 k / K)
    force = K_SPRING * (PRELOAD - 3 * GAP) / (1 + 3 * K_SPRING / K_CONTACT)
    for i in range(3):
        assert result[f"s{i}.f"][-1] == pytest.approx(force, rel=1e-6)
    assert result["spring.f"][-1] == pytest.approx(-force, rel=1e-6)
    # the trapezoidal rule's error in energy falls with the step squared: 1.4e-4 at 10 us
    closure = 1e-6 if solver == "variable" else 5e-4
    assert result.energy_balance()["relative_closure"] < closure


@both_solvers
def test_stops_closing_at_the_same_instant(solver):
    """Three identical masses, each pushed by its own preloaded spring into its own stop with
    the same gap: the three contacts close at one event, decided together."""
    model = dt.Model("side by side")
    model.add("wall", "MechanicalTranslationalReference")
    for i in range(3):
        model.add(f"m{i}", "Mass", mass=M)
        model.add(f"k{i}", "TranslationalSpring", spring_rate=K_SPRING,
                  initial_deformation=-PRELOAD)
        model.add(f"s{i}", "TranslationalHardStop", upper_bound=GAP, lower_bound=-1.0,
                  contact_stiffness=K_CONTACT, contact_damping=10 * D_CONTACT,
                  contact_law="no_pull")
        model.connect(f"k{i}.C", f"s{i}.C", "wall.V")
        model.connect(f"k{i}.R", f"s{i}.R", f"m{i}.M")
    result = model.simulate(stop_time=0.02, **(VARIABLE if solver == "variable" else STIFF_FIXED))
    first = math.acos(1 - GAP / PRELOAD) / math.sqrt(K_SPRING / M)
    assert changes(result) == [(f"s{i}", "mode free -> upper contact") for i in range(3)]
    assert len({e.time for e in result.events}) == 1
    assert result.events[0].time == pytest.approx(first, rel=1e-4, abs=2e-5)
    # at rest each spring presses its mass on its stop: k (PRELOAD - GAP - f / K) = f
    force = K_SPRING * (PRELOAD - GAP) / (1 + K_SPRING / K_CONTACT)
    for i in range(3):
        assert result[f"s{i}.f"][-1] == pytest.approx(force, rel=1e-5)
    closure = 1e-6 if solver == "variable" else 5e-4
    assert result.energy_balance()["relative_closure"] < closure


GAP_TO_STOP = 1e-6  # m


def pressed_then_relieved(law):
    """A 10 g mass, 1 um from its stop, pushed by a force falling from 10 N to zero at 1 s, then
    none: the contact force fades to zero while the mass rests on the bound."""
    model = dt.Model("relieved")
    model.add("wall", "MechanicalTranslationalReference")
    model.add("m", "Mass", mass=M)
    model.add("stop", "TranslationalHardStop", upper_bound=0.0, lower_bound=-1.0,
              contact_stiffness=K_CONTACT, contact_damping=200.0, contact_law=law,
              initial_relative_position=-GAP_TO_STOP)
    model.add("F", "IdealForceSource")
    model.add("push", "TimeTable", time=[0.0, 1.0, 2.0], values=[10.0, 0.0, 0.0], unit="N")
    model.connect("push.out", "F.S")
    model.connect("F.R", "stop.R", "m.M")
    model.connect("F.C", "stop.C", "wall.V")
    return model


@pytest.mark.parametrize("law", ["no_pull", "spring_damper"])
@both_solvers
def test_a_contact_whose_force_fades_to_zero_does_not_chatter(solver, law):
    # backward Euler damps the stiff contact's oscillation, which a step of 1 ms cannot follow
    settings = dict(SOLVERS[solver], local_solver="backward_euler") if solver == "fixed" \
        else VARIABLE
    result = pressed_then_relieved(law).simulate(stop_time=2.0, **settings)
    # the mass meets the stop after crossing the gap at 1000 m/s^2, sqrt(2 gap / a), then the
    # contact force follows the push, 10 (1 - t) N (quasi-static: the lag d/k * 10 N/s, 2 mN)
    held = (result.time > 0.01) & (result.time < 0.99)
    assert np.allclose(result["stop.f"][held], 10.0 * (1 - result.time[held]), atol=5e-3)
    assert np.all(result["m.x"] > -GAP_TO_STOP - 2e-5)
    # the force fades to zero at 1 s: no_pull lets the mass go (it was receding at the rate the
    # penetration shrank, 10 N/s / K = 10 um/s, and keeps that speed); spring_damper keeps it on
    # the bound, where the force is zero but for round-off.  Either way: no chatter
    if law == "no_pull":
        assert changes(result) == [("stop", "mode free -> upper contact"),
                                   ("stop", "mode upper contact -> free")]
        assert 1.0 < result.events[1].time < 1.001
        after = result.time > 1.01
        assert np.allclose(result["m.v"][after], -1e-5, rtol=1e-2)
    else:
        assert changes(result) == [("stop", "mode free -> upper contact")]
        assert np.max(np.abs(result["stop.f"][result.time > 1.01])) < 1e-6
    meet = math.sqrt(2 * GAP_TO_STOP / (10.0 / M))
    step = settings.get("fixed_step", 0.0)
    assert result.events[0].time == pytest.approx(meet, rel=1e-3, abs=step)


# ---- two locked clutches in series reaching their limits together ---------------------------
def series_clutches(kinetic, limit=3.0, block="FundamentalFrictionClutch", names=("c1", "c2")):
    """J1 -- c1 -- (no inertia) -- c2 -- J2, both locked with the same static limits +-limit and
    kinetic torques ``kinetic``, a ramp torque 10 t on J1: both carry 5 t and reach their limit
    at the same instant, limit / 5 s."""
    model = dt.Model("series")
    model.add("J1", "Inertia", inertia=1.0)
    model.add("J2", "Inertia", inertia=1.0)
    torque_on(model, "J1.I", "Ramp", slope=10.0)
    for name, tk in zip(names, kinetic):
        model.add(name, block, initial_state="locked")
        for port, suffix, value in (("tK", "k", tk), ("t+", "p", limit), ("t-", "m", -limit)):
            model.add(f"{name}_{suffix}", "Constant", value=value, unit="N*m")
            model.connect(f"{name}_{suffix}.out", f"{name}.{port}")
    model.connect("J1.I", f"{names[0]}.B")
    model.connect(f"{names[0]}.F", f"{names[1]}.B")
    model.connect(f"{names[1]}.F", "J2.I")
    return model


@pytest.mark.parametrize("kinetic, slipping", [((2.0, 2.5), "c1"), ((2.5, 2.0), "c2"),
                                                ((2.0, 2.0), "c1")],
                         ids=["first weaker", "second weaker", "tie"])
@both_solvers
def test_series_clutches_breaking_away_together_keep_one_slipping(solver, kinetic, slipping):
    """The rule: the clutch with the least kinetic capacity slips, the other stays locked and
    passes the slipping one's kinetic torque; on a tie, the first in the model slips."""
    result = series_clutches(kinetic).simulate(stop_time=1.0, relative_tolerance=1e-8,
                                               absolute_tolerance=1e-10, **SOLVERS[solver])
    step = SOLVERS[solver].get("fixed_step", 0.0)
    assert changes(result) == [(slipping, "state locked -> reverse")]
    assert result.events[0].time == pytest.approx(0.6, abs=step + 1e-9)
    held = "c2" if slipping == "c1" else "c1"
    after = result.time > 0.61
    tk = min(kinetic)
    assert np.allclose(result[f"{slipping}.t"][after], tk, rtol=1e-9)
    assert np.allclose(result[f"{held}.t"][after], tk, atol=1e-6)
    assert np.all(result[f"{held}.M"] == 0) and np.all(result[f"{slipping}.M"][after] == -1)
    # after 0.6 s: J1 gets 10 t - tk, J2 gets tk; both at 0.9 rad/s at the break-away
    t = result.time[after]
    expected_J1 = 0.9 + 5.0 * (t ** 2 - 0.36) - tk * (t - 0.6)
    expected_J2 = 0.9 + tk * (t - 0.6)
    tolerance = 1e-6 if solver == "variable" else 1e-4
    assert np.allclose(result["J1.w"][after], expected_J1, atol=tolerance)
    assert np.allclose(result["J2.w"][after], expected_J2, atol=tolerance)
    closure = 1e-6 if solver == "variable" else 1e-3
    assert result.energy_balance()["relative_closure"] < closure


@both_solvers
def test_three_clutches_in_series_breaking_away_together(solver):
    """c1, c2, c3 in series (kinetic 2, 2.5 and 1.5 N*m, limits +-3 N*m): only c3 slips, and
    all three then pass its 1.5 N*m; J2 gains 1.5 N*m * 0.4 s after 0.9 rad/s at 0.6 s."""
    model = dt.Model("three")
    model.add("J1", "Inertia", inertia=1.0)
    model.add("J2", "Inertia", inertia=1.0)
    torque_on(model, "J1.I", "Ramp", slope=10.0)
    previous = "J1.I"
    for name, tk in (("c1", 2.0), ("c2", 2.5), ("c3", 1.5)):
        model.add(name, "FundamentalFrictionClutch", initial_state="locked")
        for port, suffix, value in (("tK", "k", tk), ("t+", "p", 3.0), ("t-", "m", -3.0)):
            model.add(f"{name}_{suffix}", "Constant", value=value, unit="N*m")
            model.connect(f"{name}_{suffix}.out", f"{name}.{port}")
        model.connect(previous, f"{name}.B")
        previous = f"{name}.F"
    model.connect(previous, "J2.I")
    result = model.simulate(stop_time=1.0, **SOLVERS[solver])
    assert changes(result) == [("c3", "state locked -> reverse")]
    for name in ("c1", "c2", "c3"):
        assert result[f"{name}.t"][-1] == pytest.approx(1.5, rel=1e-6)
    assert result["J2.w"][-1] == pytest.approx(0.9 + 1.5 * 0.4, abs=1e-6)


def test_series_tie_goes_to_the_first_block_in_the_model_not_the_first_name():
    result = series_clutches((2.0, 2.0), names=("z_first", "a_second")).simulate(stop_time=1.0)
    assert changes(result) == [("z_first", "state locked -> reverse")]


@both_solvers
def test_identical_disk_clutches_in_series(solver):
    """Two identical Disk Friction Clutches at 10 kPa: static capacity mu_s N r (P - P_th) A
    = 0.35 * 4 * 0.13 m * 9900 Pa * 0.001 m^2 = 1.8018 N*m, kinetic 0.3 / 0.35 of it; a ramp
    torque 10 t through both reaches it at 0.36036 s; the first slips."""
    model = dt.Model("disks")
    model.add("J1", "Inertia", inertia=1.0)
    model.add("J2", "Inertia", inertia=1.0)
    torque_on(model, "J1.I", "Ramp", slope=10.0)
    model.add("pressure", "Constant", value=1e4, unit="Pa")
    for name in ("d1", "d2"):
        model.add(name, "DiskFrictionClutch", initial_state="locked")
        model.connect("pressure.out", f"{name}.P")
    model.connect("J1.I", "d1.B")
    model.connect("d1.F", "d2.B")
    model.connect("d2.F", "J2.I")
    result = model.simulate(stop_time=1.0, **SOLVERS[solver])
    static = 0.35 * 4 * 0.13 * 9900 * 0.001
    kinetic = 0.3 * 4 * 0.13 * 9900 * 0.001
    breakaway = 2 * static / 10.0
    step = SOLVERS[solver].get("fixed_step", 0.0)
    assert changes(result) == [("d1", "state locked -> reverse")]
    assert result.events[0].time == pytest.approx(breakaway, abs=step + 1e-8)
    after = result.time > breakaway + 0.01
    assert np.allclose(result["d2.t"][after], kinetic, rtol=1e-6)
    w_break = 2.5 * breakaway ** 2
    tolerance = 1e-6 if solver == "variable" else 1e-4
    assert result["J2.w"][-1] == pytest.approx(w_break + kinetic * (1 - breakaway), abs=tolerance)
    assert result.energy_balance()["relative_closure"] < (1e-6 if solver == "variable" else 1e-3)


# ---- a one-way lock holding exactly zero torque ---------------------------------------------
def one_way(signal, **values):
    """Hub J1 driven by a torque, ring J2 (1 kg*m^2 each) behind a Unidirectional Clutch; both
    at rest, so the clutch locks at the start: the hub drives the ring forward, a pull lets go."""
    model = dt.Model("one way")
    model.add("J1", "Inertia", inertia=1.0)
    model.add("J2", "Inertia", inertia=1.0)
    model.add("c", "UnidirectionalClutch")
    model.connect("J1.I", "c.H")
    model.connect("c.R", "J2.I")
    torque_on(model, "J1.I", signal, **values)
    return model


@pytest.mark.parametrize("start", [0.0, 0.3])
@both_solvers
def test_one_way_lock_holding_zero_torque_releases_when_the_torque_reverses(solver, start):
    """No torque until ``start`` (the lock holds exactly 0), then -10 (t - start) N*m on the hub:
    the lock, carrying half of it, lets go at once (at 1e-6 N*m of pull: 2e-7 s later); the
    ring stays at rest and the hub follows -5 (t - start)^2."""
    result = one_way("Ramp", slope=-10.0, start_time=start).simulate(stop_time=1.0,
                                                                       **SOLVERS[solver])
    assert changes(result) == [("c", "state initial unlocked -> locked"),
                               ("c", "state locked -> forward")]
    step = SOLVERS[solver].get("fixed_step", 0.0)
    assert result.events[1].time == pytest.approx(start + 2e-7, abs=step + 1e-9)
    assert np.allclose(result["J2.w"], 0.0, atol=1e-9)
    late = result.time > start
    expected = -5.0 * (result.time[late] - start) ** 2
    assert np.allclose(result["J1.w"][late], expected, atol=1e-6 if solver == "variable" else 1e-3)
    assert np.max(np.abs(result["c.t"][result.time > start + 1e-3])) < 1e-12
    # the one-way clutch does no work: what the source supplies is the hub's kinetic energy
    # (the fixed step: the trapezoidal rule's error on a cubic power)
    assert result.energy_balance()["relative_closure"] < (1e-6 if solver == "variable" else 1e-5)


@both_solvers
def test_one_way_lock_releases_where_the_held_torque_crosses_zero(solver):
    """4 - 10 t N*m on the hub: the lock holds half of it, 2 - 5 t, which crosses zero at 0.4 s;
    from then on the ring keeps its speed, 0.5 * (4 * 0.4 - 5 * 0.4^2) = 0.4 rad/s."""
    result = one_way("Ramp", slope=-10.0, initial_output=4.0).simulate(stop_time=1.0,
                                                                        **SOLVERS[solver])
    assert changes(result) == [("c", "state initial unlocked -> locked"),
                               ("c", "state locked -> forward")]
    step = SOLVERS[solver].get("fixed_step", 0.0)
    assert result.events[1].time == pytest.approx(0.4 + 2e-7, abs=step + 1e-9)
    held = result.time < 0.39
    assert np.allclose(result["c.t"][held], 2.0 - 5.0 * result.time[held], atol=1e-6)
    assert result["J2.w"][-1] == pytest.approx(0.4, abs=1e-6 if solver == "variable" else 1e-3)
    assert result["J1.w"][-1] == pytest.approx(4.0 - 5.0 - 0.4, abs=1e-5 if solver == "variable"
                                               else 1e-2)
    assert result.energy_balance()["relative_closure"] < (1e-6 if solver == "variable" else 1e-5)


# ---- a mode iteration that does not settle names what flips -------------------------------
def test_a_mode_iteration_that_does_not_settle_names_blocks_modes_and_quantities(monkeypatch):
    """A stop whose rule always flips (a stand-in for a rule that round-off makes undecided):
    the run stops at once, naming the block, the values its mode flips between and the
    quantities it decides on, in the user's terms."""
    from drivetrain.library.foundation.translational import translational_hard_stop as stop

    def flip(self, state):
        return {"mode": 0 if state.mode("mode") else 1}

    monkeypatch.setattr(stop.TranslationalHardStop, "transition", flip)
    with pytest.raises(dt.SimulationError) as info:
        pressed_then_relieved("no_pull").simulate(stop_time=0.1)
    message = str(info.value)
    assert "did not settle" in message
    assert "stop: mode free \u21c4 upper contact" in message
    assert "position" in message and "contact force" in message and " N" in message
    assert "energy" not in message and "der(" not in message


# ---- the Ravigneaux transmission with its elements swapped at the same instant --------------
@both_solvers
def test_ravigneaux_shifts_with_the_elements_swapped_at_the_same_instant(solver):
    """The bundled four-speed example with every shift's oncoming element applied at the very
    instant the off-going one opens (the example staggers them by 10 ms): each shift is one
    release and one slip that ends in a lock, and every gear ends at the speed its ratio gives
    the 200 rad/s input: 200 / 3, 200 / (5/3), 200 and 200 * 3/2 rad/s."""
    from importlib import resources

    path = resources.files("drivetrain") / "examples" / "sdl_Ravigneaux_4_speed.yaml"
    model = dt.load(str(path))
    model.set("p_brake_sl.time", [0, 0.75, 1.5, 2.25])
    model.set("p_direct.step_time", 1.5)
    settings = VARIABLE if solver == "variable" else dict(solver="fixed")
    result = model.simulate(**settings)
    elements = ("forward", "direct", "brake_c", "brake_sl")
    shifting = [e for e in result.events if e.block in elements and e.time > 0.01]
    shifts = [(e.block, e.change) for e in shifting]
    assert shifts == [("brake_c", "state locked -> reverse"),
                      ("brake_sl", "state forward -> locked"),
                      ("brake_sl", "state locked -> reverse"),
                      ("direct", "state reverse -> locked"),
                      ("forward", "state locked -> forward"),
                      ("brake_sl", "state reverse -> locked")]
    assert [e.time for e in shifting][::2] == pytest.approx(
        [0.75, 1.5, 2.25], abs=1e-9)
    for end, ratio in ((0.75, 3.0), (1.5, 5.0 / 3.0), (2.25, 1.0), (3.0, 2.0 / 3.0)):
        index = np.searchsorted(result.time, end - 1e-9)
        assert result["vehicle.w"][index] == pytest.approx(200.0 / ratio, rel=2e-3)
    assert result["vehicle.w"][-1] == pytest.approx(300.0, rel=1e-6)
    assert result.energy_balance()["relative_closure"] < (1e-5 if solver == "variable" else 1e-3)


# ---- a synchronizer holding its shift force -----------------------------------------------
@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_synchronizer_holding_its_shift_force_does_not_chatter(solver):
    """A Synchronizer (the block's defaults) pushed by 1000 N from 0.01 s, and the force held:
    the cone stop's contact force fades toward zero once the dog teeth carry the shift, which
    used to end the run ("mode iteration did not settle", the cone stop flipping between
    contact and free).  Now one contact, one dog engagement, and no flipping."""
    model = dt.Model("sync")
    model.add("c", "Synchronizer")
    model.add("J1", "Inertia", inertia=0.1, initial_velocity=10.0)
    model.add("J2", "Inertia", inertia=0.2)
    model.add("F", "IdealForceSource")
    model.add("ground", "MechanicalTranslationalReference")
    model.add("push", "Step", step_time=0.01, final_value=1000.0, unit="N")
    model.connect("J1.I", "c.R")
    model.connect("J2.I", "c.H")
    model.connect("push.out", "F.S")
    model.connect("F.R", "c.S")
    model.connect("F.C", "ground.V")
    settings = VARIABLE if solver == "variable" else dict(solver="fixed", fixed_step=1e-4)
    result = model.simulate(stop_time=0.5, **settings)
    assert changes(result, "c.cone_stop") == [("c.cone_stop", "mode free -> upper contact")]
    assert changes(result, "c.dog") == [("c.dog", "state initial unlocked -> forward"),
                                        ("c.dog", "stop free -> front stop"),
                                        ("c.dog", "state forward -> locked")]
    # the cone slips, is locked by the dog's lock, and may let go once its normal force is
    # gone (the direction of a slip that is zero is round-off's)
    cone = changes(result, "c.cone")
    assert cone[:2] == [("c.cone", "state initial unlocked -> forward"),
                        ("c.cone", "state forward -> locked by others")]
    assert cone[2:] in ([], [("c.cone", "state locked by others -> forward")],
                        [("c.cone", "state locked by others -> reverse")])
    # the dog locks the two inertias together: momentum 10 * 0.1 shared by 0.3 kg*m^2
    assert result["J1.w"][-1] == pytest.approx(10.0 / 3.0, rel=2e-3)
    assert result["J2.w"][-1] == pytest.approx(10.0 / 3.0, rel=2e-3)
