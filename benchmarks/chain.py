"""Benchmark: a chain of N inertias joined by spring-dampers, drivetrain against a hand-written ODE.

Model (all SI, the same for every N)::

    torque source --> J_1 --[k || c]-- J_2 --[k || c]-- ... --[k || c]-- J_N --[c_g]-- ground
                      |
                   ground (source reference port C)

    J_i = 0.01 kg*m^2        every Inertia, starting at rest (initial velocity 0, angle 0)
    k   = 1000 N*m/rad       RotationalSpring between neighbours (initial deformation 0)
    c   = 0.1 N*m/(rad/s)    RotationalDamper in parallel with each spring
    c_g = 1.0 N*m/(rad/s)    RotationalDamper from the last inertia to ground
    T(t) = 10 * sin(2*pi*t) N*m   Sine(amplitude=10, frequency=1, unit="N*m") commanding an
                                  IdealTorqueSource on J_1 whose C port is grounded

Why these numbers: one inertia on one spring rings at sqrt(k/J) = 316 rad/s (50 Hz) and the
highest mode of the chain at about 2*sqrt(k/J) = 632 rad/s (100 Hz), with a damping ratio of
c*w/(2k) = 3 % there, so the high modes excited at the start die out within a fraction of a second
but the problem is oscillatory and mildly stiff.  A disturbance travels about 316 inertias per
second, so for N = 1000 the lowest elastic modes (about pi/N * 316 rad/s) are below the 1 Hz drive
and the far end only starts moving after about 3 s: the run exercises real wave dynamics, not a
rigid body.

Both solvers run 10 s with relative tolerance 1e-6 and absolute tolerance 1e-8 (drivetrain's
default; velocities and torques are O(0.1 .. 10), so the relative tolerance is the one that
matters except near zero crossings) and report every 0.01 s.

Reference: the same equations written by hand as an ODE in x = [theta_1, w_1, ..., theta_N, w_N]
(the spring deformation is theta_i - theta_{i+1}), vectorised with numpy and solved with
scipy.integrate.solve_ivp(method="LSODA").  The states are interleaved so the Jacobian is banded
(3 below, 2 above the diagonal) and LSODA is told so (lband/uband): when it switches to its stiff
method it then builds a banded finite-difference Jacobian from 6 calls instead of 2N.

What is timed, each N in its own fresh cache folder (tempfile.mkdtemp(), passed as
DRIVETRAIN_CACHE to worker processes before they import drivetrain):

  compile      model.compile() with an empty cache: CasADi equations, structural analysis,
               code generation, writing and importing the generated module.  Numba compiles
               lazily, so this does NOT include machine-code generation.
  1st sim      the first model.simulate() in that process: with JIT on it includes numba
               compiling every generated function that the run calls (the real cold cost).
  hit/proc     a second Model object of the same structure in the same process: compile() only
               (flatten, structure hash, pickle load; the module is already imported).
  hit/fresh    a fresh process, same cache folder: compile() (pickle + import of the generated
               module) and, with JIT on, its first simulate (numba loads machine code from its
               on-disk cache).
  warm sim     the second model.simulate() in the cold process (everything compiled).
  LSODA        the second solve_ivp call of the reference (the first warms scipy up).

If numba has not finished within --jit-timeout seconds the process is stopped and the time
printed as a lower bound ("> 300"); the remaining columns are then measured with DRIVETRAIN_JIT=0
(marked "nojit"), simulating only once (without JIT there is nothing to warm up).  When the
previous size's numba time, scaled linearly with N (a lower bound: it grows faster), already
exceeds --jit-timeout, the attempt is stopped after --probe-timeout seconds instead.

    python benchmarks/chain.py                    # N = 10 100 1000, JIT on
    python benchmarks/chain.py --sizes 10 100 --no-jit
"""

import argparse
import json
import math
import os
import queue
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

INERTIA = 0.01          # kg*m^2
SPRING = 1000.0         # N*m/rad
DAMPER = 0.1            # N*m/(rad/s)
GROUND_DAMPER = 1.0     # N*m/(rad/s)
AMPLITUDE = 10.0        # N*m
FREQUENCY = 1.0         # Hz
STOP_TIME = 10.0        # s
OUTPUT_INTERVAL = 0.01  # s
RTOL = 1e-6
AGREEMENT = 1e-4        # max |w_N(drivetrain) - w_N(LSODA)| / range of w_N


