"""Tables shared by TimeTable and Lookup1D: interpolation coefficients (computed from parameter
values, so that changing a table value does not recompile), the CasADi lookup as a chain of
``if_else`` over the segments (chosen by the input, or by a mode that events decide, with the
zero crossings and the decision rule for that mode), and reading a two-column CSV file.

Every segment i (between breakpoints x[i] and x[i+1]) is the polynomial

    y = c0[i] + c1[i]*s + c2[i]*s^2 + c3[i]*s^3,   s = x - x[i].
"""

import csv
import math
import pathlib

import casadi as ca
import numpy as np

from drivetrain.errors import ParameterError


# ---- coefficients ---------------------------------------------------------------------------
def secants(x, y):
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    h = np.diff(x)
    return h, np.diff(y) / h


def linear_coefficients(x, y):
    """c0, c1 of the piecewise-linear interpolant."""
    _, delta = secants(x, y)
    return np.asarray(y, dtype=float)[:-1], delta


def pchip_slopes(x, y):
    """Slopes of the shape-preserving piecewise cubic Hermite interpolant (Fritsch-Carlson with
    the weighted harmonic mean at interior points and the non-centred three-point formula at
    the ends, limited to keep monotonicity), as MATLAB's pchip and SciPy's PchipInterpolator."""
    h, delta = secants(x, y)
    n = len(h) + 1
    if n == 2:
        return np.array([delta[0], delta[0]])
    d = np.zeros(n)
    for k in range(1, n - 1):
        a, b = delta[k - 1], delta[k]
        if a == 0.0 or b == 0.0 or np.sign(a) != np.sign(b):
            d[k] = 0.0
        else:
            w1 = 2.0 * h[k] + h[k - 1]
            w2 = h[k] + 2.0 * h[k - 1]
            d[k] = (w1 + w2) / (w1 / a + w2 / b)
    d[0] = _pchip_end(h[0], h[1], delta[0], delta[1])
    d[-1] = _pchip_end(h[-1], h[-2], delta[-1], delta[-2])
    return d


def _pchip_end(h0, h1, m0, m1):
    d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if np.sign(d) != np.sign(m0):
        return 0.0
    if np.sign(m0) != np.sign(m1) and abs(d) > abs(3.0 * m0):
        return 3.0 * m0
    return d


def spline_slopes(x, y):
    """Slopes at the breakpoints of the not-a-knot cubic spline (third derivative continuous at
    the second and the next-to-last breakpoint), as MATLAB's spline and SciPy's CubicSpline:
    two points give the straight line, three the parabola through them."""
    x = np.asarray(x, dtype=float)
    h, delta = secants(x, y)
    n = len(x)
    if n == 2:
        return np.array([delta[0], delta[0]])
    if n == 3:
        curvature = (delta[1] - delta[0]) / (x[2] - x[0])
        return delta[0] + curvature * (2.0 * x - x[0] - x[1])
    a = np.zeros((n, n))
    r = np.zeros(n)
    for k in range(1, n - 1):
        a[k, k - 1] = h[k]
        a[k, k] = 2.0 * (h[k - 1] + h[k])
        a[k, k + 1] = h[k - 1]
        r[k] = 3.0 * (h[k] * delta[k - 1] + h[k - 1] * delta[k])
    span = x[2] - x[0]
    a[0, 0], a[0, 1] = h[1], span
    r[0] = ((h[0] + 2.0 * span) * h[1] * delta[0] + h[0] ** 2 * delta[1]) / span
    span = x[-1] - x[-3]
    a[-1, -1], a[-1, -2] = h[-2], span
    r[-1] = (h[-1] ** 2 * delta[-2] + (2.0 * span + h[-1]) * h[-2] * delta[-1]) / span
    return np.linalg.solve(a, r)


def hermite_coefficients(x, y, slopes):
    """c0..c3 of the cubic Hermite segments with the given slopes at the breakpoints."""
    h, delta = secants(x, y)
    d = np.asarray(slopes, dtype=float)
    c2 = (3.0 * delta - 2.0 * d[:-1] - d[1:]) / h
    c3 = (d[:-1] + d[1:] - 2.0 * delta) / h ** 2
    return np.asarray(y, dtype=float)[:-1], d[:-1].copy(), c2, c3


def as_tuple(array):
    return tuple(float(v) for v in np.asarray(array, dtype=float).ravel())


# ---- CasADi lookups -------------------------------------------------------------------------
def segment_chain(x, breaks, coefficients, segment=None):
    """The polynomial of the segment that contains x (the first segment below the table, the
    last above it), or with ``segment`` (an expression: a segment's index) that segment's.
    ``breaks`` is the vector symbol of the n breakpoints, ``coefficients`` the vector symbols
    c0, c1, ... of the n - 1 segments."""
    segments = coefficients[0].shape[0]

    def polynomial(i):
        s = x - breaks[i]
        value = coefficients[-1][i]
        for c in reversed(coefficients[:-1]):
            value = c[i] + s * value
        return value

    result = polynomial(segments - 1)
    for i in range(segments - 2, -1, -1):
        holds = x < breaks[i + 1] if segment is None else segment == i
        result = ca.if_else(holds, polynomial(i), result)
    return result


def hold_chain(x, breaks, values):
    """Zero-order hold: values[i] for breaks[i] <= x < breaks[i+1]; the first value below the
    table, the last from the last breakpoint on (the value after a breakpoint applies at it)."""
    n = breaks.shape[0]
    result = values[n - 1]
    for i in range(n - 2, -1, -1):
        result = ca.if_else(x < breaks[i + 1], values[i], result)
    return result


