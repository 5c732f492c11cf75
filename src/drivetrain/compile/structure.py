"""Structural processing of the equations: aliases, checks, index reduction.

1. ``eliminate_aliases``: equations ``a - b = 0`` and ``a + b = 0`` between two variables (node
   torques, ports and the block variables equal to them) are solved by substitution.
2. ``check_structure``: a maximum matching of equations to unknowns (each variable counted once,
   whatever derivatives of it appear).  Unmatched equations mean over-constrained motion,
   unmatched unknowns mean motion that nothing determines; both are reported with their blocks.
3. ``pantelides``: finds the equations to differentiate so that every highest derivative can be
   solved for (Pantelides 1988); the differentiated equations are formed symbolically.
4. ``select_dummy_derivatives``: for the differentiated equations, chooses which highest
   derivatives become algebraic unknowns (Mattsson and Soederlind 1993), by a pivoted QR of
   their numeric Jacobian at the start point.
5. ``eliminate_explicit``: algebraic unknowns that one equation gives explicitly (a port's
   torque, a damper's, a spring's) are substituted out, so the solvers see few unknowns.
"""

import casadi as ca
import numpy as np

from ..errors import StructureError


# ---- aliases ------------------------------------------------------------------------------
def _alias_pair(expr, is_variable):
    """(a, b, sign) when expr is a - b (sign +1: a = b) or a + b (sign -1: a = -b)."""
    if expr.n_dep() != 2:
        return None
    if expr.is_op(ca.OP_SUB):
        sign = 1.0
    elif expr.is_op(ca.OP_ADD):
        sign = -1.0
    else:
        return None
    a, b = expr.dep(0), expr.dep(1)
    if not (a.is_symbolic() and b.is_symbolic()):
        return None
    if not (is_variable(a.name()) and is_variable(b.name())) or a.name() == b.name():
        return None
    return a.name(), b.name(), sign


def eliminate_aliases(system, protected=()):
    """Solve alias equations by substitution; returns {eliminated name: (sign, kept name)}.

    Variables in ``protected`` are never the eliminated side (but may be kept)."""
    order0 = {v.name for v in system.variables if v.order == 0}
    parent = {}

    def find(name):
        """(sign, root) with name = sign * root; the names passed point at the root after."""
        path, sign = [], 1.0
        while name in parent:
            path.append(name)
            step, name = parent[name]
            sign *= step
        for item in path:  # path compression: a long chain of aliases is walked once
            step = parent[item][0]
            parent[item] = (sign, name)
            sign *= step  # the sign from the next name on the path to the root (step = +-1)
        return (parent[path[0]][0] if path else 1.0), name

    kept_equations = []
    for expr, path, label in system.equations:
        pair = _alias_pair(expr, order0.__contains__)
        if pair is None:
            kept_equations.append((expr, path, label))
            continue
        a, b, sign = pair
        sa, ra = find(a)
        sb, rb = find(b)
        if ra == rb:
            kept_equations.append((expr, path, label))
            continue
        # a = sign * b  ->  sa*ra = sign*sb*rb ; eliminate one root in favour of the other
        if rb in protected and ra not in protected:
            parent[ra] = (sign * sb * sa, rb)
        else:
            parent[rb] = (sa * sign * sb, ra)
    if not parent:
        return {}
    system.equations = kept_equations
    mapping = {name: find(name) for name in parent}
    old, new = [], []
    for name, (sign, root) in mapping.items():
        variable = system.by_name[name]
        old.append(variable.symbol)
        new.append(sign * system.by_name[root].symbol)
        if name in system.derivative_of:
            old.append(system.by_name[system.derivative_of[name]].symbol)
            new.append(sign * system.derivative(system.by_name[root].symbol))
    substitute_everywhere(system, old, new)
    removed = set(mapping)
    removed |= {system.derivative_of[n] for n in mapping if n in system.derivative_of}
    system.variables = [v for v in system.variables if v.name not in removed]
    for name in removed:
        del system.by_name[name]
    for name in mapping:
        system.derivative_of.pop(name, None)
    return mapping


