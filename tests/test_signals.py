"""Physical-signal blocks, checked against independent truths.

Each source against its formula at the result times (exact jump rows at steps, pulse edges and
table breakpoints), the math blocks against numpy, Lookup1D against SciPy's PchipInterpolator
and CubicSpline, FirstOrderLag and Integrator against closed forms, the Expression language
(precedence, unary minus, if, functions, error positions, a property test on random text),
units (conversion of source outputs, checking at connections) and the fixed-step solver.
"""

import math

import casadi as ca
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from scipy.interpolate import CubicSpline, PchipInterpolator

import drivetrain as dt
from drivetrain.library import catalog
from drivetrain.library.foundation.signals._expression import parse, to_casadi

SIGNAL_TYPES = ["Abs", "Add", "Constant", "Divide", "Expression", "FirstOrderLag", "Gain",
                "Integrator", "Lookup1D", "Product", "Pulse", "Ramp", "Saturation", "Sine",
                "Step", "TimeTable"]
SOURCES = ["Constant", "Step", "Ramp", "Sine", "Pulse", "TimeTable"]
FIXED = dict(solver="fixed", fixed_step=1e-3)
TIGHT = dict(relative_tolerance=1e-9, absolute_tolerance=1e-12)


def snake(name):
    return "".join("_" + c.lower() if c.isupper() else c for c in name).lstrip("_")


def run(model, solver="variable", stop_time=1.0, output_interval=0.01, **settings):
    # the variable-step rows between events are IDA's interpolants: tight tolerances make
    # outputs that are nonlinear in time match their formulas to ~1e-9
    extra = dict(FIXED) if solver == "fixed" else dict(TIGHT)
    extra.update(settings)
    return model.simulate(stop_time=stop_time, output_interval=output_interval, **extra)


def row(result, t):
    """Index of the result row at exactly time t (it must exist)."""
    rows = np.flatnonzero(result.time == t)
    assert rows.size == 1, f"expected one row at exactly t = {t!r}, found {rows.size}"
    return int(rows[0])


def single(type_name, solver="variable", stop_time=1.0, output_interval=0.01, **params):
    model = dt.Model(type_name.lower())
    model.add("src", type_name, **params)
    return run(model, solver, stop_time, output_interval)


# ---- declarations ---------------------------------------------------------------------------

@pytest.mark.parametrize("type_name", SIGNAL_TYPES)
def test_every_block_has_its_own_file_and_documents_its_formula(type_name):
    module, folder = catalog.entries()[type_name]
    assert folder == "foundation/signals"
    assert module.rsplit(".", 1)[1] == snake(type_name)
    cls = catalog.load(type_name)
    assert (cls.__doc__ or "").strip()
    names = [p.name for p in cls("b").active_ports()]
    assert names[-1] == "out"
    if type_name in SOURCES:
        assert cls.declaration("unit").default == "1"
    else:
        assert cls.declaration("unit").default == ""
    one_input = {"Gain", "Saturation", "Abs", "Lookup1D", "FirstOrderLag", "Integrator"}
    if type_name in one_input:
        assert names == ["in", "out"]


# ---- sources --------------------------------------------------------------------------------

def test_constant_converts_its_unit_to_si():
    model = dt.Model("units")
    model.add("speed", "Constant", value=1000, unit="rpm")
    model.add("temperature", "Constant", value=20, unit="degC")
    model.add("plain", "Constant", value=3.5)
    result = run(model, stop_time=0.1, output_interval=0.05)
    assert result["speed.out"] == pytest.approx(104.71975511965977, rel=1e-12)
    assert result["temperature.out"] == pytest.approx(293.15, rel=1e-12)
    assert result["plain.out"] == pytest.approx(3.5)


def test_step_jumps_exactly_at_the_step_time():
    # the output grid (0.15 s) does not contain 0.4 s: the event adds that row
    result = single("Step", step_time=0.4, initial_value=2.0, final_value=-1.0,
                    output_interval=0.15)
    k = row(result, 0.4)
    assert result["src.out"][k] == -1.0
    assert np.all(result["src.out"][:k] == 2.0)
    assert np.all(result["src.out"][k:] == -1.0)
    assert np.all(np.diff(result.time) > 0), "each event time appears once"


