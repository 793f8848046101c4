# nutshake's cost and answer-time calibration: the numbers the plan (nutshake.studies.plan)
# counts with, measured on this project's machine (2 cores; LIGGGHTS 3.8 and LAMMPS 2021 from
# Debian, YADE 2023.02a). `python -m nutshake plan --calibrate` measures the small-bed analytic
# rates again on the machine it runs on and writes them to results/calibration.json, which
# the plan lays over these. Each entry says where it was measured (provenance).

rates:
  # Particle-steps per CPU second of one rank, with two jobs at a time (snakemake -j2), per
  # engine, walls and bed size ("small": below large_bed atoms; "large": the reference study's
  # 6400-grain bed). A shaken bed's rate is given at the time step `shaken_at` (a fraction of
  # the smallest collision time) and scales as (1 + step_cost f_ref) / (1 + step_cost f).
  liggghts/analytic/small:
    rest: 7.6e+6
    shaken: 1.4e+7
    shaken_at: 0.04
    provenance: "the 15 thesis-mini tracer_gamma runs (600 grains, t_c/25): 1.3-1.6e7 shaken (Gamma 2-9), 7.6e6 at Gamma 1"
  liggghts/analytic/large:
    rest: 1.5e+7
    # Refitted (2026-12-24, bench/plan_refit.py, docs/study/plan-refit): 7.9e6 and 6.1e6 over
    # 1.152, the shakes of seeds 1-2 of config/thesis-fast.yaml measuring 1.152 x the plan's.
    shaken: 6.86e+6
    shaken_at: 0.1
    # Not measured: the moving mesh's Gamma 1 rate (4.9e6) times this walls' shaken rate over
    # the mesh's (7.9e6 / 6.3e6); without it a shake riding the floor would count at the rest
    # rate, 3 times cheaper than the mesh measured it.
    unlifted: 5.30e+6
    unlifted_at: 0.1
    provenance: "the full-size validation's co-moving runs (6400 grains, t_c/10, Gamma 3, three seeds) over the shake and its settling; at rest the relaxation of a 6400-grain bed at t_c/10 (docs/study/fullsize-validation)"
  liggghts/mesh/small:
    rest: 5.0e+6
    shaken: 8.0e+6
    shaken_at: 0.04
    provenance: "the trade-off study (docs/tradeoff.md): the co-moving frame 1.6-1.8x cheaper than the mesh"
  liggghts/mesh/large:
    rest: 1.3e+7
    # Refitted as the analytic walls' (6.3e6 and 4.9e6 over 1.152).
    shaken: 5.47e+6
    shaken_at: 0.1
    unlifted: 4.25e+6
    unlifted_at: 0.1
    provenance: "the validation's runs at t_c/10 (6.3e6; at 1e-4 = t_c/54 8.9e6, which sets step_cost); at rest the relaxation at 1e-4; unlifted (Gamma <= 1, the bed riding the floor): experiment 1's Gamma 1 runs at full size, 1358 and 1391 CPU s (docs/study/fullsize-thesis-fast)"
  lammps/analytic/small:
    rest: 1.1e+7
    shaken: 2.1e+7
    shaken_at: 0.04
    provenance: "1.5x LIGGGHTS on the same analytic walls (thesis-mini scene, 30 periods, docs/benchmarks.md)"
  lammps/analytic/large:
    rest: 2.2e+7
    shaken: 1.2e+7
    shaken_at: 0.1
    provenance: "1.5x LIGGGHTS's large analytic rates (the small-bed ratio; not measured at full size)"
  yade/mesh/small:
    rest: 1.8e+6
    shaken: 2.4e+6
    shaken_at: 0.04
    provenance: "bench/three_engines.py (401 grains, 32 facets: pack and relax 1.3-2.4e6 with the start-up, shake 2.4e6 at t_c/25; docs/study/three-engines)"
  yade/mesh/large:
    rest: 1.15e+6
    shaken: 1.5e+6
    shaken_at: 0.0185
    provenance: "measured when the project was sized: 6400 grains at rest 180 steps/s; 1500 grains shaken 1020 steps/s at dt 1e-4 = t_c/54"

large_bed: 2000              # atoms: from here on a bed is "large"
# CPU seconds a shake costs beyond its steps (the engine's start, the checkpoints, the early
# stop's checks, the compression of its records): 31 s fitted on the 99 shakes of seeds 1-2 of
# config/thesis-fast.yaml (bench/plan_refit.py; docs/study/plan-refit).
shake_fixed_cpu_s: 31
step_cost: 5.6               # per unit of dt / t_c (the mesh at t_c/10 against t_c/54)
efficiency_per_doubling: 0.9 # MPI: 2 ranks 1.8x (measured 1.68-1.87x)
relax_time_expected: 30.0    # time units of relaxation counted (beds settled within 8-30)

# A large grain's neighbour list holds about (D/d)^2 small grains: off the measured beds a
# large grain counts as 1 + large_grain_pairs (D/d)^2 small ones.
large_grain_pairs: 1.69
large_grain_pairs_provenance: "the full-size bidisperse validation (size ratio 4, 3200 small and 50 large grains: 1.40 times the particle-steps cost of the tracer bed, with either time step; docs/study/fullsize-validation)"

# The cost of a particle-step on a full-size bed, relative to the bed the large rates were
# measured on (6400 grains, a 4 d tracer): the largest grain sets the neighbour bins.
size_cost:
  tracer: {2.0: 0.83, 3.0: 0.92, 4.0: 1.05}
  bidisperse: {2.0: 0.99, 3.0: 1.07, 4.0: 1.42}
size_cost_provenance: "thesis-fast at full size, experiment 1 and the bidisperse beds at Gamma 3 (4 d: 0.94-1.20 over Gamma 2-9; docs/study/fullsize-thesis-fast)"

# The answer time model: the periods a run needs before its answer starts to hold, at the
# reference's shaking and frictions, scaled by ((min(Gamma, gamma_saturation) - critical_gamma)
# / (3 - critical_gamma))^-gamma_exponent (A / 2)^-amplitude_exponent (docs/fullsize.md).
answer_model:
  reference: {gamma: 3.0, amplitude: 2.0, friction_grain_grain: 0.5, friction_grain_wall: 0.5,
              container_diameter: 20.0, grain_count: {tracer: 6400, bidisperse: 3200}}
  tracer:
    times: {4.0: 48.9, 3.0: 78.0, 2.0: 104.0}
    gamma_exponent: 0.82
    amplitude_exponent: 0.82
    gamma_saturation: 5.0
    critical_gamma: 1.0
    provenance: "experiment 1 at full size with config/thesis-fast.yaml and the 4 d tracer at A = 0.7 d (nine runs, one seed each, every run within 18 % of the fit; bench/fullsize_runs.py, docs/study/fullsize-thesis-fast/facets64/table.md)"
  bidisperse:
    times: {4.0: 14.2, 3.0: 26.0, 2.0: 32.0}
    gamma_exponent: 0.0
    amplitude_exponent: 0.69
    provenance: "size ratio 4 from the validation (3 seeds), 3 and 2 from one seed each (docs/study/fullsize-thesis-fast); the exponents from thesis-mini (Gamma barely matters; amplitude b_A 0.69)"

# The fraction of periods with a rest sample at full size, interpolated linearly in Gamma.
rest_fraction: [[3.0, 1.0], [5.0, 0.83], [9.0, 0.42]]
rest_fraction_provenance: "experiment 1 at full size with the former rest test (1.0 up to Gamma 3, 0.77-0.90 at Gamma 5, 0.36-0.47 at Gamma 9)"
