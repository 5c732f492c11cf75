"""The component declaration API.

A block is a subclass of ``Component`` that declares, in this order:

``ports``       conserving ports (``Rotational``, ``Translational``) and signal ports;
``parameters``  ``Param`` and ``Choice`` declarations in dialog order;
``build(b)``    its variables and equations, written on the ``Builder`` ``b`` (see builder.py);

and optionally ``validate()`` for rules that relate several parameters, ``time_events()`` for
the times at which its inputs jump, ``derived_parameters()`` for numbers computed from its
parameters (spline coefficients, efficiencies from geometry) and ``transition(state)`` for the
rule that changes its discrete modes.

A composite block (a subsystem the reference describes as built from other blocks) subclasses
``Composite`` and writes ``compose(c)`` instead of ``build``.
"""

import difflib
import re

from ..errors import ParameterError
from .parameters import hidden_by

NAME_PATTERN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")  # used with fullmatch


class Component:
    library = "foundation"
    ports = ()
    parameters = ()

    def __init__(self, name="", /, **values):
        self.name = name
        self.values = {}
        self.explicit = set()
        for declaration in self.parameters:
            self.values[declaration.name] = self._default(declaration)
        for key, value in values.items():
            self.set(key, value)

    def _default(self, declaration):
        if declaration.is_choice:
            return declaration.default
        return declaration.default_si(f"{self.where(declaration.name)} (default)")

    def __repr__(self):
        shown = ", ".join(f"{name}={self.shown_value(name)}" for name in sorted(self.explicit))
        return f"<{self.where()}{': ' + shown if shown else ''}>"

    def _repr_html_(self):
        """The block's ports and its parameters (value, unit, set or default) as tables."""
        import html

        def domain(port):
            return f"signal {port.direction}" if port.is_signal else port.domain.name

        ports = "".join(f"<tr><td>{html.escape(port.name)}</td><td>{domain(port)}</td>"
                        f"<td>{html.escape(port.description)}</td></tr>"
                        for port in self.active_ports())
        rows = "".join(f"<tr><td>{html.escape(d.name)}</td>"
                       f"<td>{html.escape(self.shown_value(d.name))}</td>"
                       f"<td>{'set' if d.name in self.explicit else 'default'}</td></tr>"
                       for d in self.parameters if self.visible(d.name))
        return (f"<p><b>{html.escape(self.where())}</b> {html.escape(self.summary())}</p>"
                "<table><tr><th>port</th><th>domain</th><th>description</th></tr>"
                f"{ports}</table><table><tr><th>parameter</th><th>value</th><th></th></tr>"
                f"{rows}</table>")

    def shown_value(self, name):
        """A parameter's value as a user writes it: in its default unit (``150 mm``)."""
        declaration = self.declaration(name)
        value = self.values[name]
        if declaration.is_choice:
            return str(value)
        from ..units import si_factor

        factor, offset = si_factor(declaration.unit, self.where(name))
        numbers = [(x - offset) / factor for x in (value if declaration.is_vector else [value])]
        text = ", ".join(f"{x:g}" for x in numbers)
        text = f"[{text}]" if declaration.is_vector else text
        return text if declaration.unit in ("1", "") else f"{text} {declaration.unit}"

    # ---- metadata -------------------------------------------------------------------------
    @classmethod
    def type_name(cls):
        return cls.__dict__.get("type_label", cls.__name__)

    @classmethod
    def summary(cls):
        doc = (cls.__doc__ or "").strip()
        return doc.splitlines()[0] if doc else ""

    @classmethod
    def declaration(cls, name):
        for declaration in cls.parameters:
            if declaration.name == name:
                return declaration
        return None

    @classmethod
    def port_declaration(cls, name):
        for port in cls.ports:
            if port.name == name:
                return port
        return None

    def where(self, parameter=None):
        text = f"{self.type_name()} block {self.name!r}"
        return f"{text}, parameter {parameter!r}" if parameter else text

    def error(self, message, parameter=None):
        return ParameterError(f"{self.where(parameter)}: {message}")

    # ---- parameters ----------------------------------------------------------------------
    def set(self, name, value):
        """Set a parameter (a value as in model files); ``None`` unsets it: the default comes
        back and the parameter counts as not set, so that an option that hides it may be
        chosen (and an initial value becomes a guess again)."""
        declaration = self.declaration(name)
        if declaration is None:
            names = [d.name for d in self.parameters]
            close = difflib.get_close_matches(name, names, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            valid = ", ".join(names) if names else "none"
            raise ParameterError(
                f"{self.where()}: unknown parameter {name!r}{hint}; valid: {valid}")
        if value is None:
            self.values[name] = self._default(declaration)
            self.explicit.discard(name)
            return
        self.values[name] = declaration.parse(value, self.where(name))
        self.explicit.add(name)

    def choices(self):
        return {d.name: self.values[d.name] for d in self.parameters if d.is_choice}

    def finalize(self):
        """Check visibility and the block's own cross-parameter rules (after all values are set)."""
        choices = self.choices()
        for name in sorted(self.explicit):
            declaration = self.declaration(name)
            needed = hidden_by(declaration, choices)
            if needed is not None:
                raise ParameterError(
                    f"{self.where(name)}: is hidden by the current options; it is used only "
                    f"when {needed}")
        self.validate()

    def visible(self, name):
        return hidden_by(self.declaration(name), self.choices()) is None

    def validate(self):
        """Rules that relate several parameters; raise ``self.error(...)`` when one fails."""

    def derived_parameters(self):
        """Numbers computed from the parameters, available in ``build`` as ``b.derived(name)``."""
        return {}

    def time_events(self, stop_time):
        """Times (s) at which this block's equations change abruptly (steps, breakpoints)."""
        return ()

    def active_ports(self):
        """The ports this block has with its current options (all of them by default)."""
        return self.ports

    def signal_unit(self, port_name):
        """The unit of a signal output whose unit is a parameter (sources); None: the port's."""
        return None

    def transition(self, state):
        """Return ``{mode_name: new_value}`` for the modes that change in ``state``, or None."""
        return None

    def build(self, b):
        raise TypeError(f"{type(self).__name__} declares no equations")

    def signature(self):
        """What of this block decides the structure of the equations (not its numbers)."""
        sizes = tuple((d.name, len(self.values[d.name])) for d in self.parameters
                      if not d.is_choice and d.is_vector)
        return (self.type_name(), tuple(sorted(self.choices().items())), sizes)


class Composite(Component):
    """A block built from other blocks.

    ``compose(c)`` adds inner blocks with ``c.add(name, type, **values)``, joins them with
    ``c.connect(*ports)`` and maps each of this block's ports onto an inner port with
    ``c.expose(port_name, "inner.PORT")``.  ``c.output(name, expr_fn)`` is not offered: inner
    variables are logged under ``<block>.<inner>.<variable>``.
    """

    def build(self, b):  # pragma: no cover - composites are flattened before building
        raise TypeError("a composite block is flattened, not built")

    def compose(self, c):
        raise TypeError(f"{type(self).__name__} declares no inner blocks")
