# A shallow bed and a 4 d tracer that reaches the surface within a few periods: the run stops
# early once the tracer has stayed there for 5 checks. The stall test is on too: a run that
# arrives is never stopped as stalled.
name: early_stop
container: {diameter: 8.0, height: 20.0, mesh_segments: 24, lid: true}
bed: {grain_count: 220}   # a bed about 4.2 d deep: just deeper than the tracer
tracer: {diameter: 4.0}
vibration: {gamma: 3.0, amplitude: 2.0}
numerics: {timestep_fraction: 0.04}
run: {periods: 60, relax_max_time: 100.0, early_stop_periods: 5, stall_stop_periods: 8,
      checkpoint_interval: 5}
seed: 4
# The fixed-height rules at a height a tracer at rest can reach in this bed (the schema's 20 d
# is the full-size study's, above a bed this small: refused).
analysis: {rise_height: 8.0}
