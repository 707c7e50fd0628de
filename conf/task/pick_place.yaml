# Paper Sec. IV-B-2: pick the block and place it on the blue 70 x 100 mm sheet; block and
# sheet positions A..E at 90 mm, demos at taught x taught combinations (3 each).
name: pick_place
episode_steps: 100
placement_noise: 0.005
image_size: 64
joint_dim: 8
attention_points: 8       # SPAN's k (the paper leaves it open): 8 here, so that a point reaches the place
                          # sheet; with 5 all sat on the block and the hand (results/README.md, session 4).
                          # 12 did better in the default scene but lost darker lighting and the changed
                          # background (dev 51/4/0% against 28/28/31%; results/README.md, session 5); at today's recipe
                          # 12 read the sheet in 5 of 7 draws where 8 missed (session 17), but at three training seeds
                          # it lost the background and obstacles (dev means 23.5/5.7% against 35.5/24.3%; session 18)
joint_noise: 0.3          # augmentation=default's joint-input noise for this task (picking keeps 0.2): 0.3 did better
                          # than 0.2 at both development seeds (mean of 8 cells 35.8 against 31.8%; results/README.md, session 7)
max_epochs: 300           # trainer=default's epochs for this task (picking keeps 150): its 27 demos were still being fitted
                          # at 150 (training loss falling ~8% per 10 epochs); 300 did better at both development seeds
                          # (mean of 8 cells 50.5 against 35.8%; results/README.md, session 8)
ema_decay: 0.995         # model.ema_decay for this task (picking keeps 0, off): selection and model.ckpt use a moving average of
                          # the weights (~200 steps). Against the raw weights of the same two development trainings, on the
                          # same trials: mean of 8 cells 45.7 against 41.2%, 6 cells better (results/README.md, session 14)
patches: 3                # augmentation=default's random-colour patches for this task (picking keeps 0, none): at three
                          # development seeds the obstacles 31.7 against 17.5% (the points stay on the block, not the boxes),
                          # default scene 51.3 against 57.5%, mean of 12 cells 43.5 against 42.4% (results/README.md, session 22)
attention_objects: [block, sheet]   # selection.redraw: a training whose attention points miss one of these at epoch 20
                          # starts over from a new draw; every failed training had none on the sheet (results/README.md, session 16)
positions: [A, B, C, D, E]
taught: [A, C, E]
places: [A, B, C, D, E]
demos:
  positions: ${task.taught}
  places: ${task.taught}
  per_position: 3
  placement_noise: 0.02     # block (and sheet) scatter of the demos, m (our choice: a hand-placed block varies; null = placement_noise)
  # no block_spread: block starts spread +-2.5 cm along the line lost the default scene and the obstacles at both
  # development seeds and left the set-down from B as it was (mean of 8 cells 37.3 against 41.0%; results/README.md, session 19)
  sheet_spread: 0.025       # each demo's sheet moved along the line by U(-s, s) m (our choice; the demos still place at the
                          # taught A, C, E). Without it the nets aimed by their sheet point but snapped the untaught places to
                          # taught ones. Full 300-epoch trainings at both development seeds: the four scenes' mean 34.0 -> 48.5%
                          # (seed 0) and 32.7 -> 48.9% (seed 2), 8-cell mean 33.4 -> 48.7% (session 26's rule asked +8 and
                          # neither seed falling); the obstacles fell at seed 0 (22.0 -> 19.2%; results/README.md, sessions 28-29).
                          # Table III over training seeds 0-2: 44.0 -> 51.5%, but seed 1, outside the rule, fell 64.7 -> 53.4% (session 30)
  # no table_colours: demos on three table colours removed the changed background's point shift but
  # lost level in the default scene (development mean of 8 cells 44.7 against 50.5%; results/README.md, session 12)
  # no wander (perturbation.std): picking's wandering demos (std 0.03) did worse here at 150 and 300 epochs at both development
  # seeds (300: seed 0 failed, seed 1 65/63/69/45 -> 57/59/48/5%; results/README.md, sessions 7 and 10)
  ghosts: 0                 # per view, U{0..n} objects rendered into a demo's input frames only (sim/ghosts.py; 0 = off)
                            # With 3 at development seed 0 the net no longer aimed at the sheet: 15.1% over the four
                            # scenes against 48.5 (results/README.md, session 36), so off. In the block's colour only
                            # (ghost_block_share: 1) 44.6: the obstacles cost nothing, the default scene 20 points (session 37).
  ghost_views: 8            # with ghosts: renders of each demo, each with ghosts of its own draw
  ghost_block_share: 0.5    # with ghosts: the chance a ghost is block-coloured, else any colour (1 = none can look
                            # like the blue sheet)
  ghost_like_block: true    # with ghosts: false = no ghost is a block-coloured box (a yellow ghost is a cylinder or a
                            # sphere, a box takes a colour away from the block's, as the obstacles scene's are)
  perturbation:
    grasp_offset: [0.0, 0.03, 0.012]   # half-ranges (m, x y z): each demo grips the block up to +-3 cm along it and
                          # +-1.2 cm in height, and the expert centres the block, not the hand, on the sheet (our choice;
                          # a person's grasp varies). Over three development seeds at 300 epochs: mean of 12 cells 42.4
                          # against 37.9%, untaught blocks in the default scene 43.7 against 27.0%, but the obstacles
                          # 17.5 against 24.3%: some block points jump to the green box (results/README.md, sessions 20-21)
