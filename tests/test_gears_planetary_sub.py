"""Planetary gear subcomponents: Sun-Planet, Ring-Planet, Planet-Planet, Sun-Planet Bevel and
Sun-Planet Worm Gear.

Each block is driven by ideal velocity sources on all ports but one, with an inertia or a damper
on the last.  Independent truths: the reference's key kinematic constraint as printed on its
page (with both bevel orientations and both worm hands), exact power conservation of the ideal
meshes, the efficiency as the ratio of the power leaving to the power entering in the carrier
frame (forward and reverse), viscous losses mu * u^2, the worm thread formulas, self-locking,
and the energy balance of whole networks.  Every default, rule and visibility condition of the
pages is checked with its message.
"""

import math

import numpy as np
import pytest

import drivetrain as dt
from drivetrain.library import catalog
from drivetrain.library.gears._losses import thread_efficiencies as geometric_efficiencies

TOL = dict(relative_tolerance=1e-9, absolute_tolerance=1e-12)


# ---- the blocks, described independently of their code -------------------------------------
class Variant:
    """One block with fixed options: its ports, the ratio used in the tests and the page's key
    constraint written as a residual in absolute velocities."""

    def __init__(self, block, ports, ratio_name, ratio, key, pair, options=None,
                 threshold=None, viscous=None, worm=None):
        self.block = block
        self.ports = ports                  # (carrier, wheel 1, wheel 2) of the mesh
        self.ratio_name, self.ratio = ratio_name, ratio
        self.key = key                      # key(w, ratio) -> residual of the page's formula
        self.pair = pair                    # (wheel 1, wheel 2): forward flow is 1 -> 2
        self.options = dict(options or {})
        self.threshold = threshold
        self.viscous = viscous              # {port: parameter} of the viscous coefficients
        self.worm = worm                    # the worm port (velocity relative to the carrier)

    def values(self, **extra):
        return {self.ratio_name: self.ratio, **self.options, **extra}

    def relative(self, result, port):
        """Velocity of ``port`` relative to the carrier (the worm's port already is)."""
        w = result[f"g.{port}.w"]
        return w if port == self.worm else w - result["g.C.w"]


VARIANTS = {
    "sun_planet": Variant(
        "SunPlanet", ("C", "S", "P"), "planet_to_sun_teeth_ratio", 1.5,
        lambda w, g: w["S"] - (-g * w["P"] + (1 + g) * w["C"]), ("S", "P"),
        threshold="sun_carrier_velocity_threshold",
        viscous={"S": "sun_carrier_viscous_friction_coefficient"}),
    "ring_planet": Variant(
        "RingPlanet", ("C", "P", "R"), "ring_to_planet_teeth_ratio", 3.0,
        lambda w, g: g * w["R"] - (w["P"] + (g - 1) * w["C"]), ("P", "R"),
        threshold="planet_carrier_velocity_threshold",
        viscous={"P": "planet_carrier_viscous_friction_coefficient"}),
    "planet_planet": Variant(
        "PlanetPlanet", ("C", "Pi", "Po"), "outer_planet_to_inner_planet_teeth_ratio", 0.6,
        lambda w, g: (1 + g) * w["C"] - (w["Pi"] + g * w["Po"]), ("Pi", "Po"),
        threshold="inner_planet_carrier_velocity_threshold",
        viscous={"Pi": "inner_planet_carrier_viscous_friction_coefficient"}),
    "bevel_left": Variant(
        "SunPlanetBevel", ("C", "S", "P"), "planet_to_sun_teeth_ratio", 1.5,
        lambda w, g: w["S"] - (-g * w["P"] + (1 + g) * w["C"]), ("S", "P"),
        options={"assembly_orientation": "left"}, threshold="sun_carrier_velocity_threshold",
        viscous={"S": "sun_carrier_viscous_friction_coefficient"}),
    "bevel_right": Variant(
        "SunPlanetBevel", ("C", "S", "P"), "planet_to_sun_teeth_ratio", 1.5,
        lambda w, g: w["S"] - (g * w["P"] + (1 - g) * w["C"]), ("S", "P"),
        options={"assembly_orientation": "right"}, threshold="sun_carrier_velocity_threshold",
        viscous={"S": "sun_carrier_viscous_friction_coefficient"}),
    "worm_right": Variant(
        "SunPlanetWormGear", ("C", "W", "S"), "gear_ratio", 20.0,
        lambda w, R: w["S"] - (w["W"] / R + w["C"]), ("W", "S"),
        options={"worm_thread_type": "right_handed"}, threshold="angular_velocity_threshold",
        worm="W"),
    "worm_left": Variant(
        "SunPlanetWormGear", ("C", "W", "S"), "gear_ratio", 20.0,
        lambda w, R: w["S"] - (w["W"] / -R + w["C"]), ("W", "S"),
        options={"worm_thread_type": "left_handed"}, threshold="angular_velocity_threshold",
        worm="W"),
}

