"""The drivetrain command line, run as a user runs it: in a subprocess.

Each error path checks the exit status (1 model/simulation error, 2 usage error) and the exact
number of lines on stderr, and that no traceback ever appears.
"""

import json
import os
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import drivetrain as dt
from drivetrain import cli
from drivetrain.library import catalog

SHARED = pathlib.Path(__file__).resolve().parents[1].parent / "shared"

OSCILLATOR = """\
format_version: 2
name: spring_mass
blocks:
  J: {type: Inertia, inertia: 2, initial_velocity: 10}
  k: {type: RotationalSpring, spring_rate: 50}
  d: {type: RotationalDamper, damping_coefficient: 0.5}
  ground: {type: MechanicalRotationalReference}
connections:
  - [J.I, k.R, d.R]
  - [k.C, d.C, ground.W]
simulation: {stop_time: 0.5, output_interval: 0.01}
"""

DIVERGING = """\
format_version: 2
name: runaway
blocks:
  i: {type: Integrator, initial_output: 1}
connections: [[i.out, i.in]]
simulation: {stop_time: 1000, solver: fixed, fixed_step: 0.5}
"""


def drivetrain(*args, cwd=None, timeout=120):
    """Run ``python -m drivetrain.cli ARGS``; returns (exit status, stdout, stderr lines)."""
    done = subprocess.run([sys.executable, "-m", "drivetrain.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=timeout,
                          env=dict(os.environ))
    assert "Traceback" not in done.stderr and "Traceback" not in done.stdout, done.stderr
    return done.returncode, done.stdout, done.stderr.splitlines()


def write(tmp_path, text, name="model.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def expect_problem(result, status, *parts, lines=1, prefix=None):
    code, out, err = result
    assert code == status, (code, out, err)
    assert len(err) == lines, err
    for part in parts:
        assert any(part in line for line in err), (part, err)
    if prefix is not None:
        assert all(line.startswith(str(prefix)) for line in err), err


# ---- model errors through `run` and `check` (exit 1) --------------------------------------
@pytest.mark.parametrize("text, parts", [
    (OSCILLATOR.replace("Inertia,", "Inertai,"), ["block 'J'", "unknown block type 'Inertai'",
                                                  "did you mean Inertia"]),
    (OSCILLATOR.replace("inertia: 2", "inertai: 2"), ["Inertia block 'J'", "'inertai'",
                                                      "did you mean 'inertia'"]),
    (OSCILLATOR.replace("initial_velocity: 10", "initial_velocity: 10 m"),
     ["parameter 'initial_velocity'", "unit 'm'", "[length]"]),
    (OSCILLATOR.replace("inertia: 2", "inertia: -2"), ["parameter 'inertia'",
                                                       "greater than zero"]),
    (OSCILLATOR.replace("k.R, d.R", "k.RR, d.R"), ["connections, entry 1",
                                                   "RotationalSpring block 'k'", "no port 'RR'",
                                                   "did you mean 'R'"]),
    (OSCILLATOR.replace("stop_time: 0.5", "stop_tme: 0.5"), ["simulation",
                                                            "did you mean 'stop_time'"]),
    (OSCILLATOR.replace("stop_time: 0.5", "stop_time: 0.5, solver: fxed"),
     ["simulation, solver", "did you mean 'fixed'"]),
    (OSCILLATOR.replace("format_version: 2", "format_version: 1"),
     ["first-generation", "drivetrain update"]),
    (OSCILLATOR.replace("inertia: 2,", "inertia: 2 ,,"),
     ["line 4, column", "YAML syntax error"]),
    ("format_version: 2\nsubsystems:\n  A: {blocks: {b: {type: B}}}\n"
     "  B: {blocks: {a: {type: A}}}\nblocks: {x: {type: A}}\n",
     ["subsystem cycle A -> B -> A"]),
])
@pytest.mark.parametrize("command", ["run", "check"])
def test_model_errors_exit_1_with_one_line(tmp_path, command, text, parts):
    path = write(tmp_path, text)
    expect_problem(drivetrain(command, path), 1, *parts, prefix=path)


def test_several_problems_one_line_each(tmp_path):
    path = write(tmp_path, OSCILLATOR.replace("inertia: 2", "inertia: -2").replace(
        "Damper,", "Dampr,").replace("stop_time", "stop_tim"))
    expect_problem(drivetrain("check", path), 1, "'inertia'", "'RotationalDampr'", "'stop_tim'",
                   lines=3, prefix=path)


def test_missing_file_is_a_usage_error(tmp_path):
    for command in ("run", "check"):
        expect_problem(drivetrain(command, tmp_path / "none.yaml"), 2, "none.yaml: no such file")


def test_check_reports_structure_errors(tmp_path):
    unconnected = write(tmp_path, "format_version: 2\nblocks:\n  src: {type: IdealTorqueSource}\n"
                        "  J: {type: Inertia}\n  g: {type: MechanicalRotationalReference}\n"
                        "connections: [[src.R, J.I], [src.C, g.W]]\n", "unconnected.yaml")
    expect_problem(drivetrain("check", unconnected), 1, "src.S", "not connected",
                   prefix=unconnected)
    mixed = write(tmp_path, "format_version: 2\nblocks:\n  J: {type: Inertia}\n"
                  "  M: {type: Mass}\nconnections: [[J.I, M.M]]\n", "mixed.yaml")
    expect_problem(drivetrain("check", mixed), 1, "different domains", prefix=mixed)


def test_check_valid_model(tmp_path):
    code, out, err = drivetrain("check", write(tmp_path, OSCILLATOR))
    assert code == 0 and err == []
    assert "is valid" in out
    report = {line.rsplit(None, 1)[0].strip(): line.rsplit(None, 1)[1]
              for line in out.splitlines()[1:]}
    assert report["degrees of freedom"] == "3" and report["states"] == "3"
    assert "equations" in report and "switched constraints" in report


def test_simulation_error_writes_partial_results(tmp_path):
    path = write(tmp_path, DIVERGING)
    out = tmp_path / "partial.csv"
    code, stdout, err = drivetrain("run", path, "--out", out)
    expect_problem((code, stdout, err), 1, "fixed-step solver diverged", "results up to t =",
                   prefix=path)
    first = out.read_text().splitlines()[0]
    assert first.startswith("# stopped: ") and "fixed-step solver diverged" in first
    data = np.loadtxt(out, delimiter=",", skiprows=2)
    assert data.shape[0] > 100 and data[-1, 0] < 1000
    assert np.all(np.isfinite(data))
    variable = drivetrain("run", path, "--solver", "variable", "--out", tmp_path / "v.csv")
    expect_problem(variable, 1, "variable-step solver failed", prefix=path)


def test_unknown_plot_variable(tmp_path):
    path = write(tmp_path, OSCILLATOR)
    expect_problem(drivetrain("run", path, "--plot", "J.ww"), 1, "--plot 'J.ww'",
                   "did you mean J.w", prefix=path)


def test_cannot_write_output(tmp_path):
    path = write(tmp_path, OSCILLATOR)
    expect_problem(drivetrain("run", path, "--out", tmp_path / "no" / "dir.csv"), 1,
                   "cannot write", prefix=path)


def test_stop_time_override_is_validated(tmp_path):
    path = write(tmp_path, OSCILLATOR)
    expect_problem(drivetrain("run", path, "--stop-time", "-1"), 1, "stop_time", prefix=path)


# ---- usage errors (exit 2) ----------------------------------------------------------------
@pytest.mark.parametrize("args, part", [
    (["run", "MODEL", "--out", "x.txt"], "cannot tell the format of 'x.txt'"),
    (["run", "MODEL", "--solver", "euler"], "invalid choice: 'euler'"),
    (["run", "MODEL", "--stop-time", "soon"], "invalid float value: 'soon'"),
    (["run", "MODEL", "--format", "mat"], "--format needs --out"),
    (["run"], "name the model file"),
    ([], "name a command"),
    (["simulate"], "invalid choice: 'simulate'"),
    (["examples", "Oscilator"], "did you mean 'Oscillator'"),
    (["examples", "--list", "Oscillator"], "either --list or"),
    (["update", "MODEL", "-o", "MODEL"], "same file as an input"),
])
def test_usage_errors_exit_2(tmp_path, args, part):
    model = write(tmp_path, OSCILLATOR)
    code, out, err = drivetrain(*[model if a == "MODEL" else a for a in args], cwd=tmp_path)
    assert code == 2, (code, out, err)
    assert any(part in line for line in err), err
    if args[:1] == ["update"]:
        assert len(err) == 1


# ---- run: outputs, formats, log patterns, plots -------------------------------------------
def test_run_formats_round_trip(tmp_path):
    import pandas as pd
    import scipy.io

    path = write(tmp_path, OSCILLATOR)
    for name in ("r.csv", "r.parquet", "r.mat", "r.data"):
        extra = ["--format", "parquet"] if name == "r.data" else []
        code, out, err = drivetrain("run", path, "--out", tmp_path / name, *extra)
        assert code == 0 and err == [], err
        assert "spring_mass:" in out and "function evaluations" in out and "events" in out
        assert "wall time" in out and f"results in {tmp_path / name}" in out
    csv = pd.read_csv(tmp_path / "r.csv")
    assert list(csv.columns[:1]) == ["time"] and "J.w" in csv.columns and "k.phi" in csv.columns
    for parquet in ("r.parquet", "r.data"):
        frame = pd.read_parquet(tmp_path / parquet)
        assert list(frame.columns) == list(csv.columns)
        np.testing.assert_allclose(frame.to_numpy(), csv.to_numpy(), rtol=1e-15, atol=0)
    mat = scipy.io.loadmat(tmp_path / "r.mat")
    for column in csv.columns:
        np.testing.assert_allclose(mat[column.replace(".", "__")][:, 0], csv[column].to_numpy(),
                                   rtol=1e-15, atol=0)


def test_result_exports_in_process(tmp_path):
    import pandas as pd
    import pyarrow.parquet as pq
    import scipy.io

    model = dt.load(write(tmp_path, OSCILLATOR))
    result = model.simulate()
    result.to_csv(tmp_path / "a.csv")
    result.to_parquet(tmp_path / "a.parquet")
    result.to_mat(tmp_path / "a.mat")
    frame = pd.read_parquet(tmp_path / "a.parquet")
    assert list(frame.columns) == ["time"] + result.names
    np.testing.assert_array_equal(frame["J.w"].to_numpy(), result["J.w"])
    units = json.loads(pq.read_schema(tmp_path / "a.parquet").metadata[b"drivetrain.units"])
    assert units["time"] == "s" and units["J.w"] == "rad/s" and units["k.t"] == "N*m"
    mat = scipy.io.loadmat(tmp_path / "a.mat")
    np.testing.assert_array_equal(mat["time"][:, 0], result.time)
    np.testing.assert_array_equal(mat["J__I__w"][:, 0], result["J.I.w"])
    assert not [p for p in os.listdir(tmp_path) if ".tmp" in p]   # temporary files are gone


def test_log_patterns_select_columns(tmp_path):
    import pandas as pd

    path = write(tmp_path, OSCILLATOR)
    code, _, err = drivetrain("run", path, "--out", tmp_path / "l.csv", "--log", "J.*", "k.t")
    assert code == 0 and err == []
    assert list(pd.read_csv(tmp_path / "l.csv").columns) == ["time", "J.I.w", "J.I.t", "J.w",
                                                             "J.phi", "k.t"]
    code, _, err = drivetrain("run", path, "--out", tmp_path / "m.csv", "--log", "J.w",
                              "--log", "nothing.*")
    assert code == 0
    assert err == [f"{path}: warning: log pattern 'nothing.*' matches no variable"]
    assert list(pd.read_csv(tmp_path / "m.csv").columns) == ["time", "J.w"]
    model_log = write(tmp_path, OSCILLATOR + "log: [d.*]\n", "logged.yaml")
    code, _, _ = drivetrain("run", model_log, "--out", tmp_path / "n.csv")
    assert code == 0
    assert list(pd.read_csv(tmp_path / "n.csv").columns)[1:] == [
        "d.R.w", "d.R.t", "d.C.w", "d.C.t", "d.w", "d.t"]


def test_plot_writes_png(tmp_path):
    path = write(tmp_path, OSCILLATOR)
    code, out, err = drivetrain("run", path, "--out", tmp_path / "p.csv", "--log", "J.w",
                                "--plot", "J.w", "k.t", "J.phi")
    assert code == 0 and err == [], err
    image = tmp_path / "p.png"
    assert f"plot in {image}" in out
    assert image.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and image.stat().st_size > 10000
    code, out, err = drivetrain("run", path, "--plot", "J.w", cwd=tmp_path)
    assert code == 0 and (tmp_path / "model.png").exists()


def test_result_plot_one_subplot_per_unit(tmp_path):
    model = dt.load(write(tmp_path, OSCILLATOR))
    result = model.simulate()
    figure = result.plot("J.w", "d.w", "k.t")
    try:
        labels = [ax.get_ylabel() for ax in figure.axes]
        assert labels == ["[rad/s]", "[N*m]"]
        assert figure.axes[-1].get_xlabel() == "time [s]"
    finally:
        import matplotlib.pyplot as plt

        plt.close(figure)
    with pytest.raises(KeyError, match="did you mean"):
        result.plot("J.ww")


def test_oscillator_matches_the_reference(tmp_path):
    reference = SHARED / "reference" / "Oscillator.yaml"
    tool = SHARED / "tools" / "compare_reference.py"
    if not reference.exists() or not tool.exists():
        pytest.skip("../shared/reference is not present")
    missing = {"Mass", "TranslationalSpring", "TranslationalDamper", "IdealForceSource",
               "MechanicalTranslationalReference", "Sine"} - set(catalog.entries())
    if missing:
        pytest.skip(f"blocks not written yet: {', '.join(sorted(missing))}")
    out = tmp_path / "x.csv"
    code, stdout, err = drivetrain("run", reference, "--out", out)
    assert code == 0, err
    compared = subprocess.run([sys.executable, str(tool),
                               str(SHARED / "reference" / "Oscillator.compare.json"), str(out)],
                              capture_output=True, text=True, timeout=60)
    assert compared.returncode == 0, compared.stdout + compared.stderr


# ---- blocks, describe, version, examples --------------------------------------------------
def test_version_and_blocks_import_nothing_heavy():
    probe = ("import sys, contextlib, io\n"
             "from drivetrain import cli\n"
             "with contextlib.redirect_stdout(io.StringIO()):\n"
             "    assert cli.main(['blocks']) == 0\n"
             "    assert cli.main(['blocks', '--json']) == 0\n"
             "    assert cli.main(['--version']) == 0\n"
             "heavy = sorted({'casadi', 'numpy', 'pint', 'yaml', 'scipy', 'numba', 'pandas'}"
             " & set(sys.modules))\n"
             "print(heavy)\n")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
    code, out, err = drivetrain("--version")
    assert code == 0 and out.strip() == f"drivetrain {dt.__version__}"


def test_blocks_lists_every_type():
    code, out, err = drivetrain("blocks")
    assert code == 0 and err == []
    rows = dict(line.split() for line in out.splitlines())
    assert rows == {name: folder for name, (_, folder) in catalog.entries().items()}
    code, out, _ = drivetrain("blocks", "--json")
    listed = json.loads(out)
    assert {row["type"] for row in listed} == set(catalog.entries())
    assert {"type": "Inertia", "library": "foundation/rotational"} in listed


def test_describe_inertia():
    code, out, err = drivetrain("describe", "Inertia", "--json")
    assert code == 0 and err == []
    info = json.loads(out)
    assert info["type"] == "Inertia" and info["library"] == "foundation/rotational"
    assert info["ports"][0]["name"] == "I" and info["ports"][0]["domain"] == "rotational"
    inertia = {p["name"]: p for p in info["parameters"]}["inertia"]
    assert inertia["default"] == 0.01 and inertia["unit"] == "kg*m^2"
    assert inertia["rule"] == "must be greater than zero" and inertia["visible_when"] == "always"
    assert {"name": "w", "unit": "rad/s"} in info["variables"]
    assert {"name": "phi", "unit": "rad"} in info["variables"]
    code, out, err = drivetrain("describe", "RotationalHardStop")
    assert code == 0
    assert "contact_law" in out and "options: spring_damper, no_pull" in out
    assert "default 1e+06, unit N*m/rad" in out and "mode" in out


def test_describe_unknown_type():
    expect_problem(drivetrain("describe", "Inertai"), 1, "unknown block type 'Inertai'",
                   "did you mean Inertia")


def test_describe_never_crashes_on_any_block(capsys):
    for name in catalog.all_types():
        for extra in ([], ["--json"]):
            assert cli.main(["describe", name, *extra]) == 0, name
            out, err = capsys.readouterr()
            assert name in out and "internal error" not in err, (name, err)
        info = cli.describe_block(name)
        assert info["variables"] or info["notes"] or not info["ports"], name


def test_examples_list_marks_unavailable_ones():
    from drivetrain import examples

    code, out, err = drivetrain("examples", "--list")
    assert code == 0 and err == []
    lines = out.splitlines()
    assert [line.split()[0] for line in lines] == examples.names()
    assert examples.names()[:3] == ["Oscillator", "First", "CoupledClutches"]
    for line, name in zip(lines, examples.names()):
        assert examples.description(name) in line
        missing = examples.missing_blocks(name)
        assert ("not available yet" in line) == bool(missing)
        for block in missing:
            assert block in line
    assert drivetrain("examples")[1] == out


def test_run_an_example(tmp_path):
    code, out, err = drivetrain("examples", "oscillator", "--out", tmp_path / "o.csv")
    assert code == 0 and err == []
    assert out.startswith("Oscillator:") and (tmp_path / "o.csv").exists()
    done = subprocess.run([sys.executable, "-m", "drivetrain.examples.oscillator"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "Oscillator: simulated 0 to 1 s" in done.stdout and "mass2" in done.stdout


def test_console_script_is_installed():
    script = pathlib.Path(sys.executable).with_name("drivetrain")
    if not script.exists():
        pytest.skip("the console script is not installed next to this Python")
    done = subprocess.run([str(script), "--version"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and done.stdout.strip() == f"drivetrain {dt.__version__}"


def test_main_returns_exit_codes_in_process(tmp_path, capsys):
    assert cli.main(["--version"]) == 0
    assert cli.main(["run"]) == 2
    assert cli.main(["check", str(tmp_path / "none.yaml")]) == 2
    err = capsys.readouterr().err
    assert "none.yaml: no such file" in err


# ---- property test: `drivetrain check` on mutated files ------------------------------------
def _mutations():
    from test_modelfile import mutated_models

    return mutated_models()


@settings(max_examples=15, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.deferred(_mutations))
def test_check_on_mutated_files_never_shows_a_traceback(case):
    name, text = case
    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / name
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        code, out, err = drivetrain("check", path)
    assert code in (0, 1, 2), (code, err)
    if code == 0:
        # a valid model may still get warnings (an unconnected port), each naming the file
        assert "is valid" in out and all(f"{path}: warning:" in line for line in err), err
    else:
        assert err, out
        assert not any("internal error" in line for line in err), err
        if code == 1:
            assert all(line.startswith(str(path)) for line in err), err


def test_mutated_base_model_is_checkable(tmp_path):
    from test_modelfile import BASE

    path = write(tmp_path, yaml.safe_dump(BASE, sort_keys=False))
    code, out, err = drivetrain("check", path)
    assert code == 0, err
