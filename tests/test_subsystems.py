"""Subsystems (reusable networks with exposed ports) and composite blocks flatten into the same
equations as the network written out by hand."""

import numpy as np
import pytest

import drivetrain as dt
from drivetrain.core import Composite, Param, Rotational, rules
from drivetrain.core.network import Network


def spring_damper_definition():
    group = Network("SpringDamper")
    group.add("k", "RotationalSpring", spring_rate=50.0)
    group.add("d", "RotationalDamper", damping_coefficient=0.3)
    group.connect("k.R", "d.R")
    group.connect("k.C", "d.C")
    group.expose("R", "k.R")
    group.expose("C", "d.C")
    return group


class SpringDamperBlock(Composite):
    """A test composite: spring and damper in parallel between R and C."""

    library = "test"
    ports = (Rotational("R"), Rotational("C"))
    parameters = (Param("spring_rate", 50.0, "N*m/rad", "Spring rate", rule=rules.positive()),
                  Param("damping_coefficient", 0.3, "N*m/(rad/s)", "Damping"))

    def compose(self, c):
        c.add("k", "RotationalSpring", spring_rate=self.values["spring_rate"])
        c.add("d", "RotationalDamper", damping_coefficient=self.values["damping_coefficient"])
        c.connect("k.R", "d.R")
        c.connect("k.C", "d.C")
        c.expose("R", "k.R")
        c.expose("C", "d.C")


def base_model(coupling):
    model = dt.Model("m")
    model.add("J", "Inertia", inertia=0.5, initial_velocity=2.0)
    model.add("g", "MechanicalRotationalReference")
    model.add("sd", coupling)
    model.connect("J.I", "sd.R")
    model.connect("sd.C", "g.W")
    return model


def by_hand():
    model = dt.Model("hand")
    model.add("J", "Inertia", inertia=0.5, initial_velocity=2.0)
    model.add("g", "MechanicalRotationalReference")
    model.add("k", "RotationalSpring", spring_rate=50.0)
    model.add("d", "RotationalDamper", damping_coefficient=0.3)
    model.connect("J.I", "k.R", "d.R")
    model.connect("k.C", "d.C", "g.W")
    return model


@pytest.mark.parametrize("coupling", [spring_damper_definition(), SpringDamperBlock])
def test_subsystem_equals_network_by_hand(coupling):
    reference = by_hand().simulate(stop_time=1.0, relative_tolerance=1e-10, absolute_tolerance=1e-12)
    result = base_model(coupling).simulate(stop_time=1.0, relative_tolerance=1e-10, absolute_tolerance=1e-12)
    assert np.allclose(result["J.w"], reference["J.w"], atol=1e-7)
    assert np.allclose(result["sd.k.phi"], reference["k.phi"], atol=1e-7)
    assert "sd.d.t" in result.names


def test_inner_parameters_are_set_by_path():
    model = base_model(spring_damper_definition())
    model.set("sd.k.spring_rate", 200.0)
    result = model.simulate(stop_time=1.0, relative_tolerance=1e-10, absolute_tolerance=1e-12)
    reference = by_hand()
    reference.set("k.spring_rate", 200.0)
    assert np.allclose(result["J.w"], reference.simulate(stop_time=1.0, relative_tolerance=1e-10, absolute_tolerance=1e-12)["J.w"], atol=1e-7)
    with pytest.raises(dt.ParameterError, match="no block 'q'"):
        model.set("sd.q.spring_rate", 1.0)


def test_composite_parameters_reach_inner_blocks_without_recompiling():
    model = base_model(SpringDamperBlock)
    first = model.compile()
    model.set("sd.spring_rate", 200.0)
    assert model.compile() is first
    result = model.simulate(stop_time=1.0, relative_tolerance=1e-10, absolute_tolerance=1e-12)
    reference = by_hand()
    reference.set("k.spring_rate", 200.0)
    assert np.allclose(result["J.w"], reference.simulate(stop_time=1.0, relative_tolerance=1e-10, absolute_tolerance=1e-12)["J.w"], atol=1e-7)


def test_subsystem_ports_are_checked():
    model = dt.Model("m")
    model.add("sd", spring_damper_definition())
    model.add("J", "Inertia")
    with pytest.raises(dt.ConnectionError, match="no port 'X'"):
        model.connect("J.I", "sd.X")


@pytest.mark.parametrize("coupling", [spring_damper_definition(), SpringDamperBlock])
def test_ports_of_subsystems_and_composites_are_logged_by_their_own_names(coupling):
    # sd.R.t is what the network outside applies to the group at R: the spring's and the
    # damper's share together, the reaction of J's torque at the same node
    result = base_model(coupling).simulate(stop_time=1.0)
    assert np.array_equal(result["sd.R.w"], result["J.w"])
    assert np.allclose(result["sd.R.t"], -result["J.I.t"], atol=1e-12)
    assert np.allclose(result["sd.R.t"], result["sd.k.R.t"] + result["sd.d.R.t"], atol=1e-12)
    assert np.allclose(result["sd.C.t"], -result["sd.R.t"], atol=1e-9)
    assert np.all(result["sd.C.w"] == 0.0)


def test_signal_outputs_of_a_composite_are_logged_by_their_port_names():
    from drivetrain.library.clutches import double_sided_synchronizer

    ports = [p.name for p in double_sided_synchronizer.DoubleSidedSynchronizer.ports
             if p.is_signal and p.direction == "out"]
    model = dt.Model("sync")
    model.add("sync", "DoubleSidedSynchronizer")
    for port in ("R", "HA", "HB"):
        model.add(f"J_{port}", "Inertia", inertia=0.1)
        model.connect(f"J_{port}.I", f"sync.{port}")
    model.add("force", "Constant", value=0.0, unit="N")
    model.add("push", "IdealForceSource")
    model.add("ground", "MechanicalTranslationalReference")
    model.connect("force.out", "push.S")
    model.connect("push.R", "sync.S")
    model.connect("push.C", "ground.V")
    result = model.simulate(stop_time=0.01)
    assert ports and all(f"sync.{port}" in result.names for port in ports)


class TwoInertiasOnOnePort(Composite):
    """A test composite whose port I maps to two inner inertias."""

    library = "test"
    ports = (Rotational("I"),)

    def compose(self, c):
        c.add("a", "Inertia", inertia=1.0, initial_velocity=3.0)
        c.add("b", "Inertia", inertia=2.0)
        c.expose("I", "a.I", "b.I")


def test_inner_ports_of_one_exposed_port_are_one_node_even_when_it_is_unconnected():
    # nothing outside connects to I: the two inertias still turn together (b, whose velocity
    # is a guess, follows the 3 rad/s set on a)
    model = dt.Model("alone")
    model.add("pair", TwoInertiasOnOnePort)
    result = model.simulate(stop_time=0.1)
    assert np.allclose(result["pair.a.w"], 3.0) and np.allclose(result["pair.b.w"], 3.0)
    assert np.allclose(result["pair.I.t"], 0.0, atol=1e-12)
