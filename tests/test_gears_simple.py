"""Simple Gear, Worm Gear, Rack & Pinion and Leadscrew, checked against independent truths.

Kinematic ratios and directions with a velocity source on one port and an inertia or mass on
the other; exact power conservation of the ideal gears; measured efficiencies (output power /
input power from the logged port torques and velocities) against the efficiencies the block
reference defines, forward and reverse, including the thread formulas and the load-dependent
formula of Simple Gear; the regularisation below the velocity threshold; self-locking; the
published reference trajectory "First"; the energy balance of a lossy train; the defaults,
rules and visibility conditions of the reference pages.
"""

import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import drivetrain as dt
from drivetrain.library import catalog

SHARED = pathlib.Path(__file__).resolve().parents[1].parent / "shared"
TIGHT = dict(relative_tolerance=1e-9, absolute_tolerance=1e-12)
DEG = math.pi / 180

ROT, TRANS = "rotational", "translational"
PORTS = {"SimpleGear": (("B", ROT), ("F", ROT)), "WormGear": (("W", ROT), ("G", ROT)),
         "RackAndPinion": (("P", ROT), ("R", TRANS)), "Leadscrew": (("S", ROT), ("N", TRANS))}
DOMAIN = {(block, port): domain for block, ports in PORTS.items() for port, domain in ports}


# ---- rigs ---------------------------------------------------------------------------------

def rig(block_type, params, driven, drive, load, other=None):
    """A gear with a velocity source on port ``driven`` and ``load`` on the other port.

    ``drive``: ("Constant" | "Sine" | "Ramp", signal parameters) in rad/s or m/s;
    ``load``: ("damper" | "inertia" | "effort", value): a damper or an inertia/mass to ground,
    or a constant torque/force source (with a small inertia/mass when ``other`` is "inertia").
    """
    model = dt.Model("rig")
    model.add("gear", block_type, **params)
    model.add("rot0", "MechanicalRotationalReference")
    model.add("trans0", "MechanicalTranslationalReference")
    ground = {ROT: "rot0.W", TRANS: "trans0.V"}
    domain = DOMAIN[(block_type, driven)]
    signal_type, signal = drive
    model.add("cmd", signal_type, unit="rad/s" if domain == ROT else "m/s", **signal)
    model.add("src", "IdealAngularVelocitySource" if domain == ROT
              else "IdealTranslationalVelocitySource")
    model.connect("cmd.out", "src.S")
    model.connect("src.R", f"gear.{driven}")
    model.connect("src.C", ground[domain])
    (port, load_domain), = [p for p in PORTS[block_type] if p[0] != driven]
    add_load(model, f"gear.{port}", load_domain, load, ground[load_domain])
    return model


def add_load(model, node, domain, load, ground):
    kind, value = load
    rot = domain == ROT
    if kind == "damper":
        model.add("load", "RotationalDamper" if rot else "TranslationalDamper",
                  damping_coefficient=value)
        model.connect(node, "load.R")
        model.connect("load.C", ground)
    elif kind == "inertia":
        if rot:
            model.add("load", "Inertia", inertia=value)
        else:
            model.add("load", "Mass", mass=value)
        model.connect(node, "load.I" if rot else "load.M")
    elif kind == "effort":
        model.add("effort", "Constant", value=value, unit="N*m" if rot else "N")
        model.add("load", "IdealTorqueSource" if rot else "IdealForceSource")
        model.connect("effort.out", "load.S")
        model.connect(node, "load.R")
        model.connect("load.C", ground)
    else:  # pragma: no cover
        raise ValueError(kind)


def port_power(result, block_type, port, name="gear"):
    """Power entering the gear at ``port`` (through variable times across variable)."""
    if DOMAIN[(block_type, port)] == ROT:
        return result[f"{name}.{port}.t"] * result[f"{name}.{port}.w"]
    return result[f"{name}.{port}.f"] * result[f"{name}.{port}.v"]


def velocity(result, block_type, port, name="gear"):
    suffix = "w" if DOMAIN[(block_type, port)] == ROT else "v"
    return result[f"{name}.{port}.{suffix}"]


def measured_efficiency(result, block_type, driven):
    """Power leaving at the other port / power entering at the driven port, last sample."""
    (other, _), = [p for p in PORTS[block_type] if p[0] != driven]
    p_in = port_power(result, block_type, driven)[-1]
    p_out = -port_power(result, block_type, other)[-1]
    assert p_in > 0
    return p_out / p_in


def worm_thread(alpha, lead, k):
    """Worm-gear / gear-worm efficiencies of the Worm Gear page (independent transcription)."""
    ta = math.tan(lead)
    return ((math.cos(alpha) - k * ta) / (math.cos(alpha) + k / ta),
            (math.cos(alpha) - k / ta) / (math.cos(alpha) + k * ta))


def assert_nonnegative(loss):
    """Dissipated power is never negative (to rounding: 1e-12 of its largest value)."""
    assert np.min(loss) >= -1e-12 * max(np.max(np.abs(loss)), 1e-300)


def regularised(eta, speed, threshold):
    return 1 - (1 - eta) * math.tanh(4 * abs(speed) / threshold)


# ---- declarations: the reference pages ----------------------------------------------------

NO_LOSS = ("no_meshing_losses", "constant_efficiency")
NO_FRICTION = ("no_friction_losses", "constant_efficiency")
PARAMETRIZATION = ("friction_coefficient_and_geometrical_parameters", "efficiencies")

