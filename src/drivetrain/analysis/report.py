"""HTML report of a model and one run, in one self-contained file.

    drivetrain report model.yaml --out report.html [--plot VAR ...] [--stop-time T]
    write_report(model, "report.html", signals=["J.w"])

Sections: the network diagram (SVG, drawn by ``diagram.py``), every block's parameters with
their units, plots of the chosen signals (SVG from matplotlib, one panel per unit), the event
log, the energy balance and the solver statistics.  Everything is inline: the file opens in a
browser without a network or any other file.  A run that fails still gives a report of what was
computed up to the failure, with the error at the top.
"""

import html
import os
import tempfile

from ..errors import SimulationError
from .diagram import network_svg

MAX_DEFAULT_PLOTS = 8
STYLE = """
body { font-family: sans-serif; margin: 2em; color: #222; max-width: 1200px; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
td, th { border: 1px solid #ccc; padding: 2px 8px; text-align: left; }
th { background: #f0f0f0; } td.number { text-align: right; font-family: monospace; }
.error { background: #fde2e2; border: 1px solid #c33; padding: 0.6em; }
.diagram, .plot { overflow-x: auto; }
"""


def write_report(model, path, *, result=None, signals=None, log=None, **settings):
    """Simulate ``model`` (unless ``result`` is given) and write the report to ``path``.

    ``signals``: variables to plot (default: the first logged ones); ``log``: what the run
    logs (default: the model's log plus the plotted signals); other keywords are simulation
    settings.  Returns the path and the error message of a failed run (or None)."""
    error = None
    if result is None:
        wanted = model.log if log is None else log
        if signals and wanted != "all":
            wanted = list(wanted) + [s for s in signals if s not in wanted]
        try:
            result = model.simulate(log=wanted, **settings)
        except SimulationError as problem:
            error, result = str(problem), problem.partial_result
    signals = list(signals) if signals else (result.names[:MAX_DEFAULT_PLOTS] if result else [])
    page = render(model, result, signals, error)
    temporary = f"{path}.tmp{os.getpid()}"
    with open(temporary, "w", encoding="utf-8") as handle:
        handle.write(page)
    os.replace(temporary, path)
    return path, error


def render(model, result, signals, error=None):
    """The report's HTML text."""
    title = html.escape(model.name)
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             f"<title>{title}: drivetrain report</title><style>{STYLE}</style></head><body>",
             f"<h1>{title}</h1>"]
    if error:
        parts.append(f'<p class="error"><b>The run failed:</b> {html.escape(error)}</p>')
    parts += ["<h2>Network</h2>", f'<div class="diagram">{network_svg(model)}</div>',
              "<h2>Parameters</h2>", _parameters_table(model)]
    if result is not None and len(result):
        parts += ["<h2>Signals</h2>", _plots(result, signals),
                  "<h2>Events</h2>", _events_table(result),
                  "<h2>Energy balance</h2>", _energy_table(result),
                  "<h2>Solver statistics</h2>", _stats_table(model, result)]
    else:
        parts.append("<p>No results: the run stopped before its first output.</p>")
    parts.append("</body></html>")
    return "\n".join(parts)


def _table(header, rows, numeric=()):
    """An HTML table; the cells of the ``numeric`` columns that hold numbers align right."""
    cells = ["<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>"]
    for row in rows:
        cells.append("<tr>" + "".join(
            f'<td class="number">{html.escape(str(v))}</td>' if k in numeric and _numeric(v)
            else f"<td>{html.escape(str(v))}</td>" for k, v in enumerate(row)) + "</tr>")
    cells.append("</table>")
    return "\n".join(cells)


def _numeric(value):
    try:
        float(str(value).strip("[]").split(",")[0])
        return True
    except ValueError:
        return False


def _parameters_table(model):
    from ._parameters import in_default_unit

    rows = []
    for path, component in model.flatten().leaves.items():
        for declaration in component.parameters:
            if not component.visible(declaration.name):
                continue
            value = component.values[declaration.name]
            unit = declaration.unit
            if unit is not None and not isinstance(value, str):
                value = in_default_unit(declaration, value)
                value = ("[" + ", ".join(f"{v:.6g}" for v in value) + "]"
                         if isinstance(value, tuple) else f"{value:.6g}")
            rows.append((path, component.type_name(), declaration.name, value, unit or ""))
    return _table(("block", "type", "parameter", "value", "unit"), rows, numeric=(3,))


def _plots(result, signals):
    available = [s for s in signals if s in result]
    missing = [s for s in signals if s not in result]
    parts = []
    if missing:
        parts.append(f"<p>Not logged: {html.escape(', '.join(missing))}</p>")
    if not available:
        return "\n".join(parts + ["<p>No signals to plot.</p>"])
    with tempfile.TemporaryDirectory(prefix="drivetrain_report_") as folder:
        image = os.path.join(folder, "signals.svg")
        result.plot(*available, path=image)
        with open(image, encoding="utf-8") as handle:
            svg = handle.read()
    svg = svg[svg.index("<svg"):]  # inline: without the XML prologue and doctype
    parts.append(f'<div class="plot">{svg}</div>')
    return "\n".join(parts)


def _events_table(result):
    if not result.events:
        return "<p>No events.</p>"
    rows = [(f"{e.time:.9g}", e.block, e.change, e.cause) for e in result.events]
    return _table(("time [s]", "block", "change", "cause"), rows, numeric=(0,))


def _energy_table(result):
    try:
        balance = result.energy_balance()
    except ValueError:
        return "<p>No energy bookkeeping in this result.</p>"
    rows = [("supplied by sources", f"{balance['supplied'][-1]:.9g}"),
            ("change of stored energy", f"{balance['stored'][-1]:.9g}"),
            ("dissipated", f"{balance['dissipated'][-1]:.9g}"),
            ("closure (supplied - stored - dissipated)", f"{balance['closure'][-1]:.3g}"),
            ("largest closure over the run, relative", f"{balance['relative_closure']:.3g}")]
    return _table(("quantity at the end of the run", "J"), rows, numeric=(1,))


def _stats_table(model, result):
    settings = model.settings()
    rows = [("time span [s]", f"{result.time[0]:g} to {result.time[-1]:g}"),
            ("rows", len(result)), ("solver", settings["solver"]),
            ("relative tolerance", settings["relative_tolerance"]),
            ("absolute tolerance", settings["absolute_tolerance"])]
    rows += [(name, value) for name, value in sorted(result.stats.items())]
    return _table(("statistic", "value"), rows, numeric=(1,))
