"""Tire-Road Interaction (Magic Formula), Tire (Magic Formula) and Tire (Simple), checked
against independent truths.

The Magic Formula force at swept slips and loads (constant, peak-force and load-dependent
coefficients) against a numpy transcription of the page's formulas, with the low-speed slip
regularisation; the peak force at the peak slip; a wheel driven by a constant torque against a
hub mass with a drag damper (steady state from F_x = tau / r and the inverse of the formula);
the compliance dynamics against an independent scipy integration; rolling resistance at
operating points; the simple tire's rolling constraint, power conservation and compliant
oscillation against the closed form; energy balances; defaults, visibility and every rule.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import drivetrain as dt

VARIABLE = dict(solver="variable", relative_tolerance=1e-8, absolute_tolerance=1e-10)
FIXED = dict(solver="fixed", fixed_step=1e-3, local_solver="trapezoidal")
SOLVERS = {"variable": VARIABLE, "fixed": FIXED}
# algebraic rigs (every velocity given): the algebraic unknowns are met to the solver's
# tolerance, so the comparisons with the formulas use tight tolerances
TIGHT = dict(relative_tolerance=1e-10, absolute_tolerance=1e-8)
both_solvers = pytest.mark.parametrize("solver", list(SOLVERS))

TRI, TIRE, SIMPLE = ("TireRoadInteractionMagicFormula", "TireMagicFormula", "TireSimple")
PEAK = "peak_longitudinal_force_and_corresponding_slip"
CONSTANT = "constant_magic_formula_coefficients"
LOAD = "load_dependent_magic_formula_coefficients"
INERTIA = dict(inertia="specify_inertia_and_initial_velocity")
COMPLIANT = dict(compliance="specify_stiffness_and_damping")


# ---- independent transcriptions of the pages' formulas --------------------------------------

def magic(kappa, b, c, d, e):
    """D sin(C atan(B k - E (B k - atan(B k)))), the Magic Formula per unit load."""
    bk = b * np.asarray(kappa, dtype=float)
    return d * np.sin(c * np.arctan(bk - e * (bk - np.arctan(bk))))


def page_slip(v_sx, v_x, v_th):
    v_sx, v_x = np.asarray(v_sx, dtype=float), np.asarray(v_x, dtype=float)
    low = 2 * v_sx / (v_th + v_x ** 2 / v_th)
    with np.errstate(divide="ignore", invalid="ignore"):
        high = v_sx / np.abs(v_x)
    return np.where(np.abs(v_x) > v_th, high, low)


def peak_b(kappa0, c=1.9, e=0.97):
    """B that puts the peak of the dry-tarmac shape (C, E) at the slip kappa0: the peak of
    sin(C atan(phi)) is where C atan(phi(B k)) = pi / 2."""
    x = brentq(lambda x: c * math.atan(x - e * (x - math.atan(x))) - math.pi / 2, 1e-6, 100.0,
               xtol=1e-15)
    return x / kappa0


def peak_force(kappa, f_z, f_z0=3000.0, f_x0=3500.0, kappa0=0.10):
    return np.maximum(f_z, 0.0) * magic(kappa, peak_b(kappa0), 1.9, f_x0 / f_z0, 0.97)


def load_dependent_force(kappa, f_z, f_z0, p_c, p_d, p_e, p_k, p_h, p_v, eps=1e-6):
    """Pacejka's longitudinal force with load-dependent coefficients (df relative to F_z0)."""
    f_z = np.maximum(f_z, 0.0)
    df = (f_z - f_z0) / f_z0
    kx = kappa + p_h[0] + p_h[1] * df
    d_x = (p_d[0] + p_d[1] * df) * f_z
    e_x = (p_e[0] + p_e[1] * df + p_e[2] * df ** 2) * (1 - p_e[3] * np.sign(kx))
    k_x = f_z * (p_k[0] + p_k[1] * df) * np.exp(p_k[2] * df)
    b_x = k_x / (p_c * d_x + eps)
    return magic(kx, b_x, p_c, 1.0, e_x) * d_x + f_z * (p_v[0] + p_v[1] * df)


# ---- rigs -----------------------------------------------------------------------------------

def contact_rig(hub, tread, normal, **values):
    """Tire-Road Interaction with its hub H and tread T driven by velocity sources whose
    signals are (type, parameters) in m/s, and the vertical load N likewise (in N)."""
    model = dt.Model("contact")
    model.add("g", "MechanicalTranslationalReference")
    model.add("tri", TRI, **values)
    for name, (kind, signal), unit in (("vh", hub, "m/s"), ("vt", tread, "m/s"),
                                       ("n", normal, "N")):
        model.add(name, kind, unit=unit, **signal)
    model.add("sh", "IdealTranslationalVelocitySource")
    model.add("st", "IdealTranslationalVelocitySource")
    model.connect("vh.out", "sh.S")
    model.connect("vt.out", "st.S")
    model.connect("n.out", "tri.N")
    model.connect("sh.R", "tri.H")
    model.connect("st.R", "tri.T")
    model.connect("sh.C", "st.C", "g.V")
    return model


