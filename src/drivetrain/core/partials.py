"""Partial blocks: the shapes that many blocks share.

``TwoPortRotational`` / ``TwoPortTranslational``: ports R and C, relative velocity
``w = w_R - w_C`` (``v``), transmitted torque ``t`` equal to the through variable at R, and
``t_C = -t`` (the element holds no momentum).  Subclasses write only the equation for ``t``
through ``relation(b, w, t)``; the relative displacement state ``phi`` (``x``) is added when
``with_displacement`` is set.
"""

from .component import Component
from .ports import Rotational, Translational


class _TwoPort(Component):
    with_displacement = False
    displacement_start = None  # name of the parameter holding the initial displacement
    port_type = None
    names = None  # (across, through, displacement, across unit, through unit, displacement unit)

    def build(self, b):
        across, through, disp, across_unit, through_unit, disp_unit = self.names
        R, C = b.port("R"), b.port("C")
        rel = b.variable(across, across_unit)
        b.equation(rel - (getattr(R, across) - getattr(C, across)))
        tr = b.variable(through, through_unit)
        b.equation(getattr(R, through) - tr)
        b.equation(getattr(C, through) + tr)
        displacement = None
        if self.with_displacement:
            start = self.displacement_start if self.displacement_start else 0.0
            displacement = b.state(disp, disp_unit, start=start)
            b.equation(b.der(displacement) - rel)
        self.relation(b, rel, tr, displacement)

    def relation(self, b, rel, tr, displacement):
        raise TypeError(f"{type(self).__name__} declares no relation")


class TwoPortRotational(_TwoPort):
    ports = (Rotational("R", "base"), Rotational("C", "case/reference"))
    names = ("w", "t", "phi", "rad/s", "N*m", "rad")


class TwoPortTranslational(_TwoPort):
    ports = (Translational("R", "base"), Translational("C", "case/reference"))
    names = ("v", "f", "x", "m/s", "N", "m")
