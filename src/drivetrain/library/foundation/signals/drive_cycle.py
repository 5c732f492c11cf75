"""Drive cycle source: the vehicle speed of a standard test cycle or of a user's CSV file."""

import csv
import functools
import pathlib
import re

import numpy as np

from drivetrain import units
from drivetrain.core import Choice, Component, SignalOut, Text
from drivetrain.errors import ParameterError
from drivetrain.library.foundation.signals._source import check_unit
from drivetrain.library.foundation.signals._tables import read_two_columns

DATA = pathlib.Path(__file__).resolve().parent / "data"
# bundled cycles (data/<name>.csv); sc03 is an option of the block, but no openly licensed
# copy of its table was available to bundle (see data/README.md)
BUNDLED = ("ftp75", "udds", "hwfet", "us06", "nedc", "wltc3b")
CYCLES = ("ftp75", "udds", "hwfet", "us06", "sc03", "nedc", "wltc3b", "file")
SHOW_FILE = {"cycle": "file"}
FOREVER = 1e300  # the end of the segment after the cycle: never reached
_UNIT_IN_HEADER = re.compile(r"[\[(]\s*([^\])]+?)\s*[\])]\s*$")


def _check_file(text, where):
    if text != text.strip():
        raise ParameterError(f"{where}: file name {text!r} has leading or trailing spaces")


class DriveCycle(Component):
    """out(t) is the vehicle speed of a drive cycle in m/s, linear between its points, held at
    the last value after the end (and at the first before the start).

    ``cycle`` picks a bundled standard cycle (1 Hz speed tables; FTP-75 1,874 s and 17.77 km,
    UDDS 1,369 s, HWFET 765 s, US06 600 s, NEDC 1,180 s, WLTC class 3b 1,800 s; their sources
    are listed in the data folder's README) or ``file``: a CSV with two columns, time and
    speed.  Its header row may name the units in brackets or parentheses, ``time [s],speed
    [km/h]`` or ``t (min), v (mph)``; without a header (or without units in it) time is in s
    and speed in ``unit``.  Lines starting with '#' are skipped.  Times must increase.

    The speed is linear on each segment between two points: the equations hold the current
    segment's line, and at each segment's end (an event) the block moves to the next one.  The
    length of a cycle therefore costs events, not equations; neighbouring segments on one
    straight line are merged, which changes no value, and the table is part of the numbers, not
    of the structure (another cycle or file does not recompile).
    """

    library = "foundation/signals"
    ports = (SignalOut("out", "m/s", "vehicle speed"),)
    parameters = (
        Choice("cycle", CYCLES, "Drive cycle"),
        Text("file", "", "CSV file with time and speed (cycle: file)", check=_check_file,
             visible=SHOW_FILE),
        Text("unit", "m/s", "Unit of the file's speeds when its header names none",
             check=check_unit, visible=SHOW_FILE),
    )

    def validate(self):
        if self.values["cycle"] == "file" and not self.values["file"]:
            raise self.error("cycle 'file' needs the file parameter (a CSV of time and speed)",
                             "file")
        self.table()

    def table(self):
        """(time in s, speed in m/s) of the cycle, as numpy arrays."""
        cycle = self.values["cycle"]
        if cycle == "sc03":
            raise self.error("the SC03 cycle's table is not bundled with drivetrain (no openly "
                             "licensed copy was available); use cycle: file with the table the "
                             "EPA publishes", "cycle")
        if cycle == "file":
            return read_cycle_csv(self.values["file"], self.values["unit"], self.where("file"))
        return bundled_cycle(cycle)

    def _points(self):
        """The table without the interior points that lie on a straight line (exactly)."""
        time, speed = self.table()
        if time.size < 3:
            return time, speed
        slopes = np.diff(speed) / np.diff(time)
        keep = np.ones(time.size, dtype=bool)
        keep[1:-1] = np.abs(slopes[1:] - slopes[:-1]) > 1e-12 * (1.0 + np.abs(slopes[1:]))
        return time[keep], speed[keep]

    def build(self, b):
        """out = intercept + slope * t on the current segment; the three numbers are modes that
        the transition rule sets when t reaches the segment's end (a zero crossing), so the
        equations stay a few operations long whatever the length of the cycle."""
        intercept = b.mode("intercept", log=False)
        slope = b.mode("slope", log=False)
        end = b.mode("segment_end", log=False)
        b.equation(b.port("out").u - (intercept + slope * b.time))
        b.zero_crossing(b.time - end, "end of a drive cycle segment")

    def transition(self, state):
        time, speed = self._cached_points()
        t = state.t + 1e-9 * (1.0 + abs(state.t))  # at a segment's end: the next segment
        k = int(np.searchsorted(time, t, side="right")) - 1
        if k < 0:  # before the cycle: its first speed
            return {"intercept": speed[0], "slope": 0.0, "segment_end": time[0]}
        if k >= time.size - 1:  # after it: its last speed, for ever
            return {"intercept": speed[-1], "slope": 0.0, "segment_end": FOREVER}
        slope = (speed[k + 1] - speed[k]) / (time[k + 1] - time[k])
        return {"intercept": speed[k] - slope * time[k], "slope": slope,
                "segment_end": time[k + 1]}

    def _cached_points(self):
        key = (self.values["cycle"], self.values["file"], self.values["unit"])
        cached = getattr(self, "_points_cache", None)
        if cached is None or cached[0] != key:
            self._points_cache = cached = (key, self._points())
        return cached[1]