def kinematic_rig(block, hub, axle, normal=None, **values):
    """A tire with its hub H and axle A driven by velocity sources ((type, parameters) in m/s
    and rad/s), and the vertical load N (for the Magic Formula tire)."""
    model = dt.Model("kinematic")
    model.add("gt", "MechanicalTranslationalReference")
    model.add("gr", "MechanicalRotationalReference")
    model.add("tire", block, **values)
    model.add("vh", hub[0], unit="m/s", **hub[1])
    model.add("wa", axle[0], unit="rad/s", **axle[1])
    model.add("sh", "IdealTranslationalVelocitySource")
    model.add("sa", "IdealAngularVelocitySource")
    model.connect("vh.out", "sh.S")
    model.connect("wa.out", "sa.S")
    model.connect("sh.R", "tire.H")
    model.connect("sh.C", "gt.V")
    model.connect("sa.R", "tire.A")
    model.connect("sa.C", "gr.W")
    if normal is not None:
        model.add("n", "Constant", value=normal, unit="N")
        model.connect("n.out", "tire.N")
    return model


def driven_rig(block, torque, mass, drag, normal=3000.0, **values):
    """A tire driven by a constant torque on A, its hub pushing a mass with a viscous drag to
    ground (drag 0: no damper)."""
    model = dt.Model("driven")
    model.add("gr", "MechanicalRotationalReference")
    model.add("gt", "MechanicalTranslationalReference")
    model.add("tire", block, **values)
    model.add("tq", "Constant", value=torque, unit="N*m")
    model.add("src", "IdealTorqueSource")
    model.add("car", "Mass", mass=mass)
    model.connect("tq.out", "src.S")
    model.connect("src.R", "tire.A")
    model.connect("src.C", "gr.W")
    model.connect("tire.H", "car.M")
    if drag:
        model.add("drag", "TranslationalDamper", damping_coefficient=drag)
        model.connect("tire.H", "drag.R")
        model.connect("drag.C", "gt.V")
    if block != SIMPLE:
        model.add("n", "Constant", value=normal, unit="N")
        model.connect("n.out", "tire.N")
    return model


def constant(value):
    return ("Constant", dict(value=value))


def closes(result, tolerance):
    balance = result.energy_balance()
    assert balance["relative_closure"] < tolerance, balance["relative_closure"]
    return balance


# ---- Tire-Road Interaction: the force at slips and loads --------------------------------------

def test_peak_parameterisation_force_over_slips_and_loads():
    """T oscillates about the hub at 10 m/s (slips about -0.4..0.4) while the load ramps from
    -1000 N to 7000 N: f, S and the slip velocity follow the page at every sample."""
    result = contact_rig(hub=constant(10.0),
                         tread=("Sine", dict(amplitude=4.0, frequency=3.0, bias=10.0)),
                         normal=("Ramp", dict(slope=8000.0, initial_output=-1000.0))
                         ).simulate(stop_time=1.0, **TIGHT)
    v_h, v_t, n = result["tri.H.v"], result["tri.T.v"], result["n.out"]
    kappa = page_slip(v_t - v_h, v_h, 0.1)
    assert np.ptp(kappa) > 0.79
    assert np.allclose(result["tri.S"], kappa, rtol=1e-9, atol=1e-10)
    assert np.allclose(result["tri.slip_velocity"], v_t - v_h, atol=1e-12)
    expected = peak_force(kappa, n)
    assert np.allclose(result["tri.f"], expected, rtol=1e-8, atol=1e-6)
    assert np.all(result["tri.f"][n < 0] == 0) and np.sum(n < 0) > 50
    # where the ramp crosses zero its round-off (1e-13 N against 7000 N) reads as an exact 0
    # in the results, while the force still comes from that tiny load
    assert np.all(np.abs(result["tri.f"][n == 0]) < 1e-6)
    # the road holds the tread back and the hub is pushed forward: f_T = F_x = -f_H
    assert np.allclose(result["tri.T.f"], expected, rtol=1e-8, atol=1e-6)
    assert np.allclose(result["tri.H.f"], -expected, rtol=1e-8, atol=1e-6)
    assert np.allclose(result["tri.power_dissipated"], expected * (v_t - v_h), rtol=1e-8,
                       atol=1e-6)
    closes(result, 1e-9)  # the sources supply what the contact dissipates


def test_peak_force_at_the_peak_slip():
    """Under the rated load the curve peaks at F_x0 exactly at kappa_0 (swept finely, and at
    kappa_0 itself), for the defaults and for other values; the peak scales with the load."""
    sweep = contact_rig(hub=constant(20.0), tread=("Ramp", dict(slope=8.0, initial_output=20.0)),
                        normal=constant(3000.0)).simulate(stop_time=0.5, output_interval=1e-4,
                                                          **TIGHT)
    k, f = sweep["tri.S"], sweep["tri.f"]
    top = np.argmax(f)
    assert k[top] == pytest.approx(0.10, abs=2e-4)
    assert f[top] == pytest.approx(3500.0, rel=1e-6)
    values = dict(rated_vertical_load="5 kN", peak_longitudinal_force_at_rated_load=4000.0,
                  slip_at_peak_force_at_rated_load=15.0)
    model = contact_rig(hub=constant(10.0), tread=constant(11.5), normal=constant(5000.0),
                        **values)
    exact = model.simulate(stop_time=0.01, **TIGHT)
    assert exact["tri.S"][-1] == pytest.approx(0.15, rel=1e-12)
    assert exact["tri.f"][-1] == pytest.approx(4000.0, rel=1e-12)
    for tread in (11.49, 11.51):
        model.set("vt.value", tread)
        assert model.simulate(stop_time=0.01, **TIGHT)["tri.f"][-1] < 4000.0 - 1e-3
    model.set("vt.value", 11.5)
    model.set("n.value", 2500.0)
    assert model.simulate(stop_time=0.01, **TIGHT)["tri.f"][-1] == pytest.approx(2000.0, rel=1e-12)


