# Complete vehicle: engine, torque converter with lock-up clutch, gearbox, open differential, four Magic Formula tires and a vehicle body
# A 150 kW Generic Engine (idling at 800 rpm) drives a torque converter; a lock-up disk clutch
# in parallel with it bridges impeller and turbine once engaged. The turbine drives a gearbox in
# second gear (ratio 2.1, 97 % efficient) and an open differential (final drive 3.6) whose side
# shafts turn the two rear tires; the front tires roll free. A 1500 kg Vehicle Body carries the
# axle loads (with load transfer) and the aerodynamic drag. The throttle opens to 0.6 at 0.2 s;
# the converter multiplies the engine torque while its speed ratio is low (torque ratio near 2
# at stall; beyond the last table point it fades to no torque at speed ratio 1), the car
# accelerates, and at 4 s the lock-up clutch engages and locks: turbine and
# engine then turn together. Look at engine.w, converter.speed_ratio, converter.torque_ratio,
# lockup.mode, differential side-shaft speeds, body.v, body.NF and body.NR, rear_left.S.
format_version: 2
name: sdl_vehicle
blocks:
  ground: {type: MechanicalRotationalReference}
  throttle: {type: TimeTable, time: [0, 0.2, 0.5], values: [0.05, 0.05, 0.6]}
  engine:
    type: GenericEngine
    maximum_power: 150 kW
    speed_at_maximum_power: 4500 rpm
    maximum_speed: 6000 rpm
    stall_speed: 500 rpm
    inertia_type: specify_inertia_and_initial_velocity
    inertia: 0.25
    initial_velocity: 800 rpm
  converter:
    type: TorqueConverter
    speed_ratio_vector: [0, 0.2, 0.4, 0.6, 0.7, 0.8, 0.87, 0.92, 0.95]
    torque_ratio_vector: [2, 1.8, 1.6, 1.4, 1.3, 1.2, 1.1, 1, 0.98]
    capacity_factor_vector: [12, 12.2, 12.5, 13, 13.5, 14.5, 16, 18.5, 22]
  lockup:
    type: DiskFrictionClutch
    effective_torque_radius: 110 mm
    number_of_friction_surfaces: 2
    engagement_piston_area: 0.01
    kinetic_friction_coefficient: 0.3
    static_friction_coefficient: 0.35
    engagement_threshold_pressure: 1.0e4
  lockup_pressure: {type: TimeTable, time: [0, 4.0, 4.3], values: [0, 0, 8.0e5], unit: Pa}
  turbine: {type: Inertia, inertia: 0.05}
  gearbox:
    type: SimpleGear
    follower_to_base_teeth_ratio: 2.1
    output_shaft_rotates: in_same_direction_as_input_shaft
    friction_model: constant_efficiency
    efficiency: 0.97
  differential:
    type: Differential
    carrier_to_driveshaft_teeth_ratio: 3.6
  rear_left: &tire
    type: TireMagicFormula
    rated_vertical_load: 3500
    peak_longitudinal_force_at_rated_load: 3800
    slip_at_peak_force_at_rated_load: 10
    rolling_radius: 0.31
    inertia: specify_inertia_and_initial_velocity
    tire_inertia: 1.0
    initial_velocity: 0
  rear_right: *tire
  front_left: *tire
  front_right: *tire
  body:
    type: VehicleBody
    mass: 1500
    number_of_wheels_per_axle: 2
    horizontal_distance_from_cg_to_front_axle: 1.3
    horizontal_distance_from_cg_to_rear_axle: 1.5
    cg_height_above_ground: 0.55
    frontal_area: 2.3
    drag_coefficient: 0.32
  wind: {type: Constant, value: 0, unit: m/s}
  incline: {type: Constant, value: 0, unit: rad}
connections:
  - [throttle.out, engine.T]
  - [engine.B, ground.W]
  - [engine.F, converter.I, lockup.B]
  - [converter.T, lockup.F, turbine.I, gearbox.B]
  - [lockup_pressure.out, lockup.P]
  - [gearbox.F, differential.D]
  - [differential.S1, rear_left.A]
  - [differential.S2, rear_right.A]
  - [rear_left.H, rear_right.H, front_left.H, front_right.H, body.H]
  - [body.NR, rear_left.N, rear_right.N]
  - [body.NF, front_left.N, front_right.N]
  - [wind.out, body.W]
  - [incline.out, body.beta]
simulation:
  stop_time: 6
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  fixed_step: 1.0e-3
  output_interval: 0.01
log: [engine.w, engine.t, turbine.w, converter.speed_ratio, converter.torque_ratio, converter.impeller_torque, converter.turbine_torque, lockup.mode, lockup.t, gearbox.F.w, rear_left.w, rear_right.w, front_left.w, body.v, body.NF, body.NR, rear_left.S, rear_left.f]