# (folder, ports, parameters in dialog order: (default, unit) or (default option, options)).
# Defaults the reference pages do not print are marked "not on the page".
TABLE = {
    "SimpleGear": ("gears", ["B", "F"], {
        "follower_to_base_teeth_ratio": (2.0, "1"),
        "output_shaft_rotates": ("in_opposite_direction_to_input_shaft",
                                 ("in_opposite_direction_to_input_shaft",
                                  "in_same_direction_as_input_shaft")),
        "friction_model": ("no_meshing_losses",
                           ("no_meshing_losses", "constant_efficiency",
                            "load_dependent_efficiency")),
        "efficiency": (0.98, "1"),                               # not on the page
        "input_shaft_torque_at_no_load": (0.01, "N*m"),          # value not on the page
        "nominal_output_torque": (1.0, "N*m"),                   # value not on the page
        "efficiency_at_nominal_output_torque": (0.95, "1"),      # not on the page
        "follower_angular_velocity_threshold": (0.001, "rad/s"),  # value not on the page
        "viscous_friction_coefficients_at_base_and_follower": ([0.0, 0.0], "N*m/(rad/s)"),
    }),
    "WormGear": ("gears", ["W", "G"], {
        "gear_ratio": (25.0, "1"),
        "worm_thread_type": ("right_handed", ("right_handed", "left_handed")),
        "friction_model": ("no_friction_losses", NO_FRICTION),
        "friction_parametrization": (PARAMETRIZATION[0], PARAMETRIZATION),
        "normal_pressure_angle": (17.5, "deg"),
        "lead_angle": (20.0, "deg"),
        "friction_coefficient": (0.08, "1"),
        "worm_gear_efficiency": (0.74, "1"),                     # not on the page
        "gear_worm_efficiency": (0.64, "1"),                     # not on the page
        "angular_velocity_threshold": (0.01, "rad/s"),
        "viscous_friction_coefficients_at_worm_and_gear": ([0.0, 0.0], "N*m/(rad/s)"),
    }),
    "RackAndPinion": ("gears/rotational_translational", ["P", "R"], {
        "parameterize_by": ("pinion_radius", ("pinion_radius", "tooth_parameters")),
        "pinion_radius": (100.0, "mm"),
        "number_of_pinion_teeth": (20.0, "1"),
        "rack_tooth_spacing": (5.0, "mm"),
        "rack_direction": ("positive_for_positive_pinion_rotation",
                           ("positive_for_positive_pinion_rotation",
                            "negative_for_positive_pinion_rotation")),
        "friction_model": ("no_meshing_losses", NO_LOSS),
        "efficiency": (0.8, "1"),
        "rack_translational_velocity_threshold": (0.001, "m/s"),
        "pinion_rotational_viscous_friction_coefficient": (0.0, "N*m/(rad/s)"),
        "rack_translational_viscous_friction_coefficient": (0.0, "N/(m/s)"),
    }),
    "Leadscrew": ("gears/rotational_translational", ["S", "N"], {
        "screw_lead": (0.015, "m"),
        "screw_helix_type": ("right_hand", ("right_hand", "left_hand")),
        "friction_model": ("no_friction_losses", NO_FRICTION),
        "friction_parametrization": (PARAMETRIZATION[0], PARAMETRIZATION),
        "lead_angle": (15.0, "deg"),
        "acme_thread_half_angle": (14.5, "deg"),
        "friction_coefficient": (0.08, "1"),
        "screw_nut_efficiency": (0.9, "1"),                      # not on the page
        "nut_screw_efficiency": (0.8, "1"),                      # not on the page
        "linear_velocity_threshold": (0.001, "m/s"),             # value not on the page
        "viscous_friction_coefficient": (0.0, "N*m/(rad/s)"),
    }),
}

SI = {"1": 1.0, "N*m": 1.0, "rad/s": 1.0, "N*m/(rad/s)": 1.0, "deg": DEG, "mm": 1e-3,
      "m": 1.0, "m/s": 1.0, "N/(m/s)": 1.0}


def snake(name):
    return "".join("_" + c.lower() if c.isupper() else c for c in name).lstrip("_")


@pytest.mark.parametrize("type_name", sorted(TABLE))
def test_declarations_and_defaults_match_the_reference(type_name):
    folder, ports, parameters = TABLE[type_name]
    module, found_folder = catalog.entries()[type_name]
    assert found_folder == folder
    assert module.rsplit(".", 1)[1] == snake(type_name)
    cls = catalog.load(type_name)
    assert cls.library == folder
    assert [p.name for p in cls.ports] == ports
    assert [d.name for d in cls.parameters] == list(parameters)
    block = cls("g")
    for name, (default, unit) in parameters.items():
        declaration = cls.declaration(name)
        if declaration.is_choice:
            assert declaration.options == unit and declaration.default == default
            assert block.values[name] == default
        else:
            assert declaration.unit == unit and declaration.default == default
            expected = np.asarray(default, dtype=float) * SI[unit]
            assert np.allclose(block.values[name], expected, rtol=1e-15, atol=0)
    doc = cls.__doc__
    assert "lam" in doc and "Clarifications" in doc
    block.finalize()  # the defaults are valid


# ---- validation rules and hidden parameters -----------------------------------------------

CONST = {"friction_model": "constant_efficiency"}
LOADDEP = {"friction_model": "load_dependent_efficiency"}
EFFS = {"friction_model": "constant_efficiency", "friction_parametrization": "efficiencies"}

