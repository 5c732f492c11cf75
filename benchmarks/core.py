"""Benchmark of the compiled core against hand-written scipy models, in one process.

Each line prints drivetrain's time, the baseline's time measured in the same process just
before or after, and their ratio (baseline / drivetrain: above 1 means drivetrain is faster).

    First        the reference model First (a sine torque, an ideal gear, a spring, a damper;
                 1 s, 2,000 rows), warm, against the same equations reduced by hand to three
                 states and solved by scipy's LSODA at the same tolerances
    chain N      N inertias joined by spring-dampers, driven by a sine torque (10 s, 1,000 rows),
                 warm, against a vectorised hand-written ODE solved by LSODA with its band
    clutches     the reference model CoupledClutches (four clutch events), warm
    stiff        a stiff spring-damper behind a velocity source (1 s): residual evaluations
    cold         fresh processes on an empty cache folder: import, load, compile, simulate
    cache hit    fresh processes on the filled cache: import, load, compile (every bundled
                 example, the slowest shown), and `drivetrain run First` whole
    fixed        the vehicle example on the fixed-step solver at 1 kHz: times faster than real time

    python benchmarks/core.py                 # everything (a few minutes)
    python benchmarks/core.py --skip-cold     # without the fresh processes
    python benchmarks/core.py --cold-only     # only them
    python benchmarks/core.py --sizes 10 100  # chain sizes

Warm times are the best of --repeat runs.  Every comparison also checks agreement with its
baseline (the script exits with status 1 when a result is off by more than 1e-4 of its range).
"""

import argparse
import math
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.integrate import solve_ivp

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "src" / "drivetrain" / "examples"
AGREEMENT = 1e-4
failures = []


def best_time(function, repeat):
    best, value = math.inf, None
    for _ in range(repeat):
        started = time.perf_counter()
        value = function()
        best = min(best, time.perf_counter() - started)
    return best, value


def report(name, seconds, baseline=None, note=""):
    ratio = f"{baseline / seconds:8.1f}x" if baseline else " " * 9
    base = f"{baseline * 1e3:10.2f} ms" if baseline else " " * 13
    print(f"{name:<34}{seconds * 1e3:10.2f} ms {base} {ratio}  {note}", flush=True)


def agree(name, times, values, reference_times, reference_values):
    reference = np.interp(times, reference_times, reference_values)
    span = float(np.ptp(reference_values)) or 1.0
    error = float(np.max(np.abs(values - reference))) / span
    if error > AGREEMENT:
        failures.append(f"{name}: off by {error:.2e} of range")
    return f"agreement {error:.1e} of range"


# ---- First ------------------------------------------------------------------------------
def first_by_hand(rtol, atol, grid):
    """First reduced by hand: the gear (ratio 10) folds the motor inertia into the second
    (J = 2 + 0.1 * 10^2) and scales the torque by 10; states: spring deformation, w2, w3."""
    stiffness, damping, ratio = 1.0e4, 10.0, 10.0
    inertia2 = 2.0 + 0.1 * ratio ** 2

    def rhs(t, x):
        deformation, w2, w3 = x
        torque = ratio * 10.0 * math.sin(2.0 * math.pi * 5.0 * t)
        spring = stiffness * deformation
        return [w2 - w3, (torque - damping * w2 - spring) / inertia2, spring / 2.0]

    return solve_ivp(rhs, (0.0, 1.0), [0.0, 0.0, 0.0], method="LSODA", t_eval=grid, rtol=rtol,
                     atol=atol)


def bench_first(dt, repeat):
    model = dt.load(EXAMPLES / "First.yaml")
    settings = model.settings()
    model.simulate()
    seconds, result = best_time(model.simulate, repeat)
    grid = result.time
    baseline, solution = best_time(lambda: first_by_hand(settings["relative_tolerance"],
                                                         settings["absolute_tolerance"], grid),
                                   repeat)
    note = agree("First", result.time, result["inertia3.w"], solution.t, solution.y[2])
    report("First, warm", seconds, baseline, note)


# ---- chain of inertias ----------------------------------------------------------------------
INERTIA, SPRING, DAMPER, GROUND_DAMPER, AMPLITUDE, FREQUENCY = 0.01, 1000.0, 0.1, 1.0, 10.0, 1.0


def chain_model(dt, n):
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
        node = [f"J{i}.I"] + (["source.R"] if i == 1 else [])
        node += [f"k{i - 1}.C", f"d{i - 1}.C"] if i > 1 else []
        node += [f"k{i}.R", f"d{i}.R"] if i < n else ["dg.R"]
        model.connect(*node)
    return model


def chain_by_hand(n, grid, rtol, atol):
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

    return solve_ivp(rhs, (0.0, grid[-1]), np.zeros(2 * n), method="LSODA", t_eval=grid,
                     rtol=rtol, atol=atol, lband=3, uband=2)


