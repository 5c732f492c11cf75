"""Machine code from CasADi's instruction lists: every translated operation computes what
CasADi's own evaluation computes, long functions cut into pieces included, and an operation
without a translation leaves the model to CasADi with a warning."""

import logging
import math

import casadi as ca
import numpy as np
import pytest

from drivetrain.codegen import llvm_ir, machine_code
from drivetrain.codegen.native import NativeModel, model_object_code
from drivetrain.solve.sundials import accessor_symbols


def _native(function):
    """A residual-shaped CasADi function compiled, the other model functions empty."""
    args = [ca.SX.sym(name, function.size1_in(i))
            for i, name in enumerate(("t", "y", "yp", "p", "m"))]
    empty = ca.Function("empty", args, [ca.SX(0, 1)])
    jacobian = ca.Function("jacobian", args + [ca.SX.sym("cj")], [ca.SX(0, 1)])
    code = model_object_code(function, jacobian, empty, empty,
                             {"y": function.size1_in(1), "m": function.size1_in(4),
                              "observe": 0})
    return NativeModel(machine_code.load(code, accessor_symbols()))


def _model_function(expressions, n=4):
    t, y, yp = ca.SX.sym("t"), ca.SX.sym("y", n), ca.SX.sym("yp", n)
    p, m = ca.SX.sym("p", 2), ca.SX.sym("m", 1)
    return ca.Function("residual", [t, y, yp, p, m], [ca.vertcat(*expressions(t, y, yp, p, m))])


def _compare(function, points):
    native = _native(function)
    for t, y, yp, p, m in points:
        args = [t] + [np.array(a, dtype=float) for a in (y, yp, p, m)]
        expected = np.array(function(*args), dtype=float).ravel()
        out = np.full(expected.size, 123.0)
        native.residual(*args, out)
        np.testing.assert_allclose(out, expected, rtol=1e-14, atol=0.0, equal_nan=True)


def test_every_translated_operation_matches_casadi():
    def expressions(t, y, yp, p, m):
        a, b, c, d = y[0], y[1], y[2], y[3]
        return [a + b, a - b, a * b, a / b, a ** b, a ** 3, ca.fmin(a, b), ca.fmax(a, b),
                ca.atan2(a, b), ca.fmod(a, b), ca.copysign(a, b), ca.hypot(a, b),
                a < b, a <= b, a == b, a != b, ca.logic_and(a, c), ca.logic_or(a, c),
                ca.logic_not(c), ca.if_else(c, a, b), -a, ca.exp(a), ca.log(d), ca.sqrt(d),
                a * a, 2 * a, 1 / a, ca.sin(a), ca.cos(a), ca.tan(a), ca.asin(d / 10),
                ca.acos(d / 10), ca.atan(a), ca.sinh(a), ca.cosh(a), ca.tanh(a), ca.asinh(a),
                ca.acosh(d + 1), ca.atanh(d / 10), ca.floor(a), ca.ceil(a), ca.fabs(a),
                ca.sign(a), ca.sign(c), ca.erf(a), ca.log1p(d), ca.expm1(a), ca.remainder(a, b),
                t * yp[0] + p[1] - m[0], ca.SX(0.0)]

    function = _model_function(expressions)
    points = [(0.3, [0.7, 1.9, 0.0, 2.5], [1, 2, 3, 4], [5, 6], [1]),
              (1.5, [-1.3, 0.4, 1.0, 7.0], [0, 0, 0, 0], [0, -2], [0]),
              (0.0, [2.0, 2.0, -3.0, 0.1], [1, 1, 1, 1], [1, 1], [3])]
    _compare(function, points)


def test_comparisons_with_nan_follow_c():
    def expressions(t, y, yp, p, m):
        a, b = y[0], y[1]
        return [a < b, a <= b, a == b, a != b, ca.if_else(a, 1.0, 2.0), ca.logic_not(a)]

    function = _model_function(expressions)
    native = _native(function)
    out = np.zeros(6)
    nan = np.array([math.nan, 1.0, 0.0, 0.0])
    native.residual(0.0, nan, np.zeros(4), np.zeros(2), np.zeros(1), out)
    assert out.tolist() == [0.0, 0.0, 0.0, 1.0, 1.0, 0.0]


