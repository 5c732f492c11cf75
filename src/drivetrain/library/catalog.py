"""Finds every block type of the library without importing it.

Each block lives in its own module under ``library/``; the module defines one public class
whose name is the block type.  The catalog reads the class names from the files (a cheap text
scan), so ``drivetrain blocks`` answers without importing casadi or the blocks themselves, and
imports a block's module only when the block is used.
"""

import difflib
import functools
import importlib
import pathlib
import re

from ..errors import ModelError

_ROOT = pathlib.Path(__file__).parent
_CLASS = re.compile(r"^class ([A-Z][A-Za-z0-9]*)\(", re.MULTILINE)


@functools.lru_cache(maxsize=1)
def entries():
    """{type name: (module name, library folder)} for every block file."""
    found = {}
    for path in sorted(_ROOT.rglob("*.py")):
        if path.name.startswith("_") or path.name == "catalog.py":
            continue
        relative = path.relative_to(_ROOT).with_suffix("")
        module = "drivetrain.library." + ".".join(relative.parts)
        folder = "/".join(relative.parts[:-1])
        for name in _CLASS.findall(path.read_text(encoding="utf-8")):
            found[name] = (module, folder)
    return found


def load(type_name, where="block"):
    known = entries()
    if type_name not in known:
        close = difflib.get_close_matches(type_name, list(known), n=3)
        hint = f"; did you mean {', '.join(close)}?" if close else "; see 'drivetrain blocks'"
        raise ModelError(f"{where}: unknown block type {type_name!r}{hint}")
    module = importlib.import_module(known[type_name][0])
    return getattr(module, type_name)


def all_types():
    return sorted(entries())
