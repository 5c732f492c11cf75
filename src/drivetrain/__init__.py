"""drivetrain: an open, Python-native driveline simulator.

    import drivetrain as dt
    model = dt.Model("demo")            # or dt.load("model.yaml")
    result = model.simulate(stop_time=1.0)
"""

__version__ = "0.1.0"

from .errors import (  # noqa: F401
    ConnectionError,
    InitializationError,
    ModelError,
    ParameterError,
    SimulationError,
    StructureError,
)


def __getattr__(name):
    # heavy modules are imported on first use, so that the command line starts quickly
    if name == "Model":
        from .core.model import Model

        return Model
    if name == "SimulationResult":
        from .results import SimulationResult

        return SimulationResult
    if name == "load":
        from .modelfile import load

        return load
    if name == "linearize":
        from .analysis.linearize import linearize

        return linearize
    if name == "sweep":
        from .analysis.sweep import sweep

        return sweep
    if name == "fit":
        from .analysis.fit import fit

        return fit
    raise AttributeError(f"module 'drivetrain' has no attribute {name!r}")
