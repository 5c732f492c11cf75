"""The engine end to end on networks of the basic rotational blocks: closed-form solutions,
index reduction, initial values, structural errors, energy balance and recompilation."""

import math

import numpy as np
import pytest

import drivetrain as dt
from drivetrain.core import Component, Param, Rotational, rules


def oscillator(J=2.0, k=8.0, d=0.4, w0=1.0):
    model = dt.Model("osc")
    model.add("J", "Inertia", inertia=J, initial_velocity=w0)
    model.add("k", "RotationalSpring", spring_rate=k)
    model.add("d", "RotationalDamper", damping_coefficient=d)
    model.add("g", "MechanicalRotationalReference")
    model.connect("J.I", "k.R", "d.R")
    model.connect("k.C", "d.C", "g.W")
    return model


def damped_angle(t, J=2.0, k=8.0, d=0.4, w0=1.0):
    wn = math.sqrt(k / J)
    zeta = d / (2 * math.sqrt(k * J))
    wd = wn * math.sqrt(1 - zeta * zeta)
    return w0 / wd * np.exp(-zeta * wn * t) * np.sin(wd * t)


def test_damped_oscillator_matches_closed_form():
    result = oscillator().simulate(stop_time=5.0, relative_tolerance=1e-8, absolute_tolerance=1e-10)
    error = np.max(np.abs(result["J.phi"] - damped_angle(result.time)))
    assert error < 1e-6
    # the spring's deformation is the inertia's angle, its torque k*phi acts on the network
    assert np.allclose(result["k.phi"], result["J.phi"], atol=1e-12)
    assert np.allclose(result["k.t"], 8.0 * result["k.phi"], atol=1e-9)
    assert np.allclose(result["J.I.t"], -(result["k.t"] + result["d.t"]), atol=1e-7)


def test_undamped_oscillator_keeps_amplitude():
    result = oscillator(d=0.0).simulate(stop_time=10.0, relative_tolerance=1e-9,
                                        absolute_tolerance=1e-12)
    exact = 1.0 / 2.0 * np.sin(2.0 * result.time)
    assert np.max(np.abs(result["J.phi"] - exact)) < 1e-6


@pytest.mark.parametrize("method, tolerance", [("trapezoidal", 1e-5), ("backward_euler", 5e-3)])
def test_fixed_step_oscillator(method, tolerance):
    result = oscillator().simulate(stop_time=5.0, solver="fixed", fixed_step=1e-3,
                                   local_solver=method)
    assert result.time[1] == pytest.approx(1e-3)
    assert np.max(np.abs(result["J.phi"] - damped_angle(result.time))) < tolerance


def test_backward_euler_damping_is_reported_by_energy_balance():
    """Backward Euler damps numerically: the balance shows energy lost that no damper took."""
    model = oscillator(d=0.0)
    be = model.simulate(stop_time=5.0, solver="fixed", fixed_step=1e-3,
                        local_solver="backward_euler").energy_balance()
    tr = model.simulate(stop_time=5.0, solver="fixed", fixed_step=1e-3,
                        local_solver="trapezoidal").energy_balance()
    assert tr["relative_closure"] < 1e-5
    assert be["relative_closure"] > 100 * tr["relative_closure"]
    assert be["stored"][-1] < -1e-3  # energy vanished, none was dissipated by a block
    assert np.all(be["dissipated"] == 0.0)


def torque_step_model(torque=3.0, J=0.5):
    model = dt.Model("step")
    model.add("src", "IdealTorqueSource")
    model.add("cmd", "Constant", value=torque, unit="N*m")
    model.add("J", "Inertia", inertia=J)
    model.add("g", "MechanicalRotationalReference")
    model.connect("cmd.out", "src.S")
    model.connect("src.R", "J.I")
    model.connect("src.C", "g.W")
    return model


def test_torque_on_inertia_accelerates_linearly():
    result = torque_step_model().simulate(stop_time=2.0)
    assert np.allclose(result["J.w"], 3.0 / 0.5 * result.time, rtol=1e-7, atol=1e-9)
    assert np.allclose(result["J.phi"], 0.5 * 6.0 * result.time ** 2, rtol=1e-6, atol=1e-9)
    assert np.allclose(result["src.t"], 3.0)
    balance = result.energy_balance()
    assert balance["relative_closure"] < 1e-6
    assert balance["supplied"][-1] == pytest.approx(0.5 * 0.5 * 12.0 ** 2, rel=1e-6)


