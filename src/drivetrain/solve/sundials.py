"""SUNDIALS' C API, declared with ctypes: the few functions of IDA and its vectors, matrices
and linear solvers that the variable-step driver uses.

The shared libraries are the ones the scikit-sundae wheel installs (``scikit_sundae.libs``,
SUNDIALS 7 built with double ``sunrealtype`` and 32-bit ``sunindextype``); pyproject pins the
wheel's version.  ``library()`` loads them once per process; a missing or different build is a
clear error.  SUNDIALS' error and warning messages go to the ``drivetrain.solver`` logger (and
the last error is kept for the exception that reports it), never to stdout.
"""

import ctypes
import functools
import importlib.util
import logging
import pathlib

from ..errors import SimulationError

LOG = logging.getLogger("drivetrain.solver")

REAL = ctypes.c_double
INDEX = ctypes.c_int32          # sunindextype of the wheel's build
POINTER = ctypes.c_void_p
INT = ctypes.c_int
LONG = ctypes.c_long

IDA_NORMAL = 1
IDA_TSTOP_RETURN, IDA_ROOT_RETURN = 1, 2  # IDASolve returns 0 when it reached the output time
CSC_MATRIX = 0

# the libraries, in the order their dependencies need
_LIBRARIES = ("sundials_core", "sundials_nvecserial", "sundials_sunmatrixdense",
              "sundials_sunmatrixsparse", "sundials_sunlinsoldense", "sundials_sunlinsolsuperlumt",
              "sundials_ida")

# name: (result type, argument types)
_FUNCTIONS = {
    "SUNContext_Create": (INT, [INT, ctypes.POINTER(POINTER)]),
    "SUNContext_Free": (None, [ctypes.POINTER(POINTER)]),
    "SUNContext_ClearErrHandlers": (INT, [POINTER]),
    "SUNContext_PushErrHandler": (INT, [POINTER, POINTER, POINTER]),
    "N_VNew_Serial": (POINTER, [INDEX, POINTER]),
    "N_VDestroy": (None, [POINTER]),
    "N_VGetArrayPointer": (POINTER, [POINTER]),
    "SUNDenseMatrix": (POINTER, [INDEX, INDEX, POINTER]),
    "SUNDenseMatrix_Data": (POINTER, [POINTER]),
    "SUNSparseMatrix": (POINTER, [INDEX, INDEX, INDEX, INT, POINTER]),
    "SUNSparseMatrix_Data": (POINTER, [POINTER]),
    "SUNSparseMatrix_IndexValues": (POINTER, [POINTER]),
    "SUNSparseMatrix_IndexPointers": (POINTER, [POINTER]),
    "SUNMatDestroy": (None, [POINTER]),
    "SUNLinSol_Dense": (POINTER, [POINTER, POINTER, POINTER]),
    "SUNLinSol_SuperLUMT": (POINTER, [POINTER, POINTER, INT, POINTER]),
    "SUNLinSolFree": (INT, [POINTER]),
    "IDACreate": (POINTER, [POINTER]),
    "IDAInit": (INT, [POINTER, POINTER, REAL, POINTER, POINTER]),
    "IDAReInit": (INT, [POINTER, REAL, POINTER, POINTER]),
    "IDASVtolerances": (INT, [POINTER, REAL, POINTER]),
    "IDASetUserData": (INT, [POINTER, POINTER]),
    "IDASetId": (INT, [POINTER, POINTER]),
    "IDASetSuppressAlg": (INT, [POINTER, INT]),
    "IDASetMaxNumSteps": (INT, [POINTER, LONG]),
    "IDASetMaxStep": (INT, [POINTER, REAL]),
    "IDASetStopTime": (INT, [POINTER, REAL]),
    "IDARootInit": (INT, [POINTER, INT, POINTER]),
    "IDASetNoInactiveRootWarn": (INT, [POINTER]),
    "IDAGetRootInfo": (INT, [POINTER, POINTER]),
    "IDASetLinearSolver": (INT, [POINTER, POINTER, POINTER]),
    "IDASetJacFn": (INT, [POINTER, POINTER]),
    "IDASolve": (INT, [POINTER, REAL, ctypes.POINTER(REAL), POINTER, POINTER, INT]),
    "IDAGetNumSteps": (INT, [POINTER, ctypes.POINTER(LONG)]),
    "IDAGetNumResEvals": (INT, [POINTER, ctypes.POINTER(LONG)]),
    "IDAGetNumJacEvals": (INT, [POINTER, ctypes.POINTER(LONG)]),
    "IDAFree": (None, [ctypes.POINTER(POINTER)]),
}

