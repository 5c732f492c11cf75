"""Model files (drivetrain.load): value rules, sections, subsystems, and every error path.

Every problem is a ModelError subclass whose message starts with the file name and names the
block, parameter or port; a property test feeds random and mutated files to the reader.
"""

import json
import math
import pathlib
import tempfile

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import drivetrain as dt
from drivetrain import modelfile
from drivetrain.core import Choice, Component, Param, Rotational, rules
from drivetrain.library import catalog

ROTATIONAL = """\
format_version: 2
name: damped
blocks:
  J: {type: Inertia, inertia: 2, initial_velocity: 100 rpm}
  d: {type: RotationalDamper, damping_coefficient: 0.5}
  ground: {type: MechanicalRotationalReference}
connections:
  - [J.I, d.R]
  - [d.C, ground.W]
simulation: {stop_time: 1}
"""


def write(tmp_path, text, name="model.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def problem(tmp_path, text, name="model.yaml", error=dt.ModelError):
    """Load a file that must fail; return the error's message (checked to name the file)."""
    path = write(tmp_path, text, name)
    with pytest.raises(error) as caught:
        dt.load(path)
    message = str(caught.value)
    for line in message.splitlines():
        assert line.startswith(str(path)), line
    assert "Traceback" not in message
    return message


def blocks_text(blocks, connections="", extra=""):
    text = "format_version: 2\nblocks:\n" + "".join(f"  {line}\n" for line in blocks)
    if connections:
        text += "connections:\n" + "".join(f"  - {line}\n" for line in connections)
    return text + extra


# ---- values -------------------------------------------------------------------------------
def test_values_bare_number_unit_text_and_mapping(tmp_path):
    model = dt.load(write(tmp_path, blocks_text([
        "a: {type: Inertia, inertia: 2, initial_velocity: 60 rpm}",
        "b: {type: Inertia, inertia: '3000 g*m^2', initial_velocity: {value: 90, unit: deg/s}}",
        "c: {type: RotationalSpring, spring_rate: 1e3, initial_deformation: 1e-2}",
        "d: {type: RotationalSpring, spring_rate: '1e+5 N*m/rad', initial_deformation: -.5}",
    ])))
    a, b, c, d = (model.blocks[n] for n in "abcd")
    assert a.values["inertia"] == 2.0
    assert a.values["initial_velocity"] == pytest.approx(2 * math.pi)   # rpm is rev/min
    assert b.values["inertia"] == pytest.approx(3.0)
    assert b.values["initial_velocity"] == pytest.approx(math.pi / 2)
    assert c.values["spring_rate"] == 1000.0 and c.values["initial_deformation"] == 0.01
    assert d.values["spring_rate"] == 1e5 and d.values["initial_deformation"] == -0.5
    assert a.explicit == {"inertia", "initial_velocity"}


def test_yaml_1_2_scalars(tmp_path):
    """1e6 is a number, 'on' and '1:30' stay text, 010 is ten."""
    data = modelfile.read_document(write(tmp_path, "a: 1e6\nb: on\nc: 010\nd: 1:30\ne: .inf\n"
                                         "f: -1E-3\ng: true\nh: 0x10\ni: 1_000\n"))
    assert data == {"a": 1e6, "b": "on", "c": 10, "d": "1:30", "e": math.inf, "f": -1e-3,
                    "g": True, "h": 16, "i": "1_000"}
    assert isinstance(data["a"], float) and isinstance(data["c"], int)


def test_keys_are_text(tmp_path):
    data = modelfile.read_document(write(tmp_path, "1: a\nyes: b\nnull: c\n"))
    assert data == {"1": "a", "yes": "b", "null": "c"}


def test_list_values(tmp_path):
    if "TimeTable" not in catalog.entries():
        pytest.skip("TimeTable is not in the library yet")
    model = dt.load(write(tmp_path, blocks_text([
        "table: {type: TimeTable, time: [0, 1, 2], values: [0, 5, 0]}",
        "scaled: {type: TimeTable, time: {value: [0, 500, 1000], unit: ms}, values: [1, 2, 3]}",
    ])))
    assert tuple(model.blocks["table"].values["values"]) == (0.0, 5.0, 0.0)
    assert tuple(model.blocks["scaled"].values["time"]) == pytest.approx((0.0, 0.5, 1.0))
    message = problem(tmp_path, blocks_text(["t: {type: TimeTable, time: '[0 1]'}"]),
                      error=dt.ParameterError)
    assert "'t'" in message and "'time'" in message and "list" in message


def test_anchors_aliases_and_merge_keys(tmp_path):
    model = dt.load(write(tmp_path, blocks_text([
        "a: &shaft {type: Inertia, inertia: 3, initial_velocity: 2}",
        "b: *shaft",
        "c: {<<: *shaft, inertia: 5}",
        "d:",
        "    <<: *shaft",
        "    initial_velocity: 7",
    ])))
    values = {name: dict(block.values) for name, block in model.blocks.items()}
    assert values["a"] == values["b"] == {"inertia": 3.0, "initial_velocity": 2.0}
    assert values["c"] == {"inertia": 5.0, "initial_velocity": 2.0}
    assert values["d"] == {"inertia": 3.0, "initial_velocity": 7.0}
    assert model.blocks["a"] is not model.blocks["b"]


def test_json_model(tmp_path):
    data = yaml.safe_load(ROTATIONAL)
    model = dt.load(write(tmp_path, json.dumps(data), "model.json"))
    assert model.name == "damped" and set(model.blocks) == {"J", "d", "ground"}
    assert model.simulation["stop_time"] == 1.0


def test_model_builds_and_simulates(tmp_path):
    model = dt.load(write(tmp_path, ROTATIONAL))
    result = model.simulate()
    # J * dw/dt = -d * w: w(t) = w0 exp(-d t / J)
    assert result["J.w"][-1] == pytest.approx(100 * 2 * math.pi / 60 * math.exp(-0.25), rel=1e-4)
    assert model.log == "all"


def test_name_defaults_to_file_stem(tmp_path):
    model = dt.load(write(tmp_path, ROTATIONAL.replace("name: damped\n", ""), "my_model.yaml"))
    assert model.name == "my_model"


# ---- simulation and log -------------------------------------------------------------------
def test_simulation_settings_with_units(tmp_path):
    text = ROTATIONAL.replace("simulation: {stop_time: 1}",
                              "simulation: {stop_time: 2 s, output_interval: 10 ms, solver: fixed,"
                              " fixed_step: {value: 1, unit: ms}, local_solver: trapezoidal}")
    sim = dt.load(write(tmp_path, text)).simulation
    assert sim["stop_time"] == 2.0 and sim["output_interval"] == pytest.approx(0.01)
    assert sim["fixed_step"] == pytest.approx(1e-3) and sim["solver"] == "fixed"
    assert sim["local_solver"] == "trapezoidal"


@pytest.mark.parametrize("setting, expected", [
    ("stop_tme: 1", ["unknown setting 'stop_tme'", "did you mean 'stop_time'"]),
    ("solver: variabel", ["solver", "'variabel'", "did you mean 'variable'", "fixed"]),
    ("local_solver: euler", ["local_solver", "backward_euler"]),
    ("stop_time: -1", ["stop_time must be a number greater than zero"]),
    ("stop_time: 3 m", ["stop_time", "unit 'm'", "[time]"]),
    ("relative_tolerance: .nan", ["relative_tolerance"]),
    ("nonlinear_iterations: 2.5", ["nonlinear_iterations", "whole number"]),
])
def test_simulation_errors(tmp_path, setting, expected):
    message = problem(tmp_path, ROTATIONAL.replace("stop_time: 1", setting))
    assert "simulation" in message
    for text in expected:
        assert text in message


def test_log_patterns(tmp_path):
    assert dt.load(write(tmp_path, ROTATIONAL + "log: all\n")).log == "all"
    assert dt.load(write(tmp_path, ROTATIONAL + "log: ['J.*', d.t]\n")).log == ["J.*", "d.t"]
    assert dt.load(write(tmp_path, ROTATIONAL + "log: 'J.*'\n")).log == ["J.*"]
    model = dt.load(write(tmp_path, ROTATIONAL + "log: [J.w]\n"))
    assert model.simulate().names == ["J.w"]
    for bad in ("3", "[]", "[1, 2]", "{a: 1}"):
        assert "log: expected 'all' or a list" in problem(tmp_path, ROTATIONAL + f"log: {bad}\n")


# ---- subsystems ---------------------------------------------------------------------------
SUBSYSTEMS = """\
format_version: 2
subsystems:
  Shaft:
    blocks:
      J: {type: Inertia, inertia: 1}
      k: {type: RotationalSpring, spring_rate: 100}
    connections: [[J.I, k.R]]
    ports: {A: J.I, B: [k.C]}
  Double:
    blocks:
      s1: {type: Shaft}
      s2: {type: Shaft}
    connections: [[s1.B, s2.A]]
    ports: {A: s1.A, B: s2.B}
blocks:
  d: {type: Double}
  g: {type: MechanicalRotationalReference}
  src: {type: IdealTorqueSource}
  c: {type: Constant, value: 1, unit: "N*m"}
connections: [[d.B, g.W, src.C], [src.R, d.A], [c.out, src.S]]
simulation: {stop_time: 0.5}
log: ["d.*.J.w", d.s2.k.t]
"""


def test_subsystems_nested_and_instantiated(tmp_path):
    model = dt.load(write(tmp_path, SUBSYSTEMS))
    assert model.blocks["d"].type_name() == "Double"
    model.set("d.s2.J.inertia", 4.0)                     # instances are independent copies
    assert model.block_at("d.s1.J").values["inertia"] == 1.0
    result = model.simulate()
    assert result.names == ["d.s1.J.w", "d.s2.J.w", "d.s2.k.t"]
    assert result.units["d.s2.k.t"] == "N*m"


@pytest.mark.parametrize("definitions, expected", [
    ("A: {blocks: {a: {type: A}}}", "subsystem cycle A -> A"),
    ("A: {blocks: {b: {type: B}}}\n  B: {blocks: {a: {type: A}}}", "subsystem cycle A -> B -> A"),
    ("A: {blocks: {b: {type: B}}}\n  B: {blocks: {c: {type: C}}}\n  C: {blocks: {a: {type: A}}}",
     "subsystem cycle A -> B -> C -> A"),
])
def test_cyclic_subsystems(tmp_path, definitions, expected):
    text = f"format_version: 2\nsubsystems:\n  {definitions}\nblocks:\n  x: {{type: A}}\n"
    message = problem(tmp_path, text, error=dt.StructureError)
    assert expected in message and "cannot contain itself" in message
    assert len(message.splitlines()) == 1


@pytest.mark.parametrize("change, expected", [
    ("ports: {A: J.I, B: [k.C]}", None),
    ("ports: {A: J.II, B: [k.C]}", ["subsystem 'Shaft', port 'A'", "no port 'II'",
                                     "did you mean 'I'"]),
    ("ports: {A: [], B: [k.C]}", ["subsystem 'Shaft', port 'A'", "inner port"]),
    ("ports: {A.x: J.I}", ["not a valid port name"]),
    ("ports: [J.I]", ["subsystem 'Shaft', ports", "mapping"]),
    ("porst: {A: J.I}", ["unknown key 'porst'", "did you mean 'ports'"]),
])
def test_subsystem_ports(tmp_path, change, expected):
    text = SUBSYSTEMS.replace("ports: {A: J.I, B: [k.C]}", change)
    if expected is None:
        dt.load(write(tmp_path, text))
        return
    message = problem(tmp_path, text)
    for part in expected:
        assert part in message
    assert len(message.splitlines()) == 1  # not again for the subsystems that use Shaft


def test_subsystem_errors(tmp_path):
    base = "format_version: 2\nsubsystems:\n  {}\nblocks:\n  {}\n"
    message = problem(tmp_path, base.format("S: {blocks: {J: {type: Inertai}}}", "x: {type: S}"))
    assert "subsystem 'S', block 'J'" in message and "did you mean Inertia" in message
    message = problem(tmp_path, base.format("S: {blocks: {J: {type: Inertia}}}",
                                            "x: {type: S, inertia: 2}"), error=dt.ParameterError)
    assert "block 'x'" in message and "subsystem 'S'" in message and "'inertia'" in message
    message = problem(tmp_path, base.format("Inertia: {blocks: {J: {type: Inertia}}}",
                                            "x: {type: Inertia}"))
    assert "subsystem 'Inertia'" in message and "library block type" in message
    message = problem(tmp_path, base.format("Shaft: {blocks: {J: {type: Inertia}}}",
                                            "x: {type: Shfat}"))
    assert "unknown block type 'Shfat'" in message and "Shaft" in message
    message = problem(tmp_path, base.format("S: {connections: []}", "x: {type: S}"))
    assert "subsystem 'S'" in message and "has no 'blocks'" in message
    message = problem(tmp_path, base.format("S: [1]", "x: {type: S}"))
    assert "subsystem 'S'" in message and "mapping" in message


# ---- format version and syntax ------------------------------------------------------------
def test_first_generation_files_need_update(tmp_path):
    message = problem(tmp_path, "format_version: 1\nblocks: {x: {type: Whatever}}\n")
    assert "first-generation" in message and "drivetrain update" in message
    assert len(message.splitlines()) == 1


@pytest.mark.parametrize("version", ["3", "'2'", "true", "2.5"])
def test_unsupported_format_version(tmp_path, version):
    text = ROTATIONAL.replace("format_version: 2", f"format_version: {version}")
    message = problem(tmp_path, text)
    assert "format_version" in message and "not supported" in message


def test_missing_format_version(tmp_path):
    message = problem(tmp_path, ROTATIONAL.replace("format_version: 2\n", ""))
    assert "format_version is missing" in message


@pytest.mark.parametrize("text, name, expected", [
    ("format_version: 2\nblocks:\n  J: {type: Inertia, inertia: 2\n  k: {type: X}\n", "m.yaml",
     ["line 4, column", "YAML syntax error"]),
    ("format_version: 2\nblocks:\n  J: {type: Inertia}\n\tx: 1\n", "m.yaml",
     ["line 4, column 1", "'\\t'"]),
    ("format_version: 2\nblocks:\n  J: {type: Inertia}\n  J: {type: Inertia}\n", "m.yaml",
     ["line 4, column 3", "duplicate key 'J'", "line 3"]),
    ("format_version: 2\nblocks: {J: {type: Inertia, \x01: 1}}\n", "m.yaml",
     ["line 2, column 29", "not allowed"]),
    ('{"format_version": 2,\n "blocks": {"J": {"type": "Inertia",}}}', "m.json",
     ["line 2, column", "JSON syntax error"]),
    ('{"format_version": 2, "format_version": 2}', "m.json", ["duplicate key 'format_version'"]),
    ("format_version: 2\n---\nblocks: {}\n", "m.yaml", ["line 2", "single document"]),
    ("", "m.yaml", ["the file is empty"]),
    ("- 1\n- 2\n", "m.yaml", ["a model file is a mapping", "got a list"]),
    ("format_version: 2\nblocks: {? [a, b]: 1}\n", "m.yaml", ["line 2", "plain name"]),
    ("[" * 5000 + "]" * 5000, "m.yaml", ["nests too deeply"]),
])
def test_syntax_errors(tmp_path, text, name, expected):
    message = problem(tmp_path, text, name)
    for part in expected:
        assert part in message, message
    assert len(message.splitlines()) == 1


def test_unreadable_files(tmp_path):
    missing = tmp_path / "nothere.yaml"
    with pytest.raises(dt.ModelError, match="nothere.yaml: no such file"):
        dt.load(missing)
    with pytest.raises(dt.ModelError, match="is a directory"):
        dt.load(tmp_path)
    path = tmp_path / "latin1.yaml"
    path.write_bytes(b"format_version: 2\nname: caf\xe9\n")
    with pytest.raises(dt.ModelError, match=r"latin1.yaml, line 2: the file is not UTF-8"):
        dt.load(path)


# ---- blocks, parameters, ports ------------------------------------------------------------
@pytest.mark.parametrize("block, error, expected", [
    ("J: {type: Inerta}", dt.ModelError, ["block 'J'", "unknown block type 'Inerta'",
                                          "did you mean Inertia"]),
    ("J: {type: Inertia, inertai: 2}", dt.ParameterError,
     ["Inertia block 'J'", "unknown parameter 'inertai'", "did you mean 'inertia'"]),
    ("J: {type: Inertia, initial_velocity: 3 m}", dt.ParameterError,
     ["Inertia block 'J', parameter 'initial_velocity'", "unit 'm'", "[length]", "rad/s"]),
    ("J: {type: Inertia, inertia: 2 furlongs_per_parsec}", dt.ParameterError,
     ["parameter 'inertia'", "unknown unit"]),
    ("J: {type: Inertia, inertia: -1}", dt.ParameterError,
     ["parameter 'inertia'", "greater than zero", "-1"]),
    ("J: {type: Inertia, inertia: [1, 2]}", dt.ParameterError, ["parameter 'inertia'", "list"]),
    ("J: {type: Inertia, inertia: {value: 1, units: kg}}", dt.ParameterError,
     ["parameter 'inertia'", "'value' and 'unit'"]),
    ("J: {type: Inertia, inertia: .nan}", dt.ParameterError, ["parameter 'inertia'", "finite"]),
    ("J: {type: Inertia, inertia: " + "9" * 400 + "}", dt.ParameterError,
     ["parameter 'inertia'", "finite"]),
    ("J: {type: Inertia, inertia: 1e400}", dt.ParameterError, ["parameter 'inertia'", "finite"]),
    ("J: {type: Inertia, inertia: }", dt.ParameterError, ["parameter 'inertia'", "None"]),
    ("J: {type: Inertia, inertia: true}", dt.ParameterError, ["parameter 'inertia'", "True"]),
    ("J: {type: Inertia, inertia: 'two'}", dt.ParameterError, ["parameter 'inertia'", "'two'"]),
    ("h: {type: RotationalHardStop, contact_law: no_pul}", dt.ParameterError,
     ["block 'h', parameter 'contact_law'", "did you mean 'no_pull'", "spring_damper"]),
    ("h: {type: RotationalHardStop, contact_law: on}", dt.ParameterError,
     ["parameter 'contact_law'", "'on' is not an option"]),
    ("s: {type: Sine, unit: 3}", dt.ParameterError, ["parameter 'unit'", "text"]),
    ("J: {inertia: 2}", dt.ModelError, ["block 'J'", "has no 'type'", "'inertia'"]),
    ("J: Inertia", dt.ModelError, ["block 'J'", "write 'J: {type: Inertia}'"]),
    ("J: {type: [Inertia]}", dt.ModelError, ["block 'J'", "type must be a block type name"]),
    ("1J: {type: Inertia}", dt.ModelError, ["'1J' is not a valid block name"]),
    ("Jé: {type: Inertia}", dt.ModelError, ["'Jé' is not a valid block name"]),
])
def test_block_errors(tmp_path, block, error, expected):
    message = problem(tmp_path, blocks_text([block]), error=error)
    for part in expected:
        assert part in message, message
    assert len(message.splitlines()) == 1


@pytest.mark.parametrize("line, error, expected", [
    ("[J.II, g.W]", dt.ConnectionError, ["connections, entry 1", "Inertia block 'J'",
                                         "no port 'II'", "did you mean 'I'"]),
    ("[J.X, g.W]", dt.ConnectionError, ["connections, entry 1", "no port 'X'", "ports: I"]),
    ("[Q.I, g.W]", dt.ConnectionError, ["connections, entry 1", "unknown block 'Q'"]),
    ("[J.I]", dt.ConnectionError, ["connections, entry 1", "two or more ports"]),
    ("[JI, g.W]", dt.ConnectionError, ["connections, entry 1", "'block.PORT'"]),
    ("J.I", dt.ModelError, ["connections, entry 1", "list of ports"]),
    ("[J.I, 3]", dt.ModelError, ["connections, entry 1", "list of ports"]),
])
def test_connection_errors(tmp_path, line, error, expected):
    text = blocks_text(["J: {type: Inertia}", "g: {type: MechanicalRotationalReference}"], [line])
    message = problem(tmp_path, text, error=error)
    for part in expected:
        assert part in message, message


def test_sections_of_the_wrong_kind(tmp_path):
    assert "blocks: expected a mapping" in problem(tmp_path, "format_version: 2\nblocks: [J]\n")
    assert "blocks: expected a mapping" in problem(tmp_path, "format_version: 2\nblocks: {}\n")
    assert "no 'blocks' section" in problem(tmp_path, "format_version: 2\n")
    message = problem(tmp_path, ROTATIONAL + "connections_: []\n")
    assert "unknown key 'connections_'" in message and "did you mean 'connections'" in message
    assert "connections: expected a list" in problem(
        tmp_path, blocks_text(["J: {type: Inertia}"]) + "connections: {a: 1}\n")
    assert "simulation: expected a mapping" in problem(
        tmp_path, blocks_text(["J: {type: Inertia}"]) + "simulation: 3\n")
    assert "subsystems: expected a mapping" in problem(
        tmp_path, blocks_text(["J: {type: Inertia}"]) + "subsystems: [a]\n")
    assert "name must be a non-empty text" in problem(tmp_path, ROTATIONAL.replace(
        "name: damped", "name: [1]"))


def test_every_problem_is_reported_once_per_line(tmp_path):
    text = blocks_text([
        "J1: {type: Inerta}",
        "J2: {type: Inertia, inertai: 2, initial_velocity: 3 m}",
        "g: {type: MechanicalRotationalReference}",
    ], ["[J1.I, g.W]", "[J2.I, g.W]", "[g.Q, g.W]"], "simulation: {stop_tme: 1}\nextra: 1\n")
    path = write(tmp_path, text)
    with pytest.raises(dt.ModelError) as caught:
        dt.load(path)
    problems = caught.value.problems
    assert problems == str(caught.value).splitlines()
    assert all(p.startswith(f"{path}: ") for p in problems)
    expected = ["'Inerta'", "'inertai'", "'initial_velocity'", "no port 'Q'", "'stop_tme'",
                "'extra'"]
    assert len(problems) == len(expected), problems
    for part in expected:
        assert sum(part in p for p in problems) == 1, (part, problems)
    # connections of a block that already failed are not reported again
    assert not any("J1.I" in p or "J2.I" in p for p in problems)


class HiddenTest(Component):
    """A test block with a parameter that an option hides."""

    ports = (Rotational("I"),)
    parameters = (
        Choice("inertia_type", ("no_inertia", "specify_inertia"), "Inertia type"),
        Param("inertia", 1.0, "kg*m^2", "Inertia", rule=rules.positive(),
              visible={"inertia_type": "specify_inertia"}),
    )


def test_hidden_parameter_names_the_option(tmp_path, monkeypatch):
    entries = dict(catalog.entries())
    entries["HiddenTest"] = (__name__, "test")
    monkeypatch.setattr(catalog, "entries", lambda: entries)
    monkeypatch.setattr(catalog, "load", lambda name, where="block": (
        HiddenTest if name == "HiddenTest" else catalog.importlib.import_module(
            entries[name][0]).__dict__[name]))
    dt.load(write(tmp_path, blocks_text(
        ["h: {type: HiddenTest, inertia_type: specify_inertia, inertia: 2}"])))
    message = problem(tmp_path, blocks_text(["h: {type: HiddenTest, inertia: 2}"]),
                      error=dt.ParameterError)
    assert "block 'h', parameter 'inertia'" in message
    assert "inertia_type: specify_inertia" in message


def test_bundled_examples_are_the_reference_files():
    from drivetrain import examples

    shared = pathlib.Path(__file__).resolve().parents[1].parent / "shared" / "reference"
    # the reference cases first, then the examples the block reference names (sdl_...) and
    # the analysis examples (a vehicle on a drive cycle)
    assert examples.names()[:3] == ["Oscillator", "First", "CoupledClutches"]
    assert all(name.startswith("sdl_") or name == "vehicle_ftp75"
               for name in examples.names()[3:])
    for name in examples.names():
        data = modelfile.read_document(examples.path(name))
        assert data["format_version"] == 2 and data["blocks"]
        assert examples.description(name)
    if shared.is_dir():
        for name in examples.names()[:3]:
            assert examples.path(name).read_text() == (shared / f"{name}.yaml").read_text()
    assert "DiskFrictionClutch" in examples.block_types("CoupledClutches")
    assert examples.resolve("oscillator") == "Oscillator"
    with pytest.raises(LookupError, match="did you mean 'Oscillator'"):
        examples.resolve("Oscilator")


def test_coupled_clutches_aliases_share_parameters():
    from drivetrain import examples

    data = modelfile.read_document(examples.path("CoupledClutches"))
    assert data["blocks"]["clutch2"] == data["blocks"]["clutch1"] == data["blocks"]["clutch3"]


# ---- property test: random and mutated files ----------------------------------------------
BASE = {
    "format_version": 2,
    "name": "random",
    "subsystems": {"Shaft": {"blocks": {"J": {"type": "Inertia", "inertia": 1},
                                        "k": {"type": "RotationalSpring", "spring_rate": 100}},
                             "connections": [["J.I", "k.R"]],
                             "ports": {"A": "J.I", "B": ["k.C"]}}},
    "blocks": {
        "shaft": {"type": "Shaft"},
        "J": {"type": "Inertia", "inertia": "2 kg*m^2", "initial_velocity": "100 rpm"},
        "d": {"type": "RotationalDamper", "damping_coefficient": {"value": 0.5,
                                                                   "unit": "N*m*s/rad"}},
        "g": {"type": "MechanicalRotationalReference"},
        "src": {"type": "IdealTorqueSource"},
        "sine": {"type": "Sine", "amplitude": 1, "frequency": 2, "unit": "N*m"},
        "stop": {"type": "RotationalHardStop", "contact_law": "no_pull"},
    },
    "connections": [["J.I", "d.R", "shaft.A", "src.R", "stop.R"],
                    ["d.C", "g.W", "shaft.B", "src.C", "stop.C"], ["sine.out", "src.S"]],
    "simulation": {"stop_time": 0.1, "solver": "variable", "relative_tolerance": 1e-6},
    "log": ["J.*", "shaft.*"],
}

junk = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(), st.integers(-10**400, 10**400),
              st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12),
              st.sampled_from(["1e6", "3 m", "100 rpm", "2 furlongs", "kg*m^2", "Inertia",
                               "Shaft", "J.I", "g.W", "no_pull", "nan", "1e999 m", "x" * 200,
                               "°", "日本", "\u202e", "fixed", "all", "J.*"])),
    lambda children: st.one_of(st.lists(children, max_size=4),
                               st.dictionaries(st.text(max_size=8), children, max_size=4)),
    max_leaves=8)


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _paths(value, prefix + (key,))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            yield from _paths(value, prefix + (index,))


