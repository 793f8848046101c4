# Golden-file scene H: the YADE scripts of the study's own set-up (ViscElMat materials, a facet
# cylinder moved by a HarmonicMotionEngine), a tracer, pair friction through a MatchMaker,
# early stop and snapshots.
name: golden_yade
engine: yade
container: {diameter: 10.0, height: 40.0, mesh_segments: 32}
bed: {grain_count: 600}
tracer: {diameter: 3.0}
contact: {friction_grain_grain: 0.5, friction_grain_wall: 0.7}
vibration: {gamma: 3.0, amplitude: 2.0, phase: 0.3}
numerics: {timestep_fraction: 0.04}
run: {periods: 40, early_stop_periods: 5, snapshot_interval: 2.0, checkpoint_interval: 5}
seed: 7
# The fixed-height rules at a height a tracer at rest can reach in this bed (the schema's 20 d
# is the full-size study's, above a bed this small: refused).
analysis: {rise_height: 10.0}