def test_step_at_time_zero_and_its_unit():
    result = single("Step", step_time=0.0, initial_value=0.0, final_value=2.0, unit="kN",
                    stop_time=0.2, output_interval=0.1)
    assert np.all(result["src.out"] == 2000.0)


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_step_into_an_integrator_is_exact_on_each_side(solver):
    model = dt.Model("step_integral")
    model.add("step", "Step", step_time=0.4, initial_value=1.0, final_value=3.0)
    model.add("integral", "Integrator", initial_output=0.5)
    model.connect("step.out", "integral.in")
    result = run(model, solver)
    t = result.time
    truth = 0.5 + np.where(t < 0.4, t, 0.4 + 3.0 * (t - 0.4))
    expected_step = np.where(t >= 0.4, 3.0, 1.0)
    assert np.array_equal(result["step.out"], expected_step)
    # variable step: exact (the solver stops at 0.4); backward Euler: one step of 1 ms smeared
    tolerance = 1e-9 if solver == "variable" else 2.1e-3
    assert np.max(np.abs(result["integral.out"] - truth)) < tolerance


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_ramp_follows_its_formula(solver):
    result = single("Ramp", solver, start_time=0.25, slope=60.0, initial_output=30.0,
                    unit="rpm")
    t = result.time
    rpm = 30.0 + 60.0 * np.maximum(t - 0.25, 0.0)
    assert result["src.out"] == pytest.approx(rpm * math.pi / 30.0, rel=1e-12, abs=1e-12)
    if solver == "variable":
        row(result, 0.25)


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_sine_follows_its_formula(solver):
    result = single("Sine", solver, amplitude=2.0, frequency=3.0, phase=0.5, bias=1.0,
                    start_time=0.2)
    t = result.time
    wave = np.where(t >= 0.2, np.sin(2 * np.pi * 3.0 * (t - 0.2) + 0.5), np.sin(0.5))
    assert result["src.out"] == pytest.approx(1.0 + 2.0 * wave, abs=1e-8)


PULSE = dict(amplitude=2.0, period=0.3, pulse_width=40.0, phase_delay=0.1)


def pulse_truth(t, amplitude, period, pulse_width, phase_delay):
    tau = np.asarray(t) - phase_delay
    position = tau - np.floor(tau / period) * period
    return np.where((tau >= 0) & (position < pulse_width / 100 * period), amplitude, 0.0)


def test_pulse_edges_are_exact_events():
    model = dt.Model("pulse")
    model.add("pulse", "Pulse", **PULSE)
    model.add("on_time", "Integrator")
    model.connect("pulse.out", "on_time.in")
    result = run(model, stop_time=1.0, output_interval=0.05)
    rises = [0.1, 0.4, 0.7, 1.0]
    falls = [0.22, 0.52, 0.82]
    out = result["pulse.out"]
    for edge, after in [(x, 2.0) for x in rises] + [(x, 0.0) for x in falls]:
        close = np.flatnonzero(np.abs(result.time - edge) < 1e-12)
        assert close.size == 1, f"one row at the edge {edge}"
        assert out[close[0]] == after, f"the value after the edge at {edge}"
        assert out[close[0] - 1] == 2.0 - after, f"the value before the edge at {edge}"
    assert np.all(out[result.time < 0.1] == 0.0)
    # between the edges: the formula (away from edges, where floating point cannot differ)
    edges = np.array(rises + falls)
    away = np.min(np.abs(result.time[:, None] - edges[None, :]), axis=1) > 1e-9
    assert np.array_equal(out[away], pulse_truth(result.time[away], **PULSE))
    # exact on each side: three pulses of 0.12 s each, then the fourth starts at 1.0 s
    assert result["on_time.out"][-1] == pytest.approx(3 * 0.12 * 2.0, abs=1e-9)


def test_pulse_fixed_step_and_limits():
    result = single("Pulse", "fixed", **PULSE)
    t = result.time
    edges = np.array([0.1, 0.22, 0.4, 0.52, 0.7, 0.82, 1.0])
    away = np.min(np.abs(t[:, None] - edges[None, :]), axis=1) > 1e-9
    assert np.array_equal(result["src.out"][away], pulse_truth(t[away], **PULSE))
    full = single("Pulse", amplitude=1.5, period=0.1, pulse_width=100, phase_delay=0.05,
                  unit="mm", stop_time=0.5, output_interval=0.01)
    assert np.all(full["src.out"][full.time >= 0.05] == 0.0015)
    assert np.all(full["src.out"][full.time < 0.05] == 0.0)
    with pytest.raises(dt.ParameterError, match=r"'pulse_width'.*100 %"):
        dt.Model("p").add("p", "Pulse", pulse_width=150).finalize()
    with pytest.raises(dt.ParameterError, match="'period'"):
        dt.Model("p").add("p", "Pulse", period=0)


TABLE_TIME = [0.1, 0.35, 0.5, 0.8]
TABLE_VALUES = [1.0, 3.0, -2.0, 0.5]


def hold_truth(t, time, values):
    index = np.clip(np.searchsorted(time, t, side="right") - 1, 0, len(time) - 1)
    return np.asarray(values)[index]


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_time_table_interpolations(solver):
    model = dt.Model("tables")
    model.add("lin", "TimeTable", time=TABLE_TIME, values=TABLE_VALUES)
    model.add("zoh", "TimeTable", time=TABLE_TIME, values=TABLE_VALUES,
              interpolation="zero_order_hold", unit="bar")
    result = run(model, solver, output_interval=0.03)
    t = result.time
    assert result["lin.out"] == pytest.approx(np.interp(t, TABLE_TIME, TABLE_VALUES),
                                              abs=1e-12)
    assert np.array_equal(result["zoh.out"], 1e5 * hold_truth(t, TABLE_TIME, TABLE_VALUES))
    if solver == "variable":
        for breakpoint, value in zip(TABLE_TIME, TABLE_VALUES):
            k = row(result, breakpoint)
            assert result["zoh.out"][k] == 1e5 * value
            assert result["lin.out"][k] == pytest.approx(value, abs=1e-12)


