"""``drivetrain update``: first-generation (format_version 1) models and libraries -> format 2.

    drivetrain update OLD.yaml -o NEW.yaml [--library OLD_LIB.yaml=NEW_LIB.yaml ...]

A first-generation file uses the first-generation block vocabulary (``V1_TYPES`` below, described
for users in docs/guide/update.md).  The conversion is data-driven: each first-generation type
has one ``V1Type`` entry that says which second-generation block(s) replace it, how its
parameters are renamed or recomputed, how its ports map, which reference block it needs and
which of its normalised, unitless signal inputs get a ``Gain`` adapter carrying the unit of the
second-generation port.  A few types are structural rather than blocks (``special``): the
Driveline Environment becomes the ``simulation:`` section, the Initial Condition sets the initial
velocity of the inertias on its node, the Rotational Coupling merges its two nodes, the Shared
Environment disappears and the Variable Ratio Gear has no equivalent (an error).

The first-generation Transmission Templates are a library this module knows
(``examples/first_generation/TransmissionTemplates.yaml``, first-generation blocks): a block
``type: TransmissionTemplates.NAME`` becomes a subsystem of second-generation blocks without
``--library``, with the inner parameters the block sets as ``<inner block>.<parameter>``.

Pure functions: ``convert_model(data, ...)`` and ``convert_library(data, ...)`` take and return
plain data and a list of warnings; ``update_file`` reads, converts, validates (the result is read
by the normal model-file reader before it is written) and writes the new file atomically.
"""

import dataclasses
import difflib
import math
import os
import pathlib
import re
import tempfile

from .errors import ModelError

NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
TEMPLATES = "TransmissionTemplates"
TEMPLATES_FILE = pathlib.Path(__file__).resolve().parent / "examples" / "first_generation" / \
    f"{TEMPLATES}.yaml"

# v2 physical-signal blocks: the first-generation file uses them for its (Simulink) signals,
# unchanged.
SIGNAL_TYPES = ("Constant", "Step", "Ramp", "Sine", "Pulse", "TimeTable", "Expression", "Gain",
                "Add", "Product", "Divide", "Saturation", "Abs", "Lookup1D", "FirstOrderLag",
                "Integrator")


class UpdateError(ModelError):
    """Problems of a first-generation file; ``problems`` holds one line per problem."""

    def __init__(self, problems):
        problems = list(problems)
        super().__init__("\n".join(problems))
        self.problems = problems


# ---- the first-generation vocabulary --------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class P:
    """A first-generation parameter: default unit, default, and what it becomes.

    ``to``: the v2 parameter it is copied to (its value converted from ``unit``); None when it is
    only used by the type's ``compute`` function or is ``dropped`` (no counterpart: a warning).
    ``kind``: number, table (list of [x, y] rows), choice (``options``) or flag (true/false).
    ``alias``: the parameter's first-generation programmatic name, accepted too.
    """
    unit: str = "1"
    default: object = None
    to: object = None
    kind: str = "number"
    options: tuple = ()
    dropped: bool = False
    alias: str = ""


@dataclasses.dataclass(frozen=True)
class Adapter:
    """A unitless first-generation signal input meeting a v2 port that carries ``unit``:
    a Gain (``scale``, a number or a function of the block's SI parameter values) in between."""
    port: str
    unit: str
    scale: object = 1.0


@dataclasses.dataclass(frozen=True)
class V1Type:
    title: str                       # the first-generation block's title
    target: str = ""                 # the v2 block type ("" for structural types)
    ports: dict = dataclasses.field(default_factory=dict)      # v1 port -> v2 port
    adapters: dict = dataclasses.field(default_factory=dict)   # v1 signal input -> Adapter
    params: dict = dataclasses.field(default_factory=dict)     # v1 parameter -> P
    fixed: dict = dataclasses.field(default_factory=dict)      # v2 parameters always written
    reference: str = ""              # v2 port grounded by an added MechanicalRotationalReference
    passthrough: bool = False        # parameters are the v2 block's own (exact equivalents)
    special: str = ""                # environment, shared, initial, coupling, missing
    compute: object = None           # function(SI values) -> extra v2 parameters
    note: str = ""                   # what it becomes, for the guide


def _clutch_parameters(si):
    """Controllable Friction Clutch -> Disk Friction Clutch (the reference's recipe): the gain
    Fmax/A turns the normalised pressure into Pa; the threshold is Fmax/A times the normalised
    one; a constant mu table gives a fixed coefficient, any other a table lookup."""
    scale = si["peak_normal_force"] / CLUTCH_PISTON_AREA
    table = si["kinetic_friction_coefficient_table"]
    speeds = [row[0] for row in table]
    mus = [row[1] for row in table]
    factor = si["static_friction_peak_factor"]
    out = {"engagement_threshold_pressure":
           _number(scale * si["engagement_threshold_for_normalized_pressure"])}
    if len(set(mus)) == 1:
        out["kinetic_friction_coefficient"] = _number(mus[0])
    else:
        out["friction_model"] = "table_lookup_kinetic_friction_coefficient"
        out["kinetic_friction_coefficient_relative_velocity_vector"] = [_number(v) for v in speeds]
        out["kinetic_friction_coefficient_vector"] = [_number(m) for m in mus]
    out["static_friction_coefficient"] = _number(factor * mus[0])
    return out


def _clutch_pressure_scale(si):
    return si["peak_normal_force"] / CLUTCH_PISTON_AREA


CLUTCH_PISTON_AREA = 0.001  # m^2, the Disk Friction Clutch's default piston area

_TOLERANCE_FLAGS = {
    "use_automatic_clutch_velocity_tolerance_for_variable_step_solvers":
        P(kind="flag", default=False, dropped=True, alias="UseAutomaticVelocityTolerance"),
    "use_default_clutch_velocity_tolerance_from_the_driveline_environment_block":
        P(kind="flag", default=False, dropped=True, alias="UseDefaultVelocityTolerance"),
}
_ENGINE = dict(
    ports={"F": "F", "T": "T", "P": "P"}, reference="B",
    params={"maximum_power": P("kW", 150, "maximum_power"),
            "speed_at_maximum_power": P("rpm", 4500, "speed_at_maximum_power"),
            "maximum_speed": P("rpm", 6000, "maximum_speed"),
            "stall_speed": P("rpm", 500, "stall_speed")})
