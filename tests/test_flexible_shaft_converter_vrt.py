"""Flexible Shaft, Torque Converter and Variable Ratio Transmission against independent truths.

Flexible Shaft: natural frequencies of the lumped chain (held at B, and free) against the
closed form of a uniform chain with half inertias at the ends, extracted from free vibrations by
a matrix-pencil fit; the damping ratio of each mode against stiffness-proportional damping; the
static twist T/k and the rigid acceleration T/J with the material formulas; bearing losses;
energy balance.  Torque Converter: port torques at many speed ratios against the page's
formulas, transcribed here with numpy/scipy tables; stall and coupling-point behaviour; the lag
against its exponential; the w_I < 0 limit.  Variable Ratio Transmission: kinematics, torque
transfer and compliance; efficiencies forward and reverse; the compliance oscillation against
its closed form; the ratio <= 0 fault keeping the partial result.  Both solvers where dynamic.
Defaults, options, rules (with their messages) and hidden parameters of all three.
"""

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline, PchipInterpolator

import drivetrain as dt
from drivetrain.library import catalog

# atol 1e-9: IDA's error test includes the algebraic torques, whose rounding noise near zero
# (torques of ~1e2 N*m computed with cancellation) exceeds a tighter atol and stalls it
TIGHT = dict(relative_tolerance=1e-9, absolute_tolerance=1e-9)
RPM = 2 * math.pi / 60
SOLVERS = ("variable", "fixed")


def run(model, solver, stop_time, output_interval, fixed_step=1e-3, **extra):
    if solver == "variable":
        return model.simulate(stop_time=stop_time, output_interval=output_interval,
                              **{**TIGHT, **extra})
    return model.simulate(stop_time=stop_time, output_interval=output_interval, solver="fixed",
                          fixed_step=fixed_step, local_solver="trapezoidal", **extra)


def pencil(signal, step, order):
    """Complex poles s (x = sum c exp(s t)) of a sampled signal by the matrix-pencil method."""
    x = np.asarray(signal, dtype=float)
    n = len(x)
    rows = n // 2
    hankel = np.array([x[i:i + n - rows] for i in range(rows)]).T
    _, _, vh = np.linalg.svd(hankel, full_matrices=False)
    v = vh[:order].conj().T
    z = np.linalg.eigvals(np.linalg.pinv(v[:-1]) @ v[1:])
    return np.log(z) / step


def modes(signal, step, count, offset=False):
    """(natural frequencies, damping ratios) of ``count`` oscillating modes, ascending; with
    ``offset`` the signal also holds a constant."""
    s = pencil(signal, step, 2 * count + (1 if offset else 0))
    s = s[s.imag > 0]
    s = s[np.argsort(np.abs(s))]
    return np.abs(s), -s.real / np.abs(s)


def declarations(type_name, folder, ports, parameters):
    module, found = catalog.entries()[type_name]
    assert found == folder
    cls = catalog.load(type_name)
    assert cls.library == folder
    assert [p.name for p in cls.ports] == ports
    assert [d.name for d in cls.parameters] == list(parameters)
    block = cls("x")
    for name, (default, unit) in parameters.items():
        d = cls.declaration(name)
        if d.is_choice:
            assert d.options == unit and d.default == default and block.values[name] == default
        else:
            assert d.unit == unit and d.default == default
    block.finalize()
    return cls, block


def expect_error(cls, values, name, text):
    with pytest.raises(dt.ParameterError) as info:
        cls("blk", **values).finalize()
    message = str(info.value)
    assert f"{cls.__name__} block 'blk', parameter {name!r}" in message
    assert text in message
    return message


# ==== Flexible Shaft =========================================================================

SHAFT = {
    "parameterization": ("by_stiffness_and_inertia",
                         ("by_stiffness_and_inertia", "by_material_properties")),
    "stiffness": (2e5, "N*m/rad"),
    "inertia": (0.02, "kg*m^2"),
    "shaft_geometry": ("solid", ("solid", "annular")),
    "shaft_outside_diameter": (0.075, "m"),
    "shaft_inside_diameter": (0.05, "m"),
    "shaft_length": (1.0, "m"),
    "material_density": (7.8e3, "kg/m^3"),
    "shear_modulus": (7.93e10, "Pa"),
    "damping_ratio_from_internal_losses": (0.01, "1"),
    "number_of_segments": (1, "1"),
    "viscous_friction_coefficients_at_base_and_follower": ([0.0, 0.0], "N*m/(rad/s)"),
    "initial_shaft_angular_deflection": (0.0, "rad"),
    "initial_shaft_angular_velocity": (0.0, "rpm"),
}
MATERIAL = {"parameterization": "by_material_properties"}
ANNULAR = {**MATERIAL, "shaft_geometry": "annular"}


def test_flexible_shaft_declarations_and_defaults():
    cls, block = declarations("FlexibleShaft", "couplings", ["B", "F"], SHAFT)
    assert block.values["stiffness"] == 2e5 and block.values["inertia"] == 0.02
    assert block.values["number_of_segments"] == 1
    assert cls("x", initial_shaft_angular_velocity=60).values[
        "initial_shaft_angular_velocity"] == pytest.approx(2 * math.pi, rel=1e-15)
    cls("x", **ANNULAR).finalize()


SHAFT_RULES = [
    ({}, "stiffness", 0.0, "must be greater than zero"),
    ({}, "inertia", -1.0, "must be greater than zero"),
    (MATERIAL, "shaft_outside_diameter", 0.0, "must be greater than zero"),
    (ANNULAR, "shaft_inside_diameter", 0.0, "must be greater than zero"),
    (ANNULAR, "shaft_inside_diameter", 0.075,
     "must be less than the shaft outside diameter (0.075 m), got 0.075 m"),
    (MATERIAL, "shaft_length", 0.0, "must be greater than zero"),
    (MATERIAL, "material_density", -7.8e3, "must be greater than zero"),
    (MATERIAL, "shear_modulus", 0.0, "must be greater than zero"),
    ({}, "damping_ratio_from_internal_losses", -0.01, "must be greater than or equal to zero"),
    ({}, "number_of_segments", 0, "must be greater than or equal to 1"),
    ({}, "number_of_segments", 2.5, "must be a whole number (1, 2, ...), got 2.5"),
    ({}, "viscous_friction_coefficients_at_base_and_follower", [0.0, -1.0],
     "must be greater than or equal to zero (element 2)"),
]