# ---- the two models ------------------------------------------------------------------------
def build_model(n):
    import drivetrain as dt

    model = dt.Model(f"chain{n}")
    model.add("ground", "MechanicalRotationalReference")
    model.add("torque", "Sine", amplitude=AMPLITUDE, frequency=FREQUENCY, unit="N*m")
    model.add("source", "IdealTorqueSource")
    for i in range(1, n + 1):
        model.add(f"J{i}", "Inertia", inertia=INERTIA)
    for i in range(1, n):
        model.add(f"k{i}", "RotationalSpring", spring_rate=SPRING)
        model.add(f"d{i}", "RotationalDamper", damping_coefficient=DAMPER)
    model.add("dg", "RotationalDamper", damping_coefficient=GROUND_DAMPER)
    model.connect("torque.out", "source.S")
    model.connect("source.C", "dg.C", "ground.W")
    for i in range(1, n + 1):
        node = [f"J{i}.I"]
        if i == 1:
            node.append("source.R")
        if i > 1:
            node += [f"k{i - 1}.C", f"d{i - 1}.C"]
        if i < n:
            node += [f"k{i}.R", f"d{i}.R"]
        if i == n:
            node.append("dg.R")
        model.connect(*node)
    return model


def simulation_settings(atol):
    return dict(stop_time=STOP_TIME, relative_tolerance=RTOL, absolute_tolerance=atol,
                output_interval=OUTPUT_INTERVAL)


def output_grid():
    count = int(round(STOP_TIME / OUTPUT_INTERVAL))
    return [k * OUTPUT_INTERVAL for k in range(count + 1)]


def lsoda(n, atol):
    """The chain as a hand-written ODE; returns (seconds, times, w_N, stats)."""
    import numpy as np
    from scipy.integrate import solve_ivp

    omega = 2.0 * math.pi * FREQUENCY

    def rhs(t, x):
        theta, w = x[0::2], x[1::2]
        torque = np.zeros(n)
        torque[0] = AMPLITUDE * math.sin(omega * t)
        link = SPRING * (theta[:-1] - theta[1:]) + DAMPER * (w[:-1] - w[1:])
        torque[:-1] -= link
        torque[1:] += link
        torque[-1] -= GROUND_DAMPER * w[-1]
        dx = np.empty_like(x)
        dx[0::2] = w
        dx[1::2] = torque / INERTIA
        return dx

    grid = np.array(output_grid())
    x0 = np.zeros(2 * n)

    def solve():
        return solve_ivp(rhs, (0.0, STOP_TIME), x0, method="LSODA", t_eval=grid, rtol=RTOL,
                         atol=atol, lband=3, uband=2)

    started, cpu = time.perf_counter(), time.process_time()
    solution = solve()                      # warms scipy up; timed only if too slow to repeat
    seconds = time.perf_counter() - started
    if seconds < 60.0:
        started, cpu = time.perf_counter(), time.process_time()
        solution = solve()
        seconds = time.perf_counter() - started
    if not solution.success:
        raise RuntimeError(f"LSODA failed for N = {n}: {solution.message}")
    stats = {"nfev": int(solution.nfev), "njev": int(solution.njev),
             "cpu": time.process_time() - cpu}
    return seconds, solution.t, solution.y[2 * n - 1], stats


# ---- worker processes (they import drivetrain; the driver does not) --------------------------
def emit(**record):
    print(json.dumps(record), flush=True)


def _quiet():
    import warnings

    warnings.filterwarnings("ignore", message="Custom sparse Jacobian approximation")


def _profiled(profile_dir, name, function):
    if not profile_dir:
        return function()
    import cProfile

    profiler = cProfile.Profile()
    try:
        return profiler.runcall(function)
    finally:
        profiler.dump_stats(os.path.join(profile_dir, name))