def test_time_table_from_a_csv_file(tmp_path):
    path = tmp_path / "profile.csv"
    path.write_text("time,speed\n# a comment\n0.0, 0\n0.5, 100\n\n1.0, 50\n", encoding="utf-8")
    model = dt.Model("file_table")
    model.add("profile", "TimeTable", file=str(path), unit="rpm")
    model.add("held", "TimeTable", file=str(path), interpolation="zero_order_hold")
    result = run(model, stop_time=1.2, output_interval=0.1)
    t = result.time
    rpm = np.interp(t, [0.0, 0.5, 1.0], [0.0, 100.0, 50.0])
    assert result["profile.out"] == pytest.approx(rpm * math.pi / 30, abs=1e-12)
    assert np.array_equal(result["held.out"], hold_truth(t, [0.0, 0.5, 1.0], [0, 100, 50]))
    # new values of the same length: no recompilation, new output
    compiled = model.compile()
    path.write_text("0.0, 10\n0.5, 20\n1.0, 30\n", encoding="utf-8")
    assert model.compile() is compiled
    result = run(model, stop_time=1.2, output_interval=0.1)
    assert np.array_equal(result["held.out"], hold_truth(result.time, [0.0, 0.5, 1.0],
                                                         [10, 20, 30]))


def test_time_table_errors(tmp_path):
    def finalize(**params):
        block = dt.Model("m").add("tt", "TimeTable", **params)
        block.finalize()
        return block

    with pytest.raises(dt.ParameterError, match=r"TimeTable block 'tt', parameter 'time'.*"
                                                r"strictly increasing"):
        finalize(time=[0, 1, 1], values=[1, 2, 3])
    with pytest.raises(dt.ParameterError, match=r"parameter 'values'.*same length"):
        finalize(time=[0, 1, 2], values=[1, 2])
    with pytest.raises(dt.ParameterError, match=r"parameter 'file'.*cannot read"):
        finalize(file=str(tmp_path / "missing.csv"))
    bad = tmp_path / "bad.csv"
    bad.write_text("t,v\n0,1\n1,2,3\n", encoding="utf-8")
    with pytest.raises(dt.ParameterError, match=r"line 3: expected two columns"):
        finalize(file=str(bad))
    bad.write_text("0,1\n1,x\n", encoding="utf-8")
    with pytest.raises(dt.ParameterError, match=r"line 2: expected two numbers"):
        finalize(file=str(bad))
    bad.write_text("0,1\n2,2\n1,3\n", encoding="utf-8")
    with pytest.raises(dt.ParameterError, match=r"strictly increasing; row 3"):
        finalize(file=str(bad))
    good = tmp_path / "good.csv"
    good.write_text("0,1\n1,2\n", encoding="utf-8")
    with pytest.raises(dt.ParameterError, match=r"either 'file' or 'time' and 'values'"):
        finalize(file=str(good), time=[0, 1])


# ---- Lookup1D -------------------------------------------------------------------------------

BREAKS = np.array([0.0, 0.5, 1.5, 2.0, 3.5, 5.0])
TABLE = np.array([0.0, 1.0, 0.5, 0.5, 2.0, 1.8])


def lookup_truth(x, breaks, table, interpolation, extrapolation):
    breaks, table = np.asarray(breaks, float), np.asarray(table, float)
    if interpolation == "linear":
        inside = np.interp(x, breaks, table)
    elif interpolation == "cubic":
        inside = PchipInterpolator(breaks, table)(x)
    else:
        inside = CubicSpline(breaks, table)(x)  # not-a-knot, as documented
    if extrapolation == "from_last_point":
        below = np.full_like(x, table[0])
        above = np.full_like(x, table[-1])
    else:
        below = table[0] + (table[1] - table[0]) / (breaks[1] - breaks[0]) * (x - breaks[0])
        above = table[-1] + (table[-1] - table[-2]) / (breaks[-1] - breaks[-2]) * (x - breaks[-1])
    return np.where(x < breaks[0], below, np.where(x > breaks[-1], above, inside))


def lookup_model(interpolation, extrapolation, breaks=BREAKS, table=TABLE):
    model = dt.Model("lookup")
    # the input sweeps -1 .. 6.5 in 1 s: off-grid points inside and both extrapolations
    model.add("x", "Ramp", start_time=0.0, slope=7.5, initial_output=-1.0)
    model.add("lut", "Lookup1D", breakpoints=list(breaks), table=list(table),
              interpolation=interpolation, extrapolation=extrapolation)
    model.connect("x.out", "lut.in")
    return model


