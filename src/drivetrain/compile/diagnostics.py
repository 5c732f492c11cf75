"""Diagnostics that name blocks and ports: a network's structure, before anything is compiled,
and the compiled equations at a state where they are singular.

``diagnose(flat)`` looks at a flat network (see ``core/network.py``) and finds

* the conserving ports that are connected to nothing (a free end: the torque or force there is
  zero), which a user often meant to connect;
* the parts of the network that are under-determined (unknowns that no equation fixes, such as
  the speed of a node that only a massless element touches) or over-determined (more
  conditions than unknowns, such as a torque source whose other end is free: its torque must
  be both zero and the commanded value).

The parts come from a Dulmage-Mendelsohn decomposition of the incidence between equations and
unknowns: after a maximum matching (Hopcroft-Karp, through scipy), the unknowns reachable from
an unmatched unknown by alternating paths (equation containing it -> the unknown matched to
that equation) form the under-determined part, and the equations reachable the same way from
an unmatched equation form the over-determined part.  Each variable counts once, whatever
derivatives of it appear, as in the compiler's own check.

The incidence is assembled from one pattern per block *kind* (type, options and vector sizes):
the block's equations are written once on fresh symbols and recorded as which of its own
unknowns and port variables each equation contains.  The work is linear in the size of the
network, so a model of 20,000 blocks is checked in a few seconds.

``diagnose_state(flat, compiled, matrix)`` decomposes the compiled equations the same way, with
the entries of their Jacobian that are exactly zero at one state left out: a disengaged clutch
transmits no torque whatever its slip, so the speed of a node between two open clutches is
fixed by the structure but not at that state.
"""

import dataclasses

import numpy as np

from ..errors import StructureError
from ..limits import listed


@dataclasses.dataclass(frozen=True)
class Part:
    """An under- or over-determined part of the network.

    ``unknowns`` says in words which quantities are involved, ``blocks`` the blocks whose
    equations or variables take part (and those at its nodes), ``free_ports`` the unconnected
    ports among them, ``redundant`` (over-determined parts only) the equations no unknown is
    left for, and ``at_state`` whether the part is singular only at one state (with the values
    the equations have there) rather than by the network's structure."""

    kind: str                # "under" or "over"
    unknowns: tuple
    blocks: tuple
    free_ports: tuple
    redundant: tuple = ()
    at_state: bool = False

    def clause(self):
        """What is wrong, in words (without the free ports, which ``Diagnosis`` names once)."""
        blocks = ", ".join(self.blocks)
        if self.kind == "under":
            verb = "is" if len(self.unknowns) == 1 else "are"
            return f"{_and(self.unknowns)} {verb} not determined (blocks involved: {blocks})"
        who = f"the blocks {blocks} impose" if len(self.blocks) > 1 else \
            f"the block {blocks} imposes"
        return (f"{who} more conditions than there are unknowns "
                f"(redundant: {', '.join(self.redundant)})")

    def hint(self):
        if self.free_ports:
            return "connect the free port" + ("s" if len(self.free_ports) > 1 else "")
        if self.at_state:
            return ("nothing the blocks do in this state fixes it, e.g. a disengaged clutch "
                    "beside a node without inertia; add inertia there or start engaged")
        if self.kind == "under" and any(u.startswith("the torque at") or
                                        u.startswith("the force at") for u in self.unknowns):
            return ("two ideal constraints fixing the same motion leave the torque (force) "
                    "between them undetermined")
        if self.kind == "under":
            return ("for example two torque sources meeting at a node with no inertia, spring "
                    "or damper")
        return ("for example two velocity sources, or a source and a reference, fixing the "
                "same motion")


@dataclasses.dataclass(frozen=True)
class Diagnosis:
    """What ``diagnose`` found: free ports (not an error by themselves) and the parts of the
    network that no simulation could solve."""

    free_ports: tuple
    parts: tuple

    @property
    def problems(self):
        """One line per problem: the parts that share free ports are told together, e.g.
        "drive.C is not connected to anything; the speed of node [drive.C] is not determined
        (blocks involved: drive) and the blocks ... impose more conditions ...; connect the
        free port"."""
        together = {}
        for number, part in enumerate(self.parts):
            together.setdefault(part.free_ports or number, []).append(part)
        lines = []
        for free, parts in together.items():
            prefix = ""
            if isinstance(free, tuple):
                verb = "is" if len(free) == 1 else "are"
                prefix = f"{_and(free)} {verb} not connected to anything; "
            clauses = " and ".join(part.clause() for part in parts)
            lines.append(f"{prefix}{clauses}; {parts[0].hint()}")
        return lines

    def raise_if_unsolvable(self):
        if self.parts:
            error = StructureError("; ".join(self.problems))
            error.problems = self.problems
            raise error


