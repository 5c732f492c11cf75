"""Sum of physical signals with signs."""

from drivetrain.core import SignalIn, SignalOut, Text
from drivetrain.errors import ParameterError
from drivetrain.library.foundation.signals._math import MathBlock, unit_parameter
from drivetrain.library.foundation.signals._ports import VariableInputs


def _check_signs(text, where):
    if not text or any(c not in "+-" for c in text):
        raise ParameterError(f"{where}: write one '+' or '-' per input (e.g. '+-'), got {text!r}")


class Add(VariableInputs, MathBlock):
    """out = s1*in1 + s2*in2 + ... + sN*inN (SI numbers), s_k = +1 or -1 the k-th character of
    ``signs``: "+-" gives out = in1 - in2, "++-" out = in1 + in2 - in3.  The inputs are always
    numbered, in1 .. inN, one per sign.
    """

    ports = (SignalIn("in1"), SignalIn("in2"), SignalOut("out"))
    parameters = (
        Text("signs", "++", "One sign per input, '+' or '-' (e.g. '+-')", check=_check_signs),
        unit_parameter(),
    )

    def input_count(self):
        return len(self.values["signs"])

    def build(self, b):
        total = 0
        for k, sign in enumerate(self.values["signs"], start=1):
            u = b.port(f"in{k}").u
            total = total + u if sign == "+" else total - u
        b.equation(b.port("out").u - total)