@pytest.mark.parametrize("extrapolation", ["from_last_2_points", "from_last_point"])
@pytest.mark.parametrize("interpolation", ["linear", "cubic", "spline"])
def test_lookup_matches_scipy_and_a_new_table_does_not_recompile(interpolation, extrapolation):
    model = lookup_model(interpolation, extrapolation)
    result = run(model, output_interval=0.0073)
    x = result["x.out"]
    assert x.min() < BREAKS[0] and x.max() > BREAKS[-1]
    truth = lookup_truth(x, BREAKS, TABLE, interpolation, extrapolation)
    assert np.max(np.abs(result["lut.out"] - truth)) < 1e-9

    compiled = model.compile()
    new_table = [1.0, -1.0, 2.0, 4.0, 3.0, 3.5]
    model.set("lut.table", new_table)
    model.set("lut.breakpoints", [0.0, 1.0, 1.5, 2.5, 3.0, 6.0])
    assert model.compile() is compiled
    result = run(model, output_interval=0.0073)
    truth = lookup_truth(result["x.out"], [0.0, 1.0, 1.5, 2.5, 3.0, 6.0], new_table,
                         interpolation, extrapolation)
    assert np.max(np.abs(result["lut.out"] - truth)) < 1e-9


@pytest.mark.parametrize("points", [2, 3])
@pytest.mark.parametrize("interpolation", ["cubic", "spline"])
def test_lookup_short_tables_match_scipy(interpolation, points):
    breaks, table = BREAKS[:points] * 4, TABLE[1:points + 1] * [1, -2, 3][:points]
    model = lookup_model(interpolation, "from_last_2_points", breaks, table)
    result = run(model, output_interval=0.011)
    truth = lookup_truth(result["x.out"], breaks, table, interpolation, "from_last_2_points")
    assert np.max(np.abs(result["lut.out"] - truth)) < 1e-9


def test_lookup_fixed_step_and_units_and_validation():
    result = run(lookup_model("spline", "from_last_2_points"), "fixed", output_interval=0.01)
    truth = lookup_truth(result["x.out"], BREAKS, TABLE, "spline", "from_last_2_points")
    assert np.max(np.abs(result["lut.out"] - truth)) < 1e-9

    # breakpoints in rpm, table in kN*m: 1500 rpm -> 2.5 kN*m; the output may drive a torque
    model = dt.Model("torque_map")
    model.add("speed", "Constant", value=1500, unit="rpm")
    model.add("map", "Lookup1D", breakpoints=[0, 1000, 2000], table=[1, 2, 3],
              breakpoints_unit="rpm", unit="kN*m")
    model.add("motor", "IdealTorqueSource")
    model.add("rotor", "Inertia", inertia=10.0)
    model.add("ground", "MechanicalRotationalReference")
    model.connect("speed.out", "map.in")
    model.connect("map.out", "motor.S")
    model.connect("motor.R", "rotor.I")
    model.connect("motor.C", "ground.W")
    result = run(model, stop_time=0.5, output_interval=0.1)
    assert result["map.out"] == pytest.approx(2500.0, rel=1e-12)
    assert result["rotor.w"] == pytest.approx(250.0 * result.time, rel=1e-9, abs=1e-12)

    with pytest.raises(dt.ParameterError, match=r"Lookup1D block 'lut', parameter 'table'"):
        dt.Model("m").add("lut", "Lookup1D", breakpoints=[0, 1, 2], table=[0, 1]).finalize()
    with pytest.raises(dt.ParameterError, match=r"'breakpoints'.*strictly increasing"):
        dt.Model("m").add("lut", "Lookup1D", breakpoints=[0, 2, 1], table=[0, 1, 2])


# ---- math blocks ----------------------------------------------------------------------------

@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_math_blocks_follow_their_formulas(solver):
    model = dt.Model("math")
    model.add("a", "Sine", amplitude=2.0, frequency=1.5)
    model.add("b", "Ramp", slope=1.0, initial_output=0.5)
    model.add("c", "Constant", value=-0.25)
    model.add("gain", "Gain", gain=-3.0)
    model.add("add", "Add", signs="+-+")
    model.add("product", "Product")
    model.add("divide", "Divide")
    model.add("saturation", "Saturation", upper_limit=1.2, lower_limit=-0.7)
    model.add("abs", "Abs")
    model.connect("a.out", "gain.in", "add.in1", "product.in1", "divide.in1", "saturation.in",
                  "abs.in")
    model.connect("b.out", "add.in2", "product.in2", "divide.in2")
    model.connect("c.out", "add.in3")
    result = run(model, solver)
    a, b = result["a.out"], result["b.out"]
    # rows between events are interpolants of the variable-step solver: agree to ~1e-9
    close = dict(abs=1e-8) if solver == "variable" else dict(abs=1e-12)
    assert result["gain.out"] == pytest.approx(-3.0 * a, **close)
    assert result["add.out"] == pytest.approx(a - b - 0.25, **close)
    assert result["product.out"] == pytest.approx(a * b, **close)
    assert result["divide.out"] == pytest.approx(a / b, **close)
    assert result["saturation.out"] == pytest.approx(np.clip(a, -0.7, 1.2), **close)
    assert result["abs.out"] == pytest.approx(np.abs(a), **close)
    assert a.max() > 1.2 and a.min() < -0.7


