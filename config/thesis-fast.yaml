# The reference study at full size, made affordable: config/thesis.yaml's scene and seven
# experiments with the settings measured inside the seed-to-seed spread (each setting and its
# evidence: docs/fullsize.md, "thesis-fast"; the window after the arrival: docs/study/after-arrival).
# `python -m nutshake plan config/thesis-fast.yaml` prints its cost before anything runs.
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
  # A run that has not arrived and, at 4 times its rate of the last 32 periods, could not arrive in
  # the periods left is stopped "stalled" (the window's choice: docs/fullsize.md).
  stall_stop_periods: 32

# A grain thrown over the open rim is counted and removed, up to 128 (2 % of the bed), instead
# of ending the run; the overlap bound is 0.2 d (a 4 d grain struck by the floor overlaps up to
# 0.10-0.21 d). The measurements: docs/fullsize.md ("overlap bound", "escapes").
checks:
  escapes: remove
  max_escapes: 128
  max_overlap: 0.2

seed: 1

# The window after the arrival (docs/physics.md, "After the arrival"): the shortest that gave
# the long runs' verdict and stay fraction (docs/study/after-arrival); the bidisperse
# experiments follow the separation to its plateau, 64 periods after the crossing.
analysis:
  after_arrival_periods: 64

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