def substitute_everywhere(system, old, new):
    old_v, new_v = ca.vertcat(*old), ca.vertcat(*new)

    def sub(exprs):
        if not exprs:
            return []
        out = ca.substitute(ca.vertcat(*exprs), old_v, new_v)
        return [out[i] for i in range(out.shape[0])]

    eqs = sub([e for e, _, _ in system.equations])
    system.equations = [(e, p, l) for e, (_, p, l) in zip(eqs, system.equations)]
    exprs = sub([i[0] for i in system.initials])
    values = sub([i[1] for i in system.initials])
    system.initials = [(e, v) + i[2:] for e, v, i in zip(exprs, values, system.initials)]
    outs = sub([o[1] for o in system.outputs])
    system.outputs = [(o[0], e) + o[2:] for e, o in zip(outs, system.outputs)]
    zcs = sub([z[0] for z in system.zero_crossings])
    system.zero_crossings = [(e,) + z[1:] for e, z in zip(zcs, system.zero_crossings)]
    sw_e = sub([s[0] for s in system.switched])
    sw_a = sub([s[1] for s in system.switched])
    system.switched = [(e, a) + s[2:] for e, a, s in zip(sw_e, sw_a, system.switched)]
    gs = sub([g[0] for g in system.guards])
    system.guards = [(e,) + g[1:] for e, g in zip(gs, system.guards)]
    for attribute in ("stored", "dissipated", "supplied"):
        items = getattr(system, attribute)
        exprs = sub([x[1] for x in items])
        setattr(system, attribute, [(x[0], e) for e, x in zip(exprs, items)])


# ---- incidence and matching ---------------------------------------------------------------
def incidence(expr, index, system=None):
    """The sorted indices (in ``index``, by symbol name) of the symbols ``expr`` holds."""
    names = symbol_names(expr, system)
    return sorted({index[name] for name in names if name in index})


def symbol_names(expr, system=None):
    """The names of the symbols in ``expr``.  With ``system`` they are remembered there for
    each expression object, since the structure check and the index reduction both read the
    same equations (``ca.symvar`` is the larger part of their cost on big models)."""
    if system is None:
        return [s.name() for s in ca.symvar(expr)]
    known = vars(system).setdefault("_symbol_names", {})
    entry = known.get(id(expr))
    if entry is None or entry[0] is not expr:  # the expression is kept, so its id stays its own
        entry = known[id(expr)] = (expr, [s.name() for s in ca.symvar(expr)])
    return entry[1]


