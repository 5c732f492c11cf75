"""Belt Drive: two pulleys A and B joined by a compliant flat band or V-belt (open or crossed),
friction on each pulley by the capstan law."""

import math

import casadi as ca

from drivetrain.core import Choice, Component, Param, Rotational, rules
from drivetrain.library.couplings import _belt

INERTIA_A = {"pulley_a_inertia_type": "specify_inertia_and_initial_velocity"}
INERTIA_B = {"pulley_b_inertia_type": "specify_inertia_and_initial_velocity"}
SEPARATION = {"wrap_calculations": "specify_pulley_center_separation"}
ANGLES = {"wrap_calculations": "specify_wrap_angles"}
INERTIA_OPTIONS = ("no_inertia", "specify_inertia_and_initial_velocity")


def _pulley(tab, radius, bearing, inertia, visible):
    """The parameters of one pulley tab; the names carry the tab (the naming rule for
    labels that two tabs share), the descriptions the tab and the dialog label."""
    label = f"Pulley {tab.upper()}:"
    return (
        Param(f"pulley_{tab}_radius", radius, "m", f"{label} pulley radius",
              rule=rules.positive()),
        Param(f"pulley_{tab}_bearing_viscous_friction_coefficient", bearing, "N*m/(rad/s)",
              f"{label} bearing viscous friction coefficient", rule=rules.nonnegative()),
        Choice(f"pulley_{tab}_inertia_type", INERTIA_OPTIONS, f"{label} inertia"),
        Param(f"pulley_{tab}_inertia", inertia, "kg*m^2", f"{label} pulley inertia",
              rule=rules.positive(), visible=visible),
        Param(f"pulley_{tab}_initial_velocity", 0.0, "rad/s", f"{label} pulley initial velocity",
              visible=visible),
    )


