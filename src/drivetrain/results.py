"""Simulation results: every logged variable in SI units, events, modes, statistics.

Column names follow the model-file contract: ``<block>.<variable>`` (``<subsystem>.<block>.
<variable>`` inside subsystems), ports as ``<block>.<PORT>.w`` / ``.t`` (``.v`` / ``.f``), signal
outputs as ``<block>.<port>``.  Rows are the output grid plus the exact event times (once each,
with the values after the event).
"""

from __future__ import annotations

import fnmatch
import html
import os
from typing import TYPE_CHECKING

import numpy as np

from .atomic import atomic_path
from .errors import COMPLETED

if TYPE_CHECKING:
    import pandas
    import pint

    from .events import Event


def without_round_off(values: np.ndarray) -> np.ndarray:
    """The values with round-off noise replaced by exact zeros.

    The rule, column by column: a value is noise when its magnitude is below the resolution of
    the column's largest magnitude (machine epsilon, 2.2e-16, times it): added to that value it
    would change nothing.  Values in the subnormal range (below 2.2e-308) are zero in any
    column.  A torque that is 9.7e-53 N*m while the column reaches 40 N*m is therefore shown as
    0; a column whose values are all small (1e-9 rad of a tiny deformation) keeps them."""
    values = np.array(values, dtype=float)
    if values.size == 0:
        return values
    magnitude = np.abs(values)
    largest = np.max(np.where(np.isfinite(magnitude), magnitude, 0.0), axis=0)
    floor = np.maximum(np.finfo(float).eps * largest, np.finfo(float).tiny)
    values[magnitude < floor] = 0.0
    return values


