# Golden-file scene I: the YADE scripts of a bidisperse bed under a lid, with YADE's own friction
# rule (contact.friction_rule: materials_min) and the sine law.
name: golden_yade_bidisperse
engine: yade
scene: bidisperse
container: {diameter: 12.0, height: 40.0, mesh_segments: 24, lid: true}
bed: {grain_count: 600}
large: {grain_diameter: 3.0, size_classes: 2}
contact: {friction_grain_grain: 0.5, friction_grain_wall: 0.9, friction_rule: materials_min}
vibration: {gamma: 3.0, amplitude: 1.0, law: sine}
numerics: {timestep_fraction: 0.04}
run: {periods: 30}
seed: 8
