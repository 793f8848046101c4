# After the arrival: config/thesis-fast.yaml's full-size scene shaken about 65 periods past the
# tracer's arrival or the families' crossing, without early stop (docs/physics.md, "After the
# arrival"; the measured windows: docs/study/after-arrival). Target, e.g.:
#   snakemake results/arrival_tracer_gamma3/segregation.csv -j2 --configfile config/after-arrival.yaml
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
  kn: 1.0e+5
  kt: 5.0e+4
  gamma_n: 16.75
  gamma_t: 8.375
  friction_grain_grain: 0.5
  friction_grain_wall: 0.5
  friction_rule: materials_min
  limit_force: true

vibration:
  gamma: 5.0
  amplitude: 2.0
  phase: 0.0
  law: cosine
  frame: comoving

numerics:
  timestep_fraction: 0.16666667
  max_timestep_fraction: 0.16666667
  skin: 0.3
  mpi_ranks: 1

run:
  insertion_fraction: 0.3
  relax_max_time: 400.0
  periods: 160
  output_interval: 0.0625
  early_stop_periods: null
  stall_stop_periods: null

checks:
  escapes: remove
  max_escapes: 128
  max_overlap: 0.2

seed: 1

experiments:
  arrival_tracer_gamma3:
    description: "Tracer 2, 3, 4 d at Gamma 3, A = 2 d, followed about 65 periods past the arrival"
    set: {vibration: {gamma: 3.0}}
    sweep:
      tracer.diameter: [2.0, 3.0, 4.0]
      seed: [1, 2, 3]
    overrides:
      - {when: {tracer.diameter: 2.0}, set: {run: {periods: 160}}}
      - {when: {tracer.diameter: 3.0}, set: {run: {periods: 140}}}
      - {when: {tracer.diameter: 4.0}, set: {run: {periods: 125}}}
  arrival_tracer_gamma2:
    description: "Tracer 2 and 3 d at Gamma 2, A = 2 d, followed about 65 periods past the arrival"
    set: {vibration: {gamma: 2.0}}
    sweep:
      tracer.diameter: [2.0, 3.0]
      seed: [1, 2, 3]
    overrides:
      - {when: {tracer.diameter: 2.0}, set: {run: {periods: 222}}}
      - {when: {tracer.diameter: 3.0}, set: {run: {periods: 190}}}
  arrival_bidisperse_gamma3:
    description: "Bidisperse, large 2, 3, 4 d at Gamma 3, A = 2 d, followed about 65 periods past the crossing"
    set: {scene: bidisperse, bed: {grain_count: 3200}, vibration: {gamma: 3.0}}
    sweep:
      large.grain_diameter: [2.0, 3.0, 4.0]
      seed: [1, 2, 3]
    overrides:
      - {when: {large.grain_diameter: 2.0}, set: {run: {periods: 100}}}
      - {when: {large.grain_diameter: 3.0}, set: {run: {periods: 92}}}
      - {when: {large.grain_diameter: 4.0}, set: {run: {periods: 80}}}
  arrival_bidisperse_grain_friction:
    description: "Bidisperse, size ratio 4 at Gamma 3; grain-grain friction 0.3, 0.7, 0.9, about 65 periods past the crossing"
    set: {scene: bidisperse, bed: {grain_count: 3200}, large: {grain_diameter: 4.0},
          vibration: {gamma: 3.0}}
    sweep:
      contact.friction_grain_grain: [0.3, 0.7, 0.9]
      seed: [1, 2, 3]
    overrides:
      - {when: {contact.friction_grain_grain: 0.3}, set: {run: {periods: 96}}}
      - {when: {contact.friction_grain_grain: 0.7}, set: {run: {periods: 80}}}
      - {when: {contact.friction_grain_grain: 0.9}, set: {run: {periods: 80}}}
