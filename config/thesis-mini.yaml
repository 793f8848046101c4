# The reference study's seven experiments reduced for 2 cores, in the co-moving frame: a
# 10 d x 50 d cylinder of 600 grains (tracer) and a 12 d x 60 d one of 1300 small grains and as
# much volume of large ones (bidisperse), both with a lid, at most 60 and 30 periods, a run ending
# once its answer held 5 periods (each choice and its reason: docs/thesis-mini.md).
name: thesis-mini

container: {diameter: 10.0, height: 50.0, mesh_segments: 32, lid: true}
bed: {grain_diameter: 1.0, size_spread: 0.2, size_classes: 5, density: 1.91, grain_count: 600}
tracer: {diameter: 3.0, density: 1.91, start_height: 0.0}
large: {grain_diameter: 3.0, size_spread: 0.2, size_classes: 3, density: 1.91}
contact: {specify: stiffness, damping: absolute, kn: 1.0e+5, kt: 5.0e+4, gamma_n: 16.75,
          gamma_t: 8.375, friction_grain_grain: 0.5, friction_grain_wall: 0.5, limit_force: true}
vibration: {gamma: 3.0, amplitude: 2.0, phase: 0.0, law: cosine, frame: comoving}
numerics: {timestep_fraction: 0.04, skin: 0.2, mpi_ranks: 1}
run: {periods: 60, output_interval: 0.125, relax_max_time: 200.0, early_stop_periods: 5}
# The study's fixed-height rule at the settled surface of this bed (about 8 d; the study's 20 d
# is at the surface of its 19.5 d bed), read at every output as the study did.
analysis: {rise_height: 8.0}
seed: 1

# The seven experiments of the study (docs/reference.md). Runs of one experiment that differ
# only in their shaking (Gamma, amplitude) shake the same settled bed.
experiments:
  tracer_gamma:
    description: "Tracer 2, 3, 4 d; Gamma 1, 2, 3, 5, 9 at A = 2 d"
    sweep:
      tracer.diameter: [2.0, 3.0, 4.0]
      vibration.gamma: [1.0, 2.0, 3.0, 5.0, 9.0]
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
    set: {scene: bidisperse, bed: {grain_count: 1300}, checks: {max_overlap: 0.2},
          container: &wide {diameter: 12.0, height: 60.0, mesh_segments: 32, lid: true},
          run: &short {periods: 30, insertion_fraction: 0.4}}
    sweep:
      large.grain_diameter: [2.0, 3.0, 4.0]
      vibration.gamma: [1.0, 2.0, 3.0, 5.0, 9.0]
  bidisperse_amplitude:
    description: "Bidisperse, size ratio 4; Gamma 3 at A = 0.7, 1.2, 2.0, 2.7, 6.0 d"
    set: {scene: bidisperse, bed: {grain_count: 1300}, checks: {max_overlap: 0.2}, container: *wide, run: *short, large: {grain_diameter: 4.0},
          vibration: {gamma: 3.0}}
    sweep:
      vibration.amplitude: [0.7, 1.2, 2.0, 2.7, 6.0]
  bidisperse_wall_friction:
    description: "Bidisperse, size ratio 4; A = 2 d, Gamma 3; grain-wall friction 0.1 to 0.9"
    set: {scene: bidisperse, bed: {grain_count: 1300}, checks: {max_overlap: 0.2}, container: *wide, run: *short, large: {grain_diameter: 4.0},
          vibration: {gamma: 3.0}}
    sweep:
      contact.friction_grain_wall: [0.1, 0.3, 0.5, 0.7, 0.9]
  bidisperse_grain_friction:
    description: "Bidisperse, size ratio 4; A = 2 d, Gamma 3; grain-grain friction 0.1 to 0.9, wall 0.5"
    set: {scene: bidisperse, bed: {grain_count: 1300}, checks: {max_overlap: 0.2}, container: *wide, run: *short, large: {grain_diameter: 4.0},
          vibration: {gamma: 3.0}}
    sweep:
      contact.friction_grain_grain: [0.1, 0.3, 0.5, 0.7, 0.9]