def worker_cold(n, atol, simulations, result_path, profile_dir):
    if not os.environ.get("DRIVETRAIN_CACHE"):
        raise SystemExit("worker: DRIVETRAIN_CACHE must be set before drivetrain is imported")
    _quiet()
    import numpy as np

    started = time.perf_counter()
    model = build_model(n)
    emit(stage="build", seconds=time.perf_counter() - started)

    started, cpu = time.perf_counter(), time.process_time()
    compiled = _profiled(profile_dir, f"compile_N{n}.prof", model.compile)
    emit(stage="compile", seconds=time.perf_counter() - started, cpu=time.process_time() - cpu,
         unknowns=compiled.n,
         states=compiled.n_states, jac_nnz=compiled.sizes["jac_nnz"],
         observables=compiled.sizes["observe"], from_cache=bool(compiled.from_cache),
         source_lines=compiled.module_body.count("\n"))

    settings = simulation_settings(atol)
    result = None
    for k in range(simulations):
        started, cpu = time.perf_counter(), time.process_time()
        if k == simulations - 1 and k > 0:
            result = _profiled(profile_dir, f"simulate_N{n}.prof",
                               lambda: model.simulate(**settings))
        else:
            result = model.simulate(**settings)
        emit(stage=f"simulate{k + 1}", seconds=time.perf_counter() - started,
             cpu=time.process_time() - cpu,
             stats={key: int(value) for key, value in result.stats.items()})
    np.savez(result_path, time=result.time, w=result[f"J{n}.w"])

    second = build_model(n)
    second._compiled.clear()
    started = time.perf_counter()
    again = second.compile()
    emit(stage="hit_process", seconds=time.perf_counter() - started,
         from_cache=bool(again.from_cache))


def worker_hit(n, atol, simulate):
    if not os.environ.get("DRIVETRAIN_CACHE"):
        raise SystemExit("worker: DRIVETRAIN_CACHE must be set before drivetrain is imported")
    _quiet()
    model = build_model(n)
    started = time.perf_counter()
    compiled = model.compile()
    emit(stage="hit_fresh", seconds=time.perf_counter() - started,
         from_cache=bool(compiled.from_cache))
    if simulate:
        started = time.perf_counter()
        model.simulate(**simulation_settings(atol))
        emit(stage="hit_simulate", seconds=time.perf_counter() - started)


# ---- driver ---------------------------------------------------------------------------------
class Worker:
    """A worker process whose JSON lines are read by a thread, so stages can time out."""

    def __init__(self, arguments, cache, jit, log_path):
        env = dict(os.environ, DRIVETRAIN_CACHE=cache, DRIVETRAIN_JIT="1" if jit else "0")
        self.log_path = log_path
        self.stderr = open(log_path, "w", encoding="utf-8")
        self.process = subprocess.Popen([sys.executable, os.path.abspath(__file__)] + arguments,
                                        stdout=subprocess.PIPE, stderr=self.stderr, text=True,
                                        env=env, start_new_session=True)
        self.lines = queue.Queue()
        self.records = {}
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.process.stdout:
            self.lines.put(line)
        self.lines.put(None)

    def wait_for(self, stage, timeout):
        """The record of ``stage``, or None when the process ends or the timeout passes."""
        deadline = time.monotonic() + timeout
        while stage not in self.records:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return None
            try:
                line = self.lines.get(timeout=remaining)
            except queue.Empty:
                return None
            if line is None:
                self.lines.put(None)
                return None
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue
            self.records[record["stage"]] = record
        return self.records[stage]

    def stop(self):
        if self.process.poll() is None:
            try:
                os.killpg(self.process.pid, signal.SIGKILL)   # the session this script started
            except ProcessLookupError:
                pass
        self.process.wait()
        self.stderr.close()

    def finish(self, timeout):
        try:
            self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            pass
        self.stop()
        return self.process.returncode

    def error_tail(self):
        with open(self.log_path, encoding="utf-8", errors="replace") as handle:
            return "".join(handle.readlines()[-15:])


