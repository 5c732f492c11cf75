"""Hostile model files and faults: each answered quickly with a clean error, never a hang, an
internal error or a half-written file.

One test (or a few) per class of failure found by fuzzing the bundled examples: alias bombs,
long strings, power towers in units, deep subsystem nesting, absurd output grids, half-written
result files, cubic cliffs at start-up, noise on success and failed runs whose file does not
say why.
"""

import errno
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import drivetrain as dt
from drivetrain import cli, limits, units
from drivetrain.errors import FAILED, SimulationError
from drivetrain.results import SimulationResult
from drivetrain.solve.initialize import independent_rows

DAMPED = """\
format_version: 2
blocks:
  J: {type: Inertia, inertia: 1, initial_velocity: 1}
  d: {type: RotationalDamper}
  g: {type: MechanicalRotationalReference}
connections: [[J.I, d.R], [d.C, g.W]]
"""

# an Expression that turns NaN at t = 0.5 s (sqrt of a negative number)
TURNS_NAN = """\
format_version: 2
name: turns_nan
blocks:
  e: {type: Expression, expression: "sqrt(0.5 - t)"}
  src: {type: IdealTorqueSource}
  J: {type: Inertia, inertia: 1}
  d: {type: RotationalDamper}
  g: {type: MechanicalRotationalReference}
connections: [[e.out, src.S], [src.R, J.I, d.R], [src.C, d.C, g.W]]
simulation: {stop_time: 1, output_interval: 0.01}
"""


@pytest.fixture(autouse=True, scope="module")
def warm(tmp_path_factory):
    """Imports (YAML, pint, the block library) out of the way of the timings."""
    dt.load(write(tmp_path_factory.mktemp("warm"), DAMPED))
    units.to_si("1 kg*m^2", "kg*m^2", "warm")


