# (iv) obstacles: blocks of the same shape in other colours, and objects of other shapes in
# the same yellow. They stand off the block and sheet rows, so nothing ever interpenetrates.
# pos = [x, y] on the table (m); size = MuJoCo half-sizes.
name: obstacles
light_scale: 1.0
table_rgba: [0.62, 0.52, 0.40, 1.0]
distractors:
  - {shape: box, rgba: [0.85, 0.10, 0.10, 1.0], pos: [0.40, -0.22], size: [0.016, 0.0475, 0.031]}
  - {shape: box, rgba: [0.10, 0.65, 0.15, 1.0], pos: [0.40, 0.24], size: [0.016, 0.0475, 0.031]}
  - {shape: cylinder, rgba: [0.95, 0.80, 0.05, 1.0], pos: [0.58, -0.27], size: [0.02, 0.03]}
  - {shape: sphere, rgba: [0.95, 0.80, 0.05, 1.0], pos: [0.58, 0.28], size: [0.022]}
