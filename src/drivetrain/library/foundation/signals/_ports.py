"""Blocks whose number of inputs follows a parameter (Add's signs, Expression's inputs).

``ports`` on the class lists the ports of the default parameters (what ``describe`` shows);
an instance answers ``active_ports()`` and ``port_declaration()`` from its own parameters.
"""

import functools

from drivetrain.core import SignalIn, SignalOut


def numbered_inputs(count):
    return tuple(SignalIn(f"in{k}", None, f"input {k}") for k in range(1, count + 1))


class class_or_instance_method:
    """A method that receives the instance when called on one, else the class."""

    def __init__(self, function):
        self.function = function

    def __get__(self, instance, owner):
        return functools.partial(self.function, owner if instance is None else instance)


class VariableInputs:
    """Mixin: ``input_count()`` numbered inputs in1..inN and the output ``out``."""

    def input_count(self):
        raise TypeError(f"{type(self).__name__} must say how many inputs it has (input_count)")

    def active_ports(self):
        return numbered_inputs(self.input_count()) + (SignalOut("out"),)

    @class_or_instance_method
    def port_declaration(self_or_class, name):
        ports = (self_or_class.ports if isinstance(self_or_class, type)
                 else self_or_class.active_ports())
        for port in ports:
            if port.name == name:
                return port
        return None
