"""Dog Clutch, Synchronizer and Double-Sided Synchronizer: engagement conditions (tooth overlap,
maximum engagement velocity, tooth alignment), the torque through the teeth (the capacity
ramp of the friction approximation, stiffness and backlash of the dynamic model), the linkage
forces, disengagement, synchronizer shifts (event order and timing, final speeds, energy),
defaults and every validation rule."""

import math

import numpy as np
import pytest

import drivetrain as dt

VARIABLE = dict(solver="variable")
FIXED = dict(solver="fixed", fixed_step=2e-4, local_solver="backward_euler")
SOLVERS = {"variable": VARIABLE, "fixed": FIXED}
both_solvers = pytest.mark.parametrize("solver", list(SOLVERS))

MM = 1e-3
GAP, HEIGHT, OVERLAP = 3 * MM, 10 * MM, 3 * MM      # the Dog Clutch's defaults
K_STOP, MU_T = 1e6, 100.0
TAU_MAX = 1000.0


def events(result, block="c"):
    return [(e.time, e.change) for e in result.events if e.block == block]


def event_time(result, block, what):
    times = [e.time for e in result.events if e.block == block and e.change == what]
    assert times, f"no event {what!r} of {block}: {result.events}"
    return times[0]


def capacity(z):
    """The friction approximation's torque limit at travel z (defaults)."""
    return TAU_MAX * min(max((z - GAP - OVERLAP) / (HEIGHT - OVERLAP), 0.0), 1.0)


# ---- models -------------------------------------------------------------------------------
def dog_model(*, ring="inertia", w0=10.0, J1=1.0, J2=2.0, push=None, linkage_speed=None,
              ring_torque=None, **values):
    """Dog clutch c: R on an inertia J1 (or driven at w0 by a velocity source, or pushed by a
    constant torque), H on an inertia J2 (or grounded when J2 is None); S pushed by a
    constant force ``push`` (from t = 0) or moved at ``linkage_speed`` by a velocity source."""
    model = dt.Model("dog")
    model.add("c", "DogClutch", **values)
    model.add("g", "MechanicalRotationalReference")
    model.add("gt", "MechanicalTranslationalReference")
    if ring == "inertia":
        model.add("J1", "Inertia", inertia=J1, initial_velocity=w0)
        model.connect("J1.I", "c.R")
    elif ring == "speed":
        model.add("src", "IdealAngularVelocitySource")
        model.add("w0", "Constant", value=w0, unit="rad/s")
        model.connect("w0.out", "src.S")
        model.connect("src.R", "c.R")
        model.connect("src.C", "g.W")
    if ring_torque is not None:
        model.add("T", "IdealTorqueSource")
        model.add("tq", "Constant", value=ring_torque, unit="N*m")
        model.connect("tq.out", "T.S")
        model.connect("T.R", "c.R")
        model.connect("T.C", "g.W")
    if J2 is None:
        model.connect("c.H", "g.W")
    else:
        model.add("J2", "Inertia", inertia=J2, initial_velocity=0.0)
        model.connect("J2.I", "c.H")
    if push is not None:
        model.add("F", "IdealForceSource")
        model.add("f", "Constant", value=push, unit="N")
        model.connect("f.out", "F.S")
        model.connect("F.R", "c.S")
        model.connect("F.C", "gt.V")
    if linkage_speed is not None:
        model.add("V", "IdealTranslationalVelocitySource")
        model.add("v", "Constant", value=linkage_speed, unit="m/s")
        model.connect("v.out", "V.S")
        model.connect("V.R", "c.S")
        model.connect("V.C", "gt.V")
    return model


# ---- Dog Clutch: friction clutch approximation -------------------------------------------
def test_dog_capacity_grows_linearly_with_the_tooth_overlap():
    """R driven at 5 rad/s, H grounded, S moved at 0.1 m/s: the clutch slips throughout and
    passes H to R the torque -tau_max * (z - z_gap - h_o) / (h - h_o) once the overlap
    exceeds h_o; the linkage needs only its viscous drag mu_T * v."""
    model = dog_model(ring="speed", w0=5.0, J2=None, linkage_speed=0.1)
    result = model.simulate(stop_time=0.12, output_interval=1e-3)
    z = result["c.x"]
    assert np.allclose(z, 0.1 * result.time, rtol=1e-9, atol=1e-12)
    expected = np.array([-capacity(x) for x in z])
    assert np.allclose(result["c.t"], expected, rtol=1e-9, atol=1e-6)
    assert result["c.t"][-1] == pytest.approx(-TAU_MAX * 6 / 7, rel=1e-9)
    assert np.all(result["c.engaged"][z > GAP + OVERLAP + 1e-6] == 1)
    assert np.all(result["c.engaged"][z < GAP + OVERLAP - 1e-6] == 0)
    assert np.allclose(result["V.f"], MU_T * 0.1, rtol=1e-9)   # force the source applies
    assert np.allclose(result["c.power_dissipated"], -result["c.t"] * 5.0 + MU_T * 0.01,
                       rtol=1e-9)
    assert [what for _, what in events(result)] == ["state initial unlocked -> forward"]