RULES = [
    ("SimpleGear", {}, "follower_to_base_teeth_ratio", 0.0, "must be greater than zero"),
    ("SimpleGear", {}, "follower_to_base_teeth_ratio", -2.0, "must be greater than zero"),
    ("SimpleGear", CONST, "efficiency", 0.0, "must be in (0, 1]"),
    ("SimpleGear", CONST, "efficiency", 1.01, "must be in (0, 1]"),
    ("SimpleGear", CONST, "follower_angular_velocity_threshold", 0.0,
     "must be greater than zero"),
    ("SimpleGear", LOADDEP, "input_shaft_torque_at_no_load", -0.1,
     "must be greater than or equal to zero"),
    ("SimpleGear", LOADDEP, "nominal_output_torque", 0.0, "must be greater than zero"),
    ("SimpleGear", LOADDEP, "efficiency_at_nominal_output_torque", 1.0, "must be in (0, 1)"),
    ("SimpleGear", LOADDEP, "efficiency_at_nominal_output_torque", 0.0, "must be in (0, 1)"),
    ("SimpleGear", {}, "viscous_friction_coefficients_at_base_and_follower", [0.0, -1.0],
     "must be greater than or equal to zero (element 2)"),
    ("WormGear", {}, "gear_ratio", 0.0, "must be greater than zero"),
    ("WormGear", CONST, "normal_pressure_angle", 0.0,
     "must be greater than zero and less than 90 deg"),
    ("WormGear", CONST, "normal_pressure_angle", 90.0,
     "must be greater than zero and less than 90 deg"),
    ("WormGear", CONST, "lead_angle", 0.0, "must be greater than zero"),
    ("WormGear", CONST, "lead_angle", 90.0, "must be greater than zero and less than 90 deg"),
    ("WormGear", CONST, "friction_coefficient", 0.0, "must be greater than zero"),
    ("WormGear", EFFS, "worm_gear_efficiency", 1.0, "must be in (0, 1)"),
    ("WormGear", EFFS, "gear_worm_efficiency", 0.0, "must be in (0, 1)"),
    ("WormGear", CONST, "angular_velocity_threshold", 0.0, "must be greater than zero"),
    ("WormGear", {}, "viscous_friction_coefficients_at_worm_and_gear", [-1.0, 0.0],
     "must be greater than or equal to zero (element 1)"),
    ("RackAndPinion", {}, "pinion_radius", 0.0, "must be greater than zero"),
    ("RackAndPinion", {"parameterize_by": "tooth_parameters"}, "number_of_pinion_teeth", 0.0,
     "must be greater than zero"),
    ("RackAndPinion", {"parameterize_by": "tooth_parameters"}, "rack_tooth_spacing", -1.0,
     "must be greater than zero"),
    ("RackAndPinion", CONST, "efficiency", 0.0, "must be in (0, 1]"),
    ("RackAndPinion", CONST, "efficiency", 1.5, "must be in (0, 1]"),
    ("RackAndPinion", CONST, "rack_translational_velocity_threshold", 0.0,
     "must be greater than zero"),
    ("RackAndPinion", {}, "pinion_rotational_viscous_friction_coefficient", -1.0,
     "must be greater than or equal to zero"),
    ("RackAndPinion", {}, "rack_translational_viscous_friction_coefficient", -1.0,
     "must be greater than or equal to zero"),
    ("Leadscrew", {}, "screw_lead", 0.0, "must be greater than zero"),
    ("Leadscrew", CONST, "lead_angle", -1.0, "must be greater than zero"),
    ("Leadscrew", CONST, "lead_angle", 90.0, "must be greater than zero and less than 90 deg"),
    ("Leadscrew", CONST, "acme_thread_half_angle", -1.0,
     "must be greater than or equal to zero and less than 90 deg"),
    ("Leadscrew", CONST, "acme_thread_half_angle", 90.0,
     "must be greater than or equal to zero and less than 90 deg"),
    ("Leadscrew", CONST, "friction_coefficient", 0.0, "must be greater than zero"),
    ("Leadscrew", EFFS, "screw_nut_efficiency", 1.0, "must be in (0, 1)"),
    ("Leadscrew", EFFS, "nut_screw_efficiency", -0.5, "must be in (0, 1)"),
    ("Leadscrew", CONST, "linear_velocity_threshold", 0.0, "must be greater than zero"),
    ("Leadscrew", {}, "viscous_friction_coefficient", -1.0,
     "must be greater than or equal to zero"),
]


@pytest.mark.parametrize("type_name, options, name, value, text", RULES,
                         ids=[f"{r[0]}-{r[2]}-{r[3]}" for r in RULES])
def test_rules(type_name, options, name, value, text):
    cls = catalog.load(type_name)
    with pytest.raises(dt.ParameterError) as info:
        cls("g1", **options, **{name: value}).finalize()
    message = str(info.value)
    assert f"{type_name} block 'g1', parameter {name!r}" in message
    assert text in message
    assert cls.declaration(name).description in message


def test_square_thread_half_angle_zero_is_accepted():
    """The Leadscrew page allows a = 0 for a square thread (although it also says > 0)."""
    catalog.load("Leadscrew")("g", **CONST, acme_thread_half_angle=0.0).finalize()


