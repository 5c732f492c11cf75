"""The limits on what a model file may ask for, and the checks that enforce them.

Model files come from other people and from scripts, so reading one must end quickly with
either a model or a clear error, whatever the file holds.  Every limit is a named constant
here; ``docs/guide/limits.md`` lists them for users.  Each is far above what a real driveline
model needs and far below what would exhaust memory or time.

A ``LimitError`` names the limit, the value that was found and, where known, the line.
"""

from .errors import ModelError

# ---- the file -------------------------------------------------------------------------------
MAX_FILE_BYTES = 4 * 1024 * 1024
"""Largest model file read (4 MiB; a 20,000-block model is about 1.3 MiB)."""

MAX_TEXT_LENGTH = 10_000
"""Longest text value or key, in characters (an Expression, a unit, a name)."""

MAX_NESTING = 64
"""Deepest nesting of lists and mappings in the file (a model file needs about 6)."""

MAX_ALIAS_EXPANSION = 100_000
"""Most values YAML aliases may repeat in total (each alias counts the values it stands for)."""

# ---- the model ------------------------------------------------------------------------------
MAX_BLOCKS = 50_000
"""Most blocks a file may make: each block, and each use of a subsystem counted as itself
plus everything it holds (every use is a copy; a 20,000-block model is well inside)."""

MAX_CONNECTIONS = 100_000
"""Most connection lines in one file (the model and its subsystem definitions together)."""

MAX_SUBSYSTEM_DEPTH = 100
"""Deepest nesting of subsystems inside subsystems (each use copies what it holds, so the
work of reading grows with the square of the depth)."""

MAX_OUTPUT_ROWS = 1_000_000
"""Most result rows a simulation may ask for: (stop_time - start_time) / output_interval, or
per fixed_step on the fixed-step solver without an output_interval."""

MAX_UNIT_LENGTH = 200
"""Longest unit text, in characters (``kg*m^2/s`` has 8)."""

MAX_POWER = 100
"""Largest integer exponent written in a unit (``m^2``, ``s**-1``); a power of a power is
not allowed."""

# ---- messages -------------------------------------------------------------------------------
MAX_QUOTE = 80
MAX_LISTED = 10  # names listed in one message; the rest are counted
"""Longest quoted value in an error message; longer ones are shortened (see ``shorten``)."""


class LimitError(ModelError):
    """A model file or setting beyond one of the documented limits."""


def count(number):
    """``9387420489`` -> ``'9 387 420 489'`` (thin groups of three, for big counts)."""
    return f"{number:,}".replace(",", " ")


def listed(names, most=MAX_LISTED, last=", "):
    """Names joined for a message, at most ``most`` of them: "A.I, B.I, … and 19 990 more"
    beyond that.  ``last`` joins the last two of a complete list ("A.I and B.I")."""
    names = list(names)
    if len(names) > most:
        return ", ".join(names[:most]) + f", … and {count(len(names) - most)} more"
    if len(names) <= 1:
        return "".join(names)
    return ", ".join(names[:-1]) + last + names[-1]


def shorten(value, limit=MAX_QUOTE):
    """The ``repr`` of ``value`` for a message, never longer than about ``limit`` characters.

    A long list or mapping is shown by its size (``[…9 387 420 489 elements]``), a long text by
    its start and length.  Nested containers are not walked, so even a value that YAML aliases
    expand to billions of elements costs nothing to describe.
    """
    if isinstance(value, (list, tuple)):
        size = len(value)
        if size == 0:
            return "[]"
        if size <= 8 and all(isinstance(v, (int, float, bool)) or v is None for v in value):
            text = repr(list(value))
            if len(text) <= limit:
                return text
        return f"[…{count(size)} element{'s' if size != 1 else ''}]"
    if isinstance(value, dict):
        if not value:
            return "{}"
        if len(value) <= 4 and all(isinstance(v, (int, float, bool, str)) or v is None
                                   for v in value.values()):
            text = repr(value)
            if len(text) <= limit:
                return text
        return f"{{…{count(len(value))} key{'s' if len(value) != 1 else ''}}}"
    if isinstance(value, str):
        if len(value) <= limit:
            return repr(value)
        return f"{value[:limit // 2]!r}…({count(len(value))} characters)"
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 200:
        return f"(an integer of about {count(int(value.bit_length() * 0.30103))} digits)"
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "…"


def check_count(what, found, limit, subject):
    """Raise a LimitError when ``found`` (a count of ``what``) is above ``limit``.

    ``subject`` starts the message: ``"model.yaml: the file holds"`` gives "model.yaml: the
    file holds 20 000 000 bytes, more than the limit of 16 777 216"."""
    if found > limit:
        raise LimitError(f"{subject} {count(found)} {what}, more than the limit of "
                         f"{count(limit)}")
