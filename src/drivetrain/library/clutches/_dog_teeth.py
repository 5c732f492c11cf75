"""Helpers of the Dog Clutch and the synchronizers built on it (not blocks themselves).

``UnboundedParam``: the maximum engagement velocity defaults to infinity in the reference,
which the unit parser does not accept; this parameter takes ``inf`` (a float, or a
string "inf" / "Inf" with or without a unit) as well as any finite value.

``side``: which side of a threshold a quantity is on, with the direction of its rate deciding
inside a narrow band around it (where an event has been located to within round-off).
"""

import math

from drivetrain.core import Param
from drivetrain.errors import ParameterError

BAND = 1e-9      # relative half-width of the band around a threshold where the rate decides
SLOW = 1e-9      # a rate below this (SI) keeps the current side inside the band


class UnboundedParam(Param):
    """A numeric parameter that may also be +infinity (``inf``, ``"Inf"``, ``"inf rad/s"``)."""

    def parse(self, value, where):
        if _is_infinite(value):
            for rule in self.rules:
                if not rule.check(math.inf):
                    raise ParameterError(f"{where}: {self.description} {rule.text}, got inf")
            return math.inf
        return super().parse(value, where)


def _is_infinite(value):
    if isinstance(value, dict):
        value = value.get("value")
    if isinstance(value, float):
        return value == math.inf
    if isinstance(value, str):
        head = value.strip().split(" ", 1)[0].lower()
        return head in ("inf", "+inf", "infinity")
    return False


def side(value, rate, current):
    """1 when ``value`` (distance beyond a threshold) is clearly positive, 0 when clearly
    negative; within the band, moving outward (rate > 0) is 1, inward 0, still: ``current``."""
    band = BAND * max(1.0, abs(value))
    if value >= band:
        return 1
    if value <= -band:
        return 0
    if rate > SLOW:
        return 1
    if rate < -SLOW:
        return 0
    return current


# ---- the synchronizers ---------------------------------------------------------------------
APPROXIMATION, DYNAMIC = "friction_clutch_approximation", "dynamic_with_backlash"
POSITIVE = "positive_shift_linkage_displacement_engages_clutch"
NEGATIVE = "negative_shift_linkage_displacement_engages_clutch"
BACK_STOP, NO_BACK_STOP = "hard_stop_when_fully_disengaged", "no_hard_stop_when_fully_disengaged"
FAR = 1e9          # m: a stop bound out of reach
SMALLEST_DRAG = 1e-9   # N/(m/s): the inner Dog Clutch needs a drag > 0 on its linkage


