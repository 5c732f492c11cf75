# Simple gear: a 10 N*m motor torque through a 3:1 reduction spins up a damped load to 15 rad/s
# A torque step of 10 N*m at t = 0.1 s accelerates a small motor inertia that drives a load
# inertia through a Simple Gear (follower to base teeth ratio 3, shafts counter-rotating).
# Look at: gear.F.w = -gear.B.w / 3 at every instant (opposite directions), the load torque
# -gear.F.t three times the motor torque, and the load speed settling at 3 * 10 / 2 = 15 rad/s
# (viscous bearing 2 N*m/(rad/s)) with time constant (0.5 + 3^2 * 0.01) / 2 = 0.295 s.
format_version: 2
name: sdl_simple_gear
blocks:
  ground: {type: MechanicalRotationalReference}
  command: {type: Step, step_time: 0.1, initial_value: 0, final_value: 10, unit: "N*m"}
  motor_torque: {type: IdealTorqueSource}
  motor: {type: Inertia, inertia: 0.01, initial_velocity: 0}
  gear:
    type: SimpleGear
    follower_to_base_teeth_ratio: 3
    output_shaft_rotates: in_opposite_direction_to_input_shaft
    friction_model: no_meshing_losses
  load: {type: Inertia, inertia: 0.5, initial_velocity: 0}
  bearing: {type: RotationalDamper, damping_coefficient: 2}
connections:
  - [command.out, motor_torque.S]
  - [motor_torque.C, ground.W]
  - [motor_torque.R, motor.I, gear.B]
  - [gear.F, load.I, bearing.R]
  - [bearing.C, ground.W]
simulation:
  stop_time: 2.5
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  output_interval: 0.005
log: [motor.w, load.w, gear.B.t, gear.F.t, gear.power_dissipated, bearing.t]
