# Input noise only (targets stay clean).
image_noise: 0.02
brightness: 0.05
contrast: 0.1
joint_noise: 0.01
point_noise: 0.0