def run_cold(n, args, jit, simulations, jit_timeout, workdir):
    cache = tempfile.mkdtemp(prefix=f"cache-N{n}-{'jit' if jit else 'nojit'}-", dir=workdir)
    result_path = os.path.join(workdir, f"result-N{n}-{'jit' if jit else 'nojit'}.npz")
    arguments = ["--worker", "cold", "--n", str(n), "--atol", repr(args.atol),
                 "--simulations", str(simulations), "--result", result_path]
    if args.profile:
        arguments += ["--profile-dir", args.profile]
    worker = Worker(arguments, cache, jit, os.path.join(workdir, f"cold-N{n}-{jit}.log"))
    out = {"cache": cache, "result": result_path, "jit": jit, "timed_out": False}
    try:
        compile_record = worker.wait_for("compile", args.timeout)
        if compile_record is None:
            raise RuntimeError(f"N = {n}: compile did not finish\n{worker.error_tail()}")
        out["compile"] = compile_record
        print(f"  N={n}: compile() {compile_record['seconds']:.2f} s "
              f"({compile_record['unknowns']} unknowns, {compile_record['source_lines']} lines of "
              f"generated code); first simulate{' (numba JIT)' if jit else ''} ...", flush=True)
        started = time.monotonic()
        first = worker.wait_for("simulate1", jit_timeout if jit else args.timeout)
        if first is None:
            if worker.process.poll() is not None:
                raise RuntimeError(f"N = {n}: the first simulation failed\n{worker.error_tail()}")
            out["timed_out"] = True
            out["simulate1"] = {"seconds": time.monotonic() - started}
            return out
        out["simulate1"] = first
        for k in range(2, simulations + 1):
            record = worker.wait_for(f"simulate{k}", args.timeout)
            if record is None:
                raise RuntimeError(f"N = {n}: simulation {k} failed\n{worker.error_tail()}")
            out[f"simulate{k}"] = record
        record = worker.wait_for("hit_process", args.timeout)
        if record is None:
            raise RuntimeError(f"N = {n}: the in-process cache hit failed\n{worker.error_tail()}")
        out["hit_process"] = record
        if worker.finish(args.timeout) != 0:
            raise RuntimeError(f"N = {n}: the worker failed\n{worker.error_tail()}")
        return out
    finally:
        worker.stop()


def run_hit(n, args, jit, cache, workdir):
    arguments = ["--worker", "hit", "--n", str(n), "--atol", repr(args.atol)]
    if jit:
        arguments.append("--simulate")
    worker = Worker(arguments, cache, jit, os.path.join(workdir, f"hit-N{n}-{jit}.log"))
    try:
        out = {"hit_fresh": worker.wait_for("hit_fresh", args.timeout)}
        if out["hit_fresh"] is None:
            raise RuntimeError(f"N = {n}: the fresh-process cache hit failed\n"
                               f"{worker.error_tail()}")
        if jit:
            out["hit_simulate"] = worker.wait_for("hit_simulate", args.timeout)
            if out["hit_simulate"] is None:
                raise RuntimeError(f"N = {n}: the fresh-process simulation failed\n"
                                   f"{worker.error_tail()}")
        worker.finish(args.timeout)
        return out
    finally:
        worker.stop()


