"""Rotational Detent: double-sided, spring-loaded rotational detent between a rod and its case."""

import math

import casadi as ca

from drivetrain.core import Choice, Param, TwoPortRotational, rules
from drivetrain.library.brakes._detent import (
    bump_force, bump_potential, kinetic_friction, table_derived, table_force, table_potential,
    validate_table)

PEAK = {"parameterization": "by_peak_torque_and_detent_width"}
TABLE = {"parameterization": "by_lookup_table"}
REGULAR = {"detent_spacing": "regularly_spaced"}
VECTOR = {"detent_spacing": "by_angle_vector"}
TWO_PI = 2.0 * math.pi
EDGE_MARGIN = 1e-8  # rad (relative beyond 1 rad): an edge this close counts as passed


class RotationalDetent(TwoPortRotational):
    """Detent torque between the rod R and the case C, with viscous and kinetic friction.

    phi = phi_R - phi_C + ``initial_relative_rotation`` (d(phi)/dt = w = w_R - w_C); the torque
    t is the through variable at R (t_R = t, t_C = -t), positive for phi just above a detent
    centre, so it pulls the rod back into the detent as a spring would:

        t = sum over detents of T_d(phi - c_i) + c_v * w + T_k * tanh(4 w / w_th)

    with c_v the viscous friction coefficient, w_th the friction velocity threshold and
    T_k = ratio * peak torque (the kinetic friction is regularised, no stick state).  The
    torque of one detent, as a function of the angle d from its centre:

    * ``by_peak_torque_and_detent_width``: the bump T_peak * g(2d/W) of ``_detent`` (zero
      outside |d| < W/2, torque and slope continuous, peaks +-T_peak at d = +-W/4).
    * ``by_lookup_table``: the table of torque against d (linear, PCHIP or not-a-knot
      spline), zero outside the table's range (the detent acts only there); T_k uses
      max |torque vector| as the peak torque.

    The detents repeat every revolution: d is taken in the revolution centred on the detent
    (for the table: on the middle of its range).  ``regularly_spaced``: n = round(number of
    detents) identical detents, one centred at 0, spaced 360/n deg; ``by_angle_vector``: one
    detent at each given centre (in [-180, 180] deg).  Detents may not overlap: the smallest
    spacing, the gap across +-180 deg included, must exceed the detent width (for a table:
    be at least its range).

    The edges of the detents are events (the nearest edge above and below the angle are
    internal modes), so that the variable-step solver stops at each detent it reaches and
    cannot step over one between stretches of uniform motion.

    Stored energy: the potential of the detent torque on the unwrapped angle (each passage
    over a detent adds the table's net area, zero for a symmetric curve), zero at phi = 0;
    dissipated power (c_v w + T_k tanh(4 w/w_th)) * w, logged as ``power_dissipated``.

    Choices where the reference is silent: the bump polynomial; zero torque outside a
    table's range (the reference names no extrapolation for this block); tanh(4 w/w_th)
    (as the reference's brakes); peak torque >= 0 and detent width > 0 (not printed).
    """

    library = "brakes"
    with_displacement = True
    displacement_start = "initial_relative_rotation"
    parameters = (
        Choice("parameterization", ("by_peak_torque_and_detent_width", "by_lookup_table"),
               "Parameterization"),
        Param("peak_torque", 0.25, "N*m", "Peak torque", rule=rules.nonnegative(),
              visible=PEAK),
        Param("detent_width", 5.0, "deg", "Detent width", rule=rules.positive(), visible=PEAK),
        Param("torque_vector", (0.0, 0.0, -0.25, -0.10, 0.10, 0.25, 0.0, 0.0), "N*m",
              "Torque vector", size="any", min_size=2, visible=TABLE),
        Param("relative_rotation_vector", (-5.0, -4.0, -3.0, -1.0, 1.0, 3.0, 4.0, 5.0), "deg",
              "Relative rotation vector", size="any", min_size=2, increasing=True,
              visible=TABLE),
        Choice("interpolation_method", ("linear", "cubic", "spline"), "Interpolation method",
               visible=TABLE),
        Param("initial_relative_rotation", 0.0, "deg", "Initial relative rotation"),
        Choice("detent_spacing", ("regularly_spaced", "by_angle_vector"), "Detent spacing"),
        Param("number_of_detents", 1.0, "1", "Number of detents", rule=rules.at_least(1),
              visible=REGULAR),
        Param("vector_of_detent_centers", (-40.0, 0.0, 30.0, 85.0), "deg",
              "Vector of detent centers", size="any", min_size=1, visible=VECTOR),
        Param("viscous_friction_coefficient", 0.1, "N*m/(rad/s)", "Viscous friction coefficient",
              rule=rules.nonnegative()),
        Param("friction_to_peak_torque_ratio", 0.01, "1", "Friction to peak torque ratio",
              rule=rules.nonnegative()),
        Param("friction_velocity_threshold", 10.0, "rpm", "Friction velocity threshold",
              rule=rules.positive()),
    )

    # ---- parameters ------------------------------------------------------------------------
    def _extent(self):
        """(name, width in rad, text) of what must fit between detents."""
        if self.values["parameterization"] == "by_lookup_table":
            angles = self.values["relative_rotation_vector"]
            return "relative_rotation_vector", angles[-1] - angles[0], "the table's range"
        return "detent_width", self.values["detent_width"], "the detent width"

    def _count(self):
        return math.floor(self.values["number_of_detents"] + 0.5)

    def validate(self):
        table = self.values["parameterization"] == "by_lookup_table"
        if table:
            validate_table(self, "relative_rotation_vector", "torque_vector", "torque vector")
        name, width, what = self._extent()
        fits = (lambda gap: gap >= width * (1 - 1e-12)) if table else (lambda gap: gap > width)
        relation = "at least" if table else "greater than"
        if self.values["detent_spacing"] == "regularly_spaced":
            count = self._count()
            spacing = TWO_PI / count
            if not fits(spacing):
                raise self.error(
                    f"{what} ({math.degrees(width):g} deg) does not fit between "
                    f"{count} regularly spaced detents: their spacing "
                    f"({math.degrees(spacing):g} deg) must be {relation} it", name)
            return
        centres = sorted(self.values["vector_of_detent_centers"])
        limit = math.pi * (1 + 1e-12)
        outside = [c for c in centres if not -limit <= c <= limit]
        if outside:
            raise self.error(
                f"must lie between -180 and +180 deg, got "
                f"{[round(math.degrees(c), 9) for c in self.values['vector_of_detent_centers']]}"
                f" deg", "vector_of_detent_centers")
        gaps = [b - a for a, b in zip(centres, centres[1:])] + [centres[0] + TWO_PI
                                                                 - centres[-1]]
        if not fits(min(gaps)):
            raise self.error(
                f"the minimum spacing between the detents ({math.degrees(min(gaps)):g} deg) "
                f"must be {relation} {what} ({math.degrees(width):g} deg), got centers "
                f"{[round(math.degrees(c), 9) for c in self.values['vector_of_detent_centers']]}"
                f" deg", "vector_of_detent_centers")

    def derived_parameters(self):
        derived = {"period": TWO_PI / self._count()}
        if self.values["parameterization"] == "by_lookup_table":
            derived.update(table_derived(
                self.values["relative_rotation_vector"], self.values["torque_vector"],
                self.values["interpolation_method"], None, "t_"))
        return derived

    # ---- equations -------------------------------------------------------------------------
    def relation(self, b, w, t, phi):
        p = b.p
        if b.option("parameterization") == "by_peak_torque_and_detent_width":
            half = p.detent_width / 2.0
            middle, area = 0.0, 0.0

            def torque(d):
                return bump_force(d, p.peak_torque, half)

            def potential(d):  # zero at the centre, the same value on both sides
                return bump_potential(d, p.peak_torque, half)

            level = p.friction_to_peak_torque_ratio * p.peak_torque
        else:
            method = b.option("interpolation_method")
            x = b.derived("t_x")
            middle = 0.5 * (x[0] + x[x.shape[0] - 1])
            area = b.derived("t_area")

            def torque(d):
                return table_force(d, b.derived, method, "t_", zero_outside=True)

            def potential(d):  # zero below the table, the net area above it
                return table_potential(d, b.derived, method, "t_", zero_outside=True)

            level = p.friction_to_peak_torque_ratio * b.derived("t_peak")

        if b.option("detent_spacing") == "regularly_spaced":
            centres, period = [0.0], b.derived("period")
        else:
            vector = p.vector_of_detent_centers
            centres, period = [vector[i] for i in range(vector.shape[0])], TWO_PI

        def detents(angle):
            """Total detent torque and potential at the unwrapped angle."""
            total_torque, total_potential = 0.0, 0.0
            for centre in centres:
                offset = angle - centre
                turns = ca.floor((offset - middle) / period + 0.5)
                d = offset - turns * period
                total_torque = total_torque + torque(d)
                total_potential = total_potential + potential(d) + turns * area
            return total_torque, total_potential

        # Events at the detent edges, so that the variable-step solver cannot step over a
        # detent between two stretches of uniform motion: the next edge above and below phi
        # (unwrapped angles) are modes, reset at each crossing by ``transition``.
        above, below = self.neighbour_edges(self.values["initial_relative_rotation"])
        edge_above = b.mode("next_edge_above", above, log=False)
        edge_below = b.mode("next_edge_below", below, log=False)
        b.zero_crossing(phi - edge_above, "detent edge above")
        b.zero_crossing(phi - edge_below, "detent edge below")

        detent, stored = detents(phi)
        _, stored_at_zero = detents(0.0)
        friction = p.viscous_friction_coefficient * w + kinetic_friction(
            level, w, p.friction_velocity_threshold)
        b.equation(t - (detent + friction))
        dissipated = b.output("power_dissipated", friction * w, "W")
        b.energy(stored=stored - stored_at_zero, dissipated=dissipated)

    # ---- detent edges (events) -------------------------------------------------------------
    def _edges(self):
        """(edge angles of the detents within one period, the period), from the values."""
        if self.values["parameterization"] == "by_lookup_table":
            angles = self.values["relative_rotation_vector"]
            low, high = angles[0], angles[-1]
        else:
            low, high = -self.values["detent_width"] / 2, self.values["detent_width"] / 2
        if self.values["detent_spacing"] == "regularly_spaced":
            centres, period = (0.0,), TWO_PI / self._count()
        else:
            centres, period = self.values["vector_of_detent_centers"], TWO_PI
        return [c + e for c in centres for e in (low, high)], period

    def neighbour_edges(self, phi):
        """The nearest detent edges above and below phi, beyond a round-off margin."""
        edges, period = self._edges()
        margin = EDGE_MARGIN * max(1.0, abs(phi))
        above = min(e + period * math.ceil((phi + margin - e) / period) for e in edges)
        below = max(e + period * math.floor((phi - margin - e) / period) for e in edges)
        return above, below

    def transition(self, state):
        above, below = self.neighbour_edges(state["phi"])
        new = {}
        if above != state.mode("next_edge_above"):
            new["next_edge_above"] = above
        if below != state.mode("next_edge_below"):
            new["next_edge_below"] = below
        return new or None
