"""dt.sweep: grids and given points in local processes and on a Dask LocalCluster."""

import logging
import math

import numpy as np
import pytest

import drivetrain as dt
from drivetrain import ModelError, ParameterError


def decay():
    """J w' = -b w: w(t) = w0 exp(-b t / J)."""
    m = dt.Model("decay")
    m.add("J", "Inertia", inertia=1.0, initial_velocity=1.0)
    m.add("d", "RotationalDamper", damping_coefficient=0.5)
    m.add("g", "MechanicalRotationalReference")
    m.connect("J.I", "d.R")
    m.connect("d.C", "g.W")
    return m


def test_grid_in_local_processes_matches_the_closed_form():
    grid = {"d.damping_coefficient": [0.1, 0.2, 0.4], "J.inertia": [1.0, 2.0]}
    sweep = dt.sweep(decay(), grid, processes=2, stop_time=1.0, log=["J.w"], progress=False)
    assert len(sweep) == 6
    frame = sweep.to_dataframe()
    assert list(frame.columns) == ["d.damping_coefficient", "J.inertia", "status", "error",
                                   "seconds", "J.w"]
    # the full grid, the last name varying fastest
    assert frame["d.damping_coefficient"].tolist() == [0.1, 0.1, 0.2, 0.2, 0.4, 0.4]
    assert frame["J.inertia"].tolist() == [1.0, 2.0] * 3
    assert (frame["status"] == "ok").all()
    expected = np.exp(-frame["d.damping_coefficient"] / frame["J.inertia"])
    np.testing.assert_allclose(frame["J.w"], expected, rtol=1e-5)
    # each variant's full result, as simulate() gives it
    result = sweep[4]
    np.testing.assert_allclose(result["J.w"], np.exp(-0.4 * result.time), rtol=1e-5)
    # the model itself is unchanged
    model = decay()
    dt.sweep(model, grid, processes=1, stop_time=0.1, progress=False)
    assert model.block_at("d").values["damping_coefficient"] == 0.5


def test_a_failing_variant_is_a_row_with_its_error_and_the_others_go_on():
    points = [{"d.damping_coefficient": 0.3}, {"d.damping_coefficient": -1.0},
              {"d.damping_coefficient": "0.6 N*m*s/rad"}, {"J.inertia": "3 m"}]
    sweep = dt.sweep(decay(), points, processes=2, stop_time=1.0, log=["J.w"], progress=False)
    frame = sweep.to_dataframe(summaries={"peak": lambda r: np.max(np.abs(r["J.w"]))})
    assert frame["status"].tolist() == ["ok", "failed", "ok", "failed"]
    assert "damping_coefficient" in frame["error"][1]
    assert "inertia" in frame["error"][3] and "'m'" in frame["error"][3]
    np.testing.assert_allclose(frame["J.w"][[0, 2]], np.exp([-0.3, -0.6]), rtol=1e-5)
    assert math.isnan(frame["J.w"][1]) and frame["peak"][0] == pytest.approx(1.0)
    assert set(sweep.errors) == {1, 3}
    with pytest.raises(ModelError, match="variant 1 .*failed"):
        sweep[1]


def test_a_structural_option_gets_its_own_compiled_system():
    m = dt.Model("stop")
    m.add("J", "Inertia", inertia=1.0, initial_velocity=1.0)
    m.add("stop", "RotationalHardStop", upper_bound=0.05, lower_bound=-0.05,
          contact_stiffness=1e4, contact_damping=50)
    m.add("g", "MechanicalRotationalReference")
    m.connect("J.I", "stop.R")
    m.connect("stop.C", "g.W")
    sweep = dt.sweep(m, {"stop.contact_law": ["spring_damper", "no_pull"]}, processes=1,
                     stop_time=0.3, log=["J.w"], progress=False)
    frame = sweep.to_dataframe()
    assert (frame["status"] == "ok").all()
    # the damping part pulls back on separation only with spring_damper: the speeds differ
    assert abs(frame["J.w"][0] - frame["J.w"][1]) > 1e-3