LOSSY = {"friction_model": "constant_efficiency"}        # the same option in every block


SIGNALS = (("Sine", dict(amplitude=2.0, frequency=1.0, bias=0.5)),
           ("Sine", dict(amplitude=3.0, frequency=1.5, phase=0.4, bias=-0.2)),
           ("Sine", dict(amplitude=1.0, frequency=0.7, phase=1.1, bias=0.3)))


def rig(variant, drives, load=None, inertia=None, damper=None, damper_to="ground", **values):
    """The block ``g`` with a velocity source on each port of ``drives`` ({port: (signal type,
    signal values)}) and, on ``load``, an inertia and/or a damper (to ground or the carrier)."""
    model = dt.Model("rig")
    model.add("g", variant.block, **variant.values(**values))
    model.add("ground", "MechanicalRotationalReference")
    for port, (signal, signal_values) in drives.items():
        model.add(f"src_{port}", "IdealAngularVelocitySource")
        model.add(f"sig_{port}", signal, unit="rad/s", **signal_values)
        model.connect(f"sig_{port}.out", f"src_{port}.S")
        model.connect(f"src_{port}.R", f"g.{port}")
        model.connect(f"src_{port}.C", "ground.W")
    if inertia is not None:
        model.add("J", "Inertia", inertia=inertia)
        model.connect("J.I", f"g.{load}")
    if damper is not None:
        model.add("d", "RotationalDamper", damping_coefficient=damper)
        model.connect("d.R", f"g.{load}")
        model.connect("d.C", "g.C" if damper_to == "carrier" else "ground.W")
    return model


def constant(value):
    return ("Constant", dict(value=value))


def velocities(result, variant):
    return {p: result[f"g.{p}.w"] for p in variant.ports}


def port_powers(result, variant):
    return [result[f"g.{p}.t"] * result[f"g.{p}.w"] for p in variant.ports]


# ---- kinematics and ideal power ------------------------------------------------------------
@pytest.mark.parametrize("load_index", [0, 1, 2], ids=["load_C", "load_1", "load_2"])
@pytest.mark.parametrize("name", list(VARIANTS))
def test_key_constraint_and_power_conservation_of_the_ideal_mesh(name, load_index):
    variant = VARIANTS[name]
    load = variant.ports[load_index]
    drives = {p: s for p, s in zip(variant.ports, SIGNALS) if p != load}
    result = rig(variant, drives, load, inertia=0.2).simulate(
        stop_time=1.0, output_interval=0.01, **TOL)
    w = velocities(result, variant)
    scale = max(np.max(np.abs(x)) for x in w.values())
    assert np.max(np.abs(variant.key(w, variant.ratio))) < 1e-9 * scale
    powers = port_powers(result, variant)
    power_scale = np.max(np.abs(powers))
    assert power_scale > 0.1                        # the inertia is really accelerated
    assert np.max(np.abs(sum(powers))) <= 1e-9 * power_scale
    assert np.max(np.abs(result["g.power_dissipated"])) <= 1e-9 * power_scale
    assert "g.lam" in result.names
    if variant.worm is None:                         # massless: the main-axis torques cancel
        torques = sum(result[f"g.{p}.t"] for p in variant.ports)
    else:                                            # the worm's reaction is off the main axis
        torques = result["g.S.t"] + result["g.C.t"]
    assert np.max(np.abs(torques)) <= 1e-9 * max(np.max(np.abs(result[f"g.{p}.t"]))
                                                 for p in variant.ports)


@pytest.mark.parametrize("name, driven, free, expected", [
    ("sun_planet", "P", "S", -1.5),           # w_free / w_driven with the carrier held
    ("ring_planet", "P", "R", 1 / 3),
    ("planet_planet", "Po", "Pi", -0.6),
    ("bevel_left", "P", "S", -1.5),
    ("bevel_right", "P", "S", 1.5),
    ("worm_right", "W", "S", 1 / 20),         # a right-handed worm turns the sun forward
    ("worm_left", "W", "S", -1 / 20),
])
def test_directions_with_the_carrier_held(name, driven, free, expected):
    variant = VARIANTS[name]
    result = rig(variant, {"C": constant(0.0), driven: constant(2.0)}, free,
                 damper=0.1).simulate(stop_time=0.1, output_interval=0.05, **TOL)
    assert np.allclose(result[f"g.{free}.w"] / result[f"g.{driven}.w"], expected, rtol=1e-10)