def test_torque_source_on_massless_spring_chain_needs_index_reduction():
    """A source drives two springs in series ending in a damper: no inertia anywhere, so the
    spring deformations follow from the torque algebraically and the node velocities from its
    derivative (found by differentiating the equations)."""
    model = dt.Model("series")
    model.add("src", "IdealTorqueSource")
    model.add("s", "Sine", amplitude=2.0, frequency=1.0, unit="N*m")
    model.add("k1", "RotationalSpring", spring_rate=100.0)
    model.add("k2", "RotationalSpring", spring_rate=50.0)
    model.add("d", "RotationalDamper", damping_coefficient=4.0)
    model.add("g", "MechanicalRotationalReference")
    model.connect("s.out", "src.S")
    model.connect("src.C", "g.W", "d.C")
    model.connect("src.R", "k1.R")
    model.connect("k1.C", "k2.R")
    model.connect("k2.C", "d.R")
    report = model.check()
    assert report["differentiated_equations"] > 0
    result = model.simulate(stop_time=2.0, relative_tolerance=1e-8, absolute_tolerance=1e-10)
    torque = 2.0 * np.sin(2 * np.pi * result.time)
    rate = 2.0 * 2 * np.pi * np.cos(2 * np.pi * result.time)
    assert np.allclose(result["k1.t"], torque, atol=1e-6)
    assert np.allclose(result["k2.phi"], torque / 50.0, atol=1e-7)
    assert np.allclose(result["d.w"], torque / 4.0, atol=1e-6)
    # the source's velocity: damper + both springs' rates
    assert np.allclose(result["src.w"], torque / 4.0 + rate / 50.0 + rate / 100.0, atol=1e-5)


def test_changing_a_value_does_not_recompile():
    model = oscillator()
    first = model.compile()
    model.set("J.inertia", 4.0)
    model.set("k.spring_rate", "12 N*m/rad")
    assert model.compile() is first
    result = model.simulate(stop_time=3.0, relative_tolerance=1e-8, absolute_tolerance=1e-10)
    assert np.max(np.abs(result["J.phi"] - damped_angle(result.time, J=4.0, k=12.0))) < 1e-6


def test_units_are_converted():
    model = oscillator()
    model.set("J.initial_velocity", "60 rpm")
    model.set("J.inertia", {"value": 2000.0, "unit": "g*m^2"})
    result = model.simulate(stop_time=0.01)
    assert result["J.w"][0] == pytest.approx(2 * math.pi)


class RigidCoupling(Component):
    """A test block: w_B = ratio * w_F through a kinematic constraint (an ideal gear)."""

    library = "test"
    ports = (Rotational("B"), Rotational("F"))
    parameters = (Param("ratio", 2.0, "1", "Ratio", rule=rules.positive()),)

    def build(self, b):
        B, F = b.port("B"), b.port("F")
        reaction = b.constraint("reaction", B.w - b.p.ratio * F.w, "N*m")
        b.equation(B.t - reaction)
        b.equation(F.t + b.p.ratio * reaction)


def coupled(initial_1=None, initial_2=None):
    model = dt.Model("coupled")
    model.add("J1", "Inertia", inertia=1.0)
    model.add("J2", "Inertia", inertia=3.0)
    model.add("gear", RigidCoupling, ratio=2.0)
    model.add("d", "RotationalDamper", damping_coefficient=0.5)
    model.add("g", "MechanicalRotationalReference")
    model.connect("J1.I", "gear.B")
    model.connect("J2.I", "gear.F", "d.R")
    model.connect("d.C", "g.W")
    if initial_1 is not None:
        model.set("J1.initial_velocity", initial_1)
    if initial_2 is not None:
        model.set("J2.initial_velocity", initial_2)
    return model


def test_kinematic_constraint_and_initial_value_that_must_hold():
    result = coupled(initial_1=10.0).simulate(stop_time=2.0, relative_tolerance=1e-9,
                                              absolute_tolerance=1e-12)
    assert result["J1.w"][0] == pytest.approx(10.0)
    assert result["J2.w"][0] == pytest.approx(5.0)  # a guess adjusted to the constraint
    assert np.allclose(result["J1.w"], 2.0 * result["J2.w"], atol=1e-10)
    # equivalent inertia at F: 3 + 1*2^2 = 7, decay rate d/J = 0.5/7
    assert np.allclose(result["J2.w"], 5.0 * np.exp(-0.5 / 7.0 * result.time), rtol=1e-6)
    assert result.energy_balance()["relative_closure"] < 1e-6


def test_initial_value_on_the_other_side_also_holds():
    result = coupled(initial_2=4.0).simulate(stop_time=0.1)
    assert result["J1.w"][0] == pytest.approx(8.0)
    assert result["J2.w"][0] == pytest.approx(4.0)


