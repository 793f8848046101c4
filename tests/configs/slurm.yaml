# The tiny scene on 2 MPI ranks, for the real SLURM test (tests/test_slurm.py): a pack and a
# relaxation of a few seconds, and a shake long enough (about 1.5-2 min on 2 quiet cores, 3.5 under load) that a
# one-minute time limit kills it, with a checkpoint every period for the retry to resume from.
name: slurm
container: {diameter: 6.0, height: 20.0, mesh_segments: 24, headroom: 10.0}
bed: {grain_count: 250, size_spread: 0.2, size_classes: 5}
tracer: {diameter: 2.0}
vibration: {gamma: 3.0, amplitude: 1.0}
numerics: {mpi_ranks: 2}
run: {periods: 14, output_interval: 0.125, relax_max_time: 100.0, checkpoint_interval: 1}
seed: 3
