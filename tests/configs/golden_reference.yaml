# Golden-file scene A: the reference study's contact in its native (absolute) convention,
# grain count given, cosine law with a phase.
name: golden_reference
container: {diameter: 20.0, height: 60.0, mesh_segments: 64, headroom: 20.0}
bed: {grain_diameter: 1.0, size_spread: 0.2, size_classes: 5, density: 1.91, grain_count: 6400}
tracer: {diameter: 4.0, density: 1.91, start_height: 0.0}
contact: {specify: stiffness, damping: absolute, kn: 1.0e5, kt: 5.0e4, gamma_n: 16.75,
          gamma_t: 8.375, friction_grain_grain: 0.5, friction_grain_wall: 0.3}
vibration: {gamma: 5.0, amplitude: 2.0, phase: 0.25, law: cosine}
numerics: {timestep: 1.0e-4, skin: 0.2, mpi_ranks: 2}
run: {periods: 512, output_interval: 0.125}
seed: 7
