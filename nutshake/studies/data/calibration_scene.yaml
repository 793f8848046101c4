# The scene `nutshake plan --calibrate` measures this machine's throughput on: the base scene
# of config/thesis-mini.yaml (a 10 d x 50 d cylinder with 600 grains, the co-moving frame),
# shaken for 3 periods at Gamma 3. Kept in the package, so that an installed nutshake
# calibrates without a checkout; tests/test_plan.py checks it is thesis-mini's scene.
name: calibration

container: {diameter: 10.0, height: 50.0, mesh_segments: 32, lid: true}
bed: {grain_diameter: 1.0, size_spread: 0.2, size_classes: 5, density: 1.91, grain_count: 600}
tracer: {diameter: 3.0, density: 1.91, start_height: 0.0}
large: {grain_diameter: 3.0, size_spread: 0.2, size_classes: 3, density: 1.91}
contact: {specify: stiffness, damping: absolute, kn: 1.0e+5, kt: 5.0e+4, gamma_n: 16.75,
          gamma_t: 8.375, friction_grain_grain: 0.5, friction_grain_wall: 0.5, limit_force: true}
vibration: {gamma: 3.0, amplitude: 2.0, phase: 0.0, law: cosine, frame: comoving}
numerics: {timestep_fraction: 0.04, skin: 0.2, mpi_ranks: 1}
run: {periods: 3, output_interval: 0.125, relax_max_time: 200.0, early_stop_periods: null,
      checkpoint_interval: 3}
analysis: {rise_height: 8.0}
seed: 1
