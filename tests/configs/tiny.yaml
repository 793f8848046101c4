# A tiny but real scene for the end-to-end test: a few hundred grains, a few periods.
name: tiny
container: {diameter: 6.0, height: 20.0, mesh_segments: 24, headroom: 10.0}
bed: {grain_count: 250, size_spread: 0.2, size_classes: 5}
tracer: {diameter: 2.0}
vibration: {gamma: 3.0, amplitude: 1.0}
# The largest time step nutshake allows by default (t_c/10, numerics.max_timestep_fraction):
# the tiny scene tests the engines, the pipeline and its faults at the step the
# full-size study uses, at a fifth of the steps of the default t_c/50.
numerics: {timestep_fraction: 0.1}
run: {periods: 3, output_interval: 0.125, relax_max_time: 100.0, mesh_dump_interval: 0.0625,
      checkpoint_interval: 1, snapshot_interval: 1.0}
seed: 3
# The fixed-height rules at a height a tracer at rest can reach in this bed (the schema's 20 d
# is the full-size study's, above a bed this small: refused).
analysis: {rise_height: 10.0}
