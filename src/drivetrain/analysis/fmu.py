"""FMU export: a model as an FMI 2.0 co-simulation FMU, carried by pythonfmu.

    model.export_fmu("model.fmu")                       # or: drivetrain export-fmu m.yaml -o m.fmu
    fmpy.simulate_fmu("model.fmu", stop_time=2.0, output=["J.w"])

What the FMU holds: pythonfmu's FMI binaries (Linux and Windows, 64 bit), a small slave script,
the pickled model with its compiled system and ``interface.json``.  Its interface:

- parameters: every numeric scalar parameter of the model's blocks (``J1.inertia``), in the
  parameter's default unit (a bare number in a model file), starting at the model's values;
- inputs: Constant blocks (default: all of them) as ``<block>.out`` in SI units; the importer
  sets them between steps and the model sees a step change at the communication point;
- outputs: the logged variables (the model's ``log``, or ``outputs=``), in SI units.

What the importing side needs: a 64-bit Linux or Windows process that can start the Python the
FMU was exported with (pythonfmu's binary embeds it), with drivetrain and its dependencies
installed in that Python, the same drivetrain version (another version compiles the model
again on first use, correctly but slowly).  The FMU integrates with the variable-step solver
and the model's tolerances, whatever the communication step.  A Python host (FMPy) that
unloads the FMU may crash when its own interpreter shuts down afterwards, a limitation of
pythonfmu's binary in a Python process: run FMPy in a process of its own, ending it with
``os._exit`` once its results are saved (as the test suite does); other tools are not affected.
"""

import json
import pathlib
import re
import shutil
import sys
import tempfile
import uuid

from ..errors import ModelError

SLAVE_SCRIPT = '''"""drivetrain FMU slave: the model and its interface are in this folder."""

from drivetrain.analysis.fmu_slave import DrivetrainSlave


class {identifier}(DrivetrainSlave):
    pass
'''


def export_fmu(model, path, *, inputs=None, outputs=None, parameters=None):
    """Write ``model`` as an FMI 2.0 co-simulation FMU to ``path``; returns the path.

    ``inputs``: Constant block names (default: every Constant block); ``outputs``: variable
    names (default: the logged variables); ``parameters``: parameter paths to expose (default:
    every numeric scalar parameter that the blocks' options show)."""
    import pickle

    try:
        from pythonfmu.builder import FmuBuilder
    except ImportError:
        raise ModelError("FMU export needs pythonfmu (pip install pythonfmu)") from None
    path = pathlib.Path(path)
    if path.suffix.lower() != ".fmu":
        raise ModelError(f"export_fmu: the file name must end in .fmu, got {str(path)!r}")
    compiled = model.compile()
    flat = model.flatten()
    spec = interface(model, compiled, flat, inputs, outputs, parameters)
    identifier = _identifier(model.name)
    spec["name"] = identifier
    with tempfile.TemporaryDirectory(prefix="drivetrain_fmu_") as folder:
        folder = pathlib.Path(folder)
        project = folder / "project"
        project.mkdir()
        (project / "interface.json").write_text(json.dumps(spec, indent=1), encoding="utf-8")
        with open(project / "model.pkl", "wb") as handle:
            pickle.dump(model, handle)
        # a module name of its own: pythonfmu imports the script by its name, and a second
        # export in one process must not find the first one's module
        module = f"drivetrain_fmu_{uuid.uuid4().hex[:12]}"
        script = folder / f"{module}.py"
        script.write_text(SLAVE_SCRIPT.format(identifier=identifier), encoding="utf-8")
        try:
            built = FmuBuilder.build_FMU(script, dest=folder, project_files=[
                project / "interface.json", project / "model.pkl"])
        finally:
            sys.modules.pop(module, None)
        path.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(str(built), str(path))
    return path


def _identifier(name):
    identifier = re.sub(r"\W", "_", str(name)) or "model"
    return identifier if identifier[0].isalpha() else f"m_{identifier}"


