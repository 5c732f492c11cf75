"""What the analysis tools share about parameters: finding a parameter's declaration by its
path (with an error that names the block and the valid names), values in default units,
Constant blocks as inputs, and putting values back after trying others."""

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


def in_default_unit(declaration, value):
    """A parameter's SI value (a number or a tuple) in its default unit, the unit a bare number
    in a model file or in ``model.set`` has."""
    from .. import units

    factor, offset = units.si_factor(declaration.unit)
    if isinstance(value, tuple):
        return tuple((v - offset) / factor for v in value)
    return (value - offset) / factor


class ConstantInput:
    """A Constant block whose value is an input: its path, where its value sits in the
    parameter vector p, and out = factor * value + offset (SI output from the block's unit)."""

    def __init__(self, flat, compiled, name, tool):
        from ..errors import ModelError
        from ..library.foundation.signals._source import scale

        path = name[:-4] if name.endswith(".out") else name
        block = flat.leaves.get(path)
        if block is None or type(block).__name__ != "Constant":
            constants = sorted(constant_blocks(flat))
            what = "not a block of the model" if block is None else \
                f"a {type(block).__name__} block"
            listed = ", ".join(constants) or "none"
            raise ModelError(f"{tool}: input {name!r} is {what}; an input must be a Constant "
                             "block (its value becomes the input: put a Constant where the "
                             f"signal enters); Constant blocks here: {listed}")
        self.path, self.block = path, block
        self.name = f"{path}.out"
        self.p_index = next(o for p, n, _, o in compiled.parameters if p == path and n == "value")
        self.factor, self.offset = scale(block)

    def output(self, value):
        """The SI output for a value in the block's unit."""
        return self.factor * value + self.offset

    def value(self, output):
        """The block's value for an SI output."""
        return (output - self.offset) / self.factor


def constant_blocks(flat):
    return [p for p, b in flat.leaves.items() if type(b).__name__ == "Constant"]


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
