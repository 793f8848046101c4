# Golden-file scene E: the co-moving frame in LAMMPS: walls at rest (a lid is allowed there),
# gravity modulated, the tracer scene.
name: golden_lammps_comoving
engine: lammps
container: {diameter: 10.0, height: 50.0, lid: true}
bed: {grain_count: 600}
tracer: {diameter: 3.0}
vibration: {gamma: 3.0, amplitude: 2.0, frame: comoving}
run: {periods: 40}
seed: 2
# The fixed-height rules at a height a tracer at rest can reach in this bed (the schema's 20 d
# is the full-size study's, above a bed this small: refused).
analysis: {rise_height: 10.0}
