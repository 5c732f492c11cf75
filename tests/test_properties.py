"""Property-based tests: random networks and parameter values built through the Python API
either simulate or raise a ModelError subclass; never another exception."""

import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import drivetrain as dt

TWO_PORTS = {
    "RotationalSpring": {"spring_rate": (-10.0, 1e4), "initial_deformation": (-1.0, 1.0)},
    "RotationalDamper": {"damping_coefficient": (-1.0, 100.0)},
}
ONE_PORTS = {"Inertia": {"inertia": (-1.0, 10.0), "initial_velocity": (-100.0, 100.0)},
             "MechanicalRotationalReference": {}}

numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10),
                    st.just("3 rpm"), st.just("2 m"), st.just("x"), st.just([1, 2]),
                    st.just({"value": 1, "unit": "kg*m^2"}), st.none())


@st.composite
def networks(draw):
    model = dt.Model("random")
    ports = []
    count = draw(st.integers(1, 6))
    for i in range(count):
        kind = draw(st.sampled_from(sorted(TWO_PORTS) + sorted(ONE_PORTS) + ["source"]))
        name = f"b{i}"
        try:
            if kind == "source":
                model.add(name, "IdealTorqueSource")
                model.add(f"c{i}", "Constant", value=draw(st.floats(-10, 10)), unit="N*m")
                model.connect(f"c{i}.out", f"{name}.S")
                ports += [f"{name}.R", f"{name}.C"]
                continue
            table = TWO_PORTS.get(kind) or ONE_PORTS[kind]
            values = {}
            for parameter, (low, high) in table.items():
                if draw(st.booleans()):
                    values[parameter] = draw(st.one_of(st.floats(low, high), numbers))
            model.add(name, kind, **values)
        except dt.ModelError:
            continue
        ports += ([f"{name}.R", f"{name}.C"] if kind in TWO_PORTS
                  else ([f"{name}.I"] if kind == "Inertia" else [f"{name}.W"]))
    for _ in range(draw(st.integers(0, 6))):
        if len(ports) < 2:
            break
        chosen = draw(st.lists(st.sampled_from(ports), min_size=2, max_size=3, unique=True))
        try:
            model.connect(*chosen)
        except dt.ModelError:
            pass
    return model


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(networks(), st.sampled_from(["variable", "fixed"]))
def test_random_networks_simulate_or_raise_model_errors(model, solver):
    try:
        result = model.simulate(stop_time=0.05, solver=solver, fixed_step=1e-3,
                                output_interval=0.01)
    except dt.ModelError as problem:
        assert str(problem)
        return
    for name in result.names:
        assert len(result[name]) == len(result.time)


@settings(max_examples=60, deadline=None)
@given(st.text(max_size=12), numbers)
def test_random_parameter_names_and_values(name, value):
    model = dt.Model("m")
    model.add("J", "Inertia")
    try:
        model.set(f"J.{name}", value)
    except dt.ModelError as problem:
        assert "J" in str(problem)
        return
    assert math.isfinite(model.blocks["J"].values[name])
