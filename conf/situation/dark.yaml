# (ii) darker lighting: every light (and the headlight) scaled down
name: dark
light_scale: 0.45
table_rgba: [0.62, 0.52, 0.40, 1.0]
distractors: []
