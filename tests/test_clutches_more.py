"""Cone Clutch, Loaded-Contact Rotational / Translational Friction, Unidirectional Clutch and
Torsional Spring-Damper: their torque formulas at operating points (measured in simulations),
static limits and break-away, their rules and defaults, with both solvers."""

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline, PchipInterpolator

import drivetrain as dt

VARIABLE = dict(solver="variable")
FIXED = dict(solver="fixed", fixed_step=1e-3, local_solver="trapezoidal")
SOLVERS = {"variable": VARIABLE, "fixed": FIXED}
both_solvers = pytest.mark.parametrize("solver", list(SOLVERS))
TIGHT = dict(relative_tolerance=1e-9, absolute_tolerance=1e-12)


def changes(result, block="c", kind="state"):
    return [e.change for e in result.events if e.block == block and e.change.startswith(kind)]


def step_of(solver):
    return FIXED["fixed_step"] if solver == "fixed" else 1e-6


def cone_radius(d_o=0.150, d_i=0.100, alpha=math.radians(12.0)):
    return (d_o ** 3 - d_i ** 3) / (3.0 * math.sin(alpha) * (d_o ** 2 - d_i ** 2))


def annular_radius(d_o, d_i):
    r_o, r_i = d_o / 2, d_i / 2
    return 2.0 / 3.0 * (r_o ** 3 - r_i ** 3) / (r_o ** 2 - r_i ** 2)


# ---- models -------------------------------------------------------------------------------
def slipping(block, normal=500.0, w0=200.0, translational=False, **values):
    """B driven at the constant velocity w0 by a velocity source, F grounded: the contact
    slips throughout at w = -w0 (F lags), so t (f) = +tau_K + drag * w0 (passed on to F)."""
    model = dt.Model("slip")
    if translational:
        model.add("src", "IdealTranslationalVelocitySource")
        model.add("g", "MechanicalTranslationalReference")
        model.add("speed", "Constant", value=w0, unit="m/s")
        ground = "g.V"
    else:
        model.add("src", "IdealAngularVelocitySource")
        model.add("g", "MechanicalRotationalReference")
        model.add("speed", "Constant", value=w0, unit="rad/s")
        ground = "g.W"
    if block != "ConeClutch":
        values.setdefault("initial_state", "unlocked")
    model.add("c", block, **values)
    model.add("n", "Constant", value=normal, unit="N")
    model.connect("speed.out", "src.S")
    model.connect("src.R", "c.B")
    model.connect("src.C", "c.F", ground)
    model.connect("n.out", "c.N")
    return model


def ramp_hold(block, slope, normal=500.0, translational=False, **values):
    """A body on B, held by the locked contact against ground on F, pushed by a ramp
    torque (force) slope * t: it holds until slope * t reaches the static limit."""
    model = dt.Model("hold")
    if translational:
        model.add("J", "Mass", mass=0.1)
        model.add("src", "IdealForceSource")
        model.add("g", "MechanicalTranslationalReference")
        body, ground, unit = "J.M", "g.V", "N"
    else:
        model.add("J", "Inertia", inertia=0.1)
        model.add("src", "IdealTorqueSource")
        model.add("g", "MechanicalRotationalReference")
        body, ground, unit = "J.I", "g.W", "N*m"
    model.add("T", "Ramp", slope=slope, unit=unit)
    model.add("c", block, initial_state="locked", **values)
    model.add("n", "Constant", value=normal, unit="N")
    model.connect("T.out", "src.S")
    model.connect("src.R", body, "c.B")
    model.connect("src.C", ground, "c.F")
    model.connect("n.out", "c.N")
    return model


def two_inertias(block, normal, J1=1.0, J2=2.0, w1=10.0, w2=0.0, **values):
    model = dt.Model("sync")
    model.add("J1", "Inertia", inertia=J1, initial_velocity=w1)
    model.add("J2", "Inertia", inertia=J2, initial_velocity=w2)
    model.add("c", block, **values)
    model.add("n", "Constant", value=normal, unit="N")
    model.connect("J1.I", "c.B")
    model.connect("J2.I", "c.F")
    model.connect("n.out", "c.N")
    return model


# ---- Cone Clutch --------------------------------------------------------------------------
@both_solvers
def test_cone_kinetic_torque_uses_the_cone_radius(solver):
    result = slipping("ConeClutch").simulate(stop_time=0.01, **SOLVERS[solver])
    expected = 0.3 * 500.0 * cone_radius()
    assert expected == pytest.approx(45.6924762750, rel=1e-9)
    assert np.all(result["c.w"] < 0) and np.all(result["c.mode"] == -1)
    assert np.allclose(result["c.t"], expected, rtol=1e-9)
    assert np.allclose(result["c.power_dissipated"], expected * 200.0, rtol=1e-6)
    assert changes(result) == ["state initial unlocked -> reverse"]


def test_cone_geometry_and_a_flat_cone_is_a_disk():
    values = dict(contact_surface_maximum_diameter="200 mm", contact_surface_minimum_diameter=80,
                  cone_half_angle="30 deg")
    result = slipping("ConeClutch", normal=300.0, **values).simulate(stop_time=0.01)
    expected = 0.3 * 300.0 * cone_radius(0.2, 0.08, math.radians(30))
    assert result["c.t"][-1] == pytest.approx(expected, rel=1e-9)
    flat = slipping("ConeClutch", normal=300.0, cone_half_angle=90).simulate(stop_time=0.01)
    assert flat["c.t"][-1] == pytest.approx(0.3 * 300.0 * annular_radius(0.15, 0.10), rel=1e-9)


TABLE_SPEEDS = [0.0, 50.0, 150.0, 300.0]
TABLE_VALUES = [0.32, 0.3, 0.25, 0.24]


