"""Writing generated functions to a module on disk and loading it, compiled or not.

The module lives in the cache folder (``DRIVETRAIN_CACHE``, default ``~/.cache/drivetrain``)
under a name made from the hash of its source, so an unchanged model reuses both the file and
numba's on-disk cache of the machine code.  ``DRIVETRAIN_JIT=0`` loads the same source as plain
Python; ``DRIVETRAIN_JIT=always`` compiles it even when it is very large.
"""

import hashlib
import importlib.util
import os
import pathlib
import sys

from .pysource import HELPERS

JIT_PREAMBLE = '''
import math
import numpy as np

if {jit}:
    import numba

    _jit = numba.njit(cache=True, fastmath=False, error_model="numpy")
else:
    def _jit(function):
        return function
'''


def jit_enabled():
    return os.environ.get("DRIVETRAIN_JIT", "1").strip().lower() not in ("0", "false", "no", "off")


def jit_without_limit():
    """DRIVETRAIN_JIT=always: compile with numba however large the generated code is."""
    return os.environ.get("DRIVETRAIN_JIT", "").strip().lower() == "always"


def cache_dir():
    root = os.environ.get("DRIVETRAIN_CACHE")
    path = pathlib.Path(root) if root else pathlib.Path.home() / ".cache" / "drivetrain"
    path.mkdir(parents=True, exist_ok=True)
    return path


def module_source(functions, extra=""):
    """Source of a module: the preamble, helpers, each ``(source)`` decorated with _jit."""
    parts = [HELPERS.replace("\ndef _", "\n@_jit\ndef _")]
    for source in functions:
        parts.append("@_jit\n" + source)
    if extra:
        parts.append(extra)
    return "\n\n".join(parts)


def load_module(body, key_hint="", jit=True):
    jit = jit and jit_enabled()
    source = JIT_PREAMBLE.format(jit=bool(jit)) + "\n" + body
    digest = hashlib.sha256((source + key_hint).encode()).hexdigest()[:20]
    name = f"drivetrain_generated_{digest}"
    if name in sys.modules:
        return sys.modules[name]
    path = cache_dir() / f"{name}.py"
    if not path.exists():
        temporary = path.with_suffix(f".{os.getpid()}.tmp")
        temporary.write_text(source, encoding="utf-8")
        os.replace(temporary, path)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
