"""Issue 10, items 4 and 6: synchronizer shifts and cone-clutch engagement events on both solvers.

A shift (neutral -> engaged, the force held), checked against hand calculations: the free
travel of the linkage, the synchronisation time from the cone torque mu_k F r_eff, no cone
torque in neutral, the dog staying engaged under the held force, the events counted (no
chatter: each mode change is a physical event) and the energy balance.  Item 6: a Cone Clutch
whose normal force falls through its threshold while locked lets go exactly there.  And the
bundled manual transmission on both solvers at its documented settings.
"""

import math

import numpy as np
import pytest

import drivetrain as dt

MM = 1e-3
VARIABLE = dict(solver="variable")
FIXED = dict(solver="fixed", fixed_step=2e-4)
SOLVERS = {"variable": VARIABLE, "fixed": FIXED}
both_solvers = pytest.mark.parametrize("solver", list(SOLVERS))
BLOCKS = ("Synchronizer", "DoubleSidedSynchronizer")

J_RING, J_HUB, W_RING = 0.1, 0.2, 10.0
J_REDUCED = J_RING * J_HUB / (J_RING + J_HUB)
W_COMMON = J_RING * W_RING / (J_RING + J_HUB)         # momentum shared once locked
MU_K, MU_S, HALF_ANGLE = 0.3, 0.35, math.radians(12.0)
R_EFF = (0.15 ** 3 - 0.1 ** 3) / (3 * math.sin(HALF_ANGLE) * (0.15 ** 2 - 0.1 ** 2))
DRAG = 100.0                 # N/(m/s): the shift linkages' viscous friction
K_STOP = 1e6                 # N/m: the ring stops
CONE_GAP, DOG_GAP, TOOTH = 3 * MM, 5 * MM, 10 * MM


def shift_model(block, times, forces, **values):
    """The ring R on J_RING turning at W_RING, the hub (H, or HB) on J_HUB at rest, the linkage S
    pushed by a force through the points (times, forces); a double-sided one has hub A on an
    inertia turning at 20 rad/s, which must never be touched."""
    model = dt.Model("shift")
    model.add("sync", block, **values)
    model.add("ring", "Inertia", inertia=J_RING, initial_velocity=W_RING)
    model.add("hub", "Inertia", inertia=J_HUB, initial_velocity=0.0)
    model.connect("ring.I", "sync.R")
    if block == "Synchronizer":
        model.connect("hub.I", "sync.H")
    else:
        model.add("other", "Inertia", inertia=0.2, initial_velocity=20.0)
        model.connect("hub.I", "sync.HB")
        model.connect("other.I", "sync.HA")
    model.add("push", "IdealForceSource")
    model.add("frame", "MechanicalTranslationalReference")
    model.add("force", "TimeTable", time=list(times), values=list(forces), unit="N")
    model.connect("force.out", "push.S")
    model.connect("push.R", "sync.S")
    model.connect("push.C", "frame.V")
    return model


def inner(block, name):
    """The inner block on the engaging side: ``cone`` -> cone (cone_b), ``dog`` -> dog (dog_b)."""
    if block == "Synchronizer":
        return f"sync.{name}"
    return {"cone": "sync.cone_b", "dog": "sync.dog_b", "cone_stop": "sync.cone_stop_b",
            "normal": "sync.normal_b"}[name]


def changes(result, prefix="sync"):
    """The mode changes after the start, as (block, change)."""
    return [(e.block, e.change) for e in result.events
            if e.block.startswith(prefix) and not e.change.split(" ", 1)[1].startswith("initial")]


def physical_changes(result, prefix=""):
    """The mode changes after the start without the pairs that the same instant undoes (a
    clutch at its static limit breaking away and locking again at once), and how many pairs
    were taken out."""
    physical, undone = [], 0
    for e in result.events:
        if e.time == 0.0 or not e.block.startswith(prefix):
            continue
        name, rest = e.change.split(" ", 1)
        old, new = rest.rsplit(" -> ", 1)
        if physical and physical[-1] == (e.block, f"{name} {new} -> {old}", e.time):
            physical.pop()
            undone += 1
        else:
            physical.append((e.block, e.change, e.time))
    return [(block, change) for block, change, _ in physical], undone


def first(result, block, change):
    times = [e.time for e in result.events if e.block == block and e.change == change]
    assert times, f"no {change!r} of {block}: {changes(result)}"
    return times[0]