def synchronizer_parameters(single_sided, initial_states):
    """The synchronizers' dialog (tabs Dog Clutch, Cone Clutch, Detent, Shift Linkages,
    Initial Conditions); ``single_sided`` adds the travel direction and the back stop."""
    from drivetrain.core import Choice, rules

    dynamic = {"torque_transmission_model": DYNAMIC}
    approximation = {"torque_transmission_model": APPROXIMATION}
    linkage = (
        (Choice("linkage_travel_direction", (POSITIVE, NEGATIVE), "Linkage travel direction"),)
        if single_sided else ())
    back_stop = (
        (Choice("hard_stop_at_back_of_shift_linkage", (NO_BACK_STOP, BACK_STOP),
                "Hard stop at back of shift linkage", default=BACK_STOP),)
        if single_sided else ())
    right_angle = math.pi / 2 * (1 + 1e-12)
    return (
        Choice("torque_transmission_model", (APPROXIMATION, DYNAMIC), "Torque transmission model"),
        Param("clutch_teeth_mean_radius", 200.0, "mm", "Clutch teeth mean radius",
              rule=rules.positive()),
        UnboundedParam("maximum_engagement_speed", math.inf, "rad/s", "Maximum engagement speed",
                       rule=rules.positive()),
        Param("maximum_transmitted_torque", 1000.0, "N*m", "Maximum transmitted torque",
              rule=rules.positive(), visible=approximation),
        Param("number_of_teeth", 6.0, "1", "Number of teeth", rule=rules.at_least(1),
              visible=dynamic),
        Param("rotational_backlash", 10.0, "deg", "Rotational backlash", rule=rules.positive(),
              visible=dynamic),
        Param("torsional_stiffness", 1e7, "N*m/rad", "Torsional stiffness", rule=rules.positive(),
              visible=dynamic),
        Param("torsional_damping", 2.0, "N*m/(rad/s)", "Torsional damping",
              rule=rules.positive(), visible=dynamic),
        Param("tooth_tooth_friction_coefficient", 0.05, "1", "Tooth-tooth friction coefficient",
              rule=rules.positive(), visible=dynamic),
        # Cone Clutch
        Param("contact_surface_maximum_diameter", 150.0, "mm", "Contact surface maximum diameter",
              rule=rules.positive()),
        Param("contact_surface_minimum_diameter", 100.0, "mm", "Contact surface minimum diameter",
              rule=rules.positive()),
        Param("cone_half_angle", 12.0, "deg", "Cone half angle",
              rule=rules.Rule(lambda x: 0.0 < x <= right_angle,
                              "must be greater than zero and at most 90 deg")),
        Param("kinetic_friction_coefficient", 0.3, "1", "Kinetic friction coefficient",
              rule=rules.positive()),
        Param("static_friction_coefficient", 0.35, "1", "Static friction coefficient",
              rule=rules.positive()),
        Param("velocity_tolerance", 0.001, "rad/s", "Velocity tolerance", rule=rules.positive()),
        Param("threshold_force", 0.0, "N", "Threshold force", rule=rules.nonnegative()),
        # Detent
        Param("peak_force", 500.0, "N", "Peak force", rule=rules.positive()),
        Param("notch_width", 3.0, "mm", "Notch width", rule=rules.positive()),
        Param("detent_viscous_friction_coefficient", 0.1, "N/(m/s)",
              "Detent viscous friction coefficient", rule=rules.nonnegative()),
        Param("friction_to_peak_force_ratio", 0.01, "1", "Friction to peak force ratio",
              rule=rules.nonnegative()),
        Param("friction_velocity_threshold", 0.05, "m/s", "Friction velocity threshold",
              rule=rules.positive()),
        # Shift Linkages
    ) + linkage + (
        Param("ring_hub_clearance_when_dog_clutch_disengaged", 5.0, "mm",
              "Ring-hub clearance when dog clutch disengaged", rule=rules.positive()),
        Param("tooth_overlap_to_engage", 3.0, "mm", "Tooth overlap to engage",
              rule=rules.positive()),
        Param("tooth_height", 10.0, "mm", "Tooth height", rule=rules.positive()),
        Param("ring_hub_clearance_when_cone_clutch_disengaged", 3.0, "mm",
              "Ring-hub clearance when cone clutch disengaged", rule=rules.positive()),
    ) + back_stop + (
        Param("dog_clutch_ring_stop_stiffness", 1e6, "N/m", "Dog clutch ring stop stiffness",
              rule=rules.positive()),
        Param("cone_clutch_ring_stop_stiffness", 1e6, "N/m", "Cone clutch ring stop stiffness",
              rule=rules.positive()),
        Param("dog_clutch_ring_stop_damping", 1e3, "N/(m/s)", "Dog clutch ring stop damping",
              rule=rules.positive()),
        Param("cone_clutch_ring_stop_damping", 1e3, "N/(m/s)", "Cone clutch ring stop damping",
              rule=rules.positive()),
        Param("shift_linkages_viscous_friction_coefficient", 100.0, "N/(m/s)",
              "Shift linkages viscous friction coefficient", rule=rules.nonnegative()),
        # Initial Conditions
        Choice("initial_state", initial_states, "Initial state",
               default=initial_states[len(initial_states) // 2] if not single_sided else None),
        Param("dog_clutch_initial_shift_linkage_position", 0.0, "mm",
              "Dog clutch initial shift linkage position"),
        Param("cone_clutch_initial_shift_linkage_position", 0.0, "mm",
              "Cone clutch initial shift linkage position"),
        Param("initial_dog_clutch_ring_hub_offset_angle", 0.0, "deg",
              "Initial dog clutch ring-hub offset angle", visible=dynamic),
    )


def validate_synchronizer(block, dog_state, cone_state, sign):
    """Rules between the synchronizers' parameters; ``dog_state``/``cone_state`` are True when
    the initial state has that clutch locked, ``sign`` the travel direction that engages it
    (+1 / -1; 0 when neither clutch starts locked: a double-sided one then checks both)."""
    v = block.values
    mm = 1e3
    dog_gap = v["ring_hub_clearance_when_dog_clutch_disengaged"]
    cone_gap = v["ring_hub_clearance_when_cone_clutch_disengaged"]
    if not dog_gap > cone_gap:
        raise block.error(f"must be greater than the ring-hub clearance when cone clutch "
                          f"disengaged ({cone_gap * mm:g} mm), got {dog_gap * mm:g} mm",
                          "ring_hub_clearance_when_dog_clutch_disengaged")
    h, overlap = v["tooth_height"], v["tooth_overlap_to_engage"]
    if not overlap < h:
        raise block.error(f"must be smaller than the tooth height ({h * mm:g} mm), got "
                          f"{overlap * mm:g} mm", "tooth_overlap_to_engage")
    d_o, d_i = v["contact_surface_maximum_diameter"], v["contact_surface_minimum_diameter"]
    if not d_i < d_o:
        raise block.error(f"must be smaller than the contact surface maximum diameter "
                          f"({d_o * mm:g} mm), got {d_i * mm:g} mm",
                          "contact_surface_minimum_diameter")
    k_k, k_s = v["kinetic_friction_coefficient"], v["static_friction_coefficient"]
    if not k_s > k_k:
        raise block.error(f"must be greater than the kinetic friction coefficient ({k_k:g}), "
                          f"got {k_s:g}", "static_friction_coefficient")
    name = "dog_clutch_initial_shift_linkage_position"
    position, edge = v[name], dog_gap + overlap
    signs = (sign,) if sign else (1.0, -1.0)
    if dog_state and not sign * position > edge:
        raise block.error(f"{'minus ' if sign < 0 else ''}the position must be greater than the "
                          f"ring-hub clearance when dog clutch disengaged plus the tooth overlap "
                          f"to engage ({edge * mm:g} mm) when the dog clutch starts locked, got "
                          f"{position * mm:g} mm", name)
    if not dog_state and not all(s * position < edge for s in signs):
        raise block.error(f"the position{' magnitude' if not sign else ''} must be smaller than "
                          f"the ring-hub clearance when dog clutch disengaged plus the tooth "
                          f"overlap to engage ({edge * mm:g} mm) when the dog clutch starts "
                          f"unlocked, got {position * mm:g} mm", name)
    name = "cone_clutch_initial_shift_linkage_position"
    position = v[name]
    if cone_state and not sign * position > cone_gap:
        raise block.error(f"{'minus ' if sign < 0 else ''}the position must be greater than the "
                          f"ring-hub clearance when cone clutch disengaged ({cone_gap * mm:g} mm) "
                          f"when the cone clutch starts locked, got {position * mm:g} mm", name)
    if not cone_state and not all(s * position < cone_gap for s in signs):
        raise block.error(f"the position{' magnitude' if not sign else ''} must be smaller than "
                          f"the ring-hub clearance when cone clutch disengaged "
                          f"({cone_gap * mm:g} mm) when the cone clutch starts unlocked, got "
                          f"{position * mm:g} mm", name)
    if v["torque_transmission_model"] == DYNAMIC:
        teeth, backlash = v["number_of_teeth"], v["rotational_backlash"]
        if teeth != round(teeth):
            raise block.error(f"must be a whole number, got {teeth:g}", "number_of_teeth")
        pitch = 2.0 * math.pi / teeth
        if not backlash < pitch:
            raise block.error(f"must be smaller than the tooth pitch 360 deg / number_of_teeth "
                              f"({math.degrees(pitch):g} deg), got {math.degrees(backlash):g} "
                              "deg", "rotational_backlash")
        name = "initial_dog_clutch_ring_hub_offset_angle"
        limit = backlash / 2.0 if dog_state else math.pi / teeth
        if abs(v[name]) > limit * (1 + 1e-12):
            what = "half the rotational backlash" if dog_state else "180 deg / number_of_teeth"
            raise block.error(f"must lie within +-{math.degrees(limit):g} deg ({what}) when the "
                              f"dog clutch starts {'locked' if dog_state else 'unlocked'}, got "
                              f"{math.degrees(v[name]):g} deg", name)


def add_dog_clutch(c, block, name, direction, back_stop, drag, dog_locked):
    """An inner Dog Clutch from the synchronizer's values."""
    v = block.values
    values = dict(
        clutch_teeth_mean_radius=v["clutch_teeth_mean_radius"],
        tooth_height=v["tooth_height"],
        ring_hub_clearance_when_disengaged=v["ring_hub_clearance_when_dog_clutch_disengaged"],
        ring_stop_stiffness=v["dog_clutch_ring_stop_stiffness"],
        ring_stop_damping=v["dog_clutch_ring_stop_damping"],
        shift_linkage_viscous_friction_coefficient=max(drag, SMALLEST_DRAG),
        maximum_engagement_velocity=v["maximum_engagement_speed"],
        tooth_overlap_to_engage=v["tooth_overlap_to_engage"],
    )
    if v["torque_transmission_model"] == DYNAMIC:
        values.update({key: v[key] for key in (
            "number_of_teeth", "rotational_backlash", "torsional_stiffness", "torsional_damping",
            "tooth_tooth_friction_coefficient")})
        values["initial_ring_hub_offset_angle"] = v["initial_dog_clutch_ring_hub_offset_angle"]
    else:
        values["maximum_transmitted_torque"] = v["maximum_transmitted_torque"]
    dog = c.add(name, "DogClutch", torque_transmission_model=v["torque_transmission_model"],
                hard_stop_at_back_of_shift_linkage=back_stop, linkage_travel_direction=direction,
                clutch_initial_state="engaged" if dog_locked else "disengaged")
    set_si(dog, values)
    # the position is a must only where the user set it (the block's initial values stay
    # guesses otherwise)
    _initial(dog, block, "initial_shift_linkage_position",
             "dog_clutch_initial_shift_linkage_position")
    return dog


def set_si(inner, values):
    """Set inner parameters to SI values (already checked by the synchronizer's own rules)."""
    for key, value in values.items():
        inner.values[key] = value
        inner.explicit.add(key)


def add_cone_clutch(c, block, name, cone_locked):
    v = block.values
    cone = c.add(name, "ConeClutch", initial_state="locked" if cone_locked else "unlocked")
    set_si(cone, {key: v[key] for key in (
        "contact_surface_maximum_diameter", "contact_surface_minimum_diameter", "cone_half_angle",
        "kinetic_friction_coefficient", "static_friction_coefficient", "velocity_tolerance",
        "threshold_force")})
    return cone


def add_detent_and_cone_linkage(c, block, seats, back, sign, cone_locked):
    """The detent between the shift linkage (detent.R) and the cone linkage, a massless slider.

    ``seats``: (cone, side) pairs, one per cone clutch: a Translational Hard Stop
    [cone_stop<suffix>] at side * z_c (side +1 or -1; its other bound out of reach) is that
    cone's seat, and a force sensor [normal<suffix>] gives the cone's N input the seat's force,
    positive when the linkage presses the cone (the suffix is the cone's, after "cone").  So a
    cone is pressed only by the linkage pushing onto it; a pull at the seat counts as zero in the
    Cone Clutch, and no other stop's force reaches it.  ``back``: the bound of the back stop
    [back_stop] on the side opposite to ``sign`` (None: no back stop).  A motion sensor gives the
    position at ``position.P``.  ``sign``: the side of the cone clutch that may start locked."""
    v = block.values
    gap = v["ring_hub_clearance_when_cone_clutch_disengaged"]
    cone_position = v["cone_clutch_initial_shift_linkage_position"]
    dog_position = v["dog_clutch_initial_shift_linkage_position"]
    if cone_locked:
        cone_position = sign * seated_cone_position(block, sign * dog_position)
    detent = c.add("detent", "TranslationalDetent",
                   parameterization="by_peak_force_and_notch_width")
    set_si(detent, dict(peak_force=v["peak_force"], notch_width=v["notch_width"],
                        viscous_friction_coefficient=v["detent_viscous_friction_coefficient"],
                        friction_to_peak_force_ratio=v["friction_to_peak_force_ratio"],
                        friction_velocity_threshold=v["friction_velocity_threshold"]))
    # the detent's deflection is the shift linkage's position relative to the cone linkage's
    detent.values["initial_relative_position"] = dog_position - cone_position
    sensor = c.add("position", "IdealTranslationalMotionSensor")
    sensor.values["initial_position"] = cone_position
    c.add("ground", "MechanicalTranslationalReference")
    c.connect("detent.C", "position.R")
    c.connect("position.C", "ground.V")
    for cone, side in seats:
        suffix = cone[len("cone"):]
        seat = f"cone_stop{suffix}"
        upper, lower = (gap, -FAR) if side > 0 else (FAR, -gap)
        _add_stop(c, block, seat, upper, lower, cone_position)
        c.add(f"normal{suffix}", "IdealForceSensor")
        # the sensor reads the force through it from R to C: towards a lower seat, reversed
        toward, away = ("R", "C") if side > 0 else ("C", "R")
        c.connect("detent.C", f"normal{suffix}.{toward}")
        c.connect(f"normal{suffix}.{away}", f"{seat}.R")
        c.connect(f"{seat}.C", "ground.V")
        c.connect(f"normal{suffix}.F", f"{cone}.N")
    if back is not None:
        _add_stop(c, block, "back_stop", FAR if sign > 0 else back,
                  back if sign > 0 else -FAR, cone_position)
        c.connect("detent.C", "back_stop.R")
        c.connect("back_stop.C", "ground.V")


def _add_stop(c, block, name, upper, lower, position):
    """A stop of the cone linkage with the cone-clutch ring stop's stiffness and damping."""
    v = block.values
    stop = c.add(name, "TranslationalHardStop")
    set_si(stop, dict(upper_bound=upper, lower_bound=lower,
                      contact_stiffness=v["cone_clutch_ring_stop_stiffness"],
                      contact_damping=v["cone_clutch_ring_stop_damping"]))
    stop.values["initial_relative_position"] = position


def _initial(inner, block, key, name):
    inner.values[key] = block.values[name]
    if name in block.explicit:
        inner.explicit.add(key)


def seated_cone_position(block, travel):
    """Where the cone ring rests at the start when the cone clutch starts locked and the shift
    linkage has travelled ``travel`` (towards that cone): on its stop, pressed by the detent
    with the force that the stop returns, F_d(travel - z) = k_c (z - z_c), z >= z_c.  A
    linkage past the detent's notch presses nothing: z = z_c."""
    from scipy.optimize import brentq

    from drivetrain.library.brakes._detent import bump_force

    v = block.values
    gap = v["ring_hub_clearance_when_cone_clutch_disengaged"]
    k = v["cone_clutch_ring_stop_stiffness"]
    peak, half = v["peak_force"], v["notch_width"] / 2.0

    def excess(z):
        return float(bump_force(travel - z, peak, half)) - k * (z - gap)

    if travel <= gap or excess(gap) <= 0.0:
        return gap
    return brentq(excess, gap, travel, xtol=1e-15, rtol=1e-15)
