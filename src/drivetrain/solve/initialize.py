"""Consistent initial states and projection after mode changes.

Both are one problem: find y and the derivatives y' of the differential unknowns such that

    F(t, y, y') = 0,  the required ("must") initial values hold,  active switched constraints hold,

while staying as close as possible to what is wanted: the guessed initial values (at the start)
or the state before the event, weighted by the mass matrix |dF/dy'| (after a mode change, so that
locking two inertias conserves their momentum).  It is solved by Gauss-Newton steps on the KKT
system of this constrained least-squares problem.  When the required values cannot all hold, the
error names the ones in conflict.
"""

import numpy as np

from ..compile.diagnostics import energy_fixings, energy_rows, equation_description
from ..errors import InitializationError

DENSE_LIMIT = 600


class Problem:
    """Which rows are hard, which soft, and the reference point for projection."""

    def __init__(self, hard_fix, soft_fix, soft_weight=1.0, reference=None, reference_weight=None):
        self.hard_fix = np.asarray(hard_fix, dtype=int)
        self.soft_fix = np.asarray(soft_fix, dtype=int)
        self.soft_weight = soft_weight
        self.reference = reference
        self.reference_weight = reference_weight


def solve_consistent(runtime, t, y, yp, problem, tolerance=1e-10, max_iterations=60):
    c = runtime.compiled
    n = c.n
    diff = np.flatnonzero(c.differential)
    nd = diff.size
    position = -np.ones(n, dtype=int)
    position[diff] = n + np.arange(nd)
    y = np.array(y, dtype=float)
    yp = np.array(yp, dtype=float)
    nu = n + nd
    last_norm = np.inf
    for iteration in range(max_iterations):
        F = runtime.residual(t, y, yp)
        j0 = runtime.jacobian(t, y, yp, 0.0)
        j1 = runtime.jacobian(t, y, yp, 1.0) - j0
        fix = runtime.fixings(t, y, yp)
        fix_j = runtime.fixings_jacobian(t, y, yp)
        active = np.flatnonzero(runtime.switched_active(t, y, yp) > 0.5)
        sw = runtime.switched(t, y, yp)[active]
        sw_j = runtime.switched_jacobian(t, y, yp)

        rows, cols, vals = [c.jac_rows], [c.jac_cols], [j0]
        yp_cols = position[c.jac_cols]
        keep = (yp_cols >= 0) & (j1 != 0.0)
        rows.append(c.jac_rows[keep])
        cols.append(yp_cols[keep])
        vals.append(j1[keep])
        constraint_values = [F]
        offset = n
        hard = problem.hard_fix
        if hard.size:
            select = np.isin(c.fix_rows, hard)
            remap = -np.ones(max(len(fix), 1), dtype=int)
            remap[hard] = offset + np.arange(hard.size)
            rows.append(remap[c.fix_rows[select]])
            cols.append(c.fix_cols[select])
            vals.append(fix_j[select])
            constraint_values.append(fix[hard])
            offset += hard.size
        if active.size:
            select = np.isin(c.sw_rows, active)
            remap = -np.ones(max(len(runtime.switched(t, y, yp)), 1), dtype=int)
            remap[active] = offset + np.arange(active.size)
            rows.append(remap[c.sw_rows[select]])
            cols.append(c.sw_cols[select])
            vals.append(sw_j[select])
            constraint_values.append(sw)
            offset += active.size
        m_rows = offset
        cvec = np.concatenate(constraint_values)

        # soft residuals s(u) and their Jacobian S
        s_rows, s_cols, s_vals, s_values = [], [], [], []
        count = 0
        soft = problem.soft_fix
        if soft.size:
            weight = np.sqrt(problem.soft_weight)
            select = np.isin(c.fix_rows, soft)
            remap = -np.ones(max(len(fix), 1), dtype=int)
            remap[soft] = np.arange(soft.size)
            s_rows.append(remap[c.fix_rows[select]])
            s_cols.append(c.fix_cols[select])
            s_vals.append(weight * fix_j[select])
            s_values.append(weight * fix[soft])
            count += soft.size
        if problem.reference is not None:
            weight = np.sqrt(problem.reference_weight)
            s_rows.append(count + np.arange(nd))
            s_cols.append(diff)
            s_vals.append(weight)
            s_values.append(weight * (y[diff] - problem.reference[diff]))
            count += nd
        svec = np.concatenate(s_values) if s_values else np.zeros(0)

        norm = np.max(np.abs(cvec)) if cvec.size else 0.0
        C = _matrix(np.concatenate(rows), np.concatenate(cols), np.concatenate(vals), m_rows, nu)
        S = _matrix(np.concatenate(s_rows) if s_rows else np.zeros(0, int),
                    np.concatenate(s_cols) if s_cols else np.zeros(0, int),
                    np.concatenate(s_vals) if s_vals else np.zeros(0), count, nu)
        H = S.T @ S
        gradient = S.T @ svec
        # a small weight on the differential unknowns, for states that nothing else weighs, and
        # a far smaller one on the free unknowns (algebraics, derivatives), so that it never
        # trades noticeably against the states
        scale = 1.0 + _max_abs_diag(H)
        damping = np.full(nu, 1e-16 * scale)
        damping[diff] = 1e-10 * scale
        step = _solve_kkt(H, C, gradient, cvec, damping, nu, m_rows)
        if step is None or not np.all(np.isfinite(step)):
            raise _diagnose(runtime, t, y, yp, problem)
        du = step[:nu]
        y += du[:n]
        yp[diff] += du[n:]
        size = np.max(np.abs(du)) if du.size else 0.0
        scale = 1.0 + np.max(np.abs(y)) if y.size else 1.0
        if norm <= tolerance * scale and size <= 1e-9 * scale:
            return y, yp
        if iteration > 8 and norm > 10 * last_norm and norm > 1e3:
            break
        last_norm = min(last_norm, norm)
    F = runtime.residual(t, y, yp)
    if np.all(np.isfinite(F)) and np.max(np.abs(F)) <= 1e-7 * (1 + np.max(np.abs(y))):
        return y, yp
    # the energy bookkeeping follows from the other equations: never the cause
    F[list(energy_rows(c))] = 0.0
    worst = np.argsort(-np.abs(np.nan_to_num(F, nan=np.inf)))[:3]
    labels = [f"{equation_description(c, i)}: residual {F[i]:.3g}"
              for i in worst if not np.isclose(F[i], 0.0)]
    raise InitializationError(
        f"no consistent state found at t = {t:g} s; the equations that cannot be met: "
        + "; ".join(labels or ["(the iteration did not converge)"]))