class SimulationResult:
    """The result of a simulation: ``time``, one column per logged variable (``result["J.w"]``,
    SI units, ``units``), ``events``, ``stats`` and the energy bookkeeping.

    Values below the round-off of their column are exact zeros (see ``without_round_off``)."""

    def __init__(self, time, names, units, values, events, stats, energy=None, modes=None):
        self.time = np.asarray(time, dtype=float)
        from .units import si_unit

        self.names = list(names)
        # the values are SI; a signal source's column is labelled with the SI unit of its
        # parameter's unit (a Constant in rpm gives rad/s)
        self.units = {name: si_unit(unit) for name, unit in zip(names, units)}
        self._values = without_round_off(values)  # 2-D array, one column per name
        self._column = {name: i for i, name in enumerate(names)}
        self.events: list[Event] = list(events)
        self.stats = dict(stats)
        self._energy = energy
        self.modes = modes or {}         # mode column name -> array of values
        self.status = COMPLETED          # or FAILED: the run stopped early (see ``message``)
        self.message = ""                # why a failed run stopped (the SimulationError's text)

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "time":
            return self.time
        if name not in self._column:
            import difflib

            close = difflib.get_close_matches(name, self.names, n=3)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise KeyError(f"no logged variable {name!r}{hint}")
        return self._values[:, self._column[name]]

    def __contains__(self, name: object) -> bool:
        return name in self._column

    def __len__(self) -> int:
        return self.time.size

    def __repr__(self) -> str:
        span = f"t = {self.time[0]:g} to {self.time[-1]:g} s" if len(self) else "no rows"
        return (f"<SimulationResult {span}, {len(self)} rows, {len(self.names)} variables, "
                f"{len(self.events)} event{'' if len(self.events) == 1 else 's'}>")

    def _repr_html_(self) -> str:
        """A table of the variables (unit, first, last, minimum, maximum) and the events."""
        rows = []
        for name in self.names:
            values = self[name]
            numbers = [values[0], values[-1], values.min(), values.max()] if len(self) else []
            cells = "".join(f"<td>{x:.6g}</td>" for x in numbers)
            rows.append(f"<tr><td>{html.escape(name)}</td>"
                        f"<td>{html.escape(self.units[name])}</td>{cells}</tr>")
        table = ("<table><tr><th>variable</th><th>unit</th><th>first</th><th>last</th>"
                 "<th>min</th><th>max</th></tr>" + "".join(rows) + "</table>")
        events = "".join(f"<li>{html.escape(str(event))}</li>" for event in self.events)
        return (f"<p>{html.escape(repr(self))}</p>{table}"
                + (f"<p>events:</p><ul>{events}</ul>" if events else ""))

    def unit(self, name: str) -> str:
        return self.units[name]

    def quantity(self, name: str) -> pint.Quantity:
        """The column ``name`` as a pint Quantity array in its SI unit: ``result.quantity("J.w")
        .to("rpm")``."""
        from . import units

        values = self[name]
        unit = "s" if name == "time" else self.units[name]
        return units.registry().Quantity(values, unit)

    def mode_history(self, name: str) -> list[tuple[float, float]]:
        """[(time, value)] at the start and at every change of a mode column."""
        values = self[name]
        changes = [0] + [i for i in range(1, len(values)) if values[i] != values[i - 1]]
        return [(float(self.time[i]), float(values[i])) for i in changes]

    def to_dataframe(self) -> pandas.DataFrame:
        """A pandas DataFrame indexed by time (index name ``time``, s), one column per logged
        variable; ``frame.attrs["units"]`` maps each column to its unit."""
        import pandas as pd

        frame = pd.DataFrame(self._values, columns=self.names,
                             index=pd.Index(self.time, name="time"))
        frame.attrs["units"] = dict(self.units)
        return frame

    def to_csv(self, path):
        """Write the contract's CSV (time first, SI units), atomically.

        The results of a failed run start with a comment line ``# stopped: <why>``."""
        header = ",".join(["time"] + self.names)
        data = np.column_stack([self.time, self._values]) if self.names else self.time[:, None]
        with atomic_path(path) as temporary, open(temporary, "w", encoding="utf-8") as handle:
            if self.status != COMPLETED:
                handle.write(f"# stopped: {self.message}\n")
            handle.write(header + "\n")
            np.savetxt(handle, data, delimiter=",", fmt="%.17g")
        return path

    def to_parquet(self, path):
        """Write the same columns as the CSV to a Parquet file (pyarrow), atomically.

        The unit of every column is kept in the file's schema metadata under
        ``drivetrain.units`` (a JSON mapping of column name to unit); the results of a failed
        run hold why it stopped under ``drivetrain.stopped``."""
        import json

        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(self.to_dataframe().reset_index(), preserve_index=False)
        units = {"time": "s", **{name: self.units[name] for name in self.names}}
        metadata = dict(table.schema.metadata or {})
        metadata[b"drivetrain.units"] = json.dumps(units).encode("utf-8")
        if self.status != COMPLETED:
            metadata[b"drivetrain.stopped"] = self.message.encode("utf-8")
        table = table.replace_schema_metadata(metadata)
        with atomic_path(path) as temporary:
            pq.write_table(table, temporary)
        return path

    def to_mat(self, path):
        """Write the same columns as the CSV to a MATLAB .mat file, atomically.

        Each column is a column vector; a variable name replaces "." with "__"
        (``J1.w`` -> ``J1__w``); ``time`` is the time in s.  The results of a failed run hold
        why it stopped in the text variable ``stopped``."""
        import scipy.io

        columns = {"time": self.time.reshape(-1, 1)}
        for name in self.names:
            columns[name.replace(".", "__")] = np.asarray(self[name], dtype=float).reshape(-1, 1)
        if self.status != COMPLETED:
            columns["stopped"] = self.message
        with atomic_path(path) as temporary, open(temporary, "wb") as handle:
            scipy.io.savemat(handle, columns, do_compression=True, oned_as="column")
        return path

    def plot(self, *names: str, path: str | os.PathLike | None = None,
             title: str | None = None):
        """Plot variables against time, one subplot per unit (the unit labels its y axis).

        With ``path`` the figure is written there (PNG by its suffix, any matplotlib format) with
        the Agg renderer, so no display is needed, and the path is returned; without it the
        pyplot figure is returned for interactive use.  No names: every logged variable.
        ``title`` (e.g. the model's name) is written above the plots.
        """
        names = list(names) or list(self.names)
        for name in names:
            self[name]  # KeyError naming the closest logged variables
        groups = {}
        for name in names:
            groups.setdefault(self.units.get(name, "1"), []).append(name)
        rows = max(1, len(groups))
        size = (8.0, 1.0 + 2.4 * rows)
        if path is not None:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            figure = Figure(figsize=size)
            FigureCanvasAgg(figure)
            axes = figure.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
        else:
            import matplotlib.pyplot as plt

            figure, axes = plt.subplots(rows, 1, sharex=True, squeeze=False, figsize=size)
            axes = axes[:, 0]
        for ax, (unit, members) in zip(axes, groups.items()):
            for name in members:
                ax.plot(self.time, self[name], label=name)
            ax.set_ylabel(f"[{unit}]")
            ax.grid(True, alpha=0.3)
            ax.legend(loc="best", fontsize="small")
        axes[-1].set_xlabel("time [s]")
        if title:
            figure.suptitle(title)
        figure.tight_layout()
        if path is None:
            return figure
        suffix = os.path.splitext(str(path))[1].lstrip(".").lower() or "png"
        temporary = f"{path}.tmp{os.getpid()}"
        try:
            figure.savefig(temporary, format=suffix, dpi=110)
            os.replace(temporary, path)
        finally:
            if os.path.exists(temporary):
                os.remove(temporary)
        return path

    def energy_balance(self) -> dict:
        """Energy bookkeeping over time (J).

        ``supplied``: work done on the network by sources; ``stored``: change of the energy held
        by inertias, masses and springs since the start; ``dissipated``: energy turned into heat
        by dampers, friction and contact damping; ``closure`` = supplied - stored - dissipated,
        zero for an exact solution; ``scale`` is the largest of the magnitudes involved."""
        if self._energy is None:
            raise ValueError("this result holds no energy bookkeeping")
        supplied, stored, dissipated = (np.asarray(x) for x in self._energy)
        stored_change = stored - stored[0]
        closure = supplied - stored_change - dissipated
        scale = max(float(np.max(np.abs(supplied))), float(np.max(np.abs(stored_change))),
                    float(np.max(np.abs(dissipated))), float(np.max(np.abs(stored))), 1e-300)
        return {"time": self.time, "supplied": supplied, "stored": stored_change,
                "dissipated": dissipated, "closure": closure, "scale": scale,
                "relative_closure": float(np.max(np.abs(closure))) / scale}