def _match(n_rows, rows_cols, n_cols):
    """Maximum bipartite matching; returns (row -> col, col -> row) arrays with -1 unmatched."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import maximum_bipartite_matching

    data, indices, indptr = [], [], [0]
    for cols in rows_cols:
        indices.extend(cols)
        data.extend([1] * len(cols))
        indptr.append(len(indices))
    graph = csr_matrix((data, indices, indptr), shape=(n_rows, n_cols))
    row_to_col = maximum_bipartite_matching(graph, perm_type="column")
    col_to_row = -np.ones(n_cols, dtype=int)
    for r, c in enumerate(row_to_col):
        if c >= 0:
            col_to_row[c] = r
    return row_to_col, col_to_row


def _owner(name):
    """The block of a variable: names are '<block path>.<name>' or '<block path>.<PORT>.<w|t|v|f>'
    (port names start with a capital letter)."""
    parts = name.split(".")
    if len(parts) >= 3 and parts[-1] in ("w", "t", "v", "f") and parts[-2][:1].isupper():
        return ".".join(parts[:-2])
    return ".".join(parts[:-1])


def check_structure(system):
    """Raise StructureError naming the blocks when equations and unknowns cannot be matched."""
    # the energy accumulators are determined by their own equations; leaving them out keeps
    # their power terms from hiding an undetermined velocity
    bases = [v for v in system.variables if v.order == 0 and not v.name.startswith("~")]
    base_index = {v.name: i for i, v in enumerate(bases)}
    by_symbol = {v.name: base_index[v.base] for v in system.variables if v.base in base_index}
    equations = [item for item in system.equations if item[1] != "energy"]
    rows = [incidence(e, by_symbol, system) for e, _, _ in equations]
    row_to_col, col_to_row = _match(len(rows), rows, len(bases))
    unmatched_rows = [r for r, c in enumerate(row_to_col) if c < 0]
    unmatched_cols = [c for c in range(len(bases)) if col_to_row[c] < 0]
    problems = []
    if unmatched_rows:
        # equations reachable from an unmatched equation by alternating paths: the
        # over-determined part
        seen_rows, frontier = set(unmatched_rows), list(unmatched_rows)
        while frontier:
            r = frontier.pop()
            for c in rows[r]:
                m = col_to_row[c]
                if m >= 0 and m not in seen_rows:
                    seen_rows.add(m)
                    frontier.append(m)
        owners = {_owner(bases[c].name) for r in seen_rows for c in rows[r]}
        blocks = sorted(({equations[r][1] for r in seen_rows} | owners) - {"node"})
        labels = sorted({f"{equations[r][1]} ({equations[r][2] or 'equation'})"
                         for r in unmatched_rows})
        problems.append(
            f"over-constrained motion: the blocks {', '.join(blocks)} impose more conditions "
            f"than there are unknowns (redundant: {', '.join(labels)}); for example two velocity "
            "sources, or a source and a reference, fixing the same degree of freedom")
    if unmatched_cols:
        columns = {}
        for r, cols in enumerate(rows):
            for c in cols:
                columns.setdefault(c, []).append(r)
        seen_cols, frontier = set(unmatched_cols), list(unmatched_cols)
        while frontier:
            c = frontier.pop()
            for r in columns.get(c, []):
                m = row_to_col[r]
                if m >= 0 and m not in seen_cols:
                    seen_cols.add(m)
                    frontier.append(m)
        names = sorted(bases[c].name for c in unmatched_cols)
        blocks = sorted({_owner(bases[c].name) for c in seen_cols})
        problems.append(
            f"undetermined motion: nothing determines {', '.join(names)} (blocks involved: "
            f"{', '.join(blocks)}); for example two torque sources meeting at a node with no "
            "inertia, spring or damper")
    if problems:
        raise StructureError("; ".join(problems))


# ---- Pantelides ---------------------------------------------------------------------------
class IndexReduction:
    """Result of Pantelides' algorithm on the system (equations appended, variables added)."""

    def __init__(self):
        self.differentiated_from = {}   # equation index -> index of the equation it derives from
        self.derivative_equation = {}   # equation index -> index of its derivative