def test_conflicting_initial_values_name_both_blocks():
    with pytest.raises(dt.InitializationError) as info:
        coupled(initial_1=10.0, initial_2=1.0).simulate(stop_time=0.1)
    message = str(info.value)
    assert "J1.initial_velocity" in message and "J2.initial_velocity" in message


def test_consistent_explicit_initial_values_are_accepted():
    result = coupled(initial_1=10.0, initial_2=5.0).simulate(stop_time=0.1)
    assert result["J2.w"][0] == pytest.approx(5.0)


# ---- structural errors ---------------------------------------------------------------------
def test_two_torque_sources_at_a_node_leave_its_motion_undetermined():
    model = dt.Model("bad")
    for name in ("a", "b"):
        model.add(name, "IdealTorqueSource")
        model.add(f"c{name}", "Constant", value=1.0, unit="N*m")
        model.connect(f"c{name}.out", f"{name}.S")
    model.add("g", "MechanicalRotationalReference")
    model.connect("a.R", "b.R")
    model.connect("a.C", "b.C", "g.W")
    with pytest.raises(dt.StructureError) as info:
        model.check()
    message = str(info.value)
    assert "the speed of node [a.R, b.R] is not determined" in message
    assert "blocks involved: a, b" in message


def test_two_references_on_one_node_over_constrain_it():
    model = dt.Model("bad")
    model.add("J", "Inertia")
    model.add("g1", "MechanicalRotationalReference")
    model.add("g2", "MechanicalRotationalReference")
    model.connect("J.I", "g1.W", "g2.W")
    with pytest.raises(dt.StructureError) as info:
        model.check()
    assert "impose more conditions than there are unknowns" in str(info.value)
    assert "g1" in str(info.value) and "g2" in str(info.value)


def test_conserving_ports_of_different_domains_cannot_be_joined():
    model = dt.Model("bad")
    model.add("J", "Inertia")
    model.add("ref", "MechanicalRotationalReference")
    model.add("c", "Constant")
    model.connect("J.I", "c.out")
    with pytest.raises(dt.ConnectionError) as info:
        model.check()
    assert "J.I" in str(info.value) and "c.out" in str(info.value)


def test_unconnected_signal_input_is_an_error():
    model = dt.Model("bad")
    model.add("src", "IdealTorqueSource")
    model.add("J", "Inertia")
    model.connect("src.R", "J.I")
    with pytest.raises(dt.ConnectionError) as info:
        model.check()
    assert "src.S" in str(info.value) and "not connected" in str(info.value)


def test_unknown_names_get_close_matches():
    model = dt.Model("bad")
    with pytest.raises(dt.ModelError, match="did you mean Inertia"):
        model.add("J", "Inertai")
    model.add("J", "Inertia")
    with pytest.raises(dt.ParameterError, match="did you mean 'inertia'"):
        model.set("J.inerta", 1.0)
    with pytest.raises(dt.ConnectionError, match="no port 'i'"):
        model.connect("J.i", "J.I")
    with pytest.raises(dt.ConnectionError, match="unknown block 'K'"):
        model.connect("K.I", "J.I")


def test_parameter_rules_and_units_are_checked():
    model = dt.Model("bad")
    with pytest.raises(dt.ParameterError) as info:
        model.add("J", "Inertia", inertia=0.0)
    assert "'J'" in str(info.value) and "inertia" in str(info.value)
    assert "greater than zero" in str(info.value)
    with pytest.raises(dt.ParameterError, match="dimension"):
        model.add("J", "Inertia", inertia="3 m")
    with pytest.raises(dt.ParameterError, match="finite"):
        model.add("J", "Inertia", inertia=float("nan"))


@pytest.mark.parametrize("settings, text", [
    ({"stop_time": -1}, "stop_time"), ({"solver": "euler"}, "solver"),
    ({"fixed_step": 0}, "fixed_step"), ({"local_solver": "rk4"}, "local_solver"),
    ({"nonlinear_iterations": 0}, "nonlinear_iterations"), ({"stop_tme": 1}, "did you mean"),
])
def test_simulation_settings_are_validated(settings, text):
    with pytest.raises(dt.ModelError, match=text):
        oscillator().simulate(**settings)


class Overspeed(Component):
    """A test block that stops the run when its port turns faster than a limit."""

    library = "test"
    ports = (Rotational("I"),)
    parameters = (Param("limit", 5.0, "rad/s", "Limit"),)

    def build(self, b):
        b.equation(b.port("I").t)
        b.fail_if(b.port("I").w - b.p.limit, "speed above the limit")


