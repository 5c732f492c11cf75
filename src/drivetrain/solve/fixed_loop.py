"""The fixed-step loop: backward Euler or the trapezoidal rule, Newton with a dense LU.

One source, two bindings.  ``compiled_loop`` is numba-compiled once per installation and calls
the model's machine code through addresses (``model`` is an int64 array: residual, Jacobian,
roots); ``python_loop`` is the same code run by the interpreter on a Runtime (``model``), for
models without machine code.  Neither returns to Python between events.

A step from (t, y_n) to t + H solves F(t + H, y, y') = 0 with y' from the method
(backward Euler: y' = (y - y_n)/H; trapezoidal: y' = 2 (y - y_n)/H - y'_n) by a fixed number of
Newton iterations from the explicit predictor y_n + H y'_n, so every step costs the same.  Grid
times are origin + k h, counted, never accumulated, so rows after events do not drift.  A step
is shortened to end on a time event (an input's jump or kink); a root function that changes sign
over a step is located inside it by regula falsi (Illinois), re-stepping from the step's start,
and the loop returns there for the mode decision.
"""

import types

import numba
import numpy as np

from .native_calls import call_jacobian, call_model

DONE, ROOT, FAILED, TIME_EVENT = 0, 1, 2, 3
_jit = numba.njit(cache=True, error_model="numpy")
SAME_TIME = 1e-9           # a step shorter than this fraction of h is no step: t is there
ROOT_ITERATIONS = 8        # regula falsi steps locating a root inside a step
UNCONVERGED = 1e-3         # a last Newton correction above this (relative) counts as unconverged
CONVERGED = 1e-13          # a Newton correction below this (relative) ends the iteration early


@_jit
def _residual(model, t, y, yp, p, m, out):
    call_model(model[0], t, y, yp, p, m, out)


@_jit
def _jacobian(model, t, y, yp, p, m, cj, out):
    call_jacobian(model[1], t, y, yp, p, m, cj, out)


@_jit
def _roots(model, t, y, yp, p, m, out):
    call_model(model[2], t, y, yp, p, m, out)


@_jit
def _lu_factor(a, pivots):
    """LU with partial pivoting of a, in place (pivots: the row swapped in at each step).
    Returns False when a is singular.

    Model Jacobians are sparse: each elimination step updates only the columns where the pivot
    row is nonzero, and only the rows below with a nonzero entry in the pivot column."""
    n = a.shape[0]
    columns = np.empty(n, dtype=np.int64)
    for k in range(n):
        pivot = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[pivot, k]):
                pivot = i
        if a[pivot, k] == 0.0 or not np.isfinite(a[pivot, k]):
            return False
        pivots[k] = pivot
        if pivot != k:
            for j in range(n):
                a[k, j], a[pivot, j] = a[pivot, j], a[k, j]
        count = 0
        for j in range(k + 1, n):
            if a[k, j] != 0.0:
                columns[count] = j
                count += 1
        for i in range(k + 1, n):
            factor = a[i, k] / a[k, k]
            a[i, k] = factor
            if factor != 0.0:
                for c in range(count):
                    j = columns[c]
                    a[i, j] -= factor * a[k, j]
    return True


@_jit
def _lu_apply(a, pivots, b):
    """Solve with the factors of _lu_factor: b becomes x.  The factorisation swapped whole
    rows (the multipliers too), so all the swaps apply to b before the forward substitution."""
    n = b.shape[0]
    for k in range(n):
        pivot = pivots[k]
        if pivot != k:
            b[k], b[pivot] = b[pivot], b[k]
    for k in range(n):
        if b[k] != 0.0:
            for i in range(k + 1, n):
                if a[i, k] != 0.0:
                    b[i] -= a[i, k] * b[k]
    for k in range(n - 1, -1, -1):
        total = b[k]
        for j in range(k + 1, n):
            if a[k, j] != 0.0:
                total -= a[k, j] * b[j]
        b[k] = total / a[k, k]


@_jit
def _lu_solve(a, b):
    """Solve a x = b in place (b becomes x; a is overwritten); False when a is singular."""
    pivots = np.empty(b.shape[0], dtype=np.int64)
    if not _lu_factor(a, pivots):
        return False
    _lu_apply(a, pivots, b)
    return True


