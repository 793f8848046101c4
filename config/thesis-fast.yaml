# The reference study at full size, made affordable: the scene and the seven experiments of
# config/thesis.yaml (20 d x 60 d, 6400 grains, 512 periods at most), with the settings that
# the speed-accuracy study and the full-size validation found inside the seed-to-seed spread
# (docs/study/fullsize-validation, docs/tradeoff.md):
#   - time step t_c/6 of the smallest grain pair in the exact cylinder (the stability limit
#     raised to it), t_c/10 in the moving facets, instead of the seed's 1e-4 (about t_c/54).
#     t_c/10 was inside the seed spread on the full-size cases; t_c/6 against t_c/10 in the
#     exact cylinder, five paired seeds each, moved the 4 d tracer's rise in 24 T by
#     +0.14 ± 0.52 d, the 3 d one's by -0.01 ± 0.59 d, the bidisperse crossing by
#     -0.60 ± 1.13 T and, at Gamma 9, the study's-rule time by -0.25 ± 3.73 T; against the
#     study's own settings the exact cylinder at t_c/6 is -0.19 ± 0.87 d, -0.14 ± 0.42 d and
#     -0.38 ± 1.14 T (5, 3 and 3 seeds), but against the facets at t_c/10 (thesis-fast's
#     former setting) the bidisperse crossing moved -1.23 ± 1.34 T, more than the
#     study's 3-seed sd of 1.00 T (docs/study/levers, section 8). The engine's restitution at
#     6 steps a collision: within 0.3 % on the mean, 1.2-1.7 % from one contact to the next
#     (bench/timestep_restitution.py). A period costs 1.38 times less side by side at Gamma 3
#     (neighbour-list builds, set by the fastest grains, do not follow the step; over whole
#     Gamma 9 runs the saving vanished, so the facet runs keep t_c/10);
#   - the exact cylinder of the co-moving frame (1.1-1.6x cheaper a shake than the study's
#     moving 64 facets, CPU, paired runs, mostly under load; inside the seed spread on five
#     paired seeds for the 4 d and 3 d tracers and the size-ratio-4 bidisperse bed at Gamma 3,
#     docs/study/levers sections 7-8), except where the floor's peak speed A omega reaches
#     sqrt(18 g d) (Gamma 9 at A = 2 d, A = 6 d at Gamma 3: the `overrides` of those sweeps):
#     there the bed throws grains over the study's 60 d rim (41-57 of 6400 in 35-48 periods at
#     Gamma 9, five seeds), which the rimless exact cylinder keeps, and its answer came 4 T
#     later by the study's rule (+4.2 ± 5.9 T, and +4.0 ± 2.8 T, 95 % interval +0.5 to +7.4,
#     with t_c/6): those 10 runs keep the study's moving facets and t_c/10, thesis-fast's
#     former settings, each on a bed of its own. With both, `nutshake plan` expects 5.3 CPU h
#     (49.3 h bound; 2.7 h with -j2 here), against 8.9 (79.4) with the facets and t_c/10
#     everywhere and 6.9 (62.1) with this container at t_c/10;
#   - early stop once the answer has held at 3 rest samples in a row, or once a run that has
#     not arrived has stalled over 32 periods (run.stall_stop_periods): re-read on the 16
#     committed full-size runs, 3 rest samples give every arrival and stay verdict that 5 gave
#     (2 or fewer changed two "does not stay" verdicts), and a 32-period window stops the
#     Gamma 1 runs at period 32 and no other run (docs/study/levers/stop_streak.md);
#   - a run that is the very simulation of another (under the friction rule the wall sweep's
#     0.5, 0.7 and 0.9 are the Gamma sweep's Gamma 3 run; in the co-moving frame the box does
#     not follow the amplitude, so the amplitude sweep's A = 2 is it too) is shaken once: 17 of 78;
#   - neighbour skin 0.3 d (4 % cheaper than 0.2 at full size; the lists are exact at any skin);
#   - 16 outputs a period: a rest sample needs the bed moving with the floor, and at Gamma 5
#     the full-size bed rests in 16 of 39 periods at 16 outputs a period against 12 at 8, for
#     4.5 % more CPU (at Gamma 9 it rests in none: docs/study/rest-samples);
#   - grains leaving over the open rim counted and removed (checks.escapes: remove), up to 128
#     (2 % of the bed, 0.4 d of its height): at Gamma 9 the study's container lost 53-67 grains
#     in 35-48 periods (five seeds), and two of five runs reached the former limit of 64 before
#     48 periods;
#   - one MPI rank per run and two runs at once (snakemake -j2): measured on this bed, two
#     1-rank runs at once do 1.90x the runs per hour of one alone, one run on 2 ranks 1.34x
#     (bench/run.py section 7).
# `python -m nutshake plan config/thesis-fast.yaml` prints each run's steps and CPU hours and the
# study's total on this machine before anything runs.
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
    set: &bidisperse {scene: bidisperse, bed: {grain_count: 3200}}
    sweep:
      large.grain_diameter: [2.0, 3.0, 4.0]
      vibration.gamma: [1.0, 2.0, 3.0, 5.0, 9.0]
    overrides: *over_the_rim_gamma
  bidisperse_amplitude:
    description: "Bidisperse, size ratio 4; Gamma 3 at A = 0.7, 1.2, 2.0, 2.7, 6.0 d"
    set: {scene: bidisperse, bed: {grain_count: 3200}, large: {grain_diameter: 4.0},
          vibration: {gamma: 3.0}}
    sweep:
      vibration.amplitude: [0.7, 1.2, 2.0, 2.7, 6.0]
    overrides: *over_the_rim_amplitude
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
