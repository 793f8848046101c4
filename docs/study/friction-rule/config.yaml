# thesis-mini's tracer_wall_friction under both friction rules (#13 item 2), made from
# config/thesis-mini.yaml by docs/study/friction-rule/README.md's command.
name: friction-rule
container:
  diameter: 10.0
  height: 50.0
  mesh_segments: 32
  lid: true
bed:
  grain_diameter: 1.0
  size_spread: 0.2
  size_classes: 5
  density: 1.91
  grain_count: 600
tracer:
  diameter: 3.0
  density: 1.91
  start_height: 0.0
large:
  grain_diameter: 3.0
  size_spread: 0.2
  size_classes: 3
  density: 1.91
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
  gamma: 3.0
  amplitude: 2.0
  phase: 0.0
  law: cosine
  frame: comoving
numerics:
  timestep_fraction: 0.04
  skin: 0.2
  mpi_ranks: 1
run:
  periods: 60
  output_interval: 0.125
  relax_max_time: 200.0
  early_stop_periods: 5
analysis:
  rise_height: 8.0
seed: 1
experiments:
  wall_friction_pair:
    description: Tracer 2, 3, 4 d; A = 2 d, Gamma 3; grain-wall friction 0.1 to 0.9
      (friction_rule pair)
    set:
      vibration: &id001
        gamma: 3.0
    sweep:
      tracer.diameter: &id002
      - 2.0
      - 3.0
      - 4.0
      contact.friction_grain_wall:
      - 0.1
      - 0.3
      - 0.5
      - 0.7
      - 0.9
  wall_friction_materials_min:
    description: The same under friction_rule materials_min, wall material 0.7 and
      0.9 (0.1, 0.3, 0.5 render the pair runs' very decks)
    set:
      vibration: *id001
      contact:
        friction_rule: materials_min
    sweep:
      tracer.diameter: *id002
      contact.friction_grain_wall:
      - 0.7
      - 0.9
