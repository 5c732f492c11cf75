"""Sun-Planet Bevel: a bevel sun wheel S and a bevel planet P held by a carrier C."""

from drivetrain.core import Choice
from drivetrain.library.gears.planetary_subcomponents.sun_planet import SunPlanet


class SunPlanetBevel(SunPlanet):
    """Bevel mesh of sun S and planet P, the planet's axle fixed in the carrier C.

    With g = N_P/N_S (``planet_to_sun_teeth_ratio``), the velocities relative to the carrier
    u_S = w_S - w_C, u_P = w_P - w_C and s = +1 for the ``left`` assembly orientation, s = -1
    for ``right``, the mesh imposes::

        u_S + s * g * u_P = 0,   i.e.   w_S = -s * g * w_P + (1 + s * g) * w_C

    the reference's key constraint with its upper sign for left and lower sign for right
    (geometry r_C = r_S + s * r_P).  The reference words the left orientation as "same
    direction"; in its own formula (which we follow) the left sun and planet turn in opposite
    senses relative to the carrier, as in Sun-Planet, and the right ones in the same sense.

    The reaction lam is the ideal mesh torque at the sun.  The ideal torques are the transpose
    of the constraint, t_S = lam, t_P = s * g * lam and t_C = -(1 + s * g) * lam: they add up to
    zero (the element is massless) and t_S w_S + t_P w_P + t_C w_C = 0 exactly.  Through
    variables are what the network applies to the gear.  The reference prints the torque
    transfer as g * tau_S + tau_P = 0; in our convention we follow power conservation
    (t_P = s * g * t_S) instead.

    ``constant_efficiency``: the shared mesh rule of ``gears/_losses.py`` with (wheel 1,
    wheel 2) = (S, P) and the carrier-relative velocities: whichever of S and P power leaves
    the mesh through gets eta (``ordinary_efficiency``) times the power that enters at the
    other one, in both flow directions (model-format.md, "Clarifications").  The flow direction
    is the sign of the power lam * u_S entering at the sun; the loss fades out near standstill
    through 1 - (1 - eta) * tanh(4 |u_S| / w_th) with w_th the sun-carrier velocity threshold.
    The carrier always takes t_C = -(t_S + t_P).

    Viscous losses: the sun-carrier coefficient mu_S adds mu_S * u_S to t_S (and its reaction
    to t_C).  The block dissipates t_S w_S + t_P w_P + t_C w_C, logged as
    ``power_dissipated``.
    """

    library = "gears/planetary_subcomponents"
    parameters = (SunPlanet.parameters[:1]
                  + (Choice("assembly_orientation", ("left", "right"), "Assembly orientation"),)
                  + SunPlanet.parameters[1:])

    def planet_sense(self, b):
        return 1.0 if b.option("assembly_orientation") == "left" else -1.0
