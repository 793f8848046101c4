name: bi
scene: bidisperse
container: {diameter: 12.0, height: 40.0, mesh_segments: 32, headroom: 15.0}
bed: {grain_count: 600}
large: {grain_diameter: 3.0, size_classes: 2}
vibration: {gamma: 3.0, amplitude: 1.0}
run: {periods: 30, relax_max_time: 100.0}
