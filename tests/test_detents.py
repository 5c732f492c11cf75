"""Translational and Rotational Detent: force (torque) profiles against independent truths
(the reference's stated properties of the bump, interpolants from scipy, the ball-notch
geometry solved by brute force), friction terms, a mass pushed over / held by a detent,
energy balance on both solvers, defaults and validation rules."""

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline, PchipInterpolator
from scipy.optimize import brentq

import drivetrain as dt
from drivetrain.library import catalog

DEG = math.pi / 180.0
RPM = 2.0 * math.pi / 60.0
TIGHT = dict(relative_tolerance=1e-9, absolute_tolerance=1e-12)
NO_FRICTION = dict(viscous_friction_coefficient=0.0, friction_to_peak_force_ratio=0.0)
NO_ROT_FRICTION = dict(viscous_friction_coefficient=0.0, friction_to_peak_torque_ratio=0.0)


def bump(s):
    """The bump of the peak/width parameterisation in expanded form, zero for |s| >= 1."""
    s = np.clip(s, -1.0, 1.0)
    return 80 / 27 * s - 32 / 9 * s ** 3 - 16 / 9 * s ** 5 + 64 / 27 * s ** 7


# ---- Translational Detent ------------------------------------------------------------------

def translational_sweep(v=0.01, stop_time=3.0, start="-15 mm", solver="fixed", **values):
    """The slider R driven at the constant velocity v relative to the grounded case C.

    Profiles are read from the fixed-step solver by default: with a prescribed motion the
    variable-step solver takes long steps and reports the algebraic force between them by
    interpolation, not by the block's equation (its runs here limit the step)."""
    model = dt.Model("sweep")
    model.add("src", "IdealTranslationalVelocitySource")
    model.add("vel", "Constant", value=v, unit="m/s")
    model.add("g", "MechanicalTranslationalReference")
    model.add("d", "TranslationalDetent", initial_relative_position=start, **values)
    model.connect("vel.out", "src.S")
    model.connect("src.R", "d.R")
    model.connect("src.C", "d.C", "g.V")
    settings = dict(TIGHT, max_step=1e-3) if solver == "variable" else dict(fixed_step=1e-2)
    return model.simulate(stop_time=stop_time, output_interval=1e-2, solver=solver, **settings)


def assert_potential(result, force, x_name="d.x", scale=None, tolerance=1e-6):
    """The change of the stored energy is the integral of the (frictionless) force along the
    path: checked against a fine trapezoidal integration of ``force``."""
    x = result[x_name]
    fine = np.linspace(x[0], x[-1], 200001)
    work = np.concatenate(([0.0], np.cumsum(0.5 * (force(fine[1:]) + force(fine[:-1]))
                                            * np.diff(fine))))
    stored = result.energy_balance()["stored"]
    scale = scale or max(np.max(np.abs(work)), 1e-12)
    assert np.max(np.abs(stored - np.interp(x, fine, work))) < tolerance * scale


def translational_mass(v0=0.0, push=0.0, mass=0.1, **values):
    """A mass on R (the slider), the case grounded, pushed by a constant force."""
    model = dt.Model("mass_over_detent")
    model.add("m", "Mass", mass=mass, initial_velocity=v0)
    model.add("d", "TranslationalDetent", **values)
    model.add("F", "IdealForceSource")
    model.add("push", "Constant", value=push, unit="N")
    model.add("g", "MechanicalTranslationalReference")
    model.connect("m.M", "d.R", "F.R")
    model.connect("d.C", "F.C", "g.V")
    model.connect("push.out", "F.S")
    return model