@pytest.mark.parametrize("options, name, value, text", SHAFT_RULES,
                         ids=[f"{r[1]}={r[2]}" for r in SHAFT_RULES])
def test_flexible_shaft_rules(options, name, value, text):
    cls = catalog.load("FlexibleShaft")
    message = expect_error(cls, {**options, name: value}, name, text)
    assert cls.declaration(name).description in message


@pytest.mark.parametrize("options, name, needed", [
    (MATERIAL, "stiffness", "parameterization: by_stiffness_and_inertia"),
    (MATERIAL, "inertia", "parameterization: by_stiffness_and_inertia"),
    ({}, "shaft_geometry", "parameterization: by_material_properties"),
    ({}, "shear_modulus", "parameterization: by_material_properties"),
    (MATERIAL, "shaft_inside_diameter", "shaft_geometry: annular"),
])
def test_flexible_shaft_hidden_parameters(options, name, needed):
    cls = catalog.load("FlexibleShaft")
    value = "annular" if name == "shaft_geometry" else 0.01
    with pytest.raises(dt.ParameterError) as info:
        cls("blk", **options, **{name: value}).finalize()
    assert "hidden by the current options" in str(info.value) and needed in str(info.value)


K_TEST, J_TEST = 100.0, 2.0


def shaft_model(held=True, torque=None, **values):
    model = dt.Model("shaft")
    model.add("shaft", "FlexibleShaft", **values)
    model.add("ground", "MechanicalRotationalReference")
    if held:
        model.connect("shaft.B", "ground.W")
    if torque is not None:
        port, value = torque
        model.add("tq", "Constant", value=value, unit="N*m")
        model.add("src", "IdealTorqueSource")
        model.connect("tq.out", "src.S")
        model.connect("src.R", f"shaft.{port}")
        model.connect("src.C", "ground.W")
    return model


def chain_frequencies(n, held):
    """Closed form of the uniform N-segment chain with J/(2N) at the ends, J/N inside."""
    scale = 2 * n * math.sqrt(K_TEST / J_TEST)
    if held:  # node 0 fixed: sin((2m - 1) pi / (4N)), m = 1..N
        return np.array([scale * math.sin((2 * m - 1) * math.pi / (4 * n))
                         for m in range(1, n + 1)])
    return np.array([scale * math.sin(m * math.pi / (2 * n)) for m in range(1, n + 1)])


@pytest.mark.parametrize("n, held, solver", [
    (1, True, "variable"), (2, True, "variable"), (4, True, "variable"), (3, False, "variable"),
    (2, True, "fixed"), (3, False, "fixed")])
def test_flexible_shaft_natural_frequencies(n, held, solver, record_property):
    """Held at B: released from a uniform twist, F's velocity rings with every mode.  Free:
    a constant torque at B starting from rest rings every mode; the first segment's
    deflection (a constant plus the modes) shows them all (the total twist would miss the
    symmetric ones)."""
    model = shaft_model(held=held, torque=None if held else ("B", 1.0), stiffness=K_TEST,
                        inertia=J_TEST, number_of_segments=n,
                        damping_ratio_from_internal_losses=0.0,
                        initial_shaft_angular_deflection=0.1 if held else 0.0)
    step = 5e-3
    result = run(model, solver, 2.0, step, fixed_step=1e-3)
    expected = chain_frequencies(n, held)
    signal = result["shaft.F.w"] if held else result["shaft.phi_1"]
    found, zeta = modes(signal, step, n, offset=not held)
    error = float(np.max(np.abs(found / expected - 1)))
    record_property("max_relative_frequency_error", error)
    assert error < (1e-6 if solver == "variable" else 1e-3)
    assert np.max(np.abs(zeta)) < (1e-6 if solver == "variable" else 1e-4)
    # no loss: energy is conserved, the twist swings between +-phi_0 for N = 1
    assert result.energy_balance()["relative_closure"] < (1e-6 if solver == "variable" else 1e-3)
    if n == 1 and held:
        assert np.max(result["shaft.phi"]) == pytest.approx(0.1, rel=1e-6)
        assert np.min(result["shaft.phi"]) == pytest.approx(-0.1, rel=1e-3)  # sampled


@pytest.mark.parametrize("solver", SOLVERS)
def test_flexible_shaft_internal_damping_ratio(solver):
    """Stiffness-proportional damping: mode m has zeta_m = c w_m / w_N, w_N = sqrt(2 k / J);
    for N = 1 held at B the single mode has exactly c."""
    c = 0.02
    w_n = math.sqrt(2 * K_TEST / J_TEST)
    for n in (1, 2):
        model = shaft_model(stiffness=K_TEST, inertia=J_TEST, number_of_segments=n,
                            damping_ratio_from_internal_losses=c,
                            initial_shaft_angular_deflection=0.1)
        step = 5e-3
        result = run(model, solver, 2.0, step, fixed_step=1e-3)
        found, zeta = modes(result["shaft.F.w"], step, n)
        expected = chain_frequencies(n, True)
        tolerance = 1e-5 if solver == "variable" else 2e-3
        assert found == pytest.approx(expected, rel=tolerance)
        assert zeta == pytest.approx(c * expected / w_n, rel=tolerance * 10)
        balance = result.energy_balance()
        assert balance["relative_closure"] < (1e-6 if solver == "variable" else 1e-3)
        assert balance["dissipated"][-1] > 0.5 * balance["scale"]


@pytest.mark.parametrize("solver", SOLVERS)
def test_flexible_shaft_static_twist_from_material(solver, record_property):
    """Annular steel shaft held at B, torque T at F: the twist settles at T L / (G J_P), shared
    equally by the segments; the torque at B is the reaction -T."""
    d_out, d_in, length, rho, shear = 0.06, 0.04, 0.8, 7.8e3, 8e10
    polar = math.pi / 32 * (d_out ** 4 - d_in ** 4)
    k = shear * polar / length
    torque, n = 500.0, 3
    model = shaft_model(torque=("F", torque), **ANNULAR, shaft_outside_diameter=d_out,
                        shaft_inside_diameter=d_in, shaft_length=length, material_density=rho,
                        shear_modulus=shear, number_of_segments=n,
                        damping_ratio_from_internal_losses=0.7)
    result = run(model, solver, 0.05, 1e-3, fixed_step=2e-5)
    assert result["shaft.phi"][-1] == pytest.approx(-torque / k, rel=1e-6)
    for i in range(1, n + 1):
        assert result[f"shaft.phi_{i}"][-1] == pytest.approx(-torque / (n * k), rel=1e-6)
    assert result["shaft.B.t"][-1] == pytest.approx(-torque, rel=1e-6)
    record_property("static_twist_rad", float(result["shaft.phi"][-1]))


