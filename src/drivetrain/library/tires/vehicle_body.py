"""Vehicle Body: a two-axle vehicle in longitudinal motion with drag, incline and load transfer."""

import casadi as ca

from drivetrain.core import Component, Param, SignalIn, SignalOut, Translational, rules

GRAVITY = 9.81      # m/s^2, as the reference's table of variables gives it
AIR_DENSITY = 1.2   # kg/m^3, as the reference's table of variables gives it


class VehicleBody(Component):
    """Two-axle vehicle of mass m moving along its longitudinal axis; the tires push it at H.

    With the velocity V_x = v_H, the force F_x = f_H the tires apply at H, the headwind speed
    V_W (signal W) and the incline beta (signal beta, uphill positive):

        m dV_x/dt = F_x - F_d - m g sin(beta)
        F_d = 1/2 C_d rho A (V_x + V_W)^2 sgn(V_x + V_W)

    and, from zero normal acceleration and zero pitch torque about the contact points, the
    normal force on each front and each rear wheel (n wheels per axle):

        NF = (-h (F_d + m g sin(beta) + m dV_x/dt) + b m g cos(beta)) / (n (a + b))
        NR = (+h (F_d + m g sin(beta) + m dV_x/dt) + a m g cos(beta)) / (n (a + b))

    so that NF + NR = m g cos(beta) / n.  V outputs V_x.  g = 9.81 m/s^2 and rho = 1.2 kg/m^3
    are the reference's constants (the air density is not a dialog parameter).

    Choices where the reference is silent or contradicts itself: the reference calls V_W the
    headwind speed but prints the relative air speed as V_x - V_W, which would make a headwind
    reduce the drag; the block takes V_W as a headwind (air speed V_x + V_W), as its name says.
    The reference states no rules for the parameters; the block asks for m > 0, n a whole
    number >= 1, a, b, h, A, C_d >= 0 and a + b > 0.

    Energy: stored kinetic energy m V_x^2 / 2; the drag dissipates F_d (V_x + V_W) >= 0 (the
    power the vehicle loses to the air, relative to the moving air) while the wind supplies
    F_d V_W, and gravity supplies -m g sin(beta) V_x.  Logged: v, drag_force, power_dissipated.
    """

    library = "tires"
    ports = (Translational("H", "horizontal motion"), SignalIn("W", "m/s", "headwind speed"),
             SignalIn("beta", "rad", "incline angle"),
             SignalOut("V", "m/s", "longitudinal velocity"),
             SignalOut("NF", "N", "normal force on each front wheel"),
             SignalOut("NR", "N", "normal force on each rear wheel"))
    parameters = (
        Param("mass", 1200.0, "kg", "Mass", rule=rules.positive()),
        Param("number_of_wheels_per_axle", 2.0, "1", "Number of wheels per axle",
              rule=rules.at_least(1)),
        Param("horizontal_distance_from_cg_to_front_axle", 1.4, "m",
              "Horizontal distance from CG to front axle", rule=rules.nonnegative()),
        Param("horizontal_distance_from_cg_to_rear_axle", 1.6, "m",
              "Horizontal distance from CG to rear axle", rule=rules.nonnegative()),
        Param("cg_height_above_ground", 0.5, "m", "CG height above ground",
              rule=rules.nonnegative()),
        Param("frontal_area", 3.0, "m^2", "Frontal area", rule=rules.nonnegative()),
        Param("drag_coefficient", 0.4, "1", "Drag coefficient", rule=rules.nonnegative()),
        Param("initial_velocity", 0.0, "m/s", "Initial velocity"),
    )

    def validate(self):
        n = self.values["number_of_wheels_per_axle"]
        if n != int(n):
            raise self.error(f"must be a whole number of wheels (1, 2, ...), got {n:g}",
                             "number_of_wheels_per_axle")
        a = self.values["horizontal_distance_from_cg_to_front_axle"]
        b = self.values["horizontal_distance_from_cg_to_rear_axle"]
        if not a + b > 0:
            raise self.error(
                f"the wheelbase (front {a:g} m + rear {b:g} m distance) must be greater than "
                "zero", "horizontal_distance_from_cg_to_rear_axle")

    def build(self, b):
        p = b.p
        hub = b.port("H")
        m, n = p.mass, p.number_of_wheels_per_axle
        front = p.horizontal_distance_from_cg_to_front_axle
        rear = p.horizontal_distance_from_cg_to_rear_axle
        h = p.cg_height_above_ground
        wind, incline = b.port("W").u, b.port("beta").u
        v = b.state("v", "m/s", start="initial_velocity")
        b.equation(v - hub.v)
        air = v + wind
        drag = b.variable("drag_force", "N")
        b.equation(drag - 0.5 * p.drag_coefficient * AIR_DENSITY * p.frontal_area * air
                   * ca.fabs(air))
        weight = m * GRAVITY
        b.equation(m * b.der(v) - (hub.f - drag - weight * ca.sin(incline)))
        pitch = h * (drag + weight * ca.sin(incline) + m * b.der(v))
        normal = weight * ca.cos(incline)
        b.equation(b.port("NF").u - (-pitch + rear * normal) / (n * (front + rear)))
        b.equation(b.port("NR").u - (pitch + front * normal) / (n * (front + rear)))
        b.equation(b.port("V").u - v)
        b.output("power_dissipated", drag * air, "W")
        b.energy(stored=0.5 * m * v * v, dissipated=drag * air,
                 supplied=drag * wind - weight * ca.sin(incline) * v)
