# The training recipe of every model (our choice; the paper names no augmentation). Input
# noise only, targets stay clean. The strong joint noise is what makes the nets read the
# attention points throughout a motion: with clean joints, a rollout's own joint trajectory
# tells a taught motion apart, and at an untaught position the arm falls into the nearest
# taught motion (results/README.md, "why SPAN missed the untaught positions").
image_noise: 0.02
brightness: 0.05
contrast: 0.1
joint_noise: ${oc.select:task.joint_noise,0.2}   # std on min-max-normalised joints (0.2: ~0.16 rad on the base joint);
                                                 # a task may set its own (pick_place: 0.3)
point_noise: 0.0        # std on the attention points the LSTM reads ([0, 1] map units): 0.1 in a 40-epoch fine-tuning of
                        # pick-and-place lifted the untaught places but not the probe's follow count; no sign by its rule
                        # (results/README.md, session 27); in full trainings +4.6 at development seed 0 and -39.5 at
                        # seed 2 (a draw without a sheet point): not adopted (session 32)
patches: ${oc.select:task.patches,0}   # per sequence, U{0..n} random-colour rectangles held still in the input frames,
                                       # so that a net sees past objects the demos never had; a task may set n (pick_place: 3)
decoys: 0              # per sequence, U{0..n} squares of 3-5 px near decoy_rgb, held still: objects in the block's colour
                       # but not its shape, as the obstacles' yellow cylinder (which pulls the block points of
                       # pick-and-place's training seed 0; results/README.md, session 31). Off: no sign (a 40-epoch
                       # fine-tuning of that net lost both rows; picking +12 with obstacles against a control, p 0.39)
decoy_rgb: [0.85, 0.77, 0.05]   # the block's colour as rendered in the default scene (mean of its pixels in a demo frame)
shift: ${oc.select:task.shift,0}   # per sequence, every frame (and the image targets alike) moved by one offset of up to n px,
                                   # or [nx, ny] per axis; a task may set its own (picking: [4, 0], sideways along the A..E
                                   # line; pick_place keeps 0, off). Out of the training key when off
