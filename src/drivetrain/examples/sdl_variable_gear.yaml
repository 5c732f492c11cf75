# Variable gear: a Variable Ratio Transmission shifts from 3:1 to 1:1 while a 100 N*m engine drives a damped load
# A constant 100 N*m torque drives an engine inertia (0.05 kg*m^2, drag 0.05 N*m/(rad/s)); a
# Variable Ratio Transmission (stiffness 30 kN*m/rad, damping 20 N*m/(rad/s) at the base)
# drives a load inertia (0.5 kg*m^2) with drag 5 N*m/(rad/s). Its ratio, read at port r, is 3
# until 1.2 s and ramps to 1 by 1.5 s. Look at: vrt.ratio, the follower turning at
# w_B / ratio, and the steady speeds w_B = T / (c_e + c_L / g^2): 165.1 rad/s (load 55.0) at
# g = 3, 19.8 rad/s at g = 1; vrt.t is the torque in the compliance at the base.
# Variables: engine.w (w_B), load.w, vrt.ratio, vrt.t.
format_version: 2
name: sdl_variable_gear
blocks:
  ground: {type: MechanicalRotationalReference}
  command: {type: Constant, value: 100, unit: "N*m"}
  engine_torque: {type: IdealTorqueSource}
  engine: {type: Inertia, inertia: 0.05, initial_velocity: 0}
  engine_drag: {type: RotationalDamper, damping_coefficient: 0.05}
  ratio:
    type: TimeTable
    time: [0, 1.2, 1.5, 2.3]
    values: [3, 3, 1, 1]
    interpolation: linear
  vrt:
    type: VariableRatioTransmission
    output_shaft_rotates: in_same_direction_as_input_shaft
    transmission_compliance_at_base: 30000
    transmission_damping_at_base: 20
    losses_model: no_losses
  load: {type: Inertia, inertia: 0.5, initial_velocity: 0}
  load_drag: {type: RotationalDamper, damping_coefficient: 5}
connections:
  - [command.out, engine_torque.S]
  - [engine_torque.C, ground.W, engine_drag.C, load_drag.C]
  - [engine_torque.R, engine.I, engine_drag.R, vrt.B]
  - [ratio.out, vrt.r]
  - [vrt.F, load.I, load_drag.R]
simulation:
  stop_time: 2.3
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  output_interval: 0.002
log: [vrt.ratio, engine.w, load.w, vrt.t, vrt.phi, vrt.B.t, vrt.F.t, vrt.power_dissipated]
