# (iii) changed background: the table colour
name: background
light_scale: 1.0
table_rgba: [0.30, 0.55, 0.35, 1.0]
distractors: []