@pytest.mark.parametrize("coefficients", [[10, 1.9, 1, 0.97], [12, 2.3, 0.82, 1], [4, 2, 0.1, 1]])
def test_constant_coefficients_force(coefficients):
    """Dry tarmac, wet tarmac and ice from the page's table: F_x = F_z f(kappa) at swept slips
    (forward and braking) and loads; the slope at zero slip is B C D F_z."""
    result = contact_rig(hub=constant(-15.0),
                         tread=("Sine", dict(amplitude=15.0, frequency=2.0, bias=-15.0)),
                         normal=("Ramp", dict(slope=5000.0, initial_output=500.0)),
                         parametrize_by=CONSTANT, magic_formula_coefficients=coefficients
                         ).simulate(stop_time=1.0, **TIGHT)
    v_h, v_t, n = result["tri.H.v"], result["tri.T.v"], result["n.out"]
    kappa = page_slip(v_t - v_h, v_h, 0.1)
    assert kappa.min() < -0.99 and kappa.max() > 0.99
    expected = n * magic(kappa, *coefficients)
    assert np.allclose(result["tri.f"], expected, rtol=1e-8, atol=1e-6)
    b, c, d, _ = coefficients
    small = contact_rig(hub=constant(-15.0), tread=constant(-15.0 + 15e-5), normal=constant(2e3),
                        parametrize_by=CONSTANT, magic_formula_coefficients=coefficients
                        ).simulate(stop_time=0.01, **TIGHT)
    assert small["tri.S"][-1] == pytest.approx(1e-5, rel=1e-9)
    assert small["tri.f"][-1] == pytest.approx(b * c * d * 2e3 * 1e-5, rel=1e-6)


P_LOAD = dict(magic_formula_c_coefficient_parameter=1.6,
              magic_formula_d_coefficient_parameters=[1.1, -0.05],
              magic_formula_e_coefficient_parameters=[0.3, 0.1, -0.03, 0.2],
              magic_formula_bcd_coefficient_parameters=[20.0, -0.2, 0.3],
              magic_formula_h_coefficient_parameters=[-0.003, 0.004],
              magic_formula_v_coefficient_parameters=[0.01, -0.02])
DEFAULT_LOAD = (1.685, [1.21, -0.037], [0.344, 0.095, -0.02, 0.0], [21.51, -0.163, 0.245],
                [-0.002, 0.002], [0.0, 0.0])


@pytest.mark.parametrize("custom", [False, True])
def test_load_dependent_coefficients_force(custom):
    """Every term of the load-dependent formula (custom values: offsets S_Hx, S_Vx, the sign
    term p_Ex4 and the load dependence all nonzero) at swept slips and loads, no force at zero
    or negative load."""
    values = dict(parametrize_by=LOAD, tire_nominal_vertical_load="4 kN")
    params = DEFAULT_LOAD
    if custom:
        values.update(P_LOAD, tire_nominal_vertical_load=5000.0)
        params = tuple(P_LOAD.values())
    result = contact_rig(hub=constant(8.0),
                         tread=("Sine", dict(amplitude=6.0, frequency=2.5, bias=8.0)),
                         normal=("Ramp", dict(slope=9000.0, initial_output=-500.0)),
                         **values).simulate(stop_time=1.0, **TIGHT)
    v_h, v_t, n = result["tri.H.v"], result["tri.T.v"], result["n.out"]
    kappa = page_slip(v_t - v_h, v_h, 0.1)
    expected = load_dependent_force(kappa, n, 5000.0 if custom else 4000.0, *params)
    assert np.allclose(result["tri.f"], expected, rtol=1e-8, atol=1e-6)
    assert np.all(result["tri.f"][n <= 0] == 0)
    assert np.max(np.abs(expected)) > 4000


def test_slip_regularisation_below_the_velocity_threshold():
    """The hub velocity ramps through zero with a constant slip velocity: below V_th the slip
    is 2 V_sx / (V_th + V_x^2 / V_th), finite at rest (2 V_sx / V_th), continuous at V_th."""
    v_sx, v_th = 0.05, 0.2
    result = contact_rig(hub=("Ramp", dict(slope=1.0, initial_output=-0.5)),
                         tread=("Ramp", dict(slope=1.0, initial_output=-0.5 + v_sx)),
                         normal=constant(3000.0), velocity_threshold=v_th
                         ).simulate(stop_time=1.0, output_interval=1e-3, **TIGHT)
    v_x, kappa = result["tri.H.v"], result["tri.S"]
    low = np.abs(v_x) <= v_th
    assert np.sum(low) > 300 and np.sum(~low) > 500
    assert np.allclose(kappa[low], 2 * v_sx / (v_th + v_x[low] ** 2 / v_th), rtol=1e-9)
    assert np.allclose(kappa[~low], v_sx / np.abs(v_x[~low]), rtol=1e-9)
    rest = np.argmin(np.abs(v_x))
    assert abs(v_x[rest]) < 1e-9 and kappa[rest] == pytest.approx(2 * v_sx / v_th, rel=1e-9)
    assert np.max(np.abs(np.diff(kappa))) < 0.002  # no jump where the branches meet
    assert np.allclose(result["tri.f"], peak_force(kappa, 3000.0), rtol=1e-8)


# ---- Tire (Magic Formula) -------------------------------------------------------------------

