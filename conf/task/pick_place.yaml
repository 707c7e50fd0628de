# Paper Sec. IV-B-2: pick the block and place it on the blue 70 x 100 mm sheet; block and
# sheet positions A..E at 90 mm, demos at taught x taught combinations (3 each).
name: pick_place
episode_steps: 100
placement_noise: 0.005
image_size: 64
joint_dim: 8
attention_points: 12      # SPAN's k (the paper leaves it open): 12 here, chosen on development seeds; with 5
                          # all sat on the block and the hand, with 8 one reached the place sheet
                          # (dev 12% -> 28% -> 51% for k = 5, 8, 12; results/README.md, sessions 4-5)
positions: [A, B, C, D, E]
taught: [A, C, E]
places: [A, B, C, D, E]
demos:
  positions: ${task.taught}
  places: ${task.taught}
  per_position: 3
  placement_noise: 0.02     # block (and sheet) scatter of the demos, m (our choice: a hand-placed block varies; null = placement_noise)
