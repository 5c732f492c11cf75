# Epicyclic gearbox: two Ring-Planet gears on a stepped planet make a 7:1 reduction, about 81 % efficient
# The carrier is driven at 150 rad/s; it carries stepped planets whose two gear wheels mesh with
# two rings: ring 1 (60 teeth on a 20-tooth planet step) is held, ring 2 (63 teeth on an
# 18-tooth step) drives a damped load. Each mesh has an ordinary efficiency of 0.98.
# Look at: mesh2.R.w (ring 2, the load) = mesh1.C.w (the carrier) * (1 - (60/20)/(63/18))
# = mesh1.C.w / 7, and the efficiency (load power / carrier power) of
# (1 - r1/r2) / (1 - 0.98^2 r1/r2) = 0.81 with r1/r2 = 6/7:
# most of the power circulates inside the gear set, so small mesh losses add up.
format_version: 2
name: sdl_epicyclic_gearbox
blocks:
  ground: {type: MechanicalRotationalReference}
  speed: {type: Ramp, start_time: 0, slope: 1500, initial_output: 0, unit: rad/s}
  limit: {type: Saturation, upper_limit: 150, lower_limit: 0}
  motor: {type: IdealAngularVelocitySource, input_filter_time_constant: 0.01}
  mesh1:
    type: RingPlanet
    ring_to_planet_teeth_ratio: 3
    friction_model: constant_efficiency
    ordinary_efficiency: 0.98
    planet_carrier_velocity_threshold: 0.01
  mesh2:
    type: RingPlanet
    ring_to_planet_teeth_ratio: 3.5
    friction_model: constant_efficiency
    ordinary_efficiency: 0.98
    planet_carrier_velocity_threshold: 0.01
  load: {type: Inertia, inertia: 0.5, initial_velocity: 0}
  brake: {type: RotationalDamper, damping_coefficient: 5}
connections:
  - [speed.out, limit.in]
  - [limit.out, motor.S]
  - [motor.C, ground.W, mesh1.R, brake.C]
  - [motor.R, mesh1.C, mesh2.C]
  - [mesh1.P, mesh2.P]
  - [mesh2.R, load.I, brake.R]
simulation:
  stop_time: 1
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  output_interval: 0.002
log: [mesh1.C.w, mesh1.P.w, mesh2.R.w, mesh1.C.t, mesh2.C.t, mesh2.R.t, mesh1.R.t, mesh1.power_dissipated, mesh2.power_dissipated]