_GROUNDED = "F"  # the one driveline port of an implicitly grounded first-generation block

V1_TYPES = {
    "ControllableFrictionClutch": V1Type(
        "Controllable Friction Clutch", "DiskFrictionClutch",
        ports={"B": "B", "F": "F"},
        adapters={"P": Adapter("P", "Pa", _clutch_pressure_scale)},
        params={
            "number_of_friction_surfaces": P("1", 4, "number_of_friction_surfaces"),
            "effective_radius": P("mm", 130, "effective_torque_radius"),
            "peak_normal_force": P("N", 1000),
            "kinetic_friction_coefficient_table": P("1", [[0, 0.3], [1, 0.3]], kind="table"),
            "static_friction_peak_factor": P("1", 1.1),
            "engagement_threshold_for_normalized_pressure": P("1", 1e-4),
            "clutch_velocity_tolerance": P("rad/s", 0.001, "clutch_velocity_tolerance"),
        },
        fixed={"engagement_piston_area": CLUTCH_PISTON_AREA},
        compute=_clutch_parameters,
        note="Disk Friction Clutch with piston area 0.001 m^2; P through a Gain Fmax/A (Pa)"),
    "FundamentalFrictionClutch": V1Type(
        "Fundamental Friction Clutch", "FundamentalFrictionClutch",
        ports={"B": "B", "F": "F", "S": "S", "M": "M"},
        adapters={"tK": Adapter("tK", "N*m"), "t+": Adapter("t+", "N*m"),
                  "t-": Adapter("t-", "N*m")},
        params={"clutch_velocity_tolerance": P("rad/s", 0.001, "clutch_velocity_tolerance"),
                **_TOLERANCE_FLAGS},
        note="Fundamental Friction Clutch; tK, t+, t- through Gains (N*m)"),
    "TorqueConverter": V1Type(
        "Torque Converter", "TorqueConverter", ports={"I": "I", "T": "T"},
        params={"speed_ratio_vector": P("1", [0, 0.5, 0.9], "speed_ratio_vector", "vector"),
                "torque_ratio_vector": P("1", [2, 1.5, 1], "torque_ratio_vector", "vector"),
                "capacity_factor_vector": P("rad/s/(N*m)^0.5", [12, 13, 18],
                                            "capacity_factor_vector", "vector")},
        note="Torque Converter"),
    "TorsionalSpringDamper": V1Type(
        "Torsional Spring-Damper", "TorsionalSpringDamper", ports={"F": "R", "B": "C"},
        params={"spring_stiffness": P("N*m/rad", 1000, "restoring_spring_stiffness"),
                "damping_coefficient": P("N*m/(rad/s)", 10, "viscous_friction_coefficient"),
                "initial_deformation": P("rad", 0, "initial_deformation")},
        note="Torsional Spring-Damper (F -> R, B -> C)"),
    "DieselEngine": V1Type("Diesel Engine", "GenericEngine", fixed={"engine_type": "diesel"},
                           note="Generic Engine, diesel, B grounded", **_ENGINE),
    "GasolineEngine": V1Type("Gasoline Engine", "GenericEngine",
                             fixed={"engine_type": "spark_ignition"},
                             note="Generic Engine, spark ignition, B grounded", **_ENGINE),
    "Tire": V1Type(
        "Tire", "TireMagicFormula", ports={"A": "A", "H": "H", "S": "S"},
        adapters={"N": Adapter("N", "N")},
        params={"rated_vertical_load": P("N", 3000, "rated_vertical_load"),
                "peak_longitudinal_force_at_rated_load":
                    P("N", 3500, "peak_longitudinal_force_at_rated_load"),
                "slip_at_peak_force_at_rated_load":
                    P("percent", 10, "slip_at_peak_force_at_rated_load"),
                "tire_radius": P("m", 0.3, "rolling_radius"),
                "relaxation_length_at_rated_load": P("m", 0.5, dropped=True, alias="sigma_k")},
        note="Tire (Magic Formula), peak force and slip; N through a Gain (N)"),
    "LongitudinalVehicleDynamics": V1Type(
        "Longitudinal Vehicle Dynamics", "VehicleBody",
        ports={"H": "H", "V": "V", "NF": "NF", "NR": "NR"},
        adapters={"W": Adapter("W", "m/s"), "beta": Adapter("beta", "rad")},
        passthrough=True, note="Vehicle Body; W and beta through Gains (m/s, rad)"),
    "DrivelineEnvironment": V1Type(
        "Driveline Environment", special="environment", ports={"D": ""},
        params={"simulation_mode": P(kind="choice", default="variable_step",
                                     options=("variable_step", "fixed_step")),
                "fixed_step_size": P("s", 1e-3),
                "default_clutch_velocity_tolerance":
                    P("rad/s", 0.001, dropped=True, alias="DefaultClutchVelocityTolerance"),
                "use_automatic_clutch_velocity_tolerance_for_variable_step_solvers":
                    P(kind="flag", default=False, dropped=True,
                      alias="DefaultUseAutoClutchVelocityTolerance")},
        note="the simulation: section (solver, fixed_step); no block"),
    "SharedEnvironment": V1Type("Shared Environment", special="shared", ports={"D": ""},
                                note="nothing: a v2 model has one simulation section"),
    "Housing": V1Type("Housing", "MechanicalRotationalReference", ports={"H": "W"},
                      note="Mechanical Rotational Reference"),
    "HardStop": V1Type(
        "Hard Stop", "RotationalHardStop", ports={"F": "R", "B": "C"},
        params={"upper_bound": P("rad", 0.1, "upper_bound"),
                "lower_bound": P("rad", -0.1, "lower_bound"),
                "contact_stiffness": P("N*m/rad", 1e6, "contact_stiffness"),
                "contact_damping": P("N*m/(rad/s)", 0.1, "contact_damping")},
        note="Rotational Hard Stop (F -> R, B -> C)"),
    "Inertia": V1Type("Inertia", "Inertia", ports={"I": "I"},
                      params={"inertia": P("kg*m^2", 0.01, "inertia")},
                      note="Inertia (initial velocity from an Initial Condition on its node)"),
    "IdealTorqueSensor": V1Type("Ideal Torque Sensor", "IdealTorqueSensor",
                                ports={"B": "R", "F": "C", "T": "T"},
                                note="Ideal Torque Sensor (B -> R, F -> C)"),
    "TorqueActuator": V1Type(
        "Torque Actuator", "IdealTorqueSource", ports={_GROUNDED: "R"}, reference="C",
        adapters={"S": Adapter("S", "N*m")},
        note="Ideal Torque Source + Mechanical Rotational Reference; S through a Gain (N*m)"),
    "MotionActuator": V1Type(
        "Motion Actuator", "IdealAngularVelocitySource", ports={_GROUNDED: "R"}, reference="C",
        adapters={"S": Adapter("S", "rad/s")},
        note="Ideal Angular Velocity Source + Mechanical Rotational Reference; S through a "
             "Gain (rad/s)"),
    "MotionSensor": V1Type(
        "Motion Sensor", "IdealRotationalMotionSensor", ports={_GROUNDED: "R", "W": "W",
                                                               "A": "A"},
        reference="C", note="Ideal Rotational Motion Sensor + Mechanical Rotational Reference"),
    "InitialCondition": V1Type(
        "Initial Condition", special="initial", ports={"I": ""},
        params={"initial_velocity": P("rad/s", 0)},
        note="the initial_velocity of the inertias on its node; no block"),
    "RotationalCoupling": V1Type("Rotational Coupling", special="coupling",
                                 ports={"B": "", "F": ""},
                                 note="a plain connection: its two nodes become one"),
    "VariableRatioGear": V1Type(
        "Variable Ratio Gear", special="missing", ports={"B": "", "F": "", "r": ""},
        params={"include_coriolis_acceleration": P(kind="flag", default=False, dropped=True,
                                                   alias="Coriolis")},
        note="no second-generation equivalent: an error (use VariableRatioTransmission)"),
}
for _gear, _title in (("SimpleGear", "Simple Gear"), ("PlanetaryGear", "Planetary Gear"),
                      ("RingPlanet", "Ring-Planet"), ("Differential", "Differential"),
                      ("WormGear", "Worm Gear")):
    V1_TYPES[_gear] = V1Type(_title, _gear, passthrough=True,
                             note=f"{_gear} (exact equivalent)")


