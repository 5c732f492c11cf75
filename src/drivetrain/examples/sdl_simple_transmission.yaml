# Two-speed transmission: two disk clutches select a 3:1 or a 1.5:1 gear pair between a speed-controlled motor and a load
# The input shaft turns at a controlled 1500 rpm (ideal velocity source). Two gear pairs are
# always in mesh with it (ratios 3 and 1.5, output in the same direction as the input); each
# pair's output wheel reaches the output shaft through its own disk clutch. Clutch 1 engages at
# 0.1-0.3 s: the load (2 kg*m^2, drag 0.5 N*m/(rad/s)) speeds up until clutch 1 locks at
# w_out = w_in/3. At 2.5-2.7 s clutch 1 is released while clutch 2 engages (a power shift):
# clutch 2 slips, then locks at w_out = w_in/1.5, and clutch 1 keeps slipping, open.
# Look at load.w, clutch1.mode, clutch2.mode, clutch1.t, clutch2.t and motor.t.
format_version: 2
name: sdl_simple_transmission
blocks:
  ground: {type: MechanicalRotationalReference}
  motor_speed: {type: Constant, value: 1500, unit: rpm}
  motor: {type: IdealAngularVelocitySource}
  gear1:
    type: SimpleGear
    follower_to_base_teeth_ratio: 3
    output_shaft_rotates: in_same_direction_as_input_shaft
  gear2:
    type: SimpleGear
    follower_to_base_teeth_ratio: 1.5
    output_shaft_rotates: in_same_direction_as_input_shaft
  clutch1: &clutch
    type: DiskFrictionClutch
    effective_torque_radius: 100 mm
    number_of_friction_surfaces: 2
    engagement_piston_area: 0.002
    kinetic_friction_coefficient: 0.3
    static_friction_coefficient: 0.35
    engagement_threshold_pressure: 1.0e4
  clutch2: *clutch
  load: {type: Inertia, inertia: 2, initial_velocity: 0}
  drag: {type: RotationalDamper, damping_coefficient: 0.5}
  pressure1:
    type: TimeTable
    time: [0, 0.1, 0.3, 2.5, 2.7]
    values: [0, 0, 8.0e5, 8.0e5, 0]
    unit: Pa
  pressure2:
    type: TimeTable
    time: [0, 2.5, 2.7]
    values: [0, 0, 8.0e5]
    unit: Pa
connections:
  - [motor_speed.out, motor.S]
  - [motor.C, ground.W, drag.C]
  - [motor.R, gear1.B, gear2.B]
  - [gear1.F, clutch1.B]
  - [gear2.F, clutch2.B]
  - [clutch1.F, clutch2.F, load.I, drag.R]
  - [pressure1.out, clutch1.P]
  - [pressure2.out, clutch2.P]
simulation:
  stop_time: 5
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  fixed_step: 1.0e-3
  output_interval: 0.01
log: [motor.R.w, load.w, clutch1.w, clutch2.w, clutch1.t, clutch2.t, clutch1.mode, clutch2.mode, motor.t, clutch1.power_dissipated, clutch2.power_dissipated]
