"""tools/generate_block_docs.py: the block reference pages (docs/blocks) and their index.

The pages are read back (their Markdown tables parsed) and compared with what
``drivetrain describe`` reports, so that the two cannot disagree.  Most tests run on a fixed set
of blocks (the catalog narrowed by monkeypatching) and write into a temporary folder; none
requires the committed docs/blocks to be up to date.
"""

import importlib.util
import inspect
import json
import pathlib
import re
import subprocess
import sys
import textwrap

import pytest

from drivetrain import cli
from drivetrain.library import catalog

ROOT = pathlib.Path(__file__).resolve().parents[1]
TOOL = ROOT / "tools" / "generate_block_docs.py"

_spec = importlib.util.spec_from_file_location("generate_block_docs", TOOL)
gen = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(gen)

# choices with visibility, vectors, a composite, text parameters, hard stops and friction
SUBSET = ("DiskFrictionClutch", "SimpleGear", "Lookup1D", "Add", "TorsionalSpringDamper",
          "Differential")


@pytest.fixture
def subset(monkeypatch):
    """The list of block types narrowed to SUBSET (other helpers' unfinished blocks cannot
    interfere); every block can still be loaded (a composite's inner blocks)."""
    real = catalog.entries()
    monkeypatch.setattr(catalog, "all_types", lambda: sorted(SUBSET))
    return {name: real[name] for name in SUBSET}


@pytest.fixture
def pages(subset):
    pages, errors = gen.generate()
    assert errors == []
    return pages


# ---- reading the pages back -----------------------------------------------------------------
def cells(row):
    parts = re.split(r"(?<!\\)\|", row.strip())[1:-1]
    return [part.strip().replace("\\|", "|") for part in parts]


def table(page, heading):
    """The rows of the table under ``## heading`` as dicts keyed by the header cells."""
    section = page.split(f"\n## {heading}\n", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("|")]
    header = cells(rows[0])
    assert set(rows[1]) <= set("|-")
    return [dict(zip(header, cells(row), strict=True)) for row in rows[2:]]


def spans(cell):
    """The contents of the code spans of a cell."""
    return [m.group(2).strip() if m.group(2).strip() else m.group(2)
            for m in re.finditer(r"(`+)(.+?)\1", cell)]


def literal(cell):
    (value,) = spans(cell)
    return value


def prose(cell):
    return re.sub(r"\\(.)", r"\1", cell)


def page_of(pages, name):
    return pages[f"{catalog.entries()[name][1]}/{name}.md"]


# ---- pages agree with describe --------------------------------------------------------------
@pytest.mark.parametrize("name", SUBSET)
def test_parameters_match_describe(pages, name):
    info = cli.describe_block(name)
    rows = {literal(row["Parameter"]): row for row in table(page_of(pages, name), "Parameters")}
    assert list(rows) == [p["name"] for p in info["parameters"]]
    for entry in info["parameters"]:
        row = rows[entry["name"]]
        assert prose(row["Label"]) == entry["description"]
        shown = literal(row["Default"])
        if entry["kind"] == "number":
            assert float(shown) == entry["default"]
            assert literal(row["Unit"]) == entry["unit"]
        elif entry["kind"] == "vector":
            assert json.loads(shown) == entry["default"]
            assert literal(row["Unit"]) == entry["unit"]
        elif entry["kind"] == "text":
            assert json.loads(shown) == entry["default"]
            assert row["Unit"] == ""
        else:
            assert entry["kind"] == "choice"
            assert shown == entry["default"]
            assert row["Unit"] == ""
        assert prose(row["Rule"]) == (entry.get("rule") or "")


@pytest.mark.parametrize("name", SUBSET)
def test_options_and_visibility_are_listed(pages, name):
    info = cli.describe_block(name)
    rows = {literal(row["Parameter"]): row for row in table(page_of(pages, name), "Parameters")}
    for entry in info["parameters"]:
        cell = rows[entry["name"]]["Options / shown"]
        listed, _, shown = cell.partition("only with ")
        if entry.get("options"):
            assert listed.startswith("options: ")
            assert spans(listed) == entry["options"]
        else:
            assert "options:" not in cell
        if entry["visible_when"] == "always":
            assert not shown
        else:  # "key: a or b, key2: c" -> `key` = `a` or `b`, and `key2` = `c`
            wanted = []
            for part in entry["visible_when"].split(", "):
                key, _, allowed = part.partition(": ")
                wanted += [key] + allowed.split(" or ")
            assert spans(shown) == wanted


