# Four-wheel drive: an engine and torque converter drive both axles through an open center differential; Magic Formula tires in front, friction-parameterized tires at the rear
# A 150 kW Generic Engine (idling at 800 rpm) drives a torque converter; the turbine drives a
# gearbox (ratio 2.5, 97 % efficient) and a transfer case, an open center Differential (ratio 1)
# whose side shafts are the front and rear propeller shafts (torque sensors front_shaft and
# rear_shaft). Each propeller shaft drives an open axle Differential (final drive 3.6) and two
# tires: Tire (Magic Formula) in front, Tire (Friction Parameterized) at the rear. A 1600 kg
# Vehicle Body carries the axle loads, with load transfer to the rear while accelerating.
# The throttle opens to 0.6 at 0.2 s. Look at: front_shaft.T = rear_shaft.T at every instant
# (an open center differential splits the torque 50:50), gearbox.F.w = (front_shaft.R.w +
# rear_shaft.R.w)/2 and front_shaft.R.w = 1.8*(front_left.w + front_right.w), the converter's
# torque ratio near 2 at launch, body.NF and body.NR (2*(NF + NR) = m g), body.v, engine.w.
format_version: 2
name: sdl_4wd_dynamics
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
  turbine: {type: Inertia, inertia: 0.05}
  gearbox:
    type: SimpleGear
    follower_to_base_teeth_ratio: 2.5
    output_shaft_rotates: in_same_direction_as_input_shaft
    friction_model: constant_efficiency
    efficiency: 0.97
  center: {type: Differential, carrier_to_driveshaft_teeth_ratio: 1}
  front_shaft: {type: IdealTorqueSensor}
  rear_shaft: {type: IdealTorqueSensor}
  front_differential: {type: Differential, carrier_to_driveshaft_teeth_ratio: 3.6}
  rear_differential: {type: Differential, carrier_to_driveshaft_teeth_ratio: 3.6}
  front_left: &front_tire
    type: TireMagicFormula
    rated_vertical_load: 4000
    peak_longitudinal_force_at_rated_load: 4200
    slip_at_peak_force_at_rated_load: 10
    rolling_radius: 0.32
    inertia: specify_inertia_and_initial_velocity
    tire_inertia: 1.2
    initial_velocity: 0
  front_right: *front_tire
  rear_left: &rear_tire
    type: TireFrictionParameterized
    rolling_radius: 0.32
    static_friction_coefficient: 0.9
    kinetic_friction_coefficient: 0.7
    inertia: specify_inertia_and_initial_velocity
    tire_inertia: 1.2
    initial_velocity: 0
    initial_traction_state: tire_is_initially_in_traction
  rear_right: *rear_tire
  body:
    type: VehicleBody
    mass: 1600
    number_of_wheels_per_axle: 2
    horizontal_distance_from_cg_to_front_axle: 1.3
    horizontal_distance_from_cg_to_rear_axle: 1.4
    cg_height_above_ground: 0.6
    frontal_area: 2.6
    drag_coefficient: 0.38
  wind: {type: Constant, value: 0, unit: m/s}
  incline: {type: Constant, value: 0, unit: rad}
connections:
  - [throttle.out, engine.T]
  - [engine.B, ground.W]
  - [engine.F, converter.I]
  - [converter.T, turbine.I, gearbox.B]
  - [gearbox.F, center.D]
  - [center.S1, front_shaft.R]
  - [front_shaft.C, front_differential.D]
  - [center.S2, rear_shaft.R]
  - [rear_shaft.C, rear_differential.D]
  - [front_differential.S1, front_left.A]
  - [front_differential.S2, front_right.A]
  - [rear_differential.S1, rear_left.A]
  - [rear_differential.S2, rear_right.A]
  - [front_left.H, front_right.H, rear_left.H, rear_right.H, body.H]
  - [body.NF, front_left.N, front_right.N]
  - [body.NR, rear_left.N, rear_right.N]
  - [wind.out, body.W]
  - [incline.out, body.beta]
simulation:
  stop_time: 3
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  fixed_step: 1.0e-3
  output_interval: 0.01
log: [engine.w, turbine.w, converter.speed_ratio, converter.torque_ratio, converter.impeller_torque, converter.turbine_torque, gearbox.F.w, front_shaft.T, rear_shaft.T, front_shaft.R.w, rear_shaft.R.w, front_left.w, front_right.w, front_left.S, rear_left.S, body.v, body.NF, body.NR]