# ---- a full shift: 400 N synchronises, then 1000 N pushes through the detent and is held --
SHIFT = ((0.0, 0.01, 0.0101, 0.1, 0.1001), (0.0, 0.0, 400.0, 400.0, 1000.0))


@pytest.fixture(scope="module")
def shifts():
    """Each block's full shift on each solver, run once for the tests below."""
    runs = {}

    def run(block, solver):
        if (block, solver) not in runs:
            runs[block, solver] = shift_model(block, *SHIFT).simulate(
                stop_time=0.3, **SOLVERS[solver])
        return runs[block, solver]
    return run


def contact_time():
    """The linkage, massless against its drag, moves at F / DRAG: during the 0.1 ms ramp to
    400 N it covers 0.5 * 4 m/s * 0.1 ms, then the rest of the cone clearance at 4 m/s."""
    speed = 400.0 / DRAG
    ramp = 1e-4
    return 0.01 + ramp + (CONE_GAP - 0.5 * speed * ramp) / speed


@pytest.mark.parametrize("block, solver", [(b, s) for b in BLOCKS for s in SOLVERS])
def test_shift_synchronises_in_the_time_the_cone_torque_gives(shifts, block, solver):
    result = shifts(block, solver)
    assert result.status == "completed"
    step = FIXED["fixed_step"] if solver == "fixed" else 0.0
    contact = first(result, inner(block, "cone_stop"), "mode free -> upper contact")
    assert contact == pytest.approx(contact_time(), abs=1e-6 + step)
    lock = first(result, inner(block, "cone"), "state forward -> locked")
    # the seat takes up the push in about a millisecond; then N = 400 N and the cone's torque
    # mu_k N r_eff takes the relative momentum J_red dw out in dw J_red / (mu_k N r_eff)
    synchronisation = W_RING * J_REDUCED / (MU_K * 400.0 * R_EFF)
    assert lock - contact == pytest.approx(synchronisation, rel=0.02)
    cone, normal = inner(block, "cone"), inner(block, "normal")
    slipping = (result.time > contact + 8e-3) & (result.time < lock - 1e-3)
    assert np.allclose(result[f"{normal}.F"][slipping], 400.0, rtol=1e-3)
    assert np.allclose(np.abs(result[f"{cone}.t"][slipping]),
                       MU_K * R_EFF * result[f"{normal}.F"][slipping], rtol=1e-9)
    # the cone's impulse is the hub's momentum at the lock: J_hub * w_common
    at_lock = result.time <= lock
    impulse = np.trapezoid(np.abs(result[f"{cone}.t"][at_lock]), result.time[at_lock])
    assert impulse == pytest.approx(J_HUB * W_COMMON, rel=1e-2)      # on the output grid
    # no torque at all before the cone is touched
    before = result.time < contact
    assert np.all(result[f"{cone}.t"][before] == 0.0)
    assert np.all(result["hub.w"][before] == 0.0)


@pytest.mark.parametrize("block, solver", [(b, s) for b in BLOCKS for s in SOLVERS])
def test_dog_engages_and_stays_engaged_under_the_held_force(shifts, block, solver):
    result = shifts(block, solver)
    dog = inner(block, "dog")
    # past the detent's 500 N peak the ring slides to the front stop: z_gap + h, compressed by
    # the held 1000 N
    late = result.time > 0.12
    assert np.allclose(result[f"{dog}.x"][late], DOG_GAP + TOOTH + 1000.0 / K_STOP, rtol=1e-6)
    assert np.all(result[f"{dog}.engaged"][late] == 1)
    assert np.all(result[f"{dog}.mode"][late] == 0)          # locked, whoever carries it
    close = 1e-4 if solver == "variable" else 1e-3
    assert result["ring.w"][-1] == pytest.approx(W_COMMON, rel=close)
    assert result["hub.w"][-1] == pytest.approx(W_COMMON, rel=close)
    if block == "DoubleSidedSynchronizer":
        assert np.all(result["other.w"] == 20.0)
        assert np.all(np.abs(result["sync.cone_a.t"]) < 1e-12)    # zero but for round-off


