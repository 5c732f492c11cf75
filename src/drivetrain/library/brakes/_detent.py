"""Equations the Rotational and Translational Detent share.

* The smooth detent bump of the peak / width parameterisations: with h = width / 2 and
  s = d / h (d the displacement from the detent centre), the force (torque) is

      F(d) = F_peak * g(s),  g(s) = 16/27 * s * (1 - s^2)^2 * (5 + 4 s^2)   for |s| <= 1,

  and 0 outside.  g is the odd polynomial of degree 7 with g(1/2) = 1, g'(1/2) = 0 (the peak
  halfway between centre and edge), g(1) = g'(1) = 0 (force and slope continuous at the edge);
  it has no other extremum in (0, 1).  Its potential is F_peak * h * G(s) with
  G(s) = 40/27 s^2 - 8/9 s^4 - 8/27 s^6 + 8/27 s^8 (G(+-1) = 16/27, constant outside).
* Lookup tables: the force of a 1-D table (the signal blocks' interpolants), and its exact
  potential: the integral of the segment polynomials (and of the extrapolation), zero at the
  first breakpoint.
* Kinetic friction, regularised (no stick state): F_k * tanh(4 v / v_th), which is within
  0.1 % of F_k once |v| exceeds the friction velocity threshold v_th.
"""

import casadi as ca
import numpy as np

from drivetrain.library.foundation.signals._tables import (
    as_tuple, segment_chain, table_parameters)

BUMP_AREA = 16.0 / 27.0  # G(1): the potential of the bump beyond its edge, per F_peak * h


def bump_force(d, peak, half_width):
    s = ca.fmin(ca.fmax(d / half_width, -1.0), 1.0)
    q = 1.0 - s * s
    return peak * (16.0 / 27.0) * s * q * q * (5.0 + 4.0 * s * s)


def bump_potential(d, peak, half_width):
    s = ca.fmin(ca.fmax(d / half_width, -1.0), 1.0)
    s2 = s * s
    return peak * half_width * s2 * (40.0 / 27.0 + s2 * (-8.0 / 9.0 + s2 * (-8.0 / 27.0
                                                                             + s2 * 8.0 / 27.0)))


def kinetic_friction(level, v, threshold):
    """Friction force (torque) of magnitude ``level`` opposing v, regularised near v = 0."""
    return level * ca.tanh(4.0 * v / threshold)


# ---- lookup tables --------------------------------------------------------------------------
def table_derived(x, y, interpolation, extrapolation, prefix):
    """Derived parameters of the table y(x) and of its potential (see ``table_potential``);
    ``extrapolation`` None: the table holds nothing outside its breakpoints (force zero)."""
    derived = table_parameters(x, y, interpolation, extrapolation or "from_last_point", prefix)
    count = 2 if interpolation == "linear" else 4
    c = [np.asarray(derived[f"{prefix}c{k}"]) for k in range(count)]
    h = np.diff(np.asarray(x, dtype=float))
    # the integral of each segment polynomial over its segment, accumulated from x[0]
    area = sum(c[k] * h ** (k + 1) / (k + 1) for k in range(count))
    start = np.concatenate(([0.0], np.cumsum(area)[:-1]))
    derived[prefix + "e0"] = as_tuple(start)
    for k in range(count):
        derived[f"{prefix}e{k + 1}"] = as_tuple(c[k] / (k + 1))
    derived[prefix + "area"] = float(np.sum(area))
    derived[prefix + "peak"] = float(np.max(np.abs(np.asarray(y, dtype=float))))
    return derived


def table_force(u, derived, interpolation, prefix, zero_outside):
    x = derived(prefix + "x")
    n = x.shape[0]
    count = 2 if interpolation == "linear" else 4
    inside = segment_chain(u, x, [derived(f"{prefix}c{k}") for k in range(count)])
    if zero_outside:
        return ca.if_else(ca.logic_or(u < x[0], u > x[n - 1]), 0.0, inside)
    below = derived(prefix + "y_first") + derived(prefix + "slope_first") * (u - x[0])
    above = derived(prefix + "y_last") + derived(prefix + "slope_last") * (u - x[n - 1])
    return ca.if_else(u < x[0], below, ca.if_else(u > x[n - 1], above, inside))


def table_potential(u, derived, interpolation, prefix, zero_outside):
    """The integral of ``table_force`` from the first breakpoint to u."""
    x = derived(prefix + "x")
    n = x.shape[0]
    count = 2 if interpolation == "linear" else 4
    inside = segment_chain(u, x, [derived(f"{prefix}e{k}") for k in range(count + 1)])
    area = derived(prefix + "area")
    if zero_outside:
        return ca.if_else(u < x[0], 0.0, ca.if_else(u > x[n - 1], area, inside))
    s_below, s_above = u - x[0], u - x[n - 1]
    below = s_below * (derived(prefix + "y_first")
                       + 0.5 * derived(prefix + "slope_first") * s_below)
    above = area + s_above * (derived(prefix + "y_last")
                              + 0.5 * derived(prefix + "slope_last") * s_above)
    return ca.if_else(u < x[0], below, ca.if_else(u > x[n - 1], above, inside))


def validate_table(component, breakpoints_name, values_name, what):
    """Both vectors of a detent table have the same length."""
    n = len(component.values[breakpoints_name])
    m = len(component.values[values_name])
    if n != m:
        raise component.error(
            f"has {m} elements but {breakpoints_name} has {n}; the {what} and the "
            f"{breakpoints_name.replace('_', ' ')} must be of the same size", values_name)
