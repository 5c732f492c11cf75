"""Rolling Resistance: the resistance force of a rolling tire acting on its wheel hub."""

import casadi as ca

from drivetrain.core import Component, SignalIn, Translational
from drivetrain.library.tires._tire_contact import CONSTANT, rolling_resistance_parameters


def resistance_force(b, v, normal):
    """The rolling resistance force (opposing v) of the chosen model, zero for N <= 0."""
    p = b.p
    direction = ca.tanh(4.0 * v / p.velocity_threshold)
    loaded = normal > 0
    if b.option("resistance_model") == CONSTANT:
        magnitude = p.constant_coefficient * normal
    else:
        # (P/P0)^alpha (N/N0)^beta N0 (A + B|v| + C v^2), P0 = 1 Pa, N0 = 1 N; the power of
        # the normal force is taken of a positive number only
        load = ca.if_else(loaded, normal, 1.0)
        magnitude = (p.tire_pressure ** p.alpha * load ** p.beta
                     * (p.coefficient_a + p.coefficient_b * ca.fabs(v) + p.coefficient_c * v * v))
    return ca.if_else(loaded, magnitude, 0.0) * direction


class RollingResistance(Component):
    """Rolling resistance on the hub H of a wheel loaded with the normal force N (signal).

    The force on the hub opposes its velocity v = v_H, F = F_0 * tanh(4 v / v_th), with v_th the
    velocity threshold (the tanh makes the force continuous through v = 0; it reaches 99.9 % of
    F_0 at |v| = v_th), and F_0 by the resistance model:

    * ``constant_coefficient``: F_0 = mu_0 * N;
    * ``pressure_and_velocity_dependent`` (SAE J2452): F_0 = (P/P0)^alpha (N/N0)^beta N0
      (A + B |v| + C v^2) with P0 = 1 Pa, N0 = 1 N.

    F = 0 while N <= 0 (the wheel is off the ground).  The reference prints the velocity
    threshold only for the pressure model's equation; it is applied the same way in both
    (its parameter appears in both panels).  Defaults as printed, including the constant
    coefficient 255 (which is large for a rolling-resistance coefficient: typical tires are
    near 0.01; set it for your tire).  Logged: v, f (the resistance force, positive when it
    acts against forward motion; the through variable at H), power_dissipated = f * v >= 0.
    """

    library = "tires"
    ports = (Translational("H", "wheel hub"), SignalIn("N", "N", "normal force"))
    parameters = rolling_resistance_parameters(CONSTANT)

    def build(self, b):
        hub = b.port("H")
        v = b.variable("v", "m/s")
        b.equation(v - hub.v)
        f = b.variable("f", "N")
        b.equation(f - resistance_force(b, v, b.port("N").u))
        b.equation(hub.f - f)
        b.output("power_dissipated", f * v, "W")
        b.energy(dissipated=f * v)