@pytest.mark.parametrize("geometry", ["solid", "annular"])
def test_flexible_shaft_rigid_acceleration_from_material(geometry):
    """A free shaft driven at B: once the twist has settled every node accelerates at T/J with
    J = rho L J_P; the settled twist is T/(2k) (the torque falls linearly along the shaft)."""
    d_out, d_in, length, rho, shear = 0.05, 0.03, 1.2, 2.7e3, 2.6e10
    polar = math.pi / 32 * (d_out ** 4 - (d_in ** 4 if geometry == "annular" else 0.0))
    inertia, k = rho * length * polar, shear * polar / length
    values = dict(parameterization="by_material_properties", shaft_geometry=geometry,
                  shaft_outside_diameter=d_out, shaft_length=length, material_density=rho,
                  shear_modulus=shear, number_of_segments=4,
                  damping_ratio_from_internal_losses=0.8)
    if geometry == "annular":
        values["shaft_inside_diameter"] = d_in
    torque = 2.0
    result = run(shaft_model(held=False, torque=("B", torque), **values), "variable", 0.02,
                 1e-3)
    t, w_f, w_b = result.time, result["shaft.F.w"], result["shaft.B.w"]
    slope = (w_f[-1] - w_f[-6]) / (t[-1] - t[-6])
    assert slope == pytest.approx(torque / inertia, rel=1e-6)
    assert (w_b[-1] - w_b[-6]) / (t[-1] - t[-6]) == pytest.approx(torque / inertia, rel=1e-6)
    # segment i carries T (1 - (2i - 1)/(2N)), so the twist is T/(2k), as for the continuum
    assert result["shaft.phi"][-1] == pytest.approx(torque / (2 * k), rel=1e-6)


def test_flexible_shaft_bearing_losses_and_initial_state():
    """Torque T at B, bearings mu_B, mu_F: the spin settles at T / (mu_B + mu_F); the shaft
    starts turning as one at the initial velocity (rpm) with the deflection shared."""
    mu = [0.3, 0.2]
    model = shaft_model(held=False, torque=("B", 5.0), stiffness=K_TEST, inertia=J_TEST,
                        number_of_segments=2, damping_ratio_from_internal_losses=0.5,
                        viscous_friction_coefficients_at_base_and_follower=mu,
                        initial_shaft_angular_velocity=30.0, initial_shaft_angular_deflection=0.2)
    result = run(model, "variable", 60.0, 0.5)
    for i in range(3):
        assert result[f"shaft.w_{i}"][0] == pytest.approx(30 * RPM, rel=1e-12)
        assert result[f"shaft.w_{i}"][-1] == pytest.approx(5.0 / sum(mu), rel=1e-6)
    assert result["shaft.phi_1"][0] == pytest.approx(0.1, rel=1e-12)
    assert result["shaft.phi_2"][0] == pytest.approx(0.1, rel=1e-12)
    # settled: bearing F carries mu_F w through the shaft, twist mu_F w / k
    w = 5.0 / sum(mu)
    assert result["shaft.phi"][-1] == pytest.approx(mu[1] * w / K_TEST, rel=1e-5)
    loss = result["shaft.power_dissipated"][-1]
    assert loss == pytest.approx(sum(mu) * w * w, rel=1e-6)
    assert result.energy_balance()["relative_closure"] < 1e-6


def test_flexible_shaft_segment_count_is_structure():
    model = shaft_model(stiffness=K_TEST, inertia=J_TEST, initial_shaft_angular_deflection=0.1)
    first = model.simulate(stop_time=0.1, output_interval=0.05)
    assert "shaft.w_1" in first.names and "shaft.w_2" not in first.names
    model.set("shaft.number_of_segments", 3)
    second = model.simulate(stop_time=0.1, output_interval=0.05)
    assert "shaft.w_3" in second.names and "shaft.phi_3" in second.names
    assert second["shaft.phi"][0] == pytest.approx(0.1, rel=1e-12)


# ==== Torque Converter =======================================================================

SR = (0.0, 0.2, 0.4, 0.6, 0.7, 0.8, 0.87, 0.92, 0.95)
TR = (2.0, 1.8, 1.6, 1.4, 1.3, 1.2, 1.1, 1.0, 0.98)
CF = (12.0, 12.2, 12.5, 13.0, 13.5, 14.5, 16.0, 18.5, 22.0)
LAGGED = {"model_transmission_lag": "specify_time_constant_and_initial_torque_ratio"}

CONVERTER = {  # tables and the initial ratio: not printed on the page (ours, see docstring)
    "speed_ratio_vector": (SR, "1"),
    "torque_ratio_vector": (TR, "1"),
    "capacity_factor_parameterization": ("k", ("k", "k_star")),
    "capacity_factor_reference_speed": (
        "impeller_speed", ("impeller_speed", "impeller_speed_below_1_turbine_speed_above_1")),
    "capacity_factor_vector": (CF, "rad/s/(N*m)^0.5"),
    "interpolation_method": ("linear", ("linear", "cubic", "spline")),
    "extrapolation_method": ("from_last_2_points", ("from_last_2_points", "from_last_point")),
    "model_transmission_lag": ("no_lag",
                               ("no_lag", "specify_time_constant_and_initial_torque_ratio")),
    "torque_transmission_time_constant": (0.02, "s"),
    "initial_turbine_to_impeller_torque_ratio": (2.0, "1"),
}


def test_torque_converter_declarations_and_defaults():
    cls, block = declarations("TorqueConverter", "couplings", ["I", "T"], CONVERTER)
    assert block.values["capacity_factor_vector"] == CF
    star = cls("x", capacity_factor_parameterization="k_star")
    star.finalize()
    assert star.values["capacity_factor_vector"] == pytest.approx([1 / k ** 2 for k in CF])


