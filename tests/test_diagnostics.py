"""Structural diagnostics: forgotten connections and under-/over-determined parts are named by
their blocks and ports, before anything is compiled."""

import pathlib
import time

import pytest
import yaml

import drivetrain as dt
from drivetrain.compile import compiler
from drivetrain.compile.diagnostics import diagnose

EXAMPLES = pathlib.Path(dt.__file__).parent / "examples"
# five small examples and two with composite blocks (synchronizer, tires)
EXAMPLE_NAMES = ["sdl_simple_clutch", "sdl_simple_gear", "sdl_backlash", "sdl_hydraulic_clutch",
                 "sdl_variable_gear", "sdl_manual_transmission", "sdl_vehicle"]


def _variants():
    for name in EXAMPLE_NAMES:
        document = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text(encoding="utf-8"))
        for index, line in enumerate(document["connections"]):
            yield pytest.param(name, index, id=f"{name}-{index}")


def _check_text(path):
    """What ``check`` tells the user: the error message, or the report with its free ports."""
    try:
        report = dt.load(str(path)).check()
    except dt.ModelError as problem:
        return str(problem)
    return " ".join(report["unconnected_ports"])


@pytest.mark.parametrize("name, index", list(_variants()))
def test_check_names_every_forgotten_connection(tmp_path, name, index):
    document = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text(encoding="utf-8"))
    removed = document["connections"].pop(index)
    path = tmp_path / "model.yaml"
    path.write_text(yaml.safe_dump(document), encoding="utf-8")
    text = _check_text(path)
    named = [port for port in removed if port in text]
    assert named, (removed, text)


def test_the_intact_examples_have_no_problems():
    # the free ends of the examples: the axles of wheels that nothing drives
    free_axles = {"sdl_manual_transmission": ("front.A",),
                  "sdl_vehicle": ("front_left.A", "front_right.A")}
    for name in EXAMPLE_NAMES:
        diagnosis = dt.load(str(EXAMPLES / f"{name}.yaml")).diagnose()
        assert diagnosis.parts == () and diagnosis.free_ports == free_axles.get(name, ())


def _source_chain():
    """A torque source whose case is free: its torque must be zero and the command at once."""
    model = dt.Model("chain")
    model.add("command", "Constant", value=5, unit="N*m")
    model.add("drive", "IdealTorqueSource")
    model.add("J", "Inertia")
    model.connect("command.out", "drive.S")
    model.connect("drive.R", "J.I")
    return model


def test_free_source_end_is_over_and_under_determined():
    model = _source_chain()
    diagnosis = model.diagnose()
    assert diagnosis.free_ports == ("drive.C",)
    assert sorted(part.kind for part in diagnosis.parts) == ["over", "under"]
    [line] = diagnosis.problems
    assert line.startswith("drive.C is not connected to anything; ")
    assert "the speed of node [drive.C] is not determined" in line
    assert "the blocks command, drive impose more conditions" in line
    assert line.endswith("connect the free port")


def test_run_stops_before_compiling(monkeypatch):
    def never(*args, **kwargs):
        raise AssertionError("the compiler ran on a network that cannot be solved")

    monkeypatch.setattr(compiler, "compile_network", never)
    with pytest.raises(dt.StructureError, match=r"drive\.C is not connected to anything"):
        _source_chain().simulate(stop_time=0.1)


def _two_sources(source_type, unit):
    """Sources a and b of one type, commanded by constants, their C ports grounded."""
    model = dt.Model("sources")
    model.add("ground", "MechanicalRotationalReference")
    for name in ("a", "b"):
        model.add(f"{name}_command", "Constant", value=1, unit=unit)
        model.add(name, source_type)
        model.connect(f"{name}_command.out", f"{name}.S")
        model.connect(f"{name}.C", "ground.W")
    return model


def test_two_torque_sources_on_a_massless_node_leave_its_speed_free():
    model = _two_sources("IdealTorqueSource", "N*m")
    model.connect("a.R", "b.R")
    diagnosis = model.diagnose()
    assert diagnosis.free_ports == ()
    kinds = sorted(part.kind for part in diagnosis.parts)
    assert kinds == ["over", "under"]  # the torques conflict, the speed is free
    under = next(part for part in diagnosis.parts if part.kind == "under")
    assert under.unknowns == ("the speed of node [a.R, b.R]",)
    assert set(under.blocks) >= {"a", "b"}
    assert "two torque sources" in under.hint()


def test_two_velocity_sources_in_parallel_are_over_determined():
    model = _two_sources("IdealAngularVelocitySource", "rad/s")
    model.add("J", "Inertia")
    model.connect("a.R", "b.R", "J.I")
    diagnosis = model.diagnose()
    over = [part for part in diagnosis.parts if part.kind == "over"]
    assert len(over) == 1 and {"a", "b"} <= set(over[0].blocks)
    # and the torque the two sources share is not determined
    under = [part for part in diagnosis.parts if part.kind == "under"]
    assert len(under) == 1 and under[0].unknowns[0] in ("the torque at a.R", "the torque at b.R")
    assert len(diagnosis.problems) == 2
    with pytest.raises(dt.StructureError, match="impose more conditions than there are unknowns"):
        model.check()


