"""A model's functions as machine code: building their object code, and calling them.

``model_object_code`` translates the hot functions (residual, Jacobian, roots) and the observed
quantities, adds a loop over result rows for the latter and the adapters IDA calls, and returns
object code to cache.  ``NativeModel`` wraps the loaded code: Python calls it through ctypes at
events and at the edges of a run (a few microseconds a call); the compiled solver loops call the
same functions through their addresses (``addresses``), never through Python.
"""

import ctypes

import numpy as np
from llvmlite import ir

from . import machine_code
from .ida_callbacks import emit_callbacks
from .llvm_ir import emit_function, emit_rows

_POINTER = ctypes.c_void_p
_MODEL_SIGNATURE = ctypes.CFUNCTYPE(None, ctypes.c_double, *[_POINTER] * 5)
_JACOBIAN_SIGNATURE = ctypes.CFUNCTYPE(None, ctypes.c_double, *[_POINTER] * 4, ctypes.c_double,
                                       _POINTER)
_ROWS_SIGNATURE = ctypes.CFUNCTYPE(None, ctypes.c_int64, *[_POINTER] * 6)


def model_object_code(residual, jacobian, roots, observe, sizes, event_functions=()):
    """Object code of the four CasADi functions (inputs t, y, yp, p, m[, cj]) and of
    ``observe_rows`` and the IDA adapters; sizes: "y", "m", "observe" (entry counts).
    ``event_functions``: (name, function) pairs with the inputs t, y, yp, p, m that run at
    events (the initial-value conditions, the switched constraints, their Jacobians)."""
    module = ir.Module(name="drivetrain_model")
    emitted = {name: emit_function(module, function, name) for name, function in
               (("residual", residual), ("jacobian", jacobian), ("roots", roots),
                ("observe", observe), *event_functions)}
    emit_rows(module, "observe_rows", emitted["observe"],
              {"y": sizes["y"], "m": sizes["m"], "out": sizes["observe"]})
    emit_callbacks(module, "", emitted["residual"], emitted["jacobian"], emitted["roots"])
    return machine_code.build_object(module)


def _result_address(array):
    if not (array.dtype == np.float64 and array.flags.c_contiguous and array.flags.writeable):
        raise TypeError("compiled model functions write to contiguous, writable float64 arrays")
    return array.ctypes.data


class NativeModel:
    """The loaded functions, called like the Python ones: ``residual(t, y, yp, p, m, out)``,
    ``jacobian(t, y, yp, p, m, cj, out)``, ``roots(...)``, ``observe(...)``,
    ``observe_rows(times, ys, yps, p, ms, out)``, and the event functions by name
    (``call(name, t, y, yp, p, m, out)``)."""

    NAMES = ("residual", "jacobian", "roots", "observe", "observe_rows", "ida_residual",
             "ida_jacobian_dense", "ida_jacobian_sparse", "ida_roots")

    def __init__(self, machine, event_functions=()):
        self.addresses = {name: machine.address(name)
                          for name in self.NAMES + tuple(event_functions)}
        # what the compiled solver loops take: the residual, Jacobian and roots by address
        self.loop_functions = np.array([self.addresses[name]
                                        for name in ("residual", "jacobian", "roots")],
                                       dtype=np.int64)
        self._calls = {name: _MODEL_SIGNATURE(self.addresses[name])
                       for name in ("residual", "roots", "observe", *event_functions)}
        self._jacobian = _JACOBIAN_SIGNATURE(self.addresses["jacobian"])
        self._rows = _ROWS_SIGNATURE(self.addresses["observe_rows"])

    def _call(self, name, t, y, yp, p, m, out):
        y, yp, p, m = (np.ascontiguousarray(a, dtype=np.float64) for a in (y, yp, p, m))
        self._calls[name](t, y.ctypes.data, yp.ctypes.data, p.ctypes.data, m.ctypes.data,
                          _result_address(out))

    def residual(self, t, y, yp, p, m, out):
        self._call("residual", t, y, yp, p, m, out)

    def roots(self, t, y, yp, p, m, out):
        self._call("roots", t, y, yp, p, m, out)

    def observe(self, t, y, yp, p, m, out):
        self._call("observe", t, y, yp, p, m, out)

    def call(self, name, t, y, yp, p, m, *extra):
        """Any model function by name: ``call(name, t, y, yp, p, m[, cj], out)``."""
        if name == "jacobian":
            self.jacobian(t, y, yp, p, m, *extra)
        else:
            self._call(name, t, y, yp, p, m, *extra)

    def jacobian(self, t, y, yp, p, m, cj, out):
        y, yp, p, m = (np.ascontiguousarray(a, dtype=np.float64) for a in (y, yp, p, m))
        self._jacobian(t, y.ctypes.data, yp.ctypes.data, p.ctypes.data, m.ctypes.data, cj,
                       _result_address(out))

    def observe_rows(self, times, ys, yps, p, ms, out):
        arrays = [np.ascontiguousarray(a, dtype=np.float64) for a in (times, ys, yps, p, ms)]
        self._rows(arrays[0].shape[0], *(a.ctypes.data for a in arrays), _result_address(out))
