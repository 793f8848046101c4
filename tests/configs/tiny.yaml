# A tiny but real scene for the end-to-end test: a few hundred grains, a few periods.
name: tiny
container: {diameter: 6.0, height: 20.0, mesh_segments: 24, headroom: 10.0}
bed: {grain_count: 250, size_spread: 0.2, size_classes: 5}
tracer: {diameter: 2.0}
vibration: {gamma: 3.0, amplitude: 1.0}
run: {periods: 3, output_interval: 0.125, relax_max_time: 100.0, mesh_dump_interval: 0.0625,
      checkpoint_interval: 1, snapshot_interval: 1.0}
seed: 3
