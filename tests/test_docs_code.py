"""A newcomer's first hour, replayed: every ```python block of README.md and docs/**/*.md runs,
each page's blocks in order in one namespace in a temporary folder, and every ``drivetrain``
command of their ```shell blocks exits 0 (tools/doc_code.py holds the rules; a block is kept
from running only by a visible ``<!-- not run: REASON -->``)."""

import importlib.util
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("doc_code", ROOT / "tools" / "doc_code.py")
doc_code = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(doc_code)

PAGES = [ROOT / "README.md"] + sorted((ROOT / "docs").rglob("*.md"))


def runnable(page):
    return [b for b in doc_code.blocks(page.read_text(encoding="utf-8"), page.name)
            if b.language in doc_code.RUNNABLE and not b.not_run]


CODE_PAGES = [page for page in PAGES if runnable(page)]


def test_the_pages_with_code_include_the_readme_the_guide_and_the_tutorial():
    names = {page.relative_to(ROOT).as_posix() for page in CODE_PAGES}
    assert {"README.md", "docs/guide/getting-started.md", "docs/guide/model-format.md",
            "docs/guide/initial-conditions.md", "docs/guide/update.md",
            "docs/guide/vehicle-tutorial.md"} <= names


@pytest.mark.parametrize("page", CODE_PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_code_block_of_the_page_runs(page, tmp_path, monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    assert doc_code.run_page(page, tmp_path) == len(runnable(page))


def test_every_block_of_every_page_names_its_language_and_skips_give_a_reason():
    for page in PAGES:
        for block in doc_code.blocks(page.read_text(encoding="utf-8"), page.name):
            assert block.language
            if block.not_run:
                assert len(block.not_run) > 10, (page, block.line)


# ---- the rules themselves ---------------------------------------------------------------------
PAGE = """# A page

<!-- file: m.yaml -->
```yaml
format_version: 2
blocks:
  J: {type: Inertia, inertia: 2, initial_velocity: 3}
connections: []
simulation: {stop_time: 0.1}
```

```python
import drivetrain as dt
model = dt.load("m.yaml")
```

```python
result = model.simulate()           # the namespace of the block above
assert result["J.w"][-1] == 3.0
```

```shell
drivetrain check m.yaml   # a comment
drivetrain run m.yaml \\
    --out m.csv
```

<!-- not run: it would need a network connection -->
```shell
pip install something
```
"""


def test_a_page_runs_in_order_writes_its_files_and_skips_only_marked_blocks(tmp_path):
    page = tmp_path / "page.md"
    page.write_text(PAGE)
    work = tmp_path / "work"
    work.mkdir()
    assert doc_code.run_page(page, work) == 3
    assert (work / "m.yaml").is_file() and (work / "m.csv").is_file()
    found = doc_code.blocks(PAGE)
    assert [b.language for b in found] == ["yaml", "python", "python", "shell", "shell"]
    assert found[0].file == "m.yaml" and found[-1].not_run.startswith("it would need")
    assert doc_code.shell_commands(found[3]) == [["check", "m.yaml"],
                                                 ["run", "m.yaml", "--out", "m.csv"]]


@pytest.mark.parametrize("text, message", [
    ("```\nx\n```\n", "without a language"),
    ("```python\nx = 1\n", "never closed"),
    ("<!-- not run: -->\n```python\nx = 1\n```\n", "needs a reason"),
])
def test_malformed_blocks_are_errors_naming_the_line(text, message):
    with pytest.raises(doc_code.DocCodeError, match=message):
        doc_code.blocks(text, "p.md")


def test_failing_blocks_name_the_page_and_line(tmp_path):
    page = tmp_path / "bad.md"
    page.write_text("text\n\n```python\nraise ValueError('boom')\n```\n")
    with pytest.raises(doc_code.DocCodeError, match=r"bad.md:3: the python block fails: "
                                                    r"ValueError: boom"):
        doc_code.run_page(page, tmp_path)
    page.write_text("```shell\nls -l\n```\n")
    with pytest.raises(doc_code.DocCodeError, match="runs only drivetrain commands"):
        doc_code.run_page(page, tmp_path)
    page.write_text("```shell\ndrivetrain check missing.yaml\n```\n")
    with pytest.raises(doc_code.DocCodeError, match=r"`drivetrain check missing.yaml` exits"):
        doc_code.run_page(page, tmp_path)


def test_every_relative_link_and_image_of_the_pages_exists():
    """A clone can follow every link: no page points to a file the repository does not have."""
    import re

    broken = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
            if "://" in target or target.startswith("mailto:"):
                continue
            if not (page.parent / target).exists():
                broken.append(f"{page.relative_to(ROOT)}: {target}")
    assert broken == []


def test_no_page_points_outside_the_project():
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        assert "../shared" not in text and "MODEL_FORMAT" not in text, page
        assert "the page" not in text.lower().replace("the pages", ""), page
