"""Model files: YAML (or JSON) text -> ``drivetrain.Model``.

    model = drivetrain.load("clutch.yaml")

The format is the public contract in MODEL_FORMAT.md: ``format_version``, ``name``, ``blocks``
(each a mapping with ``type`` and parameter values), ``connections`` (each a list of ports that
become one node), ``simulation`` (the settings of ``Model.simulate``), ``log`` and
``subsystems`` (reusable groups of blocks with named ports, used as ``type: <subsystem name>``).

Reading is strict and reports every problem it can find in one go: each problem is one line
that starts with the file name and names the block, parameter or port, with the closest valid
names where a name is unknown.  One problem is raised as the exception the core gave (a
``ParameterError`` for a bad value, ...); several are raised together (see ``ModelFileError``),
each message on its own line and all of them in ``error.problems``.

YAML is read with the YAML 1.2 core rules for plain scalars, which is what a user expects
from a numeric model file: ``1e6`` and ``1e-3`` are numbers (YAML 1.1 would read text),
``on``/``off``/``yes``/``no`` stay text, ``010`` is ten and ``1:30`` is text.  Mapping keys are
always read as text, duplicate keys are errors, and anchors, aliases and merge keys (``<<:``)
work as usual, so one block's parameters can be reused by another.

Reading is bounded (see ``limits``): the file size, the length of every text, the nesting
depth, the values YAML aliases repeat, the blocks (with subsystems expanded) and the
connections are capped, and an alias may not stand for a list or mapping that itself holds
aliases (the way a few lines of YAML would otherwise expand to billions of values).
"""

from __future__ import annotations

import difflib
import math
import os
import pathlib
import re
from typing import TYPE_CHECKING

from . import limits
from .errors import ModelError, ParameterError, StructureError
from .limits import LimitError, shorten

if TYPE_CHECKING:
    from .core.model import Model

FORMAT_VERSION = 2
TOP_LEVEL_KEYS = ("format_version", "name", "blocks", "connections", "simulation", "log",
                  "subsystems")
SUBSYSTEM_KEYS = ("blocks", "connections", "ports")
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
PORT_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_+\-]*")
TIME_SETTINGS = ("stop_time", "max_step", "fixed_step", "output_interval", "start_time")
CHOICE_SETTINGS = {"solver": ("variable", "fixed"),
                   "local_solver": ("backward_euler", "trapezoidal")}
MAX_PROBLEMS = 50


class ModelFileError(ModelError):
    """A model file that cannot be read (syntax, layout, format version), or several problems.

    ``problems`` lists the one-line messages; ``errors`` the exceptions behind them.
    """

    def __init__(self, message, problems=None, errors=None):
        super().__init__(message)
        self.problems = list(problems) if problems is not None else [message]
        self.errors = list(errors) if errors is not None else [self]


def load(path: str | os.PathLike) -> Model:
    """Read a model file (YAML, or JSON by its ``.json`` suffix) into a ``drivetrain.Model``.

    Raises a ``drivetrain.ModelError`` subclass for anything wrong with the file; its message
    starts with the file name, one line per problem.
    """
    source = str(path)
    data = read_document(path)
    return _Reader(source).model(data)


# ---- text -> plain data ---------------------------------------------------------------------
def read_document(path):
    """The plain data (dicts, lists, numbers, text) of a YAML or JSON file."""
    source = str(path)
    file = pathlib.Path(path)
    try:
        raw = file.read_bytes()
    except FileNotFoundError:
        raise ModelFileError(f"{source}: no such file") from None
    except IsADirectoryError:
        raise ModelFileError(f"{source}: is a directory, not a model file") from None
    except OSError as problem:
        raise ModelFileError(f"{source}: cannot read the file ({problem.strerror or problem})") \
            from None
    limits.check_count("bytes", len(raw), limits.MAX_FILE_BYTES, f"{source}: the file holds")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as problem:
        line = raw[:problem.start].count(b"\n") + 1
        raise ModelFileError(f"{source}, line {line}: the file is not UTF-8 text (byte "
                             f"{problem.start + 1})") from None
    if not text.strip():
        raise ModelFileError(f"{source}: the file is empty; a model file needs at least "
                             "format_version and blocks")
    if file.suffix.lower() == ".json":
        data = _parse_json(text, source)
        _check_plain_data(data, source)
        return data
    return _parse_yaml(text, source)


