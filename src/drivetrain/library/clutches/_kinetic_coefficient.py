"""The kinetic friction coefficient of the friction clutches: fixed, or a table of |slip|.

The table is symmetric in the slip (given for positive slip only) and interpolated with the
lookup-table machinery of the signal blocks, its coefficients computed from the parameter
values (so that changing a value does not recompile).

The Disk Friction Clutch's names are the default.  A block whose dialog labels differ (the
Loaded-Contact friction blocks call the methods "Interpolation method" and "Extrapolation
method"; their translational variant tabulates m/s) builds its parameters with
``kinetic_coefficient_parameters(...)`` and sets the class attribute
``kinetic_coefficient_names`` to the ``CoefficientNames`` it used; the functions below read
the names from there.
"""

import collections

import casadi as ca

from drivetrain.core import Choice, Param, rules
from drivetrain.library.foundation.signals._tables import table_parameters, table_value

FIXED = {"friction_model": "fixed_kinetic_friction_coefficient"}
TABLE = {"friction_model": "table_lookup_kinetic_friction_coefficient"}
INTERPOLATIONS = ("linear", "cubic", "spline")
EXTRAPOLATIONS = ("from_last_2_points", "from_last_point")

DEFAULT_SPEEDS = (0, 0.1, 0.2, 0.3, 0.4, 0.5, 1, 2, 5, 10, 100, 1000)
DEFAULT_COEFFICIENTS = (0.29, 0.28, 0.26, 0.22, 0.21, 0.2, 0.2, 0.19, 0.19, 0.19, 0.19, 0.19)

CoefficientNames = collections.namedtuple("CoefficientNames", (
    "fixed", "speeds", "values", "interpolation", "extrapolation"))
# the Disk Friction Clutch's (and Cone Clutch's) parameter names
DISK_NAMES = CoefficientNames(
    "kinetic_friction_coefficient", "kinetic_friction_coefficient_relative_velocity_vector",
    "kinetic_friction_coefficient_vector", "friction_coefficient_interpolation_method",
    "friction_coefficient_extrapolation_method")
# the Loaded-Contact friction blocks' names
LOADED_CONTACT_NAMES = DISK_NAMES._replace(interpolation="interpolation_method",
                                           extrapolation="extrapolation_method")


def _label(name):
    text = name.replace("_", " ")
    return text[0].upper() + text[1:]


def kinetic_coefficient_parameters(names=DISK_NAMES, speed_unit="rad/s", speeds=DEFAULT_SPEEDS,
                                   coefficients=DEFAULT_COEFFICIENTS):
    """The friction-model choice and the fixed / table kinetic-coefficient parameters, named by
    ``names``, the table's relative velocities in ``speed_unit`` with the given defaults."""
    return (
        Choice("friction_model", ("fixed_kinetic_friction_coefficient",
                                  "table_lookup_kinetic_friction_coefficient"), "Friction model"),
        Param(names.fixed, 0.3, "1", _label(names.fixed), rule=rules.positive(), visible=FIXED),
        Param(names.speeds, tuple(speeds), speed_unit, _label(names.speeds), size="any",
              min_size=2, increasing=True, visible=TABLE),
        Param(names.values, tuple(coefficients), "1", _label(names.values), size="any",
              min_size=2, rule=rules.positive(), visible=TABLE),
        Choice(names.interpolation, INTERPOLATIONS, _label(names.interpolation), visible=TABLE),
        Choice(names.extrapolation, EXTRAPOLATIONS, _label(names.extrapolation), visible=TABLE),
    )


KINETIC_COEFFICIENT_PARAMETERS = kinetic_coefficient_parameters()


def _names(component):
    return getattr(component, "kinetic_coefficient_names", DISK_NAMES)


def _uses_table(component):
    return component.values["friction_model"] == "table_lookup_kinetic_friction_coefficient"


def validate_kinetic_coefficient(component, static, static_name):
    """Table sizes, and a static coefficient larger than every kinetic one."""
    names = _names(component)
    if _uses_table(component):
        speeds = component.values[names.speeds]
        values = component.values[names.values]
        if len(values) != len(speeds):
            raise component.error(
                f"has {len(values)} elements but the relative velocity vector has {len(speeds)};"
                " they must have the same length", names.values)
        if component.values[names.interpolation] != "linear" and len(speeds) < 3:
            raise component.error("cubic and spline interpolation need at least 3 points",
                                  names.speeds)
        kinetic, name = max(values), names.values
    else:
        kinetic, name = component.values[names.fixed], names.fixed
    if not static > kinetic:
        raise component.error(f"must be larger than the kinetic friction coefficient "
                              f"({name} = {kinetic:g}), got {static:g}", static_name)


def kinetic_coefficient_tables(component):
    if not _uses_table(component):
        return {}
    names = _names(component)
    return table_parameters(
        component.values[names.speeds], component.values[names.values],
        component.values[names.interpolation], component.values[names.extrapolation],
        prefix="k_")


def kinetic_coefficient(component, b, slip):
    """k_K as an expression of the slip: the fixed value, or the table at |slip|."""
    names = _names(component)
    if not _uses_table(component):
        return b.parameter(names.fixed)
    return table_value(ca.fabs(slip), b.derived, b.option(names.interpolation), prefix="k_")


# the normal force counts only when it exceeds max(threshold force, this), so that the
# engagement event function is never identically zero (threshold 0 and N = 0)
ENGAGED_FORCE = 1e-12  # N


def engaged_normal_force(signal, threshold):
    """(normal force, engagement margin) of a contact loaded by the force ``signal``: it acts
    once it exceeds the threshold (margin > 0), and is zero below."""
    margin = signal - ca.fmax(threshold, ENGAGED_FORCE)
    return ca.if_else(margin > 0, signal, 0.0), margin


def loaded_friction(component, b, slip, lever=1.0, engaged=None):
    """(kinetic, static, margin) of a contact loaded by its N port above its threshold force:
    k_K(slip) N r and k_S N r, r the lever (1 for a translational contact).  ``engaged``: a
    mode (1 engaged, 0 not) that the block sets at the engagement events; given, it alone
    decides whether N acts, so that a force that steps at the threshold steps only there."""
    normal, margin = engaged_normal_force(b.port("N").u, b.p.threshold_force)
    if engaged is not None:
        normal = ca.if_else(engaged == 1, b.port("N").u, 0.0)
    kinetic = kinetic_coefficient(component, b, slip) * normal * lever
    return kinetic, b.p.static_friction_coefficient * normal * lever, margin