# ---- helpers --------------------------------------------------------------------------------
def _number(value):
    value = float(value)
    return int(value) if value.is_integer() and abs(value) < 1e15 else value


def _close(name, candidates, n=3):
    found = difflib.get_close_matches(str(name), list(candidates), n=n) or [
        c for c in candidates if str(name) in c][:n]
    return f"; did you mean {', '.join(found)}?" if found else ""


@dataclasses.dataclass
class _V2Info:
    ports: tuple
    params: dict  # name -> default unit (None for choices/text)


_V2_CACHE = {}


def _v2(type_name):
    """Ports and parameters (with default units) of a v2 block type."""
    if type_name not in _V2_CACHE:
        from .library import catalog

        cls = catalog.load(type_name, "update")
        params = {}
        for declaration in getattr(cls, "parameters", ()):
            info = declaration.describe()
            params[info["name"]] = info.get("unit") if info.get("kind") not in (
                "choice", "text") else None
        _V2_CACHE[type_name] = _V2Info(tuple(p.name for p in cls.ports), params)
    return _V2_CACHE[type_name]


def _v1_ports(spec):
    if spec.passthrough:
        return {p: p for p in _v2(spec.target).ports} | dict(spec.ports) | {
            k: a.port for k, a in spec.adapters.items()}
    return dict(spec.ports) | {k: a.port for k, a in spec.adapters.items()}


class _Lines:
    """Line numbers of the keys of a YAML file (for messages like dt.load's)."""

    def __init__(self, path):
        self.lines = {}
        try:
            import yaml

            from .modelfile import _yaml_loader

            node = yaml.compose(pathlib.Path(path).read_text(encoding="utf-8-sig"),
                                Loader=_yaml_loader())
        except Exception:  # JSON or anything the reader reports itself
            return
        self._walk(node, ())

    def _walk(self, node, where):
        import yaml

        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                if isinstance(key, yaml.ScalarNode):
                    self.lines[where + (key.value,)] = key.start_mark.line + 1
                    self._walk(value, where + (key.value,))
        elif isinstance(node, yaml.SequenceNode):
            for number, item in enumerate(node.value, start=1):
                self.lines[where + (number,)] = item.start_mark.line + 1
                self._walk(item, where + (number,))

    def get(self, *key):
        return self.lines.get(tuple(key))


class _Context:
    """What one conversion collects: problems, warnings, line numbers, library subsystems."""

    def __init__(self, source, lines=None, libraries=None):
        self.source = source
        self.lines = lines
        self.libraries = libraries or {}   # old library name -> {subsystem: v2 body}
        self.problems = []
        self.warnings = []
        self.used = {}                     # v2 subsystem name -> body (copied from libraries)
        self.settings = {}                 # simulation settings of environments in subsystems

    def where(self, key, text):
        line = self.lines.get(*key) if key and self.lines else None
        return f"{self.source}, line {line}" if line else self.source, text

    def fail(self, key, text):
        place, text = self.where(key, text)
        self.problems.append(f"{place}: {text}")

    def warn(self, key, text):
        place, text = self.where(key, text)
        self.warnings.append(f"{place}: warning: {text}")


