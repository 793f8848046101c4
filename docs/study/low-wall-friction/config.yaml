# Why a smooth-walled bed flies (issue: the low-wall-friction runs explained): the full-size
# thesis-fast scene (6400 grains, 20 d x 60 d open cylinder, 4 d tracer on the floor, Gamma 3,
# A = 2 d) at grain-wall friction 0.1 and 0.5, shaken 10 periods with no early stop, every
# variant changing one thing against thesis-fast:
#   liggghts         thesis-fast as it stands (LIGGGHTS, moving 64-facet mesh, t_c/10, limit_force)
#   liggghts_dt20    the time step t_c/20
#   liggghts_exact   the exact cylinder at rest in the co-moving frame
#   liggghts_nolimit limit_force off
#   lammps           LAMMPS, analytic cylinder moved with the floor (wiggle)
#   yade             YADE 2023.02a, the study's engine (facetCylinder, materials), 6 periods
# Snapshots of every grain 8 times a period tell where the lost grains went.
#   snakemake -j2 -d RESULTS --configfile docs/study/low-wall-friction/config.yaml all
name: low-wall-friction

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
  friction_grain_grain: 0.5
  friction_grain_wall: 0.5
  limit_force: true

vibration:
  gamma: 3.0
  amplitude: 2.0
  phase: 0.0
  law: cosine
  frame: lab

numerics:
  timestep_fraction: 0.1
  skin: 0.3
  mpi_ranks: 1

run:
  insertion_fraction: 0.3
  relax_max_time: 400.0
  periods: 10
  output_interval: 0.0625
  early_stop_periods: null
  stall_stop_periods: null
  snapshot_interval: 0.125

checks:
  escapes: remove
  max_escapes: 640
  max_overlap: 0.2

seed: 1

experiments:
  flight:
    description: "Full-size bed, 4 d tracer, Gamma 3, A = 2 d: grain-wall friction 0.1 and 0.5, one setting changed at a time, three engines"
    variants:
      liggghts: {}
      liggghts_dt20: {numerics: {timestep_fraction: 0.05}}
      liggghts_exact: {vibration: {frame: comoving}}
      liggghts_nolimit: {contact: {limit_force: false}}
      lammps: {engine: lammps}
      yade: {engine: yade, run: {periods: 6}, checks: {escapes: stop}}
    sweep:
      contact.friction_grain_wall: [0.1, 0.5]
