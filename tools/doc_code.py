#!/usr/bin/env python3
"""Run the code of a documentation page: its ```python blocks and its ```shell commands.

    python tools/doc_code.py docs/guide/vehicle-tutorial.md             # in a temporary folder
    python tools/doc_code.py docs/guide/vehicle-tutorial.md --in docs/guide   # writes its plots there

The rules a page follows (``tests/test_docs_code.py`` runs every page of README.md and docs/
with them):

- Every fenced block names its language.  ```python blocks run in page order in one namespace;
  ```shell blocks run each ``drivetrain ...`` line (``\\`` continues a line, ``#`` starts a
  comment) and may hold nothing else; ```yaml, ```text and the other languages are shown only.
- ``<!-- file: NAME -->`` on the line before a block writes the block into the folder as NAME
  first (a model file the following commands use).
- ``<!-- not run: REASON -->`` on the line before a block keeps it from running; the reason
  must be given.  Nothing else keeps a python or shell block from running.

A failing block is reported with the page, its line and what failed.
"""

import argparse
import os
import pathlib
import re
import shlex
import subprocess
import sys
import tempfile
from dataclasses import dataclass

FENCE = re.compile(r"^```(\S*)\s*$")
MARKER = re.compile(r"^<!--\s*(file|not run):\s*(.*?)\s*-->\s*$")
RUNNABLE = ("python", "shell")


class DocCodeError(Exception):
    """A block of a page that is malformed or fails; the message names page and line."""


@dataclass
class Block:
    language: str
    code: str
    line: int            # of the opening fence, 1-based
    file: str = ""       # <!-- file: NAME -->
    not_run: str = ""    # <!-- not run: REASON -->


def blocks(text, page="page"):
    """The fenced blocks of a page, with their markers."""
    found, lines, index = [], text.splitlines(), 0
    while index < len(lines):
        opening = FENCE.match(lines[index])
        if not opening:
            index += 1
            continue
        language, start = opening.group(1), index
        if not language:
            raise DocCodeError(f"{page}:{start + 1}: a code block without a language "
                               "(```python, ```shell, ```yaml, ```text, ...)")
        end = start + 1
        while end < len(lines) and not lines[end].startswith("```"):
            end += 1
        if end == len(lines):
            raise DocCodeError(f"{page}:{start + 1}: a code block that is never closed")
        block = Block(language, "\n".join(lines[start + 1:end]) + "\n", start + 1)
        marker = MARKER.match(lines[start - 1]) if start else None
        if marker:
            kind, value = marker.groups()
            if not value:
                raise DocCodeError(f"{page}:{start}: <!-- {kind}: --> needs a "
                                   f"{'file name' if kind == 'file' else 'reason'}")
            if kind == "file":
                block.file = value
            else:
                block.not_run = value
        found.append(block)
        index = end + 1
    return found


def shell_commands(block, page="page"):
    """The ``drivetrain`` command lines of a shell block, as argument lists."""
    commands, pending = [], ""
    for raw in block.code.splitlines():
        line = pending + raw.strip()
        if line.endswith("\\"):
            pending = line[:-1] + " "
            continue
        pending = ""
        words = shlex.split(line, comments=True)
        if not words:
            continue
        if words[0] != "drivetrain":
            raise DocCodeError(f"{page}:{block.line}: a shell block runs only drivetrain "
                               f"commands, not {words[0]!r}; mark it <!-- not run: REASON -->")
        commands.append(words[1:])
    return commands


def run_page(path, folder):
    """Run the page's code in ``folder``; returns the number of blocks run."""
    path = pathlib.Path(path).resolve()
    page = path.name
    folder = pathlib.Path(folder).resolve()
    namespace = {"__name__": "__doc_page__"}
    count = 0
    previous = os.getcwd()
    os.chdir(folder)
    try:
        for block in blocks(path.read_text(encoding="utf-8"), page):
            if block.file:
                (folder / block.file).write_text(block.code, encoding="utf-8")
            if block.not_run or block.language not in RUNNABLE:
                continue
            count += 1
            if block.language == "python":
                try:
                    exec(compile(block.code, f"{page}:{block.line}", "exec"), namespace)
                except Exception as problem:
                    raise DocCodeError(f"{page}:{block.line}: the python block fails: "
                                       f"{type(problem).__name__}: {problem}") from problem
            else:
                for words in shell_commands(block, page):
                    done = subprocess.run([sys.executable, "-m", "drivetrain.cli", *words],
                                          capture_output=True, text=True, timeout=300)
                    if done.returncode != 0:
                        raise DocCodeError(f"{page}:{block.line}: `drivetrain "
                                           f"{shlex.join(words)}` exits {done.returncode}: "
                                           f"{done.stderr.strip()}")
    finally:
        os.chdir(previous)
    return count


def main(argv=None):
    parser = argparse.ArgumentParser(prog="doc_code", description="Run the code blocks of "
                                     "documentation pages.")
    parser.add_argument("pages", nargs="+", type=pathlib.Path, metavar="PAGE.md")
    parser.add_argument("--in", dest="folder", type=pathlib.Path,
                        help="run in this folder (default: a temporary one)")
    args = parser.parse_args(argv)
    for page in args.pages:
        try:
            if args.folder:
                count = run_page(page, args.folder)
            else:
                with tempfile.TemporaryDirectory() as folder:
                    count = run_page(page, folder)
        except (DocCodeError, OSError) as problem:
            print(f"doc_code: {problem}", file=sys.stderr)
            return 1
        print(f"doc_code: {page}: {count} blocks ran")
    return 0


if __name__ == "__main__":
    sys.exit(main())
