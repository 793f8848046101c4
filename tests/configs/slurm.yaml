# The tiny scene on 2 MPI ranks, for the real SLURM test (tests/test_slurm.py): a pack and a
# relaxation of a few seconds each, and a shake of about 2.4 minutes on 2 quiet cores of this
# machine (48 periods took 57 s in CI and finished inside the first limit), so that the one-minute time limit of its first attempt
# (SLURM kills between 60 and 90 s) cuts it and the retry's 4 minutes finish it from the
# checkpoint even at twice that time. A checkpoint every period.
name: slurm
container: {diameter: 6.0, height: 20.0, mesh_segments: 24, headroom: 10.0}
bed: {grain_count: 250, size_spread: 0.2, size_classes: 5}
tracer: {diameter: 2.0}
vibration: {gamma: 3.0, amplitude: 1.0}
numerics: {mpi_ranks: 2}
run: {periods: 120, output_interval: 0.125, relax_max_time: 100.0, checkpoint_interval: 1}
seed: 3
