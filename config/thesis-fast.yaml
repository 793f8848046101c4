# The reference study at full size, made affordable: the scene and the seven experiments of
# config/thesis.yaml (20 d x 60 d, 6400 grains, 512 periods at most) with the settings measured
# inside the seed-to-seed spread. What each setting is and the measurements that chose it:
# docs/fullsize.md ("thesis-fast") and docs/study/levers; the window after the arrival:
# docs/study/after-arrival. In short: the exact cylinder of the co-moving frame at t_c/6 (the
# study's moving 64 facets at t_c/10 where the floor throws grains over its rim: Gamma 9 at
# A = 2 d, A = 6 d); neighbour skin 0.3 d; 16 outputs a period; grains over the rim counted
# and removed (up to 128); one MPI rank a run, two runs at once (snakemake -j2); a run that is
# the very simulation of another shaken once; the early stop: a tracer followed 56 periods after
# its arrival, a bidisperse bed 64 after its crossing, a run that cannot arrive stopped by the
# stall test. `python -m nutshake plan config/thesis-fast.yaml` prints each run's steps and CPU
# hours and the study's total on this machine before anything runs.
name: thesis-fast

container:
  diameter: 20.0
  height: 60.0
  mesh_segments: 64              # the study's facets: used only if vibration.frame is lab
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
  friction_grain_grain: 0.5      # tan(0.4637 rad)
  friction_grain_wall: 0.5
  # The study's friction rule (YADE's, no MatchMaker): a contact gets the smaller of its two
  # materials' frictions, so the wall-friction sweep's 0.7 and 0.9 are 0.5 against grains of
  # 0.5, and the grain-friction sweep's 0.1 and 0.3 lower the grain-wall contacts too. The pair
  # version of the friction sweeps is in config/beyond.yaml.
  friction_rule: materials_min
  limit_force: true

vibration:
  gamma: 5.0
  amplitude: 2.0
  phase: 0.0
  law: cosine                    # YADE HarmonicMotionEngine: z = A (cos wt - 1)
  frame: comoving                # the exact cylinder; the study's moving 64 facets where the
                                 # floor's speed throws grains over the rim (see the header)

numerics:
  timestep_fraction: 0.16666667  # t_c/6 of the smallest grain pair; t_c/10 at Gamma 9, A = 6 d
  max_timestep_fraction: 0.16666667   # the stability limit raised to it (default t_c/10)
  skin: 0.3                      # 4 % cheaper than 0.2 at full size, lists exact (bench section 8)
  mpi_ranks: 1

run:
  insertion_fraction: 0.3
  relax_max_time: 400.0
  periods: 512
  output_interval: 0.0625
  early_stop_periods: 3
  # A run that has not arrived and, at 4 times its rate of the last 32 periods, could not
  # arrive in the periods left is stopped "stalled" (at Gamma 1 the bed never leaves the floor;
  # at grain-wall friction 0.1 thesis-mini's tracers rose 0.02-0.05 d in 60 periods). On the
  # committed full-size runs a 16-period window also stops the wall-friction-0.1 run, 24 and
  # 32 only the Gamma 1 runs.
  stall_stop_periods: 32

# A grain thrown over the open rim (seen at ordinary Gamma once a heavy tracer rides the
# surface) is counted and removed instead of ending hours of work. At Gamma 9 the full-size bed
# loses grains from the tenth period on, about 1.3 a period (41-57 over the rim and 6-17 through
# the box's top in 35-48 periods, five seeds of the 4 d tracer): up to 128 (2 % of the bed,
# 0.4 d of bed height) may leave before the run stops.
# The study's stiffness lets a 4 d grain (64 times a small grain's mass) overlap the floor or
# another grain by up to 0.10 d (2.5 % of its radius) when the floor strikes it, with the
# study's time step as with t_c/10 (full-size bidisperse validation): the overlap bound is
# 0.2 d instead of the default 0.1 d, which the size-ratio-4 beds would trip. On these settings
# that bed's largest overlap is 0.125-0.136 d at Gamma 3 and 0.16-0.21 d at Gamma 9 (seeds
# 1-3): at Gamma 9 the bound stopped seed 3's run (docs/study/thesis-fast-seed3).
checks:
  escapes: remove
  max_escapes: 128
  max_overlap: 0.2

seed: 1

# The window after the arrival (docs/physics.md, "After the arrival"): the shortest that gave
# the long runs' verdict and stay fraction (docs/study/after-arrival); the bidisperse
# experiments follow the separation to its plateau, 64 periods after the crossing.
analysis:
  after_arrival_periods: 56

