# The real run behind the golden files mini_g9_lammps.* (LAMMPS 29 Sep 2021): the thesis-mini
# tracer bed (600 grains, 10 d cylinder with a lid, co-moving frame), a 4 d tracer at Gamma 9
# (chaotic flights: the bed lands in about one period of three), 40 periods at most, early stop after 3 rest samples.
name: n_lammps_g9_d4
engine: lammps
container: {diameter: 10.0, height: 50.0, mesh_segments: 32, lid: true}
bed: {grain_diameter: 1.0, size_spread: 0.2, size_classes: 5, density: 1.91, grain_count: 600}
tracer: {diameter: 4.0, density: 1.91, start_height: 0.0}
contact: {specify: stiffness, damping: absolute, kn: 1.0e+5, kt: 5.0e+4, gamma_n: 16.75,
          gamma_t: 8.375, friction_grain_grain: 0.5, friction_grain_wall: 0.5, limit_force: true}
vibration: {gamma: 9.0, amplitude: 2.0, phase: 0.0, law: cosine, frame: comoving}
numerics: {timestep_fraction: 0.04, skin: 0.2, mpi_ranks: 1}
run: {periods: 40, output_interval: 0.125, relax_max_time: 200.0, early_stop_periods: 3,
      checkpoint_interval: 1000, snapshot_interval: 0.125}
analysis: {rise_height: 8.0}
seed: 1