RATE_STEP = 1e-7  # relative time step of the one-sided difference in ``rates_after``


def rates_after(runtime, t, y, yp):
    """The rates y' of every unknown just after t, at a consistent state (y, y'), for the
    modes as they are now.

    The rates of the algebraic unknowns are not part of F = 0; an integrator restarting from
    (y, y') predicts with them.  After an input's kink (a ramp starting, a limit reached) they
    jump, and a restart that keeps the old ones fails its first error tests at any step size.
    Differentiating F = 0 along the solution, F_t + F_x x' + F_z z' + F_x' x'' = 0, gives z'
    and x'' from the matrix (F_z, F_x'); F_x x' from the Jacobian, F_t a one-sided difference
    forward in time (so that it is the slope after the kink) over a step that is exact in
    floating point (so that a ramp's slope comes out to the last digits).  A differential
    unknown whose rate no equation of the current modes contains (a clutch's sliding side,
    which only a lock differentiates) is an algebraic one here.  A singular matrix leaves y'
    as it is."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    c = runtime.compiled
    j0 = runtime.jacobian(t, y, yp, 0.0)
    j1 = runtime.jacobian(t, y, yp, 1.0) - j0
    rated = np.zeros(c.n, dtype=bool)
    rated[c.jac_cols[j1 != 0.0]] = True
    rated &= c.differential
    matrix = sp.csc_matrix((np.where(rated[c.jac_cols], j1, j0), (c.jac_rows, c.jac_cols)),
                           shape=(c.n, c.n))
    try:
        solve = spla.splu(matrix).solve
    except RuntimeError:
        return yp
    delta = (t + RATE_STEP * (1.0 + abs(t))) - t
    change = (runtime.residual(t + delta, y, yp) - runtime.residual(t, y, yp)) / delta
    on_rated = rated[c.jac_cols]
    np.add.at(change, c.jac_rows[on_rated], j0[on_rated] * yp[c.jac_cols[on_rated]])
    solution = solve(-change)
    if not np.all(np.isfinite(solution)):
        return yp
    yp = np.array(yp, dtype=float)
    yp[~rated] = solution[~rated]
    return yp


def forward_substitution(runtime, t, y, yp, iterations=20):
    """A better starting point for the initial solve: the algebraic unknowns that follow from
    one equation each, given what is known, in the order they can be computed.

    The differential unknowns count as known (their start values); an equation without rates
    whose only unknown left is one algebraic z is solved for z by Newton steps (slopes from
    the Jacobian, or by finite differences where it cannot be evaluated); z then counts as
    known.  All equations of one layer
    step together.  Signal sources feeding ``sqrt(u)`` or a load ``max(N, 0)`` get their
    values so before the full solve, which would otherwise start from z = 0, where such
    equations are singular.  An unknown whose iteration does not converge keeps its guess;
    a residual that cannot be evaluated ends the substitution there."""
    c = runtime.compiled
    y = np.array(y, dtype=float)
    # where the unknowns not computed yet stand while a layer is evaluated: away from zero, so
    # that the equations of later layers can be evaluated (their values do not matter)
    generic = np.where(c.differential, y, 0.5 + np.linspace(0.0, 1.0, c.n))
    try:
        uses_rates = _rows_with_rates(runtime, t, generic, yp)
    except (ArithmeticError, ValueError):
        return y
    known = np.array(c.differential, dtype=bool)
    columns = [[] for _ in range(c.n)]
    for row, col in zip(c.jac_rows, c.jac_cols):
        columns[row].append(col)
    done = uses_rates
    entry = {(row, col): k for k, (row, col) in enumerate(zip(c.jac_rows, c.jac_cols))}
    while True:
        layer = {}
        for row in np.flatnonzero(~done):
            unknown = {col for col in columns[row] if not known[col]}
            if len(unknown) == 1:
                layer.setdefault(unknown.pop(), row)
        if not layer:
            return y
        cols = np.fromiter(layer, dtype=int)
        rows = np.fromiter(layer.values(), dtype=int)
        point = np.where(known, y, generic)
        point[cols] = y[cols]  # Newton starts from the guesses, where they can be evaluated
        try:
            usable = np.all(np.isfinite(runtime.residual(t, point, yp)))
        except (ArithmeticError, ValueError):
            usable = False
        if not usable:
            guessed = y[cols] != 0.0  # else from a guess other than the default 0
            point[cols] = np.where(guessed, y[cols], generic[cols])
        try:
            entries = np.array([entry[(r, k)] for r, k in zip(rows, cols)])
            _newton_on_layer(runtime, t, point, yp, rows, cols, entries, iterations)
            F = runtime.residual(t, point, yp)[rows]
        except (ArithmeticError, ValueError):
            return y
        solved = np.isfinite(F) & (np.abs(F) <= 1e-8 * (1 + np.abs(point[cols])))
        y[cols[solved]] = point[cols[solved]]
        known[cols] = True
        done[rows] = True


def _rows_with_rates(runtime, t, generic, yp):
    """The equations that involve a derivative, from dF/dy' at a generic point (the algebraic
    unknowns away from zero, where a square root or a division is regular)."""
    c = runtime.compiled
    j0 = runtime.jacobian(t, generic, yp, 0.0)
    j1 = runtime.jacobian(t, generic, yp, 1.0) - j0
    uses_rates = np.zeros(c.n, dtype=bool)
    uses_rates[c.jac_rows[j1 != 0.0]] = True
    return uses_rates


def _newton_on_layer(runtime, t, y, yp, rows, cols, entries, iterations):
    """Newton steps on the equations ``rows`` for their unknowns ``cols`` (entries: where
    dF[row]/dy[col] is in the Jacobian's values); the slopes by finite differences where the
    Jacobian cannot be evaluated."""
    for _ in range(iterations):
        F = runtime.residual(t, y, yp)[rows]
        if np.all(np.abs(F) <= 1e-12 * (1 + np.abs(y[cols]))):
            return
        try:
            slope = runtime.jacobian(t, y, yp, 0.0)[entries]
        except (ArithmeticError, ValueError):
            slope = np.full(len(rows), np.nan)
        estimate = ~np.isfinite(slope)
        if estimate.any():
            delta = 1e-7 * (1.0 + np.abs(y[cols]))
            ahead = y.copy()
            ahead[cols] += delta
            slope[estimate] = ((runtime.residual(t, ahead, yp)[rows] - F) / delta)[estimate]
        usable = np.isfinite(F) & np.isfinite(slope) & (slope != 0.0)
        if not usable.any():
            return
        y[cols[usable]] -= F[usable] / slope[usable]


def _max_abs_diag(H):
    diagonal = H.diagonal() if hasattr(H, "diagonal") else np.diag(H)
    return float(np.max(np.abs(diagonal))) if diagonal.size else 0.0


def _matrix(rows, cols, vals, m, n):
    """The matrix of the entries (rows, cols, vals), duplicates summed: dense for a small
    problem (building a sparse one costs more than the dense algebra), else sparse."""
    if m + n <= DENSE_LIMIT:
        matrix = np.zeros((m, n))
        np.add.at(matrix, (rows, cols), vals)
        return matrix
    import scipy.sparse as sp

    return sp.csr_matrix((vals, (rows, cols)), shape=(m, n))


def _solve_kkt(H, C, gradient, cvec, damping, nu, m_rows):
    rhs = -np.concatenate([gradient, cvec])
    if isinstance(C, np.ndarray):
        dense = np.block([[H + np.diag(damping), C.T], [C, np.zeros((m_rows, m_rows))]])
        try:
            solution = np.linalg.solve(dense, rhs)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(solution)):
            return None
        if np.max(np.abs(dense @ solution - rhs)) > 1e-6 * (1 + np.max(np.abs(rhs))):
            return None
        return solution
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    K = sp.bmat([[H + sp.diags(damping), C.T], [C, None]], format="csc")

    try:
        lu = spla.splu(K)
    except RuntimeError:
        return None
    solution = lu.solve(rhs)
    if not np.all(np.isfinite(solution)):
        return None
    residual = K @ solution - rhs
    if np.max(np.abs(residual)) > 1e-6 * (1 + np.max(np.abs(rhs))):
        return None
    return solution


def _initial_label(initial):
    path, parameter, _, label = initial
    return f"{path}.{parameter}" if parameter else label


def _initial_labels(compiled, indices):
    """The labels of the initial values ``indices``, the energy bookkeeping's left out."""
    bookkeeping = energy_fixings(compiled)
    return [_initial_label(compiled.initials[k]) for k in indices if k not in bookkeeping]


def constraint_matrix(runtime, t, y, yp):
    """Dense dF/d(y, y'_differential) at a point."""
    return constraint_rows(runtime, t, y, yp).toarray()


def independent_musts(runtime, t, y, yp, musts):
    """Split the required initial values into independent ones and ones implied by them.

    A required value is implied when its row (its derivative with respect to y and the
    differential y') is a combination of the equations' rows, the active switched
    constraints' rows and the rows of the required values kept before it."""
    c = runtime.compiled
    equations = equations_and_constraints(runtime, t, y, yp)
    musts = np.asarray(musts, dtype=int)
    required = _selected_rows(musts, len(runtime.fixings(t, y, yp)), c.fix_rows, c.fix_cols,
                              runtime.fixings_jacobian(t, y, yp), equations.shape[1])
    independent = independent_rows(equations, required)
    if independent is None:
        raise InitializationError(
            f"at t = {t:g} s the equations are singular even before initial values are applied "
            "(a redundant constraint or a locked set that fixes the same motion twice"
            f"{_active_locks(runtime, t, y, yp, ': ')})")
    return ([int(k) for k, keep in zip(musts, independent) if keep],
            [int(k) for k, keep in zip(musts, independent) if not keep])


def equations_and_constraints(runtime, t, y, yp):
    """The rows of the equations and of the active switched constraints, d/d(y, y'_differential)
    at a point, as a sparse matrix: with full row rank, a consistent state is determined."""
    import scipy.sparse as sp

    c = runtime.compiled
    equations = constraint_rows(runtime, t, y, yp)
    active = np.flatnonzero(runtime.switched_active(t, y, yp) > 0.5)
    switched = _selected_rows(active, len(runtime.switched(t, y, yp)), c.sw_rows, c.sw_cols,
                              runtime.switched_jacobian(t, y, yp), equations.shape[1])
    return sp.vstack([equations, switched])


def independent_rows(base, candidates):
    """Which rows of ``candidates`` (sparse) are independent of the rows of ``base`` (sparse,
    of full row rank) and of the candidate rows kept before them; None when ``base`` itself
    does not have full row rank.

    The rows fall apart into groups that share no column (free inertias, separate shafts),
    found as the connected components of the rows' and columns' graph; each group is decided
    on its own: an orthonormal basis of its base rows (a pivoted QR, which also gives their
    rank), then each candidate row in turn is kept when what is left of it after subtracting
    its projection onto the basis is more than round-off, and that rest joins the basis.  The
    work grows with the sizes of the groups, not with the cube of the whole system."""
    import scipy.linalg
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    base_count, candidate_count = base.shape[0], candidates.shape[0]
    rows = sp.vstack([base, candidates]).tocsr()
    rows.eliminate_zeros()
    count = base_count + candidate_count
    graph = sp.bmat([[None, rows], [rows.T, None]]).tocsr()
    _, labels = connected_components(graph, directed=False)
    row_groups = _group_by(labels[:count])
    column_groups = _group_by(labels[count:])
    local = np.zeros(count + rows.shape[1], dtype=int)  # a row's or column's place in its group
    for group in row_groups.values():
        local[group] = np.arange(group.size)
    for group in column_groups.values():
        local[count + group] = np.arange(group.size)
    entries = rows.tocoo()
    entry_groups = _group_by(labels[entries.row])
    independent = np.zeros(candidate_count, dtype=bool)
    for label, members in row_groups.items():
        cols = column_groups.get(label, np.zeros(0, dtype=int))
        block = np.zeros((members.size, cols.size))
        at = entry_groups.get(label, np.zeros(0, dtype=int))
        np.add.at(block, (local[entries.row[at]], local[count + entries.col[at]]),
                  entries.data[at])
        is_base = members < base_count
        basis = np.zeros((0, cols.size))
        scale = 0.0
        if is_base.any():
            equations = block[is_base]
            if equations.shape[0] > equations.shape[1]:
                return None
            q, r, _ = scipy.linalg.qr(equations.T, mode="economic", pivoting=True)
            diagonal = np.abs(np.diag(r))
            scale = diagonal[0] if diagonal.size else 0.0
            if np.any(diagonal <= scale * max(block.shape) * np.finfo(float).eps):
                return None
            basis = q.T
        for index, row in zip(members[~is_base] - base_count, block[~is_base]):
            rest = row - basis.T @ (basis @ row)
            rest -= basis.T @ (basis @ rest)  # once more, against round-off
            size = np.linalg.norm(rest)
            tolerance = max(scale, np.linalg.norm(row)) * max(block.shape) * np.finfo(float).eps
            if size > tolerance:
                independent[index] = True
                basis = np.vstack([basis, rest / size])
    return independent


def _selected_rows(chosen, count, rows, cols, values, columns):
    """The rows ``chosen`` (of ``count``) of a Jacobian given by its entries, as a sparse
    matrix with one row per chosen index, in their order."""
    import scipy.sparse as sp

    select = np.isin(rows, chosen)
    position = -np.ones(max(count, 1), dtype=int)
    position[chosen] = np.arange(chosen.size)
    return sp.csr_matrix((values[select], (position[rows[select]], cols[select])),
                         shape=(chosen.size, columns))


def _group_by(labels):
    """{label: the indices with that label, ascending}."""
    order = np.argsort(labels, kind="stable")
    starts = np.flatnonzero(np.diff(labels[order])) + 1
    return {int(labels[group[0]]): group for group in np.split(order, starts) if group.size}


def constraint_rows(runtime, t, y, yp):
    """dF/d(y, y'_differential) at a point, as a sparse matrix."""
    import scipy.sparse as sp

    c = runtime.compiled
    n = c.n
    diff = np.flatnonzero(c.differential)
    j0 = runtime.jacobian(t, y, yp, 0.0)
    j1 = runtime.jacobian(t, y, yp, 1.0) - j0
    position = -np.ones(n, dtype=int)
    position[diff] = n + np.arange(diff.size)
    keep = position[c.jac_cols] >= 0
    return sp.csr_matrix((np.concatenate([j0, j1[keep]]),
                          (np.concatenate([c.jac_rows, c.jac_rows[keep]]),
                           np.concatenate([c.jac_cols, position[c.jac_cols[keep]]]))),
                         shape=(n, n + diff.size))


def conflict(runtime, k, kept):
    c = runtime.compiled
    others = _initial_labels(c, kept)
    with_text = f" together with {', '.join(others)}" if others else ""
    return InitializationError(
        f"initial values conflict: {_initial_label(c.initials[k])} (set explicitly, so it must "
        f"hold) cannot be met{with_text} under the constraints between the blocks; leave one of "
        "them unset so that it follows from the others")


def _diagnose(runtime, t, y, yp, problem):
    """The error to raise when the KKT system is singular."""
    kept, dropped = independent_musts(runtime, t, y, yp, problem.hard_fix)
    if dropped:
        return RedundantMusts(kept, dropped)
    required = _initial_labels(runtime.compiled, problem.hard_fix)
    values = f" ({', '.join(required)})" if required else ""
    return InitializationError(
        f"no consistent state at t = {t:g} s: the locks and contacts holding now"
        f"{_active_locks(runtime, t, y, yp, ' (', ')')} cannot all hold together with the "
        f"required initial values{values}")


def _active_locks(runtime, t, y, yp, before="", after=""):
    """The switched constraints that hold at this state, by block and name ("clutch lock"),
    between ``before`` and ``after``; "" when none holds."""
    active = runtime.switched_active(t, y, yp) > 0.5
    names = [f"{path} {name}" for (path, name), on in zip(runtime.compiled.switched, active)
             if on]
    return f"{before}{', '.join(names)}{after}" if names else ""


class RedundantMusts(InitializationError):
    """Some required initial values follow from others; they are checked after the solve."""

    def __init__(self, kept, dropped):
        super().__init__("redundant required initial values")
        self.kept = kept
        self.dropped = dropped
