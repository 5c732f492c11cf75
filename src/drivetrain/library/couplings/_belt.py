"""Shared pieces of the belt, pulley and rope blocks: the belt parameters, the regularised capstan
(Euler-Eytelwein) relation with centrifugal loading, and the optional tension-loss warning.

Capstan relation used by Belt Pulley and Belt Drive: on a wrap of angle theta, with F_C the
centrifugal tension rho * u^2 (u the belt speed) and mu = -f * tanh(4 * v_rel / v_thr) the
regularised friction coefficient, the tension F_in on the side the belt comes from when v_rel > 0
and F_out on the side it leaves to satisfy F_out - F_C = (F_in - F_C) * exp(mu * theta).  It is
written symmetrically, (F_out - F_C) * exp(-mu theta / 2) = (F_in - F_C) * exp(mu theta / 2), so
that neither side is singled out when the equations are solved.
"""

import logging
import math

import casadi as ca

from drivetrain.core import Choice, Param, rules
from drivetrain.core.crossings import CrossingSides

V_BELT = {"belt_type": "v_belt"}
MAX_TENSION = {"maximum_tension": "specify_maximum_tension"}

LOG = logging.getLogger(__name__)  # a child of the "drivetrain" logger

LOST = 1.0
TAUT = 0.0


def belt_type_parameters():
    """Belt type, V-belt sheave angle and number of V-belts, belt mass per unit length."""
    return (
        Choice("belt_type", ("flat_band", "v_belt"), "Belt type"),
        Param("v_belt_sheave_angle", 30.0, "deg", "V-belt sheave angle", visible=V_BELT),
        Param("number_of_v_belts", 1.0, "1", "Number of V-belts", rule=rules.positive(),
              visible=V_BELT),
        Param("belt_mass_per_unit_length", 0.6, "kg/m", "Belt mass per unit length",
              rule=rules.nonnegative()),
    )


def maximum_tension_parameters(default=1e5, what="belt"):
    return (
        Choice("maximum_tension", ("no_maximum_tension", "specify_maximum_tension"),
               "Maximum tension"),
        Param(f"{what}_maximum_tension", default, "N", f"{what.capitalize()} maximum tension",
              rule=rules.positive(), visible=MAX_TENSION),
    )


def validate_belt_type(component):
    """The sheave angle lies strictly between 0 and 180 deg; the belt count rounds to >= 1."""
    values = component.values
    if values["belt_type"] != "v_belt":
        return
    angle = values["v_belt_sheave_angle"]
    if not 0.0 < angle < math.pi:
        raise component.error(
            f"V-belt sheave angle must be greater than 0 deg and less than 180 deg, got "
            f"{math.degrees(angle):g} deg", "v_belt_sheave_angle")
    if belt_count(values) < 1:
        raise component.error(
            f"Number of V-belts rounds to {belt_count(values)}; it must be at least 0.5 so "
            f"that it rounds to one belt or more, got {values['number_of_v_belts']:g}",
            "number_of_v_belts")


def belt_count(values):
    """Number of parallel belts: 1 for a flat band, the rounded number of V-belts otherwise
    (halves round up)."""
    if values["belt_type"] != "v_belt":
        return 1
    return int(math.floor(values["number_of_v_belts"] + 0.5))


def friction_coefficient(b):
    """The steady-state friction coefficient: f for a flat band, f / sin(phi / 2) for a V-belt
    of sheave angle phi."""
    f = b.p.contact_friction_coefficient
    if b.option("belt_type") == "v_belt":
        return f / ca.sin(b.p.v_belt_sheave_angle / 2)
    return f


def friction_law(f, v_rel, threshold):
    """mu = -f * tanh(4 v_rel / v_thr): 99.9 % of f at |v_rel| = v_thr."""
    return -f * ca.tanh(4 * v_rel / threshold)


def capstan_residual(out_tension, in_tension, centrifugal, mu, theta):
    """Residual of (F_out - F_C) = (F_in - F_C) * exp(mu * theta), written symmetrically."""
    half = mu * theta / 2
    return (out_tension - centrifugal) * ca.exp(-half) - (in_tension - centrifugal) * ca.exp(half)


def add_tension_watch(b, tensions, what):
    """With the warning option chosen: a mode ``tension_lost`` (0: both ends in tension, 1: an
    end has lost it) switched when a tension crosses zero; the switch is recorded as an event
    and logged as a warning (``drivetrain`` logger) by ``tension_transition``."""
    mode = b.mode("tension_lost", initial=TAUT, labels={0: "in tension", 1: "tension lost"})
    for end, tension in tensions.items():
        b.zero_crossing(tension, f"{what} end {end} tension")
    return mode


def tension_transition(component, state, names, what):
    """New value of ``tension_lost`` (or None): 1 while some end's tension is below zero; warn
    when an end loses tension."""
    current = state.mode("tension_lost")
    # at its crossing a tension may be exactly 0: it is on the side being entered
    if state.initial or not hasattr(component, "_tension_sides"):
        component._tension_sides = CrossingSides()
    slack = [end for end, name in names.items()
             if component._tension_sides.side(end, state[name], state.t) < 0.0]
    new = LOST if slack else TAUT
    if new == current:
        return None
    if new == LOST:
        ends = " and ".join(slack)
        LOG.warning("%s: %s end %s lost tension at t = %.6g s", component.where(), what, ends,
                    state.t)
    return {"tension_lost": new}
