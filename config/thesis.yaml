# The reference study at full size (docs/reference.md; the thesis annex script
# "oscillat_tracer_4D_G5_A2"): a 20 d x 60 d cylinder of 64 facets, 6400 grains, a 4 d tracer,
# Gamma 5 at A = 2 d, 512 periods, dt = 1e-4. Its contact and cost: docs/fullsize.md; the
# faster setting of the same study: config/thesis-fast.yaml.
name: thesis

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

numerics:
  timestep: 1.0e-4               # the seed's O.dt (rounded down so that a period is whole steps)
  skin: 0.2
  mpi_ranks: 2

run:
  insertion_fraction: 0.3
  relax_max_time: 400.0
  periods: 512
  output_interval: 0.125

# A 4 d grain (64 times a small grain's mass) overlaps the floor or another grain by up to
# 0.10 d (2.5 % of its radius) at the study's stiffness when the floor strikes it (full-size
# bidisperse validation, docs/fullsize.md): the overlap bound is 0.2 d, not the default 0.1 d.
checks:
  max_overlap: 0.2

seed: 1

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
  tracer_amplitude:
    description: "Tracer 2, 3, 4 d; Gamma 3 at A = 0.7, 1.2, 2.0, 2.7, 6.0 d"
    set: {vibration: {gamma: 3.0}}
    sweep:
      tracer.diameter: [2.0, 3.0, 4.0]
      vibration.amplitude: [0.7, 1.2, 2.0, 2.7, 6.0]
  tracer_wall_friction:
    description: "Tracer 2, 3, 4 d; A = 2 d, Gamma 3; grain-wall friction 0.1 to 0.9"
    set: {vibration: {gamma: 3.0}}
    sweep:
      tracer.diameter: [2.0, 3.0, 4.0]
      contact.friction_grain_wall: [0.1, 0.3, 0.5, 0.7, 0.9]
  bidisperse_gamma:
    description: "Bidisperse, large 2, 3, 4 d; Gamma 1, 2, 3, 5, 9 at A = 2 d"
    set: &bidisperse {scene: bidisperse, bed: {grain_count: 3200}}
    sweep:
      large.grain_diameter: [2.0, 3.0, 4.0]
      vibration.gamma: [1.0, 2.0, 3.0, 5.0, 9.0]
  bidisperse_amplitude:
    description: "Bidisperse, size ratio 4; Gamma 3 at A = 0.7, 1.2, 2.0, 2.7, 6.0 d"
    set: {scene: bidisperse, bed: {grain_count: 3200}, large: {grain_diameter: 4.0},
          vibration: {gamma: 3.0}}
    sweep:
      vibration.amplitude: [0.7, 1.2, 2.0, 2.7, 6.0]
  bidisperse_wall_friction:
    description: "Bidisperse, size ratio 4; A = 2 d, Gamma 3; grain-wall friction 0.1 to 0.9"
    set: {scene: bidisperse, bed: {grain_count: 3200}, large: {grain_diameter: 4.0},
          vibration: {gamma: 3.0}}
    sweep:
      contact.friction_grain_wall: [0.1, 0.3, 0.5, 0.7, 0.9]
  bidisperse_grain_friction:
    description: "Bidisperse, size ratio 4; A = 2 d, Gamma 3; grain-grain friction 0.1 to 0.9, wall 0.5"
    set: {scene: bidisperse, bed: {grain_count: 3200}, large: {grain_diameter: 4.0},
          vibration: {gamma: 3.0}}
    sweep:
      contact.friction_grain_grain: [0.1, 0.3, 0.5, 0.7, 0.9]
