# The scripted demonstrator's human-like variation (0 everywhere = identical demos).
timing_jitter: 0.12     # each phase's duration scaled by U(1 - j, 1 + j)
offset_jitter: 0.003    # grasp point offset (m), x and y
height_jitter: 0.015    # approach and lift heights (m)
close_steps: 7          # gripper command ramp 0 -> 1 over this many steps
