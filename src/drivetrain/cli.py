"""The ``drivetrain`` command line.

    drivetrain run MODEL.yaml [--stop-time T] [--output-interval DT] [--solver variable|fixed]
                              [--set NAME=VALUE ...] [--out results.csv]
                              [--format csv|parquet|mat] [--log PATTERN ...] [--plot VAR ...]
    drivetrain check MODEL.yaml [--set NAME=VALUE ...]
    drivetrain blocks [--json]
    drivetrain describe TYPE [--json]
    drivetrain update OLD.yaml -o NEW.yaml
    drivetrain examples [--list | NAME [--out FILE]]
    drivetrain --version

Exit status: 0 success, 1 a model or simulation error (one line per problem on stderr, never a
traceback), 2 a usage error, 130 interrupted (SIGINT), 143 terminated (SIGTERM).  Only the
standard library is imported at start-up; numpy, casadi, pint and yaml are imported inside the
commands that need them, so ``drivetrain blocks`` and ``drivetrain --version`` answer at once.
Set DRIVETRAIN_DEBUG=1 to see the traceback of an internal error.
"""

import argparse
import contextlib
import io
import os
import sys
import warnings

from . import __version__
from .errors import ModelError
from .limits import listed, shorten

OK, MODEL_ERROR, USAGE_ERROR = 0, 1, 2
FORMATS = ("csv", "parquet", "mat")
SUFFIXES = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet", ".mat": "mat"}


class UsageError(Exception):
    """A command line that cannot be carried out as written (exit status 2)."""


class Failed(Exception):
    """Problems already worded for the user (exit status 1); ``lines`` are printed as they are."""

    def __init__(self, lines):
        super().__init__("\n".join(lines))
        self.lines = list(lines)