@_jit
def _method_rates(y, yp, y_start, yp_start, size, differential, trapezoidal):
    """y' of the differential unknowns from the method: (y - y_n)/H, or 2 (y - y_n)/H - y'_n."""
    for i in range(y.shape[0]):
        if differential[i]:
            if trapezoidal:
                yp[i] = 2.0 * (y[i] - y_start[i]) / size - yp_start[i]
            else:
                yp[i] = (y[i] - y_start[i]) / size


@_jit
def _step(model, p, m, t_to, size, y_start, yp_start, y, yp, differential, trapezoidal,
          iterations, jac_rows, jac_cols, checked, work_r, work_jv, work_jm):
    """One step from (y_start, yp_start) over ``size`` to t_to, into y, yp.

    Returns 0 (converged), 1 (the last correction above UNCONVERGED) or -1 (singular or not
    finite)."""
    n = y.shape[0]
    cj = 2.0 / size if trapezoidal else 1.0 / size
    for i in range(n):
        y[i] = y_start[i] + size * yp_start[i] if differential[i] else y_start[i]
        yp[i] = yp_start[i]
    worst = 0.0
    for _ in range(iterations):
        _method_rates(y, yp, y_start, yp_start, size, differential, trapezoidal)
        _residual(model, t_to, y, yp, p, m, work_r)
        _jacobian(model, t_to, y, yp, p, m, cj, work_jv)
        work_jm[:, :] = 0.0
        for q in range(work_jv.shape[0]):
            work_jm[jac_rows[q], jac_cols[q]] += work_jv[q]
        for i in range(n):
            work_r[i] = -work_r[i]
        if not _lu_solve(work_jm, work_r):
            return -1
        worst, largest = 0.0, 0.0
        for i in range(n):
            y[i] += work_r[i]
            change = abs(work_r[i]) / (1.0 + abs(y[i]))
            largest = max(largest, change)
            if checked[i]:
                worst = max(worst, change)
        if largest <= CONVERGED:  # every unknown, the energy accumulators included
            break
    _method_rates(y, yp, y_start, yp_start, size, differential, trapezoidal)
    for i in range(n):
        if not (np.isfinite(y[i]) and np.isfinite(yp[i])):
            return -1
    return 1 if worst > UNCONVERGED else 0


@_jit
def _changed(g_before, g):
    for i in range(g.shape[0]):
        if (g[i] > 0.0) != (g_before[i] > 0.0):
            return True
    return False


@_jit
def _earliest_crossing(g_before, g):
    """The root function that changed sign with the smallest linear estimate of its crossing."""
    first, earliest = -1, 2.0
    for i in range(g.shape[0]):
        if (g[i] > 0.0) != (g_before[i] > 0.0):
            span = g_before[i] - g[i]
            estimate = g_before[i] / span if span != 0.0 else 1.0
            if estimate < earliest:
                first, earliest = i, estimate
    return first


