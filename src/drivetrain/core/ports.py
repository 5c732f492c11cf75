"""Port declarations of the three domains.

A conserving port joins a node: all ports at a node share the node's across variable (``w`` in
rad/s, or ``v`` in m/s) and their through variables (``t`` in N*m, or ``f`` in N) sum to zero.
The through variable of a port is the torque (force) the network applies to the block there.
A physical-signal port carries one SI number; its declared unit is checked against the unit of
whatever it is connected to.
"""


class Domain:
    def __init__(self, name, across, through, across_unit, through_unit):
        self.name = name
        self.across = across
        self.through = through
        self.across_unit = across_unit
        self.through_unit = through_unit

    def __repr__(self):
        return self.name


ROTATIONAL = Domain("rotational", "w", "t", "rad/s", "N*m")
TRANSLATIONAL = Domain("translational", "v", "f", "m/s", "N")


class Port:
    is_signal = False

    def __init__(self, name, description=""):
        self.name = name
        self.description = description


class Rotational(Port):
    domain = ROTATIONAL


class Translational(Port):
    domain = TRANSLATIONAL


class SignalIn(Port):
    """A physical-signal input; ``unit`` None accepts any unit (the math blocks)."""

    is_signal = True
    direction = "in"
    domain = None

    def __init__(self, name, unit=None, description=""):
        super().__init__(name, description)
        self.unit = unit


class SignalOut(SignalIn):
    direction = "out"


def describe_port(port):
    if port.is_signal:
        return {"name": port.name, "domain": f"signal {port.direction}",
                "unit": port.unit or "any", "description": port.description}
    return {"name": port.name, "domain": port.domain.name, "description": port.description,
            "across": f"{port.domain.across} ({port.domain.across_unit})",
            "through": f"{port.domain.through} ({port.domain.through_unit})"}
