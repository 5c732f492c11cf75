"""A physical signal computed from a formula in time and the inputs."""

from drivetrain.core import Param, SignalOut, Text, rules
from drivetrain.core.crossings import CrossingSides
from drivetrain.errors import ParameterError
from drivetrain.library.foundation.signals._expression import (
    COMPARE, MAX_INPUTS, ExpressionSyntaxError, comparisons, parse, to_casadi)
from drivetrain.library.foundation.signals._math import MathBlock, unit_parameter
from drivetrain.library.foundation.signals._ports import VariableInputs

_SWITCHED = ("<", "<=", ">", ">=")


def check_expression(text, where):
    """The parsed expression; a ParameterError naming the position of the first problem."""
    try:
        return parse(text)
    except ExpressionSyntaxError as problem:
        raise ParameterError(f"{where}: {problem.message} at position {problem.position} "
                             f"of {text!r}") from None


class Expression(VariableInputs, MathBlock):
    """out = f(t, u1, ..., un), the formula ``expression`` in the time t (s) and the SI values
    u1 .. un of the inputs in1 .. inn (always numbered, even for one input), e.g.
    "10*sin(2*pi*5*t)" or "-0.4*abs(u1)*u1".

    The formula has + - * / and ^ (or **, right-associative; -2^2 = -4), comparisons
    (< <= > >= == !=, 1 where true, 0 elsewhere), if(c, a, b) (a where c is non-zero, else b),
    the functions abs, sign, sqrt, exp, log, sin, cos, tan, asin, acos, atan, atan2(y, x),
    tanh, min and max (two or more arguments) and the constant pi.  It is parsed by the block
    itself, never evaluated as Python; a syntax error or unknown name is reported with its
    position.  ``inputs`` is the number of input ports (0, the default: the highest uN the
    formula uses).

    Each comparison a < b (<=, >, >=, and those inside sign, abs, min and max) is a discrete
    condition: a - b is a zero-crossing function, the solver stops where it changes sign and
    the condition changes there, so the output may jump, and the kinks of abs, min and max
    (where their rate jumps) are events too.  Both branches of if are evaluated, so keep each
    of them defined (e.g. sqrt(abs(u1)) rather than sqrt(u1)).  A division by exactly 0 divides by 1
    instead (as in Divide: only the initial guess of the consistent-state search meets it in
    practice).
    """

    ports = (SignalOut("out"),)
    parameters = (
        Text("expression", "0", "Formula in t and u1 .. un", check=check_expression),
        Param("inputs", 0, "1", "Number of inputs in1 .. inn (0: the highest uN the formula "
              "uses)", rule=rules.nonnegative()),
        unit_parameter(),
    )

    def _parsed(self):
        return check_expression(self.values["expression"], self.where("expression"))

    def input_count(self):
        inputs = self.values["inputs"]
        if 1 <= inputs <= MAX_INPUTS and inputs == int(inputs):
            return int(inputs)
        return self._parsed().max_input

    def validate(self):
        inputs = self.values["inputs"]
        if inputs != int(inputs) or inputs > MAX_INPUTS:
            raise self.error(f"must be a whole number from 0 to {MAX_INPUTS}, got {inputs:g}",
                             "inputs")
        used = self._parsed().max_input
        if inputs and inputs < used:
            raise self.error(f"is {int(inputs)} but the expression uses u{used}", "inputs")

    def signature(self):
        return super().signature() + (("inputs", self.input_count()),)

    def _switches(self):
        """The operators of the switched comparisons, numbered from 1 in this order."""
        return [op for op in comparisons(self._parsed()) if op in _SWITCHED]

    def build(self, b):
        inputs = [b.port(f"in{k}").u for k in range(1, self.input_count() + 1)]
        count = 0

        def compare(op, left, right):
            nonlocal count
            if op not in _SWITCHED:
                return COMPARE[op](left, right)
            count += 1
            k = count
            difference = left - right
            b.output(f"switch{k}", difference, "1", log=False)
            b.zero_crossing(difference, f"{op} comparison {k}")
            return b.mode(f"condition{k}", initial=0, log=False)

        b.equation(b.port("out").u - to_casadi(self._parsed(), b.time, inputs, compare))

    def transition(self, state):
        # each comparison a - b decides on the side of zero that a - b is on just after the
        # event (at exactly 0, the side being entered; with no side known, 0 itself)
        if state.initial or not hasattr(self, "_sides"):
            self._sides = CrossingSides()
        changes = {}
        for k, op in enumerate(self._switches(), start=1):
            side = self._sides.side(k, state[f"switch{k}"], state.t)
            holds = 1.0 if COMPARE[op](side, 0.0) else 0.0
            if holds != state.mode(f"condition{k}"):
                changes[f"condition{k}"] = holds
        return changes or None