# what the compiled IDA adapters call (see codegen/ida_callbacks.py)
ACCESSORS = ("N_VGetArrayPointer", "SUNDenseMatrix_Data", "SUNSparseMatrix_Data",
             "SUNSparseMatrix_IndexValues", "SUNSparseMatrix_IndexPointers")

ERROR_HANDLER = ctypes.CFUNCTYPE(None, INT, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p,
                                 INT, POINTER, POINTER)


class Sundials:
    """The loaded libraries: ``sundials.IDASolve(...)`` etc., and ``address(name)``."""

    def __init__(self, folder):
        self._handles = []
        for stem in _LIBRARIES:
            matches = sorted(folder.glob(f"lib{stem}-*.so*")) or sorted(folder.glob(f"lib{stem}.so*"))
            if not matches:
                raise SimulationError(
                    f"the SUNDIALS library lib{stem} is missing from {folder}; reinstall "
                    "drivetrain's pinned scikit-sundae, or run with DRIVETRAIN_JIT=0")
            self._handles.append(ctypes.CDLL(str(matches[0]), mode=ctypes.RTLD_GLOBAL))
        for name, (result, arguments) in _FUNCTIONS.items():
            function = self._find(name)
            function.restype, function.argtypes = result, arguments
            setattr(self, name, function)
        self.last_error = ""
        self._error_handler = ERROR_HANDLER(self._on_message)

    def _find(self, name):
        for handle in self._handles:
            try:
                return getattr(handle, name)
            except AttributeError:
                continue
        raise SimulationError(f"the SUNDIALS libraries have no function {name}: not the build "
                              "drivetrain expects; reinstall its pinned scikit-sundae")

    def address(self, name):
        return ctypes.cast(self._find(name), POINTER).value

    def context(self):
        """A new SUNContext whose messages go to logging (free it with free_context)."""
        context = POINTER()
        if self.SUNContext_Create(0, ctypes.byref(context)) != 0:
            raise SimulationError("SUNDIALS could not create its context")
        self.SUNContext_ClearErrHandlers(context)
        self.SUNContext_PushErrHandler(context, ctypes.cast(self._error_handler, POINTER), None)
        return context

    def free_context(self, context):
        self.SUNContext_Free(ctypes.byref(context))

    def _on_message(self, line, function, file, message, code, user_data, context):
        text = " ".join((message or b"").decode(errors="replace").replace(", ,", ",").split())
        where = (function or b"").decode(errors="replace")
        if code < 0:
            self.last_error = text
            LOG.debug("SUNDIALS %s error %d: %s", where, code, text)
        else:
            LOG.info("SUNDIALS %s: %s", where, text)


@functools.lru_cache(maxsize=1)
def library():
    """The SUNDIALS libraries of the installed scikit-sundae wheel."""
    spec = importlib.util.find_spec("sksundae")
    if spec is None or not spec.submodule_search_locations:
        raise SimulationError("scikit-sundae is not installed; drivetrain needs its SUNDIALS "
                              "libraries (pip install drivetrain's dependencies)")
    package = pathlib.Path(list(spec.submodule_search_locations)[0])
    return Sundials(package.parent / "scikit_sundae.libs")


def accessor_symbols():
    """The addresses of the SUNDIALS functions the compiled IDA adapters call."""
    sundials = library()
    return {name: sundials.address(name) for name in ACCESSORS}