def test_translational_declarations_and_defaults():
    module, folder = catalog.entries()["TranslationalDetent"]
    assert folder == "brakes" and module.endswith(".translational_detent")
    cls = catalog.load("TranslationalDetent")
    assert [p.name for p in cls.ports] == ["R", "C"]
    expected = {
        "parameterization": ("by_peak_force_and_notch_width",
                             ("by_peak_force_and_notch_width", "by_lookup_table", "by_geometry")),
        "peak_force": (10.0, "N"), "notch_width": (30.0, "mm"),
        "force_vector": ((0, 0, -8.365, -5.87, 5.87, 8.365, 0, 0), "N"),
        "relative_displacement_vector": ((-15, -12.3, -7.6, -1.1, 1.1, 7.6, 12.3, 15), "mm"),
        "interpolation_method": ("linear", ("linear", "cubic", "spline")),
        "extrapolation_method": ("from_last_2_points", ("from_last_2_points", "from_last_point")),
        "ball_diameter": (12.0, "mm"), "notch_angle": (120.0, "deg"), "notch_depth": (4.5, "mm"),
        "preload_force": (15.0, "N"), "spring_stiffness": (3000.0, "N/m"),
        "shear_reversal_region": (0.1, "mm"), "initial_relative_position": (0.0, "mm"),
        "viscous_friction_coefficient": (0.1, "N/(m/s)"),
        "friction_to_peak_force_ratio": (0.01, "1"),
        "friction_velocity_threshold": (0.05, "m/s"),
    }
    assert [d.name for d in cls.parameters] == list(expected)
    for name, (default, unit) in expected.items():
        declaration = cls.declaration(name)
        if declaration.is_choice:
            assert (declaration.default, declaration.options) == (default, unit)
        else:
            assert declaration.unit == unit
            assert np.allclose(declaration.default, default, rtol=0, atol=0)
    block = cls("d")
    assert block.values["notch_width"] == pytest.approx(0.030)
    assert block.values["notch_angle"] == pytest.approx(120 * DEG)
    assert block.values["relative_displacement_vector"][0] == pytest.approx(-0.015)
    # the geometric parameters appear only with their parameterisation
    assert cls.declaration("ball_diameter").visible == {"parameterization": "by_geometry"}
    assert cls.declaration("force_vector").visible == {"parameterization": "by_lookup_table"}
    assert cls.declaration("peak_force").visible == {
        "parameterization": "by_peak_force_and_notch_width"}
    assert not cls.declaration("initial_relative_position").visible


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_peak_force_profile_has_the_properties_the_reference_states(solver):
    width, peak = 0.030, 10.0
    result = translational_sweep(solver=solver, **NO_FRICTION)
    x, f = result["d.x"], result["d.f"]
    assert x[0] == pytest.approx(-0.015) and x[-1] == pytest.approx(0.015)
    assert np.allclose(x, -0.015 + 0.01 * result.time, atol=1e-9)
    assert np.allclose(f, peak * bump(x / (width / 2)), atol=1e-9 * peak)
    # peaks of +-F_peak halfway between the centre and the edges, zero at centre and edges
    fine = np.linspace(-0.015, 0.015, 30001)
    curve = peak * bump(fine / 0.015)
    assert fine[np.argmax(curve)] == pytest.approx(0.0075, abs=2e-6)
    assert fine[np.argmin(curve)] == pytest.approx(-0.0075, abs=2e-6)
    assert np.max(curve) == pytest.approx(peak, rel=1e-12)
    # continuous force and force derivative at the edges: slope tends to zero there
    # (the secant slope from the edge vanishes with the distance from it)
    for eps in (1e-2, 1e-3, 1e-4):
        assert 0 < bump(1 - eps) / eps < 30 * eps and 0 > bump(-1 + eps) / eps > -30 * eps
    # the stored energy is the potential of the force (no friction here)
    assert_potential(result, lambda z: peak * bump(z / 0.015))


def test_detent_friction_terms_outside_the_notch():
    """Outside the notch only the viscous and the regularised kinetic friction act."""
    for v in (0.002, 0.02, 0.2):
        result = translational_sweep(v=v, stop_time=0.01, start="100 mm",
                                     viscous_friction_coefficient=2.0)
        kinetic = 0.01 * 10.0 * math.tanh(4 * v / 0.05)
        assert np.allclose(result["d.f"], 2.0 * v + kinetic, rtol=1e-9)
        assert np.allclose(result["d.power_dissipated"], (2.0 * v + kinetic) * v, rtol=1e-9)


@pytest.mark.parametrize("method", ["linear", "cubic", "spline"])
def test_lookup_table_force_is_the_interpolant(method):
    xs = np.array([-15, -12.3, -7.6, -1.1, 1.1, 7.6, 12.3, 15]) * 1e-3
    fs = np.array([0, 0, -8.365, -5.87, 5.87, 8.365, 0, 0])
    result = translational_sweep(stop_time=3.0, parameterization="by_lookup_table",
                                 interpolation_method=method, **NO_FRICTION)
    x = result["d.x"]
    truth = {"linear": lambda z: np.interp(z, xs, fs), "cubic": PchipInterpolator(xs, fs),
             "spline": CubicSpline(xs, fs, bc_type="not-a-knot")}[method]
    assert np.allclose(result["d.f"], truth(x), atol=1e-9)
    assert_potential(result, truth)