# ---- entry point ----------------------------------------------------------------------------
class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program is, as SIGINT raises KeyboardInterrupt: files being
    written are cleaned up on the way out (exit status 143; 130 for SIGINT)."""


def main(argv=None):
    with _signals_and_warnings():
        return _main(argv)


@contextlib.contextmanager
def _signals_and_warnings():
    """For one command: SIGTERM raises ``Terminated``; our own warnings print as one line
    ``drivetrain: warning: ...``; other packages' warnings go to logging (logger
    ``drivetrain.warnings``), shown only with DRIVETRAIN_DEBUG=1."""
    import logging
    import signal
    import threading

    def terminate(signum, frame):
        raise Terminated()

    package = os.path.dirname(os.path.abspath(__file__)) + os.sep
    log = logging.getLogger("drivetrain.warnings")

    def show(message, category, filename, lineno, file=None, line=None):
        if os.path.abspath(filename).startswith(package):
            print(f"drivetrain: warning: {_one_line(message)}", file=sys.stderr)
        else:
            log.warning("%s: %s (%s, line %s)", category.__name__, message, filename, lineno)

    if not os.environ.get("DRIVETRAIN_DEBUG") and not log.handlers:
        log.addHandler(logging.NullHandler())
        log.propagate = False
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, terminate) if main_thread else None
    shown, warnings.showwarning = warnings.showwarning, show
    try:
        yield
    finally:
        warnings.showwarning = shown
        if main_thread:
            signal.signal(signal.SIGTERM, previous)


def _main(argv):
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:  # --help, --version and argparse's usage errors
        return stop.code if isinstance(stop.code, int) else (OK if stop.code is None else
                                                             USAGE_ERROR)
    if getattr(args, "handler", None) is None:
        parser.print_usage(sys.stderr)
        print("drivetrain: error: name a command (run, check, blocks, describe, update, "
              "examples)", file=sys.stderr)
        return USAGE_ERROR
    try:
        return args.handler(args)
    except UsageError as problem:
        print(f"drivetrain {args.command}: error: {problem}", file=sys.stderr)
        return USAGE_ERROR
    except Failed as problem:
        _print_lines(problem.lines)
        return MODEL_ERROR
    except ModelError as problem:
        _print_lines(problem_lines(problem, getattr(args, "model", None)))
        return MODEL_ERROR
    except KeyboardInterrupt as stop:
        terminated = isinstance(stop, Terminated)
        print(f"drivetrain: {'terminated' if terminated else 'interrupted'}", file=sys.stderr)
        return 143 if terminated else 130
    except BrokenPipeError:  # e.g. `drivetrain blocks | head`
        try:
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - keep Python's exit flush quiet
        except OSError:
            pass
        return OK
    except Exception as problem:  # a bug of ours: still no traceback unless asked for
        if os.environ.get("DRIVETRAIN_DEBUG"):
            raise
        print(f"drivetrain {args.command}: internal error: {type(problem).__name__}: "
              f"{_one_line(problem)} (please report it; DRIVETRAIN_DEBUG=1 shows the traceback)",
              file=sys.stderr)
        return MODEL_ERROR


def build_parser():
    parser = argparse.ArgumentParser(
        prog="drivetrain", description="Simulate driveline models (acausal physical networks).")
    parser.add_argument("--version", action="version", version=f"drivetrain {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    run = commands.add_parser("run", help="simulate a model file and save the results",
                              epilog=MODEL_AFTER_LISTS)
    run.add_argument("model", metavar="MODEL.yaml", nargs="?")
    _run_options(run)
    _set_option(run)
    run.set_defaults(handler=command_run)

    check = commands.add_parser("check", help="parse, validate and compile a model file")
    check.add_argument("model", metavar="MODEL.yaml")
    _set_option(check)
    check.set_defaults(handler=command_check)

    blocks = commands.add_parser("blocks", help="list every block type with its library folder")
    blocks.add_argument("--json", action="store_true", help="print JSON")
    blocks.set_defaults(handler=command_blocks)

    describe = commands.add_parser("describe", help="ports, parameters and variables of a block")
    describe.add_argument("type", metavar="TYPE")
    describe.add_argument("--json", action="store_true", help="print JSON")
    describe.set_defaults(handler=command_describe)

    update = commands.add_parser(
        "update", help="convert a first-generation (format_version 1) model or library file")
    update.add_argument("model", metavar="OLD.yaml")
    update.add_argument("-o", "--output", required=True, metavar="NEW.yaml",
                        help="the converted (format_version 2) file")
    update.add_argument("--library", action="append", default=[],
                        metavar="OLD_LIB.yaml=NEW_LIB.yaml",
                        help="a first-generation library the model uses and its converted file")
    update.set_defaults(handler=command_update)

    examples = commands.add_parser("examples", help="list or run the bundled examples")
    examples.add_argument("name", nargs="?", metavar="NAME")
    examples.add_argument("--list", action="store_true", help="list the examples (the default)")
    examples.add_argument("--out", metavar="FILE", help="save the results (csv, parquet or mat)")
    examples.add_argument("--format", choices=FORMATS, help="format of --out")
    examples.add_argument("--plot", nargs="+", action="extend", metavar="VAR",
                          help="plot variables to <out stem>.png (may come before NAME)")
    examples.set_defaults(handler=command_examples, stop_time=None, solver=None, log=None,
                          output_interval=None, assignments=[])
    from .analysis.commands import add_commands

    add_commands(commands)
    return parser


MODEL_AFTER_LISTS = ("--log and --plot take one or more names; a name ending in .yaml, .yml or "
                     ".json is the model file, so these options may come before it: "
                     "'drivetrain run --plot J.w model.yaml' works like "
                     "'drivetrain run model.yaml --plot J.w'.")
MODEL_SUFFIXES = (".yaml", ".yml", ".json")


def _set_option(parser):
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        dest="assignments",
                        help="set a parameter before simulating, a value as in model files "
                             "(--set J.inertia=2 --set 'clutch.effective_torque_radius=150 mm'"
                             "; VALUE null restores the default); repeatable")


def _run_options(parser):
    parser.add_argument("--stop-time", type=float, metavar="T", help="stop time in s")
    parser.add_argument("--output-interval", type=float, metavar="DT",
                        help="interval of the output grid in s (events are added exactly)")
    parser.add_argument("--solver", choices=("variable", "fixed"))
    parser.add_argument("--out", metavar="FILE", help="results file (csv, parquet or mat)")
    parser.add_argument("--format", choices=FORMATS,
                        help="format of --out (default: from its suffix)")
    parser.add_argument("--log", nargs="+", action="extend", metavar="PATTERN",
                        help="log only variables matching these patterns ('all': everything)")
    parser.add_argument("--plot", nargs="+", action="extend", metavar="VAR",
                        help="plot these variables to <out stem>.png")


# ---- messages -------------------------------------------------------------------------------
def _one_line(text):
    return " ".join(str(text).split()) or repr(text)


def _print_lines(lines):
    for line in lines:
        print(line, file=sys.stderr)


def problem_lines(error, source=None):
    """One line per problem of ``error``, each starting with the file name when there is one."""
    lines = getattr(error, "problems", None) or str(error).splitlines() or [repr(error)]
    out = []
    for line in lines:
        line = _one_line(line)
        if source and not line.startswith(str(source)):
            line = f"{source}: {line}"
        out.append(line)
    return out


def _load(path, assignments=()):
    """The model of a file, with the ``--set NAME=VALUE`` assignments applied."""
    import yaml

    from .modelfile import load

    if not os.path.exists(path):
        raise UsageError(f"{path}: no such file")
    model = load(path)
    for text in assignments:
        name, sep, value = text.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise UsageError(f"--set {text!r}: write --set NAME=VALUE, e.g. --set J.inertia=2 "
                             "(VALUE null restores the default)")
        try:
            value = yaml.safe_load(value)
        except yaml.YAMLError:
            pass  # not YAML: the text itself, which set() judges
        model.set(name.strip(), value)
    return model


def _model_argument(args):
    """The model file of ``run``, also when --log or --plot came before it and took it as one of
    their names (see MODEL_AFTER_LISTS)."""
    found = [args.model] if args.model else []
    for option in ("log", "plot"):
        names = getattr(args, option) or []
        found += [name for name in names if name.lower().endswith(MODEL_SUFFIXES)]
        setattr(args, option, [name for name in names
                               if not name.lower().endswith(MODEL_SUFFIXES)] or None)
    if not found:
        raise UsageError("name the model file: drivetrain run MODEL.yaml [options]")
    if len(found) > 1:
        raise UsageError(f"one model file at a time, got {', '.join(found)}")
    return found[0]


# ---- run ------------------------------------------------------------------------------------
def command_run(args):
    import time

    started = time.perf_counter()
    args.model = _model_argument(args)
    check_output_options(args)
    model = _load(args.model, args.assignments)
    return simulate_file(args.model, model, args, started)


def check_output_options(args):
    """Usage errors of --out/--format, found before the model is even read."""
    if args.format and not args.out:
        raise UsageError("--format needs --out FILE")
    if args.out and os.path.isdir(args.out):
        raise UsageError(f"--out {args.out!r} is a directory; give a file name, such as "
                         f"{os.path.join(args.out, 'results.csv')!r}")
    return output_format(args.out, args.format) if args.out else None


def output_format(out, explicit):
    if explicit:
        return explicit
    suffix = os.path.splitext(out)[1].lower()
    if suffix not in SUFFIXES:
        raise UsageError(f"cannot tell the format of {out!r} from its suffix; use --format "
                         f"{'|'.join(FORMATS)} or a .csv, .parquet or .mat file name")
    return SUFFIXES[suffix]


def write_result(result, out, fmt):
    writers = {"csv": result.to_csv, "parquet": result.to_parquet, "mat": result.to_mat}
    try:
        writers[fmt](out)
    except OSError as problem:
        raise ModelError(f"cannot write {out!r}: {problem.strerror or problem}") from None


def _unmatched(patterns, names):
    import fnmatch

    if patterns in (None, "all"):
        return []
    patterns = [patterns] if isinstance(patterns, str) else patterns
    return [p for p in patterns if not any(fnmatch.fnmatchcase(n, p) for n in names)]


def simulate_file(source, model, args, started=None):
    """Simulate a loaded model as ``run`` does: overrides, log, progress, output, plot, summary.

    ``started`` is the ``time.perf_counter()`` of the start of the command (for the wall time).
    """
    import difflib
    import time

    from .errors import SimulationError

    loaded = time.perf_counter()
    started = loaded if started is None else started
    fmt = check_output_options(args)
    overrides = {}
    if args.stop_time is not None:
        overrides["stop_time"] = args.stop_time
    if args.output_interval is not None:
        overrides["output_interval"] = args.output_interval
    if args.solver:
        overrides["solver"] = args.solver
    settings = model.settings(**overrides)
    log = model.log
    if args.log:
        log = "all" if "all" in args.log else list(args.log)
    status = _status_line if sys.stderr.isatty() else (lambda text: None)
    status(f"{source}: compiling {len(model.blocks)} blocks ...")
    compiled = model.compile()
    if compiled.object_code is None and compiled.wants_machine_code:
        status(f"{source}: generating machine code for {compiled.n_equations} equations ...")
    compiled.load()
    status("")
    compile_time = time.perf_counter() - loaded
    available = [name for name, _, logged in compiled.observables
                 if logged and not name.startswith("~")]
    for pattern in _unmatched(log, available):
        close = difflib.get_close_matches(pattern, available, n=2)
        hint = f" (did you mean {' or '.join(close)}?)" if close else ""
        print(f"{source}: warning: log pattern {shorten(pattern)} matches no variable{hint}",
              file=sys.stderr)
    plots = list(args.plot or [])
    unknown = [name for name in plots if name not in available]
    if unknown:
        lines = []
        for name in unknown:
            close = difflib.get_close_matches(name, available, n=3)
            hint = f"; did you mean {', '.join(close)}?" if close else \
                "; 'drivetrain run' with --log all writes every variable"
            lines.append(f"{source}: --plot {name!r}: no such variable{hint}")
        raise Failed(lines)
    if plots and log != "all":
        log = list(log) + [p for p in plots if p not in log]
    simulate_start = time.perf_counter()
    progress = Progress(settings["start_time"], settings["stop_time"]) \
        if sys.stderr.isatty() else None
    try:
        with progress if progress else _nothing(), _quiet(), _warnings_shown(source):
            result = model.simulate(log=log, progress=progress.update if progress else None,
                                    **overrides)
    except SimulationError as error:
        lines = problem_lines(error, source)
        partial = error.partial_result
        if args.out and partial is not None and len(partial):
            try:
                write_result(partial, args.out, fmt)
                lines[-1] += (f" (results up to t = {partial.time[-1]:.6g} s written to "
                              f"{args.out})")
            except ModelError as problem:
                lines[-1] += f" (the results up to the failure were not saved: {problem})"
        raise Failed(lines) from None
    simulate_time = time.perf_counter() - simulate_start
    saved = []
    if args.out:
        write_result(result, args.out, fmt)
        saved.append(f"results in {args.out}")
    else:
        saved.append("results not saved (no --out)")
    if plots:
        image = plot_path(source, args.out)
        try:
            result.plot(*plots, path=image, title=model.name)
        except OSError as problem:
            raise ModelError(f"cannot write {image!r}: {problem.strerror or problem}") from None
        saved.append(f"plot in {image}")
    print(summary(model, result, time.perf_counter() - started, loaded - started, compile_time,
                  simulate_time, getattr(compiled, "from_cache", False), saved))
    return OK


def plot_path(source, out):
    base = out if out else os.path.basename(str(source))
    stem = os.path.splitext(base)[0]
    return stem + ".png"


def _status_line(text):
    """What the command is doing, on one line of the terminal that the next one replaces."""
    sys.stderr.write("\r\033[K" + text)
    sys.stderr.flush()


def summary(model, result, wall, load_time, compile_time, simulate_time, cached, saved):
    stats = result.stats
    parts = [f"t = {result.time[0]:g} to {result.time[-1]:g} s" if len(result) else "no rows",
             f"{len(result)} rows", f"{len(result.names)} variables"]
    if stats.get("steps"):
        parts.append(f"{stats['steps']} steps")
    if stats.get("nfev"):
        parts.append(f"{stats['nfev']} function evaluations")
    parts.append(f"{stats.get('events', len(result.events))} events")
    parts.append(f"wall time {wall:.2f} s (load {load_time:.2f} s, compile {compile_time:.2f} s"
                 f"{' from cache' if cached else ''}, simulate {simulate_time:.2f} s)")
    text = f"{model.name}: " + ", ".join(parts)
    if saved:
        text += "; " + ", ".join(saved)
    return text


@contextlib.contextmanager
def _quiet():
    """Keep numerical chatter off the terminal while simulating: floating-point warnings of the
    plain-Python generated code, and the solver library's own error printout (its content is in
    the SimulationError that follows)."""
    with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


@contextlib.contextmanager
def _warnings_shown(source):
    """The library's warnings (the ``drivetrain`` logger) as ``MODEL: warning: ...`` lines."""
    import logging

    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter(f"{source}: warning: %(message)s"))
    handler.setLevel(logging.WARNING)
    logger = logging.getLogger("drivetrain")
    logger.addHandler(handler)
    propagate, logger.propagate = logger.propagate, False
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