def test_tire_force_through_the_wheel_at_chosen_slips():
    """Hub at 12 m/s, axle at (1 + kappa) V / r for a sweep of kappa: the axle torque is
    r F_x, the hub force -F_x, S the slip, and the tire dissipates F_x V_sx."""
    r = 0.35
    model = kinematic_rig(TIRE, hub=constant(12.0),
                          axle=("Ramp", dict(slope=-12.0 / r, initial_output=1.5 * 12.0 / r)),
                          normal=4500.0, rolling_radius=r)
    result = model.simulate(stop_time=1.0, **TIGHT)
    omega, v = result["tire.A.w"], result["tire.H.v"]
    kappa = (r * omega - v) / np.abs(v)
    assert kappa.min() == pytest.approx(-0.5) and kappa.max() == pytest.approx(0.5)
    expected = peak_force(kappa, 4500.0)
    assert np.allclose(result["tire.S"], kappa, rtol=1e-9, atol=1e-10)
    assert np.allclose(result["tire.f"], expected, rtol=1e-8, atol=1e-6)
    assert np.allclose(result["tire.A.t"], r * expected, rtol=1e-8, atol=1e-6)
    assert np.allclose(result["tire.H.f"], -expected, rtol=1e-8, atol=1e-6)
    assert np.allclose(result["tire.normal_force"], 4500.0)
    assert np.allclose(result["tire.power_dissipated"], expected * (r * omega - v), rtol=1e-8,
                       atol=1e-6)
    assert np.allclose(result["tire.power_dissipated"],
                       result["tire.A.t"] * omega + result["tire.H.f"] * v, rtol=1e-9, atol=1e-7)


@both_solvers
@pytest.mark.parametrize("options", [INERTIA, {}, dict(COMPLIANT, **INERTIA), COMPLIANT],
                         ids=["inertia", "massless", "compliant", "compliant-massless"])
def test_torque_driven_wheel_reaches_the_steady_state(options, solver):
    """Constant axle torque tau against a hub mass with drag c: at steady state F_x = tau / r,
    V = tau / (r c), the slip is the inverse of the Magic Formula at tau / r and
    Omega = (1 + kappa) V / r.  The energy balance closes throughout.  (The massless cases
    start from the zero guesses with a nonzero normal-force guess; with F_z = 0 guessed the
    initialisation's first Newton matrix was singular.)"""
    tau, c, r = 300.0, 500.0, 0.3
    result = driven_rig(TIRE, tau, mass=50.0, drag=c, **options).simulate(
        stop_time=2.0, **SOLVERS[solver])
    kappa = brentq(lambda k: peak_force(k, 3000.0) - tau / r, 0.0, 0.1, xtol=1e-15)
    assert kappa == pytest.approx(0.00859, rel=1e-3)
    v = tau / (r * c)
    assert result["tire.f"][-1] == pytest.approx(tau / r, rel=1e-6)
    assert result["tire.v"][-1] == pytest.approx(v, rel=1e-6)
    assert result["tire.S"][-1] == pytest.approx(kappa, rel=1e-5)
    assert result["tire.w"][-1] == pytest.approx((1 + kappa) * v / r, rel=1e-6)
    closes(result, 1e-7 if solver == "variable" else 1e-4)


def test_wheel_inertia_and_initial_velocity():
    """A wheel spinning at 50 rad/s dropped onto a road at rest with no torque: it spins down
    and the hub speeds up until they roll together; momentum about the contact,
    I Omega + r m V, is conserved (the tire force is internal to it), and the initial
    velocity is the one set."""
    r, inertia, mass = 0.3, 1.2, 40.0
    result = driven_rig(TIRE, 0.0, mass=mass, drag=0.0, tire_inertia=inertia,
                        initial_velocity="50 rad/s", **INERTIA).simulate(stop_time=1.0)
    assert result["tire.w"][0] == pytest.approx(50.0)
    momentum = inertia * result["tire.w"] + r * mass * result["tire.v"]
    assert np.allclose(momentum, inertia * 50.0, rtol=1e-6)
    final_v = inertia * 50.0 / (inertia / r + r * mass)
    assert result["tire.v"][-1] == pytest.approx(final_v, rel=1e-4)
    assert result["tire.S"][-1] == pytest.approx(0.0, abs=1e-4)
    balance = closes(result, 1e-5)
    # the slip energy lost is the kinetic energy lost in this plastic "collision"
    lost = 0.5 * inertia * 50.0 ** 2 - 0.5 * (inertia + mass * r ** 2) * (final_v / r) ** 2
    assert balance["dissipated"][-1] == pytest.approx(lost, rel=1e-3)


def relaxation_truth(times, r, omega, v_x, stiffness, damping, normal=3000.0):
    """u(t) of the compliant tire with axle and hub at constant speeds, by scipy: the rate
    du/dt solves C u + b du/dt = F_x(kappa'), kappa' = (r Omega - du/dt - V_x) / V_x."""
    def rate(u):
        return brentq(lambda du: stiffness * u + damping * du
                      - peak_force((r * omega - du - v_x) / v_x, normal),
                      -10.0, r * omega - v_x + 10.0, xtol=1e-14)

    solution = solve_ivp(lambda t, y: [rate(y[0])], (0, times[-1]), [0.0], t_eval=times,
                         rtol=1e-10, atol=1e-13, method="LSODA")
    return solution.y[0], np.array([rate(u) for u in solution.y[0]])