_TOO_DEEP = (f"the file nests too deeply to be a model file (lists and mappings more than "
             f"{limits.MAX_NESTING} levels deep, the limit)")


def _check_plain_data(data, source):
    """The nesting and text limits on parsed JSON (YAML is checked while it is composed)."""
    pending = [(data, 1)]
    while pending:
        value, depth = pending.pop()
        if isinstance(value, str):
            _check_text(value, source)
            continue
        if not isinstance(value, (list, dict)):
            continue
        if depth > limits.MAX_NESTING:
            raise LimitError(f"{source}: {_TOO_DEEP}")
        items = value.items() if isinstance(value, dict) else ((None, v) for v in value)
        for key, item in items:
            if key is not None:
                _check_text(key, source)
            pending.append((item, depth + 1))


def _check_text(text, where):
    if len(text) > limits.MAX_TEXT_LENGTH:
        raise LimitError(f"{where}: {_too_long(text)}")


def _too_long(text):
    return (f"a text of {limits.count(len(text))} characters ({shorten(text, 30)}) is longer "
            f"than the limit of {limits.count(limits.MAX_TEXT_LENGTH)}")


def _parse_json(text, source):
    import json

    def pairs(items):
        mapping = {}
        for key, value in items:
            if key in mapping:
                raise ModelFileError(f"{source}: duplicate key {shorten(key)} in one JSON object")
            mapping[key] = value
        return mapping

    try:
        return json.loads(text, object_pairs_hook=pairs, parse_int=_integer,
                          parse_constant=lambda name: float(name.replace("Infinity", "inf")))
    except json.JSONDecodeError as problem:
        raise ModelFileError(f"{source}, line {problem.lineno}, column {problem.colno}: JSON "
                             f"syntax error: {problem.msg}") from None
    except RecursionError:
        raise ModelFileError(f"{source}: the JSON nests too deeply to be a model file") from None


def _integer(text):
    """An integer literal; one too large for a float becomes +-inf (reported as not finite)."""
    digits = text.lstrip("+-")
    if len(digits) > 300:
        return -math.inf if text.startswith("-") else math.inf
    return int(text, 10)


def _parse_yaml(text, source):
    import yaml

    try:
        return _load_yaml(text)
    except _BeyondLimit as problem:
        mark = problem.mark
        raise LimitError(f"{source}, line {mark.line + 1}, column {mark.column + 1}: "
                         f"{problem.message}") from None
    except yaml.MarkedYAMLError as problem:
        mark = problem.problem_mark or problem.context_mark
        what = problem.problem or problem.context or "invalid YAML"
        if problem.context and problem.problem:
            what = f"{problem.problem} ({problem.context})"
        where = f"{source}, line {mark.line + 1}, column {mark.column + 1}" if mark else source
        raise ModelFileError(f"{where}: YAML syntax error: {_one_line(what)}") from None
    except yaml.reader.ReaderError as problem:
        before = text[:problem.position]
        line = before.count("\n") + 1
        column = len(before) - (before.rfind("\n") + 1) + 1
        raise ModelFileError(f"{source}, line {line}, column {column}: the character "
                             f"{chr(problem.character)!r} is not allowed in a YAML file") \
            from None
    except yaml.YAMLError as problem:
        raise ModelFileError(f"{source}: YAML error: {_one_line(str(problem))}") from None
    except RecursionError:
        raise ModelFileError(f"{source}: the YAML nests too deeply to be a model file") from None