class Progress:
    """A one-line progress bar on stderr, fed by the solver's recorded times.

    ``update`` is passed to ``Model.simulate`` as its progress callback; on exit the line is
    cleared.
    """

    WIDTH = 30

    def __init__(self, start, stop, stream=None):
        self.start, self.stop = float(start), float(stop)
        self.stream = stream or sys.stderr
        self.shown = -1.0
        self.last = 0.0

    def __enter__(self):
        import time

        self._clock = time.monotonic
        return self

    def update(self, t):
        now = self._clock()
        if now - self.last < 0.1:
            return
        self.last = now
        span = self.stop - self.start
        fraction = min(1.0, max(0.0, (float(t) - self.start) / span)) if span > 0 else 1.0
        filled = int(round(fraction * self.WIDTH))
        self.stream.write(f"\r[{'#' * filled}{'.' * (self.WIDTH - filled)}] "
                          f"{fraction * 100:5.1f}%  t = {float(t):.4g} s ")
        self.stream.flush()

    def __exit__(self, *exc):
        if self.last:
            self.stream.write("\r" + " " * (self.WIDTH + 30) + "\r")
            self.stream.flush()
        return False


# ---- check ----------------------------------------------------------------------------------
CHECK_LABELS = {
    "blocks": "blocks (after flattening)",
    "nodes": "nodes",
    "degrees_of_freedom": "degrees of freedom",
    "states": "states",
    "equations": "equations",
    "unknowns": "unknowns",
    "differentiated_equations": "constraints differentiated (index reduction)",
    "switched_constraints": "switched constraints",
    "zero_crossings": "zero crossings",
    "modes": "modes",
}