@pytest.mark.parametrize("extrapolation", ["from_last_2_points", "from_last_point"])
def test_lookup_table_extrapolation(extrapolation):
    xs, fs = [-2.0, -1.0, 1.0, 2.0], [1.0, -3.0, 3.0, 5.0]  # mm, N
    result = translational_sweep(v=0.001, stop_time=6.0, start="-5 mm",
                                 parameterization="by_lookup_table",
                                 relative_displacement_vector=xs, force_vector=fs,
                                 extrapolation_method=extrapolation, **NO_FRICTION)
    x_mm, f = result["d.x"] * 1e3, result["d.f"]
    below, above = x_mm < -2.0, x_mm > 2.0
    if extrapolation == "from_last_2_points":
        assert np.allclose(f[below], 1.0 + (-4.0) * (x_mm[below] + 2.0), atol=1e-9)
        assert np.allclose(f[above], 5.0 + 2.0 * (x_mm[above] - 2.0), atol=1e-9)
    else:
        assert np.allclose(f[below], 1.0, atol=1e-12)
        assert np.allclose(f[above], 5.0, atol=1e-12)
    # the stored energy is the integral of the force, beyond the table too
    slopes = (-4.0, 2.0) if extrapolation == "from_last_2_points" else (0.0, 0.0)

    def truth(z):
        z = z * 1e3
        inside = np.interp(z, xs, fs)
        return np.where(z < -2, 1.0 + slopes[0] * (z + 2), np.where(z > 2, 5.0 + slopes[1] * (
            z - 2), inside))

    assert_potential(result, truth)


def ball_centre_height(x, r, half_angle, depth):
    """Highest centre of a ball of radius r under the slider profile y = max(0, b - |u| cot a),
    found by brute force over the profile (an independent check of the block's regions)."""
    opening = depth * math.tan(half_angle)
    u = np.concatenate((np.linspace(x - r, x + r, 40001), [opening, -opening]))
    u = u[np.abs(u - x) <= r]
    profile = np.maximum(0.0, depth - np.abs(u) / math.tan(half_angle))
    return float(np.min(profile - np.sqrt(np.maximum(r * r - (u - x) ** 2, 0.0))))


def geometric_force(x, r=0.006, angle=120 * DEG, depth=0.0045, preload=15.0, k=3000.0):
    h = 1e-7
    seated = ball_centre_height(0.0, r, angle / 2, depth)

    def energy(z):
        c = seated - ball_centre_height(z, r, angle / 2, depth)
        return preload * c + 0.5 * k * c * c

    return (energy(x + h) - energy(x - h)) / (2 * h)


@pytest.mark.parametrize("geometry", [
    {},                                                          # ball reaches the faces
    {"notch_depth": 1.0, "ball_diameter": 12.0},                 # ball rests on the corners
    {"notch_angle": 90.0, "preload_force": 0.0, "spring_stiffness": 5e4},
])
def test_geometric_force_matches_the_ball_and_notch_geometry(geometry):
    values = dict(parameterization="by_geometry", **geometry, **NO_FRICTION)
    result = translational_sweep(v=0.01, stop_time=3.0, **values)
    r = geometry.get("ball_diameter", 12.0) / 2 * 1e-3
    angle = geometry.get("notch_angle", 120.0) * DEG
    depth = geometry.get("notch_depth", 4.5) * 1e-3
    preload = geometry.get("preload_force", 15.0)
    k = geometry.get("spring_stiffness", 3000.0)
    x, f = result["d.x"], result["d.f"]
    opening = depth * math.tan(angle / 2)
    # off the reversal region and off the corner of the notch (where the brute-force
    # difference quotient straddles the kink)
    smooth = (np.abs(x) > 0.06e-3) & (np.abs(np.abs(x) - opening) > 1e-6)
    picks = np.flatnonzero(smooth)[::3]
    truth = np.array([geometric_force(x[i], r, angle, depth, preload, k) for i in picks])
    assert np.allclose(f[picks], truth, atol=1e-5 * max(1.0, np.max(np.abs(truth))))
    # region 1: no force outside the notch opening
    assert np.all(np.abs(f[np.abs(x) > opening + 1e-9]) < 1e-12)
    # the stored energy is the spring's: F0 c + k c^2/2 (its change from outside the notch)
    seated = ball_centre_height(0.0, r, angle / 2, depth)
    picks = np.flatnonzero(np.abs(x) > 0.06e-3)[::5]  # off the reversal region
    c = np.array([seated - ball_centre_height(z, r, angle / 2, depth) for z in x[picks]])
    energy = preload * c + 0.5 * k * c * c
    far = preload * (seated + r) + 0.5 * k * (seated + r) ** 2  # x[0] is outside the notch
    stored = result.energy_balance()["stored"][picks]
    assert np.allclose(stored, energy - far, atol=1e-6 * far)


