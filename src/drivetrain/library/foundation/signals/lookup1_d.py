"""One-dimensional lookup table of a physical signal."""

from drivetrain import units
from drivetrain.core import Choice, Param, SignalIn, SignalOut
from drivetrain.library.foundation.signals._math import (
    MathBlock, optional_unit, unit_parameter)
from drivetrain.library.foundation.signals._tables import (
    segment_crossings, segment_of, table_parameters, table_value)


class Lookup1D(MathBlock):
    """out = f(in), f interpolating the points (breakpoints[i], table[i]) and extrapolating
    beyond them.

    Interpolation:

    - ``linear``: straight lines between the points;
    - ``cubic``: the shape-preserving piecewise cubic Hermite interpolant (PCHIP, as MATLAB's
      pchip: no overshoot, monotone where the data are);
    - ``spline``: the not-a-knot cubic spline (C2, third derivative continuous at the second
      and next-to-last breakpoints, as MATLAB's spline; 2 points give a line, 3 a parabola).

    Outside the breakpoints, ``from_last_2_points`` extrapolates linearly through the two end
    points (whatever the interpolation), ``from_last_point`` holds the end value.
    ``breakpoints`` are numbers in ``breakpoints_unit``, ``table`` numbers in ``unit``, both
    converted to SI (an empty unit: the numbers are SI already); ``unit`` also declares the
    output unit for checking against the input the output feeds (empty: no check).  The input
    itself is not checked: it is taken as an SI number.  The coefficients are computed from the
    values, so changing a value does not recompile.

    The piece that holds (``segment``: -1 below the table, i between breakpoints i and i + 1,
    n - 1 above it) is decided at events: the input crossing a breakpoint is a zero crossing.
    Between two events the output is one polynomial of the input, so its rate never jumps
    inside a step (linear interpolation has a kink at every breakpoint, and any interpolation
    at the table's ends).
    """

    ports = (SignalIn("in"), SignalOut("out"))
    parameters = (
        Param("breakpoints", [0.0, 1.0, 2.0], "1", "Table breakpoints", size="any", min_size=2,
              increasing=True),
        Param("table", [0.0, 1.0, 4.0], "1", "Table data", size="any", min_size=2),
        Choice("interpolation", ("linear", "cubic", "spline"), "Interpolation method"),
        Choice("extrapolation", ("from_last_2_points", "from_last_point"),
               "Extrapolation method"),
        unit_parameter("breakpoints_unit", "Unit of the breakpoints (empty: SI)"),
        unit_parameter("unit", "Unit of the table and of the output, checked against the input "
                       "it feeds (empty: SI, no check)"),
    )

    def validate(self):
        n, m = len(self.values["breakpoints"]), len(self.values["table"])
        if n != m:
            raise self.error(f"has {m} elements but breakpoints has {n}; they must have the "
                             "same length", "table")

    def _si(self, name, unit_parameter):
        unit = optional_unit(self.values[unit_parameter])
        factor, offset = (1.0, 0.0) if unit is None else units.si_factor(
            unit, self.where(unit_parameter))
        return tuple(factor * v + offset for v in self.values[name])

    def derived_parameters(self):
        x, y = self._si("breakpoints", "breakpoints_unit"), self._si("table", "unit")
        return table_parameters(x, y, self.values["interpolation"], self.values["extrapolation"])

    def build(self, b):
        u = b.port("in").u
        segment = b.mode("segment", initial=0, log=False)
        value = table_value(u, b.derived, self.values["interpolation"], segment=segment)
        b.equation(b.port("out").u - value)
        b.output("input", u, "1", log=False)
        below, above = segment_crossings(u, b.derived("x"), segment)
        b.zero_crossing(below, "breakpoint below")
        b.zero_crossing(above, "breakpoint above")

    def transition(self, state):
        breaks = self._si("breakpoints", "breakpoints_unit")
        current = int(state.mode("segment"))
        new = segment_of(state["input"], breaks, current)
        return {"segment": new} if new != current else None
