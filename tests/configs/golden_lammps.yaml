# Golden-file scene C: the LAMMPS decks of a bidisperse bed, absolute damping,
# snapshots and checkpoints.
name: golden_lammps
engine: lammps
scene: bidisperse
container: {diameter: 12.0, height: 40.0}
bed: {grain_count: 600}
large: {grain_diameter: 3.0, size_classes: 2}
contact: {friction_grain_grain: 0.4, friction_grain_wall: 0.7}
vibration: {gamma: 3.0, amplitude: 1.0}
numerics: {timestep_fraction: 0.04, mpi_ranks: 2}
run: {periods: 30, snapshot_interval: 5.0, checkpoint_interval: 5}
seed: 5
