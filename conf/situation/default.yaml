# (i) the training situation
name: default
light_scale: 1.0
table_rgba: [0.62, 0.52, 0.40, 1.0]
distractors: []
