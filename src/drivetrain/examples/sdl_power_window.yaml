# Power window: a DC motor and worm gear turn a cable drum (Belt Pulley block) that lifts the window glass against its weight, with a balance spring on the other cable end
# The motor (stall torque 0.5 N*m, no-load speed 4000 rpm, modelled by the torque line
# T = T_stall*(1 - w/w_no_load)) drives a 60:1 worm gear (65 % efficient forward, 45 %
# backward) whose wheel carries the 30 mm cable drum (two turns of cable, friction 0.3). Cable
# end A runs up to the glass (3.5 kg, 40 N/(m/s) channel friction, gravity); end B is held by a
# balance spring (50 N/m) pretensioned to the glass weight, so the window stands still when the
# motor is off. Switched on at 0.05 s, the glass rises at about 0.2 m/s, the speed at which
# motor torque * ratio * efficiency balances (weight + channel friction - spring force) * R
# plus the drum bearing; as end B is paid out the spring relaxes and the glass slows slightly. The
# cable grips the drum by the capstan law and does not slip (drive.v_rel about 0). Look at
# glass.v, glass.x, drive.tension_a, drive.tension_b, drive.v_rel, motor.w and worm.G.t.
format_version: 2
name: sdl_power_window
blocks:
  ground: {type: MechanicalRotationalReference}
  rail: {type: MechanicalTranslationalReference}
  switch: {type: Step, step_time: 0.05, initial_value: 0, final_value: 1}
  speed: {type: IdealRotationalMotionSensor}
  motor_law: {type: Expression, expression: "u1*0.5*(1 - u2/418.879)", inputs: 2, unit: "N*m"}
  motor_torque: {type: IdealTorqueSource}
  motor: {type: Inertia, inertia: 2.0e-5, initial_velocity: 0}
  worm:
    type: WormGear
    gear_ratio: 60
    worm_thread_type: left_handed
    friction_model: constant_efficiency
    friction_parametrization: efficiencies
    worm_gear_efficiency: 0.65
    gear_worm_efficiency: 0.45
  drive:
    type: BeltPulley
    pulley_radius: 30 mm
    wrap_angle: 720 deg
    contact_friction_coefficient: 0.3
    belt_mass_per_unit_length: 0.02
    bearing_viscous_friction_coefficient: 1.0e-4
    inertia: specify_inertia_and_initial_velocity
    pulley_inertia: 5.0e-5
  balance_spring: {type: TranslationalSpring, spring_rate: 50, initial_deformation: 0.6867}
  glass: {type: Mass, mass: 3.5, initial_velocity: 0}
  channel: {type: TranslationalDamper, damping_coefficient: 40}
  weight: {type: Constant, value: -34.335, unit: N}
  window_force: {type: IdealForceSource}
connections:
  - [switch.out, motor_law.in1]
  - [speed.W, motor_law.in2]
  - [motor_law.out, motor_torque.S]
  - [motor_torque.C, speed.C, ground.W]
  - [motor_torque.R, speed.R, motor.I, worm.W]
  - [worm.G, drive.S]
  - [drive.A, glass.M, channel.R, window_force.R]
  - [drive.B, balance_spring.R]
  - [channel.C, window_force.C, balance_spring.C, rail.V]
  - [weight.out, window_force.S]
simulation:
  stop_time: 1.5
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  fixed_step: 1.0e-3
  output_interval: 0.005
log: [glass.v, drive.S.w, worm.G.t, glass.x, drive.tension_a, drive.tension_b, drive.v_rel, motor.w, motor_torque.t, balance_spring.f, drive.power_dissipated]
