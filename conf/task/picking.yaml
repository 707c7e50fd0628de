# Paper Sec. IV-B-1: grasp the yellow block; positions A..E 9 cm apart, demos at A, C, E (4 each).
# No place sheet in the scene (as in the paper).
name: picking
episode_steps: 100        # 10 s at 10 Hz
placement_noise: 0.005    # uniform +-5 mm on x and y at every reset
image_size: 64
joint_dim: 8              # 7 arm joints + gripper command
attention_points: 5       # SPAN's k (the paper leaves it open): 5 as in EIPL's SARNN; the block and the hand
shift: [4, 0]             # augmentation=default's frame shift for this task (pick_place keeps 0, off): every frame of a
                          # sequence moved by one offset of up to 4 px sideways, the image targets alike, so that what is left
                          # to read is where the block sits against the hand, not in the frame. Over six development draws
                          # untaught 91 of 120 trials against 45, taught 179 of 180 against 179, the other scenes 681 of 900
                          # against 582; in pick-and-place it lost one seed's taught blocks (results/README.md, sessions 50-51)
attention_objects: [block]   # selection.redraw (SPAN, alpha > 0): a draw whose points leave the block starts over; with
redraw_until_epoch: 150   # ghosts some draws kept their block point to epoch 70 and lost it by 90 (sessions 52-53), so
                          # the check is made at every selection check (our choice; 6 draws at most)
positions: [A, B, C, D, E]
taught: [A, C, E]
places: []
demos:
  positions: ${task.taught}
  places: []
  per_position: 4
  placement_noise: 0.02     # block (and sheet) scatter of the demos, m (our choice: a hand-placed block varies; null = placement_noise)
  perturbation:             # teleoperation-like wander of the demo hand (sim/perturbation.py; our choice: the paper's
    std: 0.03               # joystick demos are not clean paths). 0.03 rad raised untaught success at all three
    tau: 8                  # development seeds (B+D 45/60 against 30/60; results/README.md, session 9);
    calm_steps: 6           # task.demos.perturbation.std=0 gives the clean demos (and their cache keys) back
  ghosts: 3                 # per view, U{0..3} objects rendered into a demo's input frames only, never into its targets
                            # (sim/ghosts.py; our choice; 0 = off). With the shift and the repeated block check (above), over
                            # six development draws the obstacles 249 of 300 trials against 143, default / dark / background
                            # 808 of 900 against 808, untaught B + D 88 of 120 against 91 (results/README.md, sessions 52-53).
                            # In the tables (three training seeds, session 54): obstacles 76.7 % against 30.0, the default
                            # scene 82.0 against 93.3, untaught 61.7 against 85.0: robust to the scene, less untaught reach
  ghost_views: 8            # with ghosts: renders of each demo, each with ghosts of its own draw; a batch reads one
  ghost_block_share: 0.5    # with ghosts: the chance a ghost is block-coloured, else any colour (1 = none can look
                            # like the blue sheet)
  ghost_like_block: true    # with ghosts: false = no ghost is a block-coloured box (a yellow ghost is a cylinder or a
                            # sphere, a box takes a colour away from the block's, as the obstacles scene's are)
