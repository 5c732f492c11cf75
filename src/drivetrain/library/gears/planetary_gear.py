"""Planetary Gear: sun S, ring R and carrier C; the planet wheel is internal to the block."""

from drivetrain.core import Choice, Component, Param, Rotational, rules
from drivetrain.library.gears._planetary import sun_planet_ring

CONSTANT = {"friction_model": "constant_efficiency"}


class PlanetaryGear(Component):
    """Simple planetary set: a sun S, a ring R and the planets on the carrier C.

    g = N_R/N_S (``ring_to_sun_teeth_ratio``, > 1).  The block is the reference's pair of
    sub-gears, a sun-planet and a ring-planet mesh sharing the carrier and the planet, written
    out in one block; the planet is an internal wheel (its velocity is logged as ``w_P``), not a
    port.  With the planet filling the gap between sun and ring (r_R = r_S + 2 r_P), the
    sub-gear ratios are g_PS = N_P/N_S = (g - 1)/2 and g_RP = N_R/N_P = 2g/(g - 1).  (The
    block does not instantiate the SunPlanet block: that one accepts planet-to-sun ratios above
    one only, and g_PS is at most one for g <= 3, e.g. 0.5 at the default g = 2.  The equations
    are the same; the tests check that both agree where SunPlanet applies.)

    Kinematics, in velocities relative to the carrier (u_X = w_X - w_C)::

        u_S + g_PS * u_P = 0        sun-planet mesh: the two turn in opposite senses
        u_P - g_RP * u_R = 0        ring-planet mesh: internal teeth, same sense

    which together give the reference's key constraint (1 + g) w_C = w_S + g w_R: with the
    carrier held, the ring turns g times slower than the sun and the other way round.

    Torques (through variables: what the network applies to the gear).  Each mesh's reaction
    lam gives the ideal wheel torques as the transpose of its constraint, and the carrier takes
    the opposite of their sum, so an ideal mesh conserves power.  The massless planet is in
    torque balance.  Eliminating the planet, the ideal set gives t_R = g t_S and
    t_C = -(1 + g) t_S: the reference prints g t_S + t_R = 0 in its own sign convention; here
    the signs follow from power conservation in ours (model-format.md, "Clarifications").

    Losses, as in the sub-gear blocks:

    * ``constant_efficiency``: each mesh passes on only eta times the power that enters it in
      the carrier frame (the "ordinary" efficiency, with the carrier as reference), in either
      direction of flow, decided by the sign of the power entering at the sun (sun-planet) or
      the planet (ring-planet) -- the shared rule of ``gears/_losses.py``.  [eta_SP, eta_RP]
      belong to the sun-planet and ring-planet meshes; the thresholds [w_S, w_P] fade each
      loss out near zero sun-carrier and planet-carrier velocity respectively.
    * viscous: mu_S * u_S acts between sun and carrier, mu_P * u_P between planet and carrier.

    The gear stores nothing; it dissipates the total power entering it,
    t_S w_S + t_R w_R + t_C w_C, logged as ``power_dissipated``.
    """

    library = "gears"
    ports = (Rotational("C", "carrier"), Rotational("R", "ring gear wheel"),
             Rotational("S", "sun gear wheel"))
    parameters = (
        Param("ring_to_sun_teeth_ratio", 2.0, "1", "Ring (R) to sun (S) teeth ratio (NR/NS)",
              rule=rules.greater_than(1)),
        Choice("friction_model", ("no_meshing_losses", "constant_efficiency"), "Friction model"),
        Param("sun_planet_and_ring_planet_ordinary_efficiencies", [0.96, 0.98], "1",
              "Sun-planet and ring-planet ordinary efficiencies",
              rule=rules.in_range(0.0, 1.0, low_open=True), size=2, visible=CONSTANT),
        Param("sun_carrier_and_planet_carrier_velocity_thresholds", [0.01, 0.01], "rad/s",
              "Sun-carrier and planet-carrier velocity thresholds", rule=rules.positive(),
              size=2, visible=CONSTANT),
        Param("sun_carrier_and_planet_carrier_viscous_friction_coefficients", [0.0, 0.0],
              "N*m/(rad/s)", "Sun-carrier and planet-carrier viscous friction coefficients",
              rule=rules.nonnegative(), size=2),
    )

    def build(self, b):
        g = b.p.ring_to_sun_teeth_ratio
        g_ps = (g - 1.0) / 2.0
        g_rp = 2.0 * g / (g - 1.0)
        sun_planet_ring(b, g_ps, g_rp)
