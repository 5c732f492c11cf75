# The first-generation Transmission Templates: gearboxes built as subsystems of first-generation
# blocks (inertias, planetary gears, clutches and brakes on the housing).  `drivetrain update`
# knows this library: a first-generation block `type: TransmissionTemplates.ThreeSpeedCRCR` is
# converted without --library into a subsystem of second-generation blocks, and a template's
# inner parameters are set on the block as `<inner block>.<parameter>` (e.g.
# `set1.ring_to_sun_teeth_ratio: 3`).  Clutch and brake pressures are normalised (0..1), as in
# the first generation.
format_version: 1
library: TransmissionTemplates
subsystems:
  # Input on the ring, output on the carrier.  low (brake on the sun): ratio (1 + g)/g with
  # g = ring_to_sun_teeth_ratio, 1.5 by default; high (clutch sun to carrier): 1:1.
  TwoSpeedPlanetary:
    blocks:
      input: {type: Inertia, inertia: 0.01}
      output: {type: Inertia, inertia: 0.01}
      sun: {type: Inertia, inertia: 0.005}
      set: {type: PlanetaryGear, ring_to_sun_teeth_ratio: 2}
      low_brake: {type: ControllableFrictionClutch, peak_normal_force: 4000}
      high_clutch: {type: ControllableFrictionClutch, peak_normal_force: 4000}
      housing: {type: Housing}
    connections:
      - [input.I, set.R]
      - [set.C, output.I, high_clutch.F]
      - [set.S, sun.I, low_brake.B, high_clutch.B]
      - [low_brake.F, housing.H]
    ports: {B: input.I, F: output.I, low: low_brake.P, high: high_clutch.P}
  # Two simple planetary sets with carrier-ring interconnections (CR-CR): input on sun 1,
  # output on carrier 1 and ring 2, ring 1 tied to carrier 2.  first (brake_1 holds ring 1 and
  # carrier 2): 1 + g; second (brake_2 holds sun 2): 1 + g - g^2/(1 + g); third (direct
  # clutch, sun 1 to the output): 1:1; g = 2.5 for both sets: 3.5, 1.71, 1.
  ThreeSpeedCRCR:
    blocks:
      input: {type: Inertia, inertia: 0.01}
      output: {type: Inertia, inertia: 0.02}
      ring1_carrier2: {type: Inertia, inertia: 0.01}
      sun2: {type: Inertia, inertia: 0.005}
      set1: {type: PlanetaryGear, ring_to_sun_teeth_ratio: 2.5}
      set2: {type: PlanetaryGear, ring_to_sun_teeth_ratio: 2.5}
      brake_1: {type: ControllableFrictionClutch, peak_normal_force: 4000}
      brake_2: {type: ControllableFrictionClutch, peak_normal_force: 4000}
      direct: {type: ControllableFrictionClutch, peak_normal_force: 4000}
      housing: {type: Housing}
    connections:
      - [input.I, set1.S, direct.B]
      - [set1.C, set2.R, output.I, direct.F]
      - [set1.R, set2.C, ring1_carrier2.I, brake_1.B]
      - [set2.S, sun2.I, brake_2.B]
      - [brake_1.F, brake_2.F, housing.H]
    ports: {B: input.I, F: output.I, first: brake_1.P, second: brake_2.P, third: direct.P}
