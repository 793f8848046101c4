# Rest samples that mean rest: the full-size thesis-fast scene with the series' new columns
# (bed_vz, z_highest) and the rest test as it stands, the 4 d tracer at Gamma 3, 5 and 9, 16
# outputs a period (8 a period is every other output of the same run: the cadence does not
# change the dynamics), 60 periods at most, thesis-fast's early stop (no stall test: the run is shorter than its window).
#   snakemake -j2 -d RESULTS --configfile docs/study/rest-samples/config16.yaml all
name: rest-samples-16

container: {diameter: 20.0, height: 60.0, mesh_segments: 64, headroom: 30.0}
bed: {grain_diameter: 1.0, size_spread: 0.2, size_classes: 5, density: 1.91, grain_count: 6400}
tracer: {diameter: 4.0, density: 1.91, start_height: 0.0}
contact: {specify: stiffness, damping: absolute, kn: 1.0e+5, kt: 5.0e+4, gamma_n: 16.75,
          gamma_t: 8.375, friction_grain_grain: 0.5, friction_grain_wall: 0.5,
          friction_rule: materials_min, limit_force: true}
vibration: {gamma: 3.0, amplitude: 2.0, phase: 0.0, law: cosine, frame: lab}
numerics: {timestep_fraction: 0.1, skin: 0.3, mpi_ranks: 1}
run: {insertion_fraction: 0.3, relax_max_time: 400.0, periods: 60, output_interval: 0.125,
      early_stop_periods: 5, stall_stop_periods: null}
checks: {escapes: remove, max_escapes: 64, max_overlap: 0.2}
seed: 1

experiments:
  tracer4:
    description: "Tracer 4 d, A = 2 d: Gamma 3, 5, 9 at 16 outputs a period"
    set: {run: {output_interval: 0.0625}}
    sweep:
      vibration.gamma: [3.0, 5.0, 9.0]
