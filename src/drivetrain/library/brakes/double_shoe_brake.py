"""Double-Shoe Brake: two pivoted rigid shoes pressed against a rotating drum."""

import math

import casadi as ca

from drivetrain.core import Component, Param, Rotational, SignalIn, rules


class DoubleShoeBrake(Component):
    """Braking torque of a leading and a trailing shoe, pressed by the force F, on shaft S.

    Long-shoe theory.  Angles are measured from the hinge pin: the lining runs from
    theta_1 = theta_sb (shoe beginning angle) to theta_2 = theta_sb + theta_s (theta_s the shoe
    span angle); the pressure peaks at theta_a = min(theta_2, pi/2).  With r_D the drum radius,
    r_p the pin location radius, r_a the actuator location radius, theta_p the pin location
    angle, per unit of maximum linear pressure:

        normal-force moment   A_N = r_p r_D / sin(theta_a) * [(theta_2 - theta_1)/2
                                     - (sin 2 theta_2 - sin 2 theta_1)/4]
        friction moment       mu * A_F,  A_F = r_D / sin(theta_a) * [r_D (cos theta_1 -
                                     cos theta_2) + r_p/4 (cos 2 theta_2 - cos 2 theta_1)]
        actuator arm          c = r_a + r_p cos(theta_p)

    The moment balance about each pin gives the maximum pressures: leading (self-energising)
    shoe F c = p_a (A_N - mu A_F), trailing shoe F c = p_b (A_N + mu A_F).  Each shoe brakes
    with mu p r_D^2 (cos theta_1 - cos theta_2) / sin(theta_a), so

        T = mu (p_a + p_b) r_D^2 (cos theta_1 - cos theta_2) / sin(theta_a) + mu_visc * w,
        mu = mu_C tanh(4 w / w_th),

    mu_C the contact friction coefficient, w the shaft velocity, w_th the angular velocity
    threshold (friction passes smoothly through zero velocity, no stick state).  With the
    signed mu the shoes swap roles in reverse and T is odd in w.  Zero and negative forces do
    not press the shoes: F is taken as max(F, 0).  T is the through variable at S (t_S = T,
    logged as ``t``); the brake turns T * w into heat (``power_dissipated``).

    The brake must not self-lock: when the friction moment reaches the normal-force moment,
    |mu| |A_F| >= A_N, the run stops with an error (the pressure of a shoe has no finite value
    there).  Internal and external shoes share these formulas.

    Choices where the reference is ambiguous: its formulas write the span angle theta_s where
    the lining's end angle belongs; the block uses the end angle theta_sb + theta_s (the span is
    the angle between the lining's beginning and end, and the allowed ranges of the two angles
    say the same); the viscous term, printed as mu_visc alone, is mu_visc * w.
    """

    library = "brakes"
    ports = (SignalIn("F", "N", "brake actuating force"),
             Rotational("S", "drum shaft"))
    parameters = (
        Param("drum_radius", 150.0, "mm", "Drum radius", rule=rules.positive()),
        Param("actuator_location_radius", 100.0, "mm", "Actuator location radius",
              rule=rules.positive()),
        Param("pin_location_radius", 125.0, "mm", "Pin location radius", rule=rules.positive()),
        Param("pin_location_angle", 15.0, "deg", "Pin location angle", rule=rules.nonnegative()),
        Param("shoe_beginning_angle", 5.0, "deg", "Shoe beginning angle"),
        Param("shoe_span_angle", 130.0, "deg", "Shoe span angle"),
        Param("viscous_friction_coefficient", 0.01, "N*m/(rad/s)",
              "Viscous friction coefficient", rule=rules.nonnegative()),
        Param("contact_friction_coefficient", 0.3, "1", "Contact friction coefficient",
              rule=rules.positive()),
        Param("angular_velocity_threshold", 0.01, "rad/s", "Angular velocity threshold",
              rule=rules.positive()),
    )

    def validate(self):
        pin = self.values["pin_location_angle"]
        begin = self.values["shoe_beginning_angle"]
        span = self.values["shoe_span_angle"]
        slack = 1e-12
        if not 0.0 <= begin <= (math.pi - pin) * (1 + slack):
            raise self.error(
                f"Shoe beginning angle must be in the range 0 <= angle <= 180 deg - pin "
                f"location angle ({math.degrees(math.pi - pin):g} deg), got "
                f"{math.degrees(begin):g} deg", "shoe_beginning_angle")
        if not 0.0 < span <= (math.pi - pin - begin) * (1 + slack):
            raise self.error(
                f"Shoe span angle must be in the range 0 < angle <= 180 deg - pin location angle "
                f"- shoe beginning angle ({math.degrees(math.pi - pin - begin):g} deg), got "
                f"{math.degrees(span):g} deg", "shoe_span_angle")

    def build(self, b):
        p = b.p
        shaft = b.port("S")
        w = b.variable("w", "rad/s")
        b.equation(w - shaft.w)
        r_d, r_p = p.drum_radius, p.pin_location_radius
        theta_1 = p.shoe_beginning_angle
        theta_2 = p.shoe_beginning_angle + p.shoe_span_angle
        sin_a = ca.sin(ca.fmin(theta_2, math.pi / 2))
        normal = r_p * r_d / sin_a * ((theta_2 - theta_1) / 2
                                      - (ca.sin(2 * theta_2) - ca.sin(2 * theta_1)) / 4)
        friction = r_d / sin_a * (r_d * (ca.cos(theta_1) - ca.cos(theta_2))
                                  + r_p / 4 * (ca.cos(2 * theta_2) - ca.cos(2 * theta_1)))
        arm = p.actuator_location_radius + r_p * ca.cos(p.pin_location_angle)
        mu = p.contact_friction_coefficient * ca.tanh(4.0 * w / p.angular_velocity_threshold)
        moment = ca.fmax(b.port("F").u, 0.0) * arm
        leading = moment / (normal - mu * friction)
        trailing = moment / (normal + mu * friction)
        lever = r_d * r_d * (ca.cos(theta_1) - ca.cos(theta_2)) / sin_a
        t = b.variable("t", "N*m")
        b.equation(t - (mu * (leading + trailing) * lever + p.viscous_friction_coefficient * w))
        b.equation(shaft.t - t)
        dissipated = b.output("power_dissipated", t * w, "W")
        b.energy(dissipated=dissipated)
        b.fail_if(ca.fabs(mu * friction) - normal,
                  "the brake self-locks: the friction moment on a shoe reaches the moment of "
                  "its normal force (|mu| * |A_F| >= A_N); reduce the contact friction "
                  "coefficient or change the geometry")