def write(tmp_path, text, name="model.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def quick_error(call, error=dt.ModelError, seconds=2.0):
    """The message of the error ``call()`` raises, checked to come within ``seconds``."""
    started = time.perf_counter()
    with pytest.raises(error) as caught:
        call()
    elapsed = time.perf_counter() - started
    assert elapsed < seconds, f"took {elapsed:.2f} s"
    message = str(caught.value)
    assert len(message) < 500, message[:1000]
    return message


def run_cli(*args):
    """``drivetrain ARGS`` in a subprocess: (exit status, stdout, stderr)."""
    done = subprocess.run([sys.executable, "-m", "drivetrain.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=120, env=dict(os.environ))
    assert "Traceback" not in done.stderr and "internal error" not in done.stderr, done.stderr
    return done.returncode, done.stdout, done.stderr


def leftovers(folder):
    return [name for name in os.listdir(folder) if ".tmp" in name]


# ---- 1. YAML alias bombs --------------------------------------------------------------------
def alias_bomb(levels=9):
    """Nine anchors, each a list of nine aliases of the one before: 9**9 elements expanded."""
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for k in range(1, levels):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]")
    return lines, f"*a{levels - 1}"


@pytest.mark.parametrize("place", ["parameter", "stop_time", "expression"])
def test_alias_bomb_is_rejected_at_its_line(tmp_path, place):
    anchors, bomb = alias_bomb()
    body = {
        "parameter": f"blocks:\n  J: {{type: Inertia, inertia: {bomb}}}\n",
        "stop_time": f"blocks:\n  J: {{type: Inertia}}\nsimulation: {{stop_time: {bomb}}}\n",
        "expression": f"blocks:\n  e: {{type: Expression, expression: {bomb}}}\n",
    }[place]
    # the anchors sit under a key the format does not know; the bomb is what matters
    text = "format_version: 2\nx:\n" + "".join(f"  {line}\n" for line in anchors) + body
    path = write(tmp_path, text)
    message = quick_error(lambda: dt.load(path), limits.LimitError)
    assert f"{path}, line 5" in message  # the first alias of a list that holds aliases
    assert "contains aliases" in message


def test_alias_budget(tmp_path):
    """Aliases of an alias-free mapping are fine, up to the budget of repeated values."""
    size = 1000
    nodes = 1 + 2 * size  # the mapping, its keys and its values
    uses = limits.MAX_ALIAS_EXPANSION // nodes + 1  # the use that goes over the budget
    text = "format_version: 2\nbig: &big {" + ", ".join(f"k{i}: {i}" for i in range(size)) + "}\n"
    text += "copies:\n" + "  - *big\n" * (uses + 5)
    message = quick_error(lambda: dt.load(write(tmp_path, text)), limits.LimitError)
    assert f"line {3 + uses}," in message and "more than the limit" in message
    small = text.replace("copies:\n" + "  - *big\n" * (uses + 5), "copies: [*big, *big]\n")
    message = quick_error(lambda: dt.load(write(tmp_path, small)))  # read, then rejected
    assert "unknown key 'big'" in message


def test_recursive_alias(tmp_path):
    text = "format_version: 2\nblocks: &x\n  J: {type: Inertia}\n  K: *x\n"
    message = quick_error(lambda: dt.load(write(tmp_path, text)), limits.LimitError)
    assert "line 4" in message and "part of" in message


def test_huge_values_are_quoted_short():
    bomb = [[0] * 9] * 10 ** 6
    assert limits.shorten(bomb) == "[…1 000 000 elements]"
    assert limits.shorten("x" * 100_000).endswith("…(100 000 characters)")
    with pytest.raises(dt.ParameterError) as caught:
        units.to_si(bomb, "kg*m^2", "Inertia block 'J', parameter 'inertia'")
    assert "[…1 000 000 elements]" in str(caught.value) and len(str(caught.value)) < 200


# ---- 2. long strings ------------------------------------------------------------------------
def test_long_value_is_rejected_quickly(tmp_path):
    text = f"format_version: 2\nblocks:\n  J: {{type: Inertia, inertia: '{'1' * 100_000} kg'}}\n"
    message = quick_error(lambda: dt.load(write(tmp_path, text)), limits.LimitError)
    assert "line 3" in message and "100 003 characters" in message


def test_number_and_unit_split_is_linear():
    started = time.perf_counter()
    for text in ("1" * 100_000 + " mm", "x" * 100_000, "1e" * 50_000):
        with pytest.raises(dt.ParameterError):
            units.to_si(text, "m", "w")
    assert time.perf_counter() - started < 0.5
    assert units.to_si("150 mm", "m", "w") == pytest.approx(0.15)
    assert units.to_si("-1.5e3 rpm", "rad/s", "w") == pytest.approx(-1500 * 2 * np.pi / 60)
    assert units.to_si("1_000 N*m", "N*m", "w") == 1000.0
    assert units.to_si(".5 s", "s", "w") == 0.5


# ---- 3. power towers in units ---------------------------------------------------------------
@pytest.mark.parametrize("unit", ["kg*m^2*9**9**9", "kg*m^2*(9**9)**9", "kg*m^2*9^1000",
                                  "kg*m^2*9**(9**9)"])
def test_power_tower_in_a_unit(tmp_path, unit):
    text = f"format_version: 2\nblocks:\n  J: {{type: Inertia, inertia: '2 {unit}'}}\n"
    message = quick_error(lambda: dt.load(write(tmp_path, text)), dt.ParameterError)
    assert "'J'" in message and "'inertia'" in message and "power" in message


def test_ordinary_powers_still_work():
    assert units.to_si("2 kg*m^2", "kg*m^2", "w") == 2.0
    assert units.to_si("3 g*cm**2", "kg*m^2", "w") == pytest.approx(3e-7)
    assert units.to_si("1 N*m*s^-1", "W", "w") == 1.0


# ---- 4. deep nesting ------------------------------------------------------------------------
def nested(depth):
    lines = ["format_version: 2", "subsystems:",
             "  S0:", "    blocks: {J: {type: Inertia, inertia: 1}}", "    ports: {A: J.I}"]
    for k in range(1, depth):
        lines += [f"  S{k}:", f"    blocks: {{s: {{type: S{k - 1}}}, J: {{type: Inertia}}}}",
                  "    connections: [[s.A, J.I]]", "    ports: {A: J.I}"]
    lines += ["blocks:", f"  top: {{type: S{depth - 1}}}", "  d: {type: RotationalDamper}",
              "  g: {type: MechanicalRotationalReference}",
              "connections: [[top.A, d.R], [d.C, g.W]]"]
    return "\n".join(lines) + "\n"


def test_subsystems_nested_100_deep_work(tmp_path):
    started = time.perf_counter()
    model = dt.load(write(tmp_path, nested(limits.MAX_SUBSYSTEM_DEPTH)))
    flat = model.flatten()
    assert time.perf_counter() - started < 5.0
    assert len(flat.leaves) == limits.MAX_SUBSYSTEM_DEPTH + 2
    deepest = "top." + "s." * (limits.MAX_SUBSYSTEM_DEPTH - 1) + "J"
    assert deepest in flat.leaves
    model.set(deepest + ".inertia", 3.0)  # the copies are the model's own
    assert flat.leaves[deepest] is model.block_at(deepest)


def test_subsystems_nested_1000_deep_get_a_limit_error(tmp_path):
    message = quick_error(lambda: dt.load(write(tmp_path, nested(1000))), limits.LimitError, 4)
    assert f"more than {limits.MAX_SUBSYSTEM_DEPTH} deep" in message


def test_nested_lists_get_a_limit_error(tmp_path):
    text = "format_version: 2\nblocks:\n  J: {type: Inertia, inertia: " + "[" * 1000 + \
        "]" * 1000 + "}\n"
    message = quick_error(lambda: dt.load(write(tmp_path, text)), limits.LimitError)
    assert "line 3" in message and "nests too deeply" in message
    json_text = '{"format_version": 2, "blocks": ' + "[" * 500 + "]" * 500 + "}"
    message = quick_error(lambda: dt.load(write(tmp_path, json_text, "m.json")))
    assert "nests too deeply" in message


def test_subsystem_uses_that_multiply_get_a_limit_error(tmp_path):
    """Each subsystem uses the one before twice: 2**40 blocks if nothing stopped it.  Reading
    stops after about 50,000 copies (about 1.5 s on an idle machine)."""
    lines = ["format_version: 2", "subsystems:", "  S0: {blocks: {J: {type: Inertia}}}"]
    lines += [f"  S{k}: {{blocks: {{a: {{type: S{k - 1}}}, b: {{type: S{k - 1}}}}}}}"
              for k in range(1, 40)]
    lines += ["blocks: {top: {type: S39}}"]
    message = quick_error(lambda: dt.load(write(tmp_path, "\n".join(lines) + "\n")),
                          limits.LimitError, 10)
    assert "50 000 blocks" in message


# ---- 5. an absurd output grid ---------------------------------------------------------------
@pytest.mark.parametrize("settings", ["{stop_time: 1, output_interval: 1e-300}",
                                      "{stop_time: 1e300, output_interval: 1}",
                                      "{stop_time: 1, solver: fixed, fixed_step: 1e-12}"])
def test_absurd_output_grid(tmp_path, settings):
    path = write(tmp_path, DAMPED + f"simulation: {settings}\n")
    message = quick_error(lambda: dt.load(path), limits.LimitError)
    assert "result rows" in message and "1 000 000" in message
    for command in ("check", "run"):
        code, out, err = run_cli(command, path)
        assert code == 1 and "result rows" in err and out == ""


def test_absurd_grid_from_the_command_line(tmp_path):
    path = write(tmp_path, DAMPED + "simulation: {stop_time: 1, output_interval: 1e-6}\n")
    code, _, err = run_cli("run", path, "--stop-time", "1e9")
    assert code == 1 and "result rows" in err


# ---- 7. half-written files ------------------------------------------------------------------
def small_result(rows=10):
    time_ = np.linspace(0.0, 1.0, rows)
    return SimulationResult(time_, ["J.w"], ["rad/s"], time_[:, None] * 2.0, [], {})


@pytest.mark.parametrize("writer", ["to_csv", "to_parquet", "to_mat"])
def test_full_disk_leaves_nothing(tmp_path, monkeypatch, writer):
    import pyarrow.parquet
    import scipy.io

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(np, "savetxt", full)
    monkeypatch.setattr(pyarrow.parquet, "write_table", full)
    monkeypatch.setattr(scipy.io, "savemat", full)
    target = tmp_path / f"out.{writer[3:]}"
    with pytest.raises(OSError):
        getattr(small_result(), writer)(target)
    assert os.listdir(tmp_path) == []


def test_out_naming_a_directory(tmp_path):
    path = write(tmp_path, DAMPED + "simulation: {stop_time: 0.1}\n")
    folder = tmp_path / "results"
    folder.mkdir()
    code, _, err = run_cli("run", path, "--out", folder)
    assert code == 2 and "is a directory" in err and err.count("\n") == 1
    assert os.listdir(folder) == [] and leftovers(tmp_path) == []
    with pytest.raises(IsADirectoryError):
        small_result().to_csv(folder)


WRITE_FOREVER = """\
import sys
import numpy as np
from drivetrain import cli
from drivetrain.results import SimulationResult

rows = 3_000_000
result = SimulationResult(np.arange(rows, dtype=float), ["a", "b", "c"], ["1", "1", "1"],
                          np.random.default_rng(0).random((rows, 3)), [], {{}})
with cli._signals_and_warnings():
    try:
        getattr(result, sys.argv[2])(sys.argv[1])
    except KeyboardInterrupt as stop:
        sys.exit(143 if isinstance(stop, cli.Terminated) else 130)
"""


@pytest.mark.parametrize("sig,status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
@pytest.mark.parametrize("writer", ["to_csv", "to_mat"])
def test_signal_while_writing_leaves_nothing(tmp_path, sig, status, writer):
    script = write(tmp_path, WRITE_FOREVER.format(), "write.py")
    target = tmp_path / f"big.{writer[3:]}"
    process = subprocess.Popen([sys.executable, script, target, writer], env=dict(os.environ))
    temporary = f"{target}.tmp{process.pid}"
    deadline = time.monotonic() + 60
    while not os.path.exists(temporary) and process.poll() is None \
            and time.monotonic() < deadline:
        time.sleep(0.01)
    assert os.path.exists(temporary), "the writer never started"
    process.send_signal(sig)
    assert process.wait(timeout=60) == status
    assert sorted(os.listdir(tmp_path)) == ["write.py"]


def test_cli_sigterm_message_and_status(tmp_path):
    path = write(tmp_path, DAMPED + "simulation: {stop_time: 1e5, solver: fixed, "
                                    "fixed_step: 1e-1}\n")
    script = write(tmp_path, textwrap.dedent("""\
        import os, signal, sys, threading
        from drivetrain import cli
        threading.Timer(2.0, lambda: os.kill(os.getpid(), signal.SIGTERM)).start()
        sys.exit(cli.main(["run", sys.argv[1], "--out", sys.argv[2]]))
        """), "run.py")
    done = subprocess.run([sys.executable, script, path, tmp_path / "out.csv"],
                          capture_output=True, text=True, timeout=120, env=dict(os.environ))
    assert done.returncode == 143, done.stderr
    assert done.stderr.strip().endswith("drivetrain: terminated")
    assert leftovers(tmp_path) == []


# ---- 8. cliffs ------------------------------------------------------------------------------
def free_inertias(count):
    lines = ["format_version: 2", "blocks:", "  g: {type: MechanicalRotationalReference}",
             "  d: {type: RotationalDamper}",
             "  A: {type: Inertia, inertia: 1, initial_velocity: 1}",
             "  B: {type: Inertia, inertia: 1, initial_velocity: 1}"]
    lines += [f"  X{k}: {{type: Inertia, inertia: 1, initial_velocity: {k % 7}}}"
              for k in range(count)]
    lines += ["connections: [[A.I, B.I, d.R], [d.C, g.W]]", "simulation: {stop_time: 0.01}"]
    return "\n".join(lines) + "\n"


def test_2000_free_inertias_start_quickly(tmp_path):
    """A and B share a node and both require 1 rad/s: one requirement is implied by the
    other, so the required values are sorted into kept and implied ones (the diagnosis)."""
    from drivetrain.results import Recorder
    from drivetrain.solve.runtime import Runtime

    model = dt.load(write(tmp_path, free_inertias(2000)))
    compiled, flat = model.compile(), model.flatten()
    compiled.load()  # the machine code: what is timed here is the start
    started = time.perf_counter()
    runtime = Runtime(compiled, flat)
    y, _ = runtime.initialize(Recorder(runtime))
    assert time.perf_counter() - started < 5.0
    index = {name: i for i, (name, _, _) in enumerate(compiled.observables)}
    rows = runtime.observe_rows([0.0], [y], [runtime.yp], [runtime.m])[0]
    assert rows[index["A.w"]] == pytest.approx(1.0) and rows[index["B.w"]] == pytest.approx(1.0)
    assert rows[index["X1999.w"]] == pytest.approx(1999 % 7)


def greedy_rank_truth(base, candidates):
    """The independent candidates by one dense matrix_rank per row (the slow, plain way)."""
    rows, kept = [base], []
    for row in candidates:
        trial = np.vstack(rows + [row[None, :]])
        independent = np.linalg.matrix_rank(trial) == trial.shape[0]
        kept.append(independent)
        if independent:
            rows.append(row[None, :])
    return np.array(kept)


@pytest.mark.parametrize("seed", range(20))
def test_independent_rows_agree_with_matrix_rank(seed):
    import scipy.sparse as sp

    rng = np.random.default_rng(seed)
    columns = int(rng.integers(4, 30))
    base = sp.random(int(rng.integers(0, columns // 2 + 1)), columns, density=0.15,
                     random_state=seed, format="csr")
    base = base[np.flatnonzero(np.diff(base.indptr))]  # rows that hold something
    dense = base.toarray()
    if dense.shape[0] and np.linalg.matrix_rank(dense) < dense.shape[0]:
        assert independent_rows(base, sp.csr_matrix((0, columns))) is None
        return
    picks = []
    for _ in range(int(rng.integers(1, 12))):
        kind = rng.integers(3)
        if kind == 0:  # a single unknown, as a required initial value is
            row = np.zeros(columns)
            row[rng.integers(columns)] = 1.0
        elif kind == 1 and (dense.shape[0] or picks):  # a combination of rows before it
            pool = np.vstack([dense] + [p[None, :] for p in picks])
            row = rng.normal(size=pool.shape[0]) @ pool
        else:
            row = sp.random(1, columns, density=0.2, random_state=rng).toarray()[0]
        picks.append(row)
    candidates = np.array(picks)
    expected = greedy_rank_truth(dense.reshape(-1, columns), candidates)
    found = independent_rows(base, sp.csr_matrix(candidates))
    assert found is not None and found.tolist() == expected.tolist()


def test_a_singular_base_is_reported():
    import scipy.sparse as sp

    base = sp.csr_matrix(np.array([[1.0, -1.0, 0.0], [2.0, -2.0, 0.0]]))
    assert independent_rows(base, sp.csr_matrix((0, 3))) is None


def test_20000_blocks_read_in_linear_time(tmp_path):
    """Reading a model file grows with its size, not faster (YAML events from libyaml, unit
    factors computed once per unit text)."""
    def chain(count):
        lines = ["format_version: 2", "blocks:", "  g: {type: MechanicalRotationalReference}"]
        lines += [f"  J{k}: {{type: Inertia, inertia: '1 kg*m^2'}}" for k in range(count)]
        return write(tmp_path, "\n".join(lines) + "\n", f"chain{count}.yaml")

    small, large = chain(2000), chain(20000)
    dt.load(small)  # imports and caches out of the way
    started = time.perf_counter()
    dt.load(small)
    small_time = time.perf_counter() - started
    started = time.perf_counter()
    model = dt.load(large)
    large_time = time.perf_counter() - started
    assert len(model.blocks) == 20001
    assert large_time < 20 * small_time + 1.0, (small_time, large_time)
    assert large_time < 30.0


def test_a_warning_about_many_free_ports_lists_ten_and_counts_the_rest(tmp_path, capfd):
    path = write(tmp_path, free_inertias(500))
    assert cli.main(["check", str(path)]) == 0
    _, err = capfd.readouterr()
    (warning,) = err.splitlines()
    assert warning.count(".I") == 10 and "… and 490 more are not connected" in warning
    assert len(warning) < 300


# ---- 9. noise on success --------------------------------------------------------------------
def test_large_model_runs_quietly(tmp_path, capfd):
    path = write(tmp_path, free_inertias(70))
    assert dt.load(path).compile().n > 120
    assert cli.main(["run", str(path)]) == 0
    out, err = capfd.readouterr()
    assert err == "" and out.count("\n") == 1 and "rows" in out


def test_third_party_warnings_go_to_logging(caplog):
    import logging
    import warnings

    with cli._signals_and_warnings(), caplog.at_level(logging.WARNING, "drivetrain.warnings"):
        warnings.showwarning("a note from a library", UserWarning, "/elsewhere/lib.py", 3)
    assert any("a note from a library" in r.getMessage() for r in caplog.records)


# ---- 10. a failed run's file records why it stopped -----------------------------------------
def test_failed_run_records_the_stop_reason(tmp_path):
    import pyarrow.parquet as pq
    import scipy.io

    model = dt.load(write(tmp_path, TURNS_NAN))
    with pytest.raises(SimulationError) as caught:
        model.simulate()
    partial = caught.value.partial_result
    assert partial.status == FAILED and partial.message == str(caught.value)
    assert 0.45 < partial.time[-1] <= 0.5 and len(partial) > 40  # sqrt(0) at 0.5 is still finite
    partial.to_csv(tmp_path / "r.csv")
    first, header = (tmp_path / "r.csv").read_text().splitlines()[:2]
    assert first == f"# stopped: {partial.message}" and header.startswith("time,")
    partial.to_parquet(tmp_path / "r.parquet")
    metadata = pq.read_schema(tmp_path / "r.parquet").metadata
    assert metadata[b"drivetrain.stopped"].decode() == partial.message
    partial.to_mat(tmp_path / "r.mat")
    assert scipy.io.loadmat(tmp_path / "r.mat")["stopped"][0] == partial.message


def test_completed_run_file_has_no_stop_line(tmp_path):
    result = dt.load(write(tmp_path, DAMPED + "simulation: {stop_time: 0.1}\n")).simulate()
    assert result.status == "completed" and result.message == ""
    result.to_csv(tmp_path / "r.csv")
    assert (tmp_path / "r.csv").read_text().startswith("time,")


def test_failed_run_from_the_command_line(tmp_path):
    path = write(tmp_path, TURNS_NAN)
    code, _, err = run_cli("run", path, "--out", tmp_path / "r.csv")
    assert code == 1 and "written to" in err
    assert (tmp_path / "r.csv").read_text().startswith("# stopped: ")
    assert leftovers(tmp_path) == []


def test_reading_limits_are_documented():
    import pathlib

    page = (pathlib.Path(__file__).resolve().parents[1] / "docs" / "guide" / "limits.md")
    text = page.read_text()
    for name in [n for n in dir(limits) if n.startswith("MAX_")]:
        assert name in text, f"{name} is not in docs/guide/limits.md"


def test_file_size_limit(tmp_path):
    path = tmp_path / "huge.yaml"
    path.write_bytes(b"format_version: 2\n" + b"#" * limits.MAX_FILE_BYTES)
    message = quick_error(lambda: dt.load(path), limits.LimitError)
    assert f"{limits.count(limits.MAX_FILE_BYTES)}" in message and "bytes" in message


def test_block_and_connection_counts(tmp_path, monkeypatch):
    monkeypatch.setattr(limits, "MAX_BLOCKS", 2)
    message = quick_error(lambda: dt.load(write(tmp_path, DAMPED)), limits.LimitError)
    assert "block 'g'" in message and "more than 2 blocks" in message
    monkeypatch.setattr(limits, "MAX_BLOCKS", 50_000)
    monkeypatch.setattr(limits, "MAX_CONNECTIONS", 1)
    message = quick_error(lambda: dt.load(write(tmp_path, DAMPED)), limits.LimitError)
    assert "2 connections, more than the limit of 1" in message


def test_long_key_is_rejected(tmp_path):
    text = f"format_version: 2\nblocks:\n  {'J' * 20_000}: {{type: Inertia}}\n"
    message = quick_error(lambda: dt.load(write(tmp_path, text)), limits.LimitError)
    assert "line 3" in message and "20 000 characters" in message


@pytest.mark.parametrize("seed", [0, 1])
def test_long_alias_chains_are_solved_in_linear_time(seed):
    """20,000 variables tied by a = b and a = -b equations, given in the worst order for a
    union-find without path compression (each new equation making the chain one longer)."""
    from drivetrain.compile.structure import eliminate_aliases
    from drivetrain.compile.symbolic import SymbolicSystem

    rng = np.random.default_rng(seed)
    system = SymbolicSystem()
    count = 20_000
    symbols = [system.new_variable(f"b{k}.x", "1", log=False) for k in range(count)]
    signs = rng.choice([1.0, -1.0], size=count - 1)
    for k in range(count - 1):  # x[k+1] = sign * x[k]
        later, earlier = symbols[k + 1], symbols[k]
        system.add_equation(later - earlier if signs[k] > 0 else later + earlier, "b", "alias")
    started = time.perf_counter()
    mapping = eliminate_aliases(system)
    assert time.perf_counter() - started < 10.0
    assert len(mapping) == count - 1 and system.equations == []
    # one variable is kept, the last; x[k] = (the product of the signs from k on) * x[last]
    last = f"b{count - 1}.x"
    assert {root for _, root in mapping.values()} == {last}
    expected = np.cumprod(signs[::-1])[::-1]
    found = np.array([mapping[f"b{k}.x"][0] for k in range(count - 1)])
    assert np.array_equal(found, expected)