# ---- meshing efficiency ---------------------------------------------------------------------
def efficiency_run(variant, direction, w_carrier=2.0, speed=10.0, **values):
    """Carrier and the driving wheel on sources, a damper to the carrier on the driven wheel
    (to ground for the worm, whose velocity is already relative).  Returns (measured
    efficiency, result): power leaving at the driven wheel over power entering at the driving
    one, both in the carrier frame."""
    first, second = variant.pair
    driving, driven = (first, second) if direction == "forward" else (second, first)
    drive_speed = speed if driving == variant.worm else w_carrier + speed
    result = rig(variant, {"C": constant(w_carrier), driving: constant(drive_speed)}, driven,
                 damper=0.5, damper_to="ground" if driven == variant.worm else "carrier",
                 **{**LOSSY, **values}).simulate(stop_time=0.1, output_interval=0.05,
                                                           **TOL)
    p_in = result[f"g.{driving}.t"] * variant.relative(result, driving)
    p_out = -result[f"g.{driven}.t"] * variant.relative(result, driven)
    assert np.all(p_in > 0.0) and np.all(p_out > 0.0)
    return p_out / p_in, result


PLANETARY = ["sun_planet", "ring_planet", "planet_planet", "bevel_left", "bevel_right"]


@pytest.mark.parametrize("direction", ["forward", "reverse"])
@pytest.mark.parametrize("name", PLANETARY)
def test_constant_efficiency_in_the_carrier_frame(name, direction):
    variant = VARIANTS[name]
    efficiency, result = efficiency_run(variant, direction, ordinary_efficiency=0.9)
    assert np.max(np.abs(efficiency - 0.9)) < 1e-3
    first, second = variant.pair
    driving = first if direction == "forward" else second
    p_in = result[f"g.{driving}.t"] * variant.relative(result, driving)
    assert np.allclose(result["g.power_dissipated"], 0.1 * p_in, rtol=1e-6)


@pytest.mark.parametrize("direction", ["forward", "reverse"])
@pytest.mark.parametrize("name", ["worm_right", "worm_left"])
def test_worm_efficiencies_given(name, direction):
    efficiency, _ = efficiency_run(VARIANTS[name], direction,
                                   friction_parametrization="efficiencies",
                                   worm_gear_efficiency=0.8, gear_worm_efficiency=0.6)
    expected = 0.8 if direction == "forward" else 0.6
    assert np.max(np.abs(efficiency - expected)) < 1e-3


def thread_efficiencies(alpha_deg, lead_deg, k):
    """The reference's thread formulas, written out here independently."""
    a, lead = math.radians(alpha_deg), math.radians(lead_deg)
    forward = (math.cos(a) - k * math.tan(lead)) / (math.cos(a) + k / math.tan(lead))
    reverse = (math.cos(a) - k / math.tan(lead)) / (math.cos(a) + k * math.tan(lead))
    return forward, reverse


@pytest.mark.parametrize("direction", ["forward", "reverse"])
def test_worm_efficiencies_from_friction_and_thread_geometry(direction):
    forward, reverse = thread_efficiencies(17.5, 20.0, 0.08)      # the page's defaults
    assert (forward, reverse) == pytest.approx(
        geometric_efficiencies(math.radians(17.5), math.radians(20.0), 0.08), rel=1e-14)
    assert forward == pytest.approx(0.78789, abs=1e-5) and reverse == pytest.approx(0.74674,
                                                                                    abs=1e-5)
    efficiency, _ = efficiency_run(VARIANTS["worm_right"], direction)
    expected = forward if direction == "forward" else reverse
    assert np.max(np.abs(efficiency - expected)) < 1e-3


