"""Networks of blocks, subsystems, and flattening into nodes.

A ``Network`` holds named blocks (components or subsystem instances), connection lines (each a
list of ports joined into one node) and, for a subsystem, its exposed ports.  ``flatten`` turns
a network into leaf components with dotted paths, conserving nodes and signal nets.
"""

import difflib

from .. import limits
from ..errors import ConnectionError, ModelError, ParameterError, StructureError
from ..limits import shorten
from .component import NAME_PATTERN, Component, Composite


class Network:
    def __init__(self, name="model"):
        self.name = name
        self.blocks = {}
        self.connections = []
        self.exposed = {}

    # ---- building ------------------------------------------------------------------------
    def add(self, name: str, block_type: "str | type[Component] | Network", /,
            **values) -> "Component | SubsystemInstance":
        """Add a block; ``block_type`` is a type name, a Component class or a subsystem."""
        if not isinstance(name, str) or not NAME_PATTERN.fullmatch(name):
            raise ModelError(f"{self.name}: block name {name!r} is not valid; use letters, digits "
                             "and _ , not starting with a digit")
        if name in self.blocks:
            raise ModelError(f"{self.name}: a block named {name!r} exists already")
        if isinstance(block_type, Network):
            if values:
                raise ParameterError(f"{self.name}: subsystem block {name!r} takes no parameters; "
                                     f"set inner ones with set('{name}.<block>.<parameter>', value)")
            block = SubsystemInstance(name, block_type)
        else:
            cls = resolve_type(block_type, f"{self.name}: block {name!r}")
            block = cls(name, **values)
        self.blocks[name] = block
        return block

    def connect(self, *ports: str) -> None:
        """Join ports (``"block.PORT"``) into one node or signal net."""
        if len(ports) == 1 and isinstance(ports[0], (list, tuple)):
            ports = tuple(ports[0])
        if len(ports) < 2:
            raise ConnectionError(f"{self.name}: a connection joins two or more ports, got "
                                  f"{shorten(ports)}")
        for port in ports:
            self._check_port(port)
        self.connections.append(tuple(ports))

    def expose(self, port_name: str, *inner: str) -> None:
        """Make inner ports available as this subsystem's port ``port_name``."""
        for port in inner:
            self._check_port(port, "exposed port")
        self.exposed.setdefault(port_name, []).extend(inner)

    def _check_port(self, text, what="connection"):
        if not isinstance(text, str) or "." not in text:
            raise ConnectionError(f"{self.name}: a port is written 'block.PORT', got "
                                  f"{shorten(text)}")
        block_name, port = text.split(".", 1)
        if block_name not in self.blocks:
            close = difflib.get_close_matches(block_name, list(self.blocks), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ConnectionError(f"{self.name}: {what} {shorten(text)} names unknown "
                                  f"block {shorten(block_name)}{hint}")
        names = port_names(self.blocks[block_name])
        if port not in names:
            close = difflib.get_close_matches(port, names, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            block = self.blocks[block_name]
            raise ConnectionError(
                f"{block_label(block)}: no port {shorten(port)}{hint}; ports: "
                f"{', '.join(names) or 'none'}")

    # ---- parameters ----------------------------------------------------------------------
    def block_at(self, path):
        """The component or subsystem instance at a dotted path."""
        network, block = self, None
        parts = path.split(".")
        for depth, part in enumerate(parts):
            blocks = network.blocks if isinstance(network, Network) else {}
            if part not in blocks:
                close = difflib.get_close_matches(part, list(blocks), n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                where = ".".join(parts[:depth]) or self.name
                raise ParameterError(f"{where}: no block {shorten(part)}{hint}")
            block = blocks[part]
            network = block.definition if isinstance(block, SubsystemInstance) else None
        return block

    def set(self, path: str, value: object) -> None:
        """Set a parameter: ``set("J1.inertia", 2.0)`` (values as in model files); ``None``
        unsets it (the default again, as if never set)."""
        if not isinstance(path, str) or "." not in path:
            raise ParameterError(f"{self.name}: a parameter path is '<block>.<parameter>', got "
                                 f"{shorten(path)}")
        block_path, parameter = path.rsplit(".", 1)
        block = self.block_at(block_path)
        if isinstance(block, SubsystemInstance):
            raise ParameterError(f"{block_path}: is a subsystem; name an inner block's parameter")
        block.set(parameter, value)


class SubsystemInstance:
    """A use of a subsystem definition under a name; its inner blocks are copied on use."""

    def __init__(self, name, definition):
        self.name = name
        self.definition = copy_network(definition)

    def type_name(self):
        return self.definition.name

    def __repr__(self):
        ports = ", ".join(self.definition.exposed) or "none"
        return (f"<subsystem {self.type_name()!r} block {self.name!r}: "
                f"{len(self.definition.blocks)} blocks, ports {ports}>")


def copy_network(network):
    """A copy of ``network`` whose blocks can be changed without changing the original.

    Made level by level with a list of networks still to copy (not by ``copy.deepcopy``, whose
    recursion depth grows with the nesting of subsystems, and which is slow); every block and
    subsystem use is copied with dicts, lists and sets of its own (its parameter values,
    connections, ...), whose contents (numbers, tuples, texts) are never changed in place."""
    top = _copy_object(network)
    pending = [top]
    while pending:
        target = pending.pop()
        target.blocks = {name: _copy_object(block) for name, block in target.blocks.items()}
        for block in target.blocks.values():
            if isinstance(block, SubsystemInstance):
                block.definition = _copy_object(block.definition)
                pending.append(block.definition)
    return top


def _copy_object(thing):
    """A copy of ``thing`` with a copy of each dict, list and set it holds (one level deep)."""
    clone = object.__new__(type(thing))
    clone.__dict__.update({key: value.copy() if isinstance(value, (dict, list, set)) else value
                           for key, value in vars(thing).items()})
    return clone


def block_label(block):
    return f"{block.type_name()} block {block.name!r}"


def port_names(block):
    if isinstance(block, SubsystemInstance):
        return list(block.definition.exposed)
    return [p.name for p in block.active_ports()]


def resolve_type(block_type, where):
    from ..library import catalog

    if isinstance(block_type, type) and issubclass(block_type, Component):
        return block_type
    if not isinstance(block_type, str):
        raise ModelError(f"{where}: a block type is a type name, got {shorten(block_type)}")
    return catalog.load(block_type, where)


# ---- flattening ---------------------------------------------------------------------------
class FlatNetwork:
    """Leaf components by dotted path, conserving nodes and signal nets."""

    def __init__(self):
        self.leaves = {}       # path -> Component
        self.nodes = []        # list of (domain, [(path, port)])
        self.nets = []         # list of (source (path, port) or None, [(path, port)])
        self.exposed = {}      # "path.PORT" of a composite or subsystem -> its leaf endpoints


def flatten(network):
    flat = FlatNetwork()
    groups = _Groups()
    _collect(network, "", flat, groups, ancestry=(id(network),))
    for leaf_path, component in flat.leaves.items():
        for port in component.active_ports():
            groups.add((leaf_path, port.name))
    unconnected = [end for members in groups.groups() for end in _classify(members, flat)]
    if unconnected:
        names = ", ".join(sorted(f"{path}.{port}" for path, port in unconnected))
        several = len(unconnected) > 1
        raise ConnectionError(f"signal input{'s' if several else ''} {names} "
                              f"{'are' if several else 'is'} not connected to any signal output")
    return flat


class _Groups:
    """Union-find over (path, port) endpoints."""

    def __init__(self):
        self.parent = {}

    def add(self, item):
        self.parent.setdefault(item, item)

    def find(self, item):
        self.add(item)
        while self.parent[item] != item:
            self.parent[item] = self.parent[self.parent[item]]
            item = self.parent[item]
        return item

    def union(self, a, b):
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            self.parent[rb] = ra

    def groups(self):
        out = {}
        for item in self.parent:
            out.setdefault(self.find(item), []).append(item)
        return [sorted(v) for v in out.values()]


def _endpoints(network, prefix, text):
    """Leaf endpoints behind ``block.PORT`` of ``network`` (a subsystem port may map to several)."""
    block_name, port = text.split(".", 1)
    block = network.blocks[block_name]
    path = prefix + block_name
    if isinstance(block, SubsystemInstance):
        inner = block.definition
        return [e for text_ in inner.exposed[port] for e in _endpoints(inner, path + ".", text_)]
    if isinstance(block, Composite):
        inner = block._composed
        return [e for text_ in inner.exposed[port] for e in _endpoints(inner, path + ".", text_)]
    return [(path, port)]


def _collect(network, prefix, flat, groups, ancestry):
    if len(ancestry) > limits.MAX_SUBSYSTEM_DEPTH + 1:  # the model, then each subsystem
        raise limits.LimitError(f"{prefix.rstrip('.')[:80]}...: subsystems nest more than "
                                f"{limits.MAX_SUBSYSTEM_DEPTH} deep")
    for name, block in network.blocks.items():
        path = prefix + name
        if isinstance(block, SubsystemInstance):
            inner = block.definition
            if id(inner) in ancestry:
                raise StructureError(f"subsystem {path!r} contains itself")
            _collect(inner, path + ".", flat, groups, ancestry + (id(inner),))
            _expose(inner, path, flat, groups)
        elif isinstance(block, Composite):
            block.finalize()
            inner = Network(f"{block_label(block)}")
            block.compose(inner)
            block._composed = inner
            _collect(inner, path + ".", flat, groups, ancestry)
            _expose(inner, path, flat, groups)
        else:
            block.finalize()
            flat.leaves[path] = block
    for line in network.connections:
        ends = [e for text in line for e in _endpoints(network, prefix, text)]
        for end in ends:
            groups.add(end)
        for end in ends[1:]:
            groups.union(ends[0], end)


def _expose(inner, path, flat, groups):
    """Record the leaf endpoints behind each exposed port; the inner ports one exposed port
    maps to are one node, whether or not anything outside is connected to it."""
    for port, texts in inner.exposed.items():
        ends = [e for text in texts for e in _endpoints(inner, path + ".", text)]
        flat.exposed[f"{path}.{port}"] = ends
        for end in ends:
            groups.add(end)
        for end in ends[1:]:
            groups.union(ends[0], end)


def _port(flat, end):
    return flat.leaves[end[0]].port_declaration(end[1])


def _classify(members, flat):
    """Record one connection group as a node or a signal net; returns its signal inputs when
    no output feeds them."""
    ports = [(end, _port(flat, end)) for end in members]
    signals = [(end, p) for end, p in ports if p.is_signal]
    conserving = [(end, p) for end, p in ports if not p.is_signal]
    label = ", ".join(f"{path}.{port}" for path, port in members)
    if signals and conserving:
        raise ConnectionError(f"connection [{label}] joins physical-signal ports with conserving "
                              "ports; a signal connects only to signal ports")
    if conserving:
        domains = {p.domain.name for _, p in conserving}
        if len(domains) > 1:
            raise ConnectionError(f"connection [{label}] joins ports of different domains "
                                  f"({', '.join(sorted(domains))}); join one domain only")
        flat.nodes.append((conserving[0][1].domain, [end for end, _ in conserving]))
        return []
    outputs = [end for end, p in signals if p.direction == "out"]
    inputs = [end for end, p in signals if p.direction == "in"]
    if len(outputs) > 1:
        raise ConnectionError(f"connection [{label}] joins {len(outputs)} signal outputs "
                              f"({', '.join(f'{a}.{b}' for a, b in outputs)}); one output may "
                              "drive any number of inputs")
    if not outputs:
        return inputs
    _check_units(outputs[0], inputs, flat)
    flat.nets.append((outputs[0], inputs))
    return []


def _check_units(source, sinks, flat):
    from .. import units

    source_unit = _port(flat, source).unit or flat.leaves[source[0]].signal_unit(source[1])
    if source_unit is None:
        return
    for sink in sinks:
        sink_unit = _port(flat, sink).unit
        if sink_unit is None:
            continue
        if not units.same_dimension(source_unit, sink_unit):
            raise ConnectionError(
                f"signal {source[0]}.{source[1]} carries {source_unit!r} but input "
                f"{sink[0]}.{sink[1]} expects a unit like {sink_unit!r} (dimension "
                f"{units.dimensionality(sink_unit)})")
