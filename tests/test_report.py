"""drivetrain report: one self-contained HTML file, checked as text and in headless Chromium."""

import re
import shutil
import subprocess

import numpy as np
import pytest

import drivetrain as dt
from drivetrain import cli
from drivetrain.analysis.diagram import BLOCK_FILL
from drivetrain.analysis.report import write_report
from drivetrain.examples import path as example_path

CLUTCH = example_path("sdl_simple_clutch")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "clutch.html"
    assert cli.main(["report", str(CLUTCH), "--out", str(out),
                     "--plot", "engine.w", "load.w", "clutch.t"]) == 0
    return out


def test_the_report_holds_every_section_inline(report):
    text = report.read_text(encoding="utf-8")
    model = dt.load(CLUTCH)
    # self-contained: no external references
    assert not re.search(r'(src|href)="(http|//|file:)', text)
    # the diagram: one box per block, a line per connected port, a dot per connection line
    diagram = text[text.index('<svg xmlns="http://www.w3.org/2000/svg" class="network"'):]
    diagram = diagram[:diagram.index("</svg>")]
    assert diagram.count('<g class="block">') == len(model.blocks)
    ports = sum(len(line) for line in model.connections)
    assert diagram.count("<line ") == ports
    assert diagram.count("<circle ") == len(model.connections)
    for name in model.blocks:
        assert f">{name}<" in diagram
    # parameters in their default units
    assert re.search(r"<td>clutch</td><td>DiskFrictionClutch</td><td>effective_torque_radius"
                     r'</td><td class="number">100</td><td>mm</td>', text)
    # the plots, the clutch locking in the event log, energy balance and statistics
    assert text.count("<svg") >= 2
    assert "clutch" in text[text.index("<h2>Events</h2>"):text.index("<h2>Energy balance")]
    assert "supplied by sources" in text and "relative tolerance" in text


def test_a_failing_run_still_reports_up_to_the_failure(tmp_path):
    m = dt.Model("overspeed")
    m.add("throttle", "Constant", value=1)
    m.add("engine", "GenericEngine", maximum_speed="3000 rpm", speed_at_maximum_power="2500 rpm",
          inertia_type="specify_inertia_and_initial_velocity", inertia=0.1,
          initial_velocity="2900 rpm")
    m.add("ground", "MechanicalRotationalReference")
    m.connect("throttle.out", "engine.T")
    m.connect("engine.B", "ground.W")
    path, error = write_report(m, tmp_path / "failed.html", stop_time=5.0)
    assert error and "maximum speed" in error.lower()
    text = path.read_text(encoding="utf-8")
    assert 'class="error"' in text and "<h2>Signals</h2>" in text


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome", "/usr/bin/chromium"):
        found = shutil.which(name)
        if found:
            return found
    return None


def colour_pixels(image, hex_colour, tolerance=6):
    rgb = np.array([int(hex_colour[i:i + 2], 16) for i in (1, 3, 5)]) / 255.0
    close = np.all(np.abs(image[:, :, :3] - rgb) <= tolerance / 255.0, axis=2)
    return np.argwhere(close)


def test_diagram_and_plots_render_in_headless_chromium(report, tmp_path):
    browser = chromium()
    if browser is None:
        pytest.skip("no Chromium on this machine (apt-get install chromium; CI installs it)")
    import matplotlib.image

    shot = tmp_path / "shot.png"
    done = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu",
                           "--hide-scrollbars", f"--screenshot={shot}",
                           "--window-size=1300,4000", report.as_uri()],
                          capture_output=True, timeout=120)
    assert shot.exists(), done.stderr.decode(errors="replace")[-2000:]
    image = matplotlib.image.imread(str(shot))
    boxes = colour_pixels(image, BLOCK_FILL)
    lines = colour_pixels(image, "#1f77b4")  # the first plotted signal's line
    assert len(boxes) > 5000, "the network diagram's blocks are not drawn"
    assert len(lines) > 300, "the signal plot is not drawn"
    assert boxes[:, 0].mean() < lines[:, 0].mean()  # the diagram comes first


def test_report_command_of_a_failing_run_exits_1_and_still_writes(tmp_path, capsys):
    model = tmp_path / "overspeed.yaml"
    model.write_text("format_version: 2\nname: overspeed\nblocks:\n"
                     "  throttle: {type: Constant, value: 1}\n"
                     "  engine: {type: GenericEngine, maximum_speed: 3000 rpm,\n"
                     "           speed_at_maximum_power: 2500 rpm,\n"
                     "           inertia_type: specify_inertia_and_initial_velocity,\n"
                     "           inertia: 0.1, initial_velocity: 2900 rpm}\n"
                     "  ground: {type: MechanicalRotationalReference}\n"
                     "connections: [[throttle.out, engine.T], [engine.B, ground.W]]\n"
                     "simulation: {stop_time: 5}\n")
    out = tmp_path / "overspeed.html"
    assert cli.main(["report", str(model), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "maximum speed" in err.lower() and "report of the run up to the failure" in err
    assert 'class="error"' in out.read_text(encoding="utf-8")
