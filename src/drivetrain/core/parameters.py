"""Parameter declarations: numeric parameters with units and rules, and choice parameters (options).

A block lists its parameters in the order of its dialog.  ``Param`` is a number (or a vector of
numbers) with a default value in its default unit; ``Choice`` is a drop-down whose values are
snake_case option names.  ``visible`` is a condition on choices, written as a mapping
``{"friction_model": "constant_efficiency"}`` (several keys: all must hold; a tuple of values:
any of them): a parameter that its options hide may not be set.
"""

import difflib
import math

from ..errors import ParameterError
from .. import units
from ..limits import shorten


class Rule:
    """A validation rule on one numeric value: ``check(x)`` is True when valid."""

    def __init__(self, check, text):
        self.check = check
        self.text = text

    def __repr__(self):
        return f"Rule({self.text})"


def positive():
    return Rule(lambda x: x > 0, "must be greater than zero")


def nonnegative():
    return Rule(lambda x: x >= 0, "must be greater than or equal to zero")


def nonzero():
    return Rule(lambda x: x != 0, "must not be zero")


def greater_than(bound):
    return Rule(lambda x: x > bound, f"must be greater than {bound:g}")


def at_least(bound):
    return Rule(lambda x: x >= bound, f"must be greater than or equal to {bound:g}")


def less_than(bound):
    return Rule(lambda x: x < bound, f"must be less than {bound:g}")


def in_range(low, high, *, low_open=False, high_open=False):
    def check(x):
        above = x > low if low_open else x >= low
        below = x < high if high_open else x <= high
        return above and below

    text = f"must be in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    return Rule(check, text)


def _visible_text(condition):
    parts = []
    for key, allowed in condition.items():
        allowed = allowed if isinstance(allowed, tuple) else (allowed,)
        parts.append(f"{key}: {' or '.join(allowed)}")
    return ", ".join(parts)


def condition_holds(condition, choices):
    if not condition:
        return True
    for key, allowed in condition.items():
        allowed = allowed if isinstance(allowed, tuple) else (allowed,)
        if choices.get(key) not in allowed:
            return False
    return True


class Param:
    """A numeric parameter.

    ``size`` is None for a scalar, or the required length of a vector ("any" for a vector of any
    length >= 1; ``min_size`` sets the smallest length).  ``rule`` applies to every element.
    """

    is_choice = False

    def __init__(self, name, default, unit, description, *, rule=None, visible=None, size=None,
                 min_size=1, increasing=False):
        self.name = name
        self.default = default
        self.unit = unit
        self.description = description
        self.rules = tuple(rule) if isinstance(rule, (tuple, list)) else ((rule,) if rule else ())
        self.visible = dict(visible or {})
        self.size = size
        self.min_size = min_size
        self.increasing = increasing

    @property
    def is_vector(self):
        return self.size is not None

    def rule_text(self):
        texts = [r.text for r in self.rules]
        if self.increasing:
            texts.append("strictly increasing")
        if self.size not in (None, "any"):
            texts.append(f"{self.size} elements")
        return "; ".join(texts)

    def parse(self, value, where):
        """Convert ``value`` to SI (float or tuple of floats) and check the rules."""
        si = units.to_si(value, self.unit, where, vector=self.is_vector)
        values = si if self.is_vector else (si,)
        if self.is_vector:
            if self.size == "any":
                if len(values) < self.min_size:
                    raise ParameterError(
                        f"{where}: needs at least {self.min_size} elements, got {len(values)}")
            elif len(values) != self.size:
                raise ParameterError(f"{where}: needs {self.size} elements, got {len(values)}")
        for rule in self.rules:
            for i, x in enumerate(values):
                if not rule.check(x):
                    shown = value if not self.is_vector else list(values)
                    element = f" (element {i + 1})" if self.is_vector else ""
                    raise ParameterError(
                        f"{where}: {self.description} {rule.text}{element}, got {shorten(shown)}"
                        f"{'' if isinstance(value, str) else ' ' + self.unit}")
        if self.increasing and any(b <= a for a, b in zip(values, values[1:])):
            raise ParameterError(f"{where}: {self.description} must be strictly increasing, "
                                 f"got {shorten(list(values))}")
        return si

    def default_si(self, where):
        return self.parse(self.default, where)

    def describe(self):
        return {
            "name": self.name, "kind": "vector" if self.is_vector else "number",
            "default": list(self.default) if self.is_vector else self.default,
            "unit": self.unit, "description": self.description, "rule": self.rule_text(),
            "visible_when": _visible_text(self.visible) if self.visible else "always",
        }


class Choice:
    """A choice (drop-down) parameter; ``options`` are snake_case names, the first by default
    unless ``default`` says otherwise."""

    is_choice = True
    is_vector = False
    unit = None

    def __init__(self, name, options, description, *, default=None, visible=None):
        self.name = name
        self.options = tuple(options)
        self.default = default if default is not None else self.options[0]
        self.description = description
        self.visible = dict(visible or {})
        assert self.default in self.options, (name, self.default)

    def parse(self, value, where):
        if not isinstance(value, str) or value not in self.options:
            hint = ""
            if isinstance(value, str):
                close = difflib.get_close_matches(value, self.options, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ParameterError(
                f"{where}: {shorten(value)} is not an option{hint}; valid: "
                f"{', '.join(self.options)}")
        return value

    def describe(self):
        return {
            "name": self.name, "kind": "choice", "default": self.default, "options": list(self.options),
            "description": self.description,
            "visible_when": _visible_text(self.visible) if self.visible else "always",
        }


def hidden_by(declaration, choices):
    """Text of the options that would make ``declaration`` visible, or None when it is visible."""
    if condition_holds(declaration.visible, choices):
        return None
    return _visible_text(declaration.visible)


def finite(x):
    return isinstance(x, float) and math.isfinite(x)


class Text:
    """A free-text parameter (a unit name, an expression, a file name); part of the structure,
    like a choice.  ``check(value, where)`` may raise a ParameterError for an invalid text.
    ``path``: the text names a file, which a model file gives relative to its own folder."""

    is_choice = True
    is_vector = False
    unit = None
    options = None

    def __init__(self, name, default, description, *, check=None, visible=None, path=False):
        self.name = name
        self.default = default
        self.description = description
        self.check = check
        self.is_path = path
        self.visible = dict(visible or {})

    def parse(self, value, where):
        if not isinstance(value, str):
            raise ParameterError(f"{where}: expected a text, got {shorten(value)}")
        if self.check is not None:
            self.check(value, where)
        return value

    def describe(self):
        return {"name": self.name, "kind": "text", "default": self.default,
                "description": self.description,
                "visible_when": _visible_text(self.visible) if self.visible else "always"}