def test_math_block_rules():
    with pytest.raises(dt.ParameterError, match=r"Saturation block 's', parameter "
                                                r"'upper_limit'.*greater than the lower"):
        dt.Model("m").add("s", "Saturation", upper_limit=-1, lower_limit=1).finalize()
    with pytest.raises(dt.ParameterError, match=r"Add block 'a', parameter 'signs'"):
        dt.Model("m").add("a", "Add", signs="+x")
    with pytest.raises(dt.ParameterError, match=r"'signs'"):
        dt.Model("m").add("a", "Add", signs="")
    with pytest.raises(dt.ParameterError, match=r"'time_constant'"):
        dt.Model("m").add("f", "FirstOrderLag", time_constant=0)
    with pytest.raises(dt.ParameterError, match=r"Gain block 'g', parameter 'unit'"):
        dt.Model("m").add("g", "Gain", unit="furlongs per bogus")
    model = dt.Model("m")
    model.add("a", "Add", signs="-")
    with pytest.raises(dt.ConnectionError, match="in2"):
        model.connect("a.out", "a.in2")


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_first_order_lag_closed_form(solver):
    model = dt.Model("lag")
    model.add("u", "Step", step_time=0.3, initial_value=2.0, final_value=-1.0)
    model.add("lag", "FirstOrderLag", time_constant=0.2, initial_output=0.5)
    model.connect("u.out", "lag.in")
    result = run(model, solver)
    t = result.time
    before = 2.0 + (0.5 - 2.0) * np.exp(-t / 0.2)
    at_step = 2.0 + (0.5 - 2.0) * math.exp(-0.3 / 0.2)
    after = -1.0 + (at_step + 1.0) * np.exp(-(t - 0.3) / 0.2)
    truth = np.where(t < 0.3, before, after)
    # backward Euler: O(h) error, largest just after the step (h * jump / time_constant)
    tolerance = 1e-6 if solver == "variable" else 2e-2
    assert np.max(np.abs(result["lag.out"] - truth)) < tolerance
    assert result["lag.out"][0] == 0.5


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_integrator_closed_form(solver):
    model = dt.Model("integrator")
    model.add("u", "Sine", amplitude=3.0, frequency=2.0)
    model.add("integral", "Integrator", initial_output=-1.0)
    model.connect("u.out", "integral.in")
    result = run(model, solver)
    w = 2 * np.pi * 2.0
    truth = -1.0 + 3.0 * (1 - np.cos(w * result.time)) / w
    tolerance = 1e-6 if solver == "variable" else 1e-2
    assert np.max(np.abs(result["integral.out"] - truth)) < tolerance


# ---- Expression -----------------------------------------------------------------------------

def evaluate(text, t=0.0, *u):
    parsed = parse(text)
    t_symbol = ca.SX.sym("t")
    inputs = [ca.SX.sym(f"u{k}") for k in range(1, 5)]
    expression = to_casadi(parsed, t_symbol, inputs)
    function = ca.Function("f", [t_symbol] + inputs, [expression])
    values = list(u) + [0.0] * (4 - len(u))
    return float(function(t, *values))