def diagnose(flat):
    """Free ports and under-/over-determined parts of a flat network (a ``Diagnosis``)."""
    return _diagnosis(_NetworkIncidence(flat))


def diagnose_state(flat, compiled, matrix):
    """The parts of the compiled equations that are singular at one state: ``matrix`` is their
    index-1 Jacobian there (sparse), whose exact zeros (a clutch without pressure transmits
    no torque, whatever its slip) can leave a speed undetermined that the structure alone
    fixes."""
    return _diagnosis(_NumericIncidence(flat, compiled, matrix))


def _diagnosis(incidence):
    parts = _dulmage_mendelsohn(incidence)
    if incidence.at_state and any(part.kind == "under" for part in parts):
        # a square system singular at a state: its over-determined part only mirrors the
        # under-determined one; the undetermined speeds are what a user can act on
        parts = [part for part in parts if part.kind == "under"]
    return Diagnosis(tuple(sorted(incidence.free_ports)), tuple(parts))


# ---- one pattern per kind of block ----------------------------------------------------------
_PATTERNS = {}


class _Pattern:
    """A block kind's equations as lists of local unknown keys.

    A key is ``("port", PORT, "across" | "through")`` for a conserving port's variables,
    ``("signal", PORT)`` for a signal port's value, or ``("own", name)`` for the block's own
    variables (states and algebraic variables)."""

    def __init__(self, component):
        import casadi as ca

        from ..core.builder import Builder, PortHandle
        from .symbolic import SymbolicSystem

        system = SymbolicSystem()
        handles, keys = {}, {}
        for port in component.active_ports():
            if port.is_signal:
                value = system.new_variable(f"~port.{port.name}", "1")
                handles[port.name] = PortHandle(u=value)
                keys[value.name()] = ("signal", port.name)
            else:
                domain = port.domain
                across = system.new_variable(f"~port.{port.name}.across", domain.across_unit)
                through = system.new_variable(f"~port.{port.name}.through", domain.through_unit)
                handles[port.name] = PortHandle(**{domain.across: across,
                                                   domain.through: through})
                keys[across.name()] = ("port", port.name, "across")
                keys[through.name()] = ("port", port.name, "through")
        component.build(Builder(system, "~block", component, handles))
        for variable in system.variables:
            if variable.order == 0 and variable.name not in keys:
                keys[variable.name] = ("own", variable.name[len("~block."):])
        base_of = {v.name: v.base for v in system.variables}
        self.equations = []
        for expr, _, label in system.equations:
            found = {keys[base_of[s.name()]] for s in ca.symvar(expr) if s.name() in base_of}
            self.equations.append((label, sorted(found)))
        self.own = sorted({key for key in keys.values() if key[0] == "own"})


def _pattern(component):
    kind = (type(component), component.signature())
    if kind not in _PATTERNS:
        _PATTERNS[kind] = _Pattern(component)
    return _PATTERNS[kind]


# ---- the incidence of the whole network ---------------------------------------------------
class _Incidence:
    """Equations (rows) and unknowns (columns), with what each one is in a user's words."""

    def __init__(self, flat):
        self.unknowns = []       # (description, block or None, node index or None)
        self.rows = []           # column indices of each equation
        self.row_blocks = []     # the block of each equation (None for a node balance)
        self.row_labels = []
        self.node_labels = []
        self.free_ports = []
        self.node_free = []      # the free port of each node, or None
        self.node_blocks = []    # the blocks at each node
        self.at_state = False    # True: the incidence of the equations at one state
        exposures = {}           # leaf port -> the ports of composites and subsystems on it
        for name, ends in flat.exposed.items():
            for end in ends:
                exposures.setdefault(end, []).append(name)
        for domain, members in flat.nodes:
            self.node_blocks.append({path for path, _ in members})
            self.node_labels.append("node [" + ", ".join(f"{a}.{b}" for a, b in members) + "]")
            self.node_free.append(_free_port(members, exposures))
            free = self.node_free[-1]
            if free:
                self.free_ports.append(free)

    def _unknown(self, description, block, node):
        self.unknowns.append((description, block, node))
        return len(self.unknowns) - 1

    def _equation(self, columns, block, label):
        self.rows.append(columns)
        self.row_blocks.append(block)
        self.row_labels.append(label)