def table_truth(method, slip):
    if method == "linear":
        return float(np.interp(slip, TABLE_SPEEDS, TABLE_VALUES))
    if method == "cubic":
        return float(PchipInterpolator(TABLE_SPEEDS, TABLE_VALUES)(slip))
    return float(CubicSpline(TABLE_SPEEDS, TABLE_VALUES, bc_type="not-a-knot")(slip))


@both_solvers
@pytest.mark.parametrize("method", ["linear", "cubic", "spline"])
def test_cone_table_coefficient_off_grid(method, solver):
    result = slipping("ConeClutch", w0=120.0,
                      friction_model="table_lookup_kinetic_friction_coefficient",
                      kinetic_friction_coefficient_relative_velocity_vector=TABLE_SPEEDS,
                      kinetic_friction_coefficient_vector=TABLE_VALUES,
                      friction_coefficient_interpolation_method=method,
                      static_friction_coefficient=0.4).simulate(stop_time=0.01,
                                                                **SOLVERS[solver])
    mu = table_truth(method, 120.0)
    assert result["c.t"][0] == pytest.approx(mu * 500.0 * cone_radius(), rel=1e-9)


@pytest.mark.parametrize("extrapolation, mu", [
    ("from_last_2_points", 0.24 + (0.24 - 0.25) / 150.0 * 100.0),
    ("from_last_point", 0.24)])
def test_cone_table_extrapolation(extrapolation, mu):
    result = slipping("ConeClutch", w0=400.0,
                      friction_model="table_lookup_kinetic_friction_coefficient",
                      kinetic_friction_coefficient_relative_velocity_vector=TABLE_SPEEDS,
                      kinetic_friction_coefficient_vector=TABLE_VALUES,
                      friction_coefficient_extrapolation_method=extrapolation,
                      static_friction_coefficient=0.4).simulate(stop_time=0.01)
    assert result["c.t"][0] == pytest.approx(mu * 500.0 * cone_radius(), rel=1e-9)


@both_solvers
@pytest.mark.parametrize("normal", [0.5, 0.0, -50.0])
def test_cone_below_the_threshold_force_there_is_no_torque(normal, solver):
    result = slipping("ConeClutch", normal=normal).simulate(stop_time=0.01, **SOLVERS[solver])
    assert np.all(result["c.t"] == 0.0) and np.all(result["c.power_dissipated"] == 0.0)
    assert np.all(result["c.mode"][1:] == -1)   # unengaged, M follows the slip's sign
    # just above the threshold the whole force acts (not the excess over the threshold)
    above = slipping("ConeClutch", normal=1.5).simulate(stop_time=0.01, **SOLVERS[solver])
    assert above["c.t"][-1] == pytest.approx(0.3 * 1.5 * cone_radius(), rel=1e-9)


@both_solvers
def test_cone_locks_at_the_predicted_time_and_holds(solver):
    model = two_inertias("ConeClutch", normal=200.0)
    result = model.simulate(stop_time=1.5, **SOLVERS[solver])
    tau_k = 0.3 * 200.0 * cone_radius()
    rate = tau_k * (1 / 1.0 + 1 / 2.0)          # the slip w_F - w_B rises from -10
    lock = 10.0 / rate
    assert changes(result) == ["state initial unlocked -> reverse", "state reverse -> locked"]
    lock_time = [e.time for e in result.events if e.change == "state reverse -> locked"][0]
    assert lock_time == pytest.approx(lock, abs=1e-4 + step_of(solver))
    slipping_rows = result.time < lock - 0.01
    assert np.allclose(result["c.t"][slipping_rows], tau_k, rtol=1e-9)
    after = result.time > lock + 0.01
    assert np.allclose(result["J1.w"][after], 10.0 / 3.0, rtol=1e-6)
    assert np.allclose(result["J2.w"][after], 10.0 / 3.0, rtol=1e-6)
    assert np.all(result["c.mode"][after] == 0)


@both_solvers
def test_cone_static_limit_breaks_away_at_the_formula(solver):
    result = ramp_hold("ConeClutch", slope=100.0, normal=400.0).simulate(
        stop_time=0.6, **SOLVERS[solver])
    static = 0.35 * 400.0 * cone_radius()
    assert changes(result) == ["state locked -> reverse"]
    t_break = result.events[0].time
    assert t_break == pytest.approx(static / 100.0, abs=1e-6 + step_of(solver))
    before = result.time < t_break - 2e-3
    assert np.allclose(result["c.t"][before], 100.0 * result.time[before], atol=1e-6)
    assert np.all(result["c.w"][before] == pytest.approx(0.0, abs=1e-9))
    after = result.time > t_break + 2e-3
    assert np.allclose(result["c.t"][after], 0.3 * 400.0 * cone_radius(), rtol=1e-9)


