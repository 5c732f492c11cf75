# Custom planetary gear: a Sun-Planet and a Ring-Planet gear sharing planet and carrier behave as the Planetary Gear block
# Two identical drives side by side: a 5 N*m torque on a sun shaft, ring held, carrier driving a
# damped load. Drive "ref" uses the Planetary Gear block (ring to sun teeth ratio 4); drive
# "custom" builds the same set from its sub-gears: Sun-Planet (30/20 teeth) and Ring-Planet
# (80/30 teeth) joined at the planet and the carrier. Both meshes lose a little (ordinary
# efficiencies 0.97 sun-planet, 0.99 ring-planet). Look at: the two drives giving the same
# speeds and torques (ref_sun.w = custom_sun.w, ref_load.w = custom_load.w), the sun turning
# 1 + 80/20 = 5 times faster than the carrier, and the efficiency carrier power / sun power
# = (1 + 4*0.97*0.99)/5 = 0.968 once running.
format_version: 2
name: sdl_custom_planetary_gear
blocks:
  ground: {type: MechanicalRotationalReference}
  command: {type: Constant, value: 5, unit: "N*m"}
  # reference: the Planetary Gear block
  ref_torque: {type: IdealTorqueSource}
  ref_sun: {type: Inertia, inertia: 0.002, initial_velocity: 0}
  ref_gear:
    type: PlanetaryGear
    ring_to_sun_teeth_ratio: 4
    friction_model: constant_efficiency
    sun_planet_and_ring_planet_ordinary_efficiencies: [0.97, 0.99]
    sun_carrier_and_planet_carrier_velocity_thresholds: [0.01, 0.01]
  ref_load: {type: Inertia, inertia: 0.1, initial_velocity: 0}
  ref_bearing: {type: RotationalDamper, damping_coefficient: 0.5}
  # the same set built from planetary sub-gears
  custom_torque: {type: IdealTorqueSource}
  custom_sun: {type: Inertia, inertia: 0.002, initial_velocity: 0}
  sun_planet:
    type: SunPlanet
    planet_to_sun_teeth_ratio: 1.5
    friction_model: constant_efficiency
    ordinary_efficiency: 0.97
    sun_carrier_velocity_threshold: 0.01
  ring_planet:
    type: RingPlanet
    ring_to_planet_teeth_ratio: 2.6666666666666665
    friction_model: constant_efficiency
    ordinary_efficiency: 0.99
    planet_carrier_velocity_threshold: 0.01
  custom_load: {type: Inertia, inertia: 0.1, initial_velocity: 0}
  custom_bearing: {type: RotationalDamper, damping_coefficient: 0.5}
connections:
  - [command.out, ref_torque.S, custom_torque.S]
  - [ref_torque.C, custom_torque.C, ground.W, ref_gear.R, ring_planet.R, ref_bearing.C, custom_bearing.C]
  - [ref_torque.R, ref_sun.I, ref_gear.S]
  - [ref_gear.C, ref_load.I, ref_bearing.R]
  - [custom_torque.R, custom_sun.I, sun_planet.S]
  - [sun_planet.P, ring_planet.P]
  - [sun_planet.C, ring_planet.C, custom_load.I, custom_bearing.R]
simulation:
  stop_time: 2
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  output_interval: 0.005
log: [ref_sun.w, ref_load.w, custom_sun.w, custom_load.w, ref_gear.S.t, ref_gear.C.t, sun_planet.S.t, sun_planet.C.t, ring_planet.C.t, sun_planet.P.w, ref_gear.w_P, ref_gear.power_dissipated, sun_planet.power_dissipated, ring_planet.power_dissipated]
