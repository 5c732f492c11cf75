"""SUNDIALS IDA through scikit-sundae's Python interface: the fallback when the model has no
machine code (DRIVETRAIN_JIT=0).  Every residual, Jacobian and root evaluation and every
output row passes through Python, so it is slow, but it needs nothing compiled."""

import numpy as np

from .ida_native import DENSE_LIMIT, MAX_STEPS
from .sundials import IDA_ROOT_RETURN, IDA_TSTOP_RETURN


class ScikitSundaeIDA:
    """The same interface as ``NativeIDA``: restart, advance, state, roots_found, stats."""

    def __init__(self, runtime, rtol, atol, max_step):
        import sksundae

        self._ida = sksundae.ida.IDA
        self.runtime = runtime
        compiled = runtime.compiled
        n = runtime.n
        rows, cols = compiled.jac_rows, compiled.jac_cols
        use_sparse = n > DENSE_LIMIT
        # IDA hands over read-only arrays: copied into writable buffers for the evaluation
        y_buffer, yp_buffer = np.zeros(n), np.zeros(n)
        values = np.zeros(rows.size)

        def residual(t, y, yp, res):
            y_buffer[:] = y
            yp_buffer[:] = yp
            runtime.residual_into(t, y_buffer, yp_buffer, res)

        def evaluate_jacobian(t, y, yp, cj):
            y_buffer[:] = y
            yp_buffer[:] = yp
            runtime.jacobian_into(t, y_buffer, yp_buffer, cj, values)

        if use_sparse:
            import scipy.sparse as sp

            pattern = sp.csc_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
            pattern.sort_indices()

            def jacobian(t, y, yp, res, cj, JJ):
                evaluate_jacobian(t, y, yp, cj)
                JJ[:] = values  # CasADi's column-major order is CSC order
        else:
            def jacobian(t, y, yp, res, cj, JJ):
                evaluate_jacobian(t, y, yp, cj)
                JJ[:, :] = 0.0
                JJ[rows, cols] = values

        self.n_roots = compiled.sizes["roots"]

        def events(t, y, yp, ev):
            y_buffer[:] = y
            yp_buffer[:] = yp
            runtime.roots_into(t, y_buffer, yp_buffer, ev)

        self._residual = residual
        self.options = dict(rtol=rtol, atol=np.array(atol, dtype=float),
                            algebraic_idx=np.flatnonzero(~compiled.differential),
                            jacfn=jacobian, max_num_steps=MAX_STEPS, max_step=max_step or 0.0)
        if use_sparse:
            self.options.update(linsolver="sparse", sparsity=pattern)
        if self.n_roots:
            events.terminal = [True] * self.n_roots
            events.direction = [0] * self.n_roots
            self.options.update(eventsfn=events, num_events=self.n_roots)
        # scikit-sundae reports evaluation counts only, not IDA's steps
        self._banked = {"nfev": 0, "njev": 0}
        self._current = {"nfev": 0, "njev": 0}
        self._y = self._yp = None
        self._found = np.zeros(self.n_roots, dtype=int)
        self.message = ""

    def restart(self, t, y, yp):
        for key in self._banked:
            self._banked[key] += self._current[key]
            self._current[key] = 0
        self.solver = self._ida(self._residual, **self.options)
        self.solver.init_step(t, y, yp)
        self._y, self._yp = np.array(y), np.array(yp)

    def advance(self, grid, start, stop, tstop, recorder):
        k = start
        while k < stop:
            target = min(grid[k], tstop)
            try:
                step = self.solver.step(target, tstop=tstop)
            except (RuntimeError, KeyError) as problem:
                self.message = str(problem)
                return k, -1, float(recorder.times[recorder.count - 1])
            self._current["nfev"] = step.nfev or 0
            self._current["njev"] = step.njev or 0
            if not step.success:
                self.message = step.message
                return k, -1, float(step.t)
            t = float(step.t)
            self._y, self._yp = np.array(step.y), np.array(step.yp)
            if step.status == 2:
                found = np.atleast_2d(step.i_events)[-1] if step.i_events is not None else []
                self._found = np.asarray(found, dtype=int)
                return k, IDA_ROOT_RETURN, t
            if t >= grid[k] * (1 - 1e-15) - 1e-300:
                recorder.add(t, self._y, self._yp)
                k += 1
            if abs(t - tstop) <= 1e-12 * max(1.0, abs(t)):
                return k, IDA_TSTOP_RETURN, tstop
        return k, 0, float(recorder.times[recorder.count - 1])

    def state(self):
        return self._y.copy(), self._yp.copy()

    def roots_found(self):
        return self._found

    def failure_message(self, flag):
        return self.message

    def stats(self):
        return {key: self._banked[key] + self._current[key] for key in self._banked}

    def close(self):
        self.solver = None