@pytest.mark.parametrize("values, text", [
    (dict(static_friction_coefficient=0.3), "static_friction_coefficient.*must be larger than "
                                            "the kinetic friction coefficient"),
    (dict(friction_model="table_lookup_kinetic_friction_coefficient",
          static_friction_coefficient=0.28), "larger than the kinetic friction coefficient "
                                             r"\(kinetic_friction_coefficient_vector = 0.29\)"),
    (dict(contact_surface_minimum_diameter=150), "contact_surface_minimum_diameter.*must be "
                                                 "smaller than the contact surface maximum"),
    (dict(contact_surface_maximum_diameter=0), "must be greater than zero"),
    (dict(cone_half_angle=0), "must be greater than zero and at most 90 deg"),
    (dict(cone_half_angle="95 deg"), "must be greater than zero and at most 90 deg"),
    (dict(kinetic_friction_coefficient=0), "Kinetic friction coefficient must be greater than"),
    (dict(velocity_tolerance=0), "velocity_tolerance"),
    (dict(threshold_force=-1), "threshold_force.*greater than or equal to zero"),
    (dict(friction_model="table_lookup_kinetic_friction_coefficient",
          kinetic_friction_coefficient_vector=[0.3, 0.2]), "same length"),
    (dict(friction_model="table_lookup_kinetic_friction_coefficient",
          kinetic_friction_coefficient_relative_velocity_vector=[0, 1],
          kinetic_friction_coefficient_vector=[0.3, 0.2],
          friction_coefficient_interpolation_method="spline"), "at least 3 points"),
    (dict(friction_model="table_lookup_kinetic_friction_coefficient",
          kinetic_friction_coefficient_relative_velocity_vector=[0, 2, 1, 3],
          kinetic_friction_coefficient_vector=[0.3, 0.2, 0.2, 0.2]), "strictly increasing"),
    (dict(kinetic_friction_coefficient_vector=[0.3, 0.2]), "hidden by the current options"),
    (dict(friction_model="table_lookup_kinetic_friction_coefficient",
          kinetic_friction_coefficient=0.2), "hidden by the current options"),
    (dict(initial_state="closed"), "not an option"),
])
def test_cone_validation_rules(values, text):
    with pytest.raises(dt.ParameterError, match=text):
        slipping("ConeClutch", **values).check()


def test_cone_defaults_follow_the_reference():
    clutch = dt.Model("m").add("c", "ConeClutch")
    assert clutch.values == {
        "contact_surface_maximum_diameter": pytest.approx(0.150),
        "contact_surface_minimum_diameter": pytest.approx(0.100),
        "cone_half_angle": pytest.approx(math.radians(12)),
        "friction_model": "fixed_kinetic_friction_coefficient",
        "kinetic_friction_coefficient": 0.3,
        "kinetic_friction_coefficient_relative_velocity_vector":
            (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 1.0, 2.0, 5.0, 10.0, 100.0, 1000.0),
        "kinetic_friction_coefficient_vector":
            (0.29, 0.28, 0.26, 0.22, 0.21, 0.2, 0.2, 0.19, 0.19, 0.19, 0.19, 0.19),
        "friction_coefficient_interpolation_method": "linear",
        "friction_coefficient_extrapolation_method": "from_last_2_points",
        "static_friction_coefficient": 0.35, "velocity_tolerance": 1e-3,
        "threshold_force": 1.0, "initial_state": "unlocked"}
    assert not clutch.visible("friction_coefficient_interpolation_method")
    assert [p.name for p in type(clutch).ports] == ["B", "F", "N"]


# ---- Loaded-Contact Rotational Friction ---------------------------------------------------
@both_solvers
def test_loaded_contact_rotational_effective_radius_and_drag(solver):
    model = slipping("LoadedContactRotationalFriction", viscous_drag_torque_coefficient=0.01)
    result = model.simulate(stop_time=0.01, **SOLVERS[solver])
    expected = 0.3 * 500.0 * 0.130 + 0.01 * 200.0
    assert np.allclose(result["c.t"], expected, rtol=1e-9)
    assert np.all(result["c.mode"] == -1)
    assert np.allclose(result["c.power_dissipated"], expected * 200.0, rtol=1e-6)


def test_loaded_contact_rotational_annular_region():
    result = slipping("LoadedContactRotationalFriction", normal=80.0,
                      force_action_region="define_annular_region",
                      friction_disk_outside_diameter="0.2 m",
                      friction_disk_inside_diameter=60).simulate(stop_time=0.01)
    assert result["c.t"][-1] == pytest.approx(0.3 * 80.0 * annular_radius(0.2, 0.06), rel=1e-9)


@pytest.mark.parametrize("method", ["linear", "cubic", "spline"])
def test_loaded_contact_rotational_table_off_grid(method):
    result = slipping("LoadedContactRotationalFriction", w0=75.0,
                      friction_model="table_lookup_kinetic_friction_coefficient",
                      kinetic_friction_coefficient_relative_velocity_vector=TABLE_SPEEDS,
                      kinetic_friction_coefficient_vector=TABLE_VALUES,
                      interpolation_method=method,
                      static_friction_coefficient=0.4).simulate(stop_time=0.01)
    assert result["c.t"][0] == pytest.approx(table_truth(method, 75.0) * 500.0 * 0.130,
                                             rel=1e-9)


def test_loaded_contact_rotational_default_table():
    """The default table at off-grid slips 0.25 and 3 rad/s (and beyond it, 2000 rad/s)."""
    speeds = (0, 0.1, 0.2, 0.3, 0.4, 0.5, 1, 2, 5, 10, 100, 1000)
    values = (0.29, 0.28, 0.26, 0.22, 0.21, 0.2, 0.2, 0.19, 0.19, 0.19, 0.19, 0.19)
    for slip in (0.25, 3.0, 2000.0):
        result = slipping("LoadedContactRotationalFriction", w0=slip,
                          friction_model="table_lookup_kinetic_friction_coefficient").simulate(
            stop_time=1e-3)
        mu = np.interp(slip, speeds, values)
        assert result["c.t"][0] == pytest.approx(mu * 500.0 * 0.130, rel=1e-9)


def test_loaded_contact_rotational_threshold():
    result = slipping("LoadedContactRotationalFriction", normal=0.9).simulate(stop_time=0.01)
    assert np.all(result["c.t"] == 0.0)
    above = slipping("LoadedContactRotationalFriction", normal=1.1).simulate(stop_time=0.01)
    assert above["c.t"][-1] == pytest.approx(0.3 * 1.1 * 0.130, rel=1e-9)


