"""Fixed-step ("local") solvers for real-time use: backward Euler and trapezoidal rule.

The step loop (``fixed_loop.py``) runs compiled, on the model's machine code, and comes back to
Python only at an event: a root function that changed sign (located inside its step), a time
event (the step ends on it), a failure, or the end.  Python decides the modes there, records
the row after the event and resumes on the same grid.
"""

import logging

import numpy as np

from ..errors import InitializationError, SimulationError
from . import fixed_loop

LOG = logging.getLogger("drivetrain.solver")


def run_fixed(runtime, recorder, stop_time, step, method, iterations, output_interval,
              time_events=()):
    """Integrate with the fixed-step loop, handling events where they happen."""
    if step <= 0:
        raise SimulationError(f"simulation: fixed_step must be greater than zero, got {step!r}")
    origin = runtime.t0
    n_total = int(round((stop_time - origin) / step))
    if n_total < 1:
        raise SimulationError(f"simulation: fixed_step {step!r} s is longer than the run")
    record_every = max(1, int(round(output_interval / step))) if output_interval else 1
    if runtime.native is not None:
        loop, model = fixed_loop.compiled_loop, runtime.native.loop_functions
    else:
        loop, model = fixed_loop.python_loop, runtime
    compiled = runtime.compiled
    differential = compiled.differential.astype(np.bool_)
    # the energy accumulators are bookkeeping: their convergence is not the model's
    checked = np.ones(runtime.n, dtype=np.bool_)
    checked[list(compiled.accumulators)] = False
    events = np.array(sorted(x for x in set(time_events) if origin < x <= stop_time), dtype=float)
    counters = np.zeros(2, dtype=np.int64)
    y, yp, t = runtime.y.copy(), runtime.yp.copy(), origin
    k_next, event_index = 1, 0
    while k_next <= n_total:
        g = runtime.roots(t, y, yp)
        times, ys, yps = recorder.room((n_total - k_next) // record_every + 2)
        status, t, k_next, event_index, rows = loop(
            model, runtime.p, runtime.m, origin, step, k_next, n_total, stop_time, t, y, yp,
            differential, method == "trapezoidal", int(iterations), record_every, events,
            event_index, times, ys, yps, recorder.count, g, checked, compiled.jac_rows,
            compiled.jac_cols, counters)
        recorder.commit(rows)
        recorder.steps = int(counters[0])
        if status == fixed_loop.FAILED:
            raise runtime.failure(
                f"fixed-step solver diverged at t = {t:.6g} s: the Newton iteration of the next "
                f"step met a singular or non-finite system; reduce fixed_step ({step:g} s now) "
                f"or add nonlinear_iterations ({int(iterations)} now)", recorder)
        if status == fixed_loop.ROOT and runtime.violated_guard(t, y, yp) is not None:
            recorder.add(t, y, yp)  # the row where a block's limit was crossed
        runtime.check_guards(t, y, yp, recorder)
        if status in (fixed_loop.ROOT, fixed_loop.TIME_EVENT):
            before = len(runtime.events)
            try:
                if status == fixed_loop.TIME_EVENT:
                    y, yp = runtime.project(t, y, yp)  # inputs jump: a new consistent state
                y, yp = runtime.handle_event(t, y, yp, recorder)
            except InitializationError as problem:
                raise InitializationError(
                    f"{problem}; on the fixed-step solver this means that one step of "
                    f"{step:g} s went further than the blocks named can follow (a steep "
                    f"characteristic crossed at speed): use fixed_step {step / 5:g} s, or "
                    "the variable-step solver") from None
            if len(runtime.events) > before or status == fixed_loop.TIME_EVENT:
                recorder.add(t, y, yp)  # the event's row holds the values after it
    unconverged = int(counters[1])
    recorder.stats["unconverged_steps"] = unconverged
    # a few steps just after events start far from their solution; many such steps mean that
    # the step is too long for the model's steepest characteristic
    if unconverged > 0.01 * n_total:
        LOG.warning("fixed-step solver: the Newton iteration had not converged at the end of "
                    "%d of %d steps (its last correction above 1e-3 relative); the results may "
                    "be inaccurate: use a smaller fixed_step or more nonlinear_iterations (%d "
                    "now)", unconverged, n_total, int(iterations))
    return recorder
