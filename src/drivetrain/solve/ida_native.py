"""SUNDIALS IDA through its C API, calling the model's machine code itself.

IDA's own loop calls the compiled adapters (``codegen/ida_callbacks.py``) for the residual, the
Jacobian and the roots; ``output_loop`` below, compiled by numba once per installation, calls
IDASolve for each output time and writes the rows into the recorder's arrays.  Python runs only
when IDA stops: at a root, at a time event (IDA's stop time) or at the end of a stretch of rows.

In models of up to DENSE_LIMIT unknowns the absolute tolerances of the algebraic unknowns
that follow the states are the states' carried over by their gains
(``Runtime.algebraic_tolerances``, at every restart), and every row is made consistent with
its states again (``_refine_row``, with a dense factorisation: above that size it would cost
more than it saves, and the tolerances stay as given): the rates and the algebraic unknowns
then satisfy the equations as they do at IDA's steps, instead of being interpolated (the
torque at an inertia, J w', is read from a rate).  IDA leaves the algebraic unknowns that follow
the states' rates (see ``compiler._follows_rates``) out of its local error test: their error
is the states' error over the step, and testing it forces tiny steps for no gain in accuracy.
IDA's id vector marks exactly those as algebraic (``IDASetId``, ``IDASetSuppressAlg``); the id
vector serves nothing else here, since the driver never asks IDA for initial conditions.
"""

import ctypes

import numba
import numpy as np

from .fixed_loop import _jacobian, _lu_apply, _lu_factor, _residual
from .native_calls import ida_solve
from .sundials import CSC_MATRIX, IDA_NORMAL, library

DENSE_LIMIT = 120   # unknowns above which the sparse direct solver (SuperLU_MT) is used
MAX_STEPS = 100000  # steps IDA may take between two output times
CONSISTENT = 1e-14  # a row's residual below this (relative to its state) is left as it is


@numba.njit(cache=True)
def output_loop(solve_address, memory, grid, start, stop, y_vector, yp_vector, y_data, yp_data,
                times, ys, yps, row, tret, model, p, m, differential, refine, jac_rows, jac_cols):
    """IDASolve to grid[start], grid[start + 1], ... grid[stop - 1], one row each.

    Returns (next grid index, rows written so far, IDASolve's flag of the last call).  A call
    that ends before its output time (a root, or the stop time) writes no row and returns.
    With ``refine`` each row's algebraic unknowns and rates are made consistent with its states
    (``_refine_row``)."""
    refinement = _row_refinement(y_data.shape[0] if refine else 0, jac_rows.shape[0])
    k = start
    while k < stop:
        tout = grid[k]
        flag = ida_solve(solve_address, memory, tout, tret, y_vector, yp_vector, IDA_NORMAL)
        if flag < 0:
            return k, row, flag
        if tret[0] >= tout:
            times[row] = tret[0]
            ys[row, :] = y_data
            yps[row, :] = yp_data
            if refine:
                _refine_row(refinement, model, tret[0], ys[row], yps[row], p, m, differential,
                            jac_rows, jac_cols)
            row += 1
            k += 1
        if flag != 0:
            return k, row, flag
    return k, row, 0


@numba.njit(cache=True)
def _row_refinement(n, nonzeros):
    """Work arrays of _refine_row: residual, two Jacobians, the matrix and its pivots, the
    row before the step, and a flag whether the matrix holds factors."""
    return (np.zeros(n), np.zeros(nonzeros), np.zeros(nonzeros), np.zeros((n, n)),
            np.zeros(n, dtype=np.int64), np.zeros(n), np.zeros(n), np.zeros(1, dtype=np.bool_))