HIDDEN = [
    ("SimpleGear", {}, "efficiency", 0.9, "friction_model: constant_efficiency"),
    ("SimpleGear", CONST, "nominal_output_torque", 2.0,
     "friction_model: load_dependent_efficiency"),
    ("SimpleGear", {}, "input_shaft_torque_at_no_load", 0.1,
     "friction_model: load_dependent_efficiency"),
    ("SimpleGear", CONST, "efficiency_at_nominal_output_torque", 0.9,
     "friction_model: load_dependent_efficiency"),
    ("SimpleGear", {}, "follower_angular_velocity_threshold", 0.1,
     "friction_model: constant_efficiency or load_dependent_efficiency"),
    ("WormGear", {}, "friction_parametrization", "efficiencies",
     "friction_model: constant_efficiency"),
    ("WormGear", {}, "lead_angle", 10.0, "friction_model: constant_efficiency, "
     "friction_parametrization: friction_coefficient_and_geometrical_parameters"),
    ("WormGear", EFFS, "normal_pressure_angle", 10.0,
     "friction_parametrization: friction_coefficient_and_geometrical_parameters"),
    ("WormGear", EFFS, "friction_coefficient", 0.1,
     "friction_parametrization: friction_coefficient_and_geometrical_parameters"),
    ("WormGear", CONST, "worm_gear_efficiency", 0.9, "friction_parametrization: efficiencies"),
    ("WormGear", CONST, "gear_worm_efficiency", 0.9, "friction_parametrization: efficiencies"),
    ("WormGear", {}, "angular_velocity_threshold", 0.1, "friction_model: constant_efficiency"),
    ("RackAndPinion", {}, "number_of_pinion_teeth", 10, "parameterize_by: tooth_parameters"),
    ("RackAndPinion", {}, "rack_tooth_spacing", 10, "parameterize_by: tooth_parameters"),
    ("RackAndPinion", {"parameterize_by": "tooth_parameters"}, "pinion_radius", 50,
     "parameterize_by: pinion_radius"),
    ("RackAndPinion", {}, "efficiency", 0.9, "friction_model: constant_efficiency"),
    ("RackAndPinion", {}, "rack_translational_velocity_threshold", 0.1,
     "friction_model: constant_efficiency"),
    ("Leadscrew", {}, "friction_parametrization", "efficiencies",
     "friction_model: constant_efficiency"),
    ("Leadscrew", EFFS, "lead_angle", 10.0,
     "friction_parametrization: friction_coefficient_and_geometrical_parameters"),
    ("Leadscrew", EFFS, "acme_thread_half_angle", 10.0,
     "friction_parametrization: friction_coefficient_and_geometrical_parameters"),
    ("Leadscrew", {}, "friction_coefficient", 0.1, "friction_model: constant_efficiency"),
    ("Leadscrew", CONST, "screw_nut_efficiency", 0.5, "friction_parametrization: efficiencies"),
    ("Leadscrew", CONST, "nut_screw_efficiency", 0.5, "friction_parametrization: efficiencies"),
    ("Leadscrew", {}, "linear_velocity_threshold", 0.1, "friction_model: constant_efficiency"),
]


@pytest.mark.parametrize("type_name, options, name, value, needed", HIDDEN,
                         ids=[f"{h[0]}-{h[2]}" for h in HIDDEN])
def test_hidden_parameters_cannot_be_set(type_name, options, name, value, needed):
    cls = catalog.load(type_name)
    block = cls("g2", **options, **{name: value})
    with pytest.raises(dt.ParameterError) as info:
        block.finalize()
    message = str(info.value)
    assert f"{type_name} block 'g2', parameter {name!r}" in message
    assert "hidden by the current options" in message and needed in message


def test_hidden_parameter_in_a_model_is_an_error():
    model = rig("SimpleGear", {"efficiency": 0.9}, "B", ("Constant", {"value": 1.0}),
                ("damper", 1.0))
    with pytest.raises(dt.ParameterError, match="friction_model: constant_efficiency"):
        model.compile()


def test_load_dependent_data_must_give_a_nonnegative_load_constant():
    cls = catalog.load("SimpleGear")
    # k = 1/0.95 - 1 - 2*0.01/1 = 0.0326 >= 0: valid (the defaults)
    cls("g", **LOADDEP).finalize()
    # k = 1/0.95 - 1 - 2*0.1/1 < 0
    with pytest.raises(dt.ParameterError) as info:
        cls("g3", **LOADDEP, input_shaft_torque_at_no_load=0.1).finalize()
    message = str(info.value)
    assert "parameter 'efficiency_at_nominal_output_torque'" in message
    assert "negative load-loss constant" in message and "at most 0.833333" in message
    # boundary: eta_nom = tau_nom / (tau_nom + g tau_idle) gives k = 0 (accepted)
    cls("g", **LOADDEP, input_shaft_torque_at_no_load=0.1,
        efficiency_at_nominal_output_torque=1 / 1.2 - 1e-12).finalize()


@pytest.mark.parametrize("type_name", ["WormGear", "Leadscrew"])
def test_thread_geometry_must_let_the_input_drive(type_name):
    cls = catalog.load(type_name)
    # tan(80 deg) = 5.67: with k = 0.3, cos a - k tan lambda < 0
    with pytest.raises(dt.ParameterError, match="cannot drive") as info:
        cls("g4", **CONST, lead_angle=80.0, friction_coefficient=0.3).finalize()
    assert "parameter 'friction_coefficient'" in str(info.value)
    with pytest.raises(dt.ParameterError, match="less than 90 deg"):
        cls("g4", **CONST, lead_angle=95.0).finalize()


# ---- kinematics and ideal power conservation ----------------------------------------------

SINE = ("Sine", {"amplitude": 3.0, "frequency": 2.0, "bias": 0.5})

