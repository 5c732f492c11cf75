"""The language of the Expression block: a small recursive-descent parser (never Python's eval)
that turns a text into a syntax tree, and the translation of that tree into CasADi.

Grammar, loosest binding first::

    comparison := additive [("<" | "<=" | ">" | ">=" | "==" | "!=") additive]
    additive   := term (("+" | "-") term)*
    term       := unary (("*" | "/") unary)*
    unary      := ("-" | "+") unary | power
    power      := primary [("^" | "**") unary]          (right-associative: 2^3^2 = 2^9)
    primary    := number | name | function "(" arguments ")" | "(" comparison ")"

so ``-2^2`` is -4 and ``2^-1`` is 0.5.  Names: ``t`` (time, s), ``pi`` and the inputs ``u1``,
``u2``, ...; functions: abs sign sqrt exp log sin cos tan asin acos atan atan2 tanh min max
(min and max take two or more arguments) and ``if(c, a, b)`` (a where c is non-zero, else b).
A comparison is 1 where it holds and 0 elsewhere; comparisons do not chain (write parentheses).
"""

import functools
import math
import re

# a tree node is a tuple: ("num", value), ("t",), ("u", k), ("neg", x),
# ("bin", op, a, b) with op in + - * / ^, ("cmp", op, a, b), ("call", name, (args...))

FUNCTIONS = {
    "abs": (1, 1), "sign": (1, 1), "sqrt": (1, 1), "exp": (1, 1), "log": (1, 1),
    "sin": (1, 1), "cos": (1, 1), "tan": (1, 1), "asin": (1, 1), "acos": (1, 1),
    "atan": (1, 1), "atan2": (2, 2), "tanh": (1, 1), "min": (2, None), "max": (2, None),
    "if": (3, 3),
}
CONSTANTS = {"pi": math.pi}
MAX_DEPTH = 60          # nesting of parentheses, calls, signs and powers
MAX_INPUTS = 100
_COMPARISONS = ("<", "<=", ">", ">=", "==", "!=")
_TOKEN = re.compile(
    r"\s*(?:(?P<number>(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<op>\*\*|<=|>=|==|!=|[-+*/^<>(),])"
    r"|(?P<bad>\S))")
_INPUT = re.compile(r"u([0-9]+)")


class ExpressionSyntaxError(ValueError):
    """A problem in the text, with its 1-based character position."""

    def __init__(self, message, position):
        super().__init__(message)
        self.message = message
        self.position = position


class Parsed:
    """A parsed expression: its tree, the highest input number used and whether it uses t."""

    def __init__(self, tree, max_input, uses_time):
        self.tree = tree
        self.max_input = max_input
        self.uses_time = uses_time


def _tokens(text):
    tokens = []
    position = 0
    while True:
        match = _TOKEN.match(text, position)
        if match is None:  # only trailing white space is left
            break
        kind = match.lastgroup
        value = match.group(kind)
        start = match.start(kind) + 1
        if kind == "bad":
            hint = ""
            if value == "=":
                hint = " (compare with ==)"
            elif value in "&|!":
                hint = " (there are no logical operators; multiply comparisons for 'and')"
            raise ExpressionSyntaxError(f"unexpected character {value!r}{hint}", start)
        tokens.append((kind, value, start))
        position = match.end()
    tokens.append(("end", "", len(text) + 1))
    return tokens