def test_torque_converter_capacity_unit_follows_the_parameterization():
    cls = catalog.load("TorqueConverter")
    given = {"value": [7e-3, 6e-3], "unit": "N*m/(rad/s)^2"}
    for order in ("vector first", "option first"):
        pairs = [("capacity_factor_vector", given),
                 ("capacity_factor_parameterization", "k_star")]
        if order == "option first":
            pairs.reverse()
        block = cls("x", speed_ratio_vector=[0, 0.9], torque_ratio_vector=[2, 1], **dict(pairs))
        block.finalize()
        assert block.values["capacity_factor_vector"] == (7e-3, 6e-3)
    block = cls("blk", speed_ratio_vector=[0, 0.9], torque_ratio_vector=[2, 1],
                capacity_factor_vector=given)  # K* units with the K parameterization
    with pytest.raises(dt.ParameterError) as info:
        block.finalize()
    assert "TorqueConverter block 'blk', parameter 'capacity_factor_vector'" in str(info.value)
    rpm_unit = cls("x", capacity_factor_vector={"value": [60.0, 60.0], "unit": "rpm/(N*m)^0.5"},
                   speed_ratio_vector=[0, 0.9], torque_ratio_vector=[2, 1])
    rpm_unit.finalize()
    assert rpm_unit.values["capacity_factor_vector"] == pytest.approx((2 * math.pi,) * 2)


TC_RULES = [
    ({}, "speed_ratio_vector", [0.0, 0.5, 0.5], "must be strictly increasing"),
    ({"torque_ratio_vector": [2, 1], "capacity_factor_vector": [10, 12]}, "speed_ratio_vector",
     [1.0, 1.5], "must hold at least one speed ratio below 1 (the locking point), got [1.0, 1.5]"),
    ({}, "torque_ratio_vector", [2.0, 1.0],
     "Torque ratio vector has 2 elements but the speed ratio vector has 9"),
    ({}, "capacity_factor_vector", [12.0, 13.0],
     "Capacity factor vector has 2 elements but the speed ratio vector has 9"),
    ({}, "capacity_factor_vector", [12.0, 0.0, 13, 13, 13, 13, 13, 13, 13],
     "must be greater than zero (element 2)"),
    ({"torque_ratio_vector": [2, 1], "capacity_factor_vector": [10, 12],
      "interpolation_method": "spline"}, "speed_ratio_vector", [0.0, 0.9],
     "needs at least 3 points for cubic and spline interpolation, got 2"),
    ({}, "speed_ratio_vector", [0.5], "needs at least 2 elements"),
    (LAGGED, "torque_transmission_time_constant", 0.0, "must be greater than zero"),
    (LAGGED, "initial_turbine_to_impeller_torque_ratio", 0.0, "must be greater than zero"),
]


@pytest.mark.parametrize("options, name, value, text", TC_RULES,
                         ids=[f"{r[1]}={r[2]}" for r in TC_RULES])
def test_torque_converter_rules(options, name, value, text):
    expect_error(catalog.load("TorqueConverter"), {**options, name: value}, name, text)


@pytest.mark.parametrize("name", ["torque_transmission_time_constant",
                                  "initial_turbine_to_impeller_torque_ratio"])
def test_torque_converter_hidden_parameters(name):
    with pytest.raises(dt.ParameterError) as info:
        catalog.load("TorqueConverter")("blk", **{name: 1.0}).finalize()
    assert "hidden by the current options" in str(info.value)
    assert "model_transmission_lag: specify_time_constant_and_initial_torque_ratio" in str(
        info.value)


def speeds_model(w_impeller, turbine_signal, **values):
    """Impeller and turbine both held by velocity sources (no states: algebraic)."""
    model = dt.Model("tc")
    model.add("tc", "TorqueConverter", **values)
    model.add("ground", "MechanicalRotationalReference")
    for side, (kind, params) in (("I", ("Constant", {"value": w_impeller})),
                                 ("T", turbine_signal)):
        model.add(f"cmd{side}", kind, unit="rad/s", **params)
        model.add(f"src{side}", "IdealAngularVelocitySource")
        model.connect(f"cmd{side}.out", f"src{side}.S")
        model.connect(f"src{side}.R", f"tc.{side}")
        model.connect(f"src{side}.C", "ground.W")
    return model


def table(x, y, interpolation, extrapolation):
    """Independent transcription of the tables: numpy/scipy interpolants, straight-line ends."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    inner = {"linear": lambda u: np.interp(u, x, y), "cubic": PchipInterpolator(x, y),
             "spline": CubicSpline(x, y)}[interpolation]

    def f(u):
        u = np.asarray(u, float)
        if extrapolation == "from_last_point":
            lo = hi = 0.0
        else:
            lo, hi = (y[1] - y[0]) / (x[1] - x[0]), (y[-1] - y[-2]) / (x[-1] - x[-2])
        return np.where(u < x[0], y[0] + lo * (u - x[0]),
                        np.where(u > x[-1], y[-1] + hi * (u - x[-1]), inner(np.clip(u, x[0],
                                                                                     x[-1]))))
    return f


def expected_torques(w_i, w_t, sr=SR, tr=TR, cf=CF, interpolation="linear",
                     extrapolation="from_last_2_points", star=False, turbine_above=False):
    """The page's formulas: (tau_I, tau_T) at the given speeds."""
    sr, cf = np.asarray(sr, float), np.asarray(cf, float)
    r = w_t / w_i
    k = table(sr, cf, interpolation, extrapolation)(r)
    rt = table(sr, tr, interpolation, extrapolation)(r)
    low = np.flatnonzero(sr < 1)[-1]
    high = np.flatnonzero(sr > 1)
    w_ref = np.where((r > 1) & turbine_above, w_t, w_i)

    def absorbed(kk):
        return kk * w_ref ** 2 if star else (w_ref / kk) ** 2

    tau = np.where(r <= sr[low], absorbed(k),
                   absorbed(cf[low]) * np.sqrt(np.clip((1 - r) / (1 - sr[low]), 0, None)))
    if high.size:
        h = high[0]
        above = np.where(r >= sr[h], absorbed(k),
                         absorbed(cf[h]) * np.sqrt(np.clip((r - 1) / (sr[h] - 1), 0, None)))
    else:
        above = absorbed(cf[low]) * np.sqrt(np.clip((r - 1) / (1 - sr[low]), 0, None))
    tau = np.where(r < 1, tau, -above)
    return tau, rt * tau


