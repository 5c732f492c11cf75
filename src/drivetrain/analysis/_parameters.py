"""What the analysis tools share about parameters: finding a parameter's declaration by its
path (with an error that names the block and the valid names) and putting values back after
trying others."""

import contextlib
import difflib

from ..errors import ParameterError


def declaration_of(model, path, tool):
    """The declaration of the parameter ``<block>.<parameter>`` of ``model``."""
    if not isinstance(path, str) or "." not in path:
        raise ParameterError(f"{tool}: a parameter path is '<block>.<parameter>', got {path!r}")
    block_path, name = path.rsplit(".", 1)
    block = model.block_at(block_path)
    declaration = block.declaration(name) if hasattr(block, "declaration") else None
    if declaration is None:
        names = [d.name for d in getattr(block, "parameters", ())]
        close = difflib.get_close_matches(name, names, n=1, cutoff=0.5)
        hint = f" (did you mean {block_path}.{close[0]}?)" if close else ""
        raise ParameterError(f"{tool}: {path!r}: block {block_path!r} has no parameter "
                             f"{name!r}{hint}; valid: {', '.join(names) or 'none'}")
    return declaration


def is_structural(declaration):
    """An option, a text or a vector: its value can change the compiled structure."""
    return declaration.is_choice or declaration.is_vector


@contextlib.contextmanager
def values_restored(model, paths):
    """Set parameters freely inside; on exit each has its value again, and counts as set by
    the user only if it did before (an initial value stays a guess)."""
    saved = []
    for path in paths:
        block_path, name = path.rsplit(".", 1)
        block = model.block_at(block_path)
        saved.append((block, name, block.values.get(name), name in block.explicit))
    try:
        yield
    finally:
        for block, name, value, explicit in reversed(saved):
            block.values[name] = value
            if not explicit:
                block.explicit.discard(name)