def test_the_subset_has_options_vectors_texts_and_hidden_parameters(pages):
    kinds = {p["kind"] for name in SUBSET for p in cli.describe_block(name)["parameters"]}
    assert kinds == {"number", "vector", "choice", "text"}
    page = page_of(pages, "DiskFrictionClutch")
    assert ("| `friction_coefficient_interpolation_method` | Friction coefficient interpolation "
            "method | `linear` |  |  | options: `linear`, `cubic`, `spline`; only with "
            "`friction_model` = `table_lookup_kinetic_friction_coefficient` |") in page
    assert "| `effective_torque_radius` | Effective torque radius | `130` | `mm` |" in page


@pytest.mark.parametrize("name", SUBSET)
def test_ports_and_variables_match_describe(pages, name):
    info = cli.describe_block(name)
    page = page_of(pages, name)
    ports = table(page, "Ports")
    assert [literal(row["Port"]) for row in ports] == [p["name"] for p in info["ports"]]
    for row, port in zip(ports, info["ports"]):
        assert row["Domain"] == port["domain"]
        assert prose(row["Description"]) == port["description"]
        if port.get("across"):
            across, through = (port[k].split(" (")[0] for k in ("across", "through"))
            assert spans(row["Variables / unit"]) == [across, through]
        elif port["unit"] == "any":
            assert row["Variables / unit"] == "any unit"
        else:
            assert spans(row["Variables / unit"]) == [port["unit"]]
    variables = table(page, "Logged variables")
    assert [(literal(r["Variable"]), literal(r["Unit"])) for r in variables] == \
        [(v["name"], v["unit"]) for v in info["variables"]]
    assert len(variables) >= 1


@pytest.mark.parametrize("name", SUBSET)
def test_page_has_summary_and_the_docstring_equations(pages, name):
    info = cli.describe_block(name)
    page = page_of(pages, name)
    assert page.startswith(gen.MARKER + "\n\n# " + name + "\n")
    assert gen.inline(info["summary"]) in page
    doc = inspect.cleandoc(catalog.load(name).__doc__)
    fenced = "\n".join(re.findall(r"```text\n(.*?)\n\s*```", page, re.S))
    if "\n\n" not in doc:  # the summary is all there is
        assert "## Description" not in page
        return
    body = doc.split("\n\n", 1)[1]
    for block in re.findall(r"(?:^ {4,}\S.*\n?)+", body, re.M):  # the indented equations
        for line in block.splitlines():
            assert line.strip() in fenced
    assert "\n## Description\n" in page


def test_simple_gear_kinematics_is_a_code_block(pages):
    page = page_of(pages, "SimpleGear")
    assert "s = -1 in the same direction:\n\n```text\nw_B + s * g * w_F = 0" in page
    assert "direction::" not in page


# ---- the index ------------------------------------------------------------------------------
def index_links(index):
    return re.findall(r"^- \[(\w+)\]\(([^)]+)\): (.+)$", index, re.M)


def test_index_lists_every_catalog_block():
    """Every block of the real catalog has a page listed in the index under its folder, or an
    error naming it (another helper's unfinished block); none is skipped silently."""
    pages, errors = gen.generate()
    index = pages["README.md"]
    listed = {name: path for name, path, _ in index_links(index)}
    failed = {name for name in catalog.all_types() if any(repr(name) in e for e in errors)}
    assert len(errors) == len(failed)
    assert set(listed) | failed == set(catalog.all_types())
    assert not set(listed) & failed
    for name, path in listed.items():
        folder = catalog.entries()[name][1]
        assert path == f"{folder}/{name}.md" and path in pages
        section = index.split(f"\n## {folder}\n", 1)[1].split("\n## ", 1)[0]
        assert f"[{name}]({path})" in section
    diagrams = {path[:-len(".md")] + ".svg" for path in listed.values()}
    assert set(pages) == {"README.md"} | set(listed.values()) | diagrams


