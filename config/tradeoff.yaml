# The speed-accuracy trade-off study (`snakemake -j2 tradeoff`; results/tradeoff/): thesis-mini's
# bidisperse bed at Gamma 3, A = 2 d, 25 periods without early stop; each variant changes one knob
# and runs three seeds; the answer compared is the crossing time (docs/tradeoff.md).
name: tradeoff

scene: bidisperse
container: {diameter: 12.0, height: 40.0, mesh_segments: 32, lid: true}
bed: {grain_diameter: 1.0, size_spread: 0.2, size_classes: 5, density: 1.91, grain_count: 600}
large: {grain_diameter: 3.0, size_spread: 0.2, size_classes: 3, density: 1.91}
contact: {specify: stiffness, damping: absolute, kn: 1.0e+5, kt: 5.0e+4, gamma_n: 16.75,
          gamma_t: 8.375, friction_grain_grain: 0.5, friction_grain_wall: 0.5, limit_force: true}
vibration: {gamma: 3.0, amplitude: 2.0, phase: 0.0, law: cosine, frame: lab}
numerics: {timestep_fraction: 0.04, skin: 0.2, mpi_ranks: 1}
run: {periods: 25, output_interval: 0.125, relax_max_time: 200.0}
checks: {max_overlap: 0.2}
seed: 1

experiments:
  tradeoff:
    description: "One knob at a time against the reference, three seeds each"
    reference: reference
    variants:
      reference: {}
      dt_1_100: {numerics: {timestep_fraction: 0.01}}
      dt_1_50: {numerics: {timestep_fraction: 0.02}}
      dt_1_10: {numerics: {timestep_fraction: 0.1}}
      # Softer contacts at the same restitution: kn, kt by s, the dashpots by sqrt(s); the overlap
      # check is relaxed for 1/16 so that its error is measured (kn/64 loses a grain through the wall:
      # docs/config.md, "The study configs").
      stiffness_1_4: {contact: {kn: 2.5e+4, kt: 1.25e+4, gamma_n: 8.375, gamma_t: 4.1875}}
      stiffness_1_16: {contact: {kn: 6250.0, kt: 3125.0, gamma_n: 4.1875, gamma_t: 2.09375},
                       checks: {max_overlap: 0.5}}
      mesh_16: {container: {mesh_segments: 16}}
      mesh_64: {container: {mesh_segments: 64}}
      comoving: {vibration: {frame: comoving}}
      diameter_9: {container: {diameter: 9.0}, bed: {grain_count: 338}}
      diameter_15: {container: {diameter: 15.0}, bed: {grain_count: 938}}
      cadence_4: {run: {output_interval: 0.25}}
      cadence_16: {run: {output_interval: 0.0625}}
      skin_0.1: {numerics: {skin: 0.1}}
      skin_0.4: {numerics: {skin: 0.4}}
    sweep:
      seed: [1, 2, 3]