@functools.lru_cache(maxsize=None)
def _bundled(name):
    return read_cycle_csv(str(DATA / f"{name}.csv"), "m/s", f"bundled cycle {name!r}")


def bundled_cycle(name):
    """(time in s, speed in m/s) of a bundled cycle (copies)."""
    if name not in BUNDLED:
        raise ParameterError(f"drive cycle {name!r} is not bundled; bundled: "
                             f"{', '.join(BUNDLED)}")
    time, speed = _bundled(name)
    return time.copy(), speed.copy()


def read_cycle_csv(path, speed_unit, where):
    """(time in s, speed in m/s) from a CSV of time and speed, units from its header row."""
    time, speed = (np.asarray(c, dtype=float) for c in read_two_columns(path, where))
    if time.size == 0:
        raise ParameterError(f"{where}: {path!r} has no rows of time and speed")
    time_unit, header_speed_unit = _header_units(path)
    time_unit, speed_unit = time_unit or "s", header_speed_unit or speed_unit
    for unit, expected, what in ((time_unit, "s", "time"), (speed_unit, "m/s", "speed")):
        if not units.same_dimension(unit, expected, where):
            raise ParameterError(f"{where}: {path!r}: the {what} unit {unit!r} is not a {what} "
                                 f"unit (like {expected})")
    time = time * units.si_factor(time_unit, where)[0]
    factor, offset = units.si_factor(speed_unit, where)
    speed = factor * speed + offset
    for i in range(1, time.size):
        if not time[i] > time[i - 1]:
            raise ParameterError(f"{where}: {path!r}: the times must increase; row {i + 1} has "
                                 f"{time[i]:g} s after {time[i - 1]:g} s")
    return time, speed


def _header_units(path):
    """(time unit, speed unit) named in the header row, None where it names none."""
    with open(pathlib.Path(path).expanduser(), newline="", encoding="utf-8") as handle:
        for row in csv.reader(handle):
            cells = [cell.strip() for cell in row if cell.strip()]
            if not cells or cells[0].startswith("#"):
                continue
            try:
                [float(c) for c in cells]
                return None, None  # no header
            except ValueError:
                found = [_UNIT_IN_HEADER.search(c) for c in cells[:2]] + [None, None]
                return tuple(m.group(1) if m else None for m in found[:2])
    return None, None
