"""Disk Friction Clutch: its torque formulas at operating points, its rules, and the published
three-clutch reference model."""

import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

import drivetrain as dt

SHARED = pathlib.Path(__file__).resolve().parents[1].parent / "shared"


def slipping_clutch(pressure=2e5, w0=200.0, **values):
    """A big free inertia on B spinning against a ground on F: the clutch slips all the time."""
    model = dt.Model("disk")
    model.add("J", "Inertia", inertia=1e6, initial_velocity=w0)
    model.add("g", "MechanicalRotationalReference")
    model.add("c", "DiskFrictionClutch", **values)
    model.add("p", "Constant", value=pressure, unit="Pa")
    model.connect("J.I", "c.B")
    model.connect("c.F", "g.W")
    model.connect("p.out", "c.P")
    return model


def contact_torque(mu, pressure, radius, surfaces=4, area=0.001, derating=1.0, threshold=100.0):
    return mu * derating * surfaces * radius * max(pressure - threshold, 0.0) * area


def test_kinetic_torque_with_the_effective_radius():
    result = slipping_clutch().simulate(stop_time=0.01)
    expected = contact_torque(0.3, 2e5, 0.130)
    # the slip w_F - w_B is negative (F at rest, B forward): the friction passes +tau to F
    assert np.all(result["c.w"] < 0)
    assert np.allclose(result["c.t"], expected, rtol=1e-9)
    assert np.all(result["c.mode"] == -1)
    assert np.allclose(result["c.power_dissipated"], expected * 200.0, rtol=1e-6)


def test_kinetic_torque_with_the_annular_region_derating_and_drag():
    values = dict(force_action_region="define_annular_region",
                  friction_disk_outside_diameter="200 mm", friction_disk_inside_diameter=120,
                  number_of_friction_surfaces=2, engagement_piston_area="20 cm^2",
                  de_rating_factor=0.9, viscous_drag_torque_coefficient=0.01)
    result = slipping_clutch(**values).simulate(stop_time=0.01)
    r_o, r_i = 0.1, 0.06
    r_eff = 2 / 3 * (r_o ** 3 - r_i ** 3) / (r_o ** 2 - r_i ** 2)
    expected = contact_torque(0.3, 2e5, r_eff, surfaces=2, area=0.002, derating=0.9) \
        + 0.01 * 200.0
    assert np.allclose(result["c.t"], expected, rtol=1e-6)


def test_table_kinetic_coefficient_is_interpolated_at_the_slip():
    speeds = [0.0, 50.0, 150.0, 300.0]
    coefficients = [0.35, 0.3, 0.25, 0.24]
    for method in ("linear", "cubic"):
        result = slipping_clutch(
            w0=120.0, friction_model="table_lookup_kinetic_friction_coefficient",
            kinetic_friction_coefficient_relative_velocity_vector=speeds,
            kinetic_friction_coefficient_vector=coefficients,
            friction_coefficient_interpolation_method=method,
            static_friction_coefficient=0.4).simulate(stop_time=0.01)
        mu = (np.interp(120.0, speeds, coefficients) if method == "linear"
              else float(PchipInterpolator(speeds, coefficients)(120.0)))
        assert result["c.t"][0] == pytest.approx(contact_torque(mu, 2e5, 0.130), rel=1e-9)


def test_below_the_threshold_pressure_there_is_no_friction():
    result = slipping_clutch(pressure=90.0).simulate(stop_time=0.01)
    assert np.all(result["c.t"] == 0.0)
    assert np.all(result["c.power_dissipated"] == 0.0)


