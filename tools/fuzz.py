"""Fuzz the drivetrain command line with mutated model files and classify what happens.

    python tools/fuzz.py [--check 10000] [--run 1000] [--seed 1] [--workers 2]
                         [--timeout 20] [--keep FOLDER]

Each case is one of the bundled examples (``src/drivetrain/examples/*.yaml``), mutated: values
replaced by huge, negative, NaN or infinite numbers, odd texts and units, lists and mappings;
keys renamed; blocks and connections deleted or duplicated; values nested deeply; YAML aliases
and alias bombs inserted; the text truncated or sprinkled with random bytes.  The cases go to
``drivetrain check`` and ``drivetrain run --out FILE`` (a random result format), each run by a
worker process with a watchdog: a case that takes longer than ``--timeout`` seconds is a hang
(the worker is killed and replaced), a worker that dies is a crash.  Classes:

    clean errors     exit status 1 or 2 with a message and no traceback
    accepted         exit status 0
    internal errors  "internal error:" or a traceback printed, or another exit status
    hangs, crashes   as above
    leftover files   temporary files (``*.tmp*``) left beside the result file
    long messages    a message line longer than 1,000 characters

Cases that are not clean errors or accepted, or that leave files or print long lines, are kept
(with what they printed) in ``--keep``.
The same seed gives the same cases.  Set DRIVETRAIN_JIT=0 to skip numba compilation.
"""

import argparse
import collections
import contextlib
import io
import json
import math
import os
import pathlib
import random
import select
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "src" / "drivetrain" / "examples"
FORMATS = ("csv", "parquet", "mat")
CLASSES = ("clean errors", "accepted", "internal errors", "hangs", "crashes")
LONG_LINE = 1000
MEMORY_LIMIT = 3 * 1024 ** 3  # bytes of address space a worker may use

# ---- mutations ------------------------------------------------------------------------------
TEXTS = ["", " ", "nan", "inf", "-inf rpm", "-5 kg", "1e999 m", "2 kg*m^2*9**9**9",
         "3 furlong/fortnight", "5 s", "10 rpm", "1 m", "1 kg*m^2", "0.5 N*m*s/rad", "1e-3",
         "!!python/object/apply:os.system ['echo hacked']", "${HOME}", "../../etc/passwd",
         "sqrt(-1)", "u1/0", "1 m^(2)", "(m/s)**2", "1_000 N", "ümlaut ✓", "a" * 300,
         "x.y", "J1.I", "in_same_direction_as_input_shaft", "variable", "fixed", "all"]
NUMBERS = [0, -1, 1, 2, -1e308, 1e308, 5e-324, 1e-300, 10 ** 400, -(10 ** 30), 0.1,
           math.nan, math.inf, -math.inf, -0.0, 1e6, 123456789]


def hostile_value(rng):
    """A value a model file should never crash on."""
    kind = rng.randrange(8)
    if kind == 0:
        return rng.choice(NUMBERS)
    if kind == 1:
        return rng.choice(TEXTS)
    if kind == 2:
        return rng.choice([None, True, False, [], {}, [1, 2, 3], [[[]]], {"value": 1},
                           {"value": 1, "unit": "m"}, {"value": "x", "unit": 3},
                           {"type": "Inertia"}])
    if kind == 3:
        return "".join(rng.choice("0123456789e.-+ kgmsN*^/()") for _ in range(
            rng.choice([5, 50, 5000, 20000])))
    if kind == 4:
        return [rng.choice(NUMBERS) for _ in range(rng.choice([0, 1, 3, 1000]))]
    if kind == 5:
        return f"{rng.uniform(-1e3, 1e3):.4g} {rng.choice(['m', 'rad/s', 'N*m', 's', 'kg'])}"
    if kind == 6:
        return rng.uniform(-1e6, 1e6)
    return rng.randrange(-10, 10 ** 6)


def places(data):
    """Every (container, key) in the data, walked without recursion."""
    found, pending = [], [data]
    while pending:
        node = pending.pop()
        items = node.items() if isinstance(node, dict) else enumerate(node)
        for key, value in list(items):
            found.append((node, key))
            if isinstance(value, (dict, list)):
                pending.append(value)
    return found