def pantelides(system, max_rounds=20):
    """Differentiate equations until each highest derivative can be assigned an equation."""
    variables = system.variables  # grows as derivatives are created
    index = {}

    def sync():
        for position in range(len(index), len(variables)):
            index[variables[position].name] = position

    def highest(j):
        return variables[j].name not in system.derivative_of

    sync()
    rows = [set(incidence(e, index, system)) for e, _, _ in system.equations]
    result = IndexReduction()
    assign = {}  # variable index -> equation index

    def augment(start):
        """Iterative depth-first search for an augmenting path from equation ``start``."""
        colored_vars, colored_eqs = set(), {start}
        for j in rows[start]:
            if highest(j) and j not in assign:
                assign[j] = start
                return True, colored_vars, colored_eqs
        stack = [(start, iter(sorted(rows[start])))]
        path = []  # (equation, variable) pairs along the current path
        while stack:
            eq, candidates = stack[-1]
            for j in candidates:
                if not highest(j) or j in colored_vars:
                    continue
                colored_vars.add(j)
                nxt = assign[j]
                colored_eqs.add(nxt)
                free = next((k for k in rows[nxt] if highest(k) and k not in assign), None)
                if free is not None:
                    assign[free] = nxt
                    assign[j] = eq
                    for eq_, var_ in path:
                        assign[var_] = eq_
                    return True, colored_vars, colored_eqs
                path.append((eq, j))
                stack.append((nxt, iter(sorted(rows[nxt]))))
                break
            else:
                stack.pop()
                if path:
                    path.pop()
        return False, colored_vars, colored_eqs

    for k in range(len(system.equations)):
        i = k
        rounds = 0
        while True:
            ok, colored_vars, colored_eqs = augment(i)
            if ok:
                break
            rounds += 1
            if rounds > max_rounds or not rows[i]:
                _, path, label = system.equations[i]
                raise StructureError(
                    f"the equations of block {path} ({label or 'equation'}) cannot be solved "
                    "for any unknown even after differentiation; the network is singular")
            for j in sorted(colored_vars):
                system.derivative(variables[j].symbol)
            sync()
            for e in sorted(colored_eqs):
                expr, path, label = system.equations[e]
                rate = system.time_derivative(expr)
                sync()
                new_eq = len(system.equations)
                system.equations.append((rate, path, (label or "equation") + " (differentiated)"))
                rows.append(set(incidence(rate, index)))
                result.differentiated_from[new_eq] = e
                result.derivative_equation[e] = new_eq
            for j in sorted(colored_vars):
                derivative = index[system.derivative_of[variables[j].name]]
                assign[derivative] = result.derivative_equation[assign.pop(j)]
            i = result.derivative_equation[i]
    return result


def select_dummy_derivatives(system, reduction, point):
    """Choose dummy derivatives; returns the set of variable names that become algebraic.

    ``point(symbols)`` returns numeric values for the given symbols (the start point)."""
    derived = set(reduction.differentiated_from)
    if not derived:
        return set()
    variables = {v.name: v for v in system.variables}
    highest = [e for e in derived if e not in reduction.derivative_equation]
    dummies = set()
    equations = sorted(highest)
    candidates = None
    while equations:
        exprs = [system.equations[e][0] for e in equations]
        if candidates is None:
            names = set()
            for expr in exprs:
                for s in ca.symvar(expr):
                    v = variables.get(s.name())
                    if v is not None and v.order >= 1 and v.name not in system.derivative_of:
                        names.add(v.name)
            candidates = sorted(names)
        chosen = _independent_columns(exprs, [variables[n].symbol for n in candidates], system,
                                      point)
        if len(chosen) < len(equations):
            paths = sorted({system.equations[e][1] for e in equations})
            raise StructureError(
                "index reduction failed: the differentiated equations of blocks "
                f"{', '.join(paths)} cannot be solved for their highest derivatives")
        picked = [candidates[c] for c in chosen]
        dummies.update(picked)
        equations = sorted(reduction.differentiated_from[e] for e in equations
                           if reduction.differentiated_from[e] in derived)
        # one differentiation less: the variables whose derivatives were picked
        lower = {}
        for v in system.variables:
            if v.name in system.derivative_of:
                lower[system.derivative_of[v.name]] = v.name
        candidates = sorted(lower[n] for n in picked if variables[lower[n]].order >= 1)
    return dummies


def _independent_columns(exprs, symbols, system, point):
    """Indices of len(exprs) columns of d(exprs)/d(symbols) that form a nonsingular block."""
    import scipy.linalg

    if not symbols:
        return []
    f = ca.Function("h", [ca.vertcat(*point.inputs)], [ca.jacobian(ca.vertcat(*exprs),
                                                                    ca.vertcat(*symbols))])
    matrix = np.array(f(point.values)).astype(float)
    _, r, pivots = scipy.linalg.qr(matrix, pivoting=True, mode="economic")
    diag = np.abs(np.diag(r)) if r.size else np.zeros(0)
    scale = diag[0] if diag.size and diag[0] > 0 else 1.0
    rank = int(np.sum(diag > 1e-9 * scale))
    return sorted(pivots[:rank].tolist())


