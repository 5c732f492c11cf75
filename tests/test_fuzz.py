"""A seeded, bounded fuzz run: mutated bundled examples through ``check`` and ``run``.

The cases are those of ``tools/fuzz.py`` (the same seed gives the same files); here a few
hundred go through ``check`` and a few dozen through ``run --out``, in this process with a
watchdog.  Every case must end in a clean error or be accepted: no internal error, no traceback,
no hang, no temporary file left behind and no message line of more than 1,000 characters.
"""

import contextlib
import importlib.util
import io
import pathlib
import signal

import pytest

from drivetrain import cli

ROOT = pathlib.Path(__file__).resolve().parents[1]
SEED = 2026
CHECK_CASES, RUN_CASES, CHUNK = 300, 30, 30
WATCHDOG = 20  # seconds


def load_fuzz():
    spec = importlib.util.spec_from_file_location("fuzz_tool", ROOT / "tools" / "fuzz.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


fuzz = load_fuzz()
EXAMPLES = {command: fuzz.load_examples(command=command) for command in ("check", "run")}


class Hang(Exception):
    pass


def run_case(command, index, folder):
    """(class, what the command printed on stderr) of one case."""
    text, suffix, description = fuzz.make_case(SEED, index, EXAMPLES[command])
    model = folder / f"case{index}{suffix}"
    model.write_text(text, encoding="utf-8", errors="surrogatepass")
    args = [command, str(model)]
    if command == "run":
        args += ["--out", str(folder / f"out{index}.{fuzz.FORMATS[index % 3]}")]

    def alarm(signum, frame):
        raise Hang(description)

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(WATCHDOG)
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            status = cli.main(args)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    answer = {"status": status, "out": out.getvalue(), "err": err.getvalue()}
    return fuzz.classify(answer), answer["err"], description


def check_cases(command, indices, folder):
    seen = set()
    for index in indices:
        verdict, err, description = run_case(command, index, folder)
        seen.add(verdict)
        assert verdict in ("clean errors", "accepted"), (description, err)
        assert all(len(line) <= fuzz.LONG_LINE for line in err.splitlines()), description
        assert not [p.name for p in folder.iterdir() if ".tmp" in p.name], description
    return seen


@pytest.mark.parametrize("start", range(0, CHECK_CASES, CHUNK))
def test_fuzzed_files_through_check(tmp_path, start):
    check_cases("check", range(start, start + CHUNK), tmp_path)


@pytest.mark.parametrize("start", range(0, RUN_CASES, CHUNK // 3))
def test_fuzzed_files_through_run(tmp_path, start):
    check_cases("run", range(10_000 + start, 10_000 + start + CHUNK // 3), tmp_path)


def test_the_mutations_are_varied():
    """The cases cover both outcomes and many kinds of change, and repeat with the seed."""
    descriptions = [fuzz.make_case(SEED, i, EXAMPLES["check"])[2] for i in range(200)]
    assert descriptions == [fuzz.make_case(SEED, i, EXAMPLES["check"])[2] for i in range(200)]
    kinds = {part.strip() for d in descriptions for part in d.split(": ", 1)[1].split(",")}
    assert {"value", "key", "delete", "nest", "simulation", "truncate", "alias_bomb",
            "bytes"} <= kinds
    assert len({d.split(":")[0] for d in descriptions}) >= 15
