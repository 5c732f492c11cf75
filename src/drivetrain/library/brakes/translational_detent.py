"""Translational Detent: double-sided, spring-loaded ball-and-notch detent between a slider and
its case."""

import math

import casadi as ca

from drivetrain.core import Choice, Param, TwoPortTranslational, rules
from drivetrain.library.brakes._detent import (
    bump_force, bump_potential, kinetic_friction, table_derived, table_force,
    table_potential, validate_table)

PEAK = {"parameterization": "by_peak_force_and_notch_width"}
TABLE = {"parameterization": "by_lookup_table"}
GEOMETRY = {"parameterization": "by_geometry"}
TINY_AREA = 1e-30  # m^2: floor under a square root of the corner-contact branch
EDGE_MARGIN = 1e-6  # events this fraction of the detent's width outside its edges


class TranslationalDetent(TwoPortTranslational):
    """Detent force between the slider R and the case C, with viscous and kinetic friction.

    x = x_R - x_C + ``initial_relative_position`` (dx/dt = v = v_R - v_C); the force f is the
    through variable at R (f_R = f, f_C = -f), positive for x > 0 inside the notch, so it pulls
    the slider back to the notch centre as a spring would:

        f = F_d(x) + c_v * v + F_k * tanh(4 v / v_th)

    with c_v the viscous friction coefficient and v_th the friction velocity threshold (the
    kinetic friction is regularised, no stick state; tanh(4) = 0.9993).  The detent force F_d:

    * ``by_peak_force_and_notch_width``: the bump F_d = F_peak * g(2x/w) of ``_detent``: zero
      outside the notch |x| < w/2, force and slope continuous, peaks +-F_peak at x = +-w/4.
      F_k = ratio * F_peak.
    * ``by_lookup_table``: the table of force against x (linear, PCHIP or not-a-knot spline),
      extrapolated linearly from the last 2 points or held at the last point.
      F_k = ratio * max |force vector|.
    * ``by_geometry``: a ball of radius r pressed up by a spring (preload F_0, stiffness k)
      into a conical notch of depth b and half angle alpha in the slider; a0 = b tan(alpha)
      is the notch's half opening.  With u = |x|, the ball centre sits at the height y(u):
      on the notch face (region 3) for u <= x1 = a0 - r cos(alpha), y = y0 - u cot(alpha); on
      the notch corner (region 2) for x1 < u < a0, y = -sqrt(r^2 - (a0 - u)^2); on the flat
      (region 1) for u >= a0, y = -r.  The spring is compressed by c = y0 - y(u) beyond its
      preload (y0 = y(0): the preload is the force with the ball seated), so its force is
      N = F_0 + k c and the energy it holds U = F_0 c + k c^2 / 2.  The shear force is
      F_d = dU/dx = N * dc/du * du/dx: N cot(alpha) on the face, N (a0 - u) / (-y) on the
      corner (the contact angle turning to vertical), 0 outside.  A notch too small for the
      ball to reach its faces (x1 <= 0) has only the corner region.  Region 4, the reversal at
      the centre, replaces |x| by u = x^2/w_r + w_r/4 for |x| < w_r/2 (w_r the shear reversal
      region), so the force turns from one face's to the other's linearly across w_r.  The
      kinetic friction depends on the detent's normal force: F_k = ratio * N.

    The edges of the notch (the table's first and last breakpoints) are events, so that the
    variable-step solver stops where the detent begins and cannot step over it.

    Stored energy: the potential of F_d, zero at x = 0 (for the table the exact integral of the
    interpolant and of its extrapolation); dissipated power (c_v v + F_k tanh(4 v/v_th)) * v,
    logged as ``power_dissipated``.

    Choices where the reference is silent: the bump polynomial above (the reference states
    only its properties); the tanh(4 v/v_th) regularisation (as the reference's brakes);
    ``initial_relative_position`` is used in every parameterisation (its dialog lists it with
    the geometry); the normal force of the geometric friction is the spring force N; ball
    diameter, notch width and peak force must be greater than zero (not printed).
    """

    library = "brakes"
    with_displacement = True
    displacement_start = "initial_relative_position"
    parameters = (
        Choice("parameterization", ("by_peak_force_and_notch_width", "by_lookup_table",
                                    "by_geometry"), "Parameterization"),
        Param("peak_force", 10.0, "N", "Peak force", rule=rules.positive(), visible=PEAK),
        Param("notch_width", 30.0, "mm", "Notch width", rule=rules.positive(), visible=PEAK),
        Param("force_vector", (0.0, 0.0, -8.365, -5.87, 5.87, 8.365, 0.0, 0.0), "N",
              "Force vector", size="any", min_size=2, visible=TABLE),
        Param("relative_displacement_vector", (-15.0, -12.3, -7.6, -1.1, 1.1, 7.6, 12.3, 15.0),
              "mm", "Relative displacement vector", size="any", min_size=2, increasing=True,
              visible=TABLE),
        Choice("interpolation_method", ("linear", "cubic", "spline"), "Interpolation method",
               visible=TABLE),
        Choice("extrapolation_method", ("from_last_2_points", "from_last_point"),
               "Extrapolation method", visible=TABLE),
        Param("ball_diameter", 12.0, "mm", "Ball diameter", rule=rules.positive(),
              visible=GEOMETRY),
        Param("notch_angle", 120.0, "deg", "Notch angle", visible=GEOMETRY),
        Param("notch_depth", 4.5, "mm", "Notch depth", rule=rules.positive(), visible=GEOMETRY),
        Param("preload_force", 15.0, "N", "Preload force", rule=rules.nonnegative(),
              visible=GEOMETRY),
        Param("spring_stiffness", 3000.0, "N/m", "Spring stiffness", rule=rules.positive(),
              visible=GEOMETRY),
        Param("shear_reversal_region", 0.1, "mm", "Shear reversal region",
              rule=rules.positive(), visible=GEOMETRY),
        Param("initial_relative_position", 0.0, "mm", "Initial relative position"),
        Param("viscous_friction_coefficient", 0.1, "N/(m/s)", "Viscous friction coefficient",
              rule=rules.nonnegative()),
        Param("friction_to_peak_force_ratio", 0.01, "1", "Friction to peak force ratio",
              rule=rules.nonnegative()),
        Param("friction_velocity_threshold", 0.05, "m/s", "Friction velocity threshold",
              rule=rules.positive()),
    )

    def validate(self):
        option = self.values["parameterization"]
        if option == "by_geometry":
            angle = self.values["notch_angle"]
            if not 0.0 < angle <= math.radians(179.0) * (1.0 + 1e-12):
                raise self.error(
                    f"Notch angle must be greater than 0 and less than or equal to 179 deg, "
                    f"got {math.degrees(angle):g} deg", "notch_angle")
        elif option == "by_lookup_table":
            validate_table(self, "relative_displacement_vector", "force_vector", "force vector")

    def derived_parameters(self):
        if self.values["parameterization"] != "by_lookup_table":
            return {}
        return table_derived(self.values["relative_displacement_vector"],
                             self.values["force_vector"], self.values["interpolation_method"],
                             self.values["extrapolation_method"], "f_")

    def relation(self, b, v, f, x):
        p = b.p
        option = b.option("parameterization")
        if option == "by_peak_force_and_notch_width":
            half = p.notch_width / 2.0
            detent = bump_force(x, p.peak_force, half)
            stored = bump_potential(x, p.peak_force, half)
            level = p.friction_to_peak_force_ratio * p.peak_force
            edges = (-half, half)
        elif option == "by_lookup_table":
            method = b.option("interpolation_method")
            detent = table_force(x, b.derived, method, "f_", zero_outside=False)
            stored = (table_potential(x, b.derived, method, "f_", zero_outside=False)
                      - table_potential(0.0, b.derived, method, "f_", zero_outside=False))
            level = p.friction_to_peak_force_ratio * b.derived("f_peak")
            breaks = b.derived("f_x")
            edges = (breaks[0], breaks[breaks.shape[0] - 1])
        else:
            detent, stored, normal, opening = self._geometry(p, x)
            level = p.friction_to_peak_force_ratio * normal
            edges = (-opening, opening)
        # events at the edges of the notch (table), so that the variable-step solver cannot
        # step over it between two stretches of uniform motion; set a millionth of the width
        # outside, where a body that rests exactly on an edge does not sit on them
        low, high = edges
        margin = EDGE_MARGIN * (high - low)
        b.zero_crossing(x - (low - margin), "detent edge")
        b.zero_crossing(x - (high + margin), "detent edge")
        friction = p.viscous_friction_coefficient * v + kinetic_friction(
            level, v, p.friction_velocity_threshold)
        b.equation(f - (detent + friction))
        dissipated = b.output("power_dissipated", friction * v, "W")
        b.energy(stored=stored, dissipated=dissipated)

    def _geometry(self, p, x):
        """Shear force, stored energy (zero at x = 0) and spring force of the ball detent."""
        r = p.ball_diameter / 2.0
        alpha = p.notch_angle / 2.0
        depth, preload, k = p.notch_depth, p.preload_force, p.spring_stiffness
        reversal = p.shear_reversal_region
        cot = ca.cos(alpha) / ca.sin(alpha)
        opening = depth * ca.tan(alpha)
        face_end = opening - r * ca.cos(alpha)   # x1: end of the face region (region 3)
        has_face = face_end > 0.0
        x1 = ca.fmax(face_end, 0.0)
        # the seated ball centre height (below the slider's flat: negative)
        y0 = ca.if_else(has_face, depth - r / ca.sin(alpha),
                        -ca.sqrt(ca.fmax(r * r - opening * opening, TINY_AREA)))

        def compression(u):
            """Spring compression beyond the seated position and its slope d/du, u >= 0."""
            gap = opening - u
            root = ca.sqrt(ca.fmax(r * r - gap * gap, TINY_AREA))
            c = ca.if_else(u <= x1, u * cot, ca.if_else(u < opening, y0 + root, y0 + r))
            slope = ca.if_else(u <= x1, cot, ca.if_else(u < opening, gap / root, 0.0))
            return c, slope

        def smooth_abs(z):
            inner = ca.fabs(z) < reversal / 2.0
            return (ca.if_else(inner, z * z / reversal + reversal / 4.0, ca.fabs(z)),
                    ca.if_else(inner, 2.0 * z / reversal, ca.sign(z)))

        u, du = smooth_abs(x)
        c, slope = compression(u)
        normal = preload + k * c
        c_centre, _ = compression(reversal / 4.0)
        stored = preload * (c - c_centre) + 0.5 * k * (c * c - c_centre * c_centre)
        return normal * slope * du, stored, normal, opening