@both_solvers
def test_dog_engages_and_locks_when_the_slip_is_below_the_limit(solver):
    """Two inertias, S pushed by 200 N (linkage speed 2 m/s): the ring meets the hub teeth at
    z_gap and goes on; from z_gap + h_o the capacity ramp slows the slip until it locks at
    the time the integral of the capacity predicts; the speeds end equal (momentum)."""
    J1, J2, w0, push = 1.0, 2.0, 1.0, 200.0
    result = dog_model(J1=J1, J2=J2, w0=w0, push=push, maximum_engagement_velocity=20).simulate(
        stop_time=0.05, **SOLVERS[solver])
    speed = push / MU_T
    start = (GAP + OVERLAP) / speed            # capacity starts to grow
    full = (GAP + HEIGHT) / speed              # full engagement: front stop
    ramp = TAU_MAX / (full - start)            # N*m/s
    rate = 1 / J1 + 1 / J2
    # w0 = rate * integral of the capacity: within the ramp, w0 = rate * ramp * s^2 / 2
    lock = start + math.sqrt(2 * w0 / (rate * ramp))
    assert lock < full
    step = FIXED["fixed_step"] if solver == "fixed" else 1e-6
    assert event_time(result, "c", "state forward -> locked") == pytest.approx(
        lock, abs=2 * step)
    assert event_time(result, "c", "stop free -> front stop") == pytest.approx(full, abs=step)
    final = w0 * J1 / (J1 + J2)
    assert result["J1.w"][-1] == pytest.approx(final, rel=1e-6)
    assert result["J2.w"][-1] == pytest.approx(final, rel=1e-6)
    # the ring rests on the front stop, compressed by the push
    assert result["c.x"][-1] == pytest.approx(GAP + HEIGHT + push / K_STOP, rel=1e-5)
    assert "blocked open -> blocked" not in [w for _, w in events(result)]
    balance = result.energy_balance()
    # backward Euler's first-order error in the energy integrals over the 2 ms of slip
    assert balance["relative_closure"] < (2e-5 if solver == "variable" else 3e-2)
    if solver == "fixed":
        return
    # the clutch turned into heat what the inertias lost (plus the linkage work)
    lost = 0.5 * J1 * w0 ** 2 - 0.5 * (J1 + J2) * final ** 2
    assert balance["dissipated"][-1] == pytest.approx(
        lost + balance["supplied"][-1] - 0.5 * K_STOP * (push / K_STOP) ** 2, rel=1e-3)


@both_solvers
def test_dog_is_blocked_at_the_gap_while_the_slip_is_too_large(solver):
    result = dog_model(J2=None, w0=10.0, push=200.0, maximum_engagement_velocity=5.0).simulate(
        stop_time=0.05, **SOLVERS[solver])
    # decided at the start, while the ring is outside the teeth: blocked; the ring then
    # arrives (at 2 m/s) at the stop at z_gap and stays there
    assert event_time(result, "c", "blocked open -> blocked") == 0.0
    assert event_time(result, "c", "stop free -> front stop") == pytest.approx(
        GAP / 2.0, abs=FIXED["fixed_step"])
    assert result["c.x"][-1] == pytest.approx(GAP + 200.0 / K_STOP, rel=1e-6)
    assert np.all(np.abs(result["c.t"]) < 1e-9) and np.all(result["c.engaged"] == 0)
    assert np.allclose(result["J1.w"], 10.0)


def test_dog_blocked_ring_enters_once_the_slip_falls_below_the_limit():
    """J1 slowed by a constant torque: the ring waits at the gap until |w| < w_max, then
    enters, engages and locks J1 to the grounded hub."""
    result = dog_model(J2=None, w0=10.0, ring_torque=-50.0, push=200.0,
                       maximum_engagement_velocity=5.0).simulate(stop_time=0.2)
    opened = event_time(result, "c", "blocked blocked -> open")
    assert opened == pytest.approx((10.0 - 5.0) / 50.0, abs=1e-6)   # J1 = 1: dw/dt = -50
    blocked = event_time(result, "c", "blocked open -> blocked")
    locked = event_time(result, "c", "state forward -> locked")
    assert blocked < opened < locked
    assert result["J1.w"][-1] == pytest.approx(0.0, abs=1e-9)
    # locked, the clutch holds the 50 N*m: t passed from H to R is +50
    assert result["c.t"][-1] == pytest.approx(50.0, rel=1e-9)


@both_solvers
def test_dog_disengages_when_the_capacity_falls_below_the_load(solver):
    """Starting engaged (locked) at z = 12 mm with 400 N*m on R, the linkage retracts at
    0.1 m/s: the lock holds until the capacity falls to 400 N*m, at
    z = z_gap + h_o + (h - h_o) * 0.4 = 8.8 mm, i.e. at t = 0.032 s."""
    result = dog_model(ring="inertia", J1=0.5, w0=0.0, J2=None, ring_torque=400.0,
                       linkage_speed=-0.1, clutch_initial_state="engaged",
                       initial_shift_linkage_position=12.0).simulate(
        stop_time=0.06, **SOLVERS[solver])
    step = FIXED["fixed_step"] if solver == "fixed" else 1e-6
    t_break = event_time(result, "c", "state locked -> forward")
    assert t_break == pytest.approx(0.032, abs=2 * step)
    before = result.time < t_break - 2 * step
    assert np.allclose(result["c.t"][before], -400.0, rtol=1e-9)
    assert np.allclose(result["J1.w"][before], 0.0, atol=1e-9)
    # after it slips, the clutch passes the shrinking capacity; beyond z_gap + h_o nothing
    late = result["c.x"] < GAP + OVERLAP - 1e-6
    assert np.all(result["c.t"][late] == 0.0) and np.all(result["c.engaged"][late] == 0)
    assert result["J1.w"][-1] > 0


@pytest.mark.parametrize("back_stop", ["hard_stop_when_fully_disengaged",
                                       "no_hard_stop_when_fully_disengaged"])