def _free_port(members, exposures):
    """The port connected to nothing, if the node ``members`` is one: a leaf's port alone at
    its node, or the port of a composite block or subsystem that nothing outside it joins
    (named as the user wrote it: ``sync.R``, not the inner ``sync.cone.R``)."""
    names = {name for member in members for name in exposures.get(member, ())}
    unjoined = [name for name in names
                if all(path.startswith(name.rsplit(".", 1)[0] + ".") for path, _ in members)]
    if unjoined:
        return min(unjoined, key=lambda name: (name.count("."), name))  # the outermost
    return f"{members[0][0]}.{members[0][1]}" if len(members) == 1 else None


def _speed(domain, node_label):
    return f"the {'speed' if domain.across == 'w' else 'velocity'} of {node_label}"


def _through(domain, path, port):
    return f"the {'torque' if domain.through == 't' else 'force'} at {path}.{port}"


class _NetworkIncidence(_Incidence):
    """The structure of the network's equations, from the blocks' patterns and the nodes."""

    def __init__(self, flat):
        super().__init__(flat)
        column_of = {}           # (path, key) -> column
        for index, (domain, members) in enumerate(flat.nodes):
            label = self.node_labels[index]
            across = self._unknown(_speed(domain, label), None, index)
            throughs = []
            for path, port in members:
                column_of[(path, ("port", port, "across"))] = across
                column = self._unknown(_through(domain, path, port), path, index)
                column_of[(path, ("port", port, "through"))] = column
                throughs.append(column)
            self._equation(throughs, None, label)
        for source, sinks in flat.nets:
            column = self._unknown(f"the signal {source[0]}.{source[1]}", source[0], None)
            for path, port in [source] + list(sinks):
                column_of[(path, ("signal", port))] = column
        for path, component in flat.leaves.items():
            pattern = _pattern(component)
            for key in pattern.own:
                column_of[(path, key)] = self._unknown(f"{path}.{key[1]}", path, None)
            for label, keys in pattern.equations:
                self._equation([column_of[(path, key)] for key in keys], path,
                               f"{path} ({label or 'equation'})")


class _NumericIncidence(_Incidence):
    """The compiled equations at one state: the entries of their index-1 Jacobian (dF/dz for
    algebraic unknowns z, dF/dx' for differential ones x) that are not exactly zero there."""

    def __init__(self, flat, compiled, matrix):
        from .structure import _owner

        super().__init__(flat)
        self.at_state = True
        nodes = {}
        for index, (domain, members) in enumerate(flat.nodes):
            first = f"{members[0][0]}.{members[0][1]}"
            nodes[f"{first}.{domain.across}"] = (_speed(domain, self.node_labels[index]), None,
                                                 index)
            for path, port in members:
                nodes[f"{path}.{port}.{domain.through}"] = (_through(domain, path, port), path,
                                                            index)
        for name in compiled.slot_names:
            base = name
            while base.startswith("der(") and base.endswith(")"):  # a dummy derivative
                base = base[len("der("):-1]
            self.unknowns.append(nodes.get(name) or (unknown_description(name), _owner(base),
                                                     None))
        matrix = matrix.tocsr()
        matrix.eliminate_zeros()
        for r, (path, label) in enumerate(compiled.equation_labels):
            columns = matrix.indices[matrix.indptr[r]:matrix.indptr[r + 1]].tolist()
            block = None if path in ("node", "energy") else path
            self._equation(columns, block, equation_description(compiled, r))


# ---- names a user knows -------------------------------------------------------------------
_ENERGY_UNKNOWNS = {"~energy.supplied": "the energy supplied by the sources",
                    "~energy.dissipated": "the energy dissipated by the blocks"}
_ENERGY_EQUATIONS = {"supplied": "the sum of the power the sources supply",
                     "dissipated": "the sum of the power the blocks dissipate"}


def energy_rows(compiled):
    """The rows of the energy bookkeeping (the accumulators' equations): they follow from the
    model's other equations and are never a cause of a failure."""
    accumulators = np.isin(compiled.jac_cols, list(compiled.accumulators))
    return set(int(r) for r in compiled.jac_rows[accumulators])


def energy_fixings(compiled):
    """The initial values of the energy bookkeeping (both accumulators start at zero)."""
    accumulators = np.isin(compiled.fix_cols, list(compiled.accumulators))
    return set(int(r) for r in compiled.fix_rows[accumulators])


