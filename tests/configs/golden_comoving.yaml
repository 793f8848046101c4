# Golden-file scene D: the co-moving frame (analytic walls at rest, gravity modulated) in
# LIGGGHTS, with a lid, the sine law (a velocity shift when shaking starts and stops) and early stop.
name: golden_comoving
container: {diameter: 10.0, height: 50.0, lid: true}
bed: {grain_count: 600}
tracer: {diameter: 3.0}
vibration: {gamma: 3.0, amplitude: 2.0, law: sine, frame: comoving}
run: {periods: 40, early_stop_periods: 5}
seed: 2
# The fixed-height rules at a height a tracer at rest can reach in this bed (the schema's 20 d
# is the full-size study's, above a bed this small: refused).
analysis: {rise_height: 10.0}
