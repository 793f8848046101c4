# Golden-file scene B: contact given by restitution and collision time, mass-scaled damping,
# fill height instead of a grain count, frequency instead of amplitude, sine law, mesh dumps.
name: golden_restitution
container: {diameter: 12.0, height: 40.0, mesh_segments: 32}
bed: {size_spread: 0.1, size_classes: 3, fill_height: 10.0, packing_fraction: 0.58}
tracer: {diameter: 3.0, density: 3.0, start_height: 0.5}
contact: {specify: restitution, damping: mass_scaled, restitution: 0.8, collision_time: 0.01,
          limit_force: false, friction_grain_grain: 0.9, friction_grain_wall: 0.1}
vibration: {gamma: 2.0, frequency: 0.25, amplitude: null, law: sine}
numerics: {timestep_fraction: 0.05}
run: {periods: 20, output_interval: 0.25, mesh_dump_interval: 1.0}
seed: 42
# The fixed-height rules at a height a tracer at rest can reach in this bed (the schema's 20 d
# is the full-size study's, above a bed this small: refused).
analysis: {rise_height: 12.0}
