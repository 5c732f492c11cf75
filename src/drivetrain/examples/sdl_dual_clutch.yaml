# Dual-clutch transmission launches a car in first gear and power-shifts to second by handing the torque from the odd clutch to the even clutch
# A 150 kW Generic Engine drives two input shafts through two disk clutches: the odd clutch
# carries first gear (3.2), the even clutch second gear (1.9); both gears drive one output shaft,
# a final drive (3.7) and the driven (rear) Magic Formula tire of a 1300 kg Vehicle Body (one
# wheel per axle: each tire stands for an axle). The odd clutch engages from rest (launch): it
# slips until the engine speed equals 3.2*3.7 times the wheel speed, then locks. At 2.5 s the
# shift overlaps the two clutches for 0.3 s: the odd clutch opens while the even clutch takes
# over, slips and locks at the second-gear ratio; the engine speed drops by the step 1.9/3.2.
# Look at engine.w, out_shaft.w, odd_clutch.mode, even_clutch.mode, the clutch torques,
# body.v and rear.S (tire slip).
format_version: 2
name: sdl_dual_clutch
blocks:
  ground: {type: MechanicalRotationalReference}
  throttle: {type: TimeTable, time: [0, 0.5], values: [0.15, 0.35]}
  engine:
    type: GenericEngine
    maximum_power: 150 kW
    speed_at_maximum_power: 4500 rpm
    maximum_speed: 6000 rpm
    stall_speed: 500 rpm
    inertia_type: specify_inertia_and_initial_velocity
    inertia: 0.2
    initial_velocity: 1200 rpm
  odd_clutch: &clutch
    type: DiskFrictionClutch
    effective_torque_radius: 120 mm
    number_of_friction_surfaces: 2
    engagement_piston_area: 0.003
    kinetic_friction_coefficient: 0.3
    static_friction_coefficient: 0.35
    engagement_threshold_pressure: 1.0e4
  even_clutch: *clutch
  odd_shaft: {type: Inertia, inertia: 0.01}
  even_shaft: {type: Inertia, inertia: 0.01}
  first_gear:
    type: SimpleGear
    follower_to_base_teeth_ratio: 3.2
    output_shaft_rotates: in_same_direction_as_input_shaft
    friction_model: constant_efficiency
    efficiency: 0.97
  second_gear:
    type: SimpleGear
    follower_to_base_teeth_ratio: 1.9
    output_shaft_rotates: in_same_direction_as_input_shaft
    friction_model: constant_efficiency
    efficiency: 0.97
  out_shaft: {type: Inertia, inertia: 0.05}
  final_drive:
    type: SimpleGear
    follower_to_base_teeth_ratio: 3.7
    output_shaft_rotates: in_same_direction_as_input_shaft
  rear: &tire
    type: TireMagicFormula
    rated_vertical_load: 6000
    peak_longitudinal_force_at_rated_load: 6600
    slip_at_peak_force_at_rated_load: 10
    rolling_radius: 0.3
    inertia: specify_inertia_and_initial_velocity
    tire_inertia: 1.5
    initial_velocity: 0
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
  wind: {type: Constant, value: 0, unit: m/s}
  incline: {type: Constant, value: 0, unit: rad}
  odd_pressure:
    type: TimeTable
    time: [0, 1.0, 2.5, 2.8]
    values: [1.0e5, 1.2e6, 1.2e6, 0]
    unit: Pa
  even_pressure:
    type: TimeTable
    time: [0, 2.5, 2.8]
    values: [0, 0, 1.2e6]
    unit: Pa
connections:
  - [throttle.out, engine.T]
  - [engine.B, ground.W]
  - [engine.F, odd_clutch.B, even_clutch.B]
  - [odd_clutch.F, odd_shaft.I, first_gear.B]
  - [even_clutch.F, even_shaft.I, second_gear.B]
  - [first_gear.F, second_gear.F, out_shaft.I, final_drive.B]
  - [final_drive.F, rear.A]
  - [rear.H, front.H, body.H]
  - [body.NR, rear.N]
  - [body.NF, front.N]
  - [wind.out, body.W]
  - [incline.out, body.beta]
  - [odd_pressure.out, odd_clutch.P]
  - [even_pressure.out, even_clutch.P]
simulation:
  stop_time: 4.5
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  fixed_step: 1.0e-3
  output_interval: 0.01
log: [engine.w, odd_shaft.w, even_shaft.w, out_shaft.w, odd_clutch.t, even_clutch.t, odd_clutch.mode, even_clutch.mode, odd_clutch.power_dissipated, even_clutch.power_dissipated, rear.w, rear.S, body.v, body.NR, engine.t]