def test_index_summaries_and_order(pages):
    index = pages["README.md"]
    links = index_links(index)
    assert sorted(name for name, _, _ in links) == sorted(SUBSET)
    for name, _, summary in links:
        assert summary == gen.inline(cli.describe_block(name)["summary"])
    folders = re.findall(r"^## (.+)$", index, re.M)
    assert folders == sorted(folders) == ["clutches", "couplings", "foundation/signals", "gears"]
    gears = [name for name, path, _ in links if path.startswith("gears/")]
    assert gears == ["Differential", "SimpleGear"]
    assert "[all blocks](../README.md)" in page_of(pages, "SimpleGear")
    assert "[all blocks](../../README.md)" in page_of(pages, "Add")


def test_output_is_deterministic(subset, monkeypatch):
    first, _ = gen.generate()
    monkeypatch.setattr(catalog, "all_types", lambda: list(reversed(SUBSET)))
    second, _ = gen.generate()
    assert first == second and list(first) == list(second)
    assert not re.search(r"20\d\d-\d\d-\d\d", "".join(first.values()))


# ---- writing and --check --------------------------------------------------------------------
def test_check_detects_stale_missing_and_extra_pages(subset, tmp_path, capsys):
    out = tmp_path / "blocks"
    assert gen.main(["--out", str(out)]) == 0
    written = sorted(p.relative_to(out).as_posix() for p in out.rglob("*.md"))
    assert written == sorted(["README.md"] + [f"{subset[n][1]}/{n}.md" for n in SUBSET])
    assert gen.main(["--check", "--out", str(out)]) == 0
    capsys.readouterr()

    clutch = out / "clutches" / "DiskFrictionClutch.md"
    edited = clutch.read_text().replace("| `130` |", "| `131` |")
    clutch.write_text(edited)
    (out / "gears" / "SimpleGear.md").unlink()
    extra = out / "gears" / "OldGear.md"
    extra.write_text(gen.MARKER + "\n\n# OldGear\n")
    hand_written = out / "notes.md"
    hand_written.write_text("# not generated\n")

    assert gen.main(["--check", "--out", str(out)]) == 1
    err = capsys.readouterr().err.splitlines()
    shown = gen._shown(out)
    assert f"generate_block_docs: stale: {shown}/clutches/DiskFrictionClutch.md" in err
    assert f"generate_block_docs: missing: {shown}/gears/SimpleGear.md" in err
    assert f"generate_block_docs: extra: {shown}/gears/OldGear.md" in err
    assert len(err) == 4 and "1 stale, 1 missing, 1 extra" in err[-1]
    assert "notes.md" not in "\n".join(err)
    # --check wrote nothing
    assert clutch.read_text() == edited and extra.exists()
    assert not (out / "gears" / "SimpleGear.md").exists()

    assert gen.main(["--out", str(out)]) == 0
    assert "2 written, 1 removed" in capsys.readouterr().out
    assert gen.main(["--check", "--out", str(out)]) == 0
    assert "| `130` |" in clutch.read_text() and not extra.exists() and hand_written.exists()
    pages, _ = gen.generate()
    assert gen.write(pages, out) == ([], [])  # nothing rewritten when up to date


def test_removing_the_last_page_of_a_folder_removes_the_folder(subset, tmp_path, monkeypatch):
    out = tmp_path / "blocks"
    assert gen.main(["--out", str(out)]) == 0
    kept = [n for n in SUBSET if subset[n][1] != "foundation/signals"]
    monkeypatch.setattr(catalog, "all_types", lambda: kept)
    assert gen.main(["--out", str(out)]) == 0
    assert not (out / "foundation").exists()
    assert "foundation" not in (out / "README.md").read_text()
    assert len(list(out.rglob("*.md"))) == len(kept) + 1