def test_dog_back_stop(back_stop):
    """Pulled back by 100 N from z = 0: held at -F/k_stop by the back stop, or drifting at
    F / mu_T without it."""
    result = dog_model(J2=None, w0=0.0, push=-100.0,
                       hard_stop_at_back_of_shift_linkage=back_stop).simulate(stop_time=0.02)
    if back_stop.startswith("hard"):
        assert result["c.x"][-1] == pytest.approx(-100.0 / K_STOP, rel=1e-6)
        assert ("stop free -> back stop" in [w for _, w in events(result)])
    else:
        assert np.allclose(result["c.x"], -result.time, rtol=1e-9, atol=1e-12)
        assert result["c.v"][-1] == pytest.approx(-1.0, rel=1e-9)


def test_dog_negative_travel_direction_from_a_model_file(tmp_path):
    """Engaged by a negative push (written as a model file): the ring ends at
    -(z_gap + h) - F/k_stop, locked to the grounded hub, with X reporting the position."""
    text = """
format_version: 2
blocks:
  c: {type: DogClutch, linkage_travel_direction: negative_shift_linkage_displacement_engages_clutch,
      maximum_engagement_velocity: inf}
  J1: {type: Inertia, inertia: 1, initial_velocity: 1}
  g: {type: MechanicalRotationalReference}
  gt: {type: MechanicalTranslationalReference}
  F: {type: IdealForceSource}
  f: {type: Constant, value: -200, unit: N}
  X: {type: Gain, gain: 1000}
connections:
  - [J1.I, c.R]
  - [c.H, g.W]
  - [f.out, F.S]
  - [F.R, c.S]
  - [F.C, gt.V]
  - [c.X, X.in]
simulation: {stop_time: 0.05}
"""
    path = tmp_path / "dog.yaml"
    path.write_text(text)
    result = dt.load(path).simulate()
    assert result["c.x"][-1] == pytest.approx(-(GAP + HEIGHT) - 200.0 / K_STOP, rel=1e-6)
    assert result["X.out"][-1] == pytest.approx(1000 * result["c.x"][-1], rel=1e-12)
    assert result["J1.w"][-1] == pytest.approx(0.0, abs=1e-9)
    assert result["c.mode"][-1] == 0


# ---- Dog Clutch: dynamic with backlash ---------------------------------------------------
DYNAMIC = dict(torque_transmission_model="dynamic_with_backlash")
HALF = math.radians(10.0) / 2
K_TOOTH, MU_R = 1e7, 100.0


@pytest.mark.parametrize("w0", [0.05, -0.05])
def test_dynamic_teeth_transmit_torque_beyond_the_backlash(w0):
    """Engaged from phi = 0, R driven at w0 against the grounded hub: no torque while
    |phi| < delta/2 (for delta / (2 |w0|) s), then t = -(k (phi -+ delta/2) + mu_R w0)."""
    model = dog_model(ring="speed", w0=w0, J2=None, clutch_initial_state="engaged",
                      initial_shift_linkage_position=12.0, **DYNAMIC)
    result = model.simulate(stop_time=2.0, output_interval=0.01)
    phi = result["c.phi"]
    assert np.allclose(phi, w0 * result.time, rtol=1e-9, atol=1e-12)
    contact = HALF / abs(w0)
    flank = "upper flank" if w0 > 0 else "lower flank"
    assert event_time(result, "c", f"contact in backlash -> {flank}") == pytest.approx(
        contact, rel=1e-9)
    free = result.time < contact - 1e-6
    assert np.all(result["c.t"][free] == 0.0)
    touching = result.time > contact + 1e-6
    edge = HALF if w0 > 0 else -HALF
    expected = -(K_TOOTH * (phi - edge) + MU_R * w0)
    assert np.allclose(result["c.t"][touching], expected[touching], rtol=1e-7)
    assert np.allclose(result["c.power_dissipated"][touching], MU_R * w0 ** 2, rtol=1e-7)
    assert np.all(result["c.engaged"] == 1)
    assert np.allclose(result["c.x"], 12 * MM)  # the linkage stays where it is


def test_dynamic_tooth_friction_resists_the_linkage_under_load():
    """Engaged and loaded (R driven on the flank), the linkage moved at 1 mm/s needs
    mu_T v + k_K (|t| / r) tanh(4 v / v_th) (v_th = 0.01 m/s)."""
    model = dog_model(ring="speed", w0=0.5, J2=None, clutch_initial_state="engaged",
                      initial_shift_linkage_position=10.0, linkage_speed=1e-3, **DYNAMIC)
    result = model.simulate(stop_time=0.5, output_interval=0.01)
    torque = np.abs(result["c.t"])
    assert torque[-1] > 1e5
    friction = 0.05 * torque / 0.05 * math.tanh(4 * 1e-3 / 1e-2)
    assert np.allclose(result["V.f"], MU_T * 1e-3 + friction, rtol=1e-7)


def test_dynamic_ring_waits_until_the_teeth_face_the_gaps():
    """Slip 1 rad/s from phi = 0.1 rad (outside the backlash +-5 deg): the ring is blocked
    at the gap until phi, wrapped into one tooth pitch (60 deg), reaches -delta/2 at
    t = 2 pi/6 - delta/2 - 0.1; then it enters and engages 1.5 mm later (at 2 m/s)."""
    model = dog_model(ring="speed", w0=1.0, J2=None, push=200.0,
                      initial_ring_hub_offset_angle=math.degrees(0.1), **DYNAMIC)
    t_open = 2 * math.pi / 6 - HALF - 0.1
    result = model.simulate(stop_time=t_open + 0.004, output_interval=0.01)
    assert event_time(result, "c", "blocked open -> blocked") == 0.0
    assert event_time(result, "c", "stop free -> front stop") == pytest.approx(GAP / 2.0,
                                                                               rel=1e-6)
    assert event_time(result, "c", "blocked blocked -> open") == pytest.approx(t_open,
                                                                               rel=1e-9)
    engaged = event_time(result, "c", "engaged disengaged -> engaged")
    assert engaged == pytest.approx(t_open + OVERLAP / 2.0, rel=1e-3)
    assert np.all(np.abs(result["c.t"][result.time < engaged]) < 1e-9)
    waiting = (result.time > 0.01) & (result.time < t_open)
    assert np.allclose(result["c.x"][waiting], GAP + 200.0 / K_STOP, rtol=1e-6)
    # phi is reported within one pitch
    assert np.all(np.abs(result["c.phi"]) <= math.pi / 6 + 1e-9)


