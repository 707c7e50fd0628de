# Generalisation map: picking, the four models, block offsets every 1.5 cm from 6 cm beyond A
# to 6 cm beyond E (33 positions x 10 trials): interpolation between and extrapolation
# beyond the taught A, C, E, which the paper's five points cannot show.
#   spanexp-run -cd sweeps -cn genmap
# Jobs: 4 (trainings shared with table1; 4 evaluations of 330 trials).
# Time on 2 cores: 5 min 17 s measured after table1 (~38 min alone).
defaults:
  - /run
  - /sweep_base
  - _self_
sweep_name: genmap
eval:
  positions: [-0.24, -0.225, -0.21, -0.195, -0.18, -0.165, -0.15, -0.135, -0.12, -0.105, -0.09, -0.075,
              -0.06, -0.045, -0.03, -0.015, 0.0, 0.015, 0.03, 0.045, 0.06, 0.075, 0.09, 0.105, 0.12, 0.135,
              0.15, 0.165, 0.18, 0.195, 0.21, 0.225, 0.24]
  videos: false
hydra:
  sweeper:
    params:
      model: softmax_lstm,dsae_lstm,mrae,span