def far_from_one(r, low, high):
    """Points where the regularised square root is within 1e-5 of the page's."""
    return np.minimum(np.abs(1 - r) / (1 - low), np.abs(r - 1) / (high - 1)) > 0.05


CASES = [
    ("defaults", {}, {}),
    ("cubic", {"interpolation_method": "cubic"}, {"interpolation": "cubic"}),
    ("spline, last point", {"interpolation_method": "spline",
                            "extrapolation_method": "from_last_point"},
     {"interpolation": "spline", "extrapolation": "from_last_point"}),
    ("data above 1, turbine reference", {
        "speed_ratio_vector": [-0.2, 0.0, 0.5, 0.9, 1.0, 1.1, 1.4],
        "torque_ratio_vector": [2.4, 2.1, 1.5, 1.05, 1.0, 0.97, 0.9],
        "capacity_factor_vector": [11.0, 11.5, 12.5, 16.0, 99.0, 18.0, 15.0],
        "capacity_factor_reference_speed": "impeller_speed_below_1_turbine_speed_above_1"},
     {"sr": [-0.2, 0.0, 0.5, 0.9, 1.0, 1.1, 1.4], "tr": [2.4, 2.1, 1.5, 1.05, 1.0, 0.97, 0.9],
      "cf": [11.0, 11.5, 12.5, 16.0, 99.0, 18.0, 15.0], "turbine_above": True}),
    ("K*", {"capacity_factor_parameterization": "k_star",
            "capacity_factor_vector": [1 / k ** 2 for k in CF]},
     {"cf": [1 / k ** 2 for k in CF], "star": True}),
]


@pytest.mark.parametrize("label, values, formula", CASES, ids=[c[0] for c in CASES])
def test_torque_converter_torques_against_the_formulas(label, values, formula, record_property):
    """Impeller at 200 rad/s, turbine swept from -60 to 360 rad/s (R_w from -0.3 to 1.8)."""
    w_i = 200.0
    model = speeds_model(w_i, ("Ramp", {"slope": 140.0, "initial_output": -60.0}), **values)
    result = model.simulate(stop_time=3.0, output_interval=0.005)
    w_t = result["tc.T.w"]
    tau_i, tau_t = expected_torques(w_i, w_t, **formula)
    sr = np.asarray(formula.get("sr", SR))
    r = w_t / w_i
    near = far_from_one(r, sr[sr < 1][-1], sr[sr > 1][0] if np.any(sr > 1) else 2 - sr[-1])
    assert near.sum() > 500
    assert np.allclose(result["tc.speed_ratio"], r, rtol=1e-12, atol=1e-12)
    error_i = np.max(np.abs(result["tc.I.t"] - tau_i)[near] / np.abs(tau_i[near]))
    error_t = np.max(np.abs(-result["tc.T.t"] - tau_t)[near] / np.abs(tau_t[near]).clip(1e-9))
    record_property("max_relative_torque_error", float(max(error_i, error_t)))
    assert error_i < 1e-5 and error_t < 1e-5
    # everywhere (also next to R_w = 1) the torque is within the regularisation's reach
    scale = np.max(np.abs(tau_i))
    assert np.max(np.abs(result["tc.I.t"] - tau_i)) < 2e-3 * scale
    # signs: impeller absorbs below 1 (power enters at I), the turbine drives it back above 1
    assert np.all(result["tc.I.t"][r < 0.999] > 0) and np.all(result["tc.I.t"][r > 1.001] < 0)
    # the logged turbine torque is the port's (to the solver's algebraic accuracy)
    assert np.allclose(result["tc.turbine_torque"], -result["tc.T.t"], rtol=1e-5,
                       atol=1e-7 * scale)


def test_torque_converter_k_star_equals_k_at_the_breakpoints():
    """K* = 1/K^2 gives the same torques as K at the table's own speed ratios."""
    for values in ({}, {"capacity_factor_parameterization": "k_star"}):
        model = speeds_model(150.0, ("TimeTable", {"time": [0, 1, 2, 3, 4],
                                                   "values": [0.0, 30.0, 90.0, 120.0, 140.0],
                                                   "interpolation": "zero_order_hold"}),
                             **values)
        result = model.simulate(stop_time=4.0, output_interval=0.5)
        torque = result["tc.I.t"]
        if not values:
            reference = torque
    assert np.allclose(torque[:8], reference[:8], rtol=1e-12)
    assert not np.isclose(torque[8], reference[8], rtol=1e-3)  # between breakpoints they differ
    # t = 0.5, 1.5, 2.5, 3.5: R = 0, 0.2, 0.6, 0.8 where K = 12, 12.2, 13, 14.5
    for i, r, k in ((1, 0.0, 12.0), (3, 0.2, 12.2), (5, 0.6, 13.0), (7, 0.8, 14.5)):
        assert result["tc.speed_ratio"][i] == pytest.approx(r, abs=1e-15)
        assert reference[i] == pytest.approx((150.0 / k) ** 2, rel=1e-12)


def test_torque_converter_k_star_from_a_model_file(tmp_path):
    """K* data with its unit in a YAML model, written before the option that needs it."""
    path = tmp_path / "converter.yaml"
    path.write_text("""
format_version: 2
blocks:
  tc:
    type: TorqueConverter
    speed_ratio_vector: [0, 0.5, 0.9]
    torque_ratio_vector: [2.2, 1.5, 1.0]
    capacity_factor_vector: {value: [0.8, 0.7, 0.4], unit: "lbf*ft/(rpm)^2"}
    capacity_factor_parameterization: k_star
  ground: {type: MechanicalRotationalReference}
  w_i: {type: Constant, value: 1000, unit: rpm}
  w_t: {type: Constant, value: 500, unit: rpm}
  src_i: {type: IdealAngularVelocitySource}
  src_t: {type: IdealAngularVelocitySource}
connections:
  - [w_i.out, src_i.S]
  - [w_t.out, src_t.S]
  - [src_i.R, tc.I]
  - [src_t.R, tc.T]
  - [src_i.C, src_t.C, ground.W]
simulation: {stop_time: 0.01}
""")
    result = dt.load(path).simulate()
    k_star = 0.7 * 4.4482216152605 * 0.3048 / RPM ** 2        # N*m/(rad/s)^2
    assert result["tc.speed_ratio"][-1] == pytest.approx(0.5, rel=1e-12)
    assert result["tc.I.t"][-1] == pytest.approx(k_star * (1000 * RPM) ** 2, rel=1e-6)
    assert -result["tc.T.t"][-1] == pytest.approx(1.5 * k_star * (1000 * RPM) ** 2, rel=1e-6)


