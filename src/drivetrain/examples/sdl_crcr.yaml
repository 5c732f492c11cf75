# CR-CR transmission: two planetary sets with carrier-ring interconnections shift through 3.5, 1.71 and 1:1 by disk clutches and brakes
# Two simple planetary sets (ring to sun teeth ratio 2.5 each) with the carrier of set 1 tied to
# the ring of set 2 (the output) and the ring of set 1 tied to the carrier of set 2. The input
# shaft, on sun 1, is speed-driven, run up to 200 rad/s in 0.5 s; the output drives a vehicle
# inertia (2 kg*m^2) with drag. Disk Friction Clutches act as brake_1 (ring 1 / carrier 2 to
# the housing, applied until 1 s) and brake_2 (sun 2 to the housing, 1 s to 2 s), 480 N*m
# kinetic capacity each at 10 bar; the direct clutch (sun 1 to the output, from 2 s) is a
# Fundamental Friction Clutch given the same capacity as torque signals (480 N*m kinetic, 600
# N*m static).
# Look at: the output speed stepping through 200/3.5 = 57.1, 200/(1 + 2.5 - 2.5^2/3.5) = 116.7
# and 200 rad/s; each shift (at 1 s and 2 s, off-going element released at once) is a slip
# phase of the oncoming element (brake_*.mode, direct.M), which alone accelerates the vehicle
# (J dw/dt = G * 480 N*m - 0.5 w with G = 2.4 for brake_2, 1 for the direct clutch) until it
# locks at 1.107 s and 2.416 s; power_dissipated is the heat of each shift.
# Variables: vehicle.w (the output), set1.S.w (the input), brake_1.mode, brake_2.mode, direct.M.
format_version: 2
name: sdl_crcr
blocks:
  ground: {type: MechanicalRotationalReference}
  speed: {type: Ramp, start_time: 0, slope: 400, initial_output: 0, unit: rad/s}
  limit: {type: Saturation, upper_limit: 200, lower_limit: 0}
  input: {type: IdealAngularVelocitySource, input_filter_time_constant: 0.01}
  set1: {type: PlanetaryGear, ring_to_sun_teeth_ratio: 2.5}
  set2: {type: PlanetaryGear, ring_to_sun_teeth_ratio: 2.5}
  p_brake_1: {type: Step, step_time: 1, initial_value: 1.0e+6, final_value: 0, unit: Pa}
  p_brake_2: {type: Pulse, amplitude: 1.0e+6, period: 4, pulse_width: 25, phase_delay: 1, unit: Pa}
  brake_1: &disk
    type: DiskFrictionClutch
    force_action_region: define_effective_radius
    effective_torque_radius: 100 mm
    number_of_friction_surfaces: 8
    engagement_piston_area: 0.005
    friction_model: fixed_kinetic_friction_coefficient
    kinetic_friction_coefficient: 0.12
    static_friction_coefficient: 0.15
    clutch_velocity_tolerance: 0.001
    engagement_threshold_pressure: 100
    initial_state: locked
  brake_2: {<<: *disk, initial_state: unlocked}
  direct: {type: FundamentalFrictionClutch, clutch_velocity_tolerance: 0.001, initial_state: unlocked}
  tk_direct: {type: Step, step_time: 2, initial_value: 0, final_value: 480, unit: "N*m"}
  tplus_direct: {type: Step, step_time: 2, initial_value: 1.0e-3, final_value: 600, unit: "N*m"}
  tminus_direct: {type: Gain, gain: -1}
  vehicle: {type: Inertia, inertia: 2}
  drag: {type: RotationalDamper, damping_coefficient: 0.5}
connections:
  - [speed.out, limit.in]
  - [limit.out, input.S]
  - [input.C, ground.W, brake_1.F, brake_2.F, drag.C]
  - [input.R, set1.S, direct.B]
  - [set1.C, set2.R, direct.F, vehicle.I, drag.R]
  - [set1.R, set2.C, brake_1.B]
  - [set2.S, brake_2.B]
  - [p_brake_1.out, brake_1.P]
  - [p_brake_2.out, brake_2.P]
  - [tk_direct.out, direct.tK]
  - [tplus_direct.out, direct.t+, tminus_direct.in]
  - [tminus_direct.out, direct.t-]
simulation:
  stop_time: 3
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  output_interval: 0.002
log: [set1.S.w, vehicle.w, set1.R.w, set2.S.w, brake_1.mode, brake_2.mode, direct.M, brake_1.t, brake_2.t, direct.t, brake_1.power_dissipated, brake_2.power_dissipated, direct.power_dissipated]
