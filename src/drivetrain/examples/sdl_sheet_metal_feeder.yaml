# Sheet metal feeder: an indexing servo moves the feed roll through a Chain Drive with slack; the sheet advances in steps
# A servo holds sprocket A (80 mm pitch radius) on a trapezoidal speed profile: two index moves
# (0.1 s ramps, 0.3 s at 100 rpm), separated by dwells. A roller chain with 10 mm slack
# drives sprocket B (40 mm, ratio 2), which carries the feed roll (0.02 kg*m^2, 50 mm radius) that pushes the
# 10 kg sheet over its guides (viscous drag 400 N/(m/s)). At the start of each move the
# chain first takes up its slack (chain.mode goes from 0 to 1, an event), then the roll turns at
# twice the sprocket A speed, the sheet moves at 0.05*2*w_A = 1.05 m/s and the chain carries
# the guide drag, |chain.f| = 400*1.05*0.05/0.04 = 524 N. When the servo decelerates, the roll
# runs ahead into the slack (chain.mode back to 0) and the drag stops it. Each index feeds
# 0.05*2*(angle of A), 0.419 m, less the slack that is taken up. Look
# at servo.R.w, roll.w, sheet.v, sheet.x, chain.x, chain.f and chain.mode.
format_version: 2
name: sdl_sheet_metal_feeder
blocks:
  ground: {type: MechanicalRotationalReference}
  bed: {type: MechanicalTranslationalReference}
  profile:
    type: TimeTable
    time: [0, 0.1, 0.2, 0.5, 0.6, 1.0, 1.1, 1.4, 1.5, 2.0]
    values: [0, 0, 100, 100, 0, 0, 100, 100, 0, 0]
    unit: rpm
  servo: {type: IdealAngularVelocitySource}
  chain:
    type: ChainDrive
    sprocket_a_pitch_radius: 80 mm
    sprocket_b_pitch_radius: 40 mm
    chain_slack_length: 10 mm
    chain_stiffness: 2.0e5
    chain_damping: 200
  roll: {type: Inertia, inertia: 0.02, initial_velocity: 0}
  contact: {type: WheelAndAxle, wheel_radius: 0.05, mounting: axle_up}
  sheet: {type: Mass, mass: 10, initial_velocity: 0}
  guides: {type: TranslationalDamper, damping_coefficient: 400}
connections:
  - [profile.out, servo.S]
  - [servo.C, ground.W]
  - [servo.R, chain.A]
  - [chain.B, roll.I, contact.A]
  - [contact.P, sheet.M, guides.R]
  - [guides.C, bed.V]
simulation:
  stop_time: 2
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  fixed_step: 5.0e-4
  output_interval: 0.002
log: [servo.R.w, servo.t, roll.w, sheet.v, sheet.x, chain.x, chain.v, chain.f, chain.mode, chain.power_dissipated]