def test_dynamic_engagement_under_slip_balances_energy_and_settles():
    """Two inertias, slip 0.5 rad/s, pushed in while the teeth face the gaps: the flanks
    meet, bounce with the tooth damping and the speeds settle to the common speed."""
    result = dog_model(J1=0.01, J2=0.02, w0=0.5, push=200.0, torsional_damping=500.0,
                       **DYNAMIC).simulate(stop_time=0.5)
    assert event_time(result, "c", "engaged disengaged -> engaged") == pytest.approx(
        (GAP + OVERLAP) / 2.0, rel=1e-3)
    final = 0.5 * 0.01 / 0.03
    assert result["J1.w"][-1] == pytest.approx(final, rel=1e-3)
    assert result["J2.w"][-1] == pytest.approx(final, rel=1e-3)
    # the flank impacts are where the closure is lost: entering contact, the damping torque
    # steps by mu_R * w and the engine's consistent-state projection moves phi by ~1e-5 rad
    # (see the report); each impact costs ~k p^2 / 2
    assert result.energy_balance()["relative_closure"] < 2e-3


# ---- Synchronizer -------------------------------------------------------------------------
R_CONE = (0.15 ** 3 - 0.1 ** 3) / (3 * math.sin(math.radians(12)) * (0.15 ** 2 - 0.1 ** 2))


def sync_model(block="Synchronizer", slope=4000.0, J=(0.1, 0.2, 0.2), w=(10.0, 0.0, 20.0),
               **values):
    model = dt.Model("sync")
    model.add("c", block, **values)
    model.add("J1", "Inertia", inertia=J[0], initial_velocity=w[0])
    model.add("J2", "Inertia", inertia=J[1], initial_velocity=w[1])
    model.connect("J1.I", "c.R")
    if block == "Synchronizer":
        model.connect("J2.I", "c.H")
    else:
        model.add("J3", "Inertia", inertia=J[2], initial_velocity=w[2])
        model.connect("J2.I", "c.HA")
        model.connect("J3.I", "c.HB")
    model.add("F", "IdealForceSource")
    model.add("gt", "MechanicalTranslationalReference")
    model.add("f", "Ramp", start_time=0.01, slope=slope, unit="N")
    model.connect("f.out", "F.S")
    model.connect("F.R", "c.S")
    model.connect("F.C", "gt.V")
    return model


def ramp_truths(slope, J1, J2, dw, cone_gap=3 * MM):
    """Times of the cone contact (the linkage, drag-limited at v = F / mu_T, covers z_c) and
    of the cone lock (the normal force follows the ramp force)."""
    contact = 0.01 + math.sqrt(2 * MU_T * cone_gap / slope)
    mu_r = 0.3 * R_CONE
    reduced = J1 * J2 / (J1 + J2)
    lock = 0.01 + math.sqrt((contact - 0.01) ** 2 + 2 * dw * reduced / (mu_r * slope))
    return contact, lock


@both_solvers
def test_synchronizer_shift_cone_first_then_dog(solver):
    result = sync_model().simulate(stop_time=0.2, **SOLVERS[solver])
    contact, lock = ramp_truths(4000.0, 0.1, 0.2, 10.0)
    step = FIXED["fixed_step"] if solver == "fixed" else 0.0
    t_contact = event_time(result, "c.cone_stop", "mode free -> upper contact")
    t_lock = event_time(result, "c.cone", "state forward -> locked")
    assert t_contact == pytest.approx(contact, rel=1e-3, abs=2 * step)
    assert t_lock == pytest.approx(lock, rel=5e-3, abs=2 * step)
    # while the cone slips, its torque is mu_k * N * r_eff with N the cone stop's force
    slipping = (result.time > t_contact + 2e-3) & (result.time < t_lock - 2e-3)
    assert np.allclose(np.abs(result["c.cone.t"][slipping]),
                       0.3 * R_CONE * result["c.cone_stop.f"][slipping], rtol=1e-6)
    # the dog teeth go in only once the push passes the detent's peak force (500 N)
    dog_in = [e.time for e in result.events if e.block == "c.dog" and (
        e.change.endswith("-> locked by others") or e.change.endswith("-> locked"))]
    assert dog_in and dog_in[0] > t_lock
    peak = 0.01 + 500.0 / 4000.0
    t_peak = result.time[np.argmax(result["c.detent.f"])]
    assert peak - 2e-3 < t_peak < dog_in[0] < peak + 0.01
    full = event_time(result, "c.dog", "stop free -> front stop")
    late = result.time > full + 0.01
    # then the ring rests on the dog's front stop, compressed by the push (the detent, past
    # its notch, passes only its small friction)
    assert np.allclose(result["c.dog.x"][late], 15 * MM + result["F.f"][late] / K_STOP,
                       rtol=1e-3)
    # momentum conserved up to the lock's velocity tolerance (and the fixed step)
    final = 10.0 * 0.1 / 0.3
    close = 1e-4 if solver == "variable" else 2e-3
    assert result["J1.w"][-1] == pytest.approx(final, rel=close)
    assert result["J2.w"][-1] == pytest.approx(final, rel=close)
    assert result.energy_balance()["relative_closure"] < (1e-4 if solver == "variable" else 5e-2)