# ---- one network (a model's or a subsystem's blocks, connections and ports) -----------------
class _Network:
    def __init__(self, ctx, section, blocks, connections, ports, local_types, inside=""):
        self.ctx, self.section = ctx, section      # section: key path for line numbers
        self.raw_blocks = blocks
        self.raw_connections = connections
        self.raw_ports = ports
        self.local = local_types                   # subsystem names usable as types here
        self.inside = inside                       # "subsystem 'X': " prefix of messages
        self.blocks = {}                           # v2 name -> body
        self.kinds = {}                            # v1 name -> V1Type | "signal" | "sub"
        self.settings = {}                         # from Driveline Environments
        self.initial = {}                          # Initial Condition name -> SI velocity
        self.extra = []                            # connections added (adapters, references)
        self.adapters = {}                         # (block, v1 port) -> adapter name
        self.pending = {}                          # (block, v1 port) -> (Adapter, scale)
        self.port_map = {}                         # (block, v1 port) -> "v2block.port"
        self.sub_ports = {}                        # block using a subsystem -> its port names

    def fail(self, key, text):
        self.ctx.fail(self.section + key, self.inside + text)

    def warn(self, key, text):
        self.ctx.warn(self.section + key, self.inside + text)

    def unique(self, wanted):
        name, number = wanted, 2
        while name in self.blocks or name in (self.raw_blocks or {}):
            name, number = f"{wanted}{number}", number + 1
        return name

    # -- blocks --
    def convert_blocks(self):
        blocks = self.raw_blocks
        if not isinstance(blocks, dict) or not blocks:
            self.fail(("blocks",), "expected a mapping of block names to blocks")
            return
        for name, body in blocks.items():
            key = ("blocks", name)
            if not isinstance(name, str) or not NAME.fullmatch(name):
                self.fail(key, f"{name!r} is not a valid block name; use letters, digits and _, "
                               "not starting with a digit")
                continue
            if not isinstance(body, dict) or not isinstance(body.get("type"), str):
                self.fail(key, f"block {name!r}: expected a mapping with 'type' and parameters")
                continue
            self.block(name, body, key)

    def block(self, name, body, key):
        type_name = body["type"]
        values = {k: v for k, v in body.items() if k != "type"}
        if type_name in SIGNAL_TYPES:
            self.kinds[name] = "signal"
            self.blocks[name] = dict(body)
            return
        if type_name in self.local or "." in type_name:
            self.subsystem_use(name, type_name, values, key)
            return
        spec = V1_TYPES.get(type_name)
        if spec is None:
            self.fail(key, f"block {name!r}: unknown first-generation block type "
                           f"{type_name!r}"
                           f"{_close(type_name, list(V1_TYPES) + list(SIGNAL_TYPES))}"
                           " (docs/guide/update.md lists the first-generation types)")
            return
        if spec.special == "missing":
            self.fail(key, f"block {name!r}: {spec.title} ({type_name}) has no second-generation "
                           "equivalent or replacement; replace it by hand, e.g. with a "
                           "VariableRatioTransmission block, then convert again")
            return
        si = self.parameters(name, spec, values, key)
        if si is None:
            return
        self.kinds[name] = spec
        if spec.special == "environment":
            self.environment(name, si, key)
            return
        if spec.special == "initial":
            self.initial[name] = si["initial_velocity"]
            return
        if spec.special:
            return  # shared environment, rotational coupling: no block
        out = {"type": spec.target}
        out.update(spec.fixed)
        if spec.passthrough:
            out.update(values)
        else:
            for pname, param in spec.params.items():
                if param.to and pname in values:
                    out[param.to] = self.value_for(spec.target, param, values[pname])
            if spec.compute:
                out.update(spec.compute(si))
        self.blocks[name] = out
        for v1_port, v2_port in _v1_ports(spec).items():
            if v1_port not in spec.adapters:
                self.port_map[(name, v1_port)] = f"{name}.{v2_port}"
        if spec.reference:
            ref = self.unique(f"{name}_reference")
            self.blocks[ref] = {"type": "MechanicalRotationalReference"}
            self.extra.append([f"{name}.{spec.reference}", f"{ref}.W"])
        for v1_port, adapter in spec.adapters.items():
            scale = adapter.scale(si) if callable(adapter.scale) else adapter.scale
            self.pending[(name, v1_port)] = (adapter, scale)

    def adapter(self, block, v1_port):
        """The Gain between a first-generation signal and the v2 port (made when connected)."""
        if (block, v1_port) not in self.adapters:
            adapter, scale = self.pending[(block, v1_port)]
            suffix = {"+": "_plus", "-": "_minus"}.get(v1_port[-1], "")
            gain = self.unique(f"{block}_{re.sub(r'[^A-Za-z0-9]', '', v1_port)}{suffix}_signal")
            self.blocks[gain] = {"type": "Gain", "gain": _number(scale), "unit": adapter.unit}
            self.adapters[(block, v1_port)] = gain
            self.extra.append([f"{gain}.out", f"{block}.{adapter.port}"])
        return self.adapters[(block, v1_port)]

    def value_for(self, target, param, value):
        """The v1 value written for v2: a bare number gets the v1 unit when v2's differs."""
        if param.kind == "choice" or isinstance(value, (str, dict)):
            return value
        v2_unit = _v2(target).params.get(param.to)
        if v2_unit is None or _same_unit(v2_unit, param.unit):
            return value
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return f"{value!r} {param.unit}"  # e.g. "90 kW"
        return {"value": value, "unit": param.unit}

    def parameters(self, name, spec, values, key):
        """The block's parameter values in SI (defaults filled in); None after a problem."""
        if spec.passthrough:
            known = _v2(spec.target).params
            bad = [k for k in values if k not in known]
            for k in bad:
                self.fail(key + (k,), f"block {name!r} ({spec.target}): unknown parameter "
                                      f"{k!r}{_close(k, known)}; 'drivetrain describe "
                                      f"{spec.target}' lists its parameters")
            return None if bad else {}
        aliases = {p.alias: n for n, p in spec.params.items() if p.alias}
        given = {}  # parameter -> the key the file used (its line number)
        for k in list(values):
            if k in aliases:
                values[aliases[k]] = values.pop(k)
                given[aliases[k]] = k
        si, ok = {}, True
        for k in values:
            if k not in spec.params:
                valid = ", ".join(spec.params) or "none"
                self.fail(key + (k,), f"block {name!r} ({spec.title}): unknown parameter "
                                      f"{k!r}{_close(k, spec.params)}; valid: {valid}")
                ok = False
        for pname, param in spec.params.items():
            value = values.get(pname, param.default)
            where = f"block {name!r}, parameter {pname!r}"
            try:
                si[pname] = _si_value(param, value, where)
            except ModelError as error:
                self.fail(key + (given.get(pname, pname),), f"{error.args[0]}")
                ok = False
                continue
            if param.dropped and pname in values:
                self.warn(key + (given.get(pname, pname),),
                          f"block {name!r} ({spec.title}): parameter {pname!r} "
                                          "has no second-generation counterpart and is dropped")
        return si if ok else None

    def environment(self, name, si, key):
        settings = {"solver": "fixed" if si["simulation_mode"] == "fixed_step" else "variable"}
        if si["simulation_mode"] == "fixed_step":
            settings["fixed_step"] = _number(si["fixed_step_size"])
        for setting, value in settings.items():
            if setting in self.settings and self.settings[setting] != value:
                self.fail(key, f"block {name!r}: Driveline Environment sets {setting} to "
                               f"{value!r}, another one to {self.settings[setting]!r}; a model "
                               "has one simulation section")
            self.settings.setdefault(setting, value)

    def subsystem_use(self, name, type_name, values, key):
        library, _, sub = type_name.partition(".")
        if library == TEMPLATES and library not in self.ctx.libraries:
            self.template_use(name, sub, values, key)
            return
        if values:
            self.fail(key, f"block {name!r}: a library or subsystem block takes no parameters; "
                           f"got {', '.join(map(repr, values))}")
            return
        if "." in type_name:
            library, _, sub = type_name.partition(".")
            if library not in self.ctx.libraries:
                known = list(self.ctx.libraries)
                self.fail(key, f"block {name!r}: type {type_name!r} is a block of the "
                               f"first-generation library {library!r}, which was not given; "
                               f"convert the library first ('drivetrain update OLD_LIB.yaml -o "
                               f"NEW_LIB.yaml') and pass --library OLD_LIB.yaml=NEW_LIB.yaml"
                               + (f" (libraries given: {', '.join(known)})" if known else ""))
                return
            converted = self.ctx.libraries[library]
            if sub not in converted:
                self.fail(key, f"block {name!r}: library {library!r} has no subsystem {sub!r}"
                               f"{_close(sub, converted)}")
                return
            new_type = _copy_library_subsystem(self.ctx, library, sub)
            ports = converted[sub].get("ports") or {}
        else:
            new_type = type_name
            ports = self.local[type_name]
        self.kinds[name] = "sub"
        self.sub_ports[name] = set(ports)
        self.blocks[name] = {"type": new_type}

    def template_use(self, name, template, values, key):
        """A Transmission Template: its first-generation subsystem, with the inner parameters
        the block sets, converted into a model subsystem of its own."""
        templates = _template_library()
        if template not in templates:
            self.fail(key, f"block {name!r}: {TEMPLATES} has no template {template!r}"
                           f"{_close(template, templates)}; templates: {', '.join(templates)}")
            return
        body = dict(templates[template])
        body["blocks"] = {b: dict(v) for b, v in body["blocks"].items()}
        for setting, value in values.items():
            inner, _, parameter = str(setting).partition(".")
            if inner not in body["blocks"] or not parameter:
                self.fail(key + (setting,), f"block {name!r}: {setting!r} is not "
                          f"'<inner block>.<parameter>' of template {template!r}; inner blocks: "
                          f"{', '.join(body['blocks'])}")
                return
            body["blocks"][inner][parameter] = value
        new_type = f"{TEMPLATES}_{template}" + (f"_{name}" if values else "")
        ctx = _Context(f"{self.ctx.source}: block {name!r} ({TEMPLATES}.{template})")
        converted, _ = _network(ctx, (), body, {})
        self.ctx.problems.extend(ctx.problems)
        self.ctx.warnings.extend(ctx.warnings)
        if ctx.problems:
            return
        self.ctx.used[new_type] = converted
        self.kinds[name] = "sub"
        self.sub_ports[name] = set(converted.get("ports") or {})
        self.blocks[name] = {"type": new_type}

    # -- connections --
    def endpoint(self, text, key):
        """(block, port) of a connection end; None after a problem."""
        if not isinstance(text, str) or "." not in text:
            self.fail(key, f"a connection end is 'block.PORT', got {text!r}")
            return None
        block, port = text.split(".", 1)
        if block not in (self.raw_blocks or {}):
            self.fail(key, f"no block {block!r}{_close(block, self.raw_blocks or {})}")
            return None
        kind = self.kinds.get(block)
        if kind is None:
            return None  # the block's own problem is reported already
        if isinstance(kind, V1Type):
            ports = _v1_ports(kind)
            if port not in ports:
                self.fail(key, f"block {block!r} ({kind.title}) has no port {port!r}"
                               f"{_close(port, ports)}; ports: {', '.join(ports)}")
                return None
        elif kind == "sub" and port not in self.sub_ports[block]:
            self.fail(key, f"block {block!r} has no port {port!r}"
                           f"{_close(port, self.sub_ports[block])}")
            return None
        return block, port

    def token(self, end):
        """Connection ends of one Rotational Coupling are one point (it merges its nodes)."""
        kind = self.kinds.get(end[0])
        if isinstance(kind, V1Type) and kind.special == "coupling":
            return (end[0], "*")
        return end

    def convert_connections(self):
        data = self.raw_connections or []
        if not isinstance(data, list):
            self.fail(("connections",), "expected a list of connections (each a list of "
                                        "'block.PORT')")
            return []
        nodes = []
        for number, line in enumerate(data, start=1):
            key = ("connections", number)
            if not isinstance(line, list):
                self.fail(key, f"connection {number}: a connection is a list of ports like "
                               "[a.B, b.F]")
                continue
            ends = [self.endpoint(text, key) for text in line]
            if None in ends:
                continue
            nodes.append([self.token(e) for e in ends])
        merged = _merge(nodes)
        self.nodes = merged
        self.apply_initial_conditions(merged)
        self.unconnected_inputs(merged)
        out = []
        for node in merged:
            ends = []
            for block, port in node:
                ends.extend(self.v2_ends(block, port))
            if len(ends) >= 2:
                out.append(ends)
        return out

    def v2_ends(self, block, port):
        kind = self.kinds.get(block)
        if (block, port) in self.pending:
            return [f"{self.adapter(block, port)}.in"]
        if (block, port) in self.port_map:
            return [self.port_map[(block, port)]]
        if kind in ("signal", "sub"):
            return [f"{block}.{port}"]
        return []  # environment, initial condition, coupling: no v2 end

    def unconnected_inputs(self, nodes):
        """A first-generation (Simulink) input left open reads 0: a Constant 0 feeds it."""
        connected = {end for node in nodes for end in node}
        exposed = {text for inner in (self.raw_ports or {}).values() if isinstance(
            self.raw_ports, dict) for text in ([inner] if isinstance(inner, str) else
                                               inner if isinstance(inner, list) else [])}
        for (block, port), (adapter, _) in self.pending.items():
            if (block, port) in connected or f"{block}.{port}" in exposed:
                continue
            zero = self.unique(f"{block}_{re.sub(r'[^A-Za-z0-9]', '', port)}"
                               f"{ {'+': '_plus', '-': '_minus'}.get(port[-1], '')}_zero")
            self.blocks[zero] = {"type": "Constant", "value": 0, "unit": adapter.unit}
            self.extra.append([f"{zero}.out", f"{block}.{adapter.port}"])
            self.warn(("blocks", block), f"block {block!r}: signal input {port!r} is not "
                                         f"connected; it reads 0 as in the first generation (a "
                                         f"Constant 0 {adapter.unit} is added)")

    def apply_initial_conditions(self, nodes):
        for name, velocity in self.initial.items():
            node = next((n for n in nodes if (name, "I") in n), None)
            inertias = sorted(b for b, p in (node or ()) if isinstance(
                self.kinds.get(b), V1Type) and self.kinds[b].target == "Inertia")
            if not inertias:
                self.fail(("blocks", name), f"block {name!r} (Initial Condition): no Inertia on "
                                            "its node, so its initial velocity has nowhere to "
                                            "go; connect it to the node of an inertia")
                continue
            for inertia in inertias:
                before = self.blocks[inertia].get("initial_velocity")
                if before is not None and before != _number(velocity):
                    self.fail(("blocks", name), f"block {name!r} (Initial Condition): sets "
                                                f"inertia {inertia!r} to {velocity:g} rad/s, "
                                                f"another Initial Condition to {before:g} rad/s")
                self.blocks[inertia]["initial_velocity"] = _number(velocity)

    def convert_ports(self):
        data = self.raw_ports
        if data is None:
            return None
        if not isinstance(data, dict):
            self.fail(("ports",), "expected a mapping of port names to inner ports")
            return None
        out = {}
        for port, inner in data.items():
            targets = [inner] if isinstance(inner, str) else inner
            key = ("ports", port)
            if not isinstance(targets, list) or not targets:
                self.fail(key, f"port {port!r}: expected 'block.PORT' or a list of them")
                continue
            ends = []
            for text in targets:
                end = self.endpoint(text, key)
                if end is None:
                    continue
                mapped = self.v2_ends(*end)
                if not mapped:  # a coupling or environment port: any other end of its node
                    node = next((n for n in self.nodes if self.token(end) in n), set())
                    for other in node:
                        mapped = self.v2_ends(*other)
                        if mapped:
                            break
                if not mapped:
                    self.fail(key, f"port {port!r}: {text!r} connects to no second-generation "
                                   "block")
                    continue
                ends.append(mapped[0])
            if ends:
                out[port] = ends[0] if len(ends) == 1 else ends
        return out