def test_geometric_force_regions_of_the_default_detent():
    """Face region: f = (F0 + k |x| cot a) cot a; peak at the face/corner transition;
    the force turns linearly across the shear reversal region."""
    result = translational_sweep(v=0.001, stop_time=10.0, start="-5 mm",
                                 parameterization="by_geometry", **NO_FRICTION)
    x, f = result["d.x"], result["d.f"]
    cot = 1 / math.tan(60 * DEG)
    face = (np.abs(x) > 0.06e-3) & (np.abs(x) < 4.7e-3)
    assert np.allclose(f[face], np.sign(x[face]) * (15 + 3000 * np.abs(x[face]) * cot) * cot,
                       rtol=1e-9)
    x1 = 4.5e-3 * math.tan(60 * DEG) - 6e-3 * math.cos(60 * DEG)  # 4.794 mm
    fine = translational_sweep(v=0.001, stop_time=0.6, start=f"{(x1 - 3e-4) * 1e3} mm",
                               parameterization="by_geometry", **NO_FRICTION)
    i = np.argmax(fine["d.f"])
    assert fine["d.x"][i] == pytest.approx(x1, abs=2e-5)
    assert fine["d.f"][i] == pytest.approx((15 + 3000 * x1 * cot) * cot, rel=1e-6)
    # across the 0.1 mm reversal region, from -F0 cot a to +F0 cot a, linear in x
    inner = translational_sweep(v=0.001, stop_time=0.1, start="-0.05 mm",
                                parameterization="by_geometry", **NO_FRICTION)
    xi, fi = inner["d.x"], inner["d.f"]
    edge = (15 + 3000 * 0.05e-3 * cot) * cot
    assert fi[0] == pytest.approx(-edge, rel=1e-9) and fi[-1] == pytest.approx(edge, rel=1e-9)
    # (linear to within the change of the spring force across the region, 0.3 %)
    assert np.allclose(fi, edge * xi / 0.05e-3, rtol=0, atol=4e-3 * edge)
    assert np.all(np.diff(fi) > 0)


def test_geometric_friction_follows_the_normal_force():
    """By geometry the kinetic friction is ratio * the spring force N = F0 + k c."""
    base = translational_sweep(v=0.2, stop_time=0.05, start="-3 mm",
                               parameterization="by_geometry", viscous_friction_coefficient=0.0,
                               friction_to_peak_force_ratio=0.0)
    rubbing = translational_sweep(v=0.2, stop_time=0.05, start="-3 mm",
                                  parameterization="by_geometry",
                                  viscous_friction_coefficient=0.0,
                                  friction_to_peak_force_ratio=0.05)
    seated = ball_centre_height(0.0, 0.006, 60 * DEG, 0.0045)
    normal = np.array([15 + 3000 * (seated - ball_centre_height(z, 0.006, 60 * DEG, 0.0045))
                       for z in base["d.x"]])
    assert np.ptp(normal) > 8.0  # across face, corner and flat
    assert np.allclose(rubbing["d.f"] - base["d.f"], 0.05 * normal * math.tanh(4 * 0.2 / 0.05),
                       rtol=1e-7)


def test_mass_pushed_below_the_peak_force_settles_where_the_detent_balances_it():
    push = 6.0
    result = translational_mass(push=push, viscous_friction_coefficient=5.0).simulate(
        stop_time=3.0, **TIGHT)
    root = brentq(lambda x: 10.0 * bump(x / 0.015) - push, 0.0, 0.0075)
    assert result["d.x"][-1] == pytest.approx(root, abs=1e-7)
    assert abs(result["m.v"][-1]) < 1e-6
    # the kinetic friction is regularised: it does not hold any force at rest
    assert result["d.f"][-1] == pytest.approx(push, rel=1e-6)


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_mass_pushed_above_the_peak_force_goes_over_the_detent(solver):
    """From rest at the centre, a 12 N push (> 10 N peak) carries the mass over the detent;
    beyond it, the mass has the work of the push minus the detent's barrier and its losses."""
    settings = dict(TIGHT) if solver == "variable" else dict(fixed_step=2e-4)
    result = translational_mass(push=12.0).simulate(stop_time=0.25, solver=solver, **settings)
    x, v = result["d.x"], result["m.v"]
    assert x[-1] > 0.015
    balance = result.energy_balance()
    assert balance["relative_closure"] < (1e-6 if solver == "variable" else 1e-3)
    # beyond the notch: 1/2 m v^2 = F x - barrier - heat
    barrier = 16 / 27 * 10.0 * 0.015
    beyond = x > 0.016
    kinetic = 0.5 * 0.1 * v[beyond] ** 2
    heat = balance["dissipated"][beyond]
    assert np.allclose(kinetic, 12.0 * x[beyond] - barrier - heat,
                       rtol=1e-5 if solver == "variable" else 1e-2)