def launch_model(**values):
    """Engine: constant torque 150 N*m on an inertia; turbine: a vehicle-like inertia with a
    damper; the converter between them."""
    model = dt.Model("launch")
    model.add("tq", "Constant", value=150.0, unit="N*m")
    model.add("engine", "IdealTorqueSource")
    model.add("crank", "Inertia", inertia=0.2, initial_velocity=100.0)
    model.add("tc", "TorqueConverter", **values)
    model.add("load", "Inertia", inertia=5.0)
    model.add("drag", "RotationalDamper", damping_coefficient=1.0)
    model.add("ground", "MechanicalRotationalReference")
    model.connect("tq.out", "engine.S")
    model.connect("engine.R", "tc.I", "crank.I")
    model.connect("engine.C", "ground.W", "drag.C")
    model.connect("tc.T", "load.I", "drag.R")
    return model


@pytest.mark.parametrize("solver", SOLVERS)
def test_torque_converter_stall(solver):
    """Turbine held: the engine settles where its torque equals (w_I / K(0))^2, the turbine
    torque is R_t(0) times that."""
    model = dt.Model("stall")
    model.add("tq", "Constant", value=150.0, unit="N*m")
    model.add("engine", "IdealTorqueSource")
    model.add("crank", "Inertia", inertia=0.2, initial_velocity=100.0)
    model.add("tc", "TorqueConverter")
    model.add("ground", "MechanicalRotationalReference")
    model.connect("tq.out", "engine.S")
    model.connect("engine.R", "tc.I", "crank.I")
    model.connect("engine.C", "ground.W", "tc.T")
    result = run(model, solver, 3.0, 0.01)
    assert result["crank.w"][-1] == pytest.approx(12.0 * math.sqrt(150.0), rel=1e-6)
    assert result["tc.T.t"][-1] == pytest.approx(-2.0 * 150.0, rel=1e-6)
    assert result["tc.speed_ratio"][-1] == pytest.approx(0.0, abs=1e-12)
    assert result["tc.power_dissipated"][-1] == pytest.approx(150 * 12 * math.sqrt(150),
                                                              rel=1e-6)
    closure = result.energy_balance()["relative_closure"]
    assert closure < (1e-6 if solver == "variable" else 1e-3)


@pytest.mark.parametrize("solver", SOLVERS)
def test_torque_converter_coupling_point_without_load(solver):
    """Impeller driven at 150 rad/s, turbine a free inertia: the turbine catches up with the
    impeller, the torque falls to zero at R_w = 1, and the turbine never overtakes."""
    model = dt.Model("free")
    model.add("cmd", "Constant", value=150.0, unit="rad/s")
    model.add("src", "IdealAngularVelocitySource")
    model.add("tc", "TorqueConverter")
    model.add("turbine", "Inertia", inertia=0.5)
    model.add("ground", "MechanicalRotationalReference")
    model.connect("cmd.out", "src.S")
    model.connect("src.R", "tc.I")
    model.connect("src.C", "ground.W")
    model.connect("tc.T", "turbine.I")
    # near R_w = 1 the torque is a small difference of large numbers: a looser atol
    result = run(model, solver, 5.0, 0.01, absolute_tolerance=1e-6)
    r = result["tc.speed_ratio"]
    assert np.all(np.diff(r) >= -1e-9) and np.max(r) <= 1 + 1e-9
    assert r[-1] > 0.999
    assert abs(result["tc.I.t"][-1]) < 1e-2 * (150 / 22.0) ** 2
    # on the way the torques are the page's, through the locking point (0.95)
    tau_i, tau_t = expected_torques(150.0, result["tc.T.w"])
    near = far_from_one(r, 0.95, 1.05)
    assert np.any(near & (r > 0.95))
    assert np.allclose(result["tc.I.t"][near], tau_i[near], rtol=1e-5)
    assert np.allclose(-result["tc.T.t"][near], tau_t[near], rtol=1e-5)


@pytest.mark.parametrize("solver", SOLVERS)
def test_torque_converter_lag(solver):
    """Speeds held (R_w = 0.5): the impeller torque relaxes from R_t tau_ss / rho_0 to tau_ss
    with the time constant; the turbine torque stays R_t tau_ss."""
    t_c, rho_0 = 0.05, 1.2
    model = speeds_model(200.0, ("Constant", {"value": 100.0}), **LAGGED,
                         torque_transmission_time_constant=t_c,
                         initial_turbine_to_impeller_torque_ratio=rho_0)
    result = run(model, solver, 0.3, 0.005, fixed_step=1e-4)
    steady_i, steady_t = (float(x) for x in expected_torques(200.0, np.array(100.0)))
    exact = steady_i + (steady_t / rho_0 - steady_i) * np.exp(-result.time / t_c)
    tolerance = 1e-6 if solver == "variable" else 1e-4
    assert np.max(np.abs(result["tc.I.t"] - exact)) < tolerance * steady_i
    assert np.allclose(-result["tc.T.t"], steady_t, rtol=1e-9)
    assert result["tc.I.t"][0] * rho_0 == pytest.approx(steady_t, rel=1e-9)


@pytest.mark.parametrize("solver", SOLVERS)
def test_torque_converter_launch_energy_balance(solver):
    lagged = run(launch_model(**LAGGED), solver, 3.0, 0.01)
    plain = run(launch_model(), solver, 3.0, 0.01)
    for result in (lagged, plain):
        closure = result.energy_balance()["relative_closure"]
        assert closure < (1e-6 if solver == "variable" else 1e-3)
        assert np.min(result["tc.power_dissipated"]) > 0
    # the vehicle accelerates, the engine speed first rises then follows the turbine
    assert plain["load.w"][-1] > 100 and plain["tc.speed_ratio"][-1] > 0.6
    # the lag changes little on this slow launch
    assert lagged["load.w"][-1] == pytest.approx(plain["load.w"][-1], rel=1e-2)