def command_check(args):
    model = _load(args.model, args.assignments)
    report = model.check()
    free = report.pop("unconnected_ports")
    print(f"{args.model}: model {model.name!r} is valid")
    keys = [k for k in CHECK_LABELS if k in report] + [k for k in report if k not in CHECK_LABELS]
    labels = [CHECK_LABELS.get(k, k.replace("_", " ")) for k in keys]
    width = max(len(label) for label in labels) if labels else 0
    for key, label in zip(keys, labels):
        print(f"  {label:<{width}}  {report[key]}")
    compiled = model.compile()
    names = [n for n, _, logged in compiled.observables if logged and not n.startswith("~")]
    for pattern in _unmatched(model.log, names):
        print(f"{args.model}: warning: log pattern {shorten(pattern)} matches no variable",
              file=sys.stderr)
    if free:
        print(f"{args.model}: warning: {listed(free)} {'are' if len(free) > 1 else 'is'} not "
              "connected to anything (a free end carries no torque or force)", file=sys.stderr)
    return OK


# ---- blocks and describe --------------------------------------------------------------------
def command_blocks(args):
    from .library import catalog

    rows = sorted(((folder, name) for name, (_, folder) in catalog.entries().items()))
    if args.json:
        import json

        print(json.dumps([{"type": name, "library": folder} for folder, name in rows], indent=2))
        return OK
    width = max((len(name) for _, name in rows), default=0)
    for folder, name in rows:
        print(f"{name:<{width}}  {folder}")
    return OK