@both_solvers
def test_compliance_relaxes_the_contact_slip(solver):
    """Axle and hub at constant speeds (wheel slip 3 %): the tread deforms and the contact
    slip relaxes from nearly zero to the wheel slip; u(t) and F_x(t) follow an independent
    integration and settle at C u = F_x(kappa'), kappa' -> wheel slip."""
    r, v_x, s, stiffness, damping = 0.3, 10.0, 0.03, 1e5, 100.0
    omega = (1 + s) * v_x / r
    result = kinematic_rig(TIRE, hub=constant(v_x), axle=constant(omega), normal=3000.0,
                           longitudinal_stiffness=stiffness, longitudinal_damping=damping,
                           **COMPLIANT).simulate(stop_time=0.6, output_interval=0.01,
                                                 **SOLVERS[solver])
    u_true, rate_true = relaxation_truth(result.time, r, omega, v_x, stiffness, damping)
    tolerance = 1e-6 if solver == "variable" else 2e-4
    scale = u_true[-1]
    assert scale == pytest.approx(peak_force(s, 3000.0) / stiffness, rel=1e-3)
    assert np.max(np.abs(result["tire.u"] - u_true)) < tolerance * scale
    force = stiffness * u_true + damping * rate_true
    assert np.max(np.abs(result["tire.f"] - force)) < 10 * tolerance * force[-1]
    assert np.allclose(result["tire.slip_velocity"], r * omega - v_x - rate_true,
                       atol=10 * tolerance * scale / 0.12)
    assert np.allclose(result["tire.S"], result["tire.slip_velocity"] / v_x, rtol=1e-9)
    # at the start the damper alone takes the force: b (r Omega - v_c) = F_x(kappa'(v_c))
    assert result["tire.S"][0] == pytest.approx((r * omega - rate_true[0] - v_x) / v_x, rel=1e-6)
    assert result["tire.S"][0] < 0.01 * s and result["tire.S"][-1] == pytest.approx(s, rel=1e-3)
    closes(result, 1e-7 if solver == "variable" else 2e-5)


@both_solvers
def test_compliant_wheelspin_at_low_speed_stops_with_a_clear_error(solver):
    """A launch with a torque above the grip (1500 N*m > r F_x0): past the force peak at low
    hub speed dF_x/dV'_sx falls below -b_Fx and the massless contact patch of the page's
    model has no continuous solution.  The run stops there with an error naming the block
    and the remedy, keeping the results up to that time."""
    model = driven_rig(TIRE, 1500.0, mass=400.0, drag=10.0, **COMPLIANT, **INERTIA)
    with pytest.raises(dt.SimulationError, match="no continuous solution") as info:
        model.simulate(stop_time=0.5, **SOLVERS[solver])
    assert str(info.value).startswith("tire: with compliance") and "damping" in str(info.value)
    partial = info.value.partial_result
    assert 0.003 < partial.time[-1] < 0.005
    assert np.all(np.diff(partial["tire.S"][:-1]) > 0) and partial["tire.S"][-2] < 0.1
    if solver == "variable":  # stopped at the fold itself (the fixed step is past it)
        kappa, v = partial["tire.S"][-1], partial["tire.v"][-1]
        assert 0.1 < kappa < 0.2 and 0 < v < 0.1
        d = 0.5 * (0.1 + v ** 2 / 0.1)
        slope = (peak_force(kappa + 1e-7, 3000.0) - peak_force(kappa - 1e-7, 3000.0)) / 2e-7 / d
        assert 1000.0 + slope == pytest.approx(0.05 * 1000.0, abs=5.0)


def rolling_resistance_truth(v, n, option, mu=0.015, threshold=1e-3, pressure=250e3,
                             alpha=-0.003, beta=0.97, a=84e-4, b=6.2e-4, c=1.6e-4):
    direction = np.tanh(4 * v / threshold)
    if option == "constant_coefficient":
        return mu * n * direction
    return pressure ** alpha * n ** beta * (a + b * np.abs(v) + c * v ** 2) * direction


