# A small real bidisperse bed for the end-to-end test: 600 grains of 1 d on 22 of 3 d, Gamma 3.
name: bidisperse
scene: bidisperse
container: {diameter: 12.0, height: 40.0, mesh_segments: 32, headroom: 30.0}
bed: {grain_count: 600}
large: {grain_diameter: 3.0, size_classes: 2}
vibration: {gamma: 3.0, amplitude: 1.0}
numerics: {timestep_fraction: 0.1}     # t_c/10, the largest step allowed by default
run: {periods: 35, relax_max_time: 100.0}
seed: 2