class _Parser:
    def __init__(self, text):
        self.text = text
        self.tokens = _tokens(text)
        self.index = 0
        self.depth = 0
        self.max_input = 0
        self.uses_time = False

    # ---- token helpers ----------------------------------------------------------------------
    def peek(self):
        return self.tokens[self.index]

    def take(self):
        token = self.tokens[self.index]
        if token[0] != "end":
            self.index += 1
        return token

    def is_op(self, *ops):
        kind, value, _ = self.peek()
        return kind == "op" and value in ops

    def fail(self, token, message=None):
        kind, value, position = token
        if message is None:
            message = "unexpected end of expression" if kind == "end" else f"unexpected {value!r}"
        raise ExpressionSyntaxError(message, position)

    def expect(self, op, opening=None):
        token = self.take()
        if token[0] != "op" or token[1] != op:
            where = f" to close the {opening[1]!r} at position {opening[2]}" if opening else ""
            found = "the end" if token[0] == "end" else repr(token[1])
            self.fail(token, f"expected {op!r}{where}, found {found}")
        return token

    def enter(self, token):
        self.depth += 1
        if self.depth > MAX_DEPTH:
            self.fail(token, f"expression nested more than {MAX_DEPTH} levels deep")

    def leave(self):
        self.depth -= 1

    # ---- grammar ----------------------------------------------------------------------------
    def parse(self):
        if self.peek()[0] == "end":
            raise ExpressionSyntaxError("empty expression", 1)
        tree = self.comparison()
        token = self.peek()
        if token[0] != "end":
            hint = ""
            if token[0] in ("name", "number") or (token[0] == "op" and token[1] == "("):
                hint = " (missing operator, e.g. '*'?)"
            self.fail(token, f"unexpected {token[1]!r}{hint}")
        return Parsed(tree, self.max_input, self.uses_time)

    def comparison(self):
        left = self.additive()
        if self.is_op(*_COMPARISONS):
            op = self.take()[1]
            right = self.additive()
            if self.is_op(*_COMPARISONS):
                self.fail(self.peek(), "comparisons cannot be chained; use parentheses")
            left = ("cmp", op, left, right)
        return left

    def additive(self):
        tree = self.term()
        while self.is_op("+", "-"):
            op = self.take()[1]
            tree = ("bin", op, tree, self.term())
        return tree

    def term(self):
        tree = self.unary()
        while self.is_op("*", "/"):
            op = self.take()[1]
            tree = ("bin", op, tree, self.unary())
        return tree

    def unary(self):
        if self.is_op("+", "-"):
            token = self.take()
            self.enter(token)
            operand = self.unary()
            self.leave()
            return ("neg", operand) if token[1] == "-" else operand
        return self.power()

    def power(self):
        base = self.primary()
        if self.is_op("^", "**"):
            token = self.take()
            self.enter(token)
            exponent = self.unary()
            self.leave()
            return ("bin", "^", base, exponent)
        return base

    def primary(self):
        token = self.take()
        kind, value, position = token
        if kind == "number":
            number = float(value)
            if not math.isfinite(number):
                self.fail(token, f"number {value} is out of range")
            return ("num", number)
        if kind == "name":
            if self.is_op("("):
                return self.call(token)
            return self.name(token)
        if kind == "op" and value == "(":
            self.enter(token)
            tree = self.comparison()
            self.expect(")", token)
            self.leave()
            return tree
        self.fail(token)

    def name(self, token):
        _, value, position = token
        if value == "t":
            self.uses_time = True
            return ("t",)
        if value in CONSTANTS:
            return ("num", CONSTANTS[value])
        match = _INPUT.fullmatch(value)
        if match:
            number = int(match.group(1))
            if number < 1 or match.group(1).startswith("0"):
                self.fail(token, f"unknown name {value!r} (the inputs are u1, u2, ...)")
            if number > MAX_INPUTS:
                self.fail(token, f"input {value!r}: at most {MAX_INPUTS} inputs are allowed")
            self.max_input = max(self.max_input, number)
            return ("u", number)
        if value in FUNCTIONS:
            self.fail(token, f"{value!r} is a function; write {value}(...)")
        self.fail(token, f"unknown name {value!r}{_suggestion(value)}")

    def call(self, token):
        _, name, position = token
        if name not in FUNCTIONS:
            if name == "t" or name in CONSTANTS or _INPUT.fullmatch(name):
                self.fail(token, f"{name!r} is not a function")
            self.fail(token, f"unknown function {name!r}{_suggestion(name)}")
        opening = self.take()
        self.enter(opening)
        arguments = []
        if not self.is_op(")"):
            arguments.append(self.comparison())
            while self.is_op(","):
                self.take()
                arguments.append(self.comparison())
        self.expect(")", opening)
        self.leave()
        low, high = FUNCTIONS[name]
        if len(arguments) < low or (high is not None and len(arguments) > high):
            if high is None:
                wanted = f"at least {low} arguments"
            else:
                wanted = f"{low} argument{'s' if low > 1 else ''}"
            self.fail(token, f"{name} takes {wanted}, got {len(arguments)}")
        return ("call", name, tuple(arguments))


def _suggestion(name):
    import difflib

    known = sorted(set(FUNCTIONS) | set(CONSTANTS) | {"t", "u1"})
    close = difflib.get_close_matches(name, known, n=1)
    if close:
        return f" (did you mean {close[0]!r}?)"
    return "; names are t, pi and the inputs u1, u2, ...; functions: " + ", ".join(
        sorted(FUNCTIONS))


@functools.lru_cache(maxsize=256)
def parse(text):
    """The ``Parsed`` expression, or ExpressionSyntaxError."""
    return _Parser(text).parse()


