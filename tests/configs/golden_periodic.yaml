# Golden-file scene F: the periodic box in LIGGGHTS (co-moving frame: the floor stands still),
# a tracer dropped onto the bed (tracer.start: top), a lid, escapes removed and counted.
name: golden_periodic
container: {shape: periodic_box, width: 10.0, height: 40.0, lid: true}
bed: {fill_height: 8.0}
tracer: {diameter: 3.0, density: 7.64, start: top}
vibration: {gamma: 3.0, amplitude: 2.0, frame: comoving}
run: {periods: 40}
checks: {escapes: remove, max_escapes: 5}
seed: 4
# The fixed-height rules at a height a tracer at rest can reach in this bed (the schema's 20 d
# is the full-size study's, above a bed this small: refused).
analysis: {rise_height: 10.0}
