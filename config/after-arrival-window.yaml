# The window after the arrival as config/thesis-fast.yaml runs it (the early stop on, the shake
# ended analysis.after_arrival_periods after the arrival), on the seeds the long runs of
# config/after-arrival.yaml do not follow (docs/study/after-arrival). Target, e.g.:
#   snakemake results/window_tracer_gamma3/segregation.csv -j2 --configfile config/after-arrival-window.yaml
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
  periods: 512
  output_interval: 0.0625
  early_stop_periods: 3
  stall_stop_periods: 32

checks:
  escapes: remove
  max_escapes: 128
  max_overlap: 0.2

seed: 1

analysis:
  after_arrival_periods: 16

experiments:
  window_tracer_gamma3:
    description: "Tracer 2, 3, 4 d at Gamma 3, A = 2 d, seeds 2 and 3, followed the window after the arrival"
    set: {vibration: {gamma: 3.0}}
    sweep:
      tracer.diameter: [2.0, 3.0, 4.0]
      seed: [2, 3]
  window_bidisperse_gamma3:
    description: "Bidisperse, size ratio 4 at Gamma 3, A = 2 d, seeds 2 and 3, followed 64 periods past the crossing"
    set: {scene: bidisperse, bed: {grain_count: 3200}, large: {grain_diameter: 4.0},
          vibration: {gamma: 3.0}, analysis: {after_arrival_periods: 64}}
    sweep:
      seed: [2, 3]