def test_worm_carrier_paths_follow_the_table():
    """Carrier drives worm (sun held): eta_GW; worm drives carrier (sun held): eta_WG; sun and
    carrier turn together with the worm held: no loss."""
    variant = VARIANTS["worm_right"]
    gear = dict(friction_model="constant_efficiency", friction_parametrization="efficiencies",
                worm_gear_efficiency=0.8, gear_worm_efficiency=0.6)
    result = rig(variant, {"S": constant(0.0), "C": constant(0.5)}, "W", damper=0.2,
                 **gear).simulate(stop_time=0.1, output_interval=0.05, **TOL)
    ratio = -result["g.W.t"] * result["g.W.w"] / (result["g.C.t"] * result["g.C.w"])
    assert np.max(np.abs(ratio - 0.6)) < 1e-3
    result = rig(variant, {"S": constant(0.0), "W": constant(10.0)}, "C", damper=5.0,
                 **gear).simulate(stop_time=0.1, output_interval=0.05, **TOL)
    ratio = -result["g.C.t"] * result["g.C.w"] / (result["g.W.t"] * result["g.W.w"])
    assert np.max(np.abs(ratio - 0.8)) < 1e-3
    result = rig(variant, {"W": constant(0.0), "C": constant(3.0)}, "S", damper=2.0,
                 **gear).simulate(stop_time=0.1, output_interval=0.05, **TOL)
    assert np.allclose(result["g.S.w"], 3.0, rtol=1e-12)
    assert np.max(np.abs(result["g.power_dissipated"])) < 1e-9
    assert np.allclose(result["g.C.t"], -result["g.S.t"], rtol=1e-12)


def test_the_loss_fades_out_near_standstill():
    """Below the threshold the applied efficiency tends to one: 1 - (1 - eta) tanh(4 u/w_th)."""
    variant = VARIANTS["sun_planet"]
    threshold, eta, u = 1.0, 0.9, 0.1
    efficiency, _ = efficiency_run(variant, "forward", speed=u, w_carrier=0.0,
                                   ordinary_efficiency=eta,
                                   sun_carrier_velocity_threshold=threshold)
    expected = 1 - (1 - eta) * math.tanh(4 * u / threshold)
    assert np.allclose(efficiency, expected, rtol=1e-9)


# ---- self-locking ---------------------------------------------------------------------------
def locking_rig(**gear):
    """Carrier held; a torque of 10 N*m on the sun (with an inertia) tries to back-drive a worm
    that only has a damper."""
    model = dt.Model("lock")
    model.add("g", "SunPlanetWormGear", friction_model="constant_efficiency",
              angular_velocity_threshold=0.01, **gear)
    model.add("ground", "MechanicalRotationalReference")
    model.add("load", "IdealTorqueSource")
    model.add("T", "Constant", value=10.0, unit="N*m")
    model.add("Js", "Inertia", inertia=0.1)
    model.connect("T.out", "load.S")
    model.connect("load.R", "g.S", "Js.I")
    model.connect("load.C", "ground.W", "g.C")
    model.add("d", "RotationalDamper", damping_coefficient=0.01)
    model.connect("d.R", "g.W")
    model.connect("d.C", "ground.W")
    return model


LOCKING = {
    "negative_efficiency": dict(friction_parametrization="efficiencies",
                                worm_gear_efficiency=0.7, gear_worm_efficiency=-0.3),
    "self_locking_thread": dict(lead_angle=5.0, friction_coefficient=0.1),
    "overhauling": dict(friction_parametrization="efficiencies", worm_gear_efficiency=0.7,
                        gear_worm_efficiency=0.5),
}


@pytest.mark.parametrize("case", list(LOCKING))
def test_negative_reverse_efficiency_holds_a_back_driving_load(case):
    assert thread_efficiencies(17.5, 5.0, 0.1)[1] < 0          # that thread is self-locking
    result = locking_rig(**LOCKING[case]).simulate(stop_time=2.0, output_interval=0.1, **TOL)
    assert np.min(result["g.power_dissipated"]) >= -1e-12
    if case == "overhauling":
        # the load turns the worm: T u = power to the damper / eta, u = T eta / (d R^2)
        assert result["g.S.w"][-1] == pytest.approx(10.0 * 0.5 / (0.01 * 25 ** 2), rel=1e-6)
    else:
        assert np.max(np.abs(result["g.S.w"])) < 0.01            # below the threshold


@pytest.mark.parametrize("reverse", [-0.3, 0.5])
def test_an_overrunning_sun_load_needs_the_worm_to_be_driven_when_self_locking(reverse):
    """The worm turned by a source, the sun pushed forward by 10 N*m as it turns (power flows
    from the sun to the worm): the worm receives reverse * T/R * w_W.  With a negative
    efficiency the worm must instead be driven with |reverse| * T / R to release the train."""
    model = dt.Model("overrun")
    model.add("g", "SunPlanetWormGear", friction_model="constant_efficiency",
              friction_parametrization="efficiencies", worm_gear_efficiency=0.7,
              gear_worm_efficiency=reverse, gear_ratio=25.0)
    model.add("ground", "MechanicalRotationalReference")
    model.add("src", "IdealAngularVelocitySource")
    model.add("w", "Constant", value=50.0, unit="rad/s")
    model.connect("w.out", "src.S")
    model.connect("src.R", "g.W")
    model.connect("src.C", "ground.W", "g.C")
    model.add("load", "IdealTorqueSource")
    model.add("T", "Constant", value=10.0, unit="N*m")
    model.connect("T.out", "load.S")
    model.connect("load.R", "g.S")
    model.connect("load.C", "ground.W")
    result = model.simulate(stop_time=0.1, output_interval=0.05, **TOL)
    assert np.allclose(result["g.S.w"], 2.0, rtol=1e-12)
    sun_power = result["g.S.t"] * result["g.S.w"]
    assert np.allclose(sun_power, 20.0, rtol=1e-12)
    worm_power_in = result["g.W.t"] * result["g.W.w"]
    assert np.allclose(worm_power_in, -reverse * sun_power, rtol=1e-6)
    assert np.allclose(result["g.W.t"], -reverse * 10.0 / 25.0, rtol=1e-6)
    assert np.allclose(result["g.power_dissipated"], (1 - reverse) * sun_power, rtol=1e-6)


