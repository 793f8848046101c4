# The bed's state against Gamma: config/thesis-fast.yaml's full-size bed with a 3 d tracer shaken
# a fixed 32 periods, without early stop, to classify its flights (docs/physics.md, "The bed's
# state"; the measured map: docs/study/state-map). Target, e.g.:
#   snakemake results/state_gamma/segregation.csv -j2 --configfile config/state-map.yaml
name: state-map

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
  diameter: 3.0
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
  gamma: 3.0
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
  periods: 32                    # every period run: the state needs the flights, not an answer
  output_interval: 0.0625        # 16 outputs a period, as the committed full-size runs
  early_stop_periods: null
  stall_stop_periods: null

checks:
  escapes: remove
  max_escapes: 320               # 5 % of the bed: Gamma 10 at A = 2 d throws grains out of the box
  max_overlap: 0.2

seed: 1

experiments:
  # At A = 2 d the committed full-size runs of config/thesis-fast.yaml (docs/study/bed-state:
  # three seeds, three tracers) give Gamma 1, 2, 3, 5 and 9; this sweep adds the values
  # between them, so that the map holds 13 values from 1 to 10.
  state_gamma:
    description: "The bed's state, 3 d tracer, A = 2 d: Gamma 3.5 to 10"
    sweep:
      vibration.gamma: [3.5, 4.0, 4.3, 4.7008, 6.0, 7.0, 8.0, 10.0]
  state_small_amplitude:
    description: "The bed's state, 3 d tracer, A = 0.7 d: Gamma 2, 3, 5, 7"
    set: {vibration: {amplitude: 0.7}}
    sweep:
      vibration.gamma: [2.0, 3.0, 5.0, 7.0]
  # At A = 6 d and Gamma 3 the committed runs of the amplitude sweep (three tracers) stand.
  state_large_amplitude:
    description: "The bed's state, 3 d tracer, A = 6 d: Gamma 5"
    set: {vibration: {amplitude: 6.0}}
    sweep:
      vibration.gamma: [5.0]
  # Is a run's state decided by its settled bed, or a coin toss? The same settled beds as three
  # committed runs of config/thesis-fast.yaml (same scene and seed: the packing is
  # deterministic), shaken again with the floor's phase moved by 1e-6 and 1e-4 rad (a
  # round-off-level change of the start) for 48 periods: phase 0 is the committed run.
  state_replica_gamma5:
    description: "3 d tracer, Gamma 5, A = 2 d, seed 1 (committed: irregular), the phase moved"
    set: {vibration: {gamma: 5.0}, run: {periods: 48}}
    sweep:
      vibration.phase: [1.0e-6, 1.0e-4]
  state_replica_wall_tracer3:
    description: "3 d tracer, Gamma 3, wall friction 0.3, seed 3 (committed: period-2), the phase moved"
    set: {seed: 3, contact: {friction_grain_wall: 0.3}, run: {periods: 48}}
    sweep:
      vibration.phase: [1.0e-6, 1.0e-4]
  state_replica_wall_tracer2:
    description: "2 d tracer, Gamma 3, wall friction 0.3, seed 2 (committed: period-2), the phase moved"
    set: {seed: 2, tracer: {diameter: 2.0}, contact: {friction_grain_wall: 0.3},
          run: {periods: 48}}
    sweep:
      vibration.phase: [1.0e-6, 1.0e-4]
