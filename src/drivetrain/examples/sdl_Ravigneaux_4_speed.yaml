# Four-speed automatic transmission on a Ravigneaux gear set: two clutches and two brakes select 3, 1.67, 1 and 0.67 in turn
# The input shaft is speed-driven, run up to 200 rad/s in 0.5 s; the ring R of a Ravigneaux
# Gear (ring to large sun 2, ring to small sun 3) drives a vehicle inertia (2 kg*m^2, drag 0.5
# N*m/(rad/s)). Four Disk Friction Clutches (mu_k 0.12, mu_s 0.15, radius 0.1 m, piston
# 0.005 m^2): the clutches forward (input to small sun SS) and direct (input to carrier C), 12
# surfaces, 720 N*m kinetic torque at 10 bar; the brakes brake_c (carrier to the housing) and
# brake_sl (large sun SL to the housing), 8 surfaces, 480 N*m at 10 bar. Gears: 1st forward +
# brake_c, ratio g_RSS = 3; 2nd (from 0.75 s) forward + brake_sl, g_RSS - (g_RSS - 1) g_RSL /
# (g_RSL + 1) = 5/3; 3rd (1.5 s) forward + direct, 1:1; 4th (2.25 s) direct + brake_sl at 5 bar
# (240 N*m), g_RSL / (g_RSL + 1) = 2/3, an overdrive. At each shift the off-going element opens
# at once and the oncoming one is applied 10 ms later.
# Look at: vehicle.w stepping through 66.7, 120, 200 and 300 rad/s; each shift is a slip phase
# of the oncoming element (brake_sl.mode, direct.mode) that alone accelerates the vehicle,
# J dw/dt = G * T_k - 0.5 w, G = 2.5, 1.5 and 2 for the shifts 1-2, 2-3 and 3-4 (from the gear's
# kinematics), until it locks; gear.SS.w, gear.C.w, gear.SL.w and the shift heat
# brake_sl.power_dissipated, direct.power_dissipated.
format_version: 2
name: sdl_Ravigneaux_4_speed
blocks:
  ground: {type: MechanicalRotationalReference}
  speed: {type: Ramp, start_time: 0, slope: 400, initial_output: 0, unit: rad/s}
  limit: {type: Saturation, upper_limit: 200, lower_limit: 0}
  input: {type: IdealAngularVelocitySource, input_filter_time_constant: 0.01}
  gear: {type: RavigneauxGear, ring_to_large_sun_teeth_ratio: 2, ring_to_small_sun_teeth_ratio: 3}
  brake_c: &disk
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
  brake_sl: {<<: *disk, initial_state: unlocked}
  forward: {<<: *disk, number_of_friction_surfaces: 12}
  direct: {<<: *disk, number_of_friction_surfaces: 12, initial_state: unlocked}
  p_forward: {type: Step, step_time: 2.25, initial_value: 1.0e+6, final_value: 0, unit: Pa}
  p_brake_c: {type: Step, step_time: 0.75, initial_value: 1.0e+6, final_value: 0, unit: Pa}
  p_direct: {type: Step, step_time: 1.51, initial_value: 0, final_value: 1.0e+6, unit: Pa}
  p_brake_sl:
    type: TimeTable
    time: [0, 0.76, 1.5, 2.26]
    values: [0, 1.0e+6, 0, 5.0e+5]
    interpolation: zero_order_hold
    unit: Pa
  vehicle: {type: Inertia, inertia: 2}
  drag: {type: RotationalDamper, damping_coefficient: 0.5}
connections:
  - [speed.out, limit.in]
  - [limit.out, input.S]
  - [input.C, ground.W, brake_c.F, brake_sl.F, drag.C]
  - [input.R, forward.B, direct.B]
  - [forward.F, gear.SS]
  - [direct.F, gear.C, brake_c.B]
  - [gear.SL, brake_sl.B]
  - [gear.R, vehicle.I, drag.R]
  - [p_forward.out, forward.P]
  - [p_brake_c.out, brake_c.P]
  - [p_direct.out, direct.P]
  - [p_brake_sl.out, brake_sl.P]
simulation:
  stop_time: 3
  solver: variable
  relative_tolerance: 1.0e-6
  absolute_tolerance: 1.0e-8
  output_interval: 0.002
log: [input.R.w, vehicle.w, gear.SS.w, gear.C.w, gear.SL.w, forward.mode, direct.mode, brake_c.mode, brake_sl.mode, forward.t, direct.t, brake_c.t, brake_sl.t, forward.power_dissipated, direct.power_dissipated, brake_c.power_dissipated, brake_sl.power_dissipated]
