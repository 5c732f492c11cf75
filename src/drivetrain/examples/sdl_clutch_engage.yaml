# Engine launches a load through a disk clutch whose pressure ramps up, then runs at the speed where engine and load torque balance
# A 100 kW spark-ignition Generic Engine (crank inertia 0.2 kg*m^2, at 1500 rpm, throttle 0.6)
# drives a load inertia (0.5 kg*m^2, e.g. a fan or pump rotor) with a viscous drag of
# 1 N*m/(rad/s). From t = 0.2 s the clutch pressure ramps at 1 MPa/s up to 1 MPa: the clutch
# first slips (clutch.mode = -1, the load lags), the engine is pulled down, then the speeds meet
# and the clutch locks (mode 0). After the lock the pair settles at the speed where the engine's
# torque curve 0.6*(P_max/W0)*(1 + x - x^2), x = w/W0, equals the drag 1.0*w (about 1300 rpm).
# Look at engine.w, load.w, clutch.mode, clutch.t, engine.t and clutch.power_dissipated.
format_version: 2
name: sdl_clutch_engage
blocks:
  ground: {type: MechanicalRotationalReference}
  throttle: {type: Constant, value: 0.6}
  engine:
    type: GenericEngine
    maximum_power: 100 kW
    speed_at_maximum_power: 5000 rpm
    maximum_speed: 6500 rpm
    stall_speed: 500 rpm
    inertia_type: specify_inertia_and_initial_velocity
    inertia: 0.2
    initial_velocity: 1500 rpm
  clutch:
    type: DiskFrictionClutch
    effective_torque_radius: 110 mm
    number_of_friction_surfaces: 2
    engagement_piston_area: 0.003
    kinetic_friction_coefficient: 0.3
    static_friction_coefficient: 0.35
    engagement_threshold_pressure: 1.0e4
  load: {type: Inertia, inertia: 0.5, initial_velocity: 0}
  drag: {type: RotationalDamper, damping_coefficient: 1.0}
  pressure: {type: Ramp, start_time: 0.2, slope: 1.0e6, initial_output: 0, unit: Pa}
  pressure_limit: {type: Saturation, upper_limit: 1.0e6, lower_limit: 0, unit: Pa}
connections:
  - [throttle.out, engine.T]
  - [engine.B, ground.W, drag.C]
  - [engine.F, clutch.B]
  - [clutch.F, load.I, drag.R]
  - [pressure.out, pressure_limit.in]
  - [pressure_limit.out, clutch.P]
simulation:
  stop_time: 8
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  fixed_step: 1.0e-3
  output_interval: 0.01
log: [engine.w, load.w, clutch.w, clutch.t, clutch.mode, engine.t, engine.P, clutch.power_dissipated, pressure_limit.out]
