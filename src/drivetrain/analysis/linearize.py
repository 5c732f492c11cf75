"""Linearisation: a ``control.StateSpace`` of a model about a consistent operating point.

The compiled model is the implicit system F(t, y, y', p) = 0, with y split into the
differential unknowns x (those with a derivative) and the algebraic unknowns z.  About a
consistent point, small deviations obey

    F_x' dx' + F_x dx + F_z dz + F_u du = 0,

and since the system is index 1 the matrix M = [F_x' | F_z] is invertible:

    [dx'; dz] = -M^-1 (F_x dx + F_u du).

The rows for dx' give A and B; the rows for dz express every algebraic unknown through the
states and inputs.  The two energy accumulators are bookkeeping, not states, and are left out.

A locked clutch (any switched velocity constraint that is active in the current modes) keeps
both of its sides' velocities as differential unknowns, tied by G x = 0.  Along such a
constraint the linear system has a direction that never moves; the states are restricted to
the constraint, x = T x_kept, eliminating one velocity per active constraint (chosen by a
pivoted QR of G), so that A = A_full[kept] T has only the model's real dynamics.

Inputs are Constant blocks: the block's value (in SI units of its output) becomes the input,
F_u from a central difference of the residual in that parameter (the residual is linear in it).
Outputs are states or any observed quantity (logged variable name); their rows come from the
same consistent perturbations, by central differences of the observed quantities.  In the
StateSpace, names keep their variable names with "." written "__" (python-control reserves "."):
state ``J1.w`` is labelled ``J1__w``.
"""

import difflib

import numpy as np

from ..errors import ModelError
from ._parameters import ConstantInput

RELATIVE_STEP = 1e-6
CONSISTENCY_ROUNDS = 10


def linearize(model, *, at=0.0, time=None, inputs=(), outputs=()):
    """``control.StateSpace`` of ``model`` about a consistent operating point.

    ``at``: a start time (the model's initial conditions, made consistent at that time) or a
    ``SimulationResult`` of this model; then ``time`` picks the row (default: the last one), and
    the logged states and modes at that time are the operating point (log every state, e.g.
    ``log="all"``).  ``inputs``: names of Constant blocks whose value becomes an input (SI units
    of their output).  ``outputs``: state names or logged variable names (default: the states).
    """
    import control

    from ..solve.runtime import Runtime

    compiled = model.compile()
    flat = model.flatten()
    if hasattr(at, "time") and hasattr(at, "names"):
        t = float(at.time[-1] if time is None else time)
        runtime = Runtime(compiled, flat, start_time=t)
        y, yp = _point_from_result(runtime, compiled, at, t)
    else:
        if isinstance(at, bool) or not isinstance(at, (int, float)):
            raise ModelError(f"linearize: 'at' must be a time in s or a SimulationResult, "
                             f"got {at!r}")
        t = float(at)
        runtime = Runtime(compiled, flat, start_time=t)
        y, yp = runtime.initialize(None)
    constants = [ConstantInput(flat, compiled, name, "linearize") for name in inputs]
    columns = [_input_column(runtime, constant, t, y, yp) for constant in constants]
    linear = _LinearDae(runtime, compiled, t, y, yp, np.column_stack(columns)
                        if columns else np.zeros((compiled.n, 0)), constants)
    names = linear.state_names
    output_names = list(outputs) or names
    C = np.zeros((len(output_names), len(names)))
    D = np.zeros((len(output_names), len(columns)))
    for row, name in enumerate(output_names):
        C[row], D[row] = linear.output_row(name)
    return control.StateSpace(linear.A, linear.B, C, D, states=[signal_label(n) for n in names],
                              inputs=[signal_label(_input_label(n)) for n in inputs],
                              outputs=[signal_label(n) for n in output_names])


def signal_label(name):
    """The python-control label of a variable: python-control reserves "." in signal names, so
    "." becomes "__" as in MAT files (``J1.w`` -> ``J1__w``)."""
    return name.replace(".", "__")


