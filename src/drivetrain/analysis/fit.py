"""Parameter fitting: numeric parameters estimated from measured signals by least squares.

    fit = dt.fit(model, data, parameters={"d.damping_coefficient": (0.01, 2.0)},
                 signals=["J.w"])
    fit.estimates["d.damping_coefficient"], fit.standard_errors[...], fit.result

The residual vector stacks, for every signal s and every measured time t_i,

    r = (y_s(t_i; p) - measured_s(t_i)) / scale_s,

y_s the simulated signal (interpolated linearly from the output grid onto the measured times)
and scale_s the standard deviation of the measured signal, so that signals in different units
weigh alike.  ``scipy.optimize.least_squares`` minimises sum(r^2) within the bounds, with
finite-difference derivatives; every evaluation only sets numbers (``model.set``) and
simulates the compiled model, so nothing is recompiled.

Standard errors come from the Jacobian J of r at the solution: with m residuals, n parameters
and sigma^2 = sum(r^2) / (m - n), the covariance of the estimates is sigma^2 (J^T J)^-1.
"""

import numbers

import numpy as np

from ..errors import ModelError, ParameterError, SimulationError
from ._parameters import declaration_of, in_default_unit, is_structural, values_restored

# tighter than the simulation defaults: finite differences of the solution need its noise to be
# far below the parameter steps
FIT_TOLERANCES = {"relative_tolerance": 1e-9, "absolute_tolerance": 1e-11}
DIFFERENCE_STEP = 1e-5


class FitResult:
    """What a fit found: ``estimates`` and ``standard_errors`` (parameter path -> value, in the
    parameter's default unit), ``result`` (the simulation with the estimates), ``cost``
    (half the sum of squared scaled residuals), ``optimizer`` (scipy's OptimizeResult)."""

    def __init__(self, estimates, standard_errors, covariance, result, optimizer):
        self.estimates = estimates
        self.standard_errors = standard_errors
        self.covariance = covariance
        self.result = result
        self.optimizer = optimizer
        self.cost = float(optimizer.cost)
        self.success = bool(optimizer.success)

    def __repr__(self):
        parts = ", ".join(f"{k}={v:.6g} ± {self.standard_errors[k]:.2g}"
                          for k, v in self.estimates.items())
        return f"<FitResult {parts}>"


def fit(model, data, parameters, signals, *, log=None, **settings):
    """Estimate ``parameters`` ({path: (low, high)}, in the default units) so that the model's
    ``signals`` match ``data`` (a DataFrame or a CSV file with a ``time`` column in s and one
    column per signal, in SI units).  The model's own values are the starting point (moved
    inside the bounds) and are restored afterwards.  Keywords are simulation settings; the
    stop time defaults to the last measured time and the tolerances to 1e-9 / 1e-11."""
    from scipy.optimize import least_squares

    times, measured = _measurements(data, signals)
    names = list(parameters)
    if not names:
        raise ModelError("fit: name at least one parameter to estimate")
    declarations = [_numeric_declaration(model, name) for name in names]
    low, high = _bounds(parameters, names)
    current = [in_default_unit(d, model.block_at(n.rsplit(".", 1)[0]).values[d.name])
               for n, d in zip(names, declarations)]
    start = np.clip(current, low, high)
    start = np.where(start == low, low + 1e-3 * (high - low), start)
    start = np.where(start == high, high - 1e-3 * (high - low), start)
    settings = {**FIT_TOLERANCES, "stop_time": float(times[-1]), **settings}
    settings.setdefault("output_interval", float(np.min(np.diff(times))) if times.size > 1
                        else None)
    model.settings(**settings)
    scales = np.array([_scale(values) for values in measured])
    simulate_log = list(signals) if log is None else log

    def simulate(x):
        for name, value in zip(names, x):
            model.set(name, float(value))
        return model.simulate(log=simulate_log, **settings)

    def residuals(x):
        try:
            result = simulate(x)
        except SimulationError as problem:
            raise ModelError(f"fit: the simulation failed at {_point(names, x)}: {problem}") \
                from None
        return np.concatenate([(np.interp(times, result.time, result[s]) - values) / scale
                               for s, values, scale in zip(signals, measured, scales)])

    with values_restored(model, names):
        solution = least_squares(residuals, start, bounds=(low, high), x_scale="jac",
                                 diff_step=DIFFERENCE_STEP)
        fitted = simulate(solution.x)
    m, n = solution.fun.size, len(names)
    sigma2 = 2.0 * solution.cost / max(1, m - n)
    covariance = sigma2 * np.linalg.pinv(solution.jac.T @ solution.jac)
    errors = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
    return FitResult(dict(zip(names, map(float, solution.x))),
                     dict(zip(names, map(float, errors))), covariance, fitted, solution)


def _measurements(data, signals):
    import pandas as pd

    if isinstance(data, (str, bytes)) or hasattr(data, "__fspath__"):
        try:
            data = pd.read_csv(data, comment="#")
        except OSError as problem:
            raise ModelError(f"fit: cannot read {str(data)!r}: {problem.strerror or problem}") \
                from None
    if not isinstance(data, pd.DataFrame):
        raise ModelError(f"fit: data must be a DataFrame or a CSV file, got "
                         f"{type(data).__name__}")
    if not signals:
        raise ModelError("fit: name at least one signal to compare (signals=[...])")
    missing = [s for s in ["time", *signals] if s not in data.columns]
    if missing:
        raise ModelError(f"fit: the data has no column {', '.join(map(repr, missing))}; its "
                         f"columns: {', '.join(map(str, data.columns))}")
    frame = data[["time", *signals]].dropna()
    times = frame["time"].to_numpy(dtype=float)
    if times.size < 2 or np.any(np.diff(times) <= 0):
        raise ModelError("fit: the data's times must increase, with at least two rows")
    return times, [frame[s].to_numpy(dtype=float) for s in signals]


def _numeric_declaration(model, path):
    declaration = declaration_of(model, path, "fit")
    if is_structural(declaration):
        raise ParameterError(f"fit: {path!r} is not a scalar number; only numeric scalar "
                             "parameters can be estimated (options change the structure)")
    return declaration


def _bounds(parameters, names):
    low, high = [], []
    for name in names:
        bound = parameters[name]
        if not (isinstance(bound, (tuple, list)) and len(bound) == 2 and all(
                isinstance(b, numbers.Real) and not isinstance(b, bool) for b in bound)
                and bound[0] < bound[1]):
            raise ModelError(f"fit: the bounds of {name!r} must be two numbers (low, high) with "
                             f"low < high, got {bound!r}")
        low.append(float(bound[0]))
        high.append(float(bound[1]))
    return np.array(low), np.array(high)


def _scale(values):
    scale = float(np.std(values))
    return scale if scale > 0 else max(1.0, float(np.max(np.abs(values))))


def _point(names, x):
    return ", ".join(f"{n}={v:.6g}" for n, v in zip(names, x))
