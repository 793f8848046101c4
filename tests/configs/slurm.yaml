# The tiny scene on 2 MPI ranks, for the real SLURM test (tests/test_slurm.py): a pack and a
# relaxation of a few seconds each, and a shake of 32 periods (under a minute on 2 quiet cores
# of this machine) that the test cancels with scancel once it has passed period 8, whatever
# the machine's speed; the retry resumes it from its checkpoint. A checkpoint every period.
name: slurm
container: {diameter: 6.0, height: 20.0, mesh_segments: 24, headroom: 10.0}
bed: {grain_count: 250, size_spread: 0.2, size_classes: 5}
tracer: {diameter: 2.0}
vibration: {gamma: 3.0, amplitude: 1.0}
numerics: {mpi_ranks: 2}
run: {periods: 32, output_interval: 0.125, relax_max_time: 100.0, checkpoint_interval: 1}
seed: 3
# The fixed-height rules at a height a tracer at rest can reach in this bed (the schema's 20 d
# is the full-size study's, above a bed this small: refused).
analysis: {rise_height: 10.0}