BROKEN = {
    "h8_docs_import_error": "raise RuntimeError('half-written block')\n",
    "h8_docs_syntax_error": "class SyntaxBlock(:\n    pass\n",
    "h8_docs_bad_equations": textwrap.dedent('''\
        from drivetrain.core import Param, TwoPortRotational


        class BadEquations(TwoPortRotational):
            """A block whose equations cannot be written."""

            parameters = (Param("stiffness", 1.0, "N*m/rad", "Stiffness"),)

            def relation(self, b, w, t, phi):
                raise ValueError("no equations yet")
        '''),
    "h8_docs_no_docstring": textwrap.dedent('''\
        from drivetrain.core import TwoPortRotational


        class NoDocstring(TwoPortRotational):
            def relation(self, b, w, t, phi):
                b.equation(t - 2.0 * w)
        '''),
}
BROKEN_TYPES = {"ImportErrorBlock": ("h8_docs_import_error", "half-written block"),
                "SyntaxBlock": ("h8_docs_syntax_error", "SyntaxError"),
                "BadEquations": ("h8_docs_bad_equations", "no equations yet"),
                "NoDocstring": ("h8_docs_no_docstring", "no docstring")}


@pytest.mark.parametrize("name", sorted(BROKEN_TYPES))
def test_a_block_without_metadata_is_an_error_naming_it(name, subset, tmp_path, monkeypatch,
                                                        capsys):
    module, message = BROKEN_TYPES[name]
    (tmp_path / f"{module}.py").write_text(BROKEN[module])
    monkeypatch.syspath_prepend(str(tmp_path))
    entries = dict(catalog.entries(), **{name: (module, "gears")})
    monkeypatch.setattr(catalog, "entries", lambda: dict(entries))
    monkeypatch.setattr(catalog, "all_types", lambda: sorted(SUBSET + (name,)))
    out = tmp_path / "blocks"
    try:
        for argv in (["--out", str(out)], ["--check", "--out", str(out)]):
            assert gen.main(argv) == 1
            err = capsys.readouterr().err
            lines = err.splitlines()
            assert len(lines) == 2 and "Traceback" not in err
            assert lines[0].startswith(
                f"generate_block_docs: error: block type {name!r} (gears): ")
            assert message in lines[0]
            assert lines[1].startswith("generate_block_docs: 1 block type without metadata")
        assert not out.exists()  # nothing written
    finally:
        sys.modules.pop(module, None)