class BeltDrive(Component):
    """Pulleys A and B (ports A, B) joined by an endless belt with longitudinal compliance.

    Belt: the loop direction is the one in which a positive rotation of A moves its rim.
    Branch 1 is the one onto which A pays belt out when its rim moves that way (the slack side
    when A drives forward), branch 2 the one A draws belt in from.  s = +1 for an open belt
    (B's rim moves with the loop when B turns positively, so both pulleys turn the same way)
    and s = -1 for a crossed belt.  The belt slides on A with v_A = w_A R_A - u_A and on B with
    v_B = s w_B R_B - u_B (rim minus belt along the loop; u the belt speed on each pulley, not
    stretching there).  Each branch is a spring k and damper c of the belt (longitudinal
    stiffness and damping), pre-tensioned to T0.  A draws belt out of branch 2 at u_A and B
    feeds it at u_B, so branch 2 stretches at dx/dt = u_A - u_B while branch 1 receives as much
    belt and relaxes by x; with the stretch x of branch 2 (state, 0 at the start) the tensions
    per belt are

        T1 = T0 - k x - c dx/dt,   T2 = T0 + k x + c dx/dt      (T1 + T2 = 2 T0 always)

    and for N belts (V-belt, number rounded) the drive's tensions are N T1, N T2.  Friction on
    each pulley follows the Belt Pulley law (see _belt.py) with the centrifugal tension
    F_C = N rho u^2 of the belt speed on that pulley and mu = -f tanh(4 v / v_thr) (f for a
    flat band, f / sin(phi/2) for a V-belt):

        A:  N T1 - F_C,A = (N T2 - F_C,A) exp(mu_A theta_A)   (A draws from branch 2)
        B:  N T2 - F_C,B = (N T1 - F_C,B) exp(mu_B theta_B)   (B draws from branch 1)

    Torques (through variables, what the network applies): t_A = N (T2 - T1) R_A + b_A w_A
    and t_B = s N (T1 - T2) R_B + b_B w_B, each plus J dw/dt when the pulley has inertia.

    Wrap angles from the geometry: the reference prints theta = pi -/+ 2 asin((R_A + R_B)/C)
    for the open belt, but its own defaults (145 deg and 215 deg for R_A = 0.15 m,
    R_B = 0.3 m, C = 0.5 m) and its statement that the larger pulley gets the larger wrap
    belong to the usual open-belt formula, which is used: theta_A = pi - 2 asin((R_B - R_A)/C),
    theta_B = pi + 2 asin((R_B - R_A)/C); crossed: theta_A = theta_B = pi + 2 asin((R_A +
    R_B)/C).  The pulleys may not overlap: C must exceed R_A + R_B.

    The reference assembles the drive from two Belt Pulleys with a spring and a damper for the
    belt's compliance; here it is one set of equations with the same capstan law.  Both
    branches are compliant: with inextensible wraps, one rigid branch would tie the two wraps
    together and leave the other branch nothing to stretch.

    Choices where the reference is silent: the pre-tension is the tension of each belt at rest and
    must not be negative (a belt carries no compression; the reference's remark that a negative
    value tightens the other branch of A belongs to a model with one compliant branch);
    stiffness, damping (needed to fix the slip velocities when both pulleys slide) and the
    wrap angles must be greater than zero; the sheave angle lies in (0, 180) deg; the belt
    starts at its pre-tension (x = 0).  Belt maximum tension applies per belt to both
    branches and stops the run with an error when met.

    Energy: stored k x^2 per belt (both branches) and J w^2 / 2 per pulley inertia;
    dissipated: 2 N c (dx/dt)^2 in the belt (both branches), the sliding on each pulley (the
    tension difference times the sliding speed) and the bearings, the total logged as
    ``power_dissipated``.
    Logged: ``x``, ``tension_1``, ``tension_2`` (per belt), ``slip_a``, ``slip_b`` (m/s),
    ``wrap_angle_a``, ``wrap_angle_b`` (and ``w_a``, ``w_b`` for pulleys with inertia).

    The consistent initial state is sought from no sliding (slip guesses 0): start the pulleys
    at speeds the belt allows (at rest, or in the ratio of the radii).  A velocity step that
    forces sliding at t = 0 may not initialise (a ramp does); the equations also admit a
    spurious state in which the belt runs so fast that rho u^2 equals its tension (no grip).
    """

    library = "couplings"
    ports = (Rotational("A", "shaft of pulley A"), Rotational("B", "shaft of pulley B"))
    parameters = (
        Choice("drive_type", ("open_belt", "crossed_belt"), "Drive type"),
        *_belt.belt_type_parameters(),
        Param("longitudinal_stiffness", 1e4, "N/m", "Longitudinal stiffness",
              rule=rules.positive()),
        Param("longitudinal_damping", 1000.0, "N/(m/s)", "Longitudinal damping",
              rule=rules.positive()),
        Param("pre_tension", 100.0, "N", "Pre-tension", rule=rules.nonnegative()),
        *_belt.maximum_tension_parameters(),
        *_pulley("a", 0.15, 0.0, 0.01, INERTIA_A),
        *_pulley("b", 0.3, 0.001, 0.03, INERTIA_B),
        Param("contact_friction_coefficient", 0.5, "1", "Contact friction coefficient",
              rule=rules.positive()),
        Choice("wrap_calculations", ("specify_pulley_center_separation", "specify_wrap_angles"),
               "Wrap calculations"),
        Param("pulley_center_separation", 0.5, "m", "Pulley center separation",
              rule=rules.positive(), visible=SEPARATION),
        Param("pulley_a_wrap_angle", 145.0, "deg", "Pulley A wrap angle", rule=rules.positive(),
              visible=ANGLES),
        Param("pulley_b_wrap_angle", 215.0, "deg", "Pulley B wrap angle", rule=rules.positive(),
              visible=ANGLES),
        Param("friction_velocity_threshold", 0.001, "m/s", "Friction velocity threshold",
              rule=rules.positive()),
    )

    def validate(self):
        _belt.validate_belt_type(self)
        values = self.values
        if values["wrap_calculations"] == "specify_pulley_center_separation":
            total = values["pulley_a_radius"] + values["pulley_b_radius"]
            separation = values["pulley_center_separation"]
            if not separation > total:
                raise self.error(
                    f"Pulley center separation must be greater than the sum of the pulley radii "
                    f"({total:g} m) so that the pulleys do not overlap, got {separation:g} m",
                    "pulley_center_separation")

    def derived_parameters(self):
        return {"belts": float(_belt.belt_count(self.values))}

    def wrap_angles(self, b):
        """(theta_A, theta_B) as expressions of the parameters."""
        p = b.p
        if b.option("wrap_calculations") == "specify_wrap_angles":
            return p.pulley_a_wrap_angle, p.pulley_b_wrap_angle
        R_A, R_B, C = p.pulley_a_radius, p.pulley_b_radius, p.pulley_center_separation
        if b.option("drive_type") == "open_belt":
            extra = 2 * ca.asin((R_B - R_A) / C)
            return math.pi - extra, math.pi + extra
        crossed = math.pi + 2 * ca.asin((R_A + R_B) / C)
        return crossed, crossed

    def build(self, b):
        p = b.p
        A, B = b.port("A"), b.port("B")
        s = 1.0 if b.option("drive_type") == "open_belt" else -1.0
        N = b.derived("belts")
        R_A, R_B = p.pulley_a_radius, p.pulley_b_radius
        theta_A, theta_B = self.wrap_angles(b)
        b.output("wrap_angle_a", theta_A, "rad")
        b.output("wrap_angle_b", theta_B, "rad")
        f = _belt.friction_coefficient(b)
        threshold = p.friction_velocity_threshold
        k, c, T0 = p.longitudinal_stiffness, p.longitudinal_damping, p.pre_tension

        slip_a = b.variable("slip_a", "m/s")
        slip_b = b.variable("slip_b", "m/s")
        u_A = A.w * R_A - slip_a
        u_B = s * B.w * R_B - slip_b
        x = b.state("x", "m", start=0.0, must=True)
        rate = u_A - u_B
        b.equation(b.der(x) - rate)
        spring = k * x + c * rate
        T1 = b.output("tension_1", T0 - spring, "N")
        T2 = b.output("tension_2", T0 + spring, "N")
        rho = N * p.belt_mass_per_unit_length
        mu_A = _belt.friction_law(f, slip_a, threshold)
        mu_B = _belt.friction_law(f, slip_b, threshold)
        b.equation(_belt.capstan_residual(N * T1, N * T2, rho * u_A * u_A, mu_A, theta_A),
                   "capstan on pulley A")
        b.equation(_belt.capstan_residual(N * T2, N * T1, rho * u_B * u_B, mu_B, theta_B),
                   "capstan on pulley B")

        belt_a = N * (T2 - T1) * R_A          # what the belt takes from shaft A
        belt_b = s * N * (T1 - T2) * R_B
        stored = N * k * x * x
        bearings = 0.0
        for port, tab, belt in ((A, "a", belt_a), (B, "b", belt_b)):
            bearing = b.parameter(f"pulley_{tab}_bearing_viscous_friction_coefficient")
            if b.option(f"pulley_{tab}_inertia_type") == "specify_inertia_and_initial_velocity":
                w = b.state(f"w_{tab}", "rad/s", start=f"pulley_{tab}_initial_velocity")
                b.equation(w - port.w)
                J = b.parameter(f"pulley_{tab}_inertia")
                b.equation(J * b.der(w) - (port.t - belt - bearing * w))
                stored = stored + 0.5 * J * w * w
            else:
                b.equation(port.t - (belt + bearing * port.w))
            bearings = bearings + bearing * port.w * port.w
        # sliding on A: the belt is pulled from branch 2 against branch 1 while the rim runs
        # ahead by slip_a; on B from branch 1 against branch 2
        sliding = N * (T2 - T1) * slip_a + N * (T1 - T2) * slip_b
        loss = sliding + 2 * N * c * rate * rate + bearings
        b.output("power_dissipated", loss, "W")
        b.energy(stored=stored, dissipated=loss)
        if b.option("maximum_tension") == "specify_maximum_tension":
            limit = p.belt_maximum_tension
            b.fail_if(T1 - limit, "belt tension in branch 1 reached the belt maximum tension")
            b.fail_if(T2 - limit, "belt tension in branch 2 reached the belt maximum tension")
