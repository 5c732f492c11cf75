# Torsen differential: worm-gear friction biases torque to the slower wheel by 1/(0.7*0.5) = 2.86
# The driveshaft runs up to 300 rad/s in 0.1 s; a crown-wheel Simple Gear (ratio 3) drives the
# differential carrier. Each side shaft ends in a sun (worm wheel) meshing with a worm whose axle
# sits in the carrier (Sun-Planet Worm Gear, worm-to-gear efficiency 0.7, gear-to-worm
# efficiency 0.5); the two worms are geared to each other by an ideal 1:1 spur pair (a Simple
# Gear, counter-rotating; the worm port speeds are spins in the carrier), which gives the
# open-differential kinematics w_C = (w_S1 + w_S2)/2.
# Wheel 1 has little grip (road drag 1 N*m/(rad/s)), wheel 2 much more (10 N*m/(rad/s)).
# Look at: the torque bias ratio T2/T1 = road2.t/road1.t = 1/(0.7*0.5) = 2.857 while the
# wheels (wheel1.w, wheel2.w; the carrier crown.F.w) turn at different speeds; an open
# differential would share the torque 1:1 and let wheel 1 spin at 1.82 times the carrier speed
# instead of 2/(1 + 2.857/10) = 1.556 times.
format_version: 2
name: sdl_torsen_differential
blocks:
  ground: {type: MechanicalRotationalReference}
  speed: {type: Ramp, start_time: 0, slope: 3000, initial_output: 0, unit: rad/s}
  limit: {type: Saturation, upper_limit: 300, lower_limit: 0}
  driveshaft: {type: IdealAngularVelocitySource, input_filter_time_constant: 0.02}
  crown:
    type: SimpleGear
    follower_to_base_teeth_ratio: 3
    output_shaft_rotates: in_same_direction_as_input_shaft
  worm1: &worm
    type: SunPlanetWormGear
    gear_ratio: 10
    worm_thread_type: right_handed
    friction_model: constant_efficiency
    friction_parametrization: efficiencies
    worm_gear_efficiency: 0.7
    gear_worm_efficiency: 0.5
    angular_velocity_threshold: 0.01
  worm2: *worm
  coupling:
    type: SimpleGear
    follower_to_base_teeth_ratio: 1
    output_shaft_rotates: in_opposite_direction_to_input_shaft
  wheel1: {type: Inertia, inertia: 0.05, initial_velocity: 0}
  wheel2: {type: Inertia, inertia: 0.05, initial_velocity: 0}
  road1: {type: RotationalDamper, damping_coefficient: 1}
  road2: {type: RotationalDamper, damping_coefficient: 10}
connections:
  - [speed.out, limit.in]
  - [limit.out, driveshaft.S]
  - [driveshaft.C, ground.W, road1.C, road2.C]
  - [driveshaft.R, crown.B]
  - [crown.F, worm1.C, worm2.C]
  - [worm1.W, coupling.B]
  - [worm2.W, coupling.F]
  - [worm1.S, wheel1.I, road1.R]
  - [worm2.S, wheel2.I, road2.R]
simulation:
  stop_time: 1
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  output_interval: 0.002
log: [crown.F.w, wheel1.w, wheel2.w, worm1.W.w, worm2.W.w, worm1.S.t, worm2.S.t, road1.t, road2.t, worm1.power_dissipated, worm2.power_dissipated]