class _LinearDae:
    """The linear system about (t, y, y'): states, A, B and the map from (dx, du) to (dy, dy')."""

    def __init__(self, runtime, compiled, t, y, yp, Fu, constants):
        self.runtime, self.t, self.y, self.yp = runtime, t, np.asarray(y), np.asarray(yp)
        self.constants = constants
        n = compiled.n
        J0 = _dense(compiled, runtime.jacobian(t, y, yp, 0.0))
        J1 = _dense(compiled, runtime.jacobian(t, y, yp, 1.0)) - J0
        differential = compiled.differential.copy()
        xs = np.flatnonzero(differential)
        zs = np.flatnonzero(~differential)
        M = np.zeros((n, n))
        M[:, :xs.size] = J1[:, xs]
        M[:, xs.size:] = J0[:, zs]
        try:
            solution = -np.linalg.solve(M, np.hstack([J0[:, xs], Fu]))
        except np.linalg.LinAlgError:
            raise ModelError("linearize: the equations are singular at the operating point "
                             "(dF/dz and dF/dx' together have no inverse)") from None
        nx = xs.size
        # full maps: y' of the differential unknowns and z, from (dx, du)
        rates, algebraic = solution[:nx], solution[nx:]
        keep = np.array([i not in compiled.accumulators for i in xs])
        xs, rates = xs[keep], rates[keep]
        rates = np.hstack([rates[:, :nx][:, keep], rates[:, nx:]])
        algebraic = np.hstack([algebraic[:, :nx][:, keep], algebraic[:, nx:]])
        nx = xs.size
        self.compiled, self.xs, self.zs = compiled, xs, zs
        # y deviation per (dx, du): identity on x, the algebraic solution on z
        self.dy = np.zeros((n, nx + Fu.shape[1]))
        self.dy[xs, np.arange(nx)] = 1.0
        self.dy[zs] = algebraic
        self.dyp = np.zeros_like(self.dy)
        self.dyp[xs] = rates
        T, kept = self._constraint_basis()
        inputs = np.eye(Fu.shape[1])
        # (kept states, inputs) -> (all states, inputs)
        self.expand = np.block([[T, np.zeros((nx, Fu.shape[1]))],
                                [np.zeros((Fu.shape[1], T.shape[1])), inputs]])
        full = rates @ self.expand
        self.A = full[kept, :T.shape[1]]
        self.B = full[kept, T.shape[1]:]
        self.n_kept = kept.size
        self.state_names = [compiled.slot_names[xs[k]] for k in kept]

    def _constraint_basis(self):
        """(T, kept): x = T x[kept] on the active switched velocity constraints."""
        rt, c = self.runtime, self.compiled
        nx = self.xs.size
        active = np.flatnonzero(rt.switched_active(self.t, self.y, self.yp) > 0.5) \
            if c.switched else np.zeros(0, dtype=int)
        if not active.size:
            return np.eye(nx), np.arange(nx)
        values = rt.switched_jacobian(self.t, self.y, self.yp)
        G = np.zeros((active.size, c.n))
        for r, k in enumerate(active):
            select = c.sw_rows == k
            np.add.at(G[r], c.sw_cols[select], values[select])
        Gx = (G @ self.dy)[:, :nx]  # the constraints in terms of the states
        import scipy.linalg

        _, R, order = scipy.linalg.qr(Gx, pivoting=True)
        rank = int(np.sum(np.abs(np.diag(R)) > 1e-10 * max(1.0, np.abs(R).max())))
        eliminated, kept = np.sort(order[:rank]), np.sort(order[rank:])
        T = np.zeros((nx, kept.size))
        T[kept, np.arange(kept.size)] = 1.0
        T[eliminated] = -np.linalg.lstsq(Gx[:, eliminated], Gx[:, kept], rcond=None)[0]
        return T, kept

    def output_row(self, name):
        """(C row, D row) of one output: exact for a state, central differences otherwise."""
        c = self.compiled
        nk = self.n_kept
        if name in self.state_names:
            row = np.zeros(self.expand.shape[1])
            row[self.state_names.index(name)] = 1.0
            return row[:nk], row[nk:]
        index = {n: i for i, (n, _, _) in enumerate(c.observables)}
        if name not in index:
            close = difflib.get_close_matches(name, list(index), n=3)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise ModelError(f"linearize: output {name!r} is not a variable of the model{hint}")
        k = index[name]
        directions_y = self.dy @ self.expand
        directions_yp = self.dyp @ self.expand
        row = np.zeros(self.expand.shape[1])
        scale = 1.0 + np.max(np.abs(self.y)) if self.y.size else 1.0
        p = self.runtime.p
        for j in range(row.size):
            h = RELATIVE_STEP * scale
            # an input also enters the outputs directly (an output the compiler expressed in
            # the input's value)
            constant = self.constants[j - nk] if j >= nk else None
            value = p[constant.p_index] if constant else 0.0
            try:
                values = []
                for sign in (1.0, -1.0):
                    if constant:
                        p[constant.p_index] = value + sign * h / constant.factor
                    values.append(self.runtime.observe(
                        self.t, self.y + sign * h * directions_y[:, j],
                        self.yp + sign * h * directions_yp[:, j])[k])
            finally:
                if constant:
                    p[constant.p_index] = value
            row[j] = (values[0] - values[1]) / (2 * h)
        return row[:nk], row[nk:]