def test_command_line_in_a_subprocess(tmp_path):
    out = tmp_path / "blocks"
    run = subprocess.run([sys.executable, str(TOOL), "--check", "--out", str(out)],
                         capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 1 and "Traceback" not in run.stderr
    assert run.stderr and all(line.startswith("generate_block_docs: ")
                              for line in run.stderr.splitlines())
    assert not out.exists()
    usage = subprocess.run([sys.executable, str(TOOL), "--bogus"], capture_output=True,
                           text=True)
    assert usage.returncode == 2 and "Traceback" not in usage.stderr


# ---- docstring to Markdown ------------------------------------------------------------------
def test_docstring_markdown():
    doc = textwrap.dedent("""\
        Kinematics, with the ratio g (``follower_to_base_teeth_ratio``)::

            w_B + g * w_F = 0      (the mesh)
            t_F = g * t_B

        The torque k*p + d*w is logged as ``<block>.t``; a_b and _x_ stay; see [1](x).
        A literal ``broken_
        across_lines`` is joined.

        Losses:

        * ``constant_efficiency``: eta, in
          both directions;
        * viscous: mu * w.

        Notes
        -----
        The first line
        - 5 here is prose, # too.
        """)
    text = gen.docstring_markdown(doc)
    assert text == textwrap.dedent("""\
        Kinematics, with the ratio g (`follower_to_base_teeth_ratio`):

        ```text
        w_B + g * w_F = 0      (the mesh)
        t_F = g * t_B
        ```

        The torque k\\*p + d\\*w is logged as `<block>.t`; a_b and \\_x\\_ stay; see [1]\\(x).
        A literal `broken_across_lines` is joined.

        Losses:

        * `constant_efficiency`: eta, in
          both directions;
        * viscous: mu \\* w.

        ### Notes

        The first line
        \\- 5 here is prose, # too.""")


def test_inline_escapes_what_markdown_would_interpret():
    assert gen.inline("a < b, <tag>, x*y, ~1, $5, w_B, _u_, back\\slash") == \
        "a < b, &lt;tag>, x\\*y, \\~1, \\$5, w_B, \\_u\\_, back\\\\slash"
    assert gen.inline("# not a heading") == "\\# not a heading"
    assert gen.inline("``a|b`` and `c`") == "`a|b` and `c`"
    assert gen._row(["`a|b`", "x"]) == "| `a\\|b` | x |"
    assert gen.number(130.0) == "130" and gen.number(0.001) == "0.001"
    assert gen.number([0, 0.5, 1e-9]) == "[0, 0.5, 1e-09]"
    assert gen.default_text({"kind": "text", "default": ""}) == '`""`'


def test_a_page_that_cannot_be_rendered_is_an_error_naming_the_block(subset, tmp_path,
                                                                     monkeypatch, capsys):
    monkeypatch.delenv("DRIVETRAIN_DEBUG", raising=False)
    render = gen.block_page

    def fragile(info):
        if info["type"] == "Lookup1D":
            raise KeyError("ports")
        return render(info)

    monkeypatch.setattr(gen, "block_page", fragile)
    out = tmp_path / "blocks"
    assert gen.main(["--out", str(out)]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err[0] == ("generate_block_docs: error: block type 'Lookup1D' (foundation/signals): "
                      "its page cannot be written from its metadata (KeyError: 'ports')")
    assert len(err) == 2 and not out.exists()


def test_the_committed_block_pages_are_up_to_date():
    # the pages and `drivetrain describe` must never disagree: after changing a block, run
    # `python tools/generate_block_docs.py`
    done = subprocess.run([sys.executable, str(TOOL), "--check"], cwd=ROOT,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


# ---- port diagrams ---------------------------------------------------------------------------
SVG = "{http://www.w3.org/2000/svg}"


@pytest.mark.parametrize("name", SUBSET)
def test_port_diagram_shows_every_port_with_its_domain_and_the_page_links_it(pages, name):
    import xml.etree.ElementTree as ElementTree

    info = cli.describe_block(name)
    path = f"{catalog.entries()[name][1]}/{name}.svg"
    root = ElementTree.fromstring(pages[path].split("\n", 1)[1])   # after the marker comment
    assert pages[path].startswith(gen.MARKER)
    assert root.tag == f"{SVG}svg" and float(root.get("width")) > 100
    texts = [element.text for element in root.iter(f"{SVG}text")]
    assert texts[0] == name
    # each port: its name followed by its domain, one marker (square or triangle) each
    labels = list(zip(texts[1::2], texts[2::2]))
    assert sorted(labels) == sorted((p["name"], p["domain"]) for p in info["ports"])
    markers = [e for e in root if e.tag in (f"{SVG}rect", f"{SVG}polygon")][1:]  # not the box
    assert len(markers) == len(info["ports"])
    assert f"![The ports of {name}]({name}.svg)" in page_of(pages, name)


def test_port_diagram_sides_and_markers():
    spec = importlib.util.spec_from_file_location("port_diagram", ROOT / "tools" / "port_diagram.py")
    diagram = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(diagram)
    ports = [{"name": "A", "domain": "rotational"}, {"name": "H", "domain": "translational"},
             {"name": "N", "domain": "signal in"}, {"name": "S", "domain": "signal out"}]
    left, right = diagram.sides(ports)
    assert [p["name"] for p in left] == ["A", "N"] and [p["name"] for p in right] == ["H", "S"]
    text = diagram.svg("Tire<&>", ports)
    assert "Tire&lt;&amp;&gt;" in text and text.count("<polygon") == 2 and text.count("<rect") == 3
    # an input triangle on the left points right (into the box), an output on the right too
    for points in re.findall(r'points="([^"]+)"', text):
        (x_back, _), (x_tip, _), _ = (tuple(map(float, p.split(","))) for p in points.split())
        assert x_tip > x_back


def test_the_committed_port_diagrams_exist_for_every_block():
    for name, (_, folder) in catalog.entries().items():
        assert (ROOT / "docs" / "blocks" / folder / f"{name}.svg").is_file(), name


def test_block_sources_speak_of_this_block_not_of_a_page_the_user_lacks():
    import re as regex

    for path in sorted((ROOT / "src" / "drivetrain" / "library").rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        assert "MODEL_FORMAT" not in text and "../shared" not in text, path
        assert not regex.search(r"\bthe page\b|\bpage's\b", text, regex.I), path
