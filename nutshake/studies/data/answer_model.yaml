# The plan's answer time model (nutshake.studies.plan.ANSWER_MODEL), written by
# `bench/plan_check.py --write` from the committed full-size answers (docs/study/levers/answers.csv):
# fitted on the runs named in fitted_on, checked on the others (docs/study/levers/plan_check.md).
answer_model:
  reference:
    gamma: 3.0
    amplitude: 2.0
    friction_grain_grain: 0.5
    friction_grain_wall: 0.5
    container_diameter: 20.0
    grain_count:
      tracer: 6400
      bidisperse: 3200
  tracer:
    times:
      '4': 49.65943015292413
      '3': 68.24184545712318
      '2': 94.87
    gamma_exponent: 0.7942776655500934
    amplitude_exponent: 0.7942776655500934
    gamma_saturation: 5.0
    critical_gamma: 1.0
    fitted_on:
    - tracer2_gamma3
    - tracer3_gamma3
    - tracer3_gamma5
    - tracer3_gamma9
    - tracer4_A0.7
    - tracer4_gamma3
    - tracer4_gamma5
    - tracer4_gamma9
    frictions:
      friction_grain_wall:
        '0.1':
          runs:
          - tracer4_mu_gw0.1
          factor: 1.1880925700982063
        '0.3':
          runs:
          - tracer4_mu_gw0.3
          factor: 0.7199035488306929
  bidisperse:
    times:
      '4': 15.875000000000002
      '3': 26.869999999999997
      '2': 32.86999999999999
    gamma_exponent: 0.0
    amplitude_exponent: 0.69
    fitted_on:
    - bidisperse4_seed1
    - large2_gamma3
    - large3_gamma3
    frictions:
      friction_grain_grain:
        '0.1':
          runs:
          - mu_gg0.1
          factor: 7.299212598425196
        '0.3':
          runs:
          - mu_gg0.3
          factor: 2.0669291338582676
      friction_grain_wall:
        '0.1':
          runs:
          - mu_gw0.1
          factor: 4.401574803149606
        '0.3':
          runs:
          - mu_gw0.3
          factor: 1.6889763779527558
