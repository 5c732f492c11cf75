"""Longitudinal driver: a PI speed tracker with feed-forward, commanding accelerator and brake."""

import casadi as ca

from drivetrain.core import Component, Param, SignalIn, SignalOut, rules


class LongitudinalDriver(Component):
    """Accelerator and brake commands (0..1) that make a vehicle follow a reference speed.

    With the speed error e = reference - speed (m/s) and the nominal speed v_n that scales the
    gains, the driver's demand is

        u = (Kff * reference + Kp * e + Ki * I) / v_n,       dI/dt = e + Kaw * v_n * (u_s - u),

    accelerator = clip(u, 0, 1) and brake = clip(-u, 0, 1), u_s = clip(u, -1, 1) the part of the
    demand the pedals can give.  The feed-forward term Kff * reference is the steady pedal a
    speed needs (road load grows with speed); the integral I (in m, the accumulated error) takes
    up what the feed-forward misses.  While the pedals are saturated the back-calculation term
    Kaw * v_n * (u_s - u) holds the integral back (anti-windup), so it does not overshoot when
    the demand comes back in range.  I starts at ``initial_integral``.
    """

    library = "foundation/signals"
    ports = (
        SignalIn("reference", "m/s", "reference speed"),
        SignalIn("speed", "m/s", "measured vehicle speed"),
        SignalOut("accelerator", "1", "accelerator pedal, 0..1"),
        SignalOut("brake", "1", "brake pedal, 0..1"),
    )
    parameters = (
        Param("proportional_gain", 10.0, "1", "Proportional gain, Kp", rule=rules.nonnegative()),
        Param("integral_gain", 2.0, "1/s", "Integral gain, Ki", rule=rules.nonnegative()),
        Param("feed_forward_gain", 0.1, "1", "Velocity feed-forward gain, Kff",
              rule=rules.nonnegative()),
        Param("nominal_speed", 30.0, "m/s", "Nominal speed, v_n (scales the gains)",
              rule=rules.positive()),
        Param("anti_windup_gain", 1.0, "1", "Anti-windup gain, Kaw", rule=rules.nonnegative()),
        Param("initial_integral", 0.0, "m", "Initial integrated speed error"),
    )

    def build(self, b):
        reference, speed = b.port("reference").u, b.port("speed").u
        p = b.p
        error = reference - speed
        integral = b.state("integral", "m", "initial_integral")
        demand = (p.feed_forward_gain * reference + p.proportional_gain * error
                  + p.integral_gain * integral) / p.nominal_speed
        achievable = ca.fmin(ca.fmax(demand, -1.0), 1.0)
        b.equation(b.der(integral) - error
                   - p.anti_windup_gain * p.nominal_speed * (achievable - demand), "integral")
        b.equation(b.port("accelerator").u - ca.fmax(achievable, 0.0), "accelerator")
        b.equation(b.port("brake").u - ca.fmax(-achievable, 0.0), "brake")
        b.output("error", error, "m/s")
