# Rest samples that mean rest (issue: no flight counted as an arrival): the full-size
# thesis-fast scene re-run with the series' new columns (the bed's centre-of-mass velocity
# bed_vz and the highest grain z_highest), to measure the rest test's bounds and the output
# cadence it needs: the 4 d tracer at Gamma 3, 4.70 (the study's f = 0.244), 5 and 9 and the
# 3 d tracer at Gamma 9, at 8 and 16 outputs a period, on the same settled beds (seed 1, as
# docs/study/fullsize-thesis-fast). thesis-fast's early stop and stall test, 90 periods at most.
#   snakemake -j2 -d RESULTS --configfile docs/study/rest-samples/config.yaml all
name: rest-samples

container: {diameter: 20.0, height: 60.0, mesh_segments: 64, headroom: 30.0}
bed: {grain_diameter: 1.0, size_spread: 0.2, size_classes: 5, density: 1.91, grain_count: 6400}
tracer: {diameter: 4.0, density: 1.91, start_height: 0.0}
contact: {specify: stiffness, damping: absolute, kn: 1.0e+5, kt: 5.0e+4, gamma_n: 16.75,
          gamma_t: 8.375, friction_grain_grain: 0.5, friction_grain_wall: 0.5,
          friction_rule: materials_min, limit_force: true}
vibration: {gamma: 3.0, amplitude: 2.0, phase: 0.0, law: cosine, frame: lab}
numerics: {timestep_fraction: 0.1, skin: 0.3, mpi_ranks: 1}
run: {insertion_fraction: 0.3, relax_max_time: 400.0, periods: 90, output_interval: 0.125,
      early_stop_periods: 5, stall_stop_periods: 64}
checks: {escapes: remove, max_escapes: 64, max_overlap: 0.2}
seed: 1

experiments:
  tracer4:
    description: "Tracer 4 d, A = 2 d: Gamma 3, 4.70, 5, 9 at 8 and 16 outputs a period"
    variants:
      out8: {run: {output_interval: 0.125}}
      out16: {run: {output_interval: 0.0625}}
    sweep:
      vibration.gamma: [3.0, 4.7008, 5.0, 9.0]
  tracer3:
    description: "Tracer 3 d, A = 2 d: Gamma 9 at 8 and 16 outputs a period"
    set: {tracer: {diameter: 3.0}, vibration: {gamma: 9.0}}
    variants:
      out8: {run: {output_interval: 0.125}}
      out16: {run: {output_interval: 0.0625}}
    sweep: {}