def _merge(nodes):
    """Join the connection entries that share an end; ends keep their order of appearance."""
    merged = []
    for node in nodes:
        node = dict.fromkeys(node)
        keep = []
        for other in merged:
            if other.keys() & node.keys():
                node = dict.fromkeys(list(other) + list(node))
            else:
                keep.append(other)
        merged = keep + [node]
    return merged


def _same_unit(a, b):
    from . import units

    try:
        return units.si_factor(a) == units.si_factor(b)
    except Exception:
        return a == b


def _si_value(param, value, where):
    from . import units
    from .errors import ParameterError

    if param.kind == "flag":
        if not isinstance(value, bool):
            raise ParameterError(f"{where}: expected true or false, got {value!r}")
        return value
    if param.kind == "choice":
        if value not in param.options:
            raise ParameterError(f"{where}: {value!r} is not valid"
                                 f"{_close(value, param.options, 1)}; valid: "
                                 f"{', '.join(param.options)}")
        return value
    if param.kind == "table":
        rows = value.get("value") if isinstance(value, dict) else value
        if (not isinstance(rows, list) or len(rows) < 1 or not all(
                isinstance(r, list) and len(r) == 2 and all(
                    isinstance(x, (int, float)) and not isinstance(x, bool)
                    and math.isfinite(x) for x in r) for r in rows)):
            raise ParameterError(f"{where}: expected a table of [relative velocity (rad/s), "
                                 f"coefficient] rows like [[0, 0.3], [10, 0.25]], got {value!r}")
        speeds = [r[0] for r in rows]
        if any(b <= a for a, b in zip(speeds, speeds[1:])):
            raise ParameterError(f"{where}: the relative velocities {speeds} must be strictly "
                                 "increasing")
        return [[float(a), float(b)] for a, b in rows]
    return units.to_si(value, param.unit, where, vector=param.kind == "vector")


