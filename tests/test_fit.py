"""dt.fit: parameters recovered from synthetic noisy measurements, within two standard errors."""

import numpy as np
import pandas as pd
import pytest

import drivetrain as dt
from drivetrain import ModelError, ParameterError
from drivetrain.examples import path as example_path


def oscillator(inertia=0.5, damping=0.3):
    m = dt.Model("oscillator")
    m.add("J", "Inertia", inertia=inertia, initial_velocity=1.0)
    m.add("k", "RotationalSpring", spring_rate=20.0)
    m.add("d", "RotationalDamper", damping_coefficient=damping)
    m.add("g", "MechanicalRotationalReference")
    m.connect("J.I", "k.R", "d.R")
    m.connect("k.C", "d.C", "g.W")
    return m


def measured(model, signals, stop, step, noise, seed):
    rng = np.random.default_rng(seed)
    truth = model.simulate(stop_time=stop, output_interval=step, log=signals,
                           relative_tolerance=1e-10, absolute_tolerance=1e-12)
    frame = pd.DataFrame({"time": truth.time})
    for s in signals:
        frame[s] = truth[s] + noise * rng.standard_normal(truth.time.size)
    return frame


def test_oscillator_inertia_and_damping_are_recovered():
    data = measured(oscillator(0.5, 0.3), ["J.w"], 4.0, 0.02, 0.01, seed=1)
    model = oscillator(1.0, 0.1)  # a wrong start
    fit = dt.fit(model, data, parameters={"J.inertia": (0.05, 5.0),
                                          "d.damping_coefficient": (0.01, 2.0)},
                 signals=["J.w"])
    for name, truth in (("J.inertia", 0.5), ("d.damping_coefficient", 0.3)):
        error = fit.standard_errors[name]
        assert 0 < error < 0.05 * truth
        assert abs(fit.estimates[name] - truth) < 2 * error
    # the fitted simulation and an unchanged model
    residual = fit.result["J.w"] - np.interp(fit.result.time, data["time"], data["J.w"])
    assert np.std(residual) == pytest.approx(0.01, rel=0.2)
    assert model.block_at("J").values["inertia"] == 1.0
    assert "inertia" not in model.block_at("d").explicit


def test_clutch_kinetic_friction_coefficient_from_a_csv(tmp_path):
    truth = dt.load(example_path("sdl_simple_clutch"))
    data = measured(truth, ["engine.w", "load.w"], 1.6, 0.01, 0.5, seed=7)
    csv = tmp_path / "clutch.csv"
    data.to_csv(csv, index=False)
    model = dt.load(example_path("sdl_simple_clutch"))
    model.set("clutch.kinetic_friction_coefficient", 0.2)
    fit = dt.fit(model, str(csv), parameters={"clutch.kinetic_friction_coefficient": (0.05, 0.34)},
                 signals=["engine.w", "load.w"])
    estimate = fit.estimates["clutch.kinetic_friction_coefficient"]
    error = fit.standard_errors["clutch.kinetic_friction_coefficient"]
    assert 0 < error < 0.01
    assert abs(estimate - 0.3) < 2 * error


def test_bad_fits_are_named():
    data = pd.DataFrame({"time": [0.0, 0.1, 0.2], "J.w": [1.0, 0.9, 0.8]})
    model = oscillator()
    with pytest.raises(ModelError, match="no column 'J.v'"):
        dt.fit(model, data, parameters={"J.inertia": (0.1, 1)}, signals=["J.v"])
    with pytest.raises(ParameterError, match="no parameter 'mass'"):
        dt.fit(model, data, parameters={"J.mass": (0.1, 1)}, signals=["J.w"])
    with pytest.raises(ModelError, match="low < high"):
        dt.fit(model, data, parameters={"J.inertia": (1, 0.1)}, signals=["J.w"])
    with pytest.raises(ModelError, match="cannot read"):
        dt.fit(model, "/nonexistent/data.csv", parameters={"J.inertia": (0.1, 1)},
               signals=["J.w"])
    stop = dt.Model("stop")
    stop.add("s", "RotationalHardStop")
    with pytest.raises(ParameterError, match="not a scalar number"):
        dt.fit(stop, data, parameters={"s.contact_law": (0, 1)}, signals=["J.w"])