def _load_yaml(text):
    """The data of a YAML text, parsed by libyaml where available.  A syntax error is worded
    by the pure-Python parser, whose messages quote the offending character, when the text is
    small enough to be read a second time."""
    import yaml

    try:
        return yaml.load(text, Loader=_yaml_loader(fast=True))  # noqa: S506 - safe, see below
    except (yaml.scanner.ScannerError, yaml.parser.ParserError, yaml.reader.ReaderError):
        if len(text) > DETAILED_ERRORS_BYTES:
            raise
        yaml.load(text, Loader=_yaml_loader(fast=False))  # noqa: S506 - raises its own words
        raise


def _one_line(text):
    return " ".join(str(text).split())


DETAILED_ERRORS_BYTES = 256 * 1024
_LOADERS = {}


class _BeyondLimit(Exception):
    """A YAML file beyond one of the reading limits: ``message`` and ``mark`` (where)."""

    def __init__(self, message, mark):
        super().__init__(message)
        self.message, self.mark = message, mark


def _yaml_loader(fast=True):
    """A safe YAML loader (PyYAML's safe constructor: no Python objects) with YAML 1.2 core
    scalars, text keys, duplicate-key errors and the reading limits (built once).  ``fast``:
    libyaml's event parser where PyYAML has it, else the pure-Python one."""
    if fast in _LOADERS:
        return _LOADERS[fast]
    import yaml
    from yaml.constructor import ConstructorError

    parser = _event_parser(fast)

    bool_tag, int_tag = "tag:yaml.org,2002:bool", "tag:yaml.org,2002:int"
    float_tag, merge_tag = "tag:yaml.org,2002:float", "tag:yaml.org,2002:merge"

    class Loader(yaml.composer.Composer, parser, yaml.constructor.SafeConstructor,
                 yaml.resolver.Resolver):
        def __init__(self, stream):
            parser.__init__(self, stream)
            yaml.composer.Composer.__init__(self)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
            self.depth = 0             # lists and mappings open around the node composed now
            self.aliases = 0           # aliases composed so far
            self.repeated = 0          # values the aliases stand for, in total
            self.holding_aliases = set()   # ids of the collections that contain an alias
            self.sizes = {}            # id of an aliased collection -> values it holds

        def compose_node(self, parent, index):
            """PyYAML's composition, with the limits checked as each node arrives."""
            event = self.peek_event()
            if isinstance(event, yaml.AliasEvent):
                node = self.anchors.get(event.anchor)
                if node is not None:
                    self.check_alias(node, event)
                    self.aliases += 1
                return super().compose_node(parent, index)
            if isinstance(event, yaml.ScalarEvent):
                if len(event.value) > limits.MAX_TEXT_LENGTH:
                    raise _BeyondLimit(_too_long(event.value), event.start_mark)
                return super().compose_node(parent, index)
            if self.depth >= limits.MAX_NESTING:
                raise _BeyondLimit(_TOO_DEEP, event.start_mark)
            self.depth += 1
            before = self.aliases
            try:
                node = super().compose_node(parent, index)
            finally:
                self.depth -= 1
            if self.aliases > before:
                self.holding_aliases.add(id(node))
            return node

        def check_alias(self, node, event):
            """An alias may repeat a value or an alias-free list or mapping, within a budget."""
            name = event.anchor
            if isinstance(node, yaml.ScalarNode):
                size = 1
            elif node.end_mark is None:
                raise _BeyondLimit(f"alias *{name} stands for the list or mapping "
                                   "it is part of", event.start_mark)
            elif id(node) in self.holding_aliases:
                raise _BeyondLimit(f"alias *{name} stands for a list or mapping "
                                   "that itself contains aliases; aliases of such values are "
                                   "not allowed (they can expand beyond any memory)",
                                   event.start_mark)
            else:
                size = self.sizes.get(id(node))
                if size is None:
                    size = self.sizes[id(node)] = _node_count(node)
            self.repeated += size
            if self.repeated > limits.MAX_ALIAS_EXPANSION:
                raise _BeyondLimit(f"the aliases up to *{name} repeat "
                                   f"{limits.count(self.repeated)} values, more than the limit "
                                   f"of {limits.count(limits.MAX_ALIAS_EXPANSION)}",
                                   event.start_mark)

        def construct_mapping(self, node, deep=False):
            if not isinstance(node, yaml.MappingNode):
                raise ConstructorError(None, None, f"expected a mapping, found {node.id}",
                                       node.start_mark)
            seen = {}
            for key_node, _ in node.value:
                if key_node.tag == merge_tag:
                    continue
                if not isinstance(key_node, yaml.ScalarNode):
                    raise ConstructorError(None, None, "a key must be a plain name, not a list "
                                           "or mapping", key_node.start_mark)
                if key_node.value in seen:
                    raise ConstructorError(
                        None, None, f"duplicate key {shorten(key_node.value)} (first given on "
                        f"line {seen[key_node.value]})", key_node.start_mark)
                seen[key_node.value] = key_node.start_mark.line + 1
            self.flatten_mapping(node)
            mapping = {}
            for key_node, value_node in node.value:
                if not isinstance(key_node, yaml.ScalarNode):
                    raise ConstructorError(None, None, "a key must be a plain name, not a list "
                                           "or mapping", key_node.start_mark)
                mapping[key_node.value] = self.construct_object(value_node, deep=deep)
            return mapping

        def construct_yaml_int(self, node):
            text = self.construct_scalar(node)
            lower = text.lower()
            sign = -1 if lower.startswith("-") else 1
            body = lower.lstrip("+-")
            if body.startswith("0x"):
                return sign * int(body[2:], 16) if len(body) < 260 else sign * math.inf
            if body.startswith("0o"):
                return sign * int(body[2:], 8) if len(body) < 340 else sign * math.inf
            return _integer(text)

        def construct_yaml_float(self, node):
            text = self.construct_scalar(node).lower()
            if text.endswith("inf"):
                return -math.inf if text.startswith("-") else math.inf
            if text.endswith("nan"):
                return math.nan
            return float(text)

    # the YAML 1.2 core schema for plain scalars instead of YAML 1.1's
    Loader.yaml_implicit_resolvers = {
        first: [(tag, rx) for tag, rx in resolvers if tag not in (bool_tag, int_tag, float_tag)]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
    Loader.add_implicit_resolver(bool_tag, re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
                                 list("tTfF"))
    Loader.add_implicit_resolver(int_tag, re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$"),
                                 list("-+0123456789"))
    Loader.add_implicit_resolver(
        float_tag,
        re.compile(r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
                   r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"),
        list("-+0123456789."))
    Loader.add_constructor(int_tag, Loader.construct_yaml_int)
    Loader.add_constructor(float_tag, Loader.construct_yaml_float)
    _LOADERS[fast] = Loader
    return Loader


def _event_parser(fast):
    """The YAML event parser: libyaml's (CParser) when ``fast`` and PyYAML was built with it,
    several times faster than the pure-Python one; the nodes are composed in Python either
    way, so that the limits are checked as they arrive."""
    import yaml

    try:
        if not fast:
            raise ImportError("the pure-Python parser is asked for")
        from yaml._yaml import CParser
    except ImportError:
        class PythonParser(yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser):
            def __init__(self, stream):
                yaml.reader.Reader.__init__(self, stream)
                yaml.scanner.Scanner.__init__(self)
                yaml.parser.Parser.__init__(self)

        return PythonParser
    return CParser


def _node_count(node):
    """The number of nodes in an alias-free YAML node tree (counted without recursion)."""
    total, pending = 0, [node]
    while pending:
        current = pending.pop()
        total += 1
        if isinstance(current.value, list):
            for item in current.value:
                pending.extend(item if isinstance(item, tuple) else (item,))
    return total


# ---- plain data -> Model --------------------------------------------------------------------
def _close(name, candidates, n=1):
    if not isinstance(name, str):
        return ""
    close = difflib.get_close_matches(name, list(candidates), n=n)
    if not close:
        return ""
    return f" (did you mean {' or '.join(repr(c) for c in close)}?)"


def _kind(value):
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, str):
        return f"the text {shorten(value)}"
    if value is None:
        return "nothing"
    return shorten(value)


class _Reader:
    """Builds a Model from the plain data of one file, collecting every problem."""

    def __init__(self, source):
        self.source = source
        self.errors = []            # exceptions, messages already located
        self.definitions = {}       # subsystem name -> raw mapping
        self.built = {}             # subsystem name -> Network, or None when it has problems
        self.building = []          # subsystem names being built (to find cycles)
        self.sizes = {}             # subsystem name -> blocks and subsystem uses in one use of it
        self.depths = {}            # subsystem name -> how deep subsystems nest in it
        self.blocks_made = 0        # blocks created so far, each subsystem use by its size
        self.connection_count = 0
        self._types = None

    # -- problems --
    def problem(self, error, location=None, strip=None):
        """Record ``error`` with the file name and ``location`` in front of its message."""
        message = str(error.args[0]) if error.args else str(error)
        if strip and message.startswith(strip + ": "):
            message = message[len(strip) + 2:]
        message = _one_line(message)
        parts = [self.source] + ([location] if location else []) + [message]
        error.args = (": ".join(parts),) + tuple(error.args[1:])
        self.errors.append(error)

    def fail(self, message, location=None, cls=ModelFileError):
        self.problem(cls(message), location)

    def finish(self):
        if not self.errors:
            return
        messages = [str(e.args[0]) for e in self.errors]
        if len(self.errors) == 1:
            error = self.errors[0]
            error.problems = messages
            raise error
        shown = messages[:MAX_PROBLEMS]
        if len(messages) > MAX_PROBLEMS:
            shown.append(f"{self.source}: ... and {len(messages) - MAX_PROBLEMS} more problems")
        kinds = {type(e) for e in self.errors}
        cls = kinds.pop() if len(kinds) == 1 else ModelFileError
        try:
            error = cls("\n".join(shown))
        except Exception:  # an exception class with another signature
            error = ModelFileError("\n".join(shown))
        error.problems = shown
        error.errors = list(self.errors)
        raise error

    # -- the top level --
    def model(self, data):
        from .core.model import Model

        if not isinstance(data, dict):
            raise ModelFileError(f"{self.source}: a model file is a mapping with format_version, "
                                 f"blocks, connections, ...; got {_kind(data)}")
        self.version(data)
        for key in data:
            if key not in TOP_LEVEL_KEYS:
                self.fail(f"unknown key {shorten(key)}{_close(key, TOP_LEVEL_KEYS)}; valid: "
                          f"{', '.join(TOP_LEVEL_KEYS)}")
        name = data.get("name", pathlib.Path(self.source).stem)
        if not isinstance(name, str) or not name.strip():
            self.fail(f"name must be a non-empty text, got {_kind(name)}", "name")
            name = pathlib.Path(self.source).stem
        model = Model(name)
        self.subsystems(data.get("subsystems"))
        if "blocks" not in data:
            self.fail("the model has no 'blocks' section")
        else:
            self.network(model, data.get("blocks"), data.get("connections"), None)
        self.simulation(model, data.get("simulation"))
        self.log(model, data.get("log", "all"))
        self.finish()
        return model

    def version(self, data):
        if "format_version" not in data:
            self.fail(f"format_version is missing; add 'format_version: {FORMAT_VERSION}' (a "
                      "first-generation model needs 'drivetrain update' first)")
            return
        version = data["format_version"]
        if version == 1 and not isinstance(version, bool):
            raise ModelFileError(
                f"{self.source}: format_version 1 is a first-generation model; convert it "
                f"first with 'drivetrain update {self.source} -o NEW.yaml', then load NEW.yaml")
        if isinstance(version, bool) or version != FORMAT_VERSION:
            raise ModelFileError(
                f"{self.source}: format_version {shorten(version)} is not supported; this "
                "drivetrain "
                f"reads format_version {FORMAT_VERSION} (and 1 through 'drivetrain update')")

    # -- subsystems --
    def subsystems(self, data):
        if data is None:
            return
        if not isinstance(data, dict):
            self.fail(f"expected a mapping of subsystem names to definitions, got {_kind(data)}",
                      "subsystems")
            return
        known = self.library_types()
        for name, body in data.items():
            where = f"subsystem {shorten(name)}"
            if not NAME.fullmatch(name):
                self.fail(f"{shorten(name)} is not a valid name; use letters, digits and _, not "
                          "starting with a digit", where)
                continue
            if name in known:
                self.fail(f"{shorten(name)} is also a library block type; give the subsystem "
                          "another "
                          "name", where)
                continue
            self.definitions[name] = body
        for name in self.definitions:
            self.subsystem(name)

    def subsystem(self, name):
        """The Network of subsystem ``name`` (built once), or None when it has problems."""
        from .core.network import Network, SubsystemInstance

        if name in self.built:
            return self.built[name]
        if name in self.building:
            cycle = " -> ".join(self.building[self.building.index(name):] + [name])
            raise StructureError(f"subsystem cycle {cycle}: a subsystem cannot contain itself")
        where = f"subsystem {shorten(name)}"
        self.check_depth(len(self.building) + 1, where)
        body = self.definitions[name]
        before = len(self.errors)
        failed = set()
        network = None
        self.building.append(name)
        try:
            if not isinstance(body, dict):
                self.fail(f"expected a mapping with blocks, connections and ports, got "
                          f"{_kind(body)}", where)
                network = None
            else:
                for key in body:
                    if key not in SUBSYSTEM_KEYS:
                        self.fail(f"unknown key {shorten(key)}{_close(key, SUBSYSTEM_KEYS)}; "
                                  "valid: "
                                  f"{', '.join(SUBSYSTEM_KEYS)}", where)
                network = Network(name)
                if "blocks" not in body:
                    self.fail("has no 'blocks'", where)
                else:
                    failed = self.network(network, body.get("blocks"), body.get("connections"),
                                          name)
                    self.ports(network, body.get("ports"), name, failed)
        finally:
            self.building.pop()
        if network is not None:
            inner = [block.type_name() for block in network.blocks.values()
                     if isinstance(block, SubsystemInstance)]
            self.sizes[name] = len(network.blocks) + sum(self.sizes[n] for n in inner)
            self.depths[name] = 1 + max((self.depths[n] for n in inner), default=0)
            self.check_depth(self.depths[name], where)
        broken = len(self.errors) > before or failed
        self.built[name] = None if broken else network
        return self.built[name]

    def check_depth(self, depth, where):
        if depth > limits.MAX_SUBSYSTEM_DEPTH:
            raise LimitError(f"{self.source}: {where}: subsystems nest more than "
                             f"{limits.MAX_SUBSYSTEM_DEPTH} deep, the limit")

    def ports(self, network, data, subsystem, failed):
        where = f"subsystem {shorten(subsystem)}, ports"
        if data is None:
            return
        if not isinstance(data, dict):
            self.fail(f"expected a mapping of port names to inner ports ('block.PORT' or a "
                      f"list of them), got {_kind(data)}", where)
            return
        for port, inner in data.items():
            here = f"subsystem {shorten(subsystem)}, port {shorten(port)}"
            if not PORT_NAME.fullmatch(port):
                self.fail(f"{shorten(port)} is not a valid port name; use letters, digits, _, "
                          "+ and -",
                          here)
                continue
            targets = [inner] if isinstance(inner, str) else inner
            if not isinstance(targets, list) or not targets or not all(
                    isinstance(t, str) for t in targets):
                self.fail(f"expected an inner port 'block.PORT' or a list of them, got "
                          f"{_kind(inner)}", here)
                continue
            if any(target.split(".", 1)[0] in failed for target in targets):
                continue  # the inner block's problem is reported already
            try:
                network.expose(port, *targets)
            except ModelError as error:
                self.problem(error, here, strip=network.name)

    # -- blocks and connections --
    def library_types(self):
        if self._types is None:
            from .library import catalog

            self._types = catalog.entries()
        return self._types

    def network(self, network, blocks, connections, subsystem):
        """Add ``blocks`` and ``connections`` to ``network`` (the model or a subsystem); returns
        the names of the blocks that could not be added."""
        inside = f"subsystem {shorten(subsystem)}" if subsystem else None
        failed = set()
        if not isinstance(blocks, dict) or not blocks:
            got = "an empty mapping" if blocks == {} else _kind(blocks)
            self.fail(f"expected a mapping of block names to blocks, got {got}",
                      ", ".join(([inside] if inside else []) + ["blocks"]))
            blocks = blocks if isinstance(blocks, dict) else {}
        for name, body in blocks.items():
            if not self.block(network, name, body, inside):
                failed.add(name)
        self.connections(network, connections, failed, inside)
        return failed

    def block(self, network, name, body, inside):
        """Add one block; False when it has a problem (already recorded)."""
        where = ", ".join(([inside] if inside else []) + [f"block {shorten(name)}"])
        if not NAME.fullmatch(name):
            self.fail(f"{shorten(name)} is not a valid block name; use letters, digits and _, not "
                      "starting with a digit", where)
            return False
        if not isinstance(body, dict):
            hint = (f" (write '{name}: {{type: {body}}}')" if isinstance(body, str)
                    and NAME.fullmatch(body) else "")
            self.fail(f"expected a mapping with 'type' and parameters, got {_kind(body)}{hint}",
                      where)
            return False
        if "type" not in body:
            self.fail(f"has no 'type'; parameters given: {', '.join(map(repr, body)) or 'none'}",
                      where)
            return False
        type_name = body["type"]
        values = {key: value for key, value in body.items() if key != "type"}
        if not isinstance(type_name, str) or not type_name:
            self.fail(f"type must be a block type name, got {_kind(type_name)}", where)
            return False
        if type_name in self.definitions:
            try:
                definition = self.subsystem(type_name)
            except StructureError as error:  # a cycle of subsystems
                self.problem(error, where)
                return False
            if definition is None:
                return False  # its own problems are reported already
            if values:
                self.fail(f"is a use of subsystem {shorten(type_name)}, which takes no "
                          "parameters; got "
                          f"{', '.join(map(repr, values))}", where, cls=ParameterError)
                return False
            self.count_blocks(self.sizes[type_name], where)
            try:
                network.add(name, definition)
            except ModelError as error:
                self.problem(error, inside, strip=network.name)
                return False
            return True
        cls = self.block_class(type_name, where)
        if cls is None:
            return False
        self.count_blocks(1, where)
        try:
            block = network.add(name, cls)
        except ModelError as error:
            self.problem(error, inside, strip=network.name)
            return False
        ok = True
        for key, value in values.items():
            try:
                if value is None and cls.declaration(key) is not None:
                    raise block.error("no value given (None); give a value, or leave the "
                                      "parameter out to keep its default", key)
                block.set(key, self.relative_to_file(cls.declaration(key), value))
            except ModelError as error:
                self.problem(error, inside)
                ok = False
        if ok:
            try:
                block.finalize()
            except ModelError as error:
                self.problem(error, inside)
                ok = False
        return ok

    def relative_to_file(self, declaration, value):
        """A file name that a parameter gives relative to the model file's folder, as a path
        that works from any working directory."""
        if getattr(declaration, "is_path", False) and isinstance(value, str) and value \
                and value == value.strip() and not os.path.isabs(value):
            return os.path.join(os.path.dirname(self.source), value)
        return value

    def count_blocks(self, number, where):
        """Count ``number`` more blocks; beyond the limit reading stops at once."""
        self.blocks_made += number
        if self.blocks_made > limits.MAX_BLOCKS:
            raise LimitError(f"{self.source}: {where}: the file makes more than "
                             f"{limits.count(limits.MAX_BLOCKS)} blocks (each use of a "
                             "subsystem counts its blocks), the limit")

    def block_class(self, type_name, where):
        known = self.library_types()
        if type_name not in known:
            candidates = list(known) + list(self.definitions)
            close = difflib.get_close_matches(type_name, candidates, n=3)
            hint = (f"; did you mean {', '.join(close)}?" if close
                    else "; 'drivetrain blocks' lists the block types")
            self.fail(f"unknown block type {shorten(type_name)}{hint}", where)
            return None
        from .library import catalog

        try:
            return catalog.load(type_name, where)
        except ModelError as error:
            self.problem(error)
        except Exception as problem:  # a block module that does not import
            self.fail(f"block type {shorten(type_name)} cannot be loaded "
                      f"({type(problem).__name__}: "
                      f"{problem})", where)
        return None

    def connections(self, network, data, failed, inside):
        where = ", ".join(([inside] if inside else []) + ["connections"])
        if data is None:
            return
        if not isinstance(data, list):
            self.fail(f"expected a list of connections (each a list of 'block.PORT'), got "
                      f"{_kind(data)}", where)
            return
        self.connection_count += len(data)
        limits.check_count("connections", self.connection_count, limits.MAX_CONNECTIONS,
                           f"{self.source}: {where}: the file holds")
        for number, line in enumerate(data, start=1):
            here = f"{where}, entry {number}"
            if not isinstance(line, list) or not all(isinstance(p, str) for p in line):
                self.fail(f"a connection is a list of ports like [a.B, b.F], got {_kind(line)}",
                          here)
                continue
            if any(port.split(".", 1)[0] in failed for port in line):
                continue  # the block's problem is reported already
            try:
                network.connect(*line)
            except ModelError as error:
                self.problem(error, here, strip=network.name)

    # -- simulation and log --
    def simulation(self, model, data):
        from . import units
        from .core.model import SIMULATION_DEFAULTS, validate_settings

        if data is None:
            return
        if not isinstance(data, dict):
            self.fail(f"expected a mapping of settings, got {_kind(data)}", "simulation")
            return
        given = {}
        for key, value in data.items():
            where = f"simulation, {key}" if isinstance(key, str) else "simulation"
            if key not in SIMULATION_DEFAULTS:
                self.fail(f"unknown setting {shorten(key)}{_close(key, SIMULATION_DEFAULTS)}; "
                          "valid: "
                          f"{', '.join(SIMULATION_DEFAULTS)}", "simulation")
                continue
            if key in CHOICE_SETTINGS:
                options = CHOICE_SETTINGS[key]
                if value not in options:
                    self.fail(f"{_kind(value)} is not valid{_close(value, options)}; valid: "
                              f"{', '.join(options)}", where)
                    continue
            elif key in TIME_SETTINGS and isinstance(value, (str, dict)):
                try:
                    value = units.to_si(value, "s", where)
                except ModelError as error:
                    self.problem(error)
                    continue
            given[key] = value
        settings = dict(model.simulation)
        settings.update(given)
        try:
            settings = validate_settings(settings)
        except ModelError as error:
            self.problem(error)
            return
        model.simulation.update({key: settings[key] for key in given})

    def log(self, model, data):
        if data == "all":
            model.log = "all"
            return
        patterns = [data] if isinstance(data, str) else data
        if not isinstance(patterns, list) or not patterns or not all(
                isinstance(p, str) and p.strip() for p in patterns):
            self.fail(f"expected 'all' or a list of name patterns like ['clutch.*', 'load.w'], "
                      f"got {_kind(data)}", "log")
            return
        model.log = [p.strip() for p in patterns]