def mutate_data(rng, data):
    """Change the parsed model in one of several ways (in place); returns a name for it."""
    spots = places(data)
    blocks = data.get("blocks") if isinstance(data.get("blocks"), dict) else {}
    connections = data.get("connections") if isinstance(data.get("connections"), list) else []
    kind = rng.choice(["value", "value", "value", "key", "delete", "duplicate_block",
                       "delete_connection", "duplicate_connection", "nest", "simulation",
                       "wrong_port", "subsystem"])
    if kind == "value" and spots:
        container, key = rng.choice(spots)
        container[key] = hostile_value(rng)
    elif kind == "key" and spots:
        container, key = rng.choice([s for s in spots if isinstance(s[0], dict)] or spots)
        if isinstance(container, dict):
            new = rng.choice([key + "x", key[:-1] if isinstance(key, str) else "k", "", "type",
                              "a" * 200, "1abc", "x.y", "<<"])
            container[new] = container.pop(key)
    elif kind == "delete" and spots:
        container, key = rng.choice(spots)
        del container[key]
    elif kind == "duplicate_block" and blocks:
        name = rng.choice(list(blocks))
        blocks[name + "_copy"] = json.loads(json.dumps(blocks[name], default=str))
    elif kind == "delete_connection" and connections:
        del connections[rng.randrange(len(connections))]
    elif kind == "duplicate_connection" and connections:
        connections.append(list(rng.choice(connections)))
    elif kind == "nest" and spots:
        container, key = rng.choice(spots)
        value = container[key]
        for _ in range(rng.choice([2, 10, 70, 500])):
            value = [value]
        container[key] = value
    elif kind == "simulation":
        settings = data.setdefault("simulation", {})
        if isinstance(settings, dict):
            key = rng.choice(["stop_time", "output_interval", "fixed_step", "max_step",
                              "start_time", "relative_tolerance", "absolute_tolerance",
                              "solver", "local_solver", "nonlinear_iterations"])
            settings[key] = rng.choice([hostile_value(rng), 1e-300, 1e300, -1, 0, "1 ms",
                                        "10 min", "fixed", 1e-7, 1e4])
    elif kind == "wrong_port" and connections:
        line = rng.choice(connections)
        if isinstance(line, list) and line:
            line[rng.randrange(len(line))] = rng.choice(["a.B", "nope.R", "x", "", "J.I.w",
                                                         rng.choice(TEXTS)])
    elif kind == "subsystem" and blocks:
        name = rng.choice(list(blocks))
        data.setdefault("subsystems", {})
        if isinstance(data["subsystems"], dict):
            data["subsystems"]["Wrap"] = {"blocks": {"inner": blocks[name]},
                                          "ports": {"A": "inner.I"}}
            blocks[name] = {"type": rng.choice(["Wrap", "Wrap", "Missing"])}
    return kind