def test_a_function_longer_than_a_piece_is_cut_and_still_exact(monkeypatch):
    # a value computed early and used late crosses pieces through the work array
    monkeypatch.setattr(llvm_ir, "PIECE_INSTRUCTIONS", 7)

    def expressions(t, y, yp, p, m):
        early = ca.sin(y[0]) * y[1]
        chain = early
        for k in range(25):
            chain = ca.tanh(chain + y[k % 4] * (k + 1)) + early
        return [chain, early * chain, y[3] - early]

    function = _model_function(expressions)
    assert function.n_instructions() > 10 * llvm_ir.PIECE_INSTRUCTIONS
    _compare(function, [(0.0, [0.3, -0.8, 1.2, 2.0], [0] * 4, [0, 0], [0]),
                        (1.0, [-1.1, 0.5, 0.25, -3.0], [0] * 4, [0, 0], [0])])


def test_an_untranslated_operation_leaves_the_model_to_casadi(caplog, monkeypatch):
    import drivetrain as dt
    from drivetrain.codegen.evaluator import CasadiFunctions

    def expressions(t, y, yp, p, m):
        return [ca.erfinv(y[0] / 10)]

    untranslatable = _model_function(expressions)
    model = dt.Model("untranslatable")
    model.add("J", "Inertia", inertia=1.0)
    model.add("ground", "MechanicalRotationalReference")
    model.add("d", "RotationalDamper")
    model.connect("J.I", "d.R")
    model.connect("d.C", "ground.W")
    compiled = model.compile(use_cache=False)
    monkeypatch.setattr(CasadiFunctions, "function", lambda self, name: untranslatable)
    with caplog.at_level(logging.WARNING, logger="drivetrain.compile"):
        assert compiled.load() is None
    assert "evaluated by CasADi" in caplog.text and compiled.object_code is None


@pytest.mark.parametrize("jit_setting", ["1", "0"])
def test_a_model_runs_the_same_with_and_without_machine_code(monkeypatch, jit_setting):
    import drivetrain as dt

    monkeypatch.setenv("DRIVETRAIN_JIT", jit_setting)
    model = dt.Model("oscillator")
    model.add("J", "Inertia", inertia=2.0, initial_velocity=3.0)
    model.add("k", "RotationalSpring", spring_rate=8.0)
    model.add("ground", "MechanicalRotationalReference")
    model.connect("J.I", "k.R")
    model.connect("k.C", "ground.W")
    compiled = model.compile()
    compiled.load()
    assert (compiled.object_code is not None) == (jit_setting == "1")
    for solver in ("variable", "fixed"):
        result = model.simulate(stop_time=2.0, solver=solver, fixed_step=1e-3,
                                relative_tolerance=1e-9, absolute_tolerance=1e-11,
                                local_solver="trapezoidal")
        # an undamped oscillator from rest position: w = 3 cos(omega t), omega = sqrt(k/J) = 2
        expected = 3.0 * np.cos(2.0 * result.time)
        assert np.max(np.abs(result["J.w"] - expected)) < 1e-4


@pytest.mark.parametrize("solver", ["variable", "fixed"])
def test_rows_up_to_a_non_finite_value_are_kept_on_both_solvers(solver):
    # a torque that turns NaN at t = 0.5 s (sqrt of a negative number): the run stops there
    # with the rows computed before, on the fixed-step solver too
    import drivetrain as dt

    model = dt.Model("nan")
    model.add("f", "Expression", expression="sqrt(0.5 - t)", unit="N*m")
    model.add("source", "IdealTorqueSource")
    model.add("J", "Inertia", inertia=1.0)
    model.add("ground", "MechanicalRotationalReference")
    model.connect("f.out", "source.S")
    model.connect("source.R", "J.I")
    model.connect("source.C", "ground.W")
    with pytest.raises(dt.SimulationError) as info:
        model.simulate(stop_time=1.0, solver=solver, output_interval=0.01, fixed_step=0.01)
    partial = info.value.partial_result
    assert 0.48 <= partial.time[-1] <= 0.5 and len(partial.time) >= 49
    assert np.all(np.isfinite(partial["J.w"]))
    # J w' = sqrt(0.5 - t): w = (2/3) (0.5^1.5 - (0.5 - t)^1.5)
    expected = 2.0 / 3.0 * (0.5 ** 1.5 - (0.5 - partial.time) ** 1.5)
    assert np.max(np.abs(partial["J.w"] - expected)) < (1e-5 if solver == "variable" else 5e-3)
    stopped = float(str(info.value).split("t = ")[1].split(" s")[0])
    assert 0.45 <= stopped <= 0.5 + 1e-9
