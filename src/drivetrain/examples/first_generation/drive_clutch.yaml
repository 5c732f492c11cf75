# First-generation (format_version 1) example: a torque actuator spins a flywheel; a controllable
# friction clutch, engaged by a normalised pressure step at 0.5 s, drives a load through a torque
# sensor, an input shaft inertia, a simple gear and a torsional spring-damper.  Convert it with
#   drivetrain update drive_clutch.yaml -o drive_clutch_v2.yaml
format_version: 1
name: drive_clutch
blocks:
  environment: {type: DrivelineEnvironment, simulation_mode: variable_step}
  housing: {type: Housing}
  torque: {type: Constant, value: 50}
  actuator: {type: TorqueActuator}
  flywheel: {type: Inertia, inertia: 0.2}
  start: {type: InitialCondition, initial_velocity: 100}
  pressure: {type: Step, step_time: 0.5, initial_value: 0, final_value: 1}
  clutch:
    type: ControllableFrictionClutch
    number_of_friction_surfaces: 2
    effective_radius: 100              # mm
    peak_normal_force: 2000            # N
    kinetic_friction_coefficient_table: [[0, 0.3], [100, 0.3]]
    static_friction_peak_factor: 1.2
    engagement_threshold_for_normalized_pressure: 0.01
  sensor: {type: IdealTorqueSensor}
  coupling: {type: RotationalCoupling}
  input: {type: Inertia, inertia: 0.01}
  gear: {type: SimpleGear, follower_to_base_teeth_ratio: 3}
  shaft: {type: TorsionalSpringDamper, spring_stiffness: 2000, damping_coefficient: 20}
  load: {type: Inertia, inertia: 2}
  speed: {type: MotionSensor}
connections:
  - [environment.D, flywheel.I]
  - [torque.out, actuator.S]
  - [actuator.F, flywheel.I, start.I, clutch.B]
  - [pressure.out, clutch.P]
  - [clutch.F, sensor.B]
  - [sensor.F, coupling.B]
  - [coupling.F, input.I, gear.B]
  - [gear.F, shaft.B]
  - [shaft.F, load.I, speed.F]
simulation: {stop_time: 1.5, output_interval: 0.005}