def test_frictionless_mass_is_trapped_or_escapes_by_its_energy():
    barrier = 16 / 27 * 10.0 * 0.015  # J: the potential at the notch edge
    mass = 0.1
    trapped = translational_mass(v0=0.9 * math.sqrt(2 * barrier / mass), mass=mass,
                                 **NO_FRICTION).simulate(stop_time=1.0, **TIGHT)
    x = trapped["d.x"]
    assert np.max(np.abs(x)) < 0.015
    # turning point: the potential equals the initial kinetic energy
    energy = 0.5 * mass * (0.9 ** 2) * 2 * barrier / mass

    def potential(z):
        s = np.linspace(0.0, z, 4001)
        return np.trapezoid(10.0 * bump(s / 0.015), s)

    turning = brentq(lambda z: potential(z) - energy, 0.0, 0.015)
    assert np.max(x) == pytest.approx(turning, rel=1e-4)
    escape = translational_mass(v0=1.1 * math.sqrt(2 * barrier / mass), mass=mass,
                                **NO_FRICTION).simulate(stop_time=1.0, **TIGHT)
    assert escape["d.x"][-1] > 0.015
    # beyond the notch the potential is the barrier: 1/2 m v^2 = 1/2 m v0^2 - barrier
    assert escape["m.v"][-1] == pytest.approx(math.sqrt(1.1 ** 2 - 1) * math.sqrt(
        2 * barrier / mass), rel=1e-7)


def test_a_mass_coasting_towards_the_notch_is_not_stepped_over():
    """A frictionless mass coasting from far away falls into the notch (the potential is
    lowest inside), crosses it and leaves with its speed back.  The variable-step solver,
    on long steps of uniform motion, must not step over the notch (events at its edges)."""
    mass, v0 = 0.1, 1.0
    result = translational_mass(v0=v0, mass=mass, initial_relative_position="-0.5 m",
                                **NO_FRICTION).simulate(stop_time=1.0, output_interval=1e-4,
                                                        **TIGHT)
    x, v = result["d.x"], result["m.v"]
    inside = np.abs(x) < 0.015
    assert np.count_nonzero(inside) > 10
    # inside, 1/2 m v^2 = 1/2 m v0^2 + (barrier - potential): fastest at the centre
    barrier = 16 / 27 * 10.0 * 0.015
    assert np.max(v) == pytest.approx(math.sqrt(v0 ** 2 + 2 * barrier / mass), rel=1e-5)
    # the speed comes back to the states' tolerance (1e-9) times the passage's few hundred steps
    assert v[-1] == pytest.approx(v0, rel=1e-7) and x[-1] > 0.015


@pytest.mark.parametrize("values, parameter, text", [
    (dict(parameterization="by_geometry", notch_angle=0), "notch_angle",
     "greater than 0 and less than or equal to 179 deg, got 0 deg"),
    (dict(parameterization="by_geometry", notch_angle=179.5), "notch_angle",
     "less than or equal to 179 deg, got 179.5 deg"),
    (dict(parameterization="by_geometry", notch_depth=0), "notch_depth", "greater than zero"),
    (dict(parameterization="by_geometry", ball_diameter=-1), "ball_diameter",
     "greater than zero"),
    (dict(parameterization="by_geometry", preload_force=-1), "preload_force",
     "greater than or equal to zero"),
    (dict(parameterization="by_geometry", spring_stiffness=0), "spring_stiffness",
     "greater than zero"),
    (dict(parameterization="by_geometry", shear_reversal_region=0), "shear_reversal_region",
     "greater than zero"),
    (dict(viscous_friction_coefficient=-0.1), "viscous_friction_coefficient",
     "greater than or equal to zero"),
    (dict(friction_to_peak_force_ratio=-0.01), "friction_to_peak_force_ratio",
     "greater than or equal to zero"),
    (dict(friction_velocity_threshold=0), "friction_velocity_threshold", "greater than zero"),
    (dict(notch_width=0), "notch_width", "greater than zero"),
    (dict(peak_force=0), "peak_force", "greater than zero"),
    (dict(parameterization="by_lookup_table", force_vector=[0, 1, 0]), "force_vector",
     "has 3 elements but relative_displacement_vector has 8"),
    (dict(parameterization="by_lookup_table", relative_displacement_vector=[0, 2, 1]),
     "relative_displacement_vector", "strictly increasing"),
    (dict(ball_diameter=12), "ball_diameter", "hidden by the current options"),
])
def test_translational_validation_rules(values, parameter, text):
    with pytest.raises(dt.ParameterError) as info:
        model = dt.Model("bad")
        model.add("det", "TranslationalDetent", **values)
        model.add("g", "MechanicalTranslationalReference")
        model.add("m", "Mass")
        model.connect("det.C", "g.V")
        model.connect("det.R", "m.M")
        model.check()
    message = str(info.value)
    assert "TranslationalDetent block 'det'" in message and parameter in message
    assert text in message


