# The early_stop scene shaken below Gamma 1: the floor never pulls away from the bed, the tracer
# does not move, and the stall test ends the run after its window instead of 60 periods.
name: stall
container: {diameter: 8.0, height: 20.0, mesh_segments: 24, lid: true}
bed: {grain_count: 220}
tracer: {diameter: 4.0}
vibration: {gamma: 0.8, amplitude: 1.0}
numerics: {timestep_fraction: 0.1}
run: {periods: 60, relax_max_time: 100.0, early_stop_periods: 5, stall_stop_periods: 8,
      checkpoint_interval: 20}
seed: 4
# The fixed-height rules at a height a tracer at rest can reach in this bed (the schema's 20 d
# is the full-size study's, above a bed this small: refused).
analysis: {rise_height: 8.0}
