"""A physical signal computed from a formula in time and the inputs."""

from drivetrain.core import Param, SignalOut, Text, rules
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
        # At a zero crossing the solver stops where a - b is on the new side or exactly 0.  At
        # exactly 0 the condition takes the value of the side being entered, the opposite of
        # the side a - b was on at the previous decision (so that the solver, restarted there,
        # goes on with the condition that holds after the crossing); with no such side yet
        # (a - b has been 0 at every decision so far) the comparison itself decides.  A side
        # seen at this same event (the state re-initialised after a decision moved a - b to 0)
        # is the side being entered: the condition stays.
        if state.initial or not hasattr(self, "_sides"):
            self._sides = {}
        changes = {}
        for k, op in enumerate(self._switches(), start=1):
            difference = state[f"switch{k}"]
            if difference != 0.0:
                self._sides[k] = (1.0 if difference > 0 else -1.0, state.t)
                holds = COMPARE[op](difference, 0.0)
            elif k in self._sides and self._sides[k][1] == state.t:
                holds = state.mode(f"condition{k}") == 1.0
            elif k in self._sides:
                holds = COMPARE[op](-self._sides[k][0], 0.0)
            else:
                holds = COMPARE[op](0.0, 0.0)
            holds = 1.0 if holds else 0.0
            if holds != state.mode(f"condition{k}"):
                changes[f"condition{k}"] = holds
        return changes or None
