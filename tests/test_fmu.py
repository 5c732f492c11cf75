"""Model.export_fmu: an FMI 2.0 co-simulation FMU, simulated with FMPy against native runs.

FMPy runs in a separate Python process, as an importing tool would.  A Python host that has
unloaded a pythonfmu FMU can crash while the interpreter shuts down (objects of the unloaded
binary are collected then), so that process leaves with os._exit once its result is written."""

import pickle
import subprocess
import sys

import numpy as np
import pytest

import drivetrain as dt
from drivetrain import ModelError

fmpy = pytest.importorskip("fmpy")
pytest.importorskip("pythonfmu")


def oscillator(source="Constant"):
    """A torque on a sprung, damped inertia; the torque is a Constant (the FMU input) or, for
    the native reference of a changing input, a Step from 1 to 3 N*m at 0.5 s."""
    m = dt.Model("oscillator")
    if source == "Constant":
        m.add("torque", "Constant", value=1.0, unit="N*m")
    else:
        m.add("torque", "Step", step_time=0.5, initial_value=1.0, final_value=3.0, unit="N*m")
    m.add("src", "IdealTorqueSource")
    m.add("J", "Inertia", inertia=0.5, initial_velocity=1.0)
    m.add("k", "RotationalSpring", spring_rate=20.0)
    m.add("d", "RotationalDamper", damping_coefficient=0.3)
    m.add("g", "MechanicalRotationalReference")
    m.connect("torque.out", "src.S")
    m.connect("src.R", "J.I", "k.R", "d.R")
    m.connect("src.C", "k.C", "d.C", "g.W")
    m.log = ["J.w", "k.phi"]
    m.simulation.update(relative_tolerance=1e-10, absolute_tolerance=1e-12)
    return m


def simulate_fmu(path, **options):
    """fmpy.simulate_fmu(path, **options) in a fresh Python process."""
    script = ("import pickle, sys, fmpy\n"
              "options = pickle.loads(sys.stdin.buffer.read())\n"
              "result = fmpy.simulate_fmu(options.pop('path'), **options)\n"
              "sys.stdout.buffer.write(pickle.dumps(result))\n"
              "sys.stdout.flush()\n"
              "import os; os._exit(0)\n")
    done = subprocess.run([sys.executable, "-c", script], input=pickle.dumps(
        dict(options, path=str(path))), capture_output=True, timeout=300)
    assert done.returncode == 0, done.stderr.decode(errors="replace")[-2000:]
    return pickle.loads(done.stdout)


def close_to(fmu_result, native, name):
    expected = np.interp(fmu_result["time"], native.time, native[name])
    return np.max(np.abs(fmu_result[name] - expected)) / np.ptp(native[name])


@pytest.fixture
def fmu(tmp_path):
    return oscillator().export_fmu(tmp_path / "oscillator.fmu")


def test_the_interface_lists_parameters_inputs_and_outputs(fmu):
    description = fmpy.read_model_description(str(fmu))
    assert description.fmiVersion == "2.0" and description.coSimulation is not None
    kinds = {v.name: v.causality for v in description.modelVariables}
    assert kinds["J.inertia"] == kinds["d.damping_coefficient"] == "parameter"
    assert kinds["torque.out"] == "input"
    assert kinds["J.w"] == kinds["k.phi"] == "output"
    starts = {v.name: v.start for v in description.modelVariables}
    assert float(starts["J.inertia"]) == 0.5 and float(starts["torque.out"]) == 1.0


def test_fmpy_run_matches_the_native_run_with_a_parameter_set(fmu):
    result = simulate_fmu(fmu, stop_time=2.0, output_interval=0.01,
                          start_values={"d.damping_coefficient": 0.6},
                          output=["J.w", "k.phi"])
    native = oscillator()
    native.set("d.damping_coefficient", 0.6)
    reference = native.simulate(stop_time=2.0, output_interval=0.01)
    assert close_to(result, reference, "J.w") < 1e-6
    assert close_to(result, reference, "k.phi") < 1e-6
    # the parameter took effect: with the exported 0.3 the run differs
    unchanged = oscillator().simulate(stop_time=2.0, output_interval=0.01)
    assert close_to(result, unchanged, "J.w") > 1e-2