@_jit
def fixed_step_loop(model, p, m, origin, h, k_next, k_end, stop_time, t, y, yp, differential,
                    trapezoidal, iterations, record_every, time_events, event_index, times, ys,
                    yps, row, g_before, checked, jac_rows, jac_cols, counters):
    """Step from t over the grid points k_next .. k_end (the last is stop_time itself).

    Returns (status, t, k_next, event_index, rows): DONE, ROOT (a root changed sign; t is where
    it was located), FAILED (singular or not finite; y is the last good state) or TIME_EVENT
    (t is the event's time).  counters: [steps, unconverged steps]."""
    n = y.shape[0]
    y_start, yp_start = y.copy(), yp.copy()
    work_r = np.zeros(n)
    work_jv = np.zeros(jac_rows.shape[0])
    work_jm = np.zeros((n, n))
    g = np.zeros(g_before.shape[0])
    y_trial, yp_trial = y.copy(), yp.copy()
    while k_next <= k_end:
        grid_time = stop_time if k_next == k_end else origin + k_next * h
        target = grid_time
        event_step = False
        if event_index < time_events.shape[0]:
            event = time_events[event_index]
            if event <= grid_time + 1e-12 * h:
                target = min(event, grid_time)
                event_step = True
        size = target - t
        if size > SAME_TIME * h:
            y_start[:] = y
            yp_start[:] = yp
            state = _step(model, p, m, target, size, y_start, yp_start, y, yp, differential,
                          trapezoidal, iterations, jac_rows, jac_cols, checked, work_r, work_jv,
                          work_jm)
            if state < 0:
                y[:] = y_start
                yp[:] = yp_start
                return FAILED, t, k_next, event_index, row
            counters[0] += 1
            counters[1] += state
            if g.shape[0] > 0:
                _roots(model, target, y, yp, p, m, g)
                if _changed(g_before, g):
                    t = _locate_root(model, p, m, t, size, y_start, yp_start, y, yp, y_trial,
                                     yp_trial, g_before, g, differential, trapezoidal, iterations,
                                     jac_rows, jac_cols, checked, work_r, work_jv, work_jm)
                    return ROOT, t, k_next, event_index, row
                g_before[:] = g
            record = k_next % record_every == 0 or k_next == k_end
        else:  # an event just left the state here, and its row is recorded
            record = False
        t = target
        if target == grid_time:
            if record:
                times[row] = t
                ys[row, :] = y
                yps[row, :] = yp
                row += 1
            k_next += 1
        if event_step:
            return TIME_EVENT, t, k_next, event_index + 1, row
    return DONE, t, k_next, event_index, row


@_jit
def _locate_root(model, p, m, t, size, y_start, yp_start, y, yp, y_trial, yp_trial, g_before, g,
                 differential, trapezoidal, iterations, jac_rows, jac_cols, checked, work_r,
                 work_jv, work_jm):
    """Regula falsi (Illinois) on the step's length for the first crossing, on the values of
    the root function that crossed first; any root function changing sign moves the upper end
    of the bracket.  y, yp end as the state just after the crossing (the upper end), and the
    time there is returned."""
    which = _earliest_crossing(g_before, g)
    low, high = 0.0, 1.0
    g_low, g_high = g_before[which], g[which]
    trial_g = g.copy()
    y_high, yp_high = y.copy(), yp.copy()
    side = 0
    for _ in range(ROOT_ITERATIONS):
        fraction = low + (high - low) * g_low / (g_low - g_high) if g_low != g_high else high
        margin = 0.01 * (high - low)
        fraction = min(max(fraction, low + margin), high - margin)
        state = _step(model, p, m, t + fraction * size, fraction * size, y_start, yp_start,
                      y_trial, yp_trial, differential, trapezoidal, iterations, jac_rows,
                      jac_cols, checked, work_r, work_jv, work_jm)
        if state < 0:
            break
        _roots(model, t + fraction * size, y_trial, yp_trial, p, m, trial_g)
        if _changed(g_before, trial_g):
            high, g_high = fraction, trial_g[which]
            y_high[:] = y_trial
            yp_high[:] = yp_trial
            if side == 1:
                g_low *= 0.5
            side = 1
        else:
            low, g_low = fraction, trial_g[which]
            if side == -1:
                g_high *= 0.5
            side = -1
        if high - low < 1e-9:
            break
    y[:] = y_high
    yp[:] = yp_high
    return t + high * size


compiled_loop = fixed_step_loop


def _python_residual(model, t, y, yp, p, m, out):
    model.residual_into(t, y, yp, out)


def _python_jacobian(model, t, y, yp, p, m, cj, out):
    model.jacobian_into(t, y, yp, cj, out)


def _python_roots(model, t, y, yp, p, m, out):
    model.roots_into(t, y, yp, out)


def _interpreted(names, replacements):
    """The numba functions ``names`` (in an order where each calls only those before it) as
    plain Python functions calling each other and ``replacements``."""
    namespace = dict(globals())
    namespace.update(replacements)
    for name in names:
        original = globals()[name].py_func
        namespace[name] = types.FunctionType(original.__code__, namespace, name,
                                             original.__defaults__)
    return namespace[names[-1]]


python_loop = _interpreted(
    ["_lu_factor", "_lu_apply", "_lu_solve", "_changed", "_earliest_crossing", "_method_rates", "_step", "_locate_root",
     "fixed_step_loop"],
    {"_residual": _python_residual, "_jacobian": _python_jacobian, "_roots": _python_roots})
