"""The one exception family of drivetrain.

Every message names the block (and the parameter or port where there is one), what was given and
what would be valid.  A command-line user sees the message only, never a traceback.
"""


COMPLETED, FAILED = "completed", "failed"  # the status of a SimulationResult


class ModelError(Exception):
    """Base of every error caused by a model, its parameters or its simulation."""


class ParameterError(ModelError):
    """A parameter value, unit or option is invalid, unknown or hidden by an option."""


class ConnectionError(ModelError):  # noqa: A001 - deliberately our own, exported as drivetrain.ConnectionError
    """Ports that cannot be joined, unknown ports, unconnected signal inputs."""


class StructureError(ModelError):
    """The network is over- or under-determined, or otherwise cannot be compiled."""


class InitializationError(ModelError):
    """No consistent initial state satisfies the equations and the required initial values."""


class SimulationError(ModelError):
    """The simulation stopped before its stop time.

    ``partial_result`` holds the results up to the time of the failure (or None when nothing
    could be computed); its ``status`` is then "failed" and its ``message`` this error's text,
    which the result files record.
    """

    def __init__(self, message, partial_result=None):
        super().__init__(message)
        self.partial_result = partial_result
        if partial_result is not None:
            partial_result.status = FAILED
            partial_result.message = " ".join(str(message).split())