def test_static_limit_holds_and_breaks_away_at_the_formula():
    """A locked clutch holding a ramp torque against ground lets go at tau_S."""
    model = dt.Model("hold")
    model.add("J", "Inertia", inertia=0.1)
    model.add("src", "IdealTorqueSource")
    model.add("g", "MechanicalRotationalReference")
    model.add("T", "Ramp", slope=100.0, unit="N*m")
    model.add("c", "DiskFrictionClutch", initial_state="locked")
    model.add("p", "Constant", value=1e5, unit="Pa")
    model.connect("T.out", "src.S")
    model.connect("src.R", "J.I", "c.B")
    model.connect("src.C", "g.W", "c.F")
    model.connect("p.out", "c.P")
    result = model.simulate(stop_time=1.0)
    static = contact_torque(0.35, 1e5, 0.130)
    # the clutch holds J by passing the source torque on to the ground (t > 0); above tau_S
    # the base runs ahead, so the slip w_F - w_B turns negative: reverse
    events = [e for e in result.events if e.block == "c"]
    assert [e.change for e in events] == ["state locked -> reverse"]
    assert events[0].time == pytest.approx(static / 100.0, abs=1e-6)
    before = result.time < events[0].time - 1e-3
    assert np.allclose(result["c.t"][before], 100.0 * result.time[before], atol=1e-6)
    after = result.time > events[0].time + 1e-3
    assert np.allclose(result["c.t"][after], contact_torque(0.3, 1e5, 0.130), rtol=1e-9)


@pytest.mark.parametrize("values, text", [
    (dict(static_friction_coefficient=0.3), "larger than the kinetic"),
    (dict(de_rating_factor=1.5), "de_rating_factor"),
    (dict(number_of_friction_surfaces=0), "greater than zero"),
    (dict(force_action_region="define_annular_region", friction_disk_outside_diameter=90),
     "greater than the inside diameter"),
    (dict(effective_torque_radius=100, force_action_region="define_annular_region"),
     "hidden by the current options"),
    (dict(friction_model="table_lookup_kinetic_friction_coefficient",
          kinetic_friction_coefficient_vector=[0.3, 0.2]), "same length"),
])
def test_validation_rules(values, text):
    with pytest.raises(dt.ParameterError, match=text):
        slipping_clutch(**values).check()


def test_defaults_follow_the_reference():
    clutch = dt.Model("m").add("c", "DiskFrictionClutch")
    v = clutch.values
    assert v["force_action_region"] == "define_effective_radius"
    assert v["effective_torque_radius"] == pytest.approx(0.130)
    assert v["friction_disk_outside_diameter"] == pytest.approx(0.150)
    assert v["friction_disk_inside_diameter"] == pytest.approx(0.100)
    assert v["number_of_friction_surfaces"] == 4 and v["engagement_piston_area"] == 0.001
    assert v["kinetic_friction_coefficient"] == 0.3
    assert v["static_friction_coefficient"] == 0.35 and v["de_rating_factor"] == 1
    assert v["clutch_velocity_tolerance"] == 1e-3
    assert v["engagement_threshold_pressure"] == 100 and v["viscous_drag_torque_coefficient"] == 0
    assert v["initial_state"] == "unlocked"
    assert clutch.visible("number_of_friction_surfaces")
    clutch.set("force_action_region", "define_annular_region")
    assert clutch.visible("number_of_friction_surfaces") and clutch.visible("engagement_piston_area")
    assert not clutch.visible("effective_torque_radius")


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_coupled_clutches_reference(tmp_path, solver, both_paths):
    if not (SHARED / "reference" / "CoupledClutches.yaml").exists():
        pytest.skip("reference cases not present")
    model = dt.load(SHARED / "reference" / "CoupledClutches.yaml")
    overrides = {} if solver == "variable" else dict(solver="fixed", fixed_step=1e-4,
                                                      local_solver="trapezoidal",
                                                      output_interval=5e-4)
    result = model.simulate(**overrides)
    path = result.to_csv(tmp_path / "cc.csv")
    check = subprocess.run([sys.executable, str(SHARED / "tools" / "compare_reference.py"),
                            str(SHARED / "reference" / "CoupledClutches.compare.json"), str(path)],
                           capture_output=True, text=True)
    assert check.returncode == 0, check.stdout
    locks = [e for e in result.events if e.change.endswith("-> locked")]
    assert len(locks) == 4
    assert math.isclose(locks[0].time, 0.7096, abs_tol=2e-3)
