$schema: "https://json-schema.org/draft/2020-12/schema"
$id: "https://nutshake.invalid/schema/params.schema.yaml"
title: nutshake scene configuration
description: >
  One vibrated-bed scene (container, bed, tracer, contact law, vibration, numerics, run lengths,
  seeds). Reduced units throughout: lengths in units of the small-grain mean diameter d, masses
  in units of the grain mass m (density 1.91 gives m = 1 for d = 1), accelerations in units of g,
  time in units of sqrt(d/g). Every leaf key carries a description, a unit and a default.
  Keys marked "one of" are alternatives: give exactly one of them, leave the others null.
type: object
additionalProperties: false
properties:
  name:
    description: Name of the run; its results go to results/<name>/.
    unit: "-"
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
    maxLength: 64
    default: default
  scene:
    description: >
      'tracer': one large grain on the bottom under a polydisperse bed. 'bidisperse': two
      polydisperse families of equal settled height, the large family (section 'large') at the
      bottom, the small one (section 'bed') on top.
    unit: "-"
    type: string
    enum: [tracer, bidisperse]
    default: tracer
  engine:
    description: >
      Simulator that runs the decks: 'liggghts' (LIGGGHTS 3.8: the container is an STL mesh
      moved by fix move/mesh, or primitive walls at rest in the co-moving frame) or 'lammps'
      (LAMMPS with the GRANULAR package: analytic cylinder and floor moved by fix wall/gran
      wiggle, cosine law with phase 0 only, or at rest in the co-moving frame) or 'yade' (YADE
      2023.02a, the reference study's engine: ViscElMat materials, a facetCylinder moved by a
      HarmonicMotionEngine; lab frame, cylinder, absolute damping).
    unit: "-"
    type: string
    enum: [liggghts, lammps, yade]
    default: liggghts

  container:
    description: >
      Vertical cylinder with a closed bottom and an open top (or a lid), an STL mesh or analytic
      walls (see vibration.frame); or a box periodic in x and y with a floor and no side wall
      (shape periodic_box: the study's "infinite width").
    type: object
    additionalProperties: false
    default: {}
    properties:
      shape:
        description: >
          cylinder (the study's container) or periodic_box (a square box of side width, periodic
          in x and y: no side wall, so no wall-driven convection; container.diameter and
          mesh_segments do not apply and are refused; LIGGGHTS needs vibration.frame comoving,
          where the floor stands still).
        unit: "-"
        enum: [cylinder, periodic_box]
        default: cylinder
      width:
        description: Side of the periodic box (shape periodic_box, where it is required; refused for a cylinder).
        unit: d
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
      diameter:
        description: Inner diameter of the cylinder (shape cylinder only; null in a periodic box).
        unit: d
        type: [number, "null"]
        exclusiveMinimum: 0
        default: 10.0
      height:
        description: Height of the cylinder wall above its floor.
        unit: d
        type: number
        exclusiveMinimum: 0
        default: 40.0
      mesh_segments:
        description: Number of flat facets around the cylinder wall (the floor is a fan of as many triangles); mesh containers only (LIGGGHTS in the lab frame; null in a periodic box).
        unit: "-"
        type: [integer, "null"]
        minimum: 8
        maximum: 1024
        default: 32
      walls:
        description: >
          How the cylinder's walls are modelled. 'auto': a faceted STL mesh where the engine moves
          one (LIGGGHTS and YADE in the lab frame), the exact (analytic) cylinder otherwise.
          'mesh': the faceted mesh of mesh_segments facets, also in the co-moving frame, where it
          stands still (LIGGGHTS): it tells the facets' effect apart from the frame's. 'analytic':
          the exact cylinder (LIGGGHTS: co-moving frame only, its primitive walls cannot move;
          LAMMPS: always). A cylinder only.
        unit: "-"
        type: string
        enum: [auto, mesh, analytic]
        default: auto
      lid:
        description: >
          Close the top of the cylinder with a lid that moves with it (the study's container is
          open; a lid keeps grains in at violent shaking, e.g. Gamma 9 at A = 6).
        unit: "-"
        type: boolean
        default: false
      headroom:
        description: >
          Height of the simulation box above the rim of the cylinder, so that grains thrown above
          the rim stay in the box (a grain that leaves the box stops the run with "Lost atoms").
        unit: d
        type: number
        minimum: 0
        default: 20.0

  bed:
    description: Polydisperse bed of small grains, radii uniform in [r (1 - spread), r (1 + spread)] by number.
    type: object
    additionalProperties: false
    default: {}
    properties:
      grain_diameter:
        description: Mean diameter of the bed grains (the length unit d of the study is 1).
        unit: d
        type: number
        exclusiveMinimum: 0
        default: 1.0
      size_spread:
        description: Relative half-width of the uniform radius distribution (0.2 gives radii in [0.4, 0.6] for d = 1).
        unit: "-"
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.2
      size_classes:
        description: >
          Number of discrete radius classes that approximate the uniform distribution (equal
          numbers of grains per class, class radii at the bin centres). Forced to 1 when
          size_spread is 0.
        unit: "-"
        type: integer
        minimum: 1
        maximum: 20
        default: 5
      density:
        description: Density of the bed grains.
        unit: m / d^3
        type: number
        exclusiveMinimum: 0
        default: 1.91
      grain_count:
        description: "Number of bed grains (one of: grain_count, fill_height)."
        unit: "-"
        type: [integer, "null"]
        minimum: 1
        default: 1200
      fill_height:
        description: "Settled bed height to fill, from which the grain count is derived with packing_fraction (one of: grain_count, fill_height)."
        unit: d
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
      packing_fraction:
        description: Packing fraction assumed for the settled bed when the grain count is derived from fill_height.
        unit: "-"
        type: number
        exclusiveMinimum: 0
        maximum: 0.74
        default: 0.57

  large:
    description: The large family of the bidisperse scene (radii uniform by number, like the bed).
    type: object
    additionalProperties: false
    default: {}
    properties:
      grain_diameter:
        description: Mean diameter of the large grains.
        unit: d
        type: number
        exclusiveMinimum: 0
        default: 3.0
      size_spread:
        description: Relative half-width of the large grains' uniform radius distribution.
        unit: "-"
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.2
      size_classes:
        description: Number of discrete radius classes of the large family.
        unit: "-"
        type: integer
        minimum: 1
        maximum: 20
        default: 3
      density:
        description: Density of the large grains.
        unit: m / d^3
        type: number
        exclusiveMinimum: 0
        default: 1.91
      grain_count:
        description: "Number of large grains (null: as many as fill the same settled height as the small family, the study's equal bed heights)."
        unit: "-"
        type: [integer, "null"]
        minimum: 1
        default: null

  tracer:
    description: One large grain, on the axis, placed before the bed settles on it.
    type: object
    additionalProperties: false
    default: {}
    properties:
      diameter:
        description: Tracer diameter.
        unit: d
        type: number
        exclusiveMinimum: 0
        default: 3.0
      density:
        description: Tracer density.
        unit: m / d^3
        type: number
        exclusiveMinimum: 0
        default: 1.91
      start_height:
        description: Gap between the tracer's bottom and the floor when it is placed (0 = on the bottom; start floor only, null for start top).
        unit: d
        type: [number, "null"]
        minimum: 0
        default: 0.0
      start:
        description: >
          Where the tracer starts: floor (placed before the bed is poured onto it, the study's
          start) or top (dropped after the bed's cloud, so it lands on the settled surface: the
          start from which a heavy tracer can sink, the reverse Brazil-nut effect). A tracer
          that starts at the surface has arrived at once: no early stop or stall test.
        unit: "-"
        enum: [floor, top]
        default: floor

  contact:
    description: >
      Hooke spring-dashpot contact with Coulomb friction (LIGGGHTS hooke/stiffness, tangential
      history), the same spring and dashpot for every pair type. Either the stiffnesses and
      dampings are given (specify = stiffness), or the restitution and collision time of the
      reference pair (two mean bed grains) are given and the stiffness and damping are derived
      (specify = restitution).
    type: object
    additionalProperties: false
    default: {}
    properties:
      specify:
        description: "How the contact is given: 'stiffness' (kn, kt, gamma_n, gamma_t) or 'restitution' (restitution, collision_time)."
        unit: "-"
        type: string
        enum: [stiffness, restitution]
        default: stiffness
      damping:
        description: >
          Damping convention of gamma_n and gamma_t. 'absolute': the dashpot force is
          gamma * v (YADE ViscElMat cn/cs; LIGGGHTS absolute_damping on, gamman_abs).
          'mass_scaled': the dashpot force is gamma * m_eff * v (LIGGGHTS default, gamman).
        unit: "-"
        type: string
        enum: [absolute, mass_scaled]
        default: absolute
      kn:
        description: Normal spring stiffness (specify = stiffness).
        unit: m g / d
        type: number
        exclusiveMinimum: 0
        default: 1.0e5
      kt:
        description: Tangential spring stiffness (specify = stiffness).
        unit: m g / d
        type: number
        exclusiveMinimum: 0
        default: 5.0e4
      gamma_n:
        description: "Normal damping (specify = stiffness): m sqrt(g/d) when absolute, sqrt(g/d) when mass_scaled."
        unit: m sqrt(g/d) | sqrt(g/d)
        type: number
        minimum: 0
        default: 16.75
      gamma_t:
        description: "Tangential damping (specify = stiffness): same unit as gamma_n."
        unit: m sqrt(g/d) | sqrt(g/d)
        type: number
        minimum: 0
        default: 8.375
      restitution:
        description: Normal coefficient of restitution of the reference pair (specify = restitution).
        unit: "-"
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.89
      collision_time:
        description: Duration of a normal collision of the reference pair (specify = restitution).
        unit: sqrt(d/g)
        type: number
        exclusiveMinimum: 0
        default: 7.03e-3
      kt_over_kn:
        description: Ratio kt / kn used with specify = restitution.
        unit: "-"
        type: number
        exclusiveMinimum: 0
        default: 0.5
      gammat_over_gamman:
        description: Ratio gamma_t / gamma_n used with specify = restitution.
        unit: "-"
        type: number
        minimum: 0
        default: 0.5
      friction_grain_grain:
        description: Coulomb friction coefficient between grains (bed-bed and tracer-bed).
        unit: "-"
        type: number
        minimum: 0
        default: 0.5
      friction_grain_wall:
        description: Coulomb friction coefficient between any grain (bed or tracer) and the container.
        unit: "-"
        type: number
        minimum: 0
        default: 0.5
      friction_rule:
        description: >
          How the two friction values become contact frictions. pair: as configured, grain-grain
          and grain-wall. materials_min: YADE's rule with the reference study's materials
          (Ip2_ViscElMat_ViscElMat_ViscElPhys without a friction MatchMaker gives a contact
          tan(min(phi_1, phi_2)) of its two materials): friction_grain_grain is the grains'
          material and friction_grain_wall the wall's, so a grain-wall contact gets the smaller
          of the two (a wall friction of 0.7 or 0.9 against grains of 0.5 is really 0.5).
        unit: "-"
        enum: [pair, materials_min]
        default: pair
      limit_force:
        description: Remove the attractive normal force at the end of a contact (LIGGGHTS limitForce).
        unit: "-"
        type: boolean
        default: true

  vibration:
    description: >
      Sinusoidal vertical motion of the whole container. Give exactly two of gamma, amplitude and
      frequency; leave the third null.
    type: object
    additionalProperties: false
    default: {}
    properties:
      gamma:
        description: "Reduced peak acceleration Gamma = A omega^2 / g (two of: gamma, amplitude, frequency)."
        unit: "-"
        type: [number, "null"]
        exclusiveMinimum: 0
        default: 3.0
      amplitude:
        description: "Displacement amplitude A (two of: gamma, amplitude, frequency)."
        unit: d
        type: [number, "null"]
        exclusiveMinimum: 0
        default: 2.0
      frequency:
        description: "Frequency f = omega / (2 pi) (two of: gamma, amplitude, frequency)."
        unit: 1 / sqrt(d/g)
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
      phase:
        description: Phase phi of the motion at the start of shaking (within two turns either way).
        unit: rad
        type: number
        minimum: -12.567
        maximum: 12.567
        default: 0.0
      law:
        description: >
          'cosine': z(t) = A (cos(omega t + phi) - cos phi), starting at rest (LIGGGHTS viblin;
          the law of the seed's YADE HarmonicMotionEngine). 'sine': z(t) = A sin(omega t)
          (LIGGGHTS wiggle; starts with a velocity jump, phase must be 0).
        unit: "-"
        type: string
        enum: [cosine, sine]
        default: cosine
      frame:
        description: >
          Frame in which the container's motion is modelled. 'lab': the walls move with the law
          (LIGGGHTS: the STL mesh moved by fix move/mesh; LAMMPS: fix wall/gran wiggle).
          'comoving': the frame of the rigid container, which stands still as analytic walls
          (zcylinder, zplane; no mesh) while gravity is modulated by the container's
          acceleration, g_eff(t) = g (1 - Gamma cos(omega t + phi)) along -z (the same physics,
          cheaper per step). Series are written in the lab frame in both (heights from the
          floor do not depend on it); snapshots in the frame of the run. The analytic cylinder
          has no rim (it is infinite): a grain thrown over it stays in, or leaves the box.
        unit: "-"
        type: string
        enum: [lab, comoving]
        default: lab

  numerics:
    description: Integration settings.
    type: object
    additionalProperties: false
    default: {}
    properties:
      timestep:
        description: "Absolute time step (one of: timestep, timestep_fraction)."
        unit: sqrt(d/g)
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
      timestep_fraction:
        description: "Time step as a fraction of the smallest collision time of any pair type present (one of: timestep, timestep_fraction)."
        unit: "-"
        type: [number, "null"]
        exclusiveMinimum: 0
        default: 0.02
      max_timestep_fraction:
        description: >
          Largest time step allowed, as a fraction of the smallest collision time; a config whose
          time step exceeds it is refused before any simulation starts.
        unit: "-"
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
        default: 0.1
      skin:
        description: Neighbour-list skin distance.
        unit: d
        type: number
        exclusiveMinimum: 0
        default: 0.2
      mpi_ranks:
        description: MPI ranks per simulation (1 runs the engine without mpirun); also the Snakemake threads of the job.
        unit: "-"
        type: integer
        minimum: 1
        maximum: 256
        default: 1

  run:
    description: Run lengths and output cadence.
    type: object
    additionalProperties: false
    default: {}
    properties:
      insertion_fraction:
        description: Volume fraction of the loose cloud the bed grains are inserted as, above the tracer.
        unit: "-"
        type: number
        exclusiveMinimum: 0
        maximum: 0.4
        default: 0.3
      relax_check_interval:
        description: Time between two kinetic-energy checks while the bed relaxes.
        unit: sqrt(d/g)
        type: number
        exclusiveMinimum: 0
        default: 1.0
      relax_max_time:
        description: Longest relaxation; a bed not at rest by then fails the relax stage.
        unit: sqrt(d/g)
        type: number
        exclusiveMinimum: 0
        default: 200.0
      relax_ke_threshold:
        description: >
          The bed is at rest when its kinetic energy (translation and rotation) per unit mass
          falls below this (for unit grains: the energy per grain in m g d; 1e-4 is a mean speed
          of 0.014 sqrt(g d)).
        unit: g d
        type: number
        exclusiveMinimum: 0
        default: 1.0e-4
      periods:
        description: Number of vibration periods to shake.
        unit: periods
        type: integer
        minimum: 1
        default: 40
      output_interval:
        description: Time between two tracer outputs, as a fraction of a period (1/8 = eight outputs a period); 1 / output_interval must be a whole number.
        unit: periods
        type: number
        minimum: 1.0e-5
        maximum: 1
        default: 0.125
      checkpoint_interval:
        description: Periods between two restart files written while shaking; a killed shake resumes from the last one.
        unit: periods
        type: integer
        minimum: 1
        default: 10
      early_stop_periods:
        description: >
          End the shake once its answer is known: the tracer has been at the surface (or the
          large family's centre of mass above the small one's) at this many consecutive rest
          samples (see analysis), checked at the end of every period by the analysis's own
          test. Null: run every period. run.periods still bounds every run.
        unit: periods
        type: [integer, "null"]
        minimum: 1
        default: null
      stall_stop_periods:
        description: >
          End the shake of a run that has not arrived and cannot: once this many periods have
          passed, if the tracer's top (or the large family's centre of mass less the small
          one's) has risen over the last this many periods at a rate that, even multiplied by
          run.stall_margin for every period left, would not bring it to the free surface (to
          the crossing). A run that ever arrived is never stopped this way (a tracer riding the
          convection rolls down again). Its result says "stalled". Null: no stall test.
        unit: periods
        type: [integer, "null"]
        minimum: 8
        default: null
      stall_margin:
        description: >
          How much faster than its recent rate a stalled run would have to go to be kept:
          the stall test's safety factor (see run.stall_stop_periods).
        unit: "1"
        type: number
        exclusiveMinimum: 1
        default: 4.0
      snapshot_interval:
        description: >
          Time between two snapshots of every grain (id, type, position, velocity, radius)
          while shaking, in periods (null = none: the tracer series and the centres of mass are
          all a scene needs). Written as shake/snapshots.dump.gz.
        unit: periods
        type: [number, "null"]
        minimum: 1.0e-5
        default: null
      mesh_dump_interval:
        description: Time between two dumps of the container mesh as STL, in periods (null = no mesh dump).
        unit: periods
        type: [number, "null"]
        minimum: 1.0e-5
        default: null

  limits:
    description: >
      Bounds on what one config may ask of the machine, checked before anything runs. They
      stop a slip (periods 1e12, kn 1e300, a snapshot every 1e-9 periods, a sweep of a million
      runs); raise them on purpose for a study that needs more.
    type: object
    additionalProperties: false
    default: {}
    properties:
      max_steps:
        description: Most time steps one stage of one run may take (pack, relax or shake).
        unit: steps
        type: integer
        minimum: 1
        default: 2000000000
      max_outputs:
        description: >
          Most outputs one shake may write to any of its records: rows of the series and frames
          of the upper-layer record, frames of the snapshots, files of the mesh dumps.
        unit: outputs
        type: integer
        minimum: 1
        default: 200000
      max_runs:
        description: Most runs all experiments of a config may make together.
        unit: runs
        type: integer
        minimum: 1
        default: 1000

  checks:
    description: >
      Health checks of a shaken run, made on the series the engine writes at every output; a run
      that fails one stops its rule with a message instead of writing a plausible table.
    type: object
    additionalProperties: false
    default: {}
    properties:
      max_overlap:
        description: >
          Largest grain-grain or grain-wall overlap allowed at an output, as a fraction of the
          bed's mean grain diameter (10 % by default: the seed's contacts reach 1 % in a shaken
          bed of small grains and 5 % under heavy 3 d grains; a contact ten times softer than
          the seed's reaches 6 %).
        unit: d
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
        default: 0.1
      escapes:
        description: >
          What a grain leaving the container does to a shake: 'stop' it (the engine's Lost
          atoms error, or a grain beyond the wall's radius), or 'remove' the grain and go on,
          counting it: the series gets the atom count, the tables the grains that escaped, and
          the run stops only once more than max_escapes have left (checked at every early-stop
          check): its result is then censored there and says so (escape_stop), and the study
          goes on. The tracer leaving always stops the run.
        unit: "-"
        enum: [stop, remove]
        default: stop
      max_escapes:
        description: Most grains that may leave the container in one shake with escapes 'remove'.
        unit: grains
        type: integer
        minimum: 0
        default: 10
      max_kinetic_energy:
        description: >
          Largest kinetic energy per unit mass allowed at an output, in units of that of a body
          moving at the wall's peak speed, (A omega)^2 / 2.
        unit: (A omega)^2 / 2
        type: number
        exclusiveMinimum: 0
        default: 10.0

  analysis:
    description: >
      Rise-time analysis (nutshake.sampling). The bed is compared with its settled self once a
      period, at its rest sample: the output at which its centre of mass is lowest, when there
      the bed moves with the floor (within rest_velocity), a grain touches the floor and the
      centre of mass is not dilated by more than rest_dilation. A tracer in flight above the
      resting bed makes the sample unknown. Three rise times are reported side by side: the
      tracer's top within surface_tolerance of the free surface measured from the grains
      (rise_time_surface), the tracer's centre at rise_height above the floor at the rest
      samples (rise_time_fixed_height), and the reference study's own rule (rise_time_study_rule:
      the centre at rise_height in the lab frame, read every T/8 whatever the phase).
    type: object
    additionalProperties: false
    default: {}
    properties:
      surface_tolerance:
        description: >
          The tracer has reached the surface when its top is within this distance of the free
          surface (the height at which the bed's horizontally averaged solid fraction falls to
          half its settled bulk value).
        unit: d
        type: number
        minimum: 0
        default: 0.5
      stay_fraction:
        description: Fraction of the rest samples from the arrival on (the arrival's own sample counted) at the surface for the tracer to count as staying there (the column stays).
        unit: "-"
        type: number
        minimum: 0
        maximum: 1
        default: 0.8
      after_arrival_periods:
        description: >
          The window after the arrival, in periods: the tracer's depth below the free surface is
          followed at every rest sample from the arrival's own sample to this many periods after
          it, and judged stays, sinks and rises again, or leaves (after_verdict; docs/physics.md,
          "After the arrival"); a bidisperse bed is followed this long after its crossing. With
          the early stop on (run.early_stop_periods), the shake ends this many periods after
          the arrival instead of after early_stop_periods rest samples in a row. Null: the
          verdict reads every sample after the arrival, and the early stop keeps its streak.
        unit: periods
        type: [integer, "null"]
        minimum: 1
        default: null
      sink_depth:
        description: >
          After the arrival, the tracer has sunk (an excursion) while its top is more than this
          far below the free surface; it has risen again at the next rest sample at the surface.
          A hop at the surface shallower than this is not an excursion.
        unit: d
        type: number
        exclusiveMinimum: 0
        default: 2.0
      plateau_periods:
        description: >
          The bidisperse separation's plateau (plateau_time_periods, plateau_separation): the
          first rest sample after the crossing from which the separation's running mean over
          this many periods stays within plateau_tolerance for every window start over the
          next this many periods.
        unit: periods
        type: number
        exclusiveMinimum: 0
        default: 10
      plateau_tolerance:
        description: The largest spread (largest less smallest) of the running mean separation the plateau rule allows.
        unit: d
        type: number
        exclusiveMinimum: 0
        default: 0.5
      rise_height:
        description: >
          The fixed height of the two fixed-height rules: the first rest sample at which the
          tracer's centre is at least this high above the floor (rise_time_fixed_height), and
          the study's rule, the first output at a multiple of T/8 at which the centre is this
          high in the lab frame, any phase (rise_time_study_rule; the study: 20 d, at the
          surface of its 19.5 d bed). Null: neither is reported. Refused above the settled
          bed's estimated height plus the tracer's radius plus one grain diameter (a height no
          tracer at rest reaches).
        unit: d
        type: [number, "null"]
        exclusiveMinimum: 0
        default: 20.0
      rest_dilation:
        description: >
          A period's output counts as the bed at rest only when the bed's centre of mass is at
          most this far above the settled bed's (and the bed moves with the floor, and a grain
          touches the floor). A bed dilated by this much lifts its free surface by about twice
          as much: the default is half the default surface tolerance. Measured on the
          full-size bed: at rest at Gamma 2-3 its centre of mass is 0.4 d below to 0.1 d above
          the settled one; at Gamma 5 the landing periods lie within 0.3 d of it.
        unit: d
        type: number
        exclusiveMinimum: 0
        maximum: 2
        default: 0.25
      rest_velocity:
        description: >
          The bed at a rest sample moves with the floor: its centre-of-mass vertical velocity
          differs from the floor's by at most this fraction of the floor's peak speed A omega.
          The same bound tells a tracer moving with the bed from one in flight above it.
        unit: A omega
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.1
      surface_window:
        description: >
          Depth of the upper-layer record the free surface is measured from: the engine writes
          the height and radius of the bed grains above (settled surface - this depth), carried
          along with the bed's centre of mass, at every output. Deeper is safer and larger.
        unit: d
        type: number
        minimum: 1.0
        maximum: 100.0
        default: 3.0
      state_transient:
        description: >
          The bed's state (nutshake.measure.state) is counted after this many periods: the
          full-size bed takes 5 to 25 periods to settle into its cycle of flights at Gamma 5.
        unit: periods
        type: integer
        minimum: 0
        default: 8
      state_window:
        description: >
          Number of consecutive periods whose peak heights are compared to name the cycle of
          the flights (period-1, -2, -3, up to period-6 as 'longer'; otherwise irregular).
        unit: periods
        type: integer
        minimum: 4
        maximum: 64
        default: 12
      state_tolerance:
        description: >
          Two periods of a cycle repeat when the bed's peak heights differ on average by at most
          this, or by state_relative_tolerance of their mean if that is larger. At Gamma 2-5 the
          full-size bed's peaks scatter by 0.1-0.6 d about their cycle.
        unit: d
        type: number
        exclusiveMinimum: 0
        default: 0.3
      state_relative_tolerance:
        description: The relative bound of state_tolerance (a fraction of the window's mean peak height).
        unit: "-"
        type: number
        minimum: 0
        maximum: 1
        default: 0.1

  experiments:
    description: >
      Named sweeps. Each experiment starts from the scene above, applies its 'set' overrides,
      and runs every combination of its 'sweep' lists (dotted keys, e.g. vibration.gamma). With
      no experiment, the scene above is one run.
    unit: "-"
    type: object
    default: {}
    propertyNames:
      pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
      maxLength: 64
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        description:
          type: string
          maxLength: 2000
        set:
          type: object
        sweep:
          type: object
          additionalProperties:
            type: array
            minItems: 1
        variants:
          type: object
        reference:
          type: string
        overrides:
          description: >
            Keys set for some runs of the sweep only: each item names the swept values it
            applies to ('when', dotted keys of the sweep) and the keys it sets ('set'), e.g.
            {when: {vibration.gamma: 9.0}, set: {vibration: {frame: lab}}}. The runs keep
            their names.
          type: array
          items:
            type: object
            additionalProperties: false
            properties:
              when:
                type: object
                minProperties: 1
              set:
                type: object
                minProperties: 1
            required: [when, set]
        figure:
          description: >
            A figure of the experiment's rise times against a derived quantity:
            aspect_ratio (the settled bed's height over the container's size across) or
            density_ratio (the tracer's density over the bed's; with variants floor and top,
            also how deep a tracer dropped onto the bed ends).
          enum: [aspect_ratio, density_ratio]
      required: [sweep]

  collapse:
    description: >
      Tracer experiments (sweeps of vibration.gamma or vibration.amplitude) whose rise times
      the target `collapse` puts against the vibration velocity A omega and against Gamma, each
      with a fitted power law and the scatter about it (results/collapse/).
    unit: "-"
    type: array
    items:
      type: string
    default: []

  seed:
    description: >
      Integer seed of the run; the prime seeds LIGGGHTS requires (primes above 10000) are derived
      from it, one per random process.
    unit: "-"
    type: integer
    minimum: 0
    maximum: 100000
    default: 1

  seeds:
    description: >
      Seeds added where an answer is not yet decided (docs/config.md, "Seeds until the answer
      is decided"): `nutshake seeds CONFIG` runs `min` seeds of every setting (each experiment's
      runs without their seed), then adds seeds to the settings whose answer's 95 % interval is
      wider than `target`, up to `max`, round by round, and resumes where it stopped. Null `min`:
      off (the seeds an experiment sweeps are its runs). Settles no physics: no stage reads it.
    type: object
    additionalProperties: false
    default: {}
    properties:
      min:
        description: >
          Seeds every setting runs first (1, 2, ... min), null for no adaptive seeding. An
          experiment that sweeps `seed` itself keeps its own seeds.
        unit: seeds
        type: [integer, "null"]
        minimum: 2
        maximum: 100
        default: null
      max:
        description: Most seeds a setting is given, however wide its interval stays.
        unit: seeds
        type: integer
        minimum: 2
        maximum: 100
        default: 10
      target:
        description: >
          The half-width of the answer's 95 % interval a setting is run to: in periods, or a
          fraction of the answer (`target_unit`).
        unit: T or 1
        type: number
        exclusiveMinimum: 0
        default: 5.0
      target_unit:
        description: "'periods': `target` in T; 'relative': a fraction of the answer time."
        unit: "-"
        type: string
        enum: [periods, relative]
        default: periods
      answer:
        description: >
          The answer the interval is of: a tracer's rise rule ('surface', 'fixed_height',
          'study_rule'); a bidisperse bed is always judged by its crossing time.
        unit: "-"
        type: string
        enum: [surface, fixed_height, study_rule]
        default: surface