KINEMATICS = [
    # (type, parameters, driven port, load, expected velocity of port 2 from port 1)
    ("SimpleGear", {"follower_to_base_teeth_ratio": 3.0}, "B", ("inertia", 0.2),
     lambda w: -w / 3.0),
    ("SimpleGear", {"follower_to_base_teeth_ratio": 3.0,
                    "output_shaft_rotates": "in_same_direction_as_input_shaft"}, "F",
     ("inertia", 0.2), lambda w: w / 3.0),
    ("WormGear", {"gear_ratio": 10.0}, "W", ("inertia", 0.5), lambda w: w / 10.0),
    ("WormGear", {"gear_ratio": 10.0, "worm_thread_type": "left_handed"}, "G", ("inertia", 0.5),
     lambda w: -w / 10.0),
    ("RackAndPinion", {"pinion_radius": 50.0}, "P", ("inertia", 2.0), lambda w: 0.05 * w),
    ("RackAndPinion", {"rack_direction": "negative_for_positive_pinion_rotation"}, "R",
     ("inertia", 0.1), lambda w: -0.1 * w),
    ("RackAndPinion", {"parameterize_by": "tooth_parameters", "number_of_pinion_teeth": 30,
                       "rack_tooth_spacing": 4.0}, "P", ("inertia", 2.0),
     lambda w: 30 * 0.004 / (2 * math.pi) * w),
    ("Leadscrew", {"screw_lead": 0.01}, "S", ("inertia", 20.0),
     lambda w: 0.01 / (2 * math.pi) * w),
    ("Leadscrew", {"screw_helix_type": "left_hand"}, "N", ("inertia", 0.001),
     lambda w: -0.015 / (2 * math.pi) * w),
]


@pytest.mark.parametrize("type_name, params, driven, load, relation", KINEMATICS,
                         ids=[f"{k[0]}-{k[2]}-{i}" for i, k in enumerate(KINEMATICS)])
def test_kinematics_and_ideal_power_conservation(type_name, params, driven, load, relation):
    result = rig(type_name, params, driven, SINE, load).simulate(stop_time=1.0, **TIGHT)
    (p1, _), (p2, _) = PORTS[type_name]
    u1, u2 = velocity(result, type_name, p1), velocity(result, type_name, p2)
    assert np.max(np.abs(u1)) > 2.0 or np.max(np.abs(u2)) > 2.0   # it moved
    # port 2 follows port 1 by the ratio and direction of the options
    scale = np.max(np.abs(u2))
    assert np.max(np.abs(u2 - relation(u1))) < 1e-8 * scale
    # an ideal gear conserves power: what enters at one port leaves at the other
    pw1, pw2 = port_power(result, type_name, p1), port_power(result, type_name, p2)
    assert np.max(np.abs(pw1)) > 1e-3
    assert np.max(np.abs(pw1 + pw2)) <= 1e-9 * np.max(np.abs(pw1))
    assert np.max(np.abs(result["gear.power_dissipated"])) <= 1e-9 * np.max(np.abs(pw1))
    assert "gear.lam" in result.names


# ---- constant efficiencies, forward and reverse -------------------------------------------

WORM_DEFAULT = worm_thread(17.5 * DEG, 20.0 * DEG, 0.08)
SCREW_DEFAULT = worm_thread(14.5 * DEG, 15.0 * DEG, 0.08)
DRIVE_ROT = ("Constant", {"value": 10.0})
EFFICIENCY_CASES = [
    # (type, parameters, driven port, drive, load, expected P_out / P_in)
    ("SimpleGear", {**CONST, "efficiency": 0.9}, "B", DRIVE_ROT, ("damper", 0.3), 0.9),
    ("SimpleGear", {**CONST, "efficiency": 0.9}, "F", DRIVE_ROT, ("damper", 0.3), 0.9),
    ("SimpleGear", {**CONST, "efficiency": 0.7,
                    "output_shaft_rotates": "in_same_direction_as_input_shaft"}, "F",
     ("Constant", {"value": -4.0}), ("damper", 0.3), 0.7),
    ("WormGear", EFFS, "W", DRIVE_ROT, ("damper", 2.0), 0.74),
    ("WormGear", EFFS, "G", ("Constant", {"value": 1.0}), ("damper", 0.01), 0.64),
    ("WormGear", {**EFFS, "worm_thread_type": "left_handed"}, "G",
     ("Constant", {"value": -1.0}), ("damper", 0.01), 0.64),
    ("WormGear", CONST, "W", DRIVE_ROT, ("damper", 2.0), WORM_DEFAULT[0]),
    ("WormGear", CONST, "G", ("Constant", {"value": 1.0}), ("damper", 0.01), WORM_DEFAULT[1]),
    ("RackAndPinion", CONST, "P", DRIVE_ROT, ("damper", 100.0), 0.8),
    ("RackAndPinion", {**CONST, "rack_direction": "negative_for_positive_pinion_rotation"}, "R",
     ("Constant", {"value": 0.5}), ("damper", 0.5), 0.8),
    ("Leadscrew", EFFS, "S", DRIVE_ROT, ("damper", 1000.0), 0.9),
    ("Leadscrew", EFFS, "N", ("Constant", {"value": 0.02}), ("damper", 0.01), 0.8),
    ("Leadscrew", {**CONST, "screw_helix_type": "left_hand"}, "S", DRIVE_ROT,
     ("damper", 1000.0), SCREW_DEFAULT[0]),
    ("Leadscrew", CONST, "N", ("Constant", {"value": -0.02}), ("damper", 0.01),
     SCREW_DEFAULT[1]),
]


@pytest.mark.parametrize("type_name, params, driven, drive, load, expected", EFFICIENCY_CASES,
                         ids=[f"{c[0]}-{c[2]}-{i}" for i, c in enumerate(EFFICIENCY_CASES)])
