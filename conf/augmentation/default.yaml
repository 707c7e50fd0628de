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
point_noise: 0.0
# no patches yet (`+augmentation.patches=3`: random-colour rectangles in the input frames): at the pick-and-place
# development seeds 1 and 2 the obstacles rose 3.2 -> 55.6% and 7.6 -> 17.6%, but seed 2 lost the other three
# situations (mean of 8 cells 48.3 against 40.8%); a third seed is needed (results/README.md, session 21)
