# Beyond the reference study (docs/beyond.md: what each experiment asks and its results): walls,
# aspect ratio, tracer density (from the floor and dropped on top), the collapse's Gamma and
# amplitude sweeps, and the friction sweeps under the pair rule, at thesis-mini's scale with seeds.
# `snakemake -j2 --configfile config/beyond.yaml all` runs them (about an hour on 2 cores).
name: beyond

container: {height: 50.0, lid: true}
bed: {grain_diameter: 1.0, size_spread: 0.2, size_classes: 5, density: 1.91, grain_count: 600}
tracer: {diameter: 3.0, density: 1.91}
contact: {specify: stiffness, damping: absolute, kn: 1.0e+5, kt: 5.0e+4, gamma_n: 16.75,
          gamma_t: 8.375, friction_grain_grain: 0.5, friction_grain_wall: 0.5, limit_force: true}
vibration: {gamma: 3.0, amplitude: 2.0, phase: 0.0, law: cosine, frame: comoving}
numerics: {timestep_fraction: 0.04, skin: 0.3, mpi_ranks: 1}
# A run ends once its answer has held for 5 periods, or when at its rate over the last 24
# periods (times 4) it could not arrive in the periods left.
run: {periods: 60, output_interval: 0.125, relax_max_time: 200.0, early_stop_periods: 5,
      stall_stop_periods: 24}
analysis: {rise_height: 8.0}
seed: 1

# The experiments whose tracer rise times the target `collapse` puts against A omega and
# against Gamma (results/collapse/).
collapse: [collapse_gamma, collapse_amplitude]

experiments:
  walls:
    description: "Tracer 3 and 4 d, Gamma 3, A = 2 d: the 10 d cylinder against a periodic box of the same cross-section"
    variants:
      cylinder: {container: {shape: cylinder, diameter: 10.0}}
      periodic_box: {container: {shape: periodic_box, width: 8.8623}}
    sweep:
      tracer.diameter: [3.0, 4.0]
      seed: [1, 2, 3]
  aspect_ratio:
    description: "Tracer 3 d, Gamma 3, A = 2 d: cylinder diameter 6 to 14 d at a fixed fill height of 8 d"
    figure: aspect_ratio
    set: {bed: {grain_count: null, fill_height: 8.0}}
    sweep:
      container.diameter: [6.0, 8.0, 10.0, 14.0]
      seed: [1, 2]
  density:
    description: "Tracer 3 d, Gamma 3, A = 2 d in the 10 d cylinder: tracer density 1/4 to 4 times the bed's, from the floor and from the surface"
    figure: density_ratio
    variants:
      floor: {tracer: {start: floor}}
      top: {tracer: {start: top}, run: {periods: 30, early_stop_periods: null,
                                        stall_stop_periods: null}}
    sweep:
      tracer.density: [0.4775, 0.955, 1.91, 3.82, 7.64]
      seed: [1, 2]
  collapse_gamma:
    description: "Tracer 4 d in the 10 d cylinder; Gamma 2, 3, 5, 9 at A = 2 d"
    set: {tracer: {diameter: 4.0}}
    sweep:
      vibration.gamma: [2.0, 3.0, 5.0, 9.0]
      seed: [1, 2]
  collapse_amplitude:
    description: "Tracer 4 d in the 10 d cylinder; Gamma 3 at A = 1.2, 2.0, 2.7, 6.0 d"
    set: {tracer: {diameter: 4.0}}
    sweep:
      vibration.amplitude: [1.2, 2.0, 2.7, 6.0]
      seed: [1, 2]
  wall_friction_pair:
    description: "Tracer 3 and 4 d in the 10 d cylinder, Gamma 3, A = 2 d: grain-wall friction 0.1 to 0.9 as configured (friction_rule pair)"
    set: {contact: {friction_rule: pair}}
    sweep:
      tracer.diameter: [3.0, 4.0]
      contact.friction_grain_wall: [0.1, 0.3, 0.5, 0.7, 0.9]
  grain_friction_pair:
    description: "Tracer 4 d in the 10 d cylinder, Gamma 3, A = 2 d: grain-grain friction 0.1 to 0.9 as configured, wall 0.5 (friction_rule pair)"
    set: {contact: {friction_rule: pair}, tracer: {diameter: 4.0}}
    sweep:
      contact.friction_grain_grain: [0.1, 0.3, 0.5, 0.7, 0.9]
