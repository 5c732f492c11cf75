# Disk friction clutch couples a driven engine flywheel to a load at rest: slip, lock, then both turn together
# An engine flywheel (0.5 kg*m^2, 2000 rpm, constant 50 N*m drive torque) and a load inertia
# (2 kg*m^2, at rest) are joined by a dry two-surface disk clutch. At t = 0.1 s the clutch
# pressure steps to 1 MPa: the kinetic torque mu_k*N*r*A*(p - p_th) = 120 N*m slows the flywheel
# and speeds up the load until their speeds meet (about 1.2 s); then the clutch locks (clutch.mode
# becomes 0) and the pair accelerates at 50/2.5 = 20 rad/s^2 with clutch.t = 40 N*m, well inside
# the static limit of 140 N*m. Look at engine.w, load.w, clutch.t, clutch.mode and
# clutch.power_dissipated (the slip heat).
format_version: 2
name: sdl_simple_clutch
blocks:
  ground: {type: MechanicalRotationalReference}
  drive_torque: {type: Constant, value: 50, unit: "N*m"}
  drive: {type: IdealTorqueSource}
  engine: {type: Inertia, inertia: 0.5, initial_velocity: 2000 rpm}
  clutch:
    type: DiskFrictionClutch
    effective_torque_radius: 100 mm
    number_of_friction_surfaces: 2
    engagement_piston_area: 0.002
    kinetic_friction_coefficient: 0.3
    static_friction_coefficient: 0.35
    engagement_threshold_pressure: 100
    clutch_velocity_tolerance: 1.0e-3
  load: {type: Inertia, inertia: 2, initial_velocity: 0}
  pressure: {type: Step, step_time: 0.1, initial_value: 0, final_value: 1.0e6, unit: Pa}
connections:
  - [drive_torque.out, drive.S]
  - [drive.C, ground.W]
  - [drive.R, engine.I, clutch.B]
  - [clutch.F, load.I]
  - [pressure.out, clutch.P]
simulation:
  stop_time: 1.6
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  fixed_step: 1.0e-3
  output_interval: 0.005
log: [engine.w, load.w, clutch.w, clutch.t, clutch.mode, clutch.power_dissipated, pressure.out]
