"""The examples gallery docs/examples (tools/generate_gallery.py) lists every bundled example
with its plot, and is current: the manifest holds the hash of each model file its plot was made
from, so a changed example is caught without simulating anything."""

import importlib.util
import json
import pathlib
import re
import shutil

from drivetrain import examples

ROOT = pathlib.Path(__file__).resolve().parents[1]
GALLERY = ROOT / "docs" / "examples"
_spec = importlib.util.spec_from_file_location("generate_gallery",
                                               ROOT / "tools" / "generate_gallery.py")
gallery = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(gallery)
PNG = b"\x89PNG\r\n\x1a\n"


def test_the_gallery_lists_every_example_with_its_plot_and_variables():
    page = (GALLERY / "README.md").read_text(encoding="utf-8")
    sections = re.findall(r"^## (\S+)$", page, re.M)
    assert sections == list(examples.names()) and len(sections) == 26
    for name in examples.names():
        section = page.split(f"\n## {name}\n", 1)[1].split("\n## ", 1)[0]
        assert examples.description(name) in section
        image = re.search(r"!\[[^\]]*\]\(([^)]+)\)", section).group(1)
        assert image == f"{name}.png"
        assert (GALLERY / image).read_bytes()[:8] == PNG
        listed = re.search(r"Variables to look at: (.+)\.\n", section).group(1)
        variables = re.findall(r"`([^`]+)`", listed)
        assert variables
        # what the header says to look at is what is plotted (patterns expanded)
        named = [n for n in examples.header_variables(name) if "*" not in n]
        assert [v for v in variables if v in named] == named[:len(variables)]


def test_the_committed_gallery_is_current():
    assert gallery.problems(GALLERY) == []


def test_a_changed_model_a_missing_plot_and_an_extra_plot_are_reported(tmp_path):
    out = tmp_path / "examples"
    shutil.copytree(GALLERY, out)
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["examples"]["sdl_simple_gear"]["model"] = "0" * 64
    (out / "manifest.json").write_text(json.dumps(manifest))
    (out / "sdl_backlash.png").unlink()
    (out / "old_example.png").write_bytes(PNG)
    found = gallery.problems(out)
    assert "sdl_simple_gear: its model file changed since its plot was made" in found
    assert "sdl_backlash: its plot sdl_backlash.png is missing" in found
    assert "old_example.png: a plot of no example" in found
    assert gallery.main(["--check", "--out", str(out)]) == 1
    # a page edited by hand is stale as well
    shutil.rmtree(out)
    shutil.copytree(GALLERY, out)
    (out / "README.md").write_text("# edited\n")
    assert gallery.problems(out) == ["README.md is not the page the manifest gives"]


def test_usage_errors_exit_2(capsys):
    assert gallery.main(["--check", "sdl_simple_gear"]) == 2
    assert gallery.main(["no_such_example"]) == 2
    assert "unknown example 'no_such_example'" in capsys.readouterr().err