def _parent(tree, path):
    for part in path[:-1]:
        tree = tree[part]
    return tree


@st.composite
def mutated_models(draw):
    tree = json.loads(json.dumps(BASE))
    for _ in range(draw(st.integers(1, 4))):
        paths = [p for p in _paths(tree) if p]
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = _parent(tree, path)
        action = draw(st.sampled_from(["replace", "delete", "rename", "cycle", "unknown",
                                       "duplicate"]))
        if action == "replace":
            parent[path[-1]] = draw(junk)
        elif action == "delete":
            del parent[path[-1]]
        elif action == "rename" and isinstance(parent, dict):
            parent[draw(st.text(max_size=10))] = parent.pop(path[-1])
        elif action == "cycle" and isinstance(tree.get("subsystems"), dict):
            tree["subsystems"]["Loop"] = {"blocks": {"a": {"type": "Loop2"}}}
            tree["subsystems"]["Loop2"] = {"blocks": {"b": {"type": "Loop"}}}
            if isinstance(tree.get("blocks"), dict):
                tree["blocks"]["loop"] = {"type": draw(st.sampled_from(["Loop", "Loop2"]))}
        elif action == "unknown" and isinstance(tree.get("blocks"), dict):
            tree["blocks"][draw(st.sampled_from(["x", "J", "é", "1a"]))] = {
                "type": draw(st.sampled_from(["Inerta", "Shaft", "Loop", "", "日本"])),
                draw(st.sampled_from(["inertia", "spring_rate", "type_", "ü"])): draw(junk)}
        elif action == "duplicate" and isinstance(parent, list):
            parent.append(parent[path[-1]])
    style = draw(st.sampled_from(["yaml", "yaml", "json", "corrupt", "random"]))
    if style == "random":
        return draw(st.sampled_from(["model.yaml", "model.json"])), draw(st.text(max_size=80))
    if style == "json":
        return "model.json", json.dumps(tree, allow_nan=True)
    text = yaml.safe_dump(tree, allow_unicode=True, sort_keys=False)
    if style == "corrupt":
        cut = draw(st.integers(0, len(text)))
        text = text[:cut] + draw(st.text(max_size=6)) + text[cut + draw(st.integers(0, 8)):]
    return "model.yaml", text


def test_base_model_of_the_property_test_is_valid(tmp_path):
    path = write(tmp_path, yaml.safe_dump(BASE, sort_keys=False))
    model = dt.load(path)
    model.flatten()
    assert model.log == ["J.*", "shaft.*"]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_models())
def test_loading_random_files_raises_only_model_errors(case):
    name, text = case
    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / name
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        try:
            model = dt.load(path)
        except dt.ModelError as error:
            lines = str(error).splitlines()
            assert lines and all(line.startswith(str(path)) for line in lines), lines
            assert getattr(error, "problems", lines) == lines
            return
        try:
            model.flatten()
        except dt.ModelError:
            pass