def test_constant_efficiency_forward_and_reverse(type_name, params, driven, drive, load,
                                                 expected, record_property):
    result = rig(type_name, params, driven, drive, load).simulate(stop_time=0.1, **TIGHT)
    eta = measured_efficiency(result, type_name, driven)
    record_property("efficiency_error", float(eta - expected))
    print(f"{type_name} driven at {driven}: P_out/P_in = {eta:.12f}, expected {expected:.12f}, "
          f"error {eta - expected:.2e}")
    assert eta == pytest.approx(expected, abs=1e-3)
    assert eta == pytest.approx(expected, rel=1e-9)
    loss = result["gear.power_dissipated"]
    p_in = port_power(result, type_name, driven)
    assert_nonnegative(loss)
    assert loss[-1] == pytest.approx((1 - expected) * p_in[-1], rel=1e-9)


def test_viscous_losses_add_to_the_mesh_loss():
    """Viscous torques mu * w at each port, on top of the mesh efficiency."""
    mu_B, mu_F, eta = 0.05, 0.02, 0.9
    params = {**CONST, "efficiency": eta,
              "viscous_friction_coefficients_at_base_and_follower": [mu_B, mu_F]}
    result = rig("SimpleGear", params, "B", DRIVE_ROT, ("damper", 0.3)).simulate(
        stop_time=0.1, **TIGHT)
    w_B, w_F = result["gear.B.w"][-1], result["gear.F.w"][-1]
    load_power = 0.3 * w_F ** 2
    # mesh: the follower side delivers eta * (mesh input); mesh input = P_B - mu_B w_B^2
    mesh_in = result["gear.B.t"][-1] * w_B - mu_B * w_B ** 2
    assert eta * mesh_in - mu_F * w_F ** 2 == pytest.approx(load_power, rel=1e-9)
    assert result["gear.power_dissipated"][-1] == pytest.approx(
        (1 - eta) * mesh_in + mu_B * w_B ** 2 + mu_F * w_F ** 2, rel=1e-9)


def test_efficiency_tends_to_one_below_the_threshold():
    """A velocity ramp through zero against a constant load torque: the power ratio follows
    1 - (1 - eta) tanh(4 |w_F| / w_th) in both flow directions; the loss is never negative."""
    eta, threshold = 0.9, 0.1
    params = {**CONST, "efficiency": eta, "follower_angular_velocity_threshold": threshold}
    drive = ("Ramp", {"slope": 2.0, "initial_output": -1.0})
    model = rig("SimpleGear", params, "B", drive, ("effort", 2.0))
    result = model.simulate(stop_time=1.0, output_interval=1e-3, **TIGHT)
    w_F = result["gear.F.w"]
    p_B, p_F = port_power(result, "SimpleGear", "B"), port_power(result, "SimpleGear", "F")
    assert_nonnegative(result["gear.power_dissipated"])
    assert np.min(p_B) < 0 < np.max(p_B)           # both directions of power flow occur
    moving = np.abs(w_F) > 1e-4
    ratio = -np.minimum(p_B, p_F)[moving] / np.maximum(p_B, p_F)[moving]
    expected = np.array([regularised(eta, w, threshold) for w in w_F[moving]])
    assert np.max(np.abs(ratio - expected)) < 1e-8
    assert np.max(ratio) > 0.995                    # at |w_F| = 1e-3, 0.04 w_th
    fast = np.abs(w_F[moving]) > 2 * threshold
    assert np.max(np.abs(ratio[fast] - eta)) < 1e-4  # eta well above the threshold
    # smooth: no jump between neighbouring samples on either side of zero
    assert np.max(np.abs(np.diff(ratio))) < 0.01
    # and it tends to one at rest: |w_F| = 1e-6 = 1e-5 w_th
    creeping = rig("SimpleGear", params, "B", ("Constant", {"value": 2e-6}), ("effort", 2.0))
    result = creeping.simulate(stop_time=0.01, **TIGHT)
    assert measured_efficiency(result, "SimpleGear", "B") == pytest.approx(
        regularised(eta, 1e-6, threshold), rel=1e-9)
    assert measured_efficiency(result, "SimpleGear", "B") > 1 - 1e-5


@pytest.mark.parametrize("type_name, params, driven, drive, load, threshold", [
    ("WormGear", {**EFFS, "angular_velocity_threshold": 0.1}, "W",
     ("Constant", {"value": 0.25}), ("damper", 1.0), 0.1),
    ("RackAndPinion", {**CONST, "rack_translational_velocity_threshold": 0.1}, "P",
     ("Constant", {"value": 0.5}), ("damper", 1.0), 0.1),
    ("Leadscrew", {**EFFS, "linear_velocity_threshold": 0.01}, "S",
     ("Constant", {"value": 1.0}), ("damper", 1.0), 0.01),
])
def test_threshold_regularises_the_other_blocks(type_name, params, driven, drive, load,
                                                threshold):
    result = rig(type_name, params, driven, drive, load).simulate(stop_time=0.1, **TIGHT)
    (other, _), = [p for p in PORTS[type_name] if p[0] != driven]
    speed = velocity(result, type_name, other)[-1]
    eta = params.get("efficiency", 0.8) if type_name == "RackAndPinion" else (
        0.74 if type_name == "WormGear" else 0.9)
    expected = regularised(eta, speed, threshold)
    assert 0.3 < 4 * abs(speed) / threshold < 3    # inside the regularised band
    assert measured_efficiency(result, type_name, driven) == pytest.approx(expected, rel=1e-9)


# ---- load-dependent efficiency (Simple Gear) ----------------------------------------------

def load_constant(g=2.0, idle=0.01, nominal=1.0, eta_nom=0.95):
    """k of the Simple Gear page: eta_nom = tau_nom / (g tau_idle + (k + 1) tau_nom)."""
    return 1 / eta_nom - 1 - g * idle / nominal