def equation_description(compiled, row):
    """Equation ``row`` of the compiled system as a user knows it: a node's balance, an equation
    of a block (with its label), or the energy bookkeeping."""
    path, label = compiled.equation_labels[row]
    if row in energy_rows(compiled):
        return _ENERGY_EQUATIONS.get(label, "the energy bookkeeping")
    if path == "node":
        return label
    return f"{path} ({label or 'equation'})"


def unknown_description(name):
    """An unknown of the compiled system by a name the user knows: ``der(x)`` (an acceleration
    that the index reduction made an unknown) is the rate of change of x."""
    if name in _ENERGY_UNKNOWNS:
        return _ENERGY_UNKNOWNS[name]
    if name.startswith("der(") and name.endswith(")"):
        return f"the rate of change of {unknown_description(name[len('der('):-1])}"
    return name.lstrip("~")


# ---- Dulmage-Mendelsohn ---------------------------------------------------------------------
def _dulmage_mendelsohn(incidence):
    from .structure import _match

    rows, n_cols = incidence.rows, len(incidence.unknowns)
    row_to_col, col_to_row = _match(len(rows), rows, n_cols)
    columns = [[] for _ in range(n_cols)]
    for r, cols in enumerate(rows):
        for c in cols:
            columns[c].append(r)
    parts = []
    # under-determined: unknown -> equations containing it -> the unknowns matched to them
    for seeds, reached_rows, reached_cols in _reach(
            [c for c in range(n_cols) if col_to_row[c] < 0],
            lambda c: columns[c], lambda r: [row_to_col[r]] if row_to_col[r] >= 0 else []):
        parts.append(_part(incidence, "under", seeds, reached_rows, reached_cols))
    # over-determined: equation -> its unknowns -> the equations matched to them
    for seeds, reached_cols, reached_rows in _reach(
            [r for r in range(len(rows)) if row_to_col[r] < 0],
            lambda r: rows[r], lambda c: [col_to_row[c]] if col_to_row[c] >= 0 else []):
        parts.append(_part(incidence, "over", seeds, reached_rows, reached_cols))
    return parts


def _reach(starts, across, back):
    """Alternating-path search from the unmatched vertices ``starts``; yields (seeds, vertices
    of the other side, vertices of the starts' side) for each connected group found."""
    same, other = set(starts), set()
    frontier = list(starts)
    while frontier:
        vertex = frontier.pop()
        for item in across(vertex):
            other.add(item)
            for nxt in back(item):
                if nxt not in same:
                    same.add(nxt)
                    frontier.append(nxt)
    parent = {}

    def find(key):
        parent.setdefault(key, key)
        while parent[key] != key:
            parent[key] = parent[parent[key]]
            key = parent[key]
        return key

    for vertex in same:
        for item in across(vertex):
            parent[find(("other", item))] = find(("same", vertex))
    groups = {}
    for vertex in same:
        groups.setdefault(find(("same", vertex)), [set(), set(), set()])[2].add(vertex)
    for item in other:
        groups[find(("other", item))][1].add(item)
    for start in starts:
        groups[find(("same", start))][0].add(start)
    for seeds, others, members in groups.values():
        yield seeds, others, members


def _part(incidence, kind, seeds, rows, cols):
    unknowns = incidence.unknowns
    blocks = {incidence.row_blocks[r] for r in rows} | {unknowns[c][1] for c in cols}
    nodes = {unknowns[c][2] for c in cols} | {unknowns[c][2] for r in rows
                                              for c in incidence.rows[r]}
    nodes.discard(None)
    free = sorted({incidence.node_free[n] for n in nodes} - {None})
    for node in nodes:
        blocks |= incidence.node_blocks[node]
    blocks |= {port.rsplit(".", 1)[0] for port in free}
    blocks = {block for block in blocks if block and not block.startswith("~")}  # bookkeeping
    if kind == "under":
        # which unknown a matching leaves out is arbitrary: name the node speeds of the part
        # (what a user can act on), else the unknowns left out
        speeds = sorted({unknowns[c][0] for c in cols if unknowns[c][1] is None})
        what = _first(speeds or sorted(unknowns[c][0] for c in seeds))
        redundant = ()
    else:
        what = ()
        redundant = _first(sorted(incidence.row_labels[r] for r in seeds))
    return Part(kind, what, _first(sorted(blocks)), _first(free), redundant, incidence.at_state)


def _first(items, count=8):
    """At most ``count`` items, the last one saying how many there are in all."""
    items = list(items)
    if len(items) <= count:
        return tuple(items)
    return tuple(items[:count - 1]) + (f"{len(items) - count + 1} more",)


def _and(items):
    return listed(items, last=" and ")