def test_bad_sweeps_are_named_before_anything_runs():
    with pytest.raises(ParameterError, match="'d.damping'.*did you mean d.damping_coefficient"):
        dt.sweep(decay(), {"d.damping": [1, 2]}, progress=False)
    with pytest.raises(ModelError, match="must be a list"):
        dt.sweep(decay(), {"d.damping_coefficient": 0.3}, progress=False)
    with pytest.raises(ModelError, match="unknown setting 'stop'"):
        dt.sweep(decay(), {"d.damping_coefficient": [0.3]}, stop=1.0, progress=False)
    with pytest.raises(ModelError, match="processes"):
        dt.sweep(decay(), {"d.damping_coefficient": [0.3]}, processes=0, progress=False)


def test_dask_local_cluster_runs_the_variants_without_recompiling(tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed")
    # the workers get an empty cache folder: a worker that compiled the model would leave its
    # compiled system there
    monkeypatch.setenv("DRIVETRAIN_CACHE", str(tmp_path))
    model = decay()
    model.compile(use_cache=False)
    grid = {"d.damping_coefficient": [0.1, 0.2, 0.3, 0.4, 0.5], "J.inertia": [1.0, 2.0]}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None,
                                  silence_logs=logging.CRITICAL) as cluster, \
            distributed.Client(cluster) as client:
        sweep = dt.sweep(model, grid, client=client, stop_time=1.0, log=["J.w"],
                         progress=False)
        workers = client.run(lambda: __import__("os").getpid())
    assert len(workers) == 2
    frame = sweep.to_dataframe()
    assert (frame["status"] == "ok").all()
    expected = np.exp(-frame["d.damping_coefficient"] / frame["J.inertia"])
    np.testing.assert_allclose(frame["J.w"], expected, rtol=1e-5)
    assert not list(tmp_path.glob("system_*.pkl"))
    local = dt.sweep(model, grid, processes=1, stop_time=1.0, log=["J.w"], progress=False)
    np.testing.assert_array_equal(local.to_dataframe()["J.w"], frame["J.w"])


def test_sweep_on_the_command_line(tmp_path, capsys):
    import pandas as pd

    from drivetrain import cli

    model = tmp_path / "decay.yaml"
    model.write_text("format_version: 2\nname: decay\nblocks:\n"
                     "  J: {type: Inertia, inertia: 1, initial_velocity: 1}\n"
                     "  d: {type: RotationalDamper, damping_coefficient: 0.5}\n"
                     "  g: {type: MechanicalRotationalReference}\n"
                     "connections: [[J.I, d.R], [d.C, g.W]]\nsimulation: {stop_time: 1}\n"
                     "log: [J.w]\n")
    out = tmp_path / "sweep.parquet"
    assert cli.main(["sweep", str(model), "--vary", "d.damping_coefficient=0.1:0.3:3",
                     "--vary", "J.inertia=1,2 kg*m^2", "--processes", "1",
                     "--out", str(out)]) == 0
    assert "6 variants, 6 ok, 0 failed" in capsys.readouterr().out
    frame = pd.read_parquet(out)
    assert len(frame) == 6 and set(frame["status"]) == {"ok"}
    np.testing.assert_allclose(frame["J.w"][:2], np.exp([-0.1, -0.05]), rtol=1e-5)
    # a failing variant: the table is still written, the exit status says so
    assert cli.main(["sweep", str(model), "--vary", "d.damping_coefficient=0.1,-1",
                     "--processes", "1", "--out", str(tmp_path / "s.csv")]) == 1
    captured = capsys.readouterr()
    assert "variant 1:" in captured.err and "damping_coefficient" in captured.err
    assert len(pd.read_csv(tmp_path / "s.csv")) == 2
    # usage errors
    assert cli.main(["sweep", str(model), "--vary", "nothing"]) == 2
    assert cli.main(["sweep", str(model), "--vary", "J.inertia=1", "--out", "x.txt"]) == 2


def test_the_progress_bar_counts_finished_and_failed_variants():
    import io

    from drivetrain.analysis.sweep import Outcome, SweepProgress

    stream = io.StringIO()
    bar = SweepProgress(4, stream=stream)
    bar.add([Outcome(0, {}, None, None, 0.1), Outcome(1, {}, None, "bad value", 0.1)])
    assert stream.getvalue().endswith("2/4 variants, 1 failed ")
    assert "[" + "#" * 15 + "." * 15 + "]" in stream.getvalue()
    bar.close()
    assert stream.getvalue().endswith("\r")