def load_dependent_eta(tau_F, g=2.0, idle=0.01):
    """The page's eta = tau_F / (g tau_idle + (k + 1) tau_F), tau_F the output torque."""
    return tau_F / (g * idle + (load_constant() + 1) * tau_F)


@pytest.mark.parametrize("driven", ["B", "F"])
def test_load_dependent_efficiency_matches_the_formula(driven, record_property):
    """Forward: P_out/P_in = eta(tau_F) at three loads.  Both ways: the Coulomb loss in follower
    torque is tau_Coul = g tau_idle + k |tau_F| (reverse P_out/P_in = 1 - k - g tau_idle/tau_F)."""
    g, idle, k = 2.0, 0.01, load_constant()
    model = rig("SimpleGear", LOADDEP, driven, DRIVE_ROT, ("damper", 0.01))
    errors = []
    for damping in (0.002, 0.05, 2.0):
        model.set("load.damping_coefficient", damping)
        result = model.simulate(stop_time=0.1, **TIGHT)
        tau_F, tau_B = abs(result["gear.F.t"][-1]), abs(result["gear.B.t"][-1])
        eta = measured_efficiency(result, "SimpleGear", driven)
        if driven == "B":
            expected = load_dependent_eta(tau_F)
            assert g * tau_B - tau_F == pytest.approx(g * idle + k * tau_F, rel=1e-9)
        else:
            expected = 1 - k - g * idle / tau_F
            assert tau_F - g * tau_B == pytest.approx(g * idle + k * tau_F, rel=1e-9)
        errors.append(eta - expected)
        print(f"load-dependent, driven at {driven}: tau_F = {tau_F:.6g} N*m, "
              f"P_out/P_in = {eta:.10f}, expected {expected:.10f}")
        assert eta == pytest.approx(expected, rel=1e-9)
        assert_nonnegative(result["gear.power_dissipated"])
    record_property("max_efficiency_error", float(max(map(abs, errors))))


def test_load_dependent_gear_below_the_idle_torque_and_through_zero_load():
    """An unloaded output still needs the idle torque at the input; a sine torque through zero
    load on an inertia train runs without trouble, the loss never negative."""
    result = rig("SimpleGear", LOADDEP, "B", DRIVE_ROT, ("damper", 1e-9)).simulate(
        stop_time=0.1, **TIGHT)
    assert result["gear.B.t"][-1] == pytest.approx(0.01, rel=1e-6)
    model = dt.Model("through_zero")
    model.add("ground", "MechanicalRotationalReference")
    model.add("cmd", "Sine", amplitude=0.5, frequency=2.0, unit="N*m")
    model.add("motor", "IdealTorqueSource")
    model.add("J1", "Inertia", inertia=0.01, initial_velocity=5.0)
    model.add("gear", "SimpleGear", **LOADDEP)
    model.add("J2", "Inertia", inertia=0.1)
    model.connect("cmd.out", "motor.S")
    model.connect("motor.R", "J1.I", "gear.B")
    model.connect("motor.C", "ground.W")
    model.connect("gear.F", "J2.I")
    result = model.simulate(stop_time=1.0, **TIGHT)
    assert_nonnegative(result["gear.power_dissipated"])
    assert np.min(result["gear.lam"]) < 0 < np.max(result["gear.lam"])
    assert result.energy_balance()["relative_closure"] < 1e-6


def test_load_dependent_efficiency_at_the_nominal_torque_is_the_given_efficiency():
    # the follower delivers tau_nom = 1 N*m at 5 rad/s into a damper of 0.2 N*m/(rad/s)
    model = rig("SimpleGear", {**LOADDEP, "efficiency_at_nominal_output_torque": 0.9}, "B",
                DRIVE_ROT, ("damper", 0.2))
    result = model.simulate(stop_time=0.1, **TIGHT)
    assert abs(result["gear.F.t"][-1]) == pytest.approx(1.0, rel=1e-12)
    assert measured_efficiency(result, "SimpleGear", "B") == pytest.approx(0.9, rel=1e-9)


# ---- self-locking -------------------------------------------------------------------------

def held_load(type_name, params, drive_effort, load_effort, stop_time=1.0, inertia=0.01):
    """Input on an inertia with a torque source, output on an inertia/mass with a constant
    back-driving torque/force."""
    model = dt.Model("self_locking")
    model.add("gear", type_name, **params)
    model.add("rot0", "MechanicalRotationalReference")
    model.add("trans0", "MechanicalTranslationalReference")
    (p1, _), (p2, d2) = PORTS[type_name]
    model.add("J", "Inertia", inertia=inertia)
    model.add("drive", "IdealTorqueSource")
    model.add("drive_cmd", "Constant", value=drive_effort, unit="N*m")
    model.connect("drive_cmd.out", "drive.S")
    model.connect(f"gear.{p1}", "J.I", "drive.R")
    model.connect("drive.C", "rot0.W")
    if d2 == ROT:
        model.add("out", "Inertia", inertia=0.01)
        model.connect(f"gear.{p2}", "out.I")
    else:
        model.add("out", "Mass", mass=1.0)
        model.connect(f"gear.{p2}", "out.M")
    add_load(model, f"gear.{p2}", d2, ("effort", load_effort),
             "rot0.W" if d2 == ROT else "trans0.V")
    return model.simulate(stop_time=stop_time, **TIGHT)


SELF_LOCKING = [
    # lead angle 4 deg: eta_GW = (cos 17.5 - 0.08/tan 4)/(cos 17.5 + 0.08 tan 4) < 0
    ("WormGear", {**CONST, "lead_angle": 4.0}, 10.0, -2.0, 0.01, worm_thread(
        17.5 * DEG, 4 * DEG, 0.08)),
    # lead angle 3 deg: eta_NS < 0
    ("Leadscrew", {**CONST, "lead_angle": 3.0}, 100.0, -2.0, 0.001, worm_thread(
        14.5 * DEG, 3 * DEG, 0.08)),
]


