# First-generation (format_version 1) model linked to the library drive_efficiency: a torque
# actuator drives a motor inertia, the library's lossy gear drives a load inertia.  Convert the
# library first, then the model with the library mapping:
#   drivetrain update drive_efficiency.yaml -o drive_efficiency_v2.yaml
#   drivetrain update drive_sgear_lossy.yaml -o drive_sgear_lossy_v2.yaml \
#       --library drive_efficiency.yaml=drive_efficiency_v2.yaml
format_version: 1
name: drive_sgear_lossy
blocks:
  environment: {type: DrivelineEnvironment, simulation_mode: fixed_step, fixed_step_size: 0.001}
  torque: {type: Constant, value: 10}
  actuator: {type: TorqueActuator}
  motor: {type: Inertia, inertia: 0.01}
  gearbox: {type: drive_efficiency.LossyGear}
  load: {type: Inertia, inertia: 1}
  speed: {type: MotionSensor}
connections:
  - [environment.D, motor.I]
  - [torque.out, actuator.S]
  - [actuator.F, motor.I, gearbox.B]
  - [gearbox.F, load.I, speed.F]
simulation: {stop_time: 1, output_interval: 0.01}