def select_columns(observables, log):
    """Indices of the observables to log: ``"all"`` or a list of fnmatch patterns."""
    visible = [i for i, (name, _, logged) in enumerate(observables)
               if logged and not name.startswith("~")]
    if log in (None, "all"):
        return visible
    patterns = [log] if isinstance(log, str) else list(log)
    return [i for i in visible if any(fnmatch.fnmatchcase(observables[i][0], p) for p in patterns)]


class Recorder:
    """Collects solver states in growing arrays; turns them into a SimulationResult on demand.

    Compiled solver loops write rows straight into the arrays (``room``, then ``commit``); the
    Python side adds single rows (``add``).  A row at the time of the last one replaces it, so
    an event's row holds the values after the event."""

    def __init__(self, runtime, log="all", progress=None):
        self.runtime = runtime
        self.progress = progress
        self.columns = select_columns(runtime.compiled.observables, log)
        self.count = 0
        self.times = np.zeros(0)
        self.ys = np.zeros((0, runtime.n))
        self.yps = np.zeros((0, runtime.n))
        self.ms = np.zeros((0, runtime.m.size))
        self.steps = 0
        self.stats = {}

    def room(self, rows):
        """Make room for ``rows`` more rows; returns the arrays (times, ys, yps) to write to,
        from row ``self.count`` on."""
        needed = self.count + rows
        if needed > self.times.shape[0]:
            capacity = max(needed, 2 * self.times.shape[0], 64)
            for name in ("times", "ys", "yps", "ms"):
                old = getattr(self, name)
                grown = np.zeros((capacity,) + old.shape[1:])
                grown[:self.count] = old[:self.count]
                setattr(self, name, grown)
        return self.times, self.ys, self.yps

    def commit(self, count):
        """``count`` rows written after row ``self.count``, all in the current modes."""
        if count <= self.count:
            return
        self.ms[self.count:count] = self.runtime.m
        self.count = count
        if self.progress is not None:
            self.progress(float(self.times[count - 1]))

    def last(self):
        """(t, y, y') of the last row."""
        k = self.count - 1
        return float(self.times[k]), self.ys[k].copy(), self.yps[k].copy()

    def add(self, t, y, yp):
        t = float(t)
        if self.count and t <= self.times[self.count - 1] + 1e-13 * (1.0 + abs(t)):
            self.count -= 1
        self.room(1)
        self.times[self.count] = t
        self.ys[self.count] = y
        self.yps[self.count] = yp
        self.commit(self.count + 1)

    def result(self):
        rt = self.runtime
        compiled = rt.compiled
        count = self.count
        times, ys, yps, ms = (a[:count] for a in (self.times, self.ys, self.yps, self.ms))
        observed_all = rt.observe_rows(times, ys, yps, ms)
        values = observed_all[:, self.columns]
        stored = observed_all[:, compiled.energy_columns[0]]
        supplied_index, dissipated_index = compiled.accumulators
        energy = (ys[:, supplied_index], stored, ys[:, dissipated_index]) if count else None
        names = [compiled.observables[i][0] for i in self.columns]
        units = [compiled.observables[i][1] for i in self.columns]
        mode_names = {f"{p}.{n}" for p, n, *_ in compiled.modes}
        modes = {name: values[:, k] for k, name in enumerate(names) if name in mode_names}
        stats = dict(self.stats)
        stats.setdefault("steps", self.steps)
        stats["events"] = len(rt.events)
        return SimulationResult(times.copy(), names, units, values, rt.events, stats, energy,
                                modes)
