"""The equations a Planetary Gear and a Compound Planetary Gear share (not a block itself)."""

from drivetrain.library.gears._losses import mesh_torques


def sun_planet_ring(b, g_ps, g_rp):
    """Carrier C, ring R and sun S on one planet (velocity w_P) that meshes with the sun
    (planet to sun ratio g_ps: u_S + g_ps u_P = 0) and the ring (ring to planet ratio g_rp:
    u_P = g_rp u_R), all relative to the carrier (u_X = w_X - w_C).  Each mesh passes its
    reaction lambda, with the ordinary efficiency of its mesh in the direction of power flow
    unless there are no meshing losses; viscous friction at the sun-carrier and planet-carrier
    bearings; the carrier takes the reaction of both.  Dissipated: the power into the three
    ports."""
    C, R, S = b.port("C"), b.port("R"), b.port("S")
    w_P = b.variable("w_P", "rad/s")
    u_S, u_P, u_R = S.w - C.w, w_P - C.w, R.w - C.w
    lam_sp = b.constraint("lam_sp", u_S + g_ps * u_P, "N*m")
    lam_rp = b.constraint("lam_rp", u_P - g_rp * u_R, "N*m")
    if b.option("friction_model") == "no_meshing_losses":
        t_S, t_P1 = lam_sp, g_ps * lam_sp
        t_P2, t_R = lam_rp, -g_rp * lam_rp
    else:
        eta = b.p.sun_planet_and_ring_planet_ordinary_efficiencies
        threshold = b.p.sun_carrier_and_planet_carrier_velocity_thresholds
        t_S, t_P1 = mesh_torques(lam_sp, 1.0, u_S, g_ps, u_P, eta[0], eta[0], u_S,
                                 threshold[0])
        t_P2, t_R = mesh_torques(lam_rp, 1.0, u_P, -g_rp, u_R, eta[1], eta[1], u_P,
                                 threshold[1])
    mu = b.p.sun_carrier_and_planet_carrier_viscous_friction_coefficients
    b.equation(t_P1 + t_P2 + mu[1] * u_P, "planet torque balance")
    b.equation(S.t - (t_S + mu[0] * u_S))
    b.equation(R.t - t_R)
    b.equation(C.t + S.t + R.t, "carrier reaction")
    loss = C.t * C.w + R.t * R.w + S.t * S.w
    b.output("power_dissipated", loss, "W")
    b.energy(dissipated=loss)