# The tracer rise times of experiments 1 and 2 against the vibration velocity A omega and
# against Gamma, in periods and in time units, each tracer size fitted alone as well
# (target `collapse`, results/collapse/; part of `all`).
collapse: [tracer_gamma, tracer_amplitude]

# The seven experiments of the study (docs/reference.md). Runs of one experiment that differ
# only in their shaking (Gamma, amplitude) shake the same settled bed.
experiments:
  tracer_gamma:
    # Gamma 4.7008 is the study's own "Gamma 5" run (annex: HarmonicMotionEngine f = 0.244 at
    # A = 2, g = 1, file oscil_tracer_4D_G5_A2_32T_): Gamma = A (2 pi f)^2 / g = 4.70, near the
    # onset of period doubling (about 4.6), so the study's exception "at Gamma 5" may belong to
    # 4.70. It shakes the same settled beds as the other Gammas.
    description: "Tracer 2, 3, 4 d; Gamma 1, 2, 3, 4.70 (the study's f = 0.244), 5, 9 at A = 2 d"
    sweep:
      tracer.diameter: [2.0, 3.0, 4.0]
      vibration.gamma: [1.0, 2.0, 3.0, 4.7008, 5.0, 9.0]
    overrides: &over_the_rim_gamma       # the study's moving facets, at t_c/10 (see the header)
      - {when: {vibration.gamma: 9.0},
         set: {vibration: {frame: lab}, numerics: {timestep_fraction: 0.1}}}
  tracer_amplitude:
    description: "Tracer 2, 3, 4 d; Gamma 3 at A = 0.7, 1.2, 2.0, 2.7, 6.0 d"
    set: {vibration: {gamma: 3.0}}
    sweep:
      tracer.diameter: [2.0, 3.0, 4.0]
      vibration.amplitude: [0.7, 1.2, 2.0, 2.7, 6.0]
    overrides: &over_the_rim_amplitude
      - {when: {vibration.amplitude: 6.0},
         set: {vibration: {frame: lab}, numerics: {timestep_fraction: 0.1}}}
  tracer_wall_friction:
    description: "Tracer 2, 3, 4 d; A = 2 d, Gamma 3; grain-wall friction 0.1 to 0.9"
    set: {vibration: {gamma: 3.0}}
    sweep:
      tracer.diameter: [2.0, 3.0, 4.0]
      contact.friction_grain_wall: [0.1, 0.3, 0.5, 0.7, 0.9]
  bidisperse_gamma:
    description: "Bidisperse, large 2, 3, 4 d; Gamma 1, 2, 3, 5, 9 at A = 2 d"
    set: &bidisperse {scene: bidisperse, bed: {grain_count: 3200},
                      analysis: {after_arrival_periods: 64}}
    sweep:
      large.grain_diameter: [2.0, 3.0, 4.0]
      vibration.gamma: [1.0, 2.0, 3.0, 5.0, 9.0]
    overrides: *over_the_rim_gamma
  bidisperse_amplitude:
    description: "Bidisperse, size ratio 4; Gamma 3 at A = 0.7, 1.2, 2.0, 2.7, 6.0 d"
    set: {scene: bidisperse, bed: {grain_count: 3200}, large: {grain_diameter: 4.0},
          analysis: {after_arrival_periods: 64},
          vibration: {gamma: 3.0}}
    sweep:
      vibration.amplitude: [0.7, 1.2, 2.0, 2.7, 6.0]
    overrides: *over_the_rim_amplitude
  bidisperse_wall_friction:
    description: "Bidisperse, size ratio 4; A = 2 d, Gamma 3; grain-wall friction 0.1 to 0.9"
    set: {scene: bidisperse, bed: {grain_count: 3200}, large: {grain_diameter: 4.0},
          analysis: {after_arrival_periods: 64},
          vibration: {gamma: 3.0}}
    sweep:
      contact.friction_grain_wall: [0.1, 0.3, 0.5, 0.7, 0.9]
  bidisperse_grain_friction:
    description: "Bidisperse, size ratio 4; A = 2 d, Gamma 3; grain-grain friction 0.1 to 0.9, wall 0.5"
    set: {scene: bidisperse, bed: {grain_count: 3200}, large: {grain_diameter: 4.0},
          analysis: {after_arrival_periods: 64},
          vibration: {gamma: 3.0}}
    sweep:
      contact.friction_grain_grain: [0.1, 0.3, 0.5, 0.7, 0.9]
