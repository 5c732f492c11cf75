"""Rope Drum: a drum on shaft S with a rope wound on it without slip, rope ends A and B."""

from drivetrain.core import Choice, Component, Param, Rotational, Translational, rules
from drivetrain.library.couplings import _belt

INERTIA = {"inertia": "specify_drum_inertia_and_initial_velocity"}
WARN = "warn_if_either_rope_end_loses_tension"


class RopeDrum(Component):
    """A drum of radius R turning at w (port S); the rope ends A and B move with it, no slip:

        v_A = w * R,    v_B = -or * w * R,    t_S = (or * f_B - f_A) * R + mu * w

    with or = -1 when the ends move in the same direction and +1 when they move in opposite
    directions; f_A, f_B, t_S are the through variables (what the network applies), so the
    rope transmits power without loss and only the bearing (viscous coefficient mu) dissipates
    mu w^2.  With inertia J, J dw/dt is added to t_S and J w^2 / 2 is stored.

    Sign convention, as for the Belt Pulley: a rope end's positive direction points along the
    rope towards the drum (a positive rotation winds end A in), so the tension of an end is
    minus its through variable (``tension_a`` = -f_A, ``tension_b`` = -f_B, logged).  The
    tension warning adds the mode ``tension_lost`` (an event when either tension crosses
    zero) and a Python warning.  The option values are the reference's labels without the
    leading article, ``ends_move_in_the_same_direction`` and
    ``ends_move_in_opposite_direction`` (the reference spells them both with and without it).
    Logged: ``w``, ``tension_a``, ``tension_b``, ``power_dissipated``.
    """

    library = "couplings"
    ports = (Rotational("S", "drum shaft"), Translational("A", "rope end A"),
             Translational("B", "rope end B"))
    parameters = (
        Param("drum_radius", 0.1, "m", "Drum radius", rule=rules.positive()),
        Choice("rope_windup_type", ("ends_move_in_the_same_direction",
                                    "ends_move_in_opposite_direction"), "Rope windup type"),
        Choice("tension_warning", ("do_not_check_rope_tension", WARN), "Tension warning"),
        Param("bearing_viscous_friction_coefficient", 0.001, "N*m/(rad/s)",
              "Bearing viscous friction coefficient", rule=rules.nonnegative()),
        Choice("inertia", ("no_inertia", "specify_drum_inertia_and_initial_velocity"), "Inertia"),
        Param("drum_inertia", 0.01, "kg*m^2", "Drum inertia", rule=rules.positive(),
              visible=INERTIA),
        Param("drum_initial_velocity", 0.0, "rad/s", "Drum initial velocity", visible=INERTIA),
    )

    def build(self, b):
        p = b.p
        S, A, B = b.port("S"), b.port("A"), b.port("B")
        R = p.drum_radius
        sign = -1.0 if b.option("rope_windup_type") == "ends_move_in_the_same_direction" else 1.0
        mu = p.bearing_viscous_friction_coefficient
        if b.option("inertia") == "specify_drum_inertia_and_initial_velocity":
            w = b.state("w", "rad/s", start="drum_initial_velocity")
            J = p.drum_inertia
            inertial = J * b.der(w)
            b.energy(stored=0.5 * J * w * w)
        else:
            w = b.variable("w", "rad/s")
            inertial = 0.0
        b.equation(w - S.w)
        b.equation(A.v - w * R, "rope end A")
        b.equation(B.v + sign * w * R, "rope end B")
        b.equation(S.t - ((sign * B.f - A.f) * R + mu * w + inertial))
        loss = mu * w * w
        b.output("power_dissipated", loss, "W")
        b.energy(dissipated=loss)
        tension_a = b.output("tension_a", -A.f, "N")
        tension_b = b.output("tension_b", -B.f, "N")
        if self.values["tension_warning"] == WARN:
            _belt.add_tension_watch(b, {"A": tension_a, "B": tension_b}, "rope")

    def transition(self, state):
        if self.values["tension_warning"] != WARN:
            return None
        return _belt.tension_transition(self, state, {"A": "tension_a", "B": "tension_b"},
                                        "rope")
