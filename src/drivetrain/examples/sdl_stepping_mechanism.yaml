# Stepping mechanism: a rocking crank ratchets a leadscrew through one-way clutches and lifts a 10 kg load in steps
# The crank oscillates (speed 20 sin(2 pi 2 t) rad/s) and rocks a lever through a stiff arm
# (spring 500 N*m/rad with damping). A Unidirectional Clutch passes only the lever's
# forward strokes to the screw of a Leadscrew (lead 5 mm); a second Unidirectional Clutch, its
# hub on the housing, stops the screw from turning back under the weight of the 10 kg nut
# carriage (98.1 N). Look at: the screw turning forward in every forward stroke and standing
# still in every return stroke (drive.mode and hold.mode alternate), and the load rising in
# steps of lead * (2 * 20 / (2 pi 2)) / (2 pi) = 2.53 mm per cycle, never going down.
# (The arm is compliant, as a real linkage is. With the speed source directly on the drive
# clutch both one-way locks fix the same motion at the reversals; drivetrain then lets go the
# one whose slip is driven in its free direction, so that variant ratchets the same way.)
# Variables: screw.w, load.x (the steps), drive.mode, hold.mode.
format_version: 2
name: sdl_stepping_mechanism
blocks:
  ground: {type: MechanicalRotationalReference}
  floor: {type: MechanicalTranslationalReference}
  stroke: {type: Sine, amplitude: 20, frequency: 2, unit: rad/s}
  crank: {type: IdealAngularVelocitySource}
  arm: {type: RotationalSpring, spring_rate: 500}
  arm_damping: {type: RotationalDamper, damping_coefficient: 1}
  lever: {type: Inertia, inertia: 1.0e-2, initial_velocity: 0}
  drive:
    type: UnidirectionalClutch
    transmission_direction: from_hub_to_ring_for_positive_rotation
    initial_state: unlocked
  hold:
    type: UnidirectionalClutch
    transmission_direction: from_hub_to_ring_for_positive_rotation
    initial_state: unlocked
  screw: {type: Inertia, inertia: 1.0e-4, initial_velocity: 0}
  leadscrew:
    type: Leadscrew
    screw_lead: 5 mm
    screw_helix_type: right_hand
    friction_model: no_friction_losses
  load: {type: Mass, mass: 10, initial_velocity: 0}
  weight: {type: Constant, value: -98.1, unit: N}
  gravity: {type: IdealForceSource}
connections:
  - [stroke.out, crank.S]
  - [crank.C, ground.W, hold.H]
  - [crank.R, arm.R, arm_damping.R]
  - [arm.C, arm_damping.C, lever.I, drive.H]
  - [drive.R, hold.R, screw.I, leadscrew.S]
  - [leadscrew.N, load.M, gravity.R]
  - [gravity.C, floor.V]
  - [weight.out, gravity.S]
simulation:
  stop_time: 1.5
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  output_interval: 0.002
log: [crank.w, lever.w, screw.w, screw.phi, load.v, load.x, drive.mode, hold.mode, drive.t, hold.t, leadscrew.S.t]