def test_synchronizer_negative_travel_direction():
    negative = "negative_shift_linkage_displacement_engages_clutch"
    result = sync_model(slope=-4000.0, linkage_travel_direction=negative).simulate(stop_time=0.2)
    contact, lock = ramp_truths(4000.0, 0.1, 0.2, 10.0)
    assert event_time(result, "c.cone_stop", "mode free -> lower contact") == pytest.approx(
        contact, rel=1e-3)
    assert event_time(result, "c.cone", "state forward -> locked") == pytest.approx(
        lock, rel=5e-3)
    assert result["c.dog.x"][-1] == pytest.approx(
        -(15 * MM + abs(result["F.f"][-1]) / K_STOP), rel=1e-3)
    assert result["J2.w"][-1] == pytest.approx(10.0 / 3.0, rel=1e-4)


def test_dynamic_synchronizer_teeth_that_do_not_face_the_gaps_stay_out():
    """With backlash, the cone brings the shafts together, but the relative angle at which
    they lock leaves the ring teeth facing the hub teeth (|phi| > delta/2): the ring stays
    on the stop at the dog clutch's clearance, pressed by the push, and nothing engages."""
    result = sync_model(torque_transmission_model="dynamic_with_backlash").simulate(
        stop_time=0.2)
    locked = event_time(result, "c.cone", "state forward -> locked")
    assert locked < 0.1
    assert abs(result["c.dog.phi"][-1]) > HALF
    assert np.all(result["c.dog.engaged"] == 0)
    assert np.all(result["c.dog.blocked"][result.time > locked] == 1)
    # the stop's spring holds the push less the detent's friction and the damping of the
    # ring creeping at dF/dt / k_stop = 4 mm/s
    creep = 4000.0 / K_STOP
    held = result["F.f"][-1] - result["c.detent.f"][-1] - (1e3 + MU_T) * creep
    assert result["c.dog.x"][-1] == pytest.approx(5 * MM + held / K_STOP, rel=1e-5)
    assert result["J1.w"][-1] == pytest.approx(10.0 / 3.0, rel=1e-4)
    assert result.energy_balance()["relative_closure"] < 1e-4


def bump(d, peak=500.0, half=1.5 * MM):
    """The detent's force by peak force and notch width (Translational Detent's polynomial)."""
    s = min(max(d / half, -1.0), 1.0)
    return peak * 16 / 27 * s * (1 - s * s) ** 2 * (5 + 4 * s * s)


@pytest.mark.parametrize("block, state, dog, expected", [
    ("Synchronizer", "both_clutches_unlocked", (False, False), None),
    ("Synchronizer", "cone_clutch_locked", (False, True), 1.0),
    ("Synchronizer", "both_clutches_locked", (True, True), 1.0),
    ("DoubleSidedSynchronizer", "cone_clutch_a_locked", (False, True), -1.0),
    ("DoubleSidedSynchronizer", "cone_clutch_b_and_dog_clutch_b_locked", (True, True), 1.0),
])
def test_synchronizer_initial_states_set_the_inner_blocks(block, state, dog, expected):
    """The initial state picks the inner clutches' initial states; a cone that starts locked
    is seated where the detent's force equals its stop's, F_d(x_S - x_c) = k_c (x_c - z_c)
    (its position is a guess, the dog's a must)."""
    dog_locked, cone_locked = dog
    side = expected or 1.0
    position = side * (14.0 if dog_locked else 3.3)
    model = dt.Model("m")
    model.add("c", block, initial_state=state,
              dog_clutch_initial_shift_linkage_position=position,
              cone_clutch_initial_shift_linkage_position=side * 3.1 if cone_locked else 0.0)
    leaves = model.flatten().leaves
    names = [path for path in leaves if path.startswith("c.dog")]
    dogs = {path: leaves[path].values["clutch_initial_state"] for path in names}
    wanted = {path: "disengaged" for path in names}
    cones = {path: leaves[path].values["initial_state"] for path in leaves
             if path.startswith("c.cone") and "_stop" not in path}
    wanted_cones = {path: "unlocked" for path in cones}
    if cone_locked:
        hub = "" if block == "Synchronizer" else ("_a" if side < 0 else "_b")
        wanted_cones[f"c.cone{hub}"] = "locked"
        if dog_locked:
            wanted[f"c.dog{hub}"] = "engaged"
    assert dogs == wanted and cones == wanted_cones
    assert all("initial_shift_linkage_position" in leaves[p].explicit for p in names)
    seat_stop = "c.cone_stop" if block == "Synchronizer" else "c.cone_stop_a"
    stop = leaves[seat_stop].values["initial_relative_position"]
    deflection = leaves["c.detent"].values["initial_relative_position"]
    assert stop + deflection == pytest.approx(position * MM, rel=1e-12)
    assert "initial_relative_position" not in leaves[seat_stop].explicit
    if not cone_locked:
        assert stop == 0.0
    elif dog_locked:   # past the notch: nothing presses the cone, it rests at the clearance
        assert stop == pytest.approx(side * 3 * MM, rel=1e-12)
    else:
        seat = abs(stop)
        assert seat > 3 * MM
        assert bump(3.3 * MM - seat) == pytest.approx(1e6 * (seat - 3 * MM), rel=1e-9)


