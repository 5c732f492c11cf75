"""Signal source that interpolates a table of time and values."""

import casadi as ca

from drivetrain.core import Choice, Component, Param, SignalOut, Text
from drivetrain.errors import ParameterError
from drivetrain.library.foundation.signals._source import scale, unit_parameter
from drivetrain.library.foundation.signals._tables import (
    as_tuple, hold_chain, linear_coefficients, read_two_columns, segment_chain)


def _check_file(text, where):
    if text != text.strip():
        raise ParameterError(f"{where}: file name {text!r} has leading or trailing spaces")


class TimeTable(Component):
    """out(t) interpolates the points (time[i], values[i]), linearly or with a zero-order
    hold, and holds the end values outside them.

    - ``linear``: out = values[i] + (values[i+1] - values[i]) * (t - time[i]) /
      (time[i+1] - time[i]) for time[i] <= t < time[i+1];
    - ``zero_order_hold``: out = values[i] for time[i] <= t < time[i+1] (at a breakpoint the
      new value applies);

    and out = values[0] before time[0], values[-1] after time[-1] (the ends are held).  Every
    breakpoint up to the stop time is a time event.

    Instead of ``time`` and ``values``, ``file`` may name a CSV file (in a model file relative
    to the model file's folder, in Python relative to the working directory) with two
    columns, time in s and value; an optional header row, blank lines and lines starting with
    '#' are skipped.  ``unit`` is the unit of the values and of the output,
    converted to SI on the way out.  Times must be strictly increasing.
    """

    library = "foundation/signals"
    ports = (SignalOut("out"),)
    parameters = (
        Param("time", [0.0, 1.0], "s", "Time vector", size="any"),
        Param("values", [0.0, 1.0], "1", "Values", size="any"),
        Choice("interpolation", ("linear", "zero_order_hold"), "Interpolation method"),
        Text("file", "", "CSV file with two columns, time (s) and value, instead of time and "
             "values (empty: use time and values)", check=_check_file, path=True),
        unit_parameter("Unit of the values and of the output"),
    )

    def signal_unit(self, port_name):
        return self.values["unit"]

    # ---- the table --------------------------------------------------------------------------
    def _read(self):
        name = self.values["file"]
        if not name:
            self._file_table = None
            return
        time, values = read_two_columns(name, self.where("file"))
        for i, (a, b) in enumerate(zip(time, time[1:])):
            if not b > a:
                raise self.error(f"{name!r}: the times must be strictly increasing; row "
                                 f"{i + 2} has {b:g} s after {a:g} s", "file")
        self._file_table = (name, time, values)

    def _points(self):
        """(time, values) of the table, values still in the block's unit."""
        name = self.values["file"]
        if not name:
            return self.values["time"], self.values["values"]
        cached = getattr(self, "_file_table", None)
        if cached is None or cached[0] != name:
            self._read()
        return self._file_table[1], self._file_table[2]

    def validate(self):
        if self.values["file"]:
            given = [p for p in ("time", "values") if p in self.explicit]
            if given:
                raise self.error(f"give either 'file' or 'time' and 'values', not both (also "
                                 f"set: {', '.join(given)})", "file")
            self._read()
            return
        time, values = self.values["time"], self.values["values"]
        if len(time) != len(values):
            raise self.error(f"time has {len(time)} elements but values has {len(values)}; "
                             "they must have the same length", "values")
        for i, (a, b) in enumerate(zip(time, time[1:])):
            if not b > a:
                raise self.error(f"must be strictly increasing; element {i + 2} is {b:g} s "
                                 f"after {a:g} s", "time")

    def derived_parameters(self):
        time, values = self._points()
        factor, offset = scale(self)
        si = tuple(factor * v + offset for v in values)
        derived = {"time": as_tuple(time), "values": si}
        if self.values["interpolation"] == "linear" and len(time) > 1:
            c0, c1 = linear_coefficients(time, si)
            derived.update(c0=as_tuple(c0), c1=as_tuple(c1))
        return derived

    def signature(self):
        # the number of rows decides the structure, also when they come from a file
        return super().signature() + (("rows", len(self._points()[0])),)

    # ---- equations --------------------------------------------------------------------------
    def build(self, b):
        t = b.time
        time, values = b.derived("time"), b.derived("values")
        n = time.shape[0]
        if n == 1 or self.values["interpolation"] == "zero_order_hold":
            value = hold_chain(t, time, values)
        else:
            inside = segment_chain(t, time, [b.derived("c0"), b.derived("c1")])
            value = ca.if_else(t < time[0], values[0],
                               ca.if_else(t >= time[n - 1], values[n - 1], inside))
        b.equation(b.port("out").u - value)

    def time_events(self, stop_time):
        return tuple(x for x in self._points()[0] if x <= stop_time)