@pytest.mark.parametrize("option", ["constant_coefficient", "pressure_and_velocity_dependent"])
def test_rolling_resistance_on_the_hub(option):
    """Rolling without slip (F_x = 0) while the speed ramps from -20 to 20 m/s: the hub force
    is the rolling resistance, against the hub velocity, continuous through zero speed."""
    r = 0.3
    values = dict(rolling_resistance="specify_rolling_resistance", resistance_model=option)
    if option == "constant_coefficient":
        values["constant_coefficient"] = 0.015
    model = kinematic_rig(TIRE, hub=("Ramp", dict(slope=40.0, initial_output=-20.0)),
                          axle=("Ramp", dict(slope=40.0 / r, initial_output=-20.0 / r)),
                          normal=3000.0, **values)
    result = model.simulate(stop_time=1.0, output_interval=1e-4, **TIGHT)
    v = result["tire.H.v"]
    expected = rolling_resistance_truth(v, 3000.0, option)
    assert np.allclose(result["tire.f"], 0.0, atol=1e-6)
    assert np.allclose(result["tire.rolling_resistance_force"], expected, rtol=1e-9, atol=1e-9)
    assert np.allclose(result["tire.H.f"], expected, rtol=1e-8, atol=1e-6)
    fast = np.argmin(np.abs(v - 20.0))
    if option == "constant_coefficient":
        assert result["tire.H.f"][fast] == pytest.approx(45.0, rel=1e-9)
    else:
        assert result["tire.H.f"][fast] == pytest.approx(
            250e3 ** -0.003 * 3000.0 ** 0.97 * (84e-4 + 6.2e-4 * 20 + 1.6e-4 * 400), rel=1e-9)
    assert np.all(result["tire.power_dissipated"] >= 0)
    assert np.allclose(result["tire.power_dissipated"], expected * v, rtol=1e-9, atol=1e-9)
    # slowly through zero speed (-2 to 2 mm/s): the tanh regularisation, no jump
    model.set("vh.slope", 4e-3)
    model.set("vh.initial_output", -2e-3)
    model.set("wa.slope", 4e-3 / r)
    model.set("wa.initial_output", -2e-3 / r)
    slow = model.simulate(stop_time=1.0, output_interval=1e-3, **TIGHT)
    v = slow["tire.H.v"]
    expected = rolling_resistance_truth(v, 3000.0, option)
    assert np.allclose(slow["tire.H.f"], expected, rtol=1e-8, atol=1e-6)
    assert np.ptp(expected) > 0.99 * 2 * np.max(np.abs(expected))  # the whole tanh is swept
    assert np.max(np.abs(np.diff(slow["tire.H.f"]))) < 0.02 * np.ptp(expected)
    model.set("n.value", -100.0)  # the wheel off the ground: no resistance and no tire force
    lifted = model.simulate(stop_time=0.1)
    assert np.all(lifted["tire.H.f"] == 0) and np.all(lifted["tire.normal_force"] == 0)


# ---- Tire (Simple) ----------------------------------------------------------------------------

@both_solvers
@pytest.mark.parametrize("options", [INERTIA, {}])
def test_simple_tire_rolls_without_slip(options, solver):
    """A constant torque accelerates the wheel and a hub mass from rest: v_H = r Omega at every
    sample, a = tau / (r m + I / r), the thrust is m a, the ideal wheel conserves power
    (t_A Omega + f_H v_H = d/dt(I Omega^2 / 2)) and the energy balance closes."""
    tau, r, mass, inertia = 120.0, 0.4, 30.0, 2.0
    options = dict(options, tire_inertia=inertia) if options else options
    result = driven_rig(SIMPLE, tau, mass=mass, drag=0.0, rolling_radius=r, **options
                        ).simulate(stop_time=1.0, **SOLVERS[solver])
    omega, v = result["tire.A.w"], result["tire.H.v"]
    assert np.allclose(v, r * omega, rtol=1e-12, atol=1e-12)
    j = inertia if options else 0.0
    a = tau / (r * mass + j / r)
    assert np.allclose(v, a * result.time, rtol=1e-9, atol=1e-10)
    assert np.allclose(result["tire.f"], mass * a, rtol=1e-9)
    assert np.allclose(result["tire.H.f"], -mass * a, rtol=1e-9)
    shaft = result["tire.A.t"] * omega + result["tire.H.f"] * v
    assert np.allclose(shaft, j * omega * a / r, rtol=1e-9, atol=1e-9)
    closes(result, 1e-9)


def test_simple_tire_compliance_without_inertia():
    """A massless compliant wheel passes the axle torque on at once (F = tau / r, the hub
    accelerating at tau / (r m) from the start) while the tire winds up as the first-order
    lag C u + b du/dt = tau / r."""
    tau, r, mass, stiffness, damping = 90.0, 0.3, 20.0, 2e4, 400.0
    result = driven_rig(SIMPLE, tau, mass=mass, drag=0.0, rolling_radius=r,
                        longitudinal_stiffness=stiffness, longitudinal_damping=damping,
                        **COMPLIANT).simulate(stop_time=0.1, output_interval=1e-3, **VARIABLE)
    t, force = result.time, tau / r
    assert np.allclose(result["tire.f"], force, rtol=1e-7)
    assert np.allclose(result["tire.v"], force / mass * t, rtol=1e-7, atol=1e-9)
    u = force / stiffness * (1 - np.exp(-stiffness * t / damping))
    assert np.max(np.abs(result["tire.u"] - u)) < 1e-6 * np.max(u)
    assert np.allclose(result["tire.A.t"], tau, rtol=1e-9)
    closes(result, 1e-7)


@both_solvers
def test_simple_tire_compliance_oscillates_as_the_closed_form(solver):
    """Axle at constant speed, hub mass from rest: the deformation obeys
    m u'' + b u' + C u = 0, u(0) = 0, u'(0) = r Omega, a damped oscillation."""
    r, omega, mass, stiffness, damping = 0.3, 20.0, 10.0, 1e4, 60.0
    model = dt.Model("oscillator")
    model.add("gr", "MechanicalRotationalReference")
    model.add("tire", SIMPLE, rolling_radius=r, longitudinal_stiffness=stiffness,
              longitudinal_damping=damping, **COMPLIANT)
    model.add("wa", "Constant", value=omega, unit="rad/s")
    model.add("sa", "IdealAngularVelocitySource")
    model.add("car", "Mass", mass=mass, initial_velocity=0.0)
    model.connect("wa.out", "sa.S")
    model.connect("sa.R", "tire.A")
    model.connect("sa.C", "gr.W")
    model.connect("tire.H", "car.M")
    result = model.simulate(stop_time=0.5, output_interval=2e-3, **SOLVERS[solver])
    t = result.time
    w_n = math.sqrt(stiffness / mass)
    zeta = damping / (2 * math.sqrt(stiffness * mass))
    w_d = w_n * math.sqrt(1 - zeta ** 2)
    u = r * omega / w_d * np.exp(-zeta * w_n * t) * np.sin(w_d * t)
    tolerance = 1e-6 if solver == "variable" else 3e-3
    assert np.max(np.abs(result["tire.u"] - u)) < tolerance * np.max(np.abs(u))
    assert np.allclose(result["tire.v"], r * omega - np.gradient(u, t), atol=0.05 * r * omega)
    assert np.allclose(result["tire.H.f"], -mass * np.gradient(result["tire.v"], t),
                       atol=0.05 * stiffness * np.max(np.abs(u)))
    assert np.allclose(result["tire.power_dissipated"],
                       damping * (r * result["tire.w"] - result["tire.v"]) ** 2, rtol=1e-9,
                       atol=1e-9)
    closes(result, 1e-6 if solver == "variable" else 5e-4)


