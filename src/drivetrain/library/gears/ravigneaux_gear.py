"""Ravigneaux Gear: carrier C, ring R, large sun SL and small sun SS; the inner and outer
planets are internal to the block."""

from drivetrain.core import Choice, Component, Param, Rotational, rules
from drivetrain.library.gears._losses import mesh_torques

CONSTANT = {"friction_model": "constant_efficiency"}
EFFICIENCIES = ("large_sun_planet_small_sun_planet_ring_planet_and_planet_planet_ordinary_"
                "efficiencies")
THRESHOLDS = ("large_sun_carrier_small_sun_carrier_large_sun_planet_carrier_and_small_sun_"
              "planet_carrier_velocity_thresholds")
VISCOUS = ("large_sun_carrier_small_sun_carrier_large_sun_planet_carrier_and_small_sun_"
           "planet_carrier_viscous_friction_coefficients")


class RavigneauxGear(Component):
    """Double planetary set: one carrier holding outer planets Po and inner planets Pi.

    g_RSL = N_R/N_SL (``ring_to_large_sun_teeth_ratio``, > 1) and g_RSS = N_R/N_SS
    (``ring_to_small_sun_teeth_ratio``, > g_RSL: the small sun is the smaller one).  The block
    is the reference's four sub-gears sharing the carrier, written out in one block: a
    sun-planet mesh (SL, Po), a sun-planet mesh (SS, Pi), a ring-planet mesh (Po, R) and a
    planet-planet mesh (Pi, Po).  The planets are internal wheels (velocities logged as
    ``w_Po`` and ``w_Pi``), not ports.

    Geometry: the reference's four radius conditions (r_Co = r_SL + r_Po, r_R = r_Co + r_Po,
    r_Ci = r_SS + r_Pi, r_Co - r_Ci = r_Po + r_Pi) fix, for ring radius 1, r_SL = 1/g_RSL,
    r_SS = 1/g_RSS, r_Po = (1 - r_SL)/2 and r_Pi = (r_SL - r_SS)/2, hence the sub-gear ratios
    g_LS = r_Po/r_SL = (g_RSL - 1)/2, g_SS = r_Pi/r_SS = (g_RSS/g_RSL - 1)/2,
    g_RP = r_R/r_Po = 2 g_RSL/(g_RSL - 1) and g_oi = r_Po/r_Pi.  (The block does not
    instantiate the SunPlanet block, which accepts planet-to-sun ratios above one only, while
    g_LS is at most one for g_RSL <= 3, e.g. 0.5 by default; the tests check that both agree
    where SunPlanet applies.)

    Kinematics, in velocities relative to the carrier (u_X = w_X - w_C)::

        u_SL + g_LS * u_Po = 0      large sun - outer planet (external)
        u_SS + g_SS * u_Pi = 0      small sun - inner planet (external)
        u_Po - g_RP * u_R  = 0      outer planet - ring (internal teeth)
        u_Pi + g_oi * u_Po = 0      inner planet - outer planet (external)

    which reduce to the reference's key constraints (g_RSS - 1) w_C = g_RSS w_R - w_SS and
    (g_RSL + 1) w_C = g_RSL w_R + w_SL: with the carrier held, the small sun turns with the ring
    (g_RSS times faster), the large sun against it (g_RSL times faster).

    Torques (through variables: what the network applies to the gear): each mesh's reaction
    gives the ideal wheel torques as the transpose of its constraint, the carrier takes the
    opposite of their sum, and each massless planet is in torque balance.  Ideally the power
    entering through the four ports adds up to zero, so with the carrier held
    t_R = -g_RSS t_SS (SL free) and t_R = g_RSL t_SL (SS free).  The reference prints both
    transfers as g t_sun + t_R = 0; that cannot hold in one sign convention for suns turning in
    opposite senses, so the signs here follow from power conservation (model-format.md,
    "Clarifications").

    Losses:

    * ``constant_efficiency``: [eta_LSP, eta_SSP, eta_RP, eta_PP] are the ordinary
      (carrier-frame) efficiencies of the large sun-planet, small sun-planet, ring-planet and
      planet-planet meshes; each mesh passes on eta times the power entering it, whichever way
      it flows (the shared rule of ``gears/_losses.py``).  The thresholds
      [w_LS, w_SS, w_LSP, w_SSP] fade the losses out near zero carrier-relative velocity of,
      respectively, the large sun, the small sun, the outer (large-sun) planet (ring-planet
      mesh) and the inner (small-sun) planet (planet-planet mesh).
    * viscous: [mu_LS, mu_SS, mu_LSP, mu_SSP] act between the carrier and, respectively, the
      large sun, the small sun, the outer planet and the inner planet.

    The gear stores nothing; it dissipates the total power entering it, logged as
    ``power_dissipated``.
    """

    library = "gears"
    ports = (Rotational("C", "carrier"), Rotational("R", "ring gear wheel"),
             Rotational("SL", "large sun gear wheel"), Rotational("SS", "small sun gear wheel"))
    parameters = (
        Param("ring_to_large_sun_teeth_ratio", 2.0, "1",
              "Ring (R) to large sun (SL) teeth ratio (NR/NSL)", rule=rules.greater_than(1)),
        Param("ring_to_small_sun_teeth_ratio", 3.0, "1",
              "Ring (R) to small sun (SS) teeth ratio (NR/NSS)", rule=rules.greater_than(1)),
        Choice("friction_model", ("no_meshing_losses", "constant_efficiency"), "Friction model"),
        Param(EFFICIENCIES, [0.96, 0.96, 0.98, 0.98], "1",
              "Large sun-planet, small sun-planet, ring-planet, and planet-planet ordinary "
              "efficiencies", rule=rules.in_range(0.0, 1.0, low_open=True), size=4,
              visible=CONSTANT),
        Param(THRESHOLDS, [0.01, 0.01, 0.01, 0.01], "rad/s",
              "Large sun-carrier, small sun-carrier, large sun planet-carrier, and small sun "
              "planet-carrier velocity thresholds", rule=rules.positive(), size=4,
              visible=CONSTANT),
        Param(VISCOUS, [0.0, 0.0, 0.0, 0.0],
              "N*m/(rad/s)",
              "Large sun-carrier, small sun-carrier, large sun planet-carrier, and small sun "
              "planet-carrier viscous friction coefficients", rule=rules.nonnegative(), size=4),
    )

    def validate(self):
        large = self.values["ring_to_large_sun_teeth_ratio"]
        small = self.values["ring_to_small_sun_teeth_ratio"]
        if not small > large:
            raise self.error(
                f"Ring (R) to small sun (SS) teeth ratio must be greater than the ring (R) to "
                f"large sun (SL) teeth ratio ({large:g}): the small sun is the smaller wheel, "
                f"got {small:g}", "ring_to_small_sun_teeth_ratio")

    def build(self, b):
        C, R, SL, SS = b.port("C"), b.port("R"), b.port("SL"), b.port("SS")
        g_rsl = b.p.ring_to_large_sun_teeth_ratio
        g_rss = b.p.ring_to_small_sun_teeth_ratio
        g_ls = (g_rsl - 1.0) / 2.0
        g_ss = (g_rss / g_rsl - 1.0) / 2.0
        g_rp = 2.0 * g_rsl / (g_rsl - 1.0)
        g_oi = (g_rsl - 1.0) * g_rss / (g_rss - g_rsl)
        w_Po = b.variable("w_Po", "rad/s")
        w_Pi = b.variable("w_Pi", "rad/s")
        u_SL, u_SS, u_R = SL.w - C.w, SS.w - C.w, R.w - C.w
        u_Po, u_Pi = w_Po - C.w, w_Pi - C.w
        meshes = (  # (reaction name, (c1, u1), (c2, u2), loss index, regularising speed)
            ("lam_lsp", (1.0, u_SL), (g_ls, u_Po), 0, u_SL),
            ("lam_ssp", (1.0, u_SS), (g_ss, u_Pi), 1, u_SS),
            ("lam_rp", (1.0, u_Po), (-g_rp, u_R), 2, u_Po),
            ("lam_pp", (1.0, u_Pi), (g_oi, u_Po), 3, u_Pi),
        )
        lossy = b.option("friction_model") == "constant_efficiency"
        if lossy:
            eta = b.parameter(EFFICIENCIES)
            threshold = b.parameter(THRESHOLDS)
        torques = []
        for name, (c1, u1), (c2, u2), k, speed in meshes:
            lam = b.constraint(name, c1 * u1 + c2 * u2, "N*m")
            if lossy:
                torques.append(mesh_torques(lam, c1, u1, c2, u2, eta[k], eta[k], speed,
                                            threshold[k]))
            else:
                torques.append((c1 * lam, c2 * lam))
        (t_SL, t_Po1), (t_SS, t_Pi1), (t_Po2, t_R), (t_Pi2, t_Po3) = torques
        mu = b.parameter(VISCOUS)
        b.equation(t_Po1 + t_Po2 + t_Po3 + mu[2] * u_Po, "outer planet torque balance")
        b.equation(t_Pi1 + t_Pi2 + mu[3] * u_Pi, "inner planet torque balance")
        b.equation(SL.t - (t_SL + mu[0] * u_SL))
        b.equation(SS.t - (t_SS + mu[1] * u_SS))
        b.equation(R.t - t_R)
        b.equation(C.t + R.t + SL.t + SS.t, "carrier reaction")
        loss = C.t * C.w + R.t * R.w + SL.t * SL.w + SS.t * SS.w
        b.output("power_dissipated", loss, "W")
        b.energy(dissipated=loss)