# ---- Double-Sided Synchronizer ------------------------------------------------------------
@pytest.mark.parametrize("side", [-1, 1])
def test_double_sided_shifts_to_the_side_of_the_travel(side):
    result = sync_model("DoubleSidedSynchronizer", slope=side * 4000.0).simulate(stop_time=0.17)
    hub, other = ("a", "b") if side < 0 else ("b", "a")
    dw = 10.0                # the ring turns at 10 rad/s, hub A at 0, hub B at 20
    contact, lock = ramp_truths(4000.0, 0.1, 0.2, dw)
    bound = "lower" if side < 0 else "upper"
    seat = "c.cone_stop_a" if side < 0 else "c.cone_stop_b"
    assert event_time(result, seat, f"mode free -> {bound} contact") == pytest.approx(
        contact, rel=1e-3)
    cone_lock = [e.time for e in result.events
                 if e.block == f"c.cone_{hub}" and e.change.endswith("-> locked")]
    assert cone_lock[0] == pytest.approx(lock, rel=5e-3)
    for inner in (f"c.cone_{other}", f"c.dog_{other}"):
        assert not [e.change for e in result.events if e.block == inner and " locked" in e.change]
    speeds = {"a": result["J2.w"], "b": result["J3.w"]}
    final = (0.1 * 10.0 + 0.2 * (0.0 if side < 0 else 20.0)) / 0.3
    assert result["J1.w"][-1] == pytest.approx(final, rel=1e-4)
    assert speeds[hub][-1] == pytest.approx(final, rel=1e-4)
    assert speeds[other][-1] == pytest.approx(0.0 if other == "a" else 20.0, rel=1e-9)
    x = result["c.dog_a.x"]
    assert side * x[-1] == pytest.approx(15 * MM + abs(result["F.f"][-1]) / K_STOP, rel=1e-3)
    assert np.allclose(result["c.dog_b.x"], x)
    assert side * result["c.position.P"][-1] == pytest.approx(3 * MM, rel=1e-2)
    assert result.energy_balance()["relative_closure"] < 1e-4


# ---- defaults -----------------------------------------------------------------------------
DEG = math.pi / 180

DOG_DEFAULTS = dict(
    torque_transmission_model="friction_clutch_approximation", maximum_transmitted_torque=1000.0,
    clutch_teeth_mean_radius=0.05, number_of_teeth=6.0, rotational_backlash=10 * DEG,
    torsional_stiffness=1e7, torsional_damping=100.0, tooth_height=0.01,
    hard_stop_at_back_of_shift_linkage="hard_stop_when_fully_disengaged",
    ring_hub_clearance_when_disengaged=0.003, ring_stop_stiffness=1e6, ring_stop_damping=1000.0,
    shift_linkage_viscous_friction_coefficient=100.0, tooth_tooth_friction_coefficient=0.05,
    linkage_travel_direction="positive_shift_linkage_displacement_engages_clutch",
    maximum_engagement_velocity=math.inf, tooth_overlap_to_engage=0.003,
    clutch_initial_state="disengaged", initial_shift_linkage_position=0.0,
    initial_ring_hub_offset_angle=0.0)

SYNC_DEFAULTS = dict(
    torque_transmission_model="friction_clutch_approximation", clutch_teeth_mean_radius=0.2,
    maximum_engagement_speed=math.inf, maximum_transmitted_torque=1000.0, number_of_teeth=6.0,
    rotational_backlash=10 * DEG, torsional_stiffness=1e7, torsional_damping=2.0,
    tooth_tooth_friction_coefficient=0.05, contact_surface_maximum_diameter=0.15,
    contact_surface_minimum_diameter=0.1, cone_half_angle=12 * DEG,
    kinetic_friction_coefficient=0.3, static_friction_coefficient=0.35, velocity_tolerance=1e-3,
    threshold_force=0.0, peak_force=500.0, notch_width=0.003,
    detent_viscous_friction_coefficient=0.1, friction_to_peak_force_ratio=0.01,
    friction_velocity_threshold=0.05, ring_hub_clearance_when_dog_clutch_disengaged=0.005,
    tooth_overlap_to_engage=0.003, tooth_height=0.01,
    ring_hub_clearance_when_cone_clutch_disengaged=0.003, dog_clutch_ring_stop_stiffness=1e6,
    cone_clutch_ring_stop_stiffness=1e6, dog_clutch_ring_stop_damping=1e3,
    cone_clutch_ring_stop_damping=1e3, shift_linkages_viscous_friction_coefficient=100.0,
    dog_clutch_initial_shift_linkage_position=0.0, cone_clutch_initial_shift_linkage_position=0.0,
    initial_dog_clutch_ring_hub_offset_angle=0.0)


def block_class(name):
    from drivetrain.library import catalog

    return catalog.load(name)


@pytest.mark.parametrize("name, expected", [
    ("DogClutch", DOG_DEFAULTS),
    ("Synchronizer", dict(SYNC_DEFAULTS, initial_state="both_clutches_unlocked",
                          linkage_travel_direction=DOG_DEFAULTS["linkage_travel_direction"],
                          hard_stop_at_back_of_shift_linkage="hard_stop_when_fully_disengaged")),
    ("DoubleSidedSynchronizer", dict(SYNC_DEFAULTS, initial_state="all_clutches_unlocked")),
])
def test_defaults_follow_the_pages(name, expected):
    block = block_class(name)("c")
    assert set(block.values) == set(expected)
    for key, value in expected.items():
        if isinstance(value, str):
            assert block.values[key] == value, key
        else:
            assert block.values[key] == pytest.approx(value, rel=1e-12), key
    ports = [p.name for p in block.ports]
    assert ports == {"DogClutch": ["R", "H", "S", "X"], "Synchronizer": ["S", "R", "H", "X1", "X2"],
                     "DoubleSidedSynchronizer": ["S", "R", "HA", "HB", "X1", "X2"]}[name]


