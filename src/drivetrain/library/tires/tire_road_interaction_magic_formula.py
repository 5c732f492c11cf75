"""Tire-Road Interaction (Magic Formula): the longitudinal contact force between a tire tread
and the road, from the slip and the vertical load."""

from drivetrain.core import Component, SignalIn, SignalOut, Translational
from drivetrain.library.tires._magic_formula import (
    longitudinal_force, magic_formula_parameters, slip, velocity_threshold_parameter, vertical_load)


class TireRoadInteractionMagicFormula(Component):
    """Longitudinal road force on a tire tread T, passed on to the wheel hub H.

    Slip velocity V_sx = v_T - v_H (tread minus hub), hub velocity V_x = v_H, slip

        kappa = V_sx / |V_x|                          for |V_x| > V_th
        kappa = 2 V_sx / (V_th + V_x^2 / V_th)        for |V_x| <= V_th (finite at rest)

    reported at S (a fraction).  Force F_x = f(kappa, F_z) with F_z = max(N, 0) (positive
    downward; no force when the tire is off the ground):

    * constant coefficients [B C D E]: F_x = F_z D sin(C atan(B k - E (B k - atan(B k))));
    * peak force and slip: the same curve with the dry-tarmac shape C = 1.9, E = 0.97,
      D = F_x0 / F_z0 and B = x_p / kappa_0, x_p ~ 1.8152 being the B kappa at which that
      shape peaks, so that under the rated load F_z0 the force peaks at F_x0 at kappa_0;
    * load-dependent coefficients (Pacejka): F_x = D_x sin(C_x atan(B_x k_x - E_x (B_x k_x -
      atan(B_x k_x)))) + S_Vx with k_x = kappa + S_Hx, C_x = p_Cx1, D_x = (p_Dx1 + p_Dx2 df)
      F_z, E_x = (p_Ex1 + p_Ex2 df + p_Ex3 df^2)(1 - p_Ex4 sgn k_x), K = F_z (p_Kx1 +
      p_Kx2 df) exp(p_Kx3 df), B_x = K / (C_x D_x + eps), S_Hx = p_Hx1 + p_Hx2 df, S_Vx =
      F_z (p_Vx1 + p_Vx2 df), eps = 1e-6 N.  The load increment is df = (F_z - F_z0) / F_z0
      (Pacejka's normalised load; the reference prints a division by F_z, which would leave a
      force D_x = -p_Dx2 F_z0 at zero load, contradicting the reference's own statement that the
      force vanishes then).

    The road holds the tread back with F_x and the block pushes the hub forward with it:
    f_T = F_x, f_H = -F_x (what the network applies to the block), so the block dissipates
    F_x V_sx, logged as ``power_dissipated``.  Logged: ``slip_velocity`` (V_sx), ``f`` (F_x),
    ``normal_force`` (F_z) and the slip ``S``.  The dialog's coefficient-vector labels end in
    their symbol lists (", [p_Dx1 p_Dx2]"); the parameter names drop them, as they drop
    parenthesised symbols.
    The reference prints no rules except for the velocity threshold; loads, peak force and peak
    slip must be positive here too.
    """

    library = "tires"
    ports = (Translational("T", "tire tread"), Translational("H", "wheel hub"),
             SignalIn("N", "N", "vertical load, positive downward"),
             SignalOut("S", "1", "tire slip"))
    parameters = magic_formula_parameters() + (velocity_threshold_parameter(),)

    def build(self, b):
        T, H, N, S = b.port("T"), b.port("H"), b.port("N").u, b.port("S").u
        v_sx = b.variable("slip_velocity", "m/s")
        b.equation(v_sx - (T.v - H.v))
        b.equation(S - slip(v_sx, H.v, b.p.velocity_threshold))
        f_x = b.variable("f", "N")
        b.equation(f_x - longitudinal_force(b, S, vertical_load(b, N)))
        b.equation(T.f - f_x)
        b.equation(H.f + f_x)
        loss = f_x * v_sx
        b.output("power_dissipated", loss, "W")
        b.energy(dissipated=loss)
