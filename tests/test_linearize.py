"""dt.linearize: StateSpace about consistent operating points, against closed forms."""

import numpy as np
import pytest

import drivetrain as dt
from drivetrain import ModelError

control = pytest.importorskip("control")


def two_inertias(J1=2.0, J2=3.0, k=50.0, c=0.7):
    m = dt.Model("two_inertias")
    m.add("J1", "Inertia", inertia=J1, initial_velocity=1.0)
    m.add("J2", "Inertia", inertia=J2)
    m.add("s", "RotationalSpring", spring_rate=k)
    m.add("d", "RotationalDamper", damping_coefficient=c)
    m.connect("J1.I", "s.R", "d.R")
    m.connect("J2.I", "s.C", "d.C")
    return m


def gear_train(N=3.0, b=2.0, Jm=0.01, Jl=0.5):
    m = dt.Model("gear_train")
    m.add("ground", "MechanicalRotationalReference")
    m.add("torque", "Constant", value=10, unit="N*m")
    m.add("src", "IdealTorqueSource")
    m.add("motor", "Inertia", inertia=Jm)
    m.add("gear", "SimpleGear", follower_to_base_teeth_ratio=N,
          friction_model="no_meshing_losses")
    m.add("load", "Inertia", inertia=Jl)
    m.add("bearing", "RotationalDamper", damping_coefficient=b)
    m.connect("torque.out", "src.S")
    m.connect("src.C", "ground.W")
    m.connect("src.R", "motor.I", "gear.B")
    m.connect("gear.F", "load.I", "bearing.R")
    m.connect("bearing.C", "ground.W")
    return m


def locked_clutch(J1=0.5, J2=2.0, b=0.3):
    m = dt.Model("locked_clutch")
    m.add("ground", "MechanicalRotationalReference")
    m.add("torque", "Constant", value=5, unit="N*m")
    m.add("src", "IdealTorqueSource")
    m.add("engine", "Inertia", inertia=J1, initial_velocity=10)
    m.add("clutch", "DiskFrictionClutch", effective_torque_radius="100 mm",
          engagement_piston_area=0.002)
    m.add("pressure", "Constant", value=1e6, unit="Pa")
    m.add("load", "Inertia", inertia=J2, initial_velocity=10)
    m.add("bearing", "RotationalDamper", damping_coefficient=b)
    m.connect("torque.out", "src.S")
    m.connect("src.C", "ground.W")
    m.connect("src.R", "engine.I", "clutch.B")
    m.connect("clutch.F", "load.I", "bearing.R")
    m.connect("bearing.C", "ground.W")
    m.connect("pressure.out", "clutch.P")
    return m


def test_two_inertia_spring_damper_eigenvalues_match_the_closed_form():
    J1, J2, k, c = 2.0, 3.0, 50.0, 0.7
    ss = dt.linearize(two_inertias(J1, J2, k, c))
    assert isinstance(ss, control.StateSpace)
    assert ss.state_labels == ["J1__w", "J1__phi", "J2__w", "J2__phi", "s__phi"]
    poles = ss.poles()
    oscillating = np.sort_complex(poles[np.abs(poles) > 1e-6])
    # relative mode: J_red s^2 + c s + k = 0 with J_red = J1 J2 / (J1 + J2)
    expected = np.sort_complex(np.roots([J1 * J2 / (J1 + J2), c, k]))
    np.testing.assert_allclose(oscillating, expected, rtol=0, atol=1e-8)
    # rigid-body mode and the two inertia angles: three integrators
    assert np.sum(np.abs(poles) < 1e-9) == 3
    # outputs default to the states
    np.testing.assert_array_equal(ss.C, np.eye(5))
    assert ss.output_labels == ss.state_labels
    assert ss.ninputs == 0


def test_gear_train_dc_gain_follows_the_ratio():
    N, b = 3.0, 2.0
    ss = dt.linearize(gear_train(N, b), inputs=["torque"], outputs=["load.w", "motor.w"])
    assert ss.input_labels == ["torque__out"]
    # the load speed is algebraic behind the gear: the states are the motor's
    assert ss.state_labels == ["motor__w", "motor__phi", "load__phi"]
    gain = ss(1e-9j).real[:, 0]  # the angle integrators are not seen by speed outputs
    np.testing.assert_allclose(gain[0], -N / b, rtol=1e-8)     # b w_F = N T, opposite sense
    np.testing.assert_allclose(gain[1] / gain[0], -N, rtol=1e-9)
    # pole: damping over inertia, both reflected to the motor
    pole = -(b / N**2) / (0.01 + 0.5 / N**2)
    np.testing.assert_allclose(sorted(ss.poles().real)[0], pole, rtol=1e-10)


def test_outputs_may_be_any_variable_with_direct_feedthrough():
    ss = dt.linearize(gear_train(), inputs=["torque.out"], outputs=["gear.F.t"])
    # follower torque on the gear from the load side: (Jl w' + b w) reflected; its D part is
    # the share of an input step that acts through the inertias at once: N Jl / (Jm N^2 + Jl)
    N, Jm, Jl = 3.0, 0.01, 0.5
    np.testing.assert_allclose(ss.D[0, 0], N * Jl / (Jm * N**2 + Jl), rtol=1e-7)


def test_a_locked_clutch_is_a_constraint_in_the_current_modes():
    J1, J2, b = 0.5, 2.0, 0.3
    ss = dt.linearize(locked_clutch(J1, J2, b), inputs=["torque"],
                      outputs=["load.w", "clutch.t"])
    # one velocity is eliminated by the lock: engine.w = load.w
    assert ss.nstates == 3 and "engine__w" not in ss.state_labels
    poles = ss.poles()
    np.testing.assert_allclose(min(poles.real), -b / (J1 + J2), rtol=1e-10)
    assert np.sum(np.abs(poles) < 1e-9) == 2
    # the pair accelerates together: w' = (T - b w) / (J1 + J2); clutch torque J2 w' + b w
    row = ss.state_labels.index("load__w")
    np.testing.assert_allclose(ss.B[row, 0], 1 / (J1 + J2), rtol=1e-10)
    np.testing.assert_allclose(ss.D[1, 0], J2 / (J1 + J2), rtol=1e-7)


def test_operating_point_from_a_result_and_time():
    model = gear_train()
    result = model.simulate(stop_time=1.0, log="all")
    at_start = dt.linearize(model, inputs=["torque"])
    later = dt.linearize(model, at=result, time=0.5, inputs=["torque"])
    np.testing.assert_allclose(later.A, at_start.A, atol=1e-12)  # a linear plant
    with pytest.raises(ModelError, match="outside the result"):
        dt.linearize(model, at=result, time=2.0)
    partial = model.simulate(stop_time=1.0, log=["load.w"])
    with pytest.raises(ModelError, match="motor.w.*log='all'"):
        dt.linearize(model, at=partial)


def test_bad_inputs_and_outputs_are_named():
    model = gear_train()
    with pytest.raises(ModelError, match="'src' is a IdealTorqueSource block.*Constant"):
        dt.linearize(model, inputs=["src"])
    with pytest.raises(ModelError, match="'nothing' is not a block.*torque"):
        dt.linearize(model, inputs=["nothing"])
    with pytest.raises(ModelError, match="output 'load.ww'.*load.w"):
        dt.linearize(model, outputs=["load.ww"])
    with pytest.raises(ModelError, match="'at' must be a time"):
        dt.linearize(model, at="now")