def held_torque(block, torque, normal, translational=False, **values):
    """A constant torque (force) on a body held by a contact that starts locked (the default)."""
    model = dt.Model("held")
    if translational:
        model.add("J", "Mass", mass=2.0)
        model.add("src", "IdealForceSource")
        model.add("g", "MechanicalTranslationalReference")
        body, ground, unit = "J.M", "g.V", "N"
    else:
        model.add("J", "Inertia", inertia=2.0)
        model.add("src", "IdealTorqueSource")
        model.add("g", "MechanicalRotationalReference")
        body, ground, unit = "J.I", "g.W", "N*m"
    model.add("T", "Constant", value=torque, unit=unit)
    model.add("c", block, **values)
    model.add("n", "Constant", value=normal, unit="N")
    model.connect("T.out", "src.S")
    model.connect("src.R", body, "c.B")
    model.connect("src.C", ground, "c.F")
    model.connect("n.out", "c.N")
    return model


@both_solvers
def test_loaded_contact_rotational_holds_below_and_slips_above_the_static_limit(solver):
    static = 0.35 * 100.0 * 0.130           # 4.55 N*m
    held = held_torque("LoadedContactRotationalFriction", 4.4, 100.0).simulate(
        stop_time=1.0, **SOLVERS[solver])
    assert held.events == []
    assert np.allclose(held["J.w"], 0.0, atol=1e-9) and np.all(held["c.mode"] == 0)
    assert np.allclose(held["c.t"], 4.4, rtol=1e-9)
    slips = held_torque("LoadedContactRotationalFriction", 4.7, 100.0).simulate(
        stop_time=1.0, **SOLVERS[solver])
    assert changes(slips) == ["state locked -> reverse"] and slips.events[0].time == 0.0
    kinetic = 0.3 * 100.0 * 0.130
    assert np.allclose(slips["c.t"][1:], kinetic, rtol=1e-9)
    # J accelerates with (4.7 - tau_K) / J
    assert slips["J.w"][-1] == pytest.approx((4.7 - kinetic) / 2.0 * 1.0, rel=1e-6)
    assert static > 4.4


@both_solvers
def test_loaded_contact_rotational_breaks_away_at_the_formula(solver):
    result = ramp_hold("LoadedContactRotationalFriction", slope=50.0, normal=300.0,
                       force_action_region="define_annular_region").simulate(
        stop_time=0.5, **SOLVERS[solver])
    static = 0.35 * 300.0 * annular_radius(0.15, 0.10)
    assert changes(result) == ["state locked -> reverse"]
    assert result.events[0].time == pytest.approx(static / 50.0, abs=1e-6 + step_of(solver))


@pytest.mark.parametrize("values, text", [
    (dict(static_friction_coefficient=0.25), "must be larger than the kinetic"),
    (dict(force_action_region="define_annular_region", friction_disk_inside_diameter=150),
     "friction_disk_inside_diameter.*must be less than the friction disk outside diameter"),
    (dict(effective_torque_radius=0), "Effective torque radius must be greater than zero"),
    (dict(force_action_region="define_annular_region", friction_disk_outside_diameter=0),
     "greater than zero"),
    (dict(effective_torque_radius=100, force_action_region="define_annular_region"),
     "hidden by the current options; it is used only when force_action_region: "
     "define_effective_radius"),
    (dict(friction_disk_inside_diameter=50), "hidden by the current options"),
    (dict(interpolation_method="cubic"), "hidden by the current options"),
    (dict(friction_coefficient_interpolation_method="cubic"),
     "unknown parameter.*did you mean 'interpolation_method'"),
    (dict(friction_model="table_lookup_kinetic_friction_coefficient",
          kinetic_friction_coefficient_vector=[0.3, 0.2, 0.2]), "same length"),
    (dict(friction_model="table_lookup_kinetic_friction_coefficient",
          kinetic_friction_coefficient_relative_velocity_vector=[0, 1],
          kinetic_friction_coefficient_vector=[0.3, 0.2], interpolation_method="cubic"),
     "at least 3 points"),
    (dict(friction_model="table_lookup_kinetic_friction_coefficient",
          kinetic_friction_coefficient_relative_velocity_vector=[0, 1],
          kinetic_friction_coefficient_vector=[0.3, -0.2]), "must be greater than zero"),
    (dict(viscous_drag_torque_coefficient=-1), "greater than or equal to zero"),
    (dict(velocity_tolerance=-1e-3), "velocity_tolerance"),
    (dict(threshold_force=-1), "threshold_force"),
])
def test_loaded_contact_rotational_validation_rules(values, text):
    with pytest.raises(dt.ParameterError, match=text):
        slipping("LoadedContactRotationalFriction", **values).check()


def test_loaded_contact_rotational_defaults_follow_the_reference():
    block = dt.Model("m").add("c", "LoadedContactRotationalFriction")
    v = block.values
    assert v["force_action_region"] == "define_effective_radius"
    assert v["effective_torque_radius"] == pytest.approx(0.130)
    assert v["friction_disk_outside_diameter"] == pytest.approx(0.150)
    assert v["friction_disk_inside_diameter"] == pytest.approx(0.100)
    assert v["friction_model"] == "fixed_kinetic_friction_coefficient"
    assert v["kinetic_friction_coefficient"] == 0.3
    assert v["kinetic_friction_coefficient_relative_velocity_vector"] == (
        0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 1.0, 2.0, 5.0, 10.0, 100.0, 1000.0)
    assert len(v["kinetic_friction_coefficient_vector"]) == 12
    assert v["interpolation_method"] == "linear"
    assert v["extrapolation_method"] == "from_last_2_points"
    assert v["static_friction_coefficient"] == 0.35 and v["velocity_tolerance"] == 1e-3
    assert v["threshold_force"] == 1.0 and v["viscous_drag_torque_coefficient"] == 0.0
    assert v["initial_state"] == "locked"
    assert type(block).library == "brakes"
    assert [p.name for p in type(block).ports] == ["B", "F", "N"]