# ---- explicit algebraic unknowns ------------------------------------------------------------
def eliminate_explicit(system, candidates, rates):
    """Substitute out the algebraic unknowns that a linear equation gives explicitly; returns
    the set of eliminated names.

    An unknown x qualifies when it enters every equation linearly (its coefficients hold no
    unknowns), and some equation c*x + h = 0 that is linear in all its unknowns holds it with
    a constant coefficient c: then x = -h/c.  A port's torque, a damper's or a linear
    spring's, a velocity that a gear relates to another, are such unknowns.  Substituting a
    linear definition into linear appearances changes nothing that Newton's method sees, so
    the consistent initialisation finds the same state as on the whole system; an unknown
    inside a nonlinear characteristic (a friction law) stays.  Each equation gives at most one
    unknown, the blocks' own equations chosen before the node balances (a port's torque comes
    from its block; the node balance stays as the equation of motion).  Definitions that
    depend on each other in a cycle (an algebraic loop) stay equations; the others are
    resolved in order of dependence and substituted everywhere.  The energy accumulators'
    equations are bookkeeping: they neither define an unknown nor count as an appearance.
    ``rates`` names the derivatives that are the rates y' of the states: an unknown that an
    initial-value condition or a switched constraint holds is never defined by them."""
    unknowns = set(system.by_name)
    physical = [i for i, (_, path, _) in enumerate(system.equations) if path != "energy"]
    # the unknowns of a block with modes (a clutch, a hard stop) stay, with its equations:
    # their values in each mode come from the block's own equations, exactly, and the
    # consistent state after its events is found on them
    modes = {symbol.name() for *_, symbol in system.modes}
    switching = {path for expr, path, _ in system.equations
                 if any(n in modes for n in symbol_names(expr, system))}
    candidates = [n for n in candidates if _owner(n) not in switching]
    linear = _entering_linearly(system, physical, candidates, unknowns | modes)
    # an unknown given by rates stays where the energy balance holds it nonlinearly (a power
    # F v): the consistent state after an event must meet that balance in the rates too
    energy = [i for i, (_, path, _) in enumerate(system.equations) if path == "energy"]
    linear_in_energy = (_entering_linearly(system, energy, list(linear), unknowns | modes)
                        if energy else linear)
    # the initial-value conditions and the switched constraints are read with y alone: what
    # they hold must not be given by the rates
    held = set()
    for expressions in ([i[0] for i in system.initials], [i[1] for i in system.initials],
                        [s[0] for s in system.switched], [s[1] for s in system.switched]):
        for expr in expressions:
            held.update(symbol_names(expr))
    chosen = {}  # equation index -> (variable name, coefficient)
    taken = set()
    linear_equation = {}  # equation index -> whether it is affine in its unknowns
    for rank in range(3):  # the unknown's own block's equations, other blocks', node balances
        for i in physical:
            expr, path, _ = system.equations[i]
            if i in chosen or path in switching or (path == "node") != (rank == 2):
                continue
            inside = symbol_names(expr, system)
            names = [n for n in inside if n in linear and n not in taken
                     and (rank != 0 or _owner(n) == path)]
            if not names:
                continue
            if i not in linear_equation:
                linear_equation[i] = _is_linear(expr, inside, system, unknowns)
            if not linear_equation[i]:
                continue
            with_rates = any(n in rates for n in inside)
            for name in names:
                if with_rates and (name in held or name not in linear_in_energy):
                    continue
                coefficient = ca.jacobian(expr, system.by_name[name].symbol)
                if coefficient.is_constant() and float(coefficient) != 0.0:
                    chosen[i] = (name, float(coefficient))
                    taken.add(name)
                    break
    rows = list(chosen)
    names = [chosen[i][0] for i in rows]
    definitions = []
    for i in rows:
        name, coefficient = chosen[i]
        expr, symbol = system.equations[i][0], system.by_name[name].symbol
        definitions.append(-ca.substitute(expr, symbol, ca.SX(0.0)) / coefficient)
    keep = _acyclic(definitions, {name: k for k, name in enumerate(names)})
    rows = [i for i, k in zip(rows, keep) if k]
    names = [n for n, k in zip(names, keep) if k]
    definitions = [d for d, k in zip(definitions, keep) if k]
    if not names:
        return set()
    sequence = _dependence_order(definitions, {name: k for k, name in enumerate(names)})
    symbols = [system.by_name[names[k]].symbol for k in sequence]
    resolved, _ = ca.substitute_inplace(symbols, [definitions[k] for k in sequence], [], False)
    dropped = set(rows)
    system.equations = [e for i, e in enumerate(system.equations) if i not in dropped]
    substitute_everywhere(system, symbols, resolved)
    eliminated = set(names)
    system.variables = [v for v in system.variables if v.name not in eliminated]
    for name in eliminated:
        del system.by_name[name]
    return eliminated