def command_describe(args):
    info = describe_block(args.type)
    if args.json:
        import json

        print(json.dumps(info, indent=2, default=str))
        return OK
    print(format_description(info))
    return OK


def describe_block(type_name):
    """Everything ``drivetrain describe`` shows about a block type, as plain data."""
    from .library import catalog

    try:
        cls = catalog.load(type_name, "describe")
    except ModelError:
        raise
    except Exception as problem:  # a block module that does not import
        raise ModelError(f"describe: block type {type_name!r} cannot be loaded "
                         f"({type(problem).__name__}: {_one_line(problem)})") from None
    info = {"type": type_name, "library": catalog.entries()[type_name][1],
            "summary": _safe(lambda: _first_paragraph(cls.__doc__), ""), "ports": [],
            "parameters": [],
            "variables": [], "notes": []}
    try:
        from .core.ports import describe_port

        info["ports"] = [describe_port(port) for port in cls.ports]
    except Exception as problem:
        info["notes"].append(f"ports not available: {type(problem).__name__}: {problem}")
    for declaration in getattr(cls, "parameters", ()):
        try:
            entry = dict(declaration.describe())
        except Exception as problem:
            entry = {"name": getattr(declaration, "name", "?"),
                     "description": f"(not describable: {problem})"}
        for key, value in list(entry.items()):
            if isinstance(value, tuple):
                entry[key] = list(value)
        info["parameters"].append(entry)
    try:
        info["variables"] = block_variables(cls)
    except Exception as problem:  # describe never fails because of one block's equations
        info["notes"].append(f"variables not available with the default parameters: "
                             f"{type(problem).__name__}: {_one_line(problem)}")
    return info