# ---- Rotational Detent ---------------------------------------------------------------------

def rotational_sweep(w=1.0, stop_time=1.0, start="-10 deg", solver="fixed", step=1e-3, **values):
    """The rod R driven at the constant angular velocity w relative to the grounded case C."""
    model = dt.Model("rotational_sweep")
    model.add("src", "IdealAngularVelocitySource")
    model.add("vel", "Constant", value=w, unit="rad/s")
    model.add("g", "MechanicalRotationalReference")
    model.add("d", "RotationalDetent", initial_relative_rotation=start, **values)
    model.connect("vel.out", "src.S")
    model.connect("src.R", "d.R")
    model.connect("src.C", "d.C", "g.W")
    settings = dict(TIGHT, max_step=step) if solver == "variable" else dict(fixed_step=step)
    return model.simulate(stop_time=stop_time, output_interval=step, solver=solver, **settings)


def wrapped(angle, centre, middle=0.0):
    """The angle from a detent centre, taken in the revolution around centre + middle."""
    return np.mod(angle - centre - middle + math.pi, 2 * math.pi) - math.pi + middle


def test_rotational_declarations_and_defaults():
    module, folder = catalog.entries()["RotationalDetent"]
    assert folder == "brakes" and module.endswith(".rotational_detent")
    cls = catalog.load("RotationalDetent")
    assert [p.name for p in cls.ports] == ["R", "C"]
    expected = {
        "parameterization": ("by_peak_torque_and_detent_width",
                             ("by_peak_torque_and_detent_width", "by_lookup_table")),
        "peak_torque": (0.25, "N*m"), "detent_width": (5.0, "deg"),
        "torque_vector": ((0, 0, -0.25, -0.10, 0.10, 0.25, 0, 0), "N*m"),
        "relative_rotation_vector": ((-5.0, -4.0, -3.0, -1.0, 1.0, 3.0, 4.0, 5.0), "deg"),
        "interpolation_method": ("linear", ("linear", "cubic", "spline")),
        "initial_relative_rotation": (0.0, "deg"),
        "detent_spacing": ("regularly_spaced", ("regularly_spaced", "by_angle_vector")),
        "number_of_detents": (1.0, "1"),
        "vector_of_detent_centers": ((-40.0, 0.0, 30.0, 85.0), "deg"),
        "viscous_friction_coefficient": (0.1, "N*m/(rad/s)"),
        "friction_to_peak_torque_ratio": (0.01, "1"),
        "friction_velocity_threshold": (10.0, "rpm"),
    }
    assert [d.name for d in cls.parameters] == list(expected)
    for name, (default, unit) in expected.items():
        declaration = cls.declaration(name)
        if declaration.is_choice:
            assert (declaration.default, declaration.options) == (default, unit)
        else:
            assert declaration.unit == unit
            assert np.allclose(declaration.default, default, rtol=0, atol=0)
    block = cls("d")
    assert block.values["detent_width"] == pytest.approx(5 * DEG)
    assert block.values["friction_velocity_threshold"] == pytest.approx(10 * RPM)
    assert cls.declaration("number_of_detents").visible == {"detent_spacing": "regularly_spaced"}
    assert cls.declaration("vector_of_detent_centers").visible == {
        "detent_spacing": "by_angle_vector"}


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_peak_torque_profile_of_regularly_spaced_detents(solver):
    """Three detents (2.6 rounds to 3), 20 deg wide, over more than one revolution."""
    result = rotational_sweep(w=2 * math.pi, stop_time=1.2, start="-30 deg", solver=solver,
                              number_of_detents=2.6, detent_width="20 deg", peak_torque=0.5,
                              step=1e-3, **NO_ROT_FRICTION)
    phi, t = result["d.phi"], result["d.t"]
    assert phi[-1] - phi[0] == pytest.approx(1.2 * 2 * math.pi, rel=1e-9)

    def truth(angle):
        return sum(0.5 * bump(wrapped(angle, c) / (10 * DEG)) for c in (0, TWO_THIRDS_PI,
                                                                         -TWO_THIRDS_PI))

    assert np.allclose(t, truth(phi), atol=1e-9 if solver == "fixed" else 1e-6)
    # each detent peaks at +-0.5 N*m 5 deg either side of its centre
    # (to within the sampling, 0.36 deg)
    assert np.max(t) == pytest.approx(0.5, rel=1e-3) and np.min(t) == pytest.approx(-0.5,
                                                                                    rel=1e-3)
    assert_potential(result, truth, x_name="d.phi", scale=0.5 * 10 * DEG)


TWO_THIRDS_PI = 2 * math.pi / 3