def _entering_linearly(system, rows, candidates, unknowns):
    """The candidates whose coefficient in each of the equations ``rows`` holds none of
    ``unknowns``."""
    if not rows or not candidates:
        return set()
    F = ca.vertcat(*[system.equations[i][0] for i in rows])
    X = ca.vertcat(*[system.by_name[n].symbol for n in candidates])
    return set(candidates) - {candidates[c] for c in _coefficients_holding(F, X, unknowns)}


def _is_linear(expr, names, system, unknowns):
    """Whether expr is affine in every unknown it holds."""
    inside = ca.vertcat(*[system.by_name[n].symbol for n in names if n in unknowns])
    return not _coefficients_holding(expr, inside, unknowns)


def _coefficients_holding(F, X, unknowns):
    """The columns of dF/dX with an entry that holds one of ``unknowns`` (the unknowns that
    F holds nonlinearly, with others or alone)."""
    coefficients = ca.jacobian(F, X)
    columns = coefficients.sparsity().get_col()
    return {c for c, entry in zip(columns, coefficients.nonzeros())
            if not entry.is_constant() and any(s.name() in unknowns for s in ca.symvar(entry))}


def _dependencies(definitions, position):
    """For each definition, the positions of the other defined unknowns it refers to."""
    return [[position[n] for n in symbol_names(d) if n in position] for d in definitions]


def _acyclic(definitions, position):
    """False for the definitions inside a cycle of mutual dependence."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    edges = [(k, j) for k, deps in enumerate(_dependencies(definitions, position)) for j in deps]
    n = len(definitions)
    if not edges:
        return [True] * n
    rows, cols = zip(*edges)
    graph = sp.csr_matrix((np.ones(len(edges)), (rows, cols)), shape=(n, n))
    _, labels = connected_components(graph, directed=True, connection="strong")
    sizes = np.bincount(labels)
    return (sizes[labels] == 1).tolist()


def _dependence_order(definitions, position):
    """Positions ordered so that each definition comes after those it refers to."""
    dependencies = _dependencies(definitions, position)
    users = [[] for _ in definitions]
    waiting = [len(deps) for deps in dependencies]
    for k, deps in enumerate(dependencies):
        for j in deps:
            users[j].append(k)
    ready = [k for k, count in enumerate(waiting) if count == 0]
    sequence = []
    while ready:
        k = ready.pop()
        sequence.append(k)
        for user in users[k]:
            waiting[user] -= 1
            if waiting[user] == 0:
                ready.append(user)
    return sequence