@pytest.mark.parametrize("block, solver", [(b, s) for b in BLOCKS for s in SOLVERS])
def test_shift_events_are_the_physical_ones(shifts, block, solver):
    """Seat contact, cone lock, dog lock, dog front stop, and the cone letting go once its
    normal force has vanished (past the detent's notch): nothing flips back and forth."""
    result = shifts(block, solver)
    cone, dog, seat = inner(block, "cone"), inner(block, "dog"), inner(block, "cone_stop")
    found, undone = physical_changes(result, "sync")
    # the cone at its static limit as the dog's teeth start to carry may break away and lock
    # again at the same instant: not a physical event, and at most twice
    assert undone <= 2
    # a cone that holds nothing lets go in the direction of round-off
    found = [(b, c.replace("locked -> forward", "locked -> reverse") if b == cone else c)
             for b, c in found]
    if solver == "variable":   # the dog locks while the cone holds, then takes the torque over
        expected = [(seat, "mode free -> upper contact"), (cone, "state forward -> locked"),
                    (dog, "state forward -> locked by others"), (dog, "stop free -> front stop"),
                    (dog, "state locked by others -> locked"), (cone, "state locked -> reverse")]
    else:                      # the dog locks in the step where the cone's force is gone
        expected = [(seat, "mode free -> upper contact"), (cone, "state forward -> locked"),
                    (dog, "state forward -> locked"), (cone, "state locked -> reverse"),
                    (dog, "stop free -> front stop")]
    assert found == expected


@pytest.mark.parametrize("block, solver", [(b, s) for b in BLOCKS for s in SOLVERS])
def test_shift_energy_balance_closes(shifts, block, solver):
    balance = shifts(block, solver).energy_balance()
    assert balance["relative_closure"] < (1e-4 if solver == "variable" else 1e-2)
    # the cone's slip dissipates the relative kinetic energy, J_red dw^2 / 2
    assert balance["dissipated"][-1] > 0.5 * J_REDUCED * W_RING ** 2


# ---- the repro: a 1000 N push held after the teeth engage ---------------------------------
@pytest.mark.parametrize("block, solver", [(b, s) for b in BLOCKS for s in SOLVERS])
def test_held_push_does_not_chatter_once_the_linkage_rests(block, solver):
    """1000 N from 0.01 s, held to 0.5 s: the push passes the detent at once, the teeth enter at
    full slip (no maximum engagement speed) and lock the shafts; the cone linkage then rests on
    its seat with a force that decays to nothing, which used to make the seat chatter."""
    result = shift_model(block, (0.0, 0.01, 0.0101), (0.0, 0.0, 1000.0)).simulate(
        stop_time=0.5, **SOLVERS[solver])
    assert result.status == "completed" and result.time[-1] == 0.5
    cone, dog, seat = inner(block, "cone"), inner(block, "dog"), inner(block, "cone_stop")
    found = changes(result)
    assert found.count((seat, "mode free -> upper contact")) == 1
    assert not [c for c in found if c[0] == seat and "-> free" in c[1]]
    assert found.count((dog, "stop free -> front stop")) == 1
    dog_locks = [c for c in found if c[0] == dog and c[1].startswith("state")
                 and c[1].endswith("locked")]
    assert len(dog_locks) == 1
    assert len(found) <= 5
    late = result.time > 0.05
    assert np.allclose(result[f"{dog}.x"][late], DOG_GAP + TOOTH + 1000.0 / K_STOP, rtol=1e-6)
    close = 1e-3 if solver == "variable" else 2e-3
    assert result["ring.w"][-1] == pytest.approx(W_COMMON, rel=close)
    assert result["hub.w"][-1] == pytest.approx(W_COMMON, rel=close)


# ---- neutral -------------------------------------------------------------------------------
@both_solvers
def test_no_cone_torque_while_the_linkage_leaves_its_back_stop(solver):
    """The linkage pulled onto its back stop (-200 N), then pushed (the force rising at
    4000 N/s): leaving the back stop, the stop's damping pulls on the linkage; that is no
    normal force on the cone, which transmits exactly nothing until the linkage reaches it."""
    model = shift_model("Synchronizer", (0.0, 0.1), (-200.0, 200.0))
    result = model.simulate(stop_time=0.1, **SOLVERS[solver])
    contact = first(result, "sync.cone_stop", "mode free -> upper contact")
    leave = first(result, "sync.back_stop", "mode lower contact -> free")
    assert 0.05 < leave < contact
    # the back stop pulled as the linkage left it (its force changed sign on the way out)
    leaving = (result.time > leave - 2e-3) & (result.time < leave)
    assert np.any(result["sync.back_stop.f"][leaving] > 0.0)
    before = result.time < contact
    assert np.all(result["sync.normal.F"][before] == 0.0)
    assert np.all(result["sync.cone.t"][before] == 0.0)
    assert np.all(result["ring.w"][before] == W_RING)
    assert np.all(result["hub.w"][before] == 0.0)


