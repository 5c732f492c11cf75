# Limited slip differential: a friction clutch across the side shafts of an open differential limits and then stops the slip
# The driveshaft runs up to 300 rad/s; an open Differential (carrier to driveshaft teeth ratio
# 3) drives two wheels, wheel 1 with little grip (road drag 1 N*m/(rad/s)), wheel 2 with much
# more (10 N*m/(rad/s)); the Differential is built of a crown gear and two Sun-Planet Bevel
# gears (differential.gear.*, differential.bevel1.*, ...). A Disk Friction Clutch between the
# two side shafts is released until 0.6 s, pressed with 13.9 bar until 1.2 s (kinetic torque
# 0.12 * 6 * 0.1 m * 0.003 m^2 * 1.389e6 Pa = 300 N*m), and with 30 bar afterwards (static
# capacity 810 N*m).
# Look at: open, the torques are equal and wheel 1 spins at 181.8 rad/s (carrier 100 rad/s);
# with the clutch slipping, the slow wheel gets 2 * 300 N*m more torque than the fast one and
# wheel 1 turns at 127.3 rad/s; at 30 bar the clutch locks and both wheels turn at 100 rad/s.
# Variables: wheel1.w, wheel2.w, road1.t, road2.t, clutch.t, clutch.mode.
format_version: 2
name: sdl_limited_slip_differential
blocks:
  ground: {type: MechanicalRotationalReference}
  speed: {type: Ramp, start_time: 0, slope: 3000, initial_output: 0, unit: rad/s}
  limit: {type: Saturation, upper_limit: 300, lower_limit: 0}
  driveshaft: {type: IdealAngularVelocitySource, input_filter_time_constant: 0.02}
  differential:
    type: Differential
    crown_wheel_located: to_the_right_of_the_center_line
    carrier_to_driveshaft_teeth_ratio: 3
  pressure:
    type: TimeTable
    time: [0, 0.6, 1.2]
    values: [0, 1.389e+6, 3.0e+6]
    interpolation: zero_order_hold
    unit: Pa
  clutch:
    type: DiskFrictionClutch
    force_action_region: define_effective_radius
    effective_torque_radius: 100 mm
    number_of_friction_surfaces: 6
    engagement_piston_area: 0.003
    friction_model: fixed_kinetic_friction_coefficient
    kinetic_friction_coefficient: 0.12
    static_friction_coefficient: 0.15
    clutch_velocity_tolerance: 0.01
    engagement_threshold_pressure: 100
    initial_state: unlocked
  wheel1: {type: Inertia, inertia: 0.05, initial_velocity: 0}
  wheel2: {type: Inertia, inertia: 0.05, initial_velocity: 0}
  road1: {type: RotationalDamper, damping_coefficient: 1}
  road2: {type: RotationalDamper, damping_coefficient: 10}
connections:
  - [speed.out, limit.in]
  - [limit.out, driveshaft.S]
  - [driveshaft.C, ground.W, road1.C, road2.C]
  - [driveshaft.R, differential.D]
  - [differential.S1, clutch.B, wheel1.I, road1.R]
  - [differential.S2, clutch.F, wheel2.I, road2.R]
  - [pressure.out, clutch.P]
simulation:
  stop_time: 1.8
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  output_interval: 0.002
log: [differential.gear.B.w, differential.gear.F.w, wheel1.w, wheel2.w, road1.t, road2.t, clutch.t, clutch.w, clutch.mode, clutch.power_dissipated]