@pytest.mark.parametrize("text, expected", [
    ("1 + 2*3", 7.0), ("(1 + 2)*3", 9.0), ("2*3^2", 18.0), ("-2^2", -4.0), ("(-2)^2", 4.0),
    ("2^3^2", 512.0), ("2**3**2", 512.0), ("2^-1", 0.5), ("-u1", -1.5), ("--u1", 1.5),
    ("+-+u1", -1.5), ("1 - 2 - 3", -4.0), ("8/4/2", 1.0), ("2*-3", -6.0), ("1e-3*2e3", 2.0),
    (".5 + 1.", 1.5), ("u1 > 1", 1.0), ("u1 < 1", 0.0), ("u1 >= 1.5", 1.0),
    ("u1 <= 1.4", 0.0), ("u1 == 1.5", 1.0), ("u1 != 1.5", 0.0), ("1 + 2 < 4", 1.0),
    ("if(u1 > 1, 10, 20)", 10.0), ("if(u2, 10, 20)", 20.0), ("if(u1 - 1.5, 1, 2)", 2.0),
    ("abs(-3) + sign(-2) + sign(0)", 2.0), ("sqrt(16) + exp(0) + log(1)", 5.0),
    ("sin(pi/2) + cos(pi) + tan(0)", 0.0), ("asin(1) + acos(1) + atan(1)", 0.75 * math.pi),
    ("atan2(1, -1)", 0.75 * math.pi), ("tanh(0.5)", math.tanh(0.5)),
    ("min(3, u1, 2) + max(-1, u2)", 1.5), ("max(u1, u2, 7, -2)", 7.0),
    ("10*sin(2*pi*5*t)", 10 * math.sin(2 * math.pi * 5 * 0.01)), ("-0.4*abs(u1)*u1", -0.9),
    ("u3 * t", 3.0 * 0.01), ("pi", math.pi),
])
def test_expression_language(text, expected):
    assert evaluate(text, 0.01, 1.5, 0.0, 3.0) == pytest.approx(expected, rel=1e-14, abs=1e-15)


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_expression_block_in_a_model(solver):
    model = dt.Model("expressions")
    # x passes 0.5 at t = 0.7515 s: the comparison is a zero crossing, the output jumps there
    model.add("x", "Ramp", slope=2.0, initial_output=-1.003)
    model.add("wave", "Expression", expression="10*sin(2*pi*5*t)")
    model.add("drag", "Expression", expression="-0.4*abs(u1)*u1")
    model.add("pick", "Expression", expression="if(u1 > 0.5, u1^2, -u2) + 0*u3", inputs=3)
    model.connect("x.out", "drag.in1", "pick.in1")
    model.connect("wave.out", "pick.in2", "pick.in3")
    result = run(model, solver)
    t, x = result.time, result["x.out"]
    wave = 10 * np.sin(2 * np.pi * 5 * t)
    assert result["wave.out"] == pytest.approx(wave, abs=1e-7)
    assert result["drag.out"] == pytest.approx(-0.4 * np.abs(x) * x, abs=1e-9)
    # the row at the crossing (x = 0.5 to round-off) holds the values after it
    assert result["pick.out"] == pytest.approx(np.where(x > 0.5 - 1e-12, x ** 2, -wave),
                                               abs=1e-7)
    if solver == "variable":
        k = int(np.flatnonzero(np.abs(result.time - 0.7515) < 1e-9)[-1])
        assert result["pick.out"][k] == pytest.approx(0.25, abs=1e-8)
        assert result.time[k - 1] == 0.75 and result["pick.out"][k - 1] == pytest.approx(
            -10 * math.sin(2 * math.pi * 5 * 0.75), abs=1e-7)


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_expression_conditions_integrate_exactly(solver):
    """A comparison is a discrete condition switched at its zero crossing, so an integrator of
    a switched expression sees each branch exactly on its side."""
    model = dt.Model("switched")
    model.add("x", "Ramp", slope=2.0, initial_output=-1.003)
    model.add("f", "Expression", expression="if(u1 >= 0.5, u1^2, -u1) + sign(u1 - 0.2)")
    model.add("integral", "Integrator")
    model.connect("x.out", "f.in1")
    model.connect("f.out", "integral.in")
    result = run(model, solver)
    x0, t1, t2 = -1.003, (0.2 + 1.003) / 2, (0.5 + 1.003) / 2

    def x_integral(a, b, power):
        # integral of x(t)^power dt from a to b, x = x0 + 2 t
        return ((x0 + 2 * b) ** (power + 1) - (x0 + 2 * a) ** (power + 1)) / (2 * (power + 1))

    truth = (-x_integral(0, t2, 1) + x_integral(t2, 1.0, 2) - t1 + (1.0 - t1))
    tolerance = 1e-7 if solver == "variable" else 1e-2
    assert result["integral.out"][-1] == pytest.approx(truth, abs=tolerance)


def test_zero_crossing_on_an_output_time():
    """A condition that switches exactly at an output time (the solver restarts there)."""
    model = dt.Model("aligned")
    model.add("x", "Ramp", slope=2.0, initial_output=-1.0)
    model.add("f", "Expression", expression="u1 > 0")
    model.connect("x.out", "f.in1")
    result = run(model, output_interval=0.1)
    assert result["f.out"][-1] == 1.0


def test_expression_ports_follow_the_inputs():
    model = dt.Model("m")
    block = model.add("f", "Expression", expression="u2 + t")
    assert [p.name for p in block.active_ports()] == ["in1", "in2", "out"]
    block.set("inputs", 4)
    assert [p.name for p in block.active_ports()] == ["in1", "in2", "in3", "in4", "out"]
    block.set("inputs", 1)
    with pytest.raises(dt.ParameterError, match=r"'inputs'.*uses u2"):
        block.finalize()
    block.set("inputs", 0)
    block.set("expression", "u1")
    with pytest.raises(dt.ConnectionError, match="in2"):
        model.connect("f.out", "f.in2")