@pytest.mark.parametrize("method", ["linear", "cubic", "spline"])
def test_lookup_table_torque_at_custom_centres(method):
    angles = np.array([-5.0, -4.0, -3.0, -1.0, 1.0, 3.0, 4.0, 5.0]) * DEG
    torques = np.array([0, 0, -0.25, -0.10, 0.10, 0.25, 0, 0])
    result = rotational_sweep(w=2 * math.pi, stop_time=1.1, start="-170 deg",
                              parameterization="by_lookup_table", interpolation_method=method,
                              detent_spacing="by_angle_vector", step=1e-3, **NO_ROT_FRICTION)
    phi = result["d.phi"]
    one = {"linear": lambda z: np.interp(z, angles, torques),
           "cubic": PchipInterpolator(angles, torques),
           "spline": CubicSpline(angles, torques, bc_type="not-a-knot")}[method]

    def truth(angle):
        total = 0.0
        for centre in np.array([-40.0, 0.0, 30.0, 85.0]) * DEG:
            d = wrapped(angle, centre)
            total = total + np.where(np.abs(d) <= 5 * DEG, one(np.clip(d, -5 * DEG, 5 * DEG)),
                                     0.0)
        return total

    assert np.allclose(result["d.t"], truth(phi), atol=1e-9)
    assert np.max(result["d.t"]) > 0.239
    assert_potential(result, truth, x_name="d.phi", scale=0.25 * 10 * DEG)


def test_an_asymmetric_table_does_net_work_each_passage_and_energy_stays_continuous():
    """A table with net area A: the detent takes A per passage; the stored energy counts it."""
    angles, torques = [0.0, 10.0, 20.0], [0.0, 0.3, 0.1]  # deg, N*m, zero outside
    result = rotational_sweep(w=2 * math.pi, stop_time=2.05, start="-30 deg",
                              parameterization="by_lookup_table",
                              relative_rotation_vector=angles, torque_vector=torques,
                              number_of_detents=2, step=1e-3, **NO_ROT_FRICTION)
    phi = result["d.phi"]

    def truth(angle):
        total = 0.0
        for centre in (0.0, math.pi):
            d = wrapped(angle, centre, 10 * DEG)
            total = total + np.where((d >= 0) & (d <= 20 * DEG),
                                     np.interp(d, np.array(angles) * DEG, torques), 0.0)
        return total

    assert np.allclose(result["d.t"], truth(phi), atol=1e-9)
    # (the torque steps at the end of the table: the trapezoidal truth is good to 1e-4 there)
    assert_potential(result, truth, x_name="d.phi", scale=0.3 * 20 * DEG, tolerance=1e-4)
    area = (0.5 * 0.3 * 10 + 0.5 * (0.3 + 0.1) * 10) * DEG
    assert result.energy_balance()["stored"][-1] == pytest.approx(4 * area, rel=1e-6)


def test_rotational_friction_terms_between_detents():
    for w in (0.05, 0.5, 5.0):
        result = rotational_sweep(w=w, stop_time=0.01, start="90 deg",
                                  viscous_friction_coefficient=0.3)
        kinetic = 0.01 * 0.25 * math.tanh(4 * w / (10 * RPM))
        assert np.allclose(result["d.t"], 0.3 * w + kinetic, rtol=1e-9)
        assert np.allclose(result["d.power_dissipated"], (0.3 * w + kinetic) * w, rtol=1e-9)


def detent_flywheel(w0, **values):
    model = dt.Model("flywheel")
    model.add("J", "Inertia", inertia=1e-4, initial_velocity=w0)
    model.add("d", "RotationalDetent", **values)
    model.add("g", "MechanicalRotationalReference")
    model.connect("J.I", "d.R")
    model.connect("d.C", "g.W")
    return model


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_spinning_rod_is_braked_to_rest_by_the_detent_friction(solver):
    """A flywheel over 4 detents (30 deg wide, 0.2 N*m) goes round more than once, slows down
    by the friction and ends at rest where the detents hold no torque (a detent centre or a
    gap between detents); its kinetic energy is then heat or the detent's potential."""
    settings = (dict(TIGHT) if solver == "variable"
                else dict(fixed_step=2e-4, local_solver="trapezoidal"))
    result = detent_flywheel(60.0, number_of_detents=4, detent_width="30 deg", peak_torque=0.2,
                             viscous_friction_coefficient=1e-4,
                             friction_to_peak_torque_ratio=0.05).simulate(
        stop_time=1.5, solver=solver, **settings)
    phi, w, t = result["d.phi"], result["J.w"], result["d.t"]
    assert phi[-1] > 2 * math.pi
    assert abs(w[-1]) < 1e-6 and abs(t[-1]) < 1e-6
    balance = result.energy_balance()
    assert balance["relative_closure"] < (1e-6 if solver == "variable" else 1e-3)
    barrier = 16 / 27 * 0.2 * 15 * DEG
    held = balance["stored"][-1] + 0.5 * 1e-4 * 60.0 ** 2  # the detent's potential at the end
    assert held == pytest.approx(0.0, abs=1e-6) or held == pytest.approx(barrier, rel=1e-6)
    assert balance["dissipated"][-1] == pytest.approx(0.5 * 1e-4 * 60.0 ** 2 - held, rel=1e-3)


