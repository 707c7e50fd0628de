image_noise: 0.0
brightness: 0.0
contrast: 0.0
joint_noise: 0.0
point_noise: 0.0
