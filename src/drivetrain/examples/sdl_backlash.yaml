# Gear with backlash: a 2:1 simple gear drives a load through a 1 degree dead band (hard stop)
# An oscillating motor speed (sine, 20 rad/s amplitude, 1 Hz) drives a Simple Gear (ratio 2);
# the follower meets the load shaft only through a Rotational Hard Stop with +/-0.5 deg of
# play, the backlash of the mesh. Look at: backlash.phi (the play taken up, limited to about
# +/-0.5 deg), the load standing still until the follower has crossed the gap (first contact at
# t = acos(1 - 2*pi*f*g*b/A)/(2*pi*f) = 16.7 ms), the contact torque backlash.t, and the knocks
# (contact events) each time the motion reverses.
# Variables: gear.F.w, load.w, backlash.phi, backlash.t.
format_version: 2
name: sdl_backlash
blocks:
  ground: {type: MechanicalRotationalReference}
  speed: {type: Sine, amplitude: 20, frequency: 1, unit: rad/s}
  motor: {type: IdealAngularVelocitySource}
  gear:
    type: SimpleGear
    follower_to_base_teeth_ratio: 2
    output_shaft_rotates: in_opposite_direction_to_input_shaft
  backlash:
    type: RotationalHardStop
    upper_bound: 0.5 deg
    lower_bound: -0.5 deg
    contact_stiffness: 1.0e+4
    contact_damping: 5
    contact_law: no_pull
  load: {type: Inertia, inertia: 0.05, initial_velocity: 0}
  bearing: {type: RotationalDamper, damping_coefficient: 0.5}
connections:
  - [speed.out, motor.S]
  - [motor.C, ground.W]
  - [motor.R, gear.B]
  - [gear.F, backlash.R]
  - [backlash.C, load.I, bearing.R]
  - [bearing.C, ground.W]
simulation:
  stop_time: 1
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  max_step: 0.005
  output_interval: 0.001
log: [gear.B.w, gear.F.w, load.w, backlash.phi, backlash.t, backlash.power_dissipated]
