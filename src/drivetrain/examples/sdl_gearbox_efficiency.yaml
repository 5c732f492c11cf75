# Gearbox efficiency: sensors measure output power / input power of a 4:1 gear (90 % efficient)
# A speed-controlled motor runs up to 150 rad/s, holds, and runs down; through a Simple Gear
# (ratio 4, constant efficiency 0.9) it drives a flywheel with a viscous bearing. Torque and
# speed sensors on both shafts feed power signals p_in (motor to gear) and p_out (gear to load);
# efficiency.out is power out / power in in the direction of the power flow. Look at: 0.9
# while the motor accelerates or holds the flywheel, and again 0.9 while the decelerating
# flywheel drives the motor back (power flows from F to B, p_in and p_out negative);
# gear.power_dissipated = |p_in - p_out|.
# Variables: efficiency.out, p_in.out, p_out.out, gear.B.w, gear.power_dissipated.
format_version: 2
name: sdl_gearbox_efficiency
blocks:
  ground: {type: MechanicalRotationalReference}
  profile:
    type: TimeTable
    time: [0, 0.2, 0.6, 1.0, 1.2]
    values: [0, 150, 150, 0, 0]
    unit: rad/s
  motor: {type: IdealAngularVelocitySource, input_filter_time_constant: 0.005}
  torque_in: {type: IdealTorqueSensor}
  speed_in: {type: IdealRotationalMotionSensor}
  gear:
    type: SimpleGear
    follower_to_base_teeth_ratio: 4
    output_shaft_rotates: in_same_direction_as_input_shaft
    friction_model: constant_efficiency
    efficiency: 0.9
    follower_angular_velocity_threshold: 0.01
  torque_out: {type: IdealTorqueSensor}
  speed_out: {type: IdealRotationalMotionSensor}
  flywheel: {type: Inertia, inertia: 0.2, initial_velocity: 0}
  bearing: {type: RotationalDamper, damping_coefficient: 0.1}
  p_in: {type: Product, unit: W}
  p_out: {type: Product, unit: W}
  efficiency:
    type: Expression
    expression: "if(abs(u1) > 1, if(u1 > 0, u2/u1, u1/u2), 0)"
    inputs: 2
connections:
  - [profile.out, motor.S]
  - [motor.C, ground.W, speed_in.C, speed_out.C, bearing.C]
  - [motor.R, torque_in.R]
  - [torque_in.C, gear.B, speed_in.R]
  - [gear.F, torque_out.R]
  - [torque_out.C, flywheel.I, speed_out.R, bearing.R]
  - [torque_in.T, p_in.in1]
  - [speed_in.W, p_in.in2]
  - [torque_out.T, p_out.in1]
  - [speed_out.W, p_out.in2]
  - [p_in.out, efficiency.in1]
  - [p_out.out, efficiency.in2]
simulation:
  stop_time: 1.2
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  output_interval: 0.002
log: [gear.B.w, gear.F.w, gear.B.t, gear.F.t, gear.power_dissipated, p_in.out, p_out.out, efficiency.out]
