"""Fixed-step ("local") solvers for real-time use: backward Euler and trapezoidal rule.

Each step solves F(t+h, y, y') = 0 with y' from the method (backward Euler: (y - y_n)/h;
trapezoidal: 2 (y - y_n)/h - y'_n) by a fixed number of Newton iterations from an explicit
predictor, so every step costs the same.  The whole step loop is generated into the model's
module and compiled with it; it returns to Python only when a zero-crossing function changes
sign (a mode change is then decided at that step boundary) or at the end.
"""

import warnings

import numpy as np

from ..errors import SimulationError

FIXED_STEP_SOURCE = '''
@_jit
def fixed_step_loop(t0, h, n_steps, y, yp, p, m, differential, trapezoidal, iterations,
                    record_every, step0, times, ys, yps, n_recorded, jac_rows, jac_cols,
                    roots_before, checked, unconverged):
    """Advance up to n_steps; returns (steps taken, rows recorded, status).

    status 0: all steps done; 1: a root function changed sign at the last step;
    2: the Newton iteration produced a non-finite value.  unconverged[0] counts the steps
    whose last Newton correction of a ``checked`` unknown was still above 1e-3 relative."""
    n = y.shape[0]
    r = np.zeros(n)
    jv = np.zeros(jac_rows.shape[0])
    jm = np.zeros((n, n))
    y_old = y.copy()
    yp_old = yp.copy()
    g = np.zeros(roots_before.shape[0])
    cj = 2.0 / h if trapezoidal else 1.0 / h
    for k in range(n_steps):
        t = t0 + (k + 1) * h
        for i in range(n):
            y_old[i] = y[i]
            yp_old[i] = yp[i]
            if differential[i]:
                y[i] = y_old[i] + h * yp_old[i]
        for _ in range(iterations):
            for i in range(n):
                if differential[i]:
                    if trapezoidal:
                        yp[i] = 2.0 * (y[i] - y_old[i]) / h - yp_old[i]
                    else:
                        yp[i] = (y[i] - y_old[i]) / h
            residual(t, y, yp, p, m, r)
            jacobian(t, y, yp, p, m, cj, jv)
            jm[:, :] = 0.0
            for q in range(jv.shape[0]):
                jm[jac_rows[q], jac_cols[q]] += jv[q]
            dy = np.linalg.solve(jm, -r)
            for i in range(n):
                y[i] += dy[i]
        worst = 0.0
        for i in range(n):
            if checked[i]:
                worst = max(worst, abs(dy[i]) / (1.0 + abs(y[i])))
        if worst > 1e-3:
            unconverged[0] += 1
        for i in range(n):
            if differential[i]:
                if trapezoidal:
                    yp[i] = 2.0 * (y[i] - y_old[i]) / h - yp_old[i]
                else:
                    yp[i] = (y[i] - y_old[i]) / h
            if not np.isfinite(y[i]):
                return k + 1, n_recorded, 2
        if (step0 + k + 1) % record_every == 0 and n_recorded < times.shape[0]:
            times[n_recorded] = t
            ys[n_recorded, :] = y
            yps[n_recorded, :] = yp
            n_recorded += 1
        if g.shape[0] > 0:
            roots(t, y, yp, p, m, g)
            for i in range(g.shape[0]):
                if (g[i] > 0.0) != (roots_before[i] > 0.0):
                    return k + 1, n_recorded, 1
    return n_steps, n_recorded, 0
'''


def run_fixed(runtime, recorder, stop_time, step, method, iterations, output_interval):
    """Integrate with the fixed-step loop, handling mode changes at step boundaries."""
    module = runtime.module
    if step <= 0:
        raise SimulationError(f"simulation: fixed_step must be greater than zero, got {step!r}")
    n_total = int(round((stop_time - runtime.t0) / step))
    if n_total < 1:
        raise SimulationError(f"simulation: fixed_step {step!r} s is longer than the run")
    record_every = max(1, int(round(output_interval / step))) if output_interval else 1
    capacity = n_total // record_every + 2
    times = np.zeros(capacity)
    ys = np.zeros((capacity, runtime.n))
    yps = np.zeros((capacity, runtime.n))
    trapezoidal = method == "trapezoidal"
    differential = runtime.compiled.differential.astype(np.bool_)
    y, yp, t = runtime.y.copy(), runtime.yp.copy(), runtime.t0
    # the energy accumulators are bookkeeping: their convergence is not the model's
    checked = np.ones(runtime.n, dtype=np.bool_)
    checked[list(runtime.compiled.accumulators)] = False
    unconverged = np.zeros(1, dtype=np.int64)
    done = 0
    g = runtime.roots(t, y, yp)
    while done < n_total:
        try:
            steps, n_rec, status = module.fixed_step_loop(
                runtime.t0, step, n_total - done, y, yp, runtime.p, runtime.m, differential,
                trapezoidal, int(iterations), record_every, done, times, ys, yps, 0,
                runtime.compiled.jac_rows, runtime.compiled.jac_cols, g, checked, unconverged)
        except Exception as problem:  # singular Jacobian inside the compiled loop
            recorder.add_block(times[:0], ys[:0], yps[:0])
            raise runtime.failure(f"fixed-step solver failed near t = {t:.6g} s: {problem}",
                                  recorder) from None
        recorder.add_block(times[:n_rec].copy(), ys[:n_rec].copy(), yps[:n_rec].copy())
        done += steps
        runtime.t0 = runtime.t0 + steps * step
        t = runtime.t0
        recorder.steps += steps
        if status == 2:
            raise runtime.failure(f"fixed-step solver diverged at t = {t:.6g} s (non-finite "
                                  "values); reduce fixed_step or add Newton iterations", recorder)
        runtime.check_guards(t, y, yp, recorder)
        if status == 1:
            events = len(runtime.events)
            y, yp = runtime.handle_event(t, y, yp, recorder)
            if len(runtime.events) > events:
                recorder.add(t, y, yp)  # the event's row holds the values after it
        g = runtime.roots(t, y, yp)
    recorder.stats["unconverged_steps"] = int(unconverged[0])
    # a few steps just after events start far from their solution; many such steps mean that
    # the step is too long for the model's steepest characteristic
    if unconverged[0] > 0.01 * n_total:
        warnings.warn(f"fixed-step solver: the Newton iteration had not converged at the end of "
                      f"{int(unconverged[0])} of {n_total} steps (its last correction above "
                      f"1e-3 relative); the results may be inaccurate: use a smaller fixed_step "
                      f"or more nonlinear_iterations ({int(iterations)} now)", RuntimeWarning,
                      stacklevel=2)
    return recorder
