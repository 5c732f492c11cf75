"""Variable-step integration with SUNDIALS IDA (BDF): the event loop around the integrator.

The integrator (``NativeIDA`` on the model's machine code, ``ScikitSundaeIDA`` without it)
advances over the output grid and stops exactly at time events (signal steps, table
breakpoints: IDA's stop time) and at zero crossings (IDA's root finding).  At each stop the
runtime decides modes, the state is made consistent again and the integrator restarts from it.
A guard of a block (a limit such as an engine's maximum speed) is a root function too: its
crossing stops the run with the block's error, keeping the rows up to it.
"""

import numpy as np

from .sundials import IDA_ROOT_RETURN, IDA_TSTOP_RETURN

_CLOSE = 1e-11  # relative time below which two instants are the same to the integrator
PROGRESS_UPDATES = 100  # a run with a progress display returns to Python this often


def run_variable(runtime, recorder, stop_time, rtol, atol, max_step, output_times, time_events):
    # dummy derivatives (accelerations the index reduction made unknowns) follow exactly from the
    # states; a tight absolute tolerance on them only makes IDA crawl, so they get sqrt(atol)
    compiled = runtime.compiled
    tolerances = np.full(runtime.n, float(atol))
    dummies = np.array([name.startswith("der(") for name in compiled.slot_names], dtype=bool)
    tolerances[dummies] = max(float(atol), float(np.sqrt(atol)))
    if runtime.native is not None:
        from .ida_native import NativeIDA as Integrator
    else:
        from .ida_sksundae import ScikitSundaeIDA as Integrator
    integrator = Integrator(runtime, rtol, tolerances, max_step)
    try:
        _event_loop(runtime, recorder, integrator, stop_time, rtol, tolerances,
                    np.asarray(output_times, dtype=float), time_events)
    finally:
        recorder.stats.update(integrator.stats())
        integrator.close()
    return recorder


def _event_loop(runtime, recorder, integrator, stop_time, rtol, tolerances, grid, time_events):
    restarts = 0

    def restart(t, y, yp):
        nonlocal restarts
        integrator.restart(t, *runtime.restart_point(t, y, yp, rtol, tolerances))
        restarts += 1
        recorder.stats["restarts"] = restarts

    t = runtime.t0
    y, yp = runtime.y.copy(), runtime.yp.copy()
    recorder.add(t, y, yp)
    runtime.check_guards(t, y, yp, recorder)  # a limit already broken at the start
    restart(t, y, yp)
    pending = sorted(x for x in set(time_events) if t < x <= stop_time)
    index = int(np.searchsorted(grid, t, side="right"))
    chunk = len(grid) if recorder.progress is None else max(1, len(grid) // PROGRESS_UPDATES)
    while stop_time - t > _CLOSE * max(1.0, abs(stop_time)):
        # output times closer to t than IDA can step are covered by the row just recorded
        while index < len(grid) and grid[index] - t <= _CLOSE * max(1.0, abs(t)):
            index += 1
        if pending and pending[0] - t <= _CLOSE * max(1.0, abs(t)):
            pending.pop(0)  # a time event closer than IDA can step: it happens now
            y, yp = _after_time_event(runtime, recorder, t, y, yp)
            restart(t, y, yp)
            continue
        tstop = pending[0] if pending else stop_time
        last = min(len(grid), index + chunk)
        index, flag, t = integrator.advance(grid, index, last, tstop, recorder)
        if flag < 0:
            raise runtime.failure(f"variable-step solver failed near t = {t:.6g} s: "
                                  f"{integrator.failure_message(flag)}", recorder)
        y, yp = integrator.state()
        if flag == IDA_ROOT_RETURN:
            if np.any(integrator.roots_found()[runtime.n_zero_crossings:] != 0):
                recorder.add(t, y, yp)  # a guard reached: the row where it happened
                runtime.check_guards(t, y, yp, recorder, at_root=True)
            y, yp = runtime.handle_event(t, y, yp, recorder)
            recorder.add(t, y, yp)
            restart(t, y, yp)
        elif flag == IDA_TSTOP_RETURN:
            t = tstop
            if pending:
                pending.pop(0)
                y, yp = _after_time_event(runtime, recorder, t, y, yp)
                restart(t, y, yp)


def _after_time_event(runtime, recorder, t, y, yp):
    """Inputs jump at a time event: a new consistent state, the modes decided on it."""
    y, yp = runtime.project(t, y, yp)
    y, yp = runtime.handle_event(t, y, yp, recorder)
    recorder.add(t, y, yp)
    return y, yp
