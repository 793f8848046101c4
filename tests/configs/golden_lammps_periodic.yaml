# Golden-file scene G: the periodic box in LAMMPS's lab frame (the floor wiggles), a bidisperse
# bed on a square lattice of large grains, early stop.
name: golden_lammps_periodic
engine: lammps
scene: bidisperse
container: {shape: periodic_box, width: 12.0, height: 40.0}
bed: {grain_count: 600}
large: {grain_diameter: 3.0, size_classes: 2}
vibration: {gamma: 3.0, amplitude: 1.0}
numerics: {timestep_fraction: 0.04}
run: {periods: 30, early_stop_periods: 5}
seed: 6