# ---- Loaded-Contact Translational Friction ------------------------------------------------
@both_solvers
def test_loaded_contact_translational_kinetic_force_and_drag(solver):
    model = slipping("LoadedContactTranslationalFriction", normal=200.0, w0=3.0,
                     translational=True, viscous_drag_force_coefficient=5.0)
    result = model.simulate(stop_time=0.01, **SOLVERS[solver])
    expected = 0.3 * 200.0 + 5.0 * 3.0
    assert np.all(result["c.v"] < 0) and np.all(result["c.mode"] == -1)
    assert np.allclose(result["c.f"], expected, rtol=1e-9)
    assert np.allclose(result["c.power_dissipated"], expected * 3.0, rtol=1e-6)


@pytest.mark.parametrize("method, slip", [("linear", 0.35), ("cubic", 0.75), ("spline", 3.3)])
def test_loaded_contact_translational_default_table_off_grid(method, slip):
    speeds = (0, 0.1, 0.2, 0.3, 0.4, 0.5, 1, 2, 5)
    values = (0.29, 0.28, 0.26, 0.22, 0.21, 0.2, 0.19, 0.19, 0.19)
    result = slipping("LoadedContactTranslationalFriction", normal=200.0, w0=slip,
                      translational=True,
                      friction_model="table_lookup_kinetic_friction_coefficient",
                      interpolation_method=method).simulate(stop_time=1e-3)
    truth = {"linear": lambda s: np.interp(s, speeds, values),
             "cubic": PchipInterpolator(speeds, values),
             "spline": CubicSpline(speeds, values, bc_type="not-a-knot")}[method]
    assert result["c.f"][0] == pytest.approx(float(truth(slip)) * 200.0, rel=1e-9)


def test_loaded_contact_translational_threshold():
    result = slipping("LoadedContactTranslationalFriction", normal=0.5, w0=1.0,
                      translational=True).simulate(stop_time=0.01)
    assert np.all(result["c.f"] == 0.0)


@both_solvers
def test_loaded_contact_translational_holds_and_breaks_away(solver):
    held = held_torque("LoadedContactTranslationalFriction", 60.0, 200.0,
                       translational=True).simulate(stop_time=0.5, **SOLVERS[solver])
    assert held.events == [] and np.allclose(held["J.v"], 0.0, atol=1e-9)
    assert np.allclose(held["c.f"], 60.0, rtol=1e-9)
    result = ramp_hold("LoadedContactTranslationalFriction", slope=400.0, normal=200.0,
                       translational=True).simulate(stop_time=0.3, **SOLVERS[solver])
    static = 0.35 * 200.0
    assert changes(result) == ["state locked -> reverse"]
    assert result.events[0].time == pytest.approx(static / 400.0, abs=1e-6 + step_of(solver))
    after = result.time > result.events[0].time + 2e-3
    assert np.allclose(result["c.f"][after], 0.3 * 200.0, rtol=1e-9)


@pytest.mark.parametrize("values, text", [
    (dict(static_friction_coefficient=0.3), "must be larger than the kinetic"),
    (dict(friction_model="table_lookup_kinetic_friction_coefficient",
          kinetic_friction_coefficient_vector=[0.3, 0.2]), "same length"),
    (dict(velocity_tolerance=0), "Velocity tolerance must be greater than zero"),
    (dict(viscous_drag_force_coefficient=-2), "greater than or equal to zero"),
    (dict(effective_torque_radius=0.1), "unknown parameter"),
    (dict(extrapolation_method="from_last_point"), "hidden by the current options"),
])
def test_loaded_contact_translational_validation_rules(values, text):
    with pytest.raises(dt.ParameterError, match=text):
        slipping("LoadedContactTranslationalFriction", translational=True, **values).check()


def test_loaded_contact_translational_defaults_follow_the_reference():
    block = dt.Model("m").add("c", "LoadedContactTranslationalFriction")
    v = block.values
    assert v["friction_model"] == "fixed_kinetic_friction_coefficient"
    assert v["kinetic_friction_coefficient"] == 0.3
    assert v["kinetic_friction_coefficient_relative_velocity_vector"] == (
        0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 1.0, 2.0, 5.0)
    assert v["kinetic_friction_coefficient_vector"] == (
        0.29, 0.28, 0.26, 0.22, 0.21, 0.2, 0.19, 0.19, 0.19)
    assert v["interpolation_method"] == "linear"
    assert v["extrapolation_method"] == "from_last_2_points"
    assert v["static_friction_coefficient"] == 0.35 and v["velocity_tolerance"] == 1e-3
    assert v["threshold_force"] == 1.0 and v["viscous_drag_force_coefficient"] == 0.0
    assert v["initial_state"] == "locked"
    assert type(block).declaration("velocity_tolerance").unit == "m/s"
    assert type(block).declaration(
        "kinetic_friction_coefficient_relative_velocity_vector").unit == "m/s"
    assert [p.domain.name if p.domain else "signal" for p in type(block).ports] == [
        "translational", "translational", "signal"]


# ---- Unidirectional Clutch ----------------------------------------------------------------
def ratchet(direction=None, amplitude=4.0, w_hub=None, w_ring=None, **values):
    """A sine torque on the hub inertia; the ring inertia is driven through the clutch.
    Initial velocities given are set (musts), the others are guesses of 0."""
    model = dt.Model("ratchet")
    model.add("hub", "Inertia", inertia=1.0,
              **({} if w_hub is None else dict(initial_velocity=w_hub)))
    model.add("ring", "Inertia", inertia=1.0,
              **({} if w_ring is None else dict(initial_velocity=w_ring)))
    if direction:
        values["transmission_direction"] = direction
    model.add("c", "UnidirectionalClutch", **values)
    model.add("src", "IdealTorqueSource")
    model.add("g", "MechanicalRotationalReference")
    model.add("T", "Sine", amplitude=amplitude, frequency=1.0, unit="N*m")
    model.connect("T.out", "src.S")
    model.connect("src.R", "hub.I", "c.H")
    model.connect("src.C", "g.W")
    model.connect("ring.I", "c.R")
    return model


