"""The builder a block writes its equations on.

Inside ``Component.build(b)``:

``b.p.<name>``                     numeric parameter as a symbol (a column vector for vectors)
``b.value(name)``, ``b.option(name)``  the numeric SI value / the option chosen (for structure)
``b.derived(name)``                a number of ``derived_parameters()`` as a symbol
``b.port(name)``                   port handle: ``.w``/``.t`` (rotational), ``.v``/``.f``
                                   (translational) or ``.u`` (signal value)
``b.state(name, unit, start=...)`` differential variable; ``start`` is a number (a guess) or the
                                   name of the parameter that holds its initial value (a must
                                   when the user set that parameter, a guess otherwise)
``b.variable(name, unit)``         algebraic variable
``b.der(x)``                       time derivative of a state or variable
``b.equation(residual)``           residual = 0
``b.constraint(name, expr, unit)`` a kinematic constraint expr = 0, linear in port velocities;
                                   returns its reaction (an algebraic unknown); with ``active`` and
                                   ``otherwise`` it is switched by modes: while ``active`` the
                                   differentiated form holds, otherwise the ``otherwise`` residual,
                                   and the velocity form is enforced by projection at the switch
``b.output(name, expr, unit)``     a logged quantity
``b.mode(name, initial)``          a discrete mode (float symbol, constant between events)
``b.zero_crossing(expr)``          an event function whose sign change stops the integrator
``b.energy(stored=, dissipated=, supplied=)``  energy bookkeeping for energy_balance()
``b.time``                         time
"""

import casadi as ca

from ..errors import ParameterError


class PortHandle:
    def __init__(self, **symbols):
        self.__dict__.update(symbols)


class _ParamNamespace:
    def __init__(self, builder):
        self._builder = builder

    def __getattr__(self, name):
        return self._builder.parameter(name)


class Builder:
    def __init__(self, system, path, component, port_handles):
        self.system = system
        self.path = path
        self.component = component
        self._ports = port_handles
        self.p = _ParamNamespace(self)
        self.time = system.time

    # ---- parameters ----------------------------------------------------------------------
    def parameter(self, name):
        declaration = self.component.declaration(name)
        if declaration is None or declaration.is_choice:
            raise TypeError(f"{type(self.component).__name__}: no numeric parameter {name!r}")
        value = self.component.values[name]
        return self.system.parameter_symbol(self.path, name, value, declaration.is_vector)

    def value(self, name):
        return self.component.values[name]

    def option(self, name):
        declaration = self.component.declaration(name)
        if declaration is None or not declaration.is_choice:
            raise TypeError(f"{type(self.component).__name__}: no option {name!r}")
        return self.component.values[name]

    def derived(self, name):
        values = self.component.derived_parameters()
        if name not in values:
            raise TypeError(f"{type(self.component).__name__}: no derived parameter {name!r}")
        return self.system.parameter_symbol(self.path, "~" + name, values[name],
                                            not isinstance(values[name], float))

    # ---- ports, variables, equations -----------------------------------------------------
    def port(self, name):
        if name not in self._ports:
            raise TypeError(f"{type(self.component).__name__}: no port {name!r}")
        return self._ports[name]

    def _name(self, name):
        return f"{self.path}.{name}"

    def state(self, name, unit, start=0.0, *, must=None, log=True):
        symbol = self.system.new_variable(self._name(name), unit, log=log)
        self._initial(symbol, start, must, name)
        return symbol

    def variable(self, name, unit, *, guess=0.0, log=True):
        return self.system.new_variable(self._name(name), unit, guess=guess, log=log)

    def initial(self, expr, start, *, must=None, label="initial value"):
        """Require expr = start at the initial time (a must or a guess, as for ``state``)."""
        self._initial(expr, start, must, label)

    def _initial(self, expr, start, must, label):
        """Record expr = start; ``must`` None lets the user's explicit setting decide."""
        if isinstance(start, str):
            if self.component.declaration(start) is None:
                raise TypeError(f"{type(self.component).__name__}: no parameter {start!r}")
            value = self.parameter(start)
            self.system.add_initial(expr, value, self.path, start, must, f"{self.path}.{label}")
        else:
            self.system.add_initial(expr, ca.SX(float(start)), self.path, None, bool(must),
                                    f"{self.path}.{label}")

    def der(self, x):
        return self.system.derivative(x)

    def equation(self, residual, label=""):
        self.system.add_equation(residual, self.path, label)

    def constraint(self, name, expr, unit, *, active=None, otherwise=None, reaction=True):
        """Declare the kinematic constraint ``expr = 0`` (velocity level).

        Returns the reaction variable named ``name`` (unit ``unit``) unless ``reaction`` is False.
        Switched (``active`` given): while active, d(expr)/dt = 0 holds, else ``otherwise`` = 0.
        """
        lam = self.variable(name, unit) if reaction else None
        if active is None:
            self.system.add_equation(expr, self.path, f"constraint {name}")
        else:
            if otherwise is None:
                raise TypeError("a switched constraint needs the residual that holds otherwise")
            rate = self.system.time_derivative(expr)
            self.system.add_equation(ca.if_else(active, rate, otherwise), self.path,
                                     f"constraint {name}")
            self.system.add_switched_constraint(expr, active, self.path, name)
        return lam

    def output(self, name, expr, unit, *, log=True):
        self.system.add_output(self._name(name), expr, unit, log=log)
        return expr

    def mode(self, name="mode", initial=0, *, log=True, labels=None):
        return self.system.new_mode(self.path, name, float(initial), log=log, labels=labels)

    def zero_crossing(self, expr, label=""):
        self.system.add_zero_crossing(expr, self.path, label)

    def energy(self, *, stored=None, dissipated=None, supplied=None):
        """Declare stored energy (J), dissipated power (W) and power supplied to the network (W)."""
        if stored is not None:
            self.system.stored.append((self.path, stored))
        if dissipated is not None:
            self.system.dissipated.append((self.path, dissipated))
        if supplied is not None:
            self.system.supplied.append((self.path, supplied))

    def fail_if(self, condition, message):
        """Stop the simulation with ``message`` (naming this block) when ``condition`` becomes true.

        ``condition`` is an expression that is > 0 when the run must stop (e.g. speed - max)."""
        self.system.add_guard(condition, self.path, message)


def require(condition, component, parameter, message):
    if not condition:
        raise ParameterError(f"{component.where(parameter)}: {message}")