def bench_chain(dt, n, repeat):
    model = chain_model(dt, n)
    settings = dict(stop_time=10.0, relative_tolerance=1e-6, absolute_tolerance=1e-8,
                    output_interval=0.01)
    started = time.perf_counter()
    model.compile()
    compile_seconds = time.perf_counter() - started
    model.simulate(**settings)
    seconds, result = best_time(lambda: model.simulate(**settings), repeat)
    baseline, solution = best_time(lambda: chain_by_hand(n, result.time, 1e-6, 1e-8),
                                   max(1, repeat // 2))
    note = agree(f"chain {n}", result.time, result[f"J{n}.w"], solution.t, solution.y[-1])
    report(f"chain of {n}, warm", seconds, baseline,
           f"{note}; compile {compile_seconds:.2f} s; {result.stats['nfev']} residuals")


# ---- clutches and a stiff coupling ----------------------------------------------------------
def bench_clutches(dt, repeat):
    model = dt.load(EXAMPLES / "CoupledClutches.yaml")
    model.simulate()
    seconds, result = best_time(model.simulate, repeat)
    report("CoupledClutches, warm", seconds, note=f"{result.stats['events']} events")


def bench_stiff(dt):
    model = dt.Model("stiff")
    model.add("ground", "MechanicalRotationalReference")
    model.add("speed", "Sine", amplitude=10.0, frequency=1.0, unit="rad/s")
    model.add("source", "IdealAngularVelocitySource")
    model.add("spring", "RotationalSpring", spring_rate=1.0e6)
    model.add("damper", "RotationalDamper", damping_coefficient=100.0)
    model.add("J", "Inertia", inertia=0.01)
    model.connect("speed.out", "source.S")
    model.connect("source.C", "ground.W")
    model.connect("source.R", "spring.R", "damper.R")
    model.connect("spring.C", "damper.C", "J.I")
    seconds, result = best_time(lambda: model.simulate(stop_time=1.0), 2)
    report("stiff spring-damper, 1 s", seconds,
           note=f"{result.stats['nfev']} residual evaluations, {result.stats['steps']} steps")


def bench_fixed(dt, repeat):
    model = dt.load(EXAMPLES / "sdl_vehicle.yaml")
    settings = dict(solver="fixed", fixed_step=1e-3)
    model.simulate(**settings)
    seconds, result = best_time(lambda: model.simulate(**settings), repeat)
    simulated = float(result.time[-1] - result.time[0])
    report("sdl_vehicle fixed step 1 kHz", seconds,
           note=f"{simulated / seconds:.0f}x faster than real time ({simulated:g} s simulated, "
                f"{model.compile().n} unknowns)")


# ---- fresh processes --------------------------------------------------------------------
def fresh(code, cache, *args):
    environment = dict(os.environ, DRIVETRAIN_CACHE=cache)
    started = time.perf_counter()
    run = subprocess.run([sys.executable, *args] if args else [sys.executable, "-c", code],
                         env=environment, capture_output=True, text=True)
    seconds = time.perf_counter() - started
    if run.returncode != 0:
        failures.append(f"fresh process failed: {run.stderr.strip()[-300:]}")
    return seconds


def bench_cold():
    simulate = ("import drivetrain as dt; dt.load({path!r}).simulate()")
    with tempfile.TemporaryDirectory() as cache:
        for name in ("First", "sdl_vehicle"):
            code = simulate.format(path=str(EXAMPLES / f"{name}.yaml"))
            report(f"cold process, {name}", fresh(code, cache), note="empty model cache")
        # a cache hit: import, load, the compiled system and its machine code from the cache
        prepare = "import drivetrain as dt; dt.load({path!r}).compile().load()"
        slowest, which = 0.0, ""
        for path in sorted(EXAMPLES.glob("*.yaml")):
            code = prepare.format(path=str(path))
            fresh(code, cache)  # fills the cache
            seconds = fresh(code, cache)
            if seconds > slowest:
                slowest, which = seconds, path.stem
        report("cache hit, slowest example", slowest, note=f"{which} (load and compile)")
        out = os.path.join(cache, "first.csv")
        seconds = fresh("", cache, "-m", "drivetrain.cli", "run", str(EXAMPLES / "First.yaml"),
                        "--out", out)
        report("`drivetrain run First`, cached", seconds)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[10, 100, 1000])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--skip-cold", action="store_true")
    parser.add_argument("--cold-only", action="store_true")
    args = parser.parse_args(argv)
    print(f"load average {os.getloadavg()[0]:.2f}; {'case':<24}{'drivetrain':>16}"
          f"{'baseline':>14}{'ratio':>10}")
    import drivetrain as dt

    if not args.cold_only:
        bench_first(dt, args.repeat)
        for n in args.sizes:
            bench_chain(dt, n, args.repeat if n < 1000 else 2)
        bench_clutches(dt, args.repeat)
        bench_stiff(dt)
        bench_fixed(dt, 3)
    if not args.skip_cold:
        bench_cold()
    print(f"load average {os.getloadavg()[0]:.2f}")
    for failure in failures:
        print("FAILED:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