@both_solvers
def test_unidirectional_positive_direction_is_a_ratchet(solver):
    result = ratchet().simulate(stop_time=1.5, **SOLVERS[solver])
    time = result.time
    drive = (time > 0) & (time < 0.49)    # positive hub torque: the hub drives the ring
    assert np.allclose(result["ring.w"][drive], result["hub.w"][drive], atol=1e-6)
    assert np.all(result["c.mode"][drive] == 0)
    # locked, the clutch passes half the source torque to the equal ring inertia
    assert np.allclose(result["c.t"][drive], 2.0 * np.sin(2 * np.pi * time[drive]), atol=1e-4)
    coast = (time > 0.52) & (time < 1.0)  # the hub is braked: the ring free-wheels ahead
    assert np.all(result["c.w"][coast] < 0) and np.all(result["c.mode"][coast] == 1)
    assert np.allclose(result["c.t"][coast], 0.0, atol=1e-12)
    assert np.all(result["c.w"] <= 1e-6)
    ring_speed = 4.0 / (2 * np.pi)        # reached at t = 0.5: integral of 2 sin over a half
    assert result["ring.w"][-1] == pytest.approx(ring_speed, rel=1e-4)
    # the hub comes back up to the ring at t = 1 + 0.5 ... it locks again at w = 0
    assert changes(result)[0] == "state initial unlocked -> locked"
    assert "state locked -> forward" in changes(result)
    assert np.allclose(result["c.power_dissipated"], 0.0, atol=1e-12)


@both_solvers
def test_unidirectional_negative_direction_mirrors(solver):
    result = ratchet(direction="from_hub_to_ring_for_negative_rotation",
                     amplitude=-4.0).simulate(stop_time=1.0, **SOLVERS[solver])
    time = result.time
    drive = (time > 0) & (time < 0.49)   # negative hub torque: transmitted (w stays 0)
    assert np.allclose(result["ring.w"][drive], result["hub.w"][drive], atol=1e-6)
    assert np.allclose(result["c.t"][drive], -2.0 * np.sin(2 * np.pi * time[drive]), atol=1e-4)
    coast = (time > 0.52) & (time < 1.0)
    assert np.all(result["c.w"][coast] > 0) and np.allclose(result["c.t"][coast], 0.0, atol=1e-12)
    assert np.all(result["c.w"] >= -1e-6)
    # with a positive torque the negative-direction clutch free-wheels from the start
    free = ratchet(direction="from_hub_to_ring_for_negative_rotation").simulate(
        stop_time=0.4, **SOLVERS[solver])
    # (the fixed-step solver finds the release at the end of its first step)
    assert np.all(free["ring.w"] == pytest.approx(0.0, abs=1e-9 if solver == "variable" else
                                                  1e-4))
    assert np.allclose(free["c.t"], 0.0, atol=1e-12) and free["c.w"][-1] > 0


def test_unidirectional_events_and_energy():
    # tight tolerances: the lock at the start and one release, nothing else; no dissipation
    result = ratchet().simulate(stop_time=1.0, **TIGHT)
    assert changes(result) == ["state initial unlocked -> locked", "state locked -> forward"]
    assert result.events[1].time == pytest.approx(0.5, abs=1e-6)
    assert result.energy_balance()["relative_closure"] < 1e-6
    assert np.allclose(result["c.power_dissipated"], 0.0, atol=1e-12)


def test_unidirectional_initial_state():
    # the hub (3 rad/s, set) faster than the ring (0, a guess) at the start: the clutch
    # locks and the ring's velocity follows the hub's
    start = ratchet(amplitude=1.0, w_hub=3.0).simulate(stop_time=0.2)
    assert changes(start) == ["state initial unlocked -> locked"]
    assert start["ring.w"][0] == pytest.approx(3.0, rel=1e-12)
    assert np.allclose(start["hub.w"], start["ring.w"], atol=1e-9)
    # both set, hub faster: the lock cannot reset the slip without breaking a set value
    with pytest.raises(dt.InitializationError, match="initial values conflict"):
        ratchet(amplitude=0.0, w_hub=3.0, w_ring=1.0).simulate(stop_time=0.2)
    # the ring faster than the hub: free-wheeling, nothing transmitted
    free = ratchet(amplitude=0.0, w_hub=1.0, w_ring=3.0).simulate(stop_time=0.2)
    assert changes(free) == ["state initial unlocked -> forward"]
    assert free["c.w"][-1] == pytest.approx(-2.0) and np.allclose(free["c.t"], 0.0, atol=1e-12)
    # initially locked: no initial decision, it starts transmitting
    locked = ratchet(initial_state="locked").simulate(stop_time=0.3)
    assert changes(locked) == []
    assert np.allclose(locked["hub.w"], locked["ring.w"], atol=1e-9)


def test_unidirectional_rules_and_defaults():
    block = dt.Model("m").add("c", "UnidirectionalClutch")
    assert block.values == {"transmission_direction": "from_hub_to_ring_for_positive_rotation",
                            "initial_state": "unlocked"}
    assert [p.name for p in type(block).ports] == ["H", "R"]
    with pytest.raises(dt.ParameterError, match="not an option.*from_hub_to_ring_for_positive"):
        dt.Model("m").add("c", "UnidirectionalClutch", transmission_direction="positive")
    with pytest.raises(dt.ParameterError, match="unknown parameter"):
        dt.Model("m").add("c", "UnidirectionalClutch", velocity_tolerance=1e-3)


