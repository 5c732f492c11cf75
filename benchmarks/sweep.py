"""Benchmark: a 1000-variant sweep of a clutch-and-gear model, local processes against Dask.

Model: an engine flywheel (0.5 kg*m^2, 2000 rpm, 50 N*m drive) engages a load through a disk
friction clutch whose pressure steps to P at t = 0.1 s; behind the clutch a 3:1 Simple Gear
turns the load inertia J_L with a viscous bearing (2 N*m/(rad/s)).  Each run is 2 s: the clutch
slips, locks, and the pair accelerates together.

Grid: P in 20 values from 0.3 to 1.5 MPa times J_L in 50 values from 0.5 to 5 kg*m^2 = 1000
variants.  Three ways, in one run of this script:

  serial     the baseline: a hand-written loop over model.set + model.simulate in this process
  local      dt.sweep(model, grid, processes=W)
  dask       dt.sweep(model, grid, client=Client(LocalCluster(n_workers=W, threads_per_worker=1)))

The model is compiled (and its machine code cached) before the clock starts, as a user's
second sweep of a model finds it; the times include starting the worker processes or the
cluster.  The three final load speeds must agree exactly (the script exits with status 1
otherwise).

    python benchmarks/sweep.py                 # 1000 variants, 2 workers, machine code on
    python benchmarks/sweep.py --variants 100  # fewer (a 10 x 10 grid)
    python benchmarks/sweep.py --no-jit        # without machine code (CasADi evaluates)
"""

import argparse
import logging
import os
import sys
import time


def clutch_and_gear():
    import drivetrain as dt

    m = dt.Model("clutch_and_gear")
    m.add("ground", "MechanicalRotationalReference")
    m.add("drive_torque", "Constant", value=50, unit="N*m")
    m.add("drive", "IdealTorqueSource")
    m.add("engine", "Inertia", inertia=0.5, initial_velocity="2000 rpm")
    m.add("clutch", "DiskFrictionClutch", effective_torque_radius="100 mm",
          number_of_friction_surfaces=2, engagement_piston_area=0.002,
          kinetic_friction_coefficient=0.3, static_friction_coefficient=0.35,
          engagement_threshold_pressure=100, clutch_velocity_tolerance=1e-3)
    m.add("pressure", "Step", step_time=0.1, initial_value=0, final_value=1e6, unit="Pa")
    m.add("shaft", "Inertia", inertia=0.05)
    m.add("gear", "SimpleGear", follower_to_base_teeth_ratio=3,
          friction_model="no_meshing_losses")
    m.add("load", "Inertia", inertia=2.0)
    m.add("bearing", "RotationalDamper", damping_coefficient=2.0)
    m.connect("drive_torque.out", "drive.S")
    m.connect("drive.C", "ground.W")
    m.connect("drive.R", "engine.I", "clutch.B")
    m.connect("clutch.F", "shaft.I", "gear.B")
    m.connect("gear.F", "load.I", "bearing.R")
    m.connect("bearing.C", "ground.W")
    m.connect("pressure.out", "clutch.P")
    m.log = ["load.w", "clutch.mode"]
    return m


def grid(count):
    rows = 20 if count >= 1000 else max(1, int(round(count ** 0.5)))
    cols = max(1, count // rows)
    pressures = [0.3e6 + k * (1.2e6 / max(1, rows - 1)) for k in range(rows)]
    inertias = [0.5 + k * (4.5 / max(1, cols - 1)) for k in range(cols)]
    return {"pressure.final_value": pressures, "load.inertia": inertias}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-jit", action="store_true")
    args = parser.parse_args(argv)
    if args.no_jit:
        os.environ["DRIVETRAIN_JIT"] = "0"
    import numpy as np

    import drivetrain as dt
    from drivetrain.analysis.sweep import variant_points

    model = clutch_and_gear()
    variants = grid(args.variants)
    points = variant_points(variants)
    settings = {"stop_time": 2.0}
    model.simulate(**settings)  # compile, and generate (or load) the machine code

    started = time.perf_counter()
    serial = []
    for point in points:
        for path, value in point.items():
            model.set(path, value)
        serial.append(model.simulate(**settings)["load.w"][-1])
    serial_time = time.perf_counter() - started
    model = clutch_and_gear()
    model.compile()

    started = time.perf_counter()
    local = dt.sweep(model, variants, processes=args.workers, progress=False, **settings)
    local_time = time.perf_counter() - started

    from distributed import Client, LocalCluster

    started = time.perf_counter()
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=logging.CRITICAL) as cluster, \
            Client(cluster) as client:
        remote = dt.sweep(model, variants, client=client, progress=False, **settings)
    dask_time = time.perf_counter() - started

    a = np.array(serial)
    b = local.to_dataframe(final=["load.w"])["load.w"].to_numpy()
    c = remote.to_dataframe(final=["load.w"])["load.w"].to_numpy()
    failed = len(local.errors) + len(remote.errors)
    jit = "off" if args.no_jit else "on"
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"{len(points)} variants, {args.workers} workers, machine code {jit}, "
          f"{os.cpu_count()} CPUs, load average {load:.1f} at the end")
    print(f"  serial loop   {serial_time:7.2f} s  ({1000 * serial_time / len(points):.1f} ms "
          "per variant)")
    print(f"  local sweep   {local_time:7.2f} s  ({serial_time / local_time:.2f}x the serial "
          "loop's speed)")
    print(f"  dask sweep    {dask_time:7.2f} s  ({dask_time / local_time:.2f}x the local "
          "sweep's time)")
    same = np.array_equal(a, b) and np.array_equal(a, c) and not failed
    print(f"  results agree: {'yes' if same else 'NO'}; failed variants: {failed}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
