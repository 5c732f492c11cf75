"""Bundled example models: the reference cases as model files.

    drivetrain examples --list
    drivetrain examples Oscillator --out oscillator.csv
    python -m drivetrain.examples.oscillator

Each example is a YAML file next to this module; ``path(name)`` gives its location (copy it to
start a model of your own).  An example whose blocks the library does not have yet is listed as
not available, and ``missing_blocks(name)`` names what it needs.
"""

import difflib
import pathlib
import re

HERE = pathlib.Path(__file__).resolve().parent
# a dotted name in a header: ``mesh2.R.w``, ``clutch.mode``, a pattern ``sync.*``
_DOTTED = re.compile(r"(?<![\w.])([A-Za-z_][A-Za-z0-9_*]*(?:\.[A-Za-z_*][A-Za-z0-9_*]*)+)")
_NOT_VARIABLES = {"e.g", "i.e"}
_FILE_SUFFIXES = (".csv", ".yaml", ".json")

DESCRIPTIONS = {
    "Oscillator": "two translational masses on springs driven at resonance by sine forces, "
                  "the second one damped",
    "First": "sine torque on a motor inertia, ideal gear (ratio 10), spring to a load inertia, "
             "damper to the housing",
    "CoupledClutches": "four inertias coupled by three friction clutches that engage at 0, 0.4 "
                       "and 0.9 s and lock and unlock",
}

# what to look at in the reference cases (their files are kept identical to the published ones)
LOOK_AT = {
    "Oscillator": ("mass1.x", "mass2.x"),      # growing at resonance / bounded by the damper
    "First": ("inertia1.w", "inertia2.w", "inertia3.w", "spring.phi"),
    "CoupledClutches": ("J1.w", "J2.w", "J3.w", "J4.w", "clutch1.mode", "clutch2.mode",
                        "clutch3.mode"),
}


def names():
    """Example names, in the order of the descriptions, then any other bundled file."""
    found = sorted(p.stem for p in HERE.glob("*.yaml"))
    return [n for n in DESCRIPTIONS if n in found] + [n for n in found if n not in DESCRIPTIONS]


def resolve(name):
    """The example's exact name (case-insensitive match); LookupError with close names."""
    known = names()
    if name in known:
        return name
    lowered = {n.lower(): n for n in known}
    if name.lower() in lowered:
        return lowered[name.lower()]
    close = difflib.get_close_matches(name, known, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise LookupError(f"unknown example {name!r}{hint}; examples: {', '.join(known)}")


def path(name):
    """Path of the example's model file."""
    return HERE / f"{resolve(name)}.yaml"


def description(name):
    """One line about the example (its first comment line when it has no description here)."""
    name = resolve(name)
    if name in DESCRIPTIONS:
        return DESCRIPTIONS[name]
    for line in path(name).read_text(encoding="utf-8").splitlines():
        if line.startswith("#"):
            return line.lstrip("# ").strip()
    return ""


def block_types(name):
    """The library block types the example uses (subsystem names left out)."""
    from ..modelfile import read_document

    data = read_document(path(name))
    subsystems = data.get("subsystems") or {}
    sections = [data.get("blocks") or {}] + [s.get("blocks") or {} for s in subsystems.values()
                                             if isinstance(s, dict)]
    types = set()
    for blocks in sections:
        for block in blocks.values():
            if isinstance(block, dict) and isinstance(block.get("type"), str):
                types.add(block["type"])
    return types - set(subsystems)


def missing_blocks(name):
    """Block types the example needs that the library does not have (yet), sorted."""
    from ..library import catalog

    return sorted(block_types(name) - set(catalog.entries()))


def header(name):
    """The example's leading comment block as text (without the ``#``), one line per line."""
    lines = []
    for line in path(name).read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        lines.append(line[1:].strip())
    return "\n".join(lines)


def named_variables(text):
    """The variable names and patterns (``sync.*``) a text names, each once, in the order it
    names them; file names and abbreviations (``First.csv``, ``e.g.``) are not variables."""
    return list(dict.fromkeys(token for token in _DOTTED.findall(text)
                              if token not in _NOT_VARIABLES
                              and not token.endswith(_FILE_SUFFIXES)))


def header_variables(name):
    """The variables (and patterns) the example's header says to look at (for the reference
    cases, whose files are the published ones, the variables of LOOK_AT)."""
    return named_variables(header(name)) + list(LOOK_AT.get(resolve(name), ()))


def matching(pattern, names):
    """The names a header's pattern stands for, in their order: ``*`` matches within one part
    of a dotted name (``detent_*.f``), a last part ``*`` any rest (``sync.*``); a name without
    ``*`` matches itself."""
    parts = pattern.split(".")
    expression = r"\.".join(".+" if part == "*" and index == len(parts) - 1
                             else re.escape(part).replace(r"\*", "[^.]*")
                             for index, part in enumerate(parts))
    compiled = re.compile(expression + r"\Z")
    return [name for name in names if compiled.match(name)]
