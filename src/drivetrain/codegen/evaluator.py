"""Evaluating generated functions with CasADi's own virtual machine.

Every function of a compiled system is kept as a serialized CasADi function.  The ones that
run only at events and at initialisation (initial-value conditions, switched constraints) are
always evaluated this way: they need no compilation at all.  Without machine code
(DRIVETRAIN_JIT=0, or an operation the code generator cannot translate) the hot functions and
the observed quantities are evaluated this way too; ``rows`` evaluates all result rows in one
call.
"""

import numpy as np


class CasadiFunctions:
    def __init__(self, serialized):
        self._serialized = dict(serialized)
        self._functions = {}
        self._buffers = {}

    def function(self, name):
        if name not in self._functions:
            import casadi as ca

            self._functions[name] = ca.Function.deserialize(self._serialized[name])
        return self._functions[name]

    def __contains__(self, name):
        return name in self._serialized

    def into(self, name, out, *args):
        """Evaluate ``name`` and write its nonzeros (column-major, as the generated code) to out.

        Through CasADi's evaluation buffer: the arguments and the result are passed as memory,
        not converted to and from CasADi matrices (that conversion cost about 20 us a call, more
        than evaluating a residual of a hundred unknowns)."""
        if name not in self._buffers:
            function = self.function(name)
            sizes = [function.nnz_in(i) for i in range(function.n_in())] + [function.nnz_out(0)]
            self._buffers[name] = function.buffer() + (sizes,)
        buffer, evaluate, sizes = self._buffers[name]
        arrays = [np.ascontiguousarray(np.atleast_1d(a), dtype=float) for a in args]
        # the buffer reads and writes raw memory: the sizes must be exactly the function's
        if [a.size for a in arrays] + [out.size] != sizes:
            raise ValueError(f"{name}: arguments of sizes {[a.size for a in arrays]} and a "
                             f"result of size {out.size}, expected {sizes}")
        for index, array in enumerate(arrays):
            buffer.set_arg(index, memoryview(array))
        target = out if out.flags.c_contiguous and out.dtype == np.float64 else np.empty(out.size)
        if target.size:
            buffer.set_res(0, memoryview(target))
            evaluate()
        if target is not out:
            out[:] = target
        return out

    def rows(self, name, t, ys, yps, p, ms):
        """Evaluate a vector function for every row at once: returns an array rows x outputs."""
        count = len(t)
        if count == 0:
            return np.zeros((0, self.function(name).nnz_out(0)))
        mapped = self.function(name).map(count)
        value = mapped(np.asarray(t, dtype=float)[None, :], np.asarray(ys, dtype=float).T,
                       np.asarray(yps, dtype=float).T, p, np.asarray(ms, dtype=float).T)
        return np.array(value, dtype=float).T

    def __getstate__(self):
        return {"_serialized": self._serialized, "_functions": {}, "_buffers": {}}