def _copy_library_subsystem(ctx, library, sub):
    """Copy a converted library subsystem (and those it uses) into the model; its new name."""
    converted = ctx.libraries[library]
    new_name = f"{library}_{sub}"
    if new_name in ctx.used:
        return new_name
    body = {k: v for k, v in converted[sub].items()}
    blocks = {}
    ctx.used[new_name] = body  # placed first: cycles end here
    for bname, bbody in (body.get("blocks") or {}).items():
        bbody = dict(bbody)
        if bbody.get("type") in converted:
            bbody["type"] = _copy_library_subsystem(ctx, library, bbody["type"])
        blocks[bname] = bbody
    body["blocks"] = blocks
    return new_name


# ---- whole files ----------------------------------------------------------------------------
def _template_library():
    """The Transmission Templates' first-generation subsystems, by name."""
    from .modelfile import read_document

    return read_document(TEMPLATES_FILE)["subsystems"]


def _network(ctx, section, body, local, inside=""):
    net = _Network(ctx, section, body.get("blocks"), body.get("connections"), body.get("ports"),
                   local, inside)
    net.convert_blocks()
    connections = net.convert_connections()
    ports = net.convert_ports()
    connections += net.extra  # adapters and references, made while mapping the ends
    out = {"blocks": net.blocks}
    if connections:
        out["connections"] = connections
    if ports is not None:
        out["ports"] = ports
    return out, net