@pytest.mark.parametrize("text, problem, position", [
    ("1 +", "unexpected end of expression", 4),
    ("2 t", "missing operator", 3),
    ("sin(t", "expected ')'", 6),
    ("(1 + 2))", "unexpected ')'", 8),
    ("foo(1)", "unknown function 'foo'", 1),
    ("t + x", "unknown name 'x'", 5),
    ("u1 + u0", "unknown name 'u0'", 6),
    ("Sin(t)", "did you mean 'sin'", 1),
    ("sqrt", "'sqrt' is a function", 1),
    ("atan2(1)", "atan2 takes 2 arguments, got 1", 1),
    ("1 < t < 2", "cannot be chained", 7),
    ("u1 = 2", "unexpected character '='", 4),
    ("__import__(1)", "unknown function '__import__'", 1),
    ("", "empty expression", 1),
    ("2 $ 3", "unexpected character '$'", 3),
    ("1e999", "out of range", 1),
    ("(" * 100 + "1" + ")" * 100, "nested more than", 61),
])
def test_expression_errors_name_block_parameter_and_position(text, problem, position):
    with pytest.raises(dt.ParameterError) as caught:
        dt.Model("m").add("f", "Expression", expression=text)
    message = str(caught.value)
    assert "Expression block 'f', parameter 'expression'" in message
    assert problem in message
    assert f"at position {position} " in message


TOKENS = ["u1", "u2", "t", "pi", "1", "2.5", "1e3", ".5", "+", "-", "*", "/", "^", "**", "(",
          ")", ",", "<", ">=", "==", "!=", "if(", "sin(", "max(", "atan2(", "sqrt(", " ", "x",
          "u0", "3)", "!", "="]
def _atan2_off_the_cut(y, x):
    if y == 0 and x <= 0:
        raise ValueError("on the branch cut (or at the origin)")
    return math.atan2(y + 0.0, x + 0.0)


POINT = {"t": 0.3, "pi": math.pi, "u1": 0.5, "u2": -1.25, "u3": 2.0}


def _safe(function, *args):
    if any(a is None for a in args):
        return None
    try:
        value = function(*args)
    except (ArithmeticError, ValueError):
        return None
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else None


_BINARY = {"+": lambda a, b: a + b, "-": lambda a, b: a - b, "*": lambda a, b: a * b,
           "/": lambda a, b: a / b, "^": math.pow, "**": math.pow,
           "<": lambda a, b: float(a < b), "<=": lambda a, b: float(a <= b),
           ">": lambda a, b: float(a > b), ">=": lambda a, b: float(a >= b),
           "==": lambda a, b: float(a == b), "!=": lambda a, b: float(a != b)}
_UNARY = {"abs": abs, "sign": lambda x: float(np.sign(x)), "sqrt": math.sqrt, "exp": math.exp,
          "log": math.log, "sin": math.sin, "cos": math.cos, "tan": math.tan,
          "asin": math.asin, "acos": math.acos, "atan": math.atan, "tanh": math.tanh}


def _combine(children):
    """Texts with their values at POINT (by Python's math), written with parentheses."""
    pair = st.tuples(children, children)
    return st.one_of(
        st.tuples(pair, st.sampled_from(sorted(_BINARY))).map(
            lambda x: (f"({x[0][0][0]} {x[1]} {x[0][1][0]})",
                       _safe(_BINARY[x[1]], x[0][0][1], x[0][1][1]))),
        children.map(lambda x: (f"(-{x[0]})", _safe(lambda v: -v, x[1]))),
        st.tuples(st.sampled_from(sorted(_UNARY)), children).map(
            lambda x: (f"{x[0]}({x[1][0]})", _safe(_UNARY[x[0]], x[1][1]))),
        # the sign of a zero is not kept through CasADi's simplifications, so atan2 on its
        # branch cut (y = 0, x <= 0: +pi, -pi or 0 by the signs of the zeros) is not compared
        pair.map(lambda x: (f"atan2({x[0][0]}, {x[1][0]})",
                            _safe(_atan2_off_the_cut, x[0][1], x[1][1]))),
        st.tuples(st.sampled_from(["min", "max"]), st.lists(children, min_size=2, max_size=3)).map(
            lambda x: (f"{x[0]}({', '.join(c[0] for c in x[1])})",
                       _safe(min if x[0] == "min" else max, *[c[1] for c in x[1]]))),
        st.tuples(children, pair).map(
            lambda x: (f"if({x[0][0]}, {x[1][0][0]}, {x[1][1][0]})",
                       _safe(lambda c, a, b: a if c != 0 else b, x[0][1], x[1][0][1],
                             x[1][1][1]))),
    )


GENERATED = st.recursive(
    st.sampled_from(sorted(POINT) + ["0", "1", "2.5", "1e-3", ".5", "3."]).map(
        lambda name: (name, POINT.get(name, None) if name in POINT else float(name))),
    _combine, max_leaves=10)


def _mutated(draw_source):
    text, position, character, delete = draw_source
    position = min(position, len(text))
    if delete and text:
        return text[:position] + text[position + 1:]
    return text[:position] + character + text[position:]


