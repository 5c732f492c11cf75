"""Differential: a driveshaft D driving two side shafts S1, S2 through a crown gear and a bevel
set; built from a Simple Gear and two Sun-Planet Bevel gears."""

import math

from drivetrain.core import Choice, Composite, Param, Rotational, rules

CONSTANT = {"friction_model": "constant_efficiency"}
RIGHT, LEFT = "to_the_right_of_the_center_line", "to_the_left_of_the_center_line"

# The common planet-to-sun ratio of the two bevel sets.  The reference builds the differential
# with sun and planet bevels of equal size (ratio 1); Sun-Planet Bevel accepts only ratios above
# one.  With the same ratio on both sides the side shafts see exactly the same kinematics and
# torques for any value (only the internal planet speed scales), so the bevels use their default.
BEVEL_RATIO = 2.0


class Differential(Composite):
    """Open differential: w_D = +/- (g_D / 2) (w_S1 + w_S2), g_D = N_C/N_D.

    Built as the reference describes it, from three blocks (inner names in brackets, so their
    variables are logged as ``<block>.gear.*``, ``<block>.bevel1.*``, ``<block>.bevel2.*``):

    * a Simple Gear [gear] between the driveshaft D (its base B) and the carrier C of the bevel
      set (its follower F), ratio g_D (``carrier_to_driveshaft_teeth_ratio``):
      w_D = g_D w_C, turning the same way when the crown wheel is to the right of the
      center-line, the opposite way when it is to the left (w_D = -g_D w_C);
    * two Sun-Planet Bevel gears [bevel1, bevel2] sharing that carrier and one planet, their
      suns being the side shafts S1 and S2, one left and one right oriented, so that
      w_S1 - w_C = -(w_S2 - w_C): the side shafts turn equally fast relative to the carrier, in
      opposite senses, and w_S1 + w_S2 = 2 w_C.

    Ideal torques (through variables: what the network applies to the gear) follow from power
    conservation: t_S1 = t_S2 = -/+ (g_D / 2) t_D (upper sign: crown to the right), the torque
    on the driveshaft split equally between the side shafts.

    Losses, mapped onto the inner blocks:

    * ``constant_efficiency``, [eta_SS, eta_D]: the carrier-driveshaft mesh passes on eta_D of
      the power through it (in either direction).  Power going from one side shaft to the other
      relative to the carrier passes both bevel meshes; each is given sqrt(eta_SS), so the
      sun-sun efficiency is eta_SS and the two side shafts are treated alike.
      Velocity thresholds [w_S, w_D]: each bevel's loss fades out near zero sun-carrier
      velocity below w_S; the crown mesh's loss near zero driveshaft velocity below w_D (the
      Simple Gear regularises on its follower, the carrier, so it gets w_D / g_D, which is the
      same condition).
    * viscous [mu_S, mu_D]: mu_S acts between each side shaft and the carrier, mu_D between the
      driveshaft and the casing.

    Energy is declared by the inner blocks (each dissipates the power entering it).
    """

    library = "gears"
    ports = (Rotational("D", "longitudinal driveshaft"), Rotational("S1", "side shaft 1"),
             Rotational("S2", "side shaft 2"))
    parameters = (
        Choice("crown_wheel_located", (RIGHT, LEFT), "Crown wheel located"),
        Param("carrier_to_driveshaft_teeth_ratio", 4.0, "1",
              "Carrier (C) to driveshaft (D) teeth ratio (NC/ND)", rule=rules.positive()),
        Choice("friction_model", ("no_meshing_losses", "constant_efficiency"), "Friction model"),
        Param("sun_sun_and_carrier_driveshaft_ordinary_efficiencies", [0.96, 0.98], "1",
              "Sun-sun and carrier-driveshaft ordinary efficiencies",
              rule=rules.in_range(0.0, 1.0, low_open=True), size=2, visible=CONSTANT),
        Param("sun_carrier_and_driveshaft_casing_velocity_thresholds", [0.01, 0.01], "rad/s",
              "Sun-carrier and driveshaft-casing velocity thresholds", rule=rules.positive(),
              size=2, visible=CONSTANT),
        Param("sun_carrier_and_driveshaft_casing_viscous_friction_coefficients", [0.0, 0.0],
              "N*m/(rad/s)", "Sun-carrier and driveshaft-casing viscous friction coefficients",
              rule=rules.nonnegative(), size=2),
    )

    def compose(self, c):
        v = self.values
        g_d = v["carrier_to_driveshaft_teeth_ratio"]
        mu_s, mu_d = v["sun_carrier_and_driveshaft_casing_viscous_friction_coefficients"]
        model = v["friction_model"]
        direction = ("in_same_direction_as_input_shaft" if v["crown_wheel_located"] == RIGHT
                     else "in_opposite_direction_to_input_shaft")
        gear = dict(follower_to_base_teeth_ratio=g_d, output_shaft_rotates=direction,
                    friction_model=model,
                    viscous_friction_coefficients_at_base_and_follower=[mu_d, 0.0])
        bevel = dict(planet_to_sun_teeth_ratio=BEVEL_RATIO, friction_model=model,
                     sun_carrier_viscous_friction_coefficient=mu_s)
        if model == "constant_efficiency":
            eta_ss, eta_d = v["sun_sun_and_carrier_driveshaft_ordinary_efficiencies"]
            w_s, w_d = v["sun_carrier_and_driveshaft_casing_velocity_thresholds"]
            gear.update(efficiency=eta_d, follower_angular_velocity_threshold=w_d / g_d)
            bevel.update(ordinary_efficiency=math.sqrt(eta_ss), sun_carrier_velocity_threshold=w_s)
        c.add("gear", "SimpleGear", **gear)
        c.add("bevel1", "SunPlanetBevel", assembly_orientation="left", **bevel)
        c.add("bevel2", "SunPlanetBevel", assembly_orientation="right", **bevel)
        c.connect("gear.F", "bevel1.C", "bevel2.C")
        c.connect("bevel1.P", "bevel2.P")
        c.expose("D", "gear.B")
        c.expose("S1", "bevel1.S")
        c.expose("S2", "bevel2.S")