def test_every_unconnected_signal_input_is_named_at_once():
    model = dt.Model("inputs")
    model.add("drive", "IdealTorqueSource")
    model.add("clutch", "DiskFrictionClutch")
    model.add("ground", "MechanicalRotationalReference")
    model.connect("drive.C", "ground.W", "clutch.B")
    model.connect("drive.R", "clutch.F")
    with pytest.raises(dt.ConnectionError) as caught:
        model.check()
    assert "signal inputs clutch.P, drive.S are not connected to any signal output" \
        in str(caught.value)


def test_free_port_is_named_when_the_start_is_singular():
    # the clutch's follower turns nothing: disengaged, nothing fixes its speed
    model = dt.Model("loose")
    model.add("J", "Inertia", initial_velocity=10)
    model.add("clutch", "DiskFrictionClutch")
    model.add("pressure", "Constant", value=0, unit="Pa")
    model.connect("J.I", "clutch.B")
    model.connect("pressure.out", "clutch.P")
    assert model.check()["unconnected_ports"] == ["clutch.F"]
    with pytest.raises(dt.InitializationError) as caught:
        model.simulate(stop_time=0.1)
    message = str(caught.value)
    assert "at the start: clutch.F is not connected to anything; " in message
    assert "the speed of node [clutch.F] is not determined (blocks involved: clutch)" in message


def test_a_singular_start_without_free_ports_names_the_node():
    # two open clutches in series: nothing fixes the speed of the massless node between them
    model = dt.Model("open")
    model.add("J1", "Inertia", initial_velocity=10)
    model.add("J2", "Inertia")
    model.add("pressure", "Constant", value=0, unit="Pa")
    for name in ("c1", "c2"):
        model.add(name, "DiskFrictionClutch")
        model.connect("pressure.out", f"{name}.P")
    model.connect("J1.I", "c1.B")
    model.connect("c1.F", "c2.B")
    model.connect("c2.F", "J2.I")
    assert model.check()["unconnected_ports"] == []
    with pytest.raises(dt.InitializationError) as caught:
        model.simulate(stop_time=0.1)
    message = str(caught.value)
    assert "at the start: the speed of node [c1.F, c2.B] is not determined" in message
    assert "not connected" not in message


def _long_chain(count):
    """``count`` blocks: inertias joined by springs, the first one grounded through a damper."""
    model = dt.Model("long")
    model.add("ground", "MechanicalRotationalReference")
    model.add("d", "RotationalDamper")
    model.connect("ground.W", "d.C")
    previous = "d.R"
    for k in range(count // 2 - 1):
        model.add(f"J{k}", "Inertia")
        model.add(f"k{k}", "RotationalSpring")
        model.connect(previous, f"J{k}.I", f"k{k}.R")
        previous = f"k{k}.C"
    return model, previous


def test_twenty_thousand_blocks_are_diagnosed_quickly():
    model, last = _long_chain(20000)
    flat = model.flatten()
    started = time.perf_counter()
    diagnosis = diagnose(flat)
    elapsed = time.perf_counter() - started
    assert diagnosis.parts == () and diagnosis.free_ports == (last,)
    assert elapsed < 20.0, elapsed  # measured about 1.5 s on one core


def test_a_problem_deep_in_a_large_model_is_named():
    model, last = _long_chain(2000)
    model.add("command", "Constant", value=1, unit="rad/s")
    model.add("speed", "IdealAngularVelocitySource")
    model.add("fixed", "MechanicalRotationalReference")
    model.connect("command.out", "speed.S")
    model.connect("speed.C", "fixed.W")
    model.connect("speed.R", "ground.W")  # drives the reference: fixed twice
    parts = model.diagnose().parts
    assert sorted(part.kind for part in parts) == ["over", "under"]
    for part in parts:  # the part, not the whole chain
        assert "speed" in part.blocks and "ground" in part.blocks and len(part.blocks) <= 8


def test_an_unjoined_port_of_a_composite_block_is_named_as_written():
    model = dt.Model("sync")
    model.add("ground", "MechanicalRotationalReference")
    model.add("sync", "DoubleSidedSynchronizer")
    model.add("push", "Constant", value=0, unit="N")
    model.add("shift", "IdealForceSource")
    model.add("frame", "MechanicalTranslationalReference")
    model.connect("push.out", "shift.S")
    model.connect("shift.C", "frame.V")
    model.connect("shift.R", "sync.S")
    for port in ("HA", "HB"):
        model.add(f"J{port}", "Inertia")
        model.connect(f"J{port}.I", f"sync.{port}")
    # sync.R (the output shaft) is left out: its inner ports meet only each other
    free = model.diagnose().free_ports
    assert "sync.R" in free and not [port for port in free if port.startswith("sync.R.")]
