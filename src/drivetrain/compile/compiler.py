"""Network compiler: flat network -> index-1 DAE -> generated functions (``CompiledSystem``).

Pipeline: build every block's equations on shared node variables; add the node balances (the
through variables at a node sum to zero); eliminate aliases; check the structure; reduce the
index (Pantelides, dummy derivatives); lay the unknowns out in ``y``; generate the residual
F(t, y, y', p, m), its sparse Jacobian dF/dy + cj dF/dy', zero-crossing functions, observed
quantities, initial-value conditions and switched-constraint functions as CasADi functions, and
compile the ones that run per step or per row to machine code (``codegen/native.py``) unless
DRIVETRAIN_JIT=0, which evaluates them all with CasADi's virtual machine.

The result depends only on the structure of the model (block types, options, vector sizes,
connections); numbers enter at run time through the parameter vector ``p`` and the mode vector
``m``.  Compiled systems, their machine code included, are cached on disk by a hash of that
structure and of this package, so a cache hit compiles nothing.
"""

import functools
import hashlib
import logging
import os
import pathlib
import pickle

import numpy as np

from ..codegen.evaluator import CasadiFunctions
from ..errors import StructureError

LOG = logging.getLogger("drivetrain.compile")
VELOCITY_UNITS = ("rad/s", "m/s")
# the functions with the inputs (t, y, yp, p, m) that run at events and at the start
EVENT_FUNCTIONS = ("fixings", "fixings_jacobian", "switched", "switched_active",
                   "switched_jacobian", "stored_curvature")
SOURCE_ROOT = pathlib.Path(__file__).resolve().parents[1]


def jit_enabled():
    """False when DRIVETRAIN_JIT is 0 (or false, no, off): no machine code, CasADi evaluates."""
    return os.environ.get("DRIVETRAIN_JIT", "1").strip().lower() not in ("0", "false", "no", "off")


def cache_dir():
    """The folder of compiled systems: DRIVETRAIN_CACHE, default ~/.cache/drivetrain."""
    root = os.environ.get("DRIVETRAIN_CACHE")
    path = pathlib.Path(root) if root else pathlib.Path.home() / ".cache" / "drivetrain"
    path.mkdir(parents=True, exist_ok=True)
    return path


