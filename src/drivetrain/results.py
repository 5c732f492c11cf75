"""Simulation results: every logged variable in SI units, events, modes, statistics.

Column names follow the model-file contract: ``<block>.<variable>`` (``<subsystem>.<block>.
<variable>`` inside subsystems), ports as ``<block>.<PORT>.w`` / ``.t`` (``.v`` / ``.f``), signal
outputs as ``<block>.<port>``.  Rows are the output grid plus the exact event times (once each,
with the values after the event).
"""

import fnmatch
import os

import numpy as np

from .atomic import atomic_path
from .errors import COMPLETED


class SimulationResult:
    def __init__(self, time, names, units, values, events, stats, energy=None, modes=None):
        self.time = np.asarray(time, dtype=float)
        self.names = list(names)
        self.units = dict(zip(names, units))
        self._values = values            # 2-D array, one column per name
        self._column = {name: i for i, name in enumerate(names)}
        self.events = list(events)       # (time, block, what changed)
        self.stats = dict(stats)
        self._energy = energy
        self.modes = modes or {}         # mode column name -> array of values
        self.status = COMPLETED          # or FAILED: the run stopped early (see ``message``)
        self.message = ""                # why a failed run stopped (the SimulationError's text)

    def __getitem__(self, name):
        if name == "time":
            return self.time
        if name not in self._column:
            import difflib

            close = difflib.get_close_matches(name, self.names, n=3)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise KeyError(f"no logged variable {name!r}{hint}")
        return self._values[:, self._column[name]]

    def __contains__(self, name):
        return name in self._column

    def __len__(self):
        return self.time.size

    def unit(self, name):
        return self.units[name]

    def mode_history(self, name):
        """[(time, value)] at the start and at every change of a mode column."""
        values = self[name]
        changes = [0] + [i for i in range(1, len(values)) if values[i] != values[i - 1]]
        return [(float(self.time[i]), float(values[i])) for i in changes]

    def to_dataframe(self):
        import pandas as pd

        frame = pd.DataFrame(self._values, columns=self.names)
        frame.insert(0, "time", self.time)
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

        table = pa.Table.from_pandas(self.to_dataframe(), preserve_index=False)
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

    def plot(self, *names, path=None):
        """Plot variables against time, one subplot per unit (the unit labels its y axis).

        With ``path`` the figure is written there (PNG by its suffix, any matplotlib format) with
        the Agg renderer, so no display is needed, and the path is returned; without it the
        pyplot figure is returned for interactive use.  No names: every logged variable.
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

    def energy_balance(self):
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
    """Collects solver states; turns them into a SimulationResult on demand."""

    def __init__(self, runtime, log="all", progress=None):
        self.runtime = runtime
        self.progress = progress
        self.columns = select_columns(runtime.compiled.observables, log)
        self.times, self.ys, self.yps, self.ms = [], [], [], []
        self.steps = 0
        self.stats = {}

    def add(self, t, y, yp):
        t = float(t)
        if self.times and t <= self.times[-1] + 1e-13 * (1.0 + abs(t)):
            self.times.pop(), self.ys.pop(), self.yps.pop(), self.ms.pop()
        self.times.append(t)
        self.ys.append(np.array(y, dtype=float))
        self.yps.append(np.array(yp, dtype=float))
        self.ms.append(self.runtime.m.copy())
        if self.progress is not None:
            self.progress(t)

    def add_block(self, times, ys, yps):
        for t, y, yp in zip(times, ys, yps):
            self.add(t, y, yp)

    def result(self):
        rt = self.runtime
        compiled = rt.compiled
        count = len(self.times)
        values = np.zeros((count, len(self.columns)))
        stored = np.zeros(count)
        observed_all = rt.observe_rows(self.times, self.ys, self.yps, self.ms)
        if count:
            values = observed_all[:, self.columns]
            stored = observed_all[:, compiled.energy_columns[0]]
        ys = np.array(self.ys) if count else np.zeros((0, rt.n))
        supplied_index, dissipated_index = compiled.accumulators
        energy = (ys[:, supplied_index], stored, ys[:, dissipated_index]) if count else None
        names = [compiled.observables[i][0] for i in self.columns]
        units = [compiled.observables[i][1] for i in self.columns]
        mode_names = {f"{p}.{n}" for p, n, *_ in compiled.modes}
        modes = {name: values[:, k] for k, name in enumerate(names) if name in mode_names}
        stats = dict(self.stats)
        stats.setdefault("steps", self.steps)
        stats["events"] = len(rt.events)
        return SimulationResult(self.times, names, units, values, rt.events, stats, energy, modes)