def test_dog_options_and_hidden_parameters():
    cls = block_class("DogClutch")
    assert cls.declaration("torque_transmission_model").options == (
        "friction_clutch_approximation", "dynamic_with_backlash")
    assert cls.declaration("hard_stop_at_back_of_shift_linkage").options == (
        "no_hard_stop_when_fully_disengaged", "hard_stop_when_fully_disengaged")
    assert cls.declaration("clutch_initial_state").options == ("disengaged", "engaged")
    for hidden in ("number_of_teeth", "rotational_backlash", "torsional_stiffness",
                   "torsional_damping", "tooth_tooth_friction_coefficient",
                   "initial_ring_hub_offset_angle"):
        model = dt.Model("m")
        model.add("c", "DogClutch", **{hidden: 1.0})
        with pytest.raises(dt.ParameterError, match=f"'{hidden}'.*dynamic_with_backlash"):
            model.flatten()
    model = dt.Model("m")
    model.add("c", "DogClutch", maximum_transmitted_torque=5.0, **DYNAMIC)
    with pytest.raises(dt.ParameterError, match="maximum_transmitted_torque.*friction_clutch"):
        model.flatten()


def test_maximum_engagement_velocity_accepts_infinity_and_numbers():
    cls = block_class("DogClutch")
    for value in ("inf", "Inf rad/s", math.inf, {"value": "inf", "unit": "rad/s"}):
        assert cls("c", maximum_engagement_velocity=value).values[
            "maximum_engagement_velocity"] == math.inf
    assert cls("c", maximum_engagement_velocity="60 rpm").values[
        "maximum_engagement_velocity"] == pytest.approx(2 * math.pi)
    with pytest.raises(dt.ParameterError, match="greater than zero, got -inf|must be greater"):
        cls("c", maximum_engagement_velocity=-1.0)


# ---- validation rules ---------------------------------------------------------------------
DOG_POSITIVE = ["maximum_transmitted_torque", "clutch_teeth_mean_radius", "rotational_backlash",
                "torsional_stiffness", "torsional_damping", "tooth_height",
                "ring_hub_clearance_when_disengaged", "ring_stop_stiffness",
                "shift_linkage_viscous_friction_coefficient", "tooth_tooth_friction_coefficient",
                "maximum_engagement_velocity", "tooth_overlap_to_engage"]


@pytest.mark.parametrize("name", DOG_POSITIVE)
def test_dog_positive_rules(name):
    cls = block_class("DogClutch")
    with pytest.raises(dt.ParameterError,
                       match=rf"DogClutch block 'c', parameter '{name}': .* must be greater than "
                             r"zero, got 0"):
        cls("c", **{name: 0.0})


def test_dog_other_single_value_rules():
    cls = block_class("DogClutch")
    with pytest.raises(dt.ParameterError, match=r"'ring_stop_damping'.*greater than or equal to "
                                                r"zero, got -1"):
        cls("c", ring_stop_damping=-1.0)
    with pytest.raises(dt.ParameterError, match=r"'number_of_teeth'.*greater than or equal to 1"
                                                r", got 0.5"):
        cls("c", number_of_teeth=0.5)


def finalize(block, **values):
    model = dt.Model("m")
    model.add("c", block, **values)
    model.flatten()


@pytest.mark.parametrize("values, parameter, text", [
    (dict(tooth_overlap_to_engage=10), "tooth_overlap_to_engage",
     r"smaller than the tooth height \(10 mm\), got 10 mm"),
    (dict(clutch_initial_state="engaged", initial_shift_linkage_position=6),
     "initial_shift_linkage_position", r"greater than .* \(6 mm\) when the clutch starts engaged"
                                       ", got 6 mm"),
    (dict(initial_shift_linkage_position=7), "initial_shift_linkage_position",
     r"smaller than .* \(6 mm\) when the clutch starts disengaged, got 7 mm"),
    (dict(linkage_travel_direction="negative_shift_linkage_displacement_engages_clutch",
          clutch_initial_state="engaged", initial_shift_linkage_position=7),
     "initial_shift_linkage_position", r"minus the position must be greater .*, got 7 mm"),
    (dict(number_of_teeth=2.5, **DYNAMIC), "number_of_teeth", "whole number, got 2.5"),
    (dict(number_of_teeth=36, rotational_backlash=10, **DYNAMIC), "rotational_backlash",
     r"smaller than the tooth pitch .* \(10 deg\), got 10 deg"),
    (dict(initial_ring_hub_offset_angle=31, **DYNAMIC), "initial_ring_hub_offset_angle",
     r"within \+-30 deg \(180 deg / number_of_teeth\) when the clutch starts disengaged, got 31"),
    (dict(initial_ring_hub_offset_angle=6, clutch_initial_state="engaged",
          initial_shift_linkage_position=12, **DYNAMIC), "initial_ring_hub_offset_angle",
     r"within \+-5 deg \(half the rotational backlash\) when the clutch starts engaged, got 6"),
])
def test_dog_cross_parameter_rules(values, parameter, text):
    with pytest.raises(dt.ParameterError, match=rf"DogClutch block 'c', parameter "
                                                rf"'{parameter}': .*{text}"):
        finalize("DogClutch", **values)


SYNC_POSITIVE = ["clutch_teeth_mean_radius", "maximum_engagement_speed",
                 "maximum_transmitted_torque", "rotational_backlash", "torsional_stiffness",
                 "torsional_damping", "tooth_tooth_friction_coefficient",
                 "contact_surface_maximum_diameter", "contact_surface_minimum_diameter",
                 "cone_half_angle", "kinetic_friction_coefficient", "static_friction_coefficient",
                 "velocity_tolerance", "peak_force", "notch_width", "friction_velocity_threshold",
                 "ring_hub_clearance_when_dog_clutch_disengaged", "tooth_overlap_to_engage",
                 "tooth_height", "ring_hub_clearance_when_cone_clutch_disengaged",
                 "dog_clutch_ring_stop_stiffness", "cone_clutch_ring_stop_stiffness",
                 "dog_clutch_ring_stop_damping", "cone_clutch_ring_stop_damping"]