def _check_version(ctx, data, what):
    if not isinstance(data, dict):
        ctx.fail((), f"a first-generation {what} file is a mapping with format_version: 1, ...")
        return False
    version = data.get("format_version")
    if version is None:
        ctx.fail((), "format_version is missing; a first-generation file has 'format_version: 1'")
        return False
    if version != 1 or isinstance(version, bool):
        hint = " (it is already second-generation: nothing to convert)" if version == 2 else ""
        ctx.fail(("format_version",), f"format_version {version!r}: 'drivetrain update' "
                                      f"converts format_version 1 files{hint}")
        return False
    return True


def _subsystems(ctx, data, prefix=""):
    """Convert the ``subsystems`` mapping of a v1 file; names of local subsystems -> ports."""
    subs = data.get("subsystems") or {}
    if not isinstance(subs, dict):
        ctx.fail(("subsystems",), "expected a mapping of subsystem names to definitions")
        return {}, {}
    local = {}
    for name, body in subs.items():
        if not isinstance(name, str) or not NAME.fullmatch(name) or not isinstance(body, dict):
            ctx.fail(("subsystems", name), f"subsystem {name!r}: expected a valid name and a "
                                           "mapping with blocks, connections and ports")
            continue
        ports = body.get("ports") or {}
        local[name] = set(ports) if isinstance(ports, dict) else set()
    out = {}
    for name in local:
        body = subs[name]
        for key in body:
            if key not in ("blocks", "connections", "ports"):
                ctx.fail(("subsystems", name, key), f"subsystem {name!r}: unknown key {key!r}; "
                                                    "valid: blocks, connections, ports")
        converted, net = _network(ctx, ("subsystems", name), body, local,
                                  f"subsystem {name!r}: ")
        if net.settings:
            ctx.warn(("subsystems", name), f"subsystem {name!r}: its Driveline Environment "
                                           "settings apply to the whole model")
            ctx.settings.update(net.settings)
        out[name] = converted
    return out, local


MODEL_KEYS = ("format_version", "name", "blocks", "connections", "simulation", "log",
              "subsystems")
LIBRARY_KEYS = ("format_version", "library", "subsystems")


def convert_model(data, source="model", libraries=None, lines=None):
    """First-generation model data -> (v2 model data, warnings). Raises UpdateError.

    ``libraries``: {first-generation library name: {subsystem: converted v2 body}}.
    """
    ctx = _Context(source, lines, libraries)
    if not _check_version(ctx, data, "model"):
        raise UpdateError(ctx.problems)
    if "library" in data:
        ctx.fail(("library",), "this is a library file (it has 'library:'), not a model; it is "
                               "converted the same way, but has no 'blocks'")
    for key in data:
        if key not in MODEL_KEYS + ("library",):
            ctx.fail((key,), f"unknown key {key!r}{_close(key, MODEL_KEYS)}; valid: "
                             f"{', '.join(MODEL_KEYS)}")
    subsystems, local = _subsystems(ctx, data)
    out = {"format_version": 2}
    if "name" in data:
        out["name"] = data["name"]
    if "blocks" not in data:
        ctx.fail((), "the model has no 'blocks' section")
        raise UpdateError(ctx.problems)
    network, net = _network(ctx, (), data, local)
    network.pop("ports", None)
    out.update(network)
    simulation = dict(data.get("simulation") or {})
    settings = {**ctx.settings, **net.settings}
    for key, value in settings.items():
        if key in simulation and simulation[key] != value:
            ctx.fail(("simulation", key), f"simulation: {key} is {simulation[key]!r} but the "
                                          f"Driveline Environment sets {value!r}")
        simulation.setdefault(key, value)
    if simulation:
        out["simulation"] = simulation
    if "log" in data:
        out["log"] = data["log"]
    all_subsystems = {**subsystems, **ctx.used}
    if all_subsystems:
        out["subsystems"] = all_subsystems
    if ctx.problems:
        raise UpdateError(ctx.problems)
    return out, ctx.warnings