# ---- files ----------------------------------------------------------------------------------
def read_two_columns(text, where):
    """(first column, second column) of a CSV file of numbers; an optional header row, blank
    lines and lines starting with '#' are skipped."""
    path = pathlib.Path(text).expanduser()
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            rows = list(csv.reader(handle))
    except OSError as problem:
        raise ParameterError(f"{where}: cannot read {text!r} ({problem.strerror or problem})") \
            from None
    except (UnicodeDecodeError, csv.Error) as problem:
        raise ParameterError(f"{where}: {text!r} is not a CSV text file ({problem})") from None
    first, second = [], []
    header_allowed = True
    for line, row in enumerate(rows, start=1):
        cells = [cell.strip() for cell in row]
        if not any(cells) or cells[0].startswith("#"):
            continue
        while cells and not cells[-1]:
            cells.pop()
        numbers = []
        for cell in cells:
            try:
                numbers.append(float(cell))
            except ValueError:
                numbers = None
                break
        if numbers is None:
            if header_allowed:
                header_allowed = False
                continue
            raise ParameterError(f"{where}: {text!r} line {line}: expected two numbers, got "
                                 f"{','.join(row)!r}")
        header_allowed = False
        if len(numbers) != 2:
            raise ParameterError(f"{where}: {text!r} line {line}: expected two columns (time, "
                                 f"value), got {len(numbers)}")
        if not all(math.isfinite(v) for v in numbers):
            raise ParameterError(f"{where}: {text!r} line {line}: numbers must be finite")
        first.append(numbers[0])
        second.append(numbers[1])
    if not first:
        raise ParameterError(f"{where}: {text!r} holds no rows of numbers")
    return tuple(first), tuple(second)


# ---- a complete one-dimensional table ---------------------------------------------------------
def table_parameters(x, y, interpolation, extrapolation, prefix=""):
    """The derived parameters of a 1-D table (breakpoints, segment coefficients, end values and
    end slopes), keyed with ``prefix``; ``table_value`` evaluates them."""
    x, y = as_tuple(x), as_tuple(y)
    if interpolation == "linear":
        coefficients = linear_coefficients(x, y)
    else:
        slopes = pchip_slopes(x, y) if interpolation == "cubic" else spline_slopes(x, y)
        coefficients = hermite_coefficients(x, y, slopes)
    _, delta = secants(x, y)
    hold = extrapolation == "from_last_point"
    derived = {"x": x, "y_first": y[0], "y_last": y[-1],
               "slope_first": 0.0 if hold else float(delta[0]),
               "slope_last": 0.0 if hold else float(delta[-1])}
    for k, c in enumerate(coefficients):
        derived[f"c{k}"] = as_tuple(c)
    return {prefix + key: value for key, value in derived.items()}


def table_value(u, derived, interpolation, prefix="", segment=None):
    """The table of ``table_parameters`` at ``u``; ``derived(name)`` gives a derived symbol
    (``Builder.derived``).  Outside the breakpoints: the end value plus the end slope.

    The piece is the one that contains u, or with ``segment`` (an expression) the one it names:
    -1 below the table, i between breakpoints i and i + 1, n - 1 above (``segment_of``)."""
    x = derived(prefix + "x")
    n = x.shape[0]
    count = 2 if interpolation == "linear" else 4
    inside = segment_chain(u, x, [derived(f"{prefix}c{k}") for k in range(count)], segment)
    below = derived(prefix + "y_first") + derived(prefix + "slope_first") * (u - x[0])
    above = derived(prefix + "y_last") + derived(prefix + "slope_last") * (u - x[n - 1])
    is_below, is_above = (u < x[0], u > x[n - 1]) if segment is None else \
        (segment == -1, segment == n - 1)
    return ca.if_else(is_below, below, ca.if_else(is_above, above, inside))


ON_BREAKPOINT = 1e-9  # relative to a breakpoint (absolute below 1): "on the breakpoint"


def _band(breakpoint):
    return ON_BREAKPOINT * ca.fmax(1.0, ca.fabs(breakpoint))


def segment_crossings(u, breaks, segment):
    """Zero-crossing functions (below, above) of the piece ``segment`` (as in ``table_value``):
    u leaving it through its lower or its upper breakpoint, each watched a band outside it so
    that a piece just entered does not start on a crossing.  The open ends of the pieces
    outside the table are never crossed."""
    n = breaks.shape[0]
    lower, upper = breaks[n - 1], breaks[0]  # the ends of the pieces above and below the table
    for i in range(n - 1):
        lower = ca.if_else(segment == i, breaks[i], lower)
        upper = ca.if_else(segment == i, breaks[i + 1], upper)
    below = ca.if_else(segment == -1, 1.0, u - (lower - _band(lower)))
    above = ca.if_else(segment == n - 1, -1.0, u - (upper + _band(upper)))
    return below, above


def segment_of(u, breaks, current):
    """The piece of a table (-1 below, i between breakpoints i and i + 1, n - 1 above) that
    holds for the number u at an event, the piece ``current`` before it.  That piece is kept
    while u is within half a band of it (its crossings sit a band outside, so u is then not at
    one of them, and a value on a breakpoint stays where it was); else the piece u is in."""
    n = len(breaks)
    low = breaks[current] - _band(breaks[current]) / 2 if current >= 0 else -math.inf
    high = breaks[current + 1] + _band(breaks[current + 1]) / 2 if current + 1 < n else math.inf
    if low < u < high:
        return current
    return int(np.searchsorted(breaks, u, side="right")) - 1