# ---- Torsional Spring-Damper --------------------------------------------------------------
def coupling(J=1.0, w0=0.0, torque=None, **values):
    """An inertia on the rod, the case grounded; optionally a torque on the rod."""
    model = dt.Model("coupling")
    model.add("J", "Inertia", inertia=J, initial_velocity=w0)
    model.add("s", "TorsionalSpringDamper", **values)
    model.add("g", "MechanicalRotationalReference")
    model.connect("J.I", "s.R")
    model.connect("s.C", "g.W")
    if torque is not None:
        model.add("src", "IdealTorqueSource")
        model.connect("src.R", "J.I")
        model.connect("src.C", "g.W")
        kind, value = torque
        if kind == "ramp":
            model.add("T", "Ramp", slope=value, unit="N*m")
        else:
            model.add("T", "Constant", value=value, unit="N*m")
        model.connect("T.out", "src.S")
    return model


@both_solvers
def test_torsional_free_oscillation_frequency_and_decay(solver):
    k, mu, J, phi0 = 100.0, 0.4, 1.0, 0.1        # omega_n = 10 rad/s, zeta = 0.02
    model = coupling(J=J, restoring_spring_stiffness=k, viscous_friction_coefficient=mu,
                     initial_deformation=f"{phi0} rad")
    result = model.simulate(stop_time=2.0, output_interval=1e-3, **SOLVERS[solver])
    wn = math.sqrt(k / J)
    zeta = mu / (2 * math.sqrt(k * J))
    wd = wn * math.sqrt(1 - zeta ** 2)
    t = result.time
    truth = phi0 * np.exp(-zeta * wn * t) * (np.cos(wd * t)
                                             + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * t))
    tolerance = 2e-5 if solver == "variable" else 2e-4
    assert np.max(np.abs(result["s.phi"] - truth)) < tolerance
    # the transmitted torque is the spring's and the damper's, on the sign of a spring's t
    # (IDA's output rows between its steps are interpolated: the equations hold to ~1e-5)
    assert np.allclose(result["s.t"], k * result["s.phi"] + mu * result["s.w"],
                       atol=1e-3 if solver == "variable" else 1e-9)
    assert np.allclose(result["s.friction_torque"], 0.0, atol=1e-3 if solver == "variable"
                       else 1e-9)
    # no friction: never locked; the mode only follows the sign of the slip, which changes
    # every half period (7 times in 2 s: the start and 6 reversals)
    assert not any(c.endswith("-> locked") for c in changes(result, "s"))
    assert len(changes(result, "s")) == 7


def test_torsional_energy_balance_with_friction_and_stops():
    # (a lock sets the slip, within the velocity tolerance, to zero: the kinetic energy
    # J w_tol^2 / 2 it removes is not booked as dissipated, 2.5e-7 J per lock here with the
    # default 1e-3 rad/s; a tolerance of 1e-5 rad/s makes that negligible)
    model = coupling(J=0.5, w0=2.0, restoring_spring_stiffness=50.0,
                     viscous_friction_coefficient=0.2, coulomb_friction_torque=1.5,
                     ratio_of_static_to_kinetic_friction=1.3, velocity_tolerance=1e-5,
                     hard_stop_model="compliant_hard_stops", upper_bound="8 deg",
                     lower_bound="-6 deg", contact_stiffness=5e3, contact_damping=2.0)
    result = model.simulate(stop_time=3.0, **TIGHT)
    assert result.energy_balance()["relative_closure"] < 1e-6
    assert len(result.events) == 10
    contact = changes(result, "s", "contact")
    assert contact[0] == "contact free -> upper contact"
    assert any(c.endswith("-> locked") for c in changes(result, "s"))
    # dissipated power: damper, stop damping, Coulomb friction while slipping
    power = result["s.power_dissipated"]
    assert np.all(power >= -1e-9)
    slipping_rows = result["s.mode"] != 0
    assert np.allclose(result["s.friction_power_dissipated"][slipping_rows],
                       1.5 * np.abs(result["s.w"][slipping_rows]), rtol=1e-9)


@both_solvers
def test_torsional_locking_friction_holds_below_the_static_torque(solver):
    # k * phi0 = 2 N*m < tau_S = 1.5 * 2 = 3 N*m: the friction holds the deformed spring
    values = dict(restoring_spring_stiffness=100.0, viscous_friction_coefficient=0.0,
                  coulomb_friction_torque=2.0, ratio_of_static_to_kinetic_friction=1.5)
    held = coupling(initial_deformation="0.02 rad", **values).simulate(
        stop_time=1.0, **SOLVERS[solver])
    assert changes(held, "s") == ["state initial unlocked -> locked"]
    assert np.allclose(held["s.phi"], 0.02, atol=1e-12)
    assert np.allclose(held["s.w"], 0.0, atol=1e-12)
    assert np.allclose(held["s.friction_torque"], 2.0, rtol=1e-9)   # holds the rod back
    assert np.allclose(held["s.t"], 0.0, atol=1e-9)
    # a torque ramp on the rod, no deformation: the friction holds until 4 t = tau_S
    # (stopped before the spring brings the slipping rod to rest again, at about 1.14 s)
    ramp = coupling(torque=("ramp", 4.0), **values).simulate(stop_time=1.1, **SOLVERS[solver])
    assert changes(ramp, "s") == ["state initial unlocked -> locked",
                                  "state locked -> forward"]
    t_break = ramp.events[-1].time
    assert t_break == pytest.approx(3.0 / 4.0, abs=1e-6 + step_of(solver))
    before = (ramp.time > 0) & (ramp.time < t_break - 2e-3)
    assert np.allclose(ramp["s.friction_torque"][before], -4.0 * ramp.time[before], atol=1e-6)
    after = ramp.time > t_break + 2e-3
    assert np.allclose(ramp["s.friction_torque"][after], -2.0,
                       rtol=1e-5 if solver == "variable" else 1e-9)


