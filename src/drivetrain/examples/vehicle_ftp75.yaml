# A car follows the FTP-75 drive cycle: a driver tracks the cycle speed with accelerator and brake
# A 1500 kg car (drag coefficient 0.3, 2.2 m^2) rolls on a 0.31 m wheel. A Longitudinal Driver
# compares the FTP-75 speed (DriveCycle) with the car's speed and commands the accelerator and
# the brake. The accelerator sets the traction torque at the axle (up to 2400 N*m: an engine of
# about 300 N*m through an overall ratio of 8.2); the brake applies up to 5000 N*m against the
# wheel's rotation. The engine map is the affine ("Willans") fuel line: fuel power =
# (engine power + friction torque 20 N*m * engine speed) / 0.36 indicated efficiency, the engine
# turning at 8.2 times the wheel speed but never below 800 rpm idle, no fuel while the driver
# brakes or coasts above idle (fuel cut-off), gasoline at 43 MJ/kg. Look at: driver.error (the
# tracking error, m/s), body.V against cycle.out, wheel_energy.out (traction energy at the
# wheels, J) and fuel.out (fuel burnt, kg); over the 1874 s cycle the car covers 17.77 km.
format_version: 2
name: vehicle_ftp75
blocks:
  cycle: {type: DriveCycle, cycle: ftp75}
  driver:
    type: LongitudinalDriver
    proportional_gain: 20
    integral_gain: 4
    feed_forward_gain: 0.2
    nominal_speed: 30
  traction: {type: Gain, gain: 2400, unit: "N*m"}
  drive: {type: IdealTorqueSource}
  brake_torque:
    type: Expression
    expression: "-5000*u1*tanh(u2/0.5)"
    unit: "N*m"
  brake: {type: IdealTorqueSource}
  wheel: {type: Inertia, inertia: 3.0}
  tire: {type: TireSimple, rolling_radius: 0.31}
  body:
    type: VehicleBody
    mass: 1500
    number_of_wheels_per_axle: 2
    horizontal_distance_from_cg_to_front_axle: 1.2
    horizontal_distance_from_cg_to_rear_axle: 1.5
    cg_height_above_ground: 0.5
    frontal_area: 2.2
    drag_coefficient: 0.3
  rolling_resistance: {type: TranslationalDamper, damping_coefficient: 10}
  ground_road: {type: MechanicalTranslationalReference}
  ground: {type: MechanicalRotationalReference}
  wind: {type: Constant, value: 0, unit: m/s}
  incline: {type: Constant, value: 0, unit: rad}
  wheel_sensor: {type: IdealRotationalMotionSensor}
  axle_torque: {type: IdealTorqueSensor}
  # traction power at the wheels (W) and its energy (J)
  wheel_power: {type: Expression, expression: "max(u1*u2, 0)", unit: W}
  wheel_energy: {type: Integrator, unit: J}
  # the engine map: fuel mass rate (kg/s) from the traction torque and the wheel speed
  fuel_rate:
    type: Expression
    expression: "if(u1 > 0, (u1/8.2*max(8.2*u2, 83.776) + 20*max(8.2*u2, 83.776))/0.36/43e6, if(8.2*u2 > 83.776, 0, 20*83.776/0.36/43e6))"
    unit: kg/s
  fuel: {type: Integrator, unit: kg}
connections:
  - [cycle.out, driver.reference]
  - [body.V, driver.speed]
  - [driver.accelerator, traction.in]
  - [traction.out, drive.S]
  - [driver.brake, brake_torque.in1]
  - [wheel_sensor.W, brake_torque.in2, wheel_power.in2, fuel_rate.in2]
  - [brake_torque.out, brake.S]
  - [drive.C, brake.C, wheel_sensor.C, ground.W]
  - [drive.R, brake.R, axle_torque.R]
  - [axle_torque.C, wheel.I, tire.A, wheel_sensor.R]
  - [axle_torque.T, wheel_power.in1, fuel_rate.in1]
  - [tire.H, body.H, rolling_resistance.R]
  - [rolling_resistance.C, ground_road.V]
  - [wind.out, body.W]
  - [incline.out, body.beta]
  - [wheel_power.out, wheel_energy.in]
  - [fuel_rate.out, fuel.in]
simulation:
  stop_time: 1874
  solver: variable
  relative_tolerance: 1.0e-5
  absolute_tolerance: 1.0e-6
  max_step: 1.0
  output_interval: 1.0
log: [cycle.out, body.V, driver.error, driver.accelerator, driver.brake, axle_torque.T, wheel_energy.out, fuel.out, fuel_rate.out]
