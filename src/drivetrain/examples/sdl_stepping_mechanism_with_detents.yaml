# Stepping mechanism with detents: a rope drum winds a carriage forward one 25 mm notch per step; ball detents hold it
# A stepper turns the drum (Rope Drum, radius 50 mm) at 2 rad/s for 0.25 s every 0.5 s, so each
# step winds in 0.05 m * 2 rad/s * 0.25 s = 25 mm of rope. Rope end A pulls a 0.5 kg carriage
# through the rope's elasticity (spring 2000 N/m, preloaded by the 2 N return force of a spring
# that pulls the carriage back). Ball detents (Translational Detent, peak force 10 N, notch
# width 24 mm) sit every 25 mm at 0, 25, 50 and 75 mm along the rail.
# Look at: carriage.x stepping 0 -> 25 -> 50 -> 75 mm and coming to rest in each notch centre,
# the detent forces detent_*.f pulling it in, drum.tension_a staying positive (2 N at rest).
format_version: 2
name: sdl_stepping_mechanism_with_detents
blocks:
  ground: {type: MechanicalRotationalReference}
  rail: {type: MechanicalTranslationalReference}
  steps: {type: Pulse, amplitude: 2, period: 0.5, pulse_width: 50, phase_delay: 0.1, unit: rad/s}
  stepper: {type: IdealAngularVelocitySource, input_filter_time_constant: 0.01}
  drum:
    type: RopeDrum
    drum_radius: 50 mm
    rope_windup_type: ends_move_in_opposite_direction
    bearing_viscous_friction_coefficient: 0.001
  rope: {type: TranslationalSpring, spring_rate: 2000, initial_deformation: 6 mm}
  rope_damping: {type: TranslationalDamper, damping_coefficient: 2}
  carriage: {type: Mass, mass: 0.5, initial_velocity: 0}
  return_force: {type: Constant, value: -12, unit: N}
  return_spring: {type: IdealForceSource}
  detent_0: &detent
    type: TranslationalDetent
    parameterization: by_peak_force_and_notch_width
    peak_force: 10
    notch_width: 24 mm
    initial_relative_position: 0 mm
    viscous_friction_coefficient: 5
    friction_to_peak_force_ratio: 0.02
    friction_velocity_threshold: 0.05
  detent_25: {<<: *detent, initial_relative_position: -25 mm}
  detent_50: {<<: *detent, initial_relative_position: -50 mm}
  detent_75: {<<: *detent, initial_relative_position: -75 mm}
connections:
  - [steps.out, stepper.S]
  - [stepper.C, ground.W]
  - [stepper.R, drum.S]
  - [drum.A, rope.R, rope_damping.R]
  - [rope.C, rope_damping.C, carriage.M, return_spring.R, detent_0.R, detent_25.R, detent_50.R, detent_75.R]
  - [return_force.out, return_spring.S]
  - [return_spring.C, rail.V, detent_0.C, detent_25.C, detent_50.C, detent_75.C]
simulation:
  stop_time: 1.55
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  max_step: 0.01
  output_interval: 0.002
log: [drum.w, drum.A.v, carriage.x, carriage.v, rope.f, drum.tension_a, detent_0.f, detent_25.f, detent_50.f, detent_75.f]