def measure(n, args, workdir, previous):
    """All numbers for one N; ``previous`` is (N, numba seconds) of the last size or None."""
    import numpy as np

    jit = not args.no_jit
    row = {"n": n, "notes": []}
    jit_timeout = args.jit_timeout
    if jit and previous is not None and previous[1] * n / previous[0] > args.jit_timeout:
        jit_timeout = min(args.jit_timeout, args.probe_timeout)
        row["notes"].append(
            f"numba time scaled linearly from N={previous[0]} ({previous[1]:.0f} s) is "
            f"{previous[1] * n / previous[0]:.0f} s > --jit-timeout {args.jit_timeout:.0f} s: "
            f"stopped after {jit_timeout:.0f} s")
    cold = run_cold(n, args, jit, 2, jit_timeout, workdir)
    row["unknowns"] = cold["compile"]["unknowns"]
    row["compile"] = cold["compile"]["seconds"]
    row["cpu"] = {"compile": cold["compile"]["cpu"]}
    measured = cold
    if cold["timed_out"]:
        row["first"] = f"> {cold['simulate1']['seconds']:.0f}"
        row["notes"].append(
            f"numba had not compiled the generated code ({cold['compile']['source_lines']} "
            f"lines) after {cold['simulate1']['seconds']:.0f} s and was stopped; 'nojit' "
            "columns come from a second cold run with DRIVETRAIN_JIT=0, simulated once")
        print(f"  N={n}: numba still compiling after {cold['simulate1']['seconds']:.0f} s: "
              "stopped; measuring the rest with DRIVETRAIN_JIT=0 ...", flush=True)
        measured = run_cold(n, args, False, 1, args.timeout, workdir)
        row["notes"].append(f"compile() cold with DRIVETRAIN_JIT=0: "
                            f"{measured['compile']['seconds']:.2f} s")
        row["warm_label"] = "nojit"
        warm = measured["simulate1"]
    else:
        row["first"] = cold["simulate1"]["seconds"]
        row["cpu"]["1st sim"] = cold["simulate1"]["cpu"]
        warm = cold["simulate2"]
        row["numba"] = max(cold["simulate1"]["seconds"] - warm["seconds"], 0.0) if jit else None
    row["warm"] = warm["seconds"]
    row["cpu"]["warm sim"] = warm["cpu"]
    row["ida"] = warm["stats"]
    row["hit_process"] = measured["hit_process"]["seconds"]
    hit = run_hit(n, args, measured["jit"], measured["cache"], workdir)
    row["hit_fresh"] = hit["hit_fresh"]["seconds"]
    row["hit_simulate"] = hit["hit_simulate"]["seconds"] if "hit_simulate" in hit else None
    for label, record in (("same process", measured["hit_process"]),
                          ("fresh process", hit["hit_fresh"])):
        if not record["from_cache"]:
            row["notes"].append(f"cache MISS in the {label} (package sources changed meanwhile?)")
    print(f"  N={n}: drivetrain done; LSODA ...", flush=True)

    seconds, times, w_ref, stats = lsoda(n, args.atol)
    row["lsoda"] = seconds
    row["lsoda_stats"] = stats
    row["cpu"]["LSODA"] = stats["cpu"]
    data = np.load(measured["result"])
    w = np.interp(times, data["time"], data["w"])
    if data["time"].size != times.size or np.max(np.abs(data["time"] - times)) > 1e-9:
        row["notes"].append("drivetrain output times differ from the grid: interpolated")
    row["diff"] = float(np.max(np.abs(w - w_ref)))
    row["range"] = float(np.max(w_ref) - np.min(w_ref))
    row["relative"] = row["diff"] / row["range"] if row["range"] > 0 else math.inf
    row["agree"] = row["relative"] <= AGREEMENT
    return row


def seconds_text(value, width=8):
    if value is None:
        return "-".rjust(width)
    if isinstance(value, str):
        return value.rjust(width)
    return (f"{value:.3f}" if value < 10 else f"{value:.1f}").rjust(width)