def _dense(compiled, values):
    matrix = np.zeros((compiled.n, compiled.n))
    np.add.at(matrix, (compiled.jac_rows, compiled.jac_cols), values)
    return matrix


def _input_label(name):
    return name if name.endswith(".out") else f"{name}.out"


def _input_column(runtime, constant, t, y, yp):
    """dF/du for a Constant block (u its output in SI units)."""
    p = runtime.p
    value = p[constant.p_index]
    h = RELATIVE_STEP * (1.0 + abs(value))
    try:
        p[constant.p_index] = value + h
        up = runtime.residual(t, y, yp)
        p[constant.p_index] = value - h
        down = runtime.residual(t, y, yp)
    finally:
        p[constant.p_index] = value
    return (up - down) / (2 * h) / constant.factor


def _point_from_result(runtime, compiled, result, t):
    """A consistent (y, y') at time t of a result: its logged states and modes, the algebraic
    unknowns and the rates solved for."""
    if not result.time[0] - 1e-12 <= t <= result.time[-1] + 1e-12:
        raise ModelError(f"linearize: time {t:g} s is outside the result "
                         f"({result.time[0]:g} to {result.time[-1]:g} s)")
    row = int(np.argmin(np.abs(result.time - t)))
    if abs(result.time[row] - t) > 1e-9 * (1.0 + abs(t)):
        row = int(np.searchsorted(result.time, t, side="right")) - 1
    y = runtime.y.copy()
    missing = []
    for i in np.flatnonzero(compiled.differential):
        name = compiled.slot_names[i]
        if i in compiled.accumulators:
            continue
        if name in result:
            y[i] = np.interp(t, result.time, result[name])
        else:
            missing.append(name)
    if missing:
        raise ModelError(f"linearize: the result does not log the state(s) "
                         f"{', '.join(missing)}; simulate with log='all' to linearise on it")
    for (path, mode_name), index in runtime.mode_index.items():
        column = f"{path}.{mode_name}"
        if column in result.modes:
            runtime.m[index] = result.modes[column][row]
    yp = runtime.yp.copy()
    atol = np.full(compiled.n, 1e-14)
    for _ in range(CONSISTENCY_ROUNDS):
        y, yp = runtime.restart_point(t, y, yp, 1e-14, atol)
        if np.max(np.abs(runtime.residual(t, y, yp))) < 1e-10 * (1.0 + np.max(np.abs(y))):
            break
    return y, yp