def _first_paragraph(doc):
    text = (doc or "").strip().split("\n\n")[0]
    return " ".join(text.split())


def _safe(function, fallback):
    try:
        return function()
    except Exception:
        return fallback


def block_variables(cls):
    """[{name, unit}] the block logs with its default parameters (names relative to the block).

    The block's equations are written on a symbolic system of their own (nothing is compiled):
    every port gets fresh variables, as it would in a network; composite blocks are flattened.
    """
    from .compile.symbolic import SymbolicSystem
    from .core.builder import Builder, PortHandle
    from .core.model import Model

    model = Model("describe")
    block = model.add("block", cls)
    inputs = [p for p in block.active_ports() if p.is_signal and p.direction == "in"]
    try:  # feed the signal inputs, so that the network is complete and flattens
        for number, port in enumerate(inputs):
            model.add(f"source{number}", "Constant", unit=port.unit or "1")
            model.connect(f"source{number}.out", f"block.{port.name}")
        leaves = model.flatten().leaves
    except ModelError:
        if hasattr(block, "compose"):
            raise
        block.finalize()
        leaves = {"block": block}
    system = SymbolicSystem()
    for path, component in leaves.items():
        if path != "block" and not path.startswith("block."):
            continue
        handles = {}
        for port in component.active_ports():
            if port.is_signal:
                unit = port.unit or component.signal_unit(port.name) or "1"
                handles[port.name] = PortHandle(u=system.new_variable(
                    f"{path}.{port.name}", unit, log=port.direction == "out"))
            else:
                domain = port.domain
                across = system.new_variable(f"{path}.{port.name}.{domain.across}",
                                             domain.across_unit)
                through = system.new_variable(f"{path}.{port.name}.{domain.through}",
                                              domain.through_unit)
                handles[port.name] = PortHandle(**{domain.across: across,
                                                   domain.through: through})
        component.build(Builder(system, path, component, handles))
    found = {}
    for variable in system.variables:
        if variable.order == 0 and variable.log and not variable.name.startswith("~"):
            found.setdefault(variable.name, variable.unit)
    for name, _, unit, log in system.outputs:
        if log and not name.startswith("~"):
            found.setdefault(name, unit)
    for path, name, *_rest in system.modes:
        found.setdefault(f"{path}.{name}", "1")
    return [{"name": name[len("block."):], "unit": unit} for name, unit in found.items()
            if name.startswith("block.")]