def test_an_input_set_through_fmpy_acts_as_a_step(fmu):
    signal = np.array([(0.0, 1.0), (0.5, 1.0), (0.5, 3.0), (2.0, 3.0)],
                      dtype=[("time", float), ("torque.out", float)])
    result = simulate_fmu(fmu, stop_time=2.0, output_interval=0.01, input=signal,
                               output=["J.w"])
    reference = oscillator("Step").simulate(stop_time=2.0, output_interval=0.01)
    assert close_to(result, reference, "J.w") < 1e-6


def test_chosen_outputs_and_bad_requests(tmp_path):
    model = oscillator()
    fmu = model.export_fmu(tmp_path / "few.fmu", outputs=["J.phi"], parameters=["J.inertia"])
    names = {v.name for v in fmpy.read_model_description(str(fmu)).modelVariables}
    assert names == {"J.inertia", "torque.out", "J.phi"}
    with pytest.raises(ModelError, match="no variable 'J.x'"):
        model.export_fmu(tmp_path / "bad.fmu", outputs=["J.x"])
    with pytest.raises(ModelError, match="must be a Constant block"):
        model.export_fmu(tmp_path / "bad.fmu", inputs=["src"])
    with pytest.raises(ModelError, match="must end in .fmu"):
        model.export_fmu(tmp_path / "bad.zip")


def test_export_fmu_on_the_command_line(tmp_path, capsys):
    from drivetrain import cli

    model = tmp_path / "decay.yaml"
    model.write_text("format_version: 2\nname: decay\nblocks:\n"
                     "  J: {type: Inertia, inertia: 1, initial_velocity: 1}\n"
                     "  d: {type: RotationalDamper, damping_coefficient: 0.5}\n"
                     "  g: {type: MechanicalRotationalReference}\n"
                     "connections: [[J.I, d.R], [d.C, g.W]]\nlog: [J.w]\n")
    out = tmp_path / "decay.fmu"
    assert cli.main(["export-fmu", str(model), "-o", str(out)]) == 0
    assert "FMU written to" in capsys.readouterr().out
    names = {v.name for v in fmpy.read_model_description(str(out)).modelVariables}
    assert {"J.w", "d.damping_coefficient"} <= names
    assert cli.main(["export-fmu", str(model), "-o", str(tmp_path / "x.zip")]) == 1
    assert "must end in .fmu" in capsys.readouterr().err


def test_an_initial_value_left_alone_stays_a_guess(tmp_path):
    """The load's initial speed is a guess that the gear overrides; exporting every parameter
    must not turn it into a requirement that conflicts with the motor's."""
    m = dt.Model("geared")
    m.add("motor", "Inertia", inertia=0.1, initial_velocity=10.0)
    m.add("gear", "SimpleGear", follower_to_base_teeth_ratio=2.0,
          friction_model="no_meshing_losses")
    m.add("load", "Inertia", inertia=1.0)
    m.add("d", "RotationalDamper", damping_coefficient=0.5)
    m.add("g", "MechanicalRotationalReference")
    m.connect("motor.I", "gear.B")
    m.connect("gear.F", "load.I", "d.R")
    m.connect("d.C", "g.W")
    m.log = ["load.w"]
    m.simulation.update(relative_tolerance=1e-10, absolute_tolerance=1e-12)
    fmu = m.export_fmu(tmp_path / "geared.fmu")
    result = simulate_fmu(fmu, stop_time=1.0, output_interval=0.01, output=["load.w"])
    native = m.simulate(stop_time=1.0, output_interval=0.01)
    assert native["load.w"][0] == pytest.approx(-5.0)
    assert close_to(result, native, "load.w") < 1e-6
