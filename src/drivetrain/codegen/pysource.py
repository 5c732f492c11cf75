"""CasADi SX functions -> straight-line Python source.

Each function becomes ``def name(t, y, yp, p, m, out):`` (plus ``cj`` for Jacobians) that
writes its results into ``out``.  The source runs as plain Python or is compiled by numba; it
uses only ``math`` and float arithmetic.
"""

import math

import casadi as ca

_BINARY = {
    ca.OP_ADD: "({a} + {b})", ca.OP_SUB: "({a} - {b})", ca.OP_MUL: "({a} * {b})",
    ca.OP_DIV: "({a} / {b})", ca.OP_POW: "_pow({a}, {b})", ca.OP_CONSTPOW: "_pow({a}, {b})",
    ca.OP_LT: "(1.0 if {a} < {b} else 0.0)", ca.OP_LE: "(1.0 if {a} <= {b} else 0.0)",
    ca.OP_EQ: "(1.0 if {a} == {b} else 0.0)", ca.OP_NE: "(1.0 if {a} != {b} else 0.0)",
    ca.OP_AND: "(1.0 if ({a} != 0.0 and {b} != 0.0) else 0.0)",
    ca.OP_OR: "(1.0 if ({a} != 0.0 or {b} != 0.0) else 0.0)",
    ca.OP_FMIN: "min({a}, {b})", ca.OP_FMAX: "max({a}, {b})",
    ca.OP_ATAN2: "math.atan2({a}, {b})", ca.OP_FMOD: "math.fmod({a}, {b})",
    ca.OP_COPYSIGN: "math.copysign({a}, {b})", ca.OP_HYPOT: "math.hypot({a}, {b})",
    ca.OP_IF_ELSE_ZERO: "({b} if {a} != 0.0 else 0.0)",
    ca.OP_REMAINDER: "math.remainder({a}, {b})",
}
_UNARY = {
    ca.OP_NEG: "(-{a})", ca.OP_EXP: "math.exp({a})", ca.OP_LOG: "math.log({a})",
    ca.OP_SQRT: "math.sqrt({a})", ca.OP_SQ: "({a} * {a})", ca.OP_TWICE: "(2.0 * {a})",
    ca.OP_SIN: "math.sin({a})", ca.OP_COS: "math.cos({a})", ca.OP_TAN: "math.tan({a})",
    ca.OP_ASIN: "math.asin({a})", ca.OP_ACOS: "math.acos({a})", ca.OP_ATAN: "math.atan({a})",
    ca.OP_SINH: "math.sinh({a})", ca.OP_COSH: "math.cosh({a})", ca.OP_TANH: "math.tanh({a})",
    ca.OP_ASINH: "math.asinh({a})", ca.OP_ACOSH: "math.acosh({a})",
    ca.OP_ATANH: "math.atanh({a})", ca.OP_FLOOR: "math.floor({a})", ca.OP_CEIL: "math.ceil({a})",
    ca.OP_FABS: "abs({a})", ca.OP_SIGN: "_sign({a})", ca.OP_NOT: "(1.0 if {a} == 0.0 else 0.0)",
    ca.OP_INV: "(1.0 / {a})", ca.OP_ERF: "math.erf({a})", ca.OP_LOG1P: "math.log1p({a})",
    ca.OP_EXPM1: "math.expm1({a})", ca.OP_ASSIGN: "{a}",
}

HELPERS = '''
def _sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


def _pow(a, b):
    return a ** b
'''


def function_source(function, name, input_names, output_name="out"):
    """Python source of an SX Function with one output (its nonzeros are written to out)."""
    if function.n_out() != 1:
        raise ValueError("one output expected")
    lines = [f"def {name}({', '.join(input_names)}, {output_name}):"]
    body = []
    # constants are written where they are used, not kept in work variables: a long-lived
    # constant work variable (w1 = 3.0 compared with a mode two hundred lines later) is more
    # than numba's type inference manages in long functions
    constants = {}

    def ref(slot):
        return constants.get(slot, f"w{slot}")

    for k in range(function.n_instructions()):
        op = function.instruction_id(k)
        out = function.instruction_output(k)
        args = function.instruction_input(k)
        if op == ca.OP_CONST:
            constants[out[0]] = _literal(float(function.instruction_constant(k)))
            continue
        if op == ca.OP_INPUT:
            source = input_names[args[0]]
            if function.nnz_in(args[0]) == 1 and function.size1_in(args[0]) == 1:
                body.append(f"w{out[0]} = {source}" if source in ("t", "cj")
                            else f"w{out[0]} = {source}[{args[1]}]")
            else:
                body.append(f"w{out[0]} = {source}[{args[1]}]")
        elif op == ca.OP_OUTPUT:
            body.append(f"{output_name}[{out[1]}] = {ref(args[0])}")
        elif op in _BINARY:
            body.append(f"w{out[0]} = " + _BINARY[op].format(a=ref(args[0]), b=ref(args[1])))
        elif op in _UNARY:
            body.append(f"w{out[0]} = " + _UNARY[op].format(a=ref(args[0])))
        else:
            raise ValueError(f"CasADi operation {op} has no Python translation")
        if op != ca.OP_OUTPUT:  # the work variable holds a computed value from now on
            constants.pop(out[0], None)
    if not body:
        body.append("pass")
    # an output entry that no instruction writes is a structural zero: clear it first
    lines.append(f"    for _k in range({function.nnz_out(0)}):")
    lines.append(f"        {output_name}[_k] = 0.0")
    lines.extend("    " + line for line in body)
    return "\n".join(lines) + "\n"


def _literal(value):
    """A float as Python source (infinities and NaN through math)."""
    if math.isnan(value):
        return "math.nan"
    if math.isinf(value):
        return "math.inf" if value > 0 else "(-math.inf)"
    return repr(value) if value >= 0 else f"({value!r})"