@both_solvers
def test_double_sided_cone_not_pressed_by_the_other_seat(solver):
    """Pushed onto cone B's seat (200 N), then pulled back (the force falling at 4000 N/s): as
    the linkage leaves seat B, the seat
    pulls on it; cone A feels nothing, ever, and cone B nothing once the linkage has left."""
    model = shift_model("DoubleSidedSynchronizer", (0.0, 0.01, 0.0101, 0.03, 0.13),
                        (0.0, 0.0, 200.0, 200.0, -200.0))
    result = model.simulate(stop_time=0.09, **SOLVERS[solver])
    release = first(result, "sync.cone_stop_b", "mode upper contact -> free")
    assert 0.08 < release < 0.09
    assert np.all(np.abs(result["sync.cone_a.t"]) < 1e-12)    # zero but for round-off
    assert np.all(np.abs(result["sync.normal_a.F"]) < 1e-9)
    assert np.all(result["other.w"] == 20.0)
    after = result.time > release
    assert np.all(np.abs(result["sync.cone_b.t"][after]) < 1e-12)
    # while the seat pulled, the force on it was negative, and cone B counted it as zero
    pulled = result["sync.normal_b.F"] < 0.0
    assert np.any(pulled)
    assert np.all(np.abs(result["sync.cone_b.t"][pulled]) < 1e-12)


# ---- item 6: the cone clutch's threshold crossed while locked -----------------------------
def cone_model(threshold, torque, n0=100.0, slope=-1000.0, start=0.01):
    """J1 and J2 joined by a locked Cone Clutch, J1 driven by a constant torque; N falls from
    n0 at ``slope`` from ``start``."""
    model = dt.Model("cone")
    model.add("c", "ConeClutch", initial_state="locked", threshold_force=threshold)
    model.add("J1", "Inertia", inertia=J_RING, initial_velocity=5.0)
    model.add("J2", "Inertia", inertia=J_HUB, initial_velocity=5.0)
    model.add("ground", "MechanicalRotationalReference")
    model.add("T", "IdealTorqueSource")
    model.add("tq", "Constant", value=torque, unit="N*m")
    model.add("n", "Ramp", start_time=start, slope=slope, initial_output=n0, unit="N")
    model.connect("tq.out", "T.S")
    model.connect("T.R", "J1.I", "c.B")
    model.connect("T.C", "ground.W")
    model.connect("c.F", "J2.I")
    model.connect("n.out", "c.N")
    return model


@both_solvers
def test_cone_clutch_lets_go_where_its_normal_force_falls_through_the_threshold(solver):
    """Locked, carrying T J2 / (J1 + J2) = 2/3 N*m, well inside its static limit
    mu_s F_th r_eff = 5.3 N*m at the threshold 50 N: it holds until N reaches 50 N at
    0.01 + 50 / 1000 s = 0.06 s, and lets go there; below the threshold it transmits nothing."""
    result = cone_model(threshold=50.0, torque=1.0).simulate(stop_time=0.1, **SOLVERS[solver])
    assert result.status == "completed"
    step = FIXED["fixed_step"] if solver == "fixed" else 0.0
    found = changes(result, "c")
    assert found == [("c", "state locked -> forward")] or found == [
        ("c", "state locked -> reverse")]
    assert result.events[-1].time == pytest.approx(0.06, abs=1e-9 + step)
    held = result.time < 0.06 - 1e-6 - step
    assert np.allclose(result["c.t"][held], 1.0 * J_HUB / (J_RING + J_HUB), rtol=1e-6)
    late = result.time > 0.06 + step
    assert np.all(result["c.t"][late] == 0.0)
    # then J2 keeps its speed and J1 takes the whole torque: w1 = w(0.06) + T / J1 (t - 0.06)
    w_break = 5.0 + 1.0 / (J_RING + J_HUB) * 0.06
    assert result["J2.w"][-1] == pytest.approx(w_break, rel=1e-6 if solver == "variable" else 1e-2)
    assert result["J1.w"][-1] == pytest.approx(w_break + 0.04 / J_RING,
                                               rel=1e-6 if solver == "variable" else 1e-2)