def convert_library(data, source="library", lines=None, libraries=None):
    """First-generation library data -> (v2 library data, warnings). Raises UpdateError.

    ``libraries``: other converted libraries its blocks use (as in ``convert_model``)."""
    ctx = _Context(source, lines, libraries)
    if not _check_version(ctx, data, "library"):
        raise UpdateError(ctx.problems)
    name = data.get("library")
    if not isinstance(name, str) or not NAME.fullmatch(name):
        ctx.fail(("library",), f"library must be a name (letters, digits, _), got {name!r}")
    for key in data:
        if key not in LIBRARY_KEYS:
            ctx.fail((key,), f"unknown key {key!r} in a library file{_close(key, LIBRARY_KEYS)}; "
                             f"valid: {', '.join(LIBRARY_KEYS)}")
    if not data.get("subsystems"):
        ctx.fail(("subsystems",), "a library file needs 'subsystems'")
    subsystems, _ = _subsystems(ctx, data)
    if ctx.problems:
        raise UpdateError(ctx.problems)
    return {"format_version": 2, "library": name, "subsystems": {**subsystems, **ctx.used}}, \
        ctx.warnings


def is_library(data):
    return isinstance(data, dict) and "library" in data and "blocks" not in data


# ---- files ----------------------------------------------------------------------------------
def read_library_pair(old, new):
    """{old library name: converted subsystems} from a converted pair of library files."""
    from .modelfile import read_document

    old_data = read_document(old)
    new_data = read_document(new)
    problems = []
    if not is_library(old_data) or old_data.get("format_version") != 1:
        problems.append(f"{old}: --library expects a first-generation library file "
                        "(format_version: 1, library: NAME, subsystems)")
    if not is_library(new_data) or new_data.get("format_version") != 2:
        problems.append(f"{new}: --library expects a converted library (the output of "
                        f"'drivetrain update {old} -o {new}')")
    if problems:
        raise UpdateError(problems)
    if old_data["library"] != new_data["library"]:
        raise UpdateError([f"{new}: holds library {new_data['library']!r}, but {old} is library "
                           f"{old_data['library']!r}; give the file converted from {old}"])
    old_subs = set(old_data.get("subsystems") or {})
    new_subs = dict(new_data.get("subsystems") or {})
    missing = sorted(old_subs - set(new_subs))
    if missing:
        raise UpdateError([f"{new}: lacks subsystem(s) {', '.join(missing)} of {old}; convert "
                           "the library again"])
    return {old_data["library"]: new_subs}


def header(kind, old, libraries=()):
    from . import __version__

    lines = [f"# Converted by 'drivetrain update' (drivetrain {__version__}) from the "
             f"first-generation (format_version 1) {kind} {pathlib.Path(old).name}."]
    for old_lib, new_lib in libraries:
        lines.append(f"# Library blocks of {pathlib.Path(old_lib).name} were taken from "
                     f"{pathlib.Path(new_lib).name}.")
    lines.append("# Review it: see docs/guide/update.md for what each first-generation block "
                 "became.")
    return "\n".join(lines) + "\n"


def dump(data):
    import yaml

    class Dumper(yaml.SafeDumper):
        pass

    def scalar(value):
        return not isinstance(value, (list, dict))

    def flat(value):  # short mappings of numbers and lists of numbers on one line
        if isinstance(value, dict):
            return len(str(value)) < 88 and all(
                scalar(v) or (isinstance(v, list) and all(map(scalar, v)))
                for v in value.values())
        return all(map(scalar, value))

    def flow_list(dumper, value):
        return dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=flat(value))

    def flow_dict(dumper, value):
        return dumper.represent_mapping("tag:yaml.org,2002:map", value.items(),
                                        flow_style=flat(value))

    Dumper.add_representer(list, flow_list)
    Dumper.add_representer(dict, flow_dict)
    return yaml.dump(data, Dumper=Dumper, sort_keys=False, allow_unicode=True, width=100)


def update_file(old, out, library_pairs=()):
    """Convert the file ``old`` into ``out``; returns (kind, warnings). Raises ModelError."""
    from .modelfile import _parse_yaml, _Reader, read_document

    old, out = str(old), str(out)
    sources = [old] + [path for pair in library_pairs for path in pair]
    if any(os.path.realpath(out) == os.path.realpath(path) for path in sources):
        raise ModelError(f"{out!r} is (or links to) an input file; the conversion never "
                         "overwrites its sources")
    data = read_document(old)
    lines = _Lines(old) if not old.lower().endswith(".json") else None
    libraries = {}
    for old_lib, new_lib in library_pairs:
        libraries.update(read_library_pair(old_lib, new_lib))
    if is_library(data):
        kind = "library"
        converted, warnings = convert_library(data, old, lines, libraries)
    else:
        kind = "model"
        converted, warnings = convert_model(data, old, libraries, lines)
    text = header(kind, old, library_pairs) + dump(converted)
    label = f"{out} (converted from {old})"
    reread = _parse_yaml(text, label)
    if kind == "model":
        _Reader(label).model(reread)
    else:  # every subsystem once, in a model of its own
        probe = dict(reread)
        probe.pop("library")
        probe["blocks"] = {f"use_{n}": {"type": n} for n in reread["subsystems"]}
        _Reader(label).model(probe)
    write_atomically(out, text)
    return kind, warnings


def write_atomically(path, text):
    """Write ``text`` to ``path`` in one step (a temporary file renamed over it), as an ordinary
    write would leave it: an existing file keeps its mode, a new one gets the mode the umask
    gives (0666 less the umask), and through a symbolic link the link stays and its target is
    written."""
    shown = str(path)
    path = pathlib.Path(os.path.realpath(path))
    folder = path.parent
    try:
        mode = path.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    try:
        handle, temporary = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.",
                                             suffix=".tmp")
    except OSError as problem:
        raise ModelError(f"cannot write {shown!r}: {problem.strerror or problem}") from None
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as file:
            file.write(text)
        os.chmod(temporary, mode)
        os.replace(temporary, path)
    except OSError as problem:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        raise ModelError(f"cannot write {shown!r}: {problem.strerror or problem}") from None