@functools.lru_cache(maxsize=1)
def package_fingerprint():
    digest = hashlib.sha256()
    for path in sorted(SOURCE_ROOT.rglob("*.py")):
        digest.update(str(path.relative_to(SOURCE_ROOT)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def structure_key(flat):
    parts = [package_fingerprint()]
    for path in sorted(flat.leaves):
        parts.append(repr((path, flat.leaves[path].signature())))
    parts.append(repr(sorted((d.name, tuple(m)) for d, m in flat.nodes)))
    parts.append(repr(sorted((s, tuple(k)) for s, k in flat.nets)))
    parts.append(repr(sorted((name, tuple(ends)) for name, ends in flat.exposed.items())))
    parts.append(f"jit={jit_enabled()}")
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:24]


class CompiledSystem:
    """Plain data describing the compiled equations, plus the loaded generated module."""

    def __init__(self):
        self.key = None
        self.slot_names = []          # name of each entry of y
        self.slot_units = []
        self.differential = None      # bool array: y[i] has a derivative in the DAE
        self.velocities = None        # bool array: y[i] is an angular or linear velocity
        self.guesses = None           # start values of y for the initialisation
        self.parameters = []          # (path, name, size or None, offset)
        self.n_parameters = 0
        self.modes = []               # (path, name, initial, log, labels)
        self.observables = []         # (name, unit, log)
        self.energy_columns = None    # indices in observe() of stored, dissipated, supplied power
        self.accumulators = None      # (supplied index, dissipated index) in y
        self.initials = []            # (path, parameter or None, must or None, label)
        self.zero_crossings = []      # (path, label)
        self.guards = []              # (path, message)
        self.switched = []            # (path, name)
        self.jac_rows = self.jac_cols = None
        self.fix_rows = self.fix_cols = None
        self.sw_rows = self.sw_cols = None
        self.n_states = 0
        self.n_equations = 0
        self.n_differentiated = 0
        self.dummies = []
        self.equation_labels = []     # (path, label) of each residual
        self.functions = None         # CasadiFunctions: every function, evaluated by CasADi
        self.object_code = None       # machine code of the hot functions (bytes), or None
        self.follows_rates = None     # bool array: algebraic unknowns found with the rates
        self.native = None            # the loaded machine code (codegen.native.NativeModel)
        self.wants_machine_code = False  # machine code is to be generated on first load()
        self.cache_path = None        # where this system is cached, if it is

    @property
    def n(self):
        return len(self.slot_names)

    def load(self):
        """Link the machine code into this process (once), generating it first if the system
        has none yet (and caching it); without machine code CasADi evaluates."""
        if self.wants_machine_code and self.object_code is None:
            self.object_code = _machine_code(self)
            self.wants_machine_code = self.object_code is not None
            if self.cache_path is not None:
                self.save()
        if self.object_code is not None and self.native is None:
            from ..codegen import machine_code
            from ..codegen.native import NativeModel
            from ..solve.sundials import accessor_symbols

            self.native = NativeModel(machine_code.load(self.object_code, accessor_symbols()),
                                      EVENT_FUNCTIONS)
        return self.native

    def save(self):
        """Write this system to its cache file, through a temporary file."""
        temporary = self.cache_path.with_name(f"{self.cache_path.name}.{os.getpid()}.tmp")
        try:
            with open(temporary, "wb") as handle:
                pickle.dump(self, handle)
            os.replace(temporary, self.cache_path)
        except OSError:  # a cache that cannot be written costs time, nothing else
            pass
        finally:
            if temporary.exists():
                temporary.unlink()

    def __getstate__(self):
        state = dict(self.__dict__)
        state["native"] = None      # machine code is linked per process
        state["cache_path"] = None  # the folder is this machine's
        return state


def compile_network(flat, use_cache=True):
    """The compiled system of a flat network, from the cache when it holds one.  Its machine
    code is generated on first ``load()`` (a ``check`` needs none) and then cached with it."""
    key = structure_key(flat)
    path = cache_dir() / f"system_{key}.pkl"
    if use_cache and path.exists():
        try:
            with open(path, "rb") as handle:
                compiled = pickle.load(handle)
            compiled.cache_path = path
            compiled.from_cache = True
            return compiled
        except Exception:  # a stale or broken cache entry is rebuilt
            pass
    compiled = _compile(flat)
    compiled.key = key
    compiled.from_cache = False
    if use_cache:
        compiled.cache_path = path
        compiled.save()
    return compiled


def _log_exposed_ports(system, flat, handles):
    """The ports of composite blocks and subsystems logged under their own names, as a leaf's
    are: ``<block>.<PORT>.w`` (the node's velocity) and ``.t`` (the torque the network outside
    applies there: the sum over the block's inner ports at that node), ``<block>.<PORT>`` for a
    signal output."""
    import casadi as ca

    node_of = {end: members for _, members in flat.nodes for end in members}
    for name, ends in flat.exposed.items():
        declarations = [flat.leaves[path].port_declaration(port) for path, port in ends]
        if not ends:
            continue
        if declarations[0].is_signal:
            if declarations[0].direction == "out":
                leaf = flat.leaves[ends[0][0]]
                unit = declarations[0].unit or leaf.signal_unit(ends[0][1]) or "1"
                system.add_output(name, handles[ends[0][0]][ends[0][1]].u, unit)
            continue
        domain = declarations[0].domain
        first = handles[ends[0][0]][ends[0][1]]
        inside = name.rsplit(".", 1)[0] + "."
        through = ca.sum1(ca.vertcat(*[getattr(handles[path][port], domain.through)
                                       for path, port in node_of[ends[0]]
                                       if path.startswith(inside)]))
        system.add_output(f"{name}.{domain.across}", getattr(first, domain.across),
                          domain.across_unit)
        system.add_output(f"{name}.{domain.through}", through, domain.through_unit)


def _compile(flat):
    import casadi as ca

    from ..core.builder import Builder, PortHandle
    from . import structure
    from .symbolic import SymbolicSystem

    system = SymbolicSystem()
    handles = {path: {} for path in flat.leaves}
    for domain, members in flat.nodes:
        first = f"{members[0][0]}.{members[0][1]}"
        across = system.new_variable(f"{first}.{domain.across}", domain.across_unit, log=False)
        throughs = []
        for leaf, port in members:
            through = system.new_variable(f"{leaf}.{port}.{domain.through}", domain.through_unit,
                                          log=False)
            handles[leaf][port] = PortHandle(**{domain.across: across, domain.through: through})
            throughs.append(through)
            system.add_output(f"{leaf}.{port}.{domain.across}", across, domain.across_unit)
            system.add_output(f"{leaf}.{port}.{domain.through}", through, domain.through_unit)
        label = "node [" + ", ".join(f"{a}.{b}" for a, b in members) + "]"
        system.add_equation(ca.sum1(ca.vertcat(*throughs)), "node", label)
    for source, sinks in flat.nets:
        leaf = flat.leaves[source[0]]
        unit = leaf.port_declaration(source[1]).unit or leaf.signal_unit(source[1]) or "1"
        value = system.new_variable(f"{source[0]}.{source[1]}", unit, log=True)
        for end in [source] + list(sinks):
            handles[end[0]][end[1]] = PortHandle(u=value)
    for path, component in flat.leaves.items():
        component.build(Builder(system, path, component, handles[path]))
    _log_exposed_ports(system, flat, handles)

    # energy bookkeeping: two accumulator states integrate supplied and dissipated power
    supplied = system.new_variable("~energy.supplied", "J", log=False)
    dissipated = system.new_variable("~energy.dissipated", "J", log=False)
    total_supplied = ca.sum1(ca.vertcat(*[p for _, p in system.supplied])) if system.supplied else 0
    total_dissipated = (ca.sum1(ca.vertcat(*[p for _, p in system.dissipated]))
                        if system.dissipated else 0)
    system.add_equation(system.derivative(supplied) - total_supplied, "energy", "supplied")
    system.add_equation(system.derivative(dissipated) - total_dissipated, "energy", "dissipated")
    system.add_initial(supplied, ca.SX(0.0), "energy", None, True, "energy.supplied")
    system.add_initial(dissipated, ca.SX(0.0), "energy", None, True, "energy.dissipated")
    total_stored = ca.sum1(ca.vertcat(*[e for _, e in system.stored])) if system.stored else 0
    system.add_output("~energy.stored", total_stored, "J", log=False)
    system.add_output("~energy.dissipated_power", total_dissipated, "W", log=False)
    system.add_output("~energy.supplied_power", total_supplied, "W", log=False)

    # every declared variable is observable under its own name
    named = {o[0] for o in system.outputs}
    for variable in list(system.variables):
        if variable.order == 0 and not variable.name.startswith("~") and variable.name not in named:
            system.add_output(variable.name, variable.symbol, variable.unit, log=variable.log)
    for path, name, initial, log, labels, symbol in system.modes:
        system.add_output(f"{path}.{name}", symbol, "1", log=log)

    structure.eliminate_aliases(system, protected={supplied.name(), dissipated.name()})
    structure.check_structure(system)
    n_before = len(system.equations)
    reduction = structure.pantelides(system)
    n_differentiated = len(system.equations) - n_before
    point = _start_point(system, ca)
    dummies = structure.select_dummy_derivatives(system, reduction, point)

    compiled = CompiledSystem()
    slots, rates = _layout(system, dummies, ca)
    # an unknown whose derivative is itself an unknown (a dummy derivative) stays, with it
    in_y = {v.name for v, _ in slots}
    explicit = [v.name for v, differential in slots if not differential
                and system.derivative_of.get(v.name) not in in_y]
    structure.eliminate_explicit(system, explicit, {r.name() for r in rates})
    slots, derivative_symbols = _layout(system, dummies, ca)
    if len(slots) != len(system.equations):
        raise StructureError(
            f"the compiled system has {len(system.equations)} equations for {len(slots)} "
            "unknowns after index reduction")
    compiled.slot_names = [v.name for v, _ in slots]
    compiled.slot_units = [v.unit for v, _ in slots]
    compiled.differential = np.array([d for _, d in slots], dtype=bool)
    compiled.velocities = np.array([v.unit in VELOCITY_UNITS for v, _ in slots], dtype=bool)
    compiled.guesses = np.array([v.guess for v, _ in slots], dtype=float)
    compiled.n_equations = len(system.equations)
    compiled.equation_labels = [(path, label) for _, path, label in system.equations]
    compiled.n_differentiated = n_differentiated
    compiled.dummies = sorted(dummies)
    index = {name: i for i, name in enumerate(compiled.slot_names)}
    compiled.accumulators = (index[supplied.name()], index[dissipated.name()])
    compiled.n_states = int(compiled.differential.sum()) - 2

    offset = 0
    p_symbols = []
    for path, name, size, symbols, _ in system.parameters:
        compiled.parameters.append((path, name, size, offset))
        p_symbols.extend(symbols)
        offset += len(symbols)
    compiled.n_parameters = offset
    compiled.modes = [(p, n, i, log, labels) for p, n, i, log, labels, _ in system.modes]

    t = system.time
    Y = ca.vertcat(*[v.symbol for v, _ in slots]) if slots else ca.SX(0, 1)
    YP = ca.vertcat(*derivative_symbols) if slots else ca.SX(0, 1)
    P = ca.vertcat(*p_symbols) if p_symbols else ca.SX.sym("p_unused", 0, 1)
    M = ca.vertcat(*[s for *_, s in system.modes]) if system.modes else ca.SX.sym("m_unused", 0, 1)
    cj = ca.SX.sym("cj")
    inputs = [t, Y, YP, P, M]
    names = ["t", "y", "yp", "p", "m"]

    F = ca.vertcat(*[e for e, _, _ in system.equations])
    dF_dy, dF_dyp = _jacobian(F, Y), _jacobian(F, YP)
    jac = dF_dy + cj * dF_dyp
    compiled.follows_rates = _follows_rates(dF_dy.sparsity(), dF_dyp.sparsity(),
                                            compiled.differential)
    jac_sparse = ca.Function("jacobian", inputs + [cj], [jac])
    sparsity = jac.sparsity()
    compiled.jac_rows = np.array(sparsity.row(), dtype=np.int64)
    compiled.jac_cols = np.array(sparsity.get_col(), dtype=np.int64)

    roots = [z for z, _, _ in system.zero_crossings] + [g for g, _, _ in system.guards]
    compiled.zero_crossings = [(p, l) for _, p, l in system.zero_crossings]
    compiled.guards = [(p, m) for _, p, m in system.guards]
    observed = [o[1] for o in system.outputs]
    # d2E/dy2 of the stored energy: the masses and inertias of the velocities (project())
    total_stored_y = next(o[1] for o in system.outputs if o[0] == "~energy.stored")
    compiled.observables = [(o[0], o[2], o[3]) for o in system.outputs]
    obs_index = {o[0]: i for i, o in enumerate(system.outputs)}
    compiled.energy_columns = (obs_index["~energy.stored"], obs_index["~energy.dissipated_power"],
                               obs_index["~energy.supplied_power"])

    fix = [e - v for e, v, *_ in system.initials]
    compiled.initials = [(i[2], i[3], i[4], i[5]) for i in system.initials]
    fix_jac = _jacobian(ca.vertcat(*fix), Y) if fix else ca.SX(0, Y.shape[0])
    compiled.fix_rows = np.array(fix_jac.sparsity().row(), dtype=np.int64)
    compiled.fix_cols = np.array(fix_jac.sparsity().get_col(), dtype=np.int64)
    sw = [s[0] for s in system.switched]
    sw_active = [s[1] for s in system.switched]
    compiled.switched = [(s[2], s[3]) for s in system.switched]
    sw_jac = ca.jacobian(ca.vertcat(*sw), Y) if sw else ca.SX(0, Y.shape[0])
    compiled.sw_rows = np.array(sw_jac.sparsity().row(), dtype=np.int64)
    compiled.sw_cols = np.array(sw_jac.sparsity().get_col(), dtype=np.int64)

    def vector(items):
        return ca.vertcat(*items) if items else ca.SX(0, 1)

    hot = [ca.Function("residual", inputs, [F]), jac_sparse,
           ca.Function("roots", inputs, [vector(roots)])]
    observe = ca.Function("observe", inputs, [vector(observed)])
    cold = [observe,
            ca.Function("fixings", inputs, [vector(fix)]),
            ca.Function("fixings_jacobian", inputs, [fix_jac]),
            ca.Function("switched", inputs, [vector(sw)]),
            ca.Function("switched_active", inputs, [vector(sw_active)]),
            ca.Function("switched_jacobian", inputs, [sw_jac]),
            ca.Function("stored_curvature", inputs,
                        [ca.densify(ca.diag(ca.hessian(total_stored_y, Y)[0]))])]
    compiled.functions = CasadiFunctions({f.name(): f.serialize() for f in hot + cold})
    compiled.sizes = {"roots": len(roots), "observe": len(observed), "fixings": len(fix),
                      "switched": len(sw), "jac_nnz": int(sparsity.nnz()),
                      "fix_nnz": int(fix_jac.nnz()), "sw_nnz": int(sw_jac.nnz()),
                      "instructions": sum(f.n_instructions() for f in hot + [observe])}
    compiled.wants_machine_code = jit_enabled()
    return compiled


def _machine_code(compiled):
    """Object code of the hot functions and the observed quantities; None (CasADi evaluates
    them) when an operation has no translation."""
    from ..codegen.llvm_ir import Untranslatable
    from ..codegen.native import model_object_code

    functions = [compiled.functions.function(name)
                 for name in ("residual", "jacobian", "roots", "observe")]
    at_events = [(name, compiled.functions.function(name)) for name in EVENT_FUNCTIONS]
    sizes = {"y": compiled.n, "m": len(compiled.modes), "observe": compiled.sizes["observe"]}
    try:
        return model_object_code(*functions, sizes, at_events)
    except Untranslatable as problem:
        LOG.warning("%s; this model's functions are evaluated by CasADi, which is slower",
                    problem)
        return None


DENSE_ROW = 64  # a residual depending on more unknowns than this is differentiated on its own


def _jacobian(F, X):
    """dF/dX, with the rows that depend on many unknowns (the energy balance's sums, a node
    joining thousands of ports) differentiated apart, in reverse mode.  In one Jacobian such a
    row makes CasADi's colouring need about as many directions as there are unknowns, which
    costs the square of the model's size (6,000 blocks: 18 s)."""
    import casadi as ca

    pattern = ca.jacobian_sparsity(F, X)
    per_row = np.bincount(np.array(pattern.row(), dtype=int), minlength=F.shape[0])
    dense = per_row > DENSE_ROW
    if not dense.any() or dense.all():
        return ca.jacobian(F, X)
    sparse_rows, dense_rows = np.flatnonzero(~dense).tolist(), np.flatnonzero(dense).tolist()
    stacked = ca.vertcat(ca.jacobian(F[sparse_rows], X), ca.jacobian(F[dense_rows], X))
    return stacked[np.argsort(sparse_rows + dense_rows).tolist(), :]


def _follows_rates(dF_dy, dF_dyp, differential):
    """Which algebraic unknowns are solved together with, or from, the rates of the states.

    Consistency at a given t and state x determines the rates x' and the algebraic unknowns z
    from F(t, x, x', z) = 0, whose matrix has the columns dF/dz and dF/dx'.  Match each unknown
    to an equation; an unknown depends on the unknowns its matched equation contains.  The
    algebraic unknowns reachable from a rate this way (a damper's torque, a relative velocity)
    behave like derivatives: their local error is the states' error over the step, so an error
    test on them forces needless tiny steps.  The others follow from the states alone (a
    signal, a spring's torque) and keep their error test."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import breadth_first_order, maximum_bipartite_matching

    n = differential.size
    rows, cols = [], []
    for pattern, keep in ((dF_dy, ~differential), (dF_dyp, differential)):
        pattern_rows, pattern_cols = np.array(pattern.row()), np.array(pattern.get_col())
        chosen = keep[pattern_cols] if pattern_cols.size else np.zeros(0, dtype=bool)
        rows.append(pattern_rows[chosen])
        cols.append(pattern_cols[chosen])
    rows, cols = np.concatenate(rows).astype(int), np.concatenate(cols).astype(int)
    follows = np.zeros(n, dtype=bool)
    if n == 0 or not differential.any():
        return follows
    matrix = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
    equation_of = maximum_bipartite_matching(matrix.tocsc(), perm_type="row")
    matched = equation_of >= 0
    # an edge j -> i when the equation matched to unknown i contains unknown j
    unknown_of_equation = np.full(n, -1)
    unknown_of_equation[equation_of[matched]] = np.flatnonzero(matched)
    edge_to = unknown_of_equation[rows]
    keep = edge_to >= 0
    source = n  # one extra node before every rate
    sources = np.flatnonzero(differential)
    graph = sp.csr_matrix((np.ones(keep.sum() + sources.size),
                           (np.concatenate([cols[keep], np.full(sources.size, source)]),
                            np.concatenate([edge_to[keep], sources]))), shape=(n + 1, n + 1))
    reached = breadth_first_order(graph, source, directed=True, return_predecessors=False)
    follows[reached[reached < n]] = True
    follows[differential] = False
    return follows


class _Point:
    def __init__(self, inputs, values):
        self.inputs = inputs
        self.values = values


def _start_point(system, ca):
    """Numbers for every symbol, used to pick dummy derivatives by a numeric rank test."""
    rng = np.random.default_rng(12345)
    inputs, values = [system.time], [0.0]
    for variable in system.variables:
        inputs.append(variable.symbol)
        values.append(variable.guess + rng.uniform(0.5, 1.5))
    for _, _, _, symbols, value in system.parameters:
        inputs.extend(symbols)
        values.extend(value if isinstance(value, tuple) else [value])
    for *_, initial, _log, _labels, symbol in [(m[0], m[1], m[2], m[3], m[4], m[5])
                                              for m in system.modes]:
        inputs.append(symbol)
        values.append(initial)
    return _Point(inputs, np.array(values, dtype=float))


def _layout(system, dummies, ca):
    """The unknowns y (with a flag: differential) and the symbols standing in y' for each."""
    slots, derivative_symbols = [], []
    from .structure import symbol_names

    used = {name for e, _, _ in system.equations for name in symbol_names(e, system)}
    for variable in system.variables:
        if variable.order != 0:
            continue
        chain = [variable]
        while chain[-1].name in system.derivative_of and \
                system.derivative_of[chain[-1].name] in used:
            chain.append(system.by_name[system.derivative_of[chain[-1].name]])
        # the variable and its dummy derivatives are unknowns of y; an unknown whose next
        # derivative is not a dummy is differential, with that derivative as its y'
        for level, member in enumerate(chain):
            above = chain[level + 1] if level + 1 < len(chain) else None
            above_is_derivative = above is not None and above.name not in dummies
            if member.order > 0 and member.name not in dummies:
                if above_is_derivative:
                    raise StructureError(
                        f"{variable.name}: the network needs its second derivative as a state; "
                        "add inertia or compliance where a velocity is prescribed")
                continue
            slots.append((member, above_is_derivative))
            derivative_symbols.append(above.symbol if above_is_derivative
                                      else ca.SX.sym(f"unused_der({member.name})"))
    return slots, derivative_symbols