def test_failure_during_run_keeps_results_up_to_it():
    model = torque_step_model(torque=3.0, J=0.5)  # w = 6 t
    model.add("guard", Overspeed, limit=3.0)
    model.connect("guard.I", "J.I")
    with pytest.raises(dt.SimulationError) as info:
        model.simulate(stop_time=2.0)
    assert "guard" in str(info.value) and "speed above the limit" in str(info.value)
    partial = info.value.partial_result
    assert partial is not None and partial.time[-1] == pytest.approx(0.5, abs=1e-3)
    assert partial["J.w"][-1] == pytest.approx(3.0, rel=1e-3)


def test_no_consistent_state_after_an_event_keeps_results_up_to_it(monkeypatch):
    # a state that cannot be made consistent after an event (forced here at the torque step
    # at t = 0.5 s) stops the run as a SimulationError that keeps the rows before it; at the
    # start, with nothing computed yet, it stays an InitializationError
    from drivetrain.solve.runtime import Runtime

    def refuse(self, t, y, yp, keep_required=False):
        raise dt.InitializationError(f"no consistent state at t = {t:g} s (test)")

    model = dt.Model("stepped")
    model.add("src", "IdealTorqueSource")
    model.add("g", "MechanicalRotationalReference")
    model.add("J", "Inertia", inertia=0.5)
    model.add("T", "Step", step_time=0.5, initial_value=0.0, final_value=3.0, unit="N*m")
    model.connect("T.out", "src.S")
    model.connect("src.R", "J.I")
    model.connect("src.C", "g.W")
    monkeypatch.setattr(Runtime, "project", refuse)
    with pytest.raises(dt.SimulationError, match="no consistent state at t = 0.5 s") as info:
        model.simulate(stop_time=1.0)
    assert info.value.partial_result.time[-1] == pytest.approx(0.5, abs=2e-3)
    monkeypatch.setattr(Runtime, "initialize", lambda self, recorder: refuse(self, 0, 0, 0))
    with pytest.raises(dt.InitializationError, match="t = 0 s") as info:
        model.simulate(stop_time=1.0)
    assert not isinstance(info.value, dt.SimulationError)


def test_energy_balance_of_a_driven_network():
    model = dt.Model("driven")
    model.add("src", "IdealTorqueSource")
    model.add("s", "Sine", amplitude=5.0, frequency=2.0, unit="N*m")
    model.add("J1", "Inertia", inertia=0.2)
    model.add("k", "RotationalSpring", spring_rate=200.0)
    model.add("J2", "Inertia", inertia=0.5)
    model.add("d", "RotationalDamper", damping_coefficient=0.8)
    model.add("g", "MechanicalRotationalReference")
    model.connect("s.out", "src.S")
    model.connect("src.R", "J1.I", "k.R")
    model.connect("k.C", "J2.I", "d.R")
    model.connect("src.C", "d.C", "g.W")
    variable = model.simulate(stop_time=3.0, relative_tolerance=1e-9, absolute_tolerance=1e-12)
    assert variable.energy_balance()["relative_closure"] < 1e-6
    fixed = model.simulate(stop_time=3.0, solver="fixed", fixed_step=1e-3,
                           local_solver="trapezoidal")
    assert fixed.energy_balance()["relative_closure"] < 1e-3
    assert np.max(np.abs(np.interp(fixed.time, variable.time, variable["J2.w"])
                         - fixed["J2.w"])) < 1e-2 * np.ptp(variable["J2.w"])


def test_result_layout_and_csv(tmp_path):
    result = oscillator().simulate(stop_time=1.0, output_interval=0.01)
    assert len(result) == 101 and result.time[-1] == pytest.approx(1.0)
    for name in ("J.w", "J.phi", "J.I.w", "J.I.t", "k.phi", "k.t", "d.w", "d.t"):
        assert name in result.names
    path = result.to_csv(tmp_path / "out.csv")
    header = open(path).readline().strip().split(",")
    assert header[0] == "time" and header[1:] == result.names
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    assert np.allclose(data[:, 1 + result.names.index("J.phi")], result["J.phi"], rtol=1e-15)
    frame = result.to_dataframe()
    assert list(frame.columns) == result.names and frame.index.name == "time"
    assert np.array_equal(frame.index, result.time)
    logged = oscillator().simulate(stop_time=0.1, log=["J.*"])
    assert set(logged.names) == {"J.w", "J.phi", "J.I.w", "J.I.t"}