def print_table(rows, jit):
    print()
    print(f"chain of N inertias, {STOP_TIME:g} s, rtol {RTOL:g}, output every "
          f"{OUTPUT_INTERVAL:g} s, DRIVETRAIN_JIT={'1' if jit else '0'}; times in seconds (wall)")
    header = ("     N  unknowns  compile  1st sim  hit/proc  hit/fresh  fresh sim  warm sim"
              "     LSODA   ratio  max|dw_N|  /range")
    print(header)
    print("-" * len(header))
    for row in rows:
        warm = seconds_text(row["warm"])
        if row.get("warm_label"):
            warm = f"{row['warm_label']} {seconds_text(row['warm'], 0)}"
        print(f"{row['n']:6d}  {row['unknowns']:8d} {seconds_text(row['compile'])} "
              f"{seconds_text(row['first'])}  {seconds_text(row['hit_process'])}   "
              f"{seconds_text(row['hit_fresh'])}   {seconds_text(row['hit_simulate'])}  "
              f"{warm:>8} {seconds_text(row['lsoda'], 9)} {row['warm'] / row['lsoda']:7.2f}  "
              f"{row['diff']:9.2e} {row['relative']:7.1e}{'' if row['agree'] else ' FAIL'}")
    print()
    print("compile   = model.compile() on an empty cache (no machine code yet: numba is lazy)")
    print("1st sim   = first simulate() in that process (with JIT: numba compiles here)")
    print("hit/proc  = compile() of a second Model of the same structure, same process")
    print("hit/fresh = compile() in a fresh process on the filled cache; fresh sim = its first "
          "simulate() (numba cache load)")
    print("warm sim  = second simulate(); ratio = warm sim / LSODA; dw_N = drivetrain - LSODA "
          f"velocity of J_N on the output grid (must be <= {AGREEMENT:g} of its range)")
    print()
    for row in rows:
        ida, lso = row["ida"], row["lsoda_stats"]
        extra = f", numba ~{row['numba']:.1f} s (1st - warm sim)" if row.get("numba") else ""
        print(f"N={row['n']}: IDA residuals {ida.get('nfev')}, Jacobians {ida.get('njev')}; "
              f"LSODA rhs {lso['nfev']}, Jacobians {lso['njev']}; range of w_N "
              f"{row['range']:.4g} rad/s{extra}")
        print("   CPU seconds of the same runs: " + ", ".join(
            f"{key} {value:.3g}" for key, value in row["cpu"].items()))
        for note in row["notes"]:
            print(f"   note: {note}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10, 100, 1000],
                        help="chain lengths N (default 10 100 1000)")
    parser.add_argument("--no-jit", action="store_true",
                        help="run the generated code as plain Python (DRIVETRAIN_JIT=0)")
    parser.add_argument("--atol", type=float, default=1e-8, help="absolute tolerance (1e-8)")
    parser.add_argument("--jit-timeout", type=float, default=300.0,
                        help="stop numba after this many seconds of a first simulate (300)")
    parser.add_argument("--probe-timeout", type=float, default=60.0,
                        help="the shorter limit when the previous size predicts a time-out (60)")
    parser.add_argument("--timeout", type=float, default=1800.0,
                        help="limit for any other stage, in seconds (1800)")
    parser.add_argument("--profile", metavar="DIR",
                        help="write cProfile stats of the cold compile() and the warm simulate() "
                             "to DIR (the printed times then include profiling overhead)")
    parser.add_argument("--keep-cache", action="store_true",
                        help="keep the temporary cache folders (their path is printed)")
    parser.add_argument("--worker", choices=["cold", "hit"], help=argparse.SUPPRESS)
    parser.add_argument("--n", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--simulations", type=int, default=2, help=argparse.SUPPRESS)
    parser.add_argument("--result", help=argparse.SUPPRESS)
    parser.add_argument("--simulate", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--profile-dir", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)

    if args.worker == "cold":
        return worker_cold(args.n, args.atol, args.simulations, args.result, args.profile_dir)
    if args.worker == "hit":
        return worker_hit(args.n, args.atol, args.simulate)

    if any(n < 2 for n in args.sizes):
        parser.error("every size must be at least 2")
    if args.profile:
        os.makedirs(args.profile, exist_ok=True)
        args.profile = os.path.abspath(args.profile)
    # a fresh cache root, set before anything imports drivetrain (only the workers do, and each
    # size gets its own empty folder under this root)
    workdir = tempfile.mkdtemp(prefix="drivetrain-bench-")
    os.environ["DRIVETRAIN_CACHE"] = workdir
    import numba
    import scipy

    print(f"python {sys.version.split()[0]}, numba {numba.__version__}, scipy {scipy.__version__}, "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}; cache root {workdir}",
          flush=True)
    started = time.monotonic()
    rows, previous = [], None
    try:
        for n in args.sizes:
            row = measure(n, args, workdir, previous)
            rows.append(row)
            if row.get("numba") is not None:
                previous = (n, row["numba"])
            elif isinstance(row["first"], str):
                previous = (n, float(row["first"].strip("> ")))
    finally:
        if rows:
            print_table(rows, not args.no_jit)
        print(f"\ntotal {time.monotonic() - started:.0f} s, load average now "
              f"{os.getloadavg()[0]:.2f}")
        if args.profile:
            import pstats

            for name in sorted(os.listdir(args.profile)):
                if name.endswith(".prof"):
                    print(f"\n== {name}: top 12 by cumulative time")
                    pstats.Stats(os.path.join(args.profile, name)).sort_stats(
                        "cumulative").print_stats(12)
        if args.keep_cache:
            print(f"cache folders kept under {workdir}")
        else:
            shutil.rmtree(workdir, ignore_errors=True)
    return 0 if rows and all(row["agree"] for row in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
