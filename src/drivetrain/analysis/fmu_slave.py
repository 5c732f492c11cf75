"""The co-simulation slave inside an exported FMU (FMI 2.0, carried by pythonfmu).

The FMU's resources hold the pickled model with its compiled system (``model.pkl``) and the
interface (``interface.json``: parameters, inputs, outputs and the simulation settings).  The
importing tool loads pythonfmu's binary, which runs this class in an embedded Python that must
have drivetrain installed (the same version: see ``fmu.py``).

Time stepping: the slave keeps one ``Runtime`` for the whole run.  ``do_step(t, h)`` first
applies inputs that changed since the last step (each is a Constant block's value: the jump
makes the state consistent again, as a signal step does), then integrates from t to t + h
with the model's solver, continuing from the state the last step ended in.
"""

import json
import pathlib
import pickle

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real


class DrivetrainSlave(Fmi2Slave):
    author = "drivetrain"
    description = "A drivetrain model exported as an FMI 2.0 co-simulation FMU"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        folder = pathlib.Path(self.resources)
        self._folder = folder
        spec = json.loads((folder / "interface.json").read_text(encoding="utf-8"))
        self.modelName = spec["name"]
        self._spec = spec
        self._parameters = {p["name"]: p["start"] for p in spec["parameters"]}
        self._inputs = {p["name"]: p["start"] for p in spec["inputs"]}
        self._outputs = {p["name"]: 0.0 for p in spec["outputs"]}
        for p in spec["parameters"]:
            self.register_variable(Real(
                p["name"], start=p["start"], causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed, initial=Fmi2Initial.exact,
                description=p["description"], getter=self._getter(self._parameters, p["name"]),
                setter=self._setter(self._parameters, p["name"])))
        for p in spec["inputs"]:
            self.register_variable(Real(
                p["name"], start=p["start"], causality=Fmi2Causality.input,
                variability=Fmi2Variability.continuous, description=p["description"],
                getter=self._getter(self._inputs, p["name"]),
                setter=self._setter(self._inputs, p["name"])))
        for p in spec["outputs"]:
            self.register_variable(Real(
                p["name"], causality=Fmi2Causality.output,
                variability=Fmi2Variability.continuous, initial=Fmi2Initial.calculated,
                description=p["description"], getter=self._getter(self._outputs, p["name"])))
        self._stepper = None

    @staticmethod
    def _getter(store, name):
        return lambda: store[name]

    @staticmethod
    def _setter(store, name):
        def set_value(value):
            store[name] = float(value)
        return set_value

    def setup_experiment(self, start_time, stop_time, tolerance):
        self._start_time = float(start_time or 0.0)

    def exit_initialization_mode(self):
        from drivetrain.analysis.fmu import Stepper

        with open(self._folder / "model.pkl", "rb") as handle:
            model = pickle.load(handle)
        starts = {p["name"]: p["start"] for p in self._spec["parameters"]}
        for name, value in self._parameters.items():
            if value != starts[name]:  # set by the importer: an initial value becomes a must
                model.set(name, value)
        self._stepper = Stepper(model, self._spec, getattr(self, "_start_time", 0.0),
                                dict(self._inputs))
        self._outputs.update(self._stepper.outputs())

    def do_step(self, current_time, step_size):
        self._stepper.set_inputs(self._inputs)
        self._stepper.advance(current_time + step_size)
        self._outputs.update(self._stepper.outputs())
        return True
