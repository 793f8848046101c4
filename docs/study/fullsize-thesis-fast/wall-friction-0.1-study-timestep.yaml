name: mu01-study-dt
container:
  diameter: 20.0
  height: 60.0
  mesh_segments: 64
  headroom: 30.0
bed:
  grain_diameter: 1.0
  size_spread: 0.2
  size_classes: 5
  density: 1.91
  grain_count: 6400
tracer:
  diameter: 4.0
  density: 1.91
  start_height: 0.0
contact:
  specify: stiffness
  damping: absolute
  kn: 100000.0
  kt: 50000.0
  gamma_n: 16.75
  gamma_t: 8.375
  friction_grain_grain: 0.5
  friction_grain_wall: 0.5
  limit_force: true
vibration:
  gamma: 5.0
  amplitude: 2.0
  phase: 0.0
  law: cosine
  frame: lab
numerics:
  timestep_fraction: null
  skin: 0.3
  mpi_ranks: 1
  timestep: 0.0001
run:
  insertion_fraction: 0.3
  relax_max_time: 400.0
  periods: 16
  output_interval: 0.125
  early_stop_periods: 5
  stall_stop_periods: null
checks:
  escapes: remove
  max_escapes: 64
  max_overlap: 0.2
seed: 1
experiments:
  tracer_wall_friction:
    description: 4 d, wall friction 0.1, dt 1e-4
    set:
      vibration:
        gamma: 3.0
      tracer:
        diameter: 4.0
      contact:
        friction_grain_wall: 0.1
    sweep:
      contact.friction_grain_wall:
      - 0.1