def alias_bomb(rng):
    levels = rng.choice([3, 6, 9])
    lines = ["bomb0: &b0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    lines += [f"bomb{k}: &b{k} [" + ", ".join([f"*b{k - 1}"] * 9) + "]" for k in range(1, levels)]
    return "\n".join(lines) + "\n", f"*b{levels - 1}"


def mutate_text(rng, text):
    """Change the YAML text itself; returns (text, name of the change)."""
    kind = rng.choice(["truncate", "bytes", "alias_bomb", "alias", "tag", "duplicate_key",
                       "tabs"])
    if kind == "truncate":
        return text[:rng.randrange(len(text) + 1)], kind
    if kind == "bytes":
        chars = list(text)
        for _ in range(rng.choice([1, 3, 20])):
            chars.insert(rng.randrange(len(chars) + 1), chr(rng.randrange(0, 0x2FFF)))
        return "".join(chars), kind
    if kind == "alias_bomb":
        anchors, bomb = alias_bomb(rng)
        lines = text.splitlines()
        spots = [i for i, line in enumerate(lines) if ": " in line and not line.endswith(":")]
        if spots:
            i = rng.choice(spots)
            lines[i] = lines[i].split(": ", 1)[0] + ": " + bomb
        return anchors + "\n".join(lines) + "\n", kind
    if kind == "alias":
        return "anchor: &a {type: Inertia, inertia: 1}\n" + text.replace(
            "{type: Inertia", "{<<: *a, type: Inertia", 1), kind
    if kind == "tag":
        return text.replace("type: ", rng.choice(["type: !!python/name:os.system ",
                                                  "type: !!binary ", "type: !custom "]), 1), kind
    if kind == "duplicate_key":
        return text.replace("blocks:\n", "blocks:\nblocks:\n", 1), kind
    return text.replace("  ", "\t", 1), kind


def make_case(seed, index, examples):
    """(file text, suffix, description) of case ``index`` (the same for the same seed)."""
    import yaml

    rng = random.Random(seed * 1_000_003 + index)
    name = rng.choice(sorted(examples))
    text = examples[name]
    changes = []
    if rng.random() < 0.8:
        data = yaml.safe_load(text)
        for _ in range(rng.choice([1, 1, 2, 3])):
            changes.append(mutate_data(rng, data))
        as_json = rng.random() < 0.1
        suffix = ".json" if as_json else ".yaml"
        try:
            text = json.dumps(data, default=str) if as_json else yaml.safe_dump(
                data, sort_keys=False, allow_unicode=True, width=1000)
        except RecursionError:  # both dumpers recurse; JSON text is YAML too
            text = flow_text(data)
    else:
        suffix = ".yaml"
    if rng.random() < 0.3:
        text, change = mutate_text(rng, text)
        changes.append(change)
    return text, suffix, f"{name}: {', '.join(changes) or 'unchanged'}"


class _Token(str):
    """Text that ``flow_text`` writes as it is."""


def flow_text(data):
    """The JSON text of ``data`` (which is also YAML), written without recursion."""
    out, pending = [], [data]
    while pending:
        item = pending.pop()
        if isinstance(item, _Token):
            out.append(item)
        elif isinstance(item, (dict, list)):
            pairs = item.items() if isinstance(item, dict) else ((None, v) for v in item)
            parts = []
            for number, (key, value) in enumerate(pairs):
                parts.append(_Token("," * (number > 0) + (
                    json.dumps(str(key)) + ":" if key is not None else "")))
                parts.append(value)
            brackets = "{}" if isinstance(item, dict) else "[]"
            pending.extend(reversed([_Token(brackets[0])] + parts + [_Token(brackets[1])]))
        else:
            out.append(json.dumps(item, default=str))
    return "".join(out)


# examples whose own run takes longer than a hang's time (the FTP-75 drive cycle: 1,874 s of
# driving) are mutated for check only
LONG_RUNNING = {"vehicle_ftp75"}


def load_examples(names=None, command="check"):
    return {path.stem: path.read_text() for path in sorted(EXAMPLES.glob("*.yaml"))
            if (names is None or path.stem in names)
            and not (command == "run" and path.stem in LONG_RUNNING)}


# ---- the worker: runs cases in one process ----------------------------------------------------
def worker():
    """Read JSON requests on stdin, run ``drivetrain ARGS`` in this process, answer on the
    original stdout (fd 1 itself is pointed at /dev/null, so that C libraries printing there
    do not garble the answers)."""
    import resource

    with contextlib.suppress(ValueError, OSError):
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
    answers = os.fdopen(os.dup(1), "w")
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    from drivetrain import cli

    for line in sys.stdin:
        args = json.loads(line)
        out, err = io.StringIO(), io.StringIO()
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                status = cli.main(args)
        except SystemExit as stop:
            status = stop.code if isinstance(stop.code, int) else 1
        except BaseException as problem:  # noqa: BLE001 - an escape is exactly what we look for
            status = "escaped"
            err.write(f"Traceback (escaped cli.main): {type(problem).__name__}: {problem}\n")
        answers.write(json.dumps({"status": status, "out": out.getvalue()[-4000:],
                                  "err": err.getvalue()[-4000:]}) + "\n")
        answers.flush()


class Worker:
    """A worker process; ``send`` a case, then ``receive`` its answer."""

    def __init__(self):
        # one BLAS thread per worker: several workers with a thread per core each thrash, and
        # a dense solve then takes a hundred times longer (a model's run beyond the watchdog)
        env = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
               **os.environ}
        self.process = subprocess.Popen(
            [sys.executable, __file__, "--worker"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL, text=True, env=env)

    def send(self, args):
        self.process.stdin.write(json.dumps(args) + "\n")
        self.process.stdin.flush()

    def receive(self):
        """('answer', dict) or ('crash', exit status) once the worker has written a line."""
        line = self.process.stdout.readline()
        if not line:
            return "crash", self.process.wait()
        return "answer", json.loads(line)

    def stop(self):
        self.process.kill()
        self.process.wait()


def classify(answer):
    status, err = answer["status"], answer["err"]
    if "internal error" in err or "Traceback" in err or "Traceback" in answer["out"]:
        return "internal errors"
    if status == 0:
        return "accepted"
    if status in (1, 2) and err.strip():
        return "clean errors"
    return "internal errors"


def fuzz(command, count, seed, workers, timeout, keep, examples, report_every=0):
    """Run ``count`` cases through ``command`` on ``workers`` processes, each case watched for
    ``timeout`` seconds; returns the Counter of classes."""
    counts = collections.Counter({name: 0 for name in CLASSES + ("leftover files",
                                                                  "long messages")})
    pool = [Worker() for _ in range(workers)]
    base = pathlib.Path(tempfile.mkdtemp(prefix=f"fuzz-{command}-"))
    started = time.monotonic()
    pending, busy = list(range(count)), {}  # busy: slot -> (case, deadline)
    try:
        while pending or busy:
            for slot, member in enumerate(pool):
                if slot not in busy and pending:
                    case = prepare(command, seed, pending.pop(0), examples, base)
                    member.send(case["args"])
                    busy[slot] = (case, time.monotonic() + timeout)
            wait = max(0.0, min(deadline for _, deadline in busy.values()) - time.monotonic())
            ready, _, _ = select.select([pool[slot].process.stdout for slot in busy], [], [],
                                        wait)
            for slot in list(busy):
                case, deadline = busy[slot]
                if pool[slot].process.stdout in ready:
                    kind, answer = pool[slot].receive()
                elif time.monotonic() >= deadline:
                    pool[slot].stop()
                    kind, answer = "hang", None
                else:
                    continue
                del busy[slot]
                if kind != "answer":
                    pool[slot] = Worker()
                record(counts, case, kind, answer, keep)
                done = sum(counts[c] for c in CLASSES)
                if report_every and done % report_every == 0:
                    print(f"  {command}: {done}/{count} cases, {time.monotonic() - started:.0f} s,"
                          f" {dict(counts)}", file=sys.stderr, flush=True)
    finally:
        for member in pool:
            member.stop()
        shutil.rmtree(base, ignore_errors=True)
    counts["seconds"] = round(time.monotonic() - started)
    return counts


def prepare(command, seed, index, examples, base):
    """Write case ``index`` to its own folder; returns what ``record`` needs."""
    text, suffix, description = make_case(seed, index, examples)
    folder = base / f"case{index}"
    folder.mkdir()
    model = folder / f"model{suffix}"
    model.write_text(text, encoding="utf-8", errors="surrogatepass")
    args = [command, str(model)]
    if command == "run":
        args += ["--out", str(folder / f"out.{random.Random(index).choice(FORMATS)}")]
    return {"command": command, "seed": seed, "index": index, "folder": folder, "model": model,
            "args": args, "description": description}


def record(counts, case, kind, answer, keep):
    """Count one case's outcome; keep the case when it is a finding; remove its folder."""
    if kind == "answer":
        verdict = classify(answer)
    else:
        verdict = "hangs" if kind == "hang" else "crashes"
        answer = {"status": kind if answer is None else answer, "out": "", "err": ""}
    counts[verdict] += 1
    folder = case["folder"]
    left = [path.name for path in folder.iterdir() if ".tmp" in path.name]
    if left:
        counts["leftover files"] += 1
    long = any(len(line) > LONG_LINE for line in answer["err"].splitlines())
    counts["long messages"] += long
    if verdict not in ("clean errors", "accepted") or left or long:
        target = pathlib.Path(keep) / f"{case['command']}-{case['seed']}-{case['index']}"
        target.mkdir(parents=True, exist_ok=True)
        shutil.copy(case["model"], target / case["model"].name)
        (target / "result.json").write_text(json.dumps(
            {"case": case["description"], "verdict": verdict, "leftover": left, **answer},
            indent=1))
    shutil.rmtree(folder, ignore_errors=True)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", type=int, default=10_000, help="cases through check")
    parser.add_argument("--run", type=int, default=1_000, help="cases through run")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--timeout", type=float, default=20.0, help="seconds before a hang")
    parser.add_argument("--keep", default="fuzz-findings", help="folder for the findings")
    parser.add_argument("--examples", nargs="+", help="only these examples (names)")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        return worker()
    results = {}
    for command, count in (("check", args.check), ("run", args.run)):
        if count:
            results[command] = fuzz(command, count, args.seed, args.workers, args.timeout,
                                    args.keep, load_examples(args.examples, command),
                                    report_every=max(1, count // 20))
    for command, counts in results.items():
        total = sum(counts[c] for c in CLASSES)
        print(f"{command}: {total} cases in {counts['seconds']} s (seed {args.seed})")
        for name in CLASSES + ("leftover files", "long messages"):
            print(f"  {name:<16} {counts[name]}")
    bad = sum(counts[c] for counts in results.values()
              for c in ("internal errors", "hangs", "crashes", "leftover files"))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
