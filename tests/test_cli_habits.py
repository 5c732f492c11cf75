"""Command-line habits: --set, --stop-time, --output-interval, --plot before the model path,
plot titles, exit status 2 for a missing model file, TimeTable files next to the model file,
warnings of the library and of check."""

import logging
import math
import pathlib

import numpy as np
import pytest

from drivetrain import cli
from drivetrain.results import SimulationResult

DECAY = """\
format_version: 2
name: decay
blocks:
  J: {type: Inertia, inertia: 2, initial_velocity: 10}
  d: {type: RotationalDamper, damping_coefficient: 0.5}
  ground: {type: MechanicalRotationalReference}
connections:
  - [J.I, d.R]
  - [d.C, ground.W]
simulation: {stop_time: 1.0, output_interval: 0.1, relative_tolerance: 1e-9,
             absolute_tolerance: 1e-11}
"""


def write(folder, text, name="model.yaml"):
    path = pathlib.Path(folder) / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


def table(path):
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    header = open(path, encoding="utf-8").readline().strip().split(",")
    return {name: data[:, k] for k, name in enumerate(header)}


def test_set_stop_time_and_output_interval(tmp_path, capsys):
    model, out = write(tmp_path, DECAY), tmp_path / "out.csv"
    assert cli.main(["run", str(model), "--set", "J.inertia=4", "--set",
                     "d.damping_coefficient=1 N*m/(rad/s)", "--stop-time", "2",
                     "--output-interval", "0.5", "--out", str(out)]) == 0
    columns = table(out)
    assert columns["time"].tolist() == [0.0, 0.5, 1.0, 1.5, 2.0]
    # w = w0 exp(-d t / J) with the values set on the command line
    assert np.allclose(columns["J.w"], 10 * np.exp(-columns["time"] / 4), rtol=1e-6)
    capsys.readouterr()


def test_set_null_restores_the_default(tmp_path, capsys):
    model, out = write(tmp_path, DECAY), tmp_path / "out.csv"
    assert cli.main(["run", str(model), "--set", "J.inertia=null", "--out", str(out)]) == 0
    columns = table(out)
    assert columns["J.w"][-1] == pytest.approx(10 * math.exp(-0.5 * 1.0 / 0.01), abs=1e-9)
    capsys.readouterr()


@pytest.mark.parametrize("command", ["run", "check"])
def test_set_errors(tmp_path, capsys, command):
    model = write(tmp_path, DECAY)
    assert cli.main([command, str(model), "--set", "J.inertia"]) == 2
    assert "write --set NAME=VALUE" in capsys.readouterr().err
    assert cli.main([command, str(model), "--set", "J.inertai=3"]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "unknown parameter 'inertai'" in err[0]
    assert err[0].startswith(str(model)) and "did you mean 'inertia'" in err[0]
    assert cli.main([command, str(model), "--set", "J.inertia=-1"]) == 1
    assert "greater than zero" in capsys.readouterr().err


def test_check_takes_set(tmp_path, capsys):
    model = write(tmp_path, DECAY)
    assert cli.main(["check", str(model), "--set", "d.damping_coefficient=2"]) == 0
    assert "is valid" in capsys.readouterr().out


def test_plot_before_the_model_path_with_a_title(tmp_path, capsys, monkeypatch):
    model, out = write(tmp_path, DECAY), tmp_path / "out.csv"
    calls = []
    original = SimulationResult.plot

    def spy(self, *names, path=None, title=None):
        calls.append((names, title))
        return original(self, *names, path=path, title=title)

    monkeypatch.setattr(SimulationResult, "plot", spy)
    assert cli.main(["run", "--plot", "J.w", "d.t", str(model), "--out", str(out)]) == 0
    assert calls == [(("J.w", "d.t"), "decay")]
    assert (tmp_path / "out.png").stat().st_size > 1000
    assert cli.main(["run", "--log", "J.*", str(model), "--out", str(out)]) == 0
    assert set(table(out)) == {"time", "J.w", "J.phi", "J.I.w", "J.I.t"}
    assert cli.main(["run", str(model), "--plot", str(model)]) == 2
    assert "one model file at a time" in capsys.readouterr().err


def test_plot_title_is_drawn():
    result = SimulationResult([0.0, 1.0], ["x"], ["m"], np.array([[0.0], [1.0]]), [], {})
    figure = result.plot("x", title="my model")
    assert figure._suptitle.get_text() == "my model"


def test_help_says_where_the_model_path_may_go(capsys):
    with pytest.raises(SystemExit):
        cli.build_parser().parse_args(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--set NAME=VALUE" in text and "--output-interval" in text
    assert "a name ending in .yaml, .yml or .json is the model file" in text


def test_missing_model_file_is_a_usage_error(tmp_path, capsys):
    for command in ("run", "check"):
        assert cli.main([command, str(tmp_path / "none.yaml")]) == 2
        assert "none.yaml: no such file" in capsys.readouterr().err


TABLE_MODEL = """\
format_version: 2
name: table
blocks:
  profile: {type: TimeTable, file: profile.csv}
connections: []
simulation: {stop_time: 2.0, output_interval: 0.5}
"""


def test_time_table_file_is_read_next_to_the_model(tmp_path, monkeypatch, capsys):
    folder = tmp_path / "models"
    model = write(folder, TABLE_MODEL)
    write(folder, "time,value\n0,0\n2,4\n", "profile.csv")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    out = tmp_path / "out.csv"
    assert cli.main(["run", str(model), "--out", str(out)]) == 0, capsys.readouterr().err
    columns = table(out)
    assert np.allclose(columns["profile.out"], 2.0 * columns["time"])
    # and with a model path relative to the working directory
    monkeypatch.chdir(folder)
    assert cli.main(["run", "model.yaml", "--out", str(out)]) == 0


def test_library_warnings_are_lines_of_the_model(capsys):
    with cli._warnings_shown("m.yaml"):
        logging.getLogger("drivetrain.library.couplings._belt").warning("end A lost tension")
    logging.getLogger("drivetrain").info("not shown")
    assert capsys.readouterr().err == "m.yaml: warning: end A lost tension\n"


def test_check_warns_of_unconnected_ports(tmp_path, capsys):
    model = write(tmp_path, DECAY.replace("  - [d.C, ground.W]\n", "  - [d.C, ground.W]\n"
                                          "  - [J.I, free.R]\n").replace(
        "  ground:", "  free: {type: RotationalDamper}\n  ground:"))
    assert cli.main(["check", str(model)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == [f"{model}: warning: free.C is not connected to anything (a free end "
                   "carries no torque or force)"]


def test_examples_plot_before_the_name(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert cli.main(["examples", "--plot", "inertia1.w", "First", "--out", "first.csv"]) == 0
    assert (tmp_path / "first.png").stat().st_size > 1000
    assert "First" in capsys.readouterr().out