def impeller_driven(command, **values):
    """A torque converter whose impeller follows the velocity ``command`` (a signal block type
    with its values), the turbine held."""
    model = dt.Model("back")
    model.add("tc", "TorqueConverter")
    model.add("ground", "MechanicalRotationalReference")
    model.add("cmd", command, unit="rad/s", **values)
    model.add("src", "IdealAngularVelocitySource")
    model.connect("cmd.out", "src.S")
    model.connect("src.R", "tc.I")
    model.connect("src.C", "ground.W", "tc.T")
    return model


def test_torque_converter_stops_when_the_impeller_turns_backwards():
    """Impeller speed ramped down through zero at t = 0.5 s (turbine held)."""
    model = impeller_driven("Ramp", slope=-100.0, initial_output=50.0)
    for solver in SOLVERS:
        with pytest.raises(dt.SimulationError) as info:
            run(model, solver, 1.0, 0.01)
        assert "tc" in str(info.value) and "impeller speed w_I became negative" in str(info.value)
        partial = info.value.partial_result
        assert partial.time[-1] == pytest.approx(0.5, abs=1.1e-2)
        assert partial["tc.I.w"][-1] >= -1e-6


def test_a_limit_broken_at_the_start_stops_the_run_at_the_start():
    """The impeller already turning backwards at t = 0: the error names t = 0 and the result
    keeps the one row of the start."""
    model = impeller_driven("Constant", value=-5.0)
    for solver in SOLVERS:
        with pytest.raises(dt.SimulationError, match="at t = 0 s") as info:
            run(model, solver, 1.0, 0.01)
        partial = info.value.partial_result
        assert list(partial.time) == [0.0]
        assert partial["tc.I.w"][0] == pytest.approx(-5.0)


# ==== Variable Ratio Transmission ============================================================

VRT = {
    "output_shaft_rotates": ("in_same_direction_as_input_shaft",
                             ("in_same_direction_as_input_shaft",
                              "in_opposite_direction_to_input_shaft")),
    "transmission_compliance_at_base": (30000.0, "N*m/rad"),
    "transmission_damping_at_base": (0.05, "N*m/(rad/s)"),
    "initial_input_torque_at_base": (0.0, "N*m"),
    "losses_model": ("no_losses", ("no_losses", "constant_efficiency")),
    "efficiency": (0.95, "1"),                                    # not on the page
    "follower_angular_velocity_threshold": (0.001, "rad/s"),      # value not on the page
    "viscous_friction_coefficients_at_base_and_follower": ([0.0, 0.0], "N*m/(rad/s)"),
}
CONST = {"losses_model": "constant_efficiency"}


def test_vrt_declarations_and_defaults():
    cls, _ = declarations("VariableRatioTransmission", "couplings", ["B", "F", "r"], VRT)
    assert cls.port_declaration("r").is_signal and cls.port_declaration("r").unit == "1"


VRT_RULES = [
    ({}, "transmission_compliance_at_base", 0.0, "must be greater than zero"),
    ({}, "transmission_damping_at_base", -0.1, "must be greater than or equal to zero"),
    (CONST, "efficiency", 0.0, "must be in (0, 1]"),
    (CONST, "efficiency", 1.2, "must be in (0, 1]"),
    (CONST, "follower_angular_velocity_threshold", 0.0, "must be greater than zero"),
    ({}, "viscous_friction_coefficients_at_base_and_follower", [-1.0, 0.0],
     "must be greater than or equal to zero (element 1)"),
]


@pytest.mark.parametrize("options, name, value, text", VRT_RULES,
                         ids=[f"{r[1]}={r[2]}" for r in VRT_RULES])
def test_vrt_rules(options, name, value, text):
    cls = catalog.load("VariableRatioTransmission")
    message = expect_error(cls, {**options, name: value}, name, text)
    assert cls.declaration(name).description in message


@pytest.mark.parametrize("name", ["efficiency", "follower_angular_velocity_threshold"])
def test_vrt_hidden_parameters(name):
    with pytest.raises(dt.ParameterError) as info:
        catalog.load("VariableRatioTransmission")("blk", **{name: 0.5}).finalize()
    assert "hidden by the current options" in str(info.value)
    assert "losses_model: constant_efficiency" in str(info.value)


def vrt_model(ratio, drive="B", speed=100.0, load=("damper", 2.0), extra=None, **values):
    """Velocity source on ``drive``; on the other port a damper or an inertia to ground."""
    model = dt.Model("vrt")
    model.add("vrt", "VariableRatioTransmission", **values)
    model.add("ground", "MechanicalRotationalReference")
    kind, params = ratio
    model.add("ratio", kind, **params)
    model.connect("ratio.out", "vrt.r")
    model.add("cmd", "Constant", value=speed, unit="rad/s")
    model.add("src", "IdealAngularVelocitySource")
    model.connect("cmd.out", "src.S")
    model.connect("src.R", f"vrt.{drive}")
    model.connect("src.C", "ground.W")
    other = "F" if drive == "B" else "B"
    extra = extra or {}
    what, value = load
    if what == "damper":
        model.add("load", "RotationalDamper", damping_coefficient=value)
        model.connect(f"vrt.{other}", "load.R")
        model.connect("load.C", "ground.W")
    else:
        model.add("load", "Inertia", inertia=value, **extra)
        model.connect(f"vrt.{other}", "load.I")
    return model


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("direction, s", [("in_same_direction_as_input_shaft", 1.0),
                                          ("in_opposite_direction_to_input_shaft", -1.0)])
def test_vrt_kinematics_and_ideal_torque_transfer(direction, s, solver):
    """Settled: w_B = s g w_F, t_F = -s g t_B, the deflection holds t_B = -k_p phi, and an
    ideal transmission conserves power (apart from the damping of transients)."""
    g, c = 2.5, 2.0
    result = run(vrt_model(("Constant", {"value": g}), output_shaft_rotates=direction,
                           transmission_damping_at_base=50.0), solver, 1.0, 0.01)
    w_b, w_f = result["vrt.B.w"][-1], result["vrt.F.w"][-1]
    assert w_f == pytest.approx(s * 100.0 / g, rel=1e-6)
    t_b, t_f = result["vrt.B.t"][-1], result["vrt.F.t"][-1]
    assert t_f == pytest.approx(-c * w_f, rel=1e-6)         # the damper's reaction
    assert t_f == pytest.approx(-s * g * t_b, rel=1e-6)
    assert t_b == pytest.approx(-30000.0 * result["vrt.phi"][-1], rel=1e-6)
    assert t_b * w_b + t_f * w_f == pytest.approx(0.0, abs=1e-6 * t_b * w_b)
    closure = result.energy_balance()["relative_closure"]
    assert closure < (1e-6 if solver == "variable" else 1e-3)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("drive", ["B", "F"])