# ---- viscous losses, nonnegative losses, energy balance ---------------------------------------
@pytest.mark.parametrize("name", ["sun_planet", "ring_planet", "planet_planet", "bevel_right",
                                  "worm_left"])
def test_viscous_losses(name):
    variant = VARIANTS[name]
    carrier, first, second = variant.ports
    if variant.worm:
        values = {"worm_carrier_and_sun_carrier_viscous_friction_coefficients": [0.3, 0.7]}
        mu = {"W": 0.3, "S": 0.7}
    else:
        (port, parameter), = variant.viscous.items()
        values, mu = {parameter: 0.3}, {port: 0.3}
    drives = {carrier: SIGNALS[0], first: SIGNALS[1]}
    result = rig(variant, drives, second, damper=0.2, **values).simulate(
        stop_time=1.0, output_interval=0.02, **TOL)
    expected = sum(m * variant.relative(result, port) ** 2 for port, m in mu.items())
    assert np.allclose(result["g.power_dissipated"], expected, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("name", list(VARIANTS))
def test_losses_are_never_negative_and_energy_balances(name):
    """Speeds and torques change sign (through the velocity thresholds) while the gear has
    meshing and viscous losses; the network's energy bookkeeping closes."""
    variant = VARIANTS[name]
    carrier, first, second = variant.ports
    values = dict(LOSSY)
    if variant.worm:
        values["worm_carrier_and_sun_carrier_viscous_friction_coefficients"] = [0.01, 0.05]
    else:
        values[next(iter(variant.viscous.values()))] = 0.05
        values["ordinary_efficiency"] = 0.85
    values[variant.threshold] = 0.2
    drives = {carrier: SIGNALS[0], first: SIGNALS[1]}
    model = rig(variant, drives, second, inertia=0.05, damper=0.3, **values)
    result = model.simulate(stop_time=2.0, output_interval=0.01, **TOL)
    w = velocities(result, variant)
    assert np.max(np.abs(variant.key(w, variant.ratio))) < 1e-9 * max(
        np.max(np.abs(x)) for x in w.values())
    loss = result["g.power_dissipated"]
    scale = np.max(np.abs(port_powers(result, variant)))
    assert np.min(loss) >= -1e-9 * scale
    assert np.max(loss) > 1e-3 * scale
    u = variant.relative(result, variant.pair[0])
    assert np.min(u) < -0.5 and np.max(u) > 0.5     # the mesh runs both ways
    assert result.energy_balance()["relative_closure"] < 1e-6


# ---- declarations, defaults, validation -------------------------------------------------------
MESH_CHOICE = ("no_meshing_losses", ("no_meshing_losses", "constant_efficiency"))
CONSTANT = "friction_model: constant_efficiency"
TABLE = {
    "SunPlanet": {
        "ports": ["C", "P", "S"],
        "parameters": {
            "planet_to_sun_teeth_ratio": (2.0, "1", "always"),
            "friction_model": MESH_CHOICE + ("always",),
            "ordinary_efficiency": (0.98, "1", CONSTANT),
            "sun_carrier_velocity_threshold": (0.01, "rad/s", CONSTANT),
            "sun_carrier_viscous_friction_coefficient": (0.0, "N*m/(rad/s)", "always")},
    },
    "RingPlanet": {
        "ports": ["C", "P", "R"],
        "parameters": {
            "ring_to_planet_teeth_ratio": (2.0, "1", "always"),
            "friction_model": MESH_CHOICE + ("always",),
            "ordinary_efficiency": (0.98, "1", CONSTANT),
            "planet_carrier_velocity_threshold": (0.01, "rad/s", CONSTANT),
            "planet_carrier_viscous_friction_coefficient": (0.0, "N*m/(rad/s)", "always")},
    },
    "PlanetPlanet": {
        "ports": ["C", "Po", "Pi"],
        "parameters": {
            "outer_planet_to_inner_planet_teeth_ratio": (2.0, "1", "always"),
            "friction_model": MESH_CHOICE + ("always",),
            "ordinary_efficiency": (0.98, "1", CONSTANT),
            "inner_planet_carrier_velocity_threshold": (0.01, "rad/s", CONSTANT),
            "inner_planet_carrier_viscous_friction_coefficient": (0.0, "N*m/(rad/s)", "always")},
    },
    "SunPlanetBevel": {
        "ports": ["C", "P", "S"],
        "parameters": {
            "planet_to_sun_teeth_ratio": (2.0, "1", "always"),
            "assembly_orientation": ("left", ("left", "right"), "always"),
            "friction_model": MESH_CHOICE + ("always",),
            "ordinary_efficiency": (0.98, "1", CONSTANT),
            "sun_carrier_velocity_threshold": (0.01, "rad/s", CONSTANT),
            "sun_carrier_viscous_friction_coefficient": (0.0, "N*m/(rad/s)", "always")},
    },
    "SunPlanetWormGear": {
        "ports": ["C", "W", "S"],
        "parameters": {
            "gear_ratio": (25.0, "1", "always"),
            "worm_thread_type": ("right_handed", ("right_handed", "left_handed"), "always"),
            "friction_model": ("no_friction_losses", ("no_friction_losses",
                                                      "constant_efficiency"), "always"),
            "friction_parametrization": (
                "friction_coefficient_and_geometrical_parameters",
                ("friction_coefficient_and_geometrical_parameters", "efficiencies"), CONSTANT),
            "normal_pressure_angle": (17.5, "deg", CONSTANT + ", friction_parametrization: "
                                      "friction_coefficient_and_geometrical_parameters"),
            "lead_angle": (20.0, "deg", CONSTANT + ", friction_parametrization: "
                           "friction_coefficient_and_geometrical_parameters"),
            "friction_coefficient": (0.08, "1", CONSTANT + ", friction_parametrization: "
                                     "friction_coefficient_and_geometrical_parameters"),
            "worm_gear_efficiency": (0.74, "1", CONSTANT + ", friction_parametrization: "
                                     "efficiencies"),
            "gear_worm_efficiency": (0.64, "1", CONSTANT + ", friction_parametrization: "
                                     "efficiencies"),
            "angular_velocity_threshold": (0.01, "rad/s", CONSTANT),
            "worm_carrier_and_sun_carrier_viscous_friction_coefficients": (
                [0.0, 0.0], "N*m/(rad/s)", "always")},
    },
}


@pytest.mark.parametrize("type_name", list(TABLE))
def test_declarations_and_defaults_match_the_pages(type_name):
    cls = catalog.load(type_name)
    assert cls.library == "gears/planetary_subcomponents"
    assert catalog.entries()[type_name][1] == "gears/planetary_subcomponents"
    spec = TABLE[type_name]
    assert [p.name for p in cls.ports] == spec["ports"]
    assert all(p.domain.name == "rotational" for p in cls.ports)
    assert [p.name for p in cls.parameters] == list(spec["parameters"])
    block = cls("x")
    for declaration in cls.parameters:
        default, unit, visible = spec["parameters"][declaration.name]
        assert declaration.describe()["visible_when"] == visible
        if declaration.is_choice:
            assert declaration.default == default and declaration.options == unit
            assert block.values[declaration.name] == default
        else:
            assert declaration.unit == unit and declaration.default == default
    doc = cls.__doc__
    assert doc and "=" in doc and "lam" in doc


def test_angle_defaults_are_converted_to_si():
    block = catalog.load("SunPlanetWormGear")("x")
    assert block.values["normal_pressure_angle"] == pytest.approx(math.radians(17.5), rel=1e-15)
    assert block.values["lead_angle"] == pytest.approx(math.radians(20.0), rel=1e-15)
    assert block.values["worm_carrier_and_sun_carrier_viscous_friction_coefficients"] == (0, 0)


RULES = [
    ("SunPlanet", "planet_to_sun_teeth_ratio", 1.0, "must be greater than 1"),
    ("SunPlanet", "ordinary_efficiency", 0.0, "must be in (0, 1]"),
    ("SunPlanet", "ordinary_efficiency", 1.01, "must be in (0, 1]"),
    ("SunPlanet", "sun_carrier_velocity_threshold", 0.0, "must be greater than zero"),
    ("SunPlanet", "sun_carrier_viscous_friction_coefficient", -0.1,
     "must be greater than or equal to zero"),
    ("RingPlanet", "ring_to_planet_teeth_ratio", 1.0, "must be greater than 1"),
    ("RingPlanet", "ordinary_efficiency", 0.0, "must be in (0, 1]"),
    ("RingPlanet", "planet_carrier_velocity_threshold", -1.0, "must be greater than zero"),
    ("RingPlanet", "planet_carrier_viscous_friction_coefficient", -0.1,
     "must be greater than or equal to zero"),
    ("PlanetPlanet", "outer_planet_to_inner_planet_teeth_ratio", 0.0,
     "must be greater than zero"),
    ("PlanetPlanet", "ordinary_efficiency", 1.5, "must be in (0, 1]"),
    ("PlanetPlanet", "inner_planet_carrier_velocity_threshold", 0.0, "must be greater than zero"),
    ("PlanetPlanet", "inner_planet_carrier_viscous_friction_coefficient", -1.0,
     "must be greater than or equal to zero"),
    ("SunPlanetBevel", "planet_to_sun_teeth_ratio", 0.5, "must be greater than 1"),
    ("SunPlanetBevel", "ordinary_efficiency", -0.5, "must be in (0, 1]"),
    ("SunPlanetBevel", "sun_carrier_velocity_threshold", 0.0, "must be greater than zero"),
    ("SunPlanetBevel", "sun_carrier_viscous_friction_coefficient", -0.1,
     "must be greater than or equal to zero"),
    ("SunPlanetWormGear", "gear_ratio", 0.0, "must be greater than zero"),
    ("SunPlanetWormGear", "normal_pressure_angle", 0.0,
     "must be greater than 0 and less than 90 deg"),
    ("SunPlanetWormGear", "normal_pressure_angle", 90.0,
     "must be greater than 0 and less than 90 deg"),
    ("SunPlanetWormGear", "lead_angle", 0.0, "must be greater than zero"),
    ("SunPlanetWormGear", "friction_coefficient", 0.0, "must be greater than zero"),
    ("SunPlanetWormGear", "worm_gear_efficiency", 0.0, "must be in (0, 1)"),
    ("SunPlanetWormGear", "worm_gear_efficiency", 1.0, "must be in (0, 1)"),
    ("SunPlanetWormGear", "gear_worm_efficiency", 1.0, "must be in (-1, 1)"),
    ("SunPlanetWormGear", "gear_worm_efficiency", -1.0, "must be in (-1, 1)"),
    ("SunPlanetWormGear", "angular_velocity_threshold", 0.0, "must be greater than zero"),
    ("SunPlanetWormGear", "worm_carrier_and_sun_carrier_viscous_friction_coefficients",
     [0.0, -0.1], "must be greater than or equal to zero (element 2)"),
    ("SunPlanetWormGear", "worm_carrier_and_sun_carrier_viscous_friction_coefficients",
     [0.0, 0.1, 0.2], "needs 2 elements, got 3"),
]


@pytest.mark.parametrize("type_name, parameter, value, text", RULES)
def test_validation_rules_name_block_and_parameter(type_name, parameter, value, text):
    model = dt.Model("bad")
    with pytest.raises(dt.ParameterError) as error:
        model.add("x", type_name, **{parameter: value})
    message = str(error.value)
    assert f"{type_name} block 'x', parameter '{parameter}'" in message
    assert text in message


@pytest.mark.parametrize("type_name, parameter, value", [
    ("SunPlanetBevel", "assembly_orientation", "up"),
    ("SunPlanetWormGear", "worm_thread_type", "right"),
    ("SunPlanetWormGear", "friction_parametrization", "geometry"),
    ("RingPlanet", "friction_model", "constant"),
])
def test_unknown_options_are_rejected(type_name, parameter, value):
    with pytest.raises(dt.ParameterError, match="is not an option"):
        dt.Model("bad").add("x", type_name, **{parameter: value})


def compile_alone(type_name, **values):
    """Check a network of the block with its carrier held and an inertia on each other port."""
    model = dt.Model("alone")
    model.add("x", type_name, **values)
    model.add("ground", "MechanicalRotationalReference")
    model.connect("ground.W", "x.C")
    for port in catalog.load(type_name).ports[1:]:
        model.add(f"J{port.name}", "Inertia")
        model.connect(f"J{port.name}.I", f"x.{port.name}")
    return model.check()


@pytest.mark.parametrize("lead, k, text", [
    (90.0, 0.08, "Lead angle must be less than 90 deg, got 90 deg"),
    (120.0, 0.08, "Lead angle must be less than 90 deg"),
    (80.0, 0.2, "the worm-gear efficiency (cos a - k tan l)/(cos a + k/tan l) is"),
])
def test_worm_thread_geometry_is_checked(lead, k, text):
    parameter = "lead_angle" if lead >= 90 else "friction_coefficient"
    with pytest.raises(dt.ParameterError) as error:
        compile_alone("SunPlanetWormGear", friction_model="constant_efficiency", lead_angle=lead,
                      friction_coefficient=k)
    message = str(error.value)
    assert f"SunPlanetWormGear block 'x', parameter '{parameter}'" in message
    assert text in message


HIDDEN = [
    ("SunPlanet", {"ordinary_efficiency": 0.9}, "ordinary_efficiency", CONSTANT),
    ("SunPlanet", {"sun_carrier_velocity_threshold": 0.1}, "sun_carrier_velocity_threshold",
     CONSTANT),
    ("RingPlanet", {"ordinary_efficiency": 0.9}, "ordinary_efficiency", CONSTANT),
    ("RingPlanet", {"planet_carrier_velocity_threshold": 0.1},
     "planet_carrier_velocity_threshold", CONSTANT),
    ("PlanetPlanet", {"ordinary_efficiency": 0.9}, "ordinary_efficiency", CONSTANT),
    ("PlanetPlanet", {"inner_planet_carrier_velocity_threshold": 0.1},
     "inner_planet_carrier_velocity_threshold", CONSTANT),
    ("SunPlanetBevel", {"ordinary_efficiency": 0.9}, "ordinary_efficiency", CONSTANT),
    ("SunPlanetBevel", {"sun_carrier_velocity_threshold": 0.1},
     "sun_carrier_velocity_threshold", CONSTANT),
    ("SunPlanetWormGear", {"friction_parametrization": "efficiencies"},
     "friction_parametrization", CONSTANT),
    ("SunPlanetWormGear", {"angular_velocity_threshold": 0.1}, "angular_velocity_threshold",
     CONSTANT),
    ("SunPlanetWormGear", {"lead_angle": 10.0}, "lead_angle", CONSTANT),
    ("SunPlanetWormGear", {"friction_model": "constant_efficiency",
                           "friction_parametrization": "efficiencies", "lead_angle": 10.0},
     "lead_angle", "friction_parametrization: friction_coefficient_and_geometrical_parameters"),
    ("SunPlanetWormGear", {"friction_model": "constant_efficiency",
                           "normal_pressure_angle": 20.0, "friction_parametrization":
                           "efficiencies"}, "normal_pressure_angle",
     "friction_parametrization: friction_coefficient_and_geometrical_parameters"),
    ("SunPlanetWormGear", {"friction_model": "constant_efficiency",
                           "friction_parametrization": "efficiencies",
                           "friction_coefficient": 0.1}, "friction_coefficient",
     "friction_parametrization: friction_coefficient_and_geometrical_parameters"),
    ("SunPlanetWormGear", {"friction_model": "constant_efficiency",
                           "worm_gear_efficiency": 0.5}, "worm_gear_efficiency",
     "friction_parametrization: efficiencies"),
    ("SunPlanetWormGear", {"gear_worm_efficiency": 0.5}, "gear_worm_efficiency",
     CONSTANT + ", friction_parametrization: efficiencies"),
]


@pytest.mark.parametrize("type_name, values, parameter, needed", HIDDEN)
def test_hidden_parameters_cannot_be_set(type_name, values, parameter, needed):
    with pytest.raises(dt.ParameterError) as error:
        compile_alone(type_name, **values)
    message = str(error.value)
    assert f"{type_name} block 'x', parameter '{parameter}'" in message
    assert "is hidden by the current options" in message
    assert needed in message


@pytest.mark.parametrize("type_name, values", [
    ("SunPlanet", {"friction_model": "constant_efficiency", "ordinary_efficiency": 0.9,
                   "sun_carrier_velocity_threshold": 0.1}),
    ("SunPlanetWormGear", {"friction_model": "constant_efficiency",
                           "friction_parametrization": "efficiencies",
                           "worm_gear_efficiency": 0.9, "gear_worm_efficiency": -0.2,
                           "angular_velocity_threshold": 0.1}),
    ("SunPlanetWormGear", {"friction_model": "constant_efficiency", "lead_angle": 5.0,
                           "normal_pressure_angle": 20.0, "friction_coefficient": 0.1}),
])
def test_visible_parameters_can_be_set(type_name, values):
    assert compile_alone(type_name, **values)["blocks"] == 4
