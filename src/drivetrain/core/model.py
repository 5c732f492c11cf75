"""``drivetrain.Model``: the public way to build, compile and simulate a network in Python.

    model = dt.Model("first")
    model.add("J1", "Inertia", inertia=2.0, initial_velocity="100 rpm")
    model.add("ground", "MechanicalRotationalReference")
    model.add("d", "RotationalDamper", damping_coefficient=0.5)
    model.connect("J1.I", "d.R")
    model.connect("d.C", "ground.W")
    result = model.simulate(stop_time=1.0)
    result["J1.w"]
"""

from __future__ import annotations

import html
import math
import numbers
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import limits
from ..errors import InitializationError, ModelError
from ..limits import shorten
from .network import FlatNetwork, Network, flatten

if TYPE_CHECKING:
    from ..compile.compiler import CompiledSystem
    from ..compile.diagnostics import Diagnosis
    from ..results import SimulationResult

SIMULATION_DEFAULTS = {
    "stop_time": 10.0,
    "solver": "variable",
    "relative_tolerance": 1e-6,
    "absolute_tolerance": 1e-8,
    "max_step": None,
    "fixed_step": 1e-3,
    "local_solver": "backward_euler",
    "nonlinear_iterations": 3,
    "output_interval": None,
    "start_time": 0.0,
}
SOLVERS = ("variable", "fixed")
LOCAL_SOLVERS = ("backward_euler", "trapezoidal")