@numba.njit(cache=True)
def _refine_row(refinement, model, t, y, yp, p, m, differential, jac_rows, jac_cols):
    """One Newton step on F(t, y, y') = 0 for the algebraic unknowns and the states' rates, the
    states kept.  IDA interpolates every unknown between its steps, the algebraic ones to their
    own (gain-scaled) tolerances; after this step they satisfy their equations with the states,
    as they would at a step.  The matrix (dF/dz, dF/dx') is factored once and reused for the
    following rows while the step still takes the residual down by a factor of a million; a row
    whose matrix is singular is left as it is."""
    r, j0, j1, matrix, pivots, y_before, yp_before, factored = refinement
    n = y.shape[0]
    y_before[:] = y
    yp_before[:] = yp
    _residual(model, t, y, yp, p, m, r)
    before = np.max(np.abs(r))
    if before <= CONSISTENT * (1.0 + np.max(np.abs(y))):  # consistent already (an IDA step)
        return
    for attempt in range(2):
        if not factored[0]:
            _jacobian(model, t, y, yp, p, m, 0.0, j0)
            _jacobian(model, t, y, yp, p, m, 1.0, j1)
            matrix[:, :] = 0.0
            for q in range(jac_rows.shape[0]):
                column = jac_cols[q]
                matrix[jac_rows[q], column] += j1[q] - j0[q] if differential[column] else j0[q]
            factored[0] = _lu_factor(matrix, pivots)
            if not factored[0]:
                return
        for i in range(n):
            r[i] = -r[i]
        _lu_apply(matrix, pivots, r)
        for i in range(n):
            if differential[i]:
                yp[i] += r[i]
            else:
                y[i] += r[i]
        _residual(model, t, y, yp, p, m, r)
        if np.max(np.abs(r)) <= 1e-6 * before:
            return
        y[:] = y_before  # the factors are stale: once more with fresh ones
        yp[:] = yp_before
        _residual(model, t, y, yp, p, m, r)
        factored[0] = False


def _array(sundials, vector, n):
    pointer = ctypes.cast(sundials.N_VGetArrayPointer(vector), ctypes.POINTER(ctypes.c_double))
    return np.ctypeslib.as_array(pointer, (n,))