def interface(model, compiled, flat, inputs, outputs, parameters):
    """The FMU's variables and settings (the content of interface.json)."""
    from ..results import select_columns
    from ._parameters import ConstantInput, constant_blocks, in_default_unit

    chosen = [ConstantInput(flat, compiled, n, "export_fmu")
              for n in (constant_blocks(flat) if inputs is None else inputs)]
    chosen_inputs = [c.path for c in chosen]
    input_specs = [{"name": c.name, "block": c.path, "start": c.output(c.block.values["value"]),
                    "description": f"value of Constant block {c.path!r} (SI units)"}
                   for c in chosen]
    observables = compiled.observables
    if outputs is None:
        names = [observables[i][0] for i in select_columns(observables, model.log)]
    else:
        known = {name for name, _, _ in observables if not name.startswith("~")}
        unknown = [n for n in outputs if n not in known]
        if unknown:
            raise ModelError(f"export_fmu: no variable {', '.join(map(repr, unknown))} in "
                             f"{model.name!r}")
        names = list(outputs)
    unit_of = {name: unit for name, unit, _ in observables}
    output_specs = [{"name": n, "description": f"{n} [{unit_of[n]}]"} for n in names]
    parameter_specs = []
    for path, name, declaration, component in _numeric_parameters(model, flat):
        full = f"{path}.{name}"
        if parameters is not None and full not in parameters:
            continue
        if name == "value" and path in chosen_inputs:
            continue
        parameter_specs.append({"name": full,
                                "start": in_default_unit(declaration, component.values[name]),
                                "description": f"{declaration.description} "
                                               f"[{declaration.unit}]"})
    if parameters is not None:
        missing = set(parameters) - {p["name"] for p in parameter_specs}
        if missing:
            raise ModelError(f"export_fmu: {', '.join(sorted(missing))}: not numeric scalar "
                             "parameters of the model")
    settings = model.settings()
    return {"parameters": parameter_specs, "inputs": input_specs, "outputs": output_specs,
            "settings": {k: settings[k] for k in ("relative_tolerance", "absolute_tolerance",
                                                  "max_step")}}


def _numeric_parameters(model, flat):
    for path, component in flat.leaves.items():
        try:
            model.block_at(path)
        except ModelError:  # inside a composite block: not settable by path
            continue
        for declaration in component.parameters:
            if declaration.is_choice or declaration.is_vector:
                continue
            if component.visible(declaration.name):
                yield path, declaration.name, declaration, component


class Stepper:
    """A run advanced in steps: one Runtime, inputs as Constant values between the steps."""

    def __init__(self, model, spec, start_time, inputs):
        from ..solve.runtime import Runtime

        self.model = model
        self.compiled = model.compile()
        self.compiled.load()
        self.flat = model.flatten()
        self.settings = model.settings(**spec["settings"])
        self.runtime = Runtime(self.compiled, self.flat, start_time=start_time)
        from ._parameters import ConstantInput

        self.inputs = {item["name"]: ConstantInput(self.flat, self.compiled, item["block"],
                                                   "FMU") for item in spec["inputs"]}
        index = {name: i for i, (name, _, _) in enumerate(self.compiled.observables)}
        self.output_index = {item["name"]: index[item["name"]] for item in spec["outputs"]}
        self._apply(inputs)
        self.runtime.initialize(self._recorder())
        self.t = self.runtime.t0

    def _recorder(self):
        from ..results import Recorder

        return Recorder(self.runtime, log=[])

    def _apply(self, values):
        """Set the Constant parameters; True when one changed."""
        changed = False
        p = self.runtime.p
        for name, value in values.items():
            constant = self.inputs[name]
            number = constant.value(float(value))
            if p[constant.p_index] != number:
                p[constant.p_index] = number
                changed = True
        return changed

    def set_inputs(self, values):
        rt = self.runtime
        if self._apply(values):  # the inputs jump: a new consistent state, modes decided
            y, yp = rt.project(self.t, rt.y, rt.yp)
            rt.y, rt.yp = rt.handle_event(self.t, y, yp, None)

    def advance(self, stop):
        """Integrate from the current time to ``stop``."""
        from ..solve.variable import run_variable

        rt = self.runtime
        if stop <= self.t:
            return
        events = set()
        for component in self.flat.leaves.values():
            events.update(float(x) for x in component.time_events(stop) if x > self.t)
        recorder = self._recorder()
        atol = self.settings["absolute_tolerance"]
        run_variable(rt, recorder, stop, self.settings["relative_tolerance"], atol,
                     self.settings["max_step"], [stop], events)
        rt.t0, rt.y, rt.yp = recorder.last()
        self.t = rt.t0

    def outputs(self):
        rt = self.runtime
        observed = rt.observe(self.t, rt.y, rt.yp)
        return {name: float(observed[i]) for name, i in self.output_index.items()}