RANDOM_TEXT = st.one_of(
    st.text(max_size=30),
    st.lists(st.sampled_from(TOKENS), max_size=25).map("".join),
    GENERATED.map(lambda pair: pair[0]),
    st.tuples(GENERATED.map(lambda pair: pair[0]), st.integers(0, 60),
              st.sampled_from(list("()+-*/^,<=>! xu1.e")), st.booleans()).map(_mutated),
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(RANDOM_TEXT)
def test_random_text_gives_a_working_block_or_a_parameter_error(text):
    try:
        block = dt.Model("m").add("f", "Expression", expression=text)
        block.finalize()
    except dt.ParameterError:
        return
    count = block.input_count()
    assert [p.name for p in block.active_ports()] == [f"in{k}" for k in
                                                      range(1, count + 1)] + ["out"]
    t = ca.SX.sym("t")
    inputs = [ca.SX.sym(f"u{k}") for k in range(1, count + 1)]
    expression = to_casadi(block._parsed(), t, inputs)
    function = ca.Function("f", [t] + inputs, [expression])
    function(0.3, *[0.5 * k for k in range(1, count + 1)])


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(GENERATED)
def test_generated_expressions_evaluate_like_python_math(pair):
    text, expected = pair
    value = evaluate(text, POINT["t"], POINT["u1"], POINT["u2"], POINT["u3"])
    if expected is not None:
        assert value == pytest.approx(expected, rel=1e-9, abs=1e-12), text


# ---- units at connections -------------------------------------------------------------------

def torque_network(source_type, **params):
    model = dt.Model("torque")
    model.add("cmd", source_type, **params)
    model.add("motor", "IdealTorqueSource")
    model.add("rotor", "Inertia", inertia=2.0)
    model.add("ground", "MechanicalRotationalReference")
    model.connect("cmd.out", "motor.S")
    model.connect("motor.R", "rotor.I")
    model.connect("motor.C", "ground.W")
    return model


@pytest.mark.parametrize("source_type, params", [
    ("Constant", {"value": 3.0, "unit": "m"}),
    ("Gain", {"unit": "rad/s"}),
])
def test_a_signal_of_another_dimension_is_a_connection_error(source_type, params):
    model = torque_network(source_type, **params)
    if source_type == "Gain":
        model.add("c", "Constant", value=1.0)
        model.connect("c.out", "cmd.in")
    with pytest.raises(dt.ConnectionError) as caught:
        model.compile()
    message = str(caught.value)
    assert "cmd.out" in message and "motor.S" in message


def test_signals_of_the_right_dimension_drive_physical_ports():
    model = torque_network("Step", step_time=0.5, initial_value=0.0, final_value=4.0,
                           unit="kN*m")
    result = run(model, stop_time=1.0, output_interval=0.1)
    truth = np.where(result.time < 0.5, 0.0, 4000.0 / 2.0 * (result.time - 0.5))
    assert result["rotor.w"] == pytest.approx(truth, abs=1e-6)
    # a math block without a declared unit is not checked; with one, it is
    model = torque_network("Gain", gain=2.0)
    model.add("c", "Constant", value=1.5, unit="m")
    model.connect("c.out", "cmd.in")
    result = run(model, stop_time=0.2, output_interval=0.1)
    assert result["rotor.w"][-1] == pytest.approx(1.5 * 2.0 / 2.0 * 0.2, rel=1e-9)
    model = torque_network("Gain", gain=2.0, unit="N*m")
    model.add("c", "Constant", value=1.5)
    model.connect("c.out", "cmd.in")
    model.compile()


@pytest.mark.parametrize("expression, value", [("sqrt(u1)", 2.0), ("log(u1)", math.log(4.0)),
                                               ("1/u1", 0.25)])
def test_signals_get_their_values_before_the_initial_solve(expression, value):
    # signal unknowns start at 0, where sqrt, log and 1/u are singular or undefined; the
    # initialisation first computes what follows from one equation each (the constant 4,
    # then the expression), so the run starts from the right torque
    model = torque_network("Expression", expression=expression, unit="N*m")
    model.add("four", "Constant", value=4.0)
    model.connect("four.out", "cmd.in1")
    for solver in ({"solver": "variable"}, FIXED):
        result = model.simulate(stop_time=1.0, **solver)
        assert result["cmd.out"] == pytest.approx(np.full(len(result.time), value), rel=1e-12)
        assert result["rotor.w"][-1] == pytest.approx(value / 2.0, rel=1e-9)


def test_a_ramp_starting_at_the_start_time_has_its_slope_from_the_first_instant():
    # a velocity source following a ramp that starts at t = 0 accelerates an inertia at the
    # ramp's slope from t = 0 on (not at half of it, the one-sided derivative of a kink)
    model = dt.Model("ramp")
    model.add("cmd", "Ramp", slope=10.0, unit="rad/s")
    model.add("src", "IdealAngularVelocitySource")
    model.add("J", "Inertia", inertia=2.0)
    model.add("g", "MechanicalRotationalReference")
    model.connect("cmd.out", "src.S")
    model.connect("src.R", "J.I")
    model.connect("src.C", "g.W")
    for solver in ({"solver": "variable"}, FIXED):
        result = model.simulate(stop_time=0.5, **solver)
        assert result["J.I.t"] == pytest.approx(np.full(len(result.time), 20.0), rel=1e-9)