SYNC_NONNEGATIVE = ["threshold_force", "detent_viscous_friction_coefficient",
                    "friction_to_peak_force_ratio", "shift_linkages_viscous_friction_coefficient"]


@pytest.mark.parametrize("block", ["Synchronizer", "DoubleSidedSynchronizer"])
def test_synchronizer_single_value_rules(block):
    cls = block_class(block)
    for name in SYNC_POSITIVE:
        with pytest.raises(dt.ParameterError,
                           match=rf"{block} block 'c', parameter '{name}': .*(greater than zero|"
                                 r"greater than zero and at most 90 deg), got 0"):
            cls("c", **{name: 0.0})
    for name in SYNC_NONNEGATIVE:
        with pytest.raises(dt.ParameterError,
                           match=rf"'{name}': .*greater than or equal to zero, got -1"):
            cls("c", **{name: -1.0})
    with pytest.raises(dt.ParameterError, match=r"'cone_half_angle': .*at most 90 deg, got 91"):
        cls("c", cone_half_angle=91)
    with pytest.raises(dt.ParameterError, match=r"'number_of_teeth': .*greater than or equal "
                                                r"to 1, got 0"):
        cls("c", number_of_teeth=0)


SYNC_CROSS = [
    (dict(ring_hub_clearance_when_dog_clutch_disengaged=3),
     "ring_hub_clearance_when_dog_clutch_disengaged", r"greater than .* \(3 mm\), got 3 mm"),
    (dict(tooth_overlap_to_engage=12), "tooth_overlap_to_engage",
     r"smaller than the tooth height \(10 mm\), got 12 mm"),
    (dict(contact_surface_minimum_diameter=150), "contact_surface_minimum_diameter",
     r"smaller than the contact surface maximum diameter \(150 mm\), got 150 mm"),
    (dict(static_friction_coefficient=0.3), "static_friction_coefficient",
     r"greater than the kinetic friction coefficient \(0.3\), got 0.3"),
    (dict(number_of_teeth=36, torque_transmission_model="dynamic_with_backlash"),
     "rotational_backlash", r"smaller than the tooth pitch"),
    (dict(initial_dog_clutch_ring_hub_offset_angle=-31,
          torque_transmission_model="dynamic_with_backlash"),
     "initial_dog_clutch_ring_hub_offset_angle", r"within \+-30 deg .*, got -31 deg"),
]


@pytest.mark.parametrize("block", ["Synchronizer", "DoubleSidedSynchronizer"])
@pytest.mark.parametrize("values, parameter, text", SYNC_CROSS)
def test_synchronizer_cross_parameter_rules(block, values, parameter, text):
    with pytest.raises(dt.ParameterError,
                       match=rf"{block} block 'c', parameter '{parameter}': .*{text}"):
        finalize(block, **values)


@pytest.mark.parametrize("block, values, parameter, text", [
    ("Synchronizer", dict(initial_state="both_clutches_locked",
                          dog_clutch_initial_shift_linkage_position=8,
                          cone_clutch_initial_shift_linkage_position=3.5),
     "dog_clutch_initial_shift_linkage_position", r"greater than .* \(8 mm\) when the dog clutch "
                                                  r"starts locked, got 8 mm"),
    ("Synchronizer", dict(dog_clutch_initial_shift_linkage_position=8),
     "dog_clutch_initial_shift_linkage_position", r"smaller than .* \(8 mm\) when the dog clutch "
                                                  r"starts unlocked, got 8 mm"),
    ("Synchronizer", dict(initial_state="cone_clutch_locked",
                          cone_clutch_initial_shift_linkage_position=3),
     "cone_clutch_initial_shift_linkage_position", r"greater than .* \(3 mm\) when the cone "
                                                   r"clutch starts locked, got 3 mm"),
    ("Synchronizer", dict(cone_clutch_initial_shift_linkage_position=3.5),
     "cone_clutch_initial_shift_linkage_position", r"smaller than .* \(3 mm\) when the cone "
                                                   r"clutch starts unlocked, got 3.5 mm"),
    ("Synchronizer", dict(initial_state="cone_clutch_locked",
                          linkage_travel_direction="negative_shift_linkage_displacement_engages_"
                                                   "clutch",
                          cone_clutch_initial_shift_linkage_position=3.5),
     "cone_clutch_initial_shift_linkage_position", r"minus the position must be greater"),
    ("DoubleSidedSynchronizer", dict(initial_state="cone_clutch_a_locked",
                                     cone_clutch_initial_shift_linkage_position=3.5),
     "cone_clutch_initial_shift_linkage_position", r"minus the position must be greater"),
    ("DoubleSidedSynchronizer", dict(initial_state="cone_clutch_b_and_dog_clutch_b_locked",
                                     cone_clutch_initial_shift_linkage_position=3.5,
                                     dog_clutch_initial_shift_linkage_position=-9),
     "dog_clutch_initial_shift_linkage_position", r"greater than .*, got -9 mm"),
    ("DoubleSidedSynchronizer", dict(dog_clutch_initial_shift_linkage_position=-8.5),
     "dog_clutch_initial_shift_linkage_position", r"position magnitude must be smaller"),
    ("DoubleSidedSynchronizer", dict(cone_clutch_initial_shift_linkage_position=-3.5),
     "cone_clutch_initial_shift_linkage_position", r"position magnitude must be smaller"),
])
def test_synchronizer_initial_position_rules(block, values, parameter, text):
    with pytest.raises(dt.ParameterError,
                       match=rf"{block} block 'c', parameter '{parameter}': .*{text}"):
        finalize(block, **values)