# ---- CasADi ---------------------------------------------------------------------------------
def _children(node):
    kind = node[0]
    if kind == "neg":
        return (node[1],)
    if kind in ("bin", "cmp"):
        return (node[2], node[3])
    if kind == "call":
        return node[2]
    return ()


COMPARE = {"<": lambda a, b: a < b, "<=": lambda a, b: a <= b, ">": lambda a, b: a > b,
           ">=": lambda a, b: a >= b, "==": lambda a, b: a == b, "!=": lambda a, b: a != b}


def _apply(node, args, ca, compare):
    kind = node[0]
    if kind == "neg":
        return -args[0]
    if kind == "bin":
        a, b = args
        op = node[1]
        if op == "+":
            return a + b
        if op == "-":
            return a - b
        if op == "*":
            return a * b
        if op == "/":
            # a divisor of exactly 0 (in practice only the initial guess of the consistent-
            # state search, which starts every signal at 0) divides by 1, so the search can start
            return a / ca.if_else(b == 0, 1.0, b)
        return ca.power(a, b)
    if kind == "cmp":
        return compare(node[1], args[0], args[1])
    name = node[1]
    if name == "if":
        return ca.if_else(args[0], args[1], args[2])
    if name in ("min", "max"):
        # as comparisons, so that a block switches the argument that holds at events: the
        # result's rate jumps where two arguments cross
        keeps = "<=" if name == "min" else ">="
        result = args[0]
        for value in args[1:]:
            result = ca.if_else(compare(keeps, result, value), result, value)
        return result
    if name == "abs":  # a comparison too: its rate jumps where the argument crosses 0
        return ca.if_else(compare(">=", args[0], 0.0), args[0], -args[0])
    if name == "atan2":
        return ca.atan2(args[0], args[1])
    if name == "sign":
        # written with two comparisons, so that a block switches them at events like any other
        return compare(">", args[0], 0.0) - compare("<", args[0], 0.0)
    function = {"sqrt": ca.sqrt, "exp": ca.exp, "log": ca.log,
                "sin": ca.sin, "cos": ca.cos, "tan": ca.tan, "asin": ca.asin, "acos": ca.acos,
                "atan": ca.atan, "tanh": ca.tanh}[name]
    return function(args[0])


def _live(op, a, b):
    return COMPARE[op](a, b)


def _postorder(tree, leaf, combine):
    """Evaluate the tree bottom-up, children left to right, with an explicit stack (long sums
    do not hit Python's recursion limit): ``leaf(node)`` for numbers, t and inputs,
    ``combine(node, values of the children)`` for the rest."""
    values = []
    stack = [(tree, False)]
    while stack:
        node, ready = stack.pop()
        if node[0] in ("num", "t", "u"):
            values.append(leaf(node))
        elif not ready:
            stack.append((node, True))
            for child in reversed(_children(node)):
                stack.append((child, False))
        else:
            count = len(_children(node))
            args = values[len(values) - count:]
            del values[len(values) - count:]
            values.append(combine(node, args))
    return values[0]


def to_casadi(parsed, t, inputs, compare=None):
    """The CasADi SX expression of ``parsed`` with time ``t`` and ``inputs[k-1]`` for uk.

    ``compare(op, a, b)`` gives the value (1 or 0) of each comparison, sign(x) included (as
    (x > 0) - (x < 0)), abs(x) (x >= 0) and min and max (one comparison per argument after
    the first), called in the order of ``comparisons(parsed)``; by default the comparison
    itself."""
    import casadi as ca

    compare = compare or _live

    def leaf(node):
        if node[0] == "num":
            return ca.SX(node[1])
        if node[0] == "t":
            return ca.SX(t)
        return ca.SX(inputs[node[1] - 1])

    def combine(node, args):
        return ca.SX(_apply(node, args, ca, compare))

    return _postorder(parsed.tree, leaf, combine)


def comparisons(parsed):
    """The operators of the comparisons in the order ``to_casadi`` passes them to compare."""
    found = []

    def combine(node, args):
        if node[0] == "cmp":
            found.append(node[1])
        elif node[0] == "call" and node[1] == "sign":
            found.extend((">", "<"))
        elif node[0] == "call" and node[1] == "abs":
            found.append(">=")
        elif node[0] == "call" and node[1] in ("min", "max"):
            found.extend(("<=" if node[1] == "min" else ">=",) * (len(args) - 1))

    _postorder(parsed.tree, lambda node: None, combine)
    return found
