"""drivetrain: an open, Python-native driveline simulator.

    import drivetrain as dt
    model = dt.Model("demo")            # or dt.load("model.yaml")
    result = model.simulate(stop_time=1.0)

Warnings of the library (a belt losing tension, ...) go to the ``drivetrain`` logger of the
standard ``logging`` module.
"""

import importlib as _importlib

__version__ = "0.1.0"

from .errors import (  # noqa: F401
    ConnectionError,
    InitializationError,
    ModelError,
    ParameterError,
    SimulationError,
    StructureError,
)

# the heavy modules are imported on first use, so that the command line starts quickly:
# public name -> (module, attribute)
_LAZY = {
    "Model": (".core.model", "Model"),
    "load": (".modelfile", "load"),
    "SimulationResult": (".results", "SimulationResult"),
    "Event": (".events", "Event"),
    "sweep": (".analysis.sweep", "sweep"),
    "linearize": (".analysis.linearize", "linearize"),
    "fit": (".analysis.fit", "fit"),
}

__all__ = ["ConnectionError", "InitializationError", "ModelError",
           "ParameterError", "SimulationError", "StructureError", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        module, attribute = _LAZY[name]
        return getattr(_importlib.import_module(module, __name__), attribute)
    raise AttributeError(f"module 'drivetrain' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
