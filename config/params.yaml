# nutshake default scene: a reduced but genuine Brazil-nut run that finishes `snakemake -j2 all`
# in minutes on 2 cores. Every key, its unit and its default: nutshake/schema/params.schema.yaml
# (or `python -m nutshake schema`). Reduced units: d = m = g = 1, time in sqrt(d/g).
name: default

container:
  diameter: 10.0        # d
  height: 40.0          # d
  mesh_segments: 32
  headroom: 20.0        # d of box above the rim

bed:
  grain_diameter: 1.0   # d
  size_spread: 0.2      # radii uniform in [0.4, 0.6]
  size_classes: 5
  density: 1.91         # m = 1 for d = 1
  grain_count: 1000

tracer:
  diameter: 3.0         # d
  density: 1.91
  start_height: 0.0     # on the bottom

contact:                # the reference study's contact (YADE ViscElMat in series, see docs/physics.md)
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
  amplitude: 2.0        # d
  phase: 0.0
  law: cosine

numerics:
  timestep_fraction: 0.02   # of the smallest collision time (the seed's 1e-4 is about 1/50)
  skin: 0.2
  mpi_ranks: 1

run:
  periods: 80                # the 3 d tracer reaches the surface near period 55
  output_interval: 0.125    # 8 tracer samples per period
  snapshot_interval: 1.0     # every grain once a period, for ParaView (`snakemake vtk`)
  relax_max_time: 200.0

seed: 1

analysis:
  rise_height: 12.5          # d: the study's fixed-height rule at this bed's settled surface
