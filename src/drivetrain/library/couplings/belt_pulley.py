"""Belt Pulley: a pulley on shaft S with a flat band or V-belt wrapped around it, belt ends A
and B, friction between belt and pulley by the capstan law."""

import casadi as ca

from drivetrain.core import Choice, Component, Param, Rotational, Translational, rules
from drivetrain.library.couplings import _belt

INERTIA = {"inertia": "specify_inertia_and_initial_velocity"}


class BeltPulley(Component):
    """A pulley of radius R on shaft S with a belt wrapped over the angle theta; the belt ends
    are the translational ports A and B.

    Sign convention: the positive direction of each belt end points along its branch towards
    the pulley (both branches hanging from the pulley: up), so the tension of an end is minus
    its through variable, F_A = -f_A and F_B = -f_B.  A positive rotation of S draws in end B
    and pays out end A.  The belt does not stretch along the pulley, v_A + v_B = 0, and slips
    on the pulley with the relative velocity v_rel = v_A + w_S * R (the periphery minus the
    belt, towards B).  Friction follows the capstan law with the centrifugal tension
    F_C = rho * v_B^2 and the regularised coefficient mu = -f * tanh(4 v_rel / v_thr):

        F_A - F_C = (F_B - F_C) * exp(mu * theta)

    (f the contact friction coefficient, or f / sin(phi/2) for a V-belt with sheave angle phi;
    rho the mass per unit length of one belt times the number of belts, rounded to the nearest
    integer).  With v_rel > 0 the pulley pulls belt in from B, the tight side.  The shaft
    torque is t_S = (F_B - F_A) * R + b * w_S (+ J * dw_S/dt with inertia), b the bearing
    viscous friction coefficient.  The reference prints T_S = (F_B - F_A) R - b w: its tension
    term is the one above, but a bearing term -b w in the shaft's through variable would feed
    energy into the network, so the bearing enters as a loss, +b w (as in the Rope Drum's
    printed equation).  The mean effective tension sqrt((F_A - F_C)(F_B - F_C)) is the unknown
    that the network at the belt ends determines.

    Energy: the friction dissipates (F_B - F_A) * v_rel (not negative while both ends are
    tighter than F_C, the model's range of validity), the bearing b * w^2; an inertia stores
    J w^2 / 2.  Logged: ``v_rel``, ``tension_a``, ``tension_b``, ``centrifugal_force``,
    ``power_dissipated`` (and ``w`` with inertia).  Belt maximum tension (per belt, each belt
    carrying 1/N of the tension) stops the run with an error when either end meets it.  The
    tension warning adds the mode ``tension_lost`` (an event when an end's tension crosses
    zero) and a Python warning.  The sheave angle must lie in (0, 180) deg (the reference prints no
    rule; other values make no groove).
    """

    library = "couplings"
    ports = (Rotational("S", "pulley shaft"), Translational("A", "belt end A"),
             Translational("B", "belt end B"))
    parameters = (
        *_belt.belt_type_parameters(),
        *_belt.maximum_tension_parameters(),
        Choice("tension_warning", ("do_not_check_belt_tension",
                                   "warn_if_either_belt_end_loses_tension"), "Tension warning"),
        Param("pulley_radius", 0.15, "m", "Pulley radius", rule=rules.positive()),
        Param("bearing_viscous_friction_coefficient", 0.001, "N*m/(rad/s)",
              "Bearing viscous friction coefficient", rule=rules.nonnegative()),
        Choice("inertia", ("no_inertia", "specify_inertia_and_initial_velocity"), "Inertia"),
        Param("pulley_inertia", 0.01, "kg*m^2", "Pulley inertia", rule=rules.positive(),
              visible=INERTIA),
        Param("pulley_initial_velocity", 0.0, "rad/s", "Pulley initial velocity",
              visible=INERTIA),
        Param("contact_friction_coefficient", 0.5, "1", "Contact friction coefficient",
              rule=rules.positive()),
        Param("wrap_angle", 180.0, "deg", "Wrap angle", rule=rules.positive()),
        Param("friction_velocity_threshold", 0.001, "m/s", "Friction velocity threshold",
              rule=rules.positive()),
    )

    def validate(self):
        _belt.validate_belt_type(self)

    def derived_parameters(self):
        return {"belts": float(_belt.belt_count(self.values))}

    def build(self, b):
        p = b.p
        S, A, B = b.port("S"), b.port("A"), b.port("B")
        belts = b.derived("belts")
        R = p.pulley_radius
        b.equation(A.v + B.v, "inextensible belt")
        v_rel = b.variable("v_rel", "m/s")
        b.equation(v_rel - (A.v + S.w * R))
        # the mean effective tension: the unknown the ends' network fixes
        mean = b.variable("effective_tension", "N", log=False)
        centrifugal = b.output("centrifugal_force",
                               belts * p.belt_mass_per_unit_length * B.v * B.v, "N")
        mu = _belt.friction_law(_belt.friction_coefficient(b), v_rel,
                                p.friction_velocity_threshold)
        half = mu * p.wrap_angle / 2
        tension_a = b.output("tension_a", centrifugal + mean * ca.exp(half), "N")
        tension_b = b.output("tension_b", centrifugal + mean * ca.exp(-half), "N")
        b.equation(A.f + tension_a)
        b.equation(B.f + tension_b)
        bearing = p.bearing_viscous_friction_coefficient
        belt_torque = (tension_b - tension_a) * R
        if b.option("inertia") == "specify_inertia_and_initial_velocity":
            w = b.state("w", "rad/s", start="pulley_initial_velocity")
            b.equation(w - S.w)
            J = p.pulley_inertia
            b.equation(J * b.der(w) - (S.t - belt_torque - bearing * w))
            b.energy(stored=0.5 * J * w * w)
        else:
            b.equation(S.t - (belt_torque + bearing * S.w))
        loss = (tension_b - tension_a) * v_rel + bearing * S.w * S.w
        b.output("power_dissipated", loss, "W")
        b.energy(dissipated=loss)
        if b.option("maximum_tension") == "specify_maximum_tension":
            limit = belts * p.belt_maximum_tension
            b.fail_if(tension_a - limit, "belt tension at end A reached the belt maximum tension")
            b.fail_if(tension_b - limit, "belt tension at end B reached the belt maximum tension")
        if self._watch():
            _belt.add_tension_watch(b, {"A": tension_a, "B": tension_b}, "belt")

    def _watch(self):
        return self.values["tension_warning"] == "warn_if_either_belt_end_loses_tension"

    def transition(self, state):
        if not self._watch():
            return None
        return _belt.tension_transition(self, state, {"A": "tension_a", "B": "tension_b"},
                                        "belt")
