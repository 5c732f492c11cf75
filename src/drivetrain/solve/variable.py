"""Variable-step integration with SUNDIALS IDA (BDF) through scikit-sundae.

The integrator stops exactly at time events (signal steps, table breakpoints) through ``tstop``
and at zero crossings through IDA's root finding; at each stop the runtime decides modes, the
state is made consistent again and the integrator restarts from it.
"""

import numpy as np

SPARSE_LIMIT = 120
_CLOSE = 1e-11  # relative time below which two instants are the same to the integrator


def run_variable(runtime, recorder, stop_time, rtol, atol, max_step, output_times, time_events):
    import sksundae

    compiled = runtime.compiled
    n = runtime.n
    rows, cols = compiled.jac_rows, compiled.jac_cols
    use_sparse = n > SPARSE_LIMIT
    stats = {"nfev": 0, "njev": 0, "restarts": 0}

    # IDA hands over read-only arrays; copying them into writable buffers keeps numba to one
    # compiled version of each function (the fixed-step loop passes writable arrays)
    y_buffer, yp_buffer = np.zeros(n), np.zeros(n)

    def residual(t, y, yp, res):
        y_buffer[:] = y
        yp_buffer[:] = yp
        runtime.residual_into(t, y_buffer, yp_buffer, res)

    values = np.zeros(rows.size)
    if use_sparse:
        import scipy.sparse as sp

        pattern = sp.csc_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
        pattern.sort_indices()
        # generated values are in CasADi's column-major order, which is CSC order too
        order = np.lexsort((rows, cols))

        def jacobian(t, y, yp, res, cj, JJ):
            y_buffer[:] = y
            yp_buffer[:] = yp
            runtime.jacobian_into(t, y_buffer, yp_buffer, cj, values)
            JJ[:] = values[order]
    else:
        def jacobian(t, y, yp, res, cj, JJ):
            y_buffer[:] = y
            yp_buffer[:] = yp
            runtime.jacobian_into(t, y_buffer, yp_buffer, cj, values)
            JJ[:, :] = 0.0
            np.add.at(JJ, (rows, cols), values)

    n_roots = compiled.sizes["roots"]

    def events(t, y, yp, ev):
        y_buffer[:] = y
        yp_buffer[:] = yp
        runtime.roots_into(t, y_buffer, yp_buffer, ev)

    # dummy derivatives (accelerations the index reduction made unknowns) follow exactly from the
    # states; a tight absolute tolerance on them only makes IDA crawl, so they get sqrt(atol)
    tolerances = np.full(n, float(atol))
    dummies = np.array([name.startswith("der(") for name in compiled.slot_names], dtype=bool)
    tolerances[dummies] = max(float(atol), float(np.sqrt(atol)))
    options = dict(rtol=rtol, atol=tolerances,
                   algebraic_idx=np.flatnonzero(~compiled.differential),
                   jacfn=jacobian, max_num_steps=100000, max_step=max_step or 0.0)
    if use_sparse:
        options.update(linsolver="sparse", sparsity=pattern)
    if n_roots:
        events.terminal = [True] * n_roots
        events.direction = [0] * n_roots
        options.update(eventsfn=events, num_events=n_roots)

    base_nfev = base_njev = 0

    def start(t, y, yp):
        nonlocal base_nfev, base_njev
        base_nfev, base_njev = stats["nfev"], stats["njev"]
        solver = sksundae.ida.IDA(residual, **options)
        solver.init_step(t, *runtime.restart_point(t, y, yp, rtol, tolerances))
        stats["restarts"] += 1
        return solver

    t = runtime.t0
    y, yp = runtime.y.copy(), runtime.yp.copy()
    recorder.add(t, y, yp)
    runtime.check_guards(t, y, yp, recorder)  # a limit already broken at the start
    solver = start(t, y, yp)
    grid = [x for x in output_times if x > t]
    pending_events = sorted(x for x in set(time_events) if t < x <= stop_time)
    grid_index = 0
    while stop_time - t > _CLOSE * max(1.0, abs(stop_time)):
        # output times closer to t than IDA can step are covered by the row just recorded
        while grid_index < len(grid) and grid[grid_index] - t <= _CLOSE * max(1.0, abs(t)):
            grid_index += 1
        if pending_events and pending_events[0] - t <= _CLOSE * max(1.0, abs(t)):
            # a time event closer than IDA can step: it happens now
            pending_events.pop(0)
            y, yp = runtime.project(t, y, yp)  # inputs jump: a new consistent state
            y, yp = runtime.handle_event(t, y, yp, recorder)
            recorder.add(t, y, yp)
            solver = start(t, y, yp)
            continue
        next_event = pending_events[0] if pending_events else stop_time
        target = grid[grid_index] if grid_index < len(grid) else stop_time
        target = min(target, next_event)
        try:
            step = solver.step(target, tstop=next_event)
        except (RuntimeError, KeyError) as problem:
            raise runtime.failure(f"variable-step solver failed near t = {t:.6g} s: {problem}",
                                  recorder) from None
        stats["nfev"] = base_nfev + (step.nfev or 0)  # IDA counts since its last start
        stats["njev"] = base_njev + (step.njev or 0)
        if not step.success:
            raise runtime.failure(f"variable-step solver failed near t = {step.t:.6g} s: "
                                  f"{step.message}", recorder)
        t, y, yp = float(step.t), np.array(step.y), np.array(step.yp)
        if step.status == 2 and _guard_crossed(step, runtime.n_zero_crossings):
            recorder.add(t, y, yp)
            runtime.check_guards(t, y, yp, recorder, at_root=True)
        runtime.check_guards(t, y, yp, recorder)
        if step.status == 2:  # zero crossing
            y, yp = runtime.handle_event(t, y, yp, recorder)
            recorder.add(t, y, yp)
            solver = start(t, y, yp)
            continue
        if pending_events and abs(t - next_event) <= 1e-12 * max(1.0, abs(t)):
            t = next_event
            pending_events.pop(0)
            y, yp = runtime.project(t, y, yp)  # inputs jump: a new consistent state
            y, yp = runtime.handle_event(t, y, yp, recorder)
            solver = start(t, y, yp)
        while grid_index < len(grid) and grid[grid_index] <= t * (1 + 1e-14) + 1e-300:
            grid_index += 1
        recorder.add(t, y, yp)
    recorder.stats.update(stats)
    return recorder


def _guard_crossed(step, n_zero_crossings):
    directions = np.atleast_2d(step.i_events)[-1] if step.i_events is not None else []
    return any(d > 0 for d in directions[n_zero_crossings:])