class Model(Network):
    """A network of blocks with its simulation settings (``simulation``) and what to log
    (``log``: "all" or a list of name patterns)."""

    def __init__(self, name: str = "model"):
        super().__init__(name)
        self.simulation = dict(SIMULATION_DEFAULTS)
        self.log = "all"
        self._compiled = {}
        self._diagnoses = {}     # structure key -> Diagnosis

    def __repr__(self) -> str:
        return (f"<Model {self.name!r}: {len(self.blocks)} blocks, "
                f"{len(self.connections)} connections>")

    def _repr_html_(self) -> str:
        """The blocks (type and the parameters set), the connections and the settings."""
        blocks = "".join(
            f"<tr><td>{html.escape(name)}</td><td>{html.escape(block.type_name())}</td>"
            f"<td>{html.escape(_set_parameters(block))}</td></tr>"
            for name, block in self.blocks.items())
        lines = "".join(f"<li>{html.escape(', '.join(line))}</li>" for line in self.connections)
        settings = ", ".join(f"{key}: {value}" for key, value in self.simulation.items()
                             if value is not None)
        return (f"<p><b>Model {html.escape(self.name)}</b></p>"
                "<table><tr><th>block</th><th>type</th><th>parameters set</th></tr>"
                f"{blocks}</table><p>connections:</p><ul>{lines}</ul>"
                f"<p>simulation: {html.escape(settings)}</p>")

    # ---- compiling -----------------------------------------------------------------------
    def flatten(self) -> FlatNetwork:
        """Leaf blocks by dotted path, conserving nodes and signal nets (see core/network.py)."""
        return flatten(self)

    def compile(self, use_cache: bool = True) -> CompiledSystem:
        """Compile the equations (or fetch them from the cache); returns the CompiledSystem.

        A network that no simulation could solve (see ``diagnose``) raises a StructureError
        naming its blocks and ports before anything expensive is done."""
        return self._compiled_for(self.flatten(), use_cache)

    def _compiled_for(self, flat, use_cache=True):
        from ..compile.compiler import compile_network, structure_key

        key = structure_key(flat)
        if key not in self._compiled:
            self._diagnosis(flat, key).raise_if_unsolvable()
            self._compiled[key] = compile_network(flat, use_cache=use_cache)
        return self._compiled[key]

    def _diagnosis(self, flat, key):
        if key not in self._diagnoses:
            self._diagnoses[key] = self.diagnose(flat)
        return self._diagnoses[key]

    def diagnose(self, flat: FlatNetwork | None = None) -> Diagnosis:
        """Unconnected ports and the under- or over-determined parts of the network, found
        without compiling (``Diagnosis.free_ports``, ``Diagnosis.problems``)."""
        from ..compile.diagnostics import diagnose

        return diagnose(self.flatten() if flat is None else flat)

    def check(self) -> dict:
        """Parse, validate and compile without simulating; a report of the structure.

        Raises a StructureError when the network cannot be solved; ``unconnected_ports`` lists
        the conserving ports connected to nothing (free ends: often a forgotten connection)."""
        from ..compile.compiler import structure_key

        flat = self.flatten()
        free = list(self._diagnosis(flat, structure_key(flat)).free_ports)
        compiled = self.compile()
        return {
            "blocks": len(flat.leaves),
            "nodes": len(flat.nodes),
            "equations": compiled.n_equations,
            "unknowns": compiled.n,
            "states": compiled.n_states,
            "degrees_of_freedom": compiled.n_states,
            "differentiated_equations": compiled.n_differentiated,
            "switched_constraints": len(compiled.switched),
            "zero_crossings": len(compiled.zero_crossings),
            "modes": len(compiled.modes),
            "unconnected_ports": free,
        }

    def export_fmu(self, path, *, inputs=None, outputs=None, parameters=None):
        """Write this model as an FMI 2.0 co-simulation FMU (see drivetrain.analysis.fmu)."""
        from ..analysis.fmu import export_fmu

        return export_fmu(self, path, inputs=inputs, outputs=outputs, parameters=parameters)

    # ---- simulating ----------------------------------------------------------------------
    def settings(self, **overrides: Any) -> dict:
        """The simulation settings with ``overrides``, checked (unknown names, ranges)."""
        settings = dict(self.simulation)
        for key, value in overrides.items():
            if key not in SIMULATION_DEFAULTS:
                import difflib

                close = difflib.get_close_matches(key, list(SIMULATION_DEFAULTS), n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise ModelError(f"simulation: unknown setting {key!r}{hint}; valid: "
                                 f"{', '.join(SIMULATION_DEFAULTS)}")
            settings[key] = value
        return validate_settings(settings)

    def simulate(self, log: str | Sequence[str] | None = None,
                 progress: Callable[[float], None] | None = None,
                 **overrides: Any) -> SimulationResult:
        """Simulate; keyword arguments override the simulation settings.

        ``log``: "all" or a list of name patterns; ``progress``: called with each recorded time.
        A network that cannot be solved raises a StructureError naming its blocks and ports
        before anything is compiled; a start that cannot be made consistent raises an
        InitializationError that names the undetermined part where the equations are singular.
        """
        from ..results import Recorder
        from ..solve.runtime import Runtime
        from ..solve.threads import single_threaded

        settings = self.settings(**overrides)
        flat = self.flatten()
        compiled = self._compiled_for(flat)
        runtime = Runtime(compiled, flat, start_time=settings["start_time"])
        recorder = Recorder(runtime, self.log if log is None else log, progress=progress)
        try:
            with single_threaded():
                self._run(runtime, recorder, flat, settings)
        except InitializationError as problem:
            if not recorder.count:  # no consistent start: nothing to keep
                raise _named_start_problem(problem, runtime, flat) from None
            # no consistent state after an event: the run stops there, keeping what it computed
            raise runtime.failure(f"simulation of {self.name!r} stopped: {problem}",
                                  recorder) from None
        except ModelError:
            raise
        except (ArithmeticError, ValueError, FloatingPointError, RuntimeError,
                np.linalg.LinAlgError) as problem:
            # a numerical failure inside the equations (e.g. a domain error in plain-Python
            # mode): report it as a simulation error, keeping what was computed
            raise runtime.failure(f"simulation of {self.name!r} failed numerically: "
                                  f"{type(problem).__name__}: {problem}", recorder) from None
        return recorder.result()

    def _run(self, runtime, recorder, flat, settings):
        runtime.initialize(recorder)
        stop = settings["stop_time"]
        events = set()
        for component in flat.leaves.values():
            events.update(float(x) for x in component.time_events(stop))
        if settings["solver"] == "variable":
            from ..solve.variable import run_variable

            interval = settings["output_interval"] or (stop - settings["start_time"]) / 1000.0
            grid = output_grid(settings["start_time"], stop, interval)
            run_variable(runtime, recorder, stop, settings["relative_tolerance"],
                         settings["absolute_tolerance"], settings["max_step"], grid, events)
        else:
            from ..solve.fixed import run_fixed

            recorder.add(runtime.t0, runtime.y, runtime.yp)
            runtime.check_guards(runtime.t0, runtime.y, runtime.yp, recorder)
            run_fixed(runtime, recorder, stop, settings["fixed_step"], settings["local_solver"],
                      settings["nonlinear_iterations"], settings["output_interval"], events)


def _named_start_problem(problem, runtime, flat):
    """An initialisation failure, with the parts of the network that are singular at the start
    state named (and the free ports among them), when the equations are singular there."""
    from ..compile.diagnostics import diagnose_state

    try:
        matrix = runtime._index1_matrix(runtime.t0, runtime.y, runtime.yp)
    except (ArithmeticError, ValueError, RuntimeError):  # not evaluable there: say what we know
        return problem
    diagnosis = diagnose_state(flat, runtime.compiled, matrix)
    if not diagnosis.parts:
        return problem
    return InitializationError(f"{problem}; at the start: " + "; ".join(diagnosis.problems))


def _set_parameters(block):
    explicit = sorted(getattr(block, "explicit", ()))
    return ", ".join(f"{name}: {block.shown_value(name)}" for name in explicit)


def output_grid(start, stop, interval):
    """The output times after ``start``: every ``interval`` up to ``stop``, and ``stop``.

    ``validate_settings`` has bounded their number by ``limits.MAX_OUTPUT_ROWS``."""
    count = int(math.floor((stop - start) / interval + 1e-9))
    grid = [start + k * interval for k in range(1, count + 1)]
    if not grid or grid[-1] < stop - 1e-12 * max(1.0, abs(stop)):
        grid.append(stop)
    return grid


def _finite(value):
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer too large for a float
        return False


def _positive(settings, key, allow_none=False):
    value = settings[key]
    if value is None and allow_none:
        return
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not _finite(value) \
            or value <= 0:
        raise ModelError(f"simulation: {key} must be a number greater than zero, got "
                         f"{shorten(value)}")
    settings[key] = float(value)


def _check_rows(settings):
    """The number of result rows the settings ask for is within ``limits.MAX_OUTPUT_ROWS``:
    one per output_interval, or per fixed_step on the fixed-step solver without one."""
    span = settings["stop_time"] - settings["start_time"]
    interval, what, note = settings["output_interval"], "output_interval", ""
    if interval is None and settings["solver"] == "fixed":
        interval, what = settings["fixed_step"], "fixed_step"
        note = " (without an output_interval every step is a row)"
    if interval is None:
        return
    rows = span / interval
    if not rows <= limits.MAX_OUTPUT_ROWS:
        shown = f"{rows:.3g}" if math.isfinite(rows) else "too many"
        raise limits.LimitError(
            f"simulation: {what} {interval:g} s from start_time {settings['start_time']:g} s to "
            f"stop_time {settings['stop_time']:g} s makes {shown} result rows, more than the "
            f"limit of {limits.count(limits.MAX_OUTPUT_ROWS)}{note}; use a larger {what}")


def validate_settings(settings):
    if settings["solver"] not in SOLVERS:
        raise ModelError(f"simulation: solver {shorten(settings['solver'])} is not valid; "
                         f"valid: {', '.join(SOLVERS)}")
    if settings["local_solver"] not in LOCAL_SOLVERS:
        raise ModelError(f"simulation: local_solver {shorten(settings['local_solver'])} is not "
                         "valid; "
                         f"valid: {', '.join(LOCAL_SOLVERS)}")
    for key in ("stop_time", "relative_tolerance", "absolute_tolerance", "fixed_step"):
        _positive(settings, key)
    for key in ("max_step", "output_interval"):
        _positive(settings, key, allow_none=True)
    start = settings["start_time"]
    if isinstance(start, bool) or not isinstance(start, numbers.Real) or not _finite(start):
        raise ModelError(f"simulation: start_time must be a number, got {shorten(start)}")
    if settings["stop_time"] <= start:
        raise ModelError(f"simulation: stop_time ({settings['stop_time']:g} s) must be after "
                         f"start_time ({start:g} s)")
    _check_rows(settings)
    iterations = settings["nonlinear_iterations"]
    if isinstance(iterations, bool) or not isinstance(iterations, numbers.Integral) or iterations < 1:
        raise ModelError(f"simulation: nonlinear_iterations must be a whole number >= 1, got "
                         f"{shorten(iterations)}")
    return settings