@both_solvers
def test_torsional_coulomb_decay_sticks_where_the_static_torque_holds(solver):
    """Free oscillation with Coulomb friction only: each half cycle (pi / omega) the
    amplitude falls by 2 tau_K / k, 0.21 -> -0.17 -> 0.13 -> -0.09 -> 0.05 -> -0.01, and at
    -0.01 rad the spring's 1 N*m is below tau_S = 3 N*m: it sticks there."""
    model = coupling(restoring_spring_stiffness=100.0, viscous_friction_coefficient=0.0,
                     coulomb_friction_torque=2.0, ratio_of_static_to_kinetic_friction=1.5,
                     initial_deformation="0.21 rad")
    result = model.simulate(stop_time=2.5, **SOLVERS[solver])
    locks = [e.time for e in result.events if e.block == "s" and e.change.endswith("-> locked")]
    assert len(locks) == 6      # the start and five reversals, each checked for break-away
    # (each reversal comes early by the time the slip takes to cross the band; the
    # fixed-step solver finds each at the end of a step)
    assert locks[-1] == pytest.approx(5 * math.pi / 10.0, abs=2e-3 + 5 * step_of(solver))
    final = result.time > locks[-1] + 1e-3
    assert np.allclose(result["s.phi"][final], -0.01, atol=1e-5 if solver == "variable" else 1e-4)
    assert np.all(result["s.mode"][final] == 0)
    for reversal, amplitude in zip(locks[1:], (-0.17, 0.13, -0.09, 0.05)):
        row = np.argmin(np.abs(result.time - reversal))
        assert result["s.phi"][row] == pytest.approx(amplitude, abs=2e-4)


@both_solvers
def test_torsional_compliant_hard_stop(solver):
    # a constant 30 N*m on the rod against k = 100: the free equilibrium 0.3 rad is past the
    # 10 deg upper bound; in contact: k phi + k_HS (phi - bound) = 30
    k, k_hs, bound = 100.0, 1e4, math.radians(10)
    model = coupling(torque=("constant", 30.0), restoring_spring_stiffness=k,
                     viscous_friction_coefficient=20.0, hard_stop_model="compliant_hard_stops",
                     contact_stiffness=k_hs, contact_damping=50.0)
    result = model.simulate(stop_time=3.0, **SOLVERS[solver])
    assert changes(result, "s", "contact")[0] == "contact free -> upper contact"
    settled = (30.0 + k_hs * bound) / (k + k_hs)
    assert result["s.phi"][-1] == pytest.approx(settled, abs=1e-6)
    assert result["s.t"][-1] == pytest.approx(30.0, rel=1e-5)
    assert result["s.contact"][-1] == 1


def test_torsional_starts_in_contact_beyond_a_bound():
    model = coupling(J=0.01, restoring_spring_stiffness=100.0, viscous_friction_coefficient=0.5,
                     hard_stop_model="compliant_hard_stops", contact_stiffness=1e4,
                     contact_damping=1.0, initial_deformation="12 deg")
    result = model.simulate(stop_time=0.3, **TIGHT)
    assert result["s.contact"][0] == 1
    assert result["s.t"][0] == pytest.approx(100.0 * math.radians(12) + 1e4 * math.radians(2),
                                             rel=1e-9)
    assert changes(result, "s", "contact")[:2] == ["contact upper contact -> free",
                                                   "contact free -> lower contact"]
    assert result.energy_balance()["relative_closure"] < 1e-6


@pytest.mark.parametrize("values, text", [
    (dict(restoring_spring_stiffness=0), "Restoring spring stiffness must be greater than zero"),
    (dict(viscous_friction_coefficient=-1), "greater than or equal to zero"),
    (dict(coulomb_friction_torque=-1), "Coulomb friction torque must be greater than or equal"),
    (dict(ratio_of_static_to_kinetic_friction=1.0), "must be greater than 1"),
    (dict(velocity_tolerance=0), "Velocity tolerance must be greater than zero"),
    (dict(hard_stop_model="compliant_hard_stops", upper_bound=-12),
     r"upper_bound.*must be greater than the lower bound \(-10 deg\), got -12 deg"),
    (dict(hard_stop_model="compliant_hard_stops", contact_stiffness=0), "greater than zero"),
    (dict(hard_stop_model="compliant_hard_stops", contact_damping=0), "greater than zero"),
    (dict(upper_bound=5), "hidden by the current options; it is used only when "
                          "hard_stop_model: compliant_hard_stops"),
    (dict(contact_damping=5), "hidden by the current options"),
    (dict(hard_stop_model="hard"), "not an option"),
])
def test_torsional_validation_rules(values, text):
    with pytest.raises(dt.ParameterError, match=text):
        coupling(**values).check()


def test_torsional_defaults_follow_the_reference():
    block = dt.Model("m").add("s", "TorsionalSpringDamper")
    v = block.values
    assert v["restoring_spring_stiffness"] == 1000.0 and v["viscous_friction_coefficient"] == 10
    assert v["coulomb_friction_torque"] == 0.0
    assert v["ratio_of_static_to_kinetic_friction"] == 1.1 and v["velocity_tolerance"] == 1e-3
    assert v["hard_stop_model"] == "no_hard_stops"
    assert v["upper_bound"] == pytest.approx(math.radians(10))
    assert v["lower_bound"] == pytest.approx(math.radians(-10))
    assert v["contact_stiffness"] == 1e6 and v["contact_damping"] == 10.0
    assert v["initial_deformation"] == 0.0
    assert type(block).declaration("initial_deformation").unit == "deg"
    assert type(block).library == "couplings"
    assert [p.name for p in type(block).ports] == ["R", "C"]