def test_frictionless_rod_passes_the_detents_with_its_speed_back():
    result = detent_flywheel(40.0, number_of_detents=3, detent_width="40 deg", peak_torque=0.2,
                             **NO_ROT_FRICTION).simulate(stop_time=0.5, output_interval=1e-4,
                                                         **TIGHT)
    w, phi = result["J.w"], result["d.phi"]
    barrier_free = wrapped(phi, 0.0) % TWO_THIRDS_PI
    between = (barrier_free > 25 * DEG) & (barrier_free < 95 * DEG)  # outside every detent
    # it starts at a detent centre: between detents the potential is the barrier,
    # 1/2 J w^2 = 1/2 J w0^2 - barrier, and it is back to w0 at every centre
    barrier = 16 / 27 * 0.2 * 20 * DEG
    assert np.any(between)
    assert np.allclose(w[between], math.sqrt(40.0 ** 2 - 2 * barrier / 1e-4), rtol=1e-6)
    assert np.max(w) == pytest.approx(40.0, rel=1e-6)
    assert phi[-1] > 2 * math.pi
    # every detent on the way is felt (none is stepped over between stretches of uniform
    # motion): the speed is back to w0 at each centre passed, 6 of them after the start
    centre = np.abs(wrapped(phi, 0.0) - TWO_THIRDS_PI * np.round(wrapped(phi, 0.0)
                                                                  / TWO_THIRDS_PI)) < 0.5 * DEG
    passages = np.unique(np.round(phi[centre] / TWO_THIRDS_PI))
    assert len(passages) == int(phi[-1] // TWO_THIRDS_PI) + 1 >= 7
    assert np.all(w[centre] > 39.9)
    assert result.energy_balance()["relative_closure"] < 1e-6


@pytest.mark.parametrize("values, parameter, text", [
    (dict(number_of_detents=0.5), "number_of_detents", "greater than or equal to 1"),
    (dict(number_of_detents=80), "detent_width",
     "does not fit between 80 regularly spaced detents"),
    (dict(detent_spacing="by_angle_vector", vector_of_detent_centers=[-190, 0]),
     "vector_of_detent_centers", "must lie between -180 and +180 deg, got [-190.0, 0.0] deg"),
    (dict(detent_spacing="by_angle_vector", vector_of_detent_centers=[0, 4, 90]),
     "vector_of_detent_centers", "minimum spacing between the detents (4 deg) must be greater "
     "than the detent width (5 deg)"),
    (dict(detent_spacing="by_angle_vector", vector_of_detent_centers=[-178, 178]),
     "vector_of_detent_centers", "minimum spacing between the detents (4 deg)"),
    (dict(parameterization="by_lookup_table", detent_spacing="by_angle_vector",
          vector_of_detent_centers=[0, 8]), "vector_of_detent_centers",
     "must be at least the table's range (10 deg)"),
    (dict(parameterization="by_lookup_table", torque_vector=[0, 1]), "torque_vector",
     "has 2 elements but relative_rotation_vector has 8"),
    (dict(parameterization="by_lookup_table", relative_rotation_vector=[0, 2, 1]),
     "relative_rotation_vector", "strictly increasing"),
    (dict(detent_width=0), "detent_width", "greater than zero"),
    (dict(peak_torque=-1), "peak_torque", "greater than or equal to zero"),
    (dict(viscous_friction_coefficient=-1), "viscous_friction_coefficient",
     "greater than or equal to zero"),
    (dict(friction_to_peak_torque_ratio=-1), "friction_to_peak_torque_ratio",
     "greater than or equal to zero"),
    (dict(friction_velocity_threshold=0), "friction_velocity_threshold", "greater than zero"),
    (dict(vector_of_detent_centers=[0, 90]), "vector_of_detent_centers",
     "hidden by the current options"),
])
def test_rotational_validation_rules(values, parameter, text):
    with pytest.raises(dt.ParameterError) as info:
        model = detent_flywheel(0.0, **values)
        model.check()
    message = str(info.value)
    assert "RotationalDetent block 'd'" in message and parameter in message
    assert text in message