@pytest.mark.parametrize("type_name, params, load, drive, threshold, efficiencies",
                         SELF_LOCKING, ids=[s[0] for s in SELF_LOCKING])
def test_self_locking_holds_a_back_driving_load_and_moves_it_when_driven(
        type_name, params, load, drive, threshold, efficiencies):
    forward, reverse = efficiencies
    assert reverse < 0 < forward
    (p1, _), (p2, _) = PORTS[type_name]
    # held: the load creeps below the threshold instead of running away
    # the input inertia: 1e-4 kg*m^2 on the worm (seen at the gear as 0.0625 kg*m^2), 1e-5
    # kg*m^2 on the screw (seen at the nut as J (2 pi / L)^2 = 1.75 kg)
    inertia = 1e-4 if type_name == "WormGear" else 1e-5
    result = held_load(type_name, params, 0.0, load, inertia=inertia)
    creep = velocity(result, type_name, p2)
    assert np.max(np.abs(creep)) < threshold
    assert_nonnegative(result["gear.power_dissipated"])
    # the creep speed is where the regularised reverse efficiency is zero
    expected = threshold / 4 * math.atanh(1 / (1 - reverse))
    assert abs(creep[-1]) == pytest.approx(expected, rel=1e-6)
    # an overhauling thread (the default geometry) lets the same load run away
    free = held_load(type_name, CONST, 0.0, load, stop_time=0.2, inertia=inertia)
    assert np.max(np.abs(velocity(free, type_name, p2))) > 100 * threshold
    # driven against the load, the input moves it: power flows into the load source
    driven = held_load(type_name, params, drive, load, inertia=inertia)
    speed = velocity(driven, type_name, p2)
    assert speed[-1] < -10 * threshold
    load_power = driven["load.R." + ("t" if PORTS[type_name][1][1] == ROT else "f")] * speed
    assert load_power[-1] > 0   # the load source absorbs power (is lifted)
    assert_nonnegative(driven["gear.power_dissipated"])
    # steady state in forward flow: P_out / P_in = forward efficiency
    assert measured_efficiency(driven, type_name, p1) == pytest.approx(forward, rel=1e-6)


# ---- energy balance of a lossy train and the reference model ------------------------------

def test_energy_balance_of_a_lossy_gear_train():
    model = dt.Model("lossy_train")
    model.add("ground", "MechanicalRotationalReference")
    model.add("tground", "MechanicalTranslationalReference")
    model.add("cmd", "Sine", amplitude=5.0, frequency=1.5, bias=1.0, unit="N*m")
    model.add("motor", "IdealTorqueSource")
    model.add("J1", "Inertia", inertia=0.01)
    model.add("g1", "SimpleGear", friction_model="load_dependent_efficiency",
              follower_angular_velocity_threshold=0.05,
              viscous_friction_coefficients_at_base_and_follower=[0.001, 0.002])
    model.add("J2", "Inertia", inertia=0.05)
    model.add("g2", "WormGear", gear_ratio=5.0, friction_model="constant_efficiency",
              viscous_friction_coefficients_at_worm_and_gear=[0.001, 0.01])
    model.add("J3", "Inertia", inertia=0.2)
    model.add("g3", "RackAndPinion", friction_model="constant_efficiency", efficiency=0.85,
              rack_translational_velocity_threshold=0.01,
              pinion_rotational_viscous_friction_coefficient=0.01,
              rack_translational_viscous_friction_coefficient=1.0)
    model.add("m", "Mass", mass=3.0)
    model.add("d", "TranslationalDamper", damping_coefficient=2.0)
    model.add("spring", "RotationalSpring", spring_rate=50.0)
    model.add("g4", "Leadscrew", friction_model="constant_efficiency",
              friction_parametrization="efficiencies", viscous_friction_coefficient=0.001)
    model.add("m2", "Mass", mass=5.0)
    model.connect("cmd.out", "motor.S")
    model.connect("motor.R", "J1.I", "g1.B")
    model.connect("motor.C", "ground.W", "spring.C")
    model.connect("g1.F", "J2.I", "g2.W")
    model.connect("g2.G", "J3.I", "g3.P", "spring.R", "g4.S")
    model.connect("g3.R", "m.M", "d.R")
    model.connect("d.C", "tground.V")
    model.connect("g4.N", "m2.M")
    result = model.simulate(stop_time=2.0, **TIGHT)
    balance = result.energy_balance()
    assert balance["relative_closure"] < 1e-6
    assert np.max(balance["dissipated"]) > 0.05 * balance["scale"]
    for gear in ("g1", "g2", "g3", "g4"):
        assert np.min(result[f"{gear}.power_dissipated"]) >= -1e-12 * balance["scale"]
    assert np.max(np.abs(result["J3.w"])) > 0.1


def test_reference_model_first(tmp_path, both_paths):
    reference = SHARED / "reference"
    if not (reference / "First.yaml").is_file():
        pytest.skip("../shared/reference is not present")
    out = tmp_path / "first.csv"
    run = subprocess.run([sys.executable, "-m", "drivetrain.cli", "run",
                          str(reference / "First.yaml"), "--out", str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    compare = subprocess.run([sys.executable, str(SHARED / "tools" / "compare_reference.py"),
                              str(reference / "First.compare.json"), str(out)],
                             capture_output=True, text=True)
    assert compare.returncode == 0, compare.stdout + compare.stderr