def test_vrt_efficiency_forward_and_reverse_with_viscous_losses(drive, solver):
    """Constant efficiency: P_out = eta P_in in either direction of power flow; the bearings
    add mu w^2 at each shaft."""
    eta, g, mu = 0.9, 2.0, [0.05, 0.03]
    values = dict(losses_model="constant_efficiency", efficiency=eta,
                  transmission_damping_at_base=50.0,
                  viscous_friction_coefficients_at_base_and_follower=mu)
    result = run(vrt_model(("Constant", {"value": g}), drive=drive, **values), solver, 1.0, 0.01)
    w_b, w_f = result["vrt.B.w"][-1], result["vrt.F.w"][-1]
    p_b, p_f = result["vrt.B.t"][-1] * w_b, result["vrt.F.t"][-1] * w_f
    # strip the bearing losses to see the ratio stage alone
    stage_b, stage_f = p_b - mu[0] * w_b ** 2, p_f - mu[1] * w_f ** 2
    p_in, p_out = (stage_b, -stage_f) if drive == "B" else (stage_f, -stage_b)
    assert p_in > 0 and p_out / p_in == pytest.approx(eta, rel=1e-6)
    assert result["vrt.power_dissipated"][-1] == pytest.approx(p_b + p_f, rel=1e-6)
    assert result["vrt.power_dissipated"][-1] == pytest.approx(
        (1 - eta) * p_in + mu[0] * w_b ** 2 + mu[1] * w_f ** 2, rel=1e-6)
    closure = result.energy_balance()["relative_closure"]
    assert closure < (1e-6 if solver == "variable" else 1e-3)


def test_vrt_efficiency_tends_to_one_below_the_threshold():
    eta, threshold = 0.8, 10.0
    result = run(vrt_model(("Constant", {"value": 2.0}), speed=4.0,
                           losses_model="constant_efficiency", efficiency=eta,
                           follower_angular_velocity_threshold=threshold,
                           transmission_damping_at_base=50.0), "variable", 1.0, 0.01)
    w_f = result["vrt.F.w"][-1]
    measured = -result["vrt.F.t"][-1] * w_f / (result["vrt.B.t"][-1] * result["vrt.B.w"][-1])
    assert measured == pytest.approx(1 - (1 - eta) * math.tanh(4 * abs(w_f) / threshold),
                                     rel=1e-6)


@pytest.mark.parametrize("solver", SOLVERS)
def test_vrt_compliance_oscillation(solver):
    """Base held still, follower an inertia J, ratio g: the deflection rings at
    w = g sqrt(k_p / J) with damping ratio k_v g / (2 sqrt(k_p J)); it starts where the initial
    base torque puts it, phi(0) = -tau_0 / k_p."""
    k_p, k_v, inertia, g, tau_0 = 30000.0, 2.0, 3.0, 1.5, 60.0
    model = vrt_model(("Constant", {"value": g}), speed=0.0, load=("inertia", inertia),
                      transmission_compliance_at_base=k_p, transmission_damping_at_base=k_v,
                      initial_input_torque_at_base=tau_0)
    step = 1e-3
    result = run(model, solver, 0.3, step, fixed_step=1e-4)
    assert result["vrt.B.t"][0] == pytest.approx(tau_0, rel=1e-9)
    assert result["vrt.phi"][0] == pytest.approx(-tau_0 / k_p, rel=1e-9)
    (frequency,), (zeta,) = modes(result["vrt.phi"], step, 1)
    tolerance = 1e-6 if solver == "variable" else 1e-3
    assert frequency == pytest.approx(g * math.sqrt(k_p / inertia), rel=tolerance)
    assert zeta == pytest.approx(k_v * g / (2 * math.sqrt(k_p * inertia)), rel=tolerance * 10)
    closure = result.energy_balance()["relative_closure"]
    assert closure < (1e-6 if solver == "variable" else 1e-3)


@pytest.mark.parametrize("solver", SOLVERS)
def test_vrt_varying_ratio_energy_balance(solver):
    """Ratio swept by a sine, lossy: the energy still closes and the follower tracks w_B / g
    (power flows forward while the follower speeds up, backward while it slows down)."""
    result = run(vrt_model(("Sine", {"amplitude": 0.5, "frequency": 0.5, "bias": 2.0}),
                           load=("inertia", 1.0), extra={"initial_velocity": 50.0},
                           losses_model="constant_efficiency", transmission_damping_at_base=20.0,
                           efficiency=0.92), solver, 2.0, 0.01, fixed_step=1e-4)
    closure = result.energy_balance()["relative_closure"]
    assert closure < (1e-6 if solver == "variable" else 1e-3)
    late = result.time > 0.5
    assert np.allclose(result["vrt.F.w"][late], 100.0 / result["vrt.ratio"][late], rtol=2e-2)
    assert np.min(result["vrt.power_dissipated"]) > -1e-9


@pytest.mark.parametrize("solver", SOLVERS)
def test_vrt_nonpositive_ratio_stops_the_run_and_keeps_the_result(solver):
    """The ratio ramps from 2 down through 0 at t = 2.5 s."""
    model = vrt_model(("Ramp", {"slope": -1.0, "initial_output": 2.0, "start_time": 0.5}),
                      transmission_damping_at_base=50.0)
    with pytest.raises(dt.SimulationError) as info:
        run(model, solver, 4.0, 0.01)
    message = str(info.value)
    assert "vrt" in message and "gear ratio at port r became zero or negative" in message
    partial = info.value.partial_result
    assert partial is not None
    assert partial.time[-1] == pytest.approx(2.5, abs=1.1e-2 if solver == "fixed" else 1e-6)
    assert "at t = 2.5" in message
    assert partial["vrt.ratio"][-1] == pytest.approx(0.0, abs=1e-3)
    i = np.searchsorted(partial.time, 1.5)
    assert partial["vrt.F.w"][i] == pytest.approx(100.0, rel=2e-2)  # g = 1 at t = 1.5
