# Manual transmission: with the clutch pedal down the driver shifts from neutral into second gear; a double-sided synchronizer matches the speeds before its dog teeth engage, then the clutch is let in
# The car (1300 kg Vehicle Body, one Magic Formula tire per axle) rolls at 10 m/s, the gearbox
# is in neutral and the engine clutch is open: the input shaft (clutch disc and countershaft,
# 0.03 kg*m^2) turns at 1000 rpm, the engine at 2500 rpm. First (3.5) and second (2.0) gear
# wheels idle on the output shaft; the 1-2 Double-Sided Synchronizer sits between them (hub A
# = first, hub B = second). From 0.1 s the driver pushes the shift linkage towards second with
# a force rising to 800 N at 0.6 s: the linkage takes up the cone clearance (sync.position.P
# = 3 mm), the cone friction speeds the input shaft up until the second-gear wheel turns with
# the output shaft (sync.cone_b.mode 0 at about 0.46 s: input speed = 2.0 times output speed);
# only then (maximum engagement speed 10 rad/s) and once the push passes the detent's 650 N
# peak do the dog teeth go in (sync.dog_b.x beyond the clearance plus the tooth overlap). The
# driver lets go of the lever at 0.65-0.7 s and lets the clutch in from 0.7 s: it slips, locks,
# and from 0.9 s the throttle opens and the engine drives the car in second gear, engine speed
# = 2.0*3.9 times the wheel speed. Look at input.w, second_wheel.w, output.w, sync.*,
# clutch.mode, engine.w and body.v.
format_version: 2
name: sdl_manual_transmission
blocks:
  ground: {type: MechanicalRotationalReference}
  frame: {type: MechanicalTranslationalReference}
  throttle: {type: TimeTable, time: [0, 0.9, 1.1], values: [0.05, 0.05, 0.4]}
  engine:
    type: GenericEngine
    maximum_power: 110 kW
    speed_at_maximum_power: 5500 rpm
    maximum_speed: 6500 rpm
    stall_speed: 500 rpm
    inertia_type: specify_inertia_and_initial_velocity
    inertia: 0.2
    initial_velocity: 2500 rpm
  clutch:
    type: DiskFrictionClutch
    effective_torque_radius: 110 mm
    number_of_friction_surfaces: 2
    engagement_piston_area: 0.004
    kinetic_friction_coefficient: 0.3
    static_friction_coefficient: 0.35
    engagement_threshold_pressure: 1.0e4
  clutch_pressure: {type: TimeTable, time: [0, 0.7, 1.0], values: [0, 0, 1.0e6], unit: Pa}
  input: {type: Inertia, inertia: 0.03, initial_velocity: 1000 rpm}
  first_gear:
    type: SimpleGear
    follower_to_base_teeth_ratio: 3.5
    output_shaft_rotates: in_same_direction_as_input_shaft
  second_gear:
    type: SimpleGear
    follower_to_base_teeth_ratio: 2.0
    output_shaft_rotates: in_same_direction_as_input_shaft
  first_wheel: {type: Inertia, inertia: 0.004}
  second_wheel: {type: Inertia, inertia: 0.003}
  sync:
    type: DoubleSidedSynchronizer
    peak_force: 650
    maximum_engagement_speed: 10
  shift_force: {type: TimeTable, time: [0, 0.1, 0.6, 0.65, 0.7], values: [0, 0, 800, 800, 0], unit: N}
  shift: {type: IdealForceSource}
  output: {type: Inertia, inertia: 0.02, initial_velocity: 130}
  final_drive:
    type: SimpleGear
    follower_to_base_teeth_ratio: 3.9
    output_shaft_rotates: in_same_direction_as_input_shaft
  rear: &tire
    type: TireMagicFormula
    rated_vertical_load: 6000
    peak_longitudinal_force_at_rated_load: 6600
    slip_at_peak_force_at_rated_load: 10
    rolling_radius: 0.3
    inertia: specify_inertia_and_initial_velocity
    tire_inertia: 1.5
    initial_velocity: 33.333333333333336
  front: *tire
  body:
    type: VehicleBody
    mass: 1300
    number_of_wheels_per_axle: 1
    horizontal_distance_from_cg_to_front_axle: 1.3
    horizontal_distance_from_cg_to_rear_axle: 1.4
    cg_height_above_ground: 0.5
    frontal_area: 2.2
    drag_coefficient: 0.32
    initial_velocity: 10
  wind: {type: Constant, value: 0, unit: m/s}
  incline: {type: Constant, value: 0, unit: rad}
connections:
  - [throttle.out, engine.T]
  - [engine.B, ground.W]
  - [engine.F, clutch.B]
  - [clutch.F, input.I, first_gear.B, second_gear.B]
  - [clutch_pressure.out, clutch.P]
  - [first_gear.F, first_wheel.I, sync.HA]
  - [second_gear.F, second_wheel.I, sync.HB]
  - [sync.R, output.I, final_drive.B]
  - [shift_force.out, shift.S]
  - [shift.R, sync.S]
  - [shift.C, frame.V]
  - [final_drive.F, rear.A]
  - [rear.H, front.H, body.H]
  - [body.NR, rear.N]
  - [body.NF, front.N]
  - [wind.out, body.W]
  - [incline.out, body.beta]
simulation:
  stop_time: 1.5
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  fixed_step: 5.0e-4
  output_interval: 0.002
log: [engine.w, input.w, first_wheel.w, second_wheel.w, output.w, sync.cone_b.mode, sync.dog_b.mode, sync.cone_b.t, clutch.mode, clutch.t, rear.w, body.v, shift.f, sync.*]
