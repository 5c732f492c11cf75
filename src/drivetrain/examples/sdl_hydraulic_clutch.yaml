# Hydraulically actuated disk clutch: the piston pressure builds up with the actuator's lag and the clutch engages an engine to its load
# A valve opens at t = 0.2 s and connects the clutch piston chamber to a 2 MPa supply; the line
# and chamber fill like a first-order lag with a 0.1 s time constant (pressure_line.out). The
# clutch transmits torque only once the pressure exceeds the 0.2 MPa preload of its return
# spring (engagement threshold pressure). A 100 kW Generic Engine at 2500 rpm with throttle 0.5
# then drags the load (1.2 kg*m^2, drag 0.8 N*m/(rad/s)) up to speed: the clutch slips, pulls
# the engine down, and locks at about 1.7 s. Look at pressure_line.out, clutch.t, clutch.mode,
# engine.w, load.w and clutch.power_dissipated.
format_version: 2
name: sdl_hydraulic_clutch
blocks:
  ground: {type: MechanicalRotationalReference}
  throttle: {type: Constant, value: 0.5}
  engine:
    type: GenericEngine
    maximum_power: 100 kW
    speed_at_maximum_power: 5000 rpm
    maximum_speed: 6500 rpm
    stall_speed: 500 rpm
    inertia_type: specify_inertia_and_initial_velocity
    inertia: 0.2
    initial_velocity: 2500 rpm
  valve: {type: Step, step_time: 0.2, initial_value: 0, final_value: 2.0e6, unit: Pa}
  pressure_line: {type: FirstOrderLag, time_constant: 0.1, initial_output: 0, unit: Pa}
  clutch:
    type: DiskFrictionClutch
    effective_torque_radius: 100 mm
    number_of_friction_surfaces: 2
    engagement_piston_area: 0.0015
    kinetic_friction_coefficient: 0.3
    static_friction_coefficient: 0.35
    engagement_threshold_pressure: 2.0e5
  load: {type: Inertia, inertia: 1.2, initial_velocity: 0}
  drag: {type: RotationalDamper, damping_coefficient: 0.8}
connections:
  - [throttle.out, engine.T]
  - [engine.B, ground.W, drag.C]
  - [engine.F, clutch.B]
  - [clutch.F, load.I, drag.R]
  - [valve.out, pressure_line.in]
  - [pressure_line.out, clutch.P]
simulation:
  stop_time: 2.5
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  fixed_step: 1.0e-3
  output_interval: 0.005
log: [pressure_line.out, clutch.t, clutch.w, clutch.mode, engine.w, load.w, engine.t, clutch.power_dissipated]
