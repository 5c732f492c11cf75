# First-generation (format_version 1) user library: a gear with meshing losses and its own
# inertia, reachable through a rotational coupling.  Convert it first with
#   drivetrain update drive_efficiency.yaml -o drive_efficiency_v2.yaml
format_version: 1
library: drive_efficiency
subsystems:
  LossyGear:
    blocks:
      input: {type: RotationalCoupling}
      wheel: {type: Inertia, inertia: 0.05}
      gear:
        type: SimpleGear
        follower_to_base_teeth_ratio: 4
        output_shaft_rotates: in_same_direction_as_input_shaft
        friction_model: constant_efficiency
        efficiency: 0.9
    connections:
      - [input.F, wheel.I, gear.B]
    ports:
      B: input.B
      F: gear.F