@pytest.mark.parametrize("solver", ["variable"])
def test_synchronizer_with_a_threshold_force(solver):
    """With a 100 N threshold the cone's torque steps by mu_k 100 N r_eff where the seat force
    passes 100 N, once rising (at the contact) and once falling (past the detent, while
    locked): both steps happen at events, and the shift completes."""
    result = shift_model("Synchronizer", *SHIFT, threshold_force=100.0).simulate(
        stop_time=0.2, **SOLVERS[solver])
    assert result.status == "completed"
    lock = first(result, "sync.cone", "state forward -> locked")
    release = first(result, "sync.cone", "state locked -> reverse")
    assert 0.1 < release < 0.102
    torque, normal = np.abs(result["sync.cone.t"]), result["sync.normal.F"]
    slipping = result.time < lock
    below = slipping & (normal < 100.0)
    above = slipping & (normal > 100.0 + 1e-3)
    assert np.any(below) and np.any(above)
    assert np.all(torque[below] == 0.0)
    assert np.allclose(torque[above], MU_K * R_EFF * normal[above], rtol=1e-9)
    assert np.all(torque[result.time > release + 1e-3] == 0.0)
    assert result["hub.w"][-1] == pytest.approx(W_COMMON, rel=1e-3)


# ---- the bundled manual transmission --------------------------------------------------------
@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_manual_transmission_example_on_both_solvers(solver):
    """At its documented settings (fixed step 5e-4 s): the second-gear cone locks, then the dog
    teeth go in and stay; the driver lets go and the clutch locks; in second gear the input
    turns 2.0 times the output."""
    from drivetrain.examples import path as example_path

    model = dt.load(example_path("sdl_manual_transmission"))
    result = model.simulate(solver=solver)
    assert result.status == "completed" and result.time[-1] == pytest.approx(1.5, abs=1e-12)
    cone_lock = first(result, "sync.cone_b", "state forward -> locked")
    dog_lock = [e.time for e in result.events
                if e.block == "sync.dog_b" and e.change.startswith("state")
                and e.change.endswith("locked")]
    assert 0.44 < cone_lock < 0.48 and dog_lock and dog_lock[0] > cone_lock
    assert first(result, "clutch", "state reverse -> locked") > 0.7
    # the physical events: the cone seat, the teeth let in, the cone lock, the dog lock and its
    # front stop, the cone letting go past the detent, the seat opening as the driver lets go,
    # the clutch lock; nothing on side A.  A break-away that the same instant undoes (the cone
    # at its static limit while the detent gives way) is not a physical event: at most two
    physical, undone = physical_changes(result)
    assert undone <= 2
    dog_lock = "locked by others" if solver == "variable" else "locked"
    assert [c for c in physical if c[0] != "sync.cone_b" or "reverse" not in c[1]][:5] == [
        ("sync.cone_stop_b", "mode free -> upper contact"),
        ("sync.dog_b", "blocked blocked -> open"),
        ("sync.cone_b", "state forward -> locked"),
        ("sync.dog_b", f"state forward -> {dog_lock}"),
        ("sync.dog_b", "stop free -> front stop")]
    assert ("sync.cone_stop_b", "mode upper contact -> free") in physical
    assert physical[-1] == ("clutch", "state reverse -> locked")
    assert len(physical) <= 9
    assert not [c for c in physical if c[0].startswith(("sync.cone_a", "sync.dog_a",
                                                        "sync.cone_stop_a"))]
    assert result["input.w"][-1] == pytest.approx(2.0 * result["output.w"][-1], rel=1e-6)
    assert result.energy_balance()["relative_closure"] < (1e-5 if solver == "variable" else 1e-3)


def test_a_fixed_step_too_long_for_a_fast_shift_says_which_block_and_step():
    """The linkage hits the cone at 4 m/s and crosses the detent's hump within one 1 ms step:
    the error names the detent and a step that works, and that step runs the shift."""
    model = shift_model("Synchronizer", *SHIFT)
    with pytest.raises(dt.SimulationError) as failure:
        model.simulate(stop_time=0.3, solver="fixed", fixed_step=1e-3)
    message = str(failure.value)
    assert "sync.detent" in message and "use fixed_step 0.0002 s" in message
    assert failure.value.partial_result.time[-1] == pytest.approx(0.011, abs=1e-3)
    result = model.simulate(stop_time=0.3, solver="fixed", fixed_step=2e-4)
    assert result.time[-1] == pytest.approx(0.3)