# ---- declarations: defaults, visibility, rules ------------------------------------------------

MAGIC_DEFAULTS = {
    "parametrize_by": PEAK,
    "rated_vertical_load": 3000.0,
    "peak_longitudinal_force_at_rated_load": 3500.0,
    "slip_at_peak_force_at_rated_load": 0.10,          # 10 percent
    "magic_formula_coefficients": (10.0, 1.9, 1.0, 0.97),
    "tire_nominal_vertical_load": 4000.0,
    "magic_formula_c_coefficient_parameter": 1.685,
    "magic_formula_d_coefficient_parameters": (1.21, -0.037),
    "magic_formula_e_coefficient_parameters": (0.344, 0.095, -0.02, 0.0),
    "magic_formula_bcd_coefficient_parameters": (21.51, -0.163, 0.245),
    "magic_formula_h_coefficient_parameters": (-0.002, 0.002),
    "magic_formula_v_coefficient_parameters": (0.0, 0.0),
}
DYNAMICS_DEFAULTS = {
    "compliance": "no_compliance", "longitudinal_stiffness": 1e6, "inertia": "no_inertia",
    "tire_inertia": 1.0, "initial_velocity": 0.0,
}
ROLLING_DEFAULTS = {
    "rolling_resistance": "no_rolling_resistance", "resistance_model": "constant_coefficient",
    "constant_coefficient": 255.0, "tire_pressure": 250e3, "alpha": -0.003, "beta": 0.97,
    "coefficient_a": 84e-4, "coefficient_b": 6.2e-4, "coefficient_c": 1.6e-4,
    "rolling_resistance_velocity_threshold": 1e-3,
}


def dynamics(damping):
    values = dict(DYNAMICS_DEFAULTS)
    return {name: values[name] if name != "longitudinal_damping" else damping
            for name in ("compliance", "longitudinal_stiffness", "longitudinal_damping",
                         "inertia", "tire_inertia", "initial_velocity")}


DEFAULTS = {
    TRI: dict(MAGIC_DEFAULTS, velocity_threshold=0.1),
    TIRE: dict(MAGIC_DEFAULTS, rolling_radius=0.3, **dynamics(1000.0), **ROLLING_DEFAULTS,
               slip_calculation_velocity_threshold=0.1),
    SIMPLE: dict(rolling_radius=0.3, **dynamics(100.0)),
}
PORTS = {TRI: ["T", "H", "N", "S"], TIRE: ["A", "H", "N", "S"], SIMPLE: ["A", "H"]}


@pytest.mark.parametrize("block", [TRI, TIRE, SIMPLE])
def test_defaults_and_ports_follow_the_pages(block):
    tire = dt.Model("m").add("x", block)
    assert [d.name for d in type(tire).parameters] == list(DEFAULTS[block])
    for name, default in DEFAULTS[block].items():
        value = tire.values[name]
        if isinstance(default, str):
            assert value == default, name
        else:
            assert value == pytest.approx(default, rel=1e-12), name
    assert [p.name for p in type(tire).ports] == PORTS[block]
    assert type(tire).library == "tires"


def test_visibility_of_the_conditional_parameters():
    tire = dt.Model("m").add("x", TIRE)
    shown = {name for name in DEFAULTS[TIRE] if tire.visible(name)}
    assert shown == {"parametrize_by", "rated_vertical_load",
                     "peak_longitudinal_force_at_rated_load", "slip_at_peak_force_at_rated_load",
                     "rolling_radius", "compliance", "inertia", "rolling_resistance",
                     "slip_calculation_velocity_threshold"}
    tire.set("parametrize_by", CONSTANT)
    assert tire.visible("magic_formula_coefficients") and not tire.visible("rated_vertical_load")
    tire.set("parametrize_by", LOAD)
    assert all(tire.visible(name) for name in MAGIC_DEFAULTS if name.startswith(
        ("tire_nominal", "magic_formula_c_", "magic_formula_d", "magic_formula_e",
         "magic_formula_b", "magic_formula_h", "magic_formula_v")))
    assert not tire.visible("magic_formula_coefficients")
    tire.set("compliance", "specify_stiffness_and_damping")
    tire.set("inertia", "specify_inertia_and_initial_velocity")
    assert all(tire.visible(n) for n in ("longitudinal_stiffness", "longitudinal_damping",
                                         "tire_inertia", "initial_velocity"))
    tire.set("rolling_resistance", "specify_rolling_resistance")
    assert tire.visible("constant_coefficient") and not tire.visible("tire_pressure")
    assert tire.visible("rolling_resistance_velocity_threshold")
    tire.set("resistance_model", "pressure_and_velocity_dependent")
    assert all(tire.visible(n) for n in ("tire_pressure", "alpha", "beta", "coefficient_a",
                                         "coefficient_b", "coefficient_c"))
    assert not tire.visible("constant_coefficient")


