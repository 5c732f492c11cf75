"""Compound (dual-ratio) Planetary Gear: sun S, ring R and carrier C; the stepped planet is
internal to the block."""

from drivetrain.core import Choice, Component, Param, Rotational, rules
from drivetrain.library.gears._planetary import sun_planet_ring

CONSTANT = {"friction_model": "constant_efficiency"}


class CompoundPlanetaryGear(Component):
    """Planetary set whose planet shaft carries two wheels: P1 meshes with the sun, P2 with
    the ring.

    g_RP = N_R/N_P2 (``ring_to_planet_teeth_ratio``, > 1) and g_PS = N_P1/N_S
    (``planet_to_sun_teeth_ratio``, > 0).  The block is the reference's sun-planet and
    ring-planet sub-gears sharing the carrier and the planet shaft, written out in one block;
    the planet shaft is an internal wheel (its velocity is logged as ``w_P``), not a port.  (It
    does not instantiate the SunPlanet block, which accepts planet-to-sun ratios above one only,
    while here any positive g_PS is valid, 1 by default; the tests check that both agree where
    SunPlanet applies.)

    Kinematics, in velocities relative to the carrier (u_X = w_X - w_C)::

        u_S + g_PS * u_P = 0        sun-planet mesh (S, P1): opposite senses
        u_P - g_RP * u_R = 0        ring-planet mesh (P2, R): internal teeth, same sense

    which together give the reference's key constraint
    (1 + g_RP g_PS) w_C = w_S + g_RP g_PS w_R: with the carrier held, sun and ring turn in
    opposite senses, the ring g_RP g_PS times slower.

    Torques (through variables: what the network applies to the gear): each mesh's reaction
    gives the ideal wheel torques as the transpose of its constraint; the carrier takes the
    opposite of their sum; the massless planet shaft is in torque balance.  The ideal set gives
    t_R = g_RP g_PS t_S and t_C = -(1 + g_RP g_PS) t_S, which conserves power.  The
    reference's printed torque transfers (g_RP t_P2 + t_R = 0, g_PS t_S + t_P1 = 0) use its own
    sign convention; here the signs follow from power conservation in ours (model-format.md,
    "Clarifications").

    Losses:

    * ``constant_efficiency``: [eta_SP, eta_RP] are the ordinary (carrier-frame) efficiencies
      of the sun-planet and ring-planet meshes.  Each mesh passes on eta times the power that
      enters it, whichever way it flows (the shared rule of ``gears/_losses.py``: the flow
      direction is the sign of the power entering at the sun, resp. the planet).  The
      thresholds [w_S, w_P] fade each loss out near zero sun-carrier, resp. planet-carrier,
      velocity: eta is replaced by 1 - (1 - eta) tanh(4 |u| / w_th).
    * viscous: mu_S * u_S between sun and carrier, mu_P * u_P between planet and carrier.

    The gear stores nothing; it dissipates the total power entering it,
    t_S w_S + t_R w_R + t_C w_C, logged as ``power_dissipated``.
    """

    library = "gears"
    ports = (Rotational("C", "carrier"), Rotational("R", "ring gear wheel"),
             Rotational("S", "sun gear wheel"))
    parameters = (
        Param("ring_to_planet_teeth_ratio", 2.0, "1", "Ring (R) to planet (P) teeth ratio (NR/NP)",
              rule=rules.greater_than(1)),
        Param("planet_to_sun_teeth_ratio", 1.0, "1", "Planet (P) to sun (S) teeth ratio (NP/NS)",
              rule=rules.positive()),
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
        g_rp = b.p.ring_to_planet_teeth_ratio
        g_ps = b.p.planet_to_sun_teeth_ratio
        sun_planet_ring(b, g_ps, g_rp)
