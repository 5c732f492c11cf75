"""Pulse (rectangular wave) signal source."""

import math

import casadi as ca

from drivetrain.core import Component, Param, SignalOut, rules
from drivetrain.library.foundation.signals._source import emit, unit_parameter

# the edges listed as time events are moved up by at most this many ulps so that the output
# evaluated at the event time (in floating point, by the same operations as the equation) is
# the value after the edge
_NUDGE_LIMIT = 64
# more edges than this up to the stop time is a period that is surely given in the wrong unit
_MAX_EDGES = 1_000_000


class Pulse(Component):
    """out = 0 before phase_delay, then amplitude for the first pulse_width % of each period
    and 0 for the rest of it.

    With tau = t - phase_delay and n = floor(tau / period):

        out = amplitude  if tau >= 0 and tau - n*period < pulse_width/100 * period,
        out = 0          otherwise.

    Every edge up to the stop time is a time event; at an edge the value after it applies.
    ``unit`` is the unit of the amplitude and of the output, converted to SI on the way out.
    """

    library = "foundation/signals"
    ports = (SignalOut("out"),)
    parameters = (
        Param("amplitude", 1.0, "1", "Amplitude"),
        Param("period", 1.0, "s", "Period", rule=rules.positive()),
        Param("pulse_width", 50.0, "percent", "Pulse width (% of period)"),
        Param("phase_delay", 0.0, "s", "Phase delay"),
        unit_parameter("Unit of the amplitude and of the output"),
    )

    def signal_unit(self, port_name):
        return self.values["unit"]

    def validate(self):
        width = self.values["pulse_width"]
        if not 0.0 <= width <= 1.0:
            raise self.error(f"must be between 0 and 100 %, got {width * 100:g} %",
                             "pulse_width")

    def derived_parameters(self):
        # the part of each period during which the output is on; at 100 % a bound that the
        # position within the period never reaches, so rounding cannot open a gap
        period, width = self.values["period"], self.values["pulse_width"]
        return {"on_time": 2.0 * period if width >= 1.0 else width * period}

    def build(self, b):
        tau = b.time - b.p.phase_delay
        count = ca.floor(tau / b.p.period)
        position = tau - count * b.p.period
        on = ca.logic_and(tau >= 0, position < b.derived("on_time"))
        emit(b, self, ca.if_else(on, b.p.amplitude, 0.0))

    def _on(self, t):
        """The equation's condition evaluated in floating point exactly as generated."""
        period, delay = self.values["period"], self.values["phase_delay"]
        tau = t - delay
        position = tau - float(math.floor(tau / period)) * period
        return tau >= 0 and position < self.derived_parameters()["on_time"]

    def _settle(self, t, after):
        for _ in range(_NUDGE_LIMIT):
            if self._on(t) == after:
                return t
            t = math.nextafter(t, math.inf)
        return t

    def time_events(self, stop_time):
        period, delay = self.values["period"], self.values["phase_delay"]
        width = self.values["pulse_width"]
        if width <= 0.0:
            return ()
        if width >= 1.0:
            return (self._settle(delay, True),) if delay <= stop_time else ()
        if (stop_time - delay) / period > _MAX_EDGES / 2:
            raise self.error(f"{period:g} s gives more than {_MAX_EDGES} edges up to the stop "
                             f"time {stop_time:g} s", "period")
        events = []
        k = 0
        while True:
            rise = delay + k * period
            if rise > stop_time:
                break
            events.append(self._settle(rise, True))
            fall = rise + width * period
            if fall <= stop_time:
                events.append(self._settle(fall, False))
            k += 1
        return tuple(events)