def format_description(info):
    lines = [f"{info['type']}  ({info['library']})"]
    if info.get("summary"):
        lines.append(f"  {info['summary']}")
    lines.append("")
    lines.append("Ports:")
    for port in info["ports"] or [{"name": "(none)", "domain": ""}]:
        detail = port.get("domain", "")
        if port.get("unit"):
            detail += f", unit {port['unit']}"
        if port.get("across"):
            detail += f", {port['across']} / {port['through']}"
        text = f"  {port['name']:<6} {detail}"
        if port.get("description"):
            text += f"  - {port['description']}"
        lines.append(text.rstrip())
    lines.append("")
    lines.append("Parameters (a bare number is in the default unit):")
    if not info["parameters"]:
        lines.append("  (none)")
    for entry in info["parameters"]:
        kind = entry.get("kind")
        if kind == "choice":
            value = f"{entry.get('default')}  (option)"
        elif kind == "text":
            value = f"{entry.get('default')!r}  (text)"
        else:
            unit = entry.get("unit")
            value = _number(entry.get("default")) + (f", unit {unit}" if unit else "")
        lines.append(f"  {entry.get('name', '?'):<32} default {value}")
        if entry.get("description"):
            lines.append(f"      {entry['description']}")
        if entry.get("rule"):
            lines.append(f"      rule: {entry['rule']}")
        if entry.get("options"):
            lines.append(f"      options: {', '.join(map(str, entry['options']))}")
        if entry.get("visible_when") and entry["visible_when"] != "always":
            lines.append(f"      visible when {entry['visible_when']}")
    lines.append("")
    lines.append("Variables (logged as <block>.<name>, SI units):")
    if not info["variables"]:
        lines.append("  (none)")
    width = max((len(v["name"]) for v in info["variables"]), default=0)
    for variable in info["variables"]:
        lines.append(f"  {variable['name']:<{width}}  {variable['unit']}")
    for note in info.get("notes", ()):
        lines.append(f"note: {note}")
    return "\n".join(lines)


def _number(value):
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_number(v) for v in value) + "]"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


# ---- update and examples --------------------------------------------------------------------
def command_update(args):
    from .update import update_file

    pairs = []
    for text in args.library:
        old, sep, new = text.partition("=")
        if not sep or not old or not new:
            raise UsageError(f"--library {text!r}: write --library OLD_LIB.yaml=NEW_LIB.yaml")
        pairs.append((old, new))
    sources = [args.model] + [p for pair in pairs for p in pair]
    if any(os.path.abspath(args.output) == os.path.abspath(p) for p in sources):
        raise UsageError(f"-o {args.output!r} is the same file as an input; the conversion "
                         "never overwrites its sources")
    try:
        kind, warnings = update_file(args.model, args.output, pairs)
    except ModelError as problem:  # its lines name their own files (model, library, output)
        raise Failed(problem_lines(problem)) from None
    _print_lines(warnings)
    count = (f" ({len(warnings)} warning{'s' if len(warnings) != 1 else ''})" if warnings
             else "")
    print(f"{args.model}: first-generation {kind} converted to {args.output}{count}")
    return OK


def command_examples(args):
    from . import examples

    if not args.name and args.plot:  # `examples --plot J.w NAME`: a variable has a dot
        names = [name for name in args.plot if "." not in name]
        args.name = names[0] if len(names) == 1 else None
        args.plot = [name for name in args.plot if name != args.name] or None
    if args.list and args.name:
        raise UsageError("give either --list or an example NAME, not both")
    if not args.name:
        if args.out or args.plot or args.format:
            raise UsageError("--out, --format and --plot need an example NAME")
        return list_examples(examples)
    try:
        name = examples.resolve(args.name)
    except LookupError as problem:
        raise UsageError(str(problem.args[0])) from None
    missing = examples.missing_blocks(name)
    if missing:
        raise Failed([f"example {name!r} needs block type{'s' if len(missing) > 1 else ''} "
                      f"{', '.join(missing)}, not available yet in this version of drivetrain "
                      "('drivetrain blocks' lists what is)"])
    import time

    started = time.perf_counter()
    check_output_options(args)
    source = examples.path(name)
    args.model = str(source)
    return simulate_file(source, _load(source), args, started)


def list_examples(examples):
    names = examples.names()
    width = max((len(n) for n in names), default=0)
    for name in names:
        try:
            missing = examples.missing_blocks(name)
        except ModelError as problem:
            missing = [f"(unreadable: {_one_line(problem)})"]
        mark = f"  [not available yet: needs {', '.join(missing)}]" if missing else ""
        print(f"{name:<{width}}  {examples.description(name)}{mark}")
    return OK


if __name__ == "__main__":
    sys.exit(main())