class NativeIDA:
    """One IDA instance for a run; ``restart`` after every event, ``close`` at the end."""

    def __init__(self, runtime, rtol, atol, max_step):
        self.sundials = s = library()
        s.last_error = ""  # the messages of this run only
        self.runtime = runtime
        compiled, native = runtime.compiled, runtime.native
        n = runtime.n
        self.n_roots = compiled.sizes["roots"]
        self.context = s.context()
        self._vectors = [s.N_VNew_Serial(n, self.context) for _ in range(4)]
        self.y_vector, self.yp_vector, self.tolerance_vector, id_vector = self._vectors
        self.y, self.yp = _array(s, self.y_vector, n), _array(s, self.yp_vector, n)
        self.atol, self.rtol = atol, rtol
        self.tolerances = _array(s, self.tolerance_vector, n)
        self.tolerances[:] = atol
        _array(s, id_vector, n)[:] = np.where(compiled.follows_rates, 0.0, 1.0)
        self._keep = self._user_data(runtime)
        self.memory = s.IDACreate(self.context)
        self._check(s.IDAInit(self.memory, native.addresses["ida_residual"], runtime.t0,
                              self.y_vector, self.yp_vector), "IDAInit")
        self._check(s.IDASVtolerances(self.memory, rtol, self.tolerance_vector),
                    "IDASVtolerances")
        s.IDASetUserData(self.memory, self._keep["user_data"].ctypes.data)
        s.IDASetId(self.memory, id_vector)
        s.IDASetSuppressAlg(self.memory, int(compiled.follows_rates.any()))
        s.IDASetMaxNumSteps(self.memory, MAX_STEPS)
        if max_step:
            s.IDASetMaxStep(self.memory, max_step)
        if self.n_roots:
            self._check(s.IDARootInit(self.memory, self.n_roots, native.addresses["ida_roots"]),
                        "IDARootInit")
            s.IDASetNoInactiveRootWarn(self.memory)
        sparse = n > DENSE_LIMIT
        if sparse:
            self.matrix = s.SUNSparseMatrix(n, n, compiled.sizes["jac_nnz"], CSC_MATRIX,
                                            self.context)
            self.solver = s.SUNLinSol_SuperLUMT(self.y_vector, self.matrix, 1, self.context)
        else:
            self.matrix = s.SUNDenseMatrix(n, n, self.context)
            self.solver = s.SUNLinSol_Dense(self.y_vector, self.matrix, self.context)
        self._check(s.IDASetLinearSolver(self.memory, self.solver, self.matrix),
                    "IDASetLinearSolver")
        jacobian = "ida_jacobian_sparse" if sparse else "ida_jacobian_dense"
        s.IDASetJacFn(self.memory, native.addresses[jacobian])
        self._tret = np.zeros(1)
        self._counts = {"steps": 0, "nfev": 0, "njev": 0}
        self._solve_address = s.address("IDASolve")
        self._model = native.loop_functions
        self._differential = compiled.differential.astype(np.bool_)
        self.refine = runtime.n <= DENSE_LIMIT  # rows refined with a dense factorisation

    def _user_data(self, runtime):
        """The words the compiled adapters read (codegen/ida_callbacks.USER_DATA), and the
        arrays they point to, kept alive here."""
        from ..codegen.ida_callbacks import USER_DATA

        c = runtime.compiled
        order = np.lexsort((c.jac_rows, c.jac_cols))
        if not np.array_equal(order, np.arange(order.size)):
            raise AssertionError("the Jacobian's nonzeros are not in column-major order")
        counts = np.bincount(c.jac_cols, minlength=runtime.n)
        keep = {"p": runtime.p, "m": runtime.m,
                "jacobian_values": np.zeros(max(1, c.sizes["jac_nnz"])),
                "dense_positions": (c.jac_cols * runtime.n + c.jac_rows).astype(np.int64),
                "column_pointers": np.concatenate([[0], np.cumsum(counts)]).astype(np.int32),
                "row_indices": c.jac_rows.astype(np.int32)}
        words = {name: array.ctypes.data for name, array in keep.items()}
        words.update(nonzeros=c.sizes["jac_nnz"], unknowns=runtime.n)
        keep["user_data"] = np.array([words[name] for name in USER_DATA], dtype=np.int64)
        return keep

    def _check(self, flag, what):
        if flag < 0:
            raise RuntimeError(f"{what} failed ({flag}): {self.sundials.last_error}")

    def _count(self):
        s, counts = self.sundials, {}
        for key, getter in (("steps", s.IDAGetNumSteps), ("nfev", s.IDAGetNumResEvals),
                            ("njev", s.IDAGetNumJacEvals)):
            value = ctypes.c_long()
            getter(self.memory, ctypes.byref(value))
            counts[key] = value.value
        return counts

    def restart(self, t, y, yp):
        """Start again from a consistent state (IDA's counters restart: bank them first)."""
        for key, value in self._count().items():
            self._counts[key] += value
        self.y[:], self.yp[:] = y, yp
        self._check(self.sundials.IDAReInit(self.memory, t, self.y_vector, self.yp_vector),
                    "IDAReInit")
        tolerances = self.atol
        if self.refine:  # the rows are made consistent again: algebraic tolerances may be loose
            tolerances = self.runtime.algebraic_tolerances(t, y, yp, self.atol)
        self.tolerances[:] = self.runtime.resolvable(t, yp, tolerances)
        self._check(self.sundials.IDASVtolerances(self.memory, self.rtol, self.tolerance_vector),
                    "IDASVtolerances")

    def advance(self, grid, start, stop, tstop, recorder):
        """Integrate over grid[start:stop] without passing tstop, recording the rows.

        Returns (next grid index, flag, t): flag 0 all rows done, 1 stop time reached, 2 a root,
        negative an IDA failure (``failure_message``)."""
        self.sundials.IDASetStopTime(self.memory, tstop)
        times, ys, yps = recorder.room(stop - start)
        c = self.runtime.compiled
        index, rows, flag = output_loop(self._solve_address, self.memory, grid, start, stop,
                                        self.y_vector, self.yp_vector, self.y, self.yp, times, ys,
                                        yps, recorder.count, self._tret, self._model,
                                        self.runtime.p, self.runtime.m, self._differential,
                                        self.refine, c.jac_rows, c.jac_cols)
        recorder.commit(rows)
        return index, flag, float(self._tret[0])

    def state(self):
        return self.y.copy(), self.yp.copy()

    def roots_found(self):
        """The direction (+1, -1, 0) in which each root function crossed at the last root."""
        found = np.zeros(self.n_roots, dtype=np.int32)
        self.sundials.IDAGetRootInfo(self.memory, found.ctypes.data)
        return found

    def failure_message(self, flag):
        return self.sundials.last_error or f"IDA returned {flag}"

    def stats(self):
        return {key: self._counts[key] + value for key, value in self._count().items()}

    def close(self):
        s = self.sundials
        memory = ctypes.c_void_p(self.memory)
        s.IDAFree(ctypes.byref(memory))
        s.SUNLinSolFree(self.solver)
        s.SUNMatDestroy(self.matrix)
        for vector in self._vectors:
            s.N_VDestroy(vector)
        s.free_context(self.context)