POSITIVE = {
    TRI: ["rated_vertical_load", "peak_longitudinal_force_at_rated_load",
          "slip_at_peak_force_at_rated_load", "tire_nominal_vertical_load", "velocity_threshold"],
    TIRE: ["rolling_radius", "longitudinal_stiffness", "longitudinal_damping", "tire_inertia",
           "constant_coefficient", "tire_pressure", "coefficient_a", "coefficient_b",
           "coefficient_c", "rolling_resistance_velocity_threshold",
           "slip_calculation_velocity_threshold"],
    SIMPLE: ["rolling_radius", "longitudinal_stiffness", "longitudinal_damping", "tire_inertia"],
}


@pytest.mark.parametrize("block, name", [(b, n) for b, names in POSITIVE.items() for n in names])
@pytest.mark.parametrize("value", [0.0, -2.0])
def test_positive_rules_name_block_parameter_and_value(block, name, value):
    with pytest.raises(dt.ParameterError) as error:
        dt.Model("m").add("tire1", block, **{name: value})
    text = str(error.value)
    assert f"{block} block 'tire1'" in text and f"parameter '{name}'" in text
    assert "must be greater than zero" in text and f"got {value!r}" in text


@pytest.mark.parametrize("name, value, text", [
    ("magic_formula_coefficients", [10, 1.9, 1], "needs 4 elements, got 3"),
    ("magic_formula_d_coefficient_parameters", [1.2], "needs 2 elements, got 1"),
    ("magic_formula_e_coefficient_parameters", [1, 2, 3], "needs 4 elements, got 3"),
    ("magic_formula_bcd_coefficient_parameters", [1, 2], "needs 3 elements, got 2"),
    ("magic_formula_h_coefficient_parameters", [1, 2, 3], "needs 2 elements, got 3"),
    ("magic_formula_v_coefficient_parameters", [1], "needs 2 elements, got 1"),
    ("parametrize_by", "peak_force", "is not an option"),
    ("slip_at_peak_force_at_rated_load", "3 kg", "dimension"),
])
def test_vector_sizes_options_and_units(name, value, text):
    with pytest.raises(dt.ParameterError, match=text) as error:
        dt.Model("m").add("c", TRI, **{name: value})
    assert f"parameter '{name}'" in str(error.value)


@pytest.mark.parametrize("block, values, needed", [
    (TRI, dict(magic_formula_coefficients=[1, 2, 1, 0]), "parametrize_by: " + CONSTANT),
    (TRI, dict(parametrize_by=CONSTANT, rated_vertical_load=1e3), "parametrize_by: " + PEAK),
    (TIRE, dict(tire_nominal_vertical_load=1e3), "parametrize_by: " + LOAD),
    (TIRE, dict(tire_inertia=2.0), "inertia: specify_inertia_and_initial_velocity"),
    (TIRE, dict(longitudinal_stiffness=2e5), "compliance: specify_stiffness_and_damping"),
    (TIRE, dict(constant_coefficient=0.01), "rolling_resistance: specify_rolling_resistance"),
    (TIRE, dict(rolling_resistance="specify_rolling_resistance", tire_pressure=2e5),
     "resistance_model: pressure_and_velocity_dependent"),
    (SIMPLE, dict(initial_velocity=3.0), "inertia: specify_inertia_and_initial_velocity"),
    (SIMPLE, dict(longitudinal_damping=10.0), "compliance: specify_stiffness_and_damping"),
])
def test_hidden_parameters_are_errors_naming_the_option(block, values, needed):
    model = dt.Model("m")
    model.add("x", block, **values)
    with pytest.raises(dt.ParameterError, match="hidden by the current options") as error:
        model.check()
    assert needed in str(error.value)


def test_a_yaml_model_with_units(tmp_path):
    """The names and units of a model file: a spinning wheel put on the road, with rolling
    resistance, values given in other units."""
    text = """
format_version: 2
blocks:
  tire:
    type: TireMagicFormula
    rolling_radius: 350 mm
    slip_at_peak_force_at_rated_load: 12
    peak_longitudinal_force_at_rated_load: 4 kN
    inertia: specify_inertia_and_initial_velocity
    initial_velocity: 60 rpm
    rolling_resistance: specify_rolling_resistance
    constant_coefficient: 0.012
  car: {type: Mass, mass: 80}
  load: {type: Constant, value: 3, unit: kN}
connections:
  - [load.out, tire.N]
  - [tire.H, car.M]
simulation: {stop_time: 0.05}
"""
    path = tmp_path / "tire.yaml"
    path.write_text(text)
    model = dt.load(path)
    values = model.blocks["tire"].values
    assert values["rolling_radius"] == pytest.approx(0.35)
    assert values["slip_at_peak_force_at_rated_load"] == pytest.approx(0.12)
    assert values["peak_longitudinal_force_at_rated_load"] == pytest.approx(4000.0)
    result = model.simulate()
    assert result["tire.w"][0] == pytest.approx(2 * math.pi, rel=1e-12)
    assert result["tire.w"][-1] < 2 * math.pi and result["car.v"][-1] > 0
    assert np.allclose(result["tire.normal_force"], 3000.0)
    closes(result, 1e-5)
