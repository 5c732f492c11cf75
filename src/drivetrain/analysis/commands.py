"""The analysis commands of the ``drivetrain`` command line.

    drivetrain sweep MODEL.yaml --vary NAME=V1,V2,... [--vary ...] [--scheduler ADDRESS]
                     [--processes N] [--stop-time T] [--final VAR ...] [--out sweep.parquet]
    drivetrain export-fmu MODEL.yaml -o MODEL.fmu [--input BLOCK ...] [--output VAR ...]
    drivetrain report MODEL.yaml --out report.html [--plot VAR ...] [--stop-time T]
"""

import os
import sys

from ..errors import ModelError

MAX_ERRORS_SHOWN = 10


def add_commands(commands):
    """Register the analysis commands on the ``drivetrain`` sub-command parser."""
    sweep = commands.add_parser(
        "sweep", help="simulate a model file for every combination of parameter values")
    sweep.add_argument("model", metavar="MODEL.yaml")
    sweep.add_argument("--vary", action="append", required=True, metavar="NAME=V1,V2,...",
                       help="a parameter and its values (a list, or START:STOP:COUNT for "
                            "evenly spaced numbers); several --vary make the full grid")
    sweep.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on the Dask cluster of this scheduler (e.g. tcp://host:8786)")
    sweep.add_argument("--processes", type=int, metavar="N",
                       help="local worker processes (default: one per CPU)")
    sweep.add_argument("--stop-time", type=float, metavar="T", help="stop time in s")
    sweep.add_argument("--final", nargs="+", action="extend", metavar="VAR",
                       help="variables whose final value is a column (default: every logged "
                            "variable)")
    sweep.add_argument("--out", metavar="FILE", help="the table: .parquet or .csv")
    sweep.set_defaults(handler=command_sweep)

    fmu = commands.add_parser("export-fmu", help="write a model file as an FMI 2.0 "
                                                 "co-simulation FMU")
    fmu.add_argument("model", metavar="MODEL.yaml")
    fmu.add_argument("-o", "--output-file", required=True, metavar="MODEL.fmu",
                     help="the FMU to write")
    fmu.add_argument("--input", nargs="+", action="extend", metavar="BLOCK",
                     help="Constant blocks that become FMU inputs (default: all of them)")
    fmu.add_argument("--output", nargs="+", action="extend", metavar="VAR",
                     help="variables that become FMU outputs (default: the logged ones)")
    fmu.set_defaults(handler=command_export_fmu)

    report = commands.add_parser("report", help="simulate a model file and write a "
                                                "self-contained HTML report")
    report.add_argument("model", metavar="MODEL.yaml")
    report.add_argument("--out", required=True, metavar="report.html", help="the report")
    report.add_argument("--plot", nargs="+", action="extend", metavar="VAR",
                        help="variables to plot (default: the first logged ones)")
    report.add_argument("--stop-time", type=float, metavar="T", help="stop time in s")
    report.set_defaults(handler=command_report)


def parse_vary(text):
    """``NAME=V1,V2,...`` or ``NAME=START:STOP:COUNT`` -> (name, [values])."""
    from ..cli import UsageError

    name, sep, values = text.partition("=")
    name = name.strip()
    if not sep or not name or not values.strip():
        raise UsageError(f"--vary {text!r}: write NAME=V1,V2,... or NAME=START:STOP:COUNT")
    if values.count(":") == 2 and "," not in values:
        start, stop, count = (part.strip() for part in values.split(":"))
        try:
            start, stop, count = float(start), float(stop), int(count)
        except ValueError:
            raise UsageError(f"--vary {text!r}: START:STOP:COUNT takes two numbers and a "
                             "whole count") from None
        if count < 1:
            raise UsageError(f"--vary {text!r}: the count must be at least 1")
        step = (stop - start) / (count - 1) if count > 1 else 0.0
        return name, [start + k * step for k in range(count)]
    return name, [_value(part.strip()) for part in values.split(",") if part.strip()]


def _value(text):
    """A number where the text is one; otherwise the text (a value with a unit, an option)."""
    try:
        return float(text)
    except ValueError:
        return text


def command_sweep(args):
    from ..cli import Failed, UsageError, _load
    from .sweep import sweep

    fmt = None
    if args.out:
        fmt = {".parquet": "parquet", ".pq": "parquet", ".csv": "csv"}.get(
            os.path.splitext(args.out)[1].lower())
        if fmt is None:
            raise UsageError(f"--out {args.out!r}: the table is written as .parquet or .csv")
    grid = dict(parse_vary(text) for text in args.vary)
    settings = {"stop_time": args.stop_time} if args.stop_time is not None else {}
    model = _load(args.model)
    client = _client(args.scheduler) if args.scheduler else None
    try:
        result = sweep(model, grid, client=client, processes=args.processes, **settings)
    finally:
        if client is not None:
            client.close()
    frame = table_for_file(result.to_dataframe(final=args.final))
    if args.out:
        try:
            frame.to_parquet(args.out, index=False) if fmt == "parquet" else \
                frame.to_csv(args.out, index=False)
        except OSError as problem:
            raise ModelError(f"cannot write {args.out!r}: {problem.strerror or problem}") \
                from None
    else:
        print(frame.to_string(index=False))
    failed = result.errors
    print(f"{model.name}: {len(result)} variants, {len(result) - len(failed)} ok, "
          f"{len(failed)} failed" + (f"; table in {args.out}" if args.out else ""))
    if failed:
        lines = [f"{args.model}: variant {i}: {error.splitlines()[0]}"
                 for i, error in list(failed.items())[:MAX_ERRORS_SHOWN]]
        if len(failed) > MAX_ERRORS_SHOWN:
            lines.append(f"{args.model}: ... and {len(failed) - MAX_ERRORS_SHOWN} more failed "
                         "variants (see the error column)")
        raise Failed(lines)
    return 0


def command_export_fmu(args):
    from ..cli import _load

    model = _load(args.model)
    try:
        path = model.export_fmu(args.output_file, inputs=args.input, outputs=args.output)
    except OSError as problem:
        raise ModelError(f"cannot write {args.output_file!r}: {problem.strerror or problem}") \
            from None
    print(f"{model.name}: FMI 2.0 co-simulation FMU written to {path}")
    return 0


def command_report(args):
    from ..cli import Failed, _load
    from .report import write_report

    model = _load(args.model)
    settings = {"stop_time": args.stop_time} if args.stop_time is not None else {}
    try:
        path, error = write_report(model, args.out, signals=args.plot, **settings)
    except OSError as problem:
        raise ModelError(f"cannot write {args.out!r}: {problem.strerror or problem}") from None
    if error:
        raise Failed([f"{args.model}: {error.splitlines()[0]} (report of the run up to the "
                      f"failure written to {path})"])
    print(f"{model.name}: report written to {path}")
    return 0


def table_for_file(frame):
    """Columns that mix numbers and text (``0.1`` and ``"150 mm"``) written as text, so that
    Parquet can hold them."""
    for column in frame.columns:
        if frame[column].dtype == object:
            kinds = {type(v) for v in frame[column]}
            if len(kinds) > 1:
                frame[column] = frame[column].map(str)
    return frame


def _client(address):
    try:
        from distributed import Client
    except ImportError:
        raise ModelError("--scheduler needs dask.distributed (pip install 'dask[distributed]')") \
            from None
    try:
        return Client(address, timeout=10)
    except (OSError, TimeoutError) as problem:
        raise ModelError(f"cannot reach the Dask scheduler at {address!r}: {problem}") from None
    except ValueError as problem:
        raise ModelError(f"--scheduler {address!r}: {problem}") from None
